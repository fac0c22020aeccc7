/**
 * @file  TrajOptimizerSetting.h
 * @brief GPMP2's `TrajOptimizerSetting`: the settings of a batch trajectory optimisation, with
 *        GPMP2's fields, setters and defaults (total_step 10, total_time 1 s, start/goal prior
 *        σ 1e-4, ε 0.2, cost_sigma 0.1, obs_check_inter 5, Qc = I, Dogleg, rel_thresh 1e-2,
 *        max_iter 50, no joint limits, the last iteration reverted if it raised the error).
 *
 * Joint limits: GPMP2 releases differ (one `flag_limit` or separate position/velocity flags);
 * both spellings are here and `set_flag_limit(b)` sets both flags.
 */
#pragma once

#include <gtsam/base/Matrix.h>
#include <gtsam/linear/NoiseModel.h>

#include <cstddef>

namespace clamp {

struct TrajOptimizerSetting {
  enum IterationType { GaussNewton, LM, Dogleg };
  enum VerbosityLevel { None, Error };

  size_t dof = 0;
  size_t total_step = 10;
  double total_time = 1.0;
  gtsam::SharedNoiseModel conf_prior_model, vel_prior_model;

  bool flag_pos_limit = false, flag_vel_limit = false;
  gtsam::Vector joint_pos_limits_up, joint_pos_limits_down, vel_limits;
  gtsam::Vector pos_limit_thresh, vel_limit_thresh;
  gtsam::SharedNoiseModel pos_limit_model, vel_limit_model;

  double epsilon = 0.2;
  double cost_sigma = 0.1;
  size_t obs_check_inter = 5;
  gtsam::SharedNoiseModel Qc_model;

  IterationType opt_type = Dogleg;
  VerbosityLevel opt_verbosity = None;
  bool final_iter_no_increase = true;
  double rel_thresh = 1e-2;
  size_t max_iter = 50;

  /// dof 0 and no noise models: set every dof-dependent member yourself.
  TrajOptimizerSetting() = default;
  /// GPMP2's defaults for `system_dof` joints.
  explicit TrajOptimizerSetting(size_t system_dof);

  void set_total_step(size_t step) { total_step = step; }
  void set_total_time(double time) { total_time = time; }
  void set_conf_prior_model(double sigma);
  void set_vel_prior_model(double sigma);

  void set_flag_limit(bool flag) { flag_pos_limit = flag_vel_limit = flag; }
  void set_flag_pos_limit(bool flag) { flag_pos_limit = flag; }
  void set_flag_vel_limit(bool flag) { flag_vel_limit = flag; }
  void set_joint_pos_limits_up(const gtsam::Vector& v) { joint_pos_limits_up = v; }
  void set_joint_pos_limits_down(const gtsam::Vector& v) { joint_pos_limits_down = v; }
  void set_vel_limits(const gtsam::Vector& v) { vel_limits = v; }
  void set_pos_limit_thresh(const gtsam::Vector& v) { pos_limit_thresh = v; }
  void set_vel_limit_thresh(const gtsam::Vector& v) { vel_limit_thresh = v; }
  /// Diagonal σ per joint.
  void set_pos_limit_model(const gtsam::Vector& v);
  void set_vel_limit_model(const gtsam::Vector& v);

  void set_epsilon(double eps) { epsilon = eps; }
  void set_cost_sigma(double sigma) { cost_sigma = sigma; }
  void set_obs_check_inter(size_t inter) { obs_check_inter = inter; }

  /// Qc as a covariance (n × n, SPD).
  void set_Qc_model(const gtsam::Matrix& Qc);

  void setGaussNewton() { opt_type = GaussNewton; }
  void setLM() { opt_type = LM; }
  void setDogleg() { opt_type = Dogleg; }
  void setVerbosityNone() { opt_verbosity = None; }
  void setVerbosityError() { opt_verbosity = Error; }
  void set_rel_thresh(double thresh) { rel_thresh = thresh; }
  void set_max_iter(size_t iter) { max_iter = iter; }
};

}  // namespace clamp
