//! `clamp check`: the pre-execution check of a trajectory — exact collisions against the scene,
//! joint and velocity limits, and the demonstration-based success score — with a verdict.

use super::fk::{robot_help, ChainArgs};
use super::self_collision_args::SelfCollisionCheckArgs;
use crate::check::{check_trajectory, CheckReport, CheckSettings, Engine};
use crate::scene::datasets::Dataset;
use crate::scene::scene::Scene;
use crate::skill::Skill;
use crate::trajectory::Trajectory;
use anyhow::Context;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Check a trajectory before a robot runs it.
///
/// Three tests, each reported with where it is decided:
///   collisions  the robot's exact collision geometry (its body spheres; for a URDF robot its
///               collision meshes and primitives) against the scene's obstacles as they are,
///               boxes, spheres, cylinders and meshes, at every support state and at
///               GP-interpolated states between them; the closest approach and where it occurs
///   self        the robot's collision shapes against each other on the same states, on links
///               that are not neighbours, minus pairs its allowed list (robot file, SRDF) names
///               and pairs already touching with every joint at zero; by default for robots
///               with a collision model of their own (URDF), not the built-in sphere arms
///   limits      joint position and velocity limits on the same states
///   orientation with --keep-orientation: the tool frame's departure from the orientation it
///               has at the first state (the world direction of one of its axes, or all of it),
///               on the same states; it passes within --orientation-tolerance
///   success     with --skill: how closely the end effector's path follows what the
///               demonstrations do from the trajectory's own start (the mean log-density of its
///               positions under the learned prior conditioned on its first state), against the
///               demonstrations' own scores; it passes at or above the worst demonstration
///
/// The verdict is "pass" only if all tests pass. Exit status: 0 pass, 3 fail, 1 bad input.
/// The trajectory is the CSV that `clamp reproduce` and `clamp plan` write (t, q1.., qd1..),
/// or a dense trajectory that `--export` wrote (.csv with qdd1.. columns, .json, .yaml): its
/// samples are checked, with --states-per-interval GP-interpolated states between two samples,
/// and its accelerations against the limits; the success score needs the support states.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment, after_help = robot_help())]
pub struct CheckArgs {
    /// The trajectory: a solution's CSV (t, q1..qn, qd1..qdn; other columns are ignored) or an
    /// exported one (.csv with qdd1..qddn, .json, .yaml)
    #[arg(value_name = "TRAJ")]
    trajectory: PathBuf,
    /// A built-in robot name, a robot file (.json) or a URDF (.urdf); docs/robots.md
    #[arg(long, value_name = "R")]
    robot: String,
    #[command(flatten)]
    chain: ChainArgs,
    /// Obstacles: a scene file (JSON; boxes, spheres, cylinders, meshes, clamp_boxes;
    /// docs/scenes.md)
    #[arg(long, value_name = "FILE", conflicts_with = "dataset")]
    scene: Option<PathBuf>,
    /// Obstacles: a GPMP2 dataset by name, as boxes (each block of occupied cells)
    #[arg(long, value_name = "NAME")]
    dataset: Option<String>,
    /// Skill file from `clamp learn`: also score the reproduction against its demonstrations
    #[arg(long, value_name = "FILE")]
    skill: Option<PathBuf>,
    /// Interpolated states checked between two support states
    #[arg(long, default_value_t = CheckSettings::default().states_per_interval, value_name = "K")]
    states_per_interval: usize,
    /// Required clearance: fail if any shape comes closer to an obstacle than this, metres
    #[arg(
        long,
        default_value_t = CheckSettings::default().min_clearance,
        value_name = "M",
        allow_negative_numbers = true
    )]
    min_clearance: f64,
    /// Distance engine [default: fcl when built with the C++ side, else rust]
    #[arg(long, value_enum, value_name = "E")]
    engine: Option<EngineArg>,
    #[command(flatten)]
    self_collision: SelfCollisionCheckArgs,
    #[command(flatten)]
    orientation: super::tool_args::OrientationArgs,
    /// Print the report as JSON on stdout instead of the summary
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum EngineArg {
    /// FCL (C++), exact for every shape pair
    Fcl,
    /// Rust: analytic for spheres, parry3d for other shapes
    Rust,
}

/// The check failed: `clamp` exits with status 3 (a bad input is 1).
#[derive(Debug, thiserror::Error)]
#[error("the trajectory failed the check")]
pub struct CheckFailed;

