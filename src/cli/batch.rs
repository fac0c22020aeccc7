//! `clamp reproduce --batch`: many scenarios of one skill and robot, solved across all cores,
//! each written as a trajectory, a solve report and a pre-execution check, plus a summary.
//!
//! The scenarios file (JSON); paths are relative to it, every key but `name` and a start is
//! optional, and `epsilon`/`cost_sigma` override the command line's for that scenario:
//! ```json
//! {"scenarios": [
//!   {"name": "clamp-start", "start_pos": [0.2054, -0.4722, 0.2625],
//!    "seed_conf": [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83],
//!    "scene": "obstacle.json"},
//!   {"name": "from-conf", "start_conf": [...], "goal_pos": [...], "via": [{"t": 20, "pos": [...]}],
//!    "dataset": "ClampBoxClosing", "epsilon": 0.08}
//! ]}
//! ```

use super::solve::{solve, write_json, write_trajectory, BackendArg, Report};
use crate::check::{check_trajectory, CheckSettings};
use crate::problem::init::{self, TrackingSettings};
use crate::problem::reproduction::{
    reproduction_problem, Goal, ReproductionSettings, Scenario, Start, ViaPoint,
};
use crate::robot::RobotModel;
use crate::scene::datasets::Dataset;
use crate::scene::field::Field;
use crate::scene::io::load_field;
use crate::scene::scene::{Scene, SceneSettings};
use crate::skill::Skill;
use crate::solver::SolverSettings;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::DVector;
use rayon::prelude::*;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What every scenario of a batch shares, from the command line.
pub struct BatchJob {
    pub skill: Skill,
    pub robot: Arc<RobotModel>,
    pub settings: ReproductionSettings,
    pub solver: SolverSettings,
    pub backend: BackendArg,
    pub cross_check: bool,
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

/// Where a scenario's obstacles come from; also the key fields are shared by.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Obstacles {
    Scene(PathBuf),
    Dataset(String),
    Sdf(PathBuf),
}

/// A scenario checked and ready to solve.
struct Planned {
    name: String,
    scenario: Scenario,
    seed: Option<DVector<f64>>,
    obstacles: Option<Obstacles>,
    settings: ReproductionSettings,
}

/// One row of the summary.
#[derive(serde::Serialize)]
struct Outcome {
    name: String,
    /// "pass"/"fail" from the pre-execution check, or "error" when the scenario could not be
    /// solved (see `error`).
    verdict: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
    iterations: Option<usize>,
    /// False when the optimiser stopped at its iteration limit (the run then exits with 4).
    converged: Option<bool>,
    final_error: Option<f64>,
    solve_ms: Option<f64>,
    start_residual: Option<f64>,
    closest_distance: Option<f64>,
    success_score: Option<f64>,
    reasons: Vec<String>,
    warnings: Vec<String>,
}

fn vector(
    name: &str,
    key: &str,
    v: &Option<Vec<f64>>,
    len: usize,
    what: &str,
) -> anyhow::Result<Option<DVector<f64>>> {
    let Some(v) = v else { return Ok(None) };
    if v.len() != len {
        anyhow::bail!(
            "scenario {name:?}: {key} has {} values, {what} has {len}",
            v.len()
        );
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        anyhow::bail!("scenario {name:?}: {key} value {} is not finite", i + 1);
    }
    Ok(Some(DVector::from_column_slice(v)))
}

