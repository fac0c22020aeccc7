// GPMP2's names (the compatibility layer) against clamp's own classes: the same numbers from the
// same inputs, GPMP2's defaults, GPMP2's optimisation loop, and the C++ dataset fields.
#include "check.h"

#include <clamp/gp/GaussianProcessInterpolatorLinear.h>
#include <clamp/gp/GaussianProcessPriorLinear.h>
#include <clamp/kinematics/ArmModel.h>
#include <clamp/kinematics/GaussianPriorWorkspacePosition.h>
#include <clamp/kinematics/GaussianPriorWorkspacePositionArm.h>
#include <clamp/kinematics/GoalFactorArm.h>
#include <clamp/kinematics/PointRobotModel.h>
#include <clamp/obstacle/Datasets.h>
#include <clamp/obstacle/ObstaclePlanarSDFFactorArm.h>
#include <clamp/obstacle/ObstaclePlanarSDFFactorGPArm.h>
#include <clamp/obstacle/ObstacleSDFFactorArm.h>
#include <clamp/obstacle/ObstacleSDFFactorGPArm.h>
#include <clamp/planner/BatchTrajOptimizer.h>
#include <clamp/planner/TrajOptimizerSetting.h>
#include <clamp/planner/TrajUtils.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <cmath>
#include <random>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Symbol;
using gtsam::Values;
using gtsam::Vector;

