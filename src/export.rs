//! From a solution to what a controller runs: optionally retimed within the robot's velocity and
//! acceleration limits ([`crate::trajectory::retime()`]), then sampled at the controller's rate
//! ([`Trajectory::sample`]), ready to be written in any [`crate::trajectory::TrajectoryFormat`]
//! ([`crate::trajectory::format`]). The CLI's `--rate`/`--retime`/`--export` flags and `clamp
//! export` are this one call ([`prepare`]).

use crate::robot::RobotModel;
use crate::trajectory::{retime, DenseTrajectory, RetimeError, RetimeSettings, Retiming};
use crate::trajectory::{Trajectory, TrajectoryError};

/// What [`prepare`] does with a solution.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExportSettings {
    /// Samples per second of the dense trajectory; `None` keeps the support states (with the GP
    /// mean's accelerations).
    pub rate: Option<f64>,
    /// Retime within the robot's limits first; `None` keeps the solution's timing.
    pub retime: Option<RetimeSettings>,
}

/// A solution made ready for a controller.
#[derive(Clone, Debug, PartialEq)]
pub struct Export {
    /// The support states after retiming (the solution itself without it).
    pub support: Trajectory,
    /// The trajectory at the asked rate (or on the support states).
    pub dense: DenseTrajectory,
    /// What retiming did, if it was asked for.
    pub retiming: Option<Retiming>,
}

/// Why a solution could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Retiming was refused (no limits, a bad scaling).
    #[error(transparent)]
    Retime(#[from] RetimeError),
    /// Sampling was refused (a bad rate, too many samples).
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    /// The trajectory does not fit the robot.
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
}

/// `traj` of `robot` retimed (if asked) within the robot's limits and sampled at the rate.
pub fn prepare(
    robot: &RobotModel,
    traj: &Trajectory,
    settings: &ExportSettings,
) -> Result<Export, ExportError> {
    robot.check_dof("trajectory", traj.positions[0].as_slice())?;
    let names = joint_names(robot);
    let retiming = match &settings.retime {
        Some(r) => {
            let l = robot.limits();
            Some(retime(traj, &l.velocity, &l.acceleration, &names, r)?)
        }
        None => None,
    };
    let support = retiming
        .as_ref()
        .map_or_else(|| traj.clone(), |r| r.trajectory.clone());
    let dense = match settings.rate {
        Some(rate) => support.sample(rate)?,
        None => {
            let times: Vec<f64> = (0..support.num_states()).map(|i| support.time(i)).collect();
            support.sample_at(&times)?
        }
    };
    Ok(Export {
        support,
        dense,
        retiming,
    })
}

/// The robot's joint names, in order: what the JSON and ROS forms name the columns.
pub fn joint_names(robot: &RobotModel) -> Vec<String> {
    robot.joints().iter().map(|j| j.name.clone()).collect()
}
