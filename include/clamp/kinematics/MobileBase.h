/**
 * @file  MobileBase.h
 * @brief How a mobile robot is a RobotModel: a chain whose first three joints are a planar base
 *        (prismatic x, prismatic y, revolute z), so its configuration vector is
 *        q = (x, y, θ, arm…), and the factor graph's Pose2Vector maps to and from that q.
 *
 * A factor computes what it needs from q with RobotModel, whose Jacobians are ∂/∂q. The graph
 * perturbs a Pose2Vector in its tangent space, p ⊕ δ = p·Pose2(δ0, δ1, δ2) for the base, so the
 * base's world position moves by R(θ)(δ0, δ1) and its heading by δ2:
 *   ∂q/∂δ = M(θ) = blockdiag(R(θ), 1, I_n),
 * and a factor's Jacobian in the graph's tangent is (∂e/∂q)·M(θ).
 */
#pragma once

#include <clamp/geometry/Pose2Vector.h>
#include <clamp/kinematics/RobotModel.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace clamp {

/// The Pose2Vector of a configuration q = (x, y, θ, arm…) (at least 3 entries).
inline Pose2Vector fromConfiguration(const gtsam::Vector& q) {
  if (q.size() < 3) {
    std::ostringstream msg;
    msg << "fromConfiguration: a mobile robot's configuration has at least 3 entries (x, y, "
           "theta), got "
        << q.size();
    throw std::invalid_argument(msg.str());
  }
  return Pose2Vector(gtsam::Pose2(q(0), q(1), q(2)), q.tail(q.size() - 3));
}

/// q = (x, y, θ, arm…) of a Pose2Vector, θ as Pose2::theta() (in (−π, π]).
inline gtsam::Vector toConfiguration(const Pose2Vector& p) {
  gtsam::Vector q(static_cast<Eigen::Index>(p.dim()));
  q << p.pose().x(), p.pose().y(), p.pose().theta(), p.configuration();
  return q;
}

/// q = (x, y, θ) of a bare base.
inline gtsam::Vector toConfiguration(const gtsam::Pose2& p) {
  return gtsam::Vector3(p.x(), p.y(), p.theta());
}

/// M(θ) = ∂q/∂δ = blockdiag(R(θ), 1, I_n), (3 + n) × (3 + n).
inline gtsam::Matrix tangentJacobian(double theta, size_t n) {
  const auto d = static_cast<Eigen::Index>(3 + n);
  gtsam::Matrix M = gtsam::Matrix::Identity(d, d);
  const double c = std::cos(theta), s = std::sin(theta);
  M(0, 0) = c;
  M(0, 1) = -s;
  M(1, 0) = s;
  M(1, 1) = c;
  return M;
}

/// Throws std::invalid_argument, saying which joint is wrong and why, unless the robot's first
/// three joints are the planar base: prismatic along x, prismatic along y, revolute about z,
/// each with identity origin and post transforms and zero offset. Only then is q's head the
/// Pose2 (x, y, θ) and M(θ) the right change of coordinates.
inline void checkPlanarBase(const RobotModel& robot) {
  constexpr double tol = 1e-9;
  if (robot.dof() < 3) {
    std::ostringstream msg;
    msg << "checkPlanarBase: a mobile robot needs at least 3 joints (x, y, theta of the base), "
           "the robot has "
        << robot.dof();
    throw std::invalid_argument(msg.str());
  }
  const char* names[3] = {"prismatic along x", "prismatic along y", "revolute about z"};
  const JointSpec::Type types[3] = {JointSpec::Type::Prismatic, JointSpec::Type::Prismatic,
                                    JointSpec::Type::Revolute};
  const Eigen::Vector3d axes[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitZ()};
  for (size_t i = 0; i < 3; ++i) {
    const JointSpec& j = robot.joints()[i];
    std::string problem;
    if (j.type != types[i]) problem = "has the wrong type";
    else if ((j.axis - axes[i]).norm() > tol) problem = "has the wrong axis";
    else if (!j.origin.matrix().isIdentity(tol)) problem = "has a non-identity origin";
    else if (!j.post.matrix().isIdentity(tol)) problem = "has a non-identity post transform";
    else if (std::abs(j.offset) > tol) problem = "has a non-zero offset";
    if (!problem.empty()) {
      std::ostringstream msg;
      msg << "checkPlanarBase: joint " << i << " " << problem << "; a mobile robot's joint " << i
          << " must be " << names[i] << " with identity origin and post and zero offset";
      throw std::invalid_argument(msg.str());
    }
  }
}

}  // namespace clamp
