//! Self-collision in the problems: GPMP2's SelfCollisionArm on support states, over the body-sphere
//! pairs the robot derives ([`crate::robot::RobotModel::self_collision_pairs`]), with a safety
//! distance ε and a σ of its own.

use super::{Factor, Problem, ProblemError, SelfCollisionArm};
use crate::robot::self_collision::SelfCollisionMode;
use std::sync::Arc;

/// Whether and how `plan` and `reproduce` add self-collision factors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelfCollisionSettings {
    /// [`SelfCollisionMode::Auto`]: on for robots that declare a collision model of their own
    /// (URDF collision shapes, a robot file's allowed list or SRDF), off for the built-in
    /// GPMP2/CLAMP arms, whose problems stay exactly GPMP2's and CLAMP's.
    pub mode: SelfCollisionMode,
    /// Safety distance ε_self between two spheres' surfaces, metres.
    pub epsilon: f64,
    /// σ of the self-collision errors.
    pub cost_sigma: f64,
}

impl Default for SelfCollisionSettings {
    fn default() -> Self {
        Self {
            mode: SelfCollisionMode::Auto,
            epsilon: 0.02,
            cost_sigma: 0.05,
        }
    }
}

impl Problem {
    /// A SelfCollisionArm on every state in `states` over the robot's derived pairs, if
    /// `settings` turn self-collision on for the robot and it has pairs; returns the number of
    /// pairs each factor holds (0 when none was added).
    pub fn add_self_collision_factors(
        &mut self,
        states: std::ops::RangeInclusive<usize>,
        settings: &SelfCollisionSettings,
    ) -> Result<usize, ProblemError> {
        let Some(robot) = self.robot() else {
            return Ok(0);
        };
        if !settings.mode.enabled_for(robot) {
            return Ok(0);
        }
        if !settings.epsilon.is_finite() {
            return Err(ProblemError::InvalidSetting {
                field: "self_collision.epsilon",
                value: settings.epsilon.to_string(),
                reason: "the self-collision safety distance must be finite (metres)".into(),
            });
        }
        if !(settings.cost_sigma.is_finite() && settings.cost_sigma > 0.0) {
            return Err(ProblemError::InvalidSetting {
                field: "self_collision.cost_sigma",
                value: settings.cost_sigma.to_string(),
                reason: "σ of the self-collision factors must be finite and > 0".into(),
            });
        }
        let pairs: Arc<[(usize, usize)]> = robot.self_collision_pairs().into();
        if pairs.is_empty() {
            return Ok(0);
        }
        for state in states {
            self.add(Factor::SelfCollisionArm(SelfCollisionArm {
                state,
                pairs: pairs.clone(),
                epsilon: settings.epsilon,
                cost_sigma: settings.cost_sigma,
            }))?;
        }
        Ok(pairs.len())
    }
}

/// Refuses a configuration the trajectory is pinned to (a start or a goal) in which the robot's
/// exact collision shapes touch each other, on the pairs `clamp check` tests: no trajectory from
/// there can be free. Robots without exact shapes (the built-in sphere arms) are not tested.
pub fn refuse_configuration_in_self_collision(
    what: &'static str,
    robot: &crate::robot::RobotModel,
    q: &nalgebra::DVector<f64>,
) -> Result<(), ProblemError> {
    if !robot.has_exact_collision_shapes() {
        return Ok(());
    }
    let bad = |reason: String| super::pinned_value_error(what, q, reason);
    let state = crate::gp::DenseState {
        time: 0.0,
        interval: 0,
        fraction: 0.0,
        position: q.clone(),
        velocity: nalgebra::DVector::zeros(q.len()),
    };
    let report = crate::check::self_collision::sweep_self_exact(robot, &[state])
        .map_err(|e| bad(e.to_string()))?;
    if let Some(c) = report.closest.filter(|c| c.distance <= 0.0) {
        return Err(bad(format!(
            "in self-collision: {} of link {} touches {} of link {}; the trajectory is pinned \
             there, so choose a configuration where the robot is clear of itself",
            c.shape_a, c.link_a, c.shape_b, c.link_b
        )));
    }
    Ok(())
}
