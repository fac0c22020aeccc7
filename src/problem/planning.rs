//! GPMP2-style planning problems (`BatchTrajOptimize`): joint and velocity priors at both ends and
//! a constant-velocity GP prior on every interval. Obstacle and limit factors join this graph once
//! robots and fields exist; without them the problem is GP interpolation between two joint states,
//! whose answer is the minimum-acceleration (cubic) trajectory.

use super::{Factor, GaussianProcessPriorLinear, JointPrior, Problem, ProblemError, StateVariable};
use nalgebra::{DMatrix, DVector};

/// GPMP2's `TrajOptimizerSetting`, field for field where the field exists here.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanningSettings {
    /// Number of intervals N (GPMP2 `total_step`); the trajectory has N + 1 support states.
    pub total_step: usize,
    /// Duration of the whole trajectory, seconds (GPMP2 `total_time`); Δt = total_time / N.
    pub total_time: f64,
    /// Acceleration power-spectral density of the GP prior, n × n (GPMP2 `Qc_model`); `None`
    /// means the identity, GPMP2's default.
    pub qc: Option<DMatrix<f64>>,
    /// σ of the start and goal configuration priors (GPMP2 `conf_prior_model`).
    pub conf_prior_sigma: f64,
    /// σ of the start and goal velocity priors (GPMP2 `vel_prior_model`).
    pub vel_prior_sigma: f64,
    /// Obstacle safety distance ε, metres (GPMP2 `epsilon`).
    pub epsilon: f64,
    /// σ_obs of the obstacle factors (GPMP2 `cost_sigma`).
    pub cost_sigma: f64,
    /// GP-interpolated obstacle factors per interval (GPMP2 `obs_check_inter`).
    pub obs_check_inter: usize,
    /// Self-collision factors on every support state (GPMP2's SelfCollisionArm).
    pub self_collision: super::SelfCollisionSettings,
    /// The robot's joint and velocity limits as GPMP2's limit factors on every support state
    /// (a robot without finite limits gets none).
    pub limits: super::limits::LimitSettings,
}

impl Default for PlanningSettings {
    fn default() -> Self {
        Self {
            total_step: 10,
            total_time: 1.0,
            qc: None,
            conf_prior_sigma: 1e-4,
            vel_prior_sigma: 1e-4,
            epsilon: 0.2,
            cost_sigma: 0.1,
            obs_check_inter: 5,
            self_collision: Default::default(),
            limits: Default::default(),
        }
    }
}

impl PlanningSettings {
    /// Δt = total_time / total_step, seconds.
    pub fn delta_t(&self) -> f64 {
        self.total_time / self.total_step as f64
    }
}

/// A joint state at one end of the trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Boundary {
    /// The configuration q, one value per joint (radians for a revolute joint, metres for a
    /// prismatic one).
    pub conf: DVector<f64>,
    /// The joint velocities q̇, per second.
    pub vel: DVector<f64>,
}

impl Boundary {
    /// At rest at `conf`.
    pub fn at_rest(conf: DVector<f64>) -> Self {
        let vel = DVector::zeros(conf.len());
        Self { conf, vel }
    }
}

/// Why `--qc`'s values cannot be a Qc ([`diagonal_qc`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum QcError {
    /// Neither one value nor one per joint.
    #[error("{given} values; give 1 or one per joint ({dof})")]
    Count {
        /// How many values were given.
        given: usize,
        /// The number of joints.
        dof: usize,
    },
    /// A value that is zero, negative or NaN.
    #[error("every value must be > 0")]
    NotPositive,
}

/// The GP prior's Qc as `clamp plan --qc` gives it: one value for Qc = q·I, or one value per
/// joint for a diagonal Qc; every value must be > 0.
pub fn diagonal_qc(values: &[f64], dof: usize) -> Result<DMatrix<f64>, QcError> {
    let diag = match values.len() {
        1 => DVector::from_element(dof, values[0]),
        n if n == dof => DVector::from_column_slice(values),
        given => return Err(QcError::Count { given, dof }),
    };
    if diag.iter().any(|v| v.is_nan() || *v <= 0.0) {
        return Err(QcError::NotPositive);
    }
    Ok(DMatrix::from_diagonal(&diag))
}

/// The planning graph between `start` and `goal` without obstacles.
pub fn planning_problem(
    start: &Boundary,
    goal: &Boundary,
    settings: &PlanningSettings,
) -> Result<Problem, ProblemError> {
    let dof = start.conf.len();
    for (field, v) in [
        ("start velocity", start.vel.len()),
        ("goal configuration", goal.conf.len()),
        ("goal velocity", goal.vel.len()),
    ] {
        if v != dof {
            return Err(ProblemError::InvalidSetting {
                field: "boundary",
                value: format!("{field} has {v} values"),
                reason: format!("the start configuration has {dof}; all four must match"),
            });
        }
    }
    if !(settings.total_time > 0.0 && settings.total_time.is_finite()) {
        return Err(ProblemError::InvalidSetting {
            field: "total_time",
            value: settings.total_time.to_string(),
            reason: "must be finite and > 0".into(),
        });
    }
    let mut problem = Problem::new(dof, settings.total_step, settings.delta_t())?;
    let last = settings.total_step;
    let qc = settings
        .qc
        .clone()
        .unwrap_or_else(|| DMatrix::identity(dof, dof));
    let priors = [
        (
            0,
            StateVariable::Position,
            &start.conf,
            settings.conf_prior_sigma,
        ),
        (
            0,
            StateVariable::Velocity,
            &start.vel,
            settings.vel_prior_sigma,
        ),
        (
            last,
            StateVariable::Position,
            &goal.conf,
            settings.conf_prior_sigma,
        ),
        (
            last,
            StateVariable::Velocity,
            &goal.vel,
            settings.vel_prior_sigma,
        ),
    ];
    for (state, variable, mean, sigma) in priors {
        problem.add(Factor::JointPrior(JointPrior {
            state,
            variable,
            mean: mean.clone(),
            sigma,
        }))?;
    }
    for from_state in 0..last {
        problem.add(Factor::GaussianProcessPriorLinear(
            GaussianProcessPriorLinear {
                from_state,
                qc: qc.clone(),
            },
        ))?;
    }
    Ok(problem)
}

