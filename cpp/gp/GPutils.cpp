// The constant-velocity GP model's matrices; the formulas are in include/clamp/gp/GPutils.h.
#include <clamp/gp/GPutils.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace clamp {

using gtsam::Matrix;

namespace {
Matrix blocks(const Matrix& Qc, double a, double b, double c) {
  const Eigen::Index n = Qc.rows();
  Matrix M(2 * n, 2 * n);
  M << a * Qc, b * Qc, b * Qc, c * Qc;
  return M;
}
}  // namespace

Matrix calcPhi(size_t dof, double tau) {
  const Eigen::Index n = static_cast<Eigen::Index>(dof);
  Matrix Phi = Matrix::Identity(2 * n, 2 * n);
  Phi.topRightCorner(n, n) = tau * Matrix::Identity(n, n);
  return Phi;
}

Matrix calcQ(const Matrix& Qc, double tau) {
  return blocks(Qc, tau * tau * tau / 3.0, tau * tau / 2.0, tau);
}

Matrix calcQinv(const Matrix& Qc, double tau) {
  const Matrix Qc_inv = Qc.inverse();
  return blocks(Qc_inv, 12.0 / (tau * tau * tau), -6.0 / (tau * tau), 4.0 / tau);
}

Matrix calcPsi(const Matrix& Qc, double delta_t, double tau) {
  const size_t dof = static_cast<size_t>(Qc.rows());
  return calcQ(Qc, tau) * calcPhi(dof, delta_t - tau).transpose() * calcQinv(Qc, delta_t);
}

Matrix calcLambda(const Matrix& Qc, double delta_t, double tau) {
  const size_t dof = static_cast<size_t>(Qc.rows());
  return calcPhi(dof, tau) - calcPsi(Qc, delta_t, tau) * calcPhi(dof, delta_t);
}

Matrix getQc(const gtsam::SharedNoiseModel& Qc_model) {
  auto gaussian = CLAMP_DYNAMIC_POINTER_CAST<gtsam::noiseModel::Gaussian>(Qc_model);
  if (!gaussian) {
    throw std::invalid_argument("Qc noise model must be a gtsam::noiseModel::Gaussian");
  }
  const Matrix R = gaussian->R();
  return (R.transpose() * R).inverse();
}

void checkQc(const Matrix& Qc, size_t dof, const char* what) {
  std::ostringstream msg;
  msg << what << ": Qc ";
  if (Qc.rows() == 0 || Qc.rows() != Qc.cols()) {
    msg << "must be a non-empty square matrix, got " << Qc.rows() << "x" << Qc.cols();
    throw std::invalid_argument(msg.str());
  }
  if (dof != 0 && static_cast<size_t>(Qc.rows()) != dof) {
    msg << "must be " << dof << "x" << dof << " (one row per dof), got " << Qc.rows() << "x"
        << Qc.cols();
    throw std::invalid_argument(msg.str());
  }
  if (!Qc.allFinite()) {
    msg << "has a non-finite entry";
    throw std::invalid_argument(msg.str());
  }
  const double scale = std::max(1.0, Qc.cwiseAbs().maxCoeff());
  if ((Qc - Qc.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    msg << "must be symmetric";
    throw std::invalid_argument(msg.str());
  }
  Eigen::LLT<Matrix> llt(Qc);
  if (llt.info() != Eigen::Success) {
    msg << "must be positive definite";
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace clamp
