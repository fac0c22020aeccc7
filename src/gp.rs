//! The constant-velocity (white-noise-on-acceleration) Gaussian-process motion model, the Rust
//! twin of `include/clamp/gp/GPutils.h`.
//!
//! State θ = [q; q̇], q ∈ Rⁿ. Over an interval τ: θ(t + τ) = Φ(τ) θ(t) + w, w ~ N(0, Q(τ)), with
//! Φ(τ) = [[I, τI], [0, I]] and Q(τ) = [[τ³/3 Qc, τ²/2 Qc], [τ²/2 Qc, τ Qc]].

use nalgebra::{DMatrix, DVector};

/// Φ(τ), 2n × 2n.
pub fn transition(dof: usize, tau: f64) -> DMatrix<f64> {
    let mut phi = DMatrix::identity(2 * dof, 2 * dof);
    phi.view_mut((0, dof), (dof, dof)).fill_diagonal(tau);
    phi
}

fn blocks(m: &DMatrix<f64>, a: f64, b: f64, c: f64) -> DMatrix<f64> {
    let n = m.nrows();
    let mut out = DMatrix::zeros(2 * n, 2 * n);
    out.view_mut((0, 0), (n, n)).copy_from(&(m * a));
    out.view_mut((0, n), (n, n)).copy_from(&(m * b));
    out.view_mut((n, 0), (n, n)).copy_from(&(m * b));
    out.view_mut((n, n), (n, n)).copy_from(&(m * c));
    out
}

/// Q(τ) for the acceleration power-spectral density `qc` (n × n).
pub fn process_covariance(qc: &DMatrix<f64>, tau: f64) -> DMatrix<f64> {
    blocks(qc, tau.powi(3) / 3.0, tau.powi(2) / 2.0, tau)
}

/// Q(τ)⁻¹ in closed form, [[12/τ³ Qc⁻¹, −6/τ² Qc⁻¹], [−6/τ² Qc⁻¹, 4/τ Qc⁻¹]]; `None` if Qc is
/// singular.
pub fn process_precision(qc: &DMatrix<f64>, tau: f64) -> Option<DMatrix<f64>> {
    let qc_inv = qc.clone().try_inverse()?;
    Some(blocks(
        &qc_inv,
        12.0 / tau.powi(3),
        -6.0 / tau.powi(2),
        4.0 / tau,
    ))
}

/// GP interpolation at τ ∈ [0, Δt]: (Λ, Ψ) with θ(τ) = Λ θ1 + Ψ θ2,
/// Ψ = Q(τ) Φ(Δt − τ)ᵀ Q(Δt)⁻¹ and Λ = Φ(τ) − Ψ Φ(Δt); `None` if Qc is singular.
pub fn interpolation(
    qc: &DMatrix<f64>,
    delta_t: f64,
    tau: f64,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let n = qc.nrows();
    let psi = process_covariance(qc, tau)
        * transition(n, delta_t - tau).transpose()
        * process_precision(qc, delta_t)?;
    let lambda = transition(n, tau) - &psi * transition(n, delta_t);
    Some((lambda, psi))
}

/// The top block row of GP interpolation at τ as four weights β, with
/// q(τ) = β₁ q1 + β₂ q̇1 + β₃ q2 + β₄ q̇2: Λ₁₁ = β₁ I, Λ₁₂ = β₂ I, Ψ₁₁ = β₃ I and Ψ₁₂ = β₄ I
/// for every Qc. Q(t) is Qc ⊗ [[t³/3, t²/2], [t²/2, t]], so in Ψ = Q(τ) Φ(Δt − τ)ᵀ Q(Δt)⁻¹
/// the Qc meets its inverse and cancels: Ψ and Λ = Φ(τ) − Ψ Φ(Δt) are the one-joint matrices
/// ⊗ I. With s = Δt − τ,
///   Ψ₁₁ = 12a/Δt³ − 6b/Δt²,  Ψ₁₂ = −6a/Δt² + 4b/Δt,  a = τ³/3 + sτ²/2, b = τ²/2,
///   Λ₁₁ = 1 − Ψ₁₁,  Λ₁₂ = τ − Ψ₁₁ Δt − Ψ₁₂.
pub fn interpolation_weights(delta_t: f64, tau: f64) -> [f64; 4] {
    let s = delta_t - tau;
    let a = tau.powi(3) / 3.0 + s * tau.powi(2) / 2.0;
    let b = tau.powi(2) / 2.0;
    let psi_11 = 12.0 * a / delta_t.powi(3) - 6.0 * b / delta_t.powi(2);
    let psi_12 = -6.0 * a / delta_t.powi(2) + 4.0 * b / delta_t;
    let lambda_11 = 1.0 - psi_11;
    let lambda_12 = tau - psi_11 * delta_t - psi_12;
    [lambda_11, lambda_12, psi_11, psi_12]
}

