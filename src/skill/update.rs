//! Adding demonstrations to a learned skill by Bayesian linear regression (CLAMP's
//! `updateParamsBLR`, docs/math.md §3.4).
//!
//! Per interval and regression block (one axis's [p, ṗ], or all 2k coordinates when coupled),
//! a conjugate matrix-normal–inverse-Wishart prior on the augmented regression
//! y = A z + w, z = [1; x], A = [u Φ], updated by weighted data, has the posterior
//! K = Z W Zᵀ + K₀, M = (Y W Zᵀ + M₀K₀) K⁻¹, S = Y W Yᵀ + M₀K₀M₀ᵀ − M K Mᵀ + S₀. With the flat prior
//! M₀ = 0, K₀ = λ·diag(0, I), S₀ = 0, M is clamp's ridge estimate with unpenalised intercept and
//! S is its residual scatter Σ w r rᵀ, so an update equals learning from all demonstrations at
//! once. What a skill keeps for this ([`LearningRecord`]) are the sums these need, per block, in
//! a form that stays well conditioned when positions are metres and velocities millimetres per
//! second: Σw, Σw², the weighted means of x and y, and the square root R of their joint scatter
//! about the means (RᵀR = Σ w [dx; dy][dx; dy]ᵀ), from which the residual scatter of any Φ is a
//! sum of squares rather than a difference of large numbers.

use super::learn::{
    finish_initial, solve_axis, solve_full, AxisFit, Fit, IntervalFit, LearnSettings, SkillShape,
    Tally,
};
use super::{Coupling, Interval, Skill, SkillError};
use crate::demonstration::{Clock, TrainingSet};
use nalgebra::{DMatrix, DVector, Matrix2, Vector2};

/// The weighted sums of one regression block over the demonstrations of one interval: inputs x
/// (the block's d coordinates of state i), outputs y (of state i + 1), weights w.
#[derive(Clone, Debug, PartialEq)]
pub struct RegressionStatistics {
    /// Σ w.
    pub weight: f64,
    /// Σ w².
    pub weight_squared: f64,
    /// How many demonstrations have w > 0.
    pub positive: usize,
    /// x̄ = Σ w x / Σ w.
    pub x_mean: DVector<f64>,
    /// ȳ = Σ w y / Σ w.
    pub y_mean: DVector<f64>,
    /// R, 2d × 2d upper triangular, with RᵀR = Σ w [x − x̄; y − ȳ][x − x̄; y − ȳ]ᵀ: the square
    /// root of the joint scatter, from which the residual scatter of any Φ follows without the
    /// cancellation of Σ w y yᵀ − ….
    pub root: DMatrix<f64>,
}

/// The 2d × 2d triangular factor R of the QR decomposition of `rows` (at least 2d of them).
fn triangular(rows: DMatrix<f64>) -> DMatrix<f64> {
    rows.qr().r()
}

impl RegressionStatistics {
    /// The sums over samples (x, y, w) of d coordinates each.
    pub fn of_samples(samples: &[(DVector<f64>, DVector<f64>, f64)], d: usize) -> Self {
        let mut s = Self {
            weight: 0.0,
            weight_squared: 0.0,
            positive: 0,
            x_mean: DVector::zeros(d),
            y_mean: DVector::zeros(d),
            root: DMatrix::zeros(2 * d, 2 * d),
        };
        for (x, y, w) in samples {
            s.weight += w;
            s.weight_squared += w * w;
            s.positive += usize::from(*w > 0.0);
            s.x_mean += x * *w;
            s.y_mean += y * *w;
        }
        if s.weight <= 0.0 {
            s.x_mean.fill(0.0);
            s.y_mean.fill(0.0);
            return s;
        }
        s.x_mean /= s.weight;
        s.y_mean /= s.weight;
        // √w_m [x_m − x̄; y_m − ȳ]ᵀ as rows, above 2d zero rows so that R is square.
        let mut rows = DMatrix::zeros(samples.len() + 2 * d, 2 * d);
        for (m, (x, y, w)) in samples.iter().enumerate() {
            let sw = w.sqrt();
            for c in 0..d {
                rows[(m, c)] = sw * (x[c] - s.x_mean[c]);
                rows[(m, d + c)] = sw * (y[c] - s.y_mean[c]);
            }
        }
        s.root = triangular(rows);
        s
    }

    fn dim(&self) -> usize {
        self.x_mean.len()
    }

