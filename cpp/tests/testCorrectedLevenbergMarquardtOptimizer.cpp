// clamp::CorrectedLevenbergMarquardtOptimizer: with its additions off it is GTSAM's LM; with them
// on it converges on a stiff, curved problem where GTSAM's LM creeps; the restoration is exact.
#include "check.h"

#include <clamp/gp/GaussianProcessPriorLinear.h>
#include <clamp/kinematics/GaussianPriorWorkspacePosition.h>
#include <clamp/optimizer/CorrectedLevenbergMarquardtOptimizer.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <cmath>
#include <cstdlib>
#include <memory>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Symbol;
using gtsam::Vector;

namespace {
// A planar 3-link arm (links 0.5 m): one redundant joint for a 2D end-effector point.
std::shared_ptr<const RobotModel> planarArm() {
  Vector a(3), zero = Vector::Zero(3);
  a << 0.5, 0.5, 0.5;
  std::vector<BodySphere> spheres = {{2, Eigen::Vector3d(0, 0, 0), 0.05}};
  return std::make_shared<const RobotModel>(
      RobotModel::fromDH(a, zero, zero, zero, Eigen::Isometry3d::Identity(), spheres, 2));
}

// A reproduction in miniature: the start configuration held by a joint prior, a GP smoothness
// prior on every interval, and the end effector pinned (σ = 1e-6, as CLAMP's σ_fix) to an arc
// at every later state: stiff rows on a curved manifold, one free joint per state.
struct Problem {
  gtsam::NonlinearFactorGraph graph;
  gtsam::Values initial;
};

Problem pinnedArc(const std::shared_ptr<const RobotModel>& arm, size_t states) {
  Problem p;
  const double dt = 0.1;
  Vector q0(3);
  q0 << 0.3, 1.2, 0.9;
  const Vector p0 = arm->endEffectorPosition(q0);
  p.graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('x', 0), q0,
                                                      gtsam::noiseModel::Isotropic::Sigma(3, 1e-4));
  for (size_t i = 0; i + 1 < states; ++i)
    p.graph.emplace_shared<GaussianProcessPriorLinear>(Symbol('x', i), Symbol('v', i), Symbol('x', i + 1),
                                                       Symbol('v', i + 1), dt, Matrix::Identity(3, 3));
  for (size_t i = 1; i < states; ++i) {
    const double s = static_cast<double>(i) / (states - 1);
    Vector target = p0;
    target(0) += 0.3 * std::sin(M_PI * s);
    target(1) -= 0.4 * s;
    p.graph.emplace_shared<GaussianPriorWorkspacePosition>(Symbol('x', i), arm, target,
                                                           gtsam::noiseModel::Isotropic::Sigma(2, 1e-6));
  }
  for (size_t i = 0; i < states; ++i) {
    p.initial.insert(Symbol('x', i), q0);
    p.initial.insert(Symbol('v', i), Vector(Vector::Zero(3)));
  }
  return p;
}

gtsam::LevenbergMarquardtParams clampParams() {
  gtsam::LevenbergMarquardtParams p;
  p.setlambdaInitial(1000.0);
  p.setlambdaUpperBound(1e10);
  p.setMaxIterations(500);
  return p;
}
}  // namespace

int main() {
  const auto arm = planarArm();
  const Problem problem = pinnedArc(arm, 12);

  // 1. The restoration lands on the wanted position, by Newton steps of least norm.
  {
    const auto& pin = static_cast<const GaussianPriorWorkspacePosition&>(*problem.graph.at(problem.graph.size() - 1));
    Vector q(3);
    q << 0.2, 1.0, 1.1;
    const Vector zero = Vector::Zero(2);
    const Vector onTarget = pin.restore(q, zero);
    CHECK(pin.evaluateError(onTarget).norm() < 1e-12);
    // From near the target, the least-norm steps move the joints about as far as the miss.
    Vector near = onTarget;
    near(2) += 1e-3;
    const Vector wanted = (Vector(2) << 1e-4, -2e-4).finished();
    const Vector restored = pin.restore(near, wanted);
    CHECK((pin.evaluateError(restored) - wanted).norm() < 1e-12);
    CHECK((restored - near).norm() < 2e-3);
  }

  // 2. With Nielsen's rule, corrections and restoration off it walks GTSAM's LM's path.
  {
    const auto gtsamParams = clampParams();
    gtsam::LevenbergMarquardtOptimizer reference(problem.graph, problem.initial, gtsamParams);
    const gtsam::Values expected = reference.optimize();
    CorrectedLevenbergMarquardtParams plain;
    static_cast<gtsam::LevenbergMarquardtParams&>(plain) = gtsamParams;
    plain.nielsen = false;
    plain.corrections = 0;
    plain.restorePositionPriors = false;
    CorrectedLevenbergMarquardtOptimizer same(problem.graph, problem.initial, plain);
    const gtsam::Values got = same.optimize();
    CHECK(same.iterations() == reference.iterations());
    CHECK(std::abs(same.error() - reference.error()) <= 1e-9 * reference.error());
    for (size_t i = 0; i < 12; ++i) CHECK_NEAR(got.at<Vector>(Symbol('x', i)), expected.at<Vector>(Symbol('x', i)), 1e-9);
  }

  // 3. With them on it converges by the relative test in fewer iterations, to no worse an
  //    error, and tells its observer of every try.
  {
    gtsam::LevenbergMarquardtOptimizer reference(problem.graph, problem.initial, clampParams());
    reference.optimize();
    CorrectedLevenbergMarquardtParams p;
    p.setlambdaInitial(0.01);
    p.setlambdaFactor(2.0);
    p.setlambdaUpperBound(1e10);
    p.setMaxIterations(200);
    gtsam::Ordering chain;
    for (size_t i = 0; i < 12; ++i) {
      chain.push_back(Symbol('x', i));
      chain.push_back(Symbol('v', i));
    }
    p.setOrdering(chain);
    size_t tries = 0, accepted = 0;
    p.observer = [&](const LevenbergMarquardtAttempt& a) {
      ++tries;
      accepted += a.accepted;
      if (std::getenv("TRACE")) std::cout << a.iteration << " err " << a.error << " lambda " << a.lambda << " new " << a.newError << " rho " << a.fidelity << " corr " << a.corrections << " ok " << a.accepted << std::endl;
      CHECK(a.lambda > 0.0);
    };
    CorrectedLevenbergMarquardtOptimizer corrected(problem.graph, problem.initial, p);
    corrected.optimize();
    std::cout << "GTSAM LM: " << reference.iterations() << " iterations, error " << reference.error()
              << "; corrected: " << corrected.iterations() << " iterations, error " << corrected.error() << std::endl;
    CHECK(corrected.iterations() < 200);
    CHECK(corrected.iterations() < reference.iterations());
    CHECK(corrected.error() <= reference.error() * (1 + 1e-6));
    CHECK(accepted == corrected.iterations());
    CHECK(tries >= accepted);
  }
  return clamp_test::finish("testCorrectedLevenbergMarquardtOptimizer");
}
