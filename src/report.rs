//! The report of one solve (what `--report` writes and `--json` prints): the optimiser's
//! numbers, the errors by factor kind, and what the solution was checked for before anyone
//! trusts it — clearance from the obstacles along a dense GP interpolation, the robot's own
//! collision shapes against each other, its joint and velocity limits, the start and goal
//! residuals — with plain-language warnings, and, on request, the other backend's answer to
//! the same problem ([`CrossCheck`]).
//!
//! [`Report::failure`] turns the report into the outcome a script acts on: in collision,
//! outside the limits, or not converged ([`Failure`]); the `clamp` command maps those to its
//! exit statuses 3 and 4.

use crate::error::{Error, Result, ResultExt};
use crate::problem::reproduction::Scenario;
use crate::problem::Problem;
use crate::solver::{Backend, Solution, SolverSettings};
use crate::trajectory::Trajectory;
use nalgebra::DMatrix;
use std::collections::BTreeMap;
use std::path::Path;

/// GP-interpolated states per interval at which a solution is checked against the obstacles
/// and the limits (as `clamp check` does).
pub const CHECK_STATES_PER_INTERVAL: usize = 10;

/// The report of one solve.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    /// The backend that solved.
    pub backend: Backend,
    /// The optimiser's name.
    pub optimizer: &'static str,
    /// The robot's name, when the problem has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// Joints.
    pub dof: usize,
    /// Support states, N + 1.
    pub support_states: usize,
    /// Time between support states, seconds.
    pub delta_t: f64,
    /// Optimiser iterations.
    pub iterations: usize,
    /// False when the optimiser stopped at its iteration limit: the command then exits with
    /// status 4 after writing its outputs.
    pub converged: bool,
    /// The graph error at the initial trajectory.
    pub initial_error: f64,
    /// The graph error at the solution.
    pub final_error: f64,
    /// The final error by factor kind.
    pub errors: BTreeMap<String, f64>,
    /// Wall time of the solve, milliseconds.
    pub solve_ms: f64,
    /// How far the solution's first state is from the requested start (max abs, m or rad).
    pub start_residual: f64,
    /// The same at the last state for the requested goal; absent without a goal.
    pub goal_residual: Option<f64>,
    /// With obstacles: Σ penetration depth of the spheres over a dense GP interpolation (m).
    pub collision_cost: Option<f64>,
    /// With obstacles: the smallest sphere-surface-to-obstacle distance over it (m).
    pub min_clearance: Option<f64>,
    /// With obstacles: sphere queries outside the field's grid in that check.
    pub out_of_grid: Option<usize>,
    /// With obstacles: the whole check (where the minimum occurs, states checked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance: Option<crate::clearance::Clearance>,
    /// For robots with their own collision model: their exact shapes tested against each other
    /// along the solution, as `clamp check` tests them; a touching pair is a [`Failure`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub self_collision: Option<crate::check::self_collision::SelfCollisionReport>,
    /// Joints that leave their position or velocity limits (worst excess each, checked over
    /// the same GP interpolation); a non-empty list is a [`Failure`].
    pub limit_violations: Vec<crate::robot::limits::LimitViolation>,
    /// The shortest duration that keeps this path's velocities within the robot's limits when
    /// traversed at a uniformly scaled speed; absent for robots without velocity limits.
    pub shortest_duration: Option<f64>,
    /// With a tool goal: how far the tool's position at the last state is from it, metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_position_error: Option<f64>,
    /// With a goal pose: the angle between the tool's orientation at the last state and the
    /// goal's, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_rotation_error_deg: Option<f64>,
    /// With an orientation hold: the tool's departure from it along the trajectory (as `clamp
    /// check --keep-orientation` reports it); leaving the tolerance is a [`Failure`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orientation: Option<crate::problem::orientation::OrientationReport>,
    /// What the user should know before trusting the result (the CLI also prints them).
    pub warnings: Vec<String>,
    /// The GTSAM and Rust solutions compared, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_check: Option<CrossCheck>,
}

