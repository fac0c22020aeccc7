// Every factor's analytic Jacobians against central differences, on robots and fields made here.
#include "check.h"

#include <clamp/gp/LearnedWorkspacePrior.h>
#include <clamp/gp/WorkspaceStatePrior.h>
#include <clamp/kinematics/GaussianPriorWorkspaceOrientation.h>
#include <clamp/kinematics/GaussianPriorWorkspacePose.h>
#include <clamp/kinematics/GaussianPriorWorkspacePosition.h>
#include <clamp/kinematics/WorkspaceAxisPrior.h>
#include <clamp/kinematics/JointLimitFactorVector.h>
#include <clamp/kinematics/VelocityLimitFactorVector.h>
#include <clamp/obstacle/ObstacleSDFFactor.h>
#include <clamp/obstacle/ObstacleSDFFactorGP.h>

#include <cmath>
#include <memory>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Vector;

namespace {
std::shared_ptr<const RobotModel> planarArm() {
  Vector a(3), zero = Vector::Zero(3);
  a << 0.5, 0.5, 0.5;
  std::vector<BodySphere> spheres;
  for (size_t link = 0; link < 3; ++link)
    for (double x : {-0.4, -0.2, 0.0}) spheres.push_back({link, Eigen::Vector3d(x, 0, 0), 0.05});
  return std::make_shared<const RobotModel>(
      RobotModel::fromDH(a, zero, zero, zero, Eigen::Isometry3d::Identity(), spheres, 2));
}

std::shared_ptr<const RobotModel> spatialArm() {
  Vector a(3), alpha(3), d(3), theta = Vector::Zero(3);
  a << 0.1, 0.4, 0.3;
  alpha << M_PI / 2, 0.0, -M_PI / 2;
  d << 0.3, 0.0, 0.05;
  std::vector<BodySphere> spheres = {{0, Eigen::Vector3d(0, 0, 0), 0.05},
                                     {1, Eigen::Vector3d(-0.2, 0, 0), 0.05},
                                     {2, Eigen::Vector3d(0, 0, 0), 0.04}};
  return std::make_shared<const RobotModel>(
      RobotModel::fromDH(a, alpha, d, theta, Eigen::Isometry3d::Identity(), spheres, 3));
}

// A smooth field: distance to a ball of radius 0.3 at c, sampled on a grid.
std::shared_ptr<const SignedDistanceField> ballField3(const Eigen::Vector3d& c) {
  const size_t n = 61;
  const double cell = 0.05;
  std::vector<double> data(n * n * n);
  for (size_t k = 0; k < n; ++k)
    for (size_t j = 0; j < n; ++j)
      for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d p(-1.5 + i * cell, -1.5 + j * cell, -1.5 + k * cell);
        data[i + n * (j + n * k)] = (p - c).norm() - 0.3;
      }
  return std::make_shared<const SignedDistanceField>(gtsam::Point3(-1.5, -1.5, -1.5), cell, n, n, n, data);
}

std::shared_ptr<const PlanarSDF> ballField2(const Eigen::Vector2d& c) {
  const size_t n = 81;
  const double cell = 0.05;
  std::vector<double> data(n * n);
  for (size_t j = 0; j < n; ++j)
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d p(-2.0 + i * cell, -2.0 + j * cell);
      data[i + n * j] = (p - c).norm() - 0.3;
    }
  return std::make_shared<const PlanarSDF>(gtsam::Point2(-2.0, -2.0), cell, n, n, data);
}

template <class F>
void checkUnary(const F& factor, const Vector& x, double tol) {
  Matrix H;
  factor.evaluateError(x, H);
  const Matrix N = clamp_test::centralDifference([&](const Vector& v) { return factor.evaluateError(v); }, x, 1e-6);
  CHECK_NEAR(H, N, tol);
}

template <class F>
void checkFourWay(const F& f, const Vector& q1, const Vector& v1, const Vector& q2, const Vector& v2, double tol) {
  Matrix H1, H2, H3, H4;
  f.evaluateError(q1, v1, q2, v2, H1, H2, H3, H4);
  CHECK_NEAR(H1, clamp_test::centralDifference([&](const Vector& x) { return f.evaluateError(x, v1, q2, v2); }, q1), tol);
  CHECK_NEAR(H2, clamp_test::centralDifference([&](const Vector& x) { return f.evaluateError(q1, x, q2, v2); }, v1), tol);
  CHECK_NEAR(H3, clamp_test::centralDifference([&](const Vector& x) { return f.evaluateError(q1, v1, x, v2); }, q2), tol);
  CHECK_NEAR(H4, clamp_test::centralDifference([&](const Vector& x) { return f.evaluateError(q1, v1, q2, x); }, v2), tol);
}
}  // namespace

