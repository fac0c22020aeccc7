//! A grid over learning settings (ridge λ, coupling, support states), each candidate scored by
//! leave-one-out reproduction ([`super::leave_one_out`]: learn from the others, reproduce the
//! held-out demonstration from its start, mean position error). The choice keeps the default
//! settings unless another candidate beats them clearly ([`GridSearch::new`]): with a handful of
//! demonstrations the lowest mean of M folds is a noisy estimate, and chasing it chose settings
//! that were worse on new data. `clamp evaluate --grid` prints the choice, `clamp learn --auto`
//! learns with it, and `clamp evaluate --nested` checks it by nested leave-one-out
//! ([`nested_leave_one_out`]).

use super::EvaluationError;
use super::{leave_one_out, Evaluation, EvaluationSettings, Metrics};
use crate::demonstration::{self, Demonstration, PrepareSettings, TrainingSet};
use crate::progress::Progress;
use crate::skill::{Coupling, LearnSettings};

/// One combination of learning settings in a grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Candidate {
    /// Ridge λ on the transition matrices.
    pub lambda: f64,
    /// How a state's coordinates are coupled in the regression.
    pub coupling: Coupling,
    /// Support states N + 1 (`None`: as prepared).
    pub states: Option<usize>,
}

impl Candidate {
    /// The candidate of `base`'s λ and coupling with `states`: the default of a search around
    /// `base`, which the search keeps unless another candidate beats it clearly.
    pub fn of(base: &LearnSettings, states: Option<usize>) -> Self {
        Candidate {
            lambda: base.lambda,
            coupling: base.coupling,
            states,
        }
    }

    /// The candidate's settings applied to `base`.
    pub fn learn_settings(&self, base: &LearnSettings) -> LearnSettings {
        LearnSettings {
            lambda: self.lambda,
            coupling: self.coupling,
            ..base.clone()
        }
    }

    /// "lambda 1e-6, per-axis, 50 states".
    pub fn describe(&self) -> String {
        format!(
            "lambda {:e}, {}{}",
            self.lambda,
            self.coupling.name(),
            self.states
                .map_or(String::new(), |n| format!(", {n} states"))
        )
    }
}

/// The axes of a grid; its candidates are their Cartesian product.
#[derive(Clone, Debug, PartialEq)]
pub struct GridAxes {
    /// Ridge λ values.
    pub lambdas: Vec<f64>,
    /// Couplings.
    pub couplings: Vec<Coupling>,
    /// Support-state counts (`None`: as prepared).
    pub states: Vec<Option<usize>>,
}

impl GridAxes {
    /// The one-candidate grid of `base` with `states`.
    pub fn single(base: &LearnSettings, states: Option<usize>) -> Self {
        Self {
            lambdas: vec![base.lambda],
            couplings: vec![base.coupling],
            states: vec![states],
        }
    }

    /// Replaces one axis by the values of `axis`, the text of `--grid KEY=V1,V2,..`: KEY is
    /// `lambda` (finite numbers ≥ 0), `coupling` (`per-axis`, `full`) or `states` (counts ≥ 2).
    pub fn set_axis(&mut self, axis: &str) -> Result<(), EvaluationError> {
        let bad = |m: String| EvaluationError::Grid(m);
        let (key, values) = axis
            .split_once('=')
            .ok_or_else(|| bad(format!("--grid {axis:?}: expected KEY=V1,V2,..")))?;
        let values: Vec<&str> = values.split(',').map(str::trim).collect();
        match key.trim() {
            "lambda" => {
                self.lambdas = values
                    .iter()
                    .map(|v| match v.parse::<f64>() {
                        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
                        _ => Err(bad(format!(
                            "--grid lambda: {v:?} is not a finite number ≥ 0"
                        ))),
                    })
                    .collect::<Result<_, _>>()?
            }
            "coupling" => {
                self.couplings = values
                    .iter()
                    .map(|v| match *v {
                        "per-axis" => Ok(Coupling::PerAxis),
                        "full" => Ok(Coupling::Full),
                        _ => Err(bad(format!(
                            "--grid coupling: {v:?} is not per-axis or full"
                        ))),
                    })
                    .collect::<Result<_, _>>()?
            }
            "states" => {
                self.states = values
                    .iter()
                    .map(|v| match v.parse::<usize>() {
                        Ok(n) if n >= 2 => Ok(Some(n)),
                        _ => Err(bad(format!("--grid states: {v:?} is not a count ≥ 2"))),
                    })
                    .collect::<Result<_, _>>()?
            }
            other => {
                return Err(bad(format!(
                    "--grid {other:?}: unknown setting; the grid takes lambda, coupling and states"
                )))
            }
        }
        Ok(())
    }

