//! The fixed benchmark set (`clamp bench`), timed on both backends in one run: learning the
//! box-closing skill; its reproduction on the JACO2 with CLAMP's obstacle, with CLAMP's LM
//! settings and with the default corrected solver; a 7-dof reaching skill among three boxes;
//! GPMP2's WAM example in the WAMDeskDataset; a synthetic 2D point-robot skill at several
//! sizes; and replanning (the planar arm around a moved ball, the WAM towards a new goal),
//! incrementally and from scratch. Each problem is solved up to `repeats` times and the median wall time of the solve
//! (no file I/O, no field sampling) is reported with the iterations and the final error.

use crate::error::{Error, Result};
use crate::examples::{self, Example};
use crate::progress::Progress;
use crate::solver::{self, Backend, Solution};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

/// One timed problem on one backend.
#[derive(Clone, Debug, Serialize)]
pub struct Timing {
    /// The problem's name.
    pub name: String,
    /// The backend that solved it ("gtsam" or "rust"; learning is "rust").
    pub backend: &'static str,
    /// Median wall time of the solve (or the learning), milliseconds; `None` when the backend
    /// is unavailable or failed (see `error`).
    pub median_ms: Option<f64>,
    /// Timed runs.
    pub runs: usize,
    /// Optimiser iterations of the last run.
    pub iterations: Option<usize>,
    /// Whether the optimiser stopped by its own test rather than at its iteration limit.
    pub converged: Option<bool>,
    /// `median_ms` per iteration.
    pub ms_per_iteration: Option<f64>,
    /// The graph error at the solution.
    pub final_error: Option<f64>,
    /// Why the backend could not solve it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The whole run.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// Where it ran.
    pub machine: Machine,
    /// Every problem on every backend.
    pub problems: Vec<Timing>,
    /// GTSAM median / Rust median, for problems both backends answered.
    pub ratios: BTreeMap<String, f64>,
}

