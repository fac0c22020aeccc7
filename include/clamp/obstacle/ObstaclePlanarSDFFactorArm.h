/**
 * @file  ObstaclePlanarSDFFactorArm.h
 * @brief GPMP2's `ObstaclePlanarSDFFactorArm`: clamp::ObstaclePlanarSDFFactor (same error and
 *        Jacobian: the spheres' x, y against a PlanarSDF) with GPMP2's constructor. The field is
 *        held by reference and must outlive the factor, as in GPMP2.
 */
#pragma once

#include <clamp/obstacle/ObstacleSDFFactorArm.h>
#include <clamp/obstacle/PlanarSDF.h>

namespace clamp {

class ObstaclePlanarSDFFactorArm : public ObstaclePlanarSDFFactor {
 public:
  ObstaclePlanarSDFFactorArm(gtsam::Key poseKey, const ArmModel& arm, const PlanarSDF& sdf,
                             double cost_sigma, double epsilon)
      : ObstaclePlanarSDFFactor(poseKey, arm.robotModel(), borrowed(sdf), cost_sigma, epsilon) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstaclePlanarSDFFactorArm(*this));
  }
};

}  // namespace clamp
