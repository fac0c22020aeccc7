/**
 * @file  TrajUtils.h
 * @brief GPMP2's trajectory utilities: the straight-line initial trajectory and GP
 *        interpolation of a solved trajectory (keys Symbol('x', i), Symbol('v', i)), for arms
 *        (gtsam::Vector positions) and mobile robots (gtsam::Pose2 or Pose2Vector positions).
 *
 * GPMP2's `interpolatePose2Traj` (a bare base) is not provided.
 */
#pragma once

#include <clamp/geometry/Pose2Vector.h>

#include <gtsam/geometry/Pose2.h>
#include <gtsam/linear/NoiseModel.h>
#include <gtsam/nonlinear/Values.h>

#include <cstddef>

namespace clamp {

/// x(i) = (1 − i/N) init_conf + (i/N) end_conf, i = 0..N (the ends exactly), and every v(i) =
/// (end_conf − init_conf) / N — GPMP2's rule, which does not divide by Δt. Throws
/// std::invalid_argument if total_step is 0 or the sizes differ.
gtsam::Values initArmTrajStraightLine(const gtsam::Vector& init_conf,
                                      const gtsam::Vector& end_conf, size_t total_step);

/// Every x/v of `opt_values` (0..N, as solved) with `output_inter_step` GP-interpolated states
/// between each pair, renumbered 0..N·(output_inter_step + 1).
gtsam::Values interpolateArmTraj(const gtsam::Values& opt_values,
                                 const gtsam::SharedNoiseModel& Qc_model, double delta_t,
                                 size_t output_inter_step);

/// The same for states start_index..end_index only, renumbered from 0.
gtsam::Values interpolateArmTraj(const gtsam::Values& opt_values,
                                 const gtsam::SharedNoiseModel& Qc_model, double delta_t,
                                 size_t output_inter_step, size_t start_index, size_t end_index);

/// A mobile arm's straight line: x(i) = Pose2Vector(interpolate<Pose2>(init_pose, end_pose, i/N),
/// (1 − i/N) init_conf + (i/N) end_conf), the poses on SE(2)'s geodesic, i = 0..N. Every v(i) is
/// GPMP2's (end − start) / N of the flattened (x, y, θ, conf): a world-frame difference with θ
/// not wrapped, divided by the step count rather than a time, although the graph reads v as a
/// body twist per second. That quirk is kept for GPMP2's initial values; it only seeds the solver.
/// Throws std::invalid_argument if total_step is 0 or the configurations differ in size.
gtsam::Values initPose2VectorTrajStraightLine(const gtsam::Pose2& init_pose,
                                              const gtsam::Vector& init_conf,
                                              const gtsam::Pose2& end_pose,
                                              const gtsam::Vector& end_conf, size_t total_step);

/// A bare base's straight line: x(i) = interpolate<Pose2>(init_pose, end_pose, i/N), every v(i)
/// = (end − start) / N of (x, y, θ), with the same quirk as initPose2VectorTrajStraightLine.
gtsam::Values initPose2TrajStraightLine(const gtsam::Pose2& init_pose,
                                        const gtsam::Pose2& end_pose, size_t total_step);

/// GPMP2's interpolatePose2MobileArmTraj: states start_index..end_index of `opt_values`
/// (Pose2Vector x, Vector v) with `output_inter_step` Lie-GP-interpolated states between each
/// pair, renumbered from 0.
gtsam::Values interpolatePose2VectorTraj(const gtsam::Values& opt_values,
                                         const gtsam::SharedNoiseModel& Qc_model, double delta_t,
                                         size_t output_inter_step, size_t start_index,
                                         size_t end_index);

}  // namespace clamp