    /// The grid of `clamp learn --auto` around `base`: λ ∈ {1e-10, 1e-6, 1e-3} × coupling ∈
    /// {per-axis, full}, with `base`'s λ added where it is not one of them, on `states`.
    pub fn auto(base: &LearnSettings, states: Option<usize>) -> Self {
        let mut lambdas = vec![1e-10, 1e-6, 1e-3];
        if !lambdas.contains(&base.lambda) {
            lambdas.push(base.lambda);
        }
        Self {
            lambdas,
            couplings: vec![Coupling::PerAxis, Coupling::Full],
            states: vec![states],
        }
    }

    /// Every combination, grouped by number of states (so that each group is prepared once),
    /// then by λ, then by coupling.
    pub fn candidates(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        for &states in &self.states {
            for &lambda in &self.lambdas {
                for &coupling in &self.couplings {
                    out.push(Candidate {
                        lambda,
                        coupling,
                        states,
                    });
                }
            }
        }
        out
    }

    /// [`GridAxes::candidates`] with `default` among them: inserted before the first candidate
    /// of its number of states (or last) where an axis left it out. A search can always keep it.
    pub fn candidates_with(&self, default: &Candidate) -> Vec<Candidate> {
        let mut out = self.candidates();
        if !out.contains(default) {
            let at = out
                .iter()
                .position(|c| c.states == default.states)
                .unwrap_or(out.len());
            out.insert(at, default.clone());
        }
        out
    }
}

/// The relative margin by which a candidate's leave-one-out mean position error must undercut
/// the default's for the search to leave the default: 5 %. With M folds the mean of a candidate
/// that is no better than the default still comes out lower about half the time; the margin, a
/// majority of folds won and a paired test (see [`GridSearch::new`]) keep such near-ties from
/// moving the choice.
pub const SELECTION_MARGIN: f64 = 0.05;

/// The one-sided 95 % quantile of Student's t with `dof` degrees of freedom (the normal's 1.645
/// beyond 30): the critical value of the paired test across folds in [`GridSearch::new`].
pub fn t_quantile_95(dof: usize) -> f64 {
    const TABLE: [f64; 30] = [
        6.314, 2.920, 2.353, 2.132, 2.015, 1.943, 1.895, 1.860, 1.833, 1.812, 1.796, 1.782, 1.771,
        1.761, 1.753, 1.746, 1.740, 1.734, 1.729, 1.725, 1.721, 1.717, 1.714, 1.711, 1.708, 1.706,
        1.703, 1.701, 1.699, 1.697,
    ];
    match dof {
        0 => f64::INFINITY,
        d if d <= 30 => TABLE[d - 1],
        _ => 1.645,
    }
}

/// The paired t statistic of the folds' improvements d_f = default_f − candidate_f: mean(d) /
/// (sd(d)/√F). Identical improvements on every fold (sd 0) give +∞ when positive.
fn paired_t(candidate: &[f64], default: &[f64]) -> f64 {
    let n = candidate.len() as f64;
    let d: Vec<f64> = default.iter().zip(candidate).map(|(a, b)| a - b).collect();
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    if var == 0.0 {
        return if mean > 0.0 { f64::INFINITY } else { 0.0 };
    }
    mean / (var / n).sqrt()
}

