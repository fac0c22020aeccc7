#include <clamp/gp/GaussianProcessPriorLinear.h>

#include <gtsam/linear/NoiseModel.h>

#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace clamp {

using gtsam::Matrix;
using gtsam::Vector;

namespace {
double checkedDeltaT(double delta_t) {
  if (!(delta_t > 0.0) || !std::isfinite(delta_t)) {
    std::ostringstream msg;
    msg << "GaussianProcessPriorLinear: delta_t must be finite and > 0, got " << delta_t;
    throw std::invalid_argument(msg.str());
  }
  return delta_t;
}

gtsam::SharedNoiseModel priorNoise(const Matrix& Qc, double delta_t) {
  checkQc(Qc, 0, "GaussianProcessPriorLinear");
  // Not GTSAM's "smart" constructor: it takes any covariance whose off-diagonal entries are all
  // within 1e-9 of zero for diagonal and drops them, which for a small Qc or Δt loses Q's
  // correlations.
  return gtsam::noiseModel::Gaussian::Covariance(calcQ(Qc, checkedDeltaT(delta_t)), false);
}

void checkDims(const Vector& v, size_t dof, const char* name) {
  if (static_cast<size_t>(v.size()) != dof) {
    std::ostringstream msg;
    msg << "GaussianProcessPriorLinear: " << name << " has " << v.size() << " entries, expected "
        << dof;
    throw std::invalid_argument(msg.str());
  }
}
}  // namespace

GaussianProcessPriorLinear::GaussianProcessPriorLinear(gtsam::Key pose1, gtsam::Key vel1,
                                                       gtsam::Key pose2, gtsam::Key vel2,
                                                       double delta_t, const Matrix& Qc)
    : Base(priorNoise(Qc, delta_t), pose1, vel1, pose2, vel2),
      dof_(static_cast<size_t>(Qc.rows())),
      delta_t_(delta_t) {}

GaussianProcessPriorLinear::GaussianProcessPriorLinear(gtsam::Key pose1, gtsam::Key vel1,
                                                       gtsam::Key pose2, gtsam::Key vel2,
                                                       double delta_t,
                                                       const gtsam::SharedNoiseModel& Qc_model)
    : GaussianProcessPriorLinear(pose1, vel1, pose2, vel2, delta_t, getQc(Qc_model)) {}

gtsam::NonlinearFactor::shared_ptr GaussianProcessPriorLinear::clone() const {
  return gtsam::NonlinearFactor::shared_ptr(new GaussianProcessPriorLinear(*this));
}

Vector GaussianProcessPriorLinear::evaluateError(const Vector& pose1, const Vector& vel1,
                                                 const Vector& pose2, const Vector& vel2,
                                                 OptionalJacobian H1, OptionalJacobian H2,
                                                 OptionalJacobian H3, OptionalJacobian H4) const {
  checkDims(pose1, dof_, "pose1");
  checkDims(vel1, dof_, "vel1");
  checkDims(pose2, dof_, "pose2");
  checkDims(vel2, dof_, "vel2");
  const Eigen::Index n = static_cast<Eigen::Index>(dof_);
  const Matrix I = Matrix::Identity(n, n);
  const Matrix Z = Matrix::Zero(n, n);

  if (H1) { *H1 = Matrix(2 * n, n); *H1 << I, Z; }
  if (H2) { *H2 = Matrix(2 * n, n); *H2 << delta_t_ * I, I; }
  if (H3) { *H3 = Matrix(2 * n, n); *H3 << -I, Z; }
  if (H4) { *H4 = Matrix(2 * n, n); *H4 << Z, -I; }

  Vector e(2 * n);
  e.head(n) = pose1 + delta_t_ * vel1 - pose2;
  e.tail(n) = vel1 - vel2;
  return e;
}

bool GaussianProcessPriorLinear::equals(const gtsam::NonlinearFactor& other, double tol) const {
  const auto* e = dynamic_cast<const GaussianProcessPriorLinear*>(&other);
  return e != nullptr && Base::equals(*e, tol) && dof_ == e->dof_ &&
         std::abs(delta_t_ - e->delta_t_) < tol;
}

void GaussianProcessPriorLinear::print(const std::string& s,
                                       const gtsam::KeyFormatter& keyFormatter) const {
  std::cout << s << "GaussianProcessPriorLinear(dof " << dof_ << ", delta_t " << delta_t_ << ")"
            << std::endl;
  Base::print("", keyFormatter);
}

}  // namespace clamp