    /// Σ w (x − x̄)(x − x̄)ᵀ.
    pub fn sxx(&self) -> DMatrix<f64> {
        let r = self.root.columns(0, self.dim());
        r.transpose() * r
    }

    /// Σ w (y − ȳ)(x − x̄)ᵀ.
    pub fn syx(&self) -> DMatrix<f64> {
        let d = self.dim();
        self.root.columns(d, d).transpose() * self.root.columns(0, d)
    }

    /// Σ w r rᵀ with r = (y − ȳ) − Φ (x − x̄): GᵀG with G = R [−Φᵀ; I], a sum of squares.
    pub fn residual_at(&self, phi: &DMatrix<f64>) -> DMatrix<f64> {
        let d = self.dim();
        let g = self.root.columns(d, d) - self.root.columns(0, d) * phi.transpose();
        g.transpose() * g
    }

    /// The sums over both sets of samples: the scatters add, plus the between-means term
    /// Σw_a Σw_b / (Σw_a + Σw_b) · δ δᵀ (the parallel-variance formula), all in square-root form.
    pub fn merged(&self, other: &Self) -> Self {
        let positive = self.positive + other.positive;
        if other.weight <= 0.0 {
            return Self {
                positive,
                ..self.clone()
            };
        }
        if self.weight <= 0.0 {
            return Self {
                positive,
                ..other.clone()
            };
        }
        let d = self.dim();
        let weight = self.weight + other.weight;
        let dx = &other.x_mean - &self.x_mean;
        let dy = &other.y_mean - &self.y_mean;
        let f = (self.weight * other.weight / weight).sqrt();
        let mut rows = DMatrix::zeros(4 * d + 1, 2 * d);
        rows.rows_mut(0, 2 * d).copy_from(&self.root);
        rows.rows_mut(2 * d, 2 * d).copy_from(&other.root);
        for c in 0..d {
            rows[(4 * d, c)] = f * dx[c];
            rows[(4 * d, d + c)] = f * dy[c];
        }
        Self {
            weight,
            weight_squared: self.weight_squared + other.weight_squared,
            positive,
            x_mean: &self.x_mean + &dx * (other.weight / weight),
            y_mean: &self.y_mean + &dy * (other.weight / weight),
            root: triangular(rows),
        }
    }
}

/// The count, mean and scatter Σ (v − v̄)(v − v̄)ᵀ of a set of vectors (unweighted).
#[derive(Clone, Debug, PartialEq)]
pub struct Moments {
    /// How many vectors.
    pub count: usize,
    /// Their mean.
    pub mean: DVector<f64>,
    /// Σ (v − v̄)(v − v̄)ᵀ.
    pub scatter: DMatrix<f64>,
}

impl Moments {
    fn of(vectors: &[DVector<f64>], n: usize) -> Self {
        let mut mean = DVector::zeros(n);
        for v in vectors {
            mean += v;
        }
        if !vectors.is_empty() {
            mean /= vectors.len() as f64;
        }
        let mut scatter = DMatrix::zeros(n, n);
        for v in vectors {
            let d = v - &mean;
            scatter += &d * d.transpose();
        }
        Self {
            count: vectors.len(),
            mean,
            scatter,
        }
    }

    fn merged(&self, other: &Self) -> Self {
        if other.count == 0 {
            return self.clone();
        }
        if self.count == 0 {
            return other.clone();
        }
        let (a, b) = (self.count as f64, other.count as f64);
        let d = &other.mean - &self.mean;
        Self {
            count: self.count + other.count,
            mean: &self.mean + &d * (b / (a + b)),
            scatter: &self.scatter + &other.scatter + &d * d.transpose() * (a * b / (a + b)),
        }
    }
}

/// What a learned skill keeps so that demonstrations can be added to it ([`update`]): the
/// settings it was learned with beyond λ and the coupling, the demonstrations' weights, the
/// clock they were prepared onto, and the sufficient statistics of every fit.
#[derive(Clone, Debug, PartialEq)]
pub struct LearningRecord {
    /// [`LearnSettings::jitter`].
    pub jitter: f64,
    /// [`LearnSettings::variance_floor`].
    pub variance_floor: f64,
    /// The per-sample weights (demonstrations × intervals) when learned with weights; `None`:
    /// all 1.
    pub weights: Option<DMatrix<f64>>,
    /// How the demonstrations were aligned, for preparing new ones onto the same support
    /// states; `None` when the skill was learned from a training set built in code.
    pub clock: Option<Clock>,
    /// The first states (for μ₀ and Q₀).
    pub initial: Moments,
    /// All states of all demonstrations (for the variance floor's var_c).
    pub coordinates: Moments,
    /// Per interval, its regression blocks: k per axis, or one coupled.
    pub intervals: Vec<Vec<RegressionStatistics>>,
}

