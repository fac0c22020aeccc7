// GPMP2's mobile model classes (Pose2MobileBase/Arm and their sphere models) and the mobile-arm
// batch planner: sphere centres of generateMobileArm('SimpleTwoLinksArm') against hand-computed
// values, the planner graph's factors in GPMP2's order, GPMP2's MobileArm2FactorGraphExample
// (MobileMap1) solved by BatchTrajOptimizePose2MobileArm2D and, in the map extruded along z, by
// the 3D planner, and a bare base's collision cost.
#include "check.h"

#include <clamp/dynamics/VehicleDynamicsFactorPose2Vector.h>
#include <clamp/gp/GaussianProcessPriorLie.h>
#include <clamp/kinematics/JointLimitFactorPose2Vector.h>
#include <clamp/kinematics/MobileBase.h>
#include <clamp/kinematics/Pose2MobileArmModel.h>
#include <clamp/kinematics/Pose2MobileBaseModel.h>
#include <clamp/kinematics/VelocityLimitFactorVector.h>
#include <clamp/obstacle/Datasets.h>
#include <clamp/obstacle/ObstacleSDFFactorMobile.h>
#include <clamp/planner/BatchTrajOptimizer.h>
#include <clamp/planner/TrajUtils.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Point3;
using gtsam::Pose2;
using gtsam::Symbol;
using gtsam::Vector;

