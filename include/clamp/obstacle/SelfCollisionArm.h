/**
 * @file  SelfCollisionArm.h
 * @brief GPMP2's self-collision factor on one configuration: for each listed pair (a, b) of the
 *        robot's body spheres, a hinge on the distance between their centres.
 *
 * GPMP2 (gpmp2/obstacle/SelfCollision.h) takes an N × 4 data matrix, one row per pair: sphere A's
 * index, sphere B's index, the pair's safety distance ε and its σ; the noise model is diagonal
 * with that σ column. The second constructor takes the pairs with one ε and an isotropic σ, as
 * clamp's problems use. The factor holds the robot by shared pointer, so it never outlives it.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <memory>
#include <utility>
#include <vector>

namespace clamp {

/// GPMP2's hingeLossSelfCollisionCost: with d = ‖a − b‖, eps − d if d ≤ eps, else 0. Where it is
/// active ∂/∂a = −(a − b)ᵀ/d and ∂/∂b = (a − b)ᵀ/d, and 0 at d = 0, where the direction is
/// undefined (GPMP2 divides by zero there).
double hingeLossSelfCollisionCost(const gtsam::Vector3& a, const gtsam::Vector3& b, double eps,
                                  gtsam::Matrix13* H_a = nullptr, gtsam::Matrix13* H_b = nullptr);

class SelfCollisionArm : public gtsam::NoiseModelFactor1<gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Vector>;

  struct Pair {
    size_t a = 0, b = 0;
    double epsilon = 0.0;
  };

  /// GPMP2's form: one row (sphere A, sphere B, ε, σ) per pair.
  SelfCollisionArm(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                   const gtsam::Matrix& data);

  /// Every pair with safety distance `epsilon` (m) and isotropic σ `cost_sigma`.
  SelfCollisionArm(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                   const std::vector<std::pair<size_t, size_t>>& pairs, double epsilon,
                   double cost_sigma);

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new SelfCollisionArm(*this));
  }

  /// e_i = max(0, ε_i + r_a + r_b − ‖c_a(q) − c_b(q)‖) for pair i = (a, b);
  /// ∂e_i/∂q = ∂e_i/∂c_a · ∂c_a/∂q + ∂e_i/∂c_b · ∂c_b/∂q (hingeLossSelfCollisionCost).
  gtsam::Vector evaluateError(const gtsam::Vector& conf,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override;

  const RobotModel& robot() const { return *robot_; }
  const std::vector<Pair>& pairs() const { return pairs_; }

 private:
  SelfCollisionArm(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                   std::vector<Pair> pairs, const gtsam::Vector& sigmas);

  std::shared_ptr<const RobotModel> robot_;
  std::vector<Pair> pairs_;
};

}  // namespace clamp
