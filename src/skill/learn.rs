//! Learning a skill from aligned demonstrations (paper §4.3, docs/math.md §3, CLAMP's
//! `updateParamsMLE`): per interval i, the ridge regression of x_{i+1} on [1; x_i] over the
//! demonstrations, with an unregularised bias, and the residual covariance.
//!
//! The regression is solved on weighted-centred data, which is the same estimator as the
//! augmented form A = (Y W Zᵀ)(Z W Zᵀ + λ·diag(0, 1, …))⁻¹ (the bias of a ridge regression with
//! unpenalised intercept is ȳ − Φ x̄) but far better conditioned when positions are metres and
//! velocities millimetres per second. Cost: O(N·k) solves of 2 × 2 systems (per axis) or O(N)
//! solves of 2k × 2k systems (full coupling).

use super::update::LearningRecord;
use super::{DemoScore, Interval, Skill, SkillError, SkillParts};
use crate::demonstration::TrainingSet;
use nalgebra::{Cholesky, DMatrix, DVector, Matrix2, Vector2};

/// How the coordinates of a state are coupled in the regression.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// One regression per axis a on [1, p^a, ṗ^a] (CLAMP's code): Φ_i and Q_i couple each
    /// position only with its own velocity.
    PerAxis,
    /// One regression on all 2k coordinates (the paper's eq. 12–13). Needs at least 4k + 1
    /// demonstrations for an identifiable noise covariance (see [`regression_shape`]).
    Full,
}

impl Coupling {
    /// Its name in skill files and reports: `"per-axis"` or `"full"`.
    pub fn name(self) -> &'static str {
        match self {
            Coupling::PerAxis => "per-axis",
            Coupling::Full => "full",
        }
    }
}

/// Learning settings; `Default` is CLAMP's (λ = 1e-10, per axis, 1e-12·I added to every
/// covariance) plus the regularisation of degenerate covariances described at `variance_floor`.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnSettings {
    /// Ridge λ on Φ (not on the bias u), ≥ 0.
    pub lambda: f64,
    /// Per-axis (CLAMP's code) or full (the paper's) regression.
    pub coupling: Coupling,
    /// Added to the diagonal of Q₀ and of every Q_i (CLAMP: 1e-12).
    pub jitter: f64,
    /// Degenerate-covariance floor, relative. A covariance is degenerate when the data cannot
    /// determine it: too few demonstrations (Q_i: fewer demonstrations of positive weight than
    /// regression parameters plus outputs, 3 + 2 per axis or (2k + 1) + 2k full, see
    /// [`regression_shape`]; Q₀: fewer than 2k + 1 demonstrations), or demonstrations that agree
    /// exactly (a residual variance of zero). Then
    /// `variance_floor` × var_c is added to its diagonal, var_c being the variance of coordinate
    /// c over all states of all demonstrations (the extent of the motion), and learning warns.
    /// Covariances the data do determine are left as CLAMP computes them, however small (real
    /// demonstrations have per-step noise many orders of magnitude below the motion's extent).
    /// 0 disables the floor (CLAMP: `jitter` only).
    pub variance_floor: f64,
    /// Also score every demonstration under the skill learned without it (M more fits).
    pub leave_one_out: bool,
}

impl Default for LearnSettings {
    fn default() -> Self {
        Self {
            lambda: 1e-10,
            coupling: Coupling::PerAxis,
            jitter: 1e-12,
            variance_floor: 1e-6,
            leave_one_out: true,
        }
    }
}

/// Learns a skill from the demonstrations with equal weights; see [`learn_weighted`].
pub fn learn(set: &TrainingSet, settings: &LearnSettings) -> Result<Skill, SkillError> {
    learn_inner(set, settings, None)
}

