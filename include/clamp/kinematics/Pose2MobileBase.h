/**
 * @file  Pose2MobileBase.h
 * @brief GPMP2's `Pose2MobileBase`: a planar (SE(2)) mobile base without a body, dof 3, one link
 *        (the base). Here it is the sphere-free clamp::RobotModel of the planar base of
 *        MobileBase.h (prismatic x, prismatic y, revolute z); Pose2MobileBaseModel.h adds the
 *        spheres.
 *
 * GPMP2's `forwardKinematics` with boost::optional outputs is not provided (GPMP2 leaves its
 * velocity branch unimplemented too); `linkPoses` gives the link pose, and the model's
 * RobotModel (`robotModel()`) the Jacobians in q = (x, y, θ).
 */
#pragma once

#include <clamp/kinematics/MobileBase.h>
#include <clamp/kinematics/RobotModel.h>

#include <gtsam/geometry/Pose2.h>
#include <gtsam/geometry/Pose3.h>

#include <memory>
#include <stdexcept>
#include <vector>

namespace clamp {

/// The three joints that make a chain's head a planar base, as checkPlanarBase wants them:
/// prismatic along x, prismatic along y, revolute about z, identity origins and posts, no offset.
inline std::vector<JointSpec> planarBaseJoints() {
  std::vector<JointSpec> joints(3);
  joints[0].type = JointSpec::Type::Prismatic;
  joints[0].axis = Eigen::Vector3d::UnitX();
  joints[1].type = JointSpec::Type::Prismatic;
  joints[1].axis = Eigen::Vector3d::UnitY();
  joints[2].type = JointSpec::Type::Revolute;
  joints[2].axis = Eigen::Vector3d::UnitZ();
  return joints;
}

class Pose2MobileBase {
 public:
  using Pose = gtsam::Pose2;
  using Velocity = gtsam::Vector;

  Pose2MobileBase()
      : model_(std::make_shared<const RobotModel>(Eigen::Isometry3d::Identity(),
                                                  planarBaseJoints(), std::vector<BodySphere>{},
                                                  2, Eigen::Vector3d::Zero(), 3)) {}

  size_t dof() const { return 3; }
  /// GPMP2: one link, the base (its link 0, chain link 2 here).
  size_t nr_links() const { return 1; }

  /// GPMP2's px: the base's Pose3 (z = 0, yaw θ).
  std::vector<gtsam::Pose3> linkPoses(const Pose& p) const {
    return {gtsam::Pose3(model_->linkPoses(toConfiguration(p))[2].matrix())};
  }

  /// The chain (no spheres, end effector at the base's origin).
  const std::shared_ptr<const RobotModel>& robotModel() const { return model_; }
  const RobotModel& model() const { return *model_; }

 private:
  std::shared_ptr<const RobotModel> model_;
};

}  // namespace clamp
