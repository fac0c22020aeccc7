/**
 * @file  SignedDistanceField.h
 * @brief A 3D signed distance field on a regular grid, queried by trilinear interpolation
 *        (GPMP2's class of the same name and semantics).
 *
 * Node (i, j, k), 0-based, sits at origin + (i, j, k) · cell_size; i runs along x, j along y,
 * k along z. The value at a point is the trilinear interpolant of the 8 surrounding nodes and the
 * gradient is the analytic gradient of that interpolant (not differentiable on cell faces, where
 * it is the one-sided value of the upper cell). A field is immutable after construction and is
 * meant to be shared: factors hold it by `SignedDistanceField::shared_ptr`.
 *
 * Differences from GPMP2, all at the edges of its behaviour:
 * - a query exactly on the upper face of the grid uses the last cell (GPMP2 reads one node past
 *   the end there);
 * - `query` never throws: outside the grid it returns the value and gradient of the field
 *   extended constantly along the outward normals of the grid box (the point is clamped into the
 *   box and the gradient components along the clamped axes are zero), with `in_range == false`,
 *   so a factor can apply GPMP2's rule (zero cost, zero Jacobian) and count the occurrences; a
 *   NaN coordinate is clamped to the lower face;
 * - the constructors validate their input (finite origin, positive cell size, at least two nodes
 *   per axis, finite values) and throw std::invalid_argument otherwise;
 * - the data is one flat array; GPMP2's MATLAB-wrapper path (the constructor with node counts,
 *   then `initFieldData` per z layer) is here too, but a field must be complete before a factor
 *   uses it and must not change while one does;
 * - `saveSDF` / `loadSDF` (boost archives) are not provided: see docs/gpmp2-migration.md.
 */
#pragma once

#include <clamp/obstacle/SDFexception.h>

#include <gtsam/base/Matrix.h>
#include <gtsam/geometry/Point3.h>

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

namespace clamp {

/// The result of a non-throwing query: value, gradient (d/dx, d/dy, d/dz) and whether the point
/// was inside the grid.
struct SDFQuery3 {
  double distance = 0.0;
  gtsam::Vector3 gradient = gtsam::Vector3::Zero();
  bool in_range = false;
};

/// Derives from enable_shared_from_this so that GPMP2-style factors, which take the field by
/// reference, can share ownership of a field that lives in a shared_ptr.
class SignedDistanceField : public std::enable_shared_from_this<SignedDistanceField> {
 public:
  /// Fractional cell index in GPMP2's order (row = y, col = x, z).
  using float_index = std::tuple<double, double, double>;
  using shared_ptr = std::shared_ptr<const SignedDistanceField>;

  /// From GPMP2's layout: one matrix per z layer, row = y index, column = x index.
  SignedDistanceField(const gtsam::Point3& origin, double cell_size,
                      const std::vector<gtsam::Matrix>& data);

  /// From a flat array with x fastest, then y, then z: value(i, j, k) = data[i + nx (j + ny k)].
  SignedDistanceField(const gtsam::Point3& origin, double cell_size, size_t nx, size_t ny,
                      size_t nz, std::vector<double> data);

  /// GPMP2's constructor without data: `field_rows` (y) × `field_cols` (x) × `field_z` nodes,
  /// all 0, to be filled by `initFieldData` (note the order: rows = y count first, as GPMP2).
  SignedDistanceField(const gtsam::Point3& origin, double cell_size, size_t field_rows,
                      size_t field_cols, size_t field_z);

  /// GPMP2's per-layer fill: layer `z_idx` from a matrix with row = y index, column = x index.
  /// Throws std::out_of_range for a z_idx past the grid and std::invalid_argument for a layer of
  /// the wrong size or with a non-finite value.
  void initFieldData(size_t z_idx, const gtsam::Matrix& field_layer);

  /// Signed distance at `point` (trilinear); throws SDFQueryOutOfRange outside the grid.
  double getSignedDistance(const gtsam::Point3& point) const;

  /// The same, and the gradient of the interpolant in `g` (metres per metre).
  double getSignedDistance(const gtsam::Point3& point, gtsam::Vector3& g) const;

  /// Never throws; see the file comment for the value outside the grid.
  SDFQuery3 query(const gtsam::Point3& point) const;

  /// Whether `point` lies in [origin, origin + (n − 1) · cell_size] on every axis.
  bool contains(const gtsam::Point3& point) const;

  /// Point → fractional index (row = y, col = x, z); throws SDFQueryOutOfRange outside the grid.
  float_index convertPoint3toCell(const gtsam::Point3& point) const;
  /// Fractional index (row, col, z) → point.
  gtsam::Point3 convertCelltoPoint3(const float_index& cell) const;

  /// Trilinear interpolation at a fractional index inside the grid.
  double signed_distance(const float_index& idx) const;
  /// Gradient of the interpolant with respect to the fractional index, in (row, col, z) order.
  gtsam::Vector3 gradient(const float_index& idx) const;
  /// The node value at (row = y index, col = x index, z index), as GPMP2's accessor.
  double signed_distance(size_t r, size_t c, size_t z) const { return data_[c + nx_ * (r + ny_ * z)]; }

  const gtsam::Point3& origin() const { return origin_; }
  size_t x_count() const { return nx_; }
  size_t y_count() const { return ny_; }
  size_t z_count() const { return nz_; }
  double cell_size() const { return cell_size_; }
  /// The values, x fastest, then y, then z.
  const std::vector<double>& data() const { return data_; }
  /// The values in GPMP2's layout (one matrix per z layer, row = y, col = x); a copy.
  std::vector<gtsam::Matrix> raw_data() const;

  void print(const std::string& s = "") const;

 private:
  void validate() const;

  gtsam::Point3 origin_;
  size_t nx_ = 0, ny_ = 0, nz_ = 0;
  double cell_size_ = 0.0;
  std::vector<double> data_;
};

/// Reads a field saved by `clamp sdf --out FILE` (clamp's binary field format, 3D, see
/// docs/field-format.md); throws std::runtime_error with the file name on any malformed input.
SignedDistanceField::shared_ptr loadSignedDistanceField(const std::string& path);

/// Reads GPMP2's text volume `<prefix>.vol.head` (x count, y count, z count, origin x y z, cell
/// size) and `<prefix>.vol.data` (values with x outermost, then y, then z innermost); throws
/// std::runtime_error on missing files or malformed content.
SignedDistanceField::shared_ptr readSDFvolfile(const std::string& prefix);

}  // namespace clamp
