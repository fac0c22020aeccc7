#include <clamp/planner/ISAM2TrajOptimizer.h>

#include <clamp/gp/GaussianProcessPriorLinear.h>
#include <clamp/obstacle/ObstacleSDFFactor.h>
#include <clamp/obstacle/ObstacleSDFFactorGP.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace clamp {

namespace {
gtsam::Key poseKey(size_t i) { return gtsam::Symbol('x', i); }
gtsam::Key velKey(size_t i) { return gtsam::Symbol('v', i); }

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("ISAM2TrajOptimizer: " + message);
}

// A factor as the graph holds it (boost's or std's shared_ptr, as GTSAM's version has it).
template <class F, class... Args>
gtsam::NonlinearFactor::shared_ptr makeFactor(Args&&... args) {
  return gtsam::NonlinearFactor::shared_ptr(new F(std::forward<Args>(args)...));
}

bool positiveFinite(double v) { return v > 0.0 && std::isfinite(v); }

gtsam::ISAM2Params isamParams(double threshold) {
  require(positiveFinite(threshold), "relinearize_threshold must be finite and > 0");
  // Relinearise at every update, so that each update() is one step of the iteration.
  return gtsam::ISAM2Params(gtsam::ISAM2GaussNewtonParams(), threshold, 1);
}

// The obstacle factor types of a field type.
template <class FIELD>
struct ObstacleFactors;
template <>
struct ObstacleFactors<PlanarSDF> {
  using State = ObstaclePlanarSDFFactor;
  using Interpolated = ObstaclePlanarSDFFactorGP;
};
template <>
struct ObstacleFactors<SignedDistanceField> {
  using State = ObstacleSDFFactor;
  using Interpolated = ObstacleSDFFactorGP;
};
}  // namespace

