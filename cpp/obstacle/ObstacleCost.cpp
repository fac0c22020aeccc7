#include <clamp/obstacle/ObstacleCost.h>

namespace clamp {

namespace {
double hinge(double distance, const gtsam::Matrix13& gradient, bool inside_grid, double eps,
             gtsam::Matrix13* H, bool* in_range) {
  if (in_range) *in_range = inside_grid;
  if (!inside_grid || distance > eps) {
    if (H) H->setZero();
    return 0.0;
  }
  if (H) *H = -gradient;
  return eps - distance;
}
}  // namespace

double hingeLossObstacleCost(const gtsam::Vector3& center, const SignedDistanceField& sdf,
                             double eps, gtsam::Matrix13* H, bool* in_range) {
  const SDFQuery3 q = sdf.query(gtsam::Point3(center));
  return hinge(q.distance, q.gradient.transpose(), q.in_range, eps, H, in_range);
}

double hingeLossObstacleCost(const gtsam::Vector3& center, const PlanarSDF& sdf, double eps,
                             gtsam::Matrix13* H, bool* in_range) {
  const SDFQuery2 q = sdf.query(gtsam::Point2(center.x(), center.y()));
  gtsam::Matrix13 g;
  g << q.gradient.x(), q.gradient.y(), 0.0;
  return hinge(q.distance, g, q.in_range, eps, H, in_range);
}

}  // namespace clamp
