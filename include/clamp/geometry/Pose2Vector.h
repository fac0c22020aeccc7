/**
 * @file  Pose2Vector.h
 * @brief The configuration of a mobile robot with a planar base: SE(2) × Rⁿ, the base's Pose2
 *        and the arm's n joint angles (n may be 0), as one GTSAM Lie group of dynamic dimension
 *        3 + n (GPMP2's type of the same name and semantics).
 *
 * The group is the direct product: (p1, c1)·(p2, c2) = (p1 p2, c1 + c2), so every Jacobian is
 * block diagonal, the Pose2 block GTSAM's own and the vector block the identity (or −I for the
 * inverse). The chart is the product chart too: the pose retracts as GTSAM retracts a Pose2 (here
 * p ⊕ δ = p·Pose2(δ0, δ1, δ2)) and the configuration additively, so tangent vectors are
 * (δx, δy, δθ) in the base's body frame followed by the n joint increments.
 *
 * GTSAM's traits need a static identity; a dynamic-size group has none, so `Identity()` is the
 * element with an empty configuration and `identity(n)` the one for a given n.
 */
#pragma once

#include <gtsam/base/Lie.h>
#include <gtsam/base/Matrix.h>
#include <gtsam/base/OptionalJacobian.h>
#include <gtsam/base/Testable.h>
#include <gtsam/base/Vector.h>
#include <gtsam/geometry/Pose2.h>

#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace clamp {

/**
 * Pose2::Logmap with its Jacobian computed here: GTSAM 4.2's Pose2::LogmapDerivative is off by
 * about 1e-5 at |θ| ≈ 1e-4 (checked against central differences), which the GP factors would
 * inherit near zero relative rotation. The Jacobian is the inverse of Exp's right Jacobian at
 * ξ = (v, w) = Log(p): [[a, b, c1], [−b, a, c2], [0, 0, 1]] with a = sin w / w, b = (1 − cos w)/w,
 * c1 = vx (w − sin w)/w² − vy (1 − cos w)/w², c2 = vx (1 − cos w)/w² + vy (w − sin w)/w², by their
 * Taylor series below |w| = 1e-3 where the closed forms cancel.
 */
inline gtsam::Vector3 pose2Logmap(const gtsam::Pose2& p, gtsam::Matrix3* H = nullptr) {
  const gtsam::Vector3 xi = gtsam::Pose2::Logmap(p);
  if (H) {
    const double vx = xi(0), vy = xi(1), w = xi(2), w2 = w * w;
    double a, b, s1, s2;  // s1 = (w − sin w)/w², s2 = (1 − cos w)/w²
    if (std::abs(w) < 1e-3) {
      a = 1.0 - w2 / 6.0 + w2 * w2 / 120.0;
      b = w / 2.0 - w * w2 / 24.0;
      s1 = w / 6.0 - w * w2 / 120.0;
      s2 = 0.5 - w2 / 24.0;
    } else {
      a = std::sin(w) / w;
      b = (1.0 - std::cos(w)) / w;
      s1 = (w - std::sin(w)) / w2;
      s2 = (1.0 - std::cos(w)) / w2;
    }
    gtsam::Matrix3 J;
    J << a, b, vx * s1 - vy * s2, -b, a, vx * s2 + vy * s1, 0.0, 0.0, 1.0;
    *H = J.inverse();
  }
  return xi;
}

class Pose2Vector {
 public:
  using ChartJacobian = gtsam::OptionalJacobian<Eigen::Dynamic, Eigen::Dynamic>;

  /// The identity pose with no configuration (what a default-constructed GTSAM value needs).
  Pose2Vector() = default;
  Pose2Vector(const gtsam::Pose2& pose, const gtsam::Vector& configuration)
      : pose_(pose), configuration_(configuration) {}

  /// The identity of SE(2) × Rⁿ.
  static Pose2Vector identity(size_t n) {
    return Pose2Vector(gtsam::Pose2(), gtsam::Vector::Zero(static_cast<Eigen::Index>(n)));
  }

