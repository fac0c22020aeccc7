//! Robots: `Robot` (a built-in name, a robot file or a URDF, with `clamp --robot`'s chain
//! options), `builtin_robots`, and the robot's kinematics: forward kinematics as `clamp fk`
//! reports it, link origins, body-sphere centres, the tool pose, Jacobians and the inverse
//! kinematics a start position goes through.

use crate::convert;
use crate::errors::{invalid, OrRaise};
use clamp::problem::init::{track_position, TrackingSettings};
use clamp::robot::builtin::BUILTIN_ROBOTS;
use clamp::robot::file::load_robot;
use clamp::robot::fk_report::{FkReport, ToolPose};
use clamp::robot::urdf::UrdfChainOptions;
use clamp::robot::RobotModel;
use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// A robot model: joints, limits, body spheres, collision shapes and kinematics.
#[pyclass(name = "Robot", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    pub inner: Arc<RobotModel>,
}

impl PyRobot {
    /// `q` as a configuration of this robot: n values, refused naming `name` and both shapes.
    fn joint_vector(&self, name: &str, q: &Bound<'_, PyAny>) -> PyResult<DVector<f64>> {
        let what = format!(
            "robot {} has {} joints",
            self.inner.name(),
            self.inner.dof()
        );
        convert::vector(name, q, Some((self.inner.dof(), &what)))
    }

    /// A limit argument of `with_limits` for this robot's n joints: one number repeated, or n,
    /// each > 0 (the CLI's --max-velocity/--max-acceleration rule and words).
    fn per_joint(&self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let n = self.inner.dof();
        let v = convert::vector(name, value, None)?;
        let values = match v.len() {
            1 => vec![v[0]; n],
            len if len == n => v.as_slice().to_vec(),
            len => {
                return Err(invalid(format!(
                    "{name} has {len} values; give one for every joint or {n}, one per joint \
                     (robot {} has {n} joints)",
                    self.inner.name()
                )))
            }
        };
        if let Some(bad) = values.iter().find(|x| **x <= 0.0) {
            return Err(invalid(format!(
                "{name}: {bad} is not a limit; every value must be > 0"
            )));
        }
        Ok(values)
    }

    /// A position limit as an array, or None when no joint has one.
    fn limit_out<'py>(py: Python<'py>, values: &[f64]) -> Option<Bound<'py, PyArray1<f64>>> {
        values
            .iter()
            .any(|v| v.is_finite())
            .then(|| PyArray1::from_slice(py, values))
    }
}

