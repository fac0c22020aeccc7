//! Incremental replanning while the robot moves, as GPMP2's `ISAM2TrajOptimizer`: start from a
//! solved trajectory, then, as it is executed, fix the state the robot is in, change the goal,
//! move or add obstacles, add state estimates, and [`Replanner::update`] the rest of the plan.
//!
//! The part of the trajectory still to run is the *remaining horizon*: support states
//! k..=N, where k is the state fixed last ([`Replanner::fix_state`], [`Replanner::fix_state_at`];
//! 0 before any fix, the plan's start). Two backends answer it:
//!
//! - [`Backend::Gtsam`]: GTSAM's ISAM2 holds the whole graph of the plan (states 0..=N) and takes
//!   only the changes: priors on the fixed state, the new goal priors in place of the old, the
//!   obstacle factors of states ≥ k on the new field in place of the old ones, estimate priors.
//!   Its update relinearises and re-eliminates the part of the Bayes tree the changes touch, and
//!   further updates run until the error settles.
//! - [`Backend::Rust`]: a batch solve of the remaining horizon alone (GPMP2's planning graph from
//!   the fixed state to the goal, N − k intervals), warm-started from the current trajectory.
//!
//! Both answer the same optimisation problem on the remaining horizon: the fixed state cuts the
//! chain, so the states before it have no say in the states after. They agree to the solver's
//! tolerances (tests/replan.rs).
//!
//! **Time t between support states** ([`Replanner::state_index_at`]): a robot at time t is on
//! its way to support state k = ⌈t/Δt⌉, and the interval it is in is already being executed, so
//! state k is the one fixed — at the current plan's state ([`Replanner::fix_state_at`]) or at
//! a measured one ([`Replanner::fix_state`]) — and the plan changes from t_k = k·Δt on. A t
//! within 10⁻⁹·Δt of a support time is that support time.

use crate::environment::Environment;
use crate::error::{Error, Result};
#[cfg(feature = "gtsam")]
use crate::factors::obstacle::{ObstacleSdfFactor, ObstacleSdfFactorGp};
use crate::problem::planning::{self, Boundary, PlanningSettings};
use crate::problem::{Factor, JointPrior, Problem, StateVariable};
use crate::robot::RobotModel;
use crate::scene::field::Field;
use crate::solver::{Backend, Solution, SolverSettings};
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// A measured state the plan should pass near (GPMP2's `addStateEstimate`; with `vel` `None`,
/// `addPoseEstimate`): Gaussian priors of standard deviation `conf_sigma` on q and `vel_sigma` on
/// q̇ of support state `state`.
#[derive(Clone, Debug, PartialEq)]
pub struct StateEstimate {
    /// The support state it is of; at least the fixed state (the past is not replanned).
    pub state: usize,
    /// The estimated configuration.
    pub conf: DVector<f64>,
    /// σ of the configuration estimate (rad or m).
    pub conf_sigma: f64,
    /// The estimated velocity, if measured.
    pub vel: Option<DVector<f64>>,
    /// σ of the velocity estimate (per second).
    pub vel_sigma: f64,
}

/// What replanning adds to GPMP2's planning and optimiser settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplanSettings {
    /// ISAM2's relinearisation threshold: a variable is relinearised when its update moves it by
    /// more than this (rad, rad/s). GPMP2's `ISAM2TrajOptimizer` uses 10⁻³; smaller follows
    /// the batch optimum more closely, at the price of relinearising more.
    pub relinearize_threshold: f64,
}

impl Default for ReplanSettings {
    fn default() -> Self {
        Self {
            relinearize_threshold: 1e-3,
        }
    }
}

/// One replanning answer.
#[derive(Clone, Debug)]
pub struct Replan {
    /// k: the support state the remaining horizon starts at (fixed).
    pub from_state: usize,
    /// The optimiser's answer over the remaining horizon: states k..=N, the first at time 0
    /// (add k·Δt for the plan's time); its errors are those of the remaining-horizon problem
    /// ([`Replanner::remaining_problem`]), whichever backend solved it.
    pub solution: Solution,
    /// The whole trajectory now: states 0..k as before, k..=N replanned.
    pub trajectory: Trajectory,
    /// Where the update started: the trajectory's states k..=N before it, the fixed state in
    /// place of state k ([`Replanner::warm_start`]).
    pub warm_start: Trajectory,
}

