//! How good is a skill before the robot moves? Leave-one-out evaluation (`clamp evaluate`): for
//! each demonstration in turn, learn from the others, reproduce from the held-out
//! demonstration's start (and goal), and compare the reproduction with what the demonstrator
//! did. Two baselines run on the same folds: the mean of the training demonstrations, and a
//! ProMP conditioned on the same start ([`promp`]). A grid over learning settings picks the
//! settings that generalise best (`clamp learn --auto`).
//!
//! The held-out demonstration is compared as prepared for learning (aligned and resampled with
//! all the others), so every method sees the same time grid.

pub mod grid;
pub mod promp;

pub use grid::{Candidate, GridSearch};

use crate::check::workspace_states;
use crate::demonstration::{align::dtw_path, TrainingSet};
use crate::problem::init::{self, TrackingSettings};
use crate::problem::reproduction::{
    reproduction_problem, Goal, ReproductionSettings, Scenario, Start,
};
use crate::robot::RobotModel;
use crate::skill::{self, LearnSettings};
use crate::solver::{self, Backend, SolverSettings};
use nalgebra::{DMatrix, DVector};
use promp::{Promp, PrompSettings};
use rayon::prelude::*;
use std::sync::Arc;

/// How one predicted trajectory compares with the held-out demonstration.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Mean over support states of ‖p − p_demo‖, metres.
    pub mean_position_error: f64,
    /// ‖p_N − p_demo,N‖, metres.
    pub final_position_error: f64,
    /// Mean Euclidean distance along the DTW alignment of the two paths, metres: the error in
    /// shape, forgiving timing.
    pub dtw_distance: f64,
    /// Root mean square over states and axes of ṗ − ṗ_demo, metres per second.
    pub velocity_rmse: f64,
    /// 2D only: the area swept between the two paths (Σ over intervals of the quadrilateral
    /// p_i, p_{i+1}, p_demo,i+1, p_demo,i), square metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub swept_area: Option<f64>,
}

impl Metrics {
    /// Compares `x` with `reference`, both 2k × (N + 1) states [p; ṗ].
    pub fn compare(x: &DMatrix<f64>, reference: &DMatrix<f64>) -> Metrics {
        let k = x.nrows() / 2;
        let n = x.ncols();
        let p = x.rows(0, k).into_owned();
        let q = reference.rows(0, k).into_owned();
        let errors: Vec<f64> = (0..n).map(|i| (p.column(i) - q.column(i)).norm()).collect();
        let path = dtw_path(&q, &p);
        let dtw = path
            .iter()
            .map(|&(i, j)| (q.column(i) - p.column(j)).norm())
            .sum::<f64>()
            / path.len() as f64;
        let dv = x.rows(k, k) - reference.rows(k, k);
        let swept_area = (k == 2).then(|| {
            (0..n - 1)
                .map(|i| {
                    let corners = [p.column(i), p.column(i + 1), q.column(i + 1), q.column(i)];
                    let mut twice = 0.0;
                    for c in 0..4 {
                        let (a, b) = (corners[c], corners[(c + 1) % 4]);
                        twice += a[0] * b[1] - b[0] * a[1];
                    }
                    twice.abs() / 2.0
                })
                .sum()
        });
        Metrics {
            mean_position_error: errors.iter().sum::<f64>() / n as f64,
            final_position_error: errors[n - 1],
            dtw_distance: dtw,
            velocity_rmse: (dv.norm_squared() / dv.len() as f64).sqrt(),
            swept_area,
        }
    }

    pub(crate) fn mean(all: &[&Metrics]) -> Metrics {
        let m = all.len() as f64;
        let avg = |f: &dyn Fn(&Metrics) -> f64| all.iter().map(|x| f(x)).sum::<f64>() / m;
        Metrics {
            mean_position_error: avg(&|x| x.mean_position_error),
            final_position_error: avg(&|x| x.final_position_error),
            dtw_distance: avg(&|x| x.dtw_distance),
            velocity_rmse: avg(&|x| x.velocity_rmse),
            swept_area: all[0]
                .swept_area
                .map(|_| avg(&|x| x.swept_area.unwrap_or(0.0))),
        }
    }
}

