//! Demonstrations, their preparation, and learning: `Demonstration`, `load_demonstrations`,
//! `demonstrations`, `TrainingSet`, `prepare`, `learn` and `Skill`. The keyword arguments are
//! `clamp learn`'s flags (`lambda` is `lambda_`, a Python keyword otherwise).

use crate::convert::{self, shape_text};
use crate::errors::{invalid, OrRaise};
use clamp::demonstration::{
    self, Alignment, Clock, Demonstration, LoadSettings, PrepareSettings, TrainingSet,
};
use clamp::plot::{figure_size, plot_prior};
use clamp::skill::{
    self, Coupling, DemoSceneFiles, LearnSettings, ObstacleWeighting, Skill, StandardNormal,
    UpdateSettings,
};
use nalgebra::DMatrix;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::path::PathBuf;
use std::sync::Arc;

/// One recorded demonstration: sample times, positions and, when recorded, velocities.
#[pyclass(name = "Demonstration", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyDemonstration {
    pub inner: Demonstration,
}

#[pymethods]
impl PyDemonstration {
    /// A demonstration from arrays: `positions` `(T, k)`, and either `times` `(T,)` (strictly
    /// increasing, seconds) or a sample period `dt` (sample j at j·dt); `velocities` `(T, k)`
    /// when recorded (otherwise learning takes them from splines).
    #[new]
    #[pyo3(signature = (positions, *, times = None, dt = None, velocities = None, name = "demonstration".to_string()))]
    fn new(
        positions: &Bound<'_, PyAny>,
        times: Option<&Bound<'_, PyAny>>,
        dt: Option<f64>,
        velocities: Option<&Bound<'_, PyAny>>,
        name: String,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: demonstration_from_arrays(name, positions, times, dt, velocities)?,
        })
    }

    /// Where it came from: a file name, "file.json demo 3", or the name it was given.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    /// Sample times, seconds, `(T,)`.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.times)
    }
    /// Positions, `(T, k)`.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::columns_as_rows(py, &self.inner.positions)
    }
    /// Velocities, `(T, k)`, or None when the input had none.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner
            .velocities
            .as_ref()
            .map(|v| convert::columns_as_rows(py, v))
    }
    /// k, the position dimension.
    #[getter]
    fn dims(&self) -> usize {
        self.inner.dims()
    }
    /// T, the number of samples.
    #[getter]
    fn num_samples(&self) -> usize {
        self.inner.num_samples()
    }
    /// Last time minus first, seconds.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    fn __len__(&self) -> usize {
        self.inner.num_samples()
    }
    fn __repr__(&self) -> String {
        format!(
            "Demonstration({:?}, {} samples in {} dimensions over {:.3} s{})",
            self.inner.name,
            self.inner.num_samples(),
            self.inner.dims(),
            self.inner.duration(),
            if self.inner.velocities.is_some() {
                ", with velocities"
            } else {
                ""
            }
        )
    }
}

fn demonstration_from_arrays(
    name: String,
    positions: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
    dt: Option<f64>,
    velocities: Option<&Bound<'_, PyAny>>,
) -> PyResult<Demonstration> {
    let positions = convert::rows_as_columns("positions", positions, None, 2)?;
    let (k, t) = positions.shape();
    let samples = format!("positions has {t} samples");
    let times: Vec<f64> = match (times, dt) {
        (Some(times), None) => convert::vector("times", times, Some((t, &samples)))?
            .as_slice()
            .to_vec(),
        (None, Some(dt)) => {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(invalid(format!("dt must be finite and > 0, got {dt}")));
            }
            (0..t).map(|j| j as f64 * dt).collect()
        }
        (Some(_), Some(_)) => return Err(invalid("give times or dt, not both")),
        (None, None) => {
            return Err(invalid(
                "give the sample times (times=, shape (T,)) or the sample period (dt=)",
            ))
        }
    };
    let velocities = match velocities {
        Some(v) => {
            let v = convert::rows_as_columns("velocities", v, None, 1)?;
            if v.shape() != (k, t) {
                return Err(invalid(format!(
                    "velocities has shape {}, expected {}: the shape of positions",
                    shape_text(&[v.ncols(), v.nrows()]),
                    shape_text(&[t, k])
                )));
            }
            Some(v)
        }
        None => None,
    };
    Demonstration::new(name, times, positions, velocities).or_raise()
}