/// The grid's results and the chosen candidate.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GridSearch {
    /// Every candidate with clamp's reproduction metrics averaged over the folds.
    pub results: Vec<(Candidate, Metrics)>,
    /// Per candidate (in `results`' order), the folds on which its reproduction error is below
    /// the default's.
    pub folds_won: Vec<usize>,
    /// Per candidate, the paired t statistic of its improvements over the default across the
    /// folds (0 for the default itself; ∞, serialised as null, for equal improvements).
    pub paired_t: Vec<f64>,
    /// The number of folds.
    pub folds: usize,
    /// The candidate the search keeps unless another beats it clearly.
    pub default: Candidate,
    /// The relative margin used ([`SELECTION_MARGIN`]).
    pub margin: f64,
    /// The chosen candidate.
    pub best: Candidate,
}

impl GridSearch {
    /// The choice among `evaluations` (leave-one-out evaluations on the same folds, `default`
    /// among them) by leave-one-out reproduction error, the mean position error of clamp's
    /// reproductions of held-out demonstrations (never a likelihood: held-out log-likelihoods
    /// under nearly singular covariances are too fragile to rank settings with few
    /// demonstrations). A candidate other than `default` qualifies when its mean error is at
    /// least [`SELECTION_MARGIN`] below the default's, it has the lower error on more than half
    /// of the folds, and its improvement passes a one-sided paired t-test across the folds at
    /// the 5 % level ([`t_quantile_95`]); the qualifying candidate of lowest mean error is
    /// chosen, else the default.
    pub fn new(
        evaluations: &[(Candidate, Evaluation)],
        default: &Candidate,
    ) -> Result<Self, EvaluationError> {
        let (_, reference) = evaluations
            .iter()
            .find(|(c, _)| c == default)
            .ok_or_else(|| {
                EvaluationError::Invalid(format!(
                    "the grid must contain the default settings ({})",
                    default.describe()
                ))
            })?;
        let folds = reference.folds.len();
        let errors = |e: &Evaluation| -> Vec<f64> {
            e.folds
                .iter()
                .map(|f| f.clamp.mean_position_error)
                .collect()
        };
        let default_errors = errors(reference);
        let threshold = (1.0 - SELECTION_MARGIN) * reference.clamp.mean_position_error;
        let mut folds_won = Vec::with_capacity(evaluations.len());
        let mut t_statistics = Vec::with_capacity(evaluations.len());
        let mut best = (default.clone(), reference.clamp.mean_position_error);
        for (c, e) in evaluations {
            if e.folds.len() != folds {
                return Err(EvaluationError::Invalid(format!(
                    "grid candidates evaluated on different folds ({} has {}, the default {folds})",
                    c.describe(),
                    e.folds.len()
                )));
            }
            let candidate_errors = errors(e);
            let won = candidate_errors
                .iter()
                .zip(&default_errors)
                .filter(|(x, d)| x < d)
                .count();
            folds_won.push(won);
            let t = paired_t(&candidate_errors, &default_errors);
            t_statistics.push(t);
            let error = e.clamp.mean_position_error;
            if c != default
                && 2 * won > folds
                && error <= threshold
                && error < best.1
                && t >= t_quantile_95(folds - 1)
            {
                best = (c.clone(), error);
            }
        }
        Ok(GridSearch {
            results: evaluations
                .iter()
                .map(|(c, e)| (c.clone(), e.clamp.clone()))
                .collect(),
            folds_won,
            paired_t: t_statistics,
            folds,
            default: default.clone(),
            margin: SELECTION_MARGIN,
            best: best.0,
        })
    }

