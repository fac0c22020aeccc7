/**
 * @file  ObstacleSDFFactorGPArm.h
 * @brief GPMP2's `ObstacleSDFFactorGPArm`: clamp::ObstacleSDFFactorGP (the obstacle error at the
 *        GP-interpolated configuration, same Jacobians) with GPMP2's constructor: an ArmModel, a
 *        SignedDistanceField (shared if a shared_ptr owns it, else referred to, as in GPMP2: see
 *        ObstacleSDFFactorArm.h) and Qc as a
 *        Gaussian noise model.
 */
#pragma once

#include <clamp/gp/GPutils.h>
#include <clamp/obstacle/ObstacleSDFFactorArm.h>
#include <clamp/obstacle/ObstacleSDFFactorGP.h>

namespace clamp {

class ObstacleSDFFactorGPArm : public ObstacleSDFFactorGP {
 public:
  ObstacleSDFFactorGPArm(gtsam::Key pose1Key, gtsam::Key vel1Key, gtsam::Key pose2Key,
                         gtsam::Key vel2Key, const ArmModel& arm, const SignedDistanceField& sdf,
                         double cost_sigma, double epsilon, const gtsam::SharedNoiseModel& Qc_model,
                         double delta_t, double tau)
      : ObstacleSDFFactorGP(pose1Key, vel1Key, pose2Key, vel2Key, arm.robotModel(),
                            shareOrBorrow(sdf), cost_sigma, epsilon, getQc(Qc_model), delta_t,
                            tau) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstacleSDFFactorGPArm(*this));
  }
};

}  // namespace clamp