  const gtsam::Pose2& pose() const { return pose_; }
  const gtsam::Vector& configuration() const { return configuration_; }

  /// 3 + n.
  size_t dim() const { return 3 + static_cast<size_t>(configuration_.size()); }

  Pose2Vector compose(const Pose2Vector& other, ChartJacobian H1 = {},
                      ChartJacobian H2 = {}) const {
    checkSameSize(other, "compose");
    gtsam::Matrix3 Hp1, Hp2;
    const gtsam::Pose2 p = gtsam::traits<gtsam::Pose2>::Compose(pose_, other.pose_, H1 ? &Hp1 : nullptr,
                                                                H2 ? &Hp2 : nullptr);
    if (H1) *H1 = blockDiag(Hp1, 1.0);
    if (H2) *H2 = blockDiag(Hp2, 1.0);
    return Pose2Vector(p, configuration_ + other.configuration_);
  }

  Pose2Vector between(const Pose2Vector& other, ChartJacobian H1 = {},
                      ChartJacobian H2 = {}) const {
    checkSameSize(other, "between");
    gtsam::Matrix3 Hp1, Hp2;
    const gtsam::Pose2 p = gtsam::traits<gtsam::Pose2>::Between(pose_, other.pose_, H1 ? &Hp1 : nullptr,
                                                                H2 ? &Hp2 : nullptr);
    if (H1) *H1 = blockDiag(Hp1, -1.0);
    if (H2) *H2 = blockDiag(Hp2, 1.0);
    return Pose2Vector(p, other.configuration_ - configuration_);
  }

  Pose2Vector inverse(ChartJacobian H = {}) const {
    gtsam::Matrix3 Hp;
    const gtsam::Pose2 p = gtsam::traits<gtsam::Pose2>::Inverse(pose_, H ? &Hp : nullptr);
    if (H) *H = blockDiag(Hp, -1.0);
    return Pose2Vector(p, -configuration_);
  }

  Pose2Vector operator*(const Pose2Vector& other) const { return compose(other); }

  /// Exp of a tangent vector (3 + n): Pose2::Expmap of its head, the tail as the configuration.
  static Pose2Vector Expmap(const gtsam::Vector& v, ChartJacobian H = {}) {
    checkTangent(v, "Expmap");
    gtsam::Matrix3 Hp;
    const gtsam::Pose2 p = gtsam::Pose2::Expmap(v.head<3>(), H ? &Hp : nullptr);
    Pose2Vector out(p, v.tail(v.size() - 3));
    if (H) *H = out.blockDiag(Hp, 1.0);
    return out;
  }

  static gtsam::Vector Logmap(const Pose2Vector& g, ChartJacobian H = {}) {
    gtsam::Matrix3 Hp;
    gtsam::Vector v(static_cast<Eigen::Index>(g.dim()));
    v << pose2Logmap(g.pose_, H ? &Hp : nullptr), g.configuration_;
    if (H) *H = g.blockDiag(Hp, 1.0);
    return v;
  }

  /// The product chart: the pose by GTSAM's Pose2 chart, the configuration additively.
  Pose2Vector retract(const gtsam::Vector& v, ChartJacobian H1 = {}, ChartJacobian H2 = {}) const {
    if (static_cast<size_t>(v.size()) != dim()) sizeError(v.size(), "retract");
    gtsam::Matrix3 Hp1, Hp2;
    const gtsam::Pose2 p = gtsam::traits<gtsam::Pose2>::Retract(
        pose_, v.head<3>(), H1 ? &Hp1 : nullptr, H2 ? &Hp2 : nullptr);
    if (H1) *H1 = blockDiag(Hp1, 1.0);
    if (H2) *H2 = blockDiag(Hp2, 1.0);
    return Pose2Vector(p, configuration_ + v.tail(v.size() - 3));
  }

