// clamp::ISAM2TrajOptimizer: plans a planar two-link arm, then replans it from a fixed state when
// a ball moves into its path and when the goal changes; ISAM2's answer is checked against a
// batch optimisation of the same graph.
#include "check.h"

#include <clamp/planner/ISAM2TrajOptimizer.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>

#include <cmath>
#include <iostream>
#include <memory>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Symbol;
using gtsam::Vector;

namespace {
std::shared_ptr<const RobotModel> twoLinkArm() {
  Vector a(2), zero = Vector::Zero(2);
  a << 0.5, 0.5;
  std::vector<BodySphere> spheres;
  for (size_t link = 0; link < 2; ++link)
    for (double x : {-0.5, -0.375, -0.25, -0.125, 0.0})
      spheres.push_back({link, Eigen::Vector3d(x, 0, 0), 0.05});
  return std::make_shared<const RobotModel>(
      RobotModel::fromDH(a, zero, zero, zero, Eigen::Isometry3d::Identity(), spheres, 2));
}

// The distance to a ball of `radius` at c, sampled every 1 cm on [-1.5, 1.5]².
std::shared_ptr<const PlanarSDF> ball(const Eigen::Vector2d& c, double radius) {
  const size_t n = 301;
  std::vector<double> data(n * n);
  for (size_t j = 0; j < n; ++j)
    for (size_t i = 0; i < n; ++i)
      data[i + n * j] = (Eigen::Vector2d(-1.5 + 0.01 * i, -1.5 + 0.01 * j) - c).norm() - radius;
  return std::make_shared<const PlanarSDF>(gtsam::Point2(-1.5, -1.5), 0.01, n, n, data);
}

Vector vec2(double a, double b) { return (Vector(2) << a, b).finished(); }

// The smallest sphere-surface distance to the ball over the support states from `from` on.
double clearance(const RobotModel& arm, const gtsam::Values& v, size_t from, size_t to,
                 const Eigen::Vector2d& c, double radius) {
  double least = INFINITY;
  for (size_t i = from; i <= to; ++i) {
    const Matrix centres = arm.sphereCenters(v.at<Vector>(Symbol('x', i)));
    for (Eigen::Index s = 0; s < centres.cols(); ++s) {
      const double d = (centres.col(s).head<2>() - c).norm() - radius - arm.spheres()[s].radius;
      least = std::min(least, d);
    }
  }
  return least;
}

// Updates until the error stops decreasing by 1e-9 relative; returns the updates made.
template <class OPT>
int iterate(OPT& opt, int most) {
  opt.update();
  double error = opt.error();
  for (int i = 1; i < most; ++i) {
    opt.update();
    const double next = opt.error();
    if (std::abs(error - next) <= 1e-9 * error) return i + 1;
    error = next;
  }
  return most;
}
}  // namespace

