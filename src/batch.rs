//! Many scenarios of one skill and robot, solved across all cores (`clamp reproduce --batch`):
//! each written as a trajectory, a solve report and a pre-execution check, plus a summary.
//!
//! The scenarios file (JSON); paths are relative to it, every key but `name` and a start is
//! optional, and `epsilon`/`cost_sigma` override the job's for that scenario:
//! ```json
//! {"scenarios": [
//!   {"name": "clamp-start", "start_pos": [0.2054, -0.4722, 0.2625],
//!    "seed_conf": [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83],
//!    "scene": "obstacle.json"},
//!   {"name": "from-conf", "start_conf": [...], "goal_pos": [...], "via": [{"t": 20, "pos": [...]}],
//!    "dataset": "ClampBoxClosing", "epsilon": 0.08}
//! ]}
//! ```

use crate::check::{CheckSettings, Verdict};
use crate::environment::{Environment, GridSettings, ObstacleSource};
use crate::error::{Error, Result, ResultExt};
use crate::problem::reproduction::{Goal, ReproductionSettings, Scenario, Start, ViaPoint};
use crate::progress::Progress;
use crate::report::{write_json, Failure};
use crate::reproduce::{Initialization, Reproducer, RunOptions};
use crate::robot::RobotModel;
use crate::skill::Skill;
use crate::solver::{Backend, SolverSettings};
use nalgebra::DVector;
use rayon::prelude::*;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What every scenario of a batch shares.
#[derive(Clone, Debug)]
pub struct BatchJob {
    /// The skill reproduced.
    pub skill: Skill,
    /// The robot reproducing it.
    pub robot: Arc<RobotModel>,
    /// The reproduction settings; a scenario may override ε and the cost σ.
    pub settings: ReproductionSettings,
    /// The optimiser's settings.
    pub solver: SolverSettings,
    /// The solver backend.
    pub backend: Backend,
    /// Also solve each scenario with the other backend and report the difference.
    pub cross_check: bool,
    /// How scenes without a grid of their own are sampled.
    pub grid: GridSettings,
    /// Also write each solution for a controller (retimed, at a rate) as
    /// `<name>.export.<csv|json|yaml|ros.json>`; `None`: only the support states.
    pub export: Option<BatchExport>,
}

/// What a batch writes for a controller next to each solution.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchExport {
    /// Retiming and rate.
    pub settings: crate::export::ExportSettings,
    /// The file format.
    pub format: crate::trajectory::TrajectoryFormat,
}