/// The coordinates of regression block `b` of a state with k = `dims`.
fn block_coords(coupling: Coupling, dims: usize, b: usize) -> Vec<usize> {
    match coupling {
        Coupling::PerAxis => vec![b, dims + b],
        Coupling::Full => (0..2 * dims).collect(),
    }
}

fn num_blocks(coupling: Coupling, dims: usize) -> usize {
    match coupling {
        Coupling::PerAxis => dims,
        Coupling::Full => 1,
    }
}

/// The statistics of `set` (weights `weights`, all 1 when `None`): intervals, first states and
/// all states.
fn accumulate(
    set: &TrainingSet,
    weights: Option<&DMatrix<f64>>,
    coupling: Coupling,
) -> (Vec<Vec<RegressionStatistics>>, Moments, Moments) {
    let k = set.dims();
    let n = 2 * k;
    let intervals = (0..set.num_intervals())
        .map(|i| {
            (0..num_blocks(coupling, k))
                .map(|b| {
                    let coords = block_coords(coupling, k, b);
                    let pick = |m: usize, j: usize| {
                        DVector::from_iterator(
                            coords.len(),
                            coords.iter().map(|&c| set.demo(m)[(c, j)]),
                        )
                    };
                    let samples: Vec<_> = (0..set.num_demos())
                        .map(|m| {
                            (
                                pick(m, i),
                                pick(m, i + 1),
                                weights.map_or(1.0, |w| w[(m, i)]),
                            )
                        })
                        .collect();
                    RegressionStatistics::of_samples(&samples, coords.len())
                })
                .collect()
        })
        .collect();
    let first: Vec<DVector<f64>> = (0..set.num_demos())
        .map(|m| set.state(m, 0).into_owned())
        .collect();
    let all: Vec<DVector<f64>> = set
        .demos()
        .iter()
        .flat_map(|d| d.column_iter().map(|c| c.into_owned()))
        .collect();
    (intervals, Moments::of(&first, n), Moments::of(&all, n))
}

impl LearningRecord {
    /// The record of learning from `set`.
    pub(super) fn of_set(
        set: &TrainingSet,
        weights: Option<&DMatrix<f64>>,
        settings: &LearnSettings,
    ) -> Self {
        let (intervals, initial, coordinates) = accumulate(set, weights, settings.coupling);
        Self {
            jitter: settings.jitter,
            variance_floor: settings.variance_floor,
            weights: weights.cloned(),
            clock: None,
            initial,
            coordinates,
            intervals,
        }
    }

