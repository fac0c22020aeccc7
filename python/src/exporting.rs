//! From a solution to what a robot runs (`clamp export`, `--rate`, `--retime`, `--export`):
//! `DenseTrajectory` (the GP mean sampled at a controller's rate, with accelerations, and its
//! files: CSV, clamp's JSON, ROS `JointTrajectory` as YAML or JSON), `Retiming` (what
//! `Trajectory.retime` did), and the `Trajectory` methods that make them (`sample`, `sample_at`,
//! `retime`, `peaks`), defined here next to the classes they return.

use crate::convert::{self, shape_text};
use crate::errors::{invalid, OrRaise};
use crate::obstacles::PyScene;
use crate::robots::robot_arg;
use crate::solving::PyTrajectory;
use clamp::animation::{self, AnimationSettings, Motion};
use clamp::export::{joint_names, ExportError};
use clamp::robot::RobotModel;
use clamp::scene::datasets::Dataset;
use clamp::scene::scene::Scene;
use clamp::trajectory::format::{self, TrajectoryFormat};
use clamp::trajectory::{retime, DenseTrajectory, PeakRates, RetimeSettings, Retiming, Trajectory};
use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Joint positions, velocities and accelerations at increasing times, e.g. at a controller's
/// rate: what `Trajectory.sample` makes and `clamp export --export` writes.
#[pyclass(name = "DenseTrajectory", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyDenseTrajectory {
    pub inner: Arc<DenseTrajectory>,
    /// The joints' names, one per joint, or none (a CSV or a sampled trajectory carries none).
    pub joint_names: Vec<String>,
}

/// "csv", "json", "ros-yaml" or "ros-json", as `--export-format`.
fn format_arg(name: &str) -> PyResult<TrajectoryFormat> {
    TrajectoryFormat::from_name(name).ok_or_else(|| {
        invalid(format!(
            "format={name:?}: expected one of {}",
            TrajectoryFormat::NAMES
        ))
    })
}

/// `format_arg(name)`, or without a name the format `path`'s extension implies.
fn format_for(name: Option<&str>, path: &Path) -> PyResult<TrajectoryFormat> {
    match name {
        Some(name) => format_arg(name),
        None => TrajectoryFormat::of(path).or_raise(),
    }
}

/// The name of a format, as `format=` takes it.
fn format_name(format: TrajectoryFormat) -> &'static str {
    match format {
        TrajectoryFormat::Csv => "csv",
        TrajectoryFormat::Json => "json",
        TrajectoryFormat::RosYaml => "ros-yaml",
        TrajectoryFormat::RosJson => "ros-json",
    }
}

/// A (T, n) array as T vectors of n values.
fn rows(
    name: &str,
    value: &Bound<'_, PyAny>,
    n: Option<(usize, &str)>,
) -> PyResult<Vec<DVector<f64>>> {
    let m: DMatrix<f64> = convert::rows_as_columns(name, value, n, 1)?;
    Ok(m.column_iter().map(|c| c.into_owned()).collect())
}

/// Peaks as a dict of arrays: per joint the largest |q̇| and |q̈| and when they occur.
fn peaks_out<'py>(py: Python<'py>, peaks: &PeakRates) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let column = |pairs: &[(f64, f64)], i: usize| -> Vec<f64> {
        pairs
            .iter()
            .map(|p| if i == 0 { p.0 } else { p.1 })
            .collect()
    };
    out.set_item(
        "velocity",
        PyArray1::from_vec(py, column(&peaks.velocity, 0)),
    )?;
    out.set_item(
        "velocity_time",
        PyArray1::from_vec(py, column(&peaks.velocity, 1)),
    )?;
    out.set_item(
        "acceleration",
        PyArray1::from_vec(py, column(&peaks.acceleration, 0)),
    )?;
    out.set_item(
        "acceleration_time",
        PyArray1::from_vec(py, column(&peaks.acceleration, 1)),
    )?;
    Ok(out)
}

impl PyDenseTrajectory {
    fn wrap(inner: DenseTrajectory, joint_names: Vec<String>) -> Self {
        Self {
            inner: Arc::new(inner),
            joint_names,
        }
    }

