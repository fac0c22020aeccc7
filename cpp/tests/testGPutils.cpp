#include "check.h"

#include <clamp/gp/GPutils.h>

using namespace clamp;
using gtsam::Matrix;

int main() {
  Matrix Qc(2, 2);
  Qc << 1.5, 0.2, 0.2, 0.7;
  const double dt = 0.3;

  // Q(Δt)⁻¹ in closed form inverts Q(Δt).
  CHECK_NEAR(calcQ(Qc, dt) * calcQinv(Qc, dt), Matrix::Identity(4, 4), 1e-10);

  // Φ(a)Φ(b) = Φ(a + b).
  CHECK_NEAR(calcPhi(2, 0.1) * calcPhi(2, 0.2), calcPhi(2, 0.3), 1e-15);

  // Interpolation reproduces the end points: Λ(0) = I, Ψ(0) = 0, Λ(Δt) = 0, Ψ(Δt) = I.
  CHECK_NEAR(calcLambda(Qc, dt, 1e-12), Matrix::Identity(4, 4), 1e-6);
  CHECK_NEAR(calcPsi(Qc, dt, 1e-12), Matrix::Zero(4, 4), 1e-6);
  CHECK_NEAR(calcLambda(Qc, dt, dt), Matrix::Zero(4, 4), 1e-9);
  CHECK_NEAR(calcPsi(Qc, dt, dt), Matrix::Identity(4, 4), 1e-9);

  // Interpolating constant-velocity motion stays on it.
  gtsam::Vector x1(4), x2(4);
  x1 << 0.1, -0.2, 1.0, 2.0;
  x2 = calcPhi(2, dt) * x1;
  const gtsam::Vector mid = calcLambda(Qc, dt, 0.1) * x1 + calcPsi(Qc, dt, 0.1) * x2;
  CHECK_NEAR(mid, calcPhi(2, 0.1) * x1, 1e-12);

  // Qc round-trips through a noise model, and bad Qc is refused with a message.
  CHECK_NEAR(getQc(gtsam::noiseModel::Gaussian::Covariance(Qc)), Qc, 1e-12);
  Matrix notPd(2, 2);
  notPd << 1, 2, 2, 1;
  CHECK(clamp_test::throwsWith([&] { checkQc(notPd, 2, "test"); }, "positive definite"));
  CHECK(clamp_test::throwsWith([&] { checkQc(Qc, 3, "test"); }, "must be 3x3"));
  Matrix asym(2, 2);
  asym << 1, 0.5, 0, 1;
  CHECK(clamp_test::throwsWith([&] { checkQc(asym, 2, "test"); }, "symmetric"));

  return clamp_test::finish("testGPutils");
}
