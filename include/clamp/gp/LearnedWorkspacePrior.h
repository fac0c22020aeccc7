/**
 * @file  LearnedWorkspacePrior.h
 * @brief CLAMP's learned skill prior between consecutive support states (paper eq. 16): the
 *        demonstrations' discrete LTV-SDE x_{i+1} = Φ_i x_i + u_i + w_i, w_i ~ N(0, Q_i), applied to
 *        the robot's end-effector workspace state x = C(θ) = [p(q); J_p(q) q̇].
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <memory>
#include <stdexcept>

namespace clamp {

class LearnedWorkspacePrior
    : public gtsam::NoiseModelFactor4<gtsam::Vector, gtsam::Vector, gtsam::Vector, gtsam::Vector> {
 public:
  using Base =
      gtsam::NoiseModelFactor4<gtsam::Vector, gtsam::Vector, gtsam::Vector, gtsam::Vector>;

  /// Φ (2k × 2k), u (2k) and Q (2k × 2k, SPD) of interval i, k the robot's workspace dimension.
  LearnedWorkspacePrior(gtsam::Key pose1, gtsam::Key vel1, gtsam::Key pose2, gtsam::Key vel2,
                        std::shared_ptr<const RobotModel> robot, const gtsam::Matrix& Phi,
                        const gtsam::Vector& u, const gtsam::Matrix& Q)
      : Base(noise(robot, Phi, u, Q), pose1, vel1, pose2, vel2),
        robot_(std::move(robot)),
        Phi_(Phi),
        u_(u) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new LearnedWorkspacePrior(*this));
  }

  /**
   * e = Φ C(θ1) + u − C(θ2).
   * ∂e/∂q1 = Φ ∂C/∂q(θ1), ∂e/∂q̇1 = Φ ∂C/∂q̇(θ1), ∂e/∂q2 = −∂C/∂q(θ2), ∂e/∂q̇2 = −∂C/∂q̇(θ2).
   */
  gtsam::Vector evaluateError(const gtsam::Vector& pose1, const gtsam::Vector& vel1,
                              const gtsam::Vector& pose2, const gtsam::Vector& vel2,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H3 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H4 = CLAMP_NO_JACOBIAN) const override {
    const bool jacobians = H1 || H2 || H3 || H4;
    gtsam::Matrix A1, B1, A2, B2;
    const gtsam::Vector C1 = robot_->workspaceState(pose1, vel1, jacobians ? &A1 : nullptr, jacobians ? &B1 : nullptr);
    const gtsam::Vector C2 = robot_->workspaceState(pose2, vel2, jacobians ? &A2 : nullptr, jacobians ? &B2 : nullptr);
    if (H1) *H1 = Phi_ * A1;
    if (H2) *H2 = Phi_ * B1;
    if (H3) *H3 = -A2;
    if (H4) *H4 = -B2;
    return Phi_ * C1 + u_ - C2;
  }

  const RobotModel& robot() const { return *robot_; }

 private:
  static gtsam::SharedNoiseModel noise(const std::shared_ptr<const RobotModel>& robot,
                                       const gtsam::Matrix& Phi, const gtsam::Vector& u,
                                       const gtsam::Matrix& Q) {
    if (!robot) throw std::invalid_argument("LearnedWorkspacePrior: no robot");
    const auto d = static_cast<Eigen::Index>(2 * robot->workspaceDim());
    if (Phi.rows() != d || Phi.cols() != d || u.size() != d || Q.rows() != d || Q.cols() != d)
      throw std::invalid_argument(
          "LearnedWorkspacePrior: Phi, u and Q must match the robot's workspace state (2k)");
    if (!Phi.allFinite() || !u.allFinite()) throw std::invalid_argument("LearnedWorkspacePrior: non-finite Phi or u");
    if (Q.llt().info() != Eigen::Success) throw std::invalid_argument("LearnedWorkspacePrior: Q must be positive definite");
    // smart = false: GTSAM's smart constructor takes a covariance whose off-diagonal entries are
    // all within 1e-9 of zero for diagonal and drops them; learned Q_i are often that small
    // (entries ~1e-11 on box closing), and dropping their correlations changes the cost 3-fold.
    return gtsam::noiseModel::Gaussian::Covariance(Q, false);
  }

  std::shared_ptr<const RobotModel> robot_;
  gtsam::Matrix Phi_;
  gtsam::Vector u_;
};

}  // namespace clamp
