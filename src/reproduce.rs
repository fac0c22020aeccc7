//! A learned skill reproduced by a robot in a new situation, end to end: the reproduction problem
//! (CLAMP's factor graph, [`crate::problem::reproduction`]), its initial trajectory, the solve,
//! the [`Report`] with its checks and, on request, the other backend's cross-check and the
//! pre-execution check of `clamp check` — what `clamp reproduce`, each scenario of a batch and
//! the demo's scenes run.
//!
//! ```no_run
//! # fn main() -> clamp::error::Result<()> {
//! use clamp::prelude::*;
//! let skill = Skill::load("box_closing.skill.json".as_ref())?;
//! let robot = std::sync::Arc::new(clamp::robot::builtin::builtin("jaco2")?);
//! let scenario = Scenario {
//!     start: Start::Position(nalgebra::DVector::from_row_slice(&[0.2054, -0.4722, 0.2625])),
//!     goal: None,
//!     via: Vec::new(),
//! };
//! let reproduction = Reproducer::new(&skill, robot).run(&scenario, &RunOptions::default())?;
//! println!("{} iterations", reproduction.report.iterations);
//! # Ok(()) }
//! ```

use crate::check::{check_trajectory, CheckReport, CheckSettings};
use crate::environment::Environment;
use crate::error::{Error, Result};
use crate::problem::init::{self, TrackingSettings};
use crate::problem::reproduction::{reproduction_problem, ReproductionSettings, Scenario};
use crate::problem::Problem;
use crate::report::{solve_and_report, Report};
use crate::robot::RobotModel;
use crate::skill::Skill;
use crate::solver::{Backend, Solution, SolverSettings};
use crate::trajectory::Trajectory;
use nalgebra::DVector;
use std::sync::Arc;

/// Where the optimiser starts.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Initialization {
    /// Prior tracking (the default): damped least-squares IK along the learned mean, shifted to
    /// the new start (and onto a goal position), seeded at `seed` (all joints 0 without one).
    #[default]
    Track,
    /// Prior tracking seeded at this configuration.
    TrackFrom(DVector<f64>),
    /// GPMP2's straight line in joint space between two configurations.
    Straight {
        /// The first state's configuration.
        from: DVector<f64>,
        /// The last state's configuration.
        to: DVector<f64>,
    },
}

/// How one reproduction runs.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// The solver backend.
    pub backend: Backend,
    /// Where the optimiser starts.
    pub initialization: Initialization,
    /// Also solve with the other backend and report how far the answers are apart.
    pub cross_check: bool,
    /// Also run the pre-execution check (exact collisions against the environment's scene,
    /// limits, the success score) with these settings.
    pub check: Option<CheckSettings>,
}

impl Default for RunOptions {
    /// The default backend (GTSAM), prior tracking, no cross-check, no pre-execution
    /// check.
    fn default() -> Self {
        Self {
            backend: Backend::default(),
            initialization: Initialization::Track,
            cross_check: false,
            check: None,
        }
    }
}

/// A skill, a robot and its obstacles, ready to reproduce the skill in scenarios.
#[derive(Clone, Debug)]
pub struct Reproducer<'a> {
    /// The learned skill.
    pub skill: &'a Skill,
    /// The robot whose end effector reproduces it.
    pub robot: Arc<RobotModel>,
    /// The obstacles, if any.
    pub environment: Option<&'a Environment>,
    /// CLAMP's reproduction settings (smoothness, likelihood σ, obstacle, self-collision and
    /// limit factors).
    pub settings: ReproductionSettings,
    /// The optimiser's settings.
    pub solver: SolverSettings,
}

/// One reproduction and everything known about it.
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// The factor graph that was solved.
    pub problem: Problem,
    /// The trajectory the optimiser started from.
    pub initial: Trajectory,
    /// The optimiser's answer.
    pub solution: Solution,
    /// The report: optimiser numbers, checks along the solution, warnings.
    pub report: Report,
    /// The pre-execution check, when [`RunOptions::check`] asked for it.
    pub check: Option<CheckReport>,
}

