//! Robots: `Robot` (a built-in name, a robot file or a URDF, with `clamp --robot`'s chain
//! options) and its kinematics.

use crate::errors::{invalid, OrRaise};
use clamp::robot::file::load_robot;
use clamp::robot::urdf::UrdfChainOptions;
use clamp::robot::RobotModel;
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// A robot model: joints, limits, body spheres, collision shapes and kinematics.
#[pyclass(name = "Robot", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    pub inner: Arc<RobotModel>,
}

#[pymethods]
impl PyRobot {
    /// A built-in robot by name ("jaco2", "wam", "panda", ...), a robot file (.json) or a URDF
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
    fn __repr__(&self) -> String {
        format!(
            "Robot({:?}, {} joints, {}-D workspace)",
            self.inner.name(),
            self.inner.dof(),
            self.inner.workspace_dim()
        )
    }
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
    Ok(())
}