/// Which ISAM2 factors a change replaces.
#[cfg(feature = "gtsam")]
#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    /// The goal's priors.
    Goal,
    /// The priors fixing this state.
    Fix(usize),
    /// An obstacle factor whose earliest state is this one.
    Obstacle(usize),
    /// Everything no change replaces (GP priors, the start, limits, estimates).
    Kept,
}

/// The ISAM2 session of [`Backend::Gtsam`] and the role of every factor it holds.
#[cfg(feature = "gtsam")]
struct Isam {
    session: cxx::UniquePtr<crate::ffi::replan::Isam2Session>,
    /// (role, ISAM2 index) of every factor held.
    held: Vec<(Role, usize)>,
}

#[cfg(feature = "gtsam")]
impl std::fmt::Debug for Isam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Isam")
            .field("factors", &self.held.len())
            .finish()
    }
}

/// Changes made since the last update, for the incremental backend.
#[derive(Clone, Debug, Default)]
struct Pending {
    fix: bool,
    goal: bool,
    field: bool,
    estimates: Vec<StateEstimate>,
}

/// A plan being executed and replanned (module docs).
#[derive(Debug)]
pub struct Replanner {
    robot: Option<Arc<RobotModel>>,
    field: Option<Arc<Field>>,
    settings: PlanningSettings,
    solver: SolverSettings,
    replan: ReplanSettings,
    backend: Backend,
    trajectory: Trajectory,
    goal: Boundary,
    fixed_state: usize,
    fixed: Boundary,
    estimates: Vec<StateEstimate>,
    pending: Pending,
    #[cfg(feature = "gtsam")]
    isam: Option<Isam>,
}

fn state_of(traj: &Trajectory, i: usize) -> Boundary {
    Boundary {
        conf: traj.positions[i].clone(),
        vel: traj.velocities[i].clone(),
    }
}

fn check_state(what: &str, b: &Boundary, dof: usize) -> Result<()> {
    for (part, v) in [("configuration", &b.conf), ("velocity", &b.vel)] {
        if v.len() != dof {
            return Err(Error::invalid(format!(
                "{what}: the {part} has {} values, the robot {dof} joints",
                v.len()
            )));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(Error::invalid(format!(
                "{what}: the {part} has a non-finite value"
            )));
        }
    }
    Ok(())
}

impl Replanner {
    /// Starts replanning `trajectory` (a solved plan, or any trajectory to follow) for `robot`
    /// among the obstacles of `environment`, with GPMP2's `settings` and the optimiser's
    /// `solver` settings. The trajectory gives N, Δt (`settings.total_step` and `total_time` are
    /// taken from it), the start (its first state, fixed) and the goal (its last state). With
    /// [`Backend::Gtsam`] the whole planning graph is loaded into ISAM2 here, linearised at the
    /// trajectory, so that later updates only pay for what changes.
    pub fn new(
        robot: Option<Arc<RobotModel>>,
        environment: Option<&Environment>,
        settings: PlanningSettings,
        solver: SolverSettings,
        trajectory: Trajectory,
        backend: Backend,
    ) -> Result<Self> {
        Self::with_settings(
            robot,
            environment,
            settings,
            solver,
            ReplanSettings::default(),
            trajectory,
            backend,
        )
    }

