//! Goals and holds on the tool frame (issue 19): a goal position or pose for the tool, and its
//! orientation held along the whole trajectory, for `clamp plan` and `clamp reproduce`.
//!
//! - A goal position is GPMP2's GoalFactorArm, which clamp writes as a
//!   [`GaussianPriorWorkspacePosition`] on the last state (the same error p(q) − p*).
//! - A goal pose is a [`GaussianPriorWorkspacePose`] on the last state.
//! - `--keep-orientation x|y|z` holds that axis of the tool frame to the world direction it has
//!   at the start: a [`WorkspaceAxisPrior`] on every state, which leaves the rotation about that
//!   axis free (a glass kept upright can still turn about the vertical). `all` holds the whole
//!   start orientation: a [`GaussianPriorWorkspaceOrientation`] on every state.
//!
//! σ of the hold is a tenth of the error at the tolerance (2 sin(α/2) for an axis, α for the
//! whole orientation), so the tolerance is ten standard deviations away: the hold is stiff
//! against the GP prior's pull yet still a smooth least-squares term for the optimiser.

use super::{
    Factor, GaussianPriorWorkspaceOrientation, GaussianPriorWorkspacePose,
    GaussianPriorWorkspacePosition, Problem, ProblemError, WorkspaceAxisPrior,
};
pub use crate::check::orientation::{
    KeepOrientation, OrientationHold, OrientationReport, DEFAULT_ORIENTATION_TOLERANCE_DEG,
};
use crate::robot::{lie, RobotError, RobotModel};
use nalgebra::{DVector, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

/// σ of a goal position (m) and of the translation of a goal pose, by default.
pub const DEFAULT_GOAL_POSITION_SIGMA: f64 = 1e-4;

/// σ of the rotation of a goal pose (rad), by default.
pub const DEFAULT_GOAL_ROTATION_SIGMA: f64 = 1e-3;

impl OrientationHold {
    /// Checks the tolerance; `field` names it in the error.
    pub fn validate(&self, field: &'static str) -> Result<(), ProblemError> {
        let t = self.tolerance_deg;
        if !(t > 0.0 && t < 180.0) {
            return Err(ProblemError::InvalidSetting {
                field,
                value: t.to_string(),
                reason: "the orientation tolerance must be in (0, 180) degrees".into(),
            });
        }
        Ok(())
    }

    /// Adds the hold's factor on every state of `problem`, keeping what the tool frame has at
    /// `start_conf`.
    pub fn add_factors(
        &self,
        problem: &mut Problem,
        robot: &RobotModel,
        start_conf: &DVector<f64>,
    ) -> Result<(), ProblemError> {
        let reference = tool_rotation(robot, start_conf)?;
        let sigma = self.sigma();
        for state in 0..problem.num_states() {
            let factor = match self.keep.tool_axis() {
                Some(a) => Factor::WorkspaceAxisPrior(WorkspaceAxisPrior {
                    state,
                    tool_axis: a,
                    world_axis: reference * a,
                    sigma,
                }),
                None => {
                    Factor::GaussianPriorWorkspaceOrientation(GaussianPriorWorkspaceOrientation {
                        state,
                        target: rotation_quaternion(&reference),
                        sigma,
                    })
                }
            };
            problem.add(factor)?;
        }
        Ok(())
    }
}

/// The tool frame's orientation at `q`; a planar robot has none to hold.
fn tool_rotation(robot: &RobotModel, q: &DVector<f64>) -> Result<Matrix3<f64>, ProblemError> {
    if robot.workspace_dim() != 3 {
        return Err(ProblemError::InvalidSetting {
            field: "orientation",
            value: robot.name().to_string(),
            reason: "a planar robot's tool has no orientation to hold or reach".into(),
        });
    }
    Ok(robot.tool_pose(q.as_slice()).map_err(robot_err)?.rotation)
}

fn robot_err(e: RobotError) -> ProblemError {
    ProblemError::InvalidSetting {
        field: "configuration",
        value: String::new(),
        reason: e.to_string(),
    }
}

fn rotation_quaternion(r: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r))
}

