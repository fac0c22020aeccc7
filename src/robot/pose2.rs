//! SE(2), the group of a planar base's poses, with the conventions of GTSAM's `Pose2` in the
//! build clamp links: a tangent vector is (vx, vy, ω), translation first, in the body frame; a
//! pose is retracted by its chart, p ⊕ δ = p · Pose2(δx, δy, δθ) (not by the exponential map), and
//! its local coordinates around p are (b.x, b.y, b.θ) of b = p⁻¹ q.
//!
//! With ξ = (ρ, ω), Exp(ξ) = (V(ω) ρ, ω), V(ω) = [[s, −(1 − c)], [1 − c, s]] / ω. The right
//! Jacobian is J_r(ξ) = [[A, b], [0, 1]] with A = [[s, 1 − c], [c − 1, s]] / ω and
//! b = ((ωρ₁ − ρ₂ + ρ₂c − ρ₁s), (ρ₁ + ωρ₂ − ρ₁c − ρ₂s)) / ω², so that
//! Exp(ξ + δ) ≈ Exp(ξ) Exp(J_r δ); its inverse is [[A⁻¹, −A⁻¹b], [0, 1]] with
//! A⁻¹ = [[k, −ω/2], [ω/2, k]], k = (ω/2) cot(ω/2). Below |ω| = 10⁻² the ratios come from
//! their Taylor series.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

/// Below this |ω| (rad) the ratios s/ω, (1 − c)/ω, k and b come from their Taylor series, where
/// the closed forms lose digits to cancellation; the first dropped terms are below 1e-11 here.
const SERIES_BELOW: f64 = 1e-2;

/// A planar rigid motion: translation (x, y) (m) and heading θ (rad, kept in (−π, π] by
/// [`Pose2::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose2 {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Heading θ (rad) in (−π, π].
    pub theta: f64,
}

/// `a` wrapped into (−π, π], as GTSAM's `Rot2::theta()` reports an angle.
pub fn wrap_angle(a: f64) -> f64 {
    a.sin().atan2(a.cos())
}

/// The rotation by `theta`.
pub fn rotation(theta: f64) -> Matrix2<f64> {
    let (s, c) = theta.sin_cos();
    Matrix2::new(c, -s, s, c)
}

impl Pose2 {
    /// The pose (x, y, θ), θ wrapped into (−π, π].
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Self {
            x,
            y,
            theta: wrap_angle(theta),
        }
    }

    /// The pose of the first three values of a configuration (x, y, θ, …).
    pub fn from_slice(q: &[f64]) -> Self {
        Self::new(q[0], q[1], q[2])
    }

    /// The identity.
    pub fn identity() -> Self {
        Self::new(0.0, 0.0, 0.0)
    }

    fn t(&self) -> Vector2<f64> {
        Vector2::new(self.x, self.y)
    }

    /// self · other.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let t = self.t() + rotation(self.theta) * other.t();
        Pose2::new(t.x, t.y, self.theta + other.theta)
    }

    /// self⁻¹.
    pub fn inverse(&self) -> Pose2 {
        let t = -(rotation(self.theta).transpose() * self.t());
        Pose2::new(t.x, t.y, -self.theta)
    }

    /// self⁻¹ · other.
    pub fn between(&self, other: &Pose2) -> Pose2 {
        self.inverse().compose(other)
    }

    /// GTSAM's `AdjointMap`: Ad(p) maps a tangent vector at the identity through p's frame,
    /// p Exp(ξ) = Exp(Ad(p) ξ) p.
    pub fn adjoint(&self) -> Matrix3<f64> {
        let (s, c) = self.theta.sin_cos();
        Matrix3::new(c, -s, self.y, s, c, -self.x, 0.0, 0.0, 1.0)
    }

    /// p ⊕ δ = p · Pose2(δx, δy, δθ), GTSAM's `Pose2::retract`.
    pub fn retract(&self, delta: &[f64]) -> Pose2 {
        self.compose(&Pose2::new(delta[0], delta[1], delta[2]))
    }

    /// The local coordinates of `other` around self, GTSAM's `localCoordinates`: the inverse of
    /// [`Pose2::retract`].
    pub fn local(&self, other: &Pose2) -> Vector3<f64> {
        let b = self.between(other);
        Vector3::new(b.x, b.y, b.theta)
    }

    /// Exp(ξ), ξ = (ρ₁, ρ₂, ω).
    pub fn expmap(xi: &Vector3<f64>) -> Pose2 {
        let w = xi[2];
        let (s_over_w, one_minus_c_over_w) = sin_ratios(w);
        let v = Matrix2::new(s_over_w, -one_minus_c_over_w, one_minus_c_over_w, s_over_w);
        let t = v * Vector2::new(xi[0], xi[1]);
        Pose2::new(t.x, t.y, w)
    }

    /// Log(self), the ξ with Exp(ξ) = self, ω in (−π, π].
    pub fn logmap(&self) -> Vector3<f64> {
        let w = self.theta;
        let rho = half_cot_matrix(w) * self.t();
        Vector3::new(rho.x, rho.y, w)
    }

    /// J_r⁻¹(Log self): a right perturbation δ of self moves Log(self) by J_r⁻¹ δ (GTSAM's
    /// `Pose2::LogmapDerivative`).
    pub fn logmap_derivative(&self) -> Matrix3<f64> {
        right_jacobian_inverse(&self.logmap())
    }
}