    /// [`Replanner::new`] with replanning's own settings.
    pub fn with_settings(
        robot: Option<Arc<RobotModel>>,
        environment: Option<&Environment>,
        settings: PlanningSettings,
        solver: SolverSettings,
        replan: ReplanSettings,
        trajectory: Trajectory,
        backend: Backend,
    ) -> Result<Self> {
        solver.validate()?;
        if !(replan.relinearize_threshold > 0.0 && replan.relinearize_threshold.is_finite()) {
            return Err(Error::invalid(format!(
                "relinearize_threshold must be finite and > 0, got {}",
                replan.relinearize_threshold
            )));
        }
        let states = trajectory.num_states();
        if states < 2 {
            return Err(Error::invalid(format!(
                "a trajectory to replan needs at least 2 support states, got {states}"
            )));
        }
        if let Some(robot) = &robot {
            if robot.planar_base() {
                return Err(Error::invalid(format!(
                    "robot {} stands on a mobile base, which replanning does not support yet; plan it again with `clamp plan` (docs/mobile.md)",
                    robot.name()
                )));
            }
            if robot.dof() != trajectory.dof() {
                return Err(Error::invalid(format!(
                    "the trajectory has {} joints, robot {} has {}",
                    trajectory.dof(),
                    robot.name(),
                    robot.dof()
                )));
            }
        }
        let field = environment.map(|e| e.field.clone());
        if field.is_some() && robot.is_none() {
            return Err(Error::invalid(
                "obstacles need a robot: its body spheres are what avoids them",
            ));
        }
        let n = states - 1;
        let settings = PlanningSettings {
            total_step: n,
            total_time: trajectory.delta_t * n as f64,
            ..settings
        };
        let start = state_of(&trajectory, 0);
        let goal = state_of(&trajectory, n);
        let mut replanner = Self {
            robot,
            field,
            settings,
            solver,
            replan,
            backend,
            trajectory,
            goal,
            fixed_state: 0,
            fixed: start,
            estimates: Vec::new(),
            pending: Pending::default(),
            #[cfg(feature = "gtsam")]
            isam: None,
        };
        replanner.start_backend()?;
        Ok(replanner)
    }

    /// The trajectory as it stands: the original, or the last update's.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The goal the plan ends at.
    pub fn goal(&self) -> &Boundary {
        &self.goal
    }

    /// The backend that answers [`Replanner::update`].
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// k: the support state fixed last, where the remaining horizon starts.
    pub fn fixed_state(&self) -> usize {
        self.fixed_state
    }

    /// The planning settings (with N and the duration of the whole trajectory).
    pub fn settings(&self) -> &PlanningSettings {
        &self.settings
    }

    /// The optimiser's settings.
    pub fn solver_settings(&self) -> &SolverSettings {
        &self.solver
    }

    /// Replanning's own settings (ISAM2's relinearisation threshold).
    pub fn replan_settings(&self) -> &ReplanSettings {
        &self.replan
    }

    /// The support state fixed for a robot at time `t` seconds from the trajectory's start:
    /// k = ⌈t/Δt⌉, the state it is moving towards (module docs). Refused when t is negative or
    /// not a number, or when k = N: at the goal's interval nothing remains to replan.
    pub fn state_index_at(&self, t: f64) -> Result<usize> {
        let dt = self.trajectory.delta_t;
        let n = self.settings.total_step;
        if !(t >= 0.0 && t.is_finite()) {
            return Err(Error::invalid(format!(
                "--at: the time must be finite and >= 0 seconds, got {t}"
            )));
        }
        let k = (t / dt - 1e-9).ceil().max(0.0);
        if k >= n as f64 {
            return Err(Error::invalid(format!(
                "--at {t}: the robot is then in the last interval (the trajectory ends at {:.6} s, \
                 Δt = {dt} s), so nothing remains to replan; give a time before {:.6} s",
                n as f64 * dt,
                (n - 1) as f64 * dt
            )));
        }
        Ok(k as usize)
    }

    /// Fixes the state the robot is heading to at time `t` ([`Replanner::state_index_at`]) at
    /// the current trajectory's value of it; returns its index.
    pub fn fix_state_at(&mut self, t: f64) -> Result<usize> {
        let k = self.state_index_at(t)?;
        let state = state_of(&self.trajectory, k);
        self.fix_state(k, state)?;
        Ok(k)
    }

    /// Fixes support state `state` at `value` (a measured or commanded state; GPMP2's
    /// `fixConfigAndVel`) with the start priors' σ: the remaining horizon now starts there.
    /// Refused before the state fixed last (the robot does not move back in time) and at N.
    pub fn fix_state(&mut self, state: usize, value: Boundary) -> Result<()> {
        let n = self.settings.total_step;
        if state >= n {
            return Err(Error::invalid(format!(
                "fixed state {state}: the trajectory's last support state is {n}, so a fixed \
                 state must be below it"
            )));
        }
        if state < self.fixed_state {
            return Err(Error::invalid(format!(
                "fixed state {state}: state {} is already fixed, and a later replanning cannot \
                 start before it",
                self.fixed_state
            )));
        }
        check_state("fixed state", &value, self.trajectory.dof())?;
        self.fixed_state = state;
        self.fixed = value;
        self.pending.fix = true;
        Ok(())
    }

