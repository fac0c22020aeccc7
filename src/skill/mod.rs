//! A skill: the learned workspace trajectory prior of CLAMP (paper §4.3, docs/math.md §3). Learning
//! ([`mod@learn`]) fits a discrete linear time-varying SDE x_{i+1} = Φ_i x_i + u_i + w_i,
//! w_i ~ N(0, Q_i), x_0 ~ N(μ₀, Q₀), to demonstrations by ridge regression per interval; the
//! [`Skill`] is that model and the Gaussian-process prior it defines over the support states:
//! mean, marginal covariances, the exactly block-tridiagonal precision K⁻¹ = A⁻ᵀQ⁻¹A⁻¹,
//! sampling and log-likelihood. [`mod@file`] stores it as versioned JSON.
//! [`mod@obstacle_weights`] learns from demonstrations recorded among obstacles, down-weighting
//! the samples near them (CLAMP's obstacle-weighted prior).
//!
//! States are x = [p; ṗ] ∈ R²ᵏ (docs/math.md §1), support states i = 0..=N at t_i = i·Δt.

pub mod file;
pub mod learn;
pub mod obstacle_weights;
mod prior;
pub mod update;

pub use learn::{
    demonstrations_needed, learn, learn_weighted, Coupling, DemonstrationsNeeded, LearnSettings,
};
pub use obstacle_weights::{
    learn_obstacle_weighted, learn_recorded_in, obstacle_weights, DemoSceneFiles, DemoScenes,
    ObstacleWeighting, ObstacleWeights, RecordedScene,
};
pub use prior::{StandardNormal, SymmetricBlockTridiagonal};
pub use update::{update, LearningRecord, UpdateSettings};

use crate::demonstration::{DemonstrationError, TrainingSet};
use nalgebra::{Cholesky, DMatrix, DVector, Dyn};
use std::path::PathBuf;

/// Why a skill could not be learned, validated, read or written, or a trajectory does not fit it.
#[derive(Debug, thiserror::Error)]
pub enum SkillError {
    /// A learning setting or input that cannot be used.
    #[error("learning: {setting} = {value}: {reason}")]
    InvalidSetting {
        /// The setting's or input's name, e.g. `"lambda"`, `"weights"`, `"trajectory"`.
        setting: &'static str,
        /// The value given, formatted.
        value: String,
        /// Why it cannot be used.
        reason: String,
    },
    /// A skill (in memory or from a file) that breaks an invariant: `field` names the part, as
    /// in the skill file (`intervals[12].q`).
    #[error("skill: {field}: {reason}")]
    Invalid {
        /// The part at fault, as in the skill file, e.g. `intervals[12].q`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The training set could not be built or subset (see [`DemonstrationError`]).
    #[error(transparent)]
    Demonstrations(#[from] DemonstrationError),
    /// A skill file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The skill file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A skill file that was read but is not a valid skill; `source` says why.
    #[error("{}: {source}", path.display())]
    InFile {
        /// The skill file.
        path: PathBuf,
        /// The error in its contents (an [`SkillError::Invalid`], typically).
        #[source]
        source: Box<SkillError>,
    },
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SkillError {
    SkillError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}

/// The transition of interval i (from state i to i + 1) in the [p; ṗ] ordering: the mean moves
/// by x_{i+1} = Φ_i x_i + u_i, the noise has covariance Q_i. This is what a learned workspace
/// prior factor between states i and i + 1 needs (error Φ_i C(θ_i) − C(θ_{i+1}) + u_i, noise Q_i).
#[derive(Clone, Debug, PartialEq)]
pub struct Interval {
    /// Φ_i, 2k × 2k.
    pub transition: DMatrix<f64>,
    /// u_i, 2k.
    pub bias: DVector<f64>,
    /// Q_i, 2k × 2k, symmetric positive definite.
    pub noise: DMatrix<f64>,
}

/// A demonstration's own scores under the learned prior, for the success check of a reproduced
/// trajectory: its log-likelihood under the skill learned from all demonstrations, and under the
/// skill learned without it (`None` when too few demonstrations remain).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DemoScore {
    /// The demonstration's name ([`TrainingSet::names`]).
    pub name: String,
    /// log N(X; μ, K) of its aligned states X under the skill learned from all demonstrations
    /// (natural log; see [`Skill::log_likelihood`]).
    pub log_likelihood: f64,
    /// The same under the skill learned from the other demonstrations; `None` when too few
    /// remain to learn from.
    pub leave_one_out: Option<f64>,
}

/// What a skill is, in a few numbers: what `clamp learn --json` and `clamp prior --json` print
/// and the Python package's `Skill.summary()` returns.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SkillSummary {
    /// "per-axis" or "full".
    pub coupling: &'static str,
    /// How many demonstrations it was learned from.
    pub demonstrations: usize,
    /// N + 1.
    pub support_states: usize,
    /// N.
    pub intervals: usize,
    /// k, the workspace dimension.
    pub dims: usize,
    /// Δt, seconds.
    pub delta_t: f64,
    /// N·Δt, seconds.
    pub duration: f64,
    /// The ridge λ it was learned with.
    pub lambda: f64,
    /// Every demonstration's log-likelihood, and leave-one-out score where there is one.
    pub demo_scores: Vec<DemoScore>,
    /// What learning had to regularise.
    pub warnings: Vec<String>,
}

/// Everything a skill is made of, as plain data; [`Skill::from_parts`] validates it.
#[derive(Clone, Debug, PartialEq)]
pub struct SkillParts {
    /// k, the workspace dimension.
    pub dims: usize,
    /// Δt (s), the time between consecutive support states.
    pub delta_t: f64,
    /// The ridge λ it was learned with.
    pub lambda: f64,
    /// The coupling it was learned with (per axis or full).
    pub coupling: Coupling,
    /// How many demonstrations it was learned from.
    pub num_demos: usize,
    /// μ₀, 2k.
    pub initial_mean: DVector<f64>,
    /// Q₀, 2k × 2k.
    pub initial_covariance: DMatrix<f64>,
    /// N intervals.
    pub intervals: Vec<Interval>,
    /// One per demonstration (may be empty for a hand-made prior).
    pub demo_scores: Vec<DemoScore>,
    /// The aligned, resampled demonstrations it was learned from, for plots and later stages.
    pub demonstrations: Option<TrainingSet>,
    /// What learning had to regularise, as told to the user.
    pub warnings: Vec<String>,
    /// What adding demonstrations needs ([`update()`]); `None` for a version-1 skill file or a
    /// hand-made prior.
    pub record: Option<LearningRecord>,
}

/// A validated learned prior. Cheap queries; the Cholesky factors of Q₀ and every Q_i are kept.
#[derive(Clone, Debug)]
pub struct Skill {
    parts: SkillParts,
    initial_chol: Cholesky<f64, Dyn>,
    noise_chol: Vec<Cholesky<f64, Dyn>>,
}

/// Symmetric to a relative 1e-9, finite, and Cholesky-factorable.
fn spd_cholesky(m: &DMatrix<f64>, field: &str) -> Result<Cholesky<f64, Dyn>, SkillError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(invalid(field, "has a non-finite entry"));
    }
    let scale = m.amax().max(f64::MIN_POSITIVE);
    for r in 0..m.nrows() {
        for c in 0..r {
            if (m[(r, c)] - m[(c, r)]).abs() > 1e-9 * scale {
                return Err(invalid(
                    field,
                    format!(
                        "is not symmetric: [{r}][{c}] = {} but [{c}][{r}] = {}",
                        m[(r, c)],
                        m[(c, r)]
                    ),
                ));
            }
        }
    }
    let sym = (m + m.transpose()) * 0.5;
    Cholesky::new(sym).ok_or_else(|| invalid(field, "is not positive definite"))
}

