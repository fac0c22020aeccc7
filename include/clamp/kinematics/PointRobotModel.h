/**
 * @file  PointRobotModel.h
 * @brief GPMP2's `PointRobotModel`: a PointRobot with body spheres (GPMP2's link 0 is the
 *        point). Plain class with ArmModel's members (see ArmModel.h for why it is no template).
 */
#pragma once

#include <clamp/kinematics/PointRobot.h>

#include <gtsam/geometry/Point3.h>

#include <memory>
#include <stdexcept>
#include <vector>

namespace clamp {

class PointRobotModel {
 public:
  using FKModel = PointRobot;
  using Pose = gtsam::Vector;
  using Velocity = gtsam::Vector;

  PointRobotModel() = default;
  PointRobotModel(const PointRobot& robot, const BodySphereVector& spheres)
      : robot_(robot), spheres_(spheres),
        model_(std::make_shared<const RobotModel>(robot.model(spheres))) {}

  const PointRobot& fk_model() const { return robot_; }
  size_t dof() const { return robot_.dof(); }
  size_t nr_body_spheres() const { return spheres_.size(); }
  /// GPMP2's link id (always 0).
  size_t sphere_link_id(size_t i) const { return spheres_.at(i).link; }
  double sphere_radius(size_t i) const { return spheres_.at(i).radius; }
  const gtsam::Point3& sphere_center_wrt_link(size_t i) const { return spheres_.at(i).center; }

  gtsam::Matrix sphereCentersMat(const Pose& jp) const { return model().sphereCenters(jp); }
  void sphereCenters(const Pose& jp, std::vector<gtsam::Point3>& centers) const {
    const gtsam::Matrix c = model().sphereCenters(jp);
    centers.clear();
    for (Eigen::Index s = 0; s < c.cols(); ++s) centers.emplace_back(c.col(s));
  }
  void sphereCenters(const Pose& jp, std::vector<gtsam::Point3>& centers,
                     std::vector<gtsam::Matrix>& J) const {
    const gtsam::Matrix c = model().sphereCenters(jp, &J);
    centers.clear();
    for (Eigen::Index s = 0; s < c.cols(); ++s) centers.emplace_back(c.col(s));
  }

  /// clamp's model, for clamp's own factors (ObstacleSDFFactor, …).
  const std::shared_ptr<const RobotModel>& robotModel() const {
    if (!model_) throw std::logic_error("PointRobotModel: default-constructed model");
    return model_;
  }
  const RobotModel& model() const { return *robotModel(); }

 private:
  PointRobot robot_;
  BodySphereVector spheres_;
  std::shared_ptr<const RobotModel> model_;
};

}  // namespace clamp
