/**
 * @file  PointRobot.h
 * @brief GPMP2's `PointRobot`: a robot that is a point moving in x, y (and z for 3 dofs), one
 *        link frame at (q1, q2[, q3]) with the world's orientation. A thin front to a
 *        clamp::RobotModel of prismatic joints along x, y (, z).
 */
#pragma once

#include <clamp/kinematics/RobotModel.h>

#include <gtsam/geometry/Pose3.h>

#include <memory>
#include <stdexcept>
#include <vector>

namespace clamp {

class PointRobot {
 public:
  using Pose = gtsam::Vector;
  using Velocity = gtsam::Vector;

  PointRobot() = default;

  /// `dof` is 2 or 3 and `nr_links` 1 (GPMP2 has no other point robot); throws otherwise.
  PointRobot(size_t dof, size_t nr_links) : dof_(dof) {
    if (dof != 2 && dof != 3) throw std::invalid_argument("PointRobot: dof must be 2 or 3");
    if (nr_links != 1) throw std::invalid_argument("PointRobot: nr_links must be 1");
  }

  size_t dof() const { return dof_; }
  size_t nr_links() const { return 1; }

  /// clamp's model: prismatic joints along x, y (, z); `spheres` attach to the point (GPMP2's
  /// link 0), which is clamp's last link.
  RobotModel model(BodySphereVector spheres = {}) const {
    if (dof_ == 0) throw std::logic_error("PointRobot: default-constructed robot has no dof");
    std::vector<JointSpec> joints(dof_);
    for (size_t i = 0; i < dof_; ++i) {
      joints[i].type = JointSpec::Type::Prismatic;
      joints[i].axis = Eigen::Vector3d::Unit(static_cast<Eigen::Index>(i));
    }
    for (BodySphere& s : spheres) {
      if (s.link != 0) throw std::invalid_argument("PointRobot: a sphere's link must be 0");
      s.link = dof_ - 1;
    }
    return RobotModel(Eigen::Isometry3d::Identity(), std::move(joints), std::move(spheres),
                      dof_ - 1, Eigen::Vector3d::Zero(), 3);
  }

  /// GPMP2's MATLAB helper: the position of the point, 3 × 1.
  gtsam::Matrix forwardKinematicsPosition(const Pose& jp) const {
    return model().endEffectorPosition(jp);
  }

 private:
  size_t dof_ = 0;
};

}  // namespace clamp
