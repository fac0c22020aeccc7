/**
 * @file  PlanarSDF.cpp
 * @brief Bilinear signed distance field (see the header); GPMP2's term order, repeated operation
 *        for operation in src/scene/field.rs.
 */
#include <clamp/obstacle/PlanarSDF.h>

#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace clamp {

namespace {

inline size_t lowerNode(double t, size_t n) {
  const double f = std::floor(t);
  if (!(f >= 0.0)) return 0;
  if (f > static_cast<double>(n - 2)) return n - 2;
  return static_cast<size_t>(f);
}

inline double clampAxis(double x, double lo, double hi, bool& clamped) {
  if (!(x >= lo)) {
    clamped = true;
    return lo;
  }
  if (x > hi) {
    clamped = true;
    return hi;
  }
  clamped = false;
  return x;
}

}  // namespace

PlanarSDF::PlanarSDF(const gtsam::Point2& origin, double cell_size, const gtsam::Matrix& data)
    : origin_(origin),
      nx_(static_cast<size_t>(data.cols())),
      ny_(static_cast<size_t>(data.rows())),
      cell_size_(cell_size) {
  data_.resize(nx_ * ny_);
  for (size_t y = 0; y < ny_; ++y)
    for (size_t x = 0; x < nx_; ++x)
      data_[x + nx_ * y] = data(static_cast<Eigen::Index>(y), static_cast<Eigen::Index>(x));
  validate();
}

PlanarSDF::PlanarSDF(const gtsam::Point2& origin, double cell_size, size_t nx, size_t ny,
                     std::vector<double> data)
    : origin_(origin), nx_(nx), ny_(ny), cell_size_(cell_size), data_(std::move(data)) {
  validate();
}

void PlanarSDF::validate() const {
  std::ostringstream msg;
  if (!(std::isfinite(origin_.x()) && std::isfinite(origin_.y())))
    msg << "origin (" << origin_.x() << ", " << origin_.y() << ") is not finite";
  else if (!(cell_size_ > 0.0) || !std::isfinite(cell_size_))
    msg << "cell size " << cell_size_ << " is not a positive finite number";
  else if (nx_ < 2 || ny_ < 2)
    msg << "grid " << nx_ << " x " << ny_ << " needs at least 2 nodes per axis";
  // Compared by division, so a grid whose product would wrap round size_t cannot pass.
  else if (data_.size() / nx_ != ny_ || data_.size() % nx_ != 0)
    msg << data_.size() << " values for a grid of " << nx_ << " x " << ny_;
  else {
    for (size_t i = 0; i < data_.size(); ++i)
      if (!std::isfinite(data_[i])) {
        msg << "value " << data_[i] << " at flat index " << i << " is not finite";
        break;
      }
  }
  const std::string problem = msg.str();
  if (!problem.empty()) throw std::invalid_argument("PlanarSDF: " + problem);
}

bool PlanarSDF::contains(const gtsam::Point2& p) const {
  return !(p.x() < origin_.x() || p.x() > origin_.x() + (nx_ - 1.0) * cell_size_ ||
           p.y() < origin_.y() || p.y() > origin_.y() + (ny_ - 1.0) * cell_size_) &&
         !(std::isnan(p.x()) || std::isnan(p.y()));
}

PlanarSDF::float_index PlanarSDF::convertPoint2toCell(const gtsam::Point2& p) const {
  if (!contains(p)) throw SDFQueryOutOfRange();
  const double col = (p.x() - origin_.x()) / cell_size_;
  const double row = (p.y() - origin_.y()) / cell_size_;
  return float_index(row, col);
}

gtsam::Point2 PlanarSDF::convertCelltoPoint2(const float_index& cell) const {
  return origin_ + gtsam::Point2(std::get<1>(cell) * cell_size_, std::get<0>(cell) * cell_size_);
}

double PlanarSDF::signed_distance(const float_index& idx) const {
  const double r = std::get<0>(idx), c = std::get<1>(idx);
  const size_t lri = lowerNode(r, ny_), lci = lowerNode(c, nx_);
  const size_t hri = lri + 1, hci = lci + 1;
  const double lr = static_cast<double>(lri), lc = static_cast<double>(lci);
  const double hr = lr + 1.0, hc = lc + 1.0;
  return (hr - r) * (hc - c) * signed_distance(lri, lci) +
         (r - lr) * (hc - c) * signed_distance(hri, lci) +
         (hr - r) * (c - lc) * signed_distance(lri, hci) +
         (r - lr) * (c - lc) * signed_distance(hri, hci);
}

gtsam::Vector2 PlanarSDF::gradient(const float_index& idx) const {
  const double r = std::get<0>(idx), c = std::get<1>(idx);
  const size_t lri = lowerNode(r, ny_), lci = lowerNode(c, nx_);
  const size_t hri = lri + 1, hci = lci + 1;
  const double lr = static_cast<double>(lri), lc = static_cast<double>(lci);
  const double hr = lr + 1.0, hc = lc + 1.0;
  return gtsam::Vector2(
      (hc - c) * (signed_distance(hri, lci) - signed_distance(lri, lci)) +
          (c - lc) * (signed_distance(hri, hci) - signed_distance(lri, hci)),
      (hr - r) * (signed_distance(lri, hci) - signed_distance(lri, lci)) +
          (r - lr) * (signed_distance(hri, hci) - signed_distance(hri, lci)));
}

double PlanarSDF::getSignedDistance(const gtsam::Point2& point) const {
  return signed_distance(convertPoint2toCell(point));
}

double PlanarSDF::getSignedDistance(const gtsam::Point2& point, gtsam::Vector2& g) const {
  const float_index idx = convertPoint2toCell(point);
  const gtsam::Vector2 g_idx = gradient(idx);
  g = gtsam::Vector2(g_idx(1), g_idx(0)) / cell_size_;
  return signed_distance(idx);
}

SDFQuery2 PlanarSDF::query(const gtsam::Point2& point) const {
  bool cx = false, cy = false;
  const gtsam::Point2 p(
      clampAxis(point.x(), origin_.x(), origin_.x() + (nx_ - 1.0) * cell_size_, cx),
      clampAxis(point.y(), origin_.y(), origin_.y() + (ny_ - 1.0) * cell_size_, cy));
  const float_index idx((p.y() - origin_.y()) / cell_size_, (p.x() - origin_.x()) / cell_size_);
  const gtsam::Vector2 g_idx = gradient(idx);
  SDFQuery2 out;
  out.distance = signed_distance(idx);
  out.gradient = gtsam::Vector2(cx ? 0.0 : g_idx(1) / cell_size_, cy ? 0.0 : g_idx(0) / cell_size_);
  out.in_range = !(cx || cy);
  return out;
}

gtsam::Matrix PlanarSDF::raw_data() const {
  gtsam::Matrix m(ny_, nx_);
  for (size_t y = 0; y < ny_; ++y)
    for (size_t x = 0; x < nx_; ++x)
      m(static_cast<Eigen::Index>(y), static_cast<Eigen::Index>(x)) = data_[x + nx_ * y];
  return m;
}

void PlanarSDF::print(const std::string& s) const {
  std::cout << s;
  std::cout << "field origin:     " << origin_.transpose() << std::endl;
  std::cout << "field resolution: " << cell_size_ << std::endl;
  std::cout << "field size:       " << nx_ << " x " << ny_ << std::endl;
}

}  // namespace clamp
