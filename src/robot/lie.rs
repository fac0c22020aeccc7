//! The rotation and rigid-motion maps the orientation factors share, with the conventions of the
//! GTSAM build clamp links (GTSAM_ROT3_EXPMAP, GTSAM_POSE3_EXPMAP): a Rot3's or Pose3's local
//! coordinates around a are Logmap(a⁻¹ b), and a Pose3 tangent is [ω; u] (rotation first).
//!
//! With Φ = \[φ\]× and θ = ‖φ‖, both the inverse right Jacobian of SO(3) and the inverse of the
//! SE(3) translation map V are I ± ½Φ + c(θ) Φ², c(θ) = (1 − (θ/2) cot(θ/2)) / θ²:
//! J_r⁻¹(φ) = I + ½Φ + cΦ², V⁻¹(φ) = I − ½Φ + cΦ².

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Below this angle (rad) c(θ) and c′(θ)/θ come from their Taylor series, where the closed forms
/// lose digits to cancellation (c′/θ by 1e-8 at 0.01 rad); the first dropped terms are below
/// 1e-13 here.
const SERIES_BELOW: f64 = 0.1;

/// Log(R) of a rotation matrix: the rotation vector φ (axis · angle, angle in [0, π]).
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    // Through the quaternion: atan2 keeps full precision at small and at large angles, where an
    // arccos of the trace would not.
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    let (w, v) = (q.w, q.imag());
    let s = v.norm();
    let sign = if w < 0.0 { -1.0 } else { 1.0 };
    if s < 1e-300 {
        return 2.0 * sign * v;
    }
    v * (2.0 * sign * s.atan2(w.abs()) / s)
}

/// The angle (rad, in [0, π]) of rotation `r`.
pub fn angle_so3(r: &Matrix3<f64>) -> f64 {
    log_so3(r).norm()
}

/// c(θ) = (1 − (θ/2) cot(θ/2)) / θ².
fn c_of(theta: f64) -> f64 {
    if theta < SERIES_BELOW {
        let t2 = theta * theta;
        1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 / 1209600.0))
    } else {
        let h = 0.5 * theta / (0.5 * theta).tan();
        (1.0 - h) / (theta * theta)
    }
}

/// c′(θ) / θ.
fn c_prime_over_theta(theta: f64) -> f64 {
    if theta < SERIES_BELOW {
        let t2 = theta * theta;
        1.0 / 360.0 + t2 * (1.0 / 7560.0 + t2 * (1.0 / 201600.0 + t2 / 5987520.0))
    } else {
        let half = 0.5 * theta;
        let h = half / half.tan();
        let h_prime = 0.5 / half.tan() - 0.25 * theta / (half.sin() * half.sin());
        (-h_prime / (theta * theta) - 2.0 * (1.0 - h) / (theta * theta * theta)) / theta
    }
}

/// J_r⁻¹(φ): a right perturbation δ of R moves Log(R) by J_r⁻¹(Log R) δ.
pub fn right_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let k = phi.cross_matrix();
    Matrix3::identity() + 0.5 * k + c_of(phi.norm()) * k * k
}

/// GTSAM's Pose3::Logmap of the motion (R, t): [φ; u] with φ = Log(R), u = V⁻¹(φ) t.
pub fn log_se3(r: &Matrix3<f64>, t: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let phi = log_so3(r);
    let k = phi.cross_matrix();
    let u = t - 0.5 * (k * t) + c_of(phi.norm()) * (k * (k * t));
    (phi, u)
}

/// ∂(V⁻¹(φ) t)/∂φ at fixed t (3 × 3): ½\[t\]× + (c′/θ)(Φ²t)φᵀ − c([φ × t]× + Φ\[t\]×).
pub fn d_v_inverse_times(phi: &Vector3<f64>, t: &Vector3<f64>) -> Matrix3<f64> {
    let theta = phi.norm();
    let k = phi.cross_matrix();
    let kt = t.cross_matrix();
    0.5 * kt + c_prime_over_theta(theta) * (k * (k * t)) * phi.transpose()
        - c_of(theta) * (phi.cross(t).cross_matrix() + k * kt)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(v: [f64; 3]) -> Matrix3<f64> {
        Rotation3::new(Vector3::from(v)).into_inner()
    }

    #[test]
    fn log_inverts_exp_at_small_middle_and_large_angles() {
        for v in [
            [1e-9, -2e-9, 3e-9],
            [0.3, -0.2, 0.5],
            [2.0, 1.0, -1.5],
            [0.0, 3.1, 0.0],
        ] {
            let phi = log_so3(&rot(v));
            assert!((phi - Vector3::from(v)).amax() < 1e-12, "{v:?} → {phi}");
        }
    }

    #[test]
    fn the_series_and_the_closed_forms_meet() {
        let (a, b) = (SERIES_BELOW * (1.0 - 1e-9), SERIES_BELOW * (1.0 + 1e-9));
        assert!((c_of(a) - c_of(b)).abs() < 1e-13);
        assert!((c_prime_over_theta(a) - c_prime_over_theta(b)).abs() < 1e-12);
    }

    #[test]
    fn the_jacobians_match_central_differences() {
        let h = 1e-6;
        for v in [[1e-4, 2e-4, -1e-4], [0.4, -0.7, 0.2], [1.9, 0.4, -1.1]] {
            let (r, phi) = (rot(v), Vector3::from(v));
            let t = Vector3::new(0.3, -0.5, 0.8);
            let (jr, dv) = (right_jacobian_inverse(&phi), d_v_inverse_times(&phi, &t));
            for k in 0..3 {
                let mut d = Vector3::zeros();
                d[k] = h;
                let (plus, minus) = (r * rot(d.into()), r * rot((-d).into()));
                let numeric = (log_so3(&plus) - log_so3(&minus)) / (2.0 * h);
                assert!((numeric - jr.column(k)).amax() < 1e-8, "{v:?} {k}");
                let (p, m) = (phi + d, phi - d);
                let u = |phi: Vector3<f64>| log_se3(&rot(phi.into()), &t).1;
                let numeric = (u(p) - u(m)) / (2.0 * h);
                assert!((numeric - dv.column(k)).amax() < 1e-8, "{v:?} {k}");
            }
        }
    }
}
