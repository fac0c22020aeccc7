/**
 * @file  Arm.h
 * @brief GPMP2's `Arm`: a serial arm given by standard DH rows (a, α, d, θ bias) and a base pose,
 *        without body spheres. It is a thin front to clamp::RobotModel::fromDH, whose forward
 *        kinematics and Jacobians it uses; ArmModel.h adds the spheres.
 *
 * Same constructor and accessors as GPMP2 (`Arm(dof, a, alpha, d, base_pose, theta_bias)`,
 * `dof()`, `a()`, `alpha()`, `d()`, `base_pose()`), with these differences:
 * - `theta_bias` is a plain vector (empty = zeros) instead of `boost::optional<const Vector&>`;
 * - the base pose is fixed at construction (no `updateBasePose`);
 * - GPMP2's `forwardKinematics(jp, jv, jpx, jvx, J…)` with boost::optional outputs is not
 *   provided; `forwardKinematicsPose`, `forwardKinematicsPosition` (GPMP2's MATLAB helpers) and
 *   clamp's RobotModel (`model()`) give the same quantities.
 */
#pragma once

#include <clamp/kinematics/RobotModel.h>

#include <gtsam/geometry/Pose3.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace clamp {

class Arm {
 public:
  using Pose = gtsam::Vector;
  using Velocity = gtsam::Vector;

  Arm() = default;

  /// `dof` joints, one DH row each; throws std::invalid_argument if a, alpha, d (or a non-empty
  /// theta_bias) do not have `dof` entries.
  Arm(size_t dof, const gtsam::Vector& a, const gtsam::Vector& alpha, const gtsam::Vector& d,
      const gtsam::Pose3& base_pose = gtsam::Pose3(),
      const gtsam::Vector& theta_bias = gtsam::Vector())
      : a_(a), alpha_(alpha), d_(d), base_pose_(base_pose),
        theta_bias_(theta_bias.size() == 0
                        ? gtsam::Vector(gtsam::Vector::Zero(static_cast<Eigen::Index>(dof)))
                        : theta_bias) {
    const auto n = static_cast<Eigen::Index>(dof);
    if (dof == 0) throw std::invalid_argument("Arm: dof must be at least 1");
    if (a_.size() != n || alpha_.size() != n || d_.size() != n || theta_bias_.size() != n)
      throw std::invalid_argument("Arm: a, alpha, d and theta_bias must have " +
                                  std::to_string(dof) + " entries (one per joint)");
    model_ = std::make_shared<const RobotModel>(RobotModel::fromDH(
        a_, alpha_, d_, theta_bias_, Eigen::Isometry3d(base_pose_.matrix()), {}, 3));
  }

  size_t dof() const { return model_ ? model_->dof() : 0; }
  /// GPMP2: one link frame per joint.
  size_t nr_links() const { return dof(); }
  const gtsam::Vector& a() const { return a_; }
  const gtsam::Vector& alpha() const { return alpha_; }
  const gtsam::Vector& d() const { return d_; }
  const gtsam::Vector& theta_bias() const { return theta_bias_; }
  const gtsam::Pose3& base_pose() const { return base_pose_; }

  /// The pose of every link frame at `jp` (frame i is after joint i's DH transform).
  std::vector<gtsam::Pose3> linkPoses(const Pose& jp) const {
    std::vector<gtsam::Pose3> out;
    for (const Eigen::Isometry3d& t : model().linkPoses(jp)) out.emplace_back(t.matrix());
    return out;
  }

  /// GPMP2's MATLAB helper: the origins of the link frames, 3 × nr_links.
  gtsam::Matrix forwardKinematicsPosition(const Pose& jp) const {
    const std::vector<Eigen::Isometry3d> poses = model().linkPoses(jp);
    gtsam::Matrix out(3, static_cast<Eigen::Index>(poses.size()));
    for (size_t i = 0; i < poses.size(); ++i)
      out.col(static_cast<Eigen::Index>(i)) = poses[i].translation();
    return out;
  }

  /// GPMP2's MATLAB helper: every link pose as (yaw, pitch, roll, x, y, z), 6 × nr_links.
  gtsam::Matrix forwardKinematicsPose(const Pose& jp) const {
    const std::vector<gtsam::Pose3> poses = linkPoses(jp);
    gtsam::Matrix out(6, static_cast<Eigen::Index>(poses.size()));
    for (size_t i = 0; i < poses.size(); ++i) {
      const gtsam::Vector3 ypr = poses[i].rotation().ypr();
      out.col(static_cast<Eigen::Index>(i)) << ypr, poses[i].translation();
    }
    return out;
  }

  /// clamp's model of this arm (no spheres; end effector at the origin of the last link).
  const std::shared_ptr<const RobotModel>& robotModel() const {
    if (!model_) throw std::logic_error("Arm: default-constructed arm has no joints");
    return model_;
  }
  const RobotModel& model() const { return *robotModel(); }

 private:
  gtsam::Vector a_, alpha_, d_;
  gtsam::Pose3 base_pose_;
  gtsam::Vector theta_bias_;
  std::shared_ptr<const RobotModel> model_;
};

}  // namespace clamp