    /// Checks the record against its skill's shape; `field` names the part at fault as in the
    /// skill file (`learning.intervals[3][1].sxx`).
    pub(super) fn validate(
        &self,
        dims: usize,
        coupling: Coupling,
        num_intervals: usize,
        num_demos: usize,
    ) -> Result<(), SkillError> {
        let bad = |field: String, reason: String| {
            Err(super::invalid(format!("learning.{field}"), reason))
        };
        let n = 2 * dims;
        if !(self.jitter.is_finite() && self.jitter > 0.0) {
            return bad(
                "jitter".into(),
                format!("{} must be finite and > 0", self.jitter),
            );
        }
        if !(self.variance_floor.is_finite() && self.variance_floor >= 0.0) {
            return bad(
                "variance_floor".into(),
                format!("{} must be finite and ≥ 0", self.variance_floor),
            );
        }
        if let Some(w) = &self.weights {
            if w.shape() != (num_demos, num_intervals) {
                return bad(
                    "weights".into(),
                    format!(
                        "{} × {}, expected demonstrations × intervals = {num_demos} × {num_intervals}",
                        w.nrows(),
                        w.ncols()
                    ),
                );
            }
            if w.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return bad("weights".into(), "weights must be finite and ≥ 0".into());
            }
        }
        if let Some(c) = &self.clock {
            if c.reference.dims() != dims || c.num_states != num_intervals + 1 {
                return bad(
                    "alignment".into(),
                    format!(
                        "a reference of {} dimension(s) onto {} support states; the skill has {dims} \
                         and {}",
                        c.reference.dims(),
                        c.num_states,
                        num_intervals + 1
                    ),
                );
            }
        }
        let moments = |m: &Moments, field: &str, count: usize| {
            if m.count != count {
                return bad(
                    format!("{field}.count"),
                    format!("is {}, expected {count}", m.count),
                );
            }
            if m.mean.len() != n || m.scatter.shape() != (n, n) {
                return bad(field.into(), format!("expected 2k = {n} coordinates"));
            }
            if m.mean
                .iter()
                .chain(m.scatter.iter())
                .any(|v| !v.is_finite())
            {
                return bad(field.into(), "has a non-finite entry".into());
            }
            Ok(())
        };
        moments(&self.initial, "initial", num_demos)?;
        moments(
            &self.coordinates,
            "coordinates",
            num_demos * (num_intervals + 1),
        )?;
        if self.intervals.len() != num_intervals {
            return bad(
                "intervals".into(),
                format!(
                    "{} entries, expected N = {num_intervals}",
                    self.intervals.len()
                ),
            );
        }
        let blocks = num_blocks(coupling, dims);
        let d = block_coords(coupling, dims, 0).len();
        for (i, iv) in self.intervals.iter().enumerate() {
            if iv.len() != blocks {
                return bad(
                    format!("intervals[{i}]"),
                    format!(
                        "{} blocks, expected {blocks} for {} coupling",
                        iv.len(),
                        coupling.name()
                    ),
                );
            }
            for (b, s) in iv.iter().enumerate() {
                let field = format!("intervals[{i}][{b}]");
                let shapes_ok =
                    s.x_mean.len() == d && s.y_mean.len() == d && s.root.shape() == (2 * d, 2 * d);
                if !shapes_ok {
                    return bad(field, format!("expected {d} coordinates per block"));
                }
                let values = [s.weight, s.weight_squared]
                    .into_iter()
                    .chain(s.x_mean.iter().copied())
                    .chain(s.y_mean.iter().copied())
                    .chain(s.root.iter().copied());
                if values.into_iter().any(|v| !v.is_finite()) || s.weight < 0.0 {
                    return bad(field, "has a non-finite or negative weight entry".into());
                }
                if s.positive > num_demos {
                    return bad(
                        format!("{field}.positive"),
                        format!(
                            "is {}, but the skill has {num_demos} demonstrations",
                            s.positive
                        ),
                    );
                }
            }
        }
        Ok(())
    }
}

/// How demonstrations are added ([`update`]); the learning settings themselves come from the
/// skill.
#[derive(Clone, Debug, PartialEq)]
pub struct UpdateSettings {
    /// Also score every demonstration under the skill learned without it.
    pub leave_one_out: bool,
}

impl Default for UpdateSettings {
    fn default() -> Self {
        Self {
            leave_one_out: true,
        }
    }
}

/// The error for a skill that cannot be updated.
fn not_updatable() -> SkillError {
    super::invalid(
        "learning",
        "the skill has no learning statistics (a version-1 skill file, an obstacle-weighted \
         skill, or a prior not learned by clamp), so demonstrations cannot be added to it; learn \
         it again from all its demonstrations with this clamp",
    )
}

