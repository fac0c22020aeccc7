#include <clamp/collision/FclWorld.h>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace clamp {

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

// Planar scenes are extruded to this height: z-aligned prisms of one common height are as far
// apart in 3D as their cross-sections in the plane. Any positive height would do.
constexpr double kExtrusionHeight = 1.0;

void requirePositive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string("FclWorld: ") + what +
                                " must be finite and > 0, got " + std::to_string(v));
}

Geometry mesh(const std::vector<double>& vertices, const std::vector<unsigned>& triangles) {
  if (vertices.size() % 3 != 0 || triangles.size() % 3 != 0 || triangles.empty())
    throw std::invalid_argument("FclWorld: a mesh needs 3 values per vertex and per triangle");
  const size_t nv = vertices.size() / 3;
  std::vector<fcl::Vector3d> points(nv);
  for (size_t i = 0; i < nv; ++i) {
    points[i] = fcl::Vector3d(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]);
    if (!points[i].allFinite()) throw std::invalid_argument("FclWorld: non-finite mesh vertex");
  }
  std::vector<fcl::Triangle> tris;
  tris.reserve(triangles.size() / 3);
  for (size_t t = 0; t < triangles.size(); t += 3) {
    for (size_t k = 0; k < 3; ++k)
      if (triangles[t + k] >= nv)
        throw std::invalid_argument("FclWorld: mesh triangle refers to a missing vertex");
    tris.emplace_back(triangles[t], triangles[t + 1], triangles[t + 2]);
  }
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(tris.size()), static_cast<int>(nv));
  model->addSubModel(points, tris);
  model->endModel();
  return model;
}

bool isMesh(const Geometry& g) { return g->getObjectType() == fcl::OT_BVH; }

fcl::Transform3d transform(const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) throw std::invalid_argument("FclWorld: non-finite pose");
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = pose.linear();
  tf.translation() = pose.translation();
  return tf;
}

// The separation of two placed geometries; when they overlap, minus the depth if `exact_depth`
// (FCL's closed-form narrow phase), else 0.
double signedDistance(const Geometry& g1, const fcl::Transform3d& t1, const Geometry& g2,
                      const fcl::Transform3d& t2, bool exact_depth) {
  fcl::CollisionObjectd a(g1, t1);
  fcl::CollisionObjectd b(g2, t2);
  fcl::CollisionRequestd creq(1, true);
  fcl::CollisionResultd cres;
  fcl::collide(&a, &b, creq, cres);
  if (!cres.isCollision()) {
    // FCL's defaults stop GJK at 1e-6 relative, which leaves curved pairs (cylinders,
    // capsules) off by up to 1e-4 m; ask for far tighter convergence. Spheres against anything
    // are solved in closed form either way.
    fcl::DistanceRequestd dreq(false, false, 0.0, 0.0, 1e-12, fcl::GST_LIBCCD);
    fcl::DistanceResultd dres;
    fcl::distance(&a, &b, dreq, dres);
    return dres.min_distance;
  }
  if (!exact_depth || cres.numContacts() == 0) return 0.0;
  return -cres.getContact(0).penetration_depth;
}

bool isSphere(const Geometry& g) { return g->getNodeType() == fcl::GEOM_SPHERE; }

}  // namespace

struct FclWorld::Impl {
  std::vector<Geometry> robot;
  struct Obstacle {
    Geometry geometry;
    fcl::Transform3d pose;
  };
  std::vector<Obstacle> obstacles;

  size_t addRobot(Geometry g) {
    robot.push_back(std::move(g));
    return robot.size() - 1;
  }
  size_t addObstacle(Geometry g, const fcl::Transform3d& pose) {
    if (!pose.matrix().allFinite()) throw std::invalid_argument("FclWorld: non-finite pose");
    obstacles.push_back({std::move(g), pose});
    return obstacles.size() - 1;
  }
};

FclWorld::FclWorld() : impl_(new Impl) {}
FclWorld::~FclWorld() = default;

