// CLAMP's reproduction graph from C++ alone: a planar two-link arm reproduces a workspace skill
// (here a hand-written one: the end effector glides at constant velocity, tightly) from a start
// configuration, with the learned workspace prior, the skill's start prior, the joint-space
// smoothness prior and a fixed start, optimised by GTSAM's Levenberg-Marquardt with CLAMP's
// settings. Prints the end-effector path and exits non-zero if it strays from the skill's mean.
#include <clamp/gp/GaussianProcessPriorLinear.h>
#include <clamp/gp/LearnedWorkspacePrior.h>
#include <clamp/gp/WorkspaceStatePrior.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <cmath>
#include <cstdio>
#include <memory>

using gtsam::Matrix;
using gtsam::Symbol;
using gtsam::Vector;

int main() {
  // Two 0.5 m links turning about z; the skill is about the tip's (x, y).
  Vector a(2), alpha(2), d(2), offset(2);
  a << 0.5, 0.5;
  alpha << 0, 0;
  d << 0, 0;
  offset << 0, 0;
  const auto arm = std::make_shared<const clamp::RobotModel>(clamp::RobotModel::fromDH(
      a, alpha, d, offset, Eigen::Isometry3d::Identity(), {}, /*workspace_dim=*/2));

  // The skill: x = [p; ṗ] follows x_{i+1} = Φ x_i + w_i, Φ the constant-velocity transition,
  // with small noise: from where the arm starts, 0.15 m/s towards −x, +y.
  const size_t steps = 20;
  const double dt = 0.1;
  Matrix Phi = Matrix::Identity(4, 4);
  Phi.block(0, 2, 2, 2) = dt * Matrix::Identity(2, 2);
  const Vector u = Vector::Zero(4);
  const Matrix Q = 1e-8 * Matrix::Identity(4, 4);

  Vector start(2);
  start << 0.3, 1.2;
  const Vector p0 = arm->endEffectorPosition(start);
  Vector mu0(4);
  mu0 << p0, -0.1, 0.1;
  const Matrix Q0 = 1e-4 * Matrix::Identity(4, 4);

  gtsam::NonlinearFactorGraph graph;
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('x', 0), start,
                                                   gtsam::noiseModel::Isotropic::Sigma(2, 1e-6));
  graph.emplace_shared<clamp::WorkspaceStatePrior>(Symbol('x', 0), Symbol('v', 0), arm, mu0, Q0);
  for (size_t i = 0; i < steps; ++i) {
    const Symbol x1('x', i), v1('v', i), x2('x', i + 1), v2('v', i + 1);
    graph.emplace_shared<clamp::GaussianProcessPriorLinear>(x1, v1, x2, v2, dt,
                                                            Matrix::Identity(2, 2));
    graph.emplace_shared<clamp::LearnedWorkspacePrior>(x1, v1, x2, v2, arm, Phi, u, Q);
  }

  gtsam::Values init;
  for (size_t i = 0; i <= steps; ++i) {
    init.insert(Symbol('x', i), start);
    init.insert(Symbol('v', i), Vector(Vector::Zero(2)));
  }
  gtsam::LevenbergMarquardtParams params;
  params.setlambdaInitial(1000.0);
  params.setlambdaUpperBound(1e10);
  params.setMaxIterations(500);
  const gtsam::Values result = gtsam::LevenbergMarquardtOptimizer(graph, init, params).optimize();

  // The skill's mean: p_i = p0 + i·dt·ṗ0.
  double worst = 0.0;
  std::printf("t,px,py,mean_x,mean_y\n");
  for (size_t i = 0; i <= steps; ++i) {
    const Vector p = arm->endEffectorPosition(result.at<Vector>(Symbol('x', i)));
    const Vector mean = mu0.head(2) + static_cast<double>(i) * dt * mu0.tail(2);
    worst = std::max(worst, (p - mean).cwiseAbs().maxCoeff());
    std::printf("%.2f,%.6f,%.6f,%.6f,%.6f\n", i * dt, p(0), p(1), mean(0), mean(1));
  }
  std::printf("largest distance from the skill's mean: %.3e m\n", worst);
  return worst < 1e-3 ? 0 : 1;
}
