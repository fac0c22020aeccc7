//! `clamp plan`: a trajectory between two joint states, GPMP2's planning graph.

use super::args;
use crate::problem::{init, planning};
use crate::solver::{Optimizer, Solution, SolverSettings};
use anyhow::Context;
use clap::{Args, ValueEnum};
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum OptimizerArg {
    /// Levenberg-Marquardt
    Lm,
    /// Gauss-Newton
    Gn,
    /// Powell's dogleg (GPMP2's default)
    Dogleg,
}

impl From<OptimizerArg> for Optimizer {
    fn from(o: OptimizerArg) -> Self {
        match o {
            OptimizerArg::Lm => Optimizer::LevenbergMarquardt,
            OptimizerArg::Gn => Optimizer::GaussNewton,
            OptimizerArg::Dogleg => Optimizer::Dogleg,
        }
    }
}

/// Plan a joint-space trajectory from a start to a goal state as GPMP2's BatchTrajOptimize does:
/// tight priors on the start and goal configurations and velocities, and a constant-velocity
/// Gaussian-process prior (acceleration PSD Qc) on every interval, optimised by GTSAM. Without
/// obstacles the answer is the minimum-acceleration trajectory (a cubic per joint). Defaults are
/// GPMP2's TrajOptimizerSetting.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct PlanArgs {
    /// Start configuration, comma-separated joint values (rad or m), e.g. "0,0.5,-1"
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    start_conf: String,
    /// Goal configuration, same length as --start-conf
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    goal_conf: String,
    /// Start velocity [default: zeros]
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    start_vel: Option<String>,
    /// Goal velocity [default: zeros]
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    goal_vel: Option<String>,
    /// Duration of the trajectory, seconds (GPMP2 total_time)
    #[arg(
        long,
        default_value_t = 1.0,
        value_name = "T",
        allow_negative_numbers = true
    )]
    total_time: f64,
    /// Number of intervals N; the trajectory has N + 1 support states (GPMP2 total_step)
    #[arg(long, default_value_t = 10, value_name = "N")]
    steps: usize,
    /// GP acceleration PSD: one value for Qc = q·I, or one value per joint for a diagonal Qc
    #[arg(
        long,
        default_value = "1",
        value_name = "Q",
        allow_hyphen_values = true
    )]
    qc: String,
    /// σ of the start/goal configuration and velocity priors (GPMP2 conf/vel_prior_model)
    #[arg(
        long,
        default_value_t = 1e-4,
        value_name = "S",
        allow_negative_numbers = true
    )]
    prior_sigma: f64,
    /// Optimiser
    #[arg(long, value_enum, default_value = "dogleg")]
    optimizer: OptimizerArg,
    /// Maximum number of iterations (GPMP2 max_iter)
    #[arg(long, default_value_t = 50, value_name = "K")]
    max_iter: u32,
    /// Relative error decrease that stops the optimiser (GPMP2 rel_thresh)
    #[arg(
        long,
        default_value_t = 1e-2,
        value_name = "R",
        allow_negative_numbers = true
    )]
    rel_thresh: f64,
    /// Initial LM damping (GTSAM lambdaInitial)
    #[arg(
        long,
        default_value_t = 1e-5,
        value_name = "L",
        allow_negative_numbers = true
    )]
    lambda_initial: f64,
    /// Solver backend
    #[arg(long, value_enum, default_value = "gtsam")]
    backend: BackendArg,
    /// Output trajectory CSV: t, q1..qn, qd1..qdn
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Also write a JSON report (errors, iterations, timings, boundary residuals)
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Print the report as JSON on stdout instead of the summary
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum BackendArg {
    /// GTSAM's optimisers on the C++ factors (needs the `gtsam` feature)
    Gtsam,
}

#[derive(serde::Serialize)]
struct Report {
    backend: &'static str,
    optimizer: &'static str,
    dof: usize,
    support_states: usize,
    delta_t: f64,
    iterations: usize,
    initial_error: f64,
    final_error: f64,
    errors: BTreeMap<String, f64>,
    solve_ms: f64,
    /// max |q_0 − q_start|, |q̇_0 − q̇_start|.
    start_residual: f64,
    /// max |q_N − q_goal|, |q̇_N − q̇_goal|.
    goal_residual: f64,
}

fn qc_matrix(text: &str, dof: usize) -> anyhow::Result<DMatrix<f64>> {
    let values = args::vector("--qc", text)?;
    let diag = match values.len() {
        1 => DVector::from_element(dof, values[0]),
        n if n == dof => values,
        n => anyhow::bail!("--qc: {n} values; give 1 or one per joint ({dof})"),
    };
    if diag.iter().any(|v| *v <= 0.0) {
        anyhow::bail!("--qc: every value must be > 0, got {text:?}");
    }
    Ok(DMatrix::from_diagonal(&diag))
}

