//! Obstacle-weighted learning (CLAMP's IROS 2018 follow-up, `mainBatchCLAMP_ObstacleWeightedPrior`
//! and `findWeights`): demonstrations recorded among obstacles bend around them, and a skill
//! should not learn those bends as part of the motion. Each sample is weighted by
//!
//! w(d) = exp(−½·max(0, ε − d)²/σ),
//!
//! d being the signed distance from its position (the first k rows of its state) to the obstacles
//! of the scene its demonstration was recorded in, and the skill is learned by the weighted fit
//! ([`learn_weighted`]), per axis or coupled. Samples farther than ε from every obstacle weigh 1.
//!
//! Where clamp had to decide beyond the reference (docs/learning.md explains them for users):
//! - Interval i regresses state i + 1 on state i, so its weight is the smaller of the two states'
//!   weights: a transition with either end near an obstacle counts less.
//! - Within an interval only the ratios of the weights matter to the fit (apart from the ridge λ,
//!   which is absolute). Each interval's weights are therefore scaled so that its largest is 1 —
//!   computed from the exponents, so an interval whose every sample is close to an obstacle keeps
//!   its ratios instead of underflowing (exp(−45) at an obstacle's surface with the defaults, 0 in
//!   floating point a metre inside) — and raised to at least [`RELATIVE_WEIGHT_FLOOR`]. So every
//!   demonstration keeps a positive weight in every interval, as the fit needs, and the noise
//!   covariance's normalisation ((Σw)² − Σw²)/Σw cannot cancel to zero.
//! - A regression needs enough demonstrations of real weight: with fewer than its parameters
//!   plus outputs (5 per axis, 4k + 1 coupled; [`super::learn::regression_shape`]) its noise
//!   covariance is not identifiable and its transition Φ_i follows the few closely — a coupled
//!   fit left with 2k + 1 heavy demonstrations interpolates them and sends the mean off by
//!   hundreds of metres. Where Kish's effective number of demonstrations (Σw)²/Σw² falls below
//!   that (or below M, when M is smaller), the interval's weights are tempered to w^α with the
//!   largest α in [0, 1] that reaches it (α = 0 is the unweighted fit), and learning warns and
//!   names the intervals. So with few demonstrations the coupled fit is barely weighted at all.
//! - The weighted fit centres interval i on its own weighted means of states i and i + 1, and as
//!   a state's weight differs between the two intervals it belongs to, the skill's mean — the
//!   chain x_{i+1} = Φ_i x_i + u_i — drifts from interval to interval (each detour's
//!   down-weighting adds the same velocity on its way in and out: 0.07 m on average in the
//!   example of docs/learning.md). So the biases are re-anchored, u_i = m_{i+1} − Φ_i m_i with
//!   m_i state i's own weighted mean, and the noise Q_i takes the shift (it stays the weighted
//!   residual covariance about the new bias): the mean then passes through the weighted means.
//! - The initial state (μ₀, Q₀) stays unweighted, as in [`learn_weighted`].
//! - Scores are of the skill learned: every demonstration's log-likelihood under it, and under
//!   the same learning without it (leave-one-out).
//! - A sample outside a field's grid counts as free of obstacles (the obstacle factors' rule);
//!   learning says how many there were.

use super::learn::regression_shape;
use super::{learn_weighted, Coupling, DemoScore, LearnSettings, Skill, SkillError, SkillParts};
use crate::demonstration::TrainingSet;
use crate::scene::{Field, Scene, SceneError};
use nalgebra::{DMatrix, DVector};
use std::path::{Path, PathBuf};

/// The least weight of a sample relative to the largest in its interval (see the module docs):
/// small enough that a demonstration at an obstacle moves the interval's mean by a millionth of
/// its detour, large enough that the weighted sums keep ten significant digits.
pub const RELATIVE_WEIGHT_FLOOR: f64 = 1e-6;

/// The weighting's settings; `Default` is the reference's (ε = 0.3 m, σ = 0.001).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleWeighting {
    /// ε, metres, ≥ 0: samples closer than this to an obstacle are down-weighted.
    pub epsilon: f64,
    /// σ, m², > 0: how fast the weight falls inside ε (w = exp(−½·(ε − d)²/σ)).
    pub sigma: f64,
}

