/**
 * @file  GaussianProcessInterpolatorLie.h
 * @brief The constant-velocity GP's state at τ inside an interval whose positions live on a Lie
 *        group T (gtsam::Pose2 or Pose2Vector), from its two end states; GPMP2's class of the same
 *        name and semantics.
 *
 * The GP runs in the tangent space at p1: there the start state is r1 = [0; v1] and the end
 * state r2 = [Log(p1⁻¹ p2); v2], the linear interpolation of GPutils.h gives the tangent state
 * at τ, [ξ; ξ̇] = Λ(τ) r1 + Ψ(τ) r2, and the pose is mapped back: p(τ) = p1·Exp(ξ), v(τ) = ξ̇.
 * At τ = 0 this is (p1, v1) and at τ = Δt (p2, v2).
 */
#pragma once

#include <clamp/geometry/Pose2Vector.h>
#include <clamp/gp/GPutils.h>

#include <gtsam/geometry/Pose2.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace clamp {

template <class T>
class GaussianProcessInterpolatorLie {
 public:
  GaussianProcessInterpolatorLie() = default;

  /// Interpolation at `tau` ∈ [0, delta_t] of an interval of length `delta_t` (> 0), PSD `Qc`
  /// (d × d, d = T's dimension).
  GaussianProcessInterpolatorLie(const gtsam::Matrix& Qc, double delta_t, double tau)
      : dof_(static_cast<size_t>(Qc.rows())), delta_t_(delta_t), tau_(tau) {
    checkQc(Qc, 0, "GaussianProcessInterpolatorLie");
    if (!(delta_t > 0.0) || !std::isfinite(delta_t) || !(tau >= 0.0) || !(tau <= delta_t)) {
      std::ostringstream msg;
      msg << "GaussianProcessInterpolatorLie: need 0 <= tau <= delta_t and delta_t > 0, got tau "
          << tau << ", delta_t " << delta_t;
      throw std::invalid_argument(msg.str());
    }
    Lambda_ = calcLambda(Qc, delta_t, tau);
    Psi_ = calcPsi(Qc, delta_t, tau);
  }

  /// GPMP2's constructor, Qc as a Gaussian noise model.
  GaussianProcessInterpolatorLie(const gtsam::SharedNoiseModel& Qc_model, double delta_t,
                                 double tau)
      : GaussianProcessInterpolatorLie(getQc(Qc_model), delta_t, tau) {}

  /**
   * p(τ) = p1·Exp(ξ), ξ = Λ₀₁ v1 + Ψ₀₀ r + Ψ₀₁ v2 (Λ_ij, Ψ_ij the d × d blocks; r = Log(p1⁻¹p2)).
   * With C1, C2 the Jacobians of the composition and E of Exp, and R1, R2 those of r:
   * ∂p/∂p1 = C1 + C2 E Ψ₀₀ R1, ∂p/∂v1 = C2 E Λ₀₁, ∂p/∂p2 = C2 E Ψ₀₀ R2, ∂p/∂v2 = C2 E Ψ₀₁.
   */
  T interpolatePose(const T& pose1, const gtsam::Vector& vel1, const T& pose2,
                    const gtsam::Vector& vel2, gtsam::Matrix* H1 = nullptr,
                    gtsam::Matrix* H2 = nullptr, gtsam::Matrix* H3 = nullptr,
                    gtsam::Matrix* H4 = nullptr) const {
    checkIntervalDims("GaussianProcessInterpolatorLie", dof_, pose1, vel1, pose2, vel2);
    const auto n = static_cast<Eigen::Index>(dof_);
    const bool jacobians = H1 || H2 || H3 || H4;
    gtsam::Matrix R1, R2;
    const gtsam::Vector r = lieRelative(pose1, pose2, jacobians ? &R1 : nullptr, &R2);
    const gtsam::Vector xi = Lambda_.block(0, n, n, n) * vel1 + Psi_.block(0, 0, n, n) * r +
                             Psi_.block(0, n, n, n) * vel2;
    if (!jacobians) return gtsam::traits<T>::Compose(pose1, gtsam::traits<T>::Expmap(xi));
    gtsam::Matrix E, C1, C2;
    const T pose = gtsam::traits<T>::Compose(pose1, gtsam::traits<T>::Expmap(xi, E), C1, C2);
    const gtsam::Matrix CE = C2 * E;
    if (H1) *H1 = C1 + CE * Psi_.block(0, 0, n, n) * R1;
    if (H2) *H2 = CE * Lambda_.block(0, n, n, n);
    if (H3) *H3 = CE * Psi_.block(0, 0, n, n) * R2;
    if (H4) *H4 = CE * Psi_.block(0, n, n, n);
    return pose;
  }

  /// v(τ) = Λ₁₁ v1 + Ψ₁₀ r + Ψ₁₁ v2, with the same Jacobian convention.
  gtsam::Vector interpolateVelocity(const T& pose1, const gtsam::Vector& vel1, const T& pose2,
                                    const gtsam::Vector& vel2, gtsam::Matrix* H1 = nullptr,
                                    gtsam::Matrix* H2 = nullptr, gtsam::Matrix* H3 = nullptr,
                                    gtsam::Matrix* H4 = nullptr) const {
    checkIntervalDims("GaussianProcessInterpolatorLie", dof_, pose1, vel1, pose2, vel2);
    const auto n = static_cast<Eigen::Index>(dof_);
    const bool jacobians = H1 || H2 || H3 || H4;
    gtsam::Matrix R1, R2;
    const gtsam::Vector r = lieRelative(pose1, pose2, jacobians ? &R1 : nullptr, &R2);
    if (H1) *H1 = Psi_.block(n, 0, n, n) * R1;
    if (H2) *H2 = Lambda_.block(n, n, n, n);
    if (H3) *H3 = Psi_.block(n, 0, n, n) * R2;
    if (H4) *H4 = Psi_.block(n, n, n, n);
    return Lambda_.block(n, n, n, n) * vel1 + Psi_.block(n, 0, n, n) * r +
           Psi_.block(n, n, n, n) * vel2;
  }

  size_t dof() const { return dof_; }
  double deltaT() const { return delta_t_; }
  double tau() const { return tau_; }

 private:
  size_t dof_ = 0;
  double delta_t_ = 0.0, tau_ = 0.0;
  gtsam::Matrix Lambda_, Psi_;
};

using GaussianProcessInterpolatorPose2 = GaussianProcessInterpolatorLie<gtsam::Pose2>;
using GaussianProcessInterpolatorPose2Vector = GaussianProcessInterpolatorLie<Pose2Vector>;

}  // namespace clamp
