//! `clamp plan`: a trajectory between two joint states, GPMP2's planning graph.

use super::args;
use super::field_args::FieldArgs;
use super::fk::ChainArgs;
use super::planning_args::PlanningGraphArgs;
use super::solve::{emit, outcome, with_live_line, OptimizerArg, OutputArgs};
use super::tool_args::{goal_pose, OrientationArgs};
use crate::plan::Planner;
use crate::problem::orientation::ToolGoal;
use crate::problem::planning::{self, PlanningSettings};
use crate::solver::SolverSettings;
use clap::Args;
use nalgebra::DVector;
use std::sync::Arc;

/// Plan a joint-space trajectory from a start to a goal state, as GPMP2's BatchTrajOptimize.
///
/// Tight priors on the start and goal configurations and velocities, and a constant-velocity
/// Gaussian-process prior (acceleration PSD Qc) on every interval, optimised by GTSAM. Without
/// obstacles the answer is the minimum-acceleration trajectory (a cubic per joint). Defaults are
/// GPMP2's TrajOptimizerSetting. A start or goal configuration in collision is refused before
/// solving; an optimiser that stops at --max-iter writes its outputs and exits with status 4.
///
/// The goal can be the tool's instead of (or as well as) a configuration: --goal-pos puts the
/// end effector on a point (GPMP2's GoalFactorArm), --goal-pose the tool frame on a pose
/// (GaussianPriorWorkspacePose); without --goal-conf the straight initial line ends at a
/// configuration found by IK from the start. --keep-orientation holds the tool's start
/// orientation on every state; a plan that leaves --orientation-tolerance exits with status 3.
///
/// A robot on a mobile base (mobile-base, mobile-2link, a robot file with "mobile_base", a URDF
/// whose root joint is planar; docs/mobile.md) is planned as GPMP2 plans it: a configuration is
/// x,y,θ then the arm's joints, the base a Pose2 with GPMP2's GP prior on SE(2), and
/// --vehicle-dynamics keeps a differential-drive base from sliding sideways. Velocities given or
/// written are d/dt of (x, y, θ, …), the world rates.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct PlanArgs {
    /// Start configuration, comma-separated joint values (rad or m), e.g. "0,0.5,-1"
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    start_conf: String,
    /// Plan for this robot (built-in name, robot file or URDF; docs/robots.md); needed for
    /// obstacles
    #[arg(long, value_name = "R")]
    robot: Option<String>,
    #[command(flatten)]
    chain: ChainArgs,
    #[command(flatten)]
    obstacles: FieldArgs,
    #[command(flatten)]
    graph: PlanningGraphArgs,
    /// Goal configuration, same length as --start-conf (needed unless --goal-pos or
    /// --goal-pose gives the tool's goal)
    #[arg(long, value_name = "Q", allow_hyphen_values = true, required_unless_present_any = ["goal_pos", "goal_pose"])]
    goal_conf: Option<String>,
    /// Goal position of the end effector (the tool frame's origin), x,y[,z] metres, held at the
    /// last state by a workspace prior of σ --goal-sigma (GPMP2's GoalFactorArm); needs --robot
    #[arg(
        long,
        value_name = "P",
        allow_hyphen_values = true,
        conflicts_with = "goal_pose"
    )]
    goal_pos: Option<String>,
    /// Goal pose of the tool frame, x,y,z,roll,pitch,yaw (metres; radians, R =
    /// Rz(yaw)·Ry(pitch)·Rx(roll), the rpy `clamp fk` prints), held at the last state by a
    /// GaussianPriorWorkspacePose (σ --goal-sigma m, --goal-rotation-sigma rad); needs --robot
    #[arg(long, value_name = "POSE", allow_hyphen_values = true)]
    goal_pose: Option<String>,
    /// σ of the --goal-pos / --goal-pose position prior, metres
    #[arg(
        long,
        default_value_t = crate::problem::orientation::DEFAULT_GOAL_POSITION_SIGMA,
        value_name = "S",
        allow_negative_numbers = true
    )]
    goal_sigma: f64,
    /// σ of the --goal-pose rotation prior, radians
    #[arg(
        long,
        default_value_t = crate::problem::orientation::DEFAULT_GOAL_ROTATION_SIGMA,
        value_name = "S",
        allow_negative_numbers = true
    )]
    goal_rotation_sigma: f64,
    #[command(flatten)]
    orientation: OrientationArgs,
    /// Start velocity [default: zeros]
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    start_vel: Option<String>,
    /// Goal velocity [default: zeros]
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    goal_vel: Option<String>,
    /// Duration of the trajectory, seconds (GPMP2 total_time)
    #[arg(
        long,
        default_value_t = PlanningSettings::default().total_time,
        value_name = "T",
        allow_negative_numbers = true
    )]
    total_time: f64,
    /// Number of intervals N; the trajectory has N + 1 support states (GPMP2 total_step)
    #[arg(long, default_value_t = PlanningSettings::default().total_step, value_name = "N")]
    steps: usize,
    /// Optimiser
    #[arg(long, value_enum, default_value_t = OptimizerArg::from(SolverSettings::gpmp2_planning().optimizer))]
    optimizer: OptimizerArg,
    /// Maximum number of iterations (GPMP2 max_iter)
    #[arg(long, default_value_t = SolverSettings::gpmp2_planning().max_iterations, value_name = "K")]
    max_iter: u32,
    /// Relative error decrease that stops the optimiser (GPMP2 rel_thresh)
    #[arg(
        long,
        default_value_t = SolverSettings::gpmp2_planning().relative_error_tol,
        value_name = "R",
        allow_negative_numbers = true
    )]
    rel_thresh: f64,
    /// Initial LM damping λ₀ (GTSAM lambdaInitial; GPMP2's optimize() sets 100)
    #[arg(
        long,
        default_value_t = SolverSettings::gpmp2_planning().lambda_initial,
        value_name = "L",
        allow_negative_numbers = true
    )]
    lambda_initial: f64,
    /// Initial dogleg trust region Δ₀, in joint units (GTSAM deltaInitial; GPMP2's optimize()
    /// sets 0.2)
    #[arg(
        long,
        default_value_t = SolverSettings::gpmp2_planning().delta_initial,
        value_name = "D",
        allow_negative_numbers = true
    )]
    delta_initial: f64,
    /// Draw the plan from above into FILE (.png or .svg): the obstacles, the end effector's
    /// path, and the robot at its states (a mobile base's footprint and heading); needs --robot
    #[arg(long, value_name = "FILE")]
    plot: Option<std::path::PathBuf>,
    #[command(flatten)]
    output: OutputArgs,
    #[command(flatten)]
    export: super::export_args::ExportArgs,
}

