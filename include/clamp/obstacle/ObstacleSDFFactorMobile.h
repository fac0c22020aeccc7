/**
 * @file  ObstacleSDFFactorMobile.h
 * @brief GPMP2's obstacle factors for a mobile robot, whose position variable is a gtsam::Pose2
 *        (a bare base) or a Pose2Vector (a base carrying an arm): the ObstacleSDFFactor error at
 *        one state, and the ObstacleSDFFactorGP error at a pose interpolated on the Lie group.
 *
 * The robot is an ordinary RobotModel whose first three joints are the planar base
 * (MobileBase.h), so the errors are `obstacleErrors` at q = (x, y, θ, arm…) of the pose, and
 * their Jacobian in the pose's tangent space is (∂e/∂q)·M(θ). The GP form multiplies that by the
 * Lie interpolator's Jacobians.
 *
 * GPMP2's constructors, with a Pose2MobileBaseModel / Pose2MobileArmModel and the field by
 * reference, are here too; they share the model's chain and share or borrow the field as
 * ObstacleSDFFactorArm.h does.
 *
 * GPMP2's Mobile2Arms and VetLin robots have no counterpart: a RobotModel is one serial chain.
 */
#pragma once

#include <clamp/geometry/Pose2Vector.h>
#include <clamp/gp/GaussianProcessInterpolatorLie.h>
#include <clamp/kinematics/MobileBase.h>
#include <clamp/kinematics/Pose2MobileModel.h>
#include <clamp/obstacle/ObstacleSDFFactor.h>
#include <clamp/obstacle/ObstacleSDFFactorArm.h>

#include <gtsam/geometry/Pose2.h>

#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace clamp {

namespace mobile_detail {
inline size_t poseDim(const gtsam::Pose2&) { return 3; }
inline size_t poseDim(const Pose2Vector& p) { return p.dim(); }

/// Throws unless `robot` has the planar base and, for a bare Pose2 base, exactly its 3 joints.
template <class POSE>
void checkRobot(const std::shared_ptr<const RobotModel>& robot, const char* factor) {
  if (!robot) throw std::invalid_argument(std::string(factor) + ": no robot");
  try {
    checkPlanarBase(*robot);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(factor) + ": " + e.what());
  }
  if (std::is_same<POSE, gtsam::Pose2>::value && robot->dof() != 3) {
    std::ostringstream msg;
    msg << factor << ": a Pose2 mobile base has exactly 3 joints, the robot has " << robot->dof()
        << " (use the Pose2Vector form for a mobile arm)";
    throw std::invalid_argument(msg.str());
  }
}
}  // namespace mobile_detail

/// Errors of all spheres at the mobile robot's pose; with H, ∂e/∂δ = (∂e/∂q)·M(θ).
template <class FIELD, class POSE>
gtsam::Vector mobileObstacleErrors(const RobotModel& robot, const FIELD& field, double epsilon,
                                   const POSE& pose, gtsam::Matrix* H) {
  const size_t d = mobile_detail::poseDim(pose);
  if (d != robot.dof()) {
    std::ostringstream msg;
    msg << "mobile obstacle factor: the pose has dimension " << d << ", the robot " << robot.dof()
        << " joints";
    throw std::invalid_argument(msg.str());
  }
  const gtsam::Vector q = toConfiguration(pose);
  if (!H) return obstacleErrors(robot, field, epsilon, q, nullptr);
  gtsam::Matrix Hq;
  gtsam::Vector e = obstacleErrors(robot, field, epsilon, q, &Hq);
  *H = Hq * tangentJacobian(q(2), d - 3);
  return e;
}

template <class FIELD, class POSE>
class ObstacleSDFFactorMobileT : public gtsam::NoiseModelFactor1<POSE> {
 public:
  using Base = gtsam::NoiseModelFactor1<POSE>;

  /// @param cost_sigma σ_obs of every sphere's error; @param epsilon safety distance ε (m).
  ObstacleSDFFactorMobileT(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                           std::shared_ptr<const FIELD> field, double cost_sigma, double epsilon)
      : Base(noise(robot, cost_sigma), poseKey),
        robot_(std::move(robot)),
        field_(std::move(field)),
        epsilon_(epsilon) {
    if (!field_) throw std::invalid_argument("ObstacleSDFFactorMobile: no field");
    if (!std::isfinite(epsilon))
      throw std::invalid_argument("ObstacleSDFFactorMobile: epsilon must be finite");
  }

  /// GPMP2's constructor: the robot model and the field by reference.
  template <class FK>
  ObstacleSDFFactorMobileT(gtsam::Key poseKey, const Pose2MobileModelT<FK>& robot,
                           const FIELD& field, double cost_sigma, double epsilon)
      : ObstacleSDFFactorMobileT(poseKey, robot.robotModel(), shareOrBorrow(field), cost_sigma,
                                 epsilon) {
    static_assert(std::is_same<typename FK::Pose, POSE>::value,
                  "the robot model's pose type is not the factor's");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstacleSDFFactorMobileT(*this));
  }

  /// e_s = max(0, ε + r_s − d(c_s(q))) at q = (x, y, θ, arm…) of the pose; ∂e/∂δ = (∂e/∂q)·M(θ).
  gtsam::Vector evaluateError(const POSE& pose,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    if (H1) {
      gtsam::Matrix H;
      gtsam::Vector e = mobileObstacleErrors(*robot_, *field_, epsilon_, pose, &H);
      *H1 = H;
      return e;
    }
    return mobileObstacleErrors(*robot_, *field_, epsilon_, pose, nullptr);
  }

  const RobotModel& robot() const { return *robot_; }
  double epsilon() const { return epsilon_; }

 private:
  static gtsam::SharedNoiseModel noise(const std::shared_ptr<const RobotModel>& robot,
                                       double cost_sigma) {
    mobile_detail::checkRobot<POSE>(robot, "ObstacleSDFFactorMobile");
    return obstacleNoise(robot.get(), cost_sigma, "ObstacleSDFFactorMobile");
  }

  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const FIELD> field_;
  double epsilon_;
};

