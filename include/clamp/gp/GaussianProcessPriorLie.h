/**
 * @file  GaussianProcessPriorLie.h
 * @brief Constant-velocity GP prior between two support states whose positions live on a Lie
 *        group T (gtsam::Pose2 for a mobile base, Pose2Vector for a mobile arm), GPMP2's factor
 *        of the same name and semantics.
 *
 * The velocity is a plain vector in T's tangent space (for a Pose2, the base's body-frame twist
 * (vx, vy, ω)), so the constant-velocity motion from p1 over Δt is p1·Exp(Δt·v1), and the prior
 * scores how far p2 is from it in the tangent space at p1, r = Log(p1⁻¹ p2), with the same
 * noise Q(Qc, Δt) as the linear prior (GPutils.h). Where T is a vector space this is
 * GaussianProcessPriorLinear with the error's sign flipped.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/geometry/Pose2Vector.h>
#include <clamp/gp/GPutils.h>

#include <gtsam/geometry/Pose2.h>
#include <gtsam/linear/NoiseModel.h>
#include <gtsam/nonlinear/NonlinearFactor.h>

#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace clamp {

template <class T>
class GaussianProcessPriorLie
    : public gtsam::NoiseModelFactor4<T, gtsam::Vector, T, gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor4<T, gtsam::Vector, T, gtsam::Vector>;
  using shared_ptr = CLAMP_SHARED_PTR<GaussianProcessPriorLie>;

  GaussianProcessPriorLie() = default;  // for serialization only

  /// Prior over an interval of length `delta_t` (> 0) with acceleration PSD `Qc` (d × d, SPD,
  /// d = T's dimension: 3 for Pose2, 3 + n for a Pose2Vector of n joints).
  GaussianProcessPriorLie(gtsam::Key pose1, gtsam::Key vel1, gtsam::Key pose2, gtsam::Key vel2,
                          double delta_t, const gtsam::Matrix& Qc)
      : Base(priorNoise(Qc, delta_t), pose1, vel1, pose2, vel2),
        dof_(static_cast<size_t>(Qc.rows())),
        delta_t_(delta_t) {}

  /// The same, with Qc given as a Gaussian noise model (GPMP2's constructor).
  GaussianProcessPriorLie(gtsam::Key pose1, gtsam::Key vel1, gtsam::Key pose2, gtsam::Key vel2,
                          double delta_t, const gtsam::SharedNoiseModel& Qc_model)
      : GaussianProcessPriorLie(pose1, vel1, pose2, vel2, delta_t, getQc(Qc_model)) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new GaussianProcessPriorLie(*this));
  }

  /**
   * e = [Log(p1⁻¹ p2) − Δt v1; v2 − v1], whitened by Q(Δt).
   * With r = Log(b), b = p1⁻¹ p2 = Between(p1, p2), and H_log, H_b1, H_b2 its chain's Jacobians:
   * ∂e/∂p1 = [H_log H_b1; 0], ∂e/∂v1 = [−Δt I; −I], ∂e/∂p2 = [H_log H_b2; 0], ∂e/∂v2 = [0; I].
   */
  gtsam::Vector evaluateError(const T& pose1, const gtsam::Vector& vel1, const T& pose2,
                              const gtsam::Vector& vel2, OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H3 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H4 = CLAMP_NO_JACOBIAN) const override {
    checkIntervalDims("GaussianProcessPriorLie", dof_, pose1, vel1, pose2, vel2);
    const auto n = static_cast<Eigen::Index>(dof_);
    gtsam::Matrix R1, R2;
    const gtsam::Vector r = lieRelative(pose1, pose2, (H1 || H3) ? &R1 : nullptr, &R2);
    if (H1) {
      *H1 = gtsam::Matrix::Zero(2 * n, n);
      H1->topRows(n) = R1;
    }
    if (H3) {
      *H3 = gtsam::Matrix::Zero(2 * n, n);
      H3->topRows(n) = R2;
    }
    const gtsam::Matrix I = gtsam::Matrix::Identity(n, n);
    if (H2) {
      *H2 = gtsam::Matrix(2 * n, n);
      *H2 << -delta_t_ * I, -I;
    }
    if (H4) {
      *H4 = gtsam::Matrix(2 * n, n);
      *H4 << gtsam::Matrix::Zero(n, n), I;
    }
    gtsam::Vector e(2 * n);
    e << r - delta_t_ * vel1, vel2 - vel1;
    return e;
  }

  size_t dof() const { return dof_; }
  double deltaT() const { return delta_t_; }

  bool equals(const gtsam::NonlinearFactor& other, double tol = 1e-9) const override {
    const auto* e = dynamic_cast<const GaussianProcessPriorLie*>(&other);
    return e != nullptr && Base::equals(*e, tol) && dof_ == e->dof_ &&
           std::abs(delta_t_ - e->delta_t_) < tol;
  }

  void print(const std::string& s = "",
             const gtsam::KeyFormatter& keyFormatter = gtsam::DefaultKeyFormatter) const override {
    std::cout << s << "GaussianProcessPriorLie(dof " << dof_ << ", delta_t " << delta_t_ << ")"
              << std::endl;
    Base::print("", keyFormatter);
  }

 private:
  static gtsam::SharedNoiseModel priorNoise(const gtsam::Matrix& Qc, double delta_t) {
    checkQc(Qc, 0, "GaussianProcessPriorLie");
    if (!(delta_t > 0.0) || !std::isfinite(delta_t)) {
      std::ostringstream msg;
      msg << "GaussianProcessPriorLie: delta_t must be finite and > 0, got " << delta_t;
      throw std::invalid_argument(msg.str());
    }
    // Not the "smart" constructor, for the reason given in GaussianProcessPriorLinear.cpp.
    return gtsam::noiseModel::Gaussian::Covariance(calcQ(Qc, delta_t), false);
  }

  size_t dof_ = 0;
  double delta_t_ = 0.0;
};

using GaussianProcessPriorPose2 = GaussianProcessPriorLie<gtsam::Pose2>;
using GaussianProcessPriorPose2Vector = GaussianProcessPriorLie<Pose2Vector>;

}  // namespace clamp