    /// Every candidate's mean position error and folds won against the default, and the choice,
    /// one per line.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "leave-one-out mean position error per setting (folds better than the default, of {}):\n",
            self.folds
        );
        for ((c, m), won) in self.results.iter().zip(&self.folds_won) {
            if *c == self.default {
                s += &format!(
                    "  {}: {:.2} mm (default)\n",
                    c.describe(),
                    m.mean_position_error * 1e3
                );
            } else {
                s += &format!(
                    "  {}: {:.2} mm ({won})\n",
                    c.describe(),
                    m.mean_position_error * 1e3
                );
            }
        }
        if self.best == self.default {
            s += &format!(
                "best: {} (the default: no setting is {:.0} % better on average, on most folds and by a paired t-test)",
                self.best.describe(),
                self.margin * 100.0
            );
        } else {
            s += &format!("best: {}", self.best.describe());
        }
        s
    }
}

/// A grid's evaluations with the best candidate: what `clamp evaluate` reports.
#[derive(Clone, Debug)]
pub struct GridEvaluation {
    /// Every candidate's leave-one-out evaluation, in the grid's order.
    pub evaluations: Vec<(Candidate, Evaluation)>,
    /// The candidates' clamp metrics and the best of them.
    pub search: GridSearch,
}

impl GridEvaluation {
    /// The evaluations (`default` among them) and the search over them.
    pub fn new(
        evaluations: Vec<(Candidate, Evaluation)>,
        default: &Candidate,
    ) -> Result<Self, EvaluationError> {
        let search = GridSearch::new(&evaluations, default)?;
        Ok(Self {
            evaluations,
            search,
        })
    }

    /// The best candidate's evaluation.
    pub fn best(&self) -> &Evaluation {
        &self
            .evaluations
            .iter()
            .find(|(c, _)| *c == self.search.best)
            .expect("the best is one of the candidates")
            .1
    }

    /// What `clamp evaluate --json` prints for an evaluation with `settings`: robot, goal,
    /// promp_basis, evaluations (each {settings, evaluation}), default and best, keys in sorted
    /// order.
    pub fn to_json(&self, settings: &EvaluationSettings) -> serde_json::Value {
        let all: Vec<serde_json::Value> = self
            .evaluations
            .iter()
            .map(|(c, e)| serde_json::json!({"settings": c, "evaluation": e}))
            .collect();
        serde_json::json!({
            "robot": settings.robot.name(),
            "goal": settings.goal,
            "promp_basis": settings.promp.basis,
            "evaluations": all,
            "default": self.search.default,
            "best": self.search.best,
        })
    }
}

/// The training set prepared for the candidates of one number of states. Candidates come grouped
/// by it ([`GridAxes::candidates`]), so keeping the last one prepares each group once.
#[derive(Default)]
struct PreparedSet(Option<(Option<usize>, TrainingSet)>);

impl PreparedSet {
    /// `demos` prepared with `prepare`, its `num_states` replaced by `states` where given.
    fn get(
        &mut self,
        demos: &[Demonstration],
        prepare: &PrepareSettings,
        states: Option<usize>,
    ) -> Result<&TrainingSet, EvaluationError> {
        if self.0.as_ref().is_none_or(|(s, _)| *s != states) {
            let group = PrepareSettings {
                num_states: states.or(prepare.num_states),
                ..prepare.clone()
            };
            self.0 = Some((states, demonstration::prepare(demos, &group)?));
        }
        Ok(&self.0.as_ref().expect("prepared above").1)
    }
}

/// Evaluates every candidate by leave-one-out on `demos`, prepared with `prepare` (its
/// `num_states` replaced by the candidate's where it has one); `progress` names the candidate.
pub fn evaluate_grid(
    demos: &[Demonstration],
    prepare: &PrepareSettings,
    base: &LearnSettings,
    settings: &EvaluationSettings,
    candidates: &[Candidate],
    progress: &dyn Progress,
) -> Result<Vec<(Candidate, Evaluation)>, EvaluationError> {
    let mut evaluations = Vec::with_capacity(candidates.len());
    // Candidates come grouped by their number of states: prepare once per group.
    let mut prepared = PreparedSet::default();
    for (i, c) in candidates.iter().enumerate() {
        progress.set_message(&format!("setting {} of {}", i + 1, candidates.len()));
        let set = prepared.get(demos, prepare, c.states)?;
        let mut s = settings.clone();
        s.learn = c.learn_settings(base);
        evaluations.push((c.clone(), leave_one_out(set, &s)?));
    }
    Ok(evaluations)
}