/// The methods compared, in the order they are reported.
pub const METHODS: [&str; 3] = ["clamp", "mean", "promp"];

/// One fold: the held-out demonstration and each method's metrics.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Fold {
    /// The held-out demonstration's name.
    pub held_out: String,
    /// The clamp reproduction: the skill learned from the other demonstrations, reproduced from
    /// the held-out start (and goal) by the solver.
    pub clamp: Metrics,
    /// The baseline that predicts the mean of the other demonstrations.
    pub mean: Metrics,
    /// The baseline ProMP learned from the other demonstrations, conditioned on the same start
    /// (and goal).
    pub promp: Metrics,
    /// LM iterations of the clamp reproduction.
    pub iterations: usize,
}

/// Every fold and the means over them.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// One fold per demonstration, in the training set's order.
    pub folds: Vec<Fold>,
    /// The clamp reproduction's metrics, averaged over the folds.
    pub clamp: Metrics,
    /// The mean baseline's metrics, averaged over the folds.
    pub mean: Metrics,
    /// The ProMP baseline's metrics, averaged over the folds.
    pub promp: Metrics,
}

/// How the folds are reproduced.
#[derive(Clone, Debug)]
pub struct EvaluationSettings {
    /// How each fold's skill is learned.
    pub learn: LearnSettings,
    /// The robot whose end effector reproduces the skill (a point robot of the demonstrations'
    /// dimension for workspace-only evaluation).
    pub robot: Arc<RobotModel>,
    /// IK seed for an arm's start.
    pub seed: Option<DVector<f64>>,
    /// Also condition on the held-out demonstration's final position.
    pub goal: bool,
    /// The reproduction problem's settings (GP and constraint noise, obstacle terms, limits).
    pub reproduction: ReproductionSettings,
    /// The solver that reproduces each fold.
    pub solver: SolverSettings,
    /// The ProMP baseline's settings.
    pub promp: PrompSettings,
}

impl EvaluationSettings {
    /// clamp's defaults on `robot`: CLAMP's reproduction settings solved with the default
    /// (corrected) LM, ProMP with 30 bases.
    pub fn new(robot: Arc<RobotModel>) -> Self {
        EvaluationSettings {
            learn: LearnSettings::default(),
            robot,
            seed: None,
            goal: false,
            reproduction: ReproductionSettings::default(),
            solver: SolverSettings::corrected(),
            promp: PrompSettings::default(),
        }
    }
}

