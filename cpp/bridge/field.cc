#include "clamp/cpp/bridge/field.h"
#include "clamp/src/ffi/field.rs.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace clamp {
namespace bridge {

namespace {

void checkLength(rust::Slice<const double> v, size_t n, const char* what) {
  if (v.size() != n) {
    std::ostringstream msg;
    msg << what << ": expected " << n << " values, got " << v.size();
    throw std::invalid_argument(msg.str());
  }
}

std::vector<double> copy(rust::Slice<const double> v) { return std::vector<double>(v.begin(), v.end()); }

template <typename Vec>
FieldQuery toQuery(double distance, const Vec& g, bool in_range) {
  FieldQuery out;
  out.distance = distance;
  for (Eigen::Index i = 0; i < g.size(); ++i) out.gradient.push_back(g(i));
  out.in_range = in_range;
  return out;
}

}  // namespace

FieldQuery Sdf3::query(rust::Slice<const double> p) const {
  checkLength(p, 3, "3D field query");
  const SDFQuery3 q = field_->query(gtsam::Point3(p[0], p[1], p[2]));
  return toQuery(q.distance, q.gradient, q.in_range);
}

FieldQuery Sdf3::signed_distance_gradient(rust::Slice<const double> p) const {
  checkLength(p, 3, "3D field query");
  gtsam::Vector3 g;
  const double d = field_->getSignedDistance(gtsam::Point3(p[0], p[1], p[2]), g);
  return toQuery(d, g, true);
}

double Sdf3::signed_distance(rust::Slice<const double> p) const {
  checkLength(p, 3, "3D field query");
  return field_->getSignedDistance(gtsam::Point3(p[0], p[1], p[2]));
}

rust::Vec<double> Sdf3::data() const {
  rust::Vec<double> out;
  out.reserve(field_->data().size());
  for (double v : field_->data()) out.push_back(v);
  return out;
}

rust::Vec<double> Sdf3::origin() const {
  rust::Vec<double> out;
  for (int i = 0; i < 3; ++i) out.push_back(field_->origin()(i));
  return out;
}

rust::Vec<size_t> Sdf3::dims() const {
  rust::Vec<size_t> out;
  out.push_back(field_->x_count());
  out.push_back(field_->y_count());
  out.push_back(field_->z_count());
  return out;
}

FieldQuery Sdf2::query(rust::Slice<const double> p) const {
  checkLength(p, 2, "2D field query");
  const SDFQuery2 q = field_->query(gtsam::Point2(p[0], p[1]));
  return toQuery(q.distance, q.gradient, q.in_range);
}

FieldQuery Sdf2::signed_distance_gradient(rust::Slice<const double> p) const {
  checkLength(p, 2, "2D field query");
  gtsam::Vector2 g;
  const double d = field_->getSignedDistance(gtsam::Point2(p[0], p[1]), g);
  return toQuery(d, g, true);
}

double Sdf2::signed_distance(rust::Slice<const double> p) const {
  checkLength(p, 2, "2D field query");
  return field_->getSignedDistance(gtsam::Point2(p[0], p[1]));
}

rust::Vec<double> Sdf2::data() const {
  rust::Vec<double> out;
  out.reserve(field_->data().size());
  for (double v : field_->data()) out.push_back(v);
  return out;
}

rust::Vec<double> Sdf2::origin() const {
  rust::Vec<double> out;
  out.push_back(field_->origin().x());
  out.push_back(field_->origin().y());
  return out;
}

rust::Vec<size_t> Sdf2::dims() const {
  rust::Vec<size_t> out;
  out.push_back(field_->x_count());
  out.push_back(field_->y_count());
  return out;
}

std::unique_ptr<Sdf3> new_sdf3(rust::Slice<const double> origin, double cell_size,
                               rust::Slice<const size_t> dims, rust::Slice<const double> data) {
  checkLength(origin, 3, "3D field origin");
  if (dims.size() != 3) throw std::invalid_argument("3D field: expected 3 node counts");
  return std::make_unique<Sdf3>(std::make_shared<const SignedDistanceField>(
      gtsam::Point3(origin[0], origin[1], origin[2]), cell_size, dims[0], dims[1], dims[2],
      copy(data)));
}

std::unique_ptr<Sdf2> new_sdf2(rust::Slice<const double> origin, double cell_size,
                               rust::Slice<const size_t> dims, rust::Slice<const double> data) {
  checkLength(origin, 2, "2D field origin");
  if (dims.size() != 2) throw std::invalid_argument("2D field: expected 2 node counts");
  return std::make_unique<Sdf2>(std::make_shared<const PlanarSDF>(
      gtsam::Point2(origin[0], origin[1]), cell_size, dims[0], dims[1], copy(data)));
}

std::unique_ptr<Sdf3> load_sdf3(rust::Str path) {
  return std::make_unique<Sdf3>(loadSignedDistanceField(std::string(path)));
}

std::unique_ptr<Sdf2> load_sdf2(rust::Str path) {
  return std::make_unique<Sdf2>(loadPlanarSDF(std::string(path)));
}

std::unique_ptr<Sdf3> read_vol(rust::Str prefix) {
  return std::make_unique<Sdf3>(readSDFvolfile(std::string(prefix)));
}

}  // namespace bridge
}  // namespace clamp
