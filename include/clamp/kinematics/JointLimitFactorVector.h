/**
 * @file  JointLimitFactorVector.h
 * @brief GPMP2's joint-limit factor: per joint the hinge loss of JointLimitCost.h on q_i with
 *        limits [down_i, up_i] and margin thresh_i, whitened by an isotropic σ.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/JointLimitCost.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <stdexcept>

namespace clamp {

class JointLimitFactorVector : public gtsam::NoiseModelFactor1<gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Vector>;

  JointLimitFactorVector(gtsam::Key poseKey, const gtsam::SharedNoiseModel& cost_model,
                         const gtsam::Vector& down_limit, const gtsam::Vector& up_limit,
                         const gtsam::Vector& limit_thresh)
      : Base(cost_model, poseKey), down_(down_limit), up_(up_limit), thresh_(limit_thresh) {
    const auto n = static_cast<Eigen::Index>(cost_model->dim());
    if (down_.size() != n || up_.size() != n || thresh_.size() != n)
      throw std::invalid_argument("JointLimitFactorVector: limit vectors must have one entry per joint");
    if (((up_ - down_).array() < 0.0).any())
      throw std::invalid_argument("JointLimitFactorVector: a lower limit exceeds its upper limit");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new JointLimitFactorVector(*this));
  }

  /// e_i = hinge(q_i; down_i, up_i, thresh_i); ∂e/∂q diagonal with entries −1, 0 or +1.
  gtsam::Vector evaluateError(const gtsam::Vector& conf,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    if (conf.size() != down_.size())
      throw std::invalid_argument("JointLimitFactorVector: configuration has the wrong size");
    gtsam::Vector err(conf.size());
    if (H1) *H1 = gtsam::Matrix::Zero(conf.size(), conf.size());
    for (Eigen::Index i = 0; i < conf.size(); ++i) {
      double h = 0.0;
      err(i) = hingeLossJointLimitCost(conf(i), down_(i), up_(i), thresh_(i), &h);
      if (H1) (*H1)(i, i) = h;
    }
    return err;
  }

 private:
  gtsam::Vector down_, up_, thresh_;
};

}  // namespace clamp