/// How far the two backends' answers to one problem are apart.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CrossCheck {
    /// max |q_gtsam − q_rust| over every state and joint.
    pub max_abs_dq: f64,
    /// max |q̇_gtsam − q̇_rust|.
    pub max_abs_dqd: f64,
    /// |e_gtsam − e_rust| / max(e_gtsam, e_rust) of the final errors (0 when both are 0).
    pub final_error_relative_difference: f64,
    /// GTSAM's iterations.
    pub gtsam_iterations: usize,
    /// The Rust solver's iterations.
    pub rust_iterations: usize,
    /// GTSAM's solve time, milliseconds.
    pub gtsam_solve_ms: f64,
    /// The Rust solver's solve time, milliseconds.
    pub rust_solve_ms: f64,
}

impl CrossCheck {
    /// Compares GTSAM's solution with the Rust solver's.
    pub fn new(gtsam: &Solution, rust: &Solution) -> Self {
        let max_diff = |a: &[nalgebra::DVector<f64>], b: &[nalgebra::DVector<f64>]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).amax())
                .fold(0.0, f64::max)
        };
        let (g, r) = (&gtsam.trajectory, &rust.trajectory);
        let scale = gtsam.final_error.abs().max(rust.final_error.abs());
        Self {
            max_abs_dq: max_diff(&g.positions, &r.positions),
            max_abs_dqd: max_diff(&g.velocities, &r.velocities),
            final_error_relative_difference: if scale > 0.0 {
                (gtsam.final_error - rust.final_error).abs() / scale
            } else {
                0.0
            },
            gtsam_iterations: gtsam.iterations,
            rust_iterations: rust.iterations,
            gtsam_solve_ms: gtsam.solve_ms,
            rust_solve_ms: rust.solve_ms,
        }
    }
}

/// Why a written solution must not be run, or not be taken for an optimum. `what` names the
/// job ("reproduce", "plan", a batch's count).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Failure {
    /// The solution passes through an obstacle or through the robot itself.
    #[error("{what}: the trajectory is in collision ({how})")]
    InCollision {
        /// The job.
        what: String,
        /// Where and how deep.
        how: String,
    },
    /// The solution leaves the robot's joint or velocity limits.
    #[error("{what}: the trajectory leaves the robot's limits ({how}{})", if *more > 0 { format!("; {more} more") } else { String::new() })]
    OutsideLimits {
        /// The job.
        what: String,
        /// The first violation.
        how: String,
        /// How many more violations there are.
        more: usize,
    },
    /// The tool's orientation leaves the tolerance of its hold.
    #[error("{what}: {how}")]
    OrientationOutsideTolerance {
        /// The job.
        what: String,
        /// Where and by how much ([`crate::problem::orientation::OrientationReport::reason`]).
        how: String,
    },
    /// The optimiser stopped at its iteration limit.
    #[error("{what}: the optimiser did not converge within {max_iterations} iterations")]
    NotConverged {
        /// The job.
        what: String,
        /// The limit it stopped at.
        max_iterations: u32,
    },
}

/// A warning when the optimiser stopped at its iteration limit rather than by its tolerances.
fn not_converged(settings: &SolverSettings, solution: &Solution) -> Option<String> {
    (!solution.converged(settings)).then(|| {
        format!(
            "the optimiser stopped at its limit of {} iterations before the error settled \
             (relative tolerance {:e}); the result may not be the optimum (raise --max-iter)",
            settings.max_iterations, settings.relative_error_tol
        )
    })
}

/// Solves `problem` with `backend`, reporting every iteration to `on_iteration`; an error says
/// which backend failed.
pub fn solve(
    backend: Backend,
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
    on_iteration: &mut dyn FnMut(&crate::solver::Iteration),
) -> Result<Solution> {
    crate::solver::solve_with_progress(backend, problem, initial, settings, on_iteration)
        .with_context(|| format!("--backend {}", backend.name()))
}

/// One solve and its report, as every job runs it: `problem` solved from `initial` with
/// `backend`, the report `report_of` makes of the solution and, with `cross_check`, the other
/// backend's answer from the same start compared with it. Every optimiser iteration of both
/// solves goes to `on_iteration`.
pub fn solve_and_report(
    backend: Backend,
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
    cross_check: bool,
    on_iteration: &mut dyn FnMut(&crate::solver::Iteration),
    report_of: impl FnOnce(&Solution) -> Result<Report>,
) -> Result<(Solution, Report)> {
    let solution = solve(backend, problem, initial, settings, on_iteration)?;
    let mut report = report_of(&solution)?;
    if cross_check {
        report.cross_check(backend, problem, initial, settings, &solution, on_iteration)?;
    }
    Ok((solution, report))
}

