//! Solving: `Trajectory`, `reproduce` (`clamp reproduce`), `plan` (`clamp plan`), `batch`
//! (`clamp reproduce --batch`) and `Solve`, what one reproduction or plan returns. The keyword
//! arguments are the CLI's flags, with its defaults; a solution in collision, outside the limits
//! or not converged is returned with its `failure` named (the CLI's exit status 3 or 4), not
//! raised, so that the caller still has the trajectory.

use crate::convert::{self, shape_text};
use crate::errors::{invalid, OrRaise};
use crate::exporting::{self, PyDenseTrajectory, PyRetiming};
use crate::learning::PySkill;
use crate::obstacles::PyEnvironment;
use crate::robots::robot_arg;
use clamp::batch::{self as batches, BatchJob, BatchScenario};
use clamp::check::{check_trajectory, CheckReport, CheckSettings};
use clamp::environment::{Environment, GridSettings, ObstacleSource};
use clamp::plan::Planner;
use clamp::plot::{plot_reproduction, ArmMotion, ReproductionFigure};
use clamp::problem::limits::LimitSettings;
use clamp::problem::orientation::{
    KeepOrientation, OrientationHold, ToolGoal, DEFAULT_ORIENTATION_TOLERANCE_DEG,
};
use clamp::problem::planning::WorkspaceGoals;
use clamp::problem::planning::{diagonal_qc, Boundary, PlanningSettings, QcError};
use clamp::problem::reproduction::{Goal, ReproductionSettings, Scenario, Start, ViaPoint};
use clamp::problem::SelfCollisionSettings;
use clamp::progress::Silent;
use clamp::report::{Failure, Report};
use clamp::reproduce::{Initialization, Reproducer, RunOptions};
use clamp::robot::self_collision::SelfCollisionMode;
use clamp::robot::RobotModel;
use clamp::skill::Skill;
use clamp::solver::{Backend, Optimizer, SolverProfile, SolverSettings};
use clamp::trajectory::{RetimeSettings, Trajectory};
use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// Joint positions and velocities on N + 1 support states at t_i = i·Δt, as `clamp reproduce`
/// and `clamp plan` write them.
#[pyclass(name = "Trajectory", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyTrajectory {
    pub inner: Arc<Trajectory>,
}

#[pymethods]
impl PyTrajectory {
    /// A trajectory from `positions` and `velocities`, both `(N + 1, n)`, and the time `dt`
    /// between support states (seconds).
    #[new]
    #[pyo3(signature = (positions, velocities, dt))]
    fn new(positions: &Bound<'_, PyAny>, velocities: &Bound<'_, PyAny>, dt: f64) -> PyResult<Self> {
        let q = convert::rows_as_columns("positions", positions, None, 1)?;
        let (n, states) = q.shape();
        let what = format!("positions is {}", shape_text(&[states, n]));
        let qd = convert::rows_as_columns("velocities", velocities, Some((n, &what)), 1)?;
        if qd.ncols() != states {
            return Err(invalid(format!(
                "velocities has shape {}, expected {}: the shape of positions",
                shape_text(&[qd.ncols(), n]),
                shape_text(&[states, n])
            )));
        }
        let columns = |m: &DMatrix<f64>| -> Vec<DVector<f64>> {
            m.column_iter().map(|c| c.into_owned()).collect()
        };
        let traj = Trajectory::new(dt, columns(&q), columns(&qd)).or_raise()?;
        Ok(Self {
            inner: Arc::new(traj),
        })
    }

