//! Leave-one-out evaluation and the built-in example: `evaluate` (`clamp evaluate`) and `demo`
//! (`clamp demo`). The demonstration and learning keywords are `learn`'s (learning.rs).

use crate::convert;
use crate::errors::{invalid, OrRaise};
use crate::learning::{learn_settings, DemoInput, PyTrainingSet};
use crate::robots::robot_arg;
use clamp::demo::DemoSettings;
use clamp::demonstration::{LoadSettings, PrepareSettings};
use clamp::evaluation::grid::{
    evaluate_grid, nested_leave_one_out, point_robot, Candidate, GridAxes, GridEvaluation,
};
use clamp::evaluation::promp::PrompSettings;
use clamp::evaluation::{EvaluationError, EvaluationSettings};
// Python callers get the result, not a spinner.
use clamp::progress::Silent;
use clamp::skill::LearnSettings;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::path::PathBuf;
use std::sync::Arc;

/// `grid` as `--grid`'s texts "KEY=V1,V2,..": a dict {key: [values]} (each value written as
/// Python's `str` writes it, which reads back to the same number) or a list of such texts.
fn grid_texts(grid: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(dict) = grid.cast::<PyDict>() {
        let mut out = Vec::with_capacity(dict.len());
        for (key, values) in dict.iter() {
            let key: String = key
                .extract()
                .map_err(|_| invalid(format!("grid has a key that is not a string: {key}")))?;
            // One value alone (grid={"lambda": 1e-6}) is a one-value axis; a string is one
            // value too, not a sequence of characters.
            let values: Vec<Bound<'_, PyAny>> =
                if values.is_instance_of::<PyString>() || !values.hasattr("__iter__")? {
                    vec![values]
                } else {
                    values.try_iter()?.collect::<PyResult<_>>()?
                };
            if values.is_empty() {
                return Err(invalid(format!("grid[{key:?}] has no values")));
            }
            let texts: Vec<String> = values
                .iter()
                .map(|v| Ok(v.str()?.to_string()))
                .collect::<PyResult<_>>()?;
            out.push(format!("{key}={}", texts.join(",")));
        }
        return Ok(out);
    }
    if let Ok(list) = grid.cast::<PyList>() {
        return list
            .iter()
            .map(|axis| {
                axis.extract::<String>().map_err(|_| {
                    invalid(format!(
                        "grid entries must be strings \"KEY=V1,V2,..\", got {axis}"
                    ))
                })
            })
            .collect();
    }
    Err(invalid(
        "grid must be a dict {\"lambda\": [...], \"coupling\": [...], \"states\": [...]} or a list \
         of \"KEY=V1,V2,..\" strings",
    ))
}

/// A grid axis the library refuses is a bad argument: InvalidInputError, with its message.
fn grid_error(err: EvaluationError) -> PyErr {
    match err {
        EvaluationError::Grid(message) => invalid(message),
        other => crate::errors::to_py(other),
    }
}