/// The search of `clamp learn --auto`: the candidates of [`GridAxes::auto`] around `base`, each
/// scored by leave-one-out of `set` on a point robot of its dimension, chosen by
/// [`GridSearch::new`] with `base`'s λ and coupling as the default.
pub fn auto_settings(
    set: &TrainingSet,
    base: &LearnSettings,
) -> Result<GridSearch, EvaluationError> {
    let mut settings = EvaluationSettings::new(std::sync::Arc::new(point_robot(set.dims())?));
    settings.learn = base.clone();
    let default = Candidate::of(base, None);
    let candidates = GridAxes::auto(base, None).candidates_with(&default);
    let evaluations = evaluate_prepared(set, &settings, &candidates, &|_| {})?;
    GridSearch::new(&evaluations, &default)
}

/// Every candidate's leave-one-out evaluation on the prepared `set` (candidates' `states`
/// ignored), `progress` told each candidate's index before it runs.
fn evaluate_prepared(
    set: &TrainingSet,
    settings: &EvaluationSettings,
    candidates: &[Candidate],
    progress: &dyn Fn(usize),
) -> Result<Vec<(Candidate, Evaluation)>, EvaluationError> {
    candidates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            progress(i);
            let mut s = settings.clone();
            s.learn = c.learn_settings(&settings.learn);
            Ok((c.clone(), leave_one_out(set, &s)?))
        })
        .collect()
}

/// One outer fold of nested leave-one-out.
#[derive(Clone, Debug, serde::Serialize)]
pub struct NestedFold {
    /// The held-out demonstration's name.
    pub held_out: String,
    /// The settings the search chose from the other demonstrations alone.
    pub chosen: Candidate,
    /// The held-out reproduction learned with the chosen settings.
    pub auto: Metrics,
    /// The held-out reproduction learned with the default settings.
    pub default: Metrics,
}

/// Nested leave-one-out of the search: how the settings it chooses do on demonstrations it did
/// not see, next to the default settings on the same folds.
#[derive(Clone, Debug, serde::Serialize)]
pub struct NestedEvaluation {
    /// The default settings.
    pub default: Candidate,
    /// The candidates searched in every outer fold.
    pub candidates: Vec<Candidate>,
    /// The selection margin ([`SELECTION_MARGIN`]).
    pub margin: f64,
    /// One per demonstration, in the training set's order.
    pub folds: Vec<NestedFold>,
    /// The chosen settings' held-out metrics averaged over the outer folds.
    pub auto_mean: Metrics,
    /// The default settings' held-out metrics averaged over the same folds.
    pub default_mean: Metrics,
    /// auto_mean's mean position error relative to default_mean's, minus 1 (0.02: 2 % worse).
    pub relative_difference: f64,
}

impl NestedEvaluation {
    /// One line per outer fold (held out, chosen settings, both errors) and the means.
    pub fn describe(&self) -> String {
        let short = |s: &str| {
            std::path::Path::new(s)
                .file_name()
                .map_or(s.to_string(), |f| f.to_string_lossy().into_owned())
        };
        let mut s = format!(
            "nested leave-one-out: held-out mean position error, settings chosen from the other \
             demonstrations vs the default ({})\n{:<28} {:>10} {:>12}  chosen\n",
            self.default.describe(),
            "held out",
            "chosen mm",
            "default mm"
        );
        for f in &self.folds {
            s += &format!(
                "{:<28} {:>10.2} {:>12.2}  {}\n",
                short(&f.held_out),
                f.auto.mean_position_error * 1e3,
                f.default.mean_position_error * 1e3,
                f.chosen.describe()
            );
        }
        s += &format!(
            "{:<28} {:>10.2} {:>12.2}  ({:+.1} %)",
            "mean over folds",
            self.auto_mean.mean_position_error * 1e3,
            self.default_mean.mean_position_error * 1e3,
            self.relative_difference * 100.0
        );
        s
    }
}