fn residual(q: &DVector<f64>, qd: &DVector<f64>, b: &planning::Boundary) -> f64 {
    (q - &b.conf).amax().max((qd - &b.vel).amax())
}

pub fn run(a: PlanArgs) -> anyhow::Result<()> {
    let start_conf = args::vector("--start-conf", &a.start_conf)?;
    let goal_conf = args::vector("--goal-conf", &a.goal_conf)?;
    let dof = start_conf.len();
    if goal_conf.len() != dof {
        anyhow::bail!(
            "--goal-conf has {} values, --start-conf has {dof}",
            goal_conf.len()
        );
    }
    let velocity = |flag: &str, text: &Option<String>| -> anyhow::Result<DVector<f64>> {
        match text {
            None => Ok(DVector::zeros(dof)),
            Some(t) => {
                let v = args::vector(flag, t)?;
                if v.len() != dof {
                    anyhow::bail!("{flag} has {} values, the configuration has {dof}", v.len());
                }
                Ok(v)
            }
        }
    };
    let start = planning::Boundary {
        conf: start_conf,
        vel: velocity("--start-vel", &a.start_vel)?,
    };
    let goal = planning::Boundary {
        conf: goal_conf,
        vel: velocity("--goal-vel", &a.goal_vel)?,
    };
    if a.steps == 0 {
        anyhow::bail!("--steps must be at least 1");
    }
    if !(a.prior_sigma > 0.0 && a.prior_sigma.is_finite()) {
        anyhow::bail!(
            "--prior-sigma must be finite and > 0, got {}",
            a.prior_sigma
        );
    }
    let settings = planning::PlanningSettings {
        total_step: a.steps,
        total_time: a.total_time,
        qc: Some(qc_matrix(&a.qc, dof)?),
        conf_prior_sigma: a.prior_sigma,
        vel_prior_sigma: a.prior_sigma,
    };
    let problem = planning::planning_problem(&start, &goal, &settings)?;
    let initial = init::straight_line(&start.conf, &goal.conf, a.steps, problem.delta_t())?;
    let solver = SolverSettings {
        optimizer: a.optimizer.into(),
        max_iterations: a.max_iter,
        relative_error_tol: a.rel_thresh,
        lambda_initial: a.lambda_initial,
        ..SolverSettings::default()
    };
    let solution = solve(a.backend, &problem, &initial, &solver)?;

    let traj = &solution.trajectory;
    traj.save_csv(&a.out)?;
    let last = traj.num_states() - 1;
    let report = Report {
        backend: "gtsam",
        optimizer: solver.optimizer.name(),
        dof,
        support_states: traj.num_states(),
        delta_t: traj.delta_t,
        iterations: solution.iterations,
        initial_error: solution.initial_error,
        final_error: solution.final_error,
        errors: solution.errors.clone(),
        solve_ms: solution.solve_ms,
        start_residual: residual(&traj.positions[0], &traj.velocities[0], &start),
        goal_residual: residual(&traj.positions[last], &traj.velocities[last], &goal),
    };
    let json = serde_json::to_string_pretty(&report)?;
    if let Some(path) = &a.report {
        std::fs::write(path, format!("{json}\n"))
            .with_context(|| format!("cannot write report to {}", path.display()))?;
    }
    if a.json {
        println!("{json}");
    } else {
        println!(
            "planned {dof}-dof trajectory: {} support states, dt {:.4} s, {} {} iterations, \
             error {:.6e} -> {:.6e}, {:.2} ms",
            report.support_states,
            report.delta_t,
            report.iterations,
            report.optimizer,
            report.initial_error,
            report.final_error,
            report.solve_ms
        );
        println!(
            "start residual {:.3e}, goal residual {:.3e}; wrote {}",
            report.start_residual,
            report.goal_residual,
            a.out.display()
        );
    }
    Ok(())
}

#[cfg(feature = "gtsam")]
fn solve(
    _backend: BackendArg,
    problem: &crate::problem::Problem,
    initial: &crate::trajectory::Trajectory,
    settings: &SolverSettings,
) -> anyhow::Result<Solution> {
    Ok(crate::solver::gtsam::solve(problem, initial, settings)?)
}

#[cfg(not(feature = "gtsam"))]
fn solve(
    _backend: BackendArg,
    _problem: &crate::problem::Problem,
    _initial: &crate::trajectory::Trajectory,
    _settings: &SolverSettings,
) -> anyhow::Result<Solution> {
    anyhow::bail!(
        "--backend gtsam: this clamp was built without the `gtsam` feature; rebuild with default \
         features (after scripts/install-deps.sh) to use GTSAM"
    )
}