    /// Reads a trajectory CSV (t, q1..qn, qd1..qdn; other columns are ignored), as
    /// `clamp check` does.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let traj = py.detach(|| Trajectory::load_csv(&path)).or_raise()?;
        Ok(Self {
            inner: Arc::new(traj),
        })
    }

    /// Writes the CSV `clamp reproduce --out` writes: t, q1..qn, qd1..qdn and, with a `robot`,
    /// its end effector px, py[, pz].
    #[pyo3(signature = (path, robot = None))]
    fn save(
        &self,
        py: Python<'_>,
        path: PathBuf,
        robot: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let robot = robot.map(robot_arg).transpose()?;
        if let Some(robot) = &robot {
            fits_robot(&self.inner, robot)?;
        }
        let traj = self.inner.clone();
        py.detach(|| clamp::report::save_trajectory(&traj, robot.as_deref(), &path))
            .or_raise()?;
        Ok(())
    }

    /// The end effector's position at every support state, `(N + 1, k)`.
    fn end_effector<'py>(
        &self,
        py: Python<'py>,
        robot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let robot = robot_arg(robot)?;
        fits_robot(&self.inner, &robot)?;
        let traj = self.inner.clone();
        let ee = py.detach(|| end_effector(&robot, &traj)).or_raise()?;
        Ok(convert::vectors_as_rows(py, &ee, robot.workspace_dim()))
    }

    /// Positions q_i, `(N + 1, n)`.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::vectors_as_rows(py, &self.inner.positions, self.inner.dof())
    }
    /// Velocities q̇_i, `(N + 1, n)`.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::vectors_as_rows(py, &self.inner.velocities, self.inner.dof())
    }
    /// Support-state times t_i = i·Δt, seconds, `(N + 1,)`.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let times: Vec<f64> = (0..self.inner.num_states())
            .map(|i| self.inner.time(i))
            .collect();
        PyArray1::from_vec(py, times)
    }
    /// Δt, seconds between support states.
    #[getter]
    fn delta_t(&self) -> f64 {
        self.inner.delta_t
    }
    /// N + 1, the number of support states.
    #[getter]
    fn num_states(&self) -> usize {
        self.inner.num_states()
    }
    /// n, the number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// The duration N·Δt, seconds.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// The GP posterior mean at `rate` Hz, as `--rate`: a `DenseTrajectory` of samples at
    /// t = k / rate from 0 to the duration, and the last support state itself when the duration
    /// is not a whole number of steps; positions, velocities and accelerations (the cubic
    /// Hermite between support states, GPMP2's interpolateArmTraj).
    fn sample(&self, py: Python<'_>, rate: f64) -> PyResult<PyDenseTrajectory> {
        exporting::sample(py, &self.inner, rate)
    }

    /// The GP posterior mean at the given `times` (seconds, increasing, within [0, duration]),
    /// as a `DenseTrajectory`.
    fn sample_at(&self, py: Python<'_>, times: &Bound<'_, PyAny>) -> PyResult<PyDenseTrajectory> {
        exporting::sample_at(py, &self.inner, times)
    }

    /// The same path uniformly slowed (or, with `allow_speedup`, sped up) until every joint's
    /// |q̇| and |q̈| on the continuous GP mean are within `velocity_scaling` and
    /// `acceleration_scaling` (each in (0, 1]) of `robot`'s limits, as `--retime`: a
    /// `Retiming`, whose `trajectory` is the retimed one. The limits are the robot's (its file,
    /// its URDF, or `Robot.with_limits`).
    #[pyo3(signature = (robot, *, velocity_scaling = RetimeSettings::default().velocity_scaling, acceleration_scaling = RetimeSettings::default().acceleration_scaling, allow_speedup = RetimeSettings::default().allow_speedup))]
    fn retime(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        velocity_scaling: f64,
        acceleration_scaling: f64,
        allow_speedup: bool,
    ) -> PyResult<PyRetiming> {
        let settings = RetimeSettings {
            velocity_scaling,
            acceleration_scaling,
            allow_speedup,
        };
        exporting::retime_within(py, &self.inner, robot, settings)
    }

    /// Every joint's exact largest |q̇| and |q̈| along the continuous GP mean and when they
    /// occur: {"velocity", "velocity_time", "acceleration", "acceleration_time"}, each `(n,)`.
    fn peaks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        exporting::support_peaks(py, &self.inner)
    }

    fn __len__(&self) -> usize {
        self.inner.num_states()
    }
    fn __repr__(&self) -> String {
        format!(
            "Trajectory({} support states of {} joints, dt {} s)",
            self.inner.num_states(),
            self.inner.dof(),
            self.inner.delta_t
        )
    }
}

/// A trajectory of the robot's joint count, or an `InvalidInputError` saying both counts.
pub fn fits_robot(traj: &Trajectory, robot: &RobotModel) -> PyResult<()> {
    if traj.dof() != robot.dof() {
        return Err(invalid(format!(
            "the trajectory has {} joints, robot {} has {}",
            traj.dof(),
            robot.name(),
            robot.dof()
        )));
    }
    Ok(())
}

/// The end effector's position at every support state of `traj`.
fn end_effector(robot: &RobotModel, traj: &Trajectory) -> clamp::Result<Vec<DVector<f64>>> {
    traj.positions
        .iter()
        .map(|q| Ok(robot.end_effector_position(q.as_slice())?.0))
        .collect()
}

/// `trajectory` as the library's: a `Trajectory`, or the path of a trajectory CSV.
pub fn trajectory_arg(trajectory: &Bound<'_, PyAny>) -> PyResult<Arc<Trajectory>> {
    if let Ok(t) = trajectory.cast::<PyTrajectory>() {
        return Ok(t.get().inner.clone());
    }
    let path: PathBuf = trajectory
        .extract()
        .map_err(|_| invalid("trajectory must be a Trajectory or the path of a trajectory CSV"))?;
    Ok(PyTrajectory::load(trajectory.py(), path)?.inner)
}

/// `skill` as the library's: a `Skill`, or the path of a skill file.
pub fn skill_arg(skill: &Bound<'_, PyAny>) -> PyResult<Arc<Skill>> {
    if let Ok(s) = skill.cast::<PySkill>() {
        return Ok(s.get().inner.clone());
    }
    let path: PathBuf = skill
        .extract()
        .map_err(|_| invalid("skill must be a Skill or the path of a skill file"))?;
    let loaded = skill.py().detach(|| Skill::load(&path)).or_raise()?;
    Ok(Arc::new(loaded))
}

/// One reproduction or plan: its trajectory, where the optimiser started, the report `--report`
/// writes, the pre-execution check, and whether the result must not be run (`failure`).
#[pyclass(name = "Solve", module = "clamp", frozen)]
pub struct PySolve {
    trajectory: Arc<Trajectory>,
    initial: Arc<Trajectory>,
    report: Report,
    check: Option<CheckReport>,
    failure: Option<Failure>,
    /// The robot, for the end effector's path; computed when asked for, not with every solve.
    robot: Option<Arc<RobotModel>>,
}