impl Report {
    /// The optimiser's part of the report of `solution`, found by `backend` with `settings`;
    /// the checks are filled in by [`Report::check_solution`] and the residuals by the caller.
    pub fn new(
        backend: Backend,
        settings: &SolverSettings,
        robot: Option<&str>,
        solution: &Solution,
    ) -> Self {
        let traj = &solution.trajectory;
        Self {
            backend,
            optimizer: settings.optimizer.name(),
            robot: robot.map(str::to_string),
            dof: traj.dof(),
            support_states: traj.num_states(),
            delta_t: traj.delta_t,
            iterations: solution.iterations,
            converged: solution.converged(settings),
            initial_error: solution.initial_error,
            final_error: solution.final_error,
            errors: solution.errors.clone(),
            solve_ms: solution.solve_ms,
            start_residual: 0.0,
            goal_residual: None,
            collision_cost: None,
            min_clearance: None,
            out_of_grid: None,
            clearance: None,
            self_collision: None,
            limit_violations: Vec::new(),
            shortest_duration: None,
            goal_position_error: None,
            goal_rotation_error_deg: None,
            orientation: None,
            warnings: not_converged(settings, solution).into_iter().collect(),
            cross_check: None,
        }
    }

    /// The report of a reproduction of `scenario`: the solve, the checks along the GP
    /// interpolation with Qc = qc·I, and the start and goal residuals with their warnings.
    pub fn reproduction(
        backend: Backend,
        settings: &SolverSettings,
        problem: &Problem,
        scenario: &Scenario,
        solution: &Solution,
        qc: f64,
    ) -> Result<Self> {
        let robot = problem
            .robot()
            .ok_or_else(|| Error::invalid("a reproduction problem needs a robot"))?;
        let mut report = Self::new(backend, settings, Some(robot.name()), solution);
        let n = robot.dof();
        report.check_solution(problem, solution, &(DMatrix::identity(n, n) * qc))?;
        let residuals = crate::problem::reproduction::check_reproduction(
            problem,
            scenario,
            &solution.trajectory,
        )?;
        report.start_residual = residuals.start_residual;
        report.goal_residual = residuals.goal_residual;
        report.warnings.extend(residuals.warnings);
        Ok(report)
    }

    /// Fills `cross_check` with `solution` (from `backend`) against the other backend's answer
    /// from the same initial trajectory.
    pub fn cross_check(
        &mut self,
        backend: Backend,
        problem: &Problem,
        initial: &Trajectory,
        settings: &SolverSettings,
        solution: &Solution,
        on_iteration: &mut dyn FnMut(&crate::solver::Iteration),
    ) -> Result<()> {
        let other = match backend {
            Backend::Gtsam => Backend::Rust,
            Backend::Rust => Backend::Gtsam,
        };
        if cfg!(not(feature = "gtsam")) {
            return Err(Error::invalid(
                "--cross-check compares the Rust and GTSAM backends, and this clamp was built \
                 without the `gtsam` feature; rebuild with default features to use it",
            ));
        }
        let second = solve(other, problem, initial, settings, on_iteration)
            .with_context(|| format!("--cross-check: the {} backend", other.name()))?;
        self.cross_check = Some(match backend {
            Backend::Gtsam => CrossCheck::new(solution, &second),
            Backend::Rust => CrossCheck::new(&second, solution),
        });
        Ok(())
    }