/// Learns a skill with per-sample weights: `weights[(m, i)]` ≥ 0 weighs demonstration m in the
/// regression of interval i (e.g. obstacle-weighted priors). The noise covariance is normalised
/// by ((Σw)² − Σw²)/Σw, which is M − 1 for equal weights. Every interval needs two demonstrations
/// of positive weight.
pub fn learn_weighted(
    set: &TrainingSet,
    settings: &LearnSettings,
    weights: &DMatrix<f64>,
) -> Result<Skill, SkillError> {
    learn_inner(set, settings, Some(weights))
}

fn learn_inner(
    set: &TrainingSet,
    settings: &LearnSettings,
    weights: Option<&DMatrix<f64>>,
) -> Result<Skill, SkillError> {
    check_settings(settings)?;
    if set.num_demos() < 2 {
        return Err(crate::demonstration::DemonstrationError::TooFewDemos {
            count: set.num_demos(),
        }
        .into());
    }
    if let Some(w) = weights {
        check_weights(set, w)?;
    }
    let full = fit(set, settings, weights, None)?;
    let record = LearningRecord::of_set(set, weights, settings);
    let shape = SkillShape {
        dims: set.dims(),
        delta_t: set.delta_t(),
        num_intervals: set.num_intervals(),
        num_demos: set.num_demos(),
    };
    skill_of_fit(&full, &shape, settings, Some((set, weights)), record)
}

/// The size of a skill being assembled.
pub(super) struct SkillShape {
    pub(super) dims: usize,
    pub(super) delta_t: f64,
    pub(super) num_intervals: usize,
    pub(super) num_demos: usize,
}

/// The skill of a fit, with its learning record, and, when the demonstrations (and their
/// weights) are given, their in-sample and leave-one-out scores.
pub(super) fn skill_of_fit(
    full: &Fit,
    shape: &SkillShape,
    settings: &LearnSettings,
    data: Option<(&TrainingSet, Option<&DMatrix<f64>>)>,
    record: LearningRecord,
) -> Result<Skill, SkillError> {
    let mut warnings = full.warnings(shape.dims, shape.num_intervals, settings);
    let skill = Skill::from_parts(SkillParts {
        dims: shape.dims,
        delta_t: shape.delta_t,
        lambda: settings.lambda,
        coupling: settings.coupling,
        num_demos: shape.num_demos,
        initial_mean: full.initial_mean.clone(),
        initial_covariance: full.initial_covariance.clone(),
        intervals: full
            .intervals
            .iter()
            .map(|f| f.assemble(shape.dims))
            .collect(),
        demo_scores: Vec::new(),
        demonstrations: data.map(|(set, _)| set.clone()),
        warnings: Vec::new(),
        record: Some(record),
    })?;
    let Some((set, weights)) = data else {
        warnings.push(
            "the skill does not keep its demonstrations, so it has no demonstration scores".into(),
        );
        return Ok(skill.with_scores(Vec::new(), warnings));
    };
    let loo = settings.leave_one_out && set.num_demos() > 2;
    let mut scores = Vec::with_capacity(set.num_demos());
    for m in 0..set.num_demos() {
        let leave_one_out = if loo {
            // The fit without demonstration m skips it in every sum: no copies of the data.
            // Weights can leave an interval with too few demonstrations once m is out: that
            // demonstration then has no leave-one-out score.
            match fit(set, settings, weights, Some(m)) {
                Ok(f) => Some(f.log_likelihood(set, m)).filter(|v| v.is_finite()),
                Err(_) => None,
            }
        } else {
            None
        };
        // The same number as `skill.log_likelihood`, from the fit's 2 × 2 blocks.
        let log_likelihood = full.log_likelihood(set, m);
        // Settings at the edge of floating point (a variance floor of 1e300) give covariances
        // whose densities are not numbers: refuse them here, as a skill file with such a score
        // would not load.
        if !log_likelihood.is_finite() {
            return Err(SkillError::Invalid {
                field: format!("demo_scores[{m}]"),
                reason: format!(
                    "demonstration {} has a log-likelihood of {log_likelihood} under the learned \
                     skill: lambda {} and variance_floor {} put its covariances out of \
                     floating-point range",
                    set.names()[m],
                    settings.lambda,
                    settings.variance_floor
                ),
            });
        }
        scores.push(DemoScore {
            name: set.names()[m].clone(),
            log_likelihood,
            leave_one_out,
        });
    }
    let missing = scores.iter().filter(|s| s.leave_one_out.is_none()).count();
    if loo && missing > 0 {
        warnings.push(format!(
            "{missing} demonstration(s) have no leave-one-out score: without them some interval \
             has fewer than 2 demonstrations of positive weight"
        ));
    }
    if settings.leave_one_out && !loo {
        warnings.push(format!(
            "leave-one-out scores need at least 3 demonstrations; with {} only in-sample \
             log-likelihoods are stored",
            set.num_demos()
        ));
    }
    Ok(skill.with_scores(scores, warnings))
}