/// Demonstrations from arrays of equal shape: `positions` `(M, T, k)`, `times` `(T,)` (shared)
/// or `(M, T)`, or `dt`; `velocities` `(M, T, k)`; `names` M strings (default "demo 0", ...).
#[pyfunction]
#[pyo3(signature = (positions, *, times = None, dt = None, velocities = None, names = None))]
fn demonstrations(
    positions: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
    dt: Option<f64>,
    velocities: Option<&Bound<'_, PyAny>>,
    names: Option<Vec<String>>,
) -> PyResult<Vec<PyDemonstration>> {
    demonstrations_from_stack(positions, times, dt, velocities, names)
}

fn demonstrations_from_stack(
    positions: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
    dt: Option<f64>,
    velocities: Option<&Bound<'_, PyAny>>,
    names: Option<Vec<String>>,
) -> PyResult<Vec<PyDemonstration>> {
    let py = positions.py();
    let stack = convert::stack_as_columns("positions", positions)?;
    let (m, k, t) = (stack.len(), stack[0].nrows(), stack[0].ncols());
    let names = match names {
        Some(names) if names.len() != m => {
            return Err(invalid(format!(
                "names has {} entries, positions has {m} demonstrations",
                names.len()
            )))
        }
        Some(names) => names,
        None => (0..m).map(|d| format!("demo {d}")).collect(),
    };
    let velocities = match velocities {
        Some(v) => {
            let v = convert::stack_as_columns("velocities", v)?;
            if v.len() != m || v[0].shape() != (k, t) {
                return Err(invalid(format!(
                    "velocities has shape {}, expected {}: the shape of positions",
                    shape_text(&[v.len(), v[0].ncols(), v[0].nrows()]),
                    shape_text(&[m, t, k])
                )));
            }
            Some(v)
        }
        None => None,
    };
    // Times: one row shared by all, or one row per demonstration.
    let times_rows: Option<Vec<Vec<f64>>> = match times {
        Some(times) => {
            let array = py
                .import("numpy")?
                .call_method1("asarray", (times, "float64"))?;
            let ndim: usize = array.getattr("ndim")?.extract()?;
            if ndim == 1 {
                let row = convert::vector("times", &array, Some((t, "positions has T samples")))?;
                Some(vec![row.as_slice().to_vec(); m])
            } else {
                let rows = convert::rows_as_columns("times", &array, Some((t, "T samples")), m)?;
                if rows.ncols() != m {
                    return Err(invalid(format!(
                        "times has shape {}, expected ({t},) or ({m}, {t})",
                        shape_text(&[rows.ncols(), rows.nrows()])
                    )));
                }
                Some(
                    rows.column_iter()
                        .map(|c| c.iter().copied().collect())
                        .collect(),
                )
            }
        }
        None => None,
    };
    let mut out = Vec::with_capacity(m);
    for (d, (positions, name)) in stack.into_iter().zip(names).enumerate() {
        let times = match (&times_rows, dt) {
            (Some(rows), None) => rows[d].clone(),
            (None, Some(dt)) => {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(invalid(format!("dt must be finite and > 0, got {dt}")));
                }
                (0..t).map(|j| j as f64 * dt).collect()
            }
            (Some(_), Some(_)) => return Err(invalid("give times or dt, not both")),
            (None, None) => return Err(invalid(
                "give the sample times (times=, shape (T,) or (M, T)) or the sample period (dt=)",
            )),
        };
        let velocities = velocities.as_ref().map(|v| v[d].clone());
        out.push(PyDemonstration {
            inner: Demonstration::new(name, times, positions, velocities).or_raise()?,
        });
    }
    Ok(out)
}

