/**
 * @file  JointLimitFactorPose2Vector.h
 * @brief GPMP2's joint-limit factor on a mobile arm: the hinge loss of JointLimitCost.h on each
 *        arm joint, whitened by an isotropic σ. The base (x, y, θ) has no limits.
 *
 * As in GPMP2 the factor's dimension is the variable's, 3 + n: the limits, thresholds and noise
 * model are given for all 3 + n entries, and the first three (the base's) are ignored, their
 * errors always zero.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/geometry/Pose2Vector.h>
#include <clamp/kinematics/JointLimitCost.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <sstream>
#include <stdexcept>

namespace clamp {

class JointLimitFactorPose2Vector : public gtsam::NoiseModelFactor1<Pose2Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<Pose2Vector>;

  /// Every vector and the cost model have 3 + n entries; entries 0..2 are not used.
  JointLimitFactorPose2Vector(gtsam::Key poseKey, const gtsam::SharedNoiseModel& cost_model,
                              const gtsam::Vector& down_limit, const gtsam::Vector& up_limit,
                              const gtsam::Vector& limit_thresh)
      : Base(cost_model, poseKey), down_(down_limit), up_(up_limit), thresh_(limit_thresh) {
    const auto d = static_cast<Eigen::Index>(cost_model->dim());
    if (d < 3 || down_.size() != d || up_.size() != d || thresh_.size() != d)
      throw std::invalid_argument(
          "JointLimitFactorPose2Vector: the cost model and limit vectors need one entry per "
          "variable dimension (3 base + n arm joints)");
    if (((up_ - down_).tail(d - 3).array() < 0.0).any())
      throw std::invalid_argument(
          "JointLimitFactorPose2Vector: a lower limit exceeds its upper limit");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new JointLimitFactorPose2Vector(*this));
  }

  /// e = (0, 0, 0, hinge(c_i; down_{3+i}, up_{3+i}, thresh_{3+i})…) for the arm's joints c;
  /// ∂e/∂δ diagonal, zero on the base, −1, 0 or +1 on the arm.
  gtsam::Vector evaluateError(const Pose2Vector& pose,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    const gtsam::Vector& conf = pose.configuration();
    const auto d = static_cast<Eigen::Index>(pose.dim());
    if (d != down_.size()) {
      std::ostringstream msg;
      msg << "JointLimitFactorPose2Vector: the pose has dimension " << d << ", the limits "
          << down_.size();
      throw std::invalid_argument(msg.str());
    }
    gtsam::Vector err = gtsam::Vector::Zero(d);
    if (H1) *H1 = gtsam::Matrix::Zero(d, d);
    for (Eigen::Index i = 0; i < conf.size(); ++i) {
      double h = 0.0;
      err(3 + i) = hingeLossJointLimitCost(conf(i), down_(3 + i), up_(3 + i), thresh_(3 + i), &h);
      if (H1) (*H1)(3 + i, 3 + i) = h;
    }
    return err;
  }

 private:
  gtsam::Vector down_, up_, thresh_;
};

}  // namespace clamp