    /// Changes the goal (GPMP2's `changeGoalConfigAndVel`).
    pub fn change_goal(&mut self, goal: Boundary) -> Result<()> {
        check_state("goal", &goal, self.trajectory.dof())?;
        self.goal = goal;
        self.pending.goal = true;
        Ok(())
    }

    /// Replaces the obstacles (moved, added or removed ones: the environment's new field), from
    /// the fixed state on; `None` removes them.
    pub fn set_environment(&mut self, environment: Option<&Environment>) -> Result<()> {
        self.set_field(environment.map(|e| e.field.clone()))
    }

    /// [`Replanner::set_environment`] with the field itself.
    pub fn set_field(&mut self, field: Option<Arc<Field>>) -> Result<()> {
        if field.is_some() && self.robot.is_none() {
            return Err(Error::invalid(
                "obstacles need a robot: its body spheres are what avoids them",
            ));
        }
        self.field = field;
        self.pending.field = true;
        Ok(())
    }

    /// Adds a state estimate (GPMP2's `addStateEstimate` / `addPoseEstimate`) on a state at or
    /// after the fixed one.
    pub fn add_state_estimate(&mut self, estimate: StateEstimate) -> Result<()> {
        let n = self.settings.total_step;
        let dof = self.trajectory.dof();
        if estimate.state > n || estimate.state < self.fixed_state {
            return Err(Error::invalid(format!(
                "state estimate: state {} is outside the remaining horizon {}..={n}",
                estimate.state, self.fixed_state
            )));
        }
        let vel = estimate.vel.clone().unwrap_or_else(|| DVector::zeros(dof));
        check_state(
            "state estimate",
            &Boundary {
                conf: estimate.conf.clone(),
                vel,
            },
            dof,
        )?;
        for (what, sigma) in [
            ("conf_sigma", estimate.conf_sigma),
            ("vel_sigma", estimate.vel_sigma),
        ] {
            if !(sigma > 0.0 && sigma.is_finite()) {
                return Err(Error::invalid(format!(
                    "state estimate: {what} must be finite and > 0, got {sigma}"
                )));
            }
        }
        self.pending.estimates.push(estimate.clone());
        self.estimates.push(estimate);
        Ok(())
    }

    /// GPMP2's planning graph over the remaining horizon: from the fixed state (start priors)
    /// to the goal, N − k intervals of the trajectory's Δt, the obstacle factors on the current
    /// field, limits and self-collision as configured, and the estimates on its states. This is
    /// the problem both backends answer; its state 0 is support state k.
    pub fn remaining_problem(&self) -> Result<Problem> {
        let k = self.fixed_state;
        let steps = self.settings.total_step - k;
        let settings = PlanningSettings {
            total_step: steps,
            total_time: steps as f64 * self.trajectory.delta_t,
            ..self.settings.clone()
        };
        let mut problem = match &self.robot {
            Some(robot) => planning::robot_planning_problem(
                robot.clone(),
                self.field.clone(),
                &self.fixed,
                &self.goal,
                &settings,
            ),
            None => planning::planning_problem(&self.fixed, &self.goal, &settings),
        }
        .map_err(|e| Error::from(e).context(format!("replanning from support state {k}")))?;
        for e in self.estimates.iter().filter(|e| e.state >= k) {
            for factor in estimate_factors(e, e.state - k) {
                problem.add(factor)?;
            }
        }
        Ok(problem)
    }

    /// The current trajectory's states k..=N, the fixed state in place of state k: where the
    /// remaining horizon's solve starts.
    pub fn warm_start(&self) -> Result<Trajectory> {
        let k = self.fixed_state;
        let mut positions = self.trajectory.positions[k..].to_vec();
        let mut velocities = self.trajectory.velocities[k..].to_vec();
        positions[0] = self.fixed.conf.clone();
        velocities[0] = self.fixed.vel.clone();
        Ok(Trajectory::new(
            self.trajectory.delta_t,
            positions,
            velocities,
        )?)
    }