template <class FIELD, class POSE>
class ObstacleSDFFactorGPMobileT
    : public gtsam::NoiseModelFactor4<POSE, gtsam::Vector, POSE, gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor4<POSE, gtsam::Vector, POSE, gtsam::Vector>;

  /// Obstacle cost at τ ∈ [0, Δt] of the interval between (pose1, vel1) and (pose2, vel2), the
  /// velocities body twists (then arm rates); Qc has one row per joint of the robot.
  ObstacleSDFFactorGPMobileT(gtsam::Key pose1, gtsam::Key vel1, gtsam::Key pose2,
                             gtsam::Key vel2, std::shared_ptr<const RobotModel> robot,
                             std::shared_ptr<const FIELD> field, double cost_sigma,
                             double epsilon, const gtsam::Matrix& Qc, double delta_t, double tau)
      : Base(noise(robot, cost_sigma), pose1, vel1, pose2, vel2),
        robot_(std::move(robot)),
        field_(std::move(field)),
        epsilon_(epsilon),
        interpolator_(Qc, delta_t, tau) {
    if (!field_) throw std::invalid_argument("ObstacleSDFFactorGPMobile: no field");
    if (!std::isfinite(epsilon))
      throw std::invalid_argument("ObstacleSDFFactorGPMobile: epsilon must be finite");
    if (static_cast<size_t>(Qc.rows()) != robot_->dof())
      throw std::invalid_argument("ObstacleSDFFactorGPMobile: Qc must have one row per joint");
  }

  /// GPMP2's constructor: the robot model and the field by reference, Qc as a noise model.
  template <class FK>
  ObstacleSDFFactorGPMobileT(gtsam::Key pose1, gtsam::Key vel1, gtsam::Key pose2,
                             gtsam::Key vel2, const Pose2MobileModelT<FK>& robot,
                             const FIELD& field, double cost_sigma, double epsilon,
                             const gtsam::SharedNoiseModel& Qc_model, double delta_t, double tau)
      : ObstacleSDFFactorGPMobileT(pose1, vel1, pose2, vel2, robot.robotModel(),
                                   shareOrBorrow(field), cost_sigma, epsilon, getQc(Qc_model),
                                   delta_t, tau) {
    static_assert(std::is_same<typename FK::Pose, POSE>::value,
                  "the robot model's pose type is not the factor's");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstacleSDFFactorGPMobileT(*this));
  }

  /// e = e_obs(p(τ)), p(τ) the Lie interpolation; ∂e/∂x_k = (∂e_obs/∂δ at p(τ))·∂p(τ)/∂x_k.
  gtsam::Vector evaluateError(const POSE& pose1, const gtsam::Vector& vel1, const POSE& pose2,
                              const gtsam::Vector& vel2, OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H3 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H4 = CLAMP_NO_JACOBIAN) const override {
    if (!(H1 || H2 || H3 || H4)) {
      const POSE p = interpolator_.interpolatePose(pose1, vel1, pose2, vel2);
      return mobileObstacleErrors(*robot_, *field_, epsilon_, p, nullptr);
    }
    gtsam::Matrix J1, J2, J3, J4, H;
    const POSE p = interpolator_.interpolatePose(pose1, vel1, pose2, vel2, &J1, &J2, &J3, &J4);
    gtsam::Vector e = mobileObstacleErrors(*robot_, *field_, epsilon_, p, &H);
    if (H1) *H1 = H * J1;
    if (H2) *H2 = H * J2;
    if (H3) *H3 = H * J3;
    if (H4) *H4 = H * J4;
    return e;
  }

 private:
  static gtsam::SharedNoiseModel noise(const std::shared_ptr<const RobotModel>& robot,
                                       double cost_sigma) {
    mobile_detail::checkRobot<POSE>(robot, "ObstacleSDFFactorGPMobile");
    return obstacleNoise(robot.get(), cost_sigma, "ObstacleSDFFactorGPMobile");
  }

  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const FIELD> field_;
  double epsilon_;
  GaussianProcessInterpolatorLie<POSE> interpolator_;
};

// GPMP2's names: MobileBase for a bare base (Pose2), MobileArm for a base with an arm
// (Pose2Vector); Planar for a PlanarSDF field.
using ObstacleSDFFactorPose2MobileBase = ObstacleSDFFactorMobileT<SignedDistanceField, gtsam::Pose2>;
using ObstaclePlanarSDFFactorPose2MobileBase = ObstacleSDFFactorMobileT<PlanarSDF, gtsam::Pose2>;
using ObstacleSDFFactorGPPose2MobileBase =
    ObstacleSDFFactorGPMobileT<SignedDistanceField, gtsam::Pose2>;
using ObstaclePlanarSDFFactorGPPose2MobileBase = ObstacleSDFFactorGPMobileT<PlanarSDF, gtsam::Pose2>;
using ObstacleSDFFactorPose2MobileArm = ObstacleSDFFactorMobileT<SignedDistanceField, Pose2Vector>;
using ObstaclePlanarSDFFactorPose2MobileArm = ObstacleSDFFactorMobileT<PlanarSDF, Pose2Vector>;
using ObstacleSDFFactorGPPose2MobileArm = ObstacleSDFFactorGPMobileT<SignedDistanceField, Pose2Vector>;
using ObstaclePlanarSDFFactorGPPose2MobileArm = ObstacleSDFFactorGPMobileT<PlanarSDF, Pose2Vector>;

}  // namespace clamp