namespace {

Vector vec(std::initializer_list<double> v) {
  Vector out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

// A 3-dof spatial arm with a base offset and θ bias, spheres on every link.
ArmModel spatialArm() {
  const Arm arm(3, vec({0.1, 0.4, 0.3}), vec({M_PI / 2, 0.0, -M_PI / 2}), vec({0.3, 0.0, 0.05}),
                gtsam::Pose3(gtsam::Rot3::Rz(0.3), gtsam::Point3(0.1, -0.2, 0.05)),
                vec({0.1, -0.2, 0.0}));
  BodySphereVector spheres{BodySphere(0, 0.05, gtsam::Point3(0, 0, 0)),
                           BodySphere(1, 0.05, gtsam::Point3(-0.2, 0, 0)),
                           BodySphere(2, 0.04, gtsam::Point3(0, 0, 0))};
  return ArmModel(arm, spheres);
}

ArmModel planarArm() {
  const Vector zero = Vector::Zero(3);
  const Arm arm(3, vec({0.5, 0.5, 0.5}), zero, zero);
  BodySphereVector spheres;
  for (size_t link = 0; link < 3; ++link)
    for (double x : {-0.4, -0.2, 0.0}) spheres.push_back(BodySphere(link, 0.05, gtsam::Point3(x, 0, 0)));
  return ArmModel(arm, spheres);
}

// Distance to a ball of radius 0.3 at c, on a grid.
SignedDistanceField ballField3(const Eigen::Vector3d& c) {
  const size_t n = 61;
  const double cell = 0.05;
  std::vector<double> data(n * n * n);
  for (size_t k = 0; k < n; ++k)
    for (size_t j = 0; j < n; ++j)
      for (size_t i = 0; i < n; ++i)
        data[i + n * (j + n * k)] =
            (Eigen::Vector3d(-1.5 + i * cell, -1.5 + j * cell, -1.5 + k * cell) - c).norm() - 0.3;
  return SignedDistanceField(gtsam::Point3(-1.5, -1.5, -1.5), cell, n, n, n, data);
}

PlanarSDF ballField2(const Eigen::Vector2d& c) {
  const size_t n = 81;
  const double cell = 0.05;
  std::vector<double> data(n * n);
  for (size_t j = 0; j < n; ++j)
    for (size_t i = 0; i < n; ++i)
      data[i + n * j] = (Eigen::Vector2d(-2.0 + i * cell, -2.0 + j * cell) - c).norm() - 0.3;
  return PlanarSDF(gtsam::Point2(-2.0, -2.0), cell, n, n, data);
}

// The wrapper `w` and clamp's factor `f` give the same error and Jacobian, and the Jacobian
// matches central differences.
template <class W, class F>
void sameUnary(const W& w, const F& f, const Vector& q, double tol) {
  Matrix Hw, Hf;
  const Vector ew = w.evaluateError(q, Hw), ef = f.evaluateError(q, Hf);
  CHECK(ew == ef);
  CHECK(Hw == Hf);
  CHECK_NEAR(Hw, clamp_test::centralDifference([&](const Vector& x) { return w.evaluateError(x); }, q),
             tol);
  CHECK(w.noiseModel()->equals(*f.noiseModel()));
}

template <class W, class F>
void sameFourWay(const W& w, const F& f, const Vector& q1, const Vector& v1, const Vector& q2,
                 const Vector& v2, double tol) {
  Matrix W1, W2, W3, W4, F1, F2, F3, F4;
  const Vector ew = w.evaluateError(q1, v1, q2, v2, W1, W2, W3, W4);
  const Vector ef = f.evaluateError(q1, v1, q2, v2, F1, F2, F3, F4);
  CHECK(ew == ef);
  CHECK(W1 == F1 && W2 == F2 && W3 == F3 && W4 == F4);
  CHECK_NEAR(W1, clamp_test::centralDifference([&](const Vector& x) { return w.evaluateError(x, v1, q2, v2); }, q1), tol);
  CHECK_NEAR(W2, clamp_test::centralDifference([&](const Vector& x) { return w.evaluateError(q1, x, q2, v2); }, v1), tol);
  CHECK_NEAR(W3, clamp_test::centralDifference([&](const Vector& x) { return w.evaluateError(q1, v1, x, v2); }, q2), tol);
  CHECK_NEAR(W4, clamp_test::centralDifference([&](const Vector& x) { return w.evaluateError(q1, v1, q2, x); }, v2), tol);
}

void settingDefaults() {
  const TrajOptimizerSetting s(7);
  CHECK(s.dof == 7 && s.total_step == 10 && s.total_time == 1.0);
  CHECK(s.conf_prior_model->equals(*gtsam::noiseModel::Isotropic::Sigma(7, 1e-4)));
  CHECK(s.vel_prior_model->equals(*gtsam::noiseModel::Isotropic::Sigma(7, 1e-4)));
  CHECK(s.epsilon == 0.2 && s.cost_sigma == 0.1 && s.obs_check_inter == 5);
  CHECK(getQc(s.Qc_model) == Matrix::Identity(7, 7));
  CHECK(s.opt_type == TrajOptimizerSetting::Dogleg);
  CHECK(s.rel_thresh == 1e-2 && s.max_iter == 50);
  CHECK(s.final_iter_no_increase && !s.flag_pos_limit && !s.flag_vel_limit);
  TrajOptimizerSetting t(2);
  t.set_Qc_model(vec({2.0, 3.0}).asDiagonal());
  CHECK_NEAR(getQc(t.Qc_model), Matrix(vec({2.0, 3.0}).asDiagonal()), 1e-12);
  t.set_flag_limit(true);
  CHECK(t.flag_pos_limit && t.flag_vel_limit);
  t.setLM();
  CHECK(t.opt_type == TrajOptimizerSetting::LM);
}

void armModelIsClampsModel() {
  const ArmModel arm = spatialArm();
  const RobotModel direct = RobotModel::fromDH(
      vec({0.1, 0.4, 0.3}), vec({M_PI / 2, 0.0, -M_PI / 2}), vec({0.3, 0.0, 0.05}),
      vec({0.1, -0.2, 0.0}),
      Eigen::Isometry3d(gtsam::Pose3(gtsam::Rot3::Rz(0.3), gtsam::Point3(0.1, -0.2, 0.05)).matrix()),
      {{0, Eigen::Vector3d(0, 0, 0), 0.05}, {1, Eigen::Vector3d(-0.2, 0, 0), 0.05}, {2, Eigen::Vector3d(0, 0, 0), 0.04}});
  const Vector q = vec({0.3, -0.7, 1.1});
  std::vector<Matrix> Jd;
  const Matrix cd = direct.sphereCenters(q, &Jd);
  CHECK(arm.sphereCentersMat(q) == cd);
  std::vector<gtsam::Point3> c;
  std::vector<Matrix> J;
  arm.sphereCenters(q, c, J);
  CHECK(c.size() == 3 && J.size() == 3);
  for (size_t s = 0; s < 3; ++s) {
    CHECK(c[s] == gtsam::Point3(cd.col(static_cast<Eigen::Index>(s))));
    CHECK(J[s] == Jd[s]);
    Matrix Js;
    CHECK(arm.sphereCenter(s, q, Js) == c[s] && Js == Jd[s]);
  }
  CHECK(arm.dof() == 3 && arm.nr_body_spheres() == 3 && arm.sphere_link_id(1) == 1);
  CHECK(arm.sphere_radius(2) == 0.04 && arm.sphere_center_wrt_link(1) == gtsam::Point3(-0.2, 0, 0));
  const std::vector<Eigen::Isometry3d> poses = direct.linkPoses(q);
  const Matrix fk = arm.fk_model().forwardKinematicsPosition(q);
  for (size_t i = 0; i < 3; ++i) CHECK(fk.col(static_cast<Eigen::Index>(i)) == poses[i].translation());
  CHECK(clamp_test::throwsWith([] { Arm(3, vec({0.1, 0.2}), vec({0, 0, 0}), vec({0, 0, 0})); }, "3 entries"));
  CHECK(clamp_test::throwsWith([] { ArmModel(Arm(1, vec({0.1}), vec({0}), vec({0})), {BodySphere(1, 0.1, gtsam::Point3(0, 0, 0))}); },
                               "link out of range"));
}

void pointRobot() {
  const PointRobotModel robot(PointRobot(3, 1), {BodySphere(0, 0.1, gtsam::Point3(0.1, 0, 0)),
                                                 BodySphere(0, 0.2, gtsam::Point3(0, 0, -0.1))});
  const Vector q = vec({0.5, -0.3, 0.2});
  const Matrix c = robot.sphereCentersMat(q);
  CHECK_NEAR(c.col(0), Vector(vec({0.6, -0.3, 0.2})), 1e-15);
  CHECK_NEAR(c.col(1), Vector(vec({0.5, -0.3, 0.1})), 1e-15);
  CHECK(robot.dof() == 3 && robot.nr_body_spheres() == 2 && robot.sphere_link_id(1) == 0);
  std::vector<gtsam::Point3> centers;
  std::vector<Matrix> J;
  robot.sphereCenters(q, centers, J);
  CHECK_NEAR(J[0], Matrix(Matrix::Identity(3, 3)), 1e-15);
  CHECK(clamp_test::throwsWith([] { PointRobot(4, 1); }, "dof must be 2 or 3"));
}

void obstacleFactorsAreClampsFactors() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const auto random = [&](size_t n) {
    Vector v(static_cast<Eigen::Index>(n));
    for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = u(rng);
    return v;
  };
  const ArmModel arm = spatialArm();
  const SignedDistanceField field = ballField3(Eigen::Vector3d(0.35, 0.1, 0.3));
  const auto shared = shareOrBorrow(field);
  const Matrix Qc = vec({1.0, 0.5, 2.0}).asDiagonal();
  const auto Qc_model = gtsam::noiseModel::Gaussian::Covariance(Qc);
  const ObstacleSDFFactorArm w(Symbol('x', 0), arm, field, 0.1, 0.3);
  const ObstacleSDFFactor f(Symbol('x', 0), arm.robotModel(), shared, 0.1, 0.3);
  const ObstacleSDFFactorGPArm wgp(1, 2, 3, 4, arm, field, 0.1, 0.3, Qc_model, 0.2, 0.07);
  const ObstacleSDFFactorGP fgp(1, 2, 3, 4, arm.robotModel(), shared, 0.1, 0.3, Qc, 0.2, 0.07);
  const ArmModel flat = planarArm();
  const PlanarSDF field2 = ballField2(Eigen::Vector2d(0.6, 0.5));
  const ObstaclePlanarSDFFactorArm w2(0, flat, field2, 0.05, 0.2);
  const ObstaclePlanarSDFFactor f2(0, flat.robotModel(), shareOrBorrow(field2), 0.05, 0.2);
  const ObstaclePlanarSDFFactorGPArm w2gp(1, 2, 3, 4, flat, field2, 0.05, 0.2, Qc_model, 0.2, 0.13);
  const ObstaclePlanarSDFFactorGP f2gp(1, 2, 3, 4, flat.robotModel(), shareOrBorrow(field2), 0.05, 0.2, Qc, 0.2, 0.13);
  size_t active = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Vector q = random(3), q2 = random(3), v1 = random(3), v2 = random(3);
    active += (w.evaluateError(q).array() > 0).count() + (w2.evaluateError(q).array() > 0).count();
    sameUnary(w, f, q, 1e-5);
    sameUnary(w2, f2, q, 1e-5);
    sameFourWay(wgp, fgp, q, v1, q2, v2, 1e-5);
    sameFourWay(w2gp, f2gp, q, v1, q2, v2, 1e-5);
  }
  CHECK(active > 20);  // the comparisons saw the hinge active, not only zeros
  // A field a shared_ptr owns is shared by the factor (the graph cannot dangle); a plain one is
  // only referred to.
  auto owned = std::make_shared<SignedDistanceField>(ballField3(Eigen::Vector3d(0.35, 0.1, 0.3)));
  const std::weak_ptr<SignedDistanceField> watch = owned;
  const Vector q0 = vec({0.3, -0.7, 1.1});
  const ObstacleSDFFactorArm sharing(0, arm, *owned, 0.1, 0.3);
  const ObstacleSDFFactorGPArm sharingGP(1, 2, 3, 4, arm, *owned, 0.1, 0.3, Qc_model, 0.2, 0.07);
  CHECK(owned.use_count() == 3);
  owned.reset();
  CHECK(!watch.expired());
  CHECK(sharing.evaluateError(q0) == w.evaluateError(q0));
  CHECK(shareOrBorrow(field).use_count() == 0 && shareOrBorrow(field).get() == &field);
  // A clone is the GPMP2-named type and evaluates the same.
  const auto c = w.clone();
  CHECK(dynamic_cast<const ObstacleSDFFactorArm*>(c.get()) != nullptr);
}