pub(super) fn check_settings(s: &LearnSettings) -> Result<(), SkillError> {
    let bad = |setting: &'static str, value: f64, reason: &str| {
        Err(SkillError::InvalidSetting {
            setting,
            value: value.to_string(),
            reason: reason.into(),
        })
    };
    if !(s.lambda.is_finite() && s.lambda >= 0.0) {
        return bad("lambda", s.lambda, "must be finite and ≥ 0");
    }
    if !(s.jitter.is_finite() && s.jitter > 0.0) {
        return bad("jitter", s.jitter, "must be finite and > 0");
    }
    if !(s.variance_floor.is_finite() && s.variance_floor >= 0.0) {
        return bad("variance_floor", s.variance_floor, "must be finite and ≥ 0");
    }
    Ok(())
}

fn check_weights(set: &TrainingSet, w: &DMatrix<f64>) -> Result<(), SkillError> {
    let want = (set.num_demos(), set.num_intervals());
    let bad = |value: String, reason: String| {
        Err(SkillError::InvalidSetting {
            setting: "weights",
            value,
            reason,
        })
    };
    if w.shape() != want {
        return bad(
            format!("{} × {}", w.nrows(), w.ncols()),
            format!(
                "expected demonstrations × intervals = {} × {}",
                want.0, want.1
            ),
        );
    }
    for i in 0..want.1 {
        let mut positive = 0;
        for m in 0..want.0 {
            let v = w[(m, i)];
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    format!("[{m}][{i}] = {v}"),
                    "weights must be finite and ≥ 0".into(),
                );
            }
            positive += usize::from(v > 0.0);
        }
        if positive < 2 {
            return bad(
                format!("interval {i}"),
                format!("{positive} demonstration(s) of positive weight; at least 2 are needed"),
            );
        }
    }
    Ok(())
}

/// One interval's regression: per axis (2 × 2 blocks of the [p; ṗ] ordering) or coupled.
pub(super) enum IntervalFit {
    PerAxis(Vec<AxisFit>),
    Full(Interval),
}

pub(super) struct AxisFit {
    pub(super) phi: Matrix2<f64>,
    pub(super) u: Vector2<f64>,
    pub(super) q: Matrix2<f64>,
}

impl IntervalFit {
    pub(super) fn assemble(&self, k: usize) -> Interval {
        match self {
            IntervalFit::Full(iv) => iv.clone(),
            IntervalFit::PerAxis(axes) => {
                let n = 2 * k;
                let mut iv = Interval {
                    transition: DMatrix::zeros(n, n),
                    bias: DVector::zeros(n),
                    noise: DMatrix::zeros(n, n),
                };
                for (a, f) in axes.iter().enumerate() {
                    let idx = [a, k + a];
                    for r in 0..2 {
                        iv.bias[idx[r]] = f.u[r];
                        for c in 0..2 {
                            iv.transition[(idx[r], idx[c])] = f.phi[(r, c)];
                            iv.noise[(idx[r], idx[c])] = f.q[(r, c)];
                        }
                    }
                }
                iv
            }
        }
    }

