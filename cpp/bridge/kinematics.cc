#include "clamp/cpp/bridge/kinematics.h"
#include "clamp/src/ffi/kinematics.rs.h"

namespace clamp {
namespace bridge {

namespace {
Eigen::Isometry3d toIsometry(const std::array<double, 16>& m) {
  Eigen::Isometry3d t;
  t.matrix() = Eigen::Map<const Eigen::Matrix4d>(m.data());
  return t;
}

gtsam::Vector toVector(rust::Slice<const double> v) {
  return Eigen::Map<const gtsam::Vector>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void append(const gtsam::Matrix& m, rust::Vec<double>& out) {
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) out.push_back(m(r, c));
}
}  // namespace

std::unique_ptr<RobotHandle> new_robot(const RobotData& data) {
  std::vector<JointSpec> joints;
  for (const JointData& j : data.joints) {
    JointSpec spec;
    spec.type = j.prismatic ? JointSpec::Type::Prismatic : JointSpec::Type::Revolute;
    spec.origin = toIsometry(j.origin);
    spec.axis = Eigen::Vector3d(j.axis[0], j.axis[1], j.axis[2]);
    spec.offset = j.offset;
    spec.post = toIsometry(j.post);
    joints.push_back(spec);
  }
  std::vector<BodySphere> spheres;
  for (const SphereData& s : data.spheres) {
    spheres.push_back({s.link, Eigen::Vector3d(s.center[0], s.center[1], s.center[2]), s.radius});
  }
  auto model = std::make_shared<const RobotModel>(
      toIsometry(data.base), std::move(joints), std::move(spheres), data.ee_link,
      Eigen::Vector3d(data.ee_point[0], data.ee_point[1], data.ee_point[2]), data.workspace_dim,
      Eigen::Quaterniond(data.ee_orientation[0], data.ee_orientation[1], data.ee_orientation[2],
                         data.ee_orientation[3]));
  return std::make_unique<RobotHandle>(std::move(model));
}

rust::Vec<double> link_poses(const RobotHandle& robot, rust::Slice<const double> q) {
  rust::Vec<double> out;
  for (const Eigen::Isometry3d& t : robot.model()->linkPoses(toVector(q))) append(t.matrix(), out);
  return out;
}

KinematicsOutput sphere_centers(const RobotHandle& robot, rust::Slice<const double> q) {
  std::vector<gtsam::Matrix> J;
  const gtsam::Matrix c = robot.model()->sphereCenters(toVector(q), &J);
  KinematicsOutput out;
  append(c, out.values);
  for (const gtsam::Matrix& Js : J) append(Js, out.jacobian_q);
  return out;
}

KinematicsOutput end_effector_position(const RobotHandle& robot, rust::Slice<const double> q) {
  gtsam::Matrix J;
  const gtsam::Vector p = robot.model()->endEffectorPosition(toVector(q), &J);
  KinematicsOutput out;
  append(p, out.values);
  append(J, out.jacobian_q);
  return out;
}

KinematicsOutput workspace_state(const RobotHandle& robot, rust::Slice<const double> q,
                                 rust::Slice<const double> qd) {
  gtsam::Matrix H_q, H_qd;
  const gtsam::Vector C = robot.model()->workspaceState(toVector(q), toVector(qd), &H_q, &H_qd);
  KinematicsOutput out;
  append(C, out.values);
  append(H_q, out.jacobian_q);
  append(H_qd, out.jacobian_qd);
  return out;
}

KinematicsOutput tool_pose(const RobotHandle& robot, rust::Slice<const double> q) {
  gtsam::Matrix J;
  const gtsam::Pose3 T = robot.model()->toolPose(toVector(q), &J);
  const gtsam::Matrix3 R = T.rotation().matrix();
  KinematicsOutput out;
  append(R, out.values);
  append(T.translation(), out.values);
  // Back to world Jacobians [Ω; J_p], the form Rust's RobotModel::tool_pose returns.
  gtsam::Matrix world(6, J.cols());
  world.topRows(3) = R * J.topRows(3);
  world.bottomRows(3) = R * J.bottomRows(3);
  append(world, out.jacobian_q);
  return out;
}

}  // namespace bridge
}  // namespace clamp
