// Replanning while the robot moves, from C++ alone: a planar two-link arm is planned with
// clamp::ISAM2TrajOptimizer2DArm among a ball that is out of its way; at t = 0.55 s the ball is
// seen in its path, so the state the arm is heading to (support state 6) is fixed, the obstacle
// factors from there on are replaced by ones on the new field, and ISAM2 updates the plan. The
// program fails unless the original plan hits the moved ball and the replanned one clears it.
#include <clamp/planner/ISAM2TrajOptimizer.h>

#include <gtsam/inference/Symbol.h>

#include <cmath>
#include <cstdio>
#include <memory>

using gtsam::Symbol;
using gtsam::Vector;

namespace {
// The distance to a ball of `radius` at c, sampled every 1 cm on [-1.5, 1.5]².
std::shared_ptr<const clamp::PlanarSDF> ball(const Eigen::Vector2d& c, double radius) {
  const size_t n = 301;
  std::vector<double> data(n * n);
  for (size_t j = 0; j < n; ++j)
    for (size_t i = 0; i < n; ++i)
      data[i + n * j] = (Eigen::Vector2d(-1.5 + 0.01 * i, -1.5 + 0.01 * j) - c).norm() - radius;
  return std::make_shared<const clamp::PlanarSDF>(gtsam::Point2(-1.5, -1.5), 0.01, n, n, data);
}

// The smallest body-sphere clearance from the ball over support states from..to.
double clearance(const clamp::RobotModel& arm, const gtsam::Values& v, size_t from, size_t to,
                 const Eigen::Vector2d& c, double radius) {
  double least = INFINITY;
  for (size_t i = from; i <= to; ++i) {
    const gtsam::Matrix centres = arm.sphereCenters(v.at<Vector>(Symbol('x', i)));
    for (Eigen::Index s = 0; s < centres.cols(); ++s)
      least = std::min(least, (centres.col(s).head<2>() - c).norm() - radius -
                                  arm.spheres()[s].radius);
  }
  return least;
}

// ISAM2 updates until the error settles (at most 50).
void settle(clamp::ISAM2TrajOptimizer2DArm& opt) {
  opt.update();
  for (int i = 0; i < 50; ++i) {
    const double before = opt.error();
    opt.update();
    if (std::abs(before - opt.error()) <= 1e-6 * before) return;
  }
}
}  // namespace

int main() {
  Vector a(2), zero = Vector::Zero(2);
  a << 0.5, 0.5;
  std::vector<clamp::BodySphere> spheres;
  for (size_t link = 0; link < 2; ++link)
    for (double x : {-0.5, -0.375, -0.25, -0.125, 0.0})
      spheres.push_back({link, Eigen::Vector3d(x, 0, 0), 0.05});
  const auto arm = std::make_shared<const clamp::RobotModel>(
      clamp::RobotModel::fromDH(a, zero, zero, zero, Eigen::Isometry3d::Identity(), spheres, 2));

  clamp::ISAM2TrajOptimizerSettings settings;
  settings.total_step = 20;
  settings.total_time = 2.0;
  settings.cost_sigma = 0.05;
  const size_t N = settings.total_step;
  const Vector start = (Vector(2) << -0.2, 0.9).finished();
  const Vector goal = (Vector(2) << 1.6, 0.3).finished();

  clamp::ISAM2TrajOptimizer2DArm opt(arm, ball({-0.9, -0.9}, 0.1), settings);
  opt.initFactorGraph(start, Vector::Zero(2), goal, Vector::Zero(2));
  gtsam::Values init;
  for (size_t i = 0; i <= N; ++i) {
    init.insert(Symbol('x', i), Vector(start + (goal - start) * (double(i) / N)));
    init.insert(Symbol('v', i), Vector((goal - start) / settings.total_time));
  }
  opt.initValues(init);
  settle(opt);
  const gtsam::Values plan = opt.values();

  const Eigen::Vector2d moved(0.45, 0.85);
  const double radius = 0.08;
  const size_t k = 6;  // ⌈0.55 s / 0.1 s⌉: the state the arm is heading to
  const double before = clearance(*arm, plan, k, N, moved, radius);
  opt.fixConfigAndVel(k, plan.at<Vector>(Symbol('x', k)), plan.at<Vector>(Symbol('v', k)));
  opt.changeField(ball(moved, radius), k);
  settle(opt);
  const double after = clearance(*arm, opt.values(), k, N, moved, radius);
  std::printf("clearance from the moved ball: planned %.4f m, replanned %.4f m\n", before, after);
  return before < 0.0 && after > 0.0 ? 0 : 1;
}