    /// This trajectory of the robot's joint count, or an `InvalidInputError` saying both.
    fn fits(&self, robot: &RobotModel) -> PyResult<()> {
        if self.inner.dof() != robot.dof() {
            return Err(invalid(format!(
                "the trajectory has {} joints, robot {} has {}",
                self.inner.dof(),
                robot.name(),
                robot.dof()
            )));
        }
        Ok(())
    }

    /// The names the file gets: `given`, else this trajectory's own; a CSV names no joint, so
    /// it needs none.
    fn names_for(
        &self,
        given: Option<Vec<String>>,
        format: TrajectoryFormat,
    ) -> PyResult<Vec<String>> {
        let n = self.inner.dof();
        if let Some(names) = given {
            if names.len() != n || names.iter().any(String::is_empty) {
                return Err(invalid(format!(
                    "joint_names has {} name(s); the trajectory has {n} joints, give one \
                     non-empty name each",
                    names.len()
                )));
            }
            return Ok(names);
        }
        if self.joint_names.len() == n {
            return Ok(self.joint_names.clone());
        }
        if format == TrajectoryFormat::Csv {
            // Not written: the CSV's header is t, q1.., qd1.., qdd1...
            return Ok((1..=n).map(|j| format!("q{j}")).collect());
        }
        Err(invalid(format!(
            "the {} format names the joints and this trajectory has no joint names: give \
             joint_names= (e.g. robot.joint_names)",
            format_name(format)
        )))
    }
}

#[pymethods]
impl PyDenseTrajectory {
    /// A dense trajectory from `times` `(T,)` (seconds from 0, strictly increasing) and
    /// `positions`, `velocities`, `accelerations`, each `(T, n)`, T ≥ 2; `joint_names` (n) are
    /// what the JSON and ROS files name the columns.
    #[new]
    #[pyo3(signature = (times, positions, velocities, accelerations, *, joint_names = None))]
    fn new(
        times: &Bound<'_, PyAny>,
        positions: &Bound<'_, PyAny>,
        velocities: &Bound<'_, PyAny>,
        accelerations: &Bound<'_, PyAny>,
        joint_names: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let t = convert::vector("times", times, None)?;
        let q = rows("positions", positions, None)?;
        let n = q[0].len();
        let what = format!("positions is {}", shape_text(&[q.len(), n]));
        let qd = rows("velocities", velocities, Some((n, &what)))?;
        let qdd = rows("accelerations", accelerations, Some((n, &what)))?;
        for (name, got) in [("velocities", qd.len()), ("accelerations", qdd.len())] {
            if got != q.len() {
                return Err(invalid(format!(
                    "{name} has shape {}, expected {}: the shape of positions",
                    shape_text(&[got, n]),
                    shape_text(&[q.len(), n])
                )));
            }
        }
        if t.len() != q.len() {
            return Err(invalid(format!(
                "times has shape {}, expected ({},): one time per row of positions",
                shape_text(&[t.len()]),
                q.len()
            )));
        }
        let names = joint_names.unwrap_or_default();
        if !names.is_empty() && names.len() != n {
            return Err(invalid(format!(
                "joint_names has {} name(s) for {n} joints",
                names.len()
            )));
        }
        let dense = DenseTrajectory::new(t.as_slice().to_vec(), q, qd, qdd).or_raise()?;
        Ok(Self::wrap(dense, names))
    }

