//! `clamp learn`: demonstrations in, skill file out.

use crate::demonstration::{self, Alignment, LoadSettings, PrepareSettings};
use crate::skill::{self, Coupling, LearnSettings};
use anyhow::Context;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AlignArg {
    /// Dynamic time warping onto the reference demonstration
    Dtw,
    /// None: the demonstrations are already aligned (time spans are scaled to the reference's)
    None,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum CouplingArg {
    /// One regression per axis on [1, p, ṗ] (CLAMP's code)
    PerAxis,
    /// One regression coupling all 2k coordinates (the paper's eq. 12-13)
    Full,
}

/// Learn a skill (a workspace trajectory prior) from demonstrations: align them in time, resample
/// them onto N + 1 support states, estimate missing velocities by cubic splines, and fit a linear
/// time-varying SDE per interval by ridge regression (CLAMP, CoRL 2017, §4.3).
///
/// DEMOS are CSV files (header row: t, position columns, optional velocity columns such as
/// t,px,py,pz,vx,vy,vz), directories of CSV files (one demonstration each, sorted by name), JSON
/// files ({"dt"?: f, "demos": [{"t"?: [...], "pos": [[...]], "vel"?: [[...]]}]}) or NPY arrays
/// (M × T × D positions, with --dt).
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct LearnArgs {
    /// Demonstration files or directories
    #[arg(required = true, value_name = "DEMOS")]
    demos: Vec<PathBuf>,
    /// Print a summary of the learned skill as JSON on stdout (as `clamp prior --json`, plus
    /// timings)
    #[arg(long)]
    json: bool,
    /// Output skill file (JSON)
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Time alignment
    #[arg(long, value_enum, default_value = "dtw")]
    align: AlignArg,
    /// Reference demonstration for alignment and duration, by index in input order
    /// [default: the one of median length]
    #[arg(long, value_name = "M")]
    reference: Option<usize>,
    /// Number of support states N + 1 [default: the reference's number of samples]
    #[arg(long, value_name = "N")]
    states: Option<usize>,
    /// Ridge regularisation λ on the transition matrices
    #[arg(
        long,
        default_value_t = 1e-10,
        value_name = "F",
        allow_negative_numbers = true
    )]
    lambda: f64,
    /// How the coordinates are coupled in the regression
    #[arg(long, value_enum, default_value = "per-axis")]
    coupling: CouplingArg,
    /// Sample period in seconds: sample j is at j·dt, overriding any time column (needed for NPY
    /// and inputs without times)
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    dt: Option<f64>,
    /// CSV time column
    #[arg(long, default_value = "t", value_name = "NAME")]
    time_column: String,
    /// CSV position columns, comma-separated [default: all but time and velocity columns]
    #[arg(long, value_name = "A,B,..", value_delimiter = ',')]
    pos_columns: Option<Vec<String>>,
    /// CSV velocity columns, comma-separated, one per position column [default: found by name,
    /// vx for px or x; with --pos-columns and without this, velocities come from splines]
    #[arg(long, value_name = "A,B,..", value_delimiter = ',')]
    vel_columns: Option<Vec<String>>,
    /// Relative variance floor for covariances the demonstrations cannot determine (0: off)
    #[arg(
        long,
        default_value_t = 1e-6,
        value_name = "F",
        allow_negative_numbers = true
    )]
    variance_floor: f64,
    /// Skip the leave-one-out scores (M fewer fits)
    #[arg(long)]
    no_leave_one_out: bool,
}

pub fn run(a: LearnArgs) -> anyhow::Result<()> {
    if !(a.lambda.is_finite() && a.lambda >= 0.0) {
        anyhow::bail!("--lambda must be finite and ≥ 0, got {}", a.lambda);
    }
    if let Some(dt) = a.dt {
        if !(dt.is_finite() && dt > 0.0) {
            anyhow::bail!("--dt must be finite and > 0, got {dt}");
        }
    }
    if !(a.variance_floor.is_finite() && a.variance_floor >= 0.0) {
        anyhow::bail!(
            "--variance-floor must be finite and ≥ 0, got {}",
            a.variance_floor
        );
    }
    if a.states.is_some_and(|s| s < 2) {
        anyhow::bail!("--states must be at least 2");
    }
    let load = LoadSettings {
        time_column: a.time_column,
        position_columns: a.pos_columns,
        velocity_columns: a.vel_columns,
        delta_t: a.dt,
    };
    let demos = demonstration::load_all(&a.demos, &load)?;
    let prepare = PrepareSettings {
        alignment: match a.align {
            AlignArg::Dtw => Alignment::Dtw,
            AlignArg::None => Alignment::None,
        },
        reference: a.reference,
        num_states: a.states,
        ..PrepareSettings::default()
    };
    let start = std::time::Instant::now();
    let set = demonstration::prepare(&demos, &prepare)?;
    let prepare_ms = start.elapsed().as_secs_f64() * 1e3;
    let settings = LearnSettings {
        lambda: a.lambda,
        coupling: match a.coupling {
            CouplingArg::PerAxis => Coupling::PerAxis,
            CouplingArg::Full => Coupling::Full,
        },
        variance_floor: a.variance_floor,
        leave_one_out: !a.no_leave_one_out,
        ..LearnSettings::default()
    };
    let start = std::time::Instant::now();
    let skill = skill::learn(&set, &settings)?;
    let learn_ms = start.elapsed().as_secs_f64() * 1e3;
    skill
        .save(&a.out)
        .with_context(|| format!("cannot write the skill to {}", a.out.display()))?;
    for w in skill.warnings() {
        eprintln!("clamp: warning: {w}");
    }
    if a.json {
        let summary = serde_json::json!({
            "skill": super::prior::SkillSummary::new(&skill),
            "out": a.out.display().to_string(),
            "alignment_ms": prepare_ms,
            "learning_ms": learn_ms,
        });
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    println!(
        "learned a {} skill from {} demonstrations: {} support states (N = {}), {} dimensions, \
         dt {:.4} s, lambda {:e}",
        settings.coupling.name(),
        skill.num_demos(),
        skill.num_states(),
        skill.num_intervals(),
        skill.dims(),
        skill.delta_t(),
        skill.lambda()
    );
    println!(
        "alignment {} {:.2} ms, learning {:.2} ms{}; wrote {}",
        match prepare.alignment {
            Alignment::Dtw => "dtw",
            Alignment::None => "none",
        },
        prepare_ms,
        learn_ms,
        if settings.leave_one_out {
            " (with leave-one-out scores)"
        } else {
            ""
        },
        a.out.display()
    );
    Ok(())
}