    /// log N(x_{i+1} − Φ x_i − u; 0, Q) for states i, i + 1 of one demonstration.
    fn log_density(&self, set: &TrainingSet, m: usize, i: usize) -> f64 {
        let d = set.demo(m);
        match self {
            IntervalFit::Full(iv) => {
                let e = d.column(i + 1) - &iv.transition * d.column(i) - &iv.bias;
                match Cholesky::new(iv.noise.clone()) {
                    Some(c) => super::prior::gaussian_log_density(&c, &e),
                    None => f64::NAN,
                }
            }
            IntervalFit::PerAxis(axes) => {
                let k = axes.len();
                let mut ll = 0.0;
                for (a, f) in axes.iter().enumerate() {
                    let x = Vector2::new(d[(a, i)], d[(k + a, i)]);
                    let y = Vector2::new(d[(a, i + 1)], d[(k + a, i + 1)]);
                    let e = y - f.phi * x - f.u;
                    let det = f.q[(0, 0)] * f.q[(1, 1)] - f.q[(0, 1)] * f.q[(1, 0)];
                    let quad = (f.q[(1, 1)] * e[0] * e[0] - 2.0 * f.q[(0, 1)] * e[0] * e[1]
                        + f.q[(0, 0)] * e[1] * e[1])
                        / det;
                    ll += -0.5 * quad - 0.5 * det.ln() - (2.0 * std::f64::consts::PI).ln();
                }
                ll
            }
        }
    }
}

pub(super) struct Fit {
    pub(super) initial_mean: DVector<f64>,
    pub(super) initial_covariance: DMatrix<f64>,
    pub(super) intervals: Vec<IntervalFit>,
    pub(super) ridge: Tally,
    pub(super) floored: Tally,
    pub(super) initial_floored: bool,
    pub(super) demos: usize,
}

impl Fit {
    /// The log-likelihood of demonstration m under this fit.
    pub(super) fn log_likelihood(&self, set: &TrainingSet, m: usize) -> f64 {
        let e = set.state(m, 0) - &self.initial_mean;
        let mut ll = match Cholesky::new(self.initial_covariance.clone()) {
            Some(c) => super::prior::gaussian_log_density(&c, &e),
            None => f64::NAN,
        };
        for (i, f) in self.intervals.iter().enumerate() {
            ll += f.log_density(set, m, i);
        }
        ll
    }

    /// What the fit had to regularise, for a skill of `dims` dimensions over `intervals`.
    pub(super) fn warnings(&self, dims: usize, intervals: usize, s: &LearnSettings) -> Vec<String> {
        let n = 2 * dims;
        let demos = self.demos;
        let (params, outputs) = regression_shape(s.coupling, n);
        let mut warnings = Vec::new();
        let needed = demonstrations_needed(s.coupling, dims);
        if demos < params + outputs {
            warnings.push(format!(
                "{demos} demonstrations: the noise covariances Q_i are not identifiable from the \
                 data ({} residual degree(s) of freedom in each {} regression for {outputs} \
                 outputs) and come from the variance floor; {}",
                demos.saturating_sub(params),
                s.coupling.name(),
                needed.describe()
            ));
        }
        if self.ridge.count > 0 {
            warnings.push(format!(
                "{} regression(s) had features that did not vary across the demonstrations \
                 (first at {}); their ridge was raised to keep Φ_i finite",
                self.ridge.count,
                self.ridge.first.clone().unwrap_or_default()
            ));
        }
        if self.floored.count > 0 {
            warnings.push(format!(
                "{} of {} noise covariance block(s) were singular (first at {}): identical or too \
                 few demonstrations; raised by {:e} × each coordinate's variance over the \
                 demonstrations",
                self.floored.count,
                intervals
                    * if s.coupling == Coupling::PerAxis {
                        dims
                    } else {
                        1
                    },
                self.floored.first.clone().unwrap_or_default(),
                s.variance_floor
            ));
        }
        if self.initial_floored {
            warnings.push(if demos < needed.initial {
                format!(
                    "{demos} demonstrations: the first-state covariance Q₀ is not identifiable \
                     from the data ({demos} first states span at most {} of its {n} dimensions) \
                     and was raised by {:e} × each coordinate's variance over the \
                     demonstrations; {}",
                    demos - 1,
                    s.variance_floor,
                    needed.describe()
                )
            } else {
                format!(
                    "Q₀ was singular: the demonstrations' first states agree exactly in some \
                     coordinate; raised by {:e} × each coordinate's variance over the \
                     demonstrations",
                    s.variance_floor
                )
            });
        }
        warnings
    }
}

