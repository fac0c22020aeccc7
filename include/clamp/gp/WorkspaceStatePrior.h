/**
 * @file  WorkspaceStatePrior.h
 * @brief CLAMP's prior on the first support state: the demonstrations' initial workspace state
 *        x_0 ~ N(μ₀, Q₀), applied to C(θ0) = [p(q0); J_p(q0) q̇0].
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <memory>
#include <stdexcept>

namespace clamp {

class WorkspaceStatePrior : public gtsam::NoiseModelFactor2<gtsam::Vector, gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor2<gtsam::Vector, gtsam::Vector>;

  WorkspaceStatePrior(gtsam::Key poseKey, gtsam::Key velKey,
                      std::shared_ptr<const RobotModel> robot, const gtsam::Vector& mu,
                      const gtsam::Matrix& Q)
      : Base(noise(robot, mu, Q), poseKey, velKey), robot_(std::move(robot)), mu_(mu) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new WorkspaceStatePrior(*this));
  }

  /// e = C(θ0) − μ₀; ∂e/∂q0 = ∂C/∂q, ∂e/∂q̇0 = ∂C/∂q̇.
  gtsam::Vector evaluateError(const gtsam::Vector& pose, const gtsam::Vector& vel,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN) const override {
    gtsam::Matrix A, B;
    const bool jacobians = H1 || H2;
    const gtsam::Vector C = robot_->workspaceState(pose, vel, jacobians ? &A : nullptr, jacobians ? &B : nullptr);
    if (H1) *H1 = A;
    if (H2) *H2 = B;
    return C - mu_;
  }

  const RobotModel& robot() const { return *robot_; }

 private:
  static gtsam::SharedNoiseModel noise(const std::shared_ptr<const RobotModel>& robot,
                                       const gtsam::Vector& mu, const gtsam::Matrix& Q) {
    if (!robot) throw std::invalid_argument("WorkspaceStatePrior: no robot");
    const auto d = static_cast<Eigen::Index>(2 * robot->workspaceDim());
    if (mu.size() != d || Q.rows() != d || Q.cols() != d)
      throw std::invalid_argument("WorkspaceStatePrior: mu and Q must match the robot's workspace state (2k)");
    if (!mu.allFinite()) throw std::invalid_argument("WorkspaceStatePrior: non-finite mu");
    if (Q.llt().info() != Eigen::Success) throw std::invalid_argument("WorkspaceStatePrior: Q must be positive definite");
    // smart = false: GTSAM's smart constructor would take Q₀ for diagonal whenever its
    // off-diagonal entries are all within 1e-9 of zero, as learned covariances often are.
    return gtsam::noiseModel::Gaussian::Covariance(Q, false);
  }

  std::shared_ptr<const RobotModel> robot_;
  gtsam::Vector mu_;
};

}  // namespace clamp
