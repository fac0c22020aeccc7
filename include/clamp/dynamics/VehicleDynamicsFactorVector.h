/**
 * @file  VehicleDynamicsFactorVector.h
 * @brief GPMP2's non-holonomic factor on a vector-space mobile robot, q = (x, y, θ, arm…) with
 *        world-frame rates q̇: the sideways velocity ẏ cos θ − ẋ sin θ (VehicleDynamics.h) should
 *        be zero, whitened by an isotropic σ ("cost_sigma"). Only the first three entries of q
 *        and q̇ enter; the Jacobians span the whole variables, zero elsewhere.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/dynamics/VehicleDynamics.h>

#include <gtsam/linear/NoiseModel.h>
#include <gtsam/nonlinear/NonlinearFactor.h>

namespace clamp {

class VehicleDynamicsFactorVector : public gtsam::NoiseModelFactor2<gtsam::Vector, gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor2<gtsam::Vector, gtsam::Vector>;

  VehicleDynamicsFactorVector(gtsam::Key poseKey, gtsam::Key velKey, double cost_sigma)
      : Base(noise(cost_sigma), poseKey, velKey) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new VehicleDynamicsFactorVector(*this));
  }

  /// e = ẏ cos θ − ẋ sin θ; ∂e/∂θ = −(ẏ sin θ + ẋ cos θ), ∂e/∂(ẋ, ẏ) = (−sin θ, cos θ).
  gtsam::Vector evaluateError(const gtsam::Vector& conf, const gtsam::Vector& vel,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN) const override {
    checkVehicleSize(conf.size(), 0, "VehicleDynamicsFactorVector", "the configuration");
    checkVehicleSize(vel.size(), 0, "VehicleDynamicsFactorVector", "the velocity");
    gtsam::Matrix13 Hc, Hv;
    const double e = vehicleSidewaysVelocityVector3(conf.head<3>(), vel.head<3>(), &Hc, &Hv);
    if (H1) {
      *H1 = gtsam::Matrix::Zero(1, conf.size());
      H1->leftCols<3>() = Hc;
    }
    if (H2) {
      *H2 = gtsam::Matrix::Zero(1, vel.size());
      H2->leftCols<3>() = Hv;
    }
    return gtsam::Vector1(e);
  }

 private:
  static gtsam::SharedNoiseModel noise(double cost_sigma) {
    if (!(cost_sigma > 0.0) || !std::isfinite(cost_sigma))
      throw std::invalid_argument("VehicleDynamicsFactorVector: cost_sigma must be finite and > 0");
    return gtsam::noiseModel::Isotropic::Sigma(1, cost_sigma);
  }
};

}  // namespace clamp
