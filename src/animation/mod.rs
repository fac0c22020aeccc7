//! See the robot move: a motion (a dense joint-space trajectory of a robot, optionally among a
//! scene's obstacles) drawn as an animation (GIF in pure Rust, MP4 through `ffmpeg`) or as a
//! self-contained HTML viewer the user can orbit, zoom and scrub.
//!
//! Both outputs share one step, the stage: the robot's collision geometry
//! ([`RobotModel::collision_shapes`](crate::robot::RobotModel::collision_shapes)) posed by the
//! forward kinematics at every frame, the scene's obstacles as their shapes, the robot's base
//! and the end effector's path. The animation paints that stage frame by frame with a fixed
//! orthographic camera (painter's algorithm); the viewer embeds it as JSON in a page with a small
//! canvas renderer of our own. docs/animation.md describes what is drawn and the controls.
//!
//! Frames are sampled from the motion's own time at `fps`, linearly between its samples, the
//! last frame being the last state; at most `max_frames` are drawn (the frame rate is lowered to
//! fit, and the summary says so).

mod html;
mod raster;
mod stage;

use crate::robot::RobotModel;
use crate::scene::scene::Scene;
use nalgebra::DVector;
use serde::Serialize;
use std::path::{Path, PathBuf};

pub use raster::{
    BACKGROUND_COLOUR, BASE_COLOUR, LINK_COLOUR, OBSTACLE_COLOUR, OBSTACLE_OPACITY,
    PATH_AHEAD_COLOUR, PATH_COLOUR,
};

/// What is animated: a robot's dense joint-space motion and, optionally, the obstacles around it.
#[derive(Clone, Debug)]
pub struct Motion<'a> {
    /// The robot whose collision geometry is drawn.
    pub robot: &'a RobotModel,
    /// Sample times (s), strictly increasing; they need not start at 0.
    pub times: &'a [f64],
    /// Joint values at each time, `robot.dof()` each.
    pub positions: &'a [DVector<f64>],
    /// Obstacles, drawn as their shapes (2D scenes in the x–y plane).
    pub scene: Option<&'a Scene>,
    /// Printed on top of every frame and as the viewer's title.
    pub title: String,
}

/// How an animation is rendered.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationSettings {
    /// Frames per second of the motion's own time (default 20).
    pub fps: f64,
    /// Frame width, pixels (default 640).
    pub width: u32,
    /// Frame height, pixels (default 480).
    pub height: u32,
    /// At most this many frames (default 400); a longer motion is drawn at a lower frame rate.
    pub max_frames: usize,
}

impl Default for AnimationSettings {
    fn default() -> Self {
        Self {
            fps: 20.0,
            width: 640,
            height: 480,
            max_frames: 400,
        }
    }
}

/// The smallest frame side accepted, pixels.
pub const MIN_SIDE: u32 = 64;
/// The largest frame side accepted, pixels.
pub const MAX_SIDE: u32 = 4096;
/// The most frames the HTML viewer embeds; longer motions are resampled evenly in time.
pub const VIEWER_MAX_FRAMES: usize = 1000;

/// What [`animate`] wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AnimationSummary {
    /// The file written.
    pub path: PathBuf,
    /// `"gif"` or `"mp4"`.
    pub format: &'static str,
    /// Frames written.
    pub frames: usize,
    /// The frame rate drawn (frames per second of the motion's time).
    pub fps: f64,
    /// The frame rate asked for, when `max_frames` made it lower; `None` otherwise.
    pub fps_lowered_from: Option<f64>,
    /// The motion's duration, last time minus first (s).
    pub duration: f64,
    /// Frame size, pixels.
    pub width: u32,
    /// Frame size, pixels.
    pub height: u32,
    /// What the robot is drawn as: `"body spheres"` or `"exact shapes"`.
    pub robot_geometry: String,
    /// What was simplified (decimated meshes, ...), for the user.
    pub warnings: Vec<String>,
}

/// What [`write_viewer`] wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewerSummary {
    /// The file written.
    pub path: PathBuf,
    /// Frames embedded (the motion's samples, or [`VIEWER_MAX_FRAMES`] evenly spaced in time).
    pub frames: usize,
    /// The motion's duration, last time minus first (s).
    pub duration: f64,
    /// Size of the page, bytes.
    pub bytes: usize,
    /// What the robot is drawn as: `"body spheres"` or `"exact shapes"`.
    pub robot_geometry: String,
    /// What was simplified (decimated meshes, ...), for the user.
    pub warnings: Vec<String>,
}