impl Skill {
    /// Validates shapes (2k-vectors and 2k × 2k matrices, N ≥ 1 intervals), finiteness, Δt > 0,
    /// and that Q₀ and every Q_i are symmetric positive definite.
    pub fn from_parts(parts: SkillParts) -> Result<Self, SkillError> {
        let k = parts.dims;
        if k == 0 {
            return Err(invalid("dims", "must be at least 1"));
        }
        let n = 2 * k;
        if !(parts.delta_t.is_finite() && parts.delta_t > 0.0) {
            return Err(invalid(
                "delta_t",
                format!("{} must be finite and > 0", parts.delta_t),
            ));
        }
        if !(parts.lambda.is_finite() && parts.lambda >= 0.0) {
            return Err(invalid(
                "lambda",
                format!("{} must be finite and ≥ 0", parts.lambda),
            ));
        }
        if parts.intervals.is_empty() {
            return Err(invalid("intervals", "a skill needs at least one interval"));
        }
        let vector = |v: &DVector<f64>, field: &str| -> Result<(), SkillError> {
            if v.len() != n {
                return Err(invalid(
                    field,
                    format!("has {} entries, expected 2k = {n}", v.len()),
                ));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(invalid(field, "has a non-finite entry"));
            }
            Ok(())
        };
        let square = |m: &DMatrix<f64>, field: &str| -> Result<(), SkillError> {
            if m.shape() != (n, n) {
                return Err(invalid(
                    field,
                    format!(
                        "is {} × {}, expected 2k × 2k = {n} × {n}",
                        m.nrows(),
                        m.ncols()
                    ),
                ));
            }
            if m.iter().any(|x| !x.is_finite()) {
                return Err(invalid(field, "has a non-finite entry"));
            }
            Ok(())
        };
        vector(&parts.initial_mean, "initial_mean")?;
        square(&parts.initial_covariance, "initial_covariance")?;
        let initial_chol = spd_cholesky(&parts.initial_covariance, "initial_covariance")?;
        let mut noise_chol = Vec::with_capacity(parts.intervals.len());
        for (i, iv) in parts.intervals.iter().enumerate() {
            square(&iv.transition, &format!("intervals[{i}].phi"))?;
            vector(&iv.bias, &format!("intervals[{i}].u"))?;
            square(&iv.noise, &format!("intervals[{i}].q"))?;
            noise_chol.push(spd_cholesky(&iv.noise, &format!("intervals[{i}].q"))?);
        }
        for (m, s) in parts.demo_scores.iter().enumerate() {
            if !s.log_likelihood.is_finite() || s.leave_one_out.is_some_and(|v| !v.is_finite()) {
                return Err(invalid(
                    format!("demo_scores[{m}]"),
                    "scores must be finite",
                ));
            }
        }
        if let Some(d) = &parts.demonstrations {
            if d.dims() != k || d.num_intervals() != parts.intervals.len() {
                return Err(invalid(
                    "demonstrations",
                    format!(
                        "{} dimensions over {} intervals; the skill has {k} over {}",
                        d.dims(),
                        d.num_intervals(),
                        parts.intervals.len()
                    ),
                ));
            }
        }
        if let Some(r) = &parts.record {
            r.validate(k, parts.coupling, parts.intervals.len(), parts.num_demos)?;
        }
        Ok(Self {
            parts,
            initial_chol,
            noise_chol,
        })
    }