    /// Reads a dense trajectory file, as `clamp check` and `clamp export` do: the format from
    /// the name (.csv, .json, .yaml/.yml; a .json may be clamp's or a ROS message), with the
    /// joint names the file carries (none for CSV).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let loaded = py.detach(|| format::load(&path)).or_raise()?;
        Ok(Self::wrap(loaded.trajectory, loaded.joint_names))
    }

    /// Parses the text of a dense trajectory file in `format` ("csv", "json", "ros-yaml",
    /// "ros-json"): the inverse of `to_string`.
    #[staticmethod]
    fn from_string(text: &str, format: &str) -> PyResult<Self> {
        let format = format_arg(format)?;
        let loaded = format::parse(text, format)
            .map_err(|reason| clamp::trajectory::TrajectoryError::Read {
                path: format!("({} text)", format_name(format)),
                reason,
            })
            .or_raise()?;
        Ok(Self::wrap(loaded.trajectory, loaded.joint_names))
    }

    /// Writes the file `clamp export --export` writes: `format` ("csv", "json", "ros-yaml",
    /// "ros-json"; default from the file name: .csv, .json (clamp's), .yaml/.yml (ROS)), the
    /// joints named by `joint_names` or the trajectory's own (the JSON and ROS forms need them).
    #[pyo3(signature = (path, format = None, joint_names = None))]
    fn save(
        &self,
        py: Python<'_>,
        path: PathBuf,
        format: Option<&str>,
        joint_names: Option<Vec<String>>,
    ) -> PyResult<()> {
        let format = format_for(format, &path)?;
        let names = self.names_for(joint_names, format)?;
        let traj = self.inner.clone();
        py.detach(|| format::save(&traj, &names, format, &path))
            .or_raise()
    }

    /// The text `save` writes in `format` ("csv", "json", "ros-yaml", "ros-json").
    #[pyo3(signature = (format, joint_names = None))]
    fn to_string(&self, format: &str, joint_names: Option<Vec<String>>) -> PyResult<String> {
        let format = format_arg(format)?;
        let names = self.names_for(joint_names, format)?;
        format::to_string(&self.inner, &names, format).or_raise()
    }

    /// The same samples with the joints named `joint_names` (n names).
    fn with_joint_names(&self, joint_names: Vec<String>) -> PyResult<Self> {
        let names = self.names_for(Some(joint_names), TrajectoryFormat::Json)?;
        Ok(Self {
            inner: self.inner.clone(),
            joint_names: names,
        })
    }

    /// Every joint's largest |q̇| and |q̈| among the samples and when they occur: {"velocity",
    /// "velocity_time", "acceleration", "acceleration_time"}, each `(n,)`.
    fn peaks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        peaks_out(py, &self.inner.peaks())
    }

    /// Draws the robot moving through these samples (among `scene`'s obstacles: a `Scene` or
    /// a scene file; or `dataset`, a GPMP2 dataset by name) into `path`: an animated GIF
    /// (`.gif`) or an MP4 (`.mp4`, through `ffmpeg`), as `--animate`. Frames are sampled at
    /// `fps` of the motion's time, at most `max_frames` (the frame rate is lowered to fit).
    /// Returns what was written: {"path", "format", "frames", "fps", "fps_lowered_from",
    /// "duration", "width", "height", "robot_geometry", "warnings"}.
    #[pyo3(signature = (robot, path, *, scene = None, dataset = None, title = None, fps = AnimationSettings::default().fps, width = AnimationSettings::default().width, height = AnimationSettings::default().height, max_frames = AnimationSettings::default().max_frames))]
    #[allow(clippy::too_many_arguments)]
    fn animate<'py>(
        &self,
        py: Python<'py>,
        robot: &Bound<'py, PyAny>,
        path: PathBuf,
        scene: Option<&Bound<'py, PyAny>>,
        dataset: Option<String>,
        title: Option<String>,
        fps: f64,
        width: u32,
        height: u32,
        max_frames: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let robot = robot_arg(robot)?;
        self.fits(&robot)?;
        let scene = drawn_scene(py, scene, dataset)?;
        let settings = AnimationSettings {
            fps,
            width,
            height,
            max_frames,
        };
        let traj = self.inner.clone();
        let title = title.unwrap_or_else(|| robot.name().to_string());
        let summary = py
            .detach(|| {
                let motion = Motion {
                    robot: &robot,
                    times: &traj.times,
                    positions: &traj.positions,
                    scene: scene.as_deref(),
                    title,
                };
                animation::animate(&motion, &settings, &path)
            })
            .or_raise()?;
        convert::to_python(py, &summary)
    }

    /// Writes a self-contained HTML page (`.html`) to orbit, zoom and scrub the robot moving
    /// through these samples among `scene`'s (or `dataset`'s) obstacles, as `--view`. Returns
    /// what was written: {"path", "frames", "duration", "bytes", "robot_geometry", "warnings"}.
    #[pyo3(signature = (robot, path, *, scene = None, dataset = None, title = None))]
    fn view<'py>(
        &self,
        py: Python<'py>,
        robot: &Bound<'py, PyAny>,
        path: PathBuf,
        scene: Option<&Bound<'py, PyAny>>,
        dataset: Option<String>,
        title: Option<String>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let robot = robot_arg(robot)?;
        self.fits(&robot)?;
        let scene = drawn_scene(py, scene, dataset)?;
        let traj = self.inner.clone();
        let title = title.unwrap_or_else(|| robot.name().to_string());
        let summary = py
            .detach(|| {
                let motion = Motion {
                    robot: &robot,
                    times: &traj.times,
                    positions: &traj.positions,
                    scene: scene.as_deref(),
                    title,
                };
                animation::write_viewer(&motion, &path)
            })
            .or_raise()?;
        convert::to_python(py, &summary)
    }

    /// Sample times t_k, seconds, `(T,)`.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.times)
    }
    /// Positions q(t_k), `(T, n)`.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::vectors_as_rows(py, &self.inner.positions, self.inner.dof())
    }
    /// Velocities q̇(t_k), `(T, n)`.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::vectors_as_rows(py, &self.inner.velocities, self.inner.dof())
    }
    /// Accelerations q̈(t_k), `(T, n)`.
    #[getter]
    fn accelerations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::vectors_as_rows(py, &self.inner.accelerations, self.inner.dof())
    }
    /// The sampling rate in Hz when every step (but a shorter last one) is the same; else None.
    #[getter]
    fn rate(&self) -> Option<f64> {
        self.inner.rate()
    }
    /// The last sample's time, seconds.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// n, the number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// The joints' names (n), or an empty list when the trajectory has none.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    fn __repr__(&self) -> String {
        let rate = self
            .inner
            .rate()
            .map_or_else(|| "non-uniform".to_string(), |r| format!("{r} Hz"));
        format!(
            "DenseTrajectory({} samples of {} joints over {} s, {rate})",
            self.inner.len(),
            self.inner.dof(),
            self.inner.duration()
        )
    }
}