/// Adds demonstrations to a learned skill: their statistics are added to the skill's
/// ([`LearningRecord`]) and Φ_i, u_i, Q_i, μ₀, Q₀, the warnings and, when the skill keeps its
/// demonstrations, every demonstration's scores are computed again from the sums. The result
/// equals learning from all demonstrations at once (to rounding), in whatever order they were
/// added. `new` must be on the skill's support states (see
/// [`crate::demonstration::prepare_onto`]); `weights[(m, i)]` ≥ 0 weighs new demonstration m
/// in interval i (all 1 when `None`), as [`super::learn_weighted`]'s.
pub fn update(
    skill: &Skill,
    new: &TrainingSet,
    weights: Option<&DMatrix<f64>>,
    settings: &UpdateSettings,
) -> Result<Skill, SkillError> {
    let record = skill.parts().record.as_ref().ok_or_else(not_updatable)?;
    let mismatch = |what: String, want: String| SkillError::InvalidSetting {
        setting: "demonstrations",
        value: what,
        reason: format!("the skill has {want}"),
    };
    if new.dims() != skill.dims() {
        return Err(mismatch(
            format!("{} position dimension(s)", new.dims()),
            format!("{}", skill.dims()),
        ));
    }
    if new.num_states() != skill.num_states() {
        return Err(mismatch(
            format!("{} support states", new.num_states()),
            format!(
                "{}; prepare them onto the skill's clock",
                skill.num_states()
            ),
        ));
    }
    if (new.delta_t() - skill.delta_t()).abs() > 1e-9 * skill.delta_t() {
        return Err(mismatch(
            format!("Δt = {}", new.delta_t()),
            format!(
                "Δt = {}; prepare them onto the skill's clock",
                skill.delta_t()
            ),
        ));
    }
    if let Some(w) = weights {
        let want = (new.num_demos(), new.num_intervals());
        if w.shape() != want {
            return Err(SkillError::InvalidSetting {
                setting: "weights",
                value: format!("{} × {}", w.nrows(), w.ncols()),
                reason: format!(
                    "expected new demonstrations × intervals = {} × {}",
                    want.0, want.1
                ),
            });
        }
        if let Some(((m, i), v)) = w
            .iter()
            .enumerate()
            .map(|(j, v)| ((j % want.0, j / want.0), *v))
            .find(|(_, v)| !(v.is_finite() && *v >= 0.0))
        {
            return Err(SkillError::InvalidSetting {
                setting: "weights",
                value: format!("[{m}][{i}] = {v}"),
                reason: "weights must be finite and ≥ 0".into(),
            });
        }
    }
    let learn = LearnSettings {
        lambda: skill.lambda(),
        coupling: skill.coupling(),
        jitter: record.jitter,
        variance_floor: record.variance_floor,
        leave_one_out: settings.leave_one_out,
    };
    let (added, initial, coordinates) = accumulate(new, weights, learn.coupling);
    let merged: Vec<Vec<RegressionStatistics>> = record
        .intervals
        .iter()
        .zip(&added)
        .map(|(old, new)| old.iter().zip(new).map(|(a, b)| a.merged(b)).collect())
        .collect();
    let initial = record.initial.merged(&initial);
    let coordinates = record.coordinates.merged(&coordinates);
    let fit = solve(&merged, &initial, &coordinates, &learn, skill.dims())?;
    let num_demos = skill.num_demos() + new.num_demos();
    let all_weights = match (&record.weights, weights) {
        (None, None) => None,
        (old, new_w) => {
            let n = skill.num_intervals();
            let old = old
                .clone()
                .unwrap_or_else(|| DMatrix::from_element(skill.num_demos(), n, 1.0));
            let new_w = new_w
                .cloned()
                .unwrap_or_else(|| DMatrix::from_element(new.num_demos(), n, 1.0));
            Some(DMatrix::from_fn(num_demos, n, |m, i| {
                if m < old.nrows() {
                    old[(m, i)]
                } else {
                    new_w[(m - old.nrows(), i)]
                }
            }))
        }
    };
    let union = match skill.demonstrations() {
        Some(old) => Some(old.concat(new)?),
        None => None,
    };
    let record = LearningRecord {
        jitter: record.jitter,
        variance_floor: record.variance_floor,
        weights: all_weights,
        clock: record.clock.clone(),
        initial,
        coordinates,
        intervals: merged,
    };
    let shape = SkillShape {
        dims: skill.dims(),
        delta_t: skill.delta_t(),
        num_intervals: skill.num_intervals(),
        num_demos,
    };
    let weights_copy = record.weights.clone();
    let data = union.as_ref().map(|set| (set, weights_copy.as_ref()));
    super::learn::skill_of_fit(&fit, &shape, &learn, data, record)
}