void workspaceFactors() {
  const ArmModel arm = spatialArm();
  const Vector q = vec({0.4, 0.2, -0.9});
  const gtsam::Point3 target(0.2, 0.1, 0.4);
  const auto noise = gtsam::noiseModel::Isotropic::Sigma(3, 0.01);
  const std::vector<Eigen::Isometry3d> poses = arm.model().linkPoses(q);
  for (int joint = 0; joint < 3; ++joint) {
    const GaussianPriorWorkspacePositionArm w(0, arm, joint, target, noise);
    CHECK_NEAR(w.evaluateError(q), Vector(poses[static_cast<size_t>(joint)].translation() - target), 1e-14);
    Matrix H;
    w.evaluateError(q, H);
    CHECK_NEAR(H, clamp_test::centralDifference([&](const Vector& x) { return w.evaluateError(x); }, q), 1e-6);
  }
  // The last link is clamp's end effector: the same factor as clamp's.
  const GaussianPriorWorkspacePositionArm last(0, arm, 2, target, noise);
  const GaussianPriorWorkspacePosition clamp_prior(0, arm.robotModel(), target, noise);
  sameUnary(last, clamp_prior, q, 1e-6);
  const GoalFactorArm goal(0, noise, arm.fk_model(), target);
  sameUnary(goal, clamp_prior, q, 1e-6);
  CHECK(clamp_test::throwsWith([&] { GaussianPriorWorkspacePositionArm(0, arm, 3, target, noise); },
                               "joint 3 is not a link"));
}

