#include <clamp/planner/TrajUtils.h>

#include <clamp/gp/GaussianProcessInterpolatorLie.h>
#include <clamp/gp/GaussianProcessInterpolatorLinear.h>

#include <gtsam/inference/Symbol.h>

#include <gtsam/base/Lie.h>

#include <stdexcept>
#include <string>

namespace clamp {

using gtsam::Symbol;
using gtsam::Values;
using gtsam::Vector;

Values initArmTrajStraightLine(const Vector& init_conf, const Vector& end_conf,
                               size_t total_step) {
  if (total_step == 0)
    throw std::invalid_argument("initArmTrajStraightLine: total_step must be >= 1");
  if (init_conf.size() != end_conf.size())
    throw std::invalid_argument("initArmTrajStraightLine: init_conf and end_conf differ in size");
  Values values;
  const double n = static_cast<double>(total_step);
  for (size_t i = 0; i <= total_step; ++i) {
    const double r = static_cast<double>(i) / n;
    const Vector conf = i == 0 ? init_conf
                        : i == total_step ? end_conf
                                          : Vector(r * end_conf + (1.0 - r) * init_conf);
    values.insert(Symbol('x', i), conf);
  }
  const Vector avg_vel = (end_conf - init_conf) / n;
  for (size_t i = 0; i <= total_step; ++i) values.insert(Symbol('v', i), avg_vel);
  return values;
}

Values interpolateArmTraj(const Values& opt_values, const gtsam::SharedNoiseModel& Qc_model,
                          double delta_t, size_t output_inter_step, size_t start_index,
                          size_t end_index) {
  if (end_index < start_index)
    throw std::invalid_argument("interpolateArmTraj: end_index is before start_index");
  const double inter_dt = delta_t / static_cast<double>(output_inter_step + 1);
  Values out;
  size_t k = 0;
  auto put = [&](const Vector& q, const Vector& qd) {
    out.insert(Symbol('x', k), q);
    out.insert(Symbol('v', k), qd);
    ++k;
  };
  for (size_t i = start_index; i < end_index; ++i) {
    const Vector& q1 = opt_values.at<Vector>(Symbol('x', i));
    const Vector& v1 = opt_values.at<Vector>(Symbol('v', i));
    const Vector& q2 = opt_values.at<Vector>(Symbol('x', i + 1));
    const Vector& v2 = opt_values.at<Vector>(Symbol('v', i + 1));
    put(q1, v1);
    for (size_t j = 1; j <= output_inter_step; ++j) {
      const GaussianProcessInterpolatorLinear gp(Qc_model, delta_t,
                                                 inter_dt * static_cast<double>(j));
      put(gp.interpolatePose(q1, v1, q2, v2), gp.interpolateVelocity(q1, v1, q2, v2));
    }
  }
  put(opt_values.at<Vector>(Symbol('x', end_index)), opt_values.at<Vector>(Symbol('v', end_index)));
  return out;
}

Values interpolateArmTraj(const Values& opt_values, const gtsam::SharedNoiseModel& Qc_model,
                          double delta_t, size_t output_inter_step) {
  // The support states are x(0..N): half the values.
  const size_t states = opt_values.size() / 2;
  if (states == 0) throw std::invalid_argument("interpolateArmTraj: no states in opt_values");
  return interpolateArmTraj(opt_values, Qc_model, delta_t, output_inter_step, 0, states - 1);
}

namespace {
void checkSteps(size_t total_step, const char* what) {
  if (total_step == 0) throw std::invalid_argument(std::string(what) + ": total_step must be >= 1");
}

// GPMP2's velocity: the flattened (x, y, θ) difference over the step count (see TrajUtils.h).
gtsam::Vector3 baseStep(const gtsam::Pose2& a, const gtsam::Pose2& b, double n) {
  return gtsam::Vector3(b.x() - a.x(), b.y() - a.y(), b.theta() - a.theta()) / n;
}
}  // namespace

Values initPose2VectorTrajStraightLine(const gtsam::Pose2& init_pose, const Vector& init_conf,
                                       const gtsam::Pose2& end_pose, const Vector& end_conf,
                                       size_t total_step) {
  checkSteps(total_step, "initPose2VectorTrajStraightLine");
  if (init_conf.size() != end_conf.size())
    throw std::invalid_argument(
        "initPose2VectorTrajStraightLine: init_conf and end_conf differ in size");
  const double n = static_cast<double>(total_step);
  Vector avg_vel(3 + init_conf.size());
  avg_vel << baseStep(init_pose, end_pose, n), (end_conf - init_conf) / n;
  Values values;
  for (size_t i = 0; i <= total_step; ++i) {
    const double r = static_cast<double>(i) / n;
    const gtsam::Pose2 pose = gtsam::interpolate<gtsam::Pose2>(init_pose, end_pose, r);
    values.insert(Symbol('x', i), Pose2Vector(pose, (1.0 - r) * init_conf + r * end_conf));
    values.insert(Symbol('v', i), avg_vel);
  }
  return values;
}

Values initPose2TrajStraightLine(const gtsam::Pose2& init_pose, const gtsam::Pose2& end_pose,
                                 size_t total_step) {
  checkSteps(total_step, "initPose2TrajStraightLine");
  const double n = static_cast<double>(total_step);
  const Vector avg_vel = baseStep(init_pose, end_pose, n);
  Values values;
  for (size_t i = 0; i <= total_step; ++i) {
    const double r = static_cast<double>(i) / n;
    values.insert(Symbol('x', i), gtsam::interpolate<gtsam::Pose2>(init_pose, end_pose, r));
    values.insert(Symbol('v', i), avg_vel);
  }
  return values;
}

Values interpolatePose2VectorTraj(const Values& opt_values, const gtsam::SharedNoiseModel& Qc_model,
                                  double delta_t, size_t output_inter_step, size_t start_index,
                                  size_t end_index) {
  if (end_index < start_index)
    throw std::invalid_argument("interpolatePose2VectorTraj: end_index is before start_index");
  const double inter_dt = delta_t / static_cast<double>(output_inter_step + 1);
  Values out;
  size_t k = 0;
  auto put = [&](const Pose2Vector& x, const Vector& v) {
    out.insert(Symbol('x', k), x);
    out.insert(Symbol('v', k), v);
    ++k;
  };
  for (size_t i = start_index; i < end_index; ++i) {
    const Pose2Vector& x1 = opt_values.at<Pose2Vector>(Symbol('x', i));
    const Vector& v1 = opt_values.at<Vector>(Symbol('v', i));
    const Pose2Vector& x2 = opt_values.at<Pose2Vector>(Symbol('x', i + 1));
    const Vector& v2 = opt_values.at<Vector>(Symbol('v', i + 1));
    put(x1, v1);
    for (size_t j = 1; j <= output_inter_step; ++j) {
      const GaussianProcessInterpolatorPose2Vector gp(Qc_model, delta_t,
                                                      inter_dt * static_cast<double>(j));
      put(gp.interpolatePose(x1, v1, x2, v2), gp.interpolateVelocity(x1, v1, x2, v2));
    }
  }
  put(opt_values.at<Pose2Vector>(Symbol('x', end_index)),
      opt_values.at<Vector>(Symbol('v', end_index)));
  return out;
}

}  // namespace clamp
