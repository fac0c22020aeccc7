/**
 * @file  VehicleDynamics.h
 * @brief GPMP2's non-holonomic constraint of a planar vehicle: it moves along its heading, so its
 *        sideways velocity should be zero. The two forms differ in how the velocity is given.
 *
 * With the Lie-group state (Pose2 pose, body-frame twist (vx, vy, ω)) the sideways velocity is
 * simply vy, independent of the pose. With a vector state (x, y, θ) and world-frame rates
 * (ẋ, ẏ, θ̇) it is the world velocity rotated into the body: ẏ cos θ − ẋ sin θ.
 */
#pragma once

#include <gtsam/base/Matrix.h>
#include <gtsam/base/Vector.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace clamp {

/// Sideways velocity vy of the body twist v = (vx, vy, ω, …): ∂/∂v = e₁ᵀ, ∂/∂pose = 0.
inline double vehicleSidewaysVelocityPose2(const gtsam::Vector& v) { return v(1); }

/// Sideways velocity ẏ cos θ − ẋ sin θ of the world rates (ẋ, ẏ, θ̇) at heading θ = conf(2); with
/// Hc, Hv its 1 × 3 Jacobians in (x, y, θ) and (ẋ, ẏ, θ̇).
inline double vehicleSidewaysVelocityVector3(const gtsam::Vector3& conf, const gtsam::Vector3& v,
                                             gtsam::Matrix13* Hc = nullptr,
                                             gtsam::Matrix13* Hv = nullptr) {
  const double c = std::cos(conf(2)), s = std::sin(conf(2));
  if (Hc) *Hc << 0.0, 0.0, -(v(1) * s + v(0) * c);
  if (Hv) *Hv << -s, c, 0.0;
  return v(1) * c - v(0) * s;
}

/// Throws std::invalid_argument unless `size` is at least 3 (x, y, θ of the base) and, when
/// `expected` is non-zero, equals it.
inline void checkVehicleSize(Eigen::Index size, size_t expected, const char* factor,
                             const char* what) {
  if (size < 3 || (expected != 0 && static_cast<size_t>(size) != expected)) {
    std::ostringstream msg;
    msg << factor << ": " << what << " has " << size << " entries, expected ";
    if (expected != 0) msg << expected;
    else msg << "at least 3";
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace clamp