/// What `Trajectory.retime` did: the retimed trajectory and the factor, durations and limit
/// that `clamp export --retime` prints.
#[pyclass(name = "Retiming", module = "clamp", frozen)]
pub struct PyRetiming {
    inner: Retiming,
}

#[pymethods]
impl PyRetiming {
    /// The retimed support states: the same positions, Δt·factor apart, velocities / factor.
    #[getter]
    fn trajectory(&self) -> PyTrajectory {
        PyTrajectory {
            inner: Arc::new(self.inner.trajectory.clone()),
        }
    }
    /// New duration / old duration: > 1 slows down, < 1 (only with allow_speedup) speeds up.
    #[getter]
    fn factor(&self) -> f64 {
        self.inner.factor
    }
    /// The original duration, seconds.
    #[getter]
    fn duration_before(&self) -> f64 {
        self.inner.duration_before
    }
    /// The new duration, seconds.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }
    /// The smallest factor that keeps every limit (the shortest uniform timing within them).
    #[getter]
    fn shortest_factor(&self) -> f64 {
        self.inner.shortest_factor
    }
    /// The limit that sets `shortest_factor`: {"joint" (index from 0), "name", "kind"
    /// ("velocity" or "acceleration"), "peak" (before retiming), "limit" (after the scaling),
    /// "time" (s into the original)}; None for a trajectory that does not move.
    #[getter]
    fn limiting<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.inner
            .limiting
            .as_ref()
            .map(|l| convert::to_python(py, l))
            .transpose()
    }
    fn __repr__(&self) -> String {
        let by = self
            .inner
            .limiting
            .as_ref()
            .map_or_else(String::new, |l| format!(", set by {} {}", l.name, l.kind));
        format!(
            "Retiming({} s -> {} s, factor {}{by})",
            self.inner.duration_before, self.inner.duration, self.inner.factor
        )
    }
}

