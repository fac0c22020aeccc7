/**
 * @file  VehicleDynamicsFactorPose2Vector.h
 * @brief GPMP2's non-holonomic factor on a mobile arm's base: the body-frame sideways velocity
 *        vy (VehicleDynamics.h) should be zero, whitened by an isotropic σ ("cost_sigma"). The arm
 *        is unconstrained, so its columns of both Jacobians are zero.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/dynamics/VehicleDynamics.h>
#include <clamp/geometry/Pose2Vector.h>

#include <gtsam/linear/NoiseModel.h>
#include <gtsam/nonlinear/NonlinearFactor.h>

namespace clamp {

class VehicleDynamicsFactorPose2Vector
    : public gtsam::NoiseModelFactor2<Pose2Vector, gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor2<Pose2Vector, gtsam::Vector>;

  VehicleDynamicsFactorPose2Vector(gtsam::Key poseKey, gtsam::Key velKey, double cost_sigma)
      : Base(noise(cost_sigma), poseKey, velKey) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new VehicleDynamicsFactorPose2Vector(*this));
  }

  /// e = v(1) (the base's vy); ∂e/∂pose = 0 (1 × (3 + n)), ∂e/∂v = e₁ᵀ (1 × (3 + n)).
  gtsam::Vector evaluateError(const Pose2Vector& conf, const gtsam::Vector& vel,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN) const override {
    const size_t d = conf.dim();
    checkVehicleSize(vel.size(), d, "VehicleDynamicsFactorPose2Vector", "the velocity");
    const auto n = static_cast<Eigen::Index>(d);
    if (H1) *H1 = gtsam::Matrix::Zero(1, n);
    if (H2) {
      *H2 = gtsam::Matrix::Zero(1, n);
      (*H2)(0, 1) = 1.0;
    }
    return gtsam::Vector1(vehicleSidewaysVelocityPose2(vel));
  }

 private:
  static gtsam::SharedNoiseModel noise(double cost_sigma) {
    if (!(cost_sigma > 0.0) || !std::isfinite(cost_sigma))
      throw std::invalid_argument(
          "VehicleDynamicsFactorPose2Vector: cost_sigma must be finite and > 0");
    return gtsam::noiseModel::Isotropic::Sigma(1, cost_sigma);
  }
};

}  // namespace clamp
