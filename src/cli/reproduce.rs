//! `clamp reproduce`: a learned skill reproduced by a robot from a new start, CLAMP's MAP
//! inference.

use super::args;
use super::field_args::FieldArgs;
use super::fk::{robot_help, ChainArgs};
use super::limit_args::LimitArgs;
use super::self_collision_args::SelfCollisionArgs;
use super::solve::{emit, outcome, with_live_line, OptimizerArg, OutputArgs, SolverArg};
use crate::batch::BatchJob;
use crate::plot::{plot_reproduction, ArmMotion, ReproductionFigure};
use crate::problem::reproduction::{Goal, ReproductionSettings, Scenario, Start, ViaPoint};
use crate::reproduce::{Initialization, Reproducer, RunOptions};
use crate::skill::Skill;
use crate::solver::{SolverProfile, SolverSettings};
use clap::Args;
use nalgebra::{DMatrix, DVector};
use std::path::PathBuf;
use std::sync::Arc;

/// Reproduce a learned skill with a robot in a new situation.
///
/// MAP inference on CLAMP's factor graph (the learned workspace prior on the robot's end effector, a joint-space GP smoothness
/// prior, the skill's start prior, and tight likelihoods on the new start, the optional goal and
/// via-points), optimised by Levenberg-Marquardt: by default with second-order corrections and
/// Nielsen's damping rule, which converge where CLAMP's own settings (--solver clamp) creep
/// (docs/solver.md).
///
/// The trajectory has the skill's support states and Δt. It starts, by default, from a
/// prior-tracking initialisation: damped least-squares IK along the learned mean, shifted to the
/// new start and (with a goal position) onto the goal.
///
/// --keep-orientation holds the tool's orientation of --start-conf on every state (as plan's);
/// a reproduction that leaves --orientation-tolerance writes its outputs and exits with status 3.
///
/// A start, goal or via-point inside an obstacle is refused before solving. An optimiser that
/// stops at --max-iter writes its outputs, says so in the report ("converged": false) and exits
/// with status 4.
///
/// --batch FILE --out-dir DIR solves many scenarios of the skill and robot across all cores
/// (a progress bar on a terminal), each written as DIR/<name>.csv, .report.json and .check.json
/// (the pre-execution check of `clamp check`), plus DIR/summary.json. FILE is JSON; paths in it
/// are relative to it; each scenario needs a name and one start, the rest is optional, and
/// epsilon/cost_sigma override the command line's:
///   {"scenarios": [
///     {"name": "a", "start_pos": [0.2054, -0.4722, 0.2625],
///      "seed_conf": [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83], "scene": "obstacle.json"},
///     {"name": "b", "start_conf": [...], "goal_pos": [...], "via": [{"t": 20, "pos": [...]}],
///      "dataset": "ClampBoxClosing", "epsilon": 0.08, "cost_sigma": 0.02}]}
#[derive(Args, Debug)]
#[command(verbatim_doc_comment, after_help = robot_help())]
pub struct ReproduceArgs {
    /// Skill file from `clamp learn`
    #[arg(long, value_name = "FILE")]
    skill: PathBuf,
    /// A built-in robot name, a robot file (.json) or a URDF (.urdf); docs/robots.md
    #[arg(long, value_name = "R")]
    robot: String,
    #[command(flatten)]
    chain: ChainArgs,
    /// Start configuration (comma-separated joint values)
    #[arg(
        long,
        value_name = "Q",
        allow_hyphen_values = true,
        conflicts_with = "start_pos"
    )]
    start_conf: Option<String>,
    /// Start end-effector position "x,y[,z]" (m); IK seeds from --seed-conf
    #[arg(long, value_name = "P", allow_hyphen_values = true)]
    start_pos: Option<String>,
    /// IK seed with --start-pos [default: all joints 0]
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    seed_conf: Option<String>,
    /// Goal end-effector position at the last state
    #[arg(
        long,
        value_name = "P",
        allow_hyphen_values = true,
        conflicts_with = "goal_conf"
    )]
    goal_pos: Option<String>,
    /// Goal configuration at the last state
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    goal_conf: Option<String>,
    /// Goal pose of the tool frame at the last state, x,y,z,roll,pitch,yaw (metres; radians,
    /// R = Rz(yaw)·Ry(pitch)·Rx(roll), the rpy `clamp fk` prints), held by a
    /// GaussianPriorWorkspacePose of σ --fix-sigma; spatial robots
    #[arg(
        long,
        value_name = "POSE",
        allow_hyphen_values = true,
        conflicts_with_all = ["goal_conf", "goal_pos"]
    )]
    goal_pose: Option<String>,
    #[command(flatten)]
    obstacles: FieldArgs,
    /// Obstacle safety distance ε, metres
    #[arg(
        long,
        default_value_t = ReproductionSettings::default().epsilon,
        value_name = "E",
        allow_negative_numbers = true
    )]
    epsilon: f64,
    /// σ_obs of the obstacle factors
    #[arg(
        long,
        default_value_t = ReproductionSettings::default().cost_sigma,
        value_name = "S",
        allow_negative_numbers = true
    )]
    cost_sigma: f64,
    /// GP-interpolated obstacle checks per interval
    #[arg(long, default_value_t = ReproductionSettings::default().obs_check_inter, value_name = "K")]
    obs_check_inter: usize,
    #[command(flatten)]
    self_collision: SelfCollisionArgs,
    #[command(flatten)]
    limits: LimitArgs,
    #[command(flatten)]
    orientation: super::tool_args::OrientationArgs,
    /// Via-point "t:x,y[,z]": the end effector at that position at time t (s); repeatable
    #[arg(long, value_name = "T:P", allow_hyphen_values = true)]
    via: Vec<String>,
    /// Initial trajectory: "track" (prior tracking) or "straight:QA:QB" (GPMP2's straight line)
    #[arg(
        long,
        value_name = "INIT",
        default_value = "track",
        allow_hyphen_values = true
    )]
    init: String,
    /// Joint-space GP smoothness: acceleration PSD Qc = q·I
    #[arg(
        long,
        default_value_t = ReproductionSettings::default().qc,
        value_name = "Q",
        allow_negative_numbers = true
    )]
    qc: f64,
    /// σ of the start, goal and via-point likelihoods (CLAMP's fix_sigma)
    #[arg(
        long,
        default_value_t = ReproductionSettings::default().fix_sigma,
        value_name = "S",
        allow_negative_numbers = true
    )]
    fix_sigma: f64,
    /// Optimiser settings (see docs/solver.md)
    #[arg(long, value_enum, default_value_t = SolverProfile::default().into())]
    solver: SolverArg,
    /// Optimiser
    #[arg(long, value_enum, default_value_t = SolverSettings::profile(SolverProfile::default()).optimizer.into())]
    optimizer: OptimizerArg,
    /// Maximum number of iterations [default: the --solver profile's, 200 corrected, 500 clamp]
    #[arg(long, value_name = "K")]
    max_iter: Option<u32>,
    /// Initial LM damping λ₀ [default: the --solver profile's, 0.01 corrected, 1000 clamp]
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    lambda_initial: Option<f64>,
    /// Draw the reproduction (the paper's Figure 5) to FILE, .png or .svg: end-effector
    /// position per axis against time and the path (3D: from above and from the side, equal
    /// axes), with the demonstrations (grey), the prior mean (blue), the reproduction (red, start
    /// marked), the obstacles' shapes (yellow) and the arm at five instants (light to dark)
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Solve many scenarios instead of one: a JSON file of scenarios (starts, goals, via-points,
    /// obstacles; see `clamp reproduce --help`), run across all cores; needs --out-dir
    #[arg(
        long,
        value_name = "FILE",
        requires = "out_dir",
        conflicts_with_all = ["start_conf", "start_pos", "seed_conf", "goal_pos", "goal_conf", "goal_pose", "via", "plot", "out", "report", "init", "dataset", "scene", "sdf", "export", "animate", "view"]
    )]
    batch: Option<PathBuf>,
    /// With --batch: the output directory, one <name>.csv, .report.json and .check.json per
    /// scenario and summary.json; with --rate, --retime or --export-format also
    /// <name>.export.<csv|json|yaml|ros.json>, the solution for a controller
    #[arg(long, value_name = "DIR", requires = "batch")]
    out_dir: Option<PathBuf>,
    #[command(flatten)]
    output: OutputArgs,
    #[command(flatten)]
    export: super::export_args::ExportArgs,
}