#[pymethods]
impl PySolve {
    /// The optimiser's answer.
    #[getter]
    fn trajectory(&self) -> PyTrajectory {
        PyTrajectory {
            inner: self.trajectory.clone(),
        }
    }
    /// The trajectory the optimiser started from.
    #[getter]
    fn initial(&self) -> PyTrajectory {
        PyTrajectory {
            inner: self.initial.clone(),
        }
    }
    /// The report `--report` writes (and `--json` prints): the same keys and numbers.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::to_python(py, &self.report)
    }
    /// The pre-execution check (what `clamp check --json` prints and a batch's .check.json
    /// holds), or None when it was not asked for (`check=False`, or a plan without a robot).
    #[getter]
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.check
            .as_ref()
            .map(|c| convert::to_python(py, c))
            .transpose()
    }
    /// The end effector's position at every support state, `(N + 1, k)`; None without a robot.
    #[getter]
    fn end_effector<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let Some(robot) = &self.robot else {
            return Ok(None);
        };
        let ee = end_effector(robot, &self.trajectory).or_raise()?;
        Ok(Some(convert::vectors_as_rows(
            py,
            &ee,
            robot.workspace_dim(),
        )))
    }
    /// None when the result is safe to use; otherwise why not, in the order the CLI tests it:
    /// "in_collision" or "outside_limits" (its exit status 3), "not_converged" (status 4).
    #[getter]
    fn failure(&self) -> Option<&'static str> {
        self.failure.as_ref().map(|f| match f {
            Failure::InCollision { .. } => "in_collision",
            Failure::OutsideLimits { .. } => "outside_limits",
            Failure::OrientationOutsideTolerance { .. } => "orientation_outside_tolerance",
            Failure::NotConverged { .. } => "not_converged",
        })
    }
    /// The failure as the CLI words it, or None.
    #[getter]
    fn failure_message(&self) -> Option<String> {
        self.failure.as_ref().map(|f| f.to_string())
    }
    /// False when the optimiser stopped at its iteration limit.
    #[getter]
    fn converged(&self) -> bool {
        self.report.converged
    }
    /// Optimiser iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.report.iterations
    }
    /// The graph error at the initial trajectory.
    #[getter]
    fn initial_error(&self) -> f64 {
        self.report.initial_error
    }
    /// The graph error at the solution.
    #[getter]
    fn final_error(&self) -> f64 {
        self.report.final_error
    }
    fn __repr__(&self) -> String {
        format!(
            "Solve({} {} iterations, error {:.6e} -> {:.6e}, {})",
            self.report.iterations,
            self.report.optimizer,
            self.report.initial_error,
            self.report.final_error,
            self.failure().unwrap_or("ok")
        )
    }
}

// ---- names of the CLI's values ----

/// "gtsam" or "rust", as `--backend` (also `clamp.demo`'s).
pub fn backend(name: &str) -> PyResult<Backend> {
    [Backend::Gtsam, Backend::Rust]
        .into_iter()
        .find(|b| b.name() == name)
        .ok_or_else(|| invalid(format!("backend={name:?}: expected \"gtsam\" or \"rust\"")))
}

fn optimizer(name: &str) -> PyResult<Optimizer> {
    [
        Optimizer::LevenbergMarquardt,
        Optimizer::GaussNewton,
        Optimizer::Dogleg,
    ]
    .into_iter()
    .find(|o| o.name() == name)
    .ok_or_else(|| {
        invalid(format!(
            "optimizer={name:?}: expected \"lm\", \"gn\" or \"dogleg\""
        ))
    })
}

/// "corrected" or "clamp", as `--solver`.
pub fn profile(name: &str) -> PyResult<SolverProfile> {
    [SolverProfile::Corrected, SolverProfile::Clamp]
        .into_iter()
        .find(|p| p.name() == name)
        .ok_or_else(|| {
            invalid(format!(
                "solver={name:?}: expected \"corrected\" or \"clamp\""
            ))
        })
}

/// "auto", "on" or "off", as `--self-collision`.
pub fn self_collision_mode(name: &str) -> PyResult<SelfCollisionMode> {
    match name {
        "auto" => Ok(SelfCollisionMode::Auto),
        "on" => Ok(SelfCollisionMode::On),
        "off" => Ok(SelfCollisionMode::Off),
        other => Err(invalid(format!(
            "self_collision={other:?}: expected \"auto\", \"on\" or \"off\""
        ))),
    }
}

/// The `--self-collision` value of `mode`.
pub fn self_collision_name(mode: SelfCollisionMode) -> &'static str {
    match mode {
        SelfCollisionMode::Auto => "auto",
        SelfCollisionMode::On => "on",
        SelfCollisionMode::Off => "off",
    }
}

// ---- the flags' settings, as the CLI assembles them ----

fn self_collision_settings(
    mode: &str,
    epsilon: f64,
    cost_sigma: f64,
) -> PyResult<SelfCollisionSettings> {
    Ok(SelfCollisionSettings {
        mode: self_collision_mode(mode)?,
        epsilon,
        cost_sigma,
    })
}

/// The `--solver` profile with `--optimizer`, and `--max-iter` and `--lambda-initial` where
/// given.
fn reproduction_solver(
    solver: &str,
    optimizer_name: &str,
    max_iter: Option<u32>,
    lambda_initial: Option<f64>,
) -> PyResult<SolverSettings> {
    Ok(SolverSettings::profile_with(
        profile(solver)?,
        optimizer(optimizer_name)?,
        max_iter,
        lambda_initial,
    ))
}