int main() {
  const auto arm = twoLinkArm();
  ISAM2TrajOptimizerSettings s;
  s.total_step = 20;
  s.total_time = 2.0;
  s.cost_sigma = 0.05;
  s.relinearize_threshold = 1e-5;
  const size_t N = s.total_step;
  const Vector start = vec2(-0.2, 0.9), goal = vec2(1.6, 0.3), rest = Vector::Zero(2);

  // Bad input is refused with the setting's name.
  {
    ISAM2TrajOptimizerSettings bad = s;
    bad.total_time = -1.0;
    CHECK(clamp_test::throwsWith([&] { ISAM2TrajOptimizer2DArm(arm, ball({-0.9, -0.9}, 0.1), bad); },
                                 "total_time"));
    ISAM2TrajOptimizer2DArm opt(arm, ball({-0.9, -0.9}, 0.1), s);
    CHECK(clamp_test::throwsWith([&] { opt.update(); }, "initFactorGraph"));
    opt.initFactorGraph(start, rest, goal, rest);
    CHECK(clamp_test::throwsWith([&] { opt.fixConfigAndVel(21, start, rest); }, "out of range"));
    CHECK(clamp_test::throwsWith([&] { opt.changeGoalConfigAndVel(Vector::Zero(3), rest); },
                                 "goal_conf has 3 values"));
  }

  // Plan among a ball far behind the arm, from the straight line.
  ISAM2TrajOptimizer2DArm opt(arm, ball({-0.9, -0.9}, 0.1), s);
  opt.initFactorGraph(start, rest, goal, rest);
  gtsam::Values init;
  for (size_t i = 0; i <= N; ++i) {
    const double r = static_cast<double>(i) / N;
    init.insert(Symbol('x', i), Vector(start + r * (goal - start)));
    init.insert(Symbol('v', i), Vector((goal - start) / s.total_time));
  }
  opt.initValues(init);
  iterate(opt, 50);
  const gtsam::Values plan = opt.values();
  CHECK_NEAR(plan.at<Vector>(Symbol('x', N)), goal, 1e-3);

  // The ball moves into the path: the planned trajectory now collides from state 6 on.
  const Eigen::Vector2d moved(0.45, 0.85);
  const double radius = 0.08;
  CHECK(clearance(*arm, plan, 6, N, moved, radius) < -0.02);
  const size_t k = 6;
  opt.fixConfigAndVel(k, plan.at<Vector>(Symbol('x', k)), plan.at<Vector>(Symbol('v', k)));
  opt.changeField(ball(moved, radius), k);
  const int updates = iterate(opt, 50);
  CHECK(updates < 50);
  const gtsam::Values replanned = opt.values();
  CHECK(clearance(*arm, replanned, k, N, moved, radius) > 0.05);
  CHECK_NEAR(replanned.at<Vector>(Symbol('x', k)), plan.at<Vector>(Symbol('x', k)), 1e-3);
  CHECK_NEAR(replanned.at<Vector>(Symbol('x', N)), goal, 1e-3);

  // ISAM2's estimate is the optimum of the graph it holds: a batch LM from it barely moves it.
  gtsam::NonlinearFactorGraph held;
  for (const auto& f : opt.isam().getFactorsUnsafe())
    if (f) held.push_back(f);
  gtsam::LevenbergMarquardtParams lm;
  lm.setRelativeErrorTol(1e-10);
  lm.setMaxIterations(100);
  const gtsam::Values batch = gtsam::LevenbergMarquardtOptimizer(held, replanned, lm).optimize();
  double moved_by = 0.0;
  for (size_t i = k; i <= N; ++i)
    moved_by = std::max(moved_by, (batch.at<Vector>(Symbol('x', i)) -
                                   replanned.at<Vector>(Symbol('x', i))).cwiseAbs().maxCoeff());
  std::cerr << "batch LM moved ISAM2's estimate by " << moved_by << " rad; errors "
            << held.error(replanned) << " -> " << held.error(batch) << "\n";
  CHECK(moved_by < 1e-4);

  // A new goal: its priors replace the old ones.
  const Vector goal2 = vec2(1.5, 0.45);
  const size_t before = opt.isam().getFactorsUnsafe().nrFactors();
  opt.changeGoalConfigAndVel(goal2, rest);
  iterate(opt, 50);
  CHECK_NEAR(opt.values().at<Vector>(Symbol('x', N)), goal2, 1e-3);
  CHECK(opt.isam().getFactorsUnsafe().nrFactors() == before);
  CHECK(clearance(*arm, opt.values(), k, N, moved, radius) > 0.0);

  // A state estimate pulls its state.
  const Vector estimate = opt.values().at<Vector>(Symbol('x', 15)) + vec2(0.05, -0.05);
  opt.addPoseEstimate(15, estimate, Matrix::Identity(2, 2) * 1e-6);
  iterate(opt, 50);
  CHECK_NEAR(opt.values().at<Vector>(Symbol('x', 15)), estimate, 5e-3);
  return clamp_test::finish("testISAM2TrajOptimizer");
}
