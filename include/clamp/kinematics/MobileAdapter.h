/**
 * @file  MobileAdapter.h
 * @brief `OnMobileBase<FACTOR>`: a factor written on a fixed-base robot's Vector keys — q =
 *        (x, y, θ, arm…) and q̇ = dq/dt — put on a mobile robot's keys: a Pose2Vector position
 *        x = (Pose2(x, y, θ), arm q) and a Vector velocity v = the base's body twist (vx, vy, ω)
 *        then the arm's rates. Same noise model, dimension and key order as the original.
 *
 * The graph perturbs x ⊕ δ = (p·Pose2(δ0, δ1, δ2), q + δ3…), so q = toConfiguration(x) moves by
 * M(θ)δ with M(θ) = tangentJacobian(θ, n) = blockdiag(R(θ), 1, I_n) (MobileBase.h), and the world
 * rates of the body twist are w = M(θ)·v. The adapter evaluates the original factor at (q, w),
 * getting e, H_q = ∂e/∂q and H_w = ∂e/∂q̇, and returns
 *   e unchanged,
 *   ∂e/∂δ = H_q·M(θ) + H_w·D(θ, v),   ∂e/∂v = H_w·M(θ),
 * where D(θ, v) = ∂(M(θ)v)/∂δ is zero except its column 2 (θ):
 *   (−sin θ·v0 − cos θ·v1, cos θ·v0 − sin θ·v1, 0, …).
 * For a factor on a position alone only ∂e/∂δ = H_q·M(θ) remains.
 *
 * The key roles follow the original's arity: 1 key is (x), 2 are (x, v), 4 are (x1, v1, x2, v2),
 * the layouts of every factor here. M(θ) is the right change of coordinates only for a robot
 * whose first three joints are the planar base, so the constructor runs checkPlanarBase on the
 * original's robot.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/geometry/Pose2Vector.h>
#include <clamp/gp/LearnedWorkspacePrior.h>
#include <clamp/gp/WorkspaceStatePrior.h>
#include <clamp/kinematics/GaussianPriorWorkspaceOrientation.h>
#include <clamp/kinematics/GaussianPriorWorkspacePose.h>
#include <clamp/kinematics/GaussianPriorWorkspacePosition.h>
#include <clamp/kinematics/MobileBase.h>
#include <clamp/kinematics/WorkspaceAxisPrior.h>
#include <clamp/obstacle/SelfCollisionArm.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace clamp {

namespace mobile_adapter_detail {

/// An OptionalJacobian that writes into M, for either GTSAM's convention (config.h).
inline OptionalJacobian into(gtsam::Matrix& M) {
#if GTSAM_VERSION_NUMERIC >= 40300
  return &M;
#else
  return OptionalJacobian(M);
#endif
}

/// D(θ, v) = ∂(M(θ)v)/∂δ: zero but for column 2.
inline gtsam::Matrix twistRateJacobian(double theta, const gtsam::Vector& v) {
  const double c = std::cos(theta), s = std::sin(theta);
  gtsam::Matrix D = gtsam::Matrix::Zero(v.size(), v.size());
  D(0, 2) = -s * v(0) - c * v(1);
  D(1, 2) = c * v(0) - s * v(1);
  return D;
}

/// (q, w) = (toConfiguration(x), M(θ)v) with M; throws unless v has x's dimension.
struct State {
  gtsam::Vector q, w;
  gtsam::Matrix M;
  double theta;
};

inline State mobileState(const Pose2Vector& x, const gtsam::Vector* v, const char* what) {
  State s;
  s.q = toConfiguration(x);
  s.theta = s.q(2);
  s.M = tangentJacobian(s.theta, x.dim() - 3);
  if (v) {
    if (static_cast<size_t>(v->size()) != x.dim()) {
      std::ostringstream msg;
      msg << what << ": a velocity of " << v->size() << " entries for a Pose2Vector of dimension "
          << x.dim();
      throw std::invalid_argument(msg.str());
    }
    s.w = s.M * *v;
  }
  return s;
}

template <class F, class = void>
struct HasRobot : std::false_type {};
template <class F>
struct HasRobot<F, decltype(void(std::declval<const F&>().robot()))> : std::true_type {};

template <class F>
void checkRobot(const F& factor, const char* what) {
  if constexpr (HasRobot<F>::value) {
    try {
      checkPlanarBase(factor.robot());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(what) + ": " + e.what());
    }
  }
}

}  // namespace mobile_adapter_detail

template <class FACTOR, size_t N = static_cast<size_t>(FACTOR::N)>
class OnMobileBase;

/// A factor on one position key x.
template <class FACTOR>
class OnMobileBase<FACTOR, 1> : public gtsam::NoiseModelFactor1<Pose2Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<Pose2Vector>;
  using Original = FACTOR;

  /// Wraps `factor`, taking its key and noise model.
  explicit OnMobileBase(const FACTOR& factor)
      : Base(factor.noiseModel(), factor.keys()[0]), factor_(factor) {
    mobile_adapter_detail::checkRobot(factor_, "OnMobileBase");
  }

  /// Builds the original from the original's constructor arguments.
  template <class... Args, class = std::enable_if_t<(sizeof...(Args) >= 2) &&
                                                    std::is_constructible<FACTOR, Args&&...>::value>>
  explicit OnMobileBase(Args&&... args) : OnMobileBase(FACTOR(std::forward<Args>(args)...)) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new OnMobileBase(*this));
  }

  /// e = e_F(q), q = toConfiguration(x); ∂e/∂δ = H_q·M(θ).
  gtsam::Vector evaluateError(const Pose2Vector& x,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    const auto s = mobile_adapter_detail::mobileState(x, nullptr, "OnMobileBase");
    if (!H1) return factor_.evaluateError(s.q);
    gtsam::Matrix Hq;
    gtsam::Vector e = factor_.evaluateError(s.q, mobile_adapter_detail::into(Hq));
    *H1 = Hq * s.M;
    return e;
  }

  const FACTOR& original() const { return factor_; }

 private:
  FACTOR factor_;
};

/// A factor on a position key x and a velocity key v, in that order.
template <class FACTOR>
class OnMobileBase<FACTOR, 2> : public gtsam::NoiseModelFactor2<Pose2Vector, gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor2<Pose2Vector, gtsam::Vector>;
  using Original = FACTOR;

  explicit OnMobileBase(const FACTOR& factor)
      : Base(factor.noiseModel(), factor.keys()[0], factor.keys()[1]), factor_(factor) {
    mobile_adapter_detail::checkRobot(factor_, "OnMobileBase");
  }

  template <class... Args, class = std::enable_if_t<(sizeof...(Args) >= 2) &&
                                                    std::is_constructible<FACTOR, Args&&...>::value>>
  explicit OnMobileBase(Args&&... args) : OnMobileBase(FACTOR(std::forward<Args>(args)...)) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new OnMobileBase(*this));
  }

  /// e = e_F(q, w), w = M(θ)v; ∂e/∂δ = H_q·M(θ) + H_w·D(θ, v), ∂e/∂v = H_w·M(θ).
  gtsam::Vector evaluateError(const Pose2Vector& x, const gtsam::Vector& v,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN) const override {
    const auto s = mobile_adapter_detail::mobileState(x, &v, "OnMobileBase");
    if (!(H1 || H2)) return factor_.evaluateError(s.q, s.w);
    gtsam::Matrix Hq, Hw;
    gtsam::Vector e = factor_.evaluateError(s.q, s.w, mobile_adapter_detail::into(Hq),
                                            mobile_adapter_detail::into(Hw));
    if (H1) *H1 = Hq * s.M + Hw * mobile_adapter_detail::twistRateJacobian(s.theta, v);
    if (H2) *H2 = Hw * s.M;
    return e;
  }

  const FACTOR& original() const { return factor_; }

 private:
  FACTOR factor_;
};

/// A factor on (x1, v1, x2, v2), in that order.
template <class FACTOR>
class OnMobileBase<FACTOR, 4>
    : public gtsam::NoiseModelFactor4<Pose2Vector, gtsam::Vector, Pose2Vector, gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor4<Pose2Vector, gtsam::Vector, Pose2Vector, gtsam::Vector>;
  using Original = FACTOR;

  explicit OnMobileBase(const FACTOR& factor)
      : Base(factor.noiseModel(), factor.keys()[0], factor.keys()[1], factor.keys()[2],
             factor.keys()[3]),
        factor_(factor) {
    mobile_adapter_detail::checkRobot(factor_, "OnMobileBase");
  }

  template <class... Args, class = std::enable_if_t<(sizeof...(Args) >= 2) &&
                                                    std::is_constructible<FACTOR, Args&&...>::value>>
  explicit OnMobileBase(Args&&... args) : OnMobileBase(FACTOR(std::forward<Args>(args)...)) {}

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new OnMobileBase(*this));
  }

  /// e = e_F(q1, w1, q2, w2); each (x_k, v_k) pair differentiates as in the 2-key form.
  gtsam::Vector evaluateError(const Pose2Vector& x1, const gtsam::Vector& v1,
                              const Pose2Vector& x2, const gtsam::Vector& v2,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H2 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H3 = CLAMP_NO_JACOBIAN,
                              OptionalJacobian H4 = CLAMP_NO_JACOBIAN) const override {
    const auto s1 = mobile_adapter_detail::mobileState(x1, &v1, "OnMobileBase");
    const auto s2 = mobile_adapter_detail::mobileState(x2, &v2, "OnMobileBase");
    if (!(H1 || H2 || H3 || H4)) return factor_.evaluateError(s1.q, s1.w, s2.q, s2.w);
    gtsam::Matrix Hq1, Hw1, Hq2, Hw2;
    using mobile_adapter_detail::into;
    gtsam::Vector e = factor_.evaluateError(s1.q, s1.w, s2.q, s2.w, into(Hq1), into(Hw1),
                                            into(Hq2), into(Hw2));
    if (H1) *H1 = Hq1 * s1.M + Hw1 * mobile_adapter_detail::twistRateJacobian(s1.theta, v1);
    if (H2) *H2 = Hw1 * s1.M;
    if (H3) *H3 = Hq2 * s2.M + Hw2 * mobile_adapter_detail::twistRateJacobian(s2.theta, v2);
    if (H4) *H4 = Hw2 * s2.M;
    return e;
  }

  const FACTOR& original() const { return factor_; }

 private:
  FACTOR factor_;
};

// The factors clamp's mobile graphs use, under the names a C++ user looks for.
using MobileLearnedWorkspacePrior = OnMobileBase<LearnedWorkspacePrior>;
using MobileWorkspaceStatePrior = OnMobileBase<WorkspaceStatePrior>;
using MobileGaussianPriorWorkspacePosition = OnMobileBase<GaussianPriorWorkspacePosition>;
using MobileGaussianPriorWorkspaceOrientation = OnMobileBase<GaussianPriorWorkspaceOrientation>;
using MobileGaussianPriorWorkspacePose = OnMobileBase<GaussianPriorWorkspacePose>;
using MobileWorkspaceAxisPrior = OnMobileBase<WorkspaceAxisPrior>;
using MobileSelfCollisionArm = OnMobileBase<SelfCollisionArm>;

}  // namespace clamp