fn sized(flag: &str, text: &str, len: usize, what: &str) -> anyhow::Result<DVector<f64>> {
    let v = args::vector(flag, text)?;
    if v.len() != len {
        anyhow::bail!("{flag} has {} values, {what} has {len}", v.len());
    }
    Ok(v)
}

pub fn run(a: ReproduceArgs) -> anyhow::Result<()> {
    let skill = Skill::load(&a.skill)?;
    let robot = Arc::new(a.chain.robot(&a.robot)?);
    let settings = ReproductionSettings {
        qc: a.qc,
        fix_sigma: a.fix_sigma,
        epsilon: a.epsilon,
        cost_sigma: a.cost_sigma,
        obs_check_inter: a.obs_check_inter,
        self_collision: a.self_collision.settings(),
        limits: a.limits.settings(),
        keep_orientation: a.orientation.hold()?,
    };
    let solver = SolverSettings::profile_with(
        a.solver.into(),
        a.optimizer.into(),
        a.max_iter,
        a.lambda_initial,
    );
    if let (Some(file), Some(dir)) = (&a.batch, &a.out_dir) {
        let job = BatchJob {
            skill,
            robot,
            settings,
            solver,
            backend: a.output.backend.into(),
            cross_check: a.output.cross_check,
            grid: a.obstacles.grid(),
            export: a.export.batch()?,
        };
        return super::batch::run(&job, file, dir, a.output.json);
    }
    // Before any work: where the outputs go, and a figure format that can be written.
    let out = a.output.out_path()?;
    a.export.validate()?;
    if let Some(path) = &a.plot {
        crate::plot::Format::of(path)?;
    }
    let (n, k) = (robot.dof(), robot.workspace_dim());
    let joints = format!("robot {}", robot.name());
    let workspace = format!("the {k}-D workspace of robot {}", robot.name());

    let start = match (&a.start_conf, &a.start_pos) {
        (Some(q), None) => Start::Configuration(sized("--start-conf", q, n, &joints)?),
        (None, Some(p)) => Start::Position(sized("--start-pos", p, k, &workspace)?),
        _ => anyhow::bail!("give the start as --start-conf or --start-pos"),
    };
    let goal = match (&a.goal_conf, &a.goal_pos, &a.goal_pose) {
        (Some(q), None, None) => Some(Goal::Configuration(sized("--goal-conf", q, n, &joints)?)),
        (None, Some(p), None) => Some(Goal::Position(sized("--goal-pos", p, k, &workspace)?)),
        (None, None, Some(p)) => {
            if k != 3 {
                anyhow::bail!(
                    "--goal-pose: robot {} is planar; give --goal-pos",
                    robot.name()
                );
            }
            match super::tool_args::goal_pose(p)? {
                crate::problem::orientation::ToolGoal::Pose(t) => Some(Goal::Pose(t)),
                crate::problem::orientation::ToolGoal::Position(p) => Some(Goal::Position(p)),
            }
        }
        _ => None,
    };
    let mut via = Vec::new();
    for text in &a.via {
        let (t, p) = text
            .split_once(':')
            .ok_or_else(|| anyhow::anyhow!("--via {text:?}: expected t:x,y[,z]"))?;
        let time: f64 = t
            .trim()
            .parse()
            .map_err(|_| anyhow::anyhow!("--via {text:?}: time {t:?} is not a number"))?;
        via.push(ViaPoint {
            time,
            position: sized("--via", p, k, &workspace)?,
        });
    }
    let scenario = Scenario { start, goal, via };
    let initialization = if let Some(rest) = a.init.strip_prefix("straight:") {
        let (qa, qb) = rest
            .split_once(':')
            .ok_or_else(|| anyhow::anyhow!("--init straight:QA:QB needs two configurations"))?;
        Initialization::Straight {
            from: sized("--init", qa, n, &joints)?,
            to: sized("--init", qb, n, &joints)?,
        }
    } else if a.init == "track" {
        match &a.seed_conf {
            Some(text) => Initialization::TrackFrom(sized("--seed-conf", text, n, &joints)?),
            None => Initialization::Track,
        }
    } else {
        anyhow::bail!(
            "--init {:?}: expected \"track\" or \"straight:QA:QB\"",
            a.init
        );
    };
    let environment = a.obstacles.environment(Some(&robot))?;
    let reproducer = Reproducer {
        skill: &skill,
        robot: robot.clone(),
        environment: environment.as_ref(),
        settings,
        solver,
    };
    let options = RunOptions {
        backend: a.output.backend.into(),
        initialization,
        cross_check: a.output.cross_check,
        check: None,
    };
    let r = with_live_line(&reproducer.solver, |on_iteration| {
        reproducer.run_observed(&scenario, &options, on_iteration)
    })?;
    let ee = crate::report::save_trajectory(&r.solution.trajectory, Some(&robot), out)?;
    if let Some(path) = &a.plot {
        let ee_path = DMatrix::from_fn(k, ee.len(), |r, c| ee[c][r]);
        let figure = ReproductionFigure {
            skill: &skill,
            path: &ee_path,
            field: r.problem.field().map(|f| f.as_ref()),
            arm: Some(ArmMotion {
                robot: &robot,
                trajectory: &r.solution.trajectory,
            }),
            title: format!(
                "{} reproduced by {} from a new start{}",
                a.skill.display(),
                robot.name(),
                if r.problem.field().is_some() {
                    ", with obstacles"
                } else {
                    ""
                }
            ),
        };
        plot_reproduction(&figure, path)?;
    }
    emit(
        &r.report,
        "reproduced skill",
        a.output.report.as_deref(),
        out,
        a.output.json,
    )?;
    a.export.write(
        &robot,
        &r.solution.trajectory,
        environment.as_ref().and_then(|e| e.scene.as_ref()),
        &format!("{} reproduced by {}", a.skill.display(), robot.name()),
        a.output.json,
    )?;
    outcome(&r.report, "reproduce", &reproducer.solver)
}