    /// Fills the obstacle, self-collision and limit fields: the solution checked at
    /// [`CHECK_STATES_PER_INTERVAL`] GP-interpolated states per interval (smoothness Qc `qc`).
    pub fn check_solution(
        &mut self,
        problem: &Problem,
        solution: &Solution,
        qc: &DMatrix<f64>,
    ) -> Result<()> {
        self.check_limits(problem, solution, qc);
        self.check_self_collision(problem, solution, qc)?;
        if let (Some(robot), Some(field)) = (problem.robot(), problem.field()) {
            let c = crate::clearance::check(
                robot,
                field,
                &solution.trajectory,
                qc,
                CHECK_STATES_PER_INTERVAL,
            )?;
            self.collision_cost = Some(c.collision_cost);
            self.min_clearance = Some(c.min_clearance);
            self.out_of_grid = Some(c.out_of_grid);
            if c.min_clearance < 0.0 {
                self.warnings.push(format!(
                    "the trajectory is in collision: body sphere {} is {:.4} m inside an obstacle \
                     at t = {:.3} s (penetration summed over the check: {:.4} m); do not run it \
                     (a larger --epsilon or a smaller --cost-sigma pushes harder)",
                    c.min_sphere, -c.min_clearance, c.min_time, c.collision_cost
                ));
            }
            if c.out_of_grid > 0 {
                let (lo, hi) = (field.origin(), field.upper());
                self.warnings.push(format!(
                    "{} of the {} body-sphere queries of the clearance check fell outside the \
                     field's grid ({lo:?} to {hi:?}): obstacles there are unknown and were \
                     treated as free space; enlarge the scene's \"grid\", or let the automatic grid \
                     cover the robot with --grid-covers-reach or a wider --grid-margin \
                     (docs/scenes.md)",
                    c.out_of_grid,
                    c.checked_states * robot.spheres().len()
                ));
            }
            self.clearance = Some(c);
        }
        Ok(())
    }

    /// For a robot with a collision model of its own: its exact collision shapes against
    /// each other along the solution (the Rust engine, `clamp check`'s pairs), at the support
    /// states and GP-interpolated states between them (up to 10 per interval, fewer on long
    /// trajectories, at least one; `clamp check` tests 10 everywhere).
    fn check_self_collision(
        &mut self,
        problem: &Problem,
        solution: &Solution,
        qc: &DMatrix<f64>,
    ) -> Result<()> {
        let Some(robot) = problem.robot() else {
            return Ok(());
        };
        let asked = problem
            .factors()
            .iter()
            .any(|f| matches!(f, crate::problem::Factor::SelfCollisionArm(_)));
        // Tested whenever the robot declares a collision model of its own, even with the factors
        // switched off: the report must not say success for a motion `check` would fail.
        if !(asked || robot.declares_self_collision()) || !robot.has_exact_collision_shapes() {
            return Ok(());
        }
        let intervals = solution.trajectory.num_states().saturating_sub(1).max(1);
        let per_interval = (250 / intervals).clamp(1, CHECK_STATES_PER_INTERVAL);
        let Some(states) = crate::gp::interpolate_dense(&solution.trajectory, qc, per_interval)
        else {
            return Ok(());
        };
        let report = crate::check::self_collision::sweep_self_exact(robot, &states)?;
        if let Some(c) = report.closest.as_ref().filter(|c| c.distance <= 0.0) {
            self.warnings.push(format!(
                "the trajectory is in self-collision: {} ({} of {} tested states); do not run it \
                 (a larger --self-epsilon or a smaller --self-cost-sigma pushes harder)",
                c.describe("touches"),
                report.colliding_states,
                report.checked_states
            ));
        }
        self.self_collision = Some(report);
        Ok(())
    }

    /// The robot's limits along the solution (as `clamp check` tests them, to 1e-9).
    /// The tool goal's residual at the last state and the orientation hold's report over the
    /// same GP interpolation as the limits, for a spatial robot.
    pub fn check_tool(
        &mut self,
        problem: &Problem,
        solution: &Solution,
        qc: &DMatrix<f64>,
        goals: &crate::problem::planning::WorkspaceGoals,
    ) -> Result<()> {
        use crate::problem::orientation::{OrientationReport, ToolGoal};
        let Some(robot) = problem.robot() else {
            return Ok(());
        };
        let traj = &solution.trajectory;
        let last = &traj.positions[traj.num_states() - 1];
        if let Some(goal) = &goals.goal {
            let k = robot.workspace_dim();
            let (p, _) = robot.end_effector_position(last.as_slice())?;
            self.goal_position_error = Some((p - goal.position(k)).norm());
            if let ToolGoal::Pose(t) = goal {
                let r = robot.tool_pose(last.as_slice())?.rotation;
                let target = t.rotation.to_rotation_matrix().into_inner();
                let angle = crate::robot::lie::angle_so3(&(target.transpose() * r));
                self.goal_rotation_error_deg = Some(angle.to_degrees());
            }
        }
        if let Some(hold) = &goals.keep_orientation {
            let Some(states) = crate::gp::interpolate_dense(traj, qc, CHECK_STATES_PER_INTERVAL)
            else {
                return Ok(());
            };
            let report = OrientationReport::new(robot, hold, &states)?;
            if let Some(reason) = report.reason() {
                self.warnings.push(format!(
                    "{reason}; do not run it if the tool must stay level"
                ));
            }
            self.orientation = Some(report);
        }
        Ok(())
    }