void trajUtils() {
  const Vector a = vec({0.0, 1.0}), b = vec({1.0, -1.0});
  const Values init = initArmTrajStraightLine(a, b, 4);
  CHECK(init.size() == 10);
  CHECK(init.at<Vector>(Symbol('x', 0)) == a && init.at<Vector>(Symbol('x', 4)) == b);
  CHECK_NEAR(init.at<Vector>(Symbol('x', 1)), Vector(vec({0.25, 0.5})), 1e-15);
  for (size_t i = 0; i <= 4; ++i) CHECK_NEAR(init.at<Vector>(Symbol('v', i)), Vector(vec({0.25, -0.5})), 1e-15);
  const auto Qc_model = gtsam::noiseModel::Unit::Create(2);
  const Values dense = interpolateArmTraj(init, Qc_model, 0.5, 3);
  CHECK(dense.size() == 2 * (4 * 4 + 1));
  CHECK(dense.at<Vector>(Symbol('x', 4)) == init.at<Vector>(Symbol('x', 1)));
  const GaussianProcessInterpolatorLinear gp(Qc_model, 0.5, 0.25);
  CHECK(dense.at<Vector>(Symbol('x', 6)) ==
        gp.interpolatePose(init.at<Vector>(Symbol('x', 1)), init.at<Vector>(Symbol('v', 1)),
                           init.at<Vector>(Symbol('x', 2)), init.at<Vector>(Symbol('v', 2))));
  const Values part = interpolateArmTraj(init, Qc_model, 0.5, 1, 1, 3);
  CHECK(part.size() == 2 * 5 && part.at<Vector>(Symbol('x', 4)) == init.at<Vector>(Symbol('x', 3)));
  CHECK(clamp_test::throwsWith([&] { initArmTrajStraightLine(a, vec({1.0}), 4); }, "differ in size"));
}