/// What can go wrong animating a motion; every message names the output file.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    /// The motion has no states.
    #[error("cannot animate into {}: the motion has no states", path.display())]
    Empty {
        /// The output file.
        path: PathBuf,
    },
    /// Times and positions, or a state and the robot, do not fit together, or a value is not
    /// finite; the message says which.
    #[error("cannot animate into {}: {reason}", path.display())]
    BadMotion {
        /// The output file.
        path: PathBuf,
        /// What is wrong, naming the state.
        reason: String,
    },
    /// A setting out of range.
    #[error("cannot animate into {}: {reason}", path.display())]
    BadSettings {
        /// The output file.
        path: PathBuf,
        /// Which setting, and what is accepted.
        reason: String,
    },
    /// An extension that is neither `.gif` nor `.mp4` (for [`animate`]) or `.html` (for
    /// [`write_viewer`]).
    #[error("cannot animate into {}: unknown extension; {accepted}", path.display())]
    UnknownExtension {
        /// The output file.
        path: PathBuf,
        /// The extensions accepted.
        accepted: &'static str,
    },
    /// `.mp4` asked for, but no `ffmpeg` on PATH.
    #[error(
        "cannot write {}: MP4 needs the `ffmpeg` program, which is not on PATH (install it, e.g. `apt-get install ffmpeg`, or write a .gif, which needs nothing)",
        path.display()
    )]
    FfmpegMissing {
        /// The output file.
        path: PathBuf,
    },
    /// `ffmpeg` ran but failed.
    #[error("cannot write {}: ffmpeg failed: {message} (a .gif needs no ffmpeg)", path.display())]
    Ffmpeg {
        /// The output file.
        path: PathBuf,
        /// Its exit status and last lines of output.
        message: String,
    },
    /// The forward kinematics refused a state.
    #[error("cannot animate into {}: {source}", path.display())]
    Robot {
        /// The output file.
        path: PathBuf,
        /// The kinematics' error.
        #[source]
        source: crate::robot::RobotError,
    },
    /// The frame could not be drawn (the font, the drawing backend).
    #[error("cannot draw the frames of {}: {message}", path.display())]
    Draw {
        /// The output file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
    /// The file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

/// The output formats of [`animate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Gif,
    Mp4,
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// Draws `motion` into `path`: an animated GIF (pure Rust) for `.gif`, an H.264 MP4 for `.mp4`
/// (frames piped to `ffmpeg`, which must be on PATH). Frames are sampled at `settings.fps` of
/// the motion's time, at most `settings.max_frames` of them.
pub fn animate(
    motion: &Motion,
    settings: &AnimationSettings,
    path: &Path,
) -> Result<AnimationSummary, AnimationError> {
    let format = match extension(path).as_deref() {
        Some("gif") => Format::Gif,
        Some("mp4") => Format::Mp4,
        _ => {
            return Err(AnimationError::UnknownExtension {
                path: path.to_path_buf(),
                accepted: "an animation is written as .gif or .mp4 (a viewer as .html)",
            })
        }
    };
    check_settings(settings, path)?;
    check_motion(motion, path)?;
    let sampling = sample_times(motion.times, settings.fps, settings.max_frames);
    let stage = stage::Stage::build(motion, &sampling.times, path)?;
    let written = match format {
        Format::Gif => raster::write_gif(&stage, settings, sampling.fps, path)?,
        Format::Mp4 => raster::write_mp4(&stage, settings, sampling.fps, path)?,
    };
    debug_assert_eq!(written, sampling.times.len());
    Ok(AnimationSummary {
        path: path.to_path_buf(),
        format: match format {
            Format::Gif => "gif",
            Format::Mp4 => "mp4",
        },
        frames: sampling.times.len(),
        fps: sampling.fps,
        fps_lowered_from: sampling.lowered.then_some(settings.fps),
        duration: duration(motion.times),
        width: settings.width,
        height: settings.height,
        robot_geometry: stage.robot_geometry.clone(),
        warnings: stage.warnings.clone(),
    })
}

/// Writes `motion` as one self-contained HTML page (no server, network or external script): a
/// 3D view to orbit (drag), zoom (wheel) and scrub (slider, play/pause), the robot's collision
/// geometry, the obstacles and the end effector's path. Every sample of the motion is a frame,
/// or [`VIEWER_MAX_FRAMES`] evenly spaced in time for longer motions.
pub fn write_viewer(motion: &Motion, path: &Path) -> Result<ViewerSummary, AnimationError> {
    if !matches!(extension(path).as_deref(), Some("html" | "htm")) {
        return Err(AnimationError::UnknownExtension {
            path: path.to_path_buf(),
            accepted: "a viewer is written as .html (an animation as .gif or .mp4)",
        });
    }
    check_motion(motion, path)?;
    let times = viewer_times(motion.times);
    let stage = stage::Stage::build(motion, &times, path)?;
    let page = html::page(&stage);
    std::fs::write(path, &page).map_err(|source| AnimationError::Write {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(ViewerSummary {
        path: path.to_path_buf(),
        frames: times.len(),
        duration: duration(motion.times),
        bytes: page.len(),
        robot_geometry: stage.robot_geometry.clone(),
        warnings: stage.warnings.clone(),
    })
}

fn duration(times: &[f64]) -> f64 {
    match (times.first(), times.last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    }
}

fn check_settings(settings: &AnimationSettings, path: &Path) -> Result<(), AnimationError> {
    let bad = |reason: String| {
        Err(AnimationError::BadSettings {
            path: path.to_path_buf(),
            reason,
        })
    };
    if !(settings.fps.is_finite() && settings.fps > 0.0 && settings.fps <= 1000.0) {
        return bad(format!(
            "fps {} must be a number in (0, 1000]",
            settings.fps
        ));
    }
    for (name, side) in [("width", settings.width), ("height", settings.height)] {
        if !(MIN_SIDE..=MAX_SIDE).contains(&side) {
            return bad(format!(
                "{name} {side} must be between {MIN_SIDE} and {MAX_SIDE} pixels"
            ));
        }
    }
    if settings.max_frames == 0 {
        return bad("max_frames must be at least 1".into());
    }
    Ok(())
}

fn check_motion(motion: &Motion, path: &Path) -> Result<(), AnimationError> {
    let bad = |reason: String| {
        Err(AnimationError::BadMotion {
            path: path.to_path_buf(),
            reason,
        })
    };
    if motion.times.is_empty() || motion.positions.is_empty() {
        return Err(AnimationError::Empty {
            path: path.to_path_buf(),
        });
    }
    if motion.times.len() != motion.positions.len() {
        return bad(format!(
            "{} times but {} joint states",
            motion.times.len(),
            motion.positions.len()
        ));
    }
    let dof = motion.robot.dof();
    for (i, (t, q)) in motion.times.iter().zip(motion.positions).enumerate() {
        if !t.is_finite() {
            return bad(format!("time {i} is {t}, not a finite number"));
        }
        if i > 0 && *t <= motion.times[i - 1] {
            return bad(format!(
                "times must increase, but time {i} ({t}) is not after time {} ({})",
                i - 1,
                motion.times[i - 1]
            ));
        }
        if q.len() != dof {
            return bad(format!(
                "state {i} has {} joint values, but {} has {dof} joints",
                q.len(),
                motion.robot.name()
            ));
        }
        if let Some(j) = q.iter().position(|v| !v.is_finite()) {
            return bad(format!("joint {j} of state {i} is {}, not finite", q[j]));
        }
    }
    Ok(())
}

/// The instants drawn, and the frame rate they are at.
#[derive(Clone, Debug, PartialEq)]
struct Sampling {
    times: Vec<f64>,
    fps: f64,
    /// Whether `max_frames` lowered the frame rate.
    lowered: bool,
}

/// Frames at t₀ + k / fps for k = 0, 1, … while before the end, then the last time: a motion of
/// duration d at a whole number d·fps of frame periods has d·fps + 1 frames. When that is more
/// than `max_frames`, the rate is lowered to (max_frames − 1) / d.
fn sample_times(times: &[f64], fps: f64, max_frames: usize) -> Sampling {
    let t0 = times[0];
    let d = duration(times);
    if d <= 0.0 || max_frames == 1 {
        let t = if max_frames == 1 {
            times[times.len() - 1]
        } else {
            t0
        };
        return Sampling {
            times: vec![t],
            fps,
            lowered: max_frames == 1 && d > 0.0,
        };
    }
    // Periods needed to reach the end; a hair of tolerance so that 2 s at 20 fps is 40, not 41.
    let periods = |fps: f64| (d * fps - 1e-9).ceil().max(1.0) as usize;
    let (fps, lowered) = if periods(fps) + 1 > max_frames {
        ((max_frames - 1) as f64 / d, true)
    } else {
        (fps, false)
    };
    let n = periods(fps).min(max_frames - 1);
    let mut out: Vec<f64> = (0..n).map(|k| t0 + k as f64 / fps).collect();
    out.push(times[times.len() - 1]);
    Sampling {
        times: out,
        fps,
        lowered,
    }
}

/// The viewer's frames: every sample, or [`VIEWER_MAX_FRAMES`] evenly spaced in time.
fn viewer_times(times: &[f64]) -> Vec<f64> {
    if times.len() <= VIEWER_MAX_FRAMES {
        return times.to_vec();
    }
    let (t0, d) = (times[0], duration(times));
    let n = VIEWER_MAX_FRAMES - 1;
    (0..=n).map(|k| t0 + d * k as f64 / n as f64).collect()
}

/// q(t), linear between the samples, held at the ends.
fn state_at(times: &[f64], positions: &[DVector<f64>], t: f64) -> DVector<f64> {
    let i = times.partition_point(|&x| x <= t);
    if i == 0 {
        return positions[0].clone();
    }
    if i == times.len() {
        return positions[i - 1].clone();
    }
    let (a, b) = (times[i - 1], times[i]);
    let s = ((t - a) / (b - a)).clamp(0.0, 1.0);
    &positions[i - 1] * (1.0 - s) + &positions[i] * s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin::builtin;

    #[test]
    fn two_seconds_at_20_fps_are_41_frames_ending_on_the_last_state() {
        let times: Vec<f64> = (0..=200).map(|i| i as f64 * 0.01).collect();
        let s = sample_times(&times, 20.0, 400);
        assert_eq!(s.times.len(), 41);
        assert!(!s.lowered);
        assert_eq!(*s.times.last().unwrap(), 2.0);
        assert!((s.times[1] - 0.05).abs() < 1e-12);
    }

    #[test]
    fn an_odd_duration_ends_on_the_last_state() {
        let s = sample_times(&[1.0, 2.03], 10.0, 400);
        // 1.0, 1.1, …, 2.0, then 2.03.
        assert_eq!(s.times.len(), 12);
        assert_eq!(*s.times.last().unwrap(), 2.03);
        assert!(s.times.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn max_frames_lowers_the_frame_rate() {
        let s = sample_times(&[0.0, 10.0], 20.0, 101);
        assert_eq!(s.times.len(), 101);
        assert!(s.lowered);
        assert!((s.fps - 10.0).abs() < 1e-12);
        assert_eq!(*s.times.last().unwrap(), 10.0);
        let one = sample_times(&[0.0, 10.0], 20.0, 1);
        assert_eq!(one.times, vec![10.0]);
        let still = sample_times(&[3.0], 20.0, 400);
        assert_eq!(still.times, vec![3.0]);
    }

    #[test]
    fn states_are_linear_between_samples_and_held_at_the_ends() {
        let times = [0.0, 1.0, 3.0];
        let q = [
            DVector::from_vec(vec![0.0]),
            DVector::from_vec(vec![1.0]),
            DVector::from_vec(vec![5.0]),
        ];
        assert_eq!(state_at(&times, &q, -1.0)[0], 0.0);
        assert_eq!(state_at(&times, &q, 0.5)[0], 0.5);
        assert_eq!(state_at(&times, &q, 2.0)[0], 3.0);
        assert_eq!(state_at(&times, &q, 3.0)[0], 5.0);
        assert_eq!(state_at(&times, &q, 9.0)[0], 5.0);
    }

    #[test]
    fn bad_motions_and_settings_are_named_errors() {
        let robot = builtin("planar-2link").unwrap();
        let out = Path::new("out.gif");
        let check = |times: &[f64], positions: &[DVector<f64>]| {
            check_motion(
                &Motion {
                    robot: &robot,
                    times,
                    positions,
                    scene: None,
                    title: "t".into(),
                },
                out,
            )
        };
        let q = [DVector::zeros(2), DVector::zeros(3)];
        assert!(matches!(check(&[], &[]), Err(AnimationError::Empty { .. })));
        let e = check(&[0.0, 1.0], &q).unwrap_err().to_string();
        assert!(
            e.contains("state 1 has 3 joint values") && e.contains("out.gif"),
            "{e}"
        );
        let e = check(&[0.0], &q).unwrap_err().to_string();
        assert!(e.contains("1 times but 2 joint states"), "{e}");
        let same = [q[0].clone(), q[0].clone()];
        let e = check(&[1.0, 1.0], &same).unwrap_err().to_string();
        assert!(e.contains("times must increase"), "{e}");
        let e = check(&[0.0, f64::NAN], &same).unwrap_err().to_string();
        assert!(e.contains("time 1 is NaN"), "{e}");
        let bad = [q[0].clone(), DVector::from_vec(vec![0.0, f64::INFINITY])];
        let e = check(&[0.0, 1.0], &bad).unwrap_err().to_string();
        assert!(e.contains("joint 1 of state 1 is inf"), "{e}");
        let settings = AnimationSettings {
            fps: 0.0,
            ..Default::default()
        };
        let e = check_settings(&settings, out).unwrap_err().to_string();
        assert!(e.contains("fps 0"), "{e}");
        let settings = AnimationSettings {
            width: 10,
            ..Default::default()
        };
        let e = check_settings(&settings, out).unwrap_err().to_string();
        assert!(e.contains("width 10"), "{e}");
        let m = Motion {
            robot: &robot,
            times: &[0.0],
            positions: &same[..1],
            scene: None,
            title: "t".into(),
        };
        let e = animate(&m, &AnimationSettings::default(), Path::new("a.avi"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("a.avi") && e.contains(".gif or .mp4"), "{e}");
        let e = write_viewer(&m, Path::new("a.gif"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(".html"), "{e}");
    }
}
