/**
 * @file  ObstacleSDFFactorArm.h
 * @brief GPMP2's `ObstacleSDFFactorArm`: clamp::ObstacleSDFFactor (the same hinge-loss error and
 *        Jacobian) with GPMP2's constructor, an ArmModel and a SignedDistanceField by reference.
 *
 * Lifetime as in GPMP2: the factor keeps a reference to `sdf`, which must outlive the factor
 * (and every copy of the graph holding it). The arm's model is shared, so `arm` itself may go.
 * To have the factor share ownership of the field, use clamp::ObstacleSDFFactor with a
 * `SignedDistanceField::shared_ptr` and `arm.robotModel()`.
 */
#pragma once

#include <clamp/kinematics/ArmModel.h>
#include <clamp/obstacle/ObstacleSDFFactor.h>
#include <clamp/obstacle/SignedDistanceField.h>

#include <memory>

namespace clamp {

/// A shared pointer to `x` that owns nothing (for GPMP2's by-reference constructors).
template <class T>
std::shared_ptr<const T> borrowed(const T& x) {
  return std::shared_ptr<const T>(std::shared_ptr<const T>(), &x);
}

class ObstacleSDFFactorArm : public ObstacleSDFFactor {
 public:
  ObstacleSDFFactorArm(gtsam::Key poseKey, const ArmModel& arm, const SignedDistanceField& sdf,
                       double cost_sigma, double epsilon)
      : ObstacleSDFFactor(poseKey, arm.robotModel(), borrowed(sdf), cost_sigma, epsilon) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstacleSDFFactorArm(*this));
  }
};

}  // namespace clamp