    /// Replans the remaining horizon with every change made since the last update (GPMP2's
    /// `update`); the replanned states become the current trajectory. After an error the
    /// trajectory is unchanged; on the GTSAM backend ISAM2 may hold part of the changes, so
    /// start a new `Replanner` from [`Replanner::trajectory`] to go on.
    pub fn update(&mut self) -> Result<Replan> {
        let problem = self.remaining_problem()?;
        let warm = self.warm_start()?;
        let solution = match self.backend {
            Backend::Rust => crate::solver::solve(Backend::Rust, &problem, &warm, &self.solver)
                .map_err(|e| Error::from(e).context("--backend rust"))?,
            Backend::Gtsam => self.update_isam(&problem, &warm)?,
        };
        self.pending = Pending::default();
        let k = self.fixed_state;
        let mut positions = self.trajectory.positions[..k].to_vec();
        let mut velocities = self.trajectory.velocities[..k].to_vec();
        positions.extend(solution.trajectory.positions.iter().cloned());
        velocities.extend(solution.trajectory.velocities.iter().cloned());
        self.trajectory = Trajectory::new(self.trajectory.delta_t, positions, velocities)?;
        Ok(Replan {
            from_state: k,
            solution,
            trajectory: self.trajectory.clone(),
            warm_start: warm,
        })
    }

    /// The report of `replan`, the last [`Replanner::update`]'s answer: the optimiser's numbers
    /// and the checks (clearance among the current obstacles, self-collision, limits) of the
    /// remaining horizon, the residuals at the fixed state and the goal, and with `cross_check`
    /// a batch solve of the remaining horizon by the other backend from the same warm start
    /// compared with it.
    pub fn report(&self, replan: &Replan, cross_check: bool) -> Result<crate::report::Report> {
        let problem = self.remaining_problem()?;
        let solution = &replan.solution;
        let mut report = crate::report::Report::new(
            self.backend,
            &self.solver,
            self.robot.as_ref().map(|r| r.name()),
            solution,
        );
        if self.backend == Backend::Gtsam {
            // ISAM2's updates are Gauss-Newton steps, whatever the batch optimiser setting.
            report.optimizer = "isam2";
        }
        let dof = self.trajectory.dof();
        let qc = self
            .settings
            .qc
            .clone()
            .unwrap_or_else(|| DMatrix::identity(dof, dof));
        report.check_solution(&problem, solution, &qc)?;
        let traj = &solution.trajectory;
        let last = traj.num_states() - 1;
        let residual = |i: usize, b: &Boundary| {
            (&traj.positions[i] - &b.conf)
                .amax()
                .max((&traj.velocities[i] - &b.vel).amax())
        };
        report.start_residual = residual(0, &self.fixed);
        report.goal_residual = Some(residual(last, &self.goal));
        if cross_check {
            report.cross_check(
                self.backend,
                &problem,
                &replan.warm_start,
                &self.solver,
                solution,
                &mut |_| {},
            )?;
        }
        Ok(report)
    }

    /// The whole graph's factors for states 0..=N, as GPMP2's `initFactorGraph` builds them.
    #[cfg(feature = "gtsam")]
    fn whole_problem(&self) -> Result<Problem> {
        let start = state_of(&self.trajectory, 0);
        Ok(match &self.robot {
            Some(robot) => planning::robot_planning_problem(
                robot.clone(),
                self.field.clone(),
                &start,
                &self.goal,
                &self.settings,
            )?,
            None => planning::planning_problem(&start, &self.goal, &self.settings)?,
        })
    }

    /// An empty problem over states 0..=N with the current field: the container of an update's
    /// new factors.
    #[cfg(feature = "gtsam")]
    fn empty_problem(&self) -> Result<Problem> {
        let n = self.settings.total_step;
        let dt = self.trajectory.delta_t;
        let mut problem = match &self.robot {
            Some(robot) => Problem::for_robot(robot.clone(), n, dt)?,
            None => Problem::new(self.trajectory.dof(), n, dt)?,
        };
        if let Some(field) = &self.field {
            problem.set_field(field.clone())?;
        }
        Ok(problem)
    }

