//! `clamp reproduce --batch`: the library's batch ([`crate::batch`]) with a progress bar, its
//! table, and its exit status.

use crate::batch::{load_environments, read_scenarios, BatchJob};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::Path;

/// Runs the batch in `file`, writing into `dir`. Prints a table (or with `json`, the summary).
/// Fails at the end if any scenario could not be solved (exit 1), failed its check (exit 3) or
/// stopped at the iteration limit (exit 4); every other scenario is still written.
pub fn run(job: &BatchJob, file: &Path, dir: &Path, json: bool) -> anyhow::Result<()> {
    let scenarios = read_scenarios(job, file)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| crate::error::Error::io("cannot create the output directory", dir, e))?;
    let spinner = super::progress_spinner();
    let envs = load_environments(job, &scenarios, &spinner)?;
    spinner.finish_and_clear();

    let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} scenarios, {elapsed} ({eta} left) {msg}",
        )
        .expect("a valid template"),
    );
    let summary = crate::batch::run(job, &scenarios, &envs, file, dir, &bar)?;
    bar.finish_and_clear();
    let outcomes = &summary.scenarios;
    let (passed, failed, errors) = (summary.passed, summary.failed, summary.errors);
    let wall_ms = summary.wall_ms;
    if json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "{:<24} {:>7} {:>6} {:>11} {:>10} {:>11} {:>9}",
            "scenario", "verdict", "iters", "final err", "solve ms", "closest m", "success"
        );
        let opt = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map_or("-".to_string(), f);
        for o in outcomes {
            // An asterisk: stopped at the iteration limit.
            let iterations = match (o.iterations, o.converged) {
                (Some(i), Some(false)) => format!("{i}*"),
                (Some(i), _) => i.to_string(),
                (None, _) => "-".into(),
            };
            println!(
                "{:<24} {:>7} {:>6} {:>11} {:>10} {:>11} {:>9}",
                o.name,
                o.verdict.name(),
                iterations,
                opt(o.final_error, &|v| format!("{v:.4e}")),
                opt(o.solve_ms, &|v| format!("{v:.1}")),
                opt(o.closest_distance, &|v| format!("{v:+.4}")),
                opt(o.success_score, &|v| format!("{v:.2}")),
            );
        }
        for o in outcomes {
            if let Some(e) = &o.error {
                println!("  {}: error: {e}", o.name);
            }
            for r in &o.reasons {
                println!("  {}: {r}", o.name);
            }
        }
        println!(
            "{} scenarios in {:.2} s on {} threads: {passed} pass, {failed} fail, {errors} \
             error(s); wrote {}/<name>.csv, .report.json, .check.json and summary.json",
            outcomes.len(),
            wall_ms / 1e3,
            summary.threads,
            dir.display()
        );
    }
    if errors > 0 {
        anyhow::bail!(
            "{errors} of {} scenarios could not be solved (see above)",
            outcomes.len()
        );
    }
    if failed > 0 {
        eprintln!(
            "clamp: {failed} of {} scenarios failed the pre-execution check (see above)",
            outcomes.len()
        );
        return Err(super::check::CheckFailed.into());
    }
    match summary.not_converged_failure(job.solver.max_iterations) {
        Some(failure) => Err(failure.into()),
        None => Ok(()),
    }
}
