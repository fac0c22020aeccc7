#include "clamp/cpp/bridge/graph.h"
#include "clamp/src/ffi/graph.rs.h"

#include <clamp/dynamics/VehicleDynamicsFactorPose2Vector.h>
#include <clamp/geometry/Pose2Vector.h>
#include <clamp/gp/GaussianProcessPriorLie.h>
#include <clamp/gp/GaussianProcessPriorLinear.h>
#include <clamp/gp/LearnedWorkspacePrior.h>
#include <clamp/gp/WorkspaceStatePrior.h>
#include <clamp/kinematics/GaussianPriorWorkspaceOrientation.h>
#include <clamp/kinematics/GaussianPriorWorkspacePose.h>
#include <clamp/kinematics/GaussianPriorWorkspacePosition.h>
#include <clamp/kinematics/WorkspaceAxisPrior.h>
#include <clamp/kinematics/JointLimitFactorPose2Vector.h>
#include <clamp/kinematics/JointLimitFactorVector.h>
#include <clamp/kinematics/MobileAdapter.h>
#include <clamp/kinematics/MobileBase.h>
#include <clamp/kinematics/VelocityLimitFactorVector.h>
#include <clamp/obstacle/ObstacleSDFFactor.h>
#include <clamp/obstacle/ObstacleSDFFactorGP.h>
#include <clamp/obstacle/ObstacleSDFFactorMobile.h>
#include <clamp/obstacle/SelfCollisionArm.h>
#include <clamp/optimizer/CorrectedLevenbergMarquardtOptimizer.h>
#include <clamp/optimizer/IterateToEnd.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/DoglegOptimizer.h>
#include <gtsam/nonlinear/GaussNewtonOptimizer.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace clamp {
namespace bridge {

using gtsam::Matrix;
using gtsam::Symbol;
using gtsam::Vector;

namespace {
/// Adds FACTOR built from `args`, on a mobile graph as OnMobileBase<FACTOR> (Pose2Vector
/// positions, body-twist velocities; MobileAdapter.h).
template <class FACTOR, class... Args>
void addOnBase(gtsam::NonlinearFactorGraph& graph, bool mobile, Args&&... args) {
  if (mobile) {
    graph.emplace_shared<OnMobileBase<FACTOR>>(std::forward<Args>(args)...);
  } else {
    graph.emplace_shared<FACTOR>(std::forward<Args>(args)...);
  }
}

gtsam::Key poseKey(size_t i) { return Symbol('x', i); }
gtsam::Key velKey(size_t i) { return Symbol('v', i); }

Vector sliceToVector(rust::Slice<const double> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  for (size_t i = 0; i < values.size(); ++i) v(static_cast<Eigen::Index>(i)) = values[i];
  return v;
}

Matrix columnMajorSquare(rust::Slice<const double> values, const char* what) {
  const auto n = static_cast<size_t>(std::llround(std::sqrt(static_cast<double>(values.size()))));
  if (n == 0 || n * n != values.size()) {
    std::ostringstream msg;
    msg << what << ": expected a square matrix, got " << values.size() << " entries";
    throw std::invalid_argument(msg.str());
  }
  return Eigen::Map<const Matrix>(values.data(), static_cast<Eigen::Index>(n),
                                  static_cast<Eigen::Index>(n));
}

void appendColumnMajor(const Matrix& m, rust::Vec<double>& out) {
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) out.push_back(m(r, c));
}

void append(const Vector& v, rust::Vec<double>& out) {
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
}

// What steps an iteration, as ProgressSink::report takes it: 0 λ, 1 trust region, 2 nothing.
constexpr uint8_t kLambda = 0, kRadius = 1, kUndamped = 2;

gtsam::Values runOptimizer(const gtsam::NonlinearFactorGraph& graph, const gtsam::Values& initial,
                           const SolveSettings& s, ProgressSink& progress, size_t& iterations) {
  // The hook runs after every iteration of NonlinearOptimizer::defaultOptimize; `control` reads
  // λ or the radius from the optimiser, which exists by then.
  std::function<double()> control;
  uint8_t kind = kUndamped;
  auto common = [&](gtsam::NonlinearOptimizerParams& p) {
    p.setMaxIterations(s.max_iterations);
    p.setRelativeErrorTol(s.relative_error_tol);
    p.setAbsoluteErrorTol(s.absolute_error_tol);
    p.setVerbosity("SILENT");
    p.iterationHook = [&](size_t iteration, double, double newError) {
      progress.report(iteration, newError, kind, control ? control() : 0.0);
    };
  };
  auto lm = [&](gtsam::LevenbergMarquardtParams& p) {
    common(p);
    p.setlambdaInitial(s.lambda_initial);
    p.setlambdaFactor(s.lambda_factor);
    p.setlambdaUpperBound(s.lambda_upper_bound);
    p.setlambdaLowerBound(s.lambda_lower_bound);
    if (s.diagonal_damping) {
      p.setDiagonalDamping(true);
      p.minDiagonal = s.damping_min;
      p.maxDiagonal = s.damping_max;
    }
  };
  switch (s.optimizer) {
    case Optimizer::LevenbergMarquardt: {
      if (s.nielsen || s.corrections > 0 || s.restore_position_priors) {
        CorrectedLevenbergMarquardtParams p;
        lm(p);
        // The chain's own order (x0, v0, x1, v1, …): no fill, and the elimination a block
        // tridiagonal Cholesky makes.
        gtsam::Ordering chain;
        for (size_t i = 0; i < initial.size() / 2; ++i) {
          chain.push_back(poseKey(i));
          chain.push_back(velKey(i));
        }
        p.setOrdering(chain);

        p.nielsen = s.nielsen;
        p.corrections = s.corrections;
        p.correctBelowFidelity = s.correct_below_fidelity;
        p.restorePositionPriors = s.restore_position_priors;
        CorrectedLevenbergMarquardtOptimizer opt(graph, initial, p);
        kind = kLambda;
        control = [&] { return opt.lambda(); };
        gtsam::Values result = clamp::iterateToEnd(opt, p, s.revert_increase);
        iterations = opt.iterations();
        return result;
      }
      // GTSAM's own optimiser wherever it does what was asked.
      gtsam::LevenbergMarquardtParams p;
      lm(p);
      gtsam::LevenbergMarquardtOptimizer opt(graph, initial, p);
      kind = kLambda;
      control = [&] { return opt.lambda(); };
      gtsam::Values result = clamp::iterateToEnd(opt, p, s.revert_increase);
      iterations = opt.iterations();
      return result;
    }
    case Optimizer::GaussNewton: {
      gtsam::GaussNewtonParams p;
      common(p);
      gtsam::GaussNewtonOptimizer opt(graph, initial, p);
      gtsam::Values result = clamp::iterateToEnd(opt, p, s.revert_increase);
      iterations = opt.iterations();
      return result;
    }
    case Optimizer::Dogleg: {
      gtsam::DoglegParams p;
      common(p);
      p.setDeltaInitial(s.delta_initial);
      gtsam::DoglegOptimizer opt(graph, initial, p);
      kind = kRadius;
      control = [&] { return opt.getDelta(); };
      gtsam::Values result = clamp::iterateToEnd(opt, p, s.revert_increase);
      iterations = opt.iterations();
      return result;
    }
  }
  throw std::invalid_argument("unknown optimizer");
}
}  // namespace

