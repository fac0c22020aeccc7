//! A trajectory checked against the robot's joint limits: which joints leave their position or
//! velocity range and by how much ([`violations`]), and how long the same path must take to stay
//! within the velocity limits ([`shortest_duration`]). The report of a solve and the
//! pre-execution check both use these; the limit factors are in `problem::limits`.

use super::RobotModel;
use crate::gp::DenseState;

pub use crate::trajectory::LimitKind;

/// A joint that leaves its position or velocity range; the worst excess along the trajectory.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LimitViolation {
    /// The joint's index, from 0.
    pub joint: usize,
    /// The joint's name.
    pub name: String,
    /// Which range it leaves.
    pub kind: LimitKind,
    /// The worst position or velocity it reaches, in the joint's units (radians or metres, per
    /// second for a velocity).
    pub value: f64,
    /// The bound it crosses (for velocity, the limit on |q̇|).
    pub limit: f64,
    /// When it reaches it, seconds from the trajectory's start.
    pub time: f64,
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} limit: joint {} ({}) reaches {:.4} at t = {:.3} s, beyond {:.4}",
            self.kind, self.joint, self.name, self.value, self.time, self.limit
        )
    }
}

/// Every joint's worst excess over its position and velocity limits among `states`, where it
/// exceeds `tolerance` (in the joint's units).
pub fn violations(
    robot: &RobotModel,
    states: &[DenseState],
    tolerance: f64,
) -> Vec<LimitViolation> {
    let l = robot.limits();
    let joints = robot.joints();
    let mut out: Vec<LimitViolation> = Vec::new();
    for (j, joint) in joints.iter().enumerate().take(robot.dof()) {
        // The worst position and the worst velocity excess, each with where it happens.
        let mut worst: [Option<(f64, LimitViolation)>; 2] = [None, None];
        for s in states {
            let (q, qd) = (s.position[j], s.velocity[j]);
            let candidates = [
                (0, l.lower[j] - q, LimitKind::Position, q, l.lower[j]),
                (0, q - l.upper[j], LimitKind::Position, q, l.upper[j]),
                (
                    1,
                    qd.abs() - l.velocity[j],
                    LimitKind::Velocity,
                    qd,
                    l.velocity[j],
                ),
            ];
            for (slot, excess, kind, value, limit) in candidates {
                if excess > tolerance && worst[slot].as_ref().is_none_or(|(e, _)| excess > *e) {
                    let v = LimitViolation {
                        joint: j,
                        name: joint.name.clone(),
                        kind,
                        value,
                        limit,
                        time: s.time,
                    };
                    worst[slot] = Some((excess, v));
                }
            }
        }
        out.extend(worst.into_iter().flatten().map(|(_, v)| v));
    }
    out
}

/// Every joint's peak |q̈| in `peaks` where it exceeds its acceleration limit by more than
/// `tolerance`.
pub fn acceleration_violations(
    robot: &RobotModel,
    peaks: &crate::trajectory::PeakRates,
    tolerance: f64,
) -> Vec<LimitViolation> {
    let limits = &robot.limits().acceleration;
    robot
        .joints()
        .iter()
        .zip(&peaks.acceleration)
        .zip(limits)
        .enumerate()
        .filter(|(_, ((_, (peak, _)), limit))| peak - **limit > tolerance)
        .map(|(j, ((joint, &(peak, time)), &limit))| LimitViolation {
            joint: j,
            name: joint.name.clone(),
            kind: LimitKind::Acceleration,
            value: peak,
            limit,
            time,
        })
        .collect()
}

/// The shortest duration within which the same path, traversed at a uniformly scaled speed,
/// keeps every joint's velocity within its limit: the duration times the largest |q̇| / limit
/// among `states` (velocities scale as 1/duration). `None` when no joint has a finite limit.
pub fn shortest_duration(robot: &RobotModel, states: &[DenseState], duration: f64) -> Option<f64> {
    let l = robot.limits();
    let ratio = states
        .iter()
        .flat_map(|s| {
            s.velocity
                .iter()
                .zip(&l.velocity)
                .filter(|(_, limit)| limit.is_finite())
                .map(|(v, limit)| v.abs() / limit)
        })
        .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))))?;
    Some(duration * ratio)
}