/// Nested leave-one-out of the search over `candidates` (`default` added where missing) on
/// `demos` (at least 4), prepared with `prepare` once per number of states, all demonstrations
/// together as [`super::leave_one_out`] does. For each outer fold o the search runs on the other
/// demonstrations alone (inner leave-one-out, [`GridSearch::new`]); the held-out demonstration
/// is then reproduced by the skill learned from the others with the chosen settings, and with
/// the default's. The costs are M × candidates × (M − 1) inner reproductions plus M × candidates
/// outer ones.
pub fn nested_leave_one_out(
    demos: &[Demonstration],
    prepare: &PrepareSettings,
    settings: &EvaluationSettings,
    candidates: &[Candidate],
    default: &Candidate,
    progress: &dyn Progress,
) -> Result<NestedEvaluation, EvaluationError> {
    let m = demos.len();
    if m < 4 {
        return Err(EvaluationError::Invalid(format!(
            "nested leave-one-out needs at least 4 demonstrations (3 for the inner leave-one-out), got {m}"
        )));
    }
    let mut candidates = candidates.to_vec();
    if !candidates.contains(default) {
        candidates.insert(0, default.clone());
    }
    // Per candidate: the outer leave-one-out on all demonstrations, and per outer fold the inner
    // leave-one-out on the others.
    let mut outer: Vec<Evaluation> = Vec::with_capacity(candidates.len());
    let mut inner: Vec<Vec<(Candidate, Evaluation)>> = vec![Vec::new(); m];
    let mut prepared = PreparedSet::default();
    for (ci, c) in candidates.iter().enumerate() {
        let set = prepared.get(demos, prepare, c.states)?;
        let mut s = settings.clone();
        s.learn = c.learn_settings(&settings.learn);
        progress.set_message(&format!(
            "setting {} of {}: outer folds",
            ci + 1,
            candidates.len()
        ));
        outer.push(leave_one_out(set, &s)?);
        for (o, fold) in inner.iter_mut().enumerate() {
            progress.set_message(&format!(
                "setting {} of {}: inner folds without {} of {m}",
                ci + 1,
                candidates.len(),
                o + 1
            ));
            fold.push((c.clone(), leave_one_out(&set.without(o)?, &s)?));
        }
    }
    let default_index = candidates
        .iter()
        .position(|c| c == default)
        .expect("the default was added");
    let mut folds = Vec::with_capacity(m);
    for (o, evaluations) in inner.iter().enumerate() {
        let chosen = GridSearch::new(evaluations, default)?.best;
        let ci = candidates
            .iter()
            .position(|c| *c == chosen)
            .expect("the search chooses a candidate");
        folds.push(NestedFold {
            held_out: outer[default_index].folds[o].held_out.clone(),
            chosen,
            auto: outer[ci].folds[o].clamp.clone(),
            default: outer[default_index].folds[o].clamp.clone(),
        });
    }
    let auto_mean = Metrics::mean(&folds.iter().map(|f| &f.auto).collect::<Vec<_>>());
    let default_mean = Metrics::mean(&folds.iter().map(|f| &f.default).collect::<Vec<_>>());
    Ok(NestedEvaluation {
        default: default.clone(),
        candidates,
        margin: SELECTION_MARGIN,
        relative_difference: auto_mean.mean_position_error / default_mean.mean_position_error - 1.0,
        folds,
        auto_mean,
        default_mean,
    })
}

