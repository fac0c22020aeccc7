// The bridge to clamp::FclWorld: Rust describes the robot's shapes and the scene's obstacles
// once, then asks for pair distances along the trajectory.
#pragma once

#include "clamp/cpp/bridge/exceptions.h"
#include "rust/cxx.h"

#include <clamp/collision/FclWorld.h>

#include <memory>

namespace clamp {
namespace bridge {

class Collision {
 public:
  /// Robot shapes in their own frame. kind: 0 sphere (a: radius), 1 box (a, b, c: size),
  /// 2 cylinder (a: radius, b: length), 3 capsule (a: radius, b: length), 4 planar circle (a).
  size_t add_robot_primitive(uint8_t kind, double a, double b, double c);
  size_t add_robot_mesh(rust::Slice<const double> vertices, rust::Slice<const uint32_t> triangles);
  /// Obstacles. pose: 7 values, translation then quaternion (x, y, z, w). kind: 0 sphere
  /// (a: radius; the pose's rotation is ignored), 1 box (a, b, c: size), 2 cylinder (a: radius,
  /// b: length), 5 rectangle (a, b: size; planar: x, y and the yaw of the quaternion), 4 circle.
  size_t add_obstacle_primitive(uint8_t kind, rust::Slice<const double> pose, double a, double b,
                                double c);
  size_t add_obstacle_mesh(rust::Slice<const double> vertices,
                           rust::Slice<const uint32_t> triangles);
  /// pose as above.
  double distance(size_t shape, rust::Slice<const double> pose, size_t obstacle) const;
  /// Robot shape a at pose_a against robot shape b at pose_b (self-collision).
  double self_distance(size_t a, rust::Slice<const double> pose_a, size_t b,
                       rust::Slice<const double> pose_b) const;

 private:
  FclWorld world_;
};

std::unique_ptr<Collision> new_collision();

}  // namespace bridge
}  // namespace clamp