namespace {

Vector vec(std::initializer_list<double> v) {
  Vector out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

/// GPMP2's generateMobileArm('SimpleTwoLinksArm'): a two-link planar arm (DH a = 0.3, 0.3) on a
/// 0.4 × 0.2 base, mounted at `base_T_arm`; spheres given in GPMP2's link numbering.
Pose2MobileArmModel simpleTwoLinksArm(const gtsam::Pose3& base_T_arm = gtsam::Pose3()) {
  const Arm arm(2, vec({0.3, 0.3}), vec({0.0, 0.0}), vec({0.0, 0.0}));
  BodySphereVector spheres;
  for (double x : {-0.1, 0.0, 0.1}) spheres.emplace_back(0, 0.12, Point3(x, 0, 0));
  for (double x : {-0.3, -0.2, -0.1}) spheres.emplace_back(1, 0.05, Point3(x, 0, 0));
  for (double x : {-0.3, -0.2, -0.1, 0.0}) spheres.emplace_back(2, 0.05, Point3(x, 0, 0));
  return Pose2MobileArmModel(Pose2MobileArm(arm, base_T_arm), spheres);
}

/// The ten centres by hand: base sphere at local x = u is p + R(θ)(u, 0); a link-1 sphere at u
/// is p + R(θ + q1)(0.3 + u, 0); a link-2 sphere at u is p + R(θ + q1)(0.3, 0) +
/// R(θ + q1 + q2)(0.3 + u, 0); z = 0 throughout.
std::vector<Point3> handCentres(double x, double y, double th, double q1, double q2) {
  auto dir = [](double a) { return Eigen::Vector2d(std::cos(a), std::sin(a)); };
  const Eigen::Vector2d p(x, y);
  std::vector<Point3> out;
  auto push = [&](const Eigen::Vector2d& c) { out.emplace_back(c.x(), c.y(), 0.0); };
  for (double u : {-0.1, 0.0, 0.1}) push(p + u * dir(th));
  for (double u : {-0.3, -0.2, -0.1}) push(p + (0.3 + u) * dir(th + q1));
  for (double u : {-0.3, -0.2, -0.1, 0.0})
    push(p + 0.3 * dir(th + q1) + (0.3 + u) * dir(th + q1 + q2));
  return out;
}

bool sameCentres(const std::vector<Point3>& a, const std::vector<Point3>& b, double tol) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if ((a[i] - b[i]).norm() > tol) return false;
  return true;
}

void modelClasses() {
  const Pose2MobileArmModel marm = simpleTwoLinksArm();
  CHECK(marm.dof() == 5 && marm.fk_model().dof() == 5 && marm.fk_model().nr_links() == 3);
  CHECK(marm.fk_model().arm().dof() == 2);
  CHECK(marm.fk_model().base_T_arm().equals(gtsam::Pose3(), 1e-15));
  CHECK(marm.nr_body_spheres() == 10);
  CHECK(marm.sphere_link_id(0) == 0 && marm.sphere_link_id(3) == 1 && marm.sphere_link_id(9) == 2);
  CHECK(marm.sphere_radius(0) == 0.12 && marm.sphere_radius(9) == 0.05);
  CHECK((marm.sphere_center_wrt_link(6) - Point3(-0.3, 0, 0)).norm() == 0.0);
  // The chain behind it: the planar base, then the arm; GPMP2's link k is chain link k + 2.
  CHECK(!clamp_test::throwsWith([&] { checkPlanarBase(marm.model()); }, ""));
  CHECK(marm.robotModel()->spheres()[0].link == 2 && marm.robotModel()->spheres()[9].link == 4);

  std::vector<Point3> c;
  // Literal values at three configurations.
  marm.sphereCenters(Pose2Vector(Pose2(1, 2, M_PI / 2), vec({0, 0})), c);
  CHECK(sameCentres(c,
                    {{1, 1.9, 0}, {1, 2, 0}, {1, 2.1, 0}, {1, 2, 0}, {1, 2.1, 0}, {1, 2.2, 0},
                     {1, 2.3, 0}, {1, 2.4, 0}, {1, 2.5, 0}, {1, 2.6, 0}},
                    1e-12));
  marm.sphereCenters(Pose2Vector(Pose2(0, 0, 0), vec({M_PI / 2, -M_PI / 2})), c);
  CHECK(sameCentres(c,
                    {{-0.1, 0, 0}, {0, 0, 0}, {0.1, 0, 0}, {0, 0, 0}, {0, 0.1, 0}, {0, 0.2, 0},
                     {0, 0.3, 0}, {0.1, 0.3, 0}, {0.2, 0.3, 0}, {0.3, 0.3, 0}},
                    1e-12));
  marm.sphereCenters(Pose2Vector(Pose2(-1, 0.5, M_PI), vec({0, M_PI / 2})), c);
  CHECK(sameCentres(c,
                    {{-0.9, 0.5, 0}, {-1, 0.5, 0}, {-1.1, 0.5, 0}, {-1, 0.5, 0}, {-1.1, 0.5, 0},
                     {-1.2, 0.5, 0}, {-1.3, 0.5, 0}, {-1.3, 0.4, 0}, {-1.3, 0.3, 0},
                     {-1.3, 0.2, 0}},
                    1e-12));
  // The closed form at generic configurations, and sphereCenter / sphereCentersMat agree.
  for (const Vector& q : {vec({0.3, -0.7, 0.4, 1.1, -0.6}), vec({-2.0, 1.5, -2.8, -0.4, 2.2})}) {
    const Pose2Vector p = fromConfiguration(q);
    marm.sphereCenters(p, c);
    CHECK(sameCentres(c, handCentres(q(0), q(1), q(2), q(3), q(4)), 1e-12));
    CHECK((marm.sphereCenter(7, p) - c[7]).norm() < 1e-15);
    CHECK_NEAR(marm.sphereCentersMat(p).col(4), Vector(c[4]), 1e-15);
    // J is in the Pose2Vector's tangent: c(p ⊕ δ) ≈ c(p) + J δ.
    std::vector<Point3> c0;
    std::vector<Matrix> J;
    marm.sphereCenters(p, c0, J);
    CHECK(J.size() == 10 && J[0].rows() == 3 && J[0].cols() == 5);
    for (size_t s = 0; s < 10; ++s) {
      const Matrix num = clamp_test::centralDifference(
          [&](const Vector& d) {
            return Vector(marm.sphereCenter(s, p.retract(d)));
          },
          Vector::Zero(5));
      CHECK_NEAR(J[s], num, 1e-7);
    }
    Matrix Js;
    marm.sphereCenter(8, p, Js);
    CHECK_NEAR(Js, J[8], 1e-15);
  }
  // GPMP2's px: the base's pose, then the arm's links.
  const std::vector<gtsam::Pose3> px =
      marm.fk_model().linkPoses(Pose2Vector(Pose2(0, 0, 0), vec({M_PI / 2, -M_PI / 2})));
  CHECK(px.size() == 3);
  CHECK((px[1].translation() - Point3(0, 0.3, 0)).norm() < 1e-12);
  CHECK((px[2].translation() - Point3(0.3, 0.3, 0)).norm() < 1e-12);

  // base_T_arm: the arm's first joint sits there in the base frame.
  const Pose2MobileArmModel mounted =
      simpleTwoLinksArm(gtsam::Pose3(gtsam::Rot3(), Point3(0.1, 0.0, 0.2)));
  mounted.sphereCenters(Pose2Vector(Pose2(0, 0, M_PI / 2), vec({0, 0})), c);
  CHECK((c[3] - Point3(0, 0.1, 0.2)).norm() < 1e-12);
  CHECK((c[9] - Point3(0, 0.7, 0.2)).norm() < 1e-12);
  CHECK((c[1] - Point3(0, 0, 0)).norm() < 1e-12);

  // As in GPMP2 the arm's own base pose is replaced by the moving base (a warning is printed).
  const Arm lifted(2, vec({0.3, 0.3}), vec({0.0, 0.0}), vec({0.0, 0.0}),
                   gtsam::Pose3(gtsam::Rot3(), Point3(1, 1, 1)));
  BodySphereVector one = {BodySphere(2, 0.05, Point3(0, 0, 0))};
  Pose2MobileArmModel(Pose2MobileArm(lifted), one)
      .sphereCenters(Pose2Vector(Pose2(0, 0, 0), vec({0, 0})), c);
  CHECK((c[0] - Point3(0.6, 0, 0)).norm() < 1e-12);

  // A bare base: three spheres on link 0.
  BodySphereVector base_spheres;
  for (double x : {-0.2, 0.0, 0.2}) base_spheres.emplace_back(0, 0.15, Point3(x, 0, 0));
  const Pose2MobileBaseModel base(Pose2MobileBase(), base_spheres);
  CHECK(base.dof() == 3 && base.fk_model().nr_links() == 1 && base.nr_body_spheres() == 3);
  base.sphereCenters(Pose2(1, 1, M_PI / 2), c);
  CHECK(sameCentres(c, {{1, 0.8, 0}, {1, 1, 0}, {1, 1.2, 0}}, 1e-12));

  // A sphere on a link that does not exist is refused, in GPMP2's numbering.
  const Arm arm(2, vec({0.3, 0.3}), vec({0.0, 0.0}), vec({0.0, 0.0}));
  CHECK(clamp_test::throwsWith(
      [&] { Pose2MobileArmModel(Pose2MobileArm(arm), {BodySphere(3, 0.05, Point3(0, 0, 0))}); },
      "sphere 0 is on link 3, but the robot has links 0 (the base) to 2"));
  CHECK(clamp_test::throwsWith(
      [&] {
        Pose2MobileBaseModel(Pose2MobileBase(), {BodySphere(0, 0.1, Point3(0, 0, 0)),
                                                 BodySphere(1, 0.1, Point3(0, 0, 0))});
      },
      "sphere 1 is on link 1, but the robot has links 0 (the base) to 0"));
}

// --- MobileMap1 --------------------------------------------------------------------------------

/// GPMP2's generate2Ddataset('MobileMap1') and its field: declared 500 × 500 cells of 0.01 m from
/// (−5, −5), but its walls reach cell 999 and MATLAB grows the map, so the map GPMP2 builds is
/// 999 × 999 (src/scene/datasets.rs). Obstacles (centre x, y, width, height): (0, 0, 1, 5) and
/// the walls (0, ±4.5, 10, 1), (±4.5, 0, 1, 10); each fills centre ± ⌊(size − 1)/2⌋ cells.
std::vector<double> mobileMap1Field() {
  const double origin = -5.0, cell = 0.01;
  const size_t n = 999;
  std::vector<uint8_t> occ(n * n, 0);
  const double boxes[5][4] = {{0.0, 0.0, 1.0, 5.0},
                              {0.0, 4.5, 10.0, 1.0},
                              {0.0, -4.5, 10.0, 1.0},
                              {4.5, 0.0, 1.0, 10.0},
                              {-4.5, 0.0, 1.0, 10.0}};
  auto cells = [&](double v) { return static_cast<long>(std::lround(v / cell)); };
  for (const auto& b : boxes) {
    const long col = cells(b[0] - origin), row = cells(b[1] - origin);
    const long hw = (cells(b[2]) - 1) / 2, hh = (cells(b[3]) - 1) / 2;
    for (long r = row - hh; r <= row + hh; ++r)
      for (long k = col - hw; k <= col + hw; ++k)  // 1-based (row, col) → x-fastest index
        occ[static_cast<size_t>(k - 1) + n * static_cast<size_t>(r - 1)] = 1;
  }
  return signedDistanceField3D(occ, n, n, 1, cell);
}

std::shared_ptr<const PlanarSDF> mobileMap1() {
  return std::make_shared<const PlanarSDF>(gtsam::Point2(-5.0, -5.0), 0.01, 999, 999,
                                           mobileMap1Field());
}

/// MobileMap1 extruded along z: three layers of the planar field, z = −0.01, 0, 0.01, so a
/// sphere at z = 0 reads the planar field's value and gradient.
std::shared_ptr<const SignedDistanceField> mobileMap1Extruded() {
  const std::vector<double> layer = mobileMap1Field();
  std::vector<double> data;
  data.reserve(3 * layer.size());
  for (int k = 0; k < 3; ++k) data.insert(data.end(), layer.begin(), layer.end());
  return std::make_shared<const SignedDistanceField>(gtsam::Point3(-5.0, -5.0, -0.01), 0.01, 999,
                                                     999, 3, std::move(data));
}

TrajOptimizerSetting exampleSetting() {
  TrajOptimizerSetting s(5);
  s.set_total_time(5.0);
  s.set_total_step(50);
  s.set_Qc_model(Matrix::Identity(5, 5));
  s.set_cost_sigma(0.1);
  s.set_epsilon(0.1);
  s.set_obs_check_inter(0);
  s.setDogleg();
  return s;
}

template <class F>
size_t count(const gtsam::NonlinearFactorGraph& g) {
  size_t n = 0;
  for (const auto& f : g)
    if (dynamic_cast<const F*>(f.get())) ++n;
  return n;
}

void graphShape() {
  const Pose2MobileArmModel marm = simpleTwoLinksArm();
  const auto sdf = mobileMap1();
  const Pose2Vector start(Pose2(-1, 0, M_PI / 2), vec({0, 0})), goal(Pose2(1, 0, M_PI / 2), vec({0, 0}));
  const Vector zero = Vector::Zero(5);
  TrajOptimizerSetting s = exampleSetting();
  const size_t N = s.total_step;
  const auto g = BatchTrajGraphPose2MobileArm2D(marm, *sdf, start, zero, goal, zero, s);
  // 4 priors, N + 1 obstacle factors, N GP priors; no vehicle dynamics.
  CHECK(g.size() == 4 + (N + 1) + N);
  CHECK(count<gtsam::PriorFactor<Pose2Vector>>(g) == 2);
  CHECK(count<gtsam::PriorFactor<Vector>>(g) == 2);
  CHECK(count<ObstaclePlanarSDFFactorPose2MobileArm>(g) == N + 1);
  CHECK(count<GaussianProcessPriorPose2Vector>(g) == N);
  CHECK(count<VehicleDynamicsFactorPose2Vector>(g) == 0);
  // GPMP2's order: x0 prior, v0 prior, obs(x0); then obs(x_i), GP(i−1, i); the goal's priors
  // come before its obstacle factor.
  CHECK(dynamic_cast<const gtsam::PriorFactor<Pose2Vector>*>(g[0].get()) &&
        g[0]->front() == Symbol('x', 0));
  CHECK(dynamic_cast<const gtsam::PriorFactor<Vector>*>(g[1].get()) &&
        g[1]->front() == Symbol('v', 0));
  CHECK(dynamic_cast<const ObstaclePlanarSDFFactorPose2MobileArm*>(g[2].get()));
  CHECK(dynamic_cast<const ObstaclePlanarSDFFactorPose2MobileArm*>(g[3].get()) &&
        g[3]->front() == Symbol('x', 1));
  CHECK(dynamic_cast<const GaussianProcessPriorPose2Vector*>(g[4].get()) &&
        g[4]->keys() == gtsam::KeyVector({Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                          Symbol('v', 1)}));
  CHECK(dynamic_cast<const gtsam::PriorFactor<Pose2Vector>*>(g[g.size() - 4].get()) &&
        g[g.size() - 4]->front() == Symbol('x', N));
  CHECK(dynamic_cast<const ObstaclePlanarSDFFactorPose2MobileArm*>(g[g.size() - 2].get()));
  CHECK(dynamic_cast<const GaussianProcessPriorPose2Vector*>(g[g.size() - 1].get()));

  // With interpolation and both limits: per state the limits after the priors, and per interval
  // obs_check_inter GP obstacle factors before the GP prior.
  s.set_obs_check_inter(2);
  s.set_flag_limit(true);
  s.set_joint_pos_limits_down(vec({0, 0, 0, -M_PI, -M_PI}));
  s.set_joint_pos_limits_up(vec({0, 0, 0, M_PI, M_PI}));
  s.set_pos_limit_thresh(Vector::Constant(5, 0.01));
  s.set_pos_limit_model(Vector::Constant(5, 0.01));
  s.set_vel_limits(Vector::Constant(5, 2.0));
  s.set_vel_limit_thresh(Vector::Constant(5, 0.01));
  s.set_vel_limit_model(Vector::Constant(5, 0.01));
  const auto h = BatchTrajGraphPose2MobileArm2D(marm, *sdf, start, zero, goal, zero, s);
  CHECK(h.size() == 4 + 3 * (N + 1) + 3 * N);
  CHECK(count<JointLimitFactorPose2Vector>(h) == N + 1);
  CHECK(count<VelocityLimitFactorVector>(h) == N + 1);
  CHECK(count<ObstaclePlanarSDFFactorGPPose2MobileArm>(h) == 2 * N);
  CHECK(dynamic_cast<const JointLimitFactorPose2Vector*>(h[2].get()));
  CHECK(dynamic_cast<const VelocityLimitFactorVector*>(h[3].get()));
  CHECK(dynamic_cast<const ObstaclePlanarSDFFactorPose2MobileArm*>(h[4].get()));
  CHECK(dynamic_cast<const JointLimitFactorPose2Vector*>(h[5].get()));  // state 1
  CHECK(dynamic_cast<const ObstaclePlanarSDFFactorGPPose2MobileArm*>(h[8].get()));
  CHECK(dynamic_cast<const ObstaclePlanarSDFFactorGPPose2MobileArm*>(h[9].get()));
  CHECK(dynamic_cast<const GaussianProcessPriorPose2Vector*>(h[10].get()));

  // GPMP2's by-reference factor constructors give the planner's factors.
  const Pose2Vector mid(Pose2(0.2, 0.1, 1.3), vec({0.4, -0.3}));
  const Vector vel = vec({0.3, 0.1, -0.2, 0.5, 0.1});
  const ObstaclePlanarSDFFactorPose2MobileArm gpmp2_style(Symbol('x', 1), marm, *sdf, 0.1, 0.1);
  CHECK_NEAR(gpmp2_style.evaluateError(mid),
             dynamic_cast<const ObstaclePlanarSDFFactorPose2MobileArm&>(*g[3]).evaluateError(mid),
             0.0);
  CHECK(gpmp2_style.evaluateError(mid).maxCoeff() > 0.0);  // inside the wall
  const auto& gp_obs = dynamic_cast<const ObstaclePlanarSDFFactorGPPose2MobileArm&>(*h[8]);
  const ObstaclePlanarSDFFactorGPPose2MobileArm gp_style(
      Symbol('x', 0), Symbol('v', 0), Symbol('x', 1), Symbol('v', 1), marm, *sdf, 0.1, 0.1,
      s.Qc_model, 0.1, 0.1 / 3);
  CHECK_NEAR(gp_style.evaluateError(start, vel, mid, vel), gp_obs.evaluateError(start, vel, mid, vel),
             0.0);

  // Settings that do not fit the robot are refused.
  TrajOptimizerSetting bad = exampleSetting();
  bad.set_Qc_model(Matrix::Identity(2, 2));
  CHECK(clamp_test::throwsWith(
      [&] { BatchTrajGraphPose2MobileArm2D(marm, *sdf, start, zero, goal, zero, bad); },
      "Qc_model must have one row per joint"));
  TrajOptimizerSetting no_qc = exampleSetting();
  no_qc.set_obs_check_inter(1);
  no_qc.Qc_model = nullptr;
  CHECK(clamp_test::throwsWith(
      [&] { BatchTrajGraphPose2MobileArm2D(marm, *sdf, start, zero, goal, zero, no_qc); },
      "Qc_model must have one row per joint"));
  CHECK(clamp_test::throwsWith(
      [&] {
        BatchTrajOptimizePose2MobileArm2D(marm, *sdf, start, zero, goal, zero, gtsam::Values(),
                                          exampleSetting());
      },
      "state 0 is missing"));
}

/// The largest |y| the base reaches over states 0..n.
double maxAbsY(const gtsam::Values& r, size_t n) {
  double m = 0.0;
  for (size_t i = 0; i <= n; ++i)
    m = std::max(m, std::abs(r.at<Pose2Vector>(Symbol('x', i)).pose().y()));
  return m;
}

/// GPMP2's MobileArm2FactorGraphExample through the planner (which, like GPMP2's, has no vehicle
/// dynamics factor): from (−1, 0, π/2) to (1, 0, π/2) past the 1 × 5 m wall between them, whose
/// ends are at y = −2.5 and 2.48.
void mobileArmExample() {
  const Pose2MobileArmModel marm = simpleTwoLinksArm();
  const auto sdf = mobileMap1();
  const Pose2Vector start(Pose2(-1, 0, M_PI / 2), vec({0, 0})), goal(Pose2(1, 0, M_PI / 2), vec({0, 0}));
  const Vector zero = Vector::Zero(5);
  const size_t N = 50;
  const gtsam::Values init = initPose2VectorTrajStraightLine(
      start.pose(), start.configuration(), goal.pose(), goal.configuration(), N);
  // The straight line runs through the wall.
  TrajOptimizerSetting s = exampleSetting();
  const double init_cost = CollisionCostPose2MobileArm2D(marm, *sdf, init, s);
  CHECK(init_cost > 10.0);

  // With GPMP2's default stopping rule (relative decrease < 1e-2) Dogleg stops after a few
  // iterations on a plateau of the error, the states still pushed sideways inside the wall; not
  // a check, only reported.
  {
    const gtsam::Values r = BatchTrajOptimizePose2MobileArm2D(marm, *sdf, start, zero, goal, zero,
                                                              init, s);
    std::cout << "MobileArm2 example, rel_thresh 1e-2: collision cost " << init_cost << " -> "
              << CollisionCostPose2MobileArm2D(marm, *sdf, r, s) << ", max |y| "
              << maxAbsY(r, N) << std::endl;
  }

  // The example's own optimiser stops as GTSAM's DoglegParams do (relative 1e-5, 100
  // iterations); with that the trajectory goes round the end of the wall.
  s.set_rel_thresh(1e-5);
  s.set_max_iter(100);
  const gtsam::Values result =
      BatchTrajOptimizePose2MobileArm2D(marm, *sdf, start, zero, goal, zero, init, s);
  CHECK(result.size() == 2 * (N + 1));
  const double cost = CollisionCostPose2MobileArm2D(marm, *sdf, result, s);
  const Pose2Vector end = result.at<Pose2Vector>(Symbol('x', N));
  const gtsam::Values dense = interpolatePose2VectorTraj(result, s.Qc_model, 0.1, 9, 0, N);
  const double dense_cost = CollisionCostPose2MobileArm2D(marm, *sdf, dense, s);
  std::cout << "MobileArm2 example, rel_thresh 1e-5: collision cost " << init_cost << " -> "
            << cost << " (" << dense_cost << " on 10x denser GP interpolation), goal error "
            << (toConfiguration(end) - toConfiguration(goal)).norm() << ", max |y| "
            << maxAbsY(result, N) << std::endl;
  CHECK(cost == 0.0);
  CHECK(dense_cost == 0.0);
  CHECK(end.equals(goal, 1e-3));
  CHECK(result.at<Pose2Vector>(Symbol('x', 0)).equals(start, 1e-3));
  CHECK(result.at<Vector>(Symbol('v', N)).norm() < 1e-3);
  CHECK(maxAbsY(result, N) > 2.5);

  // The 3D planner in the extruded map sees the same distances at z = 0: the same trajectory.
  const auto sdf3 = mobileMap1Extruded();
  CHECK(std::abs(CollisionCostPose2MobileArm3D(marm, *sdf3, init, s) - init_cost) < 1e-9);
  const gtsam::Values result3 =
      BatchTrajOptimizePose2MobileArm3D(marm, *sdf3, start, zero, goal, zero, init, s);
  CHECK(CollisionCostPose2MobileArm(marm, *sdf3, result3, s) == 0.0);
  double diff = 0.0;
  for (size_t i = 0; i <= N; ++i)
    diff = std::max(diff, (toConfiguration(result3.at<Pose2Vector>(Symbol('x', i))) -
                           toConfiguration(result.at<Pose2Vector>(Symbol('x', i))))
                              .cwiseAbs()
                              .maxCoeff());
  std::cout << "MobileArm2 example in 3D: largest difference from the 2D plan " << diff
            << std::endl;
  CHECK(diff < 1e-6);
  CHECK(BatchTrajGraphPose2MobileArm3D(marm, *sdf3, start, zero, goal, zero, s).size() ==
        4 + (N + 1) + N);

  // A bare base's collision cost: three 0.15 m spheres along its x axis, inside the wall at the
  // origin (heading along y, so all three are in it), clear of it at (−2, 0).
  BodySphereVector base_spheres;
  for (double x : {-0.2, 0.0, 0.2}) base_spheres.emplace_back(0, 0.15, Point3(x, 0, 0));
  const Pose2MobileBaseModel base(Pose2MobileBase(), base_spheres);
  gtsam::Values inside, clear;
  inside.insert(Symbol('x', 0), Pose2(0, 0, M_PI / 2));
  inside.insert(Symbol('v', 0), Vector(Vector::Zero(3)));
  clear.insert(Symbol('x', 0), Pose2(-2, 0, M_PI / 2));
  clear.insert(Symbol('v', 0), Vector(Vector::Zero(3)));
  // Each centre is on x = 0, whose nearest free node is x = 0.49 (the wall fills nodes −0.5 to
  // 0.48): signed distance −0.49, so each sphere penetrates 0.15 + 0.49 m.
  CHECK(std::abs(CollisionCostPose2MobileBase2D(base, *sdf, inside, s) - 3 * 0.64) < 1e-9);
  CHECK(std::abs(CollisionCostPose2MobileBase(base, *sdf3, inside, s) - 3 * 0.64) < 1e-9);
  CHECK(CollisionCostPose2MobileBase2D(base, *sdf, clear, s) == 0.0);
}

}  // namespace

int main() {
  modelClasses();
  graphShape();
  mobileArmExample();
  return clamp_test::finish("testMobilePlanner");
}
