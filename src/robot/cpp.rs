//! The C++ twin of [`super::kinematics`] (`include/clamp/kinematics/RobotModel.h`) through the
//! cxx bridge: the same robot handed to C++, and its kinematics brought back, so tests hold the
//! two implementations to one contract and factor graphs can share the C++ model.

use super::{JointKind, RobotError, RobotModel};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix4, Vector3};

use crate::ffi::kinematics as ffi;

fn homogeneous(t: &Isometry3<f64>) -> [f64; 16] {
    let mut out = [0.0; 16];
    out.copy_from_slice(t.to_homogeneous().as_slice());
    out
}

/// A [`RobotModel`] living on the C++ side.
pub struct CppRobot {
    handle: cxx::UniquePtr<ffi::RobotHandle>,
    dof: usize,
    workspace_dim: usize,
}

fn cpp_err(e: cxx::Exception) -> RobotError {
    RobotError::Cpp(e.what().to_string())
}

impl CppRobot {
    /// The C++ model of `robot` (`include/clamp/kinematics/RobotModel.h`): the same base,
    /// joints, end effector and body spheres.
    pub fn new(robot: &RobotModel) -> Result<Self, RobotError> {
        let data = ffi::RobotData {
            base: homogeneous(robot.base()),
            joints: robot
                .joints()
                .iter()
                .map(|j| ffi::JointData {
                    prismatic: j.kind == JointKind::Prismatic,
                    origin: homogeneous(&j.origin),
                    axis: [j.axis.x, j.axis.y, j.axis.z],
                    offset: j.offset,
                    post: homogeneous(&j.post),
                })
                .collect(),
            spheres: robot
                .spheres()
                .iter()
                .map(|s| ffi::SphereData {
                    link: s.link,
                    center: [s.center.x, s.center.y, s.center.z],
                    radius: s.radius,
                })
                .collect(),
            ee_link: robot.end_effector().link,
            ee_point: [
                robot.end_effector().point.x,
                robot.end_effector().point.y,
                robot.end_effector().point.z,
            ],
            ee_orientation: {
                let r = robot.end_effector().orientation;
                [r.w, r.i, r.j, r.k]
            },
            workspace_dim: robot.workspace_dim(),
        };
        let handle = ffi::new_robot(&data).map_err(cpp_err)?;
        Ok(Self {
            handle,
            dof: robot.dof(),
            workspace_dim: robot.workspace_dim(),
        })
    }

    pub(crate) fn handle(&self) -> &ffi::RobotHandle {
        &self.handle
    }

    /// The pose of every link frame at `q` (4 × 4 homogeneous matrices), from the C++ model.
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Matrix4<f64>>, RobotError> {
        let flat = ffi::link_poses(self.handle(), q).map_err(cpp_err)?;
        Ok(flat.chunks(16).map(Matrix4::from_column_slice).collect())
    }

    /// Sphere centres and ∂c_s/∂q (3 × dof each).
    pub fn sphere_centers(
        &self,
        q: &[f64],
    ) -> Result<crate::robot::kinematics::SphereCentersWithJacobians, RobotError> {
        let out = ffi::sphere_centers(self.handle(), q).map_err(cpp_err)?;
        let centers = out
            .values
            .chunks(3)
            .map(Vector3::from_column_slice)
            .collect();
        let jacobians = out
            .jacobian_q
            .chunks(3 * self.dof)
            .map(|c| DMatrix::from_column_slice(3, self.dof, c))
            .collect();
        Ok((centers, jacobians))
    }

    /// p(q) and J_p.
    pub fn end_effector_position(
        &self,
        q: &[f64],
    ) -> Result<(DVector<f64>, DMatrix<f64>), RobotError> {
        let out = ffi::end_effector_position(self.handle(), q).map_err(cpp_err)?;
        let k = self.workspace_dim;
        Ok((
            DVector::from_vec(out.values),
            DMatrix::from_column_slice(k, self.dof, &out.jacobian_q),
        ))
    }

    /// C(θ), ∂C/∂q, ∂C/∂q̇.
    pub fn workspace_state(
        &self,
        q: &[f64],
        qd: &[f64],
    ) -> Result<super::kinematics::WorkspaceState, RobotError> {
        let out = ffi::workspace_state(self.handle(), q, qd).map_err(cpp_err)?;
        let rows = 2 * self.workspace_dim;
        Ok(super::kinematics::WorkspaceState {
            state: DVector::from_vec(out.values),
            d_q: DMatrix::from_column_slice(rows, self.dof, &out.jacobian_q),
            d_qd: DMatrix::from_column_slice(rows, self.dof, &out.jacobian_qd),
        })
    }
}

impl CppRobot {
    /// The tool frame's pose T(q) with its world Jacobians (the C++ RobotModel::toolPose), as
    /// [`RobotModel::tool_pose`] gives it.
    pub fn tool_pose(&self, q: &[f64]) -> Result<super::kinematics::ToolPose, RobotError> {
        let out = ffi::tool_pose(self.handle(), q).map_err(cpp_err)?;
        // values: R column-major (9), then p (3); jacobian_q: the 6 × n [Ω; J_p], column-major.
        let jac = DMatrix::from_column_slice(6, self.dof, &out.jacobian_q);
        Ok(super::kinematics::ToolPose {
            rotation: nalgebra::Matrix3::from_column_slice(&out.values[..9]),
            position: Vector3::from_column_slice(&out.values[9..12]),
            angular: jac.rows(0, 3).into_owned(),
            linear: jac.rows(3, 3).into_owned(),
        })
    }
}
