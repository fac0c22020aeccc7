//! The demonstration-based success score of a reproduction (the paper's pre-execution check):
//! how well the end effector's path agrees with what the learned prior predicts from the
//! trajectory's own first state, compared with how well the demonstrations themselves agree.
//!
//! The prediction from a first state x₀ is the prior conditioned on it: m_{i+1} = Φ_i m_i + u_i,
//! P_{i+1} = Φ_i P_i Φ_iᵀ + Q_i, with m₀ = x₀ and P₀ = 0. The score is the mean over states
//! i = 1..N of log N(p_i; m_i^p, P_i^pp), the position block. Conditioning on the first state
//! keeps a new start from counting against the reproduction, and the marginals see what the
//! skill is about: where the demonstrations go from where they start. A reproduction pushed off
//! the demonstrated motion in the constrained part of the skill (an obstacle in front of the box
//! to be closed) strays many standard deviations from it, far beyond any demonstration.
//!
//! P_i does not depend on x₀, so the demonstrations' scores and the trajectory's share one
//! sequence of factors. A trajectory passes when it scores at least as well as the worst
//! demonstration.

use super::CheckError;
use crate::skill::Skill;
use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// One trajectory's agreement with the skill.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Agreement {
    /// Mean log-density per state (higher is better).
    pub score: f64,
    /// Root mean square of the per-state Mahalanobis distances, standard deviations.
    pub rms_mahalanobis: f64,
    /// The state that strays most.
    pub worst_state: usize,
    /// Its Mahalanobis distance from the predicted position, standard deviations.
    pub worst_mahalanobis: f64,
}

/// One stored demonstration's agreement with the skill, by which a trajectory is judged.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DemoAgreement {
    /// The demonstration's name in the skill's training set.
    pub name: String,
    /// Its agreement (flattened into this object in the JSON report).
    #[serde(flatten)]
    pub agreement: Agreement,
}

/// The success check.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SuccessReport {
    /// The checked trajectory's agreement.
    pub trajectory: Agreement,
    /// The worst state's time, seconds.
    pub worst_time: f64,
    /// Every stored demonstration's agreement, in the skill's order.
    pub demonstrations: Vec<DemoAgreement>,
    /// The lowest demonstration score: the trajectory passes at or above it.
    pub threshold: f64,
    /// Whether the trajectory's score reaches `threshold`.
    pub pass: bool,
}

/// The prior's position covariances given the first state, factored once.
pub struct Predictor<'a> {
    skill: &'a Skill,
    /// Cholesky factors of P_i^pp, i = 1..N (index i − 1).
    position_covariances: Vec<Cholesky<f64, Dyn>>,
    /// Σ_i log det(2π P_i^pp) / 2, the normalisation part of the score's sum.
    half_log_normaliser: f64,
}

impl<'a> Predictor<'a> {
    /// Propagates the prior's covariance from P₀ = 0 and factors its position blocks; an error if
    /// one is not positive definite.
    pub fn new(skill: &'a Skill) -> Result<Self, CheckError> {
        let k = skill.dims();
        let n = skill.state_dim();
        let covariances = skill.propagate_covariance(DMatrix::zeros(n, n));
        let mut factors = Vec::with_capacity(skill.num_intervals());
        let mut half_log = 0.0;
        for (i, p) in covariances.iter().enumerate().skip(1) {
            let chol = Cholesky::new(p.view((0, 0), (k, k)).into_owned()).ok_or_else(|| {
                CheckError::Skill(format!(
                    "the prior's predicted position covariance at state {i} is not positive \
                     definite"
                ))
            })?;
            let log_det: f64 = chol.l().diagonal().iter().map(|d| 2.0 * d.ln()).sum();
            half_log += 0.5 * (log_det + k as f64 * (2.0 * std::f64::consts::PI).ln());
            factors.push(chol);
        }
        Ok(Predictor {
            skill,
            position_covariances: factors,
            half_log_normaliser: half_log,
        })
    }

    /// The agreement of workspace states X (2k × (N + 1), column i = [p_i; ṗ_i]).
    pub fn agreement(&self, states: &DMatrix<f64>) -> Result<Agreement, CheckError> {
        let skill = self.skill;
        let (k, num_states) = (skill.dims(), skill.num_states());
        if states.shape() != (skill.state_dim(), num_states) {
            return Err(CheckError::Skill(format!(
                "the trajectory has {} workspace states of {} values; the skill has {} of {}",
                states.ncols(),
                states.nrows(),
                num_states,
                skill.state_dim()
            )));
        }
        let mut mean: DVector<f64> = states.column(0).into_owned();
        let mut sum_sq = 0.0;
        let mut worst = (0, 0.0);
        for (i, (iv, chol)) in skill
            .intervals()
            .iter()
            .zip(&self.position_covariances)
            .enumerate()
        {
            mean = &iv.transition * &mean + &iv.bias;
            let e = states.column(i + 1).rows(0, k) - mean.rows(0, k);
            let z = chol
                .l()
                .solve_lower_triangular(&e)
                .expect("a Cholesky factor is invertible");
            let d2 = z.norm_squared();
            sum_sq += d2;
            if d2.sqrt() > worst.1 {
                worst = (i + 1, d2.sqrt());
            }
        }
        let count = skill.num_intervals() as f64;
        Ok(Agreement {
            score: -(0.5 * sum_sq + self.half_log_normaliser) / count,
            rms_mahalanobis: (sum_sq / count).sqrt(),
            worst_state: worst.0,
            worst_mahalanobis: worst.1,
        })
    }
}

/// Scores workspace states X against the skill and its stored demonstrations.
pub fn success(skill: &Skill, states: &DMatrix<f64>) -> Result<SuccessReport, CheckError> {
    let demos = skill.demonstrations().ok_or_else(|| {
        CheckError::Skill(
            "the skill file holds no demonstrations, so there is nothing to compare the \
             trajectory with; learn it with `clamp learn`, which stores them"
                .into(),
        )
    })?;
    let predictor = Predictor::new(skill)?;
    let trajectory = predictor.agreement(states)?;
    let mut demonstrations = Vec::with_capacity(demos.num_demos());
    for (name, x) in demos.names().iter().zip(demos.demos()) {
        demonstrations.push(DemoAgreement {
            name: name.clone(),
            agreement: predictor.agreement(x)?,
        });
    }
    let threshold = demonstrations
        .iter()
        .map(|d| d.agreement.score)
        .fold(f64::INFINITY, f64::min);
    Ok(SuccessReport {
        worst_time: trajectory.worst_state as f64 * skill.delta_t(),
        pass: trajectory.score >= threshold,
        trajectory,
        demonstrations,
        threshold,
    })
}