/// Reads demonstrations from files and folders, as `clamp learn DEMOS...` does: a folder (every
/// CSV in it, sorted by name), a CSV, a JSON or an NPY file (docs/demonstrations.md).
#[pyfunction]
#[pyo3(signature = (paths, *, dt = None, time_column = LoadSettings::default().time_column, pos_columns = None, vel_columns = None))]
fn load_demonstrations(
    py: Python<'_>,
    paths: &Bound<'_, PyAny>,
    dt: Option<f64>,
    time_column: String,
    pos_columns: Option<Vec<String>>,
    vel_columns: Option<Vec<String>>,
) -> PyResult<Vec<PyDemonstration>> {
    let paths = path_list("paths", paths)?;
    let settings = LoadSettings {
        time_column,
        position_columns: pos_columns,
        velocity_columns: vel_columns,
        delta_t: dt,
    };
    let demos = py
        .detach(|| demonstration::load_all(&paths, &settings))
        .or_raise()?;
    Ok(demos
        .into_iter()
        .map(|inner| PyDemonstration { inner })
        .collect())
}

/// One path or a list of paths (str or os.PathLike).
pub fn path_list(name: &str, value: &Bound<'_, PyAny>) -> PyResult<Vec<PathBuf>> {
    if let Ok(one) = value.extract::<PathBuf>() {
        return Ok(vec![one]);
    }
    value
        .extract::<Vec<PathBuf>>()
        .map_err(|_| invalid(format!("{name} must be a path or a list of paths")))
}

/// Demonstrations aligned in time and resampled onto N + 1 support states, each with
/// velocities: what learning consumes.
#[pyclass(name = "TrainingSet", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyTrainingSet {
    pub inner: TrainingSet,
    /// How it was prepared, when `prepare` made it: a skill learned from it keeps this, so
    /// that demonstrations can be added to it later (`Skill.update`).
    pub clock: Option<Clock>,
}

#[pymethods]
impl PyTrainingSet {
    /// A training set from states already aligned: `states` `(M, N + 1, 2k)`, each row
    /// [p; ṗ] at t_i = i·dt.
    #[new]
    #[pyo3(signature = (states, dt, *, names = None))]
    fn new(states: &Bound<'_, PyAny>, dt: f64, names: Option<Vec<String>>) -> PyResult<Self> {
        let states = convert::stack_as_columns("states", states)?;
        // Refused here in the caller's layout; the library would word it column per state.
        let (width, count) = states[0].shape();
        if width % 2 != 0 || count < 2 {
            return Err(invalid(format!(
                "states has shape {}, expected (M, N + 1, 2k): rows [p; ṗ] of an even width, N + 1 ≥ 2",
                shape_text(&[states.len(), count, width])
            )));
        }
        let names =
            names.unwrap_or_else(|| (0..states.len()).map(|d| format!("demo {d}")).collect());
        Ok(Self {
            inner: TrainingSet::new(dt, names, states).or_raise()?,
            clock: None,
        })
    }
    /// Δt between support states, seconds.
    #[getter]
    fn delta_t(&self) -> f64 {
        self.inner.delta_t()
    }
    /// The demonstrations' names.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.names().to_vec()
    }
    /// k, the position dimension.
    #[getter]
    fn dims(&self) -> usize {
        self.inner.dims()
    }
    /// M.
    #[getter]
    fn num_demos(&self) -> usize {
        self.inner.num_demos()
    }
    /// N + 1.
    #[getter]
    fn num_states(&self) -> usize {
        self.inner.num_states()
    }
    /// The states, `(M, N + 1, 2k)`: row i of demonstration m is [p_i; ṗ_i].
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        convert::matrices_out(py, self.inner.demos(), true)
    }
    /// t_i = i·Δt, `(N + 1,)`.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let dt = self.inner.delta_t();
        let t: Vec<f64> = (0..self.inner.num_states())
            .map(|i| i as f64 * dt)
            .collect();
        PyArray1::from_slice(py, &t)
    }
    fn __repr__(&self) -> String {
        format!(
            "TrainingSet({} demonstrations, {} support states, {} dimensions, dt {} s)",
            self.inner.num_demos(),
            self.inner.num_states(),
            self.inner.dims(),
            self.inner.delta_t()
        )
    }
}