// GPMP2's graph, built by hand from clamp's own factors.
gtsam::NonlinearFactorGraph handBuilt(const ArmModel& arm, const SignedDistanceField& field,
                                      const Vector& qa, const Vector& qb,
                                      const TrajOptimizerSetting& s) {
  gtsam::NonlinearFactorGraph g;
  const double dt = s.total_time / s.total_step;
  const Vector zero = Vector::Zero(static_cast<Eigen::Index>(arm.dof()));
  for (size_t i = 0; i <= s.total_step; ++i) {
    if (i == 0 || i == s.total_step) {
      g.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('x', i), i == 0 ? qa : qb, s.conf_prior_model);
      g.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', i), zero, s.vel_prior_model);
    }
    g.emplace_shared<ObstacleSDFFactor>(Symbol('x', i), arm.robotModel(), shareOrBorrow(field), s.cost_sigma, s.epsilon);
    if (i > 0) {
      for (size_t j = 1; j <= s.obs_check_inter; ++j)
        g.emplace_shared<ObstacleSDFFactorGP>(Symbol('x', i - 1), Symbol('v', i - 1), Symbol('x', i),
                                              Symbol('v', i), arm.robotModel(), shareOrBorrow(field),
                                              s.cost_sigma, s.epsilon, getQc(s.Qc_model), dt,
                                              j * dt / (s.obs_check_inter + 1));
      g.emplace_shared<GaussianProcessPriorLinear>(Symbol('x', i - 1), Symbol('v', i - 1), Symbol('x', i),
                                                   Symbol('v', i), dt, getQc(s.Qc_model));
    }
  }
  return g;
}

void batchPlanner() {
  const ArmModel arm = spatialArm();
  const SignedDistanceField field = ballField3(Eigen::Vector3d(0.35, 0.1, 0.3));
  const Vector qa = vec({-1.0, 0.3, 0.2}), qb = vec({1.2, -0.4, 0.6}), zero = Vector::Zero(3);
  TrajOptimizerSetting s(3);
  s.set_total_step(6);
  s.set_total_time(1.5);
  s.set_obs_check_inter(3);
  s.set_epsilon(0.1);
  s.set_cost_sigma(0.05);
  s.setLM();
  const auto graph = BatchTrajGraph3DArm(arm, field, qa, zero, qb, zero, s);
  const auto hand = handBuilt(arm, field, qa, qb, s);
  CHECK(graph.size() == 4 + 7 + 6 * 3 + 6 && graph.size() == hand.size());
  const Values init = initArmTrajStraightLine(qa, qb, 6);
  CHECK(graph.error(init) > 1.0);
  CHECK(std::fabs(graph.error(init) - hand.error(init)) <= 1e-9 * hand.error(init));
  for (size_t k = 0; k < graph.size(); ++k)
    CHECK(std::fabs(graph.at(k)->error(init) - hand.at(k)->error(init)) <= 1e-12 * (1 + hand.at(k)->error(init)));
  const Values result = BatchTrajOptimize3DArm(arm, field, qa, zero, qb, zero, init, s);
  CHECK(graph.error(result) < 1e-2 * graph.error(init));
  CHECK(result.at<Vector>(Symbol('x', 6)).isApprox(qb, 1e-3));
  // The collision cost is the sum of the ε = 0 hinge errors over the states.
  double cost = 0;
  const ObstacleSDFFactor eps0(0, arm.robotModel(), shareOrBorrow(field), s.cost_sigma, 0.0);
  for (size_t i = 0; i <= 6; ++i) cost += eps0.evaluateError(init.at<Vector>(Symbol('x', i))).sum();
  CHECK(cost > 0.0 && CollisionCost3DArm(arm, field, init, s) == cost);
  CHECK(clamp_test::throwsWith([&] {
          TrajOptimizerSetting bad(4);
          BatchTrajOptimize3DArm(arm, field, qa, zero, qb, zero, init, bad);
        }, "setting.conf_prior_model"));
  CHECK(clamp_test::throwsWith([&] {
          BatchTrajOptimize3DArm(arm, field, qa, zero, qb, zero, initArmTrajStraightLine(qa, qb, 5), s);
        }, "state 6 is missing"));
  // 2D: the planar planner builds its graph from the planar factors.
  const ArmModel flat = planarArm();
  const PlanarSDF field2 = ballField2(Eigen::Vector2d(0.6, 0.5));
  const auto g2 = BatchTrajGraph2DArm(flat, field2, qa, zero, qb, zero, s);
  CHECK(g2.size() == graph.size());
  const Values r2 = BatchTrajOptimize2DArm(flat, field2, qa, zero, qb, zero, init, s);
  CHECK(g2.error(r2) < g2.error(init));
  CHECK(CollisionCost2DArm(flat, field2, r2, s) >= 0.0);
}