/// The obstacles: `environment`, or the one of `scene`, `dataset` and `sdf` given (loaded as
/// `--scene`, `--dataset`, `--sdf` do, the automatic grid covering `robot`'s reach with
/// `grid_covers_reach`), or none.
#[allow(clippy::too_many_arguments)]
fn environment_arg(
    py: Python<'_>,
    environment: Option<&Bound<'_, PyEnvironment>>,
    scene: Option<PathBuf>,
    dataset: Option<String>,
    sdf: Option<PathBuf>,
    grid: GridSettings,
    robot: Option<&Arc<RobotModel>>,
) -> PyResult<Option<Arc<Environment>>> {
    let source = match (scene, dataset, sdf) {
        (None, None, None) => None,
        (Some(p), None, None) => Some(ObstacleSource::Scene(p)),
        (None, Some(d), None) => Some(ObstacleSource::Dataset(d)),
        (None, None, Some(p)) => Some(ObstacleSource::Sdf(p)),
        _ => return Err(invalid("give at most one of scene=, dataset= and sdf=")),
    };
    match (environment, source) {
        (Some(_), Some(_)) => Err(invalid(
            "give the obstacles as environment= or as scene=/dataset=/sdf=, not both",
        )),
        (Some(e), None) => Ok(Some(e.get().inner.clone())),
        (None, None) => Ok(None),
        (None, Some(source)) => {
            let robot = robot.cloned();
            let env = py
                .detach(|| Environment::load(&source, &grid, robot.as_deref(), &Silent))
                .or_raise()?;
            Ok(Some(Arc::new(env)))
        }
    }
}

fn vector_of(
    name: &str,
    value: Option<&Bound<'_, PyAny>>,
    len: usize,
    what: &str,
) -> PyResult<Option<DVector<f64>>> {
    value
        .map(|v| convert::vector(name, v, Some((len, what))))
        .transpose()
}

/// Start, goal and via-points as `--start-conf`/`--start-pos`, `--goal-conf`/`--goal-pos` and
/// `--via` give them.
#[allow(clippy::too_many_arguments)]
fn scenario_arg(
    robot: &RobotModel,
    start_conf: Option<&Bound<'_, PyAny>>,
    start_pos: Option<&Bound<'_, PyAny>>,
    goal_conf: Option<&Bound<'_, PyAny>>,
    goal_pos: Option<&Bound<'_, PyAny>>,
    via: Option<&Bound<'_, PyAny>>,
) -> PyResult<Scenario> {
    let (n, k) = (robot.dof(), robot.workspace_dim());
    let joints = format!("robot {} has {n} joints", robot.name());
    let workspace = format!(
        "robot {} moves its end effector in {k} dimensions",
        robot.name()
    );
    let start = match (
        vector_of("start_conf", start_conf, n, &joints)?,
        vector_of("start_pos", start_pos, k, &workspace)?,
    ) {
        (Some(q), None) => Start::Configuration(q),
        (None, Some(p)) => Start::Position(p),
        _ => return Err(invalid("give the start as start_conf= or start_pos=")),
    };
    let goal = match (
        vector_of("goal_conf", goal_conf, n, &joints)?,
        vector_of("goal_pos", goal_pos, k, &workspace)?,
    ) {
        (Some(q), None) => Some(Goal::Configuration(q)),
        (None, Some(p)) => Some(Goal::Position(p)),
        (None, None) => None,
        _ => return Err(invalid("give at most one of goal_conf= and goal_pos=")),
    };
    let mut points = Vec::new();
    if let Some(via) = via {
        let items: Vec<Bound<'_, PyAny>> = via
            .extract()
            .map_err(|_| invalid("via must be a list of (t, position) pairs"))?;
        for (i, item) in items.iter().enumerate() {
            let (time, position): (f64, Bound<'_, PyAny>) = item.extract().map_err(|_| {
                invalid(format!(
                    "via[{i}] is not a (t, position) pair: t in seconds, the position ({k},)"
                ))
            })?;
            points.push(ViaPoint {
                time,
                position: convert::vector(
                    &format!("via[{i}] position"),
                    &position,
                    Some((k, &workspace)),
                )?,
            });
        }
    }
    Ok(Scenario {
        start,
        goal,
        via: points,
    })
}

/// `--init` and `--seed-conf`: "track" (or None), seeded at `seed_conf` when given, or
/// ("straight", qa, qb), GPMP2's straight line from qa to qb.
fn initialization_arg(
    robot: &RobotModel,
    init: Option<&Bound<'_, PyAny>>,
    seed_conf: Option<&Bound<'_, PyAny>>,
) -> PyResult<Initialization> {
    let n = robot.dof();
    let joints = format!("robot {} has {n} joints", robot.name());
    let track = match init {
        None => true,
        Some(v) => match v.extract::<String>() {
            Ok(name) if name == "track" => true,
            Ok(name) => {
                return Err(invalid(format!(
                    "init={name:?}: expected \"track\" or (\"straight\", qa, qb)"
                )))
            }
            Err(_) => false,
        },
    };
    if track {
        return Ok(match vector_of("seed_conf", seed_conf, n, &joints)? {
            Some(seed) => Initialization::TrackFrom(seed),
            None => Initialization::Track,
        });
    }
    let refused = || invalid("init must be \"track\" or (\"straight\", qa, qb)");
    let (name, qa, qb): (String, Bound<'_, PyAny>, Bound<'_, PyAny>) =
        init.expect("not track").extract().map_err(|_| refused())?;
    if name != "straight" {
        return Err(refused());
    }
    Ok(Initialization::Straight {
        from: convert::vector("init qa", &qa, Some((n, &joints)))?,
        to: convert::vector("init qb", &qb, Some((n, &joints)))?,
    })
}