GraphBuilder::GraphBuilder(size_t dof, size_t num_states)
    : dof_(dof), num_states_(num_states), initialised_(num_states, false) {
  if (dof == 0) throw std::invalid_argument("GraphBuilder: dof must be at least 1");
  if (num_states < 2) throw std::invalid_argument("GraphBuilder: at least 2 support states needed");
}

void GraphBuilder::set_mobile_base() {
  if (!graph_.empty() || !initial_.empty())
    throw std::invalid_argument(
        "set_mobile_base: call it before adding any factor or initial value");
  if (dof_ < 3) {
    std::ostringstream msg;
    msg << "set_mobile_base: a mobile robot has at least 3 dofs (x, y, theta of the base), the "
           "graph has "
        << dof_;
    throw std::invalid_argument(msg.str());
  }
  if (robot_) checkPlanarBase(*robot_);
  mobile_ = true;
}

Vector GraphBuilder::toVector(rust::Slice<const double> values, const char* what) const {
  if (values.size() != dof_) {
    std::ostringstream msg;
    msg << what << ": expected " << dof_ << " values, got " << values.size();
    throw std::invalid_argument(msg.str());
  }
  Vector v = sliceToVector(values);
  if (!v.allFinite()) {
    std::ostringstream msg;
    msg << what << ": non-finite value";
    throw std::invalid_argument(msg.str());
  }
  return v;
}

