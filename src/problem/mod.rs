//! A trajectory-optimisation problem as plain data: N + 1 support states Δt apart and the factors
//! that score them. Both solvers take the same `Problem`; nothing here knows how it is solved.
//!
//! The factor specs carry GPMP2's names; each is defined, with its error, validation and models,
//! in its file under [`crate::factors`] and re-exported here, where problems are built from them.

pub mod init;
pub mod limits;
pub mod orientation;
pub mod planning;
pub mod reproduction;
pub mod self_collision;

pub use crate::factors::gp_prior::GaussianProcessPriorLinear;
pub use crate::factors::joint::{JointLimitFactorVector, JointPrior, VelocityLimitFactorVector};
pub use crate::factors::obstacle::{ObstacleSdfFactor, ObstacleSdfFactorGp};
pub use crate::factors::self_collision::SelfCollisionArm;
pub use crate::factors::workspace::{
    GaussianPriorWorkspaceOrientation, GaussianPriorWorkspacePose, GaussianPriorWorkspacePosition,
    LearnedWorkspacePrior, WorkspaceAxisPrior, WorkspaceStatePrior,
};
pub use crate::factors::{Context, Factor, StateVariable};
use crate::robot::RobotModel;
use crate::scene::field::Field;
use nalgebra::{DMatrix, DVector};
pub use self_collision::SelfCollisionSettings;
use std::sync::Arc;

/// Why a problem could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ProblemError {
    /// A setting, or a configuration or position the problem would pin, is unusable.
    #[error("problem: {field} = {value}: {reason}")]
    InvalidSetting {
        /// What is at fault: a setting (`delta_t`, `cost_sigma`, `obs_check_inter`, …) or what
        /// a pinned value is (`start configuration`, `goal position`, `via-point`, …).
        field: &'static str,
        /// Its value, as given.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A factor that does not fit the problem ([`Problem::add`]).
    #[error("problem: factor {index} ({kind}): {reason}")]
    InvalidFactor {
        /// The index it would have had in [`Problem::factors`].
        index: usize,
        /// [`Factor::kind`].
        kind: &'static str,
        /// Why it does not fit.
        reason: String,
    },
}

/// Refuses a configuration the problem pins (a start or goal) when one of the robot's body
/// spheres is inside an obstacle: the tight prior holds it there, so no trajectory from it can be
/// free. Sphere queries outside the field's grid count as free, as everywhere else.
pub fn refuse_configuration_in_collision(
    what: &'static str,
    robot: &RobotModel,
    field: &Field,
    q: &DVector<f64>,
) -> Result<(), ProblemError> {
    let c = crate::clearance::check_configuration(robot, field, q.as_slice())
        .map_err(|e| pinned_value_error(what, q, e.to_string()))?;
    if c.min_clearance < 0.0 {
        let sphere = &robot.spheres()[c.min_sphere];
        let link = robot
            .link_names()
            .get(sphere.link)
            .cloned()
            .unwrap_or_else(|| format!("#{}", sphere.link));
        return Err(pinned_value_error(
            what,
            q,
            format!(
                "in collision: body sphere {} (link {link}, radius {} m) is {:.4} m inside an \
                 obstacle; the trajectory is pinned there, so move it out of the obstacle",
                c.min_sphere, sphere.radius, -c.min_clearance
            ),
        ));
    }
    Ok(())
}

/// Refuses an end-effector position the problem pins when it lies inside an obstacle (negative
/// signed distance; positions outside the field's grid count as free).
pub fn refuse_position_in_obstacle(
    what: &'static str,
    field: &Field,
    p: &DVector<f64>,
) -> Result<(), ProblemError> {
    if p.len() != field.dim() {
        return Ok(()); // the factor's own validation names the dimension mismatch
    }
    let probe = field
        .probe(p.as_slice())
        .map_err(|e| pinned_value_error(what, p, e.to_string()))?;
    if probe.in_range && probe.distance < 0.0 {
        return Err(pinned_value_error(
            what,
            p,
            format!(
                "inside an obstacle ({:.4} m deep): the end effector cannot be there",
                -probe.distance
            ),
        ));
    }
    Ok(())
}

/// N + 1 support states Δt apart, each (q, q̇) ∈ ℝ²ⁿ for a robot of n = `dof` joints, and the
/// factors on them; with the robot's model and a signed distance field when the workspace,
/// obstacle and self-collision factors need them. Build it with [`Problem::new`] or
/// [`Problem::for_robot`] and [`Problem::add`].
#[derive(Clone, Debug)]
pub struct Problem {
    robot: Option<Arc<RobotModel>>,
    field: Option<Arc<Field>>,
    dof: usize,
    num_intervals: usize,
    delta_t: f64,
    factors: Vec<Factor>,
}

pub use crate::trajectory::MAX_SUPPORT_STATES;

/// The most GP-interpolated obstacle checks per interval (GPMP2's examples use up to 10).
pub const MAX_CHECKS_PER_INTERVAL: usize = 1_000;

