/**
 * @file  PlanarSDF.h
 * @brief A 2D signed distance field on a regular grid, queried by bilinear interpolation
 *        (GPMP2's class of the same name and semantics).
 *
 * Node (i, j), 0-based, sits at origin + (i, j) · cell_size, i along x and j along y. Values
 * and gradients follow SignedDistanceField.h in one dimension less, with the same deviations
 * from GPMP2 (upper face uses the last cell; `query` never throws and extends the field
 * constantly outside the grid, reporting `in_range == false`; validated, immutable input).
 */
#pragma once

#include <clamp/obstacle/SDFexception.h>

#include <gtsam/base/Matrix.h>
#include <gtsam/geometry/Point2.h>

#include <cstddef>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

namespace clamp {

/// The result of a non-throwing planar query: value, gradient (d/dx, d/dy), inside the grid?
struct SDFQuery2 {
  double distance = 0.0;
  gtsam::Vector2 gradient = gtsam::Vector2::Zero();
  bool in_range = false;
};

/// Derives from enable_shared_from_this so that GPMP2-style factors, which take the field by
/// reference, can share ownership of a field that lives in a shared_ptr.
class PlanarSDF : public std::enable_shared_from_this<PlanarSDF> {
 public:
  /// Fractional cell index in GPMP2's order (row = y, col = x).
  using float_index = std::tuple<double, double>;
  using shared_ptr = std::shared_ptr<const PlanarSDF>;

  /// From GPMP2's layout: row = y index, column = x index.
  PlanarSDF(const gtsam::Point2& origin, double cell_size, const gtsam::Matrix& data);

  /// From a flat array with x fastest: value(i, j) = data[i + nx j].
  PlanarSDF(const gtsam::Point2& origin, double cell_size, size_t nx, size_t ny,
            std::vector<double> data);

  /// Signed distance at `point` (bilinear); throws SDFQueryOutOfRange outside the grid.
  double getSignedDistance(const gtsam::Point2& point) const;
  /// The same, and the gradient of the interpolant in `g`.
  double getSignedDistance(const gtsam::Point2& point, gtsam::Vector2& g) const;
  /// Never throws; outside the grid see the file comment.
  SDFQuery2 query(const gtsam::Point2& point) const;
  bool contains(const gtsam::Point2& point) const;

  float_index convertPoint2toCell(const gtsam::Point2& point) const;
  gtsam::Point2 convertCelltoPoint2(const float_index& cell) const;

  double signed_distance(const float_index& idx) const;
  /// Gradient with respect to the fractional index, in (row, col) order.
  gtsam::Vector2 gradient(const float_index& idx) const;
  /// The node value at (row = y index, col = x index).
  double signed_distance(size_t r, size_t c) const { return data_[c + nx_ * r]; }

  const gtsam::Point2& origin() const { return origin_; }
  size_t x_count() const { return nx_; }
  size_t y_count() const { return ny_; }
  double cell_size() const { return cell_size_; }
  /// The values, x fastest.
  const std::vector<double>& data() const { return data_; }
  /// The values in GPMP2's layout (row = y, col = x); a copy.
  gtsam::Matrix raw_data() const;

  void print(const std::string& s = "") const;

 private:
  void validate() const;

  gtsam::Point2 origin_;
  size_t nx_ = 0, ny_ = 0;
  double cell_size_ = 0.0;
  std::vector<double> data_;
};

/// Reads a 2D field saved by `clamp sdf --out FILE` (clamp's binary field format); throws
/// std::runtime_error with the file name on any malformed input.
PlanarSDF::shared_ptr loadPlanarSDF(const std::string& path);

}  // namespace clamp
