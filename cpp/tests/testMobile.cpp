// Mobile robots: Pose2Vector's Lie-group traits, the Lie GP prior and interpolator, the vehicle,
// joint-limit and obstacle factors on Pose2 / Pose2Vector, the planar-base check, the trajectory
// initialisers, a free-space mobile-base solve against its closed form, and the workspace and
// self-collision factors put on a mobile robot's keys (MobileAdapter.h).
#include "check.h"

#include <clamp/dynamics/VehicleDynamicsFactorPose2.h>
#include <clamp/dynamics/VehicleDynamicsFactorPose2Vector.h>
#include <clamp/dynamics/VehicleDynamicsFactorVector.h>
#include <clamp/geometry/Pose2Vector.h>
#include <clamp/gp/GaussianProcessInterpolatorLie.h>
#include <clamp/gp/GaussianProcessPriorLie.h>
#include <clamp/kinematics/JointLimitFactorPose2Vector.h>
#include <clamp/kinematics/MobileAdapter.h>
#include <clamp/kinematics/MobileBase.h>
#include <clamp/obstacle/ObstacleSDFFactorMobile.h>
#include <clamp/planner/TrajUtils.h>

#include <gtsam/base/numericalDerivative.h>
#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/PriorFactor.h>
#include <gtsam/slam/BetweenFactor.h>

#include <cmath>
#include <functional>
#include <memory>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Pose2;
using gtsam::Symbol;
using gtsam::Vector;