impl Problem {
    /// An empty problem over `num_intervals` + 1 support states of a `dof`-dimensional robot.
    pub fn new(dof: usize, num_intervals: usize, delta_t: f64) -> Result<Self, ProblemError> {
        if dof == 0 {
            return Err(invalid("dof", dof, "must be at least 1"));
        }
        if num_intervals == 0 {
            return Err(invalid(
                "num_intervals",
                num_intervals,
                "must be at least 1",
            ));
        }
        if num_intervals >= MAX_SUPPORT_STATES {
            return Err(invalid(
                "num_intervals",
                num_intervals,
                &format!("clamp solves at most {MAX_SUPPORT_STATES} support states"),
            ));
        }
        if !(delta_t > 0.0 && delta_t.is_finite()) {
            return Err(invalid("delta_t", delta_t, "must be finite and > 0"));
        }
        Ok(Self {
            robot: None,
            field: None,
            dof,
            num_intervals,
            delta_t,
            factors: Vec::new(),
        })
    }

    /// An empty problem for `robot`, whose kinematics the workspace factors use.
    pub fn for_robot(
        robot: Arc<RobotModel>,
        num_intervals: usize,
        delta_t: f64,
    ) -> Result<Self, ProblemError> {
        let mut problem = Self::new(robot.dof(), num_intervals, delta_t)?;
        problem.robot = Some(robot);
        Ok(problem)
    }

    /// The robot, for a problem made with [`Problem::for_robot`].
    pub fn robot(&self) -> Option<&Arc<RobotModel>> {
        self.robot.as_ref()
    }

    /// The signed distance field the obstacle factors query. A planar field serves robots whose
    /// workspace is 2D, a spatial one 3D robots.
    pub fn set_field(&mut self, field: Arc<Field>) -> Result<(), ProblemError> {
        let robot = self.robot.as_ref().ok_or_else(|| {
            invalid(
                "field",
                "set",
                "a field needs a problem made with Problem::for_robot",
            )
        })?;
        let field_dim = match field.as_ref() {
            Field::Planar(_) => 2,
            Field::Spatial(_) => 3,
        };
        if field_dim != robot.workspace_dim() {
            return Err(invalid(
                "field",
                format!("{field_dim}D"),
                &format!("robot {} moves in {}D", robot.name(), robot.workspace_dim()),
            ));
        }
        self.field = Some(field);
        Ok(())
    }

    /// The field [`Problem::set_field`] set, if any.
    pub fn field(&self) -> Option<&Arc<Field>> {
        self.field.as_ref()
    }

    /// GPMP2's obstacle factors: an ObstacleSDFFactor on every state in `states`, and on every
    /// interval `inter` GP-interpolated ones at τ = j·Δt/(inter + 1), j = 1..=inter.
    pub fn add_obstacle_factors(
        &mut self,
        states: std::ops::RangeInclusive<usize>,
        inter: usize,
        epsilon: f64,
        cost_sigma: f64,
        qc: &DMatrix<f64>,
    ) -> Result<(), ProblemError> {
        if inter > MAX_CHECKS_PER_INTERVAL {
            return Err(ProblemError::InvalidSetting {
                field: "obs_check_inter",
                value: inter.to_string(),
                reason: format!("at most {MAX_CHECKS_PER_INTERVAL} checks per interval"),
            });
        }
        if !epsilon.is_finite() {
            return Err(ProblemError::InvalidSetting {
                field: "epsilon",
                value: epsilon.to_string(),
                reason: "the obstacle safety distance must be finite (metres)".into(),
            });
        }
        if !(cost_sigma.is_finite() && cost_sigma > 0.0) {
            return Err(ProblemError::InvalidSetting {
                field: "cost_sigma",
                value: cost_sigma.to_string(),
                reason: "σ_obs of the obstacle factors must be finite and > 0".into(),
            });
        }
        for state in states {
            self.add(Factor::ObstacleSdfFactor(ObstacleSdfFactor {
                state,
                epsilon,
                cost_sigma,
            }))?;
        }
        for from_state in 0..self.num_intervals {
            for j in 1..=inter {
                let tau = j as f64 * self.delta_t / (inter + 1) as f64;
                self.add(Factor::ObstacleSdfFactorGp(ObstacleSdfFactorGp {
                    from_state,
                    tau,
                    epsilon,
                    cost_sigma,
                    qc: qc.clone(),
                }))?;
            }
        }
        Ok(())
    }

