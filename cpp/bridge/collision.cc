#include "clamp/cpp/bridge/collision.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace clamp {
namespace bridge {

namespace {

Eigen::Isometry3d pose_from(rust::Slice<const double> p) {
  if (p.size() != 7)
    throw std::invalid_argument("pose needs 7 values (x, y, z, qx, qy, qz, qw), got " +
                                std::to_string(p.size()));
  Eigen::Quaterniond q(p[6], p[3], p[4], p[5]);
  if (!(q.norm() > 0.0)) throw std::invalid_argument("pose quaternion is zero");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return pose;
}

std::vector<double> copy(rust::Slice<const double> v) { return {v.begin(), v.end()}; }
std::vector<unsigned> copy(rust::Slice<const uint32_t> v) { return {v.begin(), v.end()}; }

}  // namespace

size_t Collision::add_robot_primitive(uint8_t kind, double a, double b, double c) {
  switch (kind) {
    case 0: return world_.addRobotSphere(a);
    case 1: return world_.addRobotBox(Eigen::Vector3d(a, b, c));
    case 2: return world_.addRobotCylinder(a, b);
    case 3: return world_.addRobotCapsule(a, b);
    case 4: return world_.addRobotCircle(a);
  }
  throw std::invalid_argument("unknown robot shape kind " + std::to_string(kind));
}

size_t Collision::add_robot_mesh(rust::Slice<const double> vertices,
                                 rust::Slice<const uint32_t> triangles) {
  return world_.addRobotMesh(copy(vertices), copy(triangles));
}

size_t Collision::add_obstacle_primitive(uint8_t kind, rust::Slice<const double> pose, double a,
                                         double b, double c) {
  const Eigen::Isometry3d t = pose_from(pose);
  switch (kind) {
    case 0: return world_.addObstacleSphere(t.translation(), a);
    case 1: return world_.addObstacleBox(t, Eigen::Vector3d(a, b, c));
    case 2: return world_.addObstacleCylinder(t, a, b);
    case 4: return world_.addObstacleCircle(t.translation().head<2>(), a);
    case 5: {
      const Eigen::Vector3d x = t.linear().col(0);
      return world_.addObstacleRectangle(t.translation().head<2>(), Eigen::Vector2d(a, b),
                                         std::atan2(x.y(), x.x()));
    }
  }
  throw std::invalid_argument("unknown obstacle kind " + std::to_string(kind));
}

size_t Collision::add_obstacle_mesh(rust::Slice<const double> vertices,
                                    rust::Slice<const uint32_t> triangles) {
  return world_.addObstacleMesh(copy(vertices), copy(triangles));
}

double Collision::distance(size_t shape, rust::Slice<const double> pose, size_t obstacle) const {
  return world_.distance(shape, pose_from(pose), obstacle);
}

double Collision::self_distance(size_t a, rust::Slice<const double> pose_a, size_t b,
                               rust::Slice<const double> pose_b) const {
  return world_.robotDistance(a, pose_from(pose_a), b, pose_from(pose_b));
}

std::unique_ptr<Collision> new_collision() { return std::make_unique<Collision>(); }

}  // namespace bridge
}  // namespace clamp