impl BatchExport {
    /// The file name of scenario `name`'s export.
    pub fn file_name(&self, name: &str) -> String {
        use crate::trajectory::TrajectoryFormat as F;
        let ext = match self.format {
            F::Csv => "csv",
            F::Json => "json",
            F::RosYaml => "yaml",
            F::RosJson => "ros.json",
        };
        format!("{name}.export.{ext}")
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BatchFile {
    scenarios: Vec<ScenarioFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ViaFile {
    t: f64,
    pos: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    start_pos: Option<Vec<f64>>,
    start_conf: Option<Vec<f64>>,
    seed_conf: Option<Vec<f64>>,
    goal_pos: Option<Vec<f64>>,
    goal_conf: Option<Vec<f64>>,
    #[serde(default)]
    via: Vec<ViaFile>,
    scene: Option<PathBuf>,
    dataset: Option<String>,
    sdf: Option<PathBuf>,
    epsilon: Option<f64>,
    cost_sigma: Option<f64>,
}

fn vector(
    name: &str,
    key: &str,
    v: &Option<Vec<f64>>,
    len: usize,
    what: &str,
) -> Result<Option<DVector<f64>>> {
    let Some(v) = v else { return Ok(None) };
    if v.len() != len {
        return Err(Error::invalid(format!(
            "scenario {name:?}: {key} has {} values, {what} has {len}",
            v.len()
        )));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(Error::invalid(format!(
            "scenario {name:?}: {key} value {} is not finite",
            i + 1
        )));
    }
    Ok(Some(DVector::from_column_slice(v)))
}

/// One scenario of a batch file, checked against the robot: what [`parse_scenarios`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchScenario {
    /// Names the output files: letters, digits, '-', '_' and '.' only, unique in the file.
    pub name: String,
    /// Start, goal and via points, checked against the robot's joints and workspace dimension.
    pub scenario: Scenario,
    /// `seed_conf`: the configuration the prior tracking's IK is seeded at, one value per joint
    /// (rad or m); `None`: the default seed ([`crate::reproduce::Initialization::Track`]).
    pub seed: Option<DVector<f64>>,
    /// Paths already resolved against the batch file's folder.
    pub obstacles: Option<ObstacleSource>,
    /// Overrides of the command line's ε and cost σ for this scenario.
    pub epsilon: Option<f64>,
    /// This scenario's σ_obs of the obstacle factors, replacing the job's.
    pub cost_sigma: Option<f64>,
}

/// Parses and checks batch-file text for a robot of `dof` joints and a `workspace_dim`-D
/// workspace; `file` names it in errors and anchors the scene and field paths. Reads no file.
pub fn parse_scenarios(
    text: &str,
    file: &Path,
    dof: usize,
    workspace_dim: usize,
    robot_name: &str,
) -> Result<Vec<BatchScenario>> {
    let parsed: BatchFile = serde_json::from_str(text)
        .map_err(|e| Error::invalid(format!("scenarios file {}: {e}", file.display())))?;
    if parsed.scenarios.is_empty() {
        return Err(Error::invalid(format!(
            "scenarios file {}: `scenarios` is empty",
            file.display()
        )));
    }
    let base = file.parent().unwrap_or(Path::new("."));
    check_scenarios(parsed, base, dof, workspace_dim, robot_name)
        .with_context(|| format!("scenarios file {}", file.display()))
}

/// Checks every scenario of a parsed batch file (paths in it relative to `base`).
fn check_scenarios(
    parsed: BatchFile,
    base: &Path,
    dof: usize,
    workspace_dim: usize,
    robot_name: &str,
) -> Result<Vec<BatchScenario>> {
    let (n, k) = (dof, workspace_dim);
    let joints = format!("robot {robot_name}");
    let workspace = format!("the {k}-D workspace of robot {robot_name}");
    let mut names = std::collections::BTreeSet::new();
    let mut out = Vec::with_capacity(parsed.scenarios.len());
    for s in parsed.scenarios {
        let name = s.name.clone();
        let valid = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !valid {
            return Err(Error::invalid(format!(
                "scenario name {name:?}: use letters, digits, '-', '_' and '.' only (it names \
                 the output files)"
            )));
        }
        if !names.insert(name.clone()) {
            return Err(Error::invalid(format!(
                "scenario name {name:?} appears twice"
            )));
        }
        let start = match (
            vector(&name, "start_conf", &s.start_conf, n, &joints)?,
            vector(&name, "start_pos", &s.start_pos, k, &workspace)?,
        ) {
            (Some(q), None) => Start::Configuration(q),
            (None, Some(p)) => Start::Position(p),
            _ => {
                return Err(Error::invalid(format!(
                    "scenario {name:?}: give exactly one of start_conf and start_pos"
                )))
            }
        };
        let goal = match (
            vector(&name, "goal_conf", &s.goal_conf, n, &joints)?,
            vector(&name, "goal_pos", &s.goal_pos, k, &workspace)?,
        ) {
            (Some(q), None) => Some(Goal::Configuration(q)),
            (None, Some(p)) => Some(Goal::Position(p)),
            (None, None) => None,
            _ => {
                return Err(Error::invalid(format!(
                    "scenario {name:?}: give at most one of goal_conf and goal_pos"
                )))
            }
        };
        let mut via = Vec::new();
        for v in &s.via {
            via.push(ViaPoint {
                time: v.t,
                position: vector(&name, "via pos", &Some(v.pos.clone()), k, &workspace)?
                    .expect("given"),
            });
        }
        let obstacles = match (&s.scene, &s.dataset, &s.sdf) {
            (None, None, None) => None,
            (Some(p), None, None) => Some(ObstacleSource::Scene(base.join(p))),
            (None, Some(d), None) => Some(ObstacleSource::Dataset(d.clone())),
            (None, None, Some(p)) => Some(ObstacleSource::Sdf(base.join(p))),
            _ => {
                return Err(Error::invalid(format!(
                    "scenario {name:?}: give at most one of scene, dataset and sdf"
                )))
            }
        };
        out.push(BatchScenario {
            seed: vector(&name, "seed_conf", &s.seed_conf, n, &joints)?,
            scenario: Scenario { start, goal, via },
            obstacles,
            epsilon: s.epsilon,
            cost_sigma: s.cost_sigma,
            name,
        });
    }
    Ok(out)
}

/// Reads and checks the scenarios file `file` against the job's robot.
pub fn read_scenarios(job: &BatchJob, file: &Path) -> Result<Vec<BatchScenario>> {
    let text = crate::input_file::read_to_string(file)
        .map_err(|e| Error::io("cannot read the scenarios file", file, e))?;
    let robot = &job.robot;
    parse_scenarios(
        &text,
        file,
        robot.dof(),
        robot.workspace_dim(),
        robot.name(),
    )
}

/// The environment of every distinct obstacle source of the scenarios.
pub type Environments = BTreeMap<ObstacleSource, Environment>;

/// Loads each distinct obstacle source of `scenarios` once.
pub fn load_environments(
    job: &BatchJob,
    scenarios: &[BatchScenario],
    progress: &dyn Progress,
) -> Result<Environments> {
    let mut out = Environments::new();
    for s in scenarios {
        let Some(source) = &s.obstacles else { continue };
        if out.contains_key(source) {
            continue;
        }
        let env = Environment::load(source, &job.grid, Some(&job.robot), progress).with_context(
            || {
                let users: Vec<&str> = scenarios
                    .iter()
                    .filter(|q| q.obstacles.as_ref() == Some(source))
                    .map(|q| q.name.as_str())
                    .collect();
                format!("the obstacles of scenario(s) {}", users.join(", "))
            },
        )?;
        out.insert(source.clone(), env);
    }
    Ok(out)
}

/// A scenario's result: the check's verdict, or an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ScenarioVerdict {
    /// Solved and passed the pre-execution check.
    Pass,
    /// Solved and failed the pre-execution check.
    Fail,
    /// Could not be solved (see the outcome's `error`).
    Error,
}

impl From<Verdict> for ScenarioVerdict {
    fn from(v: Verdict) -> Self {
        match v {
            Verdict::Pass => ScenarioVerdict::Pass,
            Verdict::Fail => ScenarioVerdict::Fail,
        }
    }
}

impl ScenarioVerdict {
    /// "pass", "fail" or "error", as the summary writes it.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioVerdict::Pass => "pass",
            ScenarioVerdict::Fail => "fail",
            ScenarioVerdict::Error => "error",
        }
    }
}