// e(x) = atan(x): Gauss–Newton from x = 1.5 steps to about −1.69, where |atan| is larger.
class AtanFactor : public gtsam::NoiseModelFactor1<Vector> {
 public:
  explicit AtanFactor(gtsam::Key k) : gtsam::NoiseModelFactor1<Vector>(gtsam::noiseModel::Unit::Create(1), k) {}
  Vector evaluateError(const Vector& x, OptionalJacobian H = CLAMP_NO_JACOBIAN) const override {
    if (H) *H = Matrix::Constant(1, 1, 1.0 / (1.0 + x(0) * x(0)));
    return Vector::Constant(1, std::atan(x(0)));
  }
  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new AtanFactor(*this));
  }
};

void optimizeRevertsAnIncrease() {
  gtsam::NonlinearFactorGraph g;
  g.emplace_shared<AtanFactor>(0);
  Values init;
  init.insert(0, vec({1.5}));
  TrajOptimizerSetting s(1);
  s.setGaussNewton();
  const double x1 = 1.5 - std::atan(1.5) * (1 + 1.5 * 1.5);
  CHECK(std::fabs(std::atan(x1)) > std::atan(1.5));  // the step raises the error
  const Values kept = optimize(g, init, s, true);
  CHECK(kept.at<Vector>(0)(0) == 1.5);
  const Values raw = optimize(g, init, s, false);
  CHECK(std::fabs(raw.at<Vector>(0)(0) - x1) < 1e-12);
  // A decreasing run is returned as GTSAM leaves it.
  Values near;
  near.insert(0, vec({0.5}));
  CHECK(std::fabs(optimize(g, near, s).at<Vector>(0)(0)) < 1e-3);
  s.set_max_iter(0);
  CHECK(optimize(g, init, s).at<Vector>(0)(0) == 1.5);
}

// Squared distance to the nearest cell with flag `site`, by brute force.
std::vector<double> bruteForce(const std::vector<uint8_t>& m, size_t nx, size_t ny, size_t nz, bool site,
                               double cell) {
  std::vector<double> out(m.size(), std::numeric_limits<double>::infinity());
  for (size_t a = 0; a < m.size(); ++a)
    for (size_t b = 0; b < m.size(); ++b)
      if ((m[b] != 0) == site) {
        const double dx = double(a % nx) - double(b % nx), dy = double((a / nx) % ny) - double((b / nx) % ny),
                     dz = double(a / (nx * ny)) - double(b / (nx * ny));
        out[a] = std::min(out[a], dx * dx + dy * dy + dz * dz);
      }
  for (size_t a = 0; a < m.size(); ++a) out[a] = std::sqrt(out[a]) * cell;
  return out;
}

