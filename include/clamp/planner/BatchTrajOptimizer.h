/**
 * @file  BatchTrajOptimizer.h
 * @brief GPMP2's batch planners for arms and mobile arms: `BatchTrajOptimize3DArm` / `2DArm`
 *        and `BatchTrajOptimizePose2MobileArm3D` / `2D` build GPMP2's planning graph from
 *        clamp's factors and solve it with GPMP2's optimisation loop; `CollisionCost*` score a
 *        trajectory; `optimize` is that loop.
 *
 * The graph, for i = 0..total_step with keys Symbol('x', i), Symbol('v', i): priors on x0, v0
 * (start) and xN, vN (goal) with conf/vel_prior_model; joint position/velocity limit factors on
 * every state when enabled; an ObstacleSDFFactorArm on every x_i; and on every interval
 * obs_check_inter ObstacleSDFFactorGPArm at τ = j·Δt/(obs_check_inter + 1) followed by the
 * GaussianProcessPriorLinear, Δt = total_time / total_step. The order is GPMP2's, so GTSAM orders
 * and eliminates the same graph.
 *
 * A mobile arm (Pose2MobileArmModel) gets the same graph on Pose2Vector positions and gtsam::Vector
 * velocities (body twist, then arm rates): PriorFactor<Pose2Vector> / PriorFactor<Vector> at
 * both ends, JointLimitFactorPose2Vector (limits given for all 3 + n entries, the base's unused)
 * and VelocityLimitFactorVector when enabled, ObstacleSDFFactorPose2MobileArm (Planar… in 2D)
 * on every state, and per interval the GP-interpolated obstacle factors then the
 * GaussianProcessPriorPose2Vector. Like GPMP2's planner this adds no vehicle-dynamics
 * (non-holonomic) factor: the base may slide sideways. To plan a car-like base, build the graph
 * with BatchTrajGraphPose2MobileArm*, add VehicleDynamicsFactorPose2Vector per state, and call
 * `optimize`.
 *
 * Not provided: GPMP2's planner for a bare base (it has none either, only its collision cost,
 * which is here) and those for Mobile2Arms / VetLin robots (no RobotModel counterpart).
 */
#pragma once

#include <clamp/geometry/Pose2Vector.h>
#include <clamp/kinematics/ArmModel.h>
#include <clamp/kinematics/Pose2MobileModel.h>
#include <clamp/obstacle/PlanarSDF.h>
#include <clamp/obstacle/SignedDistanceField.h>
#include <clamp/planner/TrajOptimizerSetting.h>

#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/Values.h>