/// One row of the summary.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ScenarioOutcome {
    /// The scenario's name.
    pub name: String,
    /// The pre-execution check's verdict, or an error when the scenario could not be solved.
    pub verdict: ScenarioVerdict,
    /// Why the scenario could not be solved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Optimiser iterations.
    pub iterations: Option<usize>,
    /// False when the optimiser stopped at its iteration limit (the run then exits with 4).
    pub converged: Option<bool>,
    /// The graph error at the solution.
    pub final_error: Option<f64>,
    /// Solve time, milliseconds.
    pub solve_ms: Option<f64>,
    /// Distance of the first state from the requested start.
    pub start_residual: Option<f64>,
    /// The closest approach to an obstacle in the exact check, metres.
    pub closest_distance: Option<f64>,
    /// The demonstration-based success score.
    pub success_score: Option<f64>,
    /// Why the check failed.
    pub reasons: Vec<String>,
    /// The report's warnings.
    pub warnings: Vec<String>,
}

/// The whole batch: what `summary.json` holds (keys in alphabetical order, as it always had).
#[derive(Clone, Debug, serde::Serialize)]
pub struct BatchSummary {
    /// The backend every scenario was solved with.
    pub backend: Backend,
    /// Scenarios that could not be solved.
    pub errors: usize,
    /// Scenarios that failed the check.
    pub failed: usize,
    /// Scenarios whose optimiser stopped at its iteration limit.
    pub not_converged: usize,
    /// Scenarios that passed the check.
    pub passed: usize,
    /// Every scenario's outcome, in the file's order.
    pub scenarios: Vec<ScenarioOutcome>,
    /// The scenarios file.
    pub scenarios_file: String,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the whole batch, milliseconds.
    pub wall_ms: f64,
}

impl BatchSummary {
    /// [`Failure::NotConverged`] when any scenario's optimiser stopped at its iteration limit
    /// (`max_iterations`), naming how many.
    pub fn not_converged_failure(&self, max_iterations: u32) -> Option<Failure> {
        (self.not_converged > 0).then(|| Failure::NotConverged {
            what: format!(
                "{} of {} scenarios (marked *)",
                self.not_converged,
                self.scenarios.len()
            ),
            max_iterations,
        })
    }
}

