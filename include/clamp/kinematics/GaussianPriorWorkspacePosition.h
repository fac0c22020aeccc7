/**
 * @file  GaussianPriorWorkspacePosition.h
 * @brief GPMP2's Gaussian prior on the workspace position of a robot point: here the robot's
 *        end-effector point p(q) (k = 2 or 3 values) against a target p*, isotropic σ.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <Eigen/Cholesky>

#include <limits>
#include <memory>
#include <stdexcept>

namespace clamp {

class GaussianPriorWorkspacePosition : public gtsam::NoiseModelFactor1<gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Vector>;

  GaussianPriorWorkspacePosition(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                                 const gtsam::Vector& des_position,
                                 const gtsam::SharedNoiseModel& cost_model)
      : Base(cost_model, poseKey), robot_(std::move(robot)), target_(des_position) {
    if (!robot_) throw std::invalid_argument("GaussianPriorWorkspacePosition: no robot");
    if (static_cast<size_t>(target_.size()) != robot_->workspaceDim() ||
        cost_model->dim() != robot_->workspaceDim())
      throw std::invalid_argument(
          "GaussianPriorWorkspacePosition: target and noise must match the robot's workspace dimension");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new GaussianPriorWorkspacePosition(*this));
  }

  /// The configuration near `conf` where the error is `wanted` (the linear model's prediction,
  /// say): Newton steps of least norm Δq = Jᵀ(J Jᵀ)⁻¹ (p* + wanted − p(q)) until the miss stops
  /// shrinking or falls below 1e-13 m, at most 8 (Rust's FactorModel::restore).
  gtsam::Vector restore(const gtsam::Vector& conf, const gtsam::Vector& wanted) const {
    gtsam::Vector q = conf;
    double last = std::numeric_limits<double>::infinity();
    for (int step = 0; step < 8; ++step) {
      gtsam::Matrix J;
      const gtsam::Vector p = robot_->endEffectorPosition(q, &J);
      const gtsam::Vector miss = target_ + wanted - p;
      const double norm = miss.norm();
      if (!(norm < last) || norm < 1e-13) break;
      last = norm;
      const Eigen::LLT<gtsam::Matrix> llt(J * J.transpose());
      if (llt.info() != Eigen::Success) break;
      q += J.transpose() * llt.solve(miss);
    }
    return q;
  }

  /// e = p(q) − p*; ∂e/∂q = J_p(q).
  gtsam::Vector evaluateError(const gtsam::Vector& conf,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    if (H1) {
      gtsam::Matrix J;
      const gtsam::Vector p = robot_->endEffectorPosition(conf, &J);
      *H1 = J;
      return p - target_;
    }
    return robot_->endEffectorPosition(conf) - target_;
  }

  const RobotModel& robot() const { return *robot_; }

 private:
  std::shared_ptr<const RobotModel> robot_;
  gtsam::Vector target_;
};

}  // namespace clamp
