// The bridge to clamp::RobotModel: Rust hands over its robot description, and the kinematics
// computed in C++ come back for cross-checks against the Rust implementation. RobotHandle holds
// the model by shared pointer so factor graphs built later can share it safely.
#pragma once

#include "clamp/cpp/bridge/exceptions.h"
#include "rust/cxx.h"

#include <clamp/kinematics/RobotModel.h>

#include <memory>

namespace clamp {
namespace bridge {

struct RobotData;
struct KinematicsOutput;

class RobotHandle {
 public:
  explicit RobotHandle(std::shared_ptr<const RobotModel> model) : model_(std::move(model)) {}
  const std::shared_ptr<const RobotModel>& model() const { return model_; }

 private:
  std::shared_ptr<const RobotModel> model_;
};

std::unique_ptr<RobotHandle> new_robot(const RobotData& data);

/// Every link pose, 16 values (4 × 4 homogeneous, column-major) per link.
rust::Vec<double> link_poses(const RobotHandle& robot, rust::Slice<const double> q);

/// Sphere centres (3 per sphere) and ∂c_s/∂q (3 × dof per sphere, column-major) in jacobian_q.
KinematicsOutput sphere_centers(const RobotHandle& robot, rust::Slice<const double> q);

/// p(q) (k values) and J_p (k × dof, column-major) in jacobian_q.
KinematicsOutput end_effector_position(const RobotHandle& robot, rust::Slice<const double> q);

/// C(θ) (2k values), ∂C/∂q and ∂C/∂q̇ (2k × dof each, column-major).
KinematicsOutput workspace_state(const RobotHandle& robot, rust::Slice<const double> q,
                                 rust::Slice<const double> qd);

/// The tool pose: R (9, column-major) then p (3) in values; the world Jacobians [Ω; J_p]
/// (6 × dof, column-major) in jacobian_q.
KinematicsOutput tool_pose(const RobotHandle& robot, rust::Slice<const double> q);

}  // namespace bridge
}  // namespace clamp