    #[cfg(feature = "gtsam")]
    fn start_backend(&mut self) -> Result<()> {
        if self.backend != Backend::Gtsam {
            return Ok(());
        }
        let problem = self.whole_problem()?;
        let n = self.settings.total_step;
        let roles: Vec<Role> = problem
            .factors()
            .iter()
            .map(|f| match f {
                Factor::JointPrior(p) if p.state == n => Role::Goal,
                Factor::ObstacleSdfFactor(o) => Role::Obstacle(o.state),
                Factor::ObstacleSdfFactorGp(o) => Role::Obstacle(o.from_state),
                _ => Role::Kept,
            })
            .collect();
        let builder = crate::solver::gtsam::graph_builder(&problem, Some(&self.trajectory))?;
        let mut session = crate::ffi::replan::new_isam2_session(
            problem.dof(),
            problem.num_states(),
            self.replan.relinearize_threshold,
        )
        .map_err(isam_err)?;
        // One update loads the graph and its elimination at the trajectory; the optimisation
        // waits for the first replanning.
        let out = session
            .pin_mut()
            .update(&builder, &[], 1, 0.0, 0.0)
            .map_err(isam_err)?;
        let held = roles.into_iter().zip(out.new_factor_indices).collect();
        self.isam = Some(Isam { session, held });
        Ok(())
    }

    #[cfg(not(feature = "gtsam"))]
    fn start_backend(&mut self) -> Result<()> {
        match self.backend {
            Backend::Rust => Ok(()),
            Backend::Gtsam => Err(unavailable()),
        }
    }

    #[cfg(not(feature = "gtsam"))]
    fn update_isam(&mut self, _problem: &Problem, _warm: &Trajectory) -> Result<Solution> {
        Err(unavailable())
    }