    fn check_limits(&mut self, problem: &Problem, solution: &Solution, qc: &DMatrix<f64>) {
        let Some(robot) = problem.robot() else { return };
        let Some(states) =
            crate::gp::interpolate_dense(&solution.trajectory, qc, CHECK_STATES_PER_INTERVAL)
        else {
            return;
        };
        let duration = solution.trajectory.delta_t * (solution.trajectory.num_states() - 1) as f64;
        self.limit_violations = crate::robot::limits::violations(robot, &states, 1e-9);
        self.shortest_duration = crate::robot::limits::shortest_duration(robot, &states, duration);
        for v in &self.limit_violations {
            self.warnings.push(format!(
                "the trajectory leaves the robot's limits: {v}; do not run it"
            ));
        }
        if let Some(t) = self.shortest_duration {
            if t > duration * (1.0 + 1e-9) {
                self.warnings.push(format!(
                    "at {duration} s the motion needs more speed than the robot's velocity limits \
                     allow; the same path within them takes at least {t:.3} s (--total-time)"
                ));
            }
        }
    }

    /// What must stop a script from running the solution of job `what`, in this order: a
    /// collision with an obstacle, a self-collision, a limit violation, an optimiser that
    /// stopped at its iteration limit (`settings.max_iterations`). `None`: safe to go on.
    pub fn failure(&self, what: &str, settings: &SolverSettings) -> Option<Failure> {
        if let (Some(clearance), Some(c)) = (self.min_clearance, &self.clearance) {
            if clearance < 0.0 {
                return Some(Failure::InCollision {
                    what: what.to_string(),
                    how: format!(
                        "body sphere {} is {:.4} m inside an obstacle at t = {:.3} s",
                        c.min_sphere, -clearance, c.min_time
                    ),
                });
            }
        }
        if let Some(c) = self
            .self_collision
            .as_ref()
            .and_then(|r| r.closest.as_ref())
            .filter(|c| c.distance <= 0.0)
        {
            return Some(Failure::InCollision {
                what: what.to_string(),
                how: format!("self-collision: {}", c.describe("touches")),
            });
        }
        if let Some(v) = self.limit_violations.first() {
            return Some(Failure::OutsideLimits {
                what: what.to_string(),
                how: v.to_string(),
                more: self.limit_violations.len() - 1,
            });
        }
        if let Some(how) = self.orientation.as_ref().and_then(|o| o.reason()) {
            return Some(Failure::OrientationOutsideTolerance {
                what: what.to_string(),
                how,
            });
        }
        if !self.converged {
            return Some(Failure::NotConverged {
                what: what.to_string(),
                max_iterations: settings.max_iterations,
            });
        }
        None
    }
}

/// Writes `value` as pretty JSON with a final newline to `path` (reports, checks, summaries).
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| Error::invalid(format!("cannot serialise {}: {e}", path.display())))?;
    std::fs::write(path, format!("{text}\n")).map_err(|e| Error::io("cannot write", path, e))
}

/// Writes `traj` as CSV to `path` with, when there is a robot, its end-effector columns px,
/// py[, pz] after the joint columns; returns the end-effector position of every state (empty
/// without a robot).
pub fn save_trajectory(
    traj: &Trajectory,
    robot: Option<&crate::robot::RobotModel>,
    path: &Path,
) -> Result<Vec<Vec<f64>>> {
    let Some(robot) = robot else {
        traj.save_csv(path)?;
        return Ok(Vec::new());
    };
    let names: Vec<String> = ["px", "py", "pz"][..robot.workspace_dim()]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let ee = traj
        .positions
        .iter()
        .map(|q| {
            Ok(robot
                .end_effector_position(q.as_slice())?
                .0
                .iter()
                .copied()
                .collect())
        })
        .collect::<Result<Vec<Vec<f64>>>>()?;
    traj.save_csv_with(path, &names, &ee)?;
    Ok(ee)
}
