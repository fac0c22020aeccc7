/**
 * @file  VelocityLimitFactorVector.h
 * @brief GPMP2's velocity-limit factor: per joint the hinge loss of JointLimitCost.h on q̇_i with
 *        limits [−limit_i, limit_i] and margin thresh_i, whitened by an isotropic σ.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/JointLimitCost.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <stdexcept>

namespace clamp {

class VelocityLimitFactorVector : public gtsam::NoiseModelFactor1<gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Vector>;

  VelocityLimitFactorVector(gtsam::Key velKey, const gtsam::SharedNoiseModel& cost_model,
                            const gtsam::Vector& vel_limit, const gtsam::Vector& limit_thresh)
      : Base(cost_model, velKey), limit_(vel_limit), thresh_(limit_thresh) {
    const auto n = static_cast<Eigen::Index>(cost_model->dim());
    if (limit_.size() != n || thresh_.size() != n)
      throw std::invalid_argument("VelocityLimitFactorVector: limit vectors must have one entry per joint");
    if (limit_.minCoeff() <= 0.0)
      throw std::invalid_argument("VelocityLimitFactorVector: velocity limits must be > 0");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new VelocityLimitFactorVector(*this));
  }

  /// e_i = hinge(q̇_i; −limit_i, limit_i, thresh_i); ∂e/∂q̇ diagonal with −1, 0 or +1.
  gtsam::Vector evaluateError(const gtsam::Vector& vel,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    if (vel.size() != limit_.size())
      throw std::invalid_argument("VelocityLimitFactorVector: velocity has the wrong size");
    gtsam::Vector err(vel.size());
    if (H1) *H1 = gtsam::Matrix::Zero(vel.size(), vel.size());
    for (Eigen::Index i = 0; i < vel.size(); ++i) {
      double h = 0.0;
      err(i) = hingeLossJointLimitCost(vel(i), -limit_(i), limit_(i), thresh_(i), &h);
      if (H1) (*H1)(i, i) = h;
    }
    return err;
  }

 private:
  gtsam::Vector limit_, thresh_;
};

}  // namespace clamp
