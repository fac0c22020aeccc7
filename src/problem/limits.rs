//! The robot's joint and velocity limits in a problem: GPMP2's `JointLimitFactorVector` and
//! `VelocityLimitFactorVector` on every support state, the refusal of a start or goal outside
//! the limits, and what a solved trajectory does with them (its worst excess, and the shortest
//! duration that keeps its velocities within the limits).
//!
//! The limit factors are hinges: zero while a joint stays `margin` inside its range, growing
//! linearly past that, weighed by 1/σ². They are soft, like every factor, so a solution can still
//! leave a limit where other factors pull harder; [`violations`] finds that, and `plan` and
//! `reproduce` then exit with status 3, as `clamp check` does, instead of reporting success.

use super::{Factor, JointLimitFactorVector, Problem, ProblemError, VelocityLimitFactorVector};
use crate::robot::RobotModel;
use nalgebra::DVector;

/// Which limits enter a problem, and how hard they push.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitSettings {
    /// Add a JointLimitFactorVector on every support state (when the robot has finite position
    /// limits).
    pub position: bool,
    /// Add a VelocityLimitFactorVector on every support state (when the robot has finite
    /// velocity limits).
    pub velocity: bool,
    /// The hinge starts this far inside each position limit (rad, or m for prismatic joints).
    pub position_margin: f64,
    /// The hinge starts this far inside each velocity limit (rad/s or m/s).
    pub velocity_margin: f64,
    /// σ of both factors (GPMP2's default `pos_limit_model` and `vel_limit_model`: 1e-3).
    pub sigma: f64,
}

impl Default for LimitSettings {
    fn default() -> Self {
        Self {
            position: true,
            velocity: true,
            position_margin: 0.01,
            velocity_margin: 0.01,
            sigma: 1e-3,
        }
    }
}

impl LimitSettings {
    /// Position and velocity factors switched on or off together, as `--joint-limits on|off`
    /// does, with these margins and the default σ.
    pub fn switched(on: bool, position_margin: f64, velocity_margin: f64) -> Self {
        Self {
            position: on,
            velocity: on,
            position_margin,
            velocity_margin,
            ..Self::default()
        }
    }

    /// No limit factors at all (the robot's limits are still checked afterwards).
    pub fn off() -> Self {
        Self {
            position: false,
            velocity: false,
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<(), ProblemError> {
        for (field, v) in [
            ("limits.position_margin", self.position_margin),
            ("limits.velocity_margin", self.velocity_margin),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(ProblemError::InvalidSetting {
                    field,
                    value: v.to_string(),
                    reason: "must be finite and >= 0".into(),
                });
            }
        }
        if !(self.sigma > 0.0 && self.sigma.is_finite()) {
            return Err(ProblemError::InvalidSetting {
                field: "limits.sigma",
                value: self.sigma.to_string(),
                reason: "must be finite and > 0".into(),
            });
        }
        Ok(())
    }
}

/// Adds the limit factors `settings` asks for on support states `0..=last`. A robot without
/// finite limits (every built-in robot) gets none, so its problems are unchanged.
pub fn add_limit_factors(
    problem: &mut Problem,
    robot: &RobotModel,
    last: usize,
    settings: &LimitSettings,
) -> Result<(), ProblemError> {
    settings.validate()?;
    let mut l = robot.limits().clone();
    if robot.planar_base() {
        // GPMP2's JointLimitFactorPose2Vector limits the arm only: a mobile base's x, y and θ
        // are a Pose2, not joints with a range (the check still reports limits it leaves).
        for j in 0..crate::robot::mobile::BASE_DOF {
            l.lower[j] = f64::NEG_INFINITY;
            l.upper[j] = f64::INFINITY;
        }
    }
    let n = robot.dof();
    let position = settings.position && l.lower.iter().chain(&l.upper).any(|v| v.is_finite());
    let velocity = settings.velocity && l.velocity.iter().any(|v| v.is_finite());
    // A joint whose range is narrower than twice the margin would always be inside a hinge;
    // its margin shrinks to a quarter of its range.
    let thresholds = DVector::from_iterator(
        n,
        (0..n).map(|j| {
            settings
                .position_margin
                .min(0.25 * (l.upper[j] - l.lower[j]))
        }),
    );
    for state in 0..=last {
        if position {
            problem.add(Factor::JointLimitFactorVector(JointLimitFactorVector {
                state,
                lower: DVector::from_column_slice(&l.lower),
                upper: DVector::from_column_slice(&l.upper),
                threshold: thresholds.clone(),
                sigma: settings.sigma,
            }))?;
        }
        if velocity {
            problem.add(Factor::VelocityLimitFactorVector(
                VelocityLimitFactorVector {
                    state,
                    limit: DVector::from_column_slice(&l.velocity),
                    threshold: DVector::from_iterator(
                        n,
                        l.velocity
                            .iter()
                            .map(|v| settings.velocity_margin.min(0.25 * v)),
                    ),
                    sigma: settings.sigma,
                },
            ))?;
        }
    }
    Ok(())
}

/// Refuses a configuration the trajectory is pinned to (a start or a goal) outside the robot's
/// position limits, naming the joint, its value and the limit.
pub fn refuse_configuration_outside_limits(
    what: &'static str,
    robot: &RobotModel,
    q: &DVector<f64>,
) -> Result<(), ProblemError> {
    let l = robot.limits();
    for (j, joint) in robot.joints().iter().enumerate() {
        let Some(&v) = q.get(j) else { break };
        if v < l.lower[j] || v > l.upper[j] {
            return Err(super::pinned_value_error(
                what,
                q,
                format!(
                    "joint {j} ({}) is {v} there, outside its limits [{}, {}]",
                    joint.name, l.lower[j], l.upper[j]
                ),
            ));
        }
    }
    Ok(())
}

pub use crate::robot::limits::{shortest_duration, violations, LimitKind, LimitViolation};