namespace clamp {

/// Plans in a 2D field (the spheres' x, y); returns x(0..N), v(0..N). Throws
/// std::invalid_argument naming the setting that does not fit the arm or the initial values.
gtsam::Values BatchTrajOptimize2DArm(const ArmModel& arm, const PlanarSDF& sdf,
                                     const gtsam::Vector& start_conf,
                                     const gtsam::Vector& start_vel, const gtsam::Vector& end_conf,
                                     const gtsam::Vector& end_vel, const gtsam::Values& init_values,
                                     const TrajOptimizerSetting& setting);

/// Plans in a 3D field; returns x(0..N), v(0..N).
gtsam::Values BatchTrajOptimize3DArm(const ArmModel& arm, const SignedDistanceField& sdf,
                                     const gtsam::Vector& start_conf,
                                     const gtsam::Vector& start_vel, const gtsam::Vector& end_conf,
                                     const gtsam::Vector& end_vel, const gtsam::Values& init_values,
                                     const TrajOptimizerSetting& setting);

/// The planner's graph without solving it (GPMP2 builds it inside BatchTrajOptimize*): for the
/// initial error, or to add factors before calling `optimize`.
gtsam::NonlinearFactorGraph BatchTrajGraph3DArm(const ArmModel& arm, const SignedDistanceField& sdf,
                                                const gtsam::Vector& start_conf,
                                                const gtsam::Vector& start_vel,
                                                const gtsam::Vector& end_conf,
                                                const gtsam::Vector& end_vel,
                                                const TrajOptimizerSetting& setting);
gtsam::NonlinearFactorGraph BatchTrajGraph2DArm(const ArmModel& arm, const PlanarSDF& sdf,
                                                const gtsam::Vector& start_conf,
                                                const gtsam::Vector& start_vel,
                                                const gtsam::Vector& end_conf,
                                                const gtsam::Vector& end_vel,
                                                const TrajOptimizerSetting& setting);

/// Σ over the states x_i, i < result.size()/2, of the unwhitened hinge errors of every sphere
/// with ε = 0 (the penetration depth sum, metres), GPMP2's collision check.
double CollisionCost2DArm(const ArmModel& arm, const PlanarSDF& sdf, const gtsam::Values& result,
                          const TrajOptimizerSetting& setting);
double CollisionCost3DArm(const ArmModel& arm, const SignedDistanceField& sdf,
                          const gtsam::Values& result, const TrajOptimizerSetting& setting);

/// Plans a mobile arm in a 2D field (the spheres' x, y); returns x(0..N) (Pose2Vector), v(0..N).
/// Throws std::invalid_argument naming the setting that does not fit the robot or the initial
/// values.
gtsam::Values BatchTrajOptimizePose2MobileArm2D(
    const Pose2MobileArmModel& marm, const PlanarSDF& sdf, const Pose2Vector& start_conf,
    const gtsam::Vector& start_vel, const Pose2Vector& end_conf, const gtsam::Vector& end_vel,
    const gtsam::Values& init_values, const TrajOptimizerSetting& setting);

/// Plans a mobile arm in a 3D field; returns x(0..N), v(0..N).
gtsam::Values BatchTrajOptimizePose2MobileArm3D(
    const Pose2MobileArmModel& marm, const SignedDistanceField& sdf,
    const Pose2Vector& start_conf, const gtsam::Vector& start_vel, const Pose2Vector& end_conf,
    const gtsam::Vector& end_vel, const gtsam::Values& init_values,
    const TrajOptimizerSetting& setting);

/// GPMP2's name for BatchTrajOptimizePose2MobileArm3D.
inline gtsam::Values BatchTrajOptimizePose2MobileArm(
    const Pose2MobileArmModel& marm, const SignedDistanceField& sdf,
    const Pose2Vector& start_conf, const gtsam::Vector& start_vel, const Pose2Vector& end_conf,
    const gtsam::Vector& end_vel, const gtsam::Values& init_values,
    const TrajOptimizerSetting& setting) {
  return BatchTrajOptimizePose2MobileArm3D(marm, sdf, start_conf, start_vel, end_conf, end_vel,
                                           init_values, setting);
}

/// The mobile-arm planners' graphs without solving them.
gtsam::NonlinearFactorGraph BatchTrajGraphPose2MobileArm2D(
    const Pose2MobileArmModel& marm, const PlanarSDF& sdf, const Pose2Vector& start_conf,
    const gtsam::Vector& start_vel, const Pose2Vector& end_conf, const gtsam::Vector& end_vel,
    const TrajOptimizerSetting& setting);
gtsam::NonlinearFactorGraph BatchTrajGraphPose2MobileArm3D(
    const Pose2MobileArmModel& marm, const SignedDistanceField& sdf,
    const Pose2Vector& start_conf, const gtsam::Vector& start_vel, const Pose2Vector& end_conf,
    const gtsam::Vector& end_vel, const TrajOptimizerSetting& setting);

/// Penetration depth sums (ε = 0) of a mobile arm's or a bare base's trajectory, as for an arm;
/// result holds Pose2Vector (arm) or gtsam::Pose2 (base) x_i.
double CollisionCostPose2MobileArm2D(const Pose2MobileArmModel& marm, const PlanarSDF& sdf,
                                     const gtsam::Values& result,
                                     const TrajOptimizerSetting& setting);
double CollisionCostPose2MobileArm3D(const Pose2MobileArmModel& marm,
                                     const SignedDistanceField& sdf, const gtsam::Values& result,
                                     const TrajOptimizerSetting& setting);
/// GPMP2's name for CollisionCostPose2MobileArm3D.
inline double CollisionCostPose2MobileArm(const Pose2MobileArmModel& marm,
                                          const SignedDistanceField& sdf,
                                          const gtsam::Values& result,
                                          const TrajOptimizerSetting& setting) {
  return CollisionCostPose2MobileArm3D(marm, sdf, result, setting);
}
double CollisionCostPose2MobileBase2D(const Pose2MobileBaseModel& robot, const PlanarSDF& sdf,
                                      const gtsam::Values& result,
                                      const TrajOptimizerSetting& setting);
double CollisionCostPose2MobileBase(const Pose2MobileBaseModel& robot,
                                    const SignedDistanceField& sdf, const gtsam::Values& result,
                                    const TrajOptimizerSetting& setting);

/// GPMP2's optimisation loop: GTSAM's Dogleg (initial radius 0.2), LM (λ₀ = 100) or
/// Gauss–Newton by `setting.opt_type`, at most max_iter iterations, stopping on GTSAM's
/// convergence test with relative tolerance rel_thresh. If the last iteration raised the error and
/// `iter_no_increase`, the values before it are returned.
gtsam::Values optimize(const gtsam::NonlinearFactorGraph& graph, const gtsam::Values& init_values,
                       const TrajOptimizerSetting& setting, bool iter_no_increase = true);

}  // namespace clamp
