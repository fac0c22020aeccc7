// SelfCollisionArm: GPMP2's reference values, its two constructions agreeing, the hinge's edges,
// and the Jacobian against central differences.
#include "check.h"

#include <clamp/obstacle/SelfCollisionArm.h>

#include <cmath>
#include <memory>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Vector;

namespace {
// GPMP2's testSelfCollision arm: three unit links in the plane, four spheres of radius 0.1.
std::shared_ptr<const RobotModel> gpmp2Arm() {
  const Vector a = Vector::Ones(3), zero = Vector::Zero(3);
  std::vector<BodySphere> spheres = {{0, Eigen::Vector3d(-0.5, 0, 0), 0.1},
                                     {1, Eigen::Vector3d(-0.5, 0, 0), 0.1},
                                     {1, Eigen::Vector3d(0, 0, 0), 0.1},
                                     {2, Eigen::Vector3d(0, 0, 0), 0.1}};
  return std::make_shared<const RobotModel>(
      RobotModel::fromDH(a, zero, zero, zero, Eigen::Isometry3d::Identity(), spheres, 3));
}

// A spatial arm folded back on itself, so spheres of links 0 and 3 come close.
std::shared_ptr<const RobotModel> spatialArm() {
  Vector a(4), alpha(4), d(4), theta = Vector::Zero(4);
  a << 0.1, 0.4, 0.3, 0.2;
  alpha << M_PI / 2, 0.0, -M_PI / 2, 0.3;
  d << 0.3, 0.0, 0.05, 0.1;
  std::vector<BodySphere> spheres = {{0, Eigen::Vector3d(0, 0, 0), 0.08},
                                     {1, Eigen::Vector3d(-0.2, 0, 0), 0.06},
                                     {2, Eigen::Vector3d(-0.1, 0.02, 0), 0.07},
                                     {3, Eigen::Vector3d(-0.1, 0, 0.03), 0.05}};
  return std::make_shared<const RobotModel>(
      RobotModel::fromDH(a, alpha, d, theta, Eigen::Isometry3d::Identity(), spheres, 3));
}

void checkJacobian(const SelfCollisionArm& factor, const Vector& q, double tol) {
  Matrix H;
  factor.evaluateError(q, H);
  const Matrix N = clamp_test::centralDifference(
      [&](const Vector& v) { return factor.evaluateError(v); }, q, 1e-6);
  CHECK_NEAR(H, N, tol);
}
}  // namespace

int main() {
  // GPMP2's test: data rows (sphere A, sphere B, ε, σ), q = (0, π/2, 0).
  {
    Matrix data(2, 4);
    data << 0, 1, 2.0, 0.1,
            2, 3, 5.0, 0.1;
    const SelfCollisionArm factor(0, gpmp2Arm(), data);
    const Vector q = (Vector(3) << 0.0, M_PI / 2.0, 0.0).finished();
    const Vector expected = (Vector(2) << 1.4928932188134527, 4.2).finished();
    CHECK_NEAR(factor.evaluateError(q), expected, 1e-9);
    checkJacobian(factor, q, 1e-6);
  }

  // One ε and an isotropic σ are GPMP2's rows with equal ε and σ.
  {
    const auto robot = spatialArm();
    const std::vector<std::pair<size_t, size_t>> pairs = {{0, 2}, {0, 3}, {1, 3}};
    const SelfCollisionArm listed(0, robot, pairs, 0.3, 0.05);
    Matrix data(3, 4);
    data << 0, 2, 0.3, 0.05,
            0, 3, 0.3, 0.05,
            1, 3, 0.3, 0.05;
    const SelfCollisionArm rows(0, robot, data);
    for (const Vector& q : {Vector((Vector(4) << 0.3, -1.9, 2.4, 0.7).finished()),
                            Vector((Vector(4) << -0.8, 2.2, -2.6, -1.1).finished()),
                            Vector((Vector(4) << 0.0, 0.0, 0.0, 0.0).finished())}) {
      const Vector e = listed.evaluateError(q);
      CHECK_NEAR(e, rows.evaluateError(q), 0.0);
      CHECK_NEAR(listed.noiseModel()->whiten(e), rows.noiseModel()->whiten(e), 1e-12);
      CHECK((e.array() >= 0.0).all());
      checkJacobian(listed, q, 1e-6);
    }
    // The folded configuration puts some pair in contact, so the Jacobian check saw a row.
    const Vector folded = (Vector(4) << 0.3, -1.9, 2.4, 0.7).finished();
    CHECK(listed.evaluateError(folded).maxCoeff() > 0.0);
  }

  // The hinge: 0 beyond eps with a zero Jacobian, eps − d inside, no direction at d = 0.
  {
    gtsam::Matrix13 Ha, Hb;
    const gtsam::Vector3 a(0.0, 0.0, 0.0), far(1.0, 0.0, 0.0), near(0.0, 0.3, 0.4);
    CHECK(hingeLossSelfCollisionCost(a, far, 0.5, &Ha, &Hb) == 0.0);
    CHECK(Ha.isZero() && Hb.isZero());
    CHECK(std::abs(hingeLossSelfCollisionCost(a, near, 0.6, &Ha, &Hb) - 0.1) < 1e-15);
    CHECK_NEAR(Ha, (gtsam::Matrix13() << 0.0, 0.6, 0.8).finished(), 1e-15);
    CHECK_NEAR(Hb, -Ha, 0.0);
    CHECK(hingeLossSelfCollisionCost(a, a, 0.2, &Ha, &Hb) == 0.2);
    CHECK(Ha.isZero() && Hb.isZero());
    // On the edge (d = eps) the pair counts as touching, as GPMP2's `dist > eps` test has it.
    CHECK(hingeLossSelfCollisionCost(a, near, 0.5, &Ha, &Hb) == 0.0);
    CHECK(!Ha.isZero());
  }

  // Bad input is an exception with a message.
  {
    const auto robot = gpmp2Arm();
    CHECK(clamp_test::throwsWith([&] { SelfCollisionArm(0, robot, {{0, 4}}, 0.1, 0.1); }, "two different spheres"));
    CHECK(clamp_test::throwsWith([&] { SelfCollisionArm(0, robot, {{1, 1}}, 0.1, 0.1); }, "two different spheres"));
    CHECK(clamp_test::throwsWith([&] { SelfCollisionArm(0, robot, {}, 0.1, 0.1); }, "no sphere pairs"));
    CHECK(clamp_test::throwsWith([&] { SelfCollisionArm(0, robot, {{0, 2}}, 0.1, 0.0); }, "must be finite and > 0"));
    CHECK(clamp_test::throwsWith([&] { SelfCollisionArm(0, robot, {{0, 2}}, NAN, 0.1); }, "must be finite"));
    CHECK(clamp_test::throwsWith([&] { SelfCollisionArm(0, nullptr, {{0, 2}}, 0.1, 0.1); }, "no robot"));
    CHECK(clamp_test::throwsWith([&] { SelfCollisionArm(0, robot, Matrix::Ones(1, 3)); }, "4 columns"));
    CHECK(clamp_test::throwsWith([&] { SelfCollisionArm(0, robot, (Matrix(1, 4) << 0.5, 2, 0.1, 0.1).finished()); }, "non-negative integer"));
  }

  return clamp_test::finish("testSelfCollisionArm");
}
