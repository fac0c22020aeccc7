#include <clamp/kinematics/RobotModel.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace clamp {

using gtsam::Matrix;
using gtsam::Vector;

namespace {
bool finite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

[[noreturn]] void fail(const std::string& field, const std::string& reason) {
  throw std::invalid_argument("RobotModel: " + field + ": " + reason);
}
}  // namespace

RobotModel::RobotModel(const Eigen::Isometry3d& base, std::vector<JointSpec> joints,
                       std::vector<BodySphere> spheres, size_t ee_link,
                       const Eigen::Vector3d& ee_point, size_t workspace_dim,
                       const Eigen::Quaterniond& ee_orientation)
    : base_(base),
      joints_(std::move(joints)),
      spheres_(std::move(spheres)),
      ee_link_(ee_link),
      ee_point_(ee_point),
      workspace_dim_(workspace_dim) {
  const double qnorm = ee_orientation.norm();
  if (!(qnorm > 1e-12) || !std::isfinite(qnorm))
    fail("end effector", "orientation is not a rotation quaternion");
  ee_rotation_ = ee_orientation.normalized().toRotationMatrix();
  const size_t n = joints_.size();
  if (n == 0) fail("joints", "a robot needs at least one joint");
  if (workspace_dim != 2 && workspace_dim != 3) fail("workspace_dim", "must be 2 or 3");
  if (!finite(base_)) fail("base", "non-finite pose");
  for (size_t i = 0; i < n; ++i) {
    JointSpec& j = joints_[i];
    const std::string field = "joint " + std::to_string(i);
    if (!finite(j.origin) || !finite(j.post) || !std::isfinite(j.offset))
      fail(field, "non-finite origin, offset or post transform");
    const double norm = j.axis.norm();
    if (!(norm > 1e-12) || !std::isfinite(norm)) fail(field, "axis has no direction");
    j.axis /= norm;
  }
  for (size_t s = 0; s < spheres_.size(); ++s) {
    const BodySphere& b = spheres_[s];
    const std::string field = "sphere " + std::to_string(s);
    if (b.link >= n) fail(field, "link out of range");
    if (!(b.radius >= 0.0) || !std::isfinite(b.radius)) fail(field, "radius must be finite, >= 0");
    if (!b.center.allFinite()) fail(field, "non-finite centre");
  }
  if (ee_link_ >= n) fail("end effector", "link out of range");
  if (!ee_point_.allFinite()) fail("end effector", "non-finite point");
}

RobotModel RobotModel::fromDH(const Vector& a, const Vector& alpha, const Vector& d,
                              const Vector& theta_offset, const Eigen::Isometry3d& base,
                              std::vector<BodySphere> spheres, size_t workspace_dim) {
  const Eigen::Index n = a.size();
  if (alpha.size() != n || d.size() != n || theta_offset.size() != n)
    fail("DH", "a, alpha, d and theta_offset must have one entry per joint");
  std::vector<JointSpec> joints(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    JointSpec& j = joints[static_cast<size_t>(i)];
    j.offset = theta_offset(i);
    j.post = Eigen::Translation3d(0, 0, d(i)) * Eigen::Translation3d(a(i), 0, 0) *
             Eigen::AngleAxisd(alpha(i), Eigen::Vector3d::UnitX());
  }
  return RobotModel(base, std::move(joints), std::move(spheres), static_cast<size_t>(n - 1),
                    Eigen::Vector3d::Zero(), workspace_dim);
}

void RobotModel::checkDof(const Vector& v, const char* what) const {
  if (static_cast<size_t>(v.size()) != dof()) {
    std::ostringstream msg;
    msg << "RobotModel: " << what << " has " << v.size() << " values, the robot has " << dof()
        << " joints";
    throw std::invalid_argument(msg.str());
  }
}

RobotModel::Frames RobotModel::frames(const Vector& q) const {
  checkDof(q, "configuration");
  Frames f;
  f.links.reserve(dof());
  f.axes.reserve(dof());
  f.origins.reserve(dof());
  Eigen::Isometry3d parent = base_;
  for (size_t i = 0; i < dof(); ++i) {
    const JointSpec& j = joints_[i];
    const Eigen::Isometry3d joint_frame = parent * j.origin;
    const double value = q(static_cast<Eigen::Index>(i)) + j.offset;
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (j.type == JointSpec::Type::Revolute) {
      motion.linear() = Eigen::AngleAxisd(value, j.axis).toRotationMatrix();
    } else {
      motion.translation() = value * j.axis;
    }
    f.axes.push_back(joint_frame.linear() * j.axis);
    f.origins.push_back(joint_frame.translation());
    parent = joint_frame * motion * j.post;
    f.links.push_back(parent);
  }
  return f;
}