void gpmp2FieldConstructor() {
  // GPMP2's (origin, cell, rows, cols, z) + initFieldData equals the layer-matrix constructor.
  std::vector<Matrix> layers;
  for (int z = 0; z < 3; ++z) layers.push_back(Matrix::Random(4, 5));
  const gtsam::Point3 origin(-0.3, 0.2, 0.1);
  const SignedDistanceField whole(origin, 0.1, layers);
  SignedDistanceField filled(origin, 0.1, 4, 5, 3);
  CHECK(filled.x_count() == 5 && filled.y_count() == 4 && filled.z_count() == 3);
  for (size_t z = 0; z < 3; ++z) filled.initFieldData(z, layers[z]);
  CHECK(filled.data() == whole.data());
  const gtsam::Point3 p(-0.13, 0.41, 0.27);
  CHECK(filled.getSignedDistance(p) == whole.getSignedDistance(p));
  CHECK(clamp_test::throwsWith([&] { filled.initFieldData(3, layers[0]); }, "z layer 3 out of range"));
  CHECK(clamp_test::throwsWith([&] { filled.initFieldData(0, Matrix::Zero(5, 4)); }, "4 (rows, y) x 5"));
  CHECK(clamp_test::throwsWith([&] { SignedDistanceField(origin, 0.1, 0, 5, 3); }, "no nodes"));
}

void datasets() {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 6; ++trial) {
    const size_t nx = 4 + trial, ny = 7 - trial / 2, nz = 3 + trial % 3;
    std::vector<uint8_t> m(nx * ny * nz);
    for (auto& c : m) c = (rng() % 5 == 0) ? 1 : 0;
    m[0] = 1;
    m[1] = 0;
    const std::vector<double> f = signedDistanceField3D(m, nx, ny, nz, 0.05);
    const std::vector<double> occ = bruteForce(m, nx, ny, nz, true, 0.05), fre = bruteForce(m, nx, ny, nz, false, 0.05);
    for (size_t i = 0; i < m.size(); ++i) CHECK(std::fabs(f[i] - (occ[i] - fre[i])) < 1e-12);
  }
  CHECK(signedDistanceField3D(std::vector<uint8_t>(8, 0), 2, 2, 2, 0.1) == std::vector<double>(8, 1000.0));
  CHECK(signedDistanceField3D(std::vector<uint8_t>(8, 1), 2, 2, 2, 0.1) == std::vector<double>(8, -1000.0));
  CHECK(clamp_test::throwsWith([] { generate3Ddataset("WAMDesk"); }, "known: WAMDeskDataset"));
  CHECK(clamp_test::throwsWith([] { signedDistanceField3D(std::vector<uint8_t>(7), 2, 2, 2, 0.1); }, "nx·ny·nz"));
  // GPMP2's datasets, cell for cell the Rust side's (tests/field_cpp_agreement.rs asserts the
  // same digests of clamp::scene::datasets' fields).
  const Dataset3D wam = generate3Ddataset("WAMDeskDataset");
  CHECK(wam.cols == 300 && wam.rows == 300 && wam.z == 300 && wam.occupiedCount() == 325160);
  const auto field = datasetSDF(wam);
  CHECK(fieldDigest(field->data()) == 0x1a87dc206efef58aULL);
  CHECK(std::fabs(field->getSignedDistance(gtsam::Point3(0, 0, 0)) - 0.442831797) < 5e-10);
  CHECK(std::fabs(field->getSignedDistance(gtsam::Point3(0.4, 0.5, 0)) - 0.09) < 1e-12);
  CHECK(std::fabs(field->getSignedDistance(gtsam::Point3(1, -0.1, -0.1)) + 0.02) < 1e-12);
  const Dataset3D small = generate3Ddataset("smalldemo");
  CHECK(small.occupiedCount() == 19 * 19 * 19);
  CHECK(fieldDigest(datasetSDF(small)->data()) == 0x0fd63b3b7986599bULL);
}

}  // namespace

int main() {
  settingDefaults();
  armModelIsClampsModel();
  pointRobot();
  obstacleFactorsAreClampsFactors();
  workspaceFactors();
  trajUtils();
  batchPlanner();
  optimizeRevertsAnIncrease();
  gpmp2FieldConstructor();
  datasets();
  return clamp_test::finish("testGpmp2Compat");
}
