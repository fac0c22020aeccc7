//! The pre-execution check, `check` (`clamp check`): exact collisions against a scene, the
//! robot against itself, joint and velocity limits and, with a skill, the success score.

use crate::convert;
use crate::errors::{invalid, OrRaise};
use crate::obstacles::PyEnvironment;
use crate::robots::robot_arg;
use crate::solving::{self_collision_mode, self_collision_name, skill_arg, trajectory_arg};
use clamp::check::{check_trajectory, CheckReport, CheckSettings, Engine};
use clamp::scene::datasets::Dataset;
use clamp::scene::scene::Scene;
use pyo3::prelude::*;
use std::path::PathBuf;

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

/// Checks `trajectory` (a `Trajectory` or a trajectory CSV) before `robot` runs it, as
/// `clamp check`, and returns what `clamp check --json` prints. Obstacles are one of `scene`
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
    let traj = trajectory_arg(trajectory)?;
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
            Ok(check_trajectory(
                &robot,
                &traj,
                scene.as_ref(),
                skill.as_deref(),
                &settings,
            )?)
        })
        .or_raise()?;
    convert::to_python(py, &report)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check, m)?)?;
    Ok(())
}