  gtsam::Vector localCoordinates(const Pose2Vector& other, ChartJacobian H1 = {},
                                 ChartJacobian H2 = {}) const {
    checkSameSize(other, "localCoordinates");
    gtsam::Matrix3 Hp1, Hp2;
    gtsam::Vector v(static_cast<Eigen::Index>(dim()));
    v << gtsam::traits<gtsam::Pose2>::Local(pose_, other.pose_, H1 ? &Hp1 : nullptr,
                                            H2 ? &Hp2 : nullptr),
        other.configuration_ - configuration_;
    if (H1) *H1 = blockDiag(Hp1, -1.0);
    if (H2) *H2 = blockDiag(Hp2, 1.0);
    return v;
  }

  void print(const std::string& s = "") const {
    std::cout << s << "Pose2Vector: pose (" << pose_.x() << ", " << pose_.y() << ", "
              << pose_.theta() << "), configuration [" << configuration_.transpose() << "]"
              << std::endl;
  }

  bool equals(const Pose2Vector& other, double tol = 1e-9) const {
    return configuration_.size() == other.configuration_.size() &&
           pose_.equals(other.pose_, tol) &&
           gtsam::equal_with_abs_tol(configuration_, other.configuration_, tol);
  }

 private:
  /// blockdiag(P, s·I_n) for this element's n.
  gtsam::Matrix blockDiag(const gtsam::Matrix3& P, double s) const {
    const auto n = configuration_.size();
    gtsam::Matrix H = gtsam::Matrix::Zero(3 + n, 3 + n);
    H.topLeftCorner<3, 3>() = P;
    H.bottomRightCorner(n, n).diagonal().setConstant(s);
    return H;
  }

  void checkSameSize(const Pose2Vector& other, const char* what) const {
    if (other.configuration_.size() != configuration_.size()) {
      std::ostringstream msg;
      msg << "Pose2Vector::" << what << ": configurations of " << configuration_.size() << " and "
          << other.configuration_.size() << " joints";
      throw std::invalid_argument(msg.str());
    }
  }

  void sizeError(Eigen::Index got, const char* what) const {
    std::ostringstream msg;
    msg << "Pose2Vector::" << what << ": tangent vector of " << got << " entries, expected "
        << dim();
    throw std::invalid_argument(msg.str());
  }

  static void checkTangent(const gtsam::Vector& v, const char* what) {
    if (v.size() < 3) {
      std::ostringstream msg;
      msg << "Pose2Vector::" << what << ": a tangent vector has at least 3 entries, got "
          << v.size();
      throw std::invalid_argument(msg.str());
    }
  }

  gtsam::Pose2 pose_;
  gtsam::Vector configuration_;
};

/// Log of a Lie-group element with its Jacobian, for the GP factors: Pose2 through pose2Logmap,
/// so both position types share its accuracy; any other GTSAM Lie group through its traits.
template <class T>
gtsam::Vector lieLogmap(const T& p, gtsam::Matrix* H = nullptr) {
  if (!H) return gtsam::traits<T>::Logmap(p);
  return gtsam::traits<T>::Logmap(p, *H);
}

/// Log of a Lie-group element with its Jacobian, for the GP factors: Pose2 through pose2Logmap,
/// so both position types share its accuracy.
inline gtsam::Vector lieLogmap(const gtsam::Pose2& p, gtsam::Matrix* H = nullptr) {
  if (!H) return pose2Logmap(p);
  gtsam::Matrix3 J;
  const gtsam::Vector r = pose2Logmap(p, &J);
  *H = J;
  return r;
}

inline gtsam::Vector lieLogmap(const Pose2Vector& p, gtsam::Matrix* H = nullptr) {
  return H ? Pose2Vector::Logmap(p, *H) : Pose2Vector::Logmap(p);
}

