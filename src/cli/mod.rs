//! The `clamp` command line: one file per subcommand, each mapping its flags one to one onto the
//! library's settings structs.

mod args;
mod batch;
mod bench;
mod check;
mod demo;
mod evaluate;
mod export;
mod export_args;
mod field_args;
mod fk;
mod learn;
mod limit_args;
mod obstacle_weight_args;
mod plan;
mod planning_args;
mod prior;
mod replan;
mod reproduce;
mod sdf;
mod self_collision_args;
mod solve;
mod tool_args;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "clamp",
    version,
    about = "Learn robot skills from demonstrations and plan trajectories by MAP inference on factor graphs",
    long_about = "clamp turns trajectory generation into MAP inference on a factor graph: Gaussian-process \
                  priors over joint-space trajectories plus likelihood factors, optimised by GTSAM's \
                  Levenberg-Marquardt (CLAMP, CoRL 2017; GPMP2).",
    after_help = "Exit status: 0 success; 1 bad input or a failed computation (the message names \
                  the file, field or value); 2 a usage error; 3 a trajectory that failed `clamp \
                  check`, or a solution of `reproduce`, `plan` or `replan` in collision, or a batch with a \
                  failed check; 4 an optimiser that stopped at its iteration limit (`reproduce`, \
                  `plan`, `replan`, a batch). With 3 and 4 the outputs are still written. docs/errors.md \
                  lists the errors."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    Bench(bench::BenchArgs),
    Check(check::CheckArgs),
    Demo(demo::DemoArgs),
    Evaluate(evaluate::EvaluateArgs),
    Export(export::ExportCommandArgs),
    Learn(learn::LearnArgs),
    Plan(plan::PlanArgs),
    Prior(prior::PriorArgs),
    Replan(replan::ReplanArgs),
    Reproduce(reproduce::ReproduceArgs),
    Fk(fk::FkArgs),
    Sdf(sdf::SdfArgs),
}

/// Runs the command line; errors are printed with their causes and give exit code 1 (clap's own
/// usage errors give 2, a trajectory that fails `clamp check` or a solution in collision gives 3,
/// an optimiser that stopped at its iteration limit gives 4).
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bench(args) => bench::run(args),
        Command::Check(args) => check::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Evaluate(args) => evaluate::run(args),
        Command::Export(args) => export::run(args),
        Command::Learn(args) => learn::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Prior(args) => prior::run(args),
        Command::Replan(args) => replan::run(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Fk(args) => fk::run(args),
        Command::Sdf(args) => sdf::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The verdict and its reasons are already printed.
        Err(err) if err.is::<check::CheckFailed>() => ExitCode::from(3),
        // The outputs are written and the warnings printed; the status tells a script.
        Err(err) if err.is::<crate::report::Failure>() => {
            let status = match err.downcast_ref::<crate::report::Failure>() {
                Some(crate::report::Failure::NotConverged { .. }) => {
                    eprintln!(
                        "clamp: {err}; the outputs were written (see the report's \"converged\")"
                    );
                    4
                }
                _ => {
                    eprintln!("clamp: {err}; the outputs were written");
                    3
                }
            };
            ExitCode::from(status)
        }
        Err(err) => {
            eprintln!("clamp: error: {}", error_message(&err));
            ExitCode::FAILURE
        }
    }
}

/// An error and its causes on one line, "outer: cause: root cause". Many of our errors already
/// end with their source's text (a file error says why the file could not be read), so a cause
/// whose text the line already holds is not repeated.
pub fn error_message(err: &anyhow::Error) -> String {
    crate::error::one_line(err.as_ref())
}

/// A spinner with a message on stderr; indicatif draws nothing when stderr is not a terminal.
fn progress_spinner() -> indicatif::ProgressBar {
    let bar =
        indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr());
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

/// The library's progress reports drawn by indicatif (which draws nothing off a terminal).
impl crate::progress::Progress for indicatif::ProgressBar {
    fn set_message(&self, text: &str) {
        indicatif::ProgressBar::set_message(self, text.to_string());
    }
    fn set_length(&self, units: u64) {
        indicatif::ProgressBar::set_length(self, units);
    }
    fn inc(&self, units: u64) {
        indicatif::ProgressBar::inc(self, units);
    }
}