/// Solves, writes and checks one scenario.
fn run_one(
    job: &BatchJob,
    s: &BatchScenario,
    envs: &Environments,
    dir: &Path,
) -> Result<ScenarioOutcome> {
    let env = s.obstacles.as_ref().map(|o| &envs[o]);
    let reproducer = Reproducer {
        skill: &job.skill,
        robot: job.robot.clone(),
        environment: env,
        settings: ReproductionSettings {
            epsilon: s.epsilon.unwrap_or(job.settings.epsilon),
            cost_sigma: s.cost_sigma.unwrap_or(job.settings.cost_sigma),
            ..job.settings.clone()
        },
        solver: job.solver.clone(),
    };
    let options = RunOptions {
        backend: job.backend,
        initialization: match &s.seed {
            Some(seed) => Initialization::TrackFrom(seed.clone()),
            None => Initialization::Track,
        },
        cross_check: job.cross_check,
        check: Some(CheckSettings::default()),
    };
    let r = reproducer.run(&s.scenario, &options)?;
    crate::report::save_trajectory(
        &r.solution.trajectory,
        Some(&job.robot),
        &dir.join(format!("{}.csv", s.name)),
    )?;
    write_json(&dir.join(format!("{}.report.json", s.name)), &r.report)?;
    if let Some(export) = &job.export {
        let prepared =
            crate::export::prepare(&job.robot, &r.solution.trajectory, &export.settings)?;
        crate::trajectory::format::save(
            &prepared.dense,
            &crate::export::joint_names(&job.robot),
            export.format,
            &dir.join(export.file_name(&s.name)),
        )?;
    }
    let check = r.check.expect("asked for");
    write_json(&dir.join(format!("{}.check.json", s.name)), &check)?;
    let mut warnings = r.report.warnings.clone();
    if env.is_some_and(|e| e.scene.is_none()) {
        warnings.push(
            "obstacles from a saved field: the exact collision check needs a scene or dataset, \
             so only the field's clearance is reported"
                .into(),
        );
    }
    Ok(ScenarioOutcome {
        name: s.name.clone(),
        verdict: check.verdict.into(),
        error: None,
        iterations: Some(r.solution.iterations),
        converged: Some(r.report.converged),
        final_error: Some(r.solution.final_error),
        solve_ms: Some(r.solution.solve_ms),
        start_residual: Some(r.report.start_residual),
        closest_distance: check
            .collision
            .as_ref()
            .and_then(|c| c.closest.as_ref().map(|cl| cl.distance)),
        success_score: check.success.as_ref().map(|s| s.trajectory.score),
        reasons: check.reasons,
        warnings,
    })
}

/// Runs every scenario across all cores, writing `<name>.csv`, `.report.json` and
/// `.check.json` into `dir` and then `summary.json`; `file` is the scenarios file the summary
/// names. A scenario that cannot be solved is an outcome with an error, not the batch's error.
/// `progress` counts scenarios.
pub fn run(
    job: &BatchJob,
    scenarios: &[BatchScenario],
    envs: &Environments,
    file: &Path,
    dir: &Path,
    progress: &dyn Progress,
) -> Result<BatchSummary> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::io("cannot create the output directory", dir, e))?;
    progress.set_length(scenarios.len() as u64);
    let started = std::time::Instant::now();
    let outcomes: Vec<ScenarioOutcome> = scenarios
        .par_iter()
        .map(|s| {
            let outcome = run_one(job, s, envs, dir).unwrap_or_else(|e| ScenarioOutcome {
                name: s.name.clone(),
                verdict: ScenarioVerdict::Error,
                error: Some(crate::error::one_line(&e)),
                iterations: None,
                converged: None,
                final_error: None,
                solve_ms: None,
                start_residual: None,
                closest_distance: None,
                success_score: None,
                reasons: Vec::new(),
                warnings: Vec::new(),
            });
            progress.inc(1);
            progress.set_message(&s.name);
            outcome
        })
        .collect();
    let wall_ms = started.elapsed().as_secs_f64() * 1e3;
    let count = |v: ScenarioVerdict| outcomes.iter().filter(|o| o.verdict == v).count();
    let summary = BatchSummary {
        backend: job.backend,
        errors: count(ScenarioVerdict::Error),
        failed: count(ScenarioVerdict::Fail),
        not_converged: outcomes
            .iter()
            .filter(|o| o.converged == Some(false))
            .count(),
        passed: count(ScenarioVerdict::Pass),
        scenarios: outcomes,
        scenarios_file: file.display().to_string(),
        threads: rayon::current_num_threads(),
        wall_ms,
    };
    write_json(&dir.join("summary.json"), &summary)?;
    Ok(summary)
}