/// Counts a kind of regularisation and remembers where it first happened.
#[derive(Default)]
pub(super) struct Tally {
    count: usize,
    first: Option<String>,
}

impl Tally {
    pub(super) fn note(&mut self, at: impl FnOnce() -> String) {
        self.count += 1;
        if self.first.is_none() {
            self.first = Some(at());
        }
    }
}

/// var_c of every coordinate over all states of the demonstrations `used`.
pub(super) fn coordinate_variances(set: &TrainingSet, used: &[usize]) -> Vec<f64> {
    let n = 2 * set.dims();
    let count = (used.len() * set.num_states()) as f64;
    (0..n)
        .map(|c| {
            let mean = used.iter().map(|&m| set.demo(m).row(c).sum()).sum::<f64>() / count;
            used.iter()
                .map(|&m| {
                    set.demo(m)
                        .row(c)
                        .iter()
                        .map(|v| (v - mean).powi(2))
                        .sum::<f64>()
                })
                .sum::<f64>()
                / count
        })
        .collect()
}

/// How many demonstrations a fit needs before the data determine its covariances; with fewer,
/// learning still works but takes those covariances from the variance floor and warns. Every
/// message about the number of demonstrations states these two numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct DemonstrationsNeeded {
    /// The coupling the numbers are for.
    pub coupling: Coupling,
    /// k, the workspace dimension.
    pub dims: usize,
    /// For the noise covariances Q_i: parameters + outputs of one regression
    /// ([`regression_shape`]), 5 per axis, 4k + 1 with full coupling.
    pub noise: usize,
    /// For the first-state covariance Q₀ (2k × 2k, whatever the coupling): 2k + 1.
    pub initial: usize,
}

impl DemonstrationsNeeded {
    /// "a per-axis fit of 3-D demonstrations needs at least 5 demonstrations for its noise
    /// covariances Q_i and at least 7 (2k + 1) for its first-state covariance Q₀".
    pub fn describe(&self) -> String {
        format!(
            "a {} fit of {}-D demonstrations needs at least {} demonstrations for its noise \
             covariances Q_i and at least {} (2k + 1) for its first-state covariance Q₀",
            self.coupling.name(),
            self.dims,
            self.noise,
            self.initial
        )
    }
}

/// The demonstrations a fit of `dims`-D demonstrations with `coupling` needs
/// ([`DemonstrationsNeeded`]).
pub fn demonstrations_needed(coupling: Coupling, dims: usize) -> DemonstrationsNeeded {
    let (params, outputs) = regression_shape(coupling, 2 * dims);
    DemonstrationsNeeded {
        coupling,
        dims,
        noise: params + outputs,
        initial: 2 * dims + 1,
    }
}

/// (parameters, outputs) of one interval's regression: [1, p^a, ṗ^a] → [p^a, ṗ^a] per axis, or
/// [1, x] → x coupled, x having `n` = 2k coordinates.
///
/// The residuals r_m of a least-squares fit satisfy one normal equation per parameter
/// (Σ w_m r_m z_mᵀ = 0), so M demonstrations leave them M − parameters degrees of freedom, and
/// their covariance, outputs × outputs, has rank at most that: it is singular (only the jitter
/// keeps it invertible, with a condition number near 1e12) unless M ≥ parameters + outputs.
pub fn regression_shape(coupling: Coupling, n: usize) -> (usize, usize) {
    match coupling {
        Coupling::PerAxis => (3, 2),
        Coupling::Full => (n + 1, n),
    }
}

