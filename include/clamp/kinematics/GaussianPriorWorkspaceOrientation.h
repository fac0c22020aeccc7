/**
 * @file  GaussianPriorWorkspaceOrientation.h
 * @brief GPMP2's Gaussian prior on the orientation of a robot frame: here the tool frame of
 *        clamp's RobotModel (the end-effector point with the tip link's orientation), 3 values
 *        e = Rot3 local coordinates of R(q) around R* (Logmap(R*ᵀ R) with GTSAM_ROT3_EXPMAP).
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/geometry/Rot3.h>
#include <gtsam/nonlinear/NonlinearFactor.h>

#include <memory>
#include <stdexcept>

namespace clamp {

class GaussianPriorWorkspaceOrientation : public gtsam::NoiseModelFactor1<gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Vector>;

  GaussianPriorWorkspaceOrientation(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                                    const gtsam::Rot3& des_orientation,
                                    const gtsam::SharedNoiseModel& cost_model)
      : Base(cost_model, poseKey), robot_(std::move(robot)), target_(des_orientation) {
    if (!robot_) throw std::invalid_argument("GaussianPriorWorkspaceOrientation: no robot");
    if (robot_->workspaceDim() != 3 || cost_model->dim() != 3)
      throw std::invalid_argument(
          "GaussianPriorWorkspaceOrientation: needs a spatial robot and a 3-dimensional noise");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new GaussianPriorWorkspaceOrientation(*this));
  }

  /// e = Logmap(R*ᵀ R(q)); ∂e/∂q = (∂e/∂R, GTSAM's J_r⁻¹(e)) · (the rotation rows of the
  /// tool pose's tangent Jacobian).
  gtsam::Vector evaluateError(const gtsam::Vector& conf,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    if (H1) {
      gtsam::Matrix J;
      const gtsam::Pose3 T = robot_->toolPose(conf, &J);
      gtsam::Matrix3 H_r;
      const gtsam::Vector e = target_.logmap(T.rotation(), {}, H_r);
      *H1 = H_r * J.topRows(3);
      return e;
    }
    return target_.logmap(robot_->toolPose(conf).rotation());
  }

  const RobotModel& robot() const { return *robot_; }

 private:
  std::shared_ptr<const RobotModel> robot_;
  gtsam::Rot3 target_;
};

}  // namespace clamp
