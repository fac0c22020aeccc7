//! A grid over learning settings (ridge λ, coupling, support states), each candidate scored by
//! leave-one-out ([`super::leave_one_out`]); the best is the one with the lowest mean position
//! error of clamp's reproductions. `clamp evaluate --grid` prints it and `clamp learn --auto`
//! learns with it.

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
}

/// The grid's results and the best candidate (lowest clamp mean position error).
#[derive(Clone, Debug, serde::Serialize)]
pub struct GridSearch {
    /// Every candidate with clamp's metrics over the folds.
    pub results: Vec<(Candidate, Metrics)>,
    /// The best of them.
    pub best: Candidate,
}

impl GridSearch {
    /// The search over `results` (at least one).
    pub fn new(results: Vec<(Candidate, Metrics)>) -> Result<Self, EvaluationError> {
        let best = results
            .iter()
            .min_by(|a, b| a.1.mean_position_error.total_cmp(&b.1.mean_position_error))
            .ok_or_else(|| EvaluationError::Invalid("a grid needs at least one candidate".into()))?
            .0
            .clone();
        Ok(GridSearch { results, best })
    }

    /// Every candidate's mean position error and the best, one per line.
    pub fn describe(&self) -> String {
        let mut s = String::from("leave-one-out mean position error per setting:\n");
        for (c, m) in &self.results {
            s += &format!(
                "  {}: {:.2} mm\n",
                c.describe(),
                m.mean_position_error * 1e3
            );
        }
        s += &format!("best: {}", self.best.describe());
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
    /// The evaluations (at least one) and the search over their clamp metrics.
    pub fn new(evaluations: Vec<(Candidate, Evaluation)>) -> Result<Self, EvaluationError> {
        let search = GridSearch::new(
            evaluations
                .iter()
                .map(|(c, e)| (c.clone(), e.clamp.clone()))
                .collect(),
        )?;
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
    /// promp_basis, evaluations (each {settings, evaluation}) and best, keys in sorted order.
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
            "best": self.search.best,
        })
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
    let mut prepared: Option<(Option<usize>, TrainingSet)> = None;
    for (i, c) in candidates.iter().enumerate() {
        progress.set_message(&format!("setting {} of {}", i + 1, candidates.len()));
        if prepared
            .as_ref()
            .is_none_or(|(states, _)| *states != c.states)
        {
            let group = PrepareSettings {
                num_states: c.states.or(prepare.num_states),
                ..prepare.clone()
            };
            prepared = Some((c.states, demonstration::prepare(demos, &group)?));
        }
        let set = &prepared.as_ref().expect("prepared above").1;
        let mut s = settings.clone();
        s.learn = c.learn_settings(base);
        evaluations.push((c.clone(), leave_one_out(set, &s)?));
    }
    Ok(evaluations)
}

/// The search of `clamp learn --auto`: λ ∈ {1e-10, 1e-6, 1e-3} × coupling ∈ {per-axis, full}
/// by leave-one-out of `set` on a point robot of its dimension, around `base`.
pub fn auto_settings(
    set: &TrainingSet,
    base: &LearnSettings,
) -> Result<GridSearch, EvaluationError> {
    let mut settings = EvaluationSettings::new(std::sync::Arc::new(point_robot(set.dims())?));
    settings.learn = base.clone();
    let axes = GridAxes {
        lambdas: vec![1e-10, 1e-6, 1e-3],
        couplings: vec![Coupling::PerAxis, Coupling::Full],
        states: vec![None],
    };
    let mut results = Vec::new();
    for c in axes.candidates() {
        let mut s = settings.clone();
        s.learn = c.learn_settings(&settings.learn);
        let e = leave_one_out(set, &s)?;
        results.push((c, e.clamp));
    }
    GridSearch::new(results)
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