    /// The number of joints n.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// N.
    pub fn num_intervals(&self) -> usize {
        self.num_intervals
    }
    /// N + 1.
    pub fn num_states(&self) -> usize {
        self.num_intervals + 1
    }
    /// Δt, seconds.
    pub fn delta_t(&self) -> f64 {
        self.delta_t
    }
    /// The factors, in the order they were added.
    pub fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// The problem as its factors see it, to validate, model and evaluate them.
    pub fn context(&self) -> Context<'_> {
        Context {
            dof: self.dof,
            num_intervals: self.num_intervals,
            delta_t: self.delta_t,
            robot: self.robot.as_ref(),
            field: self.field.as_ref(),
            factors: &self.factors,
        }
    }

    /// Adds a factor after checking it against the problem's dimensions
    /// ([`crate::factors::FactorSpec::validate`]; the only time it is checked).
    pub fn add(&mut self, factor: Factor) -> Result<(), ProblemError> {
        let checked = self
            .mobile_refusal(&factor)
            .map_or_else(|| factor.spec().validate(&self.context()), Err);
        if let Err(reason) = checked {
            return Err(ProblemError::InvalidFactor {
                index: self.factors.len(),
                kind: factor.kind(),
                reason,
            });
        }
        self.factors.push(factor);
        Ok(())
    }
}

impl Problem {
    /// GPMP2's constant-velocity GP prior on interval `from_state` for this problem's robot: on
    /// SE(2) × ℝⁿ for a robot on a mobile base (GaussianProcessPriorPose2Vector), else linear.
    pub fn gp_prior(&self, from_state: usize, qc: DMatrix<f64>) -> Factor {
        if self.robot.as_ref().is_some_and(|r| r.planar_base()) {
            Factor::GaussianProcessPriorPose2Vector(
                crate::factors::mobile::GaussianProcessPriorPose2Vector { from_state, qc },
            )
        } else {
            Factor::GaussianProcessPriorLinear(GaussianProcessPriorLinear { from_state, qc })
        }
    }

    /// Why `factor` cannot join a problem on a robot with a mobile base, if it cannot: the GP
    /// prior on SE(2) × ℝⁿ replaces the linear one, and the base's pose takes no position limits
    /// (docs/mobile.md). The workspace and self-collision factors apply through
    /// [`crate::factors::mobile::adapt`].
    fn mobile_refusal(&self, factor: &Factor) -> Option<String> {
        let robot = self.robot.as_ref().filter(|r| r.planar_base())?;
        let base = crate::robot::mobile::BASE_DOF;
        match factor {
            Factor::GaussianProcessPriorLinear(_) => Some(
                "a robot on a mobile base takes GaussianProcessPriorPose2Vector, the GP prior on SE(2) × ℝⁿ"
                    .into(),
            ),
            Factor::JointLimitFactorVector(f)
                if (0..base).any(|j| f.lower[j].is_finite() || f.upper[j].is_finite()) =>
            {
                Some(format!(
                    "robot {}: the mobile base's x, y and θ take no position limits (GPMP2's JointLimitFactorPose2Vector limits the arm only)",
                    robot.name()
                ))
            }
            _ => None,
        }
    }
}

/// The refusal of a configuration or position the problem would pin (`what`: a start, a goal, a
/// via-point), its value shown as the list of its numbers.
pub(crate) fn pinned_value_error(
    what: &'static str,
    pinned: &DVector<f64>,
    reason: String,
) -> ProblemError {
    ProblemError::InvalidSetting {
        field: what,
        value: format!("{:?}", pinned.as_slice()),
        reason,
    }
}

fn invalid(field: &'static str, value: impl std::fmt::Display, reason: &str) -> ProblemError {
    ProblemError::InvalidSetting {
        field,
        value: value.to_string(),
        reason: reason.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_that_do_not_fit_the_problem_are_rejected_with_their_index() {
        let mut p = Problem::new(2, 3, 0.1).unwrap();
        let prior = |state, mean: Vec<f64>, sigma| {
            Factor::JointPrior(JointPrior {
                state,
                variable: StateVariable::Position,
                mean: DVector::from_vec(mean),
                sigma,
            })
        };
        p.add(prior(0, vec![0.0, 0.0], 1e-4)).unwrap();
        let err = p.add(prior(4, vec![0.0, 0.0], 1e-4)).unwrap_err();
        assert!(
            err.to_string()
                .contains("factor 1 (PriorFactorConf): state 4 out of range"),
            "{err}"
        );
        assert!(p.add(prior(1, vec![0.0], 1e-4)).is_err());
        assert!(p.add(prior(1, vec![0.0, f64::INFINITY], 1e-4)).is_err());
        assert!(p.add(prior(1, vec![0.0, 0.0], 0.0)).is_err());
        let gp = |from_state, qc| {
            Factor::GaussianProcessPriorLinear(GaussianProcessPriorLinear { from_state, qc })
        };
        p.add(gp(2, DMatrix::identity(2, 2))).unwrap();
        assert!(p.add(gp(3, DMatrix::identity(2, 2))).is_err());
        assert!(p.add(gp(0, DMatrix::identity(3, 3))).is_err());
        assert!(p.add(gp(0, -DMatrix::<f64>::identity(2, 2))).is_err());
        assert_eq!(p.factors().len(), 2);
    }

    #[test]
    fn impossible_sizes_are_rejected() {
        assert!(Problem::new(0, 3, 0.1).is_err());
        assert!(Problem::new(2, 0, 0.1).is_err());
        assert!(Problem::new(2, 3, f64::NAN).is_err());
        assert!(Problem::new(2, 3, -1.0).is_err());
    }
}
