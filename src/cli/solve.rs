//! What `clamp plan` and `clamp reproduce` share: the optimiser and backend flags, the solve's
//! live progress line, and the report's printing.

use crate::report::Report;
use crate::solver::{Backend, Optimizer, SolverSettings};
use anyhow::Context;
use clap::ValueEnum;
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

impl From<Optimizer> for OptimizerArg {
    fn from(o: Optimizer) -> Self {
        match o {
            Optimizer::LevenbergMarquardt => OptimizerArg::Lm,
            Optimizer::GaussNewton => OptimizerArg::Gn,
            Optimizer::Dogleg => OptimizerArg::Dogleg,
        }
    }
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

impl From<Backend> for BackendArg {
    fn from(b: Backend) -> Self {
        match b {
            Backend::Gtsam => BackendArg::Gtsam,
            Backend::Rust => BackendArg::Rust,
        }
    }
}

impl From<crate::solver::SolverProfile> for SolverArg {
    fn from(s: crate::solver::SolverProfile) -> Self {
        match s {
            crate::solver::SolverProfile::Corrected => SolverArg::Corrected,
            crate::solver::SolverProfile::Clamp => SolverArg::Clamp,
        }
    }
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
    #[arg(long, value_enum, default_value_t = Backend::default().into())]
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

/// Prints the report's warnings on stderr, writes it to `report_path` if asked, then prints it
/// as JSON (`json`) or a two-line summary naming `what` was solved and the trajectory file `out`.
pub fn emit(
    report: &Report,
    what: &str,
    report_path: Option<&Path>,
    out: &Path,
    json: bool,
) -> anyhow::Result<()> {
    for warning in &report.warnings {
        eprintln!("clamp: warning: {warning}");
    }
    let text = serde_json::to_string_pretty(report)?;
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
        report.dof, report.support_states, report.delta_t, report.iterations, report.optimizer, report.initial_error,
        report.final_error, report.solve_ms
    );
    if let (Some(clear), Some(cost), Some(out)) = (
        report.min_clearance,
        report.collision_cost,
        report.out_of_grid,
    ) {
        println!(
            "obstacles: min clearance {clear:.4} m, penetration sum {cost:.4} m, {out} queries outside the grid"
        );
    }
    let goal = report
        .goal_residual
        .map_or("no goal".to_string(), |g| format!("goal residual {g:.3e}"));
    println!(
        "start residual {:.3e}, {goal}; wrote {}",
        report.start_residual,
        out.display()
    );
    Ok(())
}

/// The outcome of job `what` once its outputs are written: the report's [`crate::report::Failure`] as the
/// command's error (exit status 3 or 4), or success.
pub fn outcome(report: &Report, what: &str, settings: &SolverSettings) -> anyhow::Result<()> {
    match report.failure(what, settings) {
        Some(failure) => Err(failure.into()),
        None => Ok(()),
    }
}

/// Runs `work` with a [`LiveLine`] as its iteration callback, clearing the line afterwards: a
/// solve still running after half a second shows a live line on stderr (iteration, error, λ or
/// trust region) when stderr is a terminal, and nothing otherwise.
pub fn with_live_line<T>(
    settings: &SolverSettings,
    work: impl FnOnce(&mut dyn FnMut(&crate::solver::Iteration)) -> crate::error::Result<T>,
) -> anyhow::Result<T> {
    let mut line = LiveLine::new(settings.max_iterations);
    let result = work(&mut |p| line.show(p));
    line.clear();
    Ok(result?)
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

    fn show(&mut self, p: &crate::solver::Iteration) {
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