/// The point robot of the demonstrations' dimension, which reproduces them in the workspace.
pub fn point_robot(dims: usize) -> Result<crate::robot::RobotModel, EvaluationError> {
    if !(dims == 2 || dims == 3) {
        return Err(EvaluationError::Invalid(format!(
            "the demonstrations are {dims}-D; the point robots are 2-D or 3-D: give --robot"
        )));
    }
    Ok(crate::robot::builtin::point_robot(dims))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::Fold;

    fn metrics(error: f64) -> Metrics {
        Metrics {
            mean_position_error: error,
            final_position_error: error,
            dtw_distance: error,
            velocity_rmse: error,
            swept_area: None,
        }
    }

    /// A leave-one-out evaluation whose clamp folds have these mean position errors.
    fn evaluation(errors: &[f64]) -> Evaluation {
        let folds: Vec<Fold> = errors
            .iter()
            .enumerate()
            .map(|(i, &e)| Fold {
                held_out: format!("demo {i}"),
                clamp: metrics(e),
                mean: metrics(1.0),
                promp: metrics(1.0),
                iterations: 1,
            })
            .collect();
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        Evaluation {
            folds,
            clamp: metrics(mean),
            mean: metrics(1.0),
            promp: metrics(1.0),
        }
    }

    fn candidate(lambda: f64) -> Candidate {
        Candidate {
            lambda,
            coupling: Coupling::PerAxis,
            states: None,
        }
    }

    #[test]
    fn the_default_stays_unless_a_candidate_wins_by_the_margin_on_most_folds() {
        let default = candidate(1e-10);
        let base = [10.0, 12.0, 9.0, 11.0, 10.0, 8.0]; // mean 10
        let scaled = |f: f64| base.map(|e| e * f);
        // 4 % better on every fold: inside the margin, a near-tie.
        let near = vec![
            (default.clone(), evaluation(&base)),
            (candidate(1e-6), evaluation(&scaled(0.96))),
        ];
        assert_eq!(GridSearch::new(&near, &default).unwrap().best, default);
        // 20 % better on average, but from one fold: it wins 1 of 6.
        let lucky = vec![
            (default.clone(), evaluation(&base)),
            (
                candidate(1e-6),
                evaluation(&[10.5, 12.5, 9.5, 11.5, 10.5, 0.0]),
            ),
        ];
        let search = GridSearch::new(&lucky, &default).unwrap();
        assert_eq!(search.best, default);
        assert_eq!(search.folds_won, vec![0, 1]);
        // Clearly better (30 %) and better on 5 of 6 folds: chosen, and of two such candidates
        // the lower mean.
        let mut better = scaled(0.7);
        better[0] = 10.5;
        let clear = vec![
            (candidate(1e-3), evaluation(&scaled(0.9))),
            (default.clone(), evaluation(&base)),
            (candidate(1e-6), evaluation(&better)),
        ];
        let search = GridSearch::new(&clear, &default).unwrap();
        assert_eq!(search.best, candidate(1e-6));
        assert_eq!(search.folds_won, vec![6, 0, 5]);
        assert!(search.describe().contains("(default)"));
        // The default must be in the grid.
        assert!(GridSearch::new(&clear[..1], &default)
            .unwrap_err()
            .to_string()
            .contains("must contain the default settings"));
    }

    #[test]
    fn the_default_is_always_among_the_candidates() {
        let base = LearnSettings {
            lambda: 0.5,
            ..LearnSettings::default()
        };
        let default = Candidate::of(&base, Some(30));
        let mut axes = GridAxes::single(&base, Some(30));
        axes.set_axis("lambda=1e-6,1e-3").unwrap();
        axes.set_axis("states=20,30").unwrap();
        let candidates = axes.candidates_with(&default);
        assert_eq!(candidates.len(), 5);
        // Inserted with its number of states, where the group is prepared.
        assert_eq!(candidates[2], default);
        assert!(GridAxes::auto(&base, None)
            .candidates()
            .contains(&Candidate::of(&base, None)));
    }
}