/// The obstacles an animation or a viewer draws: `scene` (a `Scene` or a scene file) or
/// `dataset` (a GPMP2 dataset by name, as boxes), as `clamp export --scene/--dataset`.
fn drawn_scene(
    py: Python<'_>,
    scene: Option<&Bound<'_, PyAny>>,
    dataset: Option<String>,
) -> PyResult<Option<Arc<Scene>>> {
    match (scene, dataset) {
        (None, None) => Ok(None),
        (Some(_), Some(_)) => Err(invalid("give scene= or dataset=, not both")),
        (None, Some(name)) => {
            let scene = py
                .detach(|| -> clamp::Result<Scene> { Ok(Dataset::from_name(&name)?.map().scene()) })
                .or_raise()?;
            Ok(Some(Arc::new(scene)))
        }
        (Some(s), None) => {
            if let Ok(s) = s.cast::<PyScene>() {
                return Ok(Some(s.get().inner.clone()));
            }
            let path: PathBuf = s
                .extract()
                .map_err(|_| invalid("scene must be a Scene or the path of a scene file"))?;
            let scene = py.detach(|| Scene::load(&path)).or_raise()?;
            Ok(Some(Arc::new(scene)))
        }
    }
}

// The `Trajectory` methods of this file, called from its one `#[pymethods]` block in
// solving.rs (pyo3 takes one block per class).

/// `Trajectory.sample`.
pub fn sample(py: Python<'_>, traj: &Arc<Trajectory>, rate: f64) -> PyResult<PyDenseTrajectory> {
    let traj = traj.clone();
    let dense = py.detach(|| traj.sample(rate)).or_raise()?;
    Ok(PyDenseTrajectory::wrap(dense, Vec::new()))
}

/// `Trajectory.sample_at`.
pub fn sample_at(
    py: Python<'_>,
    traj: &Arc<Trajectory>,
    times: &Bound<'_, PyAny>,
) -> PyResult<PyDenseTrajectory> {
    let times = convert::vector("times", times, None)?;
    let traj = traj.clone();
    let dense = py.detach(|| traj.sample_at(times.as_slice())).or_raise()?;
    Ok(PyDenseTrajectory::wrap(dense, Vec::new()))
}

/// `Trajectory.retime`.
pub fn retime_within(
    py: Python<'_>,
    traj: &Arc<Trajectory>,
    robot: &Bound<'_, PyAny>,
    settings: RetimeSettings,
) -> PyResult<PyRetiming> {
    let robot = robot_arg(robot)?;
    crate::solving::fits_robot(traj, &robot)?;
    let traj = traj.clone();
    let retiming = py
        .detach(|| -> Result<Retiming, ExportError> {
            let limits = robot.limits();
            Ok(retime(
                &traj,
                &limits.velocity,
                &limits.acceleration,
                &joint_names(&robot),
                &settings,
            )?)
        })
        .or_raise()?;
    Ok(PyRetiming { inner: retiming })
}

/// `Trajectory.peaks`.
pub fn support_peaks<'py>(py: Python<'py>, traj: &Trajectory) -> PyResult<Bound<'py, PyDict>> {
    peaks_out(py, &clamp::trajectory::peak_rates(traj))
}

/// `trajectory` as a dense trajectory when it is one: a `DenseTrajectory`, or the path of an
/// exported file (.json, .yaml/.yml, or a .csv with qdd columns), as `clamp check` tells them
/// apart. `None` for anything else (a `Trajectory`, a solution's CSV).
pub fn dense_arg(trajectory: &Bound<'_, PyAny>) -> PyResult<Option<Arc<DenseTrajectory>>> {
    if let Ok(t) = trajectory.cast::<PyDenseTrajectory>() {
        return Ok(Some(t.get().inner.clone()));
    }
    let Ok(path) = trajectory.extract::<PathBuf>() else {
        return Ok(None);
    };
    if !format::is_dense_file(&path) {
        return Ok(None);
    }
    Ok(Some(PyDenseTrajectory::load(trajectory.py(), path)?.inner))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDenseTrajectory>()?;
    m.add_class::<PyRetiming>()?;
    Ok(())
}
