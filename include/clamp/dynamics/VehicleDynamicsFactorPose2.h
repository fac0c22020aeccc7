/**
 * @file  VehicleDynamicsFactorPose2.h
 * @brief GPMP2's non-holonomic factor on a bare mobile base: its body-frame sideways velocity vy
 *        (VehicleDynamics.h) should be zero, whitened by an isotropic σ ("cost_sigma").
 */
#pragma once

#include <clamp/config.h>
#include <clamp/dynamics/VehicleDynamics.h>

#include <gtsam/geometry/Pose2.h>
#include <gtsam/linear/NoiseModel.h>
#include <gtsam/nonlinear/NonlinearFactor.h>

namespace clamp {

class VehicleDynamicsFactorPose2 : public gtsam::NoiseModelFactor2<gtsam::Pose2, gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor2<gtsam::Pose2, gtsam::Vector>;

  VehicleDynamicsFactorPose2(gtsam::Key poseKey, gtsam::Key velKey, double cost_sigma)
      : Base(noise(cost_sigma), poseKey, velKey) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new VehicleDynamicsFactorPose2(*this));
  }

  /// e = vy; ∂e/∂pose = 0 (1 × 3), ∂e/∂v = (0, 1, 0).
  gtsam::Vector evaluateError(const gtsam::Pose2& /*pose*/, const gtsam::Vector& vel,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN) const override {
    checkVehicleSize(vel.size(), 3, "VehicleDynamicsFactorPose2", "the velocity");
    if (H1) *H1 = gtsam::Matrix::Zero(1, 3);
    if (H2) {
      *H2 = gtsam::Matrix::Zero(1, 3);
      (*H2)(0, 1) = 1.0;
    }
    return gtsam::Vector1(vehicleSidewaysVelocityPose2(vel));
  }

 private:
  static gtsam::SharedNoiseModel noise(double cost_sigma) {
    if (!(cost_sigma > 0.0) || !std::isfinite(cost_sigma))
      throw std::invalid_argument("VehicleDynamicsFactorPose2: cost_sigma must be finite and > 0");
    return gtsam::noiseModel::Isotropic::Sigma(1, cost_sigma);
  }
};

}  // namespace clamp