void GraphBuilder::checkState(size_t state, const char* what) const {
  if (state >= num_states_) {
    std::ostringstream msg;
    msg << what << ": state " << state << " out of range (the graph has " << num_states_
        << " support states)";
    throw std::out_of_range(msg.str());
  }
}

void GraphBuilder::add_joint_prior(bool velocity, size_t state, rust::Slice<const double> mean,
                                   double sigma) {
  const char* what = velocity ? "velocity prior" : "position prior";
  checkState(state, what);
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    std::ostringstream msg;
    msg << what << ": sigma must be finite and > 0, got " << sigma;
    throw std::invalid_argument(msg.str());
  }
  const Vector mu = toVector(mean, what);
  const gtsam::Key key = velocity ? velKey(state) : poseKey(state);
  const auto noise = gtsam::noiseModel::Isotropic::Sigma(static_cast<size_t>(mu.size()), sigma);
  if (mobile_ && !velocity) {
    // The error is Local(mean, x): body-frame (x, y) and θ differences, then the arm's.
    graph_.emplace_shared<gtsam::PriorFactor<Pose2Vector>>(key, fromConfiguration(mu), noise);
    return;
  }
  graph_.emplace_shared<gtsam::PriorFactor<Vector>>(key, mu, noise);
}

void GraphBuilder::add_gp_prior_linear(size_t from_state, double delta_t,
                                       rust::Slice<const double> qc) {
  checkState(from_state + 1, "GaussianProcessPriorLinear");
  const Matrix Qc = columnMajorSquare(qc, "GaussianProcessPriorLinear Qc");
  checkQc(Qc, dof_, "GaussianProcessPriorLinear");
  if (mobile_) {
    graph_.emplace_shared<GaussianProcessPriorPose2Vector>(poseKey(from_state), velKey(from_state),
                                                           poseKey(from_state + 1),
                                                           velKey(from_state + 1), delta_t, Qc);
    return;
  }
  graph_.emplace_shared<GaussianProcessPriorLinear>(poseKey(from_state), velKey(from_state),
                                                    poseKey(from_state + 1),
                                                    velKey(from_state + 1), delta_t, Qc);
}

const std::shared_ptr<const RobotModel>& GraphBuilder::robot(const char* what) const {
  if (!robot_) {
    std::ostringstream msg;
    msg << what << ": the graph has no robot (set_robot first)";
    throw std::invalid_argument(msg.str());
  }
  return robot_;
}

void GraphBuilder::set_robot(const RobotHandle& robot) {
  if (robot.model()->dof() != dof_) {
    std::ostringstream msg;
    msg << "set_robot: the robot has " << robot.model()->dof() << " joints, the graph " << dof_;
    throw std::invalid_argument(msg.str());
  }
  if (mobile_) checkPlanarBase(*robot.model());
  robot_ = robot.model();
}

void GraphBuilder::add_learned_workspace_prior(size_t from_state, rust::Slice<const double> phi,
                                               rust::Slice<const double> u,
                                               rust::Slice<const double> q) {
  checkState(from_state + 1, "LearnedWorkspacePrior");
  addOnBase<LearnedWorkspacePrior>(graph_, mobile_,
      poseKey(from_state), velKey(from_state), poseKey(from_state + 1), velKey(from_state + 1),
      robot("LearnedWorkspacePrior"), columnMajorSquare(phi, "LearnedWorkspacePrior Phi"),
      sliceToVector(u), columnMajorSquare(q, "LearnedWorkspacePrior Q"));
}

