/**
 * @file  WorkspaceAxisPrior.h
 * @brief clamp's prior on the world direction of one axis of the tool frame (not a GPMP2
 *        factor): e = R(q) a − b for the unit axis a of the tool frame and the unit world
 *        direction b, 3 values. Rotations about b cost nothing, so a held glass can stay upright
 *        while the arm turns it about the vertical; an angle α between R a and b gives
 *        ‖e‖ = 2 sin(α/2).
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace clamp {

class WorkspaceAxisPrior : public gtsam::NoiseModelFactor1<gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Vector>;

  WorkspaceAxisPrior(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                     const Eigen::Vector3d& tool_axis, const Eigen::Vector3d& world_axis,
                     const gtsam::SharedNoiseModel& cost_model)
      : Base(cost_model, poseKey), robot_(std::move(robot)), a_(tool_axis), b_(world_axis) {
    if (!robot_) throw std::invalid_argument("WorkspaceAxisPrior: no robot");
    if (robot_->workspaceDim() != 3 || cost_model->dim() != 3)
      throw std::invalid_argument(
          "WorkspaceAxisPrior: needs a spatial robot and a 3-dimensional noise");
    for (const Eigen::Vector3d* v : {&a_, &b_})
      if (!v->allFinite() || std::abs(v->norm() - 1.0) > 1e-9)
        throw std::invalid_argument("WorkspaceAxisPrior: the axes must be unit vectors");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new WorkspaceAxisPrior(*this));
  }

  /// e = R(q) a − b; a body rotation δ moves R a by −R [a]× δ, so ∂e/∂q = −R [a]× J_ω with J_ω
  /// the rotation rows of the tool pose's tangent Jacobian.
  gtsam::Vector evaluateError(const gtsam::Vector& conf,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    gtsam::Matrix J;
    const gtsam::Pose3 T = robot_->toolPose(conf, H1 ? &J : nullptr);
    const Eigen::Matrix3d R = T.rotation().matrix();
    if (H1) *H1 = -R * gtsam::skewSymmetric(a_) * J.topRows(3);
    return R * a_ - b_;
  }

  const RobotModel& robot() const { return *robot_; }

 private:
  std::shared_ptr<const RobotModel> robot_;
  Eigen::Vector3d a_, b_;
};

}  // namespace clamp
