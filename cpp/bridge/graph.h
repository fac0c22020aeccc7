// The cxx bridge's C++ half: Rust describes a factor graph through GraphBuilder, GTSAM optimises
// it, and the result is copied back. Every input is copied on the way in, so nothing here refers
// to Rust memory after a call returns. Not a public header: C++ users use include/clamp/ directly.
#pragma once

#include "clamp/cpp/bridge/exceptions.h"
#include "rust/cxx.h"

#include "clamp/cpp/bridge/field.h"
#include "clamp/cpp/bridge/kinematics.h"

#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/Values.h>

#include <memory>
#include <vector>


namespace clamp {
namespace bridge {

struct SolveSettings;
struct SolveOutput;
struct FactorEvaluation;
struct ProgressSink;

class GraphBuilder {
 public:
  GraphBuilder(size_t dof, size_t num_states);

  /// Makes this a mobile robot's graph: from now on the position variables are Pose2Vector
  /// (q = (x, y, θ, arm…) flattened at the bridge, velocities the base's body twist then the arm's
  /// rates). Call before any factor or initial value; needs dof ≥ 3. A mobile graph's robot must
  /// pass checkPlanarBase; its workspace and self-collision factors are the OnMobileBase forms
  /// (MobileAdapter.h) of the fixed-base ones.
  void set_mobile_base();
  bool mobile() const { return mobile_; }

  /// Isotropic Gaussian prior on q_state (velocity = false) or q̇_state (velocity = true).
  void add_joint_prior(bool velocity, size_t state, rust::Slice<const double> mean, double sigma);
  /// GaussianProcessPriorLinear between states from_state and from_state + 1; qc column-major.
  void add_gp_prior_linear(size_t from_state, double delta_t, rust::Slice<const double> qc);
  /// The robot the workspace factors use (shared with them, so it outlives this builder).
  void set_robot(const RobotHandle& robot);
  /// CLAMP's LearnedWorkspacePrior between from_state and from_state + 1 (Φ, Q column-major).
  void add_learned_workspace_prior(size_t from_state, rust::Slice<const double> phi,
                                   rust::Slice<const double> u, rust::Slice<const double> q);
  /// CLAMP's WorkspaceStatePrior on state (covariance column-major).
  void add_workspace_state_prior(size_t state, rust::Slice<const double> mean,
                                 rust::Slice<const double> covariance);
  /// GPMP2's GaussianPriorWorkspacePosition on the end effector of state.
  void add_workspace_position_prior(size_t state, rust::Slice<const double> target, double sigma);
  /// GPMP2's GaussianPriorWorkspaceOrientation on the tool frame of state (target [w, x, y, z]).
  void add_workspace_orientation_prior(size_t state, rust::Slice<const double> target_wxyz,
                                       double sigma);
  /// GPMP2's GaussianPriorWorkspacePose on the tool frame of state (6 sigmas, rotation first).
  void add_workspace_pose_prior(size_t state, rust::Slice<const double> rotation_wxyz,
                                rust::Slice<const double> translation,
                                rust::Slice<const double> sigmas);
  /// clamp's WorkspaceAxisPrior on the tool frame of state.
  void add_workspace_axis_prior(size_t state, rust::Slice<const double> tool_axis,
                                rust::Slice<const double> world_axis, double sigma);
  /// GPMP2's JointLimitFactorVector on q_state.
  void add_joint_limit(size_t state, rust::Slice<const double> lower,
                       rust::Slice<const double> upper, rust::Slice<const double> threshold,
                       double sigma);
  /// GPMP2's VelocityLimitFactorVector on q̇_state.
  void add_velocity_limit(size_t state, rust::Slice<const double> limit,
                          rust::Slice<const double> threshold, double sigma);
  /// The field the obstacle factors query: spatial (3D robots) or planar (2D robots).
  void set_field3(const Sdf3& field);
  void set_field2(const Sdf2& field);
  /// GPMP2's ObstacleSDFFactor (or its planar form) on q_state.
  void add_obstacle(size_t state, double epsilon, double cost_sigma);
  /// GPMP2's SelfCollisionArm on q_state: pairs (sphere_a[i], sphere_b[i]) of body spheres.
  void add_self_collision(size_t state, rust::Slice<const size_t> sphere_a,
                          rust::Slice<const size_t> sphere_b, double epsilon, double cost_sigma);
  /// GPMP2's ObstacleSDFFactorGP at tau inside interval from_state (Qc column-major).
  void add_obstacle_gp(size_t from_state, double delta_t, double tau, double epsilon,
                       double cost_sigma, rust::Slice<const double> qc);
  /// GPMP2's VehicleDynamicsFactorPose2Vector on (x_state, v_state) of a mobile graph.
  void add_vehicle_dynamics(size_t state, double cost_sigma);
  void set_initial(size_t state, rust::Slice<const double> q, rust::Slice<const double> qd);
  /// Optimises with `settings`, reporting to `progress` after every iteration.
  SolveOutput optimize(const SolveSettings& settings, ProgressSink& progress) const;
  /// Factor `index` (in the order added) at the initial values: its unwhitened error, whitened
  /// error, Jacobians (one per key, in key order, column-major, concatenated) and cost, through
  /// GTSAM's generic NoiseModelFactor interface, so any factor can be compared with Rust's.
  FactorEvaluation evaluate_factor(size_t index) const;
  /// The factors and initial values added so far, for an incremental solver
  /// (cpp/bridge/replan.cc) that takes them as its new factors.
  const gtsam::NonlinearFactorGraph& graph() const { return graph_; }
  const gtsam::Values& initial() const { return initial_; }

 private:
  gtsam::Vector toVector(rust::Slice<const double> values, const char* what) const;
  void checkState(size_t state, const char* what) const;
  const std::shared_ptr<const RobotModel>& robot(const char* what) const;

  size_t dof_;
  size_t num_states_;
  gtsam::NonlinearFactorGraph graph_;
  gtsam::Values initial_;
  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const SignedDistanceField> field3_;
  std::shared_ptr<const PlanarSDF> field2_;
  std::vector<bool> initialised_;
  bool mobile_ = false;
};

std::unique_ptr<GraphBuilder> new_graph_builder(size_t dof, size_t num_states);

/// One GaussianProcessPriorLinear evaluated at (x1, v1, x2, v2): raw and whitened error, its
/// four Jacobians (column-major, concatenated) and GTSAM's cost 0.5‖whitened‖².
FactorEvaluation evaluate_gp_prior_linear(double delta_t, rust::Slice<const double> qc,
                                          rust::Slice<const double> x1,
                                          rust::Slice<const double> v1,
                                          rust::Slice<const double> x2,
                                          rust::Slice<const double> v2);

/// The same for GaussianProcessPriorPose2Vector, x1 and x2 given as (x, y, θ, arm…) and v1, v2
/// as body twists then arm rates; the Jacobians are in Pose2Vector's tangent spaces.
FactorEvaluation evaluate_gp_prior_pose2_vector(double delta_t, rust::Slice<const double> qc,
                                                rust::Slice<const double> x1,
                                                rust::Slice<const double> v1,
                                                rust::Slice<const double> x2,
                                                rust::Slice<const double> v2);

}  // namespace bridge
}  // namespace clamp
