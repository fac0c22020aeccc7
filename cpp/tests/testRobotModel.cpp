#include "check.h"

#include <clamp/kinematics/RobotModel.h>

#include <cmath>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Vector;

namespace {
// GPMP2's WAMArm DH rows.
RobotModel wam() {
  Vector a(7), alpha(7), d(7), theta(7);
  const double h = M_PI / 2;
  a << 0, 0, 0.045, -0.045, 0, 0, 0;
  alpha << -h, h, -h, h, -h, h, 0;
  d << 0, 0, 0.55, 0, 0.3, 0, 0.06;
  theta.setZero();
  std::vector<BodySphere> spheres = {{2, Eigen::Vector3d(0, 0, -0.2), 0.06},
                                     {6, Eigen::Vector3d(0, 0.02, 0.1), 0.04}};
  return RobotModel::fromDH(a, alpha, d, theta, Eigen::Isometry3d::Identity(), spheres);
}
}  // namespace

int main() {
  const RobotModel robot = wam();
  Vector q(7), qd(7);
  q << -0.8, -1.70, 1.64, 1.29, 1.1, -0.106, 2.2;
  qd << 0.3, -0.2, 0.5, 0.1, -0.4, 0.7, -0.1;

  // At q = 0 the chain stacks its 0.55 m and 0.3 m links and 0.06 m flange on z.
  CHECK_NEAR(robot.endEffectorPosition(Vector::Zero(7)), Eigen::Vector3d(0, 0, 0.91), 1e-12);

  // Workspace state Jacobians against central differences.
  Matrix H_q, H_qd;
  const Vector C = robot.workspaceState(q, qd, &H_q, &H_qd);
  CHECK(C.size() == 6);
  const Matrix N_q = clamp_test::centralDifference(
      [&](const Vector& x) { return robot.workspaceState(x, qd); }, q);
  const Matrix N_qd = clamp_test::centralDifference(
      [&](const Vector& x) { return robot.workspaceState(q, x); }, qd);
  CHECK_NEAR(H_q, N_q, 1e-7);
  CHECK_NEAR(H_qd, N_qd, 1e-7);

  // ṗ is the time derivative of p along q + t q̇.
  const double h = 1e-6;
  const Vector pd = (robot.endEffectorPosition(q + h * qd) - robot.endEffectorPosition(q - h * qd)) / (2 * h);
  CHECK_NEAR(C.tail(3), pd, 1e-7);

  // Sphere-centre Jacobians against central differences.
  std::vector<Matrix> J;
  robot.sphereCenters(q, &J);
  for (size_t s = 0; s < robot.nrSpheres(); ++s) {
    const Matrix N = clamp_test::centralDifference(
        [&](const Vector& x) { return Vector(robot.sphereCenters(x).col(static_cast<Eigen::Index>(s))); }, q);
    CHECK_NEAR(J[s], N, 1e-7);
  }

  // A point robot: prismatic joints along x and y, C = [q; q̇].
  std::vector<JointSpec> joints(2);
  joints[0].type = joints[1].type = JointSpec::Type::Prismatic;
  joints[0].axis = Eigen::Vector3d::UnitX();
  joints[1].axis = Eigen::Vector3d::UnitY();
  const RobotModel point(Eigen::Isometry3d::Identity(), joints, {}, 1, Eigen::Vector3d::Zero(), 2);
  Vector q2(2), qd2(2), expected(4);
  q2 << 0.3, -0.4;
  qd2 << 1.0, 2.0;
  expected << 0.3, -0.4, 1.0, 2.0;
  CHECK_NEAR(point.workspaceState(q2, qd2), expected, 1e-15);

  // Bad input is refused with a message.
  CHECK(clamp_test::throwsWith([&] { robot.workspaceState(Vector::Zero(3), qd); },
                               "configuration has 3 values"));
  CHECK(clamp_test::throwsWith(
      [&] { RobotModel(Eigen::Isometry3d::Identity(), joints, {}, 5, Eigen::Vector3d::Zero(), 2); },
      "end effector"));

  return clamp_test::finish("testRobotModel");
}