impl Default for ObstacleWeighting {
    fn default() -> Self {
        Self {
            epsilon: 0.3,
            sigma: 0.001,
        }
    }
}

impl ObstacleWeighting {
    /// ln w(d) = −½·max(0, ε − d)²/σ; 0 for d = +∞ (no obstacle).
    pub fn log_weight(&self, distance: f64) -> f64 {
        let gap = (self.epsilon - distance).max(0.0);
        -0.5 * gap * gap / self.sigma
    }

    /// w(d) = exp(−½·max(0, ε − d)²/σ), the reference's weight (it underflows to 0 deep inside
    /// an obstacle; learning uses [`ObstacleWeighting::log_weight`]).
    pub fn weight(&self, distance: f64) -> f64 {
        self.log_weight(distance).exp()
    }

    fn check(&self) -> Result<(), SkillError> {
        let bad = |setting: &'static str, value: f64, reason: &str| {
            Err(SkillError::InvalidSetting {
                setting,
                value: value.to_string(),
                reason: reason.into(),
            })
        };
        if !(self.epsilon.is_finite() && self.epsilon >= 0.0) {
            return bad(
                "obstacle_epsilon",
                self.epsilon,
                "must be finite and ≥ 0 (metres)",
            );
        }
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            return bad("obstacle_sigma", self.sigma, "must be finite and > 0");
        }
        Ok(())
    }
}

#[derive(Clone, Debug)]
enum Obstacles {
    Exact(Scene),
    Field(Field),
}

/// The obstacles a demonstration was recorded among: a scene (exact distances to its
/// primitives and meshes) or a signed distance field (interpolated as the obstacle factors do).
#[derive(Clone, Debug)]
pub struct RecordedScene {
    name: String,
    obstacles: Obstacles,
}

impl RecordedScene {
    /// Reads a scene file (a path ending in `.json`, docs/scenes.md) or a field file (anything
    /// else: `clamp sdf --out`'s binary format, NPY, GPMP2's `.vol`).
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let is_scene = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let obstacles = if is_scene {
            Obstacles::Exact(Scene::load(path)?)
        } else {
            Obstacles::Field(crate::scene::io::load_field(path)?)
        };
        Ok(Self {
            name: path.display().to_string(),
            obstacles,
        })
    }

    /// A scene in memory, called `name` in messages.
    pub fn from_scene(name: impl Into<String>, scene: Scene) -> Self {
        Self {
            name: name.into(),
            obstacles: Obstacles::Exact(scene),
        }
    }

    /// A field in memory, called `name` in messages.
    pub fn from_field(name: impl Into<String>, field: Field) -> Self {
        Self {
            name: name.into(),
            obstacles: Obstacles::Field(field),
        }
    }

    /// Its name in messages (the path it was read from).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// 2 or 3.
    pub fn dim(&self) -> usize {
        match &self.obstacles {
            Obstacles::Exact(s) => s.dim,
            Obstacles::Field(f) => f.dim(),
        }
    }

    /// The signed distance from `p` (of [`RecordedScene::dim`] coordinates) to the obstacles,
    /// metres; +∞ without obstacles; `None` outside a field's grid or for a point of the wrong
    /// dimension.
    pub fn signed_distance(&self, p: &[f64]) -> Option<f64> {
        match &self.obstacles {
            Obstacles::Exact(s) => s.signed_distance(p),
            Obstacles::Field(f) => f.probe(p).ok().filter(|q| q.in_range).map(|q| q.distance),
        }
    }
}

