//! `clamp bench`: the fixed benchmark set, timed on both backends in one run.

use crate::bench::{BenchReport, BenchSettings};
use clap::Args;
use indicatif::ProgressBar;

#[derive(Args, Debug)]
#[command(
    about = "Time the fixed benchmark set on both backends and print medians and GTSAM/Rust ratios",
    long_about = "Times, in one run and on this machine: learning the box-closing skill; its \
                  reproduction on the JACO2 with CLAMP's obstacle, with CLAMP's LM settings (which \
                  stop at their 500-iteration limit) and with the default corrected solver; \
                  a 7-dof JACO2 reaching skill among three boxes (corrected solver); GPMP2's WAM \
                  example in the \
                  WAMDeskDataset; and a synthetic 2D point-robot skill reproduced at N = 100, \
                  1 000 and 10 000 support states. Each problem is solved on each backend up to \
                  --repeats times (fewer when --max-seconds is used up) and the median wall time \
                  of the solve (no file I/O, no field sampling) is reported with the iterations, \
                  the time per iteration and the final error. A backend this build lacks is \
                  listed as unavailable. Build with --release for meaningful figures."
)]
pub struct BenchArgs {
    /// Print one JSON object instead of the table
    #[arg(long)]
    json: bool,
    /// Largest number of timed runs per problem and backend
    #[arg(long, default_value_t = BenchSettings::default().repeats, value_name = "K")]
    repeats: usize,
    /// Stop repeating a problem on a backend once its runs have taken this long, seconds
    #[arg(long, default_value_t = BenchSettings::default().max_seconds, value_name = "S")]
    max_seconds: f64,
    /// Only the problems whose name contains this text (case-insensitive)
    #[arg(long, value_name = "TEXT")]
    only: Option<String>,
    /// Only this backend (for profiling one of them; the ratios need both)
    #[arg(long, value_enum, value_name = "BACKEND")]
    backend: Option<super::solve::BackendArg>,
    /// Sizes N of the 2D point-robot skill
    #[arg(
        long,
        value_delimiter = ',',
        default_values_t = BenchSettings::default().point_sizes,
        value_name = "N,..."
    )]
    point_sizes: Vec<usize>,
}

pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    let settings = BenchSettings {
        repeats: a.repeats,
        max_seconds: a.max_seconds,
        only: a.only,
        backend: a.backend.map(Into::into),
        point_sizes: a.point_sizes,
    };
    let bar = if a.json {
        ProgressBar::hidden()
    } else {
        super::progress_spinner()
    };
    let report = crate::bench::run(&settings, &bar)?;
    bar.finish_and_clear();
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    print_table(&report);
    Ok(())
}

fn print_table(report: &BenchReport) {
    let width = report
        .problems
        .iter()
        .map(|t| t.name.chars().count())
        .max()
        .unwrap_or(0);
    println!(
        "{:<width$}  {:<7} {:>11} {:>5} {:>7} {:>10} {:>14}",
        "problem", "backend", "median ms", "runs", "iters", "ms/iter", "final error"
    );
    let opt = |v: Option<f64>, digits: usize| v.map_or("-".into(), |v| format!("{v:.digits$}"));
    for t in &report.problems {
        if let Some(e) = &t.error {
            println!("{:<width$}  {:<7} unavailable: {e}", t.name, t.backend);
            continue;
        }
        // An asterisk: stopped at the iteration limit, not converged.
        let iterations = match (t.iterations, t.converged) {
            (Some(i), Some(false)) => format!("{i}*"),
            (Some(i), _) => i.to_string(),
            (None, _) => "-".into(),
        };
        println!(
            "{:<width$}  {:<7} {:>11} {:>5} {:>7} {:>10} {:>14}",
            t.name,
            t.backend,
            opt(t.median_ms, 3),
            t.runs,
            iterations,
            opt(t.ms_per_iteration, 4),
            t.final_error.map_or("-".into(), |e| format!("{e:.6e}")),
        );
    }
    for (name, ratio) in &report.ratios {
        println!("{name}: GTSAM / Rust = {ratio:.1}x");
    }
    println!(
        "{} build, {} cpus; medians of the solve's wall time (graph building and optimisation); \
         * stopped at the iteration limit",
        report.machine.build, report.machine.cpus
    );
}