int main() {
  const auto planar = planarArm();
  const auto spatial = spatialArm();
  Vector q(3), qd(3), q2(3), qd2(3);
  q << 0.4, -0.9, 1.2;
  qd << 0.3, -0.5, 0.8;
  q2 << 0.5, -0.7, 1.0;
  qd2 << -0.2, 0.4, 0.1;

  // Obstacle factors: put the obstacle where some spheres are inside or within ε of it.
  {
    const auto field = ballField2(Eigen::Vector2d(0.6, 0.4));
    const ObstaclePlanarSDFFactor f(0, planar, field, 0.1, 0.2);
    const Vector e = f.evaluateError(q);
    CHECK(e.maxCoeff() > 0.0);  // the configuration touches the obstacle
    checkUnary(f, q, 1e-6);
    const Matrix Qc = Matrix::Identity(3, 3);
    const ObstaclePlanarSDFFactorGP g(0, 1, 2, 3, planar, field, 0.1, 0.2, Qc, 0.1, 0.04);
    checkFourWay(g, q, qd, q2, qd2, 1e-6);
    // Far from the obstacle the cost vanishes; outside the grid GPMP2 assumes free space.
    const ObstaclePlanarSDFFactor far(0, planar, ballField2(Eigen::Vector2d(-1.5, -1.5)), 0.1, 0.2);
    CHECK(far.evaluateError(q).isZero());
  }
  {
    const auto field = ballField3(Eigen::Vector3d(0.35, 0.2, 0.45));
    const ObstacleSDFFactor f(0, spatial, field, 0.1, 0.2);
    CHECK(f.evaluateError(q).maxCoeff() > 0.0);
    checkUnary(f, q, 1e-6);
    const ObstacleSDFFactorGP g(0, 1, 2, 3, spatial, field, 0.1, 0.2, Matrix::Identity(3, 3), 0.2, 0.05);
    checkFourWay(g, q, qd, q2, qd2, 1e-6);
    // The interpolated factor at τ → Δt equals the plain factor at the second state.
    const ObstacleSDFFactorGP end(0, 1, 2, 3, spatial, field, 0.1, 0.2, Matrix::Identity(3, 3), 0.2, 0.2);
    CHECK_NEAR(end.evaluateError(q, qd, q2, qd2), f.evaluateError(q2), 1e-9);
  }

  // Workspace-space factors on both arms.
  for (const auto& robot : {planar, spatial}) {
    const Eigen::Index d = 2 * static_cast<Eigen::Index>(robot->workspaceDim());
    Matrix Phi = Matrix::Identity(d, d);
    Phi.topRightCorner(d / 2, d / 2) = 0.1 * Matrix::Identity(d / 2, d / 2);
    Phi(0, 1) = 0.05;
    Vector u = Vector::LinSpaced(d, -0.02, 0.03);
    Matrix A = Matrix::Random(d, d);
    const Matrix Q = A * A.transpose() * 1e-3 + 1e-4 * Matrix::Identity(d, d);
    const LearnedWorkspacePrior prior(0, 1, 2, 3, robot, Phi, u, Q);
    checkFourWay(prior, q, qd, q2, qd2, 1e-6);
    const Vector C1 = robot->workspaceState(q, qd), C2 = robot->workspaceState(q2, qd2);
    CHECK_NEAR(prior.evaluateError(q, qd, q2, qd2), Phi * C1 + u - C2, 1e-12);

    const WorkspaceStatePrior start(0, 1, robot, C1, Q);
    CHECK(start.evaluateError(q, qd).isZero(1e-12));
    Matrix H1, H2;
    start.evaluateError(q2, qd2, H1, H2);
    CHECK_NEAR(H1, clamp_test::centralDifference([&](const Vector& x) { return start.evaluateError(x, qd2); }, q2), 1e-6);
    CHECK_NEAR(H2, clamp_test::centralDifference([&](const Vector& x) { return start.evaluateError(q2, x); }, qd2), 1e-6);

    const Vector target = robot->endEffectorPosition(q2);
    const GaussianPriorWorkspacePosition goal(
        0, robot, target, gtsam::noiseModel::Isotropic::Sigma(robot->workspaceDim(), 1e-3));
    CHECK(goal.evaluateError(q2).isZero(1e-12));
    checkUnary(goal, q, 1e-6);
  }

  // Tool-frame factors on the spatial arm with a turned tool frame: zero at their own target,
  // analytic Jacobians against central differences at large errors.
  {
    const auto& s = *spatial;
    const auto turned = std::make_shared<const RobotModel>(
        Eigen::Isometry3d(gtsam::Pose3(gtsam::Rot3::RzRyRx(0.2, -0.4, 0.1), gtsam::Point3(0.1, 0, 0.2)).matrix()),
        s.joints(), s.spheres(), 2, Eigen::Vector3d(0.05, 0.02, 0.1), 3,
        Eigen::Quaterniond(Eigen::AngleAxisd(1.3, Eigen::Vector3d(0.3, -0.5, 0.8).normalized())));
    // The tool pose's tangent Jacobian: T(q + h e_i) ≈ T(q) Exp(h J_i).
    Matrix J;
    const gtsam::Pose3 T = turned->toolPose(q, &J);
    const Matrix numeric = clamp_test::centralDifference(
        [&](const Vector& x) { return Vector(gtsam::Pose3::Logmap(T.between(turned->toolPose(x)))); }, q);
    CHECK_NEAR(J, numeric, 1e-7);

    const GaussianPriorWorkspaceOrientation level(0, turned, T.rotation(),
                                                  gtsam::noiseModel::Isotropic::Sigma(3, 0.01));
    CHECK(level.evaluateError(q).isZero(1e-12));
    checkUnary(level, q2, 1e-6);
    const GaussianPriorWorkspaceOrientation far(0, turned, gtsam::Rot3::RzRyRx(2.0, -1.0, 0.5),
                                                gtsam::noiseModel::Isotropic::Sigma(3, 0.01));
    checkUnary(far, q, 1e-6);

    const GaussianPriorWorkspacePose pose(0, turned, T, gtsam::noiseModel::Isotropic::Sigma(6, 0.01));
    CHECK(pose.evaluateError(q).isZero(1e-12));
    checkUnary(pose, q2, 1e-6);
    const GaussianPriorWorkspacePose farPose(
        0, turned, gtsam::Pose3(gtsam::Rot3::RzRyRx(-1.5, 0.7, 2.2), gtsam::Point3(0.4, -0.3, 0.9)),
        gtsam::noiseModel::Isotropic::Sigma(6, 0.01));
    checkUnary(farPose, q, 1e-6);

    const Eigen::Vector3d a = Eigen::Vector3d(0.2, -0.3, 0.9).normalized();
    const WorkspaceAxisPrior upright(0, turned, a, T.rotation().matrix() * a,
                                     gtsam::noiseModel::Isotropic::Sigma(3, 0.01));
    CHECK(upright.evaluateError(q).isZero(1e-12));
    checkUnary(upright, q2, 1e-6);
    CHECK(clamp_test::throwsWith([&] { WorkspaceAxisPrior(0, turned, 2 * a, a, gtsam::noiseModel::Isotropic::Sigma(3, 0.01)); }, "unit vectors"));
    CHECK(clamp_test::throwsWith([&] { GaussianPriorWorkspaceOrientation(0, planar, gtsam::Rot3(), gtsam::noiseModel::Isotropic::Sigma(3, 0.01)); }, "spatial robot"));
  }

  // Limit factors: the hinge and its Jacobian, away from the kinks.
  {
    Vector down(3), up(3), thresh = Vector::Constant(3, 0.1);
    down << -1.0, -1.0, -1.0;
    up << 1.0, 1.0, 1.0;
    const JointLimitFactorVector limits(0, gtsam::noiseModel::Isotropic::Sigma(3, 0.01), down, up, thresh);
    Vector x(3), expected(3);
    x << -1.5, 0.2, 0.95;
    expected << 0.6, 0.0, 0.05;
    CHECK_NEAR(limits.evaluateError(x), expected, 1e-12);
    checkUnary(limits, x, 1e-8);
    const VelocityLimitFactorVector vlimits(0, gtsam::noiseModel::Isotropic::Sigma(3, 0.01), up, thresh);
    CHECK_NEAR(vlimits.evaluateError(x), expected, 1e-12);
    CHECK(clamp_test::throwsWith([&] { VelocityLimitFactorVector(0, gtsam::noiseModel::Isotropic::Sigma(3, 0.01), -up, thresh); }, "must be > 0"));
  }

  // Construction errors are exceptions with messages.
  CHECK(clamp_test::throwsWith([&] { LearnedWorkspacePrior(0, 1, 2, 3, planar, Matrix::Identity(6, 6), Vector::Zero(6), Matrix::Identity(6, 6)); }, "workspace state"));
  CHECK(clamp_test::throwsWith([&] { ObstacleSDFFactor(0, spatial, nullptr, 0.1, 0.2); }, "no field"));

  return clamp_test::finish("testFactors");
}
