/**
 * @file  FclWorld.h
 * @brief Exact distances between a robot's collision shapes and a scene's obstacles, with FCL.
 *
 * This is the pre-execution check behind `clamp check`: after the optimiser has worked on body
 * spheres and a sampled signed distance field, the final trajectory is tested against the
 * obstacles as they are (boxes, spheres, cylinders, meshes) and the robot's own collision shapes.
 *
 * Robot shapes are added once, in their own frame; each query places one shape at a world pose.
 * Boxes and cylinders are centred on their origin, cylinders and capsules run along z, sizes are
 * full lengths. distance() is the separation when the two are apart; when they overlap it is
 * minus the penetration depth for a sphere against a primitive, where FCL computes it in closed
 * form, and 0 (an overlap of unknown depth) otherwise: FCL's iterative depths are approximate
 * and it cannot tell how deep a point lies inside a mesh.
 *
 * Planar scenes are checked as extrusions: circles become z-aligned cylinders and rectangles
 * z-aligned boxes of one common height, whose distances are the planar ones.
 */
#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <vector>

namespace clamp {

class FclWorld {
 public:
  FclWorld();
  ~FclWorld();
  FclWorld(const FclWorld&) = delete;
  FclWorld& operator=(const FclWorld&) = delete;

  /// Robot shapes; each returns its index. Throws std::invalid_argument on a bad size.
  size_t addRobotSphere(double radius);
  size_t addRobotBox(const Eigen::Vector3d& size);
  size_t addRobotCylinder(double radius, double length);
  size_t addRobotCapsule(double radius, double length);
  /// vertices: 3 per vertex; triangles: 3 vertex indices per triangle.
  size_t addRobotMesh(const std::vector<double>& vertices, const std::vector<unsigned>& triangles);
  /// A planar robot's circle (a cylinder along z of the common extrusion height).
  size_t addRobotCircle(double radius);

  /// Obstacles at their world poses; each returns its index.
  size_t addObstacleBox(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size);
  size_t addObstacleSphere(const Eigen::Vector3d& center, double radius);
  size_t addObstacleCylinder(const Eigen::Isometry3d& pose, double radius, double length);
  /// World-coordinate vertices (3 per vertex) and triangles (3 indices each).
  size_t addObstacleMesh(const std::vector<double>& vertices,
                         const std::vector<unsigned>& triangles);
  /// Planar obstacles: a rectangle of full side lengths `size` turned by `yaw`, and a circle.
  size_t addObstacleRectangle(const Eigen::Vector2d& center, const Eigen::Vector2d& size,
                              double yaw);
  size_t addObstacleCircle(const Eigen::Vector2d& center, double radius);

  size_t numRobotShapes() const;
  size_t numObstacles() const;

  /// Robot shape `shape` placed at `pose` (world ← shape) against obstacle `obstacle`; see the
  /// file comment for the sign. Planar shapes use the pose's x, y only. Throws
  /// std::out_of_range for a bad index.
  double distance(size_t shape, const Eigen::Isometry3d& pose, size_t obstacle) const;

  /// Robot shape `a` at `pose_a` against robot shape `b` at `pose_b`, for self-collision, with
  /// the sign of distance(): minus the exact depth when both are spheres, 0 for other overlaps.
  double robotDistance(size_t a, const Eigen::Isometry3d& pose_a, size_t b,
                       const Eigen::Isometry3d& pose_b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clamp
