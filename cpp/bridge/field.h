// The bridge to clamp::SignedDistanceField and clamp::PlanarSDF: Rust hands over a grid (copied),
// and queries come back for cross-checks against the Rust fields. The handles hold the field by
// shared pointer, so factor graphs built later can share it (`field()`) and never dangle.
#pragma once

#include "clamp/cpp/bridge/exceptions.h"
#include "rust/cxx.h"

#include <clamp/obstacle/PlanarSDF.h>
#include <clamp/obstacle/SignedDistanceField.h>

#include <memory>

namespace clamp {
namespace bridge {

struct FieldQuery;

class Sdf3 {
 public:
  explicit Sdf3(SignedDistanceField::shared_ptr field) : field_(std::move(field)) {}
  const SignedDistanceField::shared_ptr& field() const { return field_; }

  /// The non-throwing query.
  FieldQuery query(rust::Slice<const double> p) const;
  /// GPMP2's throwing getSignedDistance (value and gradient); throws SDFQueryOutOfRange.
  FieldQuery signed_distance_gradient(rust::Slice<const double> p) const;
  /// GPMP2's throwing getSignedDistance without gradient.
  double signed_distance(rust::Slice<const double> p) const;
  rust::Vec<double> data() const;
  rust::Vec<double> origin() const;
  rust::Vec<size_t> dims() const;
  double cell_size() const { return field_->cell_size(); }

 private:
  SignedDistanceField::shared_ptr field_;
};

class Sdf2 {
 public:
  explicit Sdf2(PlanarSDF::shared_ptr field) : field_(std::move(field)) {}
  const PlanarSDF::shared_ptr& field() const { return field_; }

  FieldQuery query(rust::Slice<const double> p) const;
  FieldQuery signed_distance_gradient(rust::Slice<const double> p) const;
  double signed_distance(rust::Slice<const double> p) const;
  rust::Vec<double> data() const;
  rust::Vec<double> origin() const;
  rust::Vec<size_t> dims() const;
  double cell_size() const { return field_->cell_size(); }

 private:
  PlanarSDF::shared_ptr field_;
};

/// origin: 3 values; dims: nx, ny, nz; data x fastest (copied).
std::unique_ptr<Sdf3> new_sdf3(rust::Slice<const double> origin, double cell_size,
                               rust::Slice<const size_t> dims, rust::Slice<const double> data);
/// origin: 2 values; dims: nx, ny; data x fastest (copied).
std::unique_ptr<Sdf2> new_sdf2(rust::Slice<const double> origin, double cell_size,
                               rust::Slice<const size_t> dims, rust::Slice<const double> data);
std::unique_ptr<Sdf3> load_sdf3(rust::Str path);
std::unique_ptr<Sdf2> load_sdf2(rust::Str path);
std::unique_ptr<Sdf3> read_vol(rust::Str prefix);

}  // namespace bridge
}  // namespace clamp
