//! The orientation test of `clamp check` (and of the plan and reproduce reports): how far the
//! tool frame departs along a trajectory from what it keeps of its orientation at the first
//! state ([`KeepOrientation`]: one axis's world direction, or all of it), against a tolerance.
//! `crate::problem::orientation` holds the same hold with priors while planning.

use crate::robot::{lie, RobotError, RobotModel};
use nalgebra::{Matrix3, Vector3};

/// The orientation tolerance when none is given, degrees.
pub const DEFAULT_ORIENTATION_TOLERANCE_DEG: f64 = 5.0;

/// What of the tool frame's start orientation a trajectory keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeepOrientation {
    /// The world direction of one axis of the tool frame (0 = x, 1 = y, 2 = z); rotation about
    /// it is free.
    Axis(usize),
    /// The whole orientation.
    All,
}

impl KeepOrientation {
    /// "x", "y", "z" or "all".
    pub fn name(self) -> &'static str {
        match self {
            KeepOrientation::Axis(0) => "x",
            KeepOrientation::Axis(1) => "y",
            KeepOrientation::Axis(_) => "z",
            KeepOrientation::All => "all",
        }
    }

    /// The unit tool-frame axis an [`KeepOrientation::Axis`] holds.
    pub(crate) fn tool_axis(self) -> Option<Vector3<f64>> {
        match self {
            KeepOrientation::Axis(i) => Some(Vector3::ith(i.min(2), 1.0)),
            KeepOrientation::All => None,
        }
    }

    /// The angle (rad) by which the tool frame at rotation `r` departs from what this keeps of
    /// `reference`: between the held axis's two world directions, or the whole rotation's
    /// angle.
    pub fn error(self, reference: &Matrix3<f64>, r: &Matrix3<f64>) -> f64 {
        match self.tool_axis() {
            Some(a) => {
                let (u, v) = (reference * a, r * a);
                // atan2 of |u × v| and u · v: accurate at small angles, unlike acos.
                u.cross(&v).norm().atan2(u.dot(&v))
            }
            None => lie::angle_so3(&(reference.transpose() * r)),
        }
    }
}

impl std::str::FromStr for KeepOrientation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "x" => Ok(KeepOrientation::Axis(0)),
            "y" => Ok(KeepOrientation::Axis(1)),
            "z" => Ok(KeepOrientation::Axis(2)),
            "all" => Ok(KeepOrientation::All),
            other => Err(format!(
                "unknown orientation hold {other:?}: give x, y or z (an axis of the tool frame) \
                 or all"
            )),
        }
    }
}

/// An orientation held along a trajectory, within a tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientationHold {
    /// What is held.
    pub keep: KeepOrientation,
    /// The largest departure allowed, degrees (> 0, < 180).
    pub tolerance_deg: f64,
}

impl OrientationHold {
    /// σ of the hold's factors: a tenth of their error at the tolerance.
    pub fn sigma(&self) -> f64 {
        let alpha = self.tolerance_deg.to_radians();
        match self.keep {
            KeepOrientation::Axis(_) => 0.2 * (0.5 * alpha).sin(),
            KeepOrientation::All => 0.1 * alpha,
        }
    }
}

/// The tool's departure from what `hold` keeps of its orientation at the first state, along a
/// trajectory (`clamp check`, and the plan and reproduce reports).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OrientationReport {
    /// "x", "y", "z" (an axis of the tool frame) or "all".
    pub keep: &'static str,
    /// The tolerance, degrees.
    pub tolerance_deg: f64,
    /// The largest departure over the checked states, degrees.
    pub max_deg: f64,
    /// When it occurs, seconds.
    pub max_time: f64,
    /// The support state at or before it.
    pub max_state: usize,
    /// The departure at each support state, degrees.
    pub per_state_deg: Vec<f64>,
    /// States checked: the support states and the GP-interpolated ones between them.
    pub checked_states: usize,
    /// Checked states beyond the tolerance.
    pub exceeding_states: usize,
    /// Whether every checked state is within the tolerance.
    pub pass: bool,
}

impl OrientationReport {
    /// The report of `hold` over `states` (support states and interpolated ones, in time
    /// order, the first a support state).
    pub fn new(
        robot: &RobotModel,
        hold: &OrientationHold,
        states: &[crate::gp::DenseState],
    ) -> Result<Self, RobotError> {
        let mut per_state_deg = Vec::new();
        let (mut max_deg, mut max_time, mut max_state, mut exceeding) = (0.0f64, 0.0, 0, 0);
        let first = states.first();
        let Some(first) = first.filter(|_| robot.workspace_dim() == 3) else {
            return Err(RobotError::Invalid {
                robot: robot.name().to_string(),
                field: "orientation".into(),
                reason: "a planar robot's tool has no orientation to check (or no states)".into(),
            });
        };
        let reference = robot.tool_pose(first.position.as_slice())?.rotation;
        for s in states {
            let r = robot.tool_pose(s.position.as_slice())?.rotation;
            let deg = hold.keep.error(&reference, &r).to_degrees();
            if s.fraction == 0.0 {
                per_state_deg.push(deg);
            }
            if deg > hold.tolerance_deg {
                exceeding += 1;
            }
            if deg > max_deg {
                (max_deg, max_time, max_state) = (deg, s.time, s.interval);
            }
        }
        Ok(Self {
            keep: hold.keep.name(),
            tolerance_deg: hold.tolerance_deg,
            max_deg,
            max_time,
            max_state,
            per_state_deg,
            checked_states: states.len(),
            exceeding_states: exceeding,
            pass: exceeding == 0,
        })
    }

    /// Why it fails, if it does.
    pub fn reason(&self) -> Option<String> {
        (!self.pass).then(|| {
            format!(
                "orientation: the tool's {} departs {:.2} deg from its start at t = {:.3} s \
                 (support state {}), beyond the {} deg tolerance ({} of {} checked states)",
                self.what(),
                self.max_deg,
                self.max_time,
                self.max_state,
                self.tolerance_deg,
                self.exceeding_states,
                self.checked_states
            )
        })
    }

    /// "z axis" or "orientation".
    pub fn what(&self) -> String {
        match self.keep {
            "all" => "orientation".into(),
            axis => format!("{axis} axis"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn holds_parse_and_bad_names_say_what_is_allowed() {
        assert_eq!("z".parse(), Ok(KeepOrientation::Axis(2)));
        assert_eq!(" ALL".parse(), Ok(KeepOrientation::All));
        let err = "w".parse::<KeepOrientation>().unwrap_err();
        assert!(err.contains("give x, y or z"), "{err}");
    }

    #[test]
    fn the_error_of_an_axis_ignores_rotation_about_it() {
        let about_z = UnitQuaternion::from_euler_angles(0.0, 0.0, 1.0)
            .to_rotation_matrix()
            .into_inner();
        let tilt = UnitQuaternion::from_euler_angles(0.1, 0.0, 0.0)
            .to_rotation_matrix()
            .into_inner();
        let i = Matrix3::identity();
        assert!(KeepOrientation::Axis(2).error(&i, &about_z) < 1e-15);
        assert!((KeepOrientation::All.error(&i, &about_z) - 1.0).abs() < 1e-12);
        assert!((KeepOrientation::Axis(2).error(&i, &(about_z * tilt)) - 0.1).abs() < 1e-12);
    }
}
