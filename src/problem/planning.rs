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
    /// Goals and holds on the tool frame: a goal position or pose, the orientation kept.
    pub workspace: WorkspaceGoals,
    /// For a robot on a mobile base: σ of GPMP2's VehicleDynamicsFactorPose2Vector on every
    /// support state (no sideways body velocity, a differential-drive or car-like base; GPMP2's
    /// examples use 0.001), or `None` for a base that may move in any direction (holonomic).
    pub vehicle_dynamics: Option<f64>,
}

/// Goals and holds on the tool frame of a robot's plan ([`super::orientation`]); by default
/// none, and the goal configuration is held.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceGoals {
    /// The tool's goal at the last state: a position (GPMP2's GoalFactorArm) or a pose.
    pub goal: Option<super::orientation::ToolGoal>,
    /// Whether the goal configuration is free: with a tool goal and no goal configuration of the
    /// user's, the goal boundary's configuration only ends the straight initial trajectory
    /// (from [`super::orientation::ToolGoal::seed_configuration`]) and has no joint prior.
    pub free_goal_conf: bool,
    /// σ of a goal position and of a goal pose's translation, metres.
    pub goal_position_sigma: f64,
    /// σ of a goal pose's rotation, rad.
    pub goal_rotation_sigma: f64,
    /// The tool orientation held from the start on every state, and its tolerance.
    pub keep_orientation: Option<super::orientation::OrientationHold>,
}

impl Default for WorkspaceGoals {
    fn default() -> Self {
        Self {
            goal: None,
            free_goal_conf: false,
            goal_position_sigma: super::orientation::DEFAULT_GOAL_POSITION_SIGMA,
            goal_rotation_sigma: super::orientation::DEFAULT_GOAL_ROTATION_SIGMA,
            keep_orientation: None,
        }
    }
}

impl WorkspaceGoals {
    /// Whether any goal or hold is set (they need a robot).
    pub fn any(&self) -> bool {
        self.goal.is_some() || self.keep_orientation.is_some()
    }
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
            workspace: Default::default(),
            vehicle_dynamics: None,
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
        if settings.workspace.free_goal_conf && state == last && variable == StateVariable::Position
        {
            // The tool goal holds the last state instead ([`robot_planning_problem`]).
            continue;
        }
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
        problem.add(for_robot(
            &problem,
            factor.clone(),
            start,
            goal,
            settings.total_step,
        ))?;
    }
    if let Some(sigma) = settings.vehicle_dynamics {
        if !robot.planar_base() {
            return Err(ProblemError::InvalidSetting {
                field: "vehicle_dynamics",
                value: sigma.to_string(),
                reason: format!("robot {} has no mobile base", robot.name()),
            });
        }
        for state in 0..=settings.total_step {
            problem.add(Factor::VehicleDynamicsFactorPose2Vector(
                crate::factors::mobile::VehicleDynamicsFactorPose2Vector {
                    state,
                    cost_sigma: sigma,
                },
            ))?;
        }
    }
    problem.add_self_collision_factors(0..=settings.total_step, &settings.self_collision)?;
    // A free goal configuration is only the initial trajectory's end, not a place the robot
    // must reach, so it is not refused.
    let ends: &[(&str, &DVector<f64>)] = if settings.workspace.free_goal_conf {
        &[("start configuration", &start.conf)]
    } else {
        &[
            ("start configuration", &start.conf),
            ("goal configuration", &goal.conf),
        ]
    };
    if settings.self_collision.mode.enabled_for(&robot) {
        for (what, q) in ends {
            super::self_collision::refuse_configuration_in_self_collision(what, &robot, q)?;
        }
    }
    for (what, q) in ends {
        super::limits::refuse_configuration_outside_limits(what, &robot, q)?;
    }
    super::limits::add_limit_factors(&mut problem, &robot, settings.total_step, &settings.limits)?;
    add_workspace_goals(&mut problem, &robot, start, settings)?;
    let Some(field) = field else {
        return Ok(problem);
    };
    for (what, q) in ends {
        super::refuse_configuration_in_collision(what, &robot, &field, q)?;
    }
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

/// A factor of the robot-free planning graph as it applies to `problem`'s robot: on a mobile
/// base the GP prior is the one on SE(2) × ℝⁿ ([`Problem::gp_prior`]), and the boundary
/// velocities, given as dq/dt like every trajectory's, become the body twists the solver's
/// velocity variables are ([`crate::robot::mobile`]).
fn for_robot(
    problem: &Problem,
    factor: Factor,
    start: &Boundary,
    goal: &Boundary,
    last: usize,
) -> Factor {
    if !problem.robot().is_some_and(|r| r.planar_base()) {
        return factor;
    }
    match factor {
        Factor::GaussianProcessPriorLinear(GaussianProcessPriorLinear { from_state, qc }) => {
            problem.gp_prior(from_state, qc)
        }
        Factor::JointPrior(mut prior) if prior.variable == StateVariable::Velocity => {
            let conf = if prior.state == last {
                &goal.conf
            } else {
                &start.conf
            };
            crate::robot::mobile::world_to_body(conf[2], prior.mean.as_mut_slice());
            Factor::JointPrior(prior)
        }
        other => other,
    }
}

/// The tool goal on the last state and the orientation hold on every state, as
/// `settings.workspace` asks; a goal configuration left free with no tool goal is refused.
fn add_workspace_goals(
    problem: &mut Problem,
    robot: &crate::robot::RobotModel,
    start: &Boundary,
    settings: &PlanningSettings,
) -> Result<(), ProblemError> {
    let w = &settings.workspace;
    if w.free_goal_conf && w.goal.is_none() {
        return Err(ProblemError::InvalidSetting {
            field: "free_goal_conf",
            value: "true".into(),
            reason: "a free goal configuration needs a tool goal (position or pose)".into(),
        });
    }
    for (field, sigma) in [
        ("goal_position_sigma", w.goal_position_sigma),
        ("goal_rotation_sigma", w.goal_rotation_sigma),
    ] {
        if !(sigma > 0.0 && sigma.is_finite()) {
            return Err(ProblemError::InvalidSetting {
                field,
                value: sigma.to_string(),
                reason: "must be finite and > 0".into(),
            });
        }
    }
    if let Some(goal) = &w.goal {
        problem.add(goal.factor(
            settings.total_step,
            w.goal_position_sigma,
            w.goal_rotation_sigma,
        ))?;
    }
    if let Some(hold) = &w.keep_orientation {
        hold.validate("orientation tolerance")?;
        hold.add_factors(problem, robot, &start.conf)?;
    }
    Ok(())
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
