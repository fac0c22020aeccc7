/**
 * @file  GaussianProcessPriorLinear.h
 * @brief Constant-velocity GP prior between two consecutive support states (GPMP2's factor of the
 *        same name and semantics).
 */
#pragma once

#include <clamp/config.h>
#include <clamp/gp/GPutils.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <iosfwd>
#include <string>

namespace clamp {

/**
 * 4-way factor on (q1, q̇1, q2, q̇2), each a gtsam::Vector of the robot's n dofs, keys usually
 * Symbol('x', i), Symbol('v', i), Symbol('x', i + 1), Symbol('v', i + 1).
 */
class GaussianProcessPriorLinear
    : public gtsam::NoiseModelFactor4<gtsam::Vector, gtsam::Vector, gtsam::Vector, gtsam::Vector> {
 public:
  using Base =
      gtsam::NoiseModelFactor4<gtsam::Vector, gtsam::Vector, gtsam::Vector, gtsam::Vector>;
  using shared_ptr = CLAMP_SHARED_PTR<GaussianProcessPriorLinear>;

  GaussianProcessPriorLinear() = default;  // for serialization only

  /// Prior over an interval of length `delta_t` (> 0) with acceleration PSD `Qc` (n × n, SPD).
  GaussianProcessPriorLinear(gtsam::Key pose1, gtsam::Key vel1, gtsam::Key pose2,
                             gtsam::Key vel2, double delta_t, const gtsam::Matrix& Qc);

  /// The same, with Qc given as a Gaussian noise model (GPMP2's constructor).
  GaussianProcessPriorLinear(gtsam::Key pose1, gtsam::Key vel1, gtsam::Key pose2,
                             gtsam::Key vel2, double delta_t,
                             const gtsam::SharedNoiseModel& Qc_model);

  ~GaussianProcessPriorLinear() override = default;

  gtsam::NonlinearFactor::shared_ptr clone() const override;

  /**
   * e = Φ(Δt) [q1; q̇1] − [q2; q̇2], whitened by Q(Δt).
   * ∂e/∂q1 = [I; 0], ∂e/∂q̇1 = [Δt I; I], ∂e/∂q2 = [−I; 0], ∂e/∂q̇2 = [0; −I].
   */
  gtsam::Vector evaluateError(const gtsam::Vector& pose1, const gtsam::Vector& vel1,
                              const gtsam::Vector& pose2, const gtsam::Vector& vel2,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H3 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H4 = CLAMP_NO_JACOBIAN) const override;

  size_t dof() const { return dof_; }
  double deltaT() const { return delta_t_; }

  bool equals(const gtsam::NonlinearFactor& other, double tol = 1e-9) const override;
  void print(const std::string& s = "",
             const gtsam::KeyFormatter& keyFormatter = gtsam::DefaultKeyFormatter) const override;

 private:
  size_t dof_ = 0;
  double delta_t_ = 0.0;
};

}  // namespace clamp