/// One state of a densely interpolated trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseState {
    /// t (s), from the trajectory's start.
    pub time: f64,
    /// The support state before it (the state itself when `fraction` is 0).
    pub interval: usize,
    /// Position in the interval, 0 at a support state, in (0, 1) between.
    pub fraction: f64,
    /// q(t), the GP posterior mean's position (rad or m per joint).
    pub position: DVector<f64>,
    /// q̇(t), the GP posterior mean's velocity (rad/s or m/s per joint).
    pub velocity: DVector<f64>,
}

/// `traj` with `per_interval` GP-interpolated states (white-noise-on-acceleration prior of PSD
/// `qc`) between every two support states, in time order, support states included: what GPMP2's
/// `interpolateArmTraj` produces and what the obstacle factors with `obs_check_inter` see.
/// `None` if `qc` is singular or not `dof × dof`.
pub fn interpolate_dense(
    traj: &crate::trajectory::Trajectory,
    qc: &DMatrix<f64>,
    per_interval: usize,
) -> Option<Vec<DenseState>> {
    let n = traj.dof();
    if qc.shape() != (n, n) {
        return None;
    }
    let dt = traj.delta_t;
    let support = |i: usize| DenseState {
        time: traj.time(i),
        interval: i,
        fraction: 0.0,
        position: traj.positions[i].clone(),
        velocity: traj.velocities[i].clone(),
    };
    let stack = |i: usize| {
        let mut x = DVector::zeros(2 * n);
        x.rows_mut(0, n).copy_from(&traj.positions[i]);
        x.rows_mut(n, n).copy_from(&traj.velocities[i]);
        x
    };
    // The interpolation matrices depend on τ only, not on the interval.
    let mut weights = Vec::with_capacity(per_interval);
    for j in 1..=per_interval {
        let tau = j as f64 * dt / (per_interval + 1) as f64;
        weights.push((tau, interpolation(qc, dt, tau)?));
    }
    let mut out = Vec::with_capacity((traj.num_states() - 1) * (per_interval + 1) + 1);
    out.push(support(0));
    for i in 0..traj.num_states() - 1 {
        let (x1, x2) = (stack(i), stack(i + 1));
        for (tau, (lambda, psi)) in &weights {
            let x = lambda * &x1 + psi * &x2;
            out.push(DenseState {
                time: traj.time(i) + tau,
                interval: i,
                fraction: tau / dt,
                position: x.rows(0, n).into_owned(),
                velocity: x.rows(n, n).into_owned(),
            });
        }
        out.push(support(i + 1));
    }
    Some(out)
}

/// A dense trajectory's samples as states for the checks, with `per_interval` states between
/// two samples interpolated by the same GP mean (the cubic Hermite through the two samples'
/// positions and velocities, whatever their spacing). A state's `interval` is its sample's index.
pub fn interpolate_samples(
    traj: &crate::trajectory::DenseTrajectory,
    per_interval: usize,
) -> Vec<DenseState> {
    let n = traj.len();
    let mut out = Vec::with_capacity((n - 1) * (per_interval + 1) + 1);
    for k in 0..n {
        out.push(DenseState {
            time: traj.times[k],
            interval: k,
            fraction: 0.0,
            position: traj.positions[k].clone(),
            velocity: traj.velocities[k].clone(),
        });
        if k + 1 == n {
            break;
        }
        let h = traj.times[k + 1] - traj.times[k];
        for j in 1..=per_interval {
            let s = j as f64 / (per_interval + 1) as f64;
            let (q, qd, _) = crate::trajectory::dense::hermite(
                h,
                s,
                (&traj.positions[k], &traj.velocities[k]),
                (&traj.positions[k + 1], &traj.velocities[k + 1]),
            );
            out.push(DenseState {
                time: traj.times[k] + s * h,
                interval: k,
                fraction: s,
                position: q,
                velocity: qd,
            });
        }
    }
    out
}

/// The GP prior's unwhitened error between consecutive states, Φ(Δt)[q1; q̇1] − [q2; q̇2].
pub fn prior_error(
    delta_t: f64,
    q1: &DVector<f64>,
    qd1: &DVector<f64>,
    q2: &DVector<f64>,
    qd2: &DVector<f64>,
) -> DVector<f64> {
    let n = q1.len();
    let mut e = DVector::zeros(2 * n);
    e.rows_mut(0, n).copy_from(&(q1 + qd1 * delta_t - q2));
    e.rows_mut(n, n).copy_from(&(qd1 - qd2));
    e
}

