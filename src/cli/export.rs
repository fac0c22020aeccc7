//! `clamp export`: a solution made ready for a robot, from its trajectory file.

use super::export_args::ExportArgs;
use super::fk::{robot_help, ChainArgs};
use crate::trajectory::{format, Trajectory};
use clap::Args;
use std::path::PathBuf;

/// Make a trajectory ready for a robot: retime, sample, write for a controller, animate.
///
/// TRAJ is a solution's CSV from `clamp reproduce`, `plan` or `replan` (support states t, q1..,
/// qd1..). From it, in this order:
///   --retime    the same path uniformly slowed until every joint's velocity and acceleration
///               are within the robot's limits on the continuous GP mean (the limits of the
///               robot file or URDF, or --max-velocity / --max-acceleration); the new duration
///               and the joint that sets it are printed
///   --rate HZ   the GP mean sampled at HZ between the support states (GPMP2's
///               interpolateArmTraj): positions, velocities and accelerations at t = k/HZ, and
///               the last state
///   --export    written as CSV, clamp's JSON or a ROS trajectory_msgs/JointTrajectory (YAML
///               or JSON), docs/trajectory-formats.md
///   --animate   a GIF or MP4 of the robot moving among the obstacles (--scene, --dataset)
///   --view      a self-contained HTML page to orbit and scrub the motion in a browser
///
/// TRAJ may also be an exported (dense) trajectory, .csv with qdd columns, .json or .yaml:
/// it is then converted (--export), animated or viewed as it is; --rate and --retime need the
/// solution's support states and are refused.
///
/// `clamp check` checks what this writes: `clamp check EXPORTED --robot R --scene S`.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment, after_help = robot_help())]
pub struct ExportCommandArgs {
    /// The trajectory: a solution's CSV, or an exported trajectory (.csv, .json, .yaml)
    #[arg(value_name = "TRAJ")]
    trajectory: PathBuf,
    /// A built-in robot name, a robot file (.json) or a URDF (.urdf); docs/robots.md
    #[arg(long, value_name = "R")]
    robot: String,
    #[command(flatten)]
    chain: ChainArgs,
    /// Obstacles drawn by --animate and --view: a scene file (docs/scenes.md)
    #[arg(long, value_name = "FILE", conflicts_with = "dataset")]
    scene: Option<PathBuf>,
    /// Obstacles drawn by --animate and --view: a GPMP2 dataset by name, as boxes
    #[arg(long, value_name = "NAME")]
    dataset: Option<String>,
    #[command(flatten)]
    export: ExportArgs,
}

pub fn run(a: ExportCommandArgs) -> anyhow::Result<()> {
    if !a.export.requested() {
        anyhow::bail!("nothing to do: give --export FILE, --animate FILE or --view FILE.html");
    }
    a.export.validate()?;
    let robot = a.chain.robot(&a.robot)?;
    let scene = super::check::exact_scene(a.scene.as_deref(), a.dataset.as_deref())?;
    let title = format!("{} on {}", a.trajectory.display(), robot.name());
    if crate::trajectory::format::is_dense_file(&a.trajectory) {
        if a.export.rate.is_some() || a.export.retime {
            anyhow::bail!(
                "{} is an exported (dense) trajectory: --rate and --retime work on a solution's \
                 support states (the CSV that reproduce, plan and replan write with --out)",
                a.trajectory.display()
            );
        }
        let loaded = format::load(&a.trajectory)?;
        a.export
            .write_dense(&robot, &loaded, scene.as_ref(), &title)?;
        return Ok(());
    }
    let traj = Trajectory::load_csv(&a.trajectory)?;
    a.export
        .write(&robot, &traj, scene.as_ref(), &title, false)?;
    Ok(())
}
