//! What `clamp plan` and `clamp reproduce` share: the optimiser and backend flags, the solve,
//! and the report they write.

use crate::problem::Problem;
use crate::solver::{Backend, Optimizer, Solution, SolverSettings};
use crate::trajectory::Trajectory;
use anyhow::Context;
use clap::ValueEnum;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum OptimizerArg {
    /// Levenberg-Marquardt
    Lm,
    /// Gauss-Newton
    Gn,
    /// Powell's dogleg (GPMP2's default)
    Dogleg,
}

impl From<OptimizerArg> for Optimizer {
    fn from(o: OptimizerArg) -> Self {
        match o {
            OptimizerArg::Lm => Optimizer::LevenbergMarquardt,
            OptimizerArg::Gn => Optimizer::GaussNewton,
            OptimizerArg::Dogleg => Optimizer::Dogleg,
        }
    }
}

/// A reproduction's optimiser settings (docs/solver.md).
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SolverArg {
    /// The default: LM with Nielsen's λ rule from λ₀ = 0.01, second-order corrections of poorly
    /// predicted steps and the pinned end-effector positions restored; at most 200 iterations
    Corrected,
    /// CLAMP's own settings, for its exact numbers: LM with λ₀ = 1000, λ ×/÷ 10, λ ≤ 1e10, at
    /// most 500 iterations
    Clamp,
}

impl From<SolverArg> for crate::solver::SolverProfile {
    fn from(s: SolverArg) -> Self {
        match s {
            SolverArg::Corrected => crate::solver::SolverProfile::Corrected,
            SolverArg::Clamp => crate::solver::SolverProfile::Clamp,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum BackendArg {
    /// GTSAM's optimisers on the C++ factors (needs the `gtsam` feature)
    Gtsam,
    /// The pure-Rust solver (the same optimisers on the chain's block-tridiagonal structure)
    Rust,
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Gtsam => Backend::Gtsam,
            BackendArg::Rust => Backend::Rust,
        }
    }
}

impl BackendArg {
    pub fn name(self) -> &'static str {
        Backend::from(self).name()
    }
}

/// Where a solve's results go.
#[derive(clap::Args, Debug)]
pub struct OutputArgs {
    /// Solver backend
    #[arg(long, value_enum, default_value = "gtsam")]
    pub backend: BackendArg,
    /// Output trajectory CSV: t, q1..qn, qd1..qdn, and with a robot its end effector px, py[, pz]
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
    /// Also write a JSON report (errors by factor kind, iterations, timings, residuals)
    #[arg(long, value_name = "FILE")]
    pub report: Option<std::path::PathBuf>,
    /// Print the report as JSON on stdout instead of the summary
    #[arg(long)]
    pub json: bool,
    /// Also solve with the other backend and report how far the two solutions are apart
    /// (needs the `gtsam` feature)
    #[arg(long)]
    pub cross_check: bool,
}

impl OutputArgs {
    /// `--out`, which every single solve needs.
    pub fn out_path(&self) -> anyhow::Result<&Path> {
        self.out
            .as_deref()
            .ok_or_else(|| anyhow::anyhow!("--out FILE is required: where to write the trajectory"))
    }
}

/// Writes the trajectory CSV, with the end-effector columns when there is a robot; returns the
/// end-effector position of every state (empty without a robot).
pub fn write_trajectory(
    traj: &Trajectory,
    robot: Option<&crate::robot::RobotModel>,
    path: &Path,
) -> anyhow::Result<Vec<Vec<f64>>> {
    let Some(robot) = robot else {
        traj.save_csv(path)?;
        return Ok(Vec::new());
    };
    let k = robot.workspace_dim();
    let names: Vec<String> = ["px", "py", "pz"][..k]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut ee = Vec::with_capacity(traj.num_states());
    for q in &traj.positions {
        ee.push(
            robot
                .end_effector_position(q.as_slice())?
                .0
                .iter()
                .copied()
                .collect::<Vec<f64>>(),
        );
    }
    traj.save_csv_with(path, &names, &ee)?;
    Ok(ee)
}