pub fn run(a: CheckArgs) -> anyhow::Result<()> {
    let robot = a.chain.robot(&a.robot)?;
    let dense = crate::trajectory::format::is_dense_file(&a.trajectory);
    if dense && a.skill.is_some() {
        anyhow::bail!(
            "{}: the success score (--skill) compares a reproduction's support states with the \
             skill's; check the CSV that `clamp reproduce --out` wrote",
            a.trajectory.display()
        );
    }
    let scene = exact_scene(a.scene.as_deref(), a.dataset.as_deref())?;
    let skill = match &a.skill {
        Some(path) => {
            Some(Skill::load(path).with_context(|| format!("loading skill {}", path.display()))?)
        }
        None => None,
    };
    if scene.is_none() && skill.is_none() {
        eprintln!(
            "clamp check: no --scene, --dataset or --skill: neither obstacles nor the success \
             score are checked"
        );
    }
    let settings = CheckSettings {
        states_per_interval: a.states_per_interval,
        min_clearance: a.min_clearance,
        engine: match a.engine {
            Some(EngineArg::Fcl) => Engine::Fcl,
            Some(EngineArg::Rust) => Engine::Rust,
            None => Engine::default_available(),
        },
        self_collision: a.self_collision.mode(),
        orientation: a.orientation.hold()?,
        ..CheckSettings::default()
    };
    let report = if dense {
        let loaded = crate::trajectory::format::load(&a.trajectory)?;
        crate::check::check_dense(&robot, &loaded.trajectory, scene.as_ref(), &settings)
    } else {
        let traj = Trajectory::load_csv(&a.trajectory)?;
        check_trajectory(&robot, &traj, scene.as_ref(), skill.as_ref(), &settings)
    }
    .with_context(|| format!("checking {}", a.trajectory.display()))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", summary(&report, &a.trajectory.display().to_string()));
    }
    if report.passed() {
        Ok(())
    } else {
        Err(CheckFailed.into())
    }
}

/// The obstacles of `--scene FILE` or `--dataset NAME` (as boxes), as they are; `None` for
/// neither.
pub fn exact_scene(
    scene: Option<&std::path::Path>,
    dataset: Option<&str>,
) -> anyhow::Result<Option<Scene>> {
    Ok(match (scene, dataset) {
        (Some(path), _) => Some(Scene::load(path)?),
        (None, Some(name)) => Some(Dataset::from_name(name)?.map().scene()),
        (None, None) => None,
    })
}

/// The human-readable report.
pub fn summary(r: &CheckReport, name: &str) -> String {
    let mut s = format!(
        "{name}: robot {}, {} {} over {:.2} s\n",
        r.robot,
        r.support_states,
        if r.dense { "samples" } else { "support states" },
        r.duration
    );
    match &r.collision {
        None => s += "  collisions  not checked (no --scene or --dataset)\n",
        Some(c) => {
            s += &format!(
                "  collisions  {} engine, robot as {}, {} states against {} obstacle(s)\n",
                c.engine, c.robot_geometry, c.checked_states, c.obstacles
            );
            match &c.closest {
                None => s += "              no obstacle in the scene\n",
                Some(cl) => {
                    s += &format!(
                        "              closest {:+.4} m: {} of link {} to {} at t = {:.3} s\n",
                        cl.distance, cl.robot_shape, cl.link, cl.obstacle, cl.time
                    );
                    if c.colliding_states > 0 {
                        s += &format!(
                            "              {} state(s) in collision, the first at t = {:.3} s\n",
                            c.colliding_states,
                            c.first_collision_time.unwrap_or(0.0)
                        );
                    }
                }
            }
        }
    }
    match &r.self_collision {
        None => {
            s += "  self        not checked (--self-collision off, or auto on a robot of body \
                  spheres alone)\n"
        }
        Some(c) => {
            s += &format!(
                "  self        {} engine, {} shape pair(s) on links that are not neighbours ({} \
                 touching at the reference configuration left out)\n",
                c.engine, c.pairs, c.touching_at_reference
            );
            if let Some(cl) = &c.closest {
                s += &format!(
                    "              closest {:+.4} m: {} of link {} to {} of link {} at t = {:.3} s\n",
                    cl.distance, cl.shape_a, cl.link_a, cl.shape_b, cl.link_b, cl.time
                );
            }
        }
    }
    if r.limit_violations.is_empty() {
        s += "  limits      within every joint's position, velocity and acceleration limits\n";
    } else {
        for v in &r.limit_violations {
            s += &format!(
                "  limits      joint {} ({}) {} {:.4} at t = {:.3} s, limit {:.4}\n",
                v.joint, v.name, v.kind, v.value, v.time, v.limit
            );
        }
    }
    if let Some(o) = &r.orientation {
        s += &format!(
            "  orientation tool {} departs at most {:.2} deg from its start (at t = {:.3} s, support \
             state {}); tolerance {} deg, {} of {} states beyond it\n",
            o.what(),
            o.max_deg,
            o.max_time,
            o.max_state,
            o.tolerance_deg,
            o.exceeding_states,
            o.checked_states
        );
    }
    match &r.success {
        None => s += "  success     not scored (no --skill)\n",
        Some(sr) => {
            let t = &sr.trajectory;
            s += &format!(
                "  success     score {:.2} per state (demonstrations {:.2} to {:.2}); RMS {:.2} σ, \
                 worst {:.2} σ at t = {:.2} s\n",
                t.score,
                sr.threshold,
                sr.demonstrations
                    .iter()
                    .map(|d| d.agreement.score)
                    .fold(f64::NEG_INFINITY, f64::max),
                t.rms_mahalanobis,
                t.worst_mahalanobis,
                sr.worst_time
            );
        }
    }
    s += &format!("  verdict     {}\n", r.verdict.name().to_uppercase());
    for reason in &r.reasons {
        s += &format!("    - {reason}\n");
    }
    s
}