/// Which scene each demonstration was recorded in.
#[derive(Clone, Copy, Debug)]
pub enum DemoScenes<'a> {
    /// One scene for all of them.
    Shared(&'a RecordedScene),
    /// One per demonstration, in the training set's order.
    PerDemo(&'a [RecordedScene]),
}

/// The weights of a training set's samples and what they came from.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleWeights {
    /// The settings they were computed with.
    pub settings: ObstacleWeighting,
    /// d of every state, M × (N + 1), metres: +∞ where the scene has no obstacle or the state is
    /// outside a field's grid.
    pub distances: DMatrix<f64>,
    /// What the fit gets, M × N: weight (m, i) of demonstration m in interval i, the smaller of
    /// its states' weights, scaled so that each interval's largest is 1 and raised to at least
    /// [`RELATIVE_WEIGHT_FLOOR`].
    pub weights: DMatrix<f64>,
    /// Weight (m, i) of demonstration m at state i alone, scaled and floored as `weights`: what
    /// the skill's mean at state i is anchored to (see the module docs).
    pub state_weights: DMatrix<f64>,
    /// How many states lay outside a field's grid (counted as free).
    pub outside_grid: usize,
    /// The effective number of demonstrations every interval must keep (see the module docs).
    pub needed: f64,
    /// α of every interval: 1 where the weights are the reference's, less where they were
    /// tempered to w^α to keep [`ObstacleWeights::needed`] demonstrations.
    pub tempering: Vec<f64>,
}

impl ObstacleWeights {
    /// How many samples (demonstration, interval) have either state closer than ε to an obstacle.
    pub fn down_weighted(&self) -> usize {
        let (m, n) = self.weights.shape();
        let near = |d: f64| d < self.settings.epsilon;
        (0..m)
            .flat_map(|a| (0..n).map(move |i| (a, i)))
            .filter(|&(a, i)| near(self.distances[(a, i)]) || near(self.distances[(a, i + 1)]))
            .count()
    }

    /// How many samples were raised to [`RELATIVE_WEIGHT_FLOOR`].
    pub fn floored(&self) -> usize {
        self.weights
            .iter()
            .filter(|&&w| w <= RELATIVE_WEIGHT_FLOOR)
            .count()
    }

    /// Kish's effective number of demonstrations of interval i, (Σw)²/Σw²: M for equal weights,
    /// near 1 when one demonstration carries all the weight.
    pub fn effective_demos(&self, i: usize) -> f64 {
        effective(self.weights.column(i).as_slice())
    }

    /// The intervals whose weights were tempered (α < 1).
    pub fn tempered_intervals(&self) -> Vec<usize> {
        (0..self.tempering.len())
            .filter(|&i| self.tempering[i] < 1.0)
            .collect()
    }

    /// What learning tells the user (stored in the skill's warnings): how much was
    /// down-weighted, and which intervals rest on fewer than two demonstrations.
    pub fn notes(&self) -> Vec<String> {
        let (m, n) = self.weights.shape();
        let mut notes = vec![format!(
            "obstacle-weighted learning (epsilon {} m, sigma {}): {} of {} samples \
             (demonstration × interval) come within epsilon of an obstacle and weigh less, {} \
             of them at the floor of {:e} × their interval's largest weight",
            self.settings.epsilon,
            self.settings.sigma,
            self.down_weighted(),
            m * n,
            self.floored(),
            RELATIVE_WEIGHT_FLOOR
        )];
        if self.outside_grid > 0 {
            notes.push(format!(
                "{} demonstration state(s) lie outside their field's grid and count as free of \
                 obstacles",
                self.outside_grid
            ));
        }
        let tempered = self.tempered_intervals();
        if let (Some(first), Some(last)) = (tempered.first(), tempered.last()) {
            let least = tempered
                .iter()
                .map(|&i| self.tempering[i])
                .fold(1.0, f64::min);
            notes.push(format!(
                "{} interval(s) (from {first} to {last}) had fewer than {} demonstrations of \
                 substantial weight (Kish's (Σw)²/Σw²), fewer than the regression needs: their \
                 weights were tempered to w^α (least α {least:.3}; 0 is unweighted) so that the \
                 obstacles' influence there is only partly removed; record demonstrations that \
                 pass those states farther from obstacles",
                tempered.len(),
                self.needed
            ));
        }
        notes
    }
}

