//! CLAMP's reproduction problem (its `reproduceTraj`): the learned skill reproduced by a robot in
//! a new scenario. For every interval a constant-velocity GP prior in joint space (Qc) and the
//! learned workspace prior (Φ_i, u_i, Q_i); at state 0 the skill's start prior (μ₀, Q₀) and the
//! start likelihood (a joint prior or a workspace position prior, σ_fix); at state N the optional
//! goal; via-points as workspace position priors at the support state nearest their time;
//! obstacle factors with a field, and self-collision factors when the settings turn them on.

use super::{
    Factor, GaussianPriorWorkspacePosition, JointPrior, LearnedWorkspacePrior, Problem,
    ProblemError, StateVariable, WorkspaceStatePrior,
};
use crate::robot::RobotModel;
use crate::skill::Skill;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// Where the reproduction starts: a joint configuration, or an end-effector position.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    /// A joint configuration, one value per joint, held at state 0 by a joint prior of σ =
    /// `fix_sigma`.
    Configuration(DVector<f64>),
    /// An end-effector position (k values, metres), held at state 0 by a workspace position prior
    /// of σ = `fix_sigma`; the configuration is the optimiser's to find.
    Position(DVector<f64>),
}

/// Where it must end, if anywhere in particular.
#[derive(Clone, Debug, PartialEq)]
pub enum Goal {
    /// A joint configuration, held at state N by a joint prior of σ = `fix_sigma`.
    Configuration(DVector<f64>),
    /// An end-effector position (k values, metres), held at state N by a workspace position prior
    /// of σ = `fix_sigma`.
    Position(DVector<f64>),
    /// A pose of the tool frame (spatial robots), held at state N by a GaussianPriorWorkspacePose
    /// of σ = `fix_sigma` (rad and m).
    Pose(nalgebra::Isometry3<f64>),
}

impl Goal {
    /// The goal's end-effector position, when it has one.
    pub fn position(&self) -> Option<DVector<f64>> {
        match self {
            Goal::Configuration(_) => None,
            Goal::Position(p) => Some(p.clone()),
            Goal::Pose(t) => Some(DVector::from_column_slice(t.translation.vector.as_slice())),
        }
    }
}

/// An end-effector position the reproduction must pass at time `time` (seconds).
#[derive(Clone, Debug, PartialEq)]
pub struct ViaPoint {
    /// When, in [0, N·Δt]: the prior goes on the support state nearest it.
    pub time: f64,
    /// Where, k values, metres; held by a workspace position prior of σ = `fix_sigma`.
    pub position: DVector<f64>,
}

/// The new situation.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Where the reproduction starts (state 0).
    pub start: Start,
    /// Where it must end (state N); `None` leaves the end to the skill.
    pub goal: Option<Goal>,
    /// Positions to pass on the way.
    pub via: Vec<ViaPoint>,
}

/// CLAMP's reproduction settings; `Default` is CLAMP's.
#[derive(Clone, Debug, PartialEq)]
pub struct ReproductionSettings {
    /// Joint-space smoothness: the GP prior's acceleration PSD is qc·I.
    pub qc: f64,
    /// σ of the start, goal and via-point likelihoods.
    pub fix_sigma: f64,
    /// Obstacle safety distance ε, metres.
    pub epsilon: f64,
    /// σ_obs of the obstacle factors.
    pub cost_sigma: f64,
    /// GP-interpolated obstacle factors per interval (0: support states only, as CLAMP).
    pub obs_check_inter: usize,
    /// Self-collision factors on every support state (GPMP2's SelfCollisionArm).
    pub self_collision: super::SelfCollisionSettings,
    /// The robot's joint and velocity limits as GPMP2's limit factors on every support state
    /// (a robot without finite limits gets none).
    pub limits: super::limits::LimitSettings,
    /// The tool orientation of the start configuration held on every state
    /// ([`super::orientation`]); needs a start configuration.
    pub keep_orientation: Option<super::orientation::OrientationHold>,
}