fn alignment(name: &str) -> PyResult<Alignment> {
    match name {
        "dtw" => Ok(Alignment::Dtw),
        "none" => Ok(Alignment::None),
        other => Err(invalid(format!(
            "align={other:?}: expected \"dtw\" or \"none\""
        ))),
    }
}

/// "per-axis" (also "per_axis") or "full", as `--coupling`.
pub fn coupling(name: &str) -> PyResult<Coupling> {
    match name {
        "per-axis" | "per_axis" => Ok(Coupling::PerAxis),
        "full" => Ok(Coupling::Full),
        other => Err(invalid(format!(
            "coupling={other:?}: expected \"per-axis\" or \"full\""
        ))),
    }
}

/// How `demos` is given: a TrainingSet as it is; otherwise demonstrations (paths, Demonstration
/// objects, or an `(M, T, k)` array sampled every `dt`) prepared with `prepare`.
pub struct DemoInput<'a> {
    pub align: &'a str,
    pub reference: Option<usize>,
    pub states: Option<usize>,
    pub dt: Option<f64>,
    pub time_column: String,
    pub pos_columns: Option<Vec<String>>,
    pub vel_columns: Option<Vec<String>>,
}

impl DemoInput<'_> {
    /// The preparation settings (`--align`, `--reference`, `--states`).
    pub fn prepare_settings(&self) -> PyResult<PrepareSettings> {
        if self.states.is_some_and(|s| s < 2) {
            return Err(invalid("states must be at least 2"));
        }
        Ok(PrepareSettings {
            alignment: alignment(self.align)?,
            reference: self.reference,
            num_states: self.states,
            ..PrepareSettings::default()
        })
    }

    /// `demos` as a training set, with the clock it was prepared onto (`None` for a
    /// `TrainingSet` built from arrays).
    pub fn training_set_with_clock(
        &self,
        demos: &Bound<'_, PyAny>,
    ) -> PyResult<(TrainingSet, Option<Clock>)> {
        let py = demos.py();
        if let Ok(set) = demos.cast::<PyTrainingSet>() {
            let set = set.get();
            return Ok((set.inner.clone(), set.clock.clone()));
        }
        let prepare = self.prepare_settings()?;
        let recorded = self.demonstrations(demos)?;
        let (set, clock) = py
            .detach(|| demonstration::prepare_with_clock(&recorded, &prepare))
            .or_raise()?;
        Ok((set, Some(clock)))
    }

    /// `demos` as recorded demonstrations.
    pub fn demonstrations(&self, demos: &Bound<'_, PyAny>) -> PyResult<Vec<Demonstration>> {
        let py = demos.py();
        if let Ok(list) = demos.cast::<PyList>() {
            if !list.is_empty() && list.iter().all(|d| d.is_instance_of::<PyDemonstration>()) {
                return list
                    .iter()
                    .map(|d| Ok(d.cast::<PyDemonstration>()?.get().inner.clone()))
                    .collect();
            }
        }
        if let Ok(paths) = path_list("demos", demos) {
            let settings = LoadSettings {
                time_column: self.time_column.clone(),
                position_columns: self.pos_columns.clone(),
                velocity_columns: self.vel_columns.clone(),
                delta_t: self.dt,
            };
            return py
                .detach(|| demonstration::load_all(&paths, &settings))
                .or_raise();
        }
        if demos.hasattr("shape")? {
            return Ok(demonstrations_from_stack(demos, None, self.dt, None, None)?
                .into_iter()
                .map(|d| d.inner)
                .collect());
        }
        Err(invalid(
            "demos must be a path or list of paths, a list of Demonstration, an (M, T, k) array \
             with dt=, or a TrainingSet",
        ))
    }
}