/// The weights of every sample of `set` for a fit of `coupling` (see [`ObstacleWeights`] and the
/// module docs). Refuses bad settings, a number of per-demonstration scenes other than the
/// number of demonstrations, and a scene whose dimension is not the demonstrations'.
pub fn obstacle_weights(
    set: &TrainingSet,
    scenes: DemoScenes,
    settings: &ObstacleWeighting,
    coupling: Coupling,
) -> Result<ObstacleWeights, SkillError> {
    settings.check()?;
    let (demos, states, k) = (set.num_demos(), set.num_states(), set.dims());
    if let DemoScenes::PerDemo(list) = scenes {
        if list.len() != demos {
            return Err(SkillError::InvalidSetting {
                setting: "demo_scenes",
                value: format!("{} scene(s)", list.len()),
                reason: format!(
                    "expected one per demonstration ({demos}), in the demonstrations' order, or \
                     a single scene for all"
                ),
            });
        }
    }
    let scene_of = |m: usize| match scenes {
        DemoScenes::Shared(s) => s,
        DemoScenes::PerDemo(list) => &list[m],
    };
    for m in 0..demos {
        let scene = scene_of(m);
        if scene.dim() != k {
            return Err(SkillError::InvalidSetting {
                setting: "demo_scenes",
                value: scene.name().to_string(),
                reason: format!(
                    "a {}D scene, but demonstration {} has {k} position dimension(s)",
                    scene.dim(),
                    set.names()[m]
                ),
            });
        }
    }
    let mut distances = DMatrix::from_element(demos, states, f64::INFINITY);
    let mut outside_grid = 0;
    for m in 0..demos {
        let demo = set.demo(m);
        for i in 0..states {
            let p: Vec<f64> = demo.column(i).rows(0, k).iter().copied().collect();
            match scene_of(m).signed_distance(&p) {
                Some(d) => distances[(m, i)] = d,
                None => outside_grid += 1,
            }
        }
    }
    Ok(weigh(distances, outside_grid, *settings, coupling, k))
}

