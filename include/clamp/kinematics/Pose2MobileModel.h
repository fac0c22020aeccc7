/**
 * @file  Pose2MobileModel.h
 * @brief GPMP2's `Pose2MobileBaseModel` and `Pose2MobileArmModel`: a Pose2MobileBase or
 *        Pose2MobileArm with body spheres, the robot type of GPMP2's mobile factors and planners.
 *        Each owns one clamp::RobotModel (the chain of its fk_model() with the spheres), shared
 *        by every factor made from it, so the model may go out of scope before the graph.
 *
 * Sphere link ids are GPMP2's: 0 is the base, k ≥ 1 arm link k; the chain link is id + 2 (the
 * base's x, y and θ joints come first). `sphere_link_id(i)` answers in GPMP2's numbering.
 *
 * GPMP2's class is `RobotModel<FK>`; clamp's RobotModel is a plain class, so the template here
 * has its own name and the two GPMP2 names are aliases of it. Jacobians are in the graph's
 * tangent space of the pose (p ⊕ δ, as GPMP2's), ∂c/∂δ = (∂c/∂q)·M(θ) (MobileBase.h).
 */
#pragma once

#include <clamp/kinematics/MobileBase.h>
#include <clamp/kinematics/Pose2MobileArm.h>
#include <clamp/kinematics/Pose2MobileBase.h>

#include <gtsam/geometry/Point3.h>

#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace clamp {

template <class FK>
class Pose2MobileModelT {
 public:
  using FKModel = FK;
  using Pose = typename FK::Pose;
  using Velocity = gtsam::Vector;

  Pose2MobileModelT() = default;

  /// Throws std::invalid_argument if a sphere names a link the robot does not have.
  Pose2MobileModelT(const FK& fk_model, const BodySphereVector& spheres)
      : fk_(fk_model), gpmp2_links_(spheres.size()) {
    const RobotModel& chain = fk_model.model();
    BodySphereVector on_chain = spheres;
    for (size_t i = 0; i < spheres.size(); ++i) {
      if (spheres[i].link >= fk_model.nr_links()) {
        std::ostringstream msg;
        msg << "Pose2MobileModel: sphere " << i << " is on link " << spheres[i].link
            << ", but the robot has links 0 (the base) to " << fk_model.nr_links() - 1;
        throw std::invalid_argument(msg.str());
      }
      gpmp2_links_[i] = spheres[i].link;
      on_chain[i].link = spheres[i].link + 2;
    }
    model_ = std::make_shared<const RobotModel>(chain.base(), chain.joints(), std::move(on_chain),
                                                chain.endEffectorLink(), Eigen::Vector3d::Zero(),
                                                3);
  }

  const FK& fk_model() const { return fk_; }
  size_t dof() const { return model().dof(); }
  size_t nr_body_spheres() const { return model().nrSpheres(); }
  /// GPMP2's link id (0 = the base).
  size_t sphere_link_id(size_t i) const { return gpmp2_links_.at(i); }
  double sphere_radius(size_t i) const { return model().spheres().at(i).radius; }
  const gtsam::Point3& sphere_center_wrt_link(size_t i) const {
    return model().spheres().at(i).center;
  }

  /// World centres of the spheres at `p`.
  void sphereCenters(const Pose& p, std::vector<gtsam::Point3>& centers) const {
    fill(model().sphereCenters(toConfiguration(p)), centers);
  }
  /// The same, and J[s] = ∂c_s/∂δ (3 × dof) in the pose's tangent space.
  void sphereCenters(const Pose& p, std::vector<gtsam::Point3>& centers,
                     std::vector<gtsam::Matrix>& J) const {
    const gtsam::Vector q = toConfiguration(p);
    fill(model().sphereCenters(q, &J), centers);
    const gtsam::Matrix M = tangentJacobian(q(2), dof() - 3);
    for (gtsam::Matrix& j : J) j = j * M;
  }
  gtsam::Point3 sphereCenter(size_t sph_idx, const Pose& p) const {
    return model().sphereCenters(toConfiguration(p)).col(static_cast<Eigen::Index>(checked(sph_idx)));
  }
  gtsam::Point3 sphereCenter(size_t sph_idx, const Pose& p, gtsam::Matrix& J) const {
    std::vector<gtsam::Point3> centers;
    std::vector<gtsam::Matrix> all;
    sphereCenters(p, centers, all);
    J = all[checked(sph_idx)];
    return centers[sph_idx];
  }
  /// 3 × nr_body_spheres (GPMP2's MATLAB helper).
  gtsam::Matrix sphereCentersMat(const Pose& p) const {
    return model().sphereCenters(toConfiguration(p));
  }

  /// The chain with its spheres (chain link numbers), for clamp's mobile factors.
  const std::shared_ptr<const RobotModel>& robotModel() const {
    if (!model_) throw std::logic_error("Pose2MobileModel: default-constructed model has no robot");
    return model_;
  }
  const RobotModel& model() const { return *robotModel(); }

 private:
  static void fill(const gtsam::Matrix& c, std::vector<gtsam::Point3>& centers) {
    centers.clear();
    for (Eigen::Index s = 0; s < c.cols(); ++s) centers.emplace_back(c.col(s));
  }
  size_t checked(size_t i) const {
    if (i >= nr_body_spheres())
      throw std::out_of_range("Pose2MobileModel: sphere index out of range");
    return i;
  }

  FK fk_;
  std::vector<size_t> gpmp2_links_;
  std::shared_ptr<const RobotModel> model_;
};

using Pose2MobileBaseModel = Pose2MobileModelT<Pose2MobileBase>;
using Pose2MobileArmModel = Pose2MobileModelT<Pose2MobileArm>;

}  // namespace clamp
