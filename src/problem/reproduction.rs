//! CLAMP's reproduction problem (its `reproduceTraj`): the learned skill reproduced by a robot in
//! a new scenario. For every interval a constant-velocity GP prior in joint space (Qc) and the
//! learned workspace prior (Φ_i, u_i, Q_i); at state 0 the skill's start prior (μ₀, Q₀) and the
//! start likelihood (a joint prior or a workspace position prior, σ_fix); at state N the optional
//! goal; via-points as workspace position priors at the support state nearest their time.

use super::{
    Factor, GaussianProcessPriorLinear, JointPrior, LearnedWorkspacePrior, Problem, ProblemError,
    StateVariable, WorkspacePositionPrior, WorkspaceStatePrior,
};
use crate::robot::RobotModel;
use crate::skill::Skill;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// Where the reproduction starts: a joint configuration, or an end-effector position.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    Configuration(DVector<f64>),
    Position(DVector<f64>),
}

/// Where it must end, if anywhere in particular.
#[derive(Clone, Debug, PartialEq)]
pub enum Goal {
    Configuration(DVector<f64>),
    Position(DVector<f64>),
}

/// An end-effector position the reproduction must pass at time `time` (seconds).
#[derive(Clone, Debug, PartialEq)]
pub struct ViaPoint {
    pub time: f64,
    pub position: DVector<f64>,
}

/// The new situation.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub start: Start,
    pub goal: Option<Goal>,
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
}

impl Default for ReproductionSettings {
    fn default() -> Self {
        Self {
            qc: 1.0,
            fix_sigma: 1e-6,
            epsilon: 0.05,
            cost_sigma: 0.05,
            obs_check_inter: 0,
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
    let n = skill.num_intervals();
    let dof = robot.dof();
    let mut problem = Problem::for_robot(robot, n, skill.delta_t())?;
    let qc = DMatrix::identity(dof, dof) * settings.qc;
    for (i, interval) in skill.intervals().iter().enumerate() {
        problem.add(Factor::GaussianProcessPriorLinear(
            GaussianProcessPriorLinear {
                from_state: i,
                qc: qc.clone(),
            },
        ))?;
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
        Factor::WorkspacePositionPrior(WorkspacePositionPrior {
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
        problem.set_field(field)?;
        let (inter, epsilon, cost_sigma) = (
            settings.obs_check_inter,
            settings.epsilon,
            settings.cost_sigma,
        );
        problem.add_obstacle_factors(1..=n, inter, epsilon, cost_sigma, &qc)?;
    }
    Ok(problem)
}