/// The pre-execution check of `traj` with the default settings, as a batch runs it.
fn default_check(
    robot: &RobotModel,
    traj: &Trajectory,
    environment: Option<&Environment>,
    orientation: Option<OrientationHold>,
) -> clamp::Result<CheckReport> {
    Ok(check_trajectory(
        robot,
        traj,
        environment.and_then(|e| e.scene.as_ref()),
        None,
        &CheckSettings {
            orientation,
            ..CheckSettings::default()
        },
    )?)
}

/// `keep_orientation=` ("x", "y", "z", "all" or None) with `orientation_tolerance=` (degrees),
/// as the CLI's --keep-orientation and --orientation-tolerance.
pub(crate) fn orientation_hold(
    keep: Option<&str>,
    tolerance_deg: f64,
) -> PyResult<Option<OrientationHold>> {
    if !(tolerance_deg > 0.0 && tolerance_deg < 180.0) {
        return Err(invalid(format!(
            "orientation_tolerance must be in (0, 180) degrees, got {tolerance_deg}"
        )));
    }
    keep.map(|k| {
        let keep = k
            .parse::<KeepOrientation>()
            .map_err(|e| invalid(format!("keep_orientation: {e}")))?;
        Ok(OrientationHold {
            keep,
            tolerance_deg,
        })
    })
    .transpose()
}

/// Reproduces a learned skill (a `Skill` or a skill file) with a robot in a new situation, as
/// `clamp reproduce`. The start
/// is `start_conf` `(n,)` or `start_pos` `(k,)` (IK seeded at `seed_conf`); optionally a goal
/// (`goal_conf` or `goal_pos`) and via-points `[(t, position), ...]`. Obstacles are
/// `environment` or one of `scene`, `dataset`, `sdf`. `init` is "track" (None) or
/// ("straight", qa, qb). With `check`, the result carries the pre-execution check (default
/// settings, the skill's success score). `plot=PATH` draws the figure `--plot` draws.
#[pyfunction]
#[pyo3(signature = (skill, robot, environment = None, *, start_conf = None, start_pos = None, seed_conf = None, goal_pos = None, goal_conf = None, via = None, init = None, keep_orientation = None, orientation_tolerance = DEFAULT_ORIENTATION_TOLERANCE_DEG, epsilon = ReproductionSettings::default().epsilon, cost_sigma = ReproductionSettings::default().cost_sigma, obs_check_inter = ReproductionSettings::default().obs_check_inter, self_collision = self_collision_name(SelfCollisionSettings::default().mode), self_epsilon = SelfCollisionSettings::default().epsilon, self_cost_sigma = SelfCollisionSettings::default().cost_sigma, joint_limits = LimitSettings::default().position, limit_margin = LimitSettings::default().position_margin, velocity_limit_margin = LimitSettings::default().velocity_margin, qc = ReproductionSettings::default().qc, fix_sigma = ReproductionSettings::default().fix_sigma, solver = SolverProfile::default().name(), optimizer = SolverSettings::profile(SolverProfile::default()).optimizer.name(), max_iter = None, lambda_initial = None, backend = Backend::default().name(), cross_check = false, check = true, scene = None, dataset = None, sdf = None, grid_margin = GridSettings::default().margin, grid_covers_reach = GridSettings::default().covers_reach, plot = None))]
#[allow(clippy::too_many_arguments)]
fn reproduce(
    py: Python<'_>,
    skill: &Bound<'_, PyAny>,
    robot: &Bound<'_, PyAny>,
    environment: Option<&Bound<'_, PyEnvironment>>,
    start_conf: Option<&Bound<'_, PyAny>>,
    start_pos: Option<&Bound<'_, PyAny>>,
    seed_conf: Option<&Bound<'_, PyAny>>,
    goal_pos: Option<&Bound<'_, PyAny>>,
    goal_conf: Option<&Bound<'_, PyAny>>,
    via: Option<&Bound<'_, PyAny>>,
    init: Option<&Bound<'_, PyAny>>,
    keep_orientation: Option<&str>,
    orientation_tolerance: f64,
    epsilon: f64,
    cost_sigma: f64,
    obs_check_inter: usize,
    self_collision: &str,
    self_epsilon: f64,
    self_cost_sigma: f64,
    joint_limits: bool,
    limit_margin: f64,
    velocity_limit_margin: f64,
    qc: f64,
    fix_sigma: f64,
    solver: &str,
    optimizer: &str,
    max_iter: Option<u32>,
    lambda_initial: Option<f64>,
    backend: &str,
    cross_check: bool,
    check: bool,
    scene: Option<PathBuf>,
    dataset: Option<String>,
    sdf: Option<PathBuf>,
    grid_margin: f64,
    grid_covers_reach: bool,
    plot: Option<PathBuf>,
) -> PyResult<PySolve> {
    let skill = skill_arg(skill)?;
    let robot = robot_arg(robot)?;
    let settings = ReproductionSettings {
        qc,
        fix_sigma,
        epsilon,
        cost_sigma,
        obs_check_inter,
        self_collision: self_collision_settings(self_collision, self_epsilon, self_cost_sigma)?,
        limits: LimitSettings::switched(joint_limits, limit_margin, velocity_limit_margin),
        keep_orientation: orientation_hold(keep_orientation, orientation_tolerance)?,
    };
    let solver = reproduction_solver(solver, optimizer, max_iter, lambda_initial)?;
    let backend = self::backend(backend)?;
    // Before any work, as the CLI: a figure format that can be written.
    if let Some(path) = &plot {
        clamp::plot::Format::of(path).or_raise()?;
    }
    let scenario = scenario_arg(&robot, start_conf, start_pos, goal_conf, goal_pos, via)?;
    let initialization = initialization_arg(&robot, init, seed_conf)?;
    let grid = GridSettings {
        margin: grid_margin,
        covers_reach: grid_covers_reach,
    };
    let environment = environment_arg(py, environment, scene, dataset, sdf, grid, Some(&robot))?;
    let options = RunOptions {
        backend,
        initialization,
        cross_check,
        check: check.then(|| CheckSettings {
            orientation: settings.keep_orientation,
            ..CheckSettings::default()
        }),
    };
    py.detach(|| -> clamp::Result<PySolve> {
        let reproducer = Reproducer {
            skill: &skill,
            robot: robot.clone(),
            environment: environment.as_deref(),
            settings,
            solver,
        };
        let r = reproducer.run(&scenario, &options)?;
        if let Some(path) = &plot {
            let ee = end_effector(&robot, &r.solution.trajectory)?;
            let k = robot.workspace_dim();
            let ee_path = DMatrix::from_fn(k, ee.len(), |row, col| ee[col][row]);
            let with_obstacles = r.problem.field().is_some();
            let figure = ReproductionFigure {
                skill: &skill,
                path: &ee_path,
                field: r.problem.field().map(|f| f.as_ref()),
                arm: Some(ArmMotion {
                    robot: &robot,
                    trajectory: &r.solution.trajectory,
                }),
                title: format!(
                    "skill reproduced by {} from a new start{}",
                    robot.name(),
                    if with_obstacles {
                        ", with obstacles"
                    } else {
                        ""
                    }
                ),
            };
            plot_reproduction(&figure, path)?;
        }
        let failure = r.report.failure("reproduce", &reproducer.solver);
        Ok(PySolve {
            trajectory: Arc::new(r.solution.trajectory),
            initial: Arc::new(r.initial),
            report: r.report,
            check: r.check,
            failure,
            robot: Some(robot.clone()),
        })
    })
    .or_raise()
}