pub fn run(a: PlanArgs) -> anyhow::Result<()> {
    a.output.out_path()?; // before any work
    a.export.validate()?;
    if let Some(plot) = &a.plot {
        crate::plot::Format::of(plot)?;
        if a.robot.is_none() {
            anyhow::bail!("--plot draws the robot: give --robot too");
        }
    }
    if a.export.requested() && a.robot.is_none() {
        anyhow::bail!(
            "--export, --animate and --view write the robot's trajectory: give --robot too"
        );
    }
    let start_conf = args::vector("--start-conf", &a.start_conf)?;
    let goal_conf = a
        .goal_conf
        .as_deref()
        .map(|q| args::vector("--goal-conf", q))
        .transpose()?;
    let dof = start_conf.len();
    if let Some(goal_conf) = &goal_conf {
        if goal_conf.len() != dof {
            anyhow::bail!(
                "--goal-conf has {} values, --start-conf has {dof}",
                goal_conf.len()
            );
        }
    }
    let tool_goal = match (&a.goal_pos, &a.goal_pose) {
        (Some(p), _) => Some(ToolGoal::Position(args::vector("--goal-pos", p)?)),
        (None, Some(p)) => Some(goal_pose(p)?),
        (None, None) => None,
    };
    let keep_orientation = a.orientation.hold()?;
    if a.robot.is_none() && (tool_goal.is_some() || keep_orientation.is_some()) {
        anyhow::bail!(
            "--goal-pos, --goal-pose and --keep-orientation are about the robot's tool: give \
             --robot too"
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
    let goal_vel = velocity("--goal-vel", &a.goal_vel)?;
    let workspace = planning::WorkspaceGoals {
        goal: tool_goal,
        free_goal_conf: goal_conf.is_none(),
        goal_position_sigma: a.goal_sigma,
        goal_rotation_sigma: a.goal_rotation_sigma,
        keep_orientation,
    };
    for (flag, sigma) in [
        ("--goal-sigma", a.goal_sigma),
        ("--goal-rotation-sigma", a.goal_rotation_sigma),
    ] {
        if !(sigma > 0.0 && sigma.is_finite()) {
            anyhow::bail!("{flag} must be finite and > 0, got {sigma}");
        }
    }
    let settings = a.graph.settings(dof, a.steps, a.total_time, workspace)?;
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
    let planner = Planner {
        robot: robot.clone(),
        environment: environment.as_ref(),
        settings,
        solver: SolverSettings {
            optimizer: a.optimizer.into(),
            max_iterations: a.max_iter,
            relative_error_tol: a.rel_thresh,
            lambda_initial: a.lambda_initial,
            delta_initial: a.delta_initial,
            ..SolverSettings::gpmp2_planning()
        },
    };
    if let (Some(robot), Some(ToolGoal::Position(p))) = (&robot, &planner.settings.workspace.goal) {
        let k = robot.workspace_dim();
        if p.len() != k {
            anyhow::bail!(
                "--goal-pos has {} values; robot {} works in {k}-D, give {k}",
                p.len(),
                robot.name()
            );
        }
    }
    let goal = match goal_conf {
        Some(conf) => planning::Boundary {
            conf,
            vel: goal_vel,
        },
        None => planning::Boundary {
            vel: goal_vel,
            ..planner.seed_goal(&start)?
        },
    };
    let plan = with_live_line(&planner.solver, |on_iteration| {
        planner.run_observed(
            &start,
            &goal,
            a.output.backend.into(),
            a.output.cross_check,
            on_iteration,
        )
    })?;
    crate::report::save_trajectory(
        &plan.solution.trajectory,
        robot.as_deref(),
        a.output.out_path()?,
    )?;
    emit(
        &plan.report,
        "planned trajectory",
        a.output.report.as_deref(),
        a.output.out_path()?,
        a.output.json,
    )?;
    if let (Some(robot), Some(plot)) = (&robot, &a.plot) {
        crate::plot::plot_plan(
            &crate::plot::PlanFigure {
                robot,
                trajectory: &plan.solution.trajectory,
                field: environment.as_ref().map(|e| e.field.as_ref()),
                title: format!("plan for {}", robot.name()),
            },
            plot,
        )?;
        if !a.output.json {
            eprintln!("plot: {}", plot.display());
        }
    }
    if let Some(robot) = &robot {
        a.export.write(
            robot,
            &plan.solution.trajectory,
            environment.as_ref().and_then(|e| e.scene.as_ref()),
            &format!("plan for {}", robot.name()),
            a.output.json,
        )?;
    }
    outcome(&plan.report, "plan", &planner.solver)
}