/// The tool's goal at the last state: where it is, and possibly how it is turned.
#[derive(Clone, Debug, PartialEq)]
pub enum ToolGoal {
    /// A position (k values, m): GPMP2's GoalFactorArm.
    Position(DVector<f64>),
    /// A pose of the tool frame in the world.
    Pose(Isometry3<f64>),
}

impl ToolGoal {
    /// A pose from `x,y,z,roll,pitch,yaw` (m, rad; URDF's R = Rz(yaw)·Ry(pitch)·Rx(roll), as
    /// `clamp fk` prints the tool frame).
    pub fn pose_from_xyz_rpy(values: &[f64]) -> Result<Self, String> {
        if values.len() != 6 || values.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "a goal pose is 6 finite values x,y,z,roll,pitch,yaw (m, rad), got {values:?}"
            ));
        }
        Ok(ToolGoal::Pose(Isometry3::from_parts(
            Translation3::new(values[0], values[1], values[2]),
            UnitQuaternion::from_euler_angles(values[3], values[4], values[5]),
        )))
    }

    /// The goal's position, k values.
    pub fn position(&self, k: usize) -> DVector<f64> {
        match self {
            ToolGoal::Position(p) => p.clone(),
            ToolGoal::Pose(t) => DVector::from_column_slice(&t.translation.vector.as_slice()[..k]),
        }
    }

    /// Its factor on `state` (σ `position_sigma` m, `rotation_sigma` rad).
    pub fn factor(&self, state: usize, position_sigma: f64, rotation_sigma: f64) -> Factor {
        match self {
            ToolGoal::Position(p) => {
                Factor::GaussianPriorWorkspacePosition(GaussianPriorWorkspacePosition {
                    state,
                    target: p.clone(),
                    sigma: position_sigma,
                })
            }
            ToolGoal::Pose(t) => Factor::GaussianPriorWorkspacePose(GaussianPriorWorkspacePose {
                state,
                target: *t,
                sigmas: [
                    rotation_sigma,
                    rotation_sigma,
                    rotation_sigma,
                    position_sigma,
                    position_sigma,
                    position_sigma,
                ],
            }),
        }
    }

    /// A configuration near `seed` that puts the tool on the goal, by damped least-squares IK
    /// within the joint limits (position and, for a pose, orientation): the goal of the
    /// straight-line initial trajectory. With `hold`, the IK also keeps what the hold keeps of the
    /// tool's orientation at `seed`, so that the line ends where the hold is met. Not reaching
    /// the goal is no error here; the optimiser and the report's goal errors decide.
    pub fn seed_configuration(
        &self,
        robot: &RobotModel,
        seed: &DVector<f64>,
        hold: Option<&OrientationHold>,
    ) -> Result<DVector<f64>, ProblemError> {
        let mut q = seed.clone();
        robot.clamp_into_limits(&mut q);
        let k = robot.workspace_dim();
        let target = self.position(k);
        if target.len() != k || target.iter().any(|v| !v.is_finite()) {
            return Err(ProblemError::InvalidSetting {
                field: "goal position",
                value: format!("{} values", target.len()),
                reason: format!(
                    "robot {} works in {k}-D: give {k} finite values",
                    robot.name()
                ),
            });
        }
        // The rotation the IK aims for: the goal pose's, else the start's when all of it is held;
        // or only the world direction of a held axis.
        let (mut target_r, mut axis) = (None, None);
        match (self, hold.map(|h| h.keep)) {
            (ToolGoal::Pose(t), _) => {
                tool_rotation(robot, seed)?;
                target_r = Some(t.rotation.to_rotation_matrix().into_inner());
            }
            (ToolGoal::Position(_), Some(KeepOrientation::All)) => {
                target_r = Some(tool_rotation(robot, seed)?);
            }
            (ToolGoal::Position(_), Some(keep)) => {
                let a = keep.tool_axis().unwrap_or_else(Vector3::z);
                axis = Some((a, tool_rotation(robot, seed)? * a));
            }
            (ToolGoal::Position(_), None) => {}
        }
        ik(robot, &mut q, Some(&target), target_r.as_ref(), axis, 300)?;
        Ok(q)
    }
}

