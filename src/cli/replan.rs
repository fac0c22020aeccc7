//! `clamp replan`: the rest of a trajectory replanned from the state the robot is in at time t,
//! among new obstacles or towards a new goal ([`crate::replan::Replanner`]).

use super::args;
use super::field_args::FieldArgs;
use super::fk::ChainArgs;
use super::planning_args::PlanningGraphArgs;
use super::solve::{emit, outcome, OptimizerArg, OutputArgs};
use crate::problem::planning::Boundary;
use crate::replan::{ReplanSettings, Replanner};
use crate::solver::SolverSettings;
use crate::trajectory::Trajectory;
use clap::Args;
use nalgebra::DVector;
use std::sync::Arc;

/// Replan the rest of a trajectory while it runs, as GPMP2's ISAM2TrajOptimizer.
///
/// The robot is executing --from (a trajectory CSV, e.g. from `clamp plan`). At time --at
/// seconds it is on its way to support state k = ⌈t/Δt⌉ (a t within 1e-9·Δt of a support time
/// is that time); state k is fixed — at its value in --from, or at the measured --state-conf /
/// --state-vel — and states k..N are replanned among the obstacles given now (--scene,
/// --dataset or --sdf: the moved or added ones) towards the goal (the last state of --from, or
/// --goal-conf / --goal-vel). N and Δt are those of --from; the planning and optimiser settings
/// are `clamp plan`'s, with its defaults.
///
/// --backend gtsam (the default) loads the whole planning graph into GTSAM's ISAM2 at --from and
/// updates it with the changes only (the fixing priors, the new goal, the obstacle factors of
/// states ≥ k on the new field); --backend rust solves the remaining horizon alone, warm-started
/// from --from. Both answer the same problem (docs/replanning.md).
///
/// --out gets the whole trajectory, states 0..k as in --from and k..N replanned, so it can be
/// the --from of the next replanning; the report describes the remaining horizon k..N (its
/// times start at 0 at state k). Exit status as `clamp plan`: 3 when the replanned trajectory
/// is in collision, 4 when the optimiser stopped at --max-iter; the outputs are written.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct ReplanArgs {
    /// The trajectory being executed: a trajectory CSV (t, q1..qn, qd1..qdn[, px, py[, pz]])
    #[arg(long, value_name = "FILE")]
    from: std::path::PathBuf,
    /// The time the robot is at, seconds from the start of --from; state ⌈t/Δt⌉ is fixed
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    at: f64,
    /// The measured configuration to fix state ⌈t/Δt⌉ at (rad or m) [default: its value in --from]
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    state_conf: Option<String>,
    /// The measured velocity to fix it at [default: its value in --from]
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    state_vel: Option<String>,
    /// The new goal configuration [default: the last state of --from]
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    goal_conf: Option<String>,
    /// The new goal velocity [default: the last state of --from's, zeros with --goal-conf]
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    goal_vel: Option<String>,
    /// The robot (built-in name, robot file or URDF; docs/robots.md); needed for obstacles
    #[arg(long, value_name = "R")]
    robot: Option<String>,
    #[command(flatten)]
    chain: ChainArgs,
    #[command(flatten)]
    obstacles: FieldArgs,
    #[command(flatten)]
    graph: PlanningGraphArgs,
    /// Optimiser of the Rust backend's warm-started solve (ISAM2 makes Gauss-Newton updates)
    #[arg(long, value_enum, default_value_t = OptimizerArg::from(SolverSettings::gpmp2_planning().optimizer))]
    optimizer: OptimizerArg,
    /// Maximum number of iterations (Rust) or ISAM2 updates (GTSAM)
    #[arg(long, default_value_t = SolverSettings::gpmp2_planning().max_iterations, value_name = "K")]
    max_iter: u32,
    /// Relative error decrease that stops the iterations (GPMP2 rel_thresh)
    #[arg(
        long,
        default_value_t = SolverSettings::gpmp2_planning().relative_error_tol,
        value_name = "R",
        allow_negative_numbers = true
    )]
    rel_thresh: f64,
    /// ISAM2's relinearisation threshold (rad, rad/s): variables moved by more are relinearised
    #[arg(
        long,
        default_value_t = ReplanSettings::default().relinearize_threshold,
        value_name = "D",
        allow_negative_numbers = true
    )]
    relinearize_threshold: f64,
    #[command(flatten)]
    output: OutputArgs,
    #[command(flatten)]
    export: super::export_args::ExportArgs,
}

