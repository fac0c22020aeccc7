/**
 * @file  GoalFactorArm.h
 * @brief GPMP2's `GoalFactorArm`: the origin of an arm's last link frame against a destination
 *        point, e = p(q) − p*. It is clamp::GaussianPriorWorkspacePosition (the same error
 *        function and Jacobian) on the Arm's model, whose end effector is that origin.
 */
#pragma once

#include <clamp/kinematics/Arm.h>
#include <clamp/kinematics/GaussianPriorWorkspacePosition.h>

#include <gtsam/geometry/Point3.h>

namespace clamp {

class GoalFactorArm : public GaussianPriorWorkspacePosition {
 public:
  /// GPMP2's constructor: key, cost model (3-dimensional), arm, destination (m).
  GoalFactorArm(gtsam::Key poseKey, const gtsam::SharedNoiseModel& cost_model, const Arm& arm,
                const gtsam::Point3& dest_point)
      : GaussianPriorWorkspacePosition(poseKey, arm.robotModel(), dest_point, cost_model) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new GoalFactorArm(*this));
  }
};

}  // namespace clamp