/// Damped least-squares IK (λ = 0.05) from `q` into `q`, within the joint limits, towards any of:
/// the tool's position `target` (k values), its world rotation `target_r`, the world direction b
/// of its axis a (`axis` = (a, b)); at most `iterations` steps, stopping below 1e-10.
fn ik(
    robot: &RobotModel,
    q: &mut DVector<f64>,
    target: Option<&DVector<f64>>,
    target_r: Option<&Matrix3<f64>>,
    axis: Option<(Vector3<f64>, Vector3<f64>)>,
    iterations: usize,
) -> Result<(), ProblemError> {
    let n = robot.dof();
    let k = if target.is_some() {
        robot.workspace_dim()
    } else {
        0
    };
    let rows = k + if target_r.is_some() || axis.is_some() {
        3
    } else {
        0
    };
    let lambda2 = 0.05f64 * 0.05;
    let mut err = DVector::zeros(rows);
    let mut jac = nalgebra::DMatrix::zeros(rows, n);
    for _ in 0..iterations {
        let tool = robot.tool_pose(q.as_slice()).map_err(robot_err)?;
        if let Some(target) = target {
            for i in 0..k {
                err[i] = target[i] - tool.position[i];
            }
            jac.rows_mut(0, k).copy_from(&tool.linear.rows(0, k));
        }
        if let Some(r_star) = target_r {
            // The world rotation from the tool's to the target's, as a rotation vector; the
            // world angular Jacobian moves it to first order.
            let w = lie::log_so3(&(r_star * tool.rotation.transpose()));
            err.rows_mut(k, 3).copy_from(&w);
            jac.rows_mut(k, 3).copy_from(&tool.angular);
        }
        if let Some((a, b)) = axis {
            // b − R a, which a world rotation ω changes by −ω × (R a) = [R a]× ω.
            let ra = tool.rotation * a;
            err.rows_mut(k, 3).copy_from(&(b - ra));
            jac.rows_mut(k, 3)
                .copy_from(&(-ra.cross_matrix() * &tool.angular));
        }
        if err.norm() < 1e-10 {
            break;
        }
        let jjt = &jac * jac.transpose() + nalgebra::DMatrix::identity(rows, rows) * lambda2;
        let Some(step) = jjt.cholesky().map(|c| c.solve(&err)) else {
            break;
        };
        *q += jac.transpose() * step;
        robot.clamp_into_limits(q);
    }
    Ok(())
}

impl OrientationHold {
    /// Moves the inner configurations of `traj` onto this hold of the tool's orientation at the
    /// first (by IK on the orientation alone, a few steps each); the ends and the velocities stay
    /// as they are. A straight joint line whose middle tilts the tool would start the optimiser
    /// far from a held solution, where GPMP2's dogleg stalls.
    pub fn project_initial(
        &self,
        robot: &RobotModel,
        traj: &mut crate::trajectory::Trajectory,
    ) -> Result<(), ProblemError> {
        let reference = tool_rotation(robot, &traj.positions[0])?;
        let (target_r, axis) = match self.keep.tool_axis() {
            Some(a) => (None, Some((a, reference * a))),
            None => (Some(reference), None),
        };
        let last = traj.num_states() - 1;
        for i in 1..last {
            ik(
                robot,
                &mut traj.positions[i],
                None,
                target_r.as_ref(),
                axis,
                30,
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerances_outside_0_to_180_degrees_are_refused() {
        for t in [0.0, -1.0, 180.0, f64::NAN] {
            let hold = OrientationHold {
                keep: KeepOrientation::All,
                tolerance_deg: t,
            };
            assert!(hold.validate("--orientation-tolerance").is_err(), "{t}");
        }
    }

    #[test]
    fn goal_poses_need_six_finite_values() {
        assert!(ToolGoal::pose_from_xyz_rpy(&[0.0; 6]).is_ok());
        assert!(ToolGoal::pose_from_xyz_rpy(&[0.0; 5]).is_err());
        assert!(ToolGoal::pose_from_xyz_rpy(&[0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0]).is_err());
    }
}
