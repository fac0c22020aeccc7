/**
 * @file  GaussianPriorWorkspacePositionArm.h
 * @brief GPMP2's `GaussianPriorWorkspacePositionArm`: the origin of link `joint` of an ArmModel
 *        against a desired position, e = p_joint(q) − p*. It is
 *        clamp::GaussianPriorWorkspacePosition (same error function, same Jacobian) on the arm's
 *        model with its end effector moved to that link's origin.
 */
#pragma once

#include <clamp/kinematics/ArmModel.h>
#include <clamp/kinematics/GaussianPriorWorkspacePosition.h>

#include <gtsam/geometry/Point3.h>

#include <stdexcept>

namespace clamp {

class GaussianPriorWorkspacePositionArm : public GaussianPriorWorkspacePosition {
 public:
  /// GPMP2's constructor; throws std::invalid_argument if `joint` is not a link of the arm.
  GaussianPriorWorkspacePositionArm(gtsam::Key poseKey, const ArmModel& robot, int joint,
                                    const gtsam::Point3& des_position,
                                    const gtsam::SharedNoiseModel& cost_model)
      : GaussianPriorWorkspacePosition(poseKey, atLink(robot, joint), des_position, cost_model) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new GaussianPriorWorkspacePositionArm(*this));
  }

 private:
  static std::shared_ptr<const RobotModel> atLink(const ArmModel& robot, int joint) {
    if (joint < 0 || static_cast<size_t>(joint) >= robot.dof())
      throw std::invalid_argument("GaussianPriorWorkspacePositionArm: joint " +
                                  std::to_string(joint) + " is not a link of the arm");
    return std::make_shared<const RobotModel>(
        robot.model().withEndEffector(static_cast<size_t>(joint), Eigen::Vector3d::Zero()));
  }
};

}  // namespace clamp
