/**
 * @file  SignedDistanceField.cpp
 * @brief Trilinear signed distance field (see the header); the arithmetic follows GPMP2's term
 *        order so the values are GPMP2's to the last bit inside the grid, and src/scene/field.rs
 *        repeats it operation for operation.
 */
#include <clamp/obstacle/SignedDistanceField.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace clamp {

namespace {

/// Lower node of the cell used for fractional index t on an axis of n ≥ 2 nodes: floor(t),
/// kept in [0, n − 2] so that the upper face (t = n − 1) uses the last cell and nothing can be
/// read outside the data, whatever t is (NaN included).
inline size_t lowerNode(double t, size_t n) {
  const double f = std::floor(t);
  if (!(f >= 0.0)) return 0;
  if (f > static_cast<double>(n - 2)) return n - 2;
  return static_cast<size_t>(f);
}

/// Clamps x into [lo, hi]; NaN goes to lo. Reports whether x was changed.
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

SignedDistanceField::SignedDistanceField(const gtsam::Point3& origin, double cell_size,
                                         const std::vector<gtsam::Matrix>& data)
    : origin_(origin), cell_size_(cell_size) {
  if (data.empty())
    throw std::invalid_argument("SignedDistanceField: no z layers given");
  ny_ = static_cast<size_t>(data[0].rows());
  nx_ = static_cast<size_t>(data[0].cols());
  nz_ = data.size();
  for (size_t z = 0; z < nz_; ++z) {
    if (static_cast<size_t>(data[z].rows()) != ny_ || static_cast<size_t>(data[z].cols()) != nx_) {
      std::ostringstream msg;
      msg << "SignedDistanceField: z layer " << z << " is " << data[z].rows() << " x "
          << data[z].cols() << ", layer 0 is " << ny_ << " x " << nx_;
      throw std::invalid_argument(msg.str());
    }
  }
  data_.resize(nx_ * ny_ * nz_);
  for (size_t z = 0; z < nz_; ++z)
    for (size_t y = 0; y < ny_; ++y)
      for (size_t x = 0; x < nx_; ++x)
        data_[x + nx_ * (y + ny_ * z)] =
            data[z](static_cast<Eigen::Index>(y), static_cast<Eigen::Index>(x));
  validate();
}

SignedDistanceField::SignedDistanceField(const gtsam::Point3& origin, double cell_size, size_t nx,
                                         size_t ny, size_t nz, std::vector<double> data)
    : origin_(origin), nx_(nx), ny_(ny), nz_(nz), cell_size_(cell_size), data_(std::move(data)) {
  validate();
}

SignedDistanceField::SignedDistanceField(const gtsam::Point3& origin, double cell_size,
                                         size_t field_rows, size_t field_cols, size_t field_z)
    : origin_(origin), nx_(field_cols), ny_(field_rows), nz_(field_z), cell_size_(cell_size) {
  // Refuse a node count that would wrap round size_t before allocating it.
  if (nx_ == 0 || ny_ == 0 || nz_ == 0 || nx_ > SIZE_MAX / ny_ || nx_ * ny_ > SIZE_MAX / nz_) {
    std::ostringstream msg;
    msg << "SignedDistanceField: grid " << nx_ << " x " << ny_ << " x " << nz_
        << " has no nodes or too many";
    throw std::invalid_argument(msg.str());
  }
  data_.assign(nx_ * ny_ * nz_, 0.0);
  validate();
}

void SignedDistanceField::initFieldData(size_t z_idx, const gtsam::Matrix& field_layer) {
  if (z_idx >= nz_) {
    std::ostringstream msg;
    msg << "SignedDistanceField::initFieldData: z layer " << z_idx << " out of range (the field has "
        << nz_ << ")";
    throw std::out_of_range(msg.str());
  }
  if (static_cast<size_t>(field_layer.rows()) != ny_ ||
      static_cast<size_t>(field_layer.cols()) != nx_) {
    std::ostringstream msg;
    msg << "SignedDistanceField::initFieldData: layer is " << field_layer.rows() << " x "
        << field_layer.cols() << ", the field's layers are " << ny_ << " (rows, y) x " << nx_
        << " (columns, x)";
    throw std::invalid_argument(msg.str());
  }
  if (!field_layer.allFinite())
    throw std::invalid_argument("SignedDistanceField::initFieldData: non-finite value in layer " +
                                std::to_string(z_idx));
  for (size_t r = 0; r < ny_; ++r)
    for (size_t c = 0; c < nx_; ++c)
      data_[c + nx_ * (r + ny_ * z_idx)] =
          field_layer(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
}

void SignedDistanceField::validate() const {
  std::ostringstream msg;
  if (!(std::isfinite(origin_.x()) && std::isfinite(origin_.y()) && std::isfinite(origin_.z())))
    msg << "origin (" << origin_.x() << ", " << origin_.y() << ", " << origin_.z()
        << ") is not finite";
  else if (!(cell_size_ > 0.0) || !std::isfinite(cell_size_))
    msg << "cell size " << cell_size_ << " is not a positive finite number";
  else if (nx_ < 2 || ny_ < 2 || nz_ < 2)
    msg << "grid " << nx_ << " x " << ny_ << " x " << nz_ << " needs at least 2 nodes per axis";
  // The node count is compared by division, so a grid whose product would wrap round size_t
  // cannot pass for a small one.
  else if (data_.size() / nx_ / ny_ != nz_ || data_.size() % (nx_ * ny_) != 0)
    msg << data_.size() << " values for a grid of " << nx_ << " x " << ny_ << " x " << nz_;
  else {
    for (size_t i = 0; i < data_.size(); ++i)
      if (!std::isfinite(data_[i])) {
        msg << "value " << data_[i] << " at flat index " << i << " is not finite";
        break;
      }
  }
  const std::string problem = msg.str();
  if (!problem.empty()) throw std::invalid_argument("SignedDistanceField: " + problem);
}

bool SignedDistanceField::contains(const gtsam::Point3& p) const {
  return !(p.x() < origin_.x() || p.x() > origin_.x() + (nx_ - 1.0) * cell_size_ ||
           p.y() < origin_.y() || p.y() > origin_.y() + (ny_ - 1.0) * cell_size_ ||
           p.z() < origin_.z() || p.z() > origin_.z() + (nz_ - 1.0) * cell_size_) &&
         !(std::isnan(p.x()) || std::isnan(p.y()) || std::isnan(p.z()));
}

SignedDistanceField::float_index SignedDistanceField::convertPoint3toCell(
    const gtsam::Point3& p) const {
  if (!contains(p)) throw SDFQueryOutOfRange();
  const double col = (p.x() - origin_.x()) / cell_size_;
  const double row = (p.y() - origin_.y()) / cell_size_;
  const double z = (p.z() - origin_.z()) / cell_size_;
  return float_index(row, col, z);
}

gtsam::Point3 SignedDistanceField::convertCelltoPoint3(const float_index& cell) const {
  return origin_ + gtsam::Point3(std::get<1>(cell) * cell_size_, std::get<0>(cell) * cell_size_,
                                 std::get<2>(cell) * cell_size_);
}

double SignedDistanceField::signed_distance(const float_index& idx) const {
  const double r = std::get<0>(idx), c = std::get<1>(idx), z = std::get<2>(idx);
  const size_t lri = lowerNode(r, ny_), lci = lowerNode(c, nx_), lzi = lowerNode(z, nz_);
  const size_t hri = lri + 1, hci = lci + 1, hzi = lzi + 1;
  const double lr = static_cast<double>(lri), lc = static_cast<double>(lci),
               lz = static_cast<double>(lzi);
  const double hr = lr + 1.0, hc = lc + 1.0, hz = lz + 1.0;
  return (hr - r) * (hc - c) * (hz - z) * signed_distance(lri, lci, lzi) +
         (r - lr) * (hc - c) * (hz - z) * signed_distance(hri, lci, lzi) +
         (hr - r) * (c - lc) * (hz - z) * signed_distance(lri, hci, lzi) +
         (r - lr) * (c - lc) * (hz - z) * signed_distance(hri, hci, lzi) +
         (hr - r) * (hc - c) * (z - lz) * signed_distance(lri, lci, hzi) +
         (r - lr) * (hc - c) * (z - lz) * signed_distance(hri, lci, hzi) +
         (hr - r) * (c - lc) * (z - lz) * signed_distance(lri, hci, hzi) +
         (r - lr) * (c - lc) * (z - lz) * signed_distance(hri, hci, hzi);
}

gtsam::Vector3 SignedDistanceField::gradient(const float_index& idx) const {
  const double r = std::get<0>(idx), c = std::get<1>(idx), z = std::get<2>(idx);
  const size_t lri = lowerNode(r, ny_), lci = lowerNode(c, nx_), lzi = lowerNode(z, nz_);
  const size_t hri = lri + 1, hci = lci + 1, hzi = lzi + 1;
  const double lr = static_cast<double>(lri), lc = static_cast<double>(lci),
               lz = static_cast<double>(lzi);
  const double hr = lr + 1.0, hc = lc + 1.0, hz = lz + 1.0;
  auto d = [this](size_t rr, size_t cc, size_t zz) { return signed_distance(rr, cc, zz); };
  return gtsam::Vector3(
      (hc - c) * (hz - z) * (d(hri, lci, lzi) - d(lri, lci, lzi)) +
          (c - lc) * (hz - z) * (d(hri, hci, lzi) - d(lri, hci, lzi)) +
          (hc - c) * (z - lz) * (d(hri, lci, hzi) - d(lri, lci, hzi)) +
          (c - lc) * (z - lz) * (d(hri, hci, hzi) - d(lri, hci, hzi)),
      (hr - r) * (hz - z) * (d(lri, hci, lzi) - d(lri, lci, lzi)) +
          (r - lr) * (hz - z) * (d(hri, hci, lzi) - d(hri, lci, lzi)) +
          (hr - r) * (z - lz) * (d(lri, hci, hzi) - d(lri, lci, hzi)) +
          (r - lr) * (z - lz) * (d(hri, hci, hzi) - d(hri, lci, hzi)),
      (hr - r) * (hc - c) * (d(lri, lci, hzi) - d(lri, lci, lzi)) +
          (r - lr) * (hc - c) * (d(hri, lci, hzi) - d(hri, lci, lzi)) +
          (hr - r) * (c - lc) * (d(lri, hci, hzi) - d(lri, hci, lzi)) +
          (r - lr) * (c - lc) * (d(hri, hci, hzi) - d(hri, hci, lzi)));
}

double SignedDistanceField::getSignedDistance(const gtsam::Point3& point) const {
  return signed_distance(convertPoint3toCell(point));
}

double SignedDistanceField::getSignedDistance(const gtsam::Point3& point, gtsam::Vector3& g) const {
  const float_index idx = convertPoint3toCell(point);
  const gtsam::Vector3 g_idx = gradient(idx);
  g = gtsam::Vector3(g_idx(1), g_idx(0), g_idx(2)) / cell_size_;
  return signed_distance(idx);
}

SDFQuery3 SignedDistanceField::query(const gtsam::Point3& point) const {
  bool cx = false, cy = false, cz = false;
  const gtsam::Point3 p(
      clampAxis(point.x(), origin_.x(), origin_.x() + (nx_ - 1.0) * cell_size_, cx),
      clampAxis(point.y(), origin_.y(), origin_.y() + (ny_ - 1.0) * cell_size_, cy),
      clampAxis(point.z(), origin_.z(), origin_.z() + (nz_ - 1.0) * cell_size_, cz));
  const float_index idx((p.y() - origin_.y()) / cell_size_, (p.x() - origin_.x()) / cell_size_,
                        (p.z() - origin_.z()) / cell_size_);
  const gtsam::Vector3 g_idx = gradient(idx);
  SDFQuery3 out;
  out.distance = signed_distance(idx);
  out.gradient = gtsam::Vector3(cx ? 0.0 : g_idx(1) / cell_size_, cy ? 0.0 : g_idx(0) / cell_size_,
                                cz ? 0.0 : g_idx(2) / cell_size_);
  out.in_range = !(cx || cy || cz);
  return out;
}

std::vector<gtsam::Matrix> SignedDistanceField::raw_data() const {
  std::vector<gtsam::Matrix> layers(nz_, gtsam::Matrix(ny_, nx_));
  for (size_t z = 0; z < nz_; ++z)
    for (size_t y = 0; y < ny_; ++y)
      for (size_t x = 0; x < nx_; ++x)
        layers[z](static_cast<Eigen::Index>(y), static_cast<Eigen::Index>(x)) =
            data_[x + nx_ * (y + ny_ * z)];
  return layers;
}

void SignedDistanceField::print(const std::string& s) const {
  std::cout << s;
  std::cout << "field origin:     " << origin_.transpose() << std::endl;
  std::cout << "field resolution: " << cell_size_ << std::endl;
  std::cout << "field size:       " << nx_ << " x " << ny_ << " x " << nz_ << std::endl;
}

SignedDistanceField::shared_ptr readSDFvolfile(const std::string& prefix) {
  const std::string head_name = prefix + ".vol.head";
  std::ifstream head(head_name);
  if (!head) throw std::runtime_error("cannot open " + head_name);
  // Read as signed so that "-3" is rejected instead of wrapping to a huge count.
  long long cols = 0, rows = 0, layers = 0;
  double ox = 0, oy = 0, oz = 0, cell = 0;
  if (!(head >> cols >> rows >> layers >> ox >> oy >> oz >> cell))
    throw std::runtime_error(head_name +
                             ": expected x count, y count, z count, origin x y z and cell size");
  if (cols < 2 || rows < 2 || layers < 2 || cols > (1LL << 20) || rows > (1LL << 20) ||
      layers > (1LL << 20)) {
    std::ostringstream msg;
    msg << head_name << ": grid " << cols << " x " << rows << " x " << layers
        << " is not between 2 and 2^20 nodes per axis";
    throw std::runtime_error(msg.str());
  }
  const size_t nx = static_cast<size_t>(cols), ny = static_cast<size_t>(rows),
               nz = static_cast<size_t>(layers);
  // The head alone must not make us allocate: 10^8 nodes (800 MB) is clamp's limit for a grid
  // (the Rust side's SceneSettings::max_nodes), and 2^20 per axis keeps the product in range.
  if (nx * ny * nz > 100000000) {
    std::ostringstream msg;
    msg << head_name << ": grid " << nx << " x " << ny << " x " << nz
        << " exceeds the limit of 100000000 nodes";
    throw std::runtime_error(msg.str());
  }
  const std::string data_name = prefix + ".vol.data";
  std::ifstream in(data_name);
  if (!in) throw std::runtime_error("cannot open " + data_name);
  std::vector<double> data(nx * ny * nz);
  for (size_t x = 0; x < nx; ++x)
    for (size_t y = 0; y < ny; ++y)
      for (size_t z = 0; z < nz; ++z) {
        double v;
        if (!(in >> v)) {
          std::ostringstream msg;
          msg << data_name << ": expected " << nx * ny * nz << " values, value "
              << ((x * ny + y) * nz + z) + 1 << " is missing or not a number";
          throw std::runtime_error(msg.str());
        }
        data[x + nx * (y + ny * z)] = v;
      }
  try {
    return std::make_shared<const SignedDistanceField>(gtsam::Point3(ox, oy, oz), cell, nx, ny, nz,
                                                       std::move(data));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(prefix + ".vol: " + e.what());
  }
}

}  // namespace clamp