/// Whether a residual covariance is degenerate although enough demonstrations were given: some
/// coordinate's residual variance is zero to rounding (the demonstrations agree exactly there).
fn agrees_exactly(v: impl Fn(usize) -> f64, coords: &[usize], variances: &[f64]) -> bool {
    coords
        .iter()
        .enumerate()
        .any(|(j, &c)| v(j) <= 1e-20 * variances[c] || v(j) <= 0.0)
}

/// Whether the Gram matrix is too singular to solve: a conditional variance below 1e-13 of the
/// corresponding diagonal entry.
fn singular2(g: &Matrix2<f64>) -> bool {
    let d0 = g[(0, 0)];
    let d1 = g[(1, 1)] - g[(0, 1)] * g[(1, 0)] / d0;
    !(d0 > 0.0 && d1 > 1e-13 * g[(1, 1)] && d1.is_finite())
}

fn add_diagonal(q: &mut DMatrix<f64>, f: impl Fn(usize) -> f64) {
    for j in 0..q.nrows() {
        q[(j, j)] += f(j);
    }
}

/// Φ of one axis's regression from the weighted-centred scatters Σ w dx dxᵀ and Σ w dy dxᵀ:
/// Syx (Sxx + λI)⁻¹, the ridge raised (and `true` returned) where Sxx + λI is too singular.
pub(super) fn solve_axis(
    sxx: &Matrix2<f64>,
    syx: &Matrix2<f64>,
    lambda: f64,
) -> (Matrix2<f64>, bool) {
    let mut g = sxx + Matrix2::identity() * lambda;
    let mut raised = false;
    if singular2(&g) {
        let scale = sxx.trace() / 2.0;
        g = sxx + Matrix2::identity() * (lambda + 1e-10 * if scale > 0.0 { scale } else { 1.0 });
        raised = true;
    }
    let inv = g.try_inverse().unwrap_or_else(Matrix2::zeros);
    (syx * inv, raised)
}

/// Φ of the coupled regression of interval `i`, as [`solve_axis`].
pub(super) fn solve_full(
    sxx: &DMatrix<f64>,
    syx: &DMatrix<f64>,
    lambda: f64,
    i: usize,
) -> Result<(DMatrix<f64>, bool), SkillError> {
    let n = sxx.nrows();
    let mut g = sxx + DMatrix::identity(n, n) * lambda;
    let singular = |g: &DMatrix<f64>| match Cholesky::new(g.clone()) {
        None => true,
        Some(c) => {
            let l = c.l_dirty();
            (0..n).any(|j| !(l[(j, j)] * l[(j, j)] > 1e-13 * g[(j, j)]))
        }
    };
    let mut raised = false;
    if singular(&g) {
        let scale = sxx.trace() / n as f64;
        g = sxx
            + DMatrix::identity(n, n) * (lambda + 1e-10 * if scale > 0.0 { scale } else { 1.0 });
        raised = true;
    }
    let chol = Cholesky::new(g).ok_or_else(|| SkillError::InvalidSetting {
        setting: "lambda",
        value: lambda.to_string(),
        reason: format!("the regression of interval {i} cannot be solved"),
    })?;
    Ok((chol.solve(&syx.transpose()).transpose(), raised))
}

/// What turning a normalised residual covariance into a noise covariance Q_i needs: the jitter,
/// and the variance floor where the demonstrations cannot determine it.
pub(super) struct NoiseContext<'a> {
    /// Demonstrations of positive weight in the interval.
    pub(super) positive: usize,
    /// var_c of every coordinate over all states ([`coordinate_variances`]).
    pub(super) variances: &'a [f64],
    /// `variance_floor` × var_c.
    pub(super) floors: &'a [f64],
    pub(super) settings: &'a LearnSettings,
}