impl Default for ReproductionSettings {
    fn default() -> Self {
        Self {
            qc: 1.0,
            fix_sigma: 1e-6,
            epsilon: 0.05,
            cost_sigma: 0.05,
            obs_check_inter: 0,
            self_collision: Default::default(),
            limits: Default::default(),
            keep_orientation: None,
        }
    }
}

fn bad(
    field: &'static str,
    value: impl std::fmt::Display,
    reason: impl Into<String>,
) -> ProblemError {
    ProblemError::InvalidSetting {
        field,
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// Symmetric part of a covariance: the skill stores Q as computed, symmetric to rounding.
fn symmetric(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// The reproduction graph of `skill` on `robot` in `scenario`.
pub fn reproduction_problem(
    skill: &Skill,
    robot: Arc<RobotModel>,
    field: Option<Arc<crate::scene::field::Field>>,
    scenario: &Scenario,
    settings: &ReproductionSettings,
) -> Result<Problem, ProblemError> {
    let k = robot.workspace_dim();
    if skill.dims() != k {
        return Err(bad(
            "skill",
            format!("{} workspace dimensions", skill.dims()),
            format!(
                "robot {} moves its end effector in {k} dimensions",
                robot.name()
            ),
        ));
    }
    if !(settings.qc > 0.0 && settings.qc.is_finite()) {
        return Err(bad("qc", settings.qc, "must be finite and > 0"));
    }
    if !(settings.fix_sigma > 0.0 && settings.fix_sigma.is_finite()) {
        return Err(bad(
            "fix_sigma",
            settings.fix_sigma,
            "must be finite and > 0",
        ));
    }
    // Positions no configuration reaches make the problem impossible, not merely hard.
    let mut positions: Vec<(&'static str, &DVector<f64>)> = Vec::new();
    if let Start::Position(p) = &scenario.start {
        positions.push(("start", p));
    }
    let goal_position = scenario.goal.as_ref().and_then(Goal::position);
    if let Some(p) = &goal_position {
        positions.push(("goal", p));
    }
    positions.extend(scenario.via.iter().map(|v| ("via", &v.position)));
    if let Some((origin, reach)) = robot.reach_bound() {
        for (field, p) in positions {
            if p.len() != k {
                continue; // the factor's own validation names the dimension mismatch
            }
            let distance = (p - origin.rows(0, k)).norm();
            if distance > reach {
                return Err(bad(
                    field,
                    describe(p.as_slice()),
                    format!(
                        "out of reach: {distance:.3} m from the first joint of robot {}, which \
                         reaches at most {reach:.3} m",
                        robot.name()
                    ),
                ));
            }
        }
    }
    let self_collision = settings.self_collision.mode.enabled_for(&robot);
    let start = match &scenario.start {
        Start::Configuration(q) => Some(("start configuration", q)),
        Start::Position(_) => None,
    };
    let goal = match &scenario.goal {
        Some(Goal::Configuration(q)) => Some(("goal configuration", q)),
        Some(Goal::Position(_)) | Some(Goal::Pose(_)) | None => None,
    };
    for (what, q) in start.into_iter().chain(goal) {
        super::limits::refuse_configuration_outside_limits(what, &robot, q)?;
        if self_collision {
            super::self_collision::refuse_configuration_in_self_collision(what, &robot, q)?;
        }
    }
    let n = skill.num_intervals();
    let dof = robot.dof();
    let mut problem = Problem::for_robot(robot, n, skill.delta_t())?;
    let qc = DMatrix::identity(dof, dof) * settings.qc;
    for (i, interval) in skill.intervals().iter().enumerate() {
        problem.add(problem.gp_prior(i, qc.clone()))?;
        problem.add(Factor::LearnedWorkspacePrior(LearnedWorkspacePrior {
            from_state: i,
            phi: interval.transition.clone(),
            u: interval.bias.clone(),
            q: symmetric(&interval.noise),
        }))?;
    }
    problem.add(Factor::WorkspaceStatePrior(WorkspaceStatePrior {
        state: 0,
        mean: skill.initial_mean().clone(),
        covariance: symmetric(skill.initial_covariance()),
    }))?;
    let position_prior = |state, target: &DVector<f64>| {
        Factor::GaussianPriorWorkspacePosition(GaussianPriorWorkspacePosition {
            state,
            target: target.clone(),
            sigma: settings.fix_sigma,
        })
    };
    let conf_prior = |state, mean: &DVector<f64>| {
        Factor::JointPrior(JointPrior {
            state,
            variable: StateVariable::Position,
            mean: mean.clone(),
            sigma: settings.fix_sigma,
        })
    };
    problem.add(match &scenario.start {
        Start::Configuration(q) => conf_prior(0, q),
        Start::Position(p) => position_prior(0, p),
    })?;
    match &scenario.goal {
        Some(Goal::Configuration(q)) => problem.add(conf_prior(n, q))?,
        Some(Goal::Position(p)) => problem.add(position_prior(n, p))?,
        Some(Goal::Pose(t)) => problem.add(Factor::GaussianPriorWorkspacePose(
            super::GaussianPriorWorkspacePose {
                state: n,
                target: *t,
                sigmas: [settings.fix_sigma; 6],
            },
        ))?,
        None => {}
    }
    let duration = n as f64 * skill.delta_t();
    for via in &scenario.via {
        if !(via.time >= 0.0 && via.time <= duration) {
            return Err(bad(
                "via",
                via.time,
                format!(
                    "the skill lasts {duration} s; a via-point's time must lie in [0, {duration}]"
                ),
            ));
        }
        let state = (via.time / skill.delta_t()).round() as usize;
        problem.add(position_prior(state.min(n), &via.position))?;
    }
    // Obstacles on states 1..=N (the start is given), optionally between them too.
    if let Some(field) = field {
        refuse_endpoints_in_obstacles(problem.robot().expect("for_robot"), &field, scenario)?;
        problem.set_field(field)?;
        let (inter, epsilon, cost_sigma) = (
            settings.obs_check_inter,
            settings.epsilon,
            settings.cost_sigma,
        );
        problem.add_obstacle_factors(1..=n, inter, epsilon, cost_sigma, &qc)?;
    }
    // Self-collision on every state: with a start position the start configuration is free too.
    problem.add_self_collision_factors(0..=n, &settings.self_collision)?;
    if let Some(robot) = problem.robot().cloned() {
        super::limits::add_limit_factors(&mut problem, &robot, n, &settings.limits)?;
        if let Some(hold) = &settings.keep_orientation {
            hold.validate("orientation tolerance")?;
            let Start::Configuration(q) = &scenario.start else {
                return Err(bad(
                    "keep_orientation",
                    hold.keep.name(),
                    "holding the tool's orientation needs the start as a configuration \
                     (--start-conf): a start position leaves the orientation to hold open",
                ));
            };
            hold.add_factors(&mut problem, &robot, q)?;
        }
    }
    Ok(problem)
}

/// A start, goal or via-point inside an obstacle makes a reproduction impossible: the tight
/// likelihoods hold the trajectory there. (A start configuration found by IK from a start
/// position is checked after solving, in [`check_reproduction`].)
fn refuse_endpoints_in_obstacles(
    robot: &RobotModel,
    field: &crate::scene::field::Field,
    scenario: &Scenario,
) -> Result<(), ProblemError> {
    use super::{refuse_configuration_in_collision, refuse_position_in_obstacle};
    match &scenario.start {
        Start::Configuration(q) => {
            refuse_configuration_in_collision("start configuration", robot, field, q)?
        }
        Start::Position(p) => refuse_position_in_obstacle("start position", field, p)?,
    }
    match &scenario.goal {
        Some(Goal::Configuration(q)) => {
            refuse_configuration_in_collision("goal configuration", robot, field, q)?
        }
        Some(goal @ (Goal::Position(_) | Goal::Pose(_))) => {
            let p = goal
                .position()
                .expect("a position or pose goal has a position");
            refuse_position_in_obstacle("goal position", field, &p)?
        }
        None => {}
    }
    for via in &scenario.via {
        refuse_position_in_obstacle("via-point", field, &via.position)?;
    }
    Ok(())
}

/// How close a reproduction must come to its requested start and goal before it is reported as
/// missing them: 1 mm (or 1 mrad for configurations).
pub const ENDPOINT_TOLERANCE: f64 = 1e-3;

/// What a solved reproduction is checked for before anyone trusts it.
#[derive(Clone, Debug, PartialEq)]
pub struct ReproductionCheck {
    /// Largest absolute difference between the first state and the requested start (m or rad).
    pub start_residual: f64,
    /// The same at the last state for the requested goal.
    pub goal_residual: Option<f64>,
    /// Plain-language problems: a start or goal missed (out of reach?), a start inside an
    /// obstacle.
    pub warnings: Vec<String>,
}

fn max_abs_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn describe(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("({})", parts.join(", "))
}

/// Checks the solution `traj` of the reproduction of `scenario` on `problem`'s robot (and field).
pub fn check_reproduction(
    problem: &Problem,
    scenario: &Scenario,
    traj: &crate::trajectory::Trajectory,
) -> Result<ReproductionCheck, crate::robot::RobotError> {
    let robot = problem
        .robot()
        .expect("a reproduction problem always has a robot");
    let last = traj.num_states() - 1;
    let ee = |i: usize| robot.end_effector_position(traj.positions[i].as_slice());
    let mut warnings = Vec::new();
    let out_of_reach = |p: &DVector<f64>| -> String {
        match robot.reach_bound() {
            Some((origin, reach)) if (p - origin.rows(0, p.len())).norm() > reach => format!(
                "; it is {:.3} m from the robot's first joint, beyond its reach of at most {reach:.3} m",
                (p - origin.rows(0, p.len())).norm()
            ),
            _ => "; it may be out of the robot's reach or need another --seed-conf".into(),
        }
    };
    let start_residual = match &scenario.start {
        Start::Configuration(q) => max_abs_difference(traj.positions[0].as_slice(), q.as_slice()),
        Start::Position(p) => {
            let r = max_abs_difference(ee(0)?.0.as_slice(), p.as_slice());
            if r > ENDPOINT_TOLERANCE {
                warnings.push(format!(
                    "the reproduction starts {r:.4} m from the requested start position {}{}",
                    describe(p.as_slice()),
                    out_of_reach(p)
                ));
            }
            r
        }
    };
    let goal_residual = match &scenario.goal {
        None => None,
        Some(Goal::Configuration(q)) => Some(max_abs_difference(
            traj.positions[last].as_slice(),
            q.as_slice(),
        )),
        Some(goal @ (Goal::Position(_) | Goal::Pose(_))) => {
            let p = &goal
                .position()
                .expect("a position or pose goal has a position");
            let r = max_abs_difference(ee(last)?.0.as_slice(), p.as_slice());
            if r > ENDPOINT_TOLERANCE {
                warnings.push(format!(
                    "the reproduction ends {r:.4} m from the requested goal position {}{}",
                    describe(p.as_slice()),
                    out_of_reach(p)
                ));
            }
            Some(r)
        }
    };
    if let Some(field) = problem.field() {
        let c = crate::clearance::check_configuration(robot, field, traj.positions[0].as_slice())?;
        if c.min_clearance < 0.0 {
            warnings.push(format!(
                "the start is inside an obstacle: body sphere {} is {:.4} m deep at the first \
                 state (obstacle factors act on states 1..N only, so the start stays there)",
                c.min_sphere, -c.min_clearance
            ));
        }
    }
    Ok(ReproductionCheck {
        start_residual,
        goal_residual,
        warnings,
    })
}
