// A 2-dof trajectory between two joint states at rest, planned with clamp's constant-velocity GP
// prior and GTSAM's Levenberg-Marquardt: GPMP2's free-space planning graph, from C++ alone.
// Prints the trajectory and exits non-zero if it misses the closed-form (cubic) answer.
#include <clamp/gp/GaussianProcessPriorLinear.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <cmath>
#include <cstdio>

using gtsam::Symbol;
using gtsam::Vector;

int main() {
  const size_t dof = 2, steps = 10;
  const double total_time = 1.0, dt = total_time / steps;
  Vector start(dof), goal(dof);
  start << 0.0, 0.5;
  goal << 1.0, -0.5;
  const Vector rest = Vector::Zero(dof);

  gtsam::NonlinearFactorGraph graph;
  auto fix = gtsam::noiseModel::Isotropic::Sigma(dof, 1e-6);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('x', 0), start, fix);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', 0), rest, fix);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('x', steps), goal, fix);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', steps), rest, fix);
  for (size_t i = 0; i < steps; ++i) {
    graph.emplace_shared<clamp::GaussianProcessPriorLinear>(
        Symbol('x', i), Symbol('v', i), Symbol('x', i + 1), Symbol('v', i + 1), dt,
        gtsam::Matrix::Identity(dof, dof));
  }

  gtsam::Values init;
  for (size_t i = 0; i <= steps; ++i) {
    const double s = static_cast<double>(i) / steps;
    init.insert(Symbol('x', i), Vector((1 - s) * start + s * goal));
    init.insert(Symbol('v', i), Vector((goal - start) / steps));
  }
  const gtsam::Values result = gtsam::LevenbergMarquardtOptimizer(graph, init).optimize();

  // Rest-to-rest minimum-acceleration motion: q(s) = start + (goal − start)(3s² − 2s³).
  double worst = 0.0;
  std::printf("t");
  for (size_t j = 1; j <= dof; ++j) std::printf(",q%zu", j);
  std::printf("\n");
  for (size_t i = 0; i <= steps; ++i) {
    const double s = static_cast<double>(i) / steps;
    const Vector q = result.at<Vector>(Symbol('x', i));
    const Vector cubic = start + (goal - start) * (3 * s * s - 2 * s * s * s);
    worst = std::max(worst, (q - cubic).cwiseAbs().maxCoeff());
    std::printf("%.3f", i * dt);
    for (Eigen::Index j = 0; j < q.size(); ++j) std::printf(",%.6f", q(j));
    std::printf("\n");
  }
  std::printf("largest deviation from the cubic: %.3e\n", worst);
  return worst < 1e-6 ? 0 : 1;
}
