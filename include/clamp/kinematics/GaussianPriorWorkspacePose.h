/**
 * @file  GaussianPriorWorkspacePose.h
 * @brief GPMP2's Gaussian prior on the pose of a robot frame: here the tool frame of clamp's
 *        RobotModel, 6 values e = Pose3 local coordinates of T(q) around T* (Logmap(T*⁻¹ T)
 *        with GTSAM_POSE3_EXPMAP), rotation first.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/geometry/Pose3.h>
#include <gtsam/nonlinear/NonlinearFactor.h>

#include <memory>
#include <stdexcept>

namespace clamp {

class GaussianPriorWorkspacePose : public gtsam::NoiseModelFactor1<gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Vector>;

  GaussianPriorWorkspacePose(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                             const gtsam::Pose3& des_pose,
                             const gtsam::SharedNoiseModel& cost_model)
      : Base(cost_model, poseKey), robot_(std::move(robot)), target_(des_pose) {
    if (!robot_) throw std::invalid_argument("GaussianPriorWorkspacePose: no robot");
    if (robot_->workspaceDim() != 3 || cost_model->dim() != 6)
      throw std::invalid_argument(
          "GaussianPriorWorkspacePose: needs a spatial robot and a 6-dimensional noise");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new GaussianPriorWorkspacePose(*this));
  }

  /// e = Logmap(T*⁻¹ T(q)); ∂e/∂q = (GTSAM's ∂e/∂T) · (the tool pose's tangent Jacobian).
  gtsam::Vector evaluateError(const gtsam::Vector& conf,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    if (H1) {
      gtsam::Matrix J;
      const gtsam::Pose3 T = robot_->toolPose(conf, &J);
      gtsam::Matrix6 H_t;
      const gtsam::Vector e = target_.logmap(T, {}, H_t);
      *H1 = H_t * J;
      return e;
    }
    return target_.logmap(robot_->toolPose(conf));
  }

  const RobotModel& robot() const { return *robot_; }

 private:
  std::shared_ptr<const RobotModel> robot_;
  gtsam::Pose3 target_;
};

}  // namespace clamp