namespace {

constexpr double kTol = 1e-6;

// The arm on the mobile arm has 2 joints, so a Pose2Vector has dimension 5.
constexpr int kArm = 2;
constexpr int kDim = 3 + kArm;

/// GTSAM's central-difference Jacobian of f at x, N = x's dimension (fixed here for GTSAM).
template <int N, class Y, class X>
Matrix numeric(const std::function<Y(const X&)>& f, const X& x) {
  return gtsam::numericalDerivative11<Y, X, N>(f, x, 1e-5);
}

Vector vec(std::initializer_list<double> v) {
  Vector out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

/// The headings every Jacobian is checked at: near 0, near ±π, and generic.
const double kHeadings[] = {1e-4, M_PI - 1e-3, -M_PI + 1e-3, 0.7, -2.1};

Pose2Vector sampleArmPose(double theta, double shift) {
  return Pose2Vector(Pose2(0.3 + shift, -0.2 + 0.5 * shift, theta), vec({0.4 - shift, -0.6}));
}

JointSpec joint(JointSpec::Type type, const Eigen::Vector3d& axis,
                const Eigen::Isometry3d& origin = Eigen::Isometry3d::Identity(),
                const Eigen::Isometry3d& post = Eigen::Isometry3d::Identity()) {
  JointSpec j;
  j.type = type;
  j.axis = axis;
  j.origin = origin;
  j.post = post;
  return j;
}

std::vector<JointSpec> baseJoints() {
  return {joint(JointSpec::Type::Prismatic, Eigen::Vector3d::UnitX()),
          joint(JointSpec::Type::Prismatic, Eigen::Vector3d::UnitY()),
          joint(JointSpec::Type::Revolute, Eigen::Vector3d::UnitZ())};
}

/// A round base (spheres on link 2, off its centre so the heading matters) carrying a two-link
/// arm whose first joint sits at base_T_arm = Tx(0.1)·Tz(0.2); `spatial` tilts the second
/// arm joint about y so its links leave the plane.
std::shared_ptr<const RobotModel> mobileArm(bool spatial, size_t workspace_dim) {
  std::vector<JointSpec> joints = baseJoints();
  Eigen::Isometry3d base_T_arm = Eigen::Isometry3d::Identity();
  base_T_arm.translate(Eigen::Vector3d(0.1, 0.0, 0.2));
  Eigen::Isometry3d link = Eigen::Isometry3d::Identity();
  link.translate(Eigen::Vector3d(0.4, 0.0, 0.0));
  joints.push_back(joint(JointSpec::Type::Revolute, Eigen::Vector3d::UnitZ(), base_T_arm, link));
  joints.push_back(joint(JointSpec::Type::Revolute,
                         spatial ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ(),
                         Eigen::Isometry3d::Identity(), link));
  std::vector<BodySphere> spheres = {{2, Eigen::Vector3d(0.15, 0.05, 0.0), 0.2},
                                     {2, Eigen::Vector3d(-0.1, -0.1, 0.0), 0.2},
                                     {3, Eigen::Vector3d(-0.2, 0.0, 0.0), 0.05},
                                     {3, Eigen::Vector3d(0.0, 0.0, 0.0), 0.05},
                                     {4, Eigen::Vector3d(-0.2, 0.0, 0.0), 0.05},
                                     {4, Eigen::Vector3d(0.0, 0.0, 0.0), 0.05}};
  return std::make_shared<const RobotModel>(Eigen::Isometry3d::Identity(), joints, spheres, 4,
                                            Eigen::Vector3d::Zero(), workspace_dim);
}

std::shared_ptr<const RobotModel> mobileBase() {
  std::vector<BodySphere> spheres = {{2, Eigen::Vector3d(0.2, 0.0, 0.0), 0.15},
                                     {2, Eigen::Vector3d(0.0, 0.1, 0.0), 0.15},
                                     {2, Eigen::Vector3d(-0.2, 0.0, 0.0), 0.15}};
  return std::make_shared<const RobotModel>(Eigen::Isometry3d::Identity(), baseJoints(), spheres,
                                            2, Eigen::Vector3d::Zero(), 2);
}

// Smooth fields: the distance to a large ball (disc) at c, sampled on a grid, so every sphere of
// the robots above sits inside the safety margin and all errors are active.
std::shared_ptr<const SignedDistanceField> ballField3(const Eigen::Vector3d& c) {
  const size_t n = 41;
  const double cell = 0.1;
  std::vector<double> data(n * n * n);
  for (size_t k = 0; k < n; ++k)
    for (size_t j = 0; j < n; ++j)
      for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d p(-2.0 + i * cell, -2.0 + j * cell, -2.0 + k * cell);
        data[i + n * (j + n * k)] = (p - c).norm() - 0.3;
      }
  return std::make_shared<const SignedDistanceField>(gtsam::Point3(-2.0, -2.0, -2.0), cell, n, n,
                                                     n, data);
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

// --- Pose2Vector -----------------------------------------------------------------------------

void pose2VectorTraits() {
  using T = gtsam::traits<Pose2Vector>;
  for (double th : kHeadings) {
    const Pose2Vector a = sampleArmPose(th, 0.0), b = sampleArmPose(-0.5 * th + 0.3, 0.2);
    CHECK(T::GetDimension(a) == kDim);

    // Retract / Local round trip, both ways.
    const Vector d = vec({0.05, -0.03, 0.2, 0.1, -0.07});
    CHECK_NEAR(T::Local(a, T::Retract(a, d)), d, 1e-12);
    CHECK(T::Equals(T::Retract(a, T::Local(a, b)), b, 1e-12));
    // The chart is GTSAM's Pose2 chart on the pose, addition on the configuration.
    const Pose2Vector r = T::Retract(a, d);
    CHECK(r.pose().equals(a.pose().retract(d.head<3>()), 1e-12));
    CHECK_NEAR(r.configuration(), Vector(a.configuration() + d.tail(kArm)), 1e-15);

    Matrix H1, H2;
    T::Compose(a, b, H1, H2);
    CHECK_NEAR(H1, numeric<kDim>(std::function<Pose2Vector(const Pose2Vector&)>(
                                     [&](const Pose2Vector& x) { return T::Compose(x, b); }),
                                 a),
               kTol);
    CHECK_NEAR(H2, numeric<kDim>(std::function<Pose2Vector(const Pose2Vector&)>(
                                     [&](const Pose2Vector& x) { return T::Compose(a, x); }),
                                 b),
               kTol);
    T::Between(a, b, H1, H2);
    CHECK_NEAR(H1, numeric<kDim>(std::function<Pose2Vector(const Pose2Vector&)>(
                                     [&](const Pose2Vector& x) { return T::Between(x, b); }),
                                 a),
               kTol);
    CHECK_NEAR(H2, numeric<kDim>(std::function<Pose2Vector(const Pose2Vector&)>(
                                     [&](const Pose2Vector& x) { return T::Between(a, x); }),
                                 b),
               kTol);
    T::Inverse(a, H1);
    CHECK_NEAR(H1, numeric<kDim>(std::function<Pose2Vector(const Pose2Vector&)>(
                                     [&](const Pose2Vector& x) { return T::Inverse(x); }),
                                 a),
               kTol);
    T::Logmap(a, H1);
    CHECK_NEAR(H1, numeric<kDim>(std::function<Vector(const Pose2Vector&)>(
                                     [&](const Pose2Vector& x) { return T::Logmap(x); }),
                                 a),
               kTol);
    const Vector xi = vec({0.3, -0.2, th * 0.9, 0.5, -0.4});
    T::Expmap(xi, H1);
    CHECK_NEAR(H1, numeric<kDim>(std::function<Pose2Vector(const Vector&)>(
                                     [&](const Vector& x) { return T::Expmap(x); }),
                                 xi),
               kTol);
    CHECK_NEAR(T::Logmap(T::Expmap(xi)), xi, 1e-12);
    T::Local(a, b, H1, H2);
    CHECK_NEAR(H2, numeric<kDim>(std::function<Vector(const Pose2Vector&)>(
                                     [&](const Pose2Vector& x) { return T::Local(a, x); }),
                                 b),
               kTol);
    CHECK(T::Equals(T::Compose(a, T::Inverse(a)), Pose2Vector::identity(kArm), 1e-12));
  }

  // Usable in Values, PriorFactor and BetweenFactor.
  const Pose2Vector a = sampleArmPose(0.4, 0.0), b = sampleArmPose(1.0, 0.3);
  gtsam::Values values;
  values.insert(Symbol('x', 0), a);
  values.insert(Symbol('x', 1), b);
  CHECK(values.at<Pose2Vector>(Symbol('x', 1)).equals(b));
  CHECK(values.dim() == 2 * kDim);
  const gtsam::PriorFactor<Pose2Vector> prior(Symbol('x', 0), b,
                                              gtsam::noiseModel::Isotropic::Sigma(kDim, 1.0));
  CHECK(std::abs(prior.error(values) - 0.5 * gtsam::traits<Pose2Vector>::Local(b, a).squaredNorm()) <
        1e-12);
  const gtsam::BetweenFactor<Pose2Vector> between(
      Symbol('x', 0), Symbol('x', 1), a.between(b), gtsam::noiseModel::Isotropic::Sigma(kDim, 1.0));
  CHECK(between.error(values) < 1e-20);
  gtsam::Values moved = values.retract(gtsam::VectorValues(
      {{Symbol('x', 0), Vector::Zero(kDim)}, {Symbol('x', 1), vec({0.1, 0, 0, 0, 0.2})}}));
  CHECK(between.error(moved) > 1e-4);

  CHECK(clamp_test::throwsWith(
      [] { sampleArmPose(0, 0).compose(Pose2Vector(Pose2(), vec({1.0}))); }, "configurations"));
}

// --- MobileBase.h ----------------------------------------------------------------------------

void mobileBaseHelpers() {
  const Vector q = vec({0.5, -1.0, 2.5, 0.3, -0.2});
  const Pose2Vector p = fromConfiguration(q);
  CHECK(p.pose().equals(Pose2(0.5, -1.0, 2.5), 1e-15));
  CHECK_NEAR(toConfiguration(p), q, 1e-15);
  CHECK(clamp_test::throwsWith([] { fromConfiguration(vec({1.0, 2.0})); }, "at least 3"));

  // M(θ) is ∂q/∂δ of the Pose2Vector chart.
  for (double th : kHeadings) {
    const Pose2Vector x = sampleArmPose(th, 0.1);
    const Matrix N = numeric<kDim>(
        std::function<Vector(const Vector&)>([&](const Vector& d) {
          return toConfiguration(gtsam::traits<Pose2Vector>::Retract(x, d));
        }),
        Vector(Vector::Zero(kDim)));
    CHECK_NEAR(tangentJacobian(x.pose().theta(), kArm), N, kTol);
  }

  CHECK(!clamp_test::throwsWith([] { checkPlanarBase(*mobileArm(false, 2)); }, ""));
  auto withJoints = [](std::vector<JointSpec> joints) {
    return RobotModel(Eigen::Isometry3d::Identity(), std::move(joints), {}, 0,
                      Eigen::Vector3d::Zero(), 2);
  };
  std::vector<JointSpec> swapped = baseJoints();
  std::swap(swapped[0], swapped[2]);
  CHECK(clamp_test::throwsWith([&] { checkPlanarBase(withJoints(swapped)); },
                               "joint 0 has the wrong type"));
  std::vector<JointSpec> axis = baseJoints();
  axis[1].axis = Eigen::Vector3d::UnitX();
  CHECK(clamp_test::throwsWith([&] { checkPlanarBase(withJoints(axis)); },
                               "joint 1 has the wrong axis"));
  std::vector<JointSpec> offset = baseJoints();
  offset[2].offset = 0.1;
  CHECK(clamp_test::throwsWith([&] { checkPlanarBase(withJoints(offset)); },
                               "joint 2 has a non-zero offset"));
  std::vector<JointSpec> origin = baseJoints();
  origin[1].origin.translate(Eigen::Vector3d(0.0, 0.0, 0.1));
  CHECK(clamp_test::throwsWith([&] { checkPlanarBase(withJoints(origin)); },
                               "joint 1 has a non-identity origin"));
  std::vector<JointSpec> post = baseJoints();
  post[2].post.rotate(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  CHECK(clamp_test::throwsWith([&] { checkPlanarBase(withJoints(post)); },
                               "joint 2 has a non-identity post"));
  std::vector<JointSpec> two = baseJoints();
  two.pop_back();
  CHECK(clamp_test::throwsWith([&] { checkPlanarBase(withJoints(two)); }, "at least 3 joints"));
}

// --- The Lie GP prior and interpolator --------------------------------------------------------

/// Checks the four Jacobians of a 4-way function of (T, Vector, T, Vector) with values in Y.
template <int D, class Y, class T>
void checkFourWay(const std::function<Y(const T&, const Vector&, const T&, const Vector&, Matrix*,
                                        Matrix*, Matrix*, Matrix*)>& f,
                  const T& p1, const Vector& v1, const T& p2, const Vector& v2) {
  Matrix H1, H2, H3, H4;
  f(p1, v1, p2, v2, &H1, &H2, &H3, &H4);
  auto g = [&](const T& a, const Vector& b, const T& c, const Vector& d) {
    return f(a, b, c, d, nullptr, nullptr, nullptr, nullptr);
  };
  CHECK_NEAR(H1, numeric<D>(std::function<Y(const T&)>([&](const T& x) { return g(x, v1, p2, v2); }), p1), kTol);
  CHECK_NEAR(H2, numeric<D>(std::function<Y(const Vector&)>([&](const Vector& x) { return g(p1, x, p2, v2); }), v1), kTol);
  CHECK_NEAR(H3, numeric<D>(std::function<Y(const T&)>([&](const T& x) { return g(p1, v1, x, v2); }), p2), kTol);
  CHECK_NEAR(H4, numeric<D>(std::function<Y(const Vector&)>([&](const Vector& x) { return g(p1, v1, p2, x); }), v2), kTol);
}

template <int D, class T>
void gpPriorJacobians(const T& p1, const Vector& v1, const T& p2, const Vector& v2,
                      const Matrix& Qc) {
  const GaussianProcessPriorLie<T> factor(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                          Symbol('v', 1), 0.4, Qc);
  checkFourWay<D, Vector, T>(
      [&](const T& a, const Vector& b, const T& c, const Vector& d, Matrix* H1, Matrix* H2,
          Matrix* H3, Matrix* H4) {
        if (!H1) return factor.evaluateError(a, b, c, d);
        return factor.evaluateError(a, b, c, d, *H1, *H2, *H3, *H4);
      },
      p1, v1, p2, v2);
}

template <int D, class T>
void interpolatorJacobians(const T& p1, const Vector& v1, const T& p2, const Vector& v2,
                           const Matrix& Qc) {
  const GaussianProcessInterpolatorLie<T> gp(Qc, 0.4, 0.13);
  checkFourWay<D, T, T>(
      [&](const T& a, const Vector& b, const T& c, const Vector& d, Matrix* H1, Matrix* H2,
          Matrix* H3, Matrix* H4) { return gp.interpolatePose(a, b, c, d, H1, H2, H3, H4); },
      p1, v1, p2, v2);
  checkFourWay<D, Vector, T>(
      [&](const T& a, const Vector& b, const T& c, const Vector& d, Matrix* H1, Matrix* H2,
          Matrix* H3, Matrix* H4) { return gp.interpolateVelocity(a, b, c, d, H1, H2, H3, H4); },
      p1, v1, p2, v2);
}

void lieGp() {
  Matrix Qc3 = Matrix::Identity(3, 3);
  Qc3(0, 1) = Qc3(1, 0) = 0.2;
  Matrix Qc5 = 0.5 * Matrix::Identity(kDim, kDim);
  Qc5(3, 4) = Qc5(4, 3) = 0.1;
  for (double th : kHeadings) {
    const Pose2 a(0.2, -0.1, th), b(0.5, 0.3, th + 0.4);
    const Vector va = vec({0.3, -0.1, 0.5}), vb = vec({0.2, 0.2, -0.3});
    gpPriorJacobians<3>(a, va, b, vb, Qc3);
    interpolatorJacobians<3>(a, va, b, vb, Qc3);
    // Nearly no relative rotation and slow turning: the small-angle branch of the Jacobians.
    const Pose2 c(0.5, 0.3, th + 2e-4);
    const Vector slow = vec({0.3, -0.1, 1e-4});
    gpPriorJacobians<3>(a, slow, c, slow, Qc3);
    interpolatorJacobians<3>(a, slow, c, slow, Qc3);
    const Pose2Vector A = sampleArmPose(th, 0.0), B = sampleArmPose(th - 0.5, 0.25);
    const Vector VA = vec({0.3, -0.1, 0.5, 0.2, -0.4}), VB = vec({0.1, 0.2, -0.3, 0.0, 0.6});
    gpPriorJacobians<kDim>(A, VA, B, VB, Qc5);
    interpolatorJacobians<kDim>(A, VA, B, VB, Qc5);

    // A constant body twist: p2 = p1·Exp(Δt v), v2 = v1, is what the prior expects (zero error).
    const double dt = 0.4;
    const GaussianProcessPriorPose2Vector prior(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                                Symbol('v', 1), dt, Qc5);
    const Pose2Vector A2 = A.compose(Pose2Vector::Expmap(dt * VA));
    CHECK_NEAR(prior.evaluateError(A, VA, A2, VA), Vector(Vector::Zero(2 * kDim)), 1e-12);
    CHECK(prior.evaluateError(A, VA, A2, VB).norm() > 0.1);
    const GaussianProcessPriorPose2 prior2(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                           Symbol('v', 1), dt, Qc3);
    const Pose2 a2 = a.compose(Pose2::Expmap(dt * va));
    CHECK_NEAR(prior2.evaluateError(a, va, a2, va), Vector(Vector::Zero(6)), 1e-12);

    // The interpolator's ends are the support states.
    const GaussianProcessInterpolatorPose2Vector at0(Qc5, dt, 0.0), atT(Qc5, dt, dt);
    CHECK(at0.interpolatePose(A, VA, B, VB).equals(A, 1e-9));
    CHECK(atT.interpolatePose(A, VA, B, VB).equals(B, 1e-9));
    CHECK_NEAR(at0.interpolateVelocity(A, VA, B, VB), VA, 1e-9);
    CHECK_NEAR(atT.interpolateVelocity(A, VA, B, VB), VB, 1e-9);
    const GaussianProcessInterpolatorPose2 b0(Qc3, dt, 0.0), bT(Qc3, dt, dt);
    CHECK(b0.interpolatePose(a, va, b, vb).equals(a, 1e-9));
    CHECK(bT.interpolatePose(a, va, b, vb).equals(b, 1e-9));
    // On a constant twist the interpolated pose is on that motion too.
    const GaussianProcessInterpolatorPose2Vector mid(Qc5, dt, 0.15);
    CHECK(mid.interpolatePose(A, VA, A2, VA).equals(A.compose(Pose2Vector::Expmap(0.15 * VA)), 1e-9));
  }
  CHECK(clamp_test::throwsWith(
      [&] {
        const GaussianProcessPriorPose2Vector prior(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                                    Symbol('v', 1), 0.1, Qc3);
        prior.evaluateError(sampleArmPose(0, 0), Vector::Zero(3), sampleArmPose(0, 0),
                            Vector::Zero(3));
      },
      "pose1 has dimension 5, Qc 3"));
  CHECK(clamp_test::throwsWith([&] { GaussianProcessInterpolatorPose2(Qc3, 0.1, 0.2); },
                               "tau"));
}

// --- Vehicle dynamics and joint limits -------------------------------------------------------

template <int D1, int D2, class F, class X>
void checkBinary(const F& factor, const X& x, const Vector& v) {
  Matrix H1, H2;
  factor.evaluateError(x, v, H1, H2);
  CHECK_NEAR(H1, numeric<D1>(std::function<Vector(const X&)>([&](const X& a) { return factor.evaluateError(a, v); }), x), kTol);
  CHECK_NEAR(H2, numeric<D2>(std::function<Vector(const Vector&)>([&](const Vector& a) { return factor.evaluateError(x, a); }), v), kTol);
}

void vehicleAndLimits() {
  for (double th : kHeadings) {
    const VehicleDynamicsFactorPose2 f2(Symbol('x', 0), Symbol('v', 0), 0.1);
    checkBinary<3, 3>(f2, Pose2(0.1, 0.2, th), vec({0.5, 0.3, -0.2}));
    CHECK(std::abs(f2.evaluateError(Pose2(0, 0, th), vec({0.5, 0.3, -0.2}))(0) - 0.3) < 1e-15);

    const VehicleDynamicsFactorPose2Vector fv(Symbol('x', 0), Symbol('v', 0), 0.1);
    const Vector twist = vec({0.5, -0.3, 0.2, 1.0, 2.0});
    checkBinary<kDim, kDim>(fv, sampleArmPose(th, 0.0), twist);
    Matrix H1, H2;
    fv.evaluateError(sampleArmPose(th, 0.0), twist, H1, H2);
    CHECK(H1.rows() == 1 && H1.cols() == kDim && H2.cols() == kDim);

    const VehicleDynamicsFactorVector fq(Symbol('x', 0), Symbol('v', 0), 0.1);
    const Vector q = vec({0.1, 0.2, th, 0.4, -0.3});
    const Vector qd = vec({0.5, -0.3, 0.2, 1.0, 2.0});
    checkBinary<kDim, kDim>(fq, q, qd);
    // World rates along the heading have no sideways component.
    CHECK(std::abs(fq.evaluateError(q, vec({std::cos(th), std::sin(th), 0.3, 0, 0}))(0)) < 1e-15);
  }
  CHECK(clamp_test::throwsWith(
      [] {
        VehicleDynamicsFactorPose2Vector(Symbol('x', 0), Symbol('v', 0), 0.1)
            .evaluateError(sampleArmPose(0, 0), vec({0, 0, 0}));
      },
      "expected 5"));

  const Vector down = vec({-9, -9, -9, -0.5, -1.0}), up = vec({9, 9, 9, 0.5, 1.0});
  const Vector thresh = vec({0, 0, 0, 0.1, 0.1});
  const JointLimitFactorPose2Vector limit(Symbol('x', 0),
                                          gtsam::noiseModel::Isotropic::Sigma(kDim, 0.01), down,
                                          up, thresh);
  // Base far outside its (ignored) limits, arm joint 0 above its band, joint 1 below.
  const Pose2Vector x(Pose2(50.0, -50.0, 1.0), vec({0.45, -0.95}));
  Matrix H;
  const Vector e = limit.evaluateError(x, H);
  CHECK_NEAR(e, vec({0, 0, 0, 0.05, 0.05}), 1e-12);
  CHECK_NEAR(H, numeric<kDim>(std::function<Vector(const Pose2Vector&)>([&](const Pose2Vector& a) { return limit.evaluateError(a); }), x), kTol);
  CHECK(H.rows() == kDim && H.cols() == kDim);
  CHECK(limit.evaluateError(Pose2Vector(Pose2(50, 50, 3), vec({0.0, 0.0}))).norm() == 0.0);
}

// --- Obstacle factors ------------------------------------------------------------------------

template <class FACTOR, int D, class POSE>
void checkObstacle(const FACTOR& factor, const POSE& pose) {
  Matrix H;
  const Vector e = factor.evaluateError(pose, H);
  CHECK(e.minCoeff() > 0.0);  // every sphere active: the Jacobian check covers every row
  CHECK_NEAR(H, numeric<D>(std::function<Vector(const POSE&)>([&](const POSE& x) { return factor.evaluateError(x); }), pose), kTol);
}

template <class FACTOR, int D, class POSE>
void checkObstacleGP(const FACTOR& factor, const POSE& p1, const Vector& v1, const POSE& p2,
                     const Vector& v2) {
  CHECK(factor.evaluateError(p1, v1, p2, v2).minCoeff() > 0.0);
  checkFourWay<D, Vector, POSE>(
      [&](const POSE& a, const Vector& b, const POSE& c, const Vector& d, Matrix* H1, Matrix* H2,
          Matrix* H3, Matrix* H4) {
        if (!H1) return factor.evaluateError(a, b, c, d);
        return factor.evaluateError(a, b, c, d, *H1, *H2, *H3, *H4);
      },
      p1, v1, p2, v2);
}

void obstacles() {
  const auto arm2 = mobileArm(false, 2), arm3 = mobileArm(true, 3), base = mobileBase();
  // Obstacles big enough (radius 0.3, plus a wide ε) that every sphere is inside the margin.
  const auto field3 = ballField3(Eigen::Vector3d(0.4, 0.0, 0.1));
  const auto field2 = ballField2(Eigen::Vector2d(0.4, 0.0));
  const double eps = 2.0;
  Matrix Qc3 = Matrix::Identity(3, 3), Qc5 = Matrix::Identity(kDim, kDim);
  for (double th : kHeadings) {
    // Off the fields' grid lines, where the interpolated distance has kinks.
    const Pose2Vector x(Pose2(0.1234, -0.0871, th), vec({0.3, -0.4}));
    const Pose2Vector x2(Pose2(0.2117, 0.0533, th + 0.3), vec({0.1, 0.2}));
    const Vector v = vec({0.2, 0.1, 0.3, -0.2, 0.1}), v2 = vec({0.1, -0.1, 0.2, 0.3, 0.0});
    checkObstacle<ObstaclePlanarSDFFactorPose2MobileArm, kDim>(
        ObstaclePlanarSDFFactorPose2MobileArm(Symbol('x', 0), arm2, field2, 0.1, eps), x);
    checkObstacle<ObstacleSDFFactorPose2MobileArm, kDim>(
        ObstacleSDFFactorPose2MobileArm(Symbol('x', 0), arm3, field3, 0.1, eps), x);
    checkObstacleGP<ObstaclePlanarSDFFactorGPPose2MobileArm, kDim>(
        ObstaclePlanarSDFFactorGPPose2MobileArm(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                                Symbol('v', 1), arm2, field2, 0.1, eps, Qc5, 0.5,
                                                0.2),
        x, v, x2, v2);
    checkObstacleGP<ObstacleSDFFactorGPPose2MobileArm, kDim>(
        ObstacleSDFFactorGPPose2MobileArm(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                          Symbol('v', 1), arm3, field3, 0.1, eps, Qc5, 0.5, 0.2),
        x, v, x2, v2);

    const Pose2 b = x.pose(), b2 = x2.pose();
    const Vector w = v.head(3), w2 = v2.head(3);
    checkObstacle<ObstaclePlanarSDFFactorPose2MobileBase, 3>(
        ObstaclePlanarSDFFactorPose2MobileBase(Symbol('x', 0), base, field2, 0.1, eps), b);
    checkObstacle<ObstacleSDFFactorPose2MobileBase, 3>(
        ObstacleSDFFactorPose2MobileBase(Symbol('x', 0), base, field3, 0.1, eps), b);
    checkObstacleGP<ObstaclePlanarSDFFactorGPPose2MobileBase, 3>(
        ObstaclePlanarSDFFactorGPPose2MobileBase(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                                 Symbol('v', 1), base, field2, 0.1, eps, Qc3, 0.5,
                                                 0.2),
        b, w, b2, w2);
    checkObstacleGP<ObstacleSDFFactorGPPose2MobileBase, 3>(
        ObstacleSDFFactorGPPose2MobileBase(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                           Symbol('v', 1), base, field3, 0.1, eps, Qc3, 0.5, 0.2),
        b, w, b2, w2);

    // The error is the fixed-base obstacle error at q = (x, y, θ, arm).
    const ObstaclePlanarSDFFactor fixed(Symbol('x', 0), arm2, field2, 0.1, eps);
    CHECK_NEAR(ObstaclePlanarSDFFactorPose2MobileArm(Symbol('x', 0), arm2, field2, 0.1, eps)
                   .evaluateError(x),
               fixed.evaluateError(toConfiguration(x)), 1e-15);
  }
  CHECK(clamp_test::throwsWith(
      [&] { ObstaclePlanarSDFFactorPose2MobileBase(Symbol('x', 0), arm2, field2, 0.1, 0.1); },
      "exactly 3 joints"));
  CHECK(clamp_test::throwsWith(
      [&] {
        Vector a(3), zero = Vector::Zero(3);
        a << 0.5, 0.5, 0.5;
        auto dh = std::make_shared<const RobotModel>(RobotModel::fromDH(
            a, zero, zero, zero, Eigen::Isometry3d::Identity(), {{0, Eigen::Vector3d::Zero(), 0.1}},
            2));
        ObstaclePlanarSDFFactorPose2MobileBase(Symbol('x', 0), dh, field2, 0.1, 0.1);
      },
      "checkPlanarBase: joint 0 has the wrong type"));
}

// --- Trajectory utilities --------------------------------------------------------------------

void trajUtils() {
  const Pose2 start(0.0, 0.0, 0.0), goal(2.0, 1.0, M_PI / 2);
  const gtsam::Values base = initPose2TrajStraightLine(start, goal, 4);
  CHECK(base.size() == 10);
  CHECK(base.at<Pose2>(Symbol('x', 0)).equals(start, 1e-12));
  CHECK(base.at<Pose2>(Symbol('x', 4)).equals(goal, 1e-12));
  CHECK(base.at<Pose2>(Symbol('x', 2)).equals(gtsam::interpolate<Pose2>(start, goal, 0.5), 1e-12));
  // GPMP2's velocity: (end − start) / total_step, not a body twist per second.
  CHECK_NEAR(base.at<Vector>(Symbol('v', 3)), vec({0.5, 0.25, M_PI / 8}), 1e-12);

  const gtsam::Values arm =
      initPose2VectorTrajStraightLine(start, vec({0.0, 1.0}), goal, vec({1.0, -1.0}), 4);
  CHECK(arm.at<Pose2Vector>(Symbol('x', 4)).equals(Pose2Vector(goal, vec({1.0, -1.0})), 1e-12));
  CHECK_NEAR(arm.at<Pose2Vector>(Symbol('x', 1)).configuration(), vec({0.25, 0.5}), 1e-12);
  CHECK_NEAR(arm.at<Vector>(Symbol('v', 0)), vec({0.5, 0.25, M_PI / 8, 0.25, -0.5}), 1e-12);
  CHECK(clamp_test::throwsWith([&] { initPose2TrajStraightLine(start, goal, 0); }, "total_step"));

  const auto Qc = gtsam::noiseModel::Gaussian::Covariance(Matrix::Identity(kDim, kDim));
  const gtsam::Values dense = interpolatePose2VectorTraj(arm, Qc, 0.5, 3, 0, 4);
  CHECK(dense.size() == 2 * 17);
  CHECK(dense.at<Pose2Vector>(Symbol('x', 16)).equals(arm.at<Pose2Vector>(Symbol('x', 4)), 1e-12));
  CHECK(dense.at<Pose2Vector>(Symbol('x', 8)).equals(arm.at<Pose2Vector>(Symbol('x', 2)), 1e-12));
}

// --- End to end ------------------------------------------------------------------------------

/// GPMP2's MobileBase example without obstacles: from (0, 0, 0) to (2, 0, 0) at rest, 10
/// intervals over 2 s, Qc = I. The constant-velocity GP's mean with both ends pinned is the
/// cubic x(t) = 2(3s² − 2s³), s = t/T; y and θ stay 0.
void freeSpaceMobileBase() {
  const size_t N = 10;
  const double T = 2.0, dt = T / N;
  const auto pin = gtsam::noiseModel::Isotropic::Sigma(3, 1e-4);
  gtsam::NonlinearFactorGraph graph;
  graph.emplace_shared<gtsam::PriorFactor<Pose2>>(Symbol('x', 0), Pose2(0, 0, 0), pin);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', 0), Vector(Vector::Zero(3)), pin);
  graph.emplace_shared<gtsam::PriorFactor<Pose2>>(Symbol('x', N), Pose2(2, 0, 0), pin);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', N), Vector(Vector::Zero(3)), pin);
  for (size_t i = 0; i < N; ++i)
    graph.emplace_shared<GaussianProcessPriorPose2>(Symbol('x', i), Symbol('v', i),
                                                    Symbol('x', i + 1), Symbol('v', i + 1), dt,
                                                    Matrix(Matrix::Identity(3, 3)));
  const gtsam::Values init = initPose2TrajStraightLine(Pose2(0, 0, 0), Pose2(2, 0, 0), N);
  gtsam::LevenbergMarquardtParams params;
  params.setRelativeErrorTol(1e-12);
  params.setAbsoluteErrorTol(1e-14);
  const gtsam::Values result = gtsam::LevenbergMarquardtOptimizer(graph, init, params).optimize();
  for (size_t i = 0; i <= N; ++i) {
    const double s = static_cast<double>(i) / N;
    const Pose2 p = result.at<Pose2>(Symbol('x', i));
    const Vector v = result.at<Vector>(Symbol('v', i));
    CHECK(std::abs(p.x() - 2.0 * (3 * s * s - 2 * s * s * s)) < kTol);
    CHECK(std::abs(p.y()) < kTol && std::abs(p.theta()) < kTol);
    CHECK_NEAR(v, vec({2.0 * (6 * s - 6 * s * s) / T, 0.0, 0.0}), kTol);
  }
}

/// The same for a mobile arm (Pose2Vector, Qc = I₅) with the non-holonomic and joint-limit
/// factors the bridge adds: the base drives straight along x, so the constraint holds on the
/// cubic, the arm's joints follow their own cubics, and the limits are not reached.
void freeSpaceMobileArm() {
  const size_t N = 10;
  const double T = 2.0, dt = T / N;
  const Pose2Vector start(Pose2(0, 0, 0), vec({0.0, 0.0})), goal(Pose2(2, 0, 0), vec({0.5, -0.5}));
  const auto pin = gtsam::noiseModel::Isotropic::Sigma(kDim, 1e-4);
  const Vector rest = Vector::Zero(kDim);
  gtsam::NonlinearFactorGraph graph;
  graph.emplace_shared<gtsam::PriorFactor<Pose2Vector>>(Symbol('x', 0), start, pin);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', 0), rest, pin);
  graph.emplace_shared<gtsam::PriorFactor<Pose2Vector>>(Symbol('x', N), goal, pin);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', N), rest, pin);
  const Vector down = vec({0, 0, 0, -1.0, -1.0}), up = vec({0, 0, 0, 1.0, 1.0});
  for (size_t i = 0; i <= N; ++i) {
    if (i < N)
      graph.emplace_shared<GaussianProcessPriorPose2Vector>(
          Symbol('x', i), Symbol('v', i), Symbol('x', i + 1), Symbol('v', i + 1), dt,
          Matrix(Matrix::Identity(kDim, kDim)));
    graph.emplace_shared<VehicleDynamicsFactorPose2Vector>(Symbol('x', i), Symbol('v', i), 0.01);
    graph.emplace_shared<JointLimitFactorPose2Vector>(
        Symbol('x', i), gtsam::noiseModel::Isotropic::Sigma(kDim, 0.01), down, up,
        Vector(Vector::Constant(kDim, 0.1)));
  }
  const gtsam::Values init = initPose2VectorTrajStraightLine(start.pose(), start.configuration(),
                                                             goal.pose(), goal.configuration(), N);
  gtsam::LevenbergMarquardtParams params;
  params.setRelativeErrorTol(1e-12);
  params.setAbsoluteErrorTol(1e-14);
  const gtsam::Values result = gtsam::LevenbergMarquardtOptimizer(graph, init, params).optimize();
  for (size_t i = 0; i <= N; ++i) {
    const double s = static_cast<double>(i) / N, c = 3 * s * s - 2 * s * s * s;
    const double rate = (6 * s - 6 * s * s) / T;
    const Vector q = toConfiguration(result.at<Pose2Vector>(Symbol('x', i)));
    CHECK_NEAR(q, vec({2.0 * c, 0.0, 0.0, 0.5 * c, -0.5 * c}), kTol);
    CHECK_NEAR(result.at<Vector>(Symbol('v', i)), vec({2.0 * rate, 0.0, 0.0, 0.5 * rate, -0.5 * rate}),
               kTol);
  }
}


// --- Workspace and self-collision factors on a mobile robot (MobileAdapter.h) ----------------

/// Max |a − b| within 1e-6 of b's largest entry (at least 1), same shapes.
bool nearRelative(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a - b).cwiseAbs().maxCoeff() <= kTol * std::max(1.0, b.cwiseAbs().maxCoeff());
}

#define CHECK_REL(a, b) CHECK(nearRelative((a), (b)))

/// The world rates M(θ)v of a body twist v at x.
Vector worldRates(const Pose2Vector& x, const Vector& v) {
  return tangentJacobian(x.pose().theta(), x.dim() - 3) * v;
}

template <class F>
void checkMobileUnary(const F& f, const Pose2Vector& x) {
  Matrix H;
  const Vector e = f.evaluateError(x, H);
  CHECK(H.rows() == static_cast<Eigen::Index>(f.dim()) && H.cols() == kDim);
  CHECK_REL(H, numeric<kDim>(std::function<Vector(const Pose2Vector&)>([&](const Pose2Vector& a) { return f.evaluateError(a); }), x));
  CHECK_NEAR(e, f.original().evaluateError(toConfiguration(x)), 1e-12);
  CHECK_NEAR(e, f.evaluateError(x), 0.0);
}

template <class F>
void checkMobileBinary(const F& f, const Pose2Vector& x, const Vector& v) {
  Matrix H1, H2;
  const Vector e = f.evaluateError(x, v, H1, H2);
  CHECK(H1.cols() == kDim && H2.cols() == kDim && H1.rows() == static_cast<Eigen::Index>(f.dim()));
  CHECK_REL(H1, numeric<kDim>(std::function<Vector(const Pose2Vector&)>([&](const Pose2Vector& a) { return f.evaluateError(a, v); }), x));
  CHECK_REL(H2, numeric<kDim>(std::function<Vector(const Vector&)>([&](const Vector& a) { return f.evaluateError(x, a); }), v));
  CHECK_NEAR(e, f.original().evaluateError(toConfiguration(x), worldRates(x, v)), 1e-12);
}

template <class F>
void checkMobileFourWay(const F& f, const Pose2Vector& x1, const Vector& v1, const Pose2Vector& x2,
                        const Vector& v2) {
  Matrix H1, H2, H3, H4;
  const Vector e = f.evaluateError(x1, v1, x2, v2, H1, H2, H3, H4);
  using PF = std::function<Vector(const Pose2Vector&)>;
  using VF = std::function<Vector(const Vector&)>;
  CHECK_REL(H1, numeric<kDim>(PF([&](const Pose2Vector& a) { return f.evaluateError(a, v1, x2, v2); }), x1));
  CHECK_REL(H2, numeric<kDim>(VF([&](const Vector& a) { return f.evaluateError(x1, a, x2, v2); }), v1));
  CHECK_REL(H3, numeric<kDim>(PF([&](const Pose2Vector& a) { return f.evaluateError(x1, v1, a, v2); }), x2));
  CHECK_REL(H4, numeric<kDim>(VF([&](const Vector& a) { return f.evaluateError(x1, v1, x2, a); }), v2));
  CHECK_NEAR(e,
             f.original().evaluateError(toConfiguration(x1), worldRates(x1, v1),
                                        toConfiguration(x2), worldRates(x2, v2)),
             1e-12);
}

/// An SPD 6 × 6 matrix with correlations.
Matrix spd6(double scale) {
  Matrix A(6, 6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) A(i, j) = std::sin(1.0 + i + 2.0 * j);
  return scale * (A * A.transpose() + Matrix::Identity(6, 6));
}

void mobileAdapters() {
  // A planar base carrying a spatial two-link arm: the tool's orientation depends on θ and the
  // arm, its position on everything.
  const auto arm = mobileArm(true, 3);
  const Symbol x0('x', 0), v0('v', 0), x1('x', 1), v1k('v', 1);
  const Vector mu = vec({0.5, -0.2, 0.3, 0.1, -0.4, 0.2});
  Matrix Phi = Matrix::Identity(6, 6);
  Phi.topRightCorner(3, 3) = 0.1 * Matrix::Identity(3, 3);
  Phi(2, 0) = 0.05;
  const Vector u = vec({0.01, -0.02, 0.0, 0.03, 0.0, -0.01});

  const MobileLearnedWorkspacePrior learned(x0, v0, x1, v1k, arm, Phi, u, spd6(0.01));
  const MobileWorkspaceStatePrior state(x0, v0, arm, mu, spd6(0.02));
  const MobileGaussianPriorWorkspacePosition position(
      x0, arm, vec({0.4, 0.1, 0.3}), gtsam::noiseModel::Isotropic::Sigma(3, 0.1));
  const MobileGaussianPriorWorkspaceOrientation orientation(
      x0, arm, gtsam::Rot3::RzRyRx(0.2, -0.3, 0.9), gtsam::noiseModel::Isotropic::Sigma(3, 0.1));
  const MobileGaussianPriorWorkspacePose pose(
      x0, arm, gtsam::Pose3(gtsam::Rot3::RzRyRx(-0.1, 0.4, 2.0), gtsam::Point3(0.2, -0.3, 0.1)),
      gtsam::noiseModel::Diagonal::Sigmas(vec({0.1, 0.1, 0.1, 0.05, 0.05, 0.05})));
  const MobileWorkspaceAxisPrior axis(x0, arm, Eigen::Vector3d::UnitX(),
                                      Eigen::Vector3d(0.0, 0.6, 0.8),
                                      gtsam::noiseModel::Isotropic::Sigma(3, 0.1));
  // Pairs of base and arm spheres with a safety distance so large every hinge is active.
  const MobileSelfCollisionArm self(
      x0, arm, std::vector<std::pair<size_t, size_t>>{{0, 4}, {1, 5}, {2, 5}, {0, 3}}, 2.0, 0.05);

  // Same keys in the same order, same noise models, as the originals.
  CHECK(learned.keys() == learned.original().keys() && learned.keys().size() == 4);
  CHECK(learned.keys()[0] == x0 && learned.keys()[1] == v0 && learned.keys()[2] == x1 &&
        learned.keys()[3] == v1k);
  CHECK(state.keys() == state.original().keys() && state.keys()[1] == v0);
  CHECK(learned.noiseModel() == learned.original().noiseModel());
  CHECK(pose.noiseModel() == pose.original().noiseModel() && pose.dim() == 6);
  CHECK(self.dim() == 4 && position.dim() == 3 && axis.dim() == 3 && orientation.dim() == 3);

  for (double th : kHeadings) {
    const Pose2Vector xa(Pose2(0.3, -0.2, th), vec({0.4, -0.6}));
    const Pose2Vector xb(Pose2(0.5, 0.1, th - 0.15), vec({0.55, -0.4}));
    const Vector va = vec({0.5, -0.3, 0.2, 1.0, -0.7});
    const Vector vb = vec({0.4, 0.2, -0.3, 0.8, -0.5});
    checkMobileFourWay(learned, xa, va, xb, vb);
    checkMobileBinary(state, xa, va);
    checkMobileUnary(position, xa);
    checkMobileUnary(orientation, xa);
    checkMobileUnary(pose, xa);
    checkMobileUnary(axis, xa);
    CHECK(self.evaluateError(xa).minCoeff() > 0.0);  // every hinge active: every row is checked
    checkMobileUnary(self, xa);
  }

  // The velocity is a body twist: rolling forward at heading θ is the world rate (cos θ, sin θ).
  {
    const Pose2Vector x(Pose2(0.1, 0.2, 0.8), vec({0.3, 0.2}));
    const Vector forward = vec({1.0, 0.0, 0.0, 0.0, 0.0});
    const Vector q = toConfiguration(x);
    CHECK_NEAR(state.evaluateError(x, forward),
               state.original().evaluateError(q, vec({std::cos(0.8), std::sin(0.8), 0, 0, 0})),
               1e-12);
  }

  // A robot whose first joints are not the planar base, and a velocity of the wrong size.
  std::vector<JointSpec> joints = arm->joints();
  joints[0].type = JointSpec::Type::Revolute;
  const auto notMobile = std::make_shared<const RobotModel>(
      Eigen::Isometry3d::Identity(), joints, arm->spheres(), 4, Eigen::Vector3d::Zero(), 3);
  CHECK(clamp_test::throwsWith(
      [&] {
        MobileGaussianPriorWorkspacePosition(x0, notMobile, vec({0, 0, 0}),
                                             gtsam::noiseModel::Isotropic::Sigma(3, 0.1));
      },
      "joint 0 has the wrong type"));
  CHECK(clamp_test::throwsWith(
      [&] { state.evaluateError(Pose2Vector(Pose2(0, 0, 0), vec({0, 0})), vec({0, 0, 0})); },
      "a velocity of 3 entries"));

  // In a graph: a workspace position prior alone moves the base and arm to reach the target.
  gtsam::NonlinearFactorGraph graph;
  graph.add(position);
  graph.emplace_shared<gtsam::PriorFactor<Pose2Vector>>(
      x0, Pose2Vector(Pose2(0.0, 0.0, 0.5), vec({0.2, -0.3})),
      gtsam::noiseModel::Isotropic::Sigma(kDim, 10.0));
  gtsam::Values init;
  init.insert(x0, Pose2Vector(Pose2(0.0, 0.0, 0.5), vec({0.2, -0.3})));
  const gtsam::Values result = gtsam::LevenbergMarquardtOptimizer(graph, init).optimize();
  CHECK(position.evaluateError(result.at<Pose2Vector>(x0)).norm() < 1e-3);
}

}  // namespace

int main() {
  pose2VectorTraits();
  mobileBaseHelpers();
  lieGp();
  vehicleAndLimits();
  obstacles();
  trajUtils();
  freeSpaceMobileBase();
  freeSpaceMobileArm();
  mobileAdapters();
  return clamp_test::finish("testMobile");
}
