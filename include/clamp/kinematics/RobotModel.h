/**
 * @file  RobotModel.h
 * @brief A serial chain of revolute and prismatic joints with body spheres and one end-effector
 *        point: forward kinematics with analytic Jacobians, including the workspace state
 *        C(θ) = [p(q); J_p(q) q̇] that CLAMP's learned prior scores.
 *
 * Joint i moves link frame i: T_i = T_{i-1} · origin_i · Motion_i(q_i + offset_i) · post_i,
 * T_{-1} = base, Motion a rotation about / translation along the unit axis_i of the joint frame.
 * A GPMP2 DH row (a, α, d, θ) is origin = I, axis = z, offset = θ, post = Tz(d)·Tx(a)·Rx(α)
 * (fromDH); a point robot is prismatic joints along x, y (, z).
 *
 * Jacobians: with world axis z_i through o_i, column i of a point x's Jacobian (x on link L) is
 * z_i × (x − o_i) (revolute) or z_i (prismatic) for i ≤ L, else 0. With ω_i = z_i for revolute
 * and 0 for prismatic joints, ∂(J q̇)/∂q_i = ω_i × Σ_{j ≥ i} q̇_j J_j + (Σ_{j < i} q̇_j ω_j) × J_i.
 */
#pragma once

#include <gtsam/base/Matrix.h>
#include <gtsam/geometry/Pose3.h>

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace clamp {

struct JointSpec {
  enum class Type { Revolute, Prismatic };
  Type type = Type::Revolute;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Eigen::Isometry3d post = Eigen::Isometry3d::Identity();
};

/// A collision sphere rigidly attached to link frame `link`.
///
/// GPMP2 names the link field `link_id`; its constructor order (link, radius, centre) is the
/// second constructor here, so `BodySphere(0, 0.15, gtsam::Point3(0, 0, 0))` reads as in GPMP2.
struct BodySphere {
  size_t link = 0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;

  BodySphere() = default;
  BodySphere(size_t link_, const Eigen::Vector3d& center_, double radius_)
      : link(link_), center(center_), radius(radius_) {}
  /// GPMP2's constructor: link id, radius, centre in the link frame.
  BodySphere(size_t link_id, double radius_, const Eigen::Vector3d& center_)
      : link(link_id), center(center_), radius(radius_) {}
};

/// GPMP2's name for a list of body spheres.
using BodySphereVector = std::vector<BodySphere>;

class RobotModel {
 public:
  /// Throws std::invalid_argument naming the bad field. `workspace_dim` is 2 (planar: p = (x, y))
  /// or 3; the end effector is the point `ee_point` of link `ee_link`, and the tool frame sits
  /// there with orientation `ee_orientation` in that link's frame (a URDF tip link's).
  RobotModel(const Eigen::Isometry3d& base, std::vector<JointSpec> joints,
             std::vector<BodySphere> spheres, size_t ee_link, const Eigen::Vector3d& ee_point,
             size_t workspace_dim,
             const Eigen::Quaterniond& ee_orientation = Eigen::Quaterniond::Identity());

  /// GPMP2's DH arm (Arm + ArmModel), end effector at the origin of the last link.
  static RobotModel fromDH(const gtsam::Vector& a, const gtsam::Vector& alpha,
                           const gtsam::Vector& d, const gtsam::Vector& theta_offset,
                           const Eigen::Isometry3d& base, std::vector<BodySphere> spheres,
                           size_t workspace_dim = 3);

  /// The same robot with its end effector at `point` of link `link` (throws if out of range).
  RobotModel withEndEffector(size_t link, const Eigen::Vector3d& point) const {
    return RobotModel(base_, joints_, spheres_, link, point, workspace_dim_);
  }

  const Eigen::Isometry3d& base() const { return base_; }
  size_t endEffectorLink() const { return ee_link_; }

  size_t dof() const { return joints_.size(); }
  size_t nrSpheres() const { return spheres_.size(); }
  size_t workspaceDim() const { return workspace_dim_; }
  const std::vector<BodySphere>& spheres() const { return spheres_; }
  const std::vector<JointSpec>& joints() const { return joints_; }

  /// T_i of every link.
  std::vector<Eigen::Isometry3d> linkPoses(const gtsam::Vector& q) const;

  /// World centres of the body spheres (3 × nrSpheres); with J, J[s] = ∂c_s/∂q (3 × dof).
  gtsam::Matrix sphereCenters(const gtsam::Vector& q,
                              std::vector<gtsam::Matrix>* J = nullptr) const;

  /// p(q), k values; with J, J_p (k × dof).
  gtsam::Vector endEffectorPosition(const gtsam::Vector& q, gtsam::Matrix* J = nullptr) const;

  /// The tool frame's world pose T(q); with J, its 6 × dof Jacobian in Pose3's own tangent
  /// [ω; v] (GTSAM's convention: T(q + dq) ≈ T(q) · Exp(J dq)), i.e. [Rᵀ Ω; Rᵀ J_p] for the world
  /// angular Jacobian Ω and the point Jacobian J_p.
  gtsam::Pose3 toolPose(const gtsam::Vector& q, gtsam::Matrix* J = nullptr) const;

  /// C(θ) = [p; J_p q̇] (2k); with H_q = ∂C/∂q, H_qd = ∂C/∂q̇ (2k × dof each).
  gtsam::Vector workspaceState(const gtsam::Vector& q, const gtsam::Vector& qd,
                               gtsam::Matrix* H_q = nullptr, gtsam::Matrix* H_qd = nullptr) const;

 private:
  struct Frames {
    std::vector<Eigen::Isometry3d> links;
    std::vector<Eigen::Vector3d> axes, origins;
  };
  Frames frames(const gtsam::Vector& q) const;
  void checkDof(const gtsam::Vector& v, const char* what) const;
  gtsam::Matrix pointJacobian(const Frames& f, size_t link, const Eigen::Vector3d& x) const;

  Eigen::Isometry3d base_;
  std::vector<JointSpec> joints_;
  std::vector<BodySphere> spheres_;
  size_t ee_link_;
  Eigen::Vector3d ee_point_;
  size_t workspace_dim_;
  Eigen::Matrix3d ee_rotation_;
};

}  // namespace clamp