impl NoiseContext<'_> {
    /// Adds jitter and, for a degenerate covariance, the floor to one axis's 2 × 2 block (of
    /// coordinates `idx` = [p^a, ṗ^a]); returns whether it was floored.
    pub(super) fn finish_axis(&self, q: &mut Matrix2<f64>, idx: [usize; 2]) -> bool {
        let s = self.settings;
        let (params, outputs) = regression_shape(Coupling::PerAxis, 2);
        let degenerate =
            self.positive < params + outputs || agrees_exactly(|j| q[(j, j)], &idx, self.variances);
        q[(0, 0)] += s.jitter;
        q[(1, 1)] += s.jitter;
        let floored = degenerate && s.variance_floor > 0.0;
        if floored {
            q[(0, 0)] += self.floors[idx[0]];
            q[(1, 1)] += self.floors[idx[1]];
        }
        floored
    }

    /// The same for the coupled 2k × 2k covariance (symmetrised first).
    pub(super) fn finish_full(&self, q: &mut DMatrix<f64>) -> bool {
        let s = self.settings;
        let n = q.nrows();
        *q = (&*q + q.transpose()) * 0.5;
        let (params, outputs) = regression_shape(Coupling::Full, n);
        let all: Vec<usize> = (0..n).collect();
        let degenerate =
            self.positive < params + outputs || agrees_exactly(|j| q[(j, j)], &all, self.variances);
        add_diagonal(q, |_| s.jitter);
        let floored = degenerate && s.variance_floor > 0.0;
        if floored {
            add_diagonal(q, |j| self.floors[j]);
        }
        floored
    }
}

/// Adds jitter and, where `demos` first states cannot determine it, the floor to Q₀; returns
/// whether it was floored.
pub(super) fn finish_initial(
    q0: &mut DMatrix<f64>,
    demos: usize,
    variances: &[f64],
    floors: &[f64],
    s: &LearnSettings,
) -> bool {
    let n = q0.nrows();
    let all: Vec<usize> = (0..n).collect();
    let q0_degenerate = demos < n + 1 || agrees_exactly(|j| q0[(j, j)], &all, variances);
    add_diagonal(q0, |_| s.jitter);
    let initial_floored = q0_degenerate && s.variance_floor > 0.0;
    if initial_floored {
        add_diagonal(q0, |j| floors[j]);
    }
    initial_floored
}