/// The machine and build a benchmark ran on.
#[derive(Clone, Debug, Serialize)]
pub struct Machine {
    /// Available parallelism.
    pub cpus: usize,
    /// "release" or "debug".
    pub build: &'static str,
    /// clamp's version.
    pub clamp_version: &'static str,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

struct Limits {
    repeats: usize,
    max_seconds: f64,
}

/// Runs `once` up to `limits.repeats` times (at least once) and returns the median of the times
/// it reports and the last result.
fn repeat<T>(
    limits: &Limits,
    mut once: impl FnMut() -> Result<(f64, T)>,
) -> Result<(f64, usize, T)> {
    let mut times = Vec::new();
    let mut spent = 0.0;
    let mut last = None;
    while times.len() < limits.repeats.max(1) && (times.is_empty() || spent < limits.max_seconds) {
        let (ms, out) = once()?;
        times.push(ms);
        spent += ms / 1e3;
        last = Some(out);
    }
    let runs = times.len();
    Ok((median(times), runs, last.expect("at least one run")))
}

fn time_solve(example: &Example, backend: Backend, limits: &Limits) -> Timing {
    let result = repeat(limits, || {
        let s: Solution = solver::solve(
            backend,
            &example.problem,
            &example.initial,
            &example.settings,
        )?;
        Ok((s.solve_ms, s))
    });
    timing(&example.name, backend, &example.settings, result)
}

/// A timing of `solution`s found in `ms` (median) over `runs`, or of the error.
fn timing(
    name: &str,
    backend: Backend,
    settings: &crate::solver::SolverSettings,
    result: Result<(f64, usize, Solution)>,
) -> Timing {
    match result {
        Ok((ms, runs, s)) => Timing {
            name: name.to_string(),
            backend: backend.name(),
            median_ms: Some(ms),
            runs,
            iterations: Some(s.iterations),
            converged: Some(s.converged(settings)),
            ms_per_iteration: Some(ms / s.iterations.max(1) as f64),
            final_error: Some(s.final_error),
            error: None,
        },
        Err(e) => Timing {
            name: name.to_string(),
            backend: backend.name(),
            median_ms: None,
            runs: 0,
            iterations: None,
            converged: None,
            ms_per_iteration: None,
            final_error: None,
            error: Some(crate::error::one_line(&e)),
        },
    }
}

/// A replanning to time: a plan, and what changes at `at`.
struct ReplanCase {
    name: &'static str,
    robot: Arc<crate::robot::RobotModel>,
    before: crate::environment::Environment,
    /// The obstacles after the change, if they change.
    moved: Option<crate::environment::Environment>,
    start: crate::problem::planning::Boundary,
    goal: crate::problem::planning::Boundary,
    /// The goal after the change, if it changes.
    new_goal: Option<crate::problem::planning::Boundary>,
    settings: crate::problem::planning::PlanningSettings,
    solver: crate::solver::SolverSettings,
    at: f64,
}

/// The replanning cases: the moved ball of [`examples::replanning_example`] (a change that
/// moves the whole remaining horizon), and GPMP2's WAM example in the WAMDeskDataset with the
/// goal moved by 0.05 rad on three joints at t = 0.7 s (a small change).
fn replanning_cases(wanted: &dyn Fn(&str) -> bool) -> Result<Vec<ReplanCase>> {
    let mut cases = Vec::new();
    if wanted("replanning, planar arm, moved ball") {
        let e = examples::replanning_example()?;
        cases.push(ReplanCase {
            name: "replanning, planar arm, moved ball",
            robot: e.robot,
            before: e.before,
            moved: Some(e.moved),
            start: e.start,
            goal: e.goal,
            new_goal: None,
            settings: e.settings,
            solver: e.solver,
            at: e.at,
        });
    }
    if wanted("replanning, WAM desk, new goal") {
        let wam = examples::wam_planning(None)?;
        let field = crate::scene::datasets::Dataset::from_name("WAMDeskDataset")?
            .field(&crate::progress::Silent)?;
        let at_rest = |q: &[f64]| {
            crate::problem::planning::Boundary::at_rest(nalgebra::DVector::from_row_slice(q))
        };
        cases.push(ReplanCase {
            name: "replanning, WAM desk, new goal",
            robot: wam
                .problem
                .robot()
                .cloned()
                .ok_or_else(|| Error::invalid("the WAM example has a robot"))?,
            before: crate::environment::Environment::from_field(Arc::new(field)),
            moved: None,
            start: at_rest(&examples::WAM_START),
            goal: at_rest(&examples::WAM_GOAL),
            new_goal: Some(at_rest(&[0.05, 0.9, 0.05, 1.6, 0.0, -0.919, 1.55])),
            settings: crate::problem::planning::PlanningSettings {
                total_step: 10,
                total_time: 2.0,
                epsilon: 0.2,
                cost_sigma: 0.02,
                obs_check_inter: 9,
                ..Default::default()
            },
            solver: crate::solver::SolverSettings::gpmp2_planning(),
            at: 0.7,
        });
    }
    Ok(cases)
}

/// `case`'s remaining horizon solved from scratch (the straight line from the fixed state to
/// the goal, as `clamp plan` would) and incrementally (an ISAM2 update on GTSAM, the
/// warm-started solve on Rust; the ISAM2 session's set-up, which loads the plan before the
/// robot starts, is not timed).
fn time_replanning(
    case: &ReplanCase,
    only: Option<Backend>,
    limits: &Limits,
) -> Result<Vec<Timing>> {
    use crate::replan::Replanner;
    let planner = crate::plan::Planner {
        robot: Some(case.robot.clone()),
        environment: Some(&case.before),
        settings: case.settings.clone(),
        solver: case.solver.clone(),
    };
    let plan = planner.run(&case.start, &case.goal, Backend::Rust, false)?;
    let replanner = |backend| -> Result<Replanner> {
        let mut r = Replanner::new(
            Some(case.robot.clone()),
            Some(&case.before),
            case.settings.clone(),
            case.solver.clone(),
            plan.solution.trajectory.clone(),
            backend,
        )?;
        r.fix_state_at(case.at)?;
        if let Some(moved) = &case.moved {
            r.set_environment(Some(moved))?;
        }
        if let Some(goal) = &case.new_goal {
            r.change_goal(goal.clone())?;
        }
        Ok(r)
    };
    let remaining = replanner(Backend::Rust)?;
    let problem = remaining.remaining_problem()?;
    let warm = remaining.warm_start()?;
    let straight = crate::problem::init::straight_line(
        &warm.positions[0],
        &remaining.goal().conf,
        problem.num_intervals(),
        problem.delta_t(),
    )?;
    let mut out = Vec::new();
    for backend in [Backend::Gtsam, Backend::Rust] {
        if only.is_some_and(|b| b != backend) {
            continue;
        }
        let full = repeat(limits, || {
            let s = solver::solve(backend, &problem, &straight, &case.solver)?;
            Ok((s.solve_ms, s))
        });
        out.push(timing(
            &format!("{}: full solve of the remaining horizon", case.name),
            backend,
            &case.solver,
            full,
        ));
        let incremental = repeat(limits, || {
            let mut r = replanner(backend)?;
            let s = r.update()?.solution;
            Ok((s.solve_ms, s))
        });
        out.push(timing(
            &format!("{}: incremental update", case.name),
            backend,
            &case.solver,
            incremental,
        ));
    }
    Ok(out)
}

/// `example` solved with the default reproduction settings instead of its own (CLAMP's).
fn corrected(example: &Example) -> Example {
    Example {
        name: format!("{}, corrected solver", example.name),
        settings: crate::solver::SolverSettings::corrected(),
        ..example.clone()
    }
}

fn time_learning(limits: &Limits) -> Result<Timing> {
    let demos = examples::box_closing_demonstrations()?;
    let (ms, runs, skill) = repeat(limits, || {
        let started = Instant::now();
        let skill = examples::learn_unaligned(&demos, &crate::skill::LearnSettings::default())?;
        Ok((started.elapsed().as_secs_f64() * 1e3, skill))
    })?;
    Ok(Timing {
        name: format!(
            "learn box closing ({} demos, {} states, leave-one-out)",
            skill.num_demos(),
            skill.num_states()
        ),
        backend: "rust",
        median_ms: Some(ms),
        runs,
        iterations: None,
        converged: None,
        ms_per_iteration: None,
        final_error: None,
        error: None,
    })
}

/// What to time and how often.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchSettings {
    /// Largest number of timed runs per problem and backend (at least 1).
    pub repeats: usize,
    /// Stop repeating a problem on a backend once its runs have taken this long, seconds.
    pub max_seconds: f64,
    /// Only the problems whose name contains this text (case-insensitive).
    pub only: Option<String>,
    /// Only this backend (the ratios need both).
    pub backend: Option<Backend>,
    /// Sizes N of the 2D point-robot skill.
    pub point_sizes: Vec<usize>,
}

