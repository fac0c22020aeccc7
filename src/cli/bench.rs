//! `clamp bench`: the fixed benchmark set, timed on both backends in one run.

use crate::examples::{self, Example};
use crate::solver::{self, Backend, Solution};
use clap::Args;
use indicatif::ProgressBar;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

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
    #[arg(long, default_value_t = 5, value_name = "K")]
    repeats: usize,
    /// Stop repeating a problem on a backend once its runs have taken this long, seconds
    #[arg(long, default_value_t = 5.0, value_name = "S")]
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
        default_value = "100,1000,10000",
        value_name = "N,..."
    )]
    point_sizes: Vec<usize>,
}

/// One timed problem on one backend.
#[derive(Debug, Serialize)]
struct Timing {
    name: String,
    backend: &'static str,
    /// `None` when the backend is unavailable or failed (see `error`).
    median_ms: Option<f64>,
    runs: usize,
    iterations: Option<usize>,
    /// Whether the optimiser stopped by its own test rather than at its iteration limit.
    converged: Option<bool>,
    ms_per_iteration: Option<f64>,
    final_error: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

#[derive(Debug, Serialize)]
struct BenchReport {
    machine: Machine,
    problems: Vec<Timing>,
    /// GTSAM median / Rust median, for problems both backends answered.
    ratios: BTreeMap<String, f64>,
}

#[derive(Debug, Serialize)]
struct Machine {
    cpus: usize,
    build: &'static str,
    clamp_version: &'static str,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

struct Limits {
    repeats: usize,
    max_seconds: f64,
}

/// Runs `once` up to `limits.repeats` times (at least once) and returns the median of the times
/// it reports and the last result.
fn repeat<T>(
    limits: &Limits,
    mut once: impl FnMut() -> anyhow::Result<(f64, T)>,
) -> anyhow::Result<(f64, usize, T)> {
    let mut times = Vec::new();
    let mut spent = 0.0;
    let mut last = None;
    while times.len() < limits.repeats.max(1) && (times.is_empty() || spent < limits.max_seconds) {
        let (ms, out) = once()?;
        times.push(ms);
        spent += ms / 1e3;
        last = Some(out);
    }
    let runs = times.len();
    Ok((median(times), runs, last.expect("at least one run")))
}

fn time_solve(example: &Example, backend: Backend, limits: &Limits) -> Timing {
    let result = repeat(limits, || {
        let s: Solution = solver::solve(
            backend,
            &example.problem,
            &example.initial,
            &example.settings,
        )?;
        Ok((s.solve_ms, s))
    });
    match result {
        Ok((ms, runs, s)) => Timing {
            name: example.name.clone(),
            backend: backend.name(),
            median_ms: Some(ms),
            runs,
            iterations: Some(s.iterations),
            converged: Some(s.converged(&example.settings)),
            ms_per_iteration: Some(ms / s.iterations.max(1) as f64),
            final_error: Some(s.final_error),
            error: None,
        },
        Err(e) => Timing {
            name: example.name.clone(),
            backend: backend.name(),
            median_ms: None,
            runs: 0,
            iterations: None,
            converged: None,
            ms_per_iteration: None,
            final_error: None,
            error: Some(super::error_message(&e)),
        },
    }
}

/// `example` solved with the default reproduction settings instead of its own (CLAMP's).
fn corrected(example: &Example) -> Example {
    Example {
        name: format!("{}, corrected solver", example.name),
        settings: crate::solver::SolverSettings::corrected(),
        ..example.clone()
    }
}

fn time_learning(limits: &Limits) -> anyhow::Result<Timing> {
    let demos = examples::box_closing_demonstrations()?;
    let (ms, runs, skill) = repeat(limits, || {
        let started = Instant::now();
        let skill = examples::learn_unaligned(&demos, &crate::skill::LearnSettings::default())?;
        Ok((started.elapsed().as_secs_f64() * 1e3, skill))
    })?;
    Ok(Timing {
        name: format!(
            "learn box closing ({} demos, {} states, leave-one-out)",
            skill.num_demos(),
            skill.num_states()
        ),
        backend: "rust",
        median_ms: Some(ms),
        runs,
        iterations: None,
        converged: None,
        ms_per_iteration: None,
        final_error: None,
        error: None,
    })
}

pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    if a.repeats == 0 {
        anyhow::bail!("--repeats must be at least 1");
    }
    if !(a.max_seconds >= 0.0 && a.max_seconds.is_finite()) {
        anyhow::bail!(
            "--max-seconds must be finite and ≥ 0, got {}",
            a.max_seconds
        );
    }
    if let Some(n) = a.point_sizes.iter().find(|&&n| n < 1) {
        anyhow::bail!("--point-sizes: N = {n}; each must be at least 1");
    }
    let limits = Limits {
        repeats: a.repeats,
        max_seconds: a.max_seconds,
    };
    let wanted = |name: &str| {
        a.only
            .as_ref()
            .is_none_or(|o| name.to_lowercase().contains(&o.to_lowercase()))
    };
    let bar = if a.json {
        ProgressBar::hidden()
    } else {
        super::progress_spinner()
    };
    let mut problems = Vec::new();
    if wanted("learn box closing") {
        bar.set_message("learning box closing");
        problems.push(time_learning(&limits)?);
    }

