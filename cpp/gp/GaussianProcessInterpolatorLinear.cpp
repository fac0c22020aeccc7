#include <clamp/gp/GaussianProcessInterpolatorLinear.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace clamp {

using gtsam::Matrix;
using gtsam::Vector;

GaussianProcessInterpolatorLinear::GaussianProcessInterpolatorLinear(const Matrix& Qc,
                                                                     double delta_t, double tau)
    : dof_(static_cast<size_t>(Qc.rows())), delta_t_(delta_t), tau_(tau) {
  checkQc(Qc, 0, "GaussianProcessInterpolatorLinear");
  if (!(delta_t > 0.0) || !std::isfinite(delta_t) || !(tau >= 0.0) || !(tau <= delta_t)) {
    std::ostringstream msg;
    msg << "GaussianProcessInterpolatorLinear: need 0 <= tau <= delta_t and delta_t > 0, got tau "
        << tau << ", delta_t " << delta_t;
    throw std::invalid_argument(msg.str());
  }
  Lambda_ = calcLambda(Qc, delta_t, tau);
  Psi_ = calcPsi(Qc, delta_t, tau);
}

GaussianProcessInterpolatorLinear::GaussianProcessInterpolatorLinear(
    const gtsam::SharedNoiseModel& Qc_model, double delta_t, double tau)
    : GaussianProcessInterpolatorLinear(getQc(Qc_model), delta_t, tau) {}

Vector GaussianProcessInterpolatorLinear::rows(Eigen::Index first, const Vector& pose1,
                                               const Vector& vel1, const Vector& pose2,
                                               const Vector& vel2, Matrix* H1, Matrix* H2,
                                               Matrix* H3, Matrix* H4) const {
  const auto n = static_cast<Eigen::Index>(dof_);
  for (const Vector* v : {&pose1, &vel1, &pose2, &vel2}) {
    if (v->size() != n) {
      std::ostringstream msg;
      msg << "GaussianProcessInterpolatorLinear: state has " << v->size() << " entries, expected "
          << n;
      throw std::invalid_argument(msg.str());
    }
  }
  const auto L = Lambda_.middleRows(first, n);
  const auto P = Psi_.middleRows(first, n);
  if (H1) *H1 = L.leftCols(n);
  if (H2) *H2 = L.rightCols(n);
  if (H3) *H3 = P.leftCols(n);
  if (H4) *H4 = P.rightCols(n);
  return L.leftCols(n) * pose1 + L.rightCols(n) * vel1 + P.leftCols(n) * pose2 +
         P.rightCols(n) * vel2;
}

Vector GaussianProcessInterpolatorLinear::interpolatePose(const Vector& pose1, const Vector& vel1,
                                                          const Vector& pose2, const Vector& vel2,
                                                          Matrix* H1, Matrix* H2, Matrix* H3,
                                                          Matrix* H4) const {
  return rows(0, pose1, vel1, pose2, vel2, H1, H2, H3, H4);
}

Vector GaussianProcessInterpolatorLinear::interpolateVelocity(const Vector& pose1,
                                                              const Vector& vel1,
                                                              const Vector& pose2,
                                                              const Vector& vel2, Matrix* H1,
                                                              Matrix* H2, Matrix* H3,
                                                              Matrix* H4) const {
  return rows(static_cast<Eigen::Index>(dof_), pose1, vel1, pose2, vel2, H1, H2, H3, H4);
}

}  // namespace clamp