    /// Sends the pending changes to ISAM2 and iterates; the answer's errors are the remaining
    /// horizon's (`problem`), as the Rust backend reports them.
    #[cfg(feature = "gtsam")]
    fn update_isam(&mut self, problem: &Problem, warm: &Trajectory) -> Result<Solution> {
        let started = std::time::Instant::now();
        let k = self.fixed_state;
        let n = self.settings.total_step;
        let mut delta = self.empty_problem()?;
        let mut roles = Vec::new();
        let mut replaced: Vec<Role> = Vec::new();
        let mut add = |delta: &mut Problem, role, factor| -> Result<()> {
            delta.add(factor)?;
            roles.push(role);
            Ok(())
        };
        if self.pending.fix {
            replaced.push(Role::Fix(k));
            for (variable, mean) in [
                (StateVariable::Position, &self.fixed.conf),
                (StateVariable::Velocity, &self.fixed.vel),
            ] {
                let sigma = match variable {
                    StateVariable::Position => self.settings.conf_prior_sigma,
                    StateVariable::Velocity => self.settings.vel_prior_sigma,
                };
                add(
                    &mut delta,
                    Role::Fix(k),
                    Factor::JointPrior(JointPrior {
                        state: k,
                        variable,
                        mean: mean.clone(),
                        sigma,
                    }),
                )?;
            }
        }
        if self.pending.goal {
            replaced.push(Role::Goal);
            for (variable, mean, sigma) in [
                (
                    StateVariable::Position,
                    &self.goal.conf,
                    self.settings.conf_prior_sigma,
                ),
                (
                    StateVariable::Velocity,
                    &self.goal.vel,
                    self.settings.vel_prior_sigma,
                ),
            ] {
                add(
                    &mut delta,
                    Role::Goal,
                    Factor::JointPrior(JointPrior {
                        state: n,
                        variable,
                        mean: mean.clone(),
                        sigma,
                    }),
                )?;
            }
        }
        let field_changed = self.pending.field;
        if field_changed && self.field.is_some() {
            let s = &self.settings;
            let dof = self.trajectory.dof();
            let qc = s.qc.clone().unwrap_or_else(|| DMatrix::identity(dof, dof));
            for state in k..=n {
                add(
                    &mut delta,
                    Role::Obstacle(state),
                    Factor::ObstacleSdfFactor(ObstacleSdfFactor {
                        state,
                        epsilon: s.epsilon,
                        cost_sigma: s.cost_sigma,
                    }),
                )?;
            }
            let dt = self.trajectory.delta_t;
            for from_state in k..n {
                for j in 1..=s.obs_check_inter {
                    let tau = j as f64 * dt / (s.obs_check_inter + 1) as f64;
                    add(
                        &mut delta,
                        Role::Obstacle(from_state),
                        Factor::ObstacleSdfFactorGp(ObstacleSdfFactorGp {
                            from_state,
                            tau,
                            epsilon: s.epsilon,
                            cost_sigma: s.cost_sigma,
                            qc: qc.clone(),
                        }),
                    )?;
                }
            }
        }
        for e in &self.pending.estimates {
            for factor in estimate_factors(e, e.state) {
                add(&mut delta, Role::Kept, factor)?;
            }
        }
        let isam = self
            .isam
            .as_mut()
            .ok_or_else(|| Error::invalid("the ISAM2 session was not started"))?;
        let goes = |role: &Role| {
            replaced.contains(role)
                || (field_changed && matches!(role, Role::Obstacle(s) if *s >= k))
        };
        let remove: Vec<usize> = isam
            .held
            .iter()
            .filter(|(role, _)| goes(role))
            .map(|(_, index)| *index)
            .collect();
        let builder = crate::solver::gtsam::graph_builder(&delta, None)?;
        let s = &self.solver;
        let out = isam
            .session
            .pin_mut()
            .update(
                &builder,
                &remove,
                s.max_iterations,
                s.relative_error_tol,
                s.absolute_error_tol,
            )
            .map_err(isam_err)?;
        isam.held.retain(|(role, _)| !goes(role));
        isam.held.extend(
            roles
                .into_iter()
                .zip(out.new_factor_indices.iter().copied()),
        );
        let solve_ms = started.elapsed().as_secs_f64() * 1e3;
        let dof = problem.dof();
        let states = |flat: &[f64]| {
            flat.chunks(dof)
                .skip(k)
                .map(DVector::from_column_slice)
                .collect::<Vec<_>>()
        };
        let trajectory = Trajectory::new(
            self.trajectory.delta_t,
            states(&out.positions),
            states(&out.velocities),
        )?;
        let initial_error = crate::solver::rust::errors_at(problem, warm)?
            .values()
            .sum();
        let errors = crate::solver::rust::errors_at(problem, &trajectory)?;
        let final_error = errors.values().sum();
        let solution = Solution {
            trajectory,
            iterations: out.iterations,
            initial_error,
            final_error,
            errors,
            solve_ms,
        };
        if !solution.final_error.is_finite()
            || solution
                .trajectory
                .positions
                .iter()
                .chain(&solution.trajectory.velocities)
                .any(|v| v.iter().any(|x| !x.is_finite()))
        {
            return Err(crate::solver::SolverError::NonFinite(
                "ISAM2's estimate is not finite".into(),
            )
            .into());
        }
        Ok(solution)
    }
}

/// Why the GTSAM backend cannot replan in a build without the `gtsam` feature.
#[cfg(not(feature = "gtsam"))]
fn unavailable() -> Error {
    crate::solver::SolverError::Unavailable(
        "incremental replanning on ISAM2 needs the `gtsam` feature: use --backend rust (a \
         warm-started solve of the remaining horizon), or rebuild with default features"
            .into(),
    )
    .into()
}

#[cfg(feature = "gtsam")]
fn isam_err(e: cxx::Exception) -> Error {
    Error::from(crate::solver::SolverError::Gtsam(e.what().to_string()))
}

/// The priors of `estimate`, on support state `state` of the problem they join.
fn estimate_factors(estimate: &StateEstimate, state: usize) -> Vec<Factor> {
    let mut factors = vec![Factor::JointPrior(JointPrior {
        state,
        variable: StateVariable::Position,
        mean: estimate.conf.clone(),
        sigma: estimate.conf_sigma,
    })];
    if let Some(vel) = &estimate.vel {
        factors.push(Factor::JointPrior(JointPrior {
            state,
            variable: StateVariable::Velocity,
            mean: vel.clone(),
            sigma: estimate.vel_sigma,
        }));
    }
    factors
}