/// Why a leave-one-out evaluation could not be done.
#[derive(Debug, thiserror::Error)]
pub enum EvaluationError {
    /// Inputs that cannot be evaluated (fewer than 3 demonstrations, a robot whose workspace
    /// dimension is not the demonstrations'); the message says which.
    #[error("evaluation: {0}")]
    Invalid(String),
    /// The demonstrations could not be prepared for a candidate's number of states.
    #[error(transparent)]
    Demonstration(#[from] crate::demonstration::DemonstrationError),
    /// A grid axis that cannot be used (`--grid KEY=V1,V2,..`: an unknown key, a value that does
    /// not parse or is out of range); the message names the axis and the value.
    #[error("{0}")]
    Grid(String),
    /// One fold failed (learning its skill, building or solving the reproduction, fitting the
    /// ProMP baseline).
    #[error("fold {fold} (held out: {name}): {reason}")]
    Fold {
        /// The fold's index, = the held-out demonstration's, 0-based.
        fold: usize,
        /// The held-out demonstration's name.
        name: String,
        /// What failed, its message.
        reason: String,
    },
}

/// Leave-one-out over the demonstrations of `set` (at least 3: two to learn from).
pub fn leave_one_out(
    set: &TrainingSet,
    settings: &EvaluationSettings,
) -> Result<Evaluation, EvaluationError> {
    let m = set.num_demos();
    if m < 3 {
        return Err(EvaluationError::Invalid(format!(
            "leave-one-out needs at least 3 demonstrations (2 to learn from), got {m}"
        )));
    }
    if settings.robot.workspace_dim() != set.dims() {
        return Err(EvaluationError::Invalid(format!(
            "the demonstrations are {}-D but robot {} works in {}-D",
            set.dims(),
            settings.robot.name(),
            settings.robot.workspace_dim()
        )));
    }
    if settings.promp.basis < 2 {
        return Err(EvaluationError::Invalid(format!(
            "the ProMP baseline needs at least 2 basis functions, got {}",
            settings.promp.basis
        )));
    }
    let folds: Vec<Result<Fold, EvaluationError>> = (0..m)
        .into_par_iter()
        .map(|fold| {
            evaluate_fold(set, fold, settings).map_err(|reason| EvaluationError::Fold {
                fold,
                name: set.names()[fold].clone(),
                reason,
            })
        })
        .collect();
    let folds: Vec<Fold> = folds.into_iter().collect::<Result<_, _>>()?;
    let of = |f: fn(&Fold) -> &Metrics| Metrics::mean(&folds.iter().map(f).collect::<Vec<_>>());
    Ok(Evaluation {
        clamp: of(|f| &f.clamp),
        mean: of(|f| &f.mean),
        promp: of(|f| &f.promp),
        folds,
    })
}

fn evaluate_fold(
    set: &TrainingSet,
    fold: usize,
    settings: &EvaluationSettings,
) -> Result<Fold, String> {
    let k = set.dims();
    let held_out = set.demo(fold);
    let training = set.without(fold).map_err(|e| e.to_string())?;
    let start: DVector<f64> = held_out.column(0).rows(0, k).into_owned();
    let last = held_out.ncols() - 1;
    let goal: DVector<f64> = held_out.column(last).rows(0, k).into_owned();

    // clamp: learn from the others, reproduce by MAP inference from the held-out start.
    // Each fold is scored by reproduction, not by likelihood: no leave-one-out scores inside.
    let learn = LearnSettings {
        leave_one_out: false,
        ..settings.learn.clone()
    };
    let skill = skill::learn(&training, &learn).map_err(|e| e.to_string())?;
    let scenario = Scenario {
        start: Start::Position(start.clone()),
        goal: settings.goal.then(|| Goal::Position(goal.clone())),
        via: Vec::new(),
    };
    let problem = reproduction_problem(
        &skill,
        settings.robot.clone(),
        None,
        &scenario,
        &settings.reproduction,
    )
    .map_err(|e| e.to_string())?;
    let initial = init::track_skill(
        &skill,
        &settings.robot,
        &scenario,
        settings.seed.as_ref(),
        &TrackingSettings::default(),
    )
    .map_err(|e| e.to_string())?;
    let solution = solver::solve(Backend::Rust, &problem, &initial, &settings.solver)
        .map_err(|e| e.to_string())?;
    let reproduced =
        workspace_states(&settings.robot, &solution.trajectory).map_err(|e| e.to_string())?;

    // The mean of the training demonstrations.
    let mean = training.demos().iter().fold(
        DMatrix::zeros(held_out.nrows(), held_out.ncols()),
        |a, x| a + x,
    ) / training.num_demos() as f64;

    // ProMP conditioned on the same start (and goal).
    let mut promp = Promp::fit(training.demos(), set.delta_t(), &settings.promp)?;
    promp.condition(0, &start);
    if settings.goal {
        promp.condition(last, &goal);
    }
    Ok(Fold {
        held_out: set.names()[fold].clone(),
        clamp: Metrics::compare(&reproduced, held_out),
        mean: Metrics::compare(&mean, held_out),
        promp: Metrics::compare(&promp.mean_trajectory(), held_out),
        iterations: solution.iterations,
    })
}
