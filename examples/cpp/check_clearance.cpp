// The exact pre-execution check from C++ alone: a planar two-link arm's body spheres against a
// box, with clamp's FCL world. The arm sweeps its first joint; the program prints the closest
// approach and fails unless it matches the distance worked out by hand.
#include <clamp/collision/FclWorld.h>

#include <cmath>
#include <cstdio>

int main() {
  clamp::FclWorld world;
  // Two spheres of 0.05 m on the arm: at the elbow (0.5 m out) and at the tip (1.0 m out).
  const size_t elbow = world.addRobotSphere(0.05);
  const size_t tip = world.addRobotSphere(0.05);
  // A box whose near face is the plane x = 1.2, beside the tip's circle.
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
  box.translation() = Eigen::Vector3d(1.3, 0.0, 0.0);
  const size_t obstacle = world.addObstacleBox(box, Eigen::Vector3d(0.2, 0.4, 0.4));

  double closest = INFINITY, at = 0.0;
  for (int i = 0; i <= 100; ++i) {
    const double q = -0.5 + i * 0.01;  // first joint from -0.5 to 0.5 rad, second straight
    for (size_t s : {elbow, tip}) {
      const double reach = (s == elbow) ? 0.5 : 1.0;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = Eigen::Vector3d(reach * std::cos(q), reach * std::sin(q), 0.0);
      const double d = world.distance(s, pose, obstacle);
      if (d < closest) closest = d, at = q;
    }
  }
  // Straight ahead (q = 0) the tip sphere's surface is at x = 1.05: 0.15 m from the face.
  std::printf("closest approach %.6f m at q1 = %.2f rad\n", closest, at);
  return std::abs(closest - 0.15) < 1e-9 && std::abs(at) < 1e-12 ? 0 : 1;
}