template <class FIELD>
ISAM2TrajOptimizer<FIELD>::ISAM2TrajOptimizer(std::shared_ptr<const RobotModel> robot,
                                              std::shared_ptr<const FIELD> field,
                                              const ISAM2TrajOptimizerSettings& settings)
    : robot_(std::move(robot)),
      field_(std::move(field)),
      settings_(settings),
      isam_(isamParams(settings.relinearize_threshold)) {
  require(robot_ != nullptr, "no robot");
  require(field_ != nullptr, "no field");
  require(settings.total_step >= 1, "total_step must be at least 1");
  require(positiveFinite(settings.total_time), "total_time must be finite and > 0");
  require(positiveFinite(settings.conf_prior_sigma), "conf_prior_sigma must be finite and > 0");
  require(positiveFinite(settings.vel_prior_sigma), "vel_prior_sigma must be finite and > 0");
  require(positiveFinite(settings.cost_sigma), "cost_sigma must be finite and > 0");
  require(std::isfinite(settings.epsilon), "epsilon must be finite");
  const size_t n = robot_->dof();
  Qc_ = settings.Qc.size() == 0 ? gtsam::Matrix(gtsam::Matrix::Identity(n, n)) : settings.Qc;
  require(Qc_.rows() == static_cast<Eigen::Index>(n) && Qc_.cols() == static_cast<Eigen::Index>(n),
          "Qc must be dof x dof");
  delta_t_ = settings.total_time / static_cast<double>(settings.total_step);
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::checkState(size_t state_idx, const char* what) const {
  if (state_idx > settings_.total_step) {
    std::ostringstream msg;
    msg << "ISAM2TrajOptimizer: " << what << ": state " << state_idx
        << " out of range (the trajectory has states 0.." << settings_.total_step << ")";
    throw std::out_of_range(msg.str());
  }
}

template <class FIELD>
gtsam::Vector ISAM2TrajOptimizer<FIELD>::checkVector(const gtsam::Vector& v,
                                                     const char* what) const {
  std::ostringstream msg;
  msg << what << " has " << v.size() << " values, the robot " << robot_->dof() << " joints";
  require(static_cast<size_t>(v.size()) == robot_->dof(), msg.str());
  require(v.allFinite(), std::string(what) + " has a non-finite value");
  return v;
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::add(gtsam::NonlinearFactor::shared_ptr factor, Role role,
                                    size_t state) {
  inc_graph_.push_back(factor);
  inc_roles_.emplace_back(role, state);
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::dropQueued(const std::function<bool(Role, size_t)>& drop) {
  gtsam::NonlinearFactorGraph kept;
  std::vector<std::pair<Role, size_t>> roles;
  for (size_t i = 0; i < inc_roles_.size(); ++i) {
    if (drop(inc_roles_[i].first, inc_roles_[i].second)) continue;
    kept.push_back(inc_graph_.at(i));
    roles.push_back(inc_roles_[i]);
  }
  inc_graph_ = kept;
  inc_roles_ = roles;
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::addObstacleFactors(size_t from_state) {
  using F = ObstacleFactors<FIELD>;
  const double inter_dt = delta_t_ / static_cast<double>(settings_.obs_check_inter + 1);
  for (size_t i = from_state; i <= settings_.total_step; ++i) {
    add(makeFactor<typename F::State>(poseKey(i), robot_, field_, settings_.cost_sigma,
                                            settings_.epsilon),
        Role::Obstacle, i);
    if (i == settings_.total_step) break;
    for (size_t j = 1; j <= settings_.obs_check_inter; ++j) {
      add(makeFactor<typename F::Interpolated>(
              poseKey(i), velKey(i), poseKey(i + 1), velKey(i + 1), robot_, field_,
              settings_.cost_sigma, settings_.epsilon, Qc_, delta_t_, inter_dt * j),
          Role::Obstacle, i);
    }
  }
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::initFactorGraph(const gtsam::Vector& start_conf,
                                                const gtsam::Vector& start_vel,
                                                const gtsam::Vector& goal_conf,
                                                const gtsam::Vector& goal_vel) {
  require(!graph_built_, "initFactorGraph: the graph is already built");
  const size_t n = settings_.total_step;
  const auto conf = gtsam::noiseModel::Isotropic::Sigma(robot_->dof(), settings_.conf_prior_sigma);
  const auto vel = gtsam::noiseModel::Isotropic::Sigma(robot_->dof(), settings_.vel_prior_sigma);
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          poseKey(0), checkVector(start_conf, "start_conf"), conf),
      Role::Kept);
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          velKey(0), checkVector(start_vel, "start_vel"), vel),
      Role::Kept);
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          poseKey(n), checkVector(goal_conf, "goal_conf"), conf),
      Role::Goal);
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          velKey(n), checkVector(goal_vel, "goal_vel"), vel),
      Role::Goal);
  for (size_t i = 0; i < n; ++i) {
    add(makeFactor<GaussianProcessPriorLinear>(poseKey(i), velKey(i), poseKey(i + 1),
                                                     velKey(i + 1), delta_t_, Qc_),
        Role::Kept);
  }
  addObstacleFactors(0);
  graph_built_ = true;
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::initValues(const gtsam::Values& init_values) {
  for (size_t i = 0; i <= settings_.total_step; ++i) {
    require(init_values.exists(poseKey(i)) && init_values.exists(velKey(i)),
            "initValues: every x_i and v_i needs a value");
  }
  init_values_ = init_values;
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::update() {
  require(graph_built_, "update: call initFactorGraph first");
  require(isam_.size() > 0 || !init_values_.empty(), "update: call initValues first");
  const gtsam::ISAM2Result result = isam_.update(inc_graph_, init_values_, removed_);
  for (size_t i = 0; i < inc_roles_.size(); ++i) {
    const size_t index = result.newFactorsIndices.at(i);
    switch (inc_roles_[i].first) {
      case Role::Goal:
        goal_factors_.push_back(index);
        break;
      case Role::Obstacle:
        obstacle_factors_.emplace_back(inc_roles_[i].second, index);
        break;
      case Role::Kept:
        break;
    }
  }
  opt_values_ = isam_.calculateEstimate();
  inc_graph_.resize(0);
  inc_roles_.clear();
  init_values_.clear();
  removed_.clear();
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::removeGoalConfigAndVel() {
  removed_.insert(removed_.end(), goal_factors_.begin(), goal_factors_.end());
  goal_factors_.clear();
  // A goal queued and not yet updated goes too.
  dropQueued([](Role role, size_t) { return role == Role::Goal; });
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::changeGoalConfigAndVel(const gtsam::Vector& goal_conf,
                                                       const gtsam::Vector& goal_vel) {
  const gtsam::Vector q = checkVector(goal_conf, "goal_conf");
  const gtsam::Vector qd = checkVector(goal_vel, "goal_vel");
  removeGoalConfigAndVel();
  const size_t n = settings_.total_step;
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          poseKey(n), q,
          gtsam::noiseModel::Isotropic::Sigma(robot_->dof(), settings_.conf_prior_sigma)),
      Role::Goal);
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          velKey(n), qd,
          gtsam::noiseModel::Isotropic::Sigma(robot_->dof(), settings_.vel_prior_sigma)),
      Role::Goal);
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::fixConfigAndVel(size_t state_idx, const gtsam::Vector& conf_fix,
                                                const gtsam::Vector& vel_fix) {
  checkState(state_idx, "fixConfigAndVel");
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          poseKey(state_idx), checkVector(conf_fix, "conf_fix"),
          gtsam::noiseModel::Isotropic::Sigma(robot_->dof(), settings_.conf_prior_sigma)),
      Role::Kept);
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          velKey(state_idx), checkVector(vel_fix, "vel_fix"),
          gtsam::noiseModel::Isotropic::Sigma(robot_->dof(), settings_.vel_prior_sigma)),
      Role::Kept);
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::addPoseEstimate(size_t state_idx, const gtsam::Vector& pose,
                                                const gtsam::Matrix& pose_cov) {
  checkState(state_idx, "addPoseEstimate");
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          poseKey(state_idx), checkVector(pose, "pose"),
          gtsam::noiseModel::Gaussian::Covariance(pose_cov)),
      Role::Kept);
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::addStateEstimate(size_t state_idx, const gtsam::Vector& pose,
                                                 const gtsam::Matrix& pose_cov,
                                                 const gtsam::Vector& vel,
                                                 const gtsam::Matrix& vel_cov) {
  addPoseEstimate(state_idx, pose, pose_cov);
  add(makeFactor<gtsam::PriorFactor<gtsam::Vector>>(
          velKey(state_idx), checkVector(vel, "vel"),
          gtsam::noiseModel::Gaussian::Covariance(vel_cov)),
      Role::Kept);
}

template <class FIELD>
void ISAM2TrajOptimizer<FIELD>::changeField(std::shared_ptr<const FIELD> field,
                                            size_t from_state) {
  require(field != nullptr, "changeField: no field");
  checkState(from_state, "changeField");
  require(graph_built_, "changeField: call initFactorGraph first");
  // Obstacle factors already held from from_state on are removed at the next update.
  auto past = std::stable_partition(
      obstacle_factors_.begin(), obstacle_factors_.end(),
      [&](const std::pair<size_t, size_t>& f) { return f.first < from_state; });
  for (auto it = past; it != obstacle_factors_.end(); ++it) removed_.push_back(it->second);
  obstacle_factors_.erase(past, obstacle_factors_.end());
  // Queued ones are dropped before they reach ISAM2.
  dropQueued([&](Role role, size_t state) {
    return role == Role::Obstacle && state >= from_state;
  });
  field_ = std::move(field);
  addObstacleFactors(from_state);
}

template <class FIELD>
double ISAM2TrajOptimizer<FIELD>::error() const {
  return isam_.getFactorsUnsafe().error(opt_values_);
}

template class ISAM2TrajOptimizer<PlanarSDF>;
template class ISAM2TrajOptimizer<SignedDistanceField>;

}  // namespace clamp