std::vector<Eigen::Isometry3d> RobotModel::linkPoses(const Vector& q) const {
  return frames(q).links;
}

Matrix RobotModel::pointJacobian(const Frames& f, size_t link, const Eigen::Vector3d& x) const {
  Matrix J = Matrix::Zero(3, static_cast<Eigen::Index>(dof()));
  for (size_t i = 0; i <= link; ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    if (joints_[i].type == JointSpec::Type::Revolute)
      J.col(col) = f.axes[i].cross(x - f.origins[i]);
    else
      J.col(col) = f.axes[i];
  }
  return J;
}

Matrix RobotModel::sphereCenters(const Vector& q, std::vector<Matrix>* J) const {
  const Frames f = frames(q);
  Matrix centers(3, static_cast<Eigen::Index>(spheres_.size()));
  if (J) J->clear();
  for (size_t s = 0; s < spheres_.size(); ++s) {
    const Eigen::Vector3d c = f.links[spheres_[s].link] * spheres_[s].center;
    centers.col(static_cast<Eigen::Index>(s)) = c;
    if (J) J->push_back(pointJacobian(f, spheres_[s].link, c));
  }
  return centers;
}

Vector RobotModel::endEffectorPosition(const Vector& q, Matrix* J) const {
  const Frames f = frames(q);
  const Eigen::Vector3d p = f.links[ee_link_] * ee_point_;
  const auto k = static_cast<Eigen::Index>(workspace_dim_);
  if (J) *J = pointJacobian(f, ee_link_, p).topRows(k);
  return p.head(k);
}

gtsam::Pose3 RobotModel::toolPose(const Vector& q, Matrix* J) const {
  const Frames f = frames(q);
  const Eigen::Matrix3d R = f.links[ee_link_].linear() * ee_rotation_;
  const Eigen::Vector3d p = f.links[ee_link_] * ee_point_;
  if (J) {
    const auto n = static_cast<Eigen::Index>(dof());
    const Matrix Jp = pointJacobian(f, ee_link_, p);
    Matrix omega = Matrix::Zero(3, n);
    for (size_t i = 0; i <= ee_link_; ++i)
      if (joints_[i].type == JointSpec::Type::Revolute)
        omega.col(static_cast<Eigen::Index>(i)) = f.axes[i];
    *J = Matrix(6, n);
    J->topRows(3) = R.transpose() * omega;
    J->bottomRows(3) = R.transpose() * Jp;
  }
  return gtsam::Pose3(gtsam::Rot3(R), gtsam::Point3(p));
}

Vector RobotModel::workspaceState(const Vector& q, const Vector& qd, Matrix* H_q,
                                  Matrix* H_qd) const {
  checkDof(qd, "velocity");
  const Frames f = frames(q);
  const Eigen::Vector3d p = f.links[ee_link_] * ee_point_;
  const Matrix J = pointJacobian(f, ee_link_, p);
  const Eigen::Vector3d pd = J * qd;
  const auto k = static_cast<Eigen::Index>(workspace_dim_);
  const auto n = static_cast<Eigen::Index>(dof());

  Vector C(2 * k);
  C << p.head(k), pd.head(k);
  if (H_q) {
    // ∂(J q̇)/∂q_i = ω_i × Σ_{j ≥ i} q̇_j J_j + (Σ_{j < i} q̇_j ω_j) × J_i.
    Matrix dpd = Matrix::Zero(3, n);
    Eigen::Vector3d earlier = Eigen::Vector3d::Zero();
    Eigen::Vector3d later = pd;  // Σ_{j ≥ 0} q̇_j J_j, shrunk as i advances
    for (Eigen::Index i = 0; i <= static_cast<Eigen::Index>(ee_link_); ++i) {
      const bool revolute = joints_[static_cast<size_t>(i)].type == JointSpec::Type::Revolute;
      const Eigen::Vector3d omega =
          revolute ? f.axes[static_cast<size_t>(i)] : Eigen::Vector3d::Zero();
      const Eigen::Vector3d Ji = J.col(i);
      dpd.col(i) = omega.cross(later) + earlier.cross(Ji);
      later -= qd(i) * Ji;
      earlier += qd(i) * omega;
    }
    *H_q = Matrix::Zero(2 * k, n);
    H_q->topRows(k) = J.topRows(k);
    H_q->bottomRows(k) = dpd.topRows(k);
  }
  if (H_qd) {
    *H_qd = Matrix::Zero(2 * k, n);
    H_qd->bottomRows(k) = J.topRows(k);
  }
  return C;
}

}  // namespace clamp