/// The weights of samples at `distances` (M × (N + 1)) for a fit of `coupling` on k dimensions.
fn weigh(
    distances: DMatrix<f64>,
    outside_grid: usize,
    settings: ObstacleWeighting,
    coupling: Coupling,
    k: usize,
) -> ObstacleWeights {
    let (demos, states) = distances.shape();
    let intervals = states - 1;
    let (params, outputs) = regression_shape(coupling, 2 * k);
    let needed = ((params + outputs) as f64).min(demos as f64);
    let mut weights = DMatrix::zeros(demos, intervals);
    let mut tempering = Vec::with_capacity(intervals);
    for i in 0..intervals {
        let log: Vec<f64> = (0..demos)
            .map(|m| {
                settings
                    .log_weight(distances[(m, i)])
                    .min(settings.log_weight(distances[(m, i + 1)]))
            })
            .collect();
        let top = log.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let tempered = |alpha: f64| -> Vec<f64> {
            log.iter()
                .map(|l| (alpha * (l - top)).exp().max(RELATIVE_WEIGHT_FLOOR))
                .collect()
        };
        // Rounding keeps equal weights from reaching exactly M.
        let enough = |w: &[f64]| effective(w) >= needed * (1.0 - 1e-9);
        let alpha = if enough(&tempered(1.0)) {
            1.0
        } else {
            // The effective number falls as α grows (the Rényi entropy of softmax(α·l)), and
            // α = 0 has all M: bisect for the largest α that keeps enough.
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if enough(&tempered(mid)) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        for (m, w) in tempered(alpha).into_iter().enumerate() {
            weights[(m, i)] = w;
        }
        tempering.push(alpha);
    }
    // State i's own weights, for the mean it anchors (see `anchor_means`), tempered as the
    // more tempered of the intervals it belongs to.
    let mut state_weights = DMatrix::zeros(demos, states);
    for i in 0..states {
        let alpha = tempering[i.saturating_sub(1)].min(tempering[i.min(intervals - 1)]);
        let log: Vec<f64> = (0..demos)
            .map(|m| settings.log_weight(distances[(m, i)]))
            .collect();
        let top = log.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for (m, l) in log.iter().enumerate() {
            state_weights[(m, i)] = (alpha * (l - top)).exp().max(RELATIVE_WEIGHT_FLOOR);
        }
    }
    ObstacleWeights {
        settings,
        distances,
        weights,
        state_weights,
        outside_grid,
        needed,
        tempering,
    }
}

/// Kish's effective number of samples, (Σw)²/Σw².
fn effective(w: &[f64]) -> f64 {
    let (sum, squares) = w.iter().fold((0.0, 0.0), |(s, q), &v| (s + v, q + v * v));
    sum * sum / squares
}

/// Learns a skill from demonstrations recorded among obstacles: [`obstacle_weights`], the
/// weighted fit ([`learn_weighted`]) with its means anchored to every state's weighted mean (see
/// the module docs), and every demonstration scored under it (leave-one-out: under the same
/// learning without it). The skill's warnings say what was down-weighted
/// ([`ObstacleWeights::notes`]). Returns the weights too, for reports and plots.
pub fn learn_obstacle_weighted(
    set: &TrainingSet,
    settings: &LearnSettings,
    scenes: DemoScenes,
    weighting: &ObstacleWeighting,
) -> Result<(Skill, ObstacleWeights), SkillError> {
    let weights = obstacle_weights(set, scenes, weighting, settings.coupling)?;
    let mut parts = anchored_fit(set, settings, &weights)?;
    let demos = set.num_demos();
    let loo = settings.leave_one_out && demos > 2;
    let skill = Skill::from_parts(parts.clone())?;
    let mut scores = Vec::with_capacity(demos);
    for m in 0..demos {
        let log_likelihood = skill.log_likelihood(set.demo(m))?;
        let leave_one_out = if loo {
            let rest = set.without(m)?;
            let distances = weights.distances.clone().remove_row(m);
            let rest_weights = weigh(distances, 0, *weighting, settings.coupling, set.dims());
            anchored_fit(&rest, settings, &rest_weights)
                .and_then(Skill::from_parts)
                .and_then(|s| s.log_likelihood(set.demo(m)))
                .ok()
                .filter(|v| v.is_finite())
        } else {
            None
        };
        scores.push(DemoScore {
            name: set.names()[m].clone(),
            log_likelihood,
            leave_one_out,
        });
    }
    parts.demo_scores = scores;
    if settings.leave_one_out && !loo {
        parts.warnings.push(format!(
            "leave-one-out scores need at least 3 demonstrations; with {demos} only in-sample \
             log-likelihoods are stored"
        ));
    }
    parts.warnings.extend(weights.notes());
    // The anchored biases and tempered weights are not a function of summed statistics, so the
    // record `skill::update` adds demonstrations to would describe another skill: drop it, and
    // an update is refused instead of silently undoing the anchoring.
    parts.record = None;
    Ok((Skill::from_parts(parts)?, weights))
}

/// The scene files demonstrations were recorded in: `clamp learn --demo-scene` (one for all),
/// `--demo-scenes` (one per demonstration, in input order), Python's `demo_scenes`.
#[derive(Clone, Debug, PartialEq)]
pub enum DemoSceneFiles {
    /// One scene for every demonstration.
    Shared(PathBuf),
    /// One scene per demonstration, in the training set's order.
    PerDemo(Vec<PathBuf>),
}

/// Loads the scene files ([`RecordedScene::load`]) and learns from the demonstrations recorded in
/// them ([`learn_obstacle_weighted`]).
pub fn learn_recorded_in(
    set: &TrainingSet,
    settings: &LearnSettings,
    files: &DemoSceneFiles,
    weighting: &ObstacleWeighting,
) -> crate::Result<(Skill, ObstacleWeights)> {
    let learned = match files {
        DemoSceneFiles::Shared(path) => {
            let scene = RecordedScene::load(path)?;
            learn_obstacle_weighted(set, settings, DemoScenes::Shared(&scene), weighting)?
        }
        DemoSceneFiles::PerDemo(paths) => {
            let scenes = paths
                .iter()
                .map(|p| RecordedScene::load(p))
                .collect::<Result<Vec<_>, _>>()?;
            learn_obstacle_weighted(set, settings, DemoScenes::PerDemo(&scenes), weighting)?
        }
    };
    Ok(learned)
}

/// The weighted fit of `set` (without scores) with its biases re-anchored: u_i = m_{i+1} − Φ_i m_i,
/// m_i being state i's weighted mean (m_0 = μ₀), so that the skill's mean passes through them.
/// The weighted fit alone centres interval i on its own weighted means, and as the weights of a
/// state differ between the two intervals it belongs to, the chained mean drifts (each detour's
/// down-weighting adds velocity the same way on its way in and out). The noise takes the shift:
/// Q_i + n/(n − 1)·δu δuᵀ (n the interval's effective number of demonstrations), within each axis'
/// block for the per-axis fit, which keeps it the weighted residual covariance about the new bias.
fn anchored_fit(
    set: &TrainingSet,
    settings: &LearnSettings,
    weights: &ObstacleWeights,
) -> Result<SkillParts, SkillError> {
    let fit = LearnSettings {
        leave_one_out: false,
        ..settings.clone()
    };
    let mut parts = learn_weighted(set, &fit, &weights.weights)?.into_parts();
    let k = set.dims();
    let n = 2 * k;
    let state_mean = |i: usize| -> DVector<f64> {
        let w = weights.state_weights.column(i);
        let mut mean = DVector::zeros(n);
        for m in 0..set.num_demos() {
            mean += set.state(m, i) * w[m];
        }
        mean / w.sum()
    };
    let mut from = parts.initial_mean.clone();
    for (i, iv) in parts.intervals.iter_mut().enumerate() {
        let to = state_mean(i + 1);
        let bias = &to - &iv.transition * &from;
        let shift = &bias - &iv.bias;
        let effective = weights.effective_demos(i);
        let scale = effective / (effective - 1.0);
        for r in 0..n {
            for c in 0..n {
                let same_axis = r % k == c % k;
                if settings.coupling == Coupling::Full || same_axis {
                    iv.noise[(r, c)] += scale * shift[r] * shift[c];
                }
            }
        }
        iv.bias = bias;
        from = to;
    }
    Ok(parts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn disc_scene() -> RecordedScene {
        let scene = Scene::from_json(
            r#"{"spheres": [{"center": [0.5, 0.0], "radius": 0.1}]}"#,
            "disc.json",
            Path::new("."),
        )
        .unwrap();
        RecordedScene::from_scene("disc.json", scene)
    }

    const HEIGHTS: [f64; 6] = [0.05, 0.5, 1.0, 1.5, 2.0, 2.5];

    /// Six straight 2D demonstrations along x at [`HEIGHTS`], 11 states.
    fn set() -> TrainingSet {
        let demos = HEIGHTS
            .iter()
            .map(|&y| {
                DMatrix::from_fn(4, 11, |r, c| match r {
                    0 => c as f64 * 0.1,
                    1 => y,
                    2 => 1.0,
                    _ => 0.0,
                })
            })
            .collect();
        let names = ["low", "middle", "high", "higher", "higher still", "top"];
        TrainingSet::new(0.1, names.map(String::from).to_vec(), demos).unwrap()
    }

    #[test]
    fn the_weight_is_the_references_and_one_beyond_epsilon() {
        let w = ObstacleWeighting::default();
        assert_eq!(w.weight(0.3), 1.0);
        assert_eq!(w.weight(f64::INFINITY), 1.0);
        assert!((w.weight(0.25) - (-0.5f64 * 0.05 * 0.05 / 0.001).exp()).abs() < 1e-15);
        assert!(w.weight(0.0) < 1e-19 && w.weight(0.0) > 0.0);
        assert_eq!(w.weight(-1.0), 0.0, "the reference's weight underflows");
        assert!(w.log_weight(-1.0).is_finite());
    }

    #[test]
    fn intervals_take_the_smaller_weight_scaled_to_their_largest() {
        let set = set();
        let scene = disc_scene();
        let w = obstacle_weights(
            &set,
            DemoScenes::Shared(&scene),
            &Default::default(),
            Coupling::PerAxis,
        )
        .unwrap();
        // The low demonstration passes through the disc at x = 0.5 (state 5): intervals 4 and 5
        // touch that state and are at the floor; the high one is always free. Five others keep
        // the 5 a per-axis fit needs, so nothing is tempered.
        assert_eq!(w.weights[(0, 4)], RELATIVE_WEIGHT_FLOOR);
        assert_eq!(w.weights[(0, 5)], RELATIVE_WEIGHT_FLOOR);
        assert!((w.distances[(0, 5)] + 0.05).abs() < 1e-12);
        for i in 0..10 {
            assert_eq!(w.weights[(2, i)], 1.0);
        }
        // The middle one is 0.4 m from the disc's surface: free.
        assert_eq!(w.weights[(1, 5)], 1.0);
        assert!(w.down_weighted() >= 2 && w.floored() >= 2);
        assert!(w.tempered_intervals().is_empty());
        assert!((w.effective_demos(4) - 5.0).abs() < 1e-4);
    }

    #[test]
    fn an_interval_whose_every_sample_is_deep_inside_is_tempered_not_lost() {
        let set = set();
        let scene = RecordedScene::from_scene(
            "big.json",
            Scene::from_json(
                r#"{"boxes": [{"center": [0.5, 0.5], "size": [4, 4]}]}"#,
                "big.json",
                Path::new("."),
            )
            .unwrap(),
        );
        let w = obstacle_weights(
            &set,
            DemoScenes::Shared(&scene),
            &Default::default(),
            Coupling::PerAxis,
        )
        .unwrap();
        // Every raw weight is 0 in floating point, yet each interval has a weight of 1, and the
        // weights are tempered until 5 demonstrations count.
        for i in 0..10 {
            let top = w.weights.column(i).max();
            assert_eq!(top, 1.0, "interval {i}");
            assert!(w
                .weights
                .column(i)
                .iter()
                .all(|&v| v >= RELATIVE_WEIGHT_FLOOR));
            assert!(w.effective_demos(i) >= 5.0 - 1e-6, "interval {i}");
            assert!(w.tempering[i] < 1.0);
        }
        let (skill, _) = learn_obstacle_weighted(
            &set,
            &LearnSettings::default(),
            DemoScenes::Shared(&scene),
            &Default::default(),
        )
        .unwrap();
        assert!(skill
            .warnings()
            .iter()
            .any(|n| n.contains("were tempered to w^α")));
    }

    #[test]
    fn bad_settings_counts_and_dimensions_are_refused_by_name() {
        let set = set();
        let scene = disc_scene();
        let message = |r: Result<ObstacleWeights, SkillError>| r.unwrap_err().to_string();
        let bad = ObstacleWeighting {
            epsilon: -0.1,
            ..Default::default()
        };
        assert!(message(obstacle_weights(
            &set,
            DemoScenes::Shared(&scene),
            &bad,
            Coupling::PerAxis
        ))
        .contains("obstacle_epsilon = -0.1"));
        let bad = ObstacleWeighting {
            sigma: 0.0,
            ..Default::default()
        };
        assert!(message(obstacle_weights(
            &set,
            DemoScenes::Shared(&scene),
            &bad,
            Coupling::PerAxis
        ))
        .contains("obstacle_sigma = 0"));
        let two = [disc_scene(), disc_scene()];
        assert!(message(obstacle_weights(
            &set,
            DemoScenes::PerDemo(&two),
            &Default::default(),
            Coupling::PerAxis
        ))
        .contains("2 scene(s): expected one per demonstration (6)"));
        let spatial = RecordedScene::from_scene(
            "ball.json",
            Scene::from_json(
                r#"{"spheres": [{"center": [0, 0, 0], "radius": 0.1}]}"#,
                "ball.json",
                Path::new("."),
            )
            .unwrap(),
        );
        assert!(message(obstacle_weights(
            &set,
            DemoScenes::Shared(&spatial),
            &Default::default(),
            Coupling::PerAxis
        ))
        .contains("ball.json: a 3D scene, but demonstration low has 2 position dimension(s)"));
    }
}