/// The optimiser stopped at its iteration limit: the outputs are written, and `clamp` exits with
/// status 4 so that a script does not take the result for an optimum.
#[derive(Debug, thiserror::Error)]
#[error("{what}: the optimiser did not converge within {max_iterations} iterations")]
pub struct NotConverged {
    pub what: String,
    pub max_iterations: u32,
}

/// The solution passes through an obstacle: the outputs are written, and `clamp` exits with
/// status 3, as `clamp check` does for a trajectory that fails it.
#[derive(Debug, thiserror::Error)]
#[error("{what}: the trajectory is in collision ({how})")]
pub struct InCollision {
    pub what: String,
    pub how: String,
}

/// The solution leaves the robot's joint or velocity limits: the outputs are written, and
/// `clamp` exits with status 3, as `clamp check` does for such a trajectory.
#[derive(Debug, thiserror::Error)]
#[error("{what}: the trajectory leaves the robot's limits ({how}{})", if *more > 0 { format!("; {more} more") } else { String::new() })]
pub struct OutsideLimits {
    pub what: String,
    pub how: String,
    pub more: usize,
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

/// The report of one solve, written by `--report` and printed by `--json`.
#[derive(serde::Serialize)]
pub struct Report {
    pub backend: &'static str,
    pub optimizer: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    pub dof: usize,
    pub support_states: usize,
    pub delta_t: f64,
    pub iterations: usize,
    /// False when the optimiser stopped at its iteration limit: the command then exits with
    /// status 4 after writing its outputs.
    pub converged: bool,
    pub initial_error: f64,
    pub final_error: f64,
    /// The final error by factor kind.
    pub errors: BTreeMap<String, f64>,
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
    /// For robots with their own collision model: their exact shapes tested against each other along the
    /// solution, as `clamp check` tests them; a touching pair makes the command exit with 3.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub self_collision: Option<crate::check::self_collision::SelfCollisionReport>,
    /// Joints that leave their position or velocity limits (worst excess each, checked over
    /// the same GP interpolation); a non-empty list makes the command exit with status 3.
    pub limit_violations: Vec<crate::problem::limits::LimitViolation>,
    /// The shortest duration that keeps this path's velocities within the robot's limits when
    /// traversed at a uniformly scaled speed; absent for robots without velocity limits.
    pub shortest_duration: Option<f64>,
    /// What the user should know before trusting the result (also printed on stderr).
    pub warnings: Vec<String>,
    /// With `--cross-check`: the GTSAM and Rust solutions compared.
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
    pub gtsam_iterations: usize,
    pub rust_iterations: usize,
    pub gtsam_solve_ms: f64,
    pub rust_solve_ms: f64,
}

impl CrossCheck {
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

impl Report {
    pub fn new(
        backend: BackendArg,
        settings: &SolverSettings,
        robot: Option<&str>,
        solution: &Solution,
    ) -> Self {
        let traj = &solution.trajectory;
        Self {
            backend: backend.name(),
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
            warnings: not_converged(settings, solution).into_iter().collect(),
            cross_check: None,
        }
    }

