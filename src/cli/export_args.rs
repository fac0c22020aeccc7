//! The flags that take a solution to a controller, shared by `reproduce`, `plan` and `export`:
//! retiming within the robot's limits, sampling at a rate, the file a controller reads, and the
//! animation and viewer ([`crate::export`], [`crate::animation`]).

use crate::export::{joint_names, prepare, Export, ExportSettings};
use crate::robot::RobotModel;
use crate::scene::scene::Scene;
use crate::trajectory::{format, RetimeSettings, Trajectory, TrajectoryFormat};
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args, Debug, Default)]
pub struct ExportArgs {
    /// Write the trajectory for a controller to FILE: .csv (t, q1.., qd1.., qdd1..), .json
    /// (clamp's), .yaml or .yml (a ROS trajectory_msgs/JointTrajectory); docs/trajectory-formats.md
    #[arg(long, value_name = "FILE")]
    pub export: Option<PathBuf>,
    /// The format of --export: csv, json, ros-yaml, ros-json [default: from its extension; with
    /// --batch, csv]
    #[arg(long, value_name = "FORMAT")]
    pub export_format: Option<String>,
    /// Sample the exported, animated and viewed trajectory at HZ: the GP mean between support
    /// states (positions, velocities, accelerations), at t = k/HZ and at the last state [default:
    /// the support states]
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub rate: Option<f64>,
    /// Retime first: the same path, uniformly slowed so that every joint's velocity and
    /// acceleration stay within the robot's limits (robot file, URDF, --max-velocity,
    /// --max-acceleration) on the continuous GP mean; prints the new duration
    #[arg(long)]
    pub retime: bool,
    /// With --retime: the fraction of each velocity limit to use, in (0, 1]
    #[arg(long, value_name = "F", default_value_t = RetimeSettings::default().velocity_scaling, requires = "retime", allow_negative_numbers = true)]
    pub velocity_scaling: f64,
    /// With --retime: the fraction of each acceleration limit to use, in (0, 1]
    #[arg(long, value_name = "F", default_value_t = RetimeSettings::default().acceleration_scaling, requires = "retime", allow_negative_numbers = true)]
    pub acceleration_scaling: f64,
    /// With --retime: also speed up a trajectory that is well within its limits, until one is
    /// reached [default: a solution is only ever slowed down]
    #[arg(long, requires = "retime")]
    pub allow_speedup: bool,
    /// The joint names written into the JSON and ROS files, comma-separated, e.g. the
    /// controller's [default: the robot's]
    #[arg(long, value_name = "NAMES")]
    pub joint_names: Option<String>,
    /// Animate the robot along the trajectory into FILE, .gif or .mp4 (ffmpeg): its collision
    /// geometry, the obstacles, the end effector's path; docs/animation.md
    #[arg(long, value_name = "FILE")]
    pub animate: Option<PathBuf>,
    /// Frames per second of the animation, in the motion's own time; a motion longer than 400
    /// frames is drawn at a lower rate, which the command says
    #[arg(long, value_name = "F", default_value_t = crate::animation::AnimationSettings::default().fps, requires = "animate", allow_negative_numbers = true)]
    pub fps: f64,
    /// Write a self-contained HTML viewer of the motion to FILE.html: orbit, zoom and scrub in a
    /// browser, no server; docs/animation.md
    #[arg(long, value_name = "FILE.html")]
    pub view: Option<PathBuf>,
}

/// The export's format and joint names, checked before any solving.
struct Plan {
    format: Option<TrajectoryFormat>,
}

impl ExportArgs {
    /// Whether any output of these flags was asked for.
    pub fn requested(&self) -> bool {
        self.export.is_some() || self.animate.is_some() || self.view.is_some()
    }

