/**
 * @file  ObstacleSDFFactorArm.h
 * @brief GPMP2's `ObstacleSDFFactorArm`: clamp::ObstacleSDFFactor (the same hinge-loss error and
 *        Jacobian) with GPMP2's constructor, an ArmModel and a SignedDistanceField by reference.
 *
 * Lifetimes: the arm's model is shared, so `arm` itself may go out of scope. A field owned by a
 * shared_ptr (std::make_shared, loadSignedDistanceField, readSDFvolfile, datasetSDF) is shared
 * too, so the graph never dangles; a field that is a plain object is referred to, as in GPMP2,
 * and must outlive the factor and every copy of the graph holding it.
 */
#pragma once

#include <clamp/kinematics/ArmModel.h>
#include <clamp/obstacle/ObstacleSDFFactor.h>
#include <clamp/obstacle/SignedDistanceField.h>

#include <memory>

namespace clamp {

/// For GPMP2's by-reference constructors: a pointer sharing ownership of `field` when a
/// shared_ptr owns it, else one that owns nothing (then `field` must outlive its users).
template <class FIELD>
std::shared_ptr<const FIELD> shareOrBorrow(const FIELD& field) {
  if (std::shared_ptr<const FIELD> owned = field.weak_from_this().lock()) return owned;
  return std::shared_ptr<const FIELD>(std::shared_ptr<const FIELD>(), &field);
}

class ObstacleSDFFactorArm : public ObstacleSDFFactor {
 public:
  ObstacleSDFFactorArm(gtsam::Key poseKey, const ArmModel& arm, const SignedDistanceField& sdf,
                       double cost_sigma, double epsilon)
      : ObstacleSDFFactor(poseKey, arm.robotModel(), shareOrBorrow(sdf), cost_sigma, epsilon) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstacleSDFFactorArm(*this));
  }
};

}  // namespace clamp