size_t FclWorld::addRobotSphere(double radius) {
  requirePositive(radius, "sphere radius");
  return impl_->addRobot(std::make_shared<fcl::Sphered>(radius));
}
size_t FclWorld::addRobotBox(const Eigen::Vector3d& size) {
  for (int i = 0; i < 3; ++i) requirePositive(size[i], "box size");
  return impl_->addRobot(std::make_shared<fcl::Boxd>(size));
}
size_t FclWorld::addRobotCylinder(double radius, double length) {
  requirePositive(radius, "cylinder radius");
  requirePositive(length, "cylinder length");
  return impl_->addRobot(std::make_shared<fcl::Cylinderd>(radius, length));
}
size_t FclWorld::addRobotCapsule(double radius, double length) {
  requirePositive(radius, "capsule radius");
  if (!(length >= 0.0) || !std::isfinite(length))
    throw std::invalid_argument("FclWorld: capsule length must be finite and >= 0");
  return impl_->addRobot(std::make_shared<fcl::Capsuled>(radius, length));
}
size_t FclWorld::addRobotMesh(const std::vector<double>& vertices,
                              const std::vector<unsigned>& triangles) {
  return impl_->addRobot(mesh(vertices, triangles));
}
size_t FclWorld::addRobotCircle(double radius) {
  requirePositive(radius, "circle radius");
  return impl_->addRobot(std::make_shared<fcl::Cylinderd>(radius, kExtrusionHeight));
}

size_t FclWorld::addObstacleBox(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size) {
  for (int i = 0; i < 3; ++i) requirePositive(size[i], "box size");
  return impl_->addObstacle(std::make_shared<fcl::Boxd>(size), pose);
}
size_t FclWorld::addObstacleSphere(const Eigen::Vector3d& center, double radius) {
  requirePositive(radius, "sphere radius");
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  pose.translation() = center;
  return impl_->addObstacle(std::make_shared<fcl::Sphered>(radius), pose);
}
size_t FclWorld::addObstacleCylinder(const Eigen::Isometry3d& pose, double radius,
                                     double length) {
  requirePositive(radius, "cylinder radius");
  requirePositive(length, "cylinder length");
  return impl_->addObstacle(std::make_shared<fcl::Cylinderd>(radius, length), pose);
}
size_t FclWorld::addObstacleMesh(const std::vector<double>& vertices,
                                 const std::vector<unsigned>& triangles) {
  return impl_->addObstacle(mesh(vertices, triangles), fcl::Transform3d::Identity());
}
size_t FclWorld::addObstacleRectangle(const Eigen::Vector2d& center, const Eigen::Vector2d& size,
                                      double yaw) {
  requirePositive(size[0], "rectangle size");
  requirePositive(size[1], "rectangle size");
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(center[0], center[1], 0.0);
  return impl_->addObstacle(
      std::make_shared<fcl::Boxd>(size[0], size[1], kExtrusionHeight), pose);
}
size_t FclWorld::addObstacleCircle(const Eigen::Vector2d& center, double radius) {
  requirePositive(radius, "circle radius");
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  pose.translation() = Eigen::Vector3d(center[0], center[1], 0.0);
  return impl_->addObstacle(std::make_shared<fcl::Cylinderd>(radius, kExtrusionHeight), pose);
}

size_t FclWorld::numRobotShapes() const { return impl_->robot.size(); }
size_t FclWorld::numObstacles() const { return impl_->obstacles.size(); }

double FclWorld::distance(size_t shape, const Eigen::Isometry3d& pose, size_t obstacle) const {
  if (shape >= impl_->robot.size())
    throw std::out_of_range("FclWorld: robot shape " + std::to_string(shape) + " of " +
                            std::to_string(impl_->robot.size()));
  if (obstacle >= impl_->obstacles.size())
    throw std::out_of_range("FclWorld: obstacle " + std::to_string(obstacle) + " of " +
                            std::to_string(impl_->obstacles.size()));
  const Geometry& g = impl_->robot[shape];
  const Impl::Obstacle& o = impl_->obstacles[obstacle];
  // FCL's depth is exact for a sphere against a primitive (closed-form narrow phase); for other
  // pairs it comes from MPR/EPA and can be off by a factor of two, and inside meshes it is not
  // defined: report an overlap of unknown depth.
  return signedDistance(g, transform(pose), o.geometry, o.pose, isSphere(g) && !isMesh(o.geometry));
}

double FclWorld::robotDistance(size_t a, const Eigen::Isometry3d& pose_a, size_t b,
                               const Eigen::Isometry3d& pose_b) const {
  for (size_t s : {a, b})
    if (s >= impl_->robot.size())
      throw std::out_of_range("FclWorld: robot shape " + std::to_string(s) + " of " +
                              std::to_string(impl_->robot.size()));
  const Geometry& ga = impl_->robot[a];
  const Geometry& gb = impl_->robot[b];
  // Two spheres (the body spheres of a robot without exact shapes) overlap by a depth FCL
  // computes in closed form; any other pair's depth is an estimate.
  return signedDistance(ga, transform(pose_a), gb, transform(pose_b), isSphere(ga) && isSphere(gb));
}

}  // namespace clamp
