/**
 * @file  ArmModel.h
 * @brief GPMP2's `ArmModel`: an Arm (DH rows) with body spheres, the robot type of GPMP2's *Arm
 *        factors and planners. It owns one clamp::RobotModel, shared by every factor made from
 *        it, so an ArmModel may go out of scope before the graph that uses it.
 *
 * GPMP2's ArmModel is `RobotModel<Arm>`; clamp has its own, non-template class named RobotModel
 * (kinematics/RobotModel.h), so there is no template of that name here: ArmModel and
 * PointRobotModel are plain classes with the members GPMP2 code calls (`fk_model()`, `dof()`,
 * `nr_body_spheres()`, `sphere_link_id(i)`, `sphere_radius(i)`, `sphere_center_wrt_link(i)`,
 * `sphereCenters`, `sphereCenter`, `sphereCentersMat`). The Jacobian outputs are reference
 * overloads instead of boost::optional, which GPMP2 call sites (`sphereCenters(q, c, J)`) compile
 * against unchanged.
 */
#pragma once

#include <clamp/kinematics/Arm.h>

#include <gtsam/geometry/Point3.h>

#include <memory>
#include <stdexcept>
#include <vector>

namespace clamp {

class ArmModel {
 public:
  using FKModel = Arm;
  using Pose = gtsam::Vector;
  using Velocity = gtsam::Vector;

  ArmModel() = default;

  /// Throws std::invalid_argument if a sphere names a link the arm does not have.
  ArmModel(const Arm& arm, const BodySphereVector& spheres)
      : arm_(arm),
        model_(std::make_shared<const RobotModel>(arm.model().base(), arm.model().joints(),
                                                  spheres, arm.model().endEffectorLink(),
                                                  Eigen::Vector3d::Zero(), 3)) {}

  const Arm& fk_model() const { return arm_; }
  size_t dof() const { return model().dof(); }
  size_t nr_body_spheres() const { return model().nrSpheres(); }
  size_t sphere_link_id(size_t i) const { return model().spheres().at(i).link; }
  double sphere_radius(size_t i) const { return model().spheres().at(i).radius; }
  const gtsam::Point3& sphere_center_wrt_link(size_t i) const {
    return model().spheres().at(i).center;
  }

  /// World centres of the spheres at `jp`.
  void sphereCenters(const Pose& jp, std::vector<gtsam::Point3>& centers) const {
    const gtsam::Matrix c = model().sphereCenters(jp);
    centers.clear();
    for (Eigen::Index s = 0; s < c.cols(); ++s) centers.emplace_back(c.col(s));
  }
  /// The same, and J[s] = ∂c_s/∂q (3 × dof).
  void sphereCenters(const Pose& jp, std::vector<gtsam::Point3>& centers,
                     std::vector<gtsam::Matrix>& J) const {
    const gtsam::Matrix c = model().sphereCenters(jp, &J);
    centers.clear();
    for (Eigen::Index s = 0; s < c.cols(); ++s) centers.emplace_back(c.col(s));
  }
  gtsam::Point3 sphereCenter(size_t sph_idx, const Pose& jp) const {
    return model().sphereCenters(jp).col(static_cast<Eigen::Index>(checked(sph_idx)));
  }
  gtsam::Point3 sphereCenter(size_t sph_idx, const Pose& jp, gtsam::Matrix& J) const {
    std::vector<gtsam::Matrix> all;
    const gtsam::Matrix c = model().sphereCenters(jp, &all);
    J = all[checked(sph_idx)];
    return c.col(static_cast<Eigen::Index>(sph_idx));
  }
  /// 3 × nr_body_spheres (GPMP2's MATLAB helper).
  gtsam::Matrix sphereCentersMat(const Pose& jp) const { return model().sphereCenters(jp); }

  /// clamp's model of the arm and its spheres (end effector at the origin of the last link),
  /// for clamp's own factors.
  const std::shared_ptr<const RobotModel>& robotModel() const {
    if (!model_) throw std::logic_error("ArmModel: default-constructed model has no arm");
    return model_;
  }
  const RobotModel& model() const { return *robotModel(); }

 private:
  size_t checked(size_t i) const {
    if (i >= nr_body_spheres()) throw std::out_of_range("ArmModel: sphere index out of range");
    return i;
  }

  Arm arm_;
  std::shared_ptr<const RobotModel> model_;
};

}  // namespace clamp
