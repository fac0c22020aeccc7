//! `clamp demo`: the built-in example end to end — learn CLAMP's box-closing skill from the
//! shipped demonstrations, reproduce it on the JACO2 from CLAMP's new start without and with
//! CLAMP's new obstacle, and with an obstacle in front of the box (the paper's failure case),
//! check each reproduction before execution, and write the trajectories, reports and figures.

use super::check::summary as check_summary;
use super::solve::{BackendArg, SolverArg};
use crate::check::CheckReport;
use crate::demo::{DemoSettings, DemoSummary};
use clap::Args;
use std::path::{Path, PathBuf};

/// Run the built-in example: CLAMP's box-closing skill, learned and reproduced.
///
/// 1. learns the skill from the six kinesthetic JACO2 demonstrations shipped with clamp
///    (no time alignment, one support state per sample, as CLAMP does) and draws the learned
///    prior (the paper's Figure 4);
/// 2. reproduces it on the JACO2 arm from CLAMP's new start (0.2054, -0.4722, 0.2625), with
///    CLAMP's reproduction settings and the --solver profile's optimiser, in three scenes:
///      free      no obstacle
///      obstacle  CLAMP's new obstacle beside the reaching motion
///      blocked   an obstacle in front of the box, where the lid is slid shut: the paper's
///                failure case, which the check must reject
/// 3. checks every reproduction as `clamp check` does (exact collisions with FCL, joint and
///    velocity limits, the demonstration-based success score) and draws it (Figure 5);
/// 4. prints a summary table. It exits non-zero if any verdict is not the expected one
///    (free and obstacle pass, blocked fails).
///
/// Files written into DIR: box_closing.skill.json, box_closing-prior.png and, per scene,
/// box_closing-<scene>.csv (trajectory), .report.json (solve), .check.json (check), .png
/// (figure), .html (the motion in a viewer to open in a browser; docs/animation.md), plus
/// summary.json.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
// The doc comment is `clamp demo --help` verbatim: the scene table is indented as a table under
// item 2 on purpose, which rustdoc's list rules would call over-indented.
#[allow(clippy::doc_overindented_list_items)]
pub struct DemoArgs {
    /// Output directory (created if missing)
    #[arg(long, value_name = "DIR", default_value = "clamp-demo")]
    out: PathBuf,
    /// Solver backend
    #[arg(long, value_enum, default_value_t = DemoSettings::default().backend.into())]
    backend: BackendArg,
    /// Optimiser settings (see docs/solver.md)
    #[arg(long, value_enum, default_value_t = DemoSettings::default().solver.into())]
    solver: SolverArg,
    /// Also solve with the other backend and report how far the two solutions are apart
    #[arg(long)]
    cross_check: bool,
    /// Print the summary as JSON on stdout instead of the table
    #[arg(long)]
    json: bool,
}

pub fn run(a: DemoArgs) -> anyhow::Result<()> {
    let settings = DemoSettings {
        backend: a.backend.into(),
        solver: a.solver.into(),
        cross_check: a.cross_check,
    };
    let bar = super::progress_spinner();
    let run = crate::demo::run(&settings, &a.out, &bar)?;
    bar.finish_and_clear();
    if a.json {
        println!("{}", serde_json::to_string_pretty(&run.summary)?);
    } else {
        print_table(&run.summary, &run.checks, &a.out);
    }
    if !run.summary.all_as_expected {
        anyhow::bail!(
            "the demo's checks did not come out as expected (free and obstacle pass, blocked \
             fails); see {}",
            a.out.join("summary.json").display()
        );
    }
    Ok(())
}

fn print_table(summary: &DemoSummary, checks: &[(String, CheckReport)], dir: &Path) {
    println!(
        "CLAMP box closing on the JACO2, learned from 6 demonstrations and reproduced from a new \
         start ({} backend, {} solver)\n",
        summary.backend.name(),
        summary.solver.name()
    );
    println!(
        "{:<9} {:>6} {:>11} {:>10} {:>11} {:>16} {:>8} {:>9}",
        "scene",
        "iters",
        "final err",
        "solve ms",
        "closest m",
        "success (min)",
        "verdict",
        "expected"
    );
    for r in &summary.scenes {
        let closest = r
            .closest_distance
            .map_or("-".to_string(), |d| format!("{d:+.4}"));
        let success = match (r.success_score, r.success_threshold) {
            (Some(s), Some(t)) => format!("{s:.2} ({t:.2})"),
            _ => "-".into(),
        };
        // An asterisk: stopped at the iteration limit.
        let iterations = format!("{}{}", r.iterations, if r.converged { "" } else { "*" });
        println!(
            "{:<9} {:>6} {:>11.4e} {:>10.1} {:>11} {:>16} {:>8} {:>9}",
            r.scene,
            iterations,
            r.final_error,
            r.solve_ms,
            closest,
            success,
            r.verdict.name(),
            r.expected.name()
        );
    }
    if summary.scenes.iter().any(|r| !r.converged) {
        println!("* stopped at the iteration limit before the error settled (see docs/solver.md)");
    }
    println!();
    for (stem, check) in checks {
        if !check.passed() {
            print!("{}", check_summary(check, stem));
        }
    }
    println!(
        "\nwrote into {}: the skill, the prior figure and, per scene, the trajectory (.csv), the \
         solve report (.report.json), the check (.check.json), the figure (.png) and the motion \
         to watch in a browser (.html); summary.json",
        dir.display()
    );
}
