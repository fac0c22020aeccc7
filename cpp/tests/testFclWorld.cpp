// FclWorld: exact sphere distances and depths against worked-out answers, the sign contract
// (0 for an overlap of unknown depth), planar extrusions, and bad input.
#include "check.h"

#include <clamp/collision/FclWorld.h>

#include <cmath>
#include <vector>

using clamp::FclWorld;

namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, z);
  return pose;
}

bool near(double a, double b, double tol) { return std::abs(a - b) <= tol; }

}  // namespace

int main() {
  FclWorld world;
  const size_t ball = world.addRobotSphere(0.1);
  const size_t rod = world.addRobotCapsule(0.05, 0.4);
  // A unit cube turned 90° about z (so the turn must not matter) at x = 2.
  Eigen::Isometry3d cube = at(2.0, 0.0, 0.0);
  cube.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const size_t box = world.addObstacleBox(cube, Eigen::Vector3d(1.0, 1.0, 1.0));
  const size_t sphere = world.addObstacleSphere(Eigen::Vector3d(0.0, 3.0, 0.0), 0.5);
  // A tetrahedron mesh with a vertex at the origin, spanning the positive octant to 0.3.
  const std::vector<double> v = {0, 0, 0, 0.3, 0, 0, 0, 0.3, 0, 0, 0, 0.3};
  const std::vector<unsigned> t = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  const size_t mesh = world.addObstacleMesh(v, t);
  CHECK(world.numRobotShapes() == 2 && world.numObstacles() == 3);

  // Separations: the ball's surface to the cube's face at x = 1.5, to the sphere's surface.
  CHECK(near(world.distance(ball, at(1.0, 0.0, 0.0), box), 0.4, 1e-12));
  CHECK(near(world.distance(ball, at(0.0, 2.0, 0.0), sphere), 0.4, 1e-12));
  // Against the mesh: the closest point of the tetrahedron to (−1, −1, −1) is its vertex 0.
  CHECK(near(world.distance(ball, at(-1.0, -1.0, -1.0), mesh), std::sqrt(3.0) - 0.1, 1e-9));
  // A capsule along z at x = 1.0: its surface is 0.45 from the face.
  CHECK(near(world.distance(rod, at(1.0, 0.0, 0.0), box), 0.45, 1e-6));

  // Overlaps: a ball 0.05 into the cube has depth 0.15 (radius 0.1 plus 0.05 past the face);
  // inside the mesh or for a capsule the depth is unknown: 0.
  CHECK(near(world.distance(ball, at(1.55, 0.0, 0.0), box), -0.15, 1e-9));
  CHECK(world.distance(ball, at(0.05, 0.05, 0.05), mesh) == 0.0);
  CHECK(world.distance(rod, at(1.5, 0.0, 0.0), box) == 0.0);

  // Self-collision: robot shapes against each other. Two balls 0.15 apart overlap by 0.05,
  // exactly; a ball and the capsule apart are separated, overlapping they report 0.
  CHECK(near(world.robotDistance(ball, at(0.0, 0.0, 0.0), ball, at(0.15, 0.0, 0.0)), -0.05, 1e-12));
  CHECK(near(world.robotDistance(ball, at(0.0, 0.0, 0.0), ball, at(0.0, 0.5, 0.0)), 0.3, 1e-12));
  CHECK(near(world.robotDistance(rod, at(1.0, 0.0, 0.0), ball, at(0.0, 0.0, 0.0)), 0.85, 1e-6));
  CHECK(world.robotDistance(rod, at(0.1, 0.0, 0.0), ball, at(0.0, 0.0, 0.0)) == 0.0);
  CHECK(clamp_test::throwsWith([&] { world.robotDistance(ball, at(0, 0, 0), 5, at(0, 0, 0)); },
                               "robot shape 5"));

  // Planar: circles against a rectangle turned by 30° and a circle, as 2D distances.
  FclWorld planar;
  const size_t disc = planar.addRobotCircle(0.1);
  const size_t rect =
      planar.addObstacleRectangle(Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.4, 2.0), M_PI / 6);
  const size_t circle = planar.addObstacleCircle(Eigen::Vector2d(-1.0, 0.0), 0.3);
  CHECK(near(planar.distance(disc, at(0.0, 0.0, 0.0), circle), 0.6, 1e-6));
  // The rectangle's near face, turned by 30°, is 1·cos30° − 0.2 from the origin along its normal.
  CHECK(near(planar.distance(disc, at(0.0, 0.0, 0.0), rect), std::cos(M_PI / 6) - 0.2 - 0.1, 1e-6));

  // Bad input is an exception, never a crash.
  CHECK(clamp_test::throwsWith([&] { world.addRobotSphere(-1.0); }, "radius"));
  CHECK(clamp_test::throwsWith([&] { world.addRobotBox(Eigen::Vector3d(1, 0, 1)); }, "box size"));
  CHECK(clamp_test::throwsWith([&] { world.addObstacleMesh({0, 0, 0}, {0, 1, 2}); },
                               "missing vertex"));
  CHECK(clamp_test::throwsWith([&] { world.distance(7, at(0, 0, 0), box); }, "robot shape 7"));
  CHECK(clamp_test::throwsWith([&] { world.distance(ball, at(0, 0, 0), 9); }, "obstacle 9"));
  CHECK(clamp_test::throwsWith([&] { world.distance(ball, at(NAN, 0, 0), box); }, "non-finite"));

  return clamp_test::finish("testFclWorld");
}