/// (sin ω / ω, (1 − cos ω) / ω), the entries of V(ω) and of J_r's rotation block.
fn sin_ratios(w: f64) -> (f64, f64) {
    if w.abs() < SERIES_BELOW {
        let w2 = w * w;
        (
            1.0 - w2 / 6.0 * (1.0 - w2 / 20.0),
            w / 2.0 * (1.0 - w2 / 12.0),
        )
    } else {
        (w.sin() / w, (1.0 - w.cos()) / w)
    }
}

/// A⁻¹ = [[k, −ω/2], [ω/2, k]], k = (ω/2) cot(ω/2): V(ω)⁻¹ is its transpose.
fn half_cot_matrix(w: f64) -> Matrix2<f64> {
    let k = if w.abs() < SERIES_BELOW {
        let w2 = w * w;
        1.0 - w2 / 12.0 * (1.0 + w2 / 60.0)
    } else {
        0.5 * w / (0.5 * w).tan()
    };
    // V⁻¹ = [[k, ω/2], [−ω/2, k]]; this returns V⁻¹ (used by Log) and its transpose is A⁻¹.
    Matrix2::new(k, 0.5 * w, -0.5 * w, k)
}

/// The last column's top of J_r(ξ): b(ξ).
fn right_jacobian_b(xi: &Vector3<f64>) -> Vector2<f64> {
    let (r1, r2, w) = (xi[0], xi[1], xi[2]);
    if w.abs() < SERIES_BELOW {
        let w2 = w * w;
        // (ω − s)/ω² and (1 − c)/ω².
        let a = w / 6.0 * (1.0 - w2 / 20.0 * (1.0 - w2 / 42.0));
        let b = 0.5 - w2 / 24.0 * (1.0 - w2 / 30.0);
        Vector2::new(r1 * a - r2 * b, r1 * b + r2 * a)
    } else {
        let (s, c) = w.sin_cos();
        Vector2::new(
            (w * r1 - r2 + r2 * c - r1 * s) / (w * w),
            (r1 + w * r2 - r1 * c - r2 * s) / (w * w),
        )
    }
}

/// J_r(ξ): Exp(ξ + δ) ≈ Exp(ξ) Exp(J_r(ξ) δ) (GTSAM's `Pose2::ExpmapDerivative`).
pub fn right_jacobian(xi: &Vector3<f64>) -> Matrix3<f64> {
    let w = xi[2];
    let (s_over_w, one_minus_c_over_w) = sin_ratios(w);
    let b = right_jacobian_b(xi);
    Matrix3::new(
        s_over_w,
        one_minus_c_over_w,
        b.x,
        -one_minus_c_over_w,
        s_over_w,
        b.y,
        0.0,
        0.0,
        1.0,
    )
}

