/**
 * @file  TrajUtils.h
 * @brief GPMP2's trajectory utilities for arms: the straight-line initial trajectory and GP
 *        interpolation of a solved trajectory (keys Symbol('x', i), Symbol('v', i)).
 *
 * The mobile-base variants (`initPose2VectorTrajStraightLine`, `initPose2TrajStraightLine`,
 * `interpolatePose2MobileArmTraj`, `interpolatePose2Traj`) are not provided.
 */
#pragma once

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

}  // namespace clamp