/// Whether `m` is square, finite, symmetric (to 1e-12 relative) and positive definite.
pub fn is_symmetric_positive_definite(m: &DMatrix<f64>) -> bool {
    if m.nrows() == 0 || !m.is_square() || m.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let scale = m.amax().max(1.0);
    if (m - m.transpose()).amax() > 1e-12 * scale {
        return false;
    }
    m.clone().cholesky().is_some()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn random_spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        let a = DMatrix::from_fn(n, n, |_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        });
        &a * a.transpose() + DMatrix::identity(n, n) * 0.5
    }

    #[test]
    fn closed_form_precision_inverts_process_covariance() {
        for (n, tau) in [(1, 0.1), (3, 0.2), (7, 1.5)] {
            let qc = random_spd(n, n as u64);
            let q = process_covariance(&qc, tau);
            let q_inv = process_precision(&qc, tau).unwrap();
            assert_relative_eq!(&q * &q_inv, DMatrix::identity(2 * n, 2 * n), epsilon = 1e-9);
        }
    }

    #[test]
    fn process_covariance_is_the_integral_of_the_transition_noise() {
        // Q(τ) = ∫₀^τ Φ(s) L Qc Lᵀ Φ(s)ᵀ ds with L = [0; I]; integrate numerically (Simpson).
        let n = 2;
        let qc = random_spd(n, 7);
        let tau = 0.7;
        let steps = 200;
        let h = tau / steps as f64;
        let mut l = DMatrix::zeros(2 * n, n);
        l.view_mut((n, 0), (n, n)).fill_diagonal(1.0);
        let integrand = |s: f64| {
            let phi = transition(n, s);
            &phi * &l * &qc * l.transpose() * phi.transpose()
        };
        let mut sum = integrand(0.0) + integrand(tau);
        for k in 1..steps {
            let w = if k % 2 == 1 { 4.0 } else { 2.0 };
            sum += integrand(k as f64 * h) * w;
        }
        let numeric = sum * (h / 3.0);
        assert_relative_eq!(numeric, process_covariance(&qc, tau), epsilon = 1e-12);
    }

    #[test]
    fn interpolation_weights_are_the_top_rows_of_lambda_and_psi_for_any_qc() {
        let n = 4;
        for (seed, delta_t, tau) in [
            (1, 0.4, 0.1),
            (2, 0.2, 0.02),
            (3, 1.5, 1.4),
            (4, 0.05, 0.025),
        ] {
            let qc = random_spd(n, seed);
            let (lambda, psi) = interpolation(&qc, delta_t, tau).unwrap();
            let beta = interpolation_weights(delta_t, tau);
            let blocks = [
                lambda.view((0, 0), (n, n)),
                lambda.view((0, n), (n, n)),
                psi.view((0, 0), (n, n)),
                psi.view((0, n), (n, n)),
            ];
            for (k, block) in blocks.iter().enumerate() {
                let expected = DMatrix::<f64>::identity(n, n) * beta[k];
                let scale = 1.0 + beta[k].abs();
                assert!(
                    (block - expected).amax() < 1e-11 * scale,
                    "Δt {delta_t}, τ {tau}, block {k}: {block} vs β = {}",
                    beta[k]
                );
            }
        }
        // The ends: q(0) = q1 and q(Δt) = q2.
        let at = |tau| interpolation_weights(0.3, tau);
        assert_eq!(at(0.0), [1.0, 0.0, 0.0, 0.0]);
        let end = at(0.3);
        assert!((end[0]).abs() < 1e-15 && (end[1]).abs() < 1e-15);
        assert!((end[2] - 1.0).abs() < 1e-15 && end[3].abs() < 1e-15);
    }

    #[test]
    fn transition_composes_over_intervals() {
        let a = transition(3, 0.3);
        let b = transition(3, 0.5);
        assert_relative_eq!(&a * &b, transition(3, 0.8), epsilon = 1e-15);
    }

    #[test]
    fn prior_error_is_zero_on_constant_velocity_motion() {
        let q1 = DVector::from_vec(vec![0.1, -0.4]);
        let qd = DVector::from_vec(vec![1.5, 2.0]);
        let q2 = &q1 + &qd * 0.25;
        assert_relative_eq!(
            prior_error(0.25, &q1, &qd, &q2, &qd).amax(),
            0.0,
            epsilon = 1e-15
        );
    }

    #[test]
    fn spd_check_rejects_bad_matrices() {
        assert!(is_symmetric_positive_definite(&DMatrix::identity(3, 3)));
        assert!(!is_symmetric_positive_definite(&DMatrix::zeros(0, 0)));
        assert!(!is_symmetric_positive_definite(&DMatrix::from_row_slice(
            2,
            2,
            &[1.0, 0.5, 0.0, 1.0]
        )));
        assert!(!is_symmetric_positive_definite(&DMatrix::from_row_slice(
            2,
            2,
            &[1.0, 2.0, 2.0, 1.0]
        )));
        assert!(!is_symmetric_positive_definite(&DMatrix::from_row_slice(
            1,
            1,
            &[f64::NAN]
        )));
    }
}