impl<'a> Reproducer<'a> {
    /// `skill` on `robot` without obstacles, with CLAMP's reproduction settings and the default
    /// (corrected) optimiser.
    pub fn new(skill: &'a Skill, robot: Arc<RobotModel>) -> Self {
        Self {
            skill,
            robot,
            environment: None,
            settings: ReproductionSettings::default(),
            solver: SolverSettings::corrected(),
        }
    }

    /// The same with obstacles.
    pub fn with_environment(mut self, environment: &'a Environment) -> Self {
        self.environment = Some(environment);
        self
    }

    /// The reproduction problem of `scenario`.
    pub fn problem(&self, scenario: &Scenario) -> Result<Problem> {
        Ok(reproduction_problem(
            self.skill,
            self.robot.clone(),
            self.environment.map(|e| e.field.clone()),
            scenario,
            &self.settings,
        )?)
    }

    /// The initial trajectory of `scenario` for `problem`.
    pub fn initial(
        &self,
        scenario: &Scenario,
        initialization: &Initialization,
    ) -> Result<Trajectory> {
        let n = self.robot.dof();
        let seed = match initialization {
            Initialization::Straight { from, to } => {
                for (what, q) in [("from", from), ("to", to)] {
                    if q.len() != n {
                        return Err(Error::invalid(format!(
                            "the straight-line initialisation's {what} configuration has {} \
                             values, robot {} has {n} joints",
                            q.len(),
                            self.robot.name()
                        )));
                    }
                }
                return Ok(init::straight_line(
                    from,
                    to,
                    self.skill.num_intervals(),
                    self.skill.delta_t(),
                )?);
            }
            Initialization::Track => None,
            Initialization::TrackFrom(seed) => Some(seed),
        };
        Ok(init::track_skill(
            self.skill,
            &self.robot,
            scenario,
            seed,
            &TrackingSettings::default(),
        )?)
    }

    /// Reproduces the skill in `scenario`.
    pub fn run(&self, scenario: &Scenario, options: &RunOptions) -> Result<Reproduction> {
        self.run_observed(scenario, options, &mut |_| {})
    }

    /// [`Reproducer::run`], reporting every optimiser iteration to `on_iteration` (both solves
    /// with a cross-check).
    pub fn run_observed(
        &self,
        scenario: &Scenario,
        options: &RunOptions,
        on_iteration: &mut dyn FnMut(&crate::solver::Iteration),
    ) -> Result<Reproduction> {
        let problem = self.problem(scenario)?;
        let initial = self.initial(scenario, &options.initialization)?;
        let (solution, mut report) = solve_and_report(
            options.backend,
            &problem,
            &initial,
            &self.solver,
            options.cross_check,
            on_iteration,
            |solution| {
                Report::reproduction(
                    options.backend,
                    &self.solver,
                    &problem,
                    scenario,
                    solution,
                    self.settings.qc,
                )
            },
        )?;
        report
            .warnings
            .extend(self.skill.warnings().iter().map(|w| format!("skill: {w}")));
        if self.settings.keep_orientation.is_some() {
            let goals = crate::problem::planning::WorkspaceGoals {
                keep_orientation: self.settings.keep_orientation,
                ..Default::default()
            };
            let qc =
                nalgebra::DMatrix::identity(self.robot.dof(), self.robot.dof()) * self.settings.qc;
            report.check_tool(&problem, &solution, &qc, &goals)?;
        }
        let check = match &options.check {
            None => None,
            Some(settings) => Some(check_trajectory(
                &self.robot,
                &solution.trajectory,
                self.environment.and_then(|e| e.scene.as_ref()),
                Some(self.skill),
                settings,
            )?),
        };
        Ok(Reproduction {
            problem,
            initial,
            solution,
            report,
            check,
        })
    }
}