void GraphBuilder::add_workspace_state_prior(size_t state, rust::Slice<const double> mean,
                                             rust::Slice<const double> covariance) {
  checkState(state, "WorkspaceStatePrior");
  addOnBase<WorkspaceStatePrior>(graph_, mobile_,
      poseKey(state), velKey(state), robot("WorkspaceStatePrior"), sliceToVector(mean),
      columnMajorSquare(covariance, "WorkspaceStatePrior covariance"));
}

void GraphBuilder::add_workspace_position_prior(size_t state, rust::Slice<const double> target,
                                                double sigma) {
  checkState(state, "GaussianPriorWorkspacePosition");
  const auto& r = robot("GaussianPriorWorkspacePosition");
  addOnBase<GaussianPriorWorkspacePosition>(graph_, mobile_,
      poseKey(state), r, sliceToVector(target),
      gtsam::noiseModel::Isotropic::Sigma(r->workspaceDim(), sigma));
}

namespace {
/// A rotation passed as [w, x, y, z]; `what` names it in the error.
gtsam::Rot3 quaternionSlice(rust::Slice<const double> wxyz, const char* what) {
  if (wxyz.size() != 4) throw std::invalid_argument(std::string(what) + ": a quaternion has 4 values");
  const Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  const double norm = q.norm();
  if (!(norm > 1e-12) || !std::isfinite(norm))
    throw std::invalid_argument(std::string(what) + ": not a rotation quaternion");
  return gtsam::Rot3(q.normalized());
}

Eigen::Vector3d point3Slice(rust::Slice<const double> v, const char* what) {
  if (v.size() != 3) throw std::invalid_argument(std::string(what) + ": expected 3 values");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}
}  // namespace

void GraphBuilder::add_workspace_orientation_prior(size_t state,
                                                   rust::Slice<const double> target_wxyz,
                                                   double sigma) {
  checkState(state, "GaussianPriorWorkspaceOrientation");
  addOnBase<GaussianPriorWorkspaceOrientation>(graph_, mobile_,
      poseKey(state), robot("GaussianPriorWorkspaceOrientation"),
      quaternionSlice(target_wxyz, "GaussianPriorWorkspaceOrientation target"),
      gtsam::noiseModel::Isotropic::Sigma(3, sigma));
}

void GraphBuilder::add_workspace_pose_prior(size_t state, rust::Slice<const double> rotation_wxyz,
                                            rust::Slice<const double> translation,
                                            rust::Slice<const double> sigmas) {
  checkState(state, "GaussianPriorWorkspacePose");
  if (sigmas.size() != 6)
    throw std::invalid_argument("GaussianPriorWorkspacePose: 6 sigmas, rotation first");
  const gtsam::Pose3 target(quaternionSlice(rotation_wxyz, "GaussianPriorWorkspacePose target"),
                            point3Slice(translation, "GaussianPriorWorkspacePose target"));
  addOnBase<GaussianPriorWorkspacePose>(graph_, mobile_,
      poseKey(state), robot("GaussianPriorWorkspacePose"), target,
      gtsam::noiseModel::Diagonal::Sigmas(sliceToVector(sigmas)));
}

void GraphBuilder::add_workspace_axis_prior(size_t state, rust::Slice<const double> tool_axis,
                                            rust::Slice<const double> world_axis, double sigma) {
  checkState(state, "WorkspaceAxisPrior");
  addOnBase<WorkspaceAxisPrior>(graph_, mobile_,
      poseKey(state), robot("WorkspaceAxisPrior"), point3Slice(tool_axis, "WorkspaceAxisPrior"),
      point3Slice(world_axis, "WorkspaceAxisPrior"), gtsam::noiseModel::Isotropic::Sigma(3, sigma));
}