/// J_r⁻¹(ξ) = [[A⁻¹, −A⁻¹ b], [0, 1]].
pub fn right_jacobian_inverse(xi: &Vector3<f64>) -> Matrix3<f64> {
    let a_inv = half_cot_matrix(xi[2]).transpose();
    let c = -(a_inv * right_jacobian_b(xi));
    Matrix3::new(
        a_inv[(0, 0)],
        a_inv[(0, 1)],
        c.x,
        a_inv[(1, 0)],
        a_inv[(1, 1)],
        c.y,
        0.0,
        0.0,
        1.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const POSES: [[f64; 3]; 5] = [
        [0.3, -0.2, 0.0],
        [1.0, 0.5, 1e-4],
        [-0.7, 0.4, 1.2],
        [0.2, 1.5, -3.1],
        [2.0, -1.0, std::f64::consts::PI - 1e-5],
    ];

    fn pose(v: [f64; 3]) -> Pose2 {
        Pose2::new(v[0], v[1], v[2])
    }

    fn close(a: &Pose2, b: &Pose2, tol: f64) -> bool {
        (a.x - b.x).abs() < tol
            && (a.y - b.y).abs() < tol
            && wrap_angle(a.theta - b.theta).abs() < tol
    }

    #[test]
    fn log_inverts_exp_and_local_inverts_retract() {
        for v in POSES {
            let p = pose(v);
            assert!(close(&Pose2::expmap(&p.logmap()), &p, 1e-12), "{v:?}");
            let q = pose([0.4, -0.3, 0.9]);
            let d = q.local(&p);
            assert!(close(&q.retract(d.as_slice()), &p, 1e-12), "{v:?}");
            assert!(close(&p.compose(&p.inverse()), &Pose2::identity(), 1e-12));
        }
    }

    #[test]
    fn the_jacobians_match_central_differences() {
        let h = 1e-6;
        for v in POSES {
            let p = pose(v);
            let xi = Vector3::from(v);
            let (jr, jr_inv, jlog) = (
                right_jacobian(&xi),
                right_jacobian_inverse(&xi),
                p.logmap_derivative(),
            );
            assert!((jr * jr_inv - Matrix3::identity()).amax() < 1e-12, "{v:?}");
            for k in 0..3 {
                let mut d = Vector3::zeros();
                d[k] = h;
                // J_r: Exp(ξ)⁻¹ Exp(ξ + δ) ≈ Exp(J_r δ).
                let e = Pose2::expmap(&xi);
                let plus = e.between(&Pose2::expmap(&(xi + d))).logmap();
                let minus = e.between(&Pose2::expmap(&(xi - d))).logmap();
                let numeric = (plus - minus) / (2.0 * h);
                assert!((numeric - jr.column(k)).amax() < 1e-8, "J_r {v:?} {k}");
                // The derivative of Log along a right perturbation.
                let exp_d = |d: Vector3<f64>| p.compose(&Pose2::expmap(&d)).logmap();
                let numeric = (exp_d(d) - exp_d(-d)) / (2.0 * h);
                assert!((numeric - jlog.column(k)).amax() < 1e-7, "Log {v:?} {k}");
            }
        }
    }

    #[test]
    fn the_adjoint_moves_a_twist_through_the_pose() {
        let p = pose([0.5, -1.2, 0.8]);
        let xi = Vector3::new(0.3, -0.1, 0.4);
        let left = p.compose(&Pose2::expmap(&xi));
        let right = Pose2::expmap(&(p.adjoint() * xi)).compose(&p);
        assert!(close(&left, &right, 1e-12));
    }

    #[test]
    fn the_series_and_the_closed_forms_meet() {
        let (a, b) = (SERIES_BELOW * (1.0 - 1e-12), SERIES_BELOW * (1.0 + 1e-12));
        let (xa, xb) = (Vector3::new(0.7, -0.4, a), Vector3::new(0.7, -0.4, b));
        let d = (right_jacobian(&xa) - right_jacobian(&xb)).abs();
        assert!(d.max() < 1e-11, "{d}");
        assert!((right_jacobian_inverse(&xa) - right_jacobian_inverse(&xb)).amax() < 1e-11);
        let (pa, pb) = (Pose2::expmap(&xa), Pose2::expmap(&xb));
        assert!((pa.x - pb.x).abs() < 1e-11 && (pa.y - pb.y).abs() < 1e-11);
    }
}