/// `--qc` of `clamp plan`: one value for Qc = q·I, or one value per joint for a diagonal Qc.
fn qc_matrix(qc: &Bound<'_, PyAny>, dof: usize) -> PyResult<DMatrix<f64>> {
    let values = match qc.extract::<f64>() {
        Ok(q) => DVector::from_element(1, q),
        Err(_) => convert::vector("qc", qc, None)?,
    };
    diagonal_qc(values.as_slice(), dof).map_err(|e| match e {
        QcError::NotPositive => invalid(format!(
            "qc: every value must be > 0, got {:?}",
            values.as_slice()
        )),
        count => invalid(format!("qc has {count}")),
    })
}

/// Plans a joint-space trajectory from `start_conf` to `goal_conf`, as `clamp plan` (GPMP2's
/// BatchTrajOptimize, with GPMP2's TrajOptimizerSetting defaults). `robot` may be None for a
/// bare joint space (no obstacles then). `qc` is one value or one per joint. With `check` and a
/// robot, the result carries the pre-execution check against the environment's scene.
#[pyfunction]
#[pyo3(signature = (robot, start_conf, goal_conf = None, environment = None, *, goal_pos = None, goal_pose = None, keep_orientation = None, orientation_tolerance = DEFAULT_ORIENTATION_TOLERANCE_DEG, start_vel = None, goal_vel = None, epsilon = PlanningSettings::default().epsilon, cost_sigma = PlanningSettings::default().cost_sigma, obs_check_inter = PlanningSettings::default().obs_check_inter, self_collision = self_collision_name(SelfCollisionSettings::default().mode), self_epsilon = SelfCollisionSettings::default().epsilon, self_cost_sigma = SelfCollisionSettings::default().cost_sigma, joint_limits = LimitSettings::default().position, limit_margin = LimitSettings::default().position_margin, velocity_limit_margin = LimitSettings::default().velocity_margin, total_time = PlanningSettings::default().total_time, steps = PlanningSettings::default().total_step, qc = None, prior_sigma = PlanningSettings::default().conf_prior_sigma, optimizer = SolverSettings::gpmp2_planning().optimizer.name(), max_iter = SolverSettings::gpmp2_planning().max_iterations, rel_thresh = SolverSettings::gpmp2_planning().relative_error_tol, lambda_initial = SolverSettings::gpmp2_planning().lambda_initial, delta_initial = SolverSettings::gpmp2_planning().delta_initial, backend = Backend::default().name(), cross_check = false, check = true, scene = None, dataset = None, sdf = None, grid_margin = GridSettings::default().margin, grid_covers_reach = GridSettings::default().covers_reach, vehicle_dynamics = None))]
#[allow(clippy::too_many_arguments)]
fn plan(
    py: Python<'_>,
    robot: Option<&Bound<'_, PyAny>>,
    start_conf: &Bound<'_, PyAny>,
    goal_conf: Option<&Bound<'_, PyAny>>,
    environment: Option<&Bound<'_, PyEnvironment>>,
    goal_pos: Option<&Bound<'_, PyAny>>,
    goal_pose: Option<&Bound<'_, PyAny>>,
    keep_orientation: Option<&str>,
    orientation_tolerance: f64,
    start_vel: Option<&Bound<'_, PyAny>>,
    goal_vel: Option<&Bound<'_, PyAny>>,
    epsilon: f64,
    cost_sigma: f64,
    obs_check_inter: usize,
    self_collision: &str,
    self_epsilon: f64,
    self_cost_sigma: f64,
    joint_limits: bool,
    limit_margin: f64,
    velocity_limit_margin: f64,
    total_time: f64,
    steps: usize,
    qc: Option<&Bound<'_, PyAny>>,
    prior_sigma: f64,
    optimizer: &str,
    max_iter: u32,
    rel_thresh: f64,
    lambda_initial: f64,
    delta_initial: f64,
    backend: &str,
    cross_check: bool,
    check: bool,
    scene: Option<PathBuf>,
    dataset: Option<String>,
    sdf: Option<PathBuf>,
    grid_margin: f64,
    grid_covers_reach: bool,
    vehicle_dynamics: Option<f64>,
) -> PyResult<PySolve> {
    let robot = robot.map(robot_arg).transpose()?;
    let start = convert::vector(
        "start_conf",
        start_conf,
        robot
            .as_ref()
            .map(|r| {
                (
                    r.dof(),
                    format!("robot {} has {} joints", r.name(), r.dof()),
                )
            })
            .as_ref()
            .map(|(n, what)| (*n, what.as_str())),
    )?;
    let dof = start.len();
    let same = format!("start_conf has {dof} values");
    let goal_conf = goal_conf
        .map(|g| convert::vector("goal_conf", g, Some((dof, &same))))
        .transpose()?;
    if robot.is_none() && (goal_pos.is_some() || goal_pose.is_some() || keep_orientation.is_some())
    {
        return Err(invalid(
            "goal_pos=, goal_pose= and keep_orientation= are about the robot's tool: give a robot",
        ));
    }
    let tool_goal = match (goal_pos, goal_pose) {
        (Some(_), Some(_)) => return Err(invalid("give at most one of goal_pos= and goal_pose=")),
        (Some(p), None) => {
            let k = robot.as_ref().map_or(0, |r| r.workspace_dim());
            let what = format!("the robot works in {k}-D");
            Some(ToolGoal::Position(convert::vector(
                "goal_pos",
                p,
                Some((k, &what)),
            )?))
        }
        (None, Some(p)) => {
            let v = convert::vector("goal_pose", p, Some((6, "x, y, z, roll, pitch, yaw")))?;
            Some(
                ToolGoal::pose_from_xyz_rpy(v.as_slice())
                    .map_err(|e| invalid(format!("goal_pose: {e}")))?,
            )
        }
        (None, None) => None,
    };
    let hold = orientation_hold(keep_orientation, orientation_tolerance)?;
    if goal_conf.is_none() && tool_goal.is_none() {
        return Err(invalid("give goal_conf=, goal_pos= or goal_pose="));
    }
    let workspace = WorkspaceGoals {
        goal: tool_goal,
        free_goal_conf: goal_conf.is_none(),
        keep_orientation: hold,
        ..WorkspaceGoals::default()
    };
    let velocity = |name: &str, v: Option<&Bound<'_, PyAny>>| -> PyResult<DVector<f64>> {
        Ok(vector_of(name, v, dof, &same)?.unwrap_or_else(|| DVector::zeros(dof)))
    };
    let start = Boundary {
        conf: start,
        vel: velocity("start_vel", start_vel)?,
    };
    let goal_vel = velocity("goal_vel", goal_vel)?;
    let qc = match qc {
        Some(qc) => qc_matrix(qc, dof)?,
        // The CLI's default, --qc 1: Qc = I.
        None => DMatrix::identity(dof, dof),
    };
    let settings = PlanningSettings {
        total_step: steps,
        total_time,
        qc: Some(qc),
        conf_prior_sigma: prior_sigma,
        vel_prior_sigma: prior_sigma,
        epsilon,
        cost_sigma,
        obs_check_inter,
        self_collision: self_collision_settings(self_collision, self_epsilon, self_cost_sigma)?,
        limits: LimitSettings::switched(joint_limits, limit_margin, velocity_limit_margin),
        workspace,
        vehicle_dynamics,
    };
    let solver = SolverSettings {
        optimizer: self::optimizer(optimizer)?,
        max_iterations: max_iter,
        relative_error_tol: rel_thresh,
        lambda_initial,
        delta_initial,
        ..SolverSettings::gpmp2_planning()
    };
    let backend = self::backend(backend)?;
    let grid = GridSettings {
        margin: grid_margin,
        covers_reach: grid_covers_reach,
    };
    let environment = environment_arg(py, environment, scene, dataset, sdf, grid, robot.as_ref())?;
    py.detach(|| -> clamp::Result<PySolve> {
        let planner = Planner {
            robot: robot.clone(),
            environment: environment.as_deref(),
            settings,
            solver,
        };
        let goal = match goal_conf {
            Some(conf) => Boundary {
                conf,
                vel: goal_vel,
            },
            None => Boundary {
                vel: goal_vel,
                ..planner.seed_goal(&start)?
            },
        };
        let p = planner.run(&start, &goal, backend, cross_check)?;
        let failure = p.report.failure("plan", &planner.solver);
        let check = match &robot {
            Some(robot) if check => Some(default_check(
                robot,
                &p.solution.trajectory,
                environment.as_deref(),
                hold,
            )?),
            _ => None,
        };
        Ok(PySolve {
            trajectory: Arc::new(p.solution.trajectory),
            initial: Arc::new(p.initial),
            report: p.report,
            check,
            failure,
            robot,
        })
    })
    .or_raise()
}