/// r = Log(p1⁻¹ p2), the GP factors' relative motion; with R1 non-null, ∂r/∂p1 in R1 and
/// ∂r/∂p2 in R2.
template <class T>
gtsam::Vector lieRelative(const T& pose1, const T& pose2, gtsam::Matrix* R1, gtsam::Matrix* R2) {
  if (!R1) return lieLogmap(gtsam::traits<T>::Between(pose1, pose2));
  gtsam::Matrix Hb1, Hb2, Hlog;
  const gtsam::Vector r = lieLogmap(gtsam::traits<T>::Between(pose1, pose2, Hb1, Hb2), &Hlog);
  *R1 = Hlog * Hb1;
  *R2 = Hlog * Hb2;
  return r;
}

/// Throws, naming `factor`, unless an interval's poses and velocities all have dimension `dof`
/// (Qc's).
template <class T>
void checkIntervalDims(const char* factor, size_t dof, const T& pose1, const gtsam::Vector& vel1,
                       const T& pose2, const gtsam::Vector& vel2) {
  const size_t dims[4] = {static_cast<size_t>(gtsam::traits<T>::GetDimension(pose1)),
                          static_cast<size_t>(vel1.size()),
                          static_cast<size_t>(gtsam::traits<T>::GetDimension(pose2)),
                          static_cast<size_t>(vel2.size())};
  const char* names[4] = {"pose1", "vel1", "pose2", "vel2"};
  for (size_t i = 0; i < 4; ++i) {
    if (dims[i] != dof) {
      std::ostringstream msg;
      msg << factor << ": " << names[i] << " has dimension " << dims[i] << ", Qc " << dof;
      throw std::invalid_argument(msg.str());
    }
  }
}

}  // namespace clamp

namespace gtsam {

/// GTSAM's Lie-group traits for clamp::Pose2Vector, dimension Eigen::Dynamic (3 + n per value).
template <>
struct traits<clamp::Pose2Vector> {
  using structure_category = lie_group_tag;
  using group_flavor = multiplicative_group_tag;
  using ManifoldType = clamp::Pose2Vector;
  enum { dimension = Eigen::Dynamic };
  using TangentVector = gtsam::Vector;
  using ChartJacobian = OptionalJacobian<Eigen::Dynamic, Eigen::Dynamic>;

  static clamp::Pose2Vector Identity() { return clamp::Pose2Vector(); }
  static size_t GetDimension(const clamp::Pose2Vector& m) { return m.dim(); }

  static clamp::Pose2Vector Compose(const clamp::Pose2Vector& a, const clamp::Pose2Vector& b,
                                    ChartJacobian H1 = {}, ChartJacobian H2 = {}) {
    return a.compose(b, H1, H2);
  }
  static clamp::Pose2Vector Between(const clamp::Pose2Vector& a, const clamp::Pose2Vector& b,
                                    ChartJacobian H1 = {}, ChartJacobian H2 = {}) {
    return a.between(b, H1, H2);
  }
  static clamp::Pose2Vector Inverse(const clamp::Pose2Vector& a, ChartJacobian H = {}) {
    return a.inverse(H);
  }
  static clamp::Pose2Vector Expmap(const TangentVector& v, ChartJacobian H = {}) {
    return clamp::Pose2Vector::Expmap(v, H);
  }
  static TangentVector Logmap(const clamp::Pose2Vector& a, ChartJacobian H = {}) {
    return clamp::Pose2Vector::Logmap(a, H);
  }
  static clamp::Pose2Vector Retract(const clamp::Pose2Vector& origin, const TangentVector& v,
                                    ChartJacobian H1 = {}, ChartJacobian H2 = {}) {
    return origin.retract(v, H1, H2);
  }
  static TangentVector Local(const clamp::Pose2Vector& origin, const clamp::Pose2Vector& other,
                             ChartJacobian H1 = {}, ChartJacobian H2 = {}) {
    return origin.localCoordinates(other, H1, H2);
  }
  static void Print(const clamp::Pose2Vector& m, const std::string& s = "") { m.print(s); }
  static bool Equals(const clamp::Pose2Vector& a, const clamp::Pose2Vector& b, double tol = 1e-8) {
    return a.equals(b, tol);
  }
};

template <>
struct traits<const clamp::Pose2Vector> : traits<clamp::Pose2Vector> {};

}  // namespace gtsam
