/**
 * @file  ObstaclePlanarSDFFactorArm.h
 * @brief GPMP2's `ObstaclePlanarSDFFactorArm`: clamp::ObstaclePlanarSDFFactor (same error and
 *        Jacobian: the spheres' x, y against a PlanarSDF) with GPMP2's constructor. The field is
 *        shared or referred to as in ObstacleSDFFactorArm.h.
 */
#pragma once

#include <clamp/obstacle/ObstacleSDFFactorArm.h>
#include <clamp/obstacle/PlanarSDF.h>

namespace clamp {

class ObstaclePlanarSDFFactorArm : public ObstaclePlanarSDFFactor {
 public:
  ObstaclePlanarSDFFactorArm(gtsam::Key poseKey, const ArmModel& arm, const PlanarSDF& sdf,
                             double cost_sigma, double epsilon)
      : ObstaclePlanarSDFFactor(poseKey, arm.robotModel(), shareOrBorrow(sdf), cost_sigma,
                                epsilon) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstaclePlanarSDFFactorArm(*this));
  }
};

}  // namespace clamp