/// Φ_i, u_i, Q_i, μ₀ and Q₀ from summed statistics, as [`super::learn`]'s batch fit computes
/// them from the data.
fn solve(
    blocks: &[Vec<RegressionStatistics>],
    initial: &Moments,
    coordinates: &Moments,
    s: &LearnSettings,
    k: usize,
) -> Result<Fit, SkillError> {
    let variances: Vec<f64> = (0..2 * k)
        .map(|c| coordinates.scatter[(c, c)] / coordinates.count as f64)
        .collect();
    let floors: Vec<f64> = variances.iter().map(|v| v * s.variance_floor).collect();
    let mut ridge = Tally::default();
    let mut floored = Tally::default();
    let mut fits = Vec::with_capacity(blocks.len());
    for (i, iv) in blocks.iter().enumerate() {
        let positive = iv[0].positive;
        if positive < 2 {
            return Err(SkillError::InvalidSetting {
                setting: "weights",
                value: format!("interval {i}"),
                reason: format!(
                    "{positive} demonstration(s) of positive weight; at least 2 are needed"
                ),
            });
        }
        let norm = (iv[0].weight * iv[0].weight - iv[0].weight_squared) / iv[0].weight;
        let noise = super::learn::NoiseContext {
            positive,
            variances: &variances,
            floors: &floors,
            settings: s,
        };
        let fitted = match s.coupling {
            Coupling::PerAxis => {
                let mut axes = Vec::with_capacity(k);
                for (a, b) in iv.iter().enumerate() {
                    let m2 = |m: &DMatrix<f64>| Matrix2::from_fn(|r, c| m[(r, c)]);
                    let (phi, raised) = solve_axis(&m2(&b.sxx()), &m2(&b.syx()), s.lambda);
                    if raised {
                        ridge.note(|| format!("interval {i}, axis {a}"));
                    }
                    let xbar = Vector2::new(b.x_mean[0], b.x_mean[1]);
                    let ybar = Vector2::new(b.y_mean[0], b.y_mean[1]);
                    let u = ybar - phi * xbar;
                    let phi_d = DMatrix::from_fn(2, 2, |r, c| phi[(r, c)]);
                    let residual = b.residual_at(&phi_d);
                    let mut q = m2(&residual) / norm;
                    if noise.finish_axis(&mut q, [a, k + a]) {
                        floored.note(|| format!("interval {i}, axis {a}"));
                    }
                    axes.push(AxisFit { phi, u, q });
                }
                IntervalFit::PerAxis(axes)
            }
            Coupling::Full => {
                let b = &iv[0];
                let (phi, raised) = solve_full(&b.sxx(), &b.syx(), s.lambda, i)?;
                if raised {
                    ridge.note(|| format!("interval {i}"));
                }
                let u = &b.y_mean - &phi * &b.x_mean;
                let residual = b.residual_at(&phi);
                let mut q = &residual / norm;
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
        fits.push(fitted);
    }
    let demos = initial.count;
    let mut q0 = &initial.scatter / (demos - 1) as f64;
    let initial_floored = finish_initial(&mut q0, demos, &variances, &floors, s);
    Ok(Fit {
        initial_mean: initial.mean.clone(),
        initial_covariance: q0,
        intervals: fits,
        ridge,
        floored,
        initial_floored,
        demos,
    })
}

impl Skill {
    /// What the skill keeps for adding demonstrations ([`update`]); `None` for a version-1 skill
    /// file or a hand-made prior.
    pub fn record(&self) -> Option<&LearningRecord> {
        self.parts.record.as_ref()
    }

    /// The skill with the clock its demonstrations were prepared onto, so that demonstrations
    /// added later can be prepared onto it ([`crate::demonstration::prepare_onto`]). No effect
    /// on a skill without a learning record; an error for a clock of other dimensions or
    /// support states.
    pub fn with_clock(mut self, clock: Clock) -> Result<Self, SkillError> {
        let (dims, coupling, intervals, demos) = (
            self.dims(),
            self.coupling(),
            self.num_intervals(),
            self.num_demos(),
        );
        if let Some(r) = &mut self.parts.record {
            r.clock = Some(clock);
            r.validate(dims, coupling, intervals, demos)?;
        }
        Ok(self)
    }

    /// The clock to prepare demonstrations onto before adding them ([`update`]); an error for a
    /// skill that cannot be updated or that does not know how its demonstrations were aligned.
    pub fn update_clock(&self) -> Result<&Clock, SkillError> {
        let record = self.record().ok_or_else(not_updatable)?;
        record.clock.as_ref().ok_or_else(|| {
            super::invalid(
                "learning.alignment",
                "the skill does not say how its demonstrations were aligned (it was learned from \
                 a training set built in code); prepare the new demonstrations onto its support \
                 states and add them with the library's skill::update",
            )
        })
    }

    /// Adds demonstrations ([`update`]).
    pub fn update(
        &self,
        new: &TrainingSet,
        weights: Option<&DMatrix<f64>>,
        settings: &UpdateSettings,
    ) -> Result<Skill, SkillError> {
        update(self, new, weights, settings)
    }
}