/// Aligns and resamples demonstrations onto N + 1 support states, as `clamp learn` does before
/// learning: `align` "dtw" (onto the reference) or "none"; `reference` by index (default: the
/// one of median length); `states` N + 1 (default: the reference's sample count).
#[pyfunction]
#[pyo3(signature = (demos, *, align = PrepareSettings::default().alignment.name(), reference = None, states = None, dt = None, time_column = LoadSettings::default().time_column, pos_columns = None, vel_columns = None))]
#[allow(clippy::too_many_arguments)]
fn prepare(
    demos: &Bound<'_, PyAny>,
    align: &str,
    reference: Option<usize>,
    states: Option<usize>,
    dt: Option<f64>,
    time_column: String,
    pos_columns: Option<Vec<String>>,
    vel_columns: Option<Vec<String>>,
) -> PyResult<PyTrainingSet> {
    let input = DemoInput {
        align,
        reference,
        states,
        dt,
        time_column,
        pos_columns,
        vel_columns,
    };
    let (inner, clock) = input.training_set_with_clock(demos)?;
    Ok(PyTrainingSet { inner, clock })
}

/// The learning settings of `--lambda`, `--coupling`, `--variance-floor`.
pub fn learn_settings(
    lambda: f64,
    coupling_name: &str,
    variance_floor: f64,
) -> PyResult<LearnSettings> {
    Ok(LearnSettings {
        lambda,
        coupling: coupling(coupling_name)?,
        variance_floor,
        ..LearnSettings::default()
    })
}

/// Learns a skill from demonstrations, as `clamp learn`: `demos` are paths (files or folders),
/// a list of `Demonstration`, an `(M, T, k)` array with `dt`, or a `TrainingSet`. With `auto`,
/// λ and the coupling are chosen by leave-one-out reproduction (`clamp learn --auto`) and
/// `lambda_` and `coupling` are ignored. With `demo_scenes` (one scene or field file for all,
/// or a list with one per demonstration) samples near the obstacles weigh less
/// (`clamp learn --demo-scene(s)`, docs/learning.md).
#[pyfunction]
#[pyo3(signature = (demos, *, align = PrepareSettings::default().alignment.name(), reference = None, states = None, dt = None, time_column = LoadSettings::default().time_column, pos_columns = None, vel_columns = None, lambda_ = LearnSettings::default().lambda, coupling = LearnSettings::default().coupling.name(), variance_floor = LearnSettings::default().variance_floor, leave_one_out = LearnSettings::default().leave_one_out, auto = false, demo_scenes = None, obstacle_epsilon = None, obstacle_sigma = None))]
#[allow(clippy::too_many_arguments)]
fn learn(
    demos: &Bound<'_, PyAny>,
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
    leave_one_out: bool,
    auto: bool,
    demo_scenes: Option<&Bound<'_, PyAny>>,
    obstacle_epsilon: Option<f64>,
    obstacle_sigma: Option<f64>,
) -> PyResult<PySkill> {
    let py = demos.py();
    // One path: the scene of every demonstration; a list: one per demonstration.
    let scenes = match demo_scenes {
        None => None,
        Some(v) => match v.extract::<PathBuf>() {
            Ok(one) => Some(DemoSceneFiles::Shared(one)),
            Err(_) => Some(DemoSceneFiles::PerDemo(
                v.extract::<Vec<PathBuf>>().map_err(|_| {
                    invalid(
                        "demo_scenes must be a path, or a list of paths (one per demonstration)",
                    )
                })?,
            )),
        },
    };
    if scenes.is_none() && (obstacle_epsilon.is_some() || obstacle_sigma.is_some()) {
        return Err(invalid(
            "obstacle_epsilon and obstacle_sigma weigh samples by their distance to the scene \
             they were recorded in: give demo_scenes",
        ));
    }
    if scenes.is_some() && auto {
        return Err(invalid(
            "auto chooses settings without obstacle weighting: give auto or demo_scenes, not both",
        ));
    }
    let defaults = ObstacleWeighting::default();
    let weighting = ObstacleWeighting {
        epsilon: obstacle_epsilon.unwrap_or(defaults.epsilon),
        sigma: obstacle_sigma.unwrap_or(defaults.sigma),
    };
    let input = DemoInput {
        align,
        reference,
        states,
        dt,
        time_column,
        pos_columns,
        vel_columns,
    };
    let (set, clock) = input.training_set_with_clock(demos)?;
    let mut settings = LearnSettings {
        leave_one_out,
        ..learn_settings(lambda_, coupling, variance_floor)?
    };
    let skill = py
        .detach(|| -> clamp::Result<Skill> {
            if auto {
                let search = clamp::evaluation::grid::auto_settings(&set, &settings)?;
                settings.lambda = search.best.lambda;
                settings.coupling = search.best.coupling;
            }
            let skill = if let Some(files) = &scenes {
                skill::learn_recorded_in(&set, &settings, files, &weighting)?.0
            } else {
                skill::learn(&set, &settings)?
            };
            Ok(match clock {
                Some(clock) => skill.with_clock(clock)?,
                None => skill,
            })
        })
        .or_raise()?;
    Ok(PySkill {
        inner: Arc::new(skill),
    })
}

