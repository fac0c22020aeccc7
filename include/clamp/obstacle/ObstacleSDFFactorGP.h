/**
 * @file  ObstacleSDFFactorGP.h
 * @brief GPMP2's obstacle factor at a GP-interpolated configuration between two support states:
 *        the ObstacleSDFFactor error at q(τ) = Λ(τ)θ1 + Ψ(τ)θ2 (top rows), so collisions between
 *        support states are penalised too.
 */
#pragma once

#include <clamp/gp/GaussianProcessInterpolatorLinear.h>
#include <clamp/obstacle/ObstacleSDFFactor.h>

namespace clamp {

template <class FIELD>
class ObstacleSDFFactorGPT
    : public gtsam::NoiseModelFactor4<gtsam::Vector, gtsam::Vector, gtsam::Vector, gtsam::Vector> {
 public:
  using Base =
      gtsam::NoiseModelFactor4<gtsam::Vector, gtsam::Vector, gtsam::Vector, gtsam::Vector>;

  /// Obstacle cost at τ ∈ (0, Δt) of the interval between (pose1, vel1) and (pose2, vel2).
  ObstacleSDFFactorGPT(gtsam::Key pose1, gtsam::Key vel1, gtsam::Key pose2, gtsam::Key vel2,
                       std::shared_ptr<const RobotModel> robot, std::shared_ptr<const FIELD> field,
                       double cost_sigma, double epsilon, const gtsam::Matrix& Qc, double delta_t,
                       double tau)
      : Base(obstacleNoise(robot.get(), cost_sigma, "ObstacleSDFFactorGP"), pose1, vel1, pose2,
             vel2),
        robot_(std::move(robot)),
        field_(std::move(field)),
        epsilon_(epsilon),
        interpolator_(Qc, delta_t, tau) {
    if (!field_) throw std::invalid_argument("ObstacleSDFFactorGP: no field");
    if (static_cast<size_t>(Qc.rows()) != robot_->dof())
      throw std::invalid_argument("ObstacleSDFFactorGP: Qc must have one row per joint");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstacleSDFFactorGPT(*this));
  }

  /// e = e_obs(q(τ)); ∂e/∂(q1, q̇1, q2, q̇2) = ∂e_obs/∂q · ∂q(τ)/∂(q1, q̇1, q2, q̇2).
  gtsam::Vector evaluateError(const gtsam::Vector& pose1, const gtsam::Vector& vel1,
                              const gtsam::Vector& pose2, const gtsam::Vector& vel2,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H3 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H4 = CLAMP_NO_JACOBIAN) const override {
    const bool jacobians = H1 || H2 || H3 || H4;
    if (!jacobians) {
      const gtsam::Vector q = interpolator_.interpolatePose(pose1, vel1, pose2, vel2);
      return obstacleErrors(*robot_, *field_, epsilon_, q, nullptr);
    }
    gtsam::Matrix J1, J2, J3, J4, H;
    const gtsam::Vector q = interpolator_.interpolatePose(pose1, vel1, pose2, vel2, &J1, &J2, &J3, &J4);
    gtsam::Vector e = obstacleErrors(*robot_, *field_, epsilon_, q, &H);
    if (H1) *H1 = H * J1;
    if (H2) *H2 = H * J2;
    if (H3) *H3 = H * J3;
    if (H4) *H4 = H * J4;
    return e;
  }

 private:
  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const FIELD> field_;
  double epsilon_;
  GaussianProcessInterpolatorLinear interpolator_;
};

using ObstacleSDFFactorGP = ObstacleSDFFactorGPT<SignedDistanceField>;
using ObstaclePlanarSDFFactorGP = ObstacleSDFFactorGPT<PlanarSDF>;

}  // namespace clamp