    /// The skill as plain data.
    pub fn parts(&self) -> &SkillParts {
        &self.parts
    }
    /// The skill as plain data, consuming it (for editing and [`Skill::from_parts`] again).
    pub fn into_parts(self) -> SkillParts {
        self.parts
    }
    /// k.
    pub fn dims(&self) -> usize {
        self.parts.dims
    }
    /// 2k, the size of a workspace state [p; ṗ].
    pub fn state_dim(&self) -> usize {
        2 * self.parts.dims
    }
    /// Δt (s), the time between consecutive support states.
    pub fn delta_t(&self) -> f64 {
        self.parts.delta_t
    }
    /// N.
    pub fn num_intervals(&self) -> usize {
        self.parts.intervals.len()
    }
    /// N + 1.
    pub fn num_states(&self) -> usize {
        self.parts.intervals.len() + 1
    }
    /// How many demonstrations it was learned from.
    pub fn num_demos(&self) -> usize {
        self.parts.num_demos
    }
    /// The ridge λ it was learned with.
    pub fn lambda(&self) -> f64 {
        self.parts.lambda
    }
    /// The coupling it was learned with.
    pub fn coupling(&self) -> Coupling {
        self.parts.coupling
    }
    /// μ₀.
    pub fn initial_mean(&self) -> &DVector<f64> {
        &self.parts.initial_mean
    }
    /// Q₀.
    pub fn initial_covariance(&self) -> &DMatrix<f64> {
        &self.parts.initial_covariance
    }
    /// Interval i, 0 ≤ i < N: Φ_i, u_i, Q_i.
    pub fn interval(&self, i: usize) -> &Interval {
        &self.parts.intervals[i]
    }
    /// All N intervals, in order.
    pub fn intervals(&self) -> &[Interval] {
        &self.parts.intervals
    }
    /// One score per demonstration learned from (empty for a hand-made prior).
    pub fn demo_scores(&self) -> &[DemoScore] {
        &self.parts.demo_scores
    }
    /// The aligned, resampled demonstrations it was learned from, when kept.
    pub fn demonstrations(&self) -> Option<&TrainingSet> {
        self.parts.demonstrations.as_ref()
    }
    /// What learning had to regularise, as told to the user.
    pub fn warnings(&self) -> &[String] {
        &self.parts.warnings
    }
    /// The skill with its demonstrations' scores and learning's warnings attached; scores were
    /// computed by learning from this very skill, so nothing needs re-validating but finiteness.
    pub(crate) fn with_scores(mut self, scores: Vec<DemoScore>, warnings: Vec<String>) -> Self {
        debug_assert!(scores.iter().all(|s| s.log_likelihood.is_finite()));
        self.parts.demo_scores = scores;
        self.parts.warnings = warnings;
        self
    }

    /// The skill in a few numbers ([`SkillSummary`]).
    pub fn summary(&self) -> SkillSummary {
        SkillSummary {
            coupling: self.coupling().name(),
            demonstrations: self.num_demos(),
            support_states: self.num_states(),
            intervals: self.num_intervals(),
            dims: self.dims(),
            delta_t: self.delta_t(),
            duration: self.delta_t() * self.num_intervals() as f64,
            lambda: self.lambda(),
            demo_scores: self.demo_scores().to_vec(),
            warnings: self.warnings().to_vec(),
        }
    }

    /// t_i = i·Δt for i = 0..=N.
    pub fn times(&self) -> Vec<f64> {
        (0..self.num_states())
            .map(|i| i as f64 * self.parts.delta_t)
            .collect()
    }
}
