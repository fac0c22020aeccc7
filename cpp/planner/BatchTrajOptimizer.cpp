#include <clamp/planner/BatchTrajOptimizer.h>

#include <clamp/gp/GaussianProcessPriorLie.h>
#include <clamp/gp/GaussianProcessPriorLinear.h>
#include <clamp/kinematics/JointLimitFactorPose2Vector.h>
#include <clamp/kinematics/JointLimitFactorVector.h>
#include <clamp/kinematics/VelocityLimitFactorVector.h>
#include <clamp/obstacle/ObstaclePlanarSDFFactorArm.h>
#include <clamp/obstacle/ObstaclePlanarSDFFactorGPArm.h>
#include <clamp/obstacle/ObstacleSDFFactorArm.h>
#include <clamp/obstacle/ObstacleSDFFactorGPArm.h>
#include <clamp/obstacle/ObstacleSDFFactorMobile.h>
#include <clamp/optimizer/IterateToEnd.h>

#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/DoglegOptimizer.h>
#include <gtsam/nonlinear/GaussNewtonOptimizer.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/PriorFactor.h>

#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

namespace clamp {

using gtsam::Symbol;
using gtsam::Values;
using gtsam::Vector;

namespace {

void need(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("BatchTrajOptimize: " + what);
}

size_t poseDim(const Vector& p) { return static_cast<size_t>(p.size()); }
size_t poseDim(const Pose2Vector& p) { return p.dim(); }

/// `dof` is the robot's; every model, configuration and velocity must match it.
template <class POSE>
void checkSetting(size_t dof, const POSE& start_conf, const Vector& start_vel,
                  const POSE& end_conf, const Vector& end_vel,
                  const TrajOptimizerSetting& setting) {
  const auto n = static_cast<Eigen::Index>(dof);
  need(setting.total_step >= 1, "setting.total_step must be at least 1");
  need(setting.total_time > 0.0 && std::isfinite(setting.total_time),
       "setting.total_time must be finite and > 0");
  need(setting.conf_prior_model && setting.conf_prior_model->dim() == dof,
       "setting.conf_prior_model must have one row per joint");
  need(setting.vel_prior_model && setting.vel_prior_model->dim() == dof,
       "setting.vel_prior_model must have one row per joint");
  need(setting.Qc_model && setting.Qc_model->dim() == dof,
       "setting.Qc_model must have one row per joint");
  need(poseDim(start_conf) == dof && poseDim(end_conf) == dof && start_vel.size() == n &&
           end_vel.size() == n,
       "start/end configuration and velocity must have one value per joint");
  if (setting.flag_pos_limit)
    need(setting.pos_limit_model != nullptr,
         "setting.pos_limit_model is not set (flag_pos_limit is on)");
  if (setting.flag_vel_limit)
    need(setting.vel_limit_model != nullptr,
         "setting.vel_limit_model is not set (flag_vel_limit is on)");
}

/// GPMP2's graph (see the header) for any robot: `obs(graph, x)` adds the obstacle factor of
/// state x, `obs_gp(graph, x0, v0, x1, v1, delta_t, tau)` the interpolated one.
template <class POSE, class LIMIT_POS, class GP, class OBS, class OBS_GP>
gtsam::NonlinearFactorGraph buildGraph(size_t dof, const POSE& start_conf,
                                       const Vector& start_vel, const POSE& end_conf,
                                       const Vector& end_vel, const TrajOptimizerSetting& setting,
                                       const OBS& obs, const OBS_GP& obs_gp) {
  checkSetting(dof, start_conf, start_vel, end_conf, end_vel, setting);
  const double delta_t = setting.total_time / static_cast<double>(setting.total_step);
  const double inter_dt = delta_t / static_cast<double>(setting.obs_check_inter + 1);
  const gtsam::Matrix Qc = getQc(setting.Qc_model);
  gtsam::NonlinearFactorGraph graph;
  for (size_t i = 0; i <= setting.total_step; ++i) {
    const gtsam::Key x = Symbol('x', i), v = Symbol('v', i);
    if (i == 0 || i == setting.total_step) {
      const bool start = i == 0;
      graph.emplace_shared<gtsam::PriorFactor<POSE>>(x, start ? start_conf : end_conf,
                                                     setting.conf_prior_model);
      graph.emplace_shared<gtsam::PriorFactor<Vector>>(v, start ? start_vel : end_vel,
                                                       setting.vel_prior_model);
    }
    if (setting.flag_pos_limit)
      graph.emplace_shared<LIMIT_POS>(x, setting.pos_limit_model, setting.joint_pos_limits_down,
                                      setting.joint_pos_limits_up, setting.pos_limit_thresh);
    if (setting.flag_vel_limit)
      graph.emplace_shared<VelocityLimitFactorVector>(v, setting.vel_limit_model,
                                                      setting.vel_limits, setting.vel_limit_thresh);
    obs(graph, x);
    if (i > 0) {
      const gtsam::Key x0 = Symbol('x', i - 1), v0 = Symbol('v', i - 1);
      for (size_t j = 1; j <= setting.obs_check_inter; ++j)
        obs_gp(graph, x0, v0, x, v, delta_t, inter_dt * static_cast<double>(j));
      graph.emplace_shared<GP>(x0, v0, x, v, delta_t, Qc);
    }
  }
  return graph;
}

/// The arm planners' graph: GPMP2's by-reference arm factors.
template <class SDF, class OBS, class OBS_GP>
gtsam::NonlinearFactorGraph armGraph(const ArmModel& arm, const SDF& sdf,
                                     const Vector& start_conf, const Vector& start_vel,
                                     const Vector& end_conf, const Vector& end_vel,
                                     const TrajOptimizerSetting& setting) {
  return buildGraph<Vector, JointLimitFactorVector, GaussianProcessPriorLinear>(
      arm.dof(), start_conf, start_vel, end_conf, end_vel, setting,
      [&](gtsam::NonlinearFactorGraph& g, gtsam::Key x) {
        g.emplace_shared<OBS>(x, arm, sdf, setting.cost_sigma, setting.epsilon);
      },
      [&](gtsam::NonlinearFactorGraph& g, gtsam::Key x0, gtsam::Key v0, gtsam::Key x1,
          gtsam::Key v1, double delta_t, double tau) {
        g.emplace_shared<OBS_GP>(x0, v0, x1, v1, arm, sdf, setting.cost_sigma, setting.epsilon,
                                 setting.Qc_model, delta_t, tau);
      });
}

/// The mobile-arm planners' graph: clamp's mobile factors on the model's shared chain.
template <class SDF, class OBS, class OBS_GP>
gtsam::NonlinearFactorGraph mobileArmGraph(const Pose2MobileArmModel& marm, const SDF& sdf,
                                           const Pose2Vector& start_conf, const Vector& start_vel,
                                           const Pose2Vector& end_conf, const Vector& end_vel,
                                           const TrajOptimizerSetting& setting) {
  const std::shared_ptr<const RobotModel> robot = marm.robotModel();
  const std::shared_ptr<const SDF> field = shareOrBorrow(sdf);
  gtsam::Matrix Qc;  // read on first use, after buildGraph has checked setting.Qc_model
  return buildGraph<Pose2Vector, JointLimitFactorPose2Vector, GaussianProcessPriorPose2Vector>(
      marm.dof(), start_conf, start_vel, end_conf, end_vel, setting,
      [&](gtsam::NonlinearFactorGraph& g, gtsam::Key x) {
        g.emplace_shared<OBS>(x, robot, field, setting.cost_sigma, setting.epsilon);
      },
      [&](gtsam::NonlinearFactorGraph& g, gtsam::Key x0, gtsam::Key v0, gtsam::Key x1,
          gtsam::Key v1, double delta_t, double tau) {
        if (Qc.size() == 0) Qc = getQc(setting.Qc_model);
        g.emplace_shared<OBS_GP>(x0, v0, x1, v1, robot, field, setting.cost_sigma,
                                 setting.epsilon, Qc, delta_t, tau);
      });
}

void checkInitial(const Values& init_values, const TrajOptimizerSetting& setting) {
  for (size_t i = 0; i <= setting.total_step; ++i) {
    if (!init_values.exists(Symbol('x', i)) || !init_values.exists(Symbol('v', i))) {
      std::ostringstream msg;
      msg << "init_values must hold x(0.." << setting.total_step << ") and v(0.."
          << setting.total_step << "); state " << i << " is missing";
      need(false, msg.str());
    }
  }
}

template <class SDF, class OBS>
double collisionCost(const ArmModel& arm, const SDF& sdf, const Values& result,
                     const TrajOptimizerSetting& setting) {
  const OBS factor(Symbol('x', 0), arm, sdf, setting.cost_sigma, 0.0);
  double cost = 0.0;
  for (size_t i = 0; i < result.size() / 2; ++i)
    cost += factor.evaluateError(result.at<Vector>(Symbol('x', i))).sum();
  return cost;
}

/// The same for a mobile robot (MODEL a Pose2MobileBaseModel or Pose2MobileArmModel).
template <class MODEL, class SDF, class OBS>
double mobileCollisionCost(const MODEL& robot, const SDF& sdf, const Values& result,
                           const TrajOptimizerSetting& setting) {
  const OBS factor(Symbol('x', 0), robot.robotModel(), shareOrBorrow(sdf), setting.cost_sigma,
                   0.0);
  double cost = 0.0;
  for (size_t i = 0; i < result.size() / 2; ++i)
    cost += factor.evaluateError(result.at<typename MODEL::Pose>(Symbol('x', i))).sum();
  return cost;
}

}  // namespace

gtsam::NonlinearFactorGraph BatchTrajGraph3DArm(const ArmModel& arm, const SignedDistanceField& sdf,
                                                const Vector& start_conf, const Vector& start_vel,
                                                const Vector& end_conf, const Vector& end_vel,
                                                const TrajOptimizerSetting& setting) {
  return armGraph<SignedDistanceField, ObstacleSDFFactorArm, ObstacleSDFFactorGPArm>(
      arm, sdf, start_conf, start_vel, end_conf, end_vel, setting);
}

gtsam::NonlinearFactorGraph BatchTrajGraph2DArm(const ArmModel& arm, const PlanarSDF& sdf,
                                                const Vector& start_conf, const Vector& start_vel,
                                                const Vector& end_conf, const Vector& end_vel,
                                                const TrajOptimizerSetting& setting) {
  return armGraph<PlanarSDF, ObstaclePlanarSDFFactorArm, ObstaclePlanarSDFFactorGPArm>(
      arm, sdf, start_conf, start_vel, end_conf, end_vel, setting);
}

Values BatchTrajOptimize3DArm(const ArmModel& arm, const SignedDistanceField& sdf,
                              const Vector& start_conf, const Vector& start_vel,
                              const Vector& end_conf, const Vector& end_vel,
                              const Values& init_values, const TrajOptimizerSetting& setting) {
  const auto graph =
      BatchTrajGraph3DArm(arm, sdf, start_conf, start_vel, end_conf, end_vel, setting);
  checkInitial(init_values, setting);
  return optimize(graph, init_values, setting, setting.final_iter_no_increase);
}

Values BatchTrajOptimize2DArm(const ArmModel& arm, const PlanarSDF& sdf, const Vector& start_conf,
                              const Vector& start_vel, const Vector& end_conf,
                              const Vector& end_vel, const Values& init_values,
                              const TrajOptimizerSetting& setting) {
  const auto graph =
      BatchTrajGraph2DArm(arm, sdf, start_conf, start_vel, end_conf, end_vel, setting);
  checkInitial(init_values, setting);
  return optimize(graph, init_values, setting, setting.final_iter_no_increase);
}

double CollisionCost2DArm(const ArmModel& arm, const PlanarSDF& sdf, const Values& result,
                          const TrajOptimizerSetting& setting) {
  return collisionCost<PlanarSDF, ObstaclePlanarSDFFactorArm>(arm, sdf, result, setting);
}

double CollisionCost3DArm(const ArmModel& arm, const SignedDistanceField& sdf,
                          const Values& result, const TrajOptimizerSetting& setting) {
  return collisionCost<SignedDistanceField, ObstacleSDFFactorArm>(arm, sdf, result, setting);
}

gtsam::NonlinearFactorGraph BatchTrajGraphPose2MobileArm2D(
    const Pose2MobileArmModel& marm, const PlanarSDF& sdf, const Pose2Vector& start_conf,
    const Vector& start_vel, const Pose2Vector& end_conf, const Vector& end_vel,
    const TrajOptimizerSetting& setting) {
  return mobileArmGraph<PlanarSDF, ObstaclePlanarSDFFactorPose2MobileArm,
                        ObstaclePlanarSDFFactorGPPose2MobileArm>(marm, sdf, start_conf, start_vel,
                                                                 end_conf, end_vel, setting);
}

gtsam::NonlinearFactorGraph BatchTrajGraphPose2MobileArm3D(
    const Pose2MobileArmModel& marm, const SignedDistanceField& sdf,
    const Pose2Vector& start_conf, const Vector& start_vel, const Pose2Vector& end_conf,
    const Vector& end_vel, const TrajOptimizerSetting& setting) {
  return mobileArmGraph<SignedDistanceField, ObstacleSDFFactorPose2MobileArm,
                        ObstacleSDFFactorGPPose2MobileArm>(marm, sdf, start_conf, start_vel,
                                                           end_conf, end_vel, setting);
}

Values BatchTrajOptimizePose2MobileArm2D(const Pose2MobileArmModel& marm, const PlanarSDF& sdf,
                                         const Pose2Vector& start_conf, const Vector& start_vel,
                                         const Pose2Vector& end_conf, const Vector& end_vel,
                                         const Values& init_values,
                                         const TrajOptimizerSetting& setting) {
  const auto graph = BatchTrajGraphPose2MobileArm2D(marm, sdf, start_conf, start_vel, end_conf,
                                                    end_vel, setting);
  checkInitial(init_values, setting);
  return optimize(graph, init_values, setting, setting.final_iter_no_increase);
}

Values BatchTrajOptimizePose2MobileArm3D(const Pose2MobileArmModel& marm,
                                         const SignedDistanceField& sdf,
                                         const Pose2Vector& start_conf, const Vector& start_vel,
                                         const Pose2Vector& end_conf, const Vector& end_vel,
                                         const Values& init_values,
                                         const TrajOptimizerSetting& setting) {
  const auto graph = BatchTrajGraphPose2MobileArm3D(marm, sdf, start_conf, start_vel, end_conf,
                                                    end_vel, setting);
  checkInitial(init_values, setting);
  return optimize(graph, init_values, setting, setting.final_iter_no_increase);
}

double CollisionCostPose2MobileArm2D(const Pose2MobileArmModel& marm, const PlanarSDF& sdf,
                                     const Values& result, const TrajOptimizerSetting& setting) {
  return mobileCollisionCost<Pose2MobileArmModel, PlanarSDF,
                             ObstaclePlanarSDFFactorPose2MobileArm>(marm, sdf, result, setting);
}

double CollisionCostPose2MobileArm3D(const Pose2MobileArmModel& marm,
                                     const SignedDistanceField& sdf, const Values& result,
                                     const TrajOptimizerSetting& setting) {
  return mobileCollisionCost<Pose2MobileArmModel, SignedDistanceField,
                             ObstacleSDFFactorPose2MobileArm>(marm, sdf, result, setting);
}

double CollisionCostPose2MobileBase2D(const Pose2MobileBaseModel& robot, const PlanarSDF& sdf,
                                      const Values& result, const TrajOptimizerSetting& setting) {
  return mobileCollisionCost<Pose2MobileBaseModel, PlanarSDF,
                             ObstaclePlanarSDFFactorPose2MobileBase>(robot, sdf, result, setting);
}

double CollisionCostPose2MobileBase(const Pose2MobileBaseModel& robot,
                                    const SignedDistanceField& sdf, const Values& result,
                                    const TrajOptimizerSetting& setting) {
  return mobileCollisionCost<Pose2MobileBaseModel, SignedDistanceField,
                             ObstacleSDFFactorPose2MobileBase>(robot, sdf, result, setting);
}

Values optimize(const gtsam::NonlinearFactorGraph& graph, const Values& init_values,
                const TrajOptimizerSetting& setting, bool iter_no_increase) {
  const bool verbose = setting.opt_verbosity >= TrajOptimizerSetting::Error;
  std::unique_ptr<gtsam::NonlinearOptimizer> opt;
  // The parameters every optimiser gets, and the loop in iterateToEnd tests.
  gtsam::NonlinearOptimizerParams stop;
  stop.setMaxIterations(setting.max_iter);
  stop.setRelativeErrorTol(setting.rel_thresh);
  if (verbose)
    stop.iterationHook = [](size_t, double, double newError) {
      std::cout << "newError: " << newError << "\n";
    };
  auto common = [&](gtsam::NonlinearOptimizerParams& p) {
    p.setMaxIterations(stop.maxIterations);
    p.setRelativeErrorTol(stop.relativeErrorTol);
    p.iterationHook = stop.iterationHook;
  };
  switch (setting.opt_type) {
    case TrajOptimizerSetting::Dogleg: {
      gtsam::DoglegParams p;
      common(p);
      p.setDeltaInitial(0.2);  // GPMP2's trust region: 0.2 rad (or m), unwhitened
      opt = std::make_unique<gtsam::DoglegOptimizer>(graph, init_values, p);
      break;
    }
    case TrajOptimizerSetting::LM: {
      gtsam::LevenbergMarquardtParams p;
      common(p);
      p.setlambdaInitial(100.0);
      opt = std::make_unique<gtsam::LevenbergMarquardtOptimizer>(graph, init_values, p);
      break;
    }
    case TrajOptimizerSetting::GaussNewton: {
      gtsam::GaussNewtonParams p;
      common(p);
      opt = std::make_unique<gtsam::GaussNewtonOptimizer>(graph, init_values, p);
      break;
    }
    default:
      throw std::invalid_argument("optimize: unknown setting.opt_type");
  }
  if (verbose) std::cout << "Initial error: " << opt->error() << "\n";
  return iterateToEnd(*opt, stop, iter_no_increase);
}

}  // namespace clamp