    /// The report of a reproduction of `scenario`: the solve, the clearance along the field (GP
    /// interpolation with Qc = qc·I) and the start and goal residuals with their warnings.
    pub fn reproduction(
        backend: BackendArg,
        settings: &SolverSettings,
        problem: &Problem,
        scenario: &crate::problem::reproduction::Scenario,
        solution: &Solution,
        qc: f64,
    ) -> anyhow::Result<Self> {
        let robot = problem
            .robot()
            .expect("a reproduction problem always has a robot");
        let mut report = Self::new(backend, settings, Some(robot.name()), solution);
        let n = robot.dof();
        report.check_clearance(problem, solution, &(nalgebra::DMatrix::identity(n, n) * qc))?;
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

    /// Fills `cross_check` with `solution` (from `backend`) against the other backend's answer.
    pub fn cross_check(
        &mut self,
        backend: BackendArg,
        problem: &Problem,
        initial: &Trajectory,
        settings: &SolverSettings,
        solution: &Solution,
    ) -> anyhow::Result<()> {
        let other = match backend {
            BackendArg::Gtsam => BackendArg::Rust,
            BackendArg::Rust => BackendArg::Gtsam,
        };
        if cfg!(not(feature = "gtsam")) {
            anyhow::bail!(
                "--cross-check compares the Rust and GTSAM backends, and this clamp was built \
                 without the `gtsam` feature; rebuild with default features to use it"
            );
        }
        let second = solve(other, problem, initial, settings)
            .with_context(|| format!("--cross-check: the {} backend", other.name()))?;
        self.cross_check = Some(match backend {
            BackendArg::Gtsam => CrossCheck::new(solution, &second),
            BackendArg::Rust => CrossCheck::new(&second, solution),
        });
        Ok(())
    }

    /// Fills the obstacle and limit fields: the solution checked at 10 GP-interpolated states
    /// per interval.
    pub fn check_clearance(
        &mut self,
        problem: &Problem,
        solution: &Solution,
        qc: &nalgebra::DMatrix<f64>,
    ) -> anyhow::Result<()> {
        self.check_limits(problem, solution, qc);
        self.check_self_collision(problem, solution, qc)?;
        if let (Some(robot), Some(field)) = (problem.robot(), problem.field()) {
            let c = crate::clearance::check(robot, field, &solution.trajectory, qc, 10)?;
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
        qc: &nalgebra::DMatrix<f64>,
    ) -> anyhow::Result<()> {
        let Some(robot) = problem.robot() else {
            return Ok(());
        };
        let asked = problem
            .factors()
            .iter()
            .any(|f| matches!(f, crate::problem::Factor::SelfCollisionArm(_)));
        // Tested whenever the robot declares a collision model of its own, even with the factors
        // switched off: the command must not report success for a motion check would fail.
        if !(asked || robot.declares_self_collision()) || !robot.has_exact_collision_shapes() {
            return Ok(());
        }
        let intervals = solution.trajectory.num_states().saturating_sub(1).max(1);
        let per_interval = (250 / intervals).clamp(1, 10);
        let Some(states) = crate::gp::interpolate_dense(&solution.trajectory, qc, per_interval)
        else {
            return Ok(());
        };
        let report = crate::check::self_collision::sweep_self_exact(robot, &states)?;
        if let Some(c) = report.closest.as_ref().filter(|c| c.distance <= 0.0) {
            self.warnings.push(format!(
                "the trajectory is in self-collision: {} of link {} touches {} of link {} at \
                 t = {:.3} s ({} of {} tested states); do not run it (a larger --self-epsilon \
                 or a smaller --self-cost-sigma pushes harder)",
                c.shape_a,
                c.link_a,
                c.shape_b,
                c.link_b,
                c.time,
                report.colliding_states,
                report.checked_states
            ));
        }
        self.self_collision = Some(report);
        Ok(())
    }

    /// The robot's limits along the solution (as `clamp check` tests them, to 1e-9).
    fn check_limits(
        &mut self,
        problem: &Problem,
        solution: &Solution,
        qc: &nalgebra::DMatrix<f64>,
    ) {
        let Some(robot) = problem.robot() else { return };
        let Some(states) = crate::gp::interpolate_dense(&solution.trajectory, qc, 10) else {
            return;
        };
        let duration = solution.trajectory.delta_t * (solution.trajectory.num_states() - 1) as f64;
        self.limit_violations = crate::problem::limits::violations(robot, &states, 1e-9);
        self.shortest_duration =
            crate::problem::limits::shortest_duration(robot, &states, duration);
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

    /// Writes the report file if asked, then prints JSON or a two-line summary.
    pub fn emit(
        &self,
        what: &str,
        report_path: Option<&Path>,
        out: &Path,
        json: bool,
    ) -> anyhow::Result<()> {
        for warning in &self.warnings {
            eprintln!("clamp: warning: {warning}");
        }
        let text = serde_json::to_string_pretty(self)?;
        if let Some(path) = report_path {
            std::fs::write(path, format!("{text}\n"))
                .with_context(|| format!("cannot write report to {}", path.display()))?;
        }
        if json {
            println!("{text}");
            return Ok(());
        }
        println!(
            "{what}: {} dof, {} support states, dt {:.4} s, {} {} iterations, error {:.6e} -> {:.6e}, {:.2} ms",
            self.dof, self.support_states, self.delta_t, self.iterations, self.optimizer, self.initial_error,
            self.final_error, self.solve_ms
        );
        if let (Some(clear), Some(cost), Some(out)) =
            (self.min_clearance, self.collision_cost, self.out_of_grid)
        {
            println!(
                "obstacles: min clearance {clear:.4} m, penetration sum {cost:.4} m, {out} queries outside the grid"
            );
        }
        let goal = self
            .goal_residual
            .map_or("no goal".to_string(), |g| format!("goal residual {g:.3e}"));
        println!(
            "start residual {:.3e}, {goal}; wrote {}",
            self.start_residual,
            out.display()
        );
        Ok(())
    }

    /// After the outputs are written: `Err(InCollision)` when the solution passes through an
    /// obstacle (exit status 3), else `Err(OutsideLimits)` when it leaves the robot's joint or
    /// velocity limits (exit status 3), else `Err(NotConverged)` when the optimiser stopped at
    /// its iteration limit (exit status 4).
    pub fn outcome(&self, what: &str, settings: &SolverSettings) -> anyhow::Result<()> {
        if let (Some(clearance), Some(c)) = (self.min_clearance, &self.clearance) {
            if clearance < 0.0 {
                return Err(InCollision {
                    what: what.to_string(),
                    how: format!(
                        "body sphere {} is {:.4} m inside an obstacle at t = {:.3} s",
                        c.min_sphere, -clearance, c.min_time
                    ),
                }
                .into());
            }
        }
        if let Some(c) = self
            .self_collision
            .as_ref()
            .and_then(|r| r.closest.as_ref())
            .filter(|c| c.distance <= 0.0)
        {
            return Err(InCollision {
                what: what.to_string(),
                how: format!(
                    "self-collision: {} of link {} touches {} of link {} at t = {:.3} s",
                    c.shape_a, c.link_a, c.shape_b, c.link_b, c.time
                ),
            }
            .into());
        }
        if let Some(v) = self.limit_violations.first() {
            return Err(OutsideLimits {
                what: what.to_string(),
                how: v.to_string(),
                more: self.limit_violations.len() - 1,
            }
            .into());
        }
        if !self.converged {
            return Err(NotConverged {
                what: what.to_string(),
                max_iterations: settings.max_iterations,
            }
            .into());
        }
        Ok(())
    }
}

/// Writes `value` as pretty JSON, with a final newline, to `path`.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, format!("{text}\n"))
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Solves `problem` with `backend`. A solve still running after half a second shows a live line
/// on stderr (iteration, error, λ or trust region) when stderr is a terminal, and nothing
/// otherwise; the line is cleared when the solve ends.
pub fn solve(
    backend: BackendArg,
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
) -> anyhow::Result<Solution> {
    let mut line = LiveLine::new(settings.max_iterations);
    let solution =
        crate::solver::solve_with_progress(backend.into(), problem, initial, settings, &mut |p| {
            line.show(p)
        })
        .with_context(|| format!("--backend {}", backend.name()));
    line.clear();
    solution
}

/// The progress line of a long solve.
struct LiveLine {
    started: std::time::Instant,
    max_iterations: u32,
    /// Made on the first report after the delay; indicatif draws only on a terminal.
    bar: Option<indicatif::ProgressBar>,
}

impl LiveLine {
    /// How long a solve runs before its line appears.
    const DELAY: std::time::Duration = std::time::Duration::from_millis(500);

    fn new(max_iterations: u32) -> Self {
        Self {
            started: std::time::Instant::now(),
            max_iterations,
            bar: None,
        }
    }

    fn show(&mut self, p: &crate::solver::Progress) {
        if self.bar.is_none() && self.started.elapsed() < Self::DELAY {
            return;
        }
        let bar = self.bar.get_or_insert_with(|| {
            indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr())
        });
        let control = match p.control {
            crate::solver::StepControl::Lambda(l) => format!("  lambda {l:.3e}"),
            crate::solver::StepControl::Radius(r) => format!("  radius {r:.3e}"),
            crate::solver::StepControl::None => String::new(),
        };
        bar.set_message(format!(
            "solving: iteration {}/{}  error {:.6e}{control}",
            p.iteration, self.max_iterations, p.error
        ));
        bar.tick();
    }

    fn clear(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
