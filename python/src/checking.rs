//! The pre-execution check, `check` (`clamp check`): exact collisions against a scene, the
//! robot against itself, joint and velocity limits and, with a skill, the success score.

use crate::convert;
use crate::errors::{invalid, OrRaise};
use crate::exporting::dense_arg;
use crate::obstacles::PyEnvironment;
use crate::robots::robot_arg;
use crate::solving::{self_collision_mode, self_collision_name, skill_arg, trajectory_arg};
use clamp::check::{check_dense, check_trajectory, CheckReport, CheckSettings, Engine};
use clamp::scene::datasets::Dataset;
use clamp::scene::scene::Scene;
use clamp::trajectory::{DenseTrajectory, Trajectory};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// "fcl" or "rust", as `--engine`; None: FCL when the build has the C++ side, else Rust.
fn engine(name: Option<&str>) -> PyResult<Engine> {
    match name {
        None => Ok(Engine::default_available()),
        Some("fcl") => Ok(Engine::Fcl),
        Some("rust") => Ok(Engine::Rust),
        Some(other) => Err(invalid(format!(
            "engine={other:?}: expected \"fcl\" or \"rust\""
        ))),
    }
}

/// What `check` checks: a solution's support states, or a dense trajectory's samples.
enum Checked {
    Support(Arc<Trajectory>),
    Dense(Arc<DenseTrajectory>),
}

/// Checks `trajectory` (a `Trajectory` or a trajectory CSV; or a `DenseTrajectory` or an
/// exported file, .json, .yaml or a .csv with qdd columns, checked sample by sample with its own
/// accelerations) before `robot` runs it, as `clamp check`, and returns what `clamp check
/// --json` prints. Obstacles are one of `scene`
/// (a scene file), `dataset` (a GPMP2 dataset by name, as boxes) or `environment` (its scene);
/// `skill` (a `Skill` or a skill file) adds the success score. A failed check is a result
/// (`"verdict": "fail"`), not an exception.
#[pyfunction]
#[pyo3(signature = (robot, trajectory, *, scene = None, dataset = None, environment = None, skill = None, states_per_interval = CheckSettings::default().states_per_interval, min_clearance = CheckSettings::default().min_clearance, engine = None, self_collision = self_collision_name(CheckSettings::default().self_collision), keep_orientation = None, orientation_tolerance = clamp::problem::orientation::DEFAULT_ORIENTATION_TOLERANCE_DEG))]
#[allow(clippy::too_many_arguments)]
fn check<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    trajectory: &Bound<'py, PyAny>,
    scene: Option<PathBuf>,
    dataset: Option<String>,
    environment: Option<&Bound<'py, PyEnvironment>>,
    skill: Option<&Bound<'py, PyAny>>,
    states_per_interval: usize,
    min_clearance: f64,
    engine: Option<&str>,
    self_collision: &str,
    keep_orientation: Option<&str>,
    orientation_tolerance: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = robot_arg(robot)?;
    // A dense trajectory (a `DenseTrajectory` or an exported file) is checked sample by sample;
    // the success score needs a reproduction's support states.
    let dense = dense_arg(trajectory)?;
    if dense.is_some() && skill.is_some() {
        return Err(invalid(
            "the success score (skill=) compares a reproduction's support states with the \
             skill's; check the Trajectory (or the CSV that `clamp reproduce --out` wrote), not a \
             DenseTrajectory",
        ));
    }
    let traj = match dense {
        Some(dense) => Checked::Dense(dense),
        None => Checked::Support(trajectory_arg(trajectory)?),
    };
    let skill = skill.map(skill_arg).transpose()?;
    let settings = CheckSettings {
        states_per_interval,
        min_clearance,
        engine: self::engine(engine)?,
        self_collision: self_collision_mode(self_collision)?,
        orientation: crate::solving::orientation_hold(keep_orientation, orientation_tolerance)?,
        ..CheckSettings::default()
    };
    let environment = environment.map(|e| e.get().inner.clone());
    let report = py
        .detach(|| -> clamp::Result<CheckReport> {
            let scene = match (scene, dataset, &environment) {
                (None, None, None) => None,
                (Some(path), None, None) => Some(Scene::load(&path)?),
                (None, Some(name), None) => Some(Dataset::from_name(&name)?.map().scene()),
                (None, None, Some(env)) => match &env.scene {
                    Some(scene) => Some(scene.clone()),
                    None => {
                        return Err(clamp::Error::invalid(
                            "environment is a saved field, which has no exact scene to check \
                             against: give scene= or dataset=",
                        ))
                    }
                },
                _ => {
                    return Err(clamp::Error::invalid(
                        "give at most one of scene=, dataset= and environment=",
                    ))
                }
            };
            Ok(match &traj {
                Checked::Support(traj) => {
                    check_trajectory(&robot, traj, scene.as_ref(), skill.as_deref(), &settings)?
                }
                Checked::Dense(dense) => check_dense(&robot, dense, scene.as_ref(), &settings)?,
            })
        })
        .or_raise()?;
    convert::to_python(py, &report)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check, m)?)?;
    Ok(())
}