impl Default for BenchSettings {
    fn default() -> Self {
        Self {
            repeats: 5,
            max_seconds: 5.0,
            only: None,
            backend: None,
            point_sizes: vec![100, 1000, 10000],
        }
    }
}

/// Times the benchmark set (see the module docs); what is being timed goes to `progress`.
pub fn run(a: &BenchSettings, progress: &dyn Progress) -> Result<BenchReport> {
    if a.repeats == 0 {
        return Err(Error::invalid("--repeats must be at least 1"));
    }
    if !(a.max_seconds >= 0.0 && a.max_seconds.is_finite()) {
        return Err(Error::invalid(format!(
            "--max-seconds must be finite and ≥ 0, got {}",
            a.max_seconds
        )));
    }
    if let Some(n) = a.point_sizes.iter().find(|&&n| n < 1) {
        return Err(Error::invalid(format!(
            "--point-sizes: N = {n}; each must be at least 1"
        )));
    }
    let limits = Limits {
        repeats: a.repeats,
        max_seconds: a.max_seconds,
    };
    let wanted = |name: &str| {
        a.only
            .as_ref()
            .is_none_or(|o| name.to_lowercase().contains(&o.to_lowercase()))
    };
    let mut problems = Vec::new();
    if wanted("learn box closing") {
        progress.set_message("learning box closing");
        problems.push(time_learning(&limits)?);
    }

    // The problems, built once; fields are sampled before any clock starts.
    let mut set: Vec<Example> = Vec::new();
    let skill = examples::box_closing_skill()?;
    if wanted("box closing (jaco2, obstacle)") {
        progress.set_message("sampling CLAMP's obstacle field");
        let field = Arc::new(examples::box_closing_obstacle_field()?);
        let clamp = examples::box_closing_reproduction(&skill, Some(field))?;
        set.push(corrected(&clamp));
        set.push(clamp);
    }
    if wanted("reaching among boxes (jaco2-7), corrected solver") {
        progress.set_message("learning the reaching skill, sampling its boxes' field");
        let scene = examples::scene(examples::REACHING_BOXES_SCENE, "reaching_boxes.json")?;
        let field = Arc::new(examples::scene_field(&scene)?);
        let reach = examples::reaching_reproduction(&examples::reaching_skill()?, field)?;
        set.push(corrected(&reach));
    }
    if wanted("GPMP2 WAM example") {
        progress.set_message("building the WAMDeskDataset field");
        let field = crate::scene::datasets::Dataset::from_name("WAMDeskDataset")?
            .field(&crate::progress::Silent)?;
        set.push(examples::wam_planning(Some(Arc::new(field)))?);
    }
    for &n in &a.point_sizes {
        if wanted(&format!("2D point skill, N = {n}")) {
            progress.set_message(&format!("learning the 2D skill at N = {n}"));
            let skill = examples::point2d_skill(n + 1)?;
            set.push(examples::point2d_reproduction(&skill)?);
        }
    }
    for example in &set {
        for backend in [Backend::Gtsam, Backend::Rust] {
            if a.backend.is_some_and(|b| b != backend) {
                continue;
            }
            progress.set_message(&format!("{} on {}", example.name, backend.name()));
            problems.push(time_solve(example, backend, &limits));
        }
    }

    for case in replanning_cases(&wanted)? {
        progress.set_message(case.name);
        problems.extend(time_replanning(&case, a.backend, &limits)?);
    }

    let mut ratios = BTreeMap::new();
    let names: Vec<String> = problems.iter().map(|t| t.name.clone()).collect();
    for name in names {
        let ms = |b: &str| {
            problems
                .iter()
                .find(|t| t.name == name && t.backend == b)
                .and_then(|t| t.median_ms)
        };
        if let (Some(g), Some(r)) = (ms("gtsam"), ms("rust")) {
            ratios.insert(name.clone(), g / r);
        }
    }
    let report = BenchReport {
        machine: Machine {
            cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            build: if cfg!(debug_assertions) {
                "debug"
            } else {
                "release"
            },
            clamp_version: env!("CARGO_PKG_VERSION"),
        },
        problems,
        ratios,
    };
    Ok(report)
}