/// Solves many scenarios of one skill and robot across all cores, as `clamp reproduce --batch
/// FILE --out-dir DIR`: each written as `out_dir/<name>.csv`, `.report.json` and `.check.json`,
/// plus `summary.json`, whose content is returned. `scenarios` is the scenarios file (paths in
/// it relative to it) or a list of scenario dicts in its format (paths relative to the current
/// folder). A scenario that cannot be solved is an outcome with an error, not an exception.
#[pyfunction]
#[pyo3(signature = (skill, robot, scenarios, out_dir, *, epsilon = ReproductionSettings::default().epsilon, cost_sigma = ReproductionSettings::default().cost_sigma, obs_check_inter = ReproductionSettings::default().obs_check_inter, self_collision = self_collision_name(SelfCollisionSettings::default().mode), self_epsilon = SelfCollisionSettings::default().epsilon, self_cost_sigma = SelfCollisionSettings::default().cost_sigma, joint_limits = LimitSettings::default().position, limit_margin = LimitSettings::default().position_margin, velocity_limit_margin = LimitSettings::default().velocity_margin, qc = ReproductionSettings::default().qc, fix_sigma = ReproductionSettings::default().fix_sigma, solver = SolverProfile::default().name(), optimizer = SolverSettings::profile(SolverProfile::default()).optimizer.name(), max_iter = None, lambda_initial = None, backend = Backend::default().name(), cross_check = false, grid_margin = GridSettings::default().margin, grid_covers_reach = GridSettings::default().covers_reach))]
#[allow(clippy::too_many_arguments)]
fn batch<'py>(
    py: Python<'py>,
    skill: &Bound<'py, PyAny>,
    robot: &Bound<'py, PyAny>,
    scenarios: &Bound<'py, PyAny>,
    out_dir: PathBuf,
    epsilon: f64,
    cost_sigma: f64,
    obs_check_inter: usize,
    self_collision: &str,
    self_epsilon: f64,
    self_cost_sigma: f64,
    joint_limits: bool,
    limit_margin: f64,
    velocity_limit_margin: f64,
    qc: f64,
    fix_sigma: f64,
    solver: &str,
    optimizer: &str,
    max_iter: Option<u32>,
    lambda_initial: Option<f64>,
    backend: &str,
    cross_check: bool,
    grid_margin: f64,
    grid_covers_reach: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = robot_arg(robot)?;
    let job = BatchJob {
        skill: skill_arg(skill)?.as_ref().clone(),
        robot: robot.clone(),
        settings: ReproductionSettings {
            qc,
            fix_sigma,
            epsilon,
            cost_sigma,
            obs_check_inter,
            self_collision: self_collision_settings(self_collision, self_epsilon, self_cost_sigma)?,
            limits: LimitSettings::switched(joint_limits, limit_margin, velocity_limit_margin),
            keep_orientation: None,
        },
        solver: reproduction_solver(solver, optimizer, max_iter, lambda_initial)?,
        backend: self::backend(backend)?,
        cross_check,
        grid: GridSettings {
            margin: grid_margin,
            covers_reach: grid_covers_reach,
        },
        export: None,
    };
    // A list is given to the library as the file's text, so that it is checked as a file is.
    let (file, listed): (PathBuf, Option<String>) = match scenarios.extract::<PathBuf>() {
        Ok(path) => (path, None),
        Err(_) => {
            let json = py.import("json")?;
            let wrapped = pyo3::types::PyDict::new(py);
            wrapped.set_item("scenarios", scenarios)?;
            let text: String = json
                .call_method1("dumps", (wrapped,))
                .map_err(|e| {
                    invalid(format!(
                        "scenarios must be a path or a list of scenario dicts: {e}"
                    ))
                })?
                .extract()?;
            (PathBuf::from("(scenarios given as a list)"), Some(text))
        }
    };
    let summary = py
        .detach(|| -> clamp::Result<batches::BatchSummary> {
            let parsed: Vec<BatchScenario> = match &listed {
                None => batches::read_scenarios(&job, &file)?,
                Some(text) => batches::parse_scenarios(
                    text,
                    &file,
                    robot.dof(),
                    robot.workspace_dim(),
                    robot.name(),
                )?,
            };
            let envs = batches::load_environments(&job, &parsed, &Silent)?;
            batches::run(&job, &parsed, &envs, &file, &out_dir, &Silent)
        })
        .or_raise()?;
    convert::to_python(py, &summary)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTrajectory>()?;
    m.add_class::<PySolve>()?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(batch, m)?)?;
    Ok(())
}