void GraphBuilder::add_joint_limit(size_t state, rust::Slice<const double> lower,
                                   rust::Slice<const double> upper,
                                   rust::Slice<const double> threshold, double sigma) {
  checkState(state, "JointLimitFactorVector");
  if (mobile_) {
    // Limits for all 3 + n entries, as GPMP2's factor takes them; the base's are ignored.
    graph_.emplace_shared<JointLimitFactorPose2Vector>(
        poseKey(state), gtsam::noiseModel::Isotropic::Sigma(dof_, sigma), sliceToVector(lower),
        sliceToVector(upper), sliceToVector(threshold));
    return;
  }
  graph_.emplace_shared<JointLimitFactorVector>(
      poseKey(state), gtsam::noiseModel::Isotropic::Sigma(dof_, sigma), sliceToVector(lower),
      sliceToVector(upper), sliceToVector(threshold));
}

void GraphBuilder::add_velocity_limit(size_t state, rust::Slice<const double> limit,
                                      rust::Slice<const double> threshold, double sigma) {
  // A mobile robot's velocity variable is a plain vector too (the base's body twist, then the
  // arm's rates), so GPMP2's factor applies as it is, as in its mobile planners.
  checkState(state, "VelocityLimitFactorVector");
  graph_.emplace_shared<VelocityLimitFactorVector>(
      velKey(state), gtsam::noiseModel::Isotropic::Sigma(dof_, sigma), sliceToVector(limit),
      sliceToVector(threshold));
}

void GraphBuilder::set_field3(const Sdf3& field) {
  field3_ = field.field();
  field2_.reset();
}

void GraphBuilder::set_field2(const Sdf2& field) {
  field2_ = field.field();
  field3_.reset();
}

void GraphBuilder::add_obstacle(size_t state, double epsilon, double cost_sigma) {
  checkState(state, "ObstacleSDFFactor");
  const auto& r = robot("ObstacleSDFFactor");
  if (mobile_) {
    if (field3_) {
      graph_.emplace_shared<ObstacleSDFFactorPose2MobileArm>(poseKey(state), r, field3_, cost_sigma,
                                                             epsilon);
    } else if (field2_) {
      graph_.emplace_shared<ObstaclePlanarSDFFactorPose2MobileArm>(poseKey(state), r, field2_,
                                                                   cost_sigma, epsilon);
    } else {
      throw std::invalid_argument("ObstacleSDFFactor: the graph has no field (set_field first)");
    }
    return;
  }
  if (field3_) {
    graph_.emplace_shared<ObstacleSDFFactor>(poseKey(state), r, field3_, cost_sigma, epsilon);
  } else if (field2_) {
    graph_.emplace_shared<ObstaclePlanarSDFFactor>(poseKey(state), r, field2_, cost_sigma, epsilon);
  } else {
    throw std::invalid_argument("ObstacleSDFFactor: the graph has no field (set_field first)");
  }
}

void GraphBuilder::add_self_collision(size_t state, rust::Slice<const size_t> sphere_a,
                                      rust::Slice<const size_t> sphere_b, double epsilon,
                                      double cost_sigma) {
  checkState(state, "SelfCollisionArm");
  if (sphere_a.size() != sphere_b.size())
    throw std::invalid_argument("SelfCollisionArm: sphere_a and sphere_b differ in length");
  std::vector<std::pair<size_t, size_t>> pairs;
  pairs.reserve(sphere_a.size());
  for (size_t i = 0; i < sphere_a.size(); ++i) pairs.emplace_back(sphere_a[i], sphere_b[i]);
  addOnBase<SelfCollisionArm>(graph_, mobile_, poseKey(state), robot("SelfCollisionArm"), pairs,
                              epsilon, cost_sigma);
}