/// One scenario of a batch file, checked against the robot: what [`parse_scenarios`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchScenario {
    /// Names the output files: letters, digits, '-', '_' and '.' only, unique in the file.
    pub name: String,
    pub scenario: Scenario,
    pub seed: Option<DVector<f64>>,
    /// Paths already resolved against the batch file's folder.
    pub obstacles: Option<Obstacles>,
    /// Overrides of the command line's ε and cost σ for this scenario.
    pub epsilon: Option<f64>,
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
) -> anyhow::Result<Vec<BatchScenario>> {
    let parsed: BatchFile =
        serde_json::from_str(text).with_context(|| format!("scenarios file {}", file.display()))?;
    if parsed.scenarios.is_empty() {
        anyhow::bail!("scenarios file {}: `scenarios` is empty", file.display());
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
) -> anyhow::Result<Vec<BatchScenario>> {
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
            anyhow::bail!(
                "scenario name {name:?}: use letters, digits, '-', '_' and '.' only (it names \
                 the output files)"
            );
        }
        if !names.insert(name.clone()) {
            anyhow::bail!("scenario name {name:?} appears twice");
        }
        let start = match (
            vector(&name, "start_conf", &s.start_conf, n, &joints)?,
            vector(&name, "start_pos", &s.start_pos, k, &workspace)?,
        ) {
            (Some(q), None) => Start::Configuration(q),
            (None, Some(p)) => Start::Position(p),
            _ => anyhow::bail!("scenario {name:?}: give exactly one of start_conf and start_pos"),
        };
        let goal = match (
            vector(&name, "goal_conf", &s.goal_conf, n, &joints)?,
            vector(&name, "goal_pos", &s.goal_pos, k, &workspace)?,
        ) {
            (Some(q), None) => Some(Goal::Configuration(q)),
            (None, Some(p)) => Some(Goal::Position(p)),
            (None, None) => None,
            _ => anyhow::bail!("scenario {name:?}: give at most one of goal_conf and goal_pos"),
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
            (Some(p), None, None) => Some(Obstacles::Scene(base.join(p))),
            (None, Some(d), None) => Some(Obstacles::Dataset(d.clone())),
            (None, None, Some(p)) => Some(Obstacles::Sdf(base.join(p))),
            _ => anyhow::bail!("scenario {name:?}: give at most one of scene, dataset and sdf"),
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

fn plan_scenarios(job: &BatchJob, file: &Path) -> anyhow::Result<Vec<Planned>> {
    let text = crate::input_file::read_to_string(file)
        .with_context(|| format!("cannot read the scenarios file {}", file.display()))?;
    let robot = &job.robot;
    let parsed = parse_scenarios(
        &text,
        file,
        robot.dof(),
        robot.workspace_dim(),
        robot.name(),
    )?;
    Ok(parsed
        .into_iter()
        .map(|s| Planned {
            settings: ReproductionSettings {
                epsilon: s.epsilon.unwrap_or(job.settings.epsilon),
                cost_sigma: s.cost_sigma.unwrap_or(job.settings.cost_sigma),
                ..job.settings.clone()
            },
            name: s.name,
            scenario: s.scenario,
            seed: s.seed,
            obstacles: s.obstacles,
        })
        .collect())
}

/// The field and, where it is known, the exact scene of every distinct obstacle source.
type Environments = BTreeMap<Obstacles, (Arc<Field>, Option<Scene>)>;

fn load_environments(planned: &[Planned], bar: &ProgressBar) -> anyhow::Result<Environments> {
    let mut out = Environments::new();
    for p in planned {
        let Some(o) = &p.obstacles else { continue };
        if out.contains_key(o) {
            continue;
        }
        bar.set_message(format!("building the field of {o:?}"));
        let env = (|| -> anyhow::Result<_> {
            Ok(match o {
                Obstacles::Scene(path) => {
                    let scene = Scene::load(path)?;
                    let field = scene
                        .field(&SceneSettings::default(), &ProgressBar::hidden())
                        .with_context(|| format!("building the field of {}", path.display()))?;
                    (Arc::new(field), Some(scene))
                }
                Obstacles::Dataset(name) => {
                    let ds = Dataset::from_name(name)?;
                    let map = ds.map();
                    (
                        Arc::new(map.field(&ProgressBar::hidden())?),
                        Some(map.scene()),
                    )
                }
                Obstacles::Sdf(path) => (Arc::new(load_field(path)?), None),
            })
        })()
        .with_context(|| {
            let users: Vec<&str> = planned
                .iter()
                .filter(|q| q.obstacles.as_ref() == Some(o))
                .map(|q| q.name.as_str())
                .collect();
            format!("the obstacles of scenario(s) {}", users.join(", "))
        })?;
        out.insert(o.clone(), env);
    }
    Ok(out)
}

/// Solves, writes and checks one scenario.
fn run_one(
    job: &BatchJob,
    p: &Planned,
    envs: &Environments,
    dir: &Path,
) -> anyhow::Result<Outcome> {
    let env = p.obstacles.as_ref().map(|o| &envs[o]);
    let field = env.map(|(f, _)| f.clone());
    let problem = reproduction_problem(
        &job.skill,
        job.robot.clone(),
        field,
        &p.scenario,
        &p.settings,
    )?;
    let initial = init::track_skill(
        &job.skill,
        &job.robot,
        &p.scenario,
        p.seed.as_ref(),
        &TrackingSettings::default(),
    )?;
    let solution = solve(job.backend, &problem, &initial, &job.solver)?;
    let traj = &solution.trajectory;
    write_trajectory(traj, Some(&job.robot), &dir.join(format!("{}.csv", p.name)))?;

    let mut report = Report::reproduction(
        job.backend,
        &job.solver,
        &problem,
        &p.scenario,
        &solution,
        p.settings.qc,
    )?;
    if job.cross_check {
        report.cross_check(job.backend, &problem, &initial, &job.solver, &solution)?;
    }
    write_json(&dir.join(format!("{}.report.json", p.name)), &report)?;

    let scene = env.and_then(|(_, s)| s.as_ref());
    let check = check_trajectory(
        &job.robot,
        traj,
        scene,
        Some(&job.skill),
        &CheckSettings::default(),
    )?;
    write_json(&dir.join(format!("{}.check.json", p.name)), &check)?;
    let mut warnings = report.warnings.clone();
    if env.is_some() && scene.is_none() {
        warnings.push(
            "obstacles from a saved field: the exact collision check needs a scene or dataset, \
             so only the field's clearance is reported"
                .into(),
        );
    }
    Ok(Outcome {
        name: p.name.clone(),
        verdict: check.verdict.into(),
        error: None,
        iterations: Some(solution.iterations),
        converged: Some(report.converged),
        final_error: Some(solution.final_error),
        solve_ms: Some(solution.solve_ms),
        start_residual: Some(report.start_residual),
        closest_distance: check
            .collision
            .as_ref()
            .and_then(|c| c.closest.as_ref().map(|cl| cl.distance)),
        success_score: check.success.as_ref().map(|s| s.trajectory.score),
        reasons: check.reasons,
        warnings,
    })
}

/// Runs the batch in `file`, writing into `dir`. Prints a table (or with `json`, the summary).
/// Fails at the end if any scenario could not be solved (exit 1), failed its check (exit 3) or
/// stopped at the iteration limit (exit 4); every other scenario is still written.
pub fn run(job: BatchJob, file: &Path, dir: &Path, json: bool) -> anyhow::Result<()> {
    let planned = plan_scenarios(&job, file)?;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output directory {}", dir.display()))?;
    let spinner = super::progress_spinner();
    let envs = load_environments(&planned, &spinner)?;
    spinner.finish_and_clear();

    let bar =
        ProgressBar::with_draw_target(Some(planned.len() as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} scenarios, {elapsed} ({eta} left) {msg}",
        )
        .expect("a valid template"),
    );
    let started = std::time::Instant::now();
    let outcomes: Vec<Outcome> = planned
        .par_iter()
        .map(|p| {
            let outcome = run_one(&job, p, &envs, dir).unwrap_or_else(|e| Outcome {
                name: p.name.clone(),
                verdict: "error".into(),
                error: Some(super::error_message(&e)),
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
            bar.inc(1);
            bar.set_message(p.name.clone());
            outcome
        })
        .collect();
    bar.finish_and_clear();
    let wall_ms = started.elapsed().as_secs_f64() * 1e3;

    let count = |v: &str| outcomes.iter().filter(|o| o.verdict == v).count();
    let (passed, failed, errors) = (count("pass"), count("fail"), count("error"));
    let not_converged = outcomes
        .iter()
        .filter(|o| o.converged == Some(false))
        .count();
    let summary = serde_json::json!({
        "scenarios_file": file.display().to_string(),
        "backend": job.backend.name(),
        "threads": rayon::current_num_threads(),
        "wall_ms": wall_ms,
        "passed": passed,
        "failed": failed,
        "errors": errors,
        "not_converged": not_converged,
        "scenarios": outcomes,
    });
    write_json(&dir.join("summary.json"), &summary)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "{:<24} {:>7} {:>6} {:>11} {:>10} {:>11} {:>9}",
            "scenario", "verdict", "iters", "final err", "solve ms", "closest m", "success"
        );
        let opt = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map_or("-".to_string(), f);
        for o in &outcomes {
            // An asterisk: stopped at the iteration limit.
            let iterations = match (o.iterations, o.converged) {
                (Some(i), Some(false)) => format!("{i}*"),
                (Some(i), _) => i.to_string(),
                (None, _) => "-".into(),
            };
            println!(
                "{:<24} {:>7} {:>6} {:>11} {:>10} {:>11} {:>9}",
                o.name,
                o.verdict,
                iterations,
                opt(o.final_error, &|v| format!("{v:.4e}")),
                opt(o.solve_ms, &|v| format!("{v:.1}")),
                opt(o.closest_distance, &|v| format!("{v:+.4}")),
                opt(o.success_score, &|v| format!("{v:.2}")),
            );
        }
        for o in &outcomes {
            if let Some(e) = &o.error {
                println!("  {}: error: {e}", o.name);
            }
            for r in &o.reasons {
                println!("  {}: {r}", o.name);
            }
        }
        println!(
            "{} scenarios in {:.2} s on {} threads: {passed} pass, {failed} fail, {errors} \
             error(s); wrote {}/<name>.csv, .report.json, .check.json and summary.json",
            outcomes.len(),
            wall_ms / 1e3,
            rayon::current_num_threads(),
            dir.display()
        );
    }
    if errors > 0 {
        anyhow::bail!(
            "{errors} of {} scenarios could not be solved (see above)",
            outcomes.len()
        );
    }
    if failed > 0 {
        eprintln!(
            "clamp: {failed} of {} scenarios failed the pre-execution check (see above)",
            outcomes.len()
        );
        return Err(super::check::CheckFailed.into());
    }
    if not_converged > 0 {
        return Err(super::solve::NotConverged {
            what: format!("{not_converged} of {} scenarios (marked *)", outcomes.len()),
            max_iterations: job.solver.max_iterations,
        }
        .into());
    }
    Ok(())
}