#[pymethods]
impl PyRobot {
    /// A built-in robot by name ("jaco2", "wam", ...; `builtin_robots()`), a robot file (.json) or a URDF
    /// (.urdf), as `--robot`. URDF only: `base_link`, `tip_link` (the end effector), `hold`
    /// ({joint: value} held off the chain) and `package` ({ROS package: folder} for
    /// `package://` meshes; ROS_PACKAGE_PATH and AMENT_PREFIX_PATH are read as by the CLI).
    #[new]
    #[pyo3(signature = (robot, *, base_link = None, tip_link = None, hold = None, package = None))]
    fn new(
        py: Python<'_>,
        robot: PathBuf,
        base_link: Option<String>,
        tip_link: Option<String>,
        hold: Option<BTreeMap<String, f64>>,
        package: Option<BTreeMap<String, PathBuf>>,
    ) -> PyResult<Self> {
        let name = robot
            .to_str()
            .ok_or_else(|| invalid(format!("robot {} is not valid UTF-8", robot.display())))?
            .to_string();
        let options = UrdfChainOptions {
            base_link,
            tip_link,
            hold: hold.unwrap_or_default().into_iter().collect(),
            packages: package.unwrap_or_default().into_iter().collect(),
            package_env: Some(clamp::robot::package::PackageEnv::from_process()),
        };
        let model = py.detach(|| load_robot(&name, &options)).or_raise()?;
        Ok(Self {
            inner: Arc::new(model),
        })
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }
    /// n, the number of planned joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// 2 for planar robots, 3 otherwise: the end-effector position's dimension.
    #[getter]
    fn workspace_dim(&self) -> usize {
        self.inner.workspace_dim()
    }
    /// What of the description the model leaves out or could not honour.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings().to_vec()
    }
    /// The planned joints' names, base to tip (n).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joints().iter().map(|j| j.name.clone()).collect()
    }
    /// Each joint's kind, "revolute" (q in rad) or "prismatic" (q in m), base to tip (n).
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        use clamp::robot::JointKind;
        self.inner
            .joints()
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            })
            .collect()
    }
    /// The name of the link frame each joint moves, base to tip (n).
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.inner.link_names()
    }
    /// Lowest position of each joint, `(n,)`, -inf for a joint without; None when no joint has
    /// a lower limit (the built-in arms).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        Self::limit_out(py, &self.inner.limits().lower)
    }
    /// Highest position of each joint, `(n,)`, inf for a joint without; None when no joint has
    /// an upper limit.
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        Self::limit_out(py, &self.inner.limits().upper)
    }
    /// Largest speed |q̇| of each joint, `(n,)`, inf for a joint without; None when no joint
    /// has a velocity limit.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        Self::limit_out(py, &self.inner.limits().velocity)
    }
    /// Largest |q̈| of each joint, `(n,)`, inf for a joint without; None when no joint has an
    /// acceleration limit (URDF has no field for it: give it with `with_limits`).
    #[getter]
    fn acceleration_limits<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        Self::limit_out(py, &self.inner.limits().acceleration)
    }

    /// The same robot with its velocity limits |q̇| (rad/s, m/s) and/or acceleration limits
    /// |q̈| (rad/s², m/s²) replaced, as `--max-velocity` and `--max-acceleration`: one number
    /// for every joint or one per joint, each > 0. The planners' velocity-limit factors,
    /// `Trajectory.retime` and `check` use them.
    #[pyo3(signature = (*, velocity = None, acceleration = None))]
    fn with_limits(
        &self,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut limits = self.inner.limits().clone();
        if let Some(v) = velocity {
            limits.velocity = self.per_joint("velocity", v)?;
        }
        if let Some(a) = acceleration {
            limits.acceleration = self.per_joint("acceleration", a)?;
        }
        let model = self.inner.as_ref().clone().with_limits(limits).or_raise()?;
        Ok(Self {
            inner: Arc::new(model),
        })
    }

    /// The joints of the description that are not planned: {joint: value held at}.
    #[getter]
    fn held_joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let held = PyDict::new(py);
        for h in self.inner.held_joints() {
            held.set_item(&h.name, h.value)?;
        }
        Ok(held)
    }
    /// S, the number of body spheres (the collision model of the obstacle factors).
    #[getter]
    fn num_spheres(&self) -> usize {
        self.inner.spheres().len()
    }
    /// Each body sphere's radius, metres, `(S,)`.
    #[getter]
    fn sphere_radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let radii: Vec<f64> = self.inner.spheres().iter().map(|s| s.radius).collect();
        PyArray1::from_vec(py, radii)
    }
    /// The index of the link frame each body sphere rides on, `(S,)` (into `link_names`).
    #[getter]
    fn sphere_links<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<usize>> {
        let links: Vec<usize> = self.inner.spheres().iter().map(|s| s.link).collect();
        PyArray1::from_vec(py, links)
    }

    /// The end-effector position p(q), `(k,)` (k = `workspace_dim`), metres.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.joint_vector("q", q)?;
        let (p, _) = self.inner.end_effector_position(q.as_slice()).or_raise()?;
        Ok(convert::vector_out(py, &p))
    }

    /// Everything `clamp fk --json` prints at configuration `q` (and joint velocities `vel`):
    /// a dict with the same keys and numbers (robot, dof, links, held_joints, spheres, tool,
    /// end_effector_position and, with `vel`, end_effector_velocity).
    #[pyo3(signature = (q, vel = None))]
    fn fk_report<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        vel: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = self.joint_vector("q", q)?;
        let vel = vel.map(|v| self.joint_vector("vel", v)).transpose()?;
        let report = FkReport::new(
            &self.inner,
            q.as_slice(),
            vel.as_ref().map(|v| v.as_slice()),
            ("q", "vel"),
        )
        .or_raise()?;
        convert::to_python(py, &report)
    }

    /// The world origin of every link frame at `q`, `(n, 3)`, base to tip.
    fn link_origins<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.joint_vector("q", q)?;
        let poses = self.inner.link_poses(q.as_slice()).or_raise()?;
        let origins: Vec<DVector<f64>> = poses
            .iter()
            .map(|t| DVector::from_column_slice(t.translation.vector.as_slice()))
            .collect();
        Ok(convert::vectors_as_rows(py, &origins, 3))
    }

    /// The world centre of every body sphere at `q`, `(S, 3)`, metres.
    fn sphere_centers<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.joint_vector("q", q)?;
        let centers = self.inner.sphere_centers(q.as_slice()).or_raise()?;
        let rows: Vec<DVector<f64>> = centers
            .iter()
            .map(|c| DVector::from_column_slice(c.as_slice()))
            .collect();
        Ok(convert::vectors_as_rows(py, &rows, 3))
    }

    /// The tool frame at `q`, as `clamp fk` reports it: {"link", "position" (3), "quaternion_xyzw"
    /// (4, scalar last), "rpy" (3, URDF roll, pitch, yaw)}.
    fn tool_pose<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = self.joint_vector("q", q)?;
        let tool = ToolPose::at(&self.inner, q.as_slice()).or_raise()?;
        convert::to_python(py, &tool)
    }

    /// J_p(q) = ∂p/∂q of the end-effector position, `(k, n)`: the analytic Jacobian the
    /// workspace factors use.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.joint_vector("q", q)?;
        let (_, jac) = self.inner.end_effector_position(q.as_slice()).or_raise()?;
        Ok(convert::matrix_out(py, &jac))
    }

    /// ∂c_s/∂q of every body sphere's centre, `(S, 3, n)`: the Jacobians the obstacle factors
    /// use.
    fn sphere_jacobians<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let q = self.joint_vector("q", q)?;
        let (_, jacobians): (_, Vec<DMatrix<f64>>) = self
            .inner
            .sphere_centers_with_jacobians(q.as_slice())
            .or_raise()?;
        if jacobians.is_empty() {
            return Ok(PyArray3::zeros(py, [0, 3, self.inner.dof()], false));
        }
        Ok(convert::matrices_out(py, &jacobians, false))
    }

    /// A configuration whose end effector reaches `position` `(k,)`, by the damped
    /// least-squares IK that turns `clamp reproduce --start-pos` into a start configuration:
    /// from `seed` (`--seed-conf`; default: zeros moved inside the joint limits), at most 20
    /// steps, each kept within the joint limits. It does not fail on an unreachable target:
    /// compare `fk(q)` with `position` to see how close it got.
    #[pyo3(signature = (position, seed = None))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let k = self.inner.workspace_dim();
        let what = format!("robot {} has a {k}-D workspace", self.inner.name());
        let target = convert::vector("position", position, Some((k, &what)))?;
        let mut q = match seed {
            Some(s) => self.joint_vector("seed", s)?,
            None => self.inner.default_seed(),
        };
        let robot = &self.inner;
        py.detach(|| {
            // As track_prior begins: the seed itself moved inside the limits.
            robot.clamp_into_limits(&mut q);
            track_position(robot, &mut q, &target, &TrackingSettings::default())
        })
        .or_raise()?;
        Ok(convert::vector_out(py, &q))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot({:?}, {} joints, {}-D workspace)",
            self.inner.name(),
            self.inner.dof(),
            self.inner.workspace_dim()
        )
    }
}

/// The built-in robots, {name: description}, in the order `clamp --help` lists them.
#[pyfunction]
fn builtin_robots(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let robots = PyDict::new(py);
    for (name, _, description) in BUILTIN_ROBOTS {
        robots.set_item(name, description)?;
    }
    Ok(robots)
}

/// `robot` as a model: a `Robot`, or anything `Robot(...)` takes (a name or a path).
pub fn robot_arg(robot: &Bound<'_, PyAny>) -> PyResult<Arc<RobotModel>> {
    if let Ok(r) = robot.cast::<PyRobot>() {
        return Ok(r.get().inner.clone());
    }
    let path: PathBuf = robot
        .extract()
        .map_err(|_| invalid("robot must be a Robot, a built-in name or a path"))?;
    Ok(PyRobot::new(robot.py(), path, None, None, None, None)?.inner)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_function(wrap_pyfunction!(builtin_robots, m)?)?;
    Ok(())
}
