// Incremental replanning on GTSAM's ISAM2, with the method names of GPMP2's ISAM2TrajOptimizer:
// build GPMP2's planning graph once (initFactorGraph, initValues, update), then, while the robot
// executes it, fix the state it is in (fixConfigAndVel), change the goal, swap the obstacles
// (changeField), add state estimates, and update again: ISAM2 re-eliminates only what the
// changes touch. The graph is clamp's: GaussianProcessPriorLinear, ObstacleSDFFactor(GP) on
// clamp::RobotModel's body spheres, PriorFactor<Vector> on the keys Symbol('x', i) and
// Symbol('v', i).
#pragma once

#include <clamp/kinematics/RobotModel.h>
#include <clamp/obstacle/PlanarSDF.h>
#include <clamp/obstacle/SignedDistanceField.h>

#include <gtsam/nonlinear/ISAM2.h>
#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/Values.h>

#include <functional>
#include <memory>
#include <utility>
#include <vector>

namespace clamp {

/// The settings the planning graph is built with (GPMP2's TrajOptimizerSetting's fields of the
/// same meaning, as plain values) and ISAM2's relinearisation threshold.
struct ISAM2TrajOptimizerSettings {
  size_t total_step = 10;       ///< N intervals; N + 1 support states
  double total_time = 1.0;      ///< seconds; Δt = total_time / N
  gtsam::Matrix Qc;             ///< GP acceleration PSD, dof × dof (empty: the identity)
  double conf_prior_sigma = 1e-4;  ///< σ of the start, goal and fixing configuration priors
  double vel_prior_sigma = 1e-4;   ///< σ of the start, goal and fixing velocity priors
  double epsilon = 0.2;            ///< obstacle safety distance ε, metres
  double cost_sigma = 0.1;         ///< σ_obs of the obstacle factors
  size_t obs_check_inter = 5;      ///< GP-interpolated obstacle factors per interval
  double relinearize_threshold = 1e-3;  ///< ISAM2: relinearise variables moved by more than this
};

/// GPMP2's ISAM2TrajOptimizer on clamp's factors, for a planar (FIELD = PlanarSDF) or spatial
/// (FIELD = SignedDistanceField) robot. Every change is queued and takes effect at update().
template <class FIELD>
class ISAM2TrajOptimizer {
 public:
  /// Throws std::invalid_argument naming a bad setting.
  ISAM2TrajOptimizer(std::shared_ptr<const RobotModel> robot, std::shared_ptr<const FIELD> field,
                     const ISAM2TrajOptimizerSettings& settings);

  /// GPMP2's planning graph: start and goal priors, a GP prior per interval, an obstacle factor
  /// per support state and obs_check_inter GP-interpolated ones per interval.
  void initFactorGraph(const gtsam::Vector& start_conf, const gtsam::Vector& start_vel,
                       const gtsam::Vector& goal_conf, const gtsam::Vector& goal_vel);
  /// The values the first update linearises at (every x_i and v_i).
  void initValues(const gtsam::Values& init_values);
  /// One ISAM2 update with the queued changes: one Gauss-Newton step on the variables that
  /// moved more than the relinearisation threshold. Call it again to iterate (error() tells when
  /// it settles).
  void update();

  /// Replaces the goal priors with ones at (goal_conf, goal_vel).
  void changeGoalConfigAndVel(const gtsam::Vector& goal_conf, const gtsam::Vector& goal_vel);
  /// Removes the goal priors (a free end).
  void removeGoalConfigAndVel();
  /// Fixes support state state_idx at (conf_fix, vel_fix) with the start priors' σ.
  void fixConfigAndVel(size_t state_idx, const gtsam::Vector& conf_fix,
                       const gtsam::Vector& vel_fix);
  /// A Gaussian estimate (mean, covariance) of q at state_idx.
  void addPoseEstimate(size_t state_idx, const gtsam::Vector& pose, const gtsam::Matrix& pose_cov);
  /// Gaussian estimates of q and q̇ at state_idx.
  void addStateEstimate(size_t state_idx, const gtsam::Vector& pose, const gtsam::Matrix& pose_cov,
                        const gtsam::Vector& vel, const gtsam::Matrix& vel_cov);
  /// Moved or new obstacles: the obstacle factors of support states >= from_state (and of the
  /// intervals that start there) are replaced by ones on `field`; those before are the past.
  void changeField(std::shared_ptr<const FIELD> field, size_t from_state);

  /// The estimate after the last update.
  const gtsam::Values& values() const { return opt_values_; }
  /// The graph error ½ Σ ‖whitened error‖² at values().
  double error() const;
  /// The ISAM2 instance, for its statistics and factor indices.
  const gtsam::ISAM2& isam() const { return isam_; }

 private:
  // What a queued factor is, so that a later change can find and remove it.
  enum class Role { Kept, Goal, Obstacle };
  void add(gtsam::NonlinearFactor::shared_ptr factor, Role role, size_t state = 0);
  void addObstacleFactors(size_t from_state);
  // Removes the queued factors `drop` selects (by role and state) before they reach ISAM2.
  void dropQueued(const std::function<bool(Role, size_t)>& drop);
  void checkState(size_t state_idx, const char* what) const;
  gtsam::Vector checkVector(const gtsam::Vector& v, const char* what) const;

  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const FIELD> field_;
  ISAM2TrajOptimizerSettings settings_;
  gtsam::Matrix Qc_;
  double delta_t_;
  gtsam::ISAM2 isam_;
  gtsam::NonlinearFactorGraph inc_graph_;
  std::vector<std::pair<Role, size_t>> inc_roles_;  // per factor of inc_graph_
  gtsam::Values init_values_, opt_values_;
  gtsam::FactorIndices removed_;
  gtsam::FactorIndices goal_factors_;
  std::vector<std::pair<size_t, size_t>> obstacle_factors_;  // (earliest state, ISAM2 index)
  bool graph_built_ = false;
};

using ISAM2TrajOptimizer2DArm = ISAM2TrajOptimizer<PlanarSDF>;
using ISAM2TrajOptimizer3DArm = ISAM2TrajOptimizer<SignedDistanceField>;

extern template class ISAM2TrajOptimizer<PlanarSDF>;
extern template class ISAM2TrajOptimizer<SignedDistanceField>;

}  // namespace clamp