/// Leave-one-out evaluation, as `clamp evaluate --json`: for each demonstration in turn, learn
/// from the others, reproduce from the held-out start (with `goal`, also its goal) and compare
/// with it; the mean and ProMP (`basis` radial-basis weights per dimension) baselines run on
/// the same folds. `demos` and the preparation and learning keywords are `learn`'s; `robot` (a
/// Robot, a name or a path; default the point robot of the demonstrations' dimension)
/// reproduces, with `seed_conf` as an arm's IK seed. `grid` ({"lambda": [...], "coupling":
/// [...], "states": [...]} or ["KEY=V1,V2,.."] as `--grid`) evaluates every combination, the
/// default settings (`lambda_`, `coupling`, `states`) always among them. Returns the dict
/// `clamp evaluate --json` prints: robot, goal, promp_basis, evaluations (each {settings,
/// evaluation}), default and best. `nested` runs nested leave-one-out of the settings search
/// instead (over `grid`, or `learn(auto=True)`'s grid), as `clamp evaluate --nested --json`:
/// default, candidates, margin, folds (each {held_out, chosen, auto, default}), auto_mean,
/// default_mean and relative_difference.
#[pyfunction]
#[pyo3(signature = (demos, *, align = PrepareSettings::default().alignment.name(), reference = None, states = None, dt = None, time_column = LoadSettings::default().time_column, pos_columns = None, vel_columns = None, lambda_ = LearnSettings::default().lambda, coupling = LearnSettings::default().coupling.name(), variance_floor = LearnSettings::default().variance_floor, robot = None, seed_conf = None, goal = false, loo = false, basis = PrompSettings::default().basis, grid = None, nested = false))]
#[allow(clippy::too_many_arguments)]
fn evaluate<'py>(
    py: Python<'py>,
    demos: &Bound<'py, PyAny>,
    align: &str,
    reference: Option<usize>,
    states: Option<usize>,
    dt: Option<f64>,
    time_column: String,
    pos_columns: Option<Vec<String>>,
    vel_columns: Option<Vec<String>>,
    lambda_: f64,
    coupling: &str,
    variance_floor: f64,
    robot: Option<&Bound<'py, PyAny>>,
    seed_conf: Option<&Bound<'py, PyAny>>,
    goal: bool,
    loo: bool,
    basis: usize,
    grid: Option<&Bound<'py, PyAny>>,
    nested: bool,
) -> PyResult<Bound<'py, PyAny>> {
    // Leave-one-out is the only protocol; `loo` is accepted for explicitness, as `--loo`.
    let _ = loo;
    if let Some(dt) = dt {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid(format!("dt must be finite and > 0, got {dt}")));
        }
    }
    let input = DemoInput {
        align,
        reference,
        states,
        dt,
        time_column,
        pos_columns,
        vel_columns,
    };
    let prepare = input.prepare_settings()?;
    let base = learn_settings(lambda_, coupling, variance_floor)?;
    // The grid is read before the demonstrations, as the CLI reads its flags before any file.
    let default = Candidate::of(&base, states);
    let mut axes = if nested && grid.is_none() {
        GridAxes::auto(&base, states)
    } else {
        GridAxes::single(&base, states)
    };
    if let Some(grid) = grid {
        for axis in grid_texts(grid)? {
            axes.set_axis(&axis).map_err(grid_error)?;
        }
    }
    // Each grid setting prepares the recordings anew (its own number of states): an already
    // prepared set cannot be evaluated.
    if demos.is_instance_of::<PyTrainingSet>() {
        return Err(invalid(
            "evaluate prepares the demonstrations itself: give paths, a list of Demonstration or \
             an (M, T, k) array with dt, not a TrainingSet",
        ));
    }
    let recorded = input.demonstrations(demos)?;
    let dims = recorded.first().map_or(0, |d| d.dims());
    let robot = match robot {
        Some(r) => robot_arg(r)?,
        None => Arc::new(point_robot(dims).or_raise()?),
    };
    let mut settings = EvaluationSettings::new(robot.clone());
    settings.learn = base.clone();
    settings.goal = goal;
    settings.promp.basis = basis;
    if let Some(q) = seed_conf {
        let what = format!("robot {} has {} joints", robot.name(), robot.dof());
        settings.seed = Some(convert::vector("seed_conf", q, Some((robot.dof(), &what)))?);
    }
    let candidates = axes.candidates_with(&default);
    if nested {
        let result = py
            .detach(|| {
                nested_leave_one_out(
                    &recorded,
                    &prepare,
                    &settings,
                    &candidates,
                    &default,
                    &Silent,
                )
            })
            .or_raise()?;
        let json = serde_json::to_value(&result)
            .map_err(|e| invalid(format!("nested evaluation: {e}")))?;
        return convert::to_python(py, &json);
    }
    let result = py
        .detach(|| -> Result<GridEvaluation, EvaluationError> {
            let evaluations =
                evaluate_grid(&recorded, &prepare, &base, &settings, &candidates, &Silent)?;
            GridEvaluation::new(evaluations, &default)
        })
        .or_raise()?;
    convert::to_python(py, &result.to_json(&settings))
}

/// The built-in example end to end, as `clamp demo --out OUT`: learns CLAMP's box-closing skill
/// from the six shipped JACO2 demonstrations, reproduces it from CLAMP's new start in three
/// scenes (free, around CLAMP's new obstacle, blocked in front of the box: the paper's failure
/// case), checks and draws each, and writes into `out` (created if missing) the skill, the
/// prior figure, per scene the trajectory (.csv), solve report (.report.json), check
/// (.check.json) and figure (.png), and summary.json. Returns the summary (summary.json's
/// dict); where `clamp demo` exits non-zero, its "all_as_expected" is False.
#[pyfunction]
#[pyo3(signature = (out = PathBuf::from("clamp-demo"), *, backend = DemoSettings::default().backend.name(), solver = DemoSettings::default().solver.name(), cross_check = DemoSettings::default().cross_check))]
fn demo<'py>(
    py: Python<'py>,
    out: PathBuf,
    backend: &str,
    solver: &str,
    cross_check: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let settings = DemoSettings {
        backend: crate::solving::backend(backend)?,
        solver: crate::solving::profile(solver)?,
        cross_check,
    };
    let run = py
        .detach(|| clamp::demo::run(&settings, &out, &Silent))
        .or_raise()?;
    convert::to_python(py, &run.summary)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(demo, m)?)?;
    Ok(())
}