    // The problems, built once; fields are sampled before any clock starts.
    let mut set: Vec<Example> = Vec::new();
    let skill = examples::box_closing_skill()?;
    if wanted("box closing (jaco2, obstacle)") {
        bar.set_message("sampling CLAMP's obstacle field");
        let field = Arc::new(examples::box_closing_obstacle_field()?);
        let clamp = examples::box_closing_reproduction(&skill, Some(field))?;
        set.push(corrected(&clamp));
        set.push(clamp);
    }
    if wanted("reaching among boxes (jaco2-7), corrected solver") {
        bar.set_message("learning the reaching skill, sampling its boxes' field");
        let scene = examples::scene(examples::REACHING_BOXES_SCENE, "reaching_boxes.json")?;
        let field = Arc::new(examples::scene_field(&scene)?);
        let reach = examples::reaching_reproduction(&examples::reaching_skill()?, field)?;
        set.push(corrected(&reach));
    }
    if wanted("GPMP2 WAM example") {
        bar.set_message("building the WAMDeskDataset field");
        let field = crate::scene::datasets::Dataset::from_name("WAMDeskDataset")?
            .field(&ProgressBar::hidden())?;
        set.push(examples::wam_planning(Some(Arc::new(field)))?);
    }
    for &n in &a.point_sizes {
        if wanted(&format!("2D point skill, N = {n}")) {
            bar.set_message(format!("learning the 2D skill at N = {n}"));
            let skill = examples::point2d_skill(n + 1)?;
            set.push(examples::point2d_reproduction(&skill)?);
        }
    }
    for example in &set {
        for backend in [Backend::Gtsam, Backend::Rust] {
            if a.backend.is_some_and(|b| Backend::from(b) != backend) {
                continue;
            }
            bar.set_message(format!("{} on {}", example.name, backend.name()));
            problems.push(time_solve(example, backend, &limits));
        }
    }
    bar.finish_and_clear();

    let mut ratios = BTreeMap::new();
    for example in &set {
        let ms = |b: &str| {
            problems
                .iter()
                .find(|t| t.name == example.name && t.backend == b)
                .and_then(|t| t.median_ms)
        };
        if let (Some(g), Some(r)) = (ms("gtsam"), ms("rust")) {
            ratios.insert(example.name.clone(), g / r);
        }
    }
    let report = BenchReport {
        machine: Machine {
            cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            build: if cfg!(debug_assertions) {
                "debug"
            } else {
                "release"
            },
            clamp_version: env!("CARGO_PKG_VERSION"),
        },
        problems,
        ratios,
    };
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