/// `flag`'s vector, which must have `dof` values.
fn state_vector(flag: &str, text: &str, dof: usize) -> anyhow::Result<DVector<f64>> {
    let v = args::vector(flag, text)?;
    if v.len() != dof {
        anyhow::bail!("{flag} has {} values, --from has {dof} joints", v.len());
    }
    Ok(v)
}

pub fn run(a: ReplanArgs) -> anyhow::Result<()> {
    let out_path = a.output.out_path()?; // before any work
    a.export.validate()?;
    if a.export.requested() && a.robot.is_none() {
        anyhow::bail!(
            "--export, --animate and --view write the robot's trajectory: give --robot too"
        );
    }
    let from = Trajectory::load_csv(&a.from)
        .map_err(|e| anyhow::anyhow!("--from {}: {e}", a.from.display()))?;
    let dof = from.dof();
    let n = from.num_states() - 1;
    if !(a.graph.prior_sigma > 0.0 && a.graph.prior_sigma.is_finite()) {
        anyhow::bail!(
            "--prior-sigma must be finite and > 0, got {}",
            a.graph.prior_sigma
        );
    }
    // Replanning keeps joint-space goals; tool goals and orientation holds are plan's alone for
    // now (docs/replanning.md).
    let settings = a
        .graph
        .settings(dof, n, from.delta_t * n as f64, Default::default())?;
    if a.robot.is_none() && (a.chain.base_link.is_some() || a.chain.tip_link.is_some()) {
        anyhow::bail!("--base-link and --tip-link choose a URDF robot's chain: give --robot too");
    }
    let robot = a
        .robot
        .as_ref()
        .map(|r| a.chain.robot(r))
        .transpose()?
        .map(Arc::new);
    let environment = a.obstacles.environment(robot.as_deref())?;
    let solver = SolverSettings {
        optimizer: a.optimizer.into(),
        max_iterations: a.max_iter,
        relative_error_tol: a.rel_thresh,
        ..SolverSettings::gpmp2_planning()
    };
    let backend = a.output.backend.into();
    let mut replanner = Replanner::with_settings(
        robot.clone(),
        environment.as_ref(),
        settings,
        solver.clone(),
        ReplanSettings {
            relinearize_threshold: a.relinearize_threshold,
        },
        from,
        backend,
    )?;
    let k = replanner.state_index_at(a.at)?;
    let current = replanner.trajectory();
    let fixed = Boundary {
        conf: match &a.state_conf {
            Some(t) => state_vector("--state-conf", t, dof)?,
            None => current.positions[k].clone(),
        },
        vel: match &a.state_vel {
            Some(t) => state_vector("--state-vel", t, dof)?,
            None => current.velocities[k].clone(),
        },
    };
    replanner.fix_state(k, fixed)?;
    if a.goal_conf.is_some() || a.goal_vel.is_some() {
        let old = replanner.goal().clone();
        let goal = Boundary {
            conf: match &a.goal_conf {
                Some(t) => state_vector("--goal-conf", t, dof)?,
                None => old.conf,
            },
            vel: match &a.goal_vel {
                Some(t) => state_vector("--goal-vel", t, dof)?,
                None if a.goal_conf.is_some() => DVector::zeros(dof),
                None => old.vel,
            },
        };
        replanner.change_goal(goal)?;
    }
    let replan = replanner.update()?;
    let report = replanner.report(&replan, a.output.cross_check)?;
    crate::report::save_trajectory(&replan.trajectory, robot.as_deref(), out_path)?;
    emit(
        &report,
        &format!(
            "replanned from state {k} (t = {:.4} s)",
            k as f64 * replan.trajectory.delta_t
        ),
        a.output.report.as_deref(),
        out_path,
        a.output.json,
    )?;
    if let Some(robot) = &robot {
        a.export.write(
            robot,
            &replan.trajectory,
            environment.as_ref().and_then(|e| e.scene.as_ref()),
            &format!("replan for {}", robot.name()),
            a.output.json,
        )?;
    }
    outcome(&report, "replan", &solver)
}