    /// Checks the flags before the (possibly long) solve: a known format, a rate without an
    /// output is a mistake, a retime without an output too.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.plan().map(|_| ())
    }

    fn plan(&self) -> anyhow::Result<Plan> {
        if !self.requested() && (self.rate.is_some() || self.retime || self.joint_names.is_some()) {
            anyhow::bail!(
                "--rate, --retime and --joint-names shape an output: give --export FILE, \
                 --animate FILE or --view FILE.html"
            );
        }
        self.check_rate()?;
        let format = match (&self.export, &self.export_format) {
            (Some(_), Some(name)) => Some(format_named(name)?),
            (Some(path), None) => Some(TrajectoryFormat::of(path)?),
            (None, Some(_)) => {
                anyhow::bail!("--export-format is the format of --export FILE: give it")
            }
            (None, None) => None,
        };
        let extension_in = |path: &Path, accepted: &[&str]| {
            path.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| accepted.iter().any(|a| e.eq_ignore_ascii_case(a)))
        };
        if self.animate.is_some() && !(self.fps > 0.0 && self.fps <= 1000.0) {
            anyhow::bail!(
                "--fps {}: the frame rate must be a number in (0, 1000]",
                self.fps
            );
        }
        if let Some(path) = &self.animate {
            if !extension_in(path, &["gif", "mp4"]) {
                anyhow::bail!(
                    "--animate {}: the animation is a .gif or an .mp4 file",
                    path.display()
                );
            }
        }
        if let Some(path) = &self.view {
            if !extension_in(path, &["html", "htm"]) {
                anyhow::bail!("--view {}: the viewer is an .html file", path.display());
            }
        }
        Ok(Plan { format })
    }

    /// With `reproduce --batch`: what each scenario exports (`--rate`, `--retime`,
    /// `--export-format`, csv by default), or `None` when none of them is given.
    pub fn batch(&self) -> anyhow::Result<Option<crate::batch::BatchExport>> {
        if self.rate.is_none() && !self.retime && self.export_format.is_none() {
            return Ok(None);
        }
        if self.joint_names.is_some() {
            anyhow::bail!("--joint-names: a batch names the robot's joints");
        }
        let format = match &self.export_format {
            None => TrajectoryFormat::Csv,
            Some(name) => format_named(name)?,
        };
        self.check_rate()?;
        Ok(Some(crate::batch::BatchExport {
            settings: self.settings(),
            format,
        }))
    }

    /// `--rate`, if given, is a rate (before any solving; sampling checks it again).
    fn check_rate(&self) -> anyhow::Result<()> {
        match self.rate {
            Some(rate) if !(rate.is_finite() && rate > 0.0) => {
                anyhow::bail!("--rate {rate}: the rate must be finite and > 0 Hz")
            }
            _ => Ok(()),
        }
    }

    /// The library's settings for these flags.
    pub fn settings(&self) -> ExportSettings {
        ExportSettings {
            rate: self.rate,
            retime: self.retime.then_some(RetimeSettings {
                velocity_scaling: self.velocity_scaling,
                acceleration_scaling: self.acceleration_scaling,
                allow_speedup: self.allow_speedup,
            }),
        }
    }

    /// Retimes, samples and writes what was asked for `traj` of `robot`, with `scene`'s
    /// obstacles in the animation and viewer, and prints what was done (on stderr when
    /// `quiet_stdout`, so that a JSON report on stdout stays JSON). `None` when nothing was
    /// asked.
    pub fn write(
        &self,
        robot: &RobotModel,
        traj: &Trajectory,
        scene: Option<&Scene>,
        title: &str,
        quiet_stdout: bool,
    ) -> anyhow::Result<Option<Export>> {
        let plan = self.plan()?;
        if !self.requested() {
            return Ok(None);
        }
        let say = |line: String| {
            if quiet_stdout {
                eprintln!("{line}");
            } else {
                println!("{line}");
            }
        };
        let export = prepare(robot, traj, &self.settings())?;
        if let Some(r) = &export.retiming {
            let why = match &r.limiting {
                Some(l) => format!(
                    "; the shortest uniform timing within the limits is ×{:.4}, set by joint {} \
                     ({}) {} {:.4} against its limit {:.4} at t = {:.3} s",
                    r.shortest_factor, l.joint, l.name, l.kind, l.peak, l.limit, l.time
                ),
                None => "; the trajectory does not move".into(),
            };
            say(format!(
                "retimed: {:.3} s -> {:.3} s (×{:.4}){why}",
                r.duration_before, r.duration, r.factor
            ));
        }
        if let (Some(path), Some(format)) = (&self.export, plan.format) {
            let names = self.names(robot, &[])?;
            self.save(&export.dense, &names, format, path, &say)?;
        }
        if self.animate.is_some() || self.view.is_some() {
            let support_drawn;
            let drawn = match self.rate {
                Some(_) => &export.dense,
                None => {
                    support_drawn = export.support.sample(DRAWING_RATE)?;
                    &support_drawn
                }
            };
            self.draw(robot, drawn, scene, title, &say)?;
        }
        Ok(Some(export))
    }

    /// [`ExportArgs::write`] for a trajectory that is already dense (an exported file): written
    /// in another format, animated or viewed as it is. Its own joint names are kept unless
    /// --joint-names replaces them.
    pub fn write_dense(
        &self,
        robot: &RobotModel,
        loaded: &format::LoadedTrajectory,
        scene: Option<&Scene>,
        title: &str,
    ) -> anyhow::Result<()> {
        let plan = self.plan()?;
        let say = |line: String| println!("{line}");
        robot.check_dof("trajectory", loaded.trajectory.positions[0].as_slice())?;
        if let (Some(path), Some(format)) = (&self.export, plan.format) {
            let names = self.names(robot, &loaded.joint_names)?;
            self.save(&loaded.trajectory, &names, format, path, &say)?;
        }
        self.draw(robot, &loaded.trajectory, scene, title, &say)
    }

    /// --joint-names, else `own` (a file's names) when it has them, else the robot's.
    fn names(&self, robot: &RobotModel, own: &[String]) -> anyhow::Result<Vec<String>> {
        Ok(match &self.joint_names {
            Some(text) => {
                let names: Vec<String> = text.split(',').map(|n| n.trim().to_string()).collect();
                if names.len() != robot.dof() || names.iter().any(String::is_empty) {
                    anyhow::bail!(
                        "--joint-names has {} name(s); robot {} has {} joints, give one \
                         non-empty name each",
                        names.len(),
                        robot.name(),
                        robot.dof()
                    );
                }
                names
            }
            None if own.len() == robot.dof() => own.to_vec(),
            None => joint_names(robot),
        })
    }

    fn save(
        &self,
        dense: &crate::trajectory::DenseTrajectory,
        names: &[String],
        format: TrajectoryFormat,
        path: &Path,
        say: &dyn Fn(String),
    ) -> anyhow::Result<()> {
        format::save(dense, names, format, path)?;
        let rate = dense.rate().map_or_else(
            || "on the support states".into(),
            |r| format!("at {r:.6} Hz"),
        );
        say(format!(
            "exported: {} samples {rate} over {:.3} s to {}",
            dense.len(),
            dense.duration(),
            path.display()
        ));
        Ok(())
    }

    /// The animation and the viewer of `dense` (the export at its rate, or the solution at 50
    /// Hz, smooth enough to watch, when the export is on the support states).
    fn draw(
        &self,
        robot: &RobotModel,
        dense: &crate::trajectory::DenseTrajectory,
        scene: Option<&Scene>,
        title: &str,
        say: &dyn Fn(String),
    ) -> anyhow::Result<()> {
        if self.animate.is_none() && self.view.is_none() {
            return Ok(());
        }
        let motion = crate::animation::Motion {
            robot,
            times: &dense.times,
            positions: &dense.positions,
            scene,
            title: title.to_string(),
        };
        if let Some(path) = &self.animate {
            let settings = crate::animation::AnimationSettings {
                fps: self.fps,
                ..crate::animation::AnimationSettings::default()
            };
            let summary = crate::animation::animate(&motion, &settings, path)?;
            for w in &summary.warnings {
                eprintln!("clamp: warning: {w}");
            }
            let lowered = summary.fps_lowered_from.map_or(String::new(), |asked| {
                format!(
                    " (lowered from {asked} fps to keep {} frames)",
                    settings.max_frames
                )
            });
            say(format!(
                "animated: {} frames at {:.2} fps{lowered} over {:.2} s, the robot as {}, to {}",
                summary.frames,
                summary.fps,
                summary.duration,
                summary.robot_geometry,
                path.display()
            ));
        }
        if let Some(path) = &self.view {
            let summary = crate::animation::write_viewer(&motion, path)?;
            for w in &summary.warnings {
                eprintln!("clamp: warning: {w}");
            }
            say(format!(
                "viewer: {} frames over {:.2} s, {} KB, to {} (open it in a browser)",
                summary.frames,
                summary.duration,
                summary.bytes / 1024,
                path.display()
            ));
        }
        Ok(())
    }
}

/// The format `--export-format NAME` names.
fn format_named(name: &str) -> anyhow::Result<TrajectoryFormat> {
    TrajectoryFormat::from_name(name).ok_or_else(|| {
        anyhow::anyhow!(
            "--export-format {name:?}: expected one of {}",
            TrajectoryFormat::NAMES
        )
    })
}

/// Samples per second of the motion drawn when the export keeps the support states.
const DRAWING_RATE: f64 = 50.0;
