/**
 * @file  ObstaclePlanarSDFFactorGPArm.h
 * @brief GPMP2's `ObstaclePlanarSDFFactorGPArm`: clamp::ObstaclePlanarSDFFactorGP (same error
 *        and Jacobians) with GPMP2's constructor; the PlanarSDF is shared or referred to as in
 *        ObstacleSDFFactorArm.h, Qc is a Gaussian noise model.
 */
#pragma once

#include <clamp/gp/GPutils.h>
#include <clamp/obstacle/ObstacleSDFFactorArm.h>
#include <clamp/obstacle/ObstacleSDFFactorGP.h>
#include <clamp/obstacle/PlanarSDF.h>

namespace clamp {

class ObstaclePlanarSDFFactorGPArm : public ObstaclePlanarSDFFactorGP {
 public:
  ObstaclePlanarSDFFactorGPArm(gtsam::Key pose1Key, gtsam::Key vel1Key, gtsam::Key pose2Key,
                               gtsam::Key vel2Key, const ArmModel& arm, const PlanarSDF& sdf,
                               double cost_sigma, double epsilon,
                               const gtsam::SharedNoiseModel& Qc_model, double delta_t, double tau)
      : ObstaclePlanarSDFFactorGP(pose1Key, vel1Key, pose2Key, vel2Key, arm.robotModel(),
                                  shareOrBorrow(sdf), cost_sigma, epsilon, getQc(Qc_model), delta_t,
                                  tau) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstaclePlanarSDFFactorGPArm(*this));
  }
};

}  // namespace clamp
