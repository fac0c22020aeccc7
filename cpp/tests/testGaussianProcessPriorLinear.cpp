#include "check.h"

#include <clamp/gp/GaussianProcessPriorLinear.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <functional>

using namespace clamp;
using gtsam::Matrix;
using gtsam::Symbol;
using gtsam::Vector;

int main() {
  const size_t n = 3;
  Matrix Qc(n, n);
  Qc << 2.0, 0.3, -0.1, 0.3, 1.0, 0.2, -0.1, 0.2, 0.5;
  const double dt = 0.25;
  const GaussianProcessPriorLinear factor(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                          Symbol('v', 1), dt, Qc);

  Vector q1(n), v1(n), q2(n), v2(n);
  q1 << 0.1, -0.4, 0.9;
  v1 << 1.2, 0.3, -0.7;
  q2 << 0.5, -0.3, 0.6;
  v2 << 0.8, 0.1, -0.2;

  // Error: Φ(Δt)[q1; q̇1] − [q2; q̇2].
  Vector expected(2 * n);
  expected << q1 + dt * v1 - q2, v1 - v2;
  Matrix H1, H2, H3, H4;
  const Vector e = factor.evaluateError(q1, v1, q2, v2, H1, H2, H3, H4);
  CHECK_NEAR(e, expected, 1e-15);

  // Each analytic Jacobian against central differences.
  auto err = [&](const Vector& a, const Vector& b, const Vector& c, const Vector& d) {
    return factor.evaluateError(a, b, c, d);
  };
  const Matrix N1 = clamp_test::centralDifference(
      [&](const Vector& x) { return err(x, v1, q2, v2); }, q1);
  const Matrix N2 = clamp_test::centralDifference(
      [&](const Vector& x) { return err(q1, x, q2, v2); }, v1);
  const Matrix N3 = clamp_test::centralDifference(
      [&](const Vector& x) { return err(q1, v1, x, v2); }, q2);
  const Matrix N4 = clamp_test::centralDifference(
      [&](const Vector& x) { return err(q1, v1, q2, x); }, v2);
  CHECK_NEAR(H1, N1, 1e-8);
  CHECK_NEAR(H2, N2, 1e-8);
  CHECK_NEAR(H3, N3, 1e-8);
  CHECK_NEAR(H4, N4, 1e-8);

  // GTSAM's error is ½ eᵀ Q(Δt)⁻¹ e.
  gtsam::Values values;
  values.insert(Symbol('x', 0), q1);
  values.insert(Symbol('v', 0), v1);
  values.insert(Symbol('x', 1), q2);
  values.insert(Symbol('v', 1), v2);
  const double cost = 0.5 * e.dot(calcQinv(Qc, dt) * e);
  CHECK(std::abs(factor.error(values) - cost) <= 1e-9 * cost);

  // The noise-model constructor (GPMP2's) builds the same factor.
  const GaussianProcessPriorLinear fromModel(Symbol('x', 0), Symbol('v', 0), Symbol('x', 1),
                                             Symbol('v', 1), dt,
                                             gtsam::noiseModel::Gaussian::Covariance(Qc));
  CHECK(fromModel.equals(factor, 1e-9));

  // Bad settings and inputs are refused with a message, not an assertion.
  CHECK(clamp_test::throwsWith(
      [&] { GaussianProcessPriorLinear(0, 1, 2, 3, 0.0, Qc); }, "delta_t must be finite and > 0"));
  CHECK(clamp_test::throwsWith(
      [&] { factor.evaluateError(Vector::Zero(2), v1, q2, v2); }, "pose1 has 2 entries"));

  // Two states pinned by priors with the GP prior between: LM recovers the pinned states.
  gtsam::NonlinearFactorGraph graph;
  graph.add(factor);
  auto tight = gtsam::noiseModel::Isotropic::Sigma(n, 1e-6);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('x', 0), q1, tight);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', 0), v1, tight);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('x', 1), q2, tight);
  graph.emplace_shared<gtsam::PriorFactor<Vector>>(Symbol('v', 1), v2, tight);
  gtsam::Values init;
  for (size_t i = 0; i < 2; ++i) {
    init.insert(Symbol('x', i), Vector(Vector::Zero(n)));
    init.insert(Symbol('v', i), Vector(Vector::Zero(n)));
  }
  const gtsam::Values result = gtsam::LevenbergMarquardtOptimizer(graph, init).optimize();
  CHECK_NEAR(result.at<Vector>(Symbol('x', 1)), q2, 1e-6);
  CHECK_NEAR(result.at<Vector>(Symbol('v', 0)), v1, 1e-6);

  return clamp_test::finish("testGaussianProcessPriorLinear");
}