/// Fits every interval and the initial state over the demonstrations, leaving out `exclude`.
pub(super) fn fit(
    set: &TrainingSet,
    s: &LearnSettings,
    weights: Option<&DMatrix<f64>>,
    exclude: Option<usize>,
) -> Result<Fit, SkillError> {
    let k = set.dims();
    let n = 2 * k;
    let used: Vec<usize> = (0..set.num_demos())
        .filter(|&m| Some(m) != exclude)
        .collect();
    let demos = used.len();
    let weight = |m: usize, i: usize| weights.map_or(1.0, |w| w[(m, i)]);
    let variances = coordinate_variances(set, &used);
    let floors: Vec<f64> = variances.iter().map(|v| v * s.variance_floor).collect();
    let mut ridge = Tally::default();
    let mut floored = Tally::default();
    let mut intervals = Vec::with_capacity(set.num_intervals());
    for i in 0..set.num_intervals() {
        let (mut wsum, mut w2, mut positive) = (0.0, 0.0, 0usize);
        for &m in &used {
            let w = weight(m, i);
            wsum += w;
            w2 += w * w;
            positive += usize::from(w > 0.0);
        }
        if positive < 2 {
            return Err(SkillError::InvalidSetting {
                setting: "weights",
                value: format!("interval {i}"),
                reason: format!(
                    "{positive} demonstration(s) of positive weight; at least 2 are needed"
                ),
            });
        }
        let norm = (wsum * wsum - w2) / wsum;
        let fitted = match s.coupling {
            Coupling::PerAxis => {
                let mut axes = Vec::with_capacity(k);
                for a in 0..k {
                    let idx = [a, k + a];
                    let x = |m: usize| Vector2::new(set.demo(m)[(a, i)], set.demo(m)[(k + a, i)]);
                    let y = |m: usize| {
                        Vector2::new(set.demo(m)[(a, i + 1)], set.demo(m)[(k + a, i + 1)])
                    };
                    let (mut xbar, mut ybar) = (Vector2::zeros(), Vector2::zeros());
                    for &m in &used {
                        let w = weight(m, i);
                        xbar += x(m) * w;
                        ybar += y(m) * w;
                    }
                    xbar /= wsum;
                    ybar /= wsum;
                    let (mut sxx, mut syx) = (Matrix2::zeros(), Matrix2::zeros());
                    for &m in &used {
                        let w = weight(m, i);
                        let (dx, dy) = (x(m) - xbar, y(m) - ybar);
                        sxx += dx * dx.transpose() * w;
                        syx += dy * dx.transpose() * w;
                    }
                    let (phi, raised) = solve_axis(&sxx, &syx, s.lambda);
                    if raised {
                        ridge.note(|| format!("interval {i}, axis {a}"));
                    }
                    let u = ybar - phi * xbar;
                    let mut q = Matrix2::zeros();
                    for &m in &used {
                        let r = y(m) - phi * x(m) - u;
                        q += r * r.transpose() * weight(m, i);
                    }
                    q /= norm;
                    let noise = NoiseContext {
                        positive,
                        variances: &variances,
                        floors: &floors,
                        settings: s,
                    };
                    if noise.finish_axis(&mut q, idx) {
                        floored.note(|| format!("interval {i}, axis {a}"));
                    }
                    axes.push(AxisFit { phi, u, q });
                }
                IntervalFit::PerAxis(axes)
            }
            Coupling::Full => {
                let mut xbar = DVector::zeros(n);
                let mut ybar = DVector::zeros(n);
                for &m in &used {
                    let w = weight(m, i);
                    xbar += set.state(m, i) * w;
                    ybar += set.state(m, i + 1) * w;
                }
                xbar /= wsum;
                ybar /= wsum;
                let mut sxx = DMatrix::zeros(n, n);
                let mut syx = DMatrix::zeros(n, n);
                for &m in &used {
                    let w = weight(m, i);
                    let dx = set.state(m, i) - &xbar;
                    let dy = set.state(m, i + 1) - &ybar;
                    sxx += &dx * dx.transpose() * w;
                    syx += &dy * dx.transpose() * w;
                }
                let (phi, raised) = solve_full(&sxx, &syx, s.lambda, i)?;
                if raised {
                    ridge.note(|| format!("interval {i}"));
                }
                let u = &ybar - &phi * &xbar;
                let mut q = DMatrix::zeros(n, n);
                for &m in &used {
                    let r = set.state(m, i + 1) - &phi * set.state(m, i) - &u;
                    q += &r * r.transpose() * weight(m, i);
                }
                q /= norm;
                let noise = NoiseContext {
                    positive,
                    variances: &variances,
                    floors: &floors,
                    settings: s,
                };
                if noise.finish_full(&mut q) {
                    floored.note(|| format!("interval {i}"));
                }
                IntervalFit::Full(Interval {
                    transition: phi,
                    bias: u,
                    noise: q,
                })
            }
        };
        intervals.push(fitted);
    }

    // μ₀ and Q₀: the mean and covariance of the first states (unweighted, as CLAMP).
    let mut mu0 = DVector::zeros(n);
    for &m in &used {
        mu0 += set.state(m, 0);
    }
    mu0 /= demos as f64;
    let mut q0 = DMatrix::zeros(n, n);
    for &m in &used {
        let d = set.state(m, 0) - &mu0;
        q0 += &d * d.transpose();
    }
    q0 /= (demos - 1) as f64;
    let initial_floored = finish_initial(&mut q0, demos, &variances, &floors, s);
    Ok(Fit {
        initial_mean: mu0,
        initial_covariance: q0,
        intervals,
        ridge,
        floored,
        initial_floored,
        demos,
    })
}
