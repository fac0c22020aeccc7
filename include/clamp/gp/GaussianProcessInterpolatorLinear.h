/**
 * @file  GaussianProcessInterpolatorLinear.h
 * @brief The constant-velocity GP's state at τ inside an interval, from its two end states
 *        (GPMP2's class of the same name and semantics).
 *
 * θ(τ) = Λ(τ) θ1 + Ψ(τ) θ2 with θ = [q; q̇] (GPutils.h), so the Jacobians of q(τ) with respect to
 * q1, q̇1, q2, q̇2 are the four n × n blocks of the top rows of Λ and Ψ.
 */
#pragma once

#include <clamp/gp/GPutils.h>

namespace clamp {

class GaussianProcessInterpolatorLinear {
 public:
  GaussianProcessInterpolatorLinear() = default;
  /// Interpolation at `tau` ∈ [0, delta_t] of an interval of length `delta_t` (> 0), PSD `Qc`.
  GaussianProcessInterpolatorLinear(const gtsam::Matrix& Qc, double delta_t, double tau);
  /// GPMP2's constructor, Qc as a Gaussian noise model.
  GaussianProcessInterpolatorLinear(const gtsam::SharedNoiseModel& Qc_model, double delta_t,
                                    double tau);

  /// q(τ); the optional Jacobians are ∂q(τ)/∂q1, ∂q̇1, ∂q2, ∂q̇2 (n × n each).
  gtsam::Vector interpolatePose(const gtsam::Vector& pose1, const gtsam::Vector& vel1,
                                const gtsam::Vector& pose2, const gtsam::Vector& vel2,
                                gtsam::Matrix* H1 = nullptr, gtsam::Matrix* H2 = nullptr,
                                gtsam::Matrix* H3 = nullptr, gtsam::Matrix* H4 = nullptr) const;

  /// q̇(τ), with the same Jacobian convention.
  gtsam::Vector interpolateVelocity(const gtsam::Vector& pose1, const gtsam::Vector& vel1,
                                    const gtsam::Vector& pose2, const gtsam::Vector& vel2,
                                    gtsam::Matrix* H1 = nullptr, gtsam::Matrix* H2 = nullptr,
                                    gtsam::Matrix* H3 = nullptr,
                                    gtsam::Matrix* H4 = nullptr) const;

  size_t dof() const { return dof_; }
  double deltaT() const { return delta_t_; }
  double tau() const { return tau_; }

 private:
  gtsam::Vector rows(Eigen::Index first, const gtsam::Vector& pose1, const gtsam::Vector& vel1,
                     const gtsam::Vector& pose2, const gtsam::Vector& vel2, gtsam::Matrix* H1,
                     gtsam::Matrix* H2, gtsam::Matrix* H3, gtsam::Matrix* H4) const;

  size_t dof_ = 0;
  double delta_t_ = 0.0, tau_ = 0.0;
  gtsam::Matrix Lambda_, Psi_;
};

}  // namespace clamp