/// GPMP2's `BatchTrajOptimize` graph for `robot`: the planning graph above, plus with a field an
/// obstacle factor on every support state 0..=N and `obs_check_inter` GP-interpolated ones per
/// interval, at τ = j·Δt/(obs_check_inter + 1), j = 1..=obs_check_inter, and, when
/// `settings.self_collision` turns it on for the robot, a SelfCollisionArm on every support state.
pub fn robot_planning_problem(
    robot: std::sync::Arc<crate::robot::RobotModel>,
    field: Option<std::sync::Arc<crate::scene::field::Field>>,
    start: &Boundary,
    goal: &Boundary,
    settings: &PlanningSettings,
) -> Result<Problem, ProblemError> {
    let free = planning_problem(start, goal, settings)?;
    if free.dof() != robot.dof() {
        return Err(ProblemError::InvalidSetting {
            field: "start configuration",
            value: format!("{} values", free.dof()),
            reason: format!("robot {} has {} joints", robot.name(), robot.dof()),
        });
    }
    let dt = free.delta_t();
    let mut problem = Problem::for_robot(robot.clone(), settings.total_step, dt)?;
    for factor in free.factors() {
        problem.add(factor.clone())?;
    }
    problem.add_self_collision_factors(0..=settings.total_step, &settings.self_collision)?;
    if settings.self_collision.mode.enabled_for(&robot) {
        for (what, q) in [
            ("start configuration", &start.conf),
            ("goal configuration", &goal.conf),
        ] {
            super::self_collision::refuse_configuration_in_self_collision(what, &robot, q)?;
        }
    }
    super::limits::refuse_configuration_outside_limits("start configuration", &robot, &start.conf)?;
    super::limits::refuse_configuration_outside_limits("goal configuration", &robot, &goal.conf)?;
    super::limits::add_limit_factors(&mut problem, &robot, settings.total_step, &settings.limits)?;
    let Some(field) = field else {
        return Ok(problem);
    };
    super::refuse_configuration_in_collision("start configuration", &robot, &field, &start.conf)?;
    super::refuse_configuration_in_collision("goal configuration", &robot, &field, &goal.conf)?;
    problem.set_field(field)?;
    let qc = settings
        .qc
        .clone()
        .unwrap_or_else(|| DMatrix::identity(robot.dof(), robot.dof()));
    let last = settings.total_step;
    problem.add_obstacle_factors(
        0..=last,
        settings.obs_check_inter,
        settings.epsilon,
        settings.cost_sigma,
        &qc,
    )?;
    Ok(problem)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_qc_takes_one_value_or_one_per_joint() {
        assert_eq!(diagonal_qc(&[2.0], 3), Ok(DMatrix::identity(3, 3) * 2.0));
        assert_eq!(
            diagonal_qc(&[1.0, 4.0], 2),
            Ok(DMatrix::from_diagonal(&DVector::from_column_slice(&[
                1.0, 4.0
            ])))
        );
        assert_eq!(
            diagonal_qc(&[1.0, 2.0, 3.0], 2),
            Err(QcError::Count { given: 3, dof: 2 })
        );
        assert_eq!(diagonal_qc(&[1.0, 0.0], 2), Err(QcError::NotPositive));
        assert_eq!(diagonal_qc(&[f64::NAN], 2), Err(QcError::NotPositive));
    }

    #[test]
    fn the_planning_graph_has_four_priors_and_one_gp_prior_per_interval() {
        let start = Boundary::at_rest(DVector::from_vec(vec![0.0, 0.0, 0.0]));
        let goal = Boundary::at_rest(DVector::from_vec(vec![1.0, 2.0, 3.0]));
        let p = planning_problem(&start, &goal, &PlanningSettings::default()).unwrap();
        assert_eq!(p.num_states(), 11);
        assert!((p.delta_t() - 0.1).abs() < 1e-15);
        let kinds: Vec<_> = p.factors().iter().map(|f| f.kind()).collect();
        assert_eq!(
            kinds
                .iter()
                .filter(|k| **k == "GaussianProcessPriorLinear")
                .count(),
            10
        );
        assert_eq!(kinds.len(), 14);
    }

    #[test]
    fn mismatched_boundaries_are_rejected() {
        let start = Boundary::at_rest(DVector::from_vec(vec![0.0, 0.0]));
        let goal = Boundary::at_rest(DVector::from_vec(vec![1.0]));
        let err = planning_problem(&start, &goal, &PlanningSettings::default()).unwrap_err();
        assert!(
            err.to_string().contains("goal configuration has 1 values"),
            "{err}"
        );
    }
}