void GraphBuilder::add_obstacle_gp(size_t from_state, double delta_t, double tau, double epsilon,
                                   double cost_sigma, rust::Slice<const double> qc) {
  checkState(from_state + 1, "ObstacleSDFFactorGP");
  const auto& r = robot("ObstacleSDFFactorGP");
  const Matrix Qc = columnMajorSquare(qc, "ObstacleSDFFactorGP Qc");
  const gtsam::Key x1 = poseKey(from_state), v1 = velKey(from_state);
  const gtsam::Key x2 = poseKey(from_state + 1), v2 = velKey(from_state + 1);
  if (mobile_) {
    if (field3_) {
      graph_.emplace_shared<ObstacleSDFFactorGPPose2MobileArm>(x1, v1, x2, v2, r, field3_,
                                                               cost_sigma, epsilon, Qc, delta_t,
                                                               tau);
    } else if (field2_) {
      graph_.emplace_shared<ObstaclePlanarSDFFactorGPPose2MobileArm>(x1, v1, x2, v2, r, field2_,
                                                                     cost_sigma, epsilon, Qc,
                                                                     delta_t, tau);
    } else {
      throw std::invalid_argument("ObstacleSDFFactorGP: the graph has no field (set_field first)");
    }
    return;
  }
  if (field3_) {
    graph_.emplace_shared<ObstacleSDFFactorGP>(x1, v1, x2, v2, r, field3_, cost_sigma, epsilon, Qc,
                                               delta_t, tau);
  } else if (field2_) {
    graph_.emplace_shared<ObstaclePlanarSDFFactorGP>(x1, v1, x2, v2, r, field2_, cost_sigma,
                                                     epsilon, Qc, delta_t, tau);
  } else {
    throw std::invalid_argument("ObstacleSDFFactorGP: the graph has no field (set_field first)");
  }
}

void GraphBuilder::add_vehicle_dynamics(size_t state, double cost_sigma) {
  checkState(state, "VehicleDynamicsFactorPose2Vector");
  if (!mobile_)
    throw std::invalid_argument(
        "VehicleDynamicsFactorPose2Vector is only available for a mobile robot (set_mobile_base "
        "first)");
  graph_.emplace_shared<VehicleDynamicsFactorPose2Vector>(poseKey(state), velKey(state),
                                                          cost_sigma);
}

void GraphBuilder::set_initial(size_t state, rust::Slice<const double> q,
                               rust::Slice<const double> qd) {
  checkState(state, "initial values");
  const Vector qv = toVector(q, "initial q");
  const Vector qdv = toVector(qd, "initial qd");
  if (mobile_) {
    initial_.insert_or_assign(poseKey(state), fromConfiguration(qv));
  } else {
    initial_.insert_or_assign(poseKey(state), qv);
  }
  initial_.insert_or_assign(velKey(state), qdv);
  initialised_[state] = true;
}

SolveOutput GraphBuilder::optimize(const SolveSettings& settings, ProgressSink& progress) const {
  for (size_t i = 0; i < num_states_; ++i) {
    if (!initialised_[i]) {
      std::ostringstream msg;
      msg << "initial values: state " << i << " was not set";
      throw std::invalid_argument(msg.str());
    }
  }
  // GTSAM eliminates cliques as TBB tasks. Our graphs are chains of tiny cliques, where TBB's
  // scheduling costs more than the work it spreads (40 % of a box-closing solve on two cores,
  // measured with perf), so a solve runs on the calling thread; batches run solves in parallel.
  tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
  SolveOutput out;
  out.initial_error = graph_.error(initial_);
  size_t iterations = 0;
  const gtsam::Values result = runOptimizer(graph_, initial_, settings, progress, iterations);
  out.iterations = iterations;
  out.final_error = graph_.error(result);
  for (size_t i = 0; i < num_states_; ++i) {
    if (mobile_) {
      append(toConfiguration(result.at<Pose2Vector>(poseKey(i))), out.positions);
    } else {
      append(result.at<Vector>(poseKey(i)), out.positions);
    }
    append(result.at<Vector>(velKey(i)), out.velocities);
  }
  for (const auto& factor : graph_) out.factor_errors.push_back(factor->error(result));
  return out;
}

std::unique_ptr<GraphBuilder> new_graph_builder(size_t dof, size_t num_states) {
  return std::make_unique<GraphBuilder>(dof, num_states);
}

