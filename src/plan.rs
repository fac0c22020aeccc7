//! A trajectory planned between two joint states, as GPMP2's `BatchTrajOptimize` plans it, end to
//! end: the planning problem ([`crate::problem::planning`]), the straight-line initial
//! trajectory, the solve, and the [`Report`] with its checks — what `clamp plan` runs.

use crate::environment::Environment;
use crate::error::{Error, Result};
use crate::problem::planning::{self, Boundary, PlanningSettings};
use crate::problem::{init, Problem};
use crate::report::{solve_and_report, Report};
use crate::robot::RobotModel;
use crate::solver::{Backend, Solution, SolverSettings};
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// A robot (or bare joint space), its obstacles and GPMP2's settings, ready to plan.
#[derive(Clone, Debug)]
pub struct Planner<'a> {
    /// The robot; without one the plan is in a bare joint space and cannot avoid obstacles.
    pub robot: Option<Arc<RobotModel>>,
    /// The obstacles, if any (they need a robot).
    pub environment: Option<&'a Environment>,
    /// GPMP2's planning settings.
    pub settings: PlanningSettings,
    /// The optimiser's settings.
    pub solver: SolverSettings,
}

/// One plan and everything known about it.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The factor graph that was solved.
    pub problem: Problem,
    /// The straight line the optimiser started from.
    pub initial: Trajectory,
    /// The optimiser's answer.
    pub solution: Solution,
    /// The report: optimiser numbers, checks, start and goal residuals, warnings.
    pub report: Report,
}

/// Largest absolute difference of a state (q, q̇) from a boundary; a mobile base's heading
/// compared modulo whole turns.
fn residual(q: &DVector<f64>, qd: &DVector<f64>, b: &Boundary, mobile: bool) -> f64 {
    let mut dq = q - &b.conf;
    if mobile {
        dq[2] = crate::robot::pose2::wrap_angle(dq[2]);
    }
    dq.amax().max((qd - &b.vel).amax())
}

impl<'a> Planner<'a> {
    /// GPMP2's defaults (`TrajOptimizerSetting`, [`SolverSettings::gpmp2_planning`]) for
    /// `robot`, without obstacles.
    pub fn new(robot: Option<Arc<RobotModel>>) -> Self {
        Self {
            robot,
            environment: None,
            settings: PlanningSettings::default(),
            solver: SolverSettings::gpmp2_planning(),
        }
    }

    /// Plans from `start` to `goal` with `backend`; with `cross_check`, also with the other
    /// backend. Every optimiser iteration is reported to `on_iteration`.
    pub fn run_observed(
        &self,
        start: &Boundary,
        goal: &Boundary,
        backend: Backend,
        cross_check: bool,
        on_iteration: &mut dyn FnMut(&crate::solver::Iteration),
    ) -> Result<Plan> {
        let dof = start.conf.len();
        if self.settings.total_step == 0 {
            return Err(Error::invalid("--steps must be at least 1"));
        }
        let sigma = self.settings.conf_prior_sigma;
        if !(sigma > 0.0 && sigma.is_finite()) {
            return Err(Error::invalid(format!(
                "--prior-sigma must be finite and > 0, got {sigma}"
            )));
        }
        let field = self.environment.map(|e| e.field.clone());
        let problem = match &self.robot {
            Some(robot) => {
                planning::robot_planning_problem(robot.clone(), field, start, goal, &self.settings)?
            }
            None if self.settings.workspace.any() => {
                return Err(Error::invalid(
                    "a tool goal or orientation hold needs --robot: the tool is the robot's",
                ))
            }
            None if field.is_some() => {
                return Err(Error::invalid(
                    "obstacles need --robot: its body spheres are what avoids them",
                ))
            }
            None => planning::planning_problem(start, goal, &self.settings)?,
        };
        let mobile = self.robot.as_ref().is_some_and(|r| r.planar_base());
        let line = if mobile {
            init::pose2_vector_straight_line
        } else {
            init::straight_line
        };
        let mut initial = line(
            &start.conf,
            &goal.conf,
            self.settings.total_step,
            problem.delta_t(),
        )?;
        if let (Some(robot), Some(hold)) = (&self.robot, &self.settings.workspace.keep_orientation)
        {
            hold.project_initial(robot, &mut initial)?;
        }
        let qc = self
            .settings
            .qc
            .clone()
            .unwrap_or_else(|| DMatrix::identity(dof, dof));
        let (solution, report) = solve_and_report(
            backend,
            &problem,
            &initial,
            &self.solver,
            cross_check,
            on_iteration,
            |solution| {
                let mut report = Report::new(
                    backend,
                    &self.solver,
                    self.robot.as_ref().map(|r| r.name()),
                    solution,
                );
                report.check_solution(&problem, solution, &qc)?;
                let traj = &solution.trajectory;
                let last = traj.num_states() - 1;
                report.start_residual =
                    residual(&traj.positions[0], &traj.velocities[0], start, mobile);
                report.goal_residual = Some(if self.settings.workspace.free_goal_conf {
                    // Only the goal velocity is the user's; the configuration was a seed.
                    (&traj.velocities[last] - &goal.vel).amax()
                } else {
                    residual(&traj.positions[last], &traj.velocities[last], goal, mobile)
                });
                report.check_tool(&problem, solution, &qc, &self.settings.workspace)?;
                Ok(report)
            },
        )?;
        Ok(Plan {
            problem,
            initial,
            solution,
            report,
        })
    }

    /// The goal boundary for a plan to the tool goal of `settings.workspace` from `start`: at
    /// rest at a configuration that reaches it by IK from the start configuration (the end of
    /// the straight initial trajectory; [`crate::problem::planning::WorkspaceGoals::free_goal_conf`]
    /// leaves it free for the optimiser).
    pub fn seed_goal(&self, start: &Boundary) -> Result<Boundary> {
        let (Some(robot), Some(goal)) = (&self.robot, &self.settings.workspace.goal) else {
            return Err(Error::invalid(
                "a goal needs --goal-conf, or --goal-pos / --goal-pose with --robot",
            ));
        };
        robot.check_dof("start configuration", start.conf.as_slice())?;
        let hold = self.settings.workspace.keep_orientation.as_ref();
        let q = goal.seed_configuration(robot, &start.conf, hold)?;
        Ok(Boundary::at_rest(q))
    }

    /// [`Planner::run_observed`] without watching the iterations.
    pub fn run(
        &self,
        start: &Boundary,
        goal: &Boundary,
        backend: Backend,
        cross_check: bool,
    ) -> Result<Plan> {
        self.run_observed(start, goal, backend, cross_check, &mut |_| {})
    }
}
