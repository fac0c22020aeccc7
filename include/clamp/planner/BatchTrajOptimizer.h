/**
 * @file  BatchTrajOptimizer.h
 * @brief GPMP2's batch planners for arms: `BatchTrajOptimize3DArm` / `2DArm` build GPMP2's
 *        planning graph from clamp's factors and solve it with GPMP2's optimisation loop;
 *        `CollisionCost3DArm` / `2DArm` score a trajectory; `optimize` is that loop.
 *
 * The graph, for i = 0..total_step with keys Symbol('x', i), Symbol('v', i): priors on x0, v0
 * (start) and xN, vN (goal) with conf/vel_prior_model; joint position/velocity limit factors on
 * every state when enabled; an ObstacleSDFFactorArm on every x_i; and on every interval
 * obs_check_inter ObstacleSDFFactorGPArm at τ = j·Δt/(obs_check_inter + 1) followed by the
 * GaussianProcessPriorLinear, Δt = total_time / total_step. The order is GPMP2's, so GTSAM orders
 * and eliminates the same graph.
 *
 * The mobile-base planners (`BatchTrajOptimizePose2Mobile*`) are not provided.
 */
#pragma once

#include <clamp/kinematics/ArmModel.h>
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

/// GPMP2's optimisation loop: GTSAM's Dogleg (initial radius 0.2), LM (λ₀ = 100) or
/// Gauss–Newton by `setting.opt_type`, at most max_iter iterations, stopping on GTSAM's
/// convergence test with relative tolerance rel_thresh. If the last iteration raised the error and
/// `iter_no_increase`, the values before it are returned.
gtsam::Values optimize(const gtsam::NonlinearFactorGraph& graph, const gtsam::Values& init_values,
                       const TrajOptimizerSetting& setting, bool iter_no_increase = true);

}  // namespace clamp