FactorEvaluation evaluate_gp_prior_linear(double delta_t, rust::Slice<const double> qc,
                                          rust::Slice<const double> x1,
                                          rust::Slice<const double> v1,
                                          rust::Slice<const double> x2,
                                          rust::Slice<const double> v2) {
  const Matrix Qc = columnMajorSquare(qc, "GaussianProcessPriorLinear Qc");
  const GaussianProcessPriorLinear factor(poseKey(0), velKey(0), poseKey(1), velKey(1), delta_t,
                                          Qc);
  Matrix H1, H2, H3, H4;
  const Vector e = factor.evaluateError(sliceToVector(x1), sliceToVector(v1), sliceToVector(x2),
                                        sliceToVector(v2), H1, H2, H3, H4);
  FactorEvaluation out;
  append(e, out.error);
  const Vector w = factor.noiseModel()->whiten(e);
  append(w, out.whitened_error);
  for (const Matrix* H : {&H1, &H2, &H3, &H4}) appendColumnMajor(*H, out.jacobians);
  gtsam::Values values;
  values.insert(poseKey(0), sliceToVector(x1));
  values.insert(velKey(0), sliceToVector(v1));
  values.insert(poseKey(1), sliceToVector(x2));
  values.insert(velKey(1), sliceToVector(v2));
  out.cost = factor.error(values);
  return out;
}

FactorEvaluation evaluate_gp_prior_pose2_vector(double delta_t, rust::Slice<const double> qc,
                                                rust::Slice<const double> x1,
                                                rust::Slice<const double> v1,
                                                rust::Slice<const double> x2,
                                                rust::Slice<const double> v2) {
  const Matrix Qc = columnMajorSquare(qc, "GaussianProcessPriorPose2Vector Qc");
  const GaussianProcessPriorPose2Vector factor(poseKey(0), velKey(0), poseKey(1), velKey(1),
                                               delta_t, Qc);
  const Pose2Vector p1 = fromConfiguration(sliceToVector(x1));
  const Pose2Vector p2 = fromConfiguration(sliceToVector(x2));
  Matrix H1, H2, H3, H4;
  const Vector e =
      factor.evaluateError(p1, sliceToVector(v1), p2, sliceToVector(v2), H1, H2, H3, H4);
  FactorEvaluation out;
  append(e, out.error);
  append(factor.noiseModel()->whiten(e), out.whitened_error);
  for (const Matrix* H : {&H1, &H2, &H3, &H4}) appendColumnMajor(*H, out.jacobians);
  gtsam::Values values;
  values.insert(poseKey(0), p1);
  values.insert(velKey(0), sliceToVector(v1));
  values.insert(poseKey(1), p2);
  values.insert(velKey(1), sliceToVector(v2));
  out.cost = factor.error(values);
  return out;
}

FactorEvaluation GraphBuilder::evaluate_factor(size_t index) const {
  if (index >= graph_.size()) {
    std::ostringstream msg;
    msg << "evaluate_factor: factor " << index << " out of range (the graph has " << graph_.size()
        << " factors)";
    throw std::out_of_range(msg.str());
  }
  for (size_t i = 0; i < num_states_; ++i) {
    if (!initialised_[i]) {
      std::ostringstream msg;
      msg << "evaluate_factor: state " << i << " was not set";
      throw std::invalid_argument(msg.str());
    }
  }
  const auto factor = CLAMP_DYNAMIC_POINTER_CAST<gtsam::NoiseModelFactor>(graph_.at(index));
  if (!factor) throw std::invalid_argument("evaluate_factor: not a NoiseModelFactor");
  std::vector<Matrix> H(factor->size());
#if GTSAM_VERSION_NUMERIC >= 40300
  const Vector e = factor->unwhitenedError(initial_, &H);
#else
  const Vector e = factor->unwhitenedError(initial_, H);
#endif
  FactorEvaluation out;
  append(e, out.error);
  append(factor->noiseModel()->whiten(e), out.whitened_error);
  for (const Matrix& h : H) appendColumnMajor(h, out.jacobians);
  out.cost = factor->error(initial_);
  return out;
}

}  // namespace bridge
}  // namespace clamp