/// A learned skill: the Gaussian-process prior over the end effector's trajectory (CLAMP's
/// LTV-SDE). States are rows [p; ṗ] of 2k values at t_i = i·Δt, i = 0..N.
#[pyclass(name = "Skill", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PySkill {
    pub inner: Arc<Skill>,
}

impl PySkill {
    fn states_matrix(&self, name: &str, states: &Bound<'_, PyAny>) -> PyResult<DMatrix<f64>> {
        let s = &self.inner;
        let what = format!("states [p; ṗ] of the skill's {} dimensions", s.dims());
        let m = convert::rows_as_columns(name, states, Some((s.state_dim(), &what)), 1)?;
        if m.ncols() != s.num_states() {
            return Err(invalid(format!(
                "{name} has shape {}, expected {}: the skill's {} support states of {} values",
                shape_text(&[m.ncols(), m.nrows()]),
                shape_text(&[s.num_states(), s.state_dim()]),
                s.num_states(),
                s.state_dim()
            )));
        }
        Ok(m)
    }
}

#[pymethods]
impl PySkill {
    /// Reads a skill file written by `clamp learn` or `Skill.save`.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let skill = py.detach(|| Skill::load(&path)).or_raise()?;
        Ok(Self {
            inner: Arc::new(skill),
        })
    }
    /// Writes the skill file `clamp learn --out` writes (JSON; floats round-trip exactly).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.save(&path)).or_raise()
    }
    /// The skill file's text.
    fn to_json(&self) -> PyResult<String> {
        skill::file::to_json(&self.inner).or_raise()
    }
    /// A skill from the text of a skill file.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: Arc::new(skill::file::from_json(text).or_raise()?),
        })
    }
    /// k, the workspace dimension.
    #[getter]
    fn dims(&self) -> usize {
        self.inner.dims()
    }
    /// Δt between support states, seconds.
    #[getter]
    fn delta_t(&self) -> f64 {
        self.inner.delta_t()
    }
    /// N + 1.
    #[getter]
    fn num_states(&self) -> usize {
        self.inner.num_states()
    }
    /// N.
    #[getter]
    fn num_intervals(&self) -> usize {
        self.inner.num_intervals()
    }
    /// How many demonstrations it was learned from.
    #[getter]
    fn num_demos(&self) -> usize {
        self.inner.num_demos()
    }
    /// The ridge λ it was learned with.
    #[getter]
    fn lambda_(&self) -> f64 {
        self.inner.lambda()
    }
    /// "per-axis" or "full".
    #[getter]
    fn coupling(&self) -> &'static str {
        self.inner.coupling().name()
    }
    /// N·Δt, seconds.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.delta_t() * self.inner.num_intervals() as f64
    }
    /// t_i = i·Δt, `(N + 1,)`.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.times())
    }
    /// What learning had to regularise.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings().to_vec()
    }
    /// Each demonstration's log-likelihood under the skill and, where there is one, its
    /// leave-one-out score: a list of dicts {"name", "log_likelihood", "leave_one_out"}.
    #[getter]
    fn demo_scores<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::to_python(py, &self.inner.demo_scores())
    }
    /// The leave-one-out scores alone, `(M,)`, NaN where a demonstration has none.
    #[getter]
    fn leave_one_out<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let scores: Vec<f64> = self
            .inner
            .demo_scores()
            .iter()
            .map(|s| s.leave_one_out.unwrap_or(f64::NAN))
            .collect();
        PyArray1::from_slice(py, &scores)
    }
    /// The aligned demonstrations it was learned from, or None (a hand-made prior).
    #[getter]
    fn demonstrations(&self) -> Option<PyTrainingSet> {
        self.inner.demonstrations().map(|set| PyTrainingSet {
            inner: set.clone(),
            clock: self.inner.record().and_then(|r| r.clock.clone()),
        })
    }
    /// μ₀, `(2k,)`.
    #[getter]
    fn initial_mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector_out(py, self.inner.initial_mean())
    }
    /// Q₀, `(2k, 2k)`.
    #[getter]
    fn initial_covariance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::matrix_out(py, self.inner.initial_covariance())
    }
    /// The transition matrices Φ_i, `(N, 2k, 2k)`.
    #[getter]
    fn transitions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let m: Vec<DMatrix<f64>> = self
            .inner
            .intervals()
            .iter()
            .map(|iv| iv.transition.clone())
            .collect();
        convert::matrices_out(py, &m, false)
    }
    /// The biases u_i, `(N, 2k)`.
    #[getter]
    fn biases<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v: Vec<_> = self
            .inner
            .intervals()
            .iter()
            .map(|iv| iv.bias.clone())
            .collect();
        convert::vectors_as_rows(py, &v, self.inner.state_dim())
    }
    /// The noise covariances Q_i, `(N, 2k, 2k)`.
    #[getter]
    fn noise_covariances<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let m: Vec<DMatrix<f64>> = self
            .inner
            .intervals()
            .iter()
            .map(|iv| iv.noise.clone())
            .collect();
        convert::matrices_out(py, &m, false)
    }
    /// The prior mean, `(N + 1, 2k)`: row i is [p_i; ṗ_i].
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::columns_as_rows(py, &self.inner.mean())
    }
    /// The prior mean positions, `(N + 1, k)`.
    #[getter]
    fn mean_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::columns_as_rows(py, &self.inner.mean_positions())
    }
    /// The marginal covariance of every state, `(N + 1, 2k, 2k)`.
    fn marginal_covariances<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let p = py.detach(|| self.inner.marginal_covariances());
        convert::matrices_out(py, &p, false)
    }
    /// The precision K⁻¹ of the whole trajectory, dense, `(2k(N + 1), 2k(N + 1))`, states in
    /// order.
    fn precision<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p = py.detach(|| self.inner.precision().to_dense());
        convert::matrix_out(py, &p)
    }
    /// `count` trajectories drawn from the prior, `(count, N + 1, 2k)`; the same `seed` draws the
    /// same trajectories as `clamp prior --samples COUNT --seed SEED`.
    #[pyo3(signature = (count = 1, *, seed = 1))]
    fn sample<'py>(&self, py: Python<'py>, count: usize, seed: u64) -> Bound<'py, PyArray3<f64>> {
        if count == 0 {
            // No matrices to take the shape from: (0, N + 1, 2k), not (0, 0, 0).
            let shape = [0, self.inner.num_states(), self.inner.state_dim()];
            return PyArray3::zeros(py, shape, false);
        }
        let samples = py.detach(|| draw(&self.inner, count, seed));
        convert::matrices_out(py, &samples, true)
    }
    /// log N(X; μ, K) of a workspace trajectory `states` `(N + 1, 2k)` (natural log).
    fn log_likelihood(&self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x = self.states_matrix("states", states)?;
        py.detach(|| self.inner.log_likelihood(&x)).or_raise()
    }
    /// The log-likelihood of the motion alone (without the first state's term): the success
    /// score `clamp check --skill` gives a reproduction.
    fn transition_log_likelihood(
        &self,
        py: Python<'_>,
        states: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let x = self.states_matrix("states", states)?;
        py.detach(|| self.inner.transition_log_likelihood(&x))
            .or_raise()
    }
    /// What `clamp prior --json` prints: coupling, demonstrations, support_states, intervals,
    /// dims, delta_t, duration, lambda, demo_scores, warnings.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::to_python(py, &self.inner.summary())
    }
    /// Draws the prior (the paper's Figure 4) to `path`, .png or .svg, as `clamp prior --plot`,
    /// with `samples` trajectories drawn with `seed`.
    /// The skill with `demos` added, as `clamp learn --update` (Bayesian linear regression on
    /// the statistics the skill keeps; equal to learning from all demonstrations at once).
    /// `demos`: paths, a list of Demonstration or an `(M, T, k)` array with `dt`, prepared onto
    /// the skill's support states as its own demonstrations were; or a TrainingSet already on
    /// them. `weights` `(M, N)` weighs new demonstration m in interval i (default: all 1).
    #[pyo3(signature = (demos, *, dt = None, time_column = LoadSettings::default().time_column, pos_columns = None, vel_columns = None, weights = None, leave_one_out = UpdateSettings::default().leave_one_out))]
    #[allow(clippy::too_many_arguments)]
    fn update(
        &self,
        demos: &Bound<'_, PyAny>,
        dt: Option<f64>,
        time_column: String,
        pos_columns: Option<Vec<String>>,
        vel_columns: Option<Vec<String>>,
        weights: Option<&Bound<'_, PyAny>>,
        leave_one_out: bool,
    ) -> PyResult<PySkill> {
        let py = demos.py();
        let new = match demos.cast::<PyTrainingSet>() {
            Ok(set) => set.get().inner.clone(),
            Err(_) => {
                let clock = self.inner.update_clock().or_raise()?.clone();
                let input = DemoInput {
                    align: clock.alignment.name(),
                    reference: None,
                    states: None,
                    dt,
                    time_column,
                    pos_columns,
                    vel_columns,
                };
                let recorded = input.demonstrations(demos)?;
                py.detach(|| {
                    demonstration::prepare_onto(
                        &clock,
                        &recorded,
                        PrepareSettings::default().max_dtw_cells,
                    )
                })
                .or_raise()?
            }
        };
        let weights = match weights {
            None => None,
            Some(w) => Some(
                convert::rows_as_columns(
                    "weights",
                    w,
                    Some((self.inner.num_intervals(), "one weight per interval")),
                    1,
                )?
                .transpose(),
            ),
        };
        let settings = UpdateSettings { leave_one_out };
        let skill = py
            .detach(|| skill::update(&self.inner, &new, weights.as_ref(), &settings))
            .or_raise()?;
        Ok(PySkill {
            inner: Arc::new(skill),
        })
    }

    #[pyo3(signature = (path, *, samples = 0, seed = 1, width = 1800, height = None))]
    fn plot(
        &self,
        py: Python<'_>,
        path: PathBuf,
        samples: usize,
        seed: u64,
        width: u32,
        height: Option<u32>,
    ) -> PyResult<()> {
        if width < 400 || height.is_some_and(|h| h < 200) {
            return Err(invalid(
                "width must be at least 400 and height at least 200 pixels",
            ));
        }
        let skill = &self.inner;
        py.detach(|| {
            let drawn = draw(skill, samples, seed);
            let height = height.unwrap_or(figure_size(skill.dims()).1);
            plot_prior(skill, &drawn, &path, (width, height))
        })
        .or_raise()
    }
    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Skill({} coupling, {} demonstrations, {} support states, {} dimensions, dt {} s, lambda {:e})",
            s.coupling().name(),
            s.num_demos(),
            s.num_states(),
            s.dims(),
            s.delta_t(),
            s.lambda()
        )
    }
}

fn draw(skill: &Skill, count: usize, seed: u64) -> Vec<DMatrix<f64>> {
    let mut normal = StandardNormal::new(seed);
    (0..count)
        .map(|_| skill.sample(&mut || normal.draw()))
        .collect()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDemonstration>()?;
    m.add_class::<PyTrainingSet>()?;
    m.add_class::<PySkill>()?;
    m.add_function(wrap_pyfunction!(demonstrations, m)?)?;
    m.add_function(wrap_pyfunction!(load_demonstrations, m)?)?;
    m.add_function(wrap_pyfunction!(prepare, m)?)?;
    m.add_function(wrap_pyfunction!(learn, m)?)?;
    Ok(())
}
