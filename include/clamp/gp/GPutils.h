/**
 * @file  GPutils.h
 * @brief The constant-velocity (white-noise-on-acceleration) Gaussian-process motion model.
 *
 * State θ = [q; q̇] with q ∈ Rⁿ. Over an interval of length τ the model
 *   θ(t + τ) = Φ(τ) θ(t) + w,  w ~ N(0, Q(τ))
 * has transition Φ(τ) = [[I, τI], [0, I]] and process covariance
 *   Q(τ) = [[τ³/3 Qc, τ²/2 Qc], [τ²/2 Qc, τ Qc]]
 * where Qc (n × n) is the power-spectral density of the acceleration noise (Barfoot et al. 2014).
 * GP interpolation at τ ∈ (0, Δt) between θ1 = θ(t) and θ2 = θ(t + Δt):
 *   θ(t + τ) = Λ(τ) θ1 + Ψ(τ) θ2,
 *   Ψ = Q(τ) Φ(Δt − τ)ᵀ Q(Δt)⁻¹,  Λ = Φ(τ) − Ψ Φ(Δt).
 */
#pragma once

#include <clamp/config.h>

#include <gtsam/base/Matrix.h>
#include <gtsam/linear/NoiseModel.h>

namespace clamp {

/// Φ(τ) for an n-dof state: [[I, τI], [0, I]] (2n × 2n).
gtsam::Matrix calcPhi(size_t dof, double tau);

/// Q(τ) for the acceleration PSD Qc (n × n): [[τ³/3 Qc, τ²/2 Qc], [τ²/2 Qc, τ Qc]] (2n × 2n).
gtsam::Matrix calcQ(const gtsam::Matrix& Qc, double tau);

/// Q(τ)⁻¹ in closed form: [[12/τ³ Qc⁻¹, −6/τ² Qc⁻¹], [−6/τ² Qc⁻¹, 4/τ Qc⁻¹]].
gtsam::Matrix calcQinv(const gtsam::Matrix& Qc, double tau);

/// Λ(τ) of GP interpolation at τ inside an interval of length Δt.
gtsam::Matrix calcLambda(const gtsam::Matrix& Qc, double delta_t, double tau);

/// Ψ(τ) of GP interpolation at τ inside an interval of length Δt.
gtsam::Matrix calcPsi(const gtsam::Matrix& Qc, double delta_t, double tau);

/// Qc recovered from a Gaussian noise model (its covariance). Throws if the model is not Gaussian.
gtsam::Matrix getQc(const gtsam::SharedNoiseModel& Qc_model);

/// Throws std::invalid_argument, naming `what`, unless Qc is square, finite, symmetric and
/// positive definite, with `dof` rows when `dof` is non-zero.
void checkQc(const gtsam::Matrix& Qc, size_t dof, const char* what);

}  // namespace clamp
