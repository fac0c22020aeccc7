/**
 * @file  Pose2MobileArm.h
 * @brief GPMP2's `Pose2MobileArm`: a planar mobile base carrying an Arm mounted at `base_T_arm`
 *        in the base frame, without a body; dof 3 + arm.dof(), links 0 (the base) to arm.dof().
 *        Pose2MobileArmModel.h adds the spheres.
 *
 * As a clamp::RobotModel it is one chain: the planar base's three joints (MobileBase.h), then
 * the arm's DH joints, the first of them with origin base_T_arm. GPMP2's link k is chain link
 * k + 2. As in GPMP2 the arm's own base pose is replaced by the moving base·base_T_arm: a
 * non-identity `arm.base_pose()` is ignored, with GPMP2's warning on std::cerr.
 *
 * GPMP2's `forwardKinematics` with boost::optional outputs is not provided; `linkPoses` gives
 * GPMP2's px, and `robotModel()` the Jacobians in q = (x, y, θ, arm…) (MobileBase.h turns them
 * into the Pose2Vector's tangent).
 */
#pragma once

#include <clamp/geometry/Pose2Vector.h>
#include <clamp/kinematics/Arm.h>
#include <clamp/kinematics/Pose2MobileBase.h>

#include <gtsam/geometry/Pose3.h>

#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

namespace clamp {

class Pose2MobileArm {
 public:
  using Pose = Pose2Vector;
  using Velocity = gtsam::Vector;

  Pose2MobileArm() = default;

  explicit Pose2MobileArm(const Arm& arm, const gtsam::Pose3& base_T_arm = gtsam::Pose3())
      : arm_(arm), base_T_arm_(base_T_arm) {
    if (arm.dof() == 0) throw std::invalid_argument("Pose2MobileArm: the arm has no joints");
    if (!arm.base_pose().equals(gtsam::Pose3(), 1e-6))
      std::cerr << "Pose2MobileArm: warning: the arm's base pose is ignored; the arm is mounted "
                   "at base_T_arm on the moving base"
                << std::endl;
    std::vector<JointSpec> joints = planarBaseJoints();
    std::vector<JointSpec> arm_joints = arm.model().joints();
    arm_joints.front().origin = Eigen::Isometry3d(base_T_arm.matrix()) * arm_joints.front().origin;
    joints.insert(joints.end(), arm_joints.begin(), arm_joints.end());
    model_ = std::make_shared<const RobotModel>(Eigen::Isometry3d::Identity(), std::move(joints),
                                                std::vector<BodySphere>{}, 2 + arm.dof(),
                                                Eigen::Vector3d::Zero(), 3);
  }

  size_t dof() const { return 3 + arm_.dof(); }
  /// GPMP2: the base, then one link per arm joint.
  size_t nr_links() const { return 1 + arm_.dof(); }
  const Arm& arm() const { return arm_; }
  const gtsam::Pose3& base_T_arm() const { return base_T_arm_; }

  /// GPMP2's px: px[0] the base's Pose3, px[k] arm link k's world pose.
  std::vector<gtsam::Pose3> linkPoses(const Pose& p) const {
    const std::vector<Eigen::Isometry3d> links = model().linkPoses(toConfiguration(p));
    return toPose3(links);
  }

  /// The chain (no spheres, end effector at the origin of the last arm link).
  const std::shared_ptr<const RobotModel>& robotModel() const {
    if (!model_) throw std::logic_error("Pose2MobileArm: default-constructed robot has no arm");
    return model_;
  }
  const RobotModel& model() const { return *robotModel(); }

 private:
  static std::vector<gtsam::Pose3> toPose3(const std::vector<Eigen::Isometry3d>& links) {
    std::vector<gtsam::Pose3> out;
    for (size_t i = 2; i < links.size(); ++i) out.emplace_back(links[i].matrix());
    return out;
  }

  Arm arm_;
  gtsam::Pose3 base_T_arm_;
  std::shared_ptr<const RobotModel> model_;
};

}  // namespace clamp
