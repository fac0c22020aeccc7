//! `clamp learn`: demonstrations in, skill file out.

use crate::demonstration::{self, Alignment, Demonstration, LoadSettings, PrepareSettings};
use crate::skill::{self, Coupling, LearnSettings, Skill, UpdateSettings};
use anyhow::Context;
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AlignArg {
    /// Dynamic time warping onto the reference demonstration, applied as a smooth strictly
    /// increasing time map fitted to the warping path (the path smoothed over 1/15 of its
    /// length, then a monotone cubic through it): positions are resampled through the map and
    /// velocities follow by the chain rule, with no repeated samples or steps
    Dtw,
    /// None: the demonstrations are already aligned (time spans are scaled to the reference's)
    None,
}

impl From<Alignment> for AlignArg {
    fn from(a: Alignment) -> Self {
        match a {
            Alignment::Dtw => AlignArg::Dtw,
            Alignment::None => AlignArg::None,
        }
    }
}

impl From<Coupling> for CouplingArg {
    fn from(c: Coupling) -> Self {
        match c {
            Coupling::PerAxis => CouplingArg::PerAxis,
            Coupling::Full => CouplingArg::Full,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum CouplingArg {
    /// One regression per axis on [1, p, ṗ] (CLAMP's code)
    PerAxis,
    /// One regression coupling all 2k coordinates (the paper's eq. 12-13)
    Full,
}

/// The demonstrations and how they are prepared for learning: shared by `clamp learn` and
/// `clamp evaluate`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Demonstration files or directories
    #[arg(required = true, value_name = "DEMOS")]
    pub demos: Vec<PathBuf>,
    /// Time alignment
    #[arg(long, value_enum, default_value_t = PrepareSettings::default().alignment.into())]
    pub align: AlignArg,
    /// Reference demonstration for alignment and duration, by index in input order
    /// [default: the one of median length]
    #[arg(long, value_name = "M")]
    pub reference: Option<usize>,
    /// Number of support states N + 1 [default: the reference's number of samples]
    #[arg(long, value_name = "N")]
    pub states: Option<usize>,
    /// Sample period in seconds: sample j is at j·dt, overriding any time column (needed for NPY
    /// and inputs without times)
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// CSV time column
    #[arg(long, default_value = "t", value_name = "NAME")]
    pub time_column: String,
    /// CSV position columns, comma-separated [default: all but time and velocity columns]
    #[arg(long, value_name = "A,B,..", value_delimiter = ',')]
    pub pos_columns: Option<Vec<String>>,
    /// CSV velocity columns, comma-separated, one per position column [default: found by name,
    /// vx for px or x; with --pos-columns and without this, velocities come from splines]
    #[arg(long, value_name = "A,B,..", value_delimiter = ',')]
    pub vel_columns: Option<Vec<String>>,
}

impl DemoArgs {
    /// Reads the demonstrations.
    pub fn load(&self) -> anyhow::Result<Vec<Demonstration>> {
        if let Some(dt) = self.dt {
            if !(dt.is_finite() && dt > 0.0) {
                anyhow::bail!("--dt must be finite and > 0, got {dt}");
            }
        }
        let load = LoadSettings {
            time_column: self.time_column.clone(),
            position_columns: self.pos_columns.clone(),
            velocity_columns: self.vel_columns.clone(),
            delta_t: self.dt,
        };
        Ok(demonstration::load_all(&self.demos, &load)?)
    }

    /// How to prepare them, with `states` support states (`None`: --states).
    pub fn prepare_settings(&self, states: Option<usize>) -> anyhow::Result<PrepareSettings> {
        let states = states.or(self.states);
        if states.is_some_and(|s| s < 2) {
            anyhow::bail!("--states must be at least 2");
        }
        Ok(PrepareSettings {
            alignment: match self.align {
                AlignArg::Dtw => Alignment::Dtw,
                AlignArg::None => Alignment::None,
            },
            reference: self.reference,
            num_states: states,
            ..PrepareSettings::default()
        })
    }
}

/// The regression's settings: shared by `clamp learn` and `clamp evaluate`.
#[derive(Args, Debug)]
pub struct FitArgs {
    /// Ridge regularisation λ on the transition matrices
    #[arg(
        long,
        default_value_t = LearnSettings::default().lambda,
        value_name = "F",
        allow_negative_numbers = true
    )]
    pub lambda: f64,
    /// How the coordinates are coupled in the regression
    #[arg(long, value_enum, default_value_t = LearnSettings::default().coupling.into())]
    pub coupling: CouplingArg,
    /// Relative variance floor for covariances the demonstrations cannot determine (0: off)
    #[arg(
        long,
        default_value_t = LearnSettings::default().variance_floor,
        value_name = "F",
        allow_negative_numbers = true
    )]
    pub variance_floor: f64,
}

impl FitArgs {
    pub fn settings(&self) -> anyhow::Result<LearnSettings> {
        if !(self.lambda.is_finite() && self.lambda >= 0.0) {
            anyhow::bail!("--lambda must be finite and ≥ 0, got {}", self.lambda);
        }
        if !(self.variance_floor.is_finite() && self.variance_floor >= 0.0) {
            anyhow::bail!(
                "--variance-floor must be finite and ≥ 0, got {}",
                self.variance_floor
            );
        }
        Ok(LearnSettings {
            lambda: self.lambda,
            coupling: match self.coupling {
                CouplingArg::PerAxis => Coupling::PerAxis,
                CouplingArg::Full => Coupling::Full,
            },
            variance_floor: self.variance_floor,
            ..LearnSettings::default()
        })
    }
}

/// Learn a skill (a workspace trajectory prior) from demonstrations.
///
/// Align them in time, resample them onto N + 1 support states, estimate missing velocities by cubic splines, and fit a linear
/// time-varying SDE per interval by ridge regression (CLAMP, CoRL 2017, §4.3).
///
/// DEMOS are CSV files (header row: t, position columns, optional velocity columns such as
/// t,px,py,pz,vx,vy,vz), directories of CSV files (one demonstration each, sorted by name), JSON
/// files ({"dt"?: f, "demos": [{"t"?: [...], "pos": [[...]], "vel"?: [[...]]}]}) or NPY arrays
/// (M × T × D positions, with --dt).
///
/// How many demonstrations: 2 suffice to learn, but the data determine the noise covariances Q_i
/// only from 5 demonstrations on with --coupling per-axis (4k + 1 with full), and the
/// first-state covariance Q₀ from 2k + 1 on (7 for 3-D demonstrations). With fewer, those
/// covariances come from --variance-floor and learning warns, stating both numbers.
///
/// --auto first picks λ and the coupling that reproduce held-out demonstrations best (see
/// `clamp evaluate`), keeping --lambda and --coupling (the defaults unless given) unless another
/// setting is at least 5 % better and better on most folds; `clamp evaluate --nested` shows how
/// the choice does on demonstrations it did not see.
///
/// --update SKILL adds DEMOS to a skill learned before (by Bayesian linear regression on the
/// statistics the skill file keeps): the result equals learning from all demonstrations at
/// once. The new demonstrations are aligned and resampled as the skill's were.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct LearnArgs {
    #[command(flatten)]
    demos: DemoArgs,
    #[command(flatten)]
    fit: FitArgs,
    #[command(flatten)]
    obstacles: super::obstacle_weight_args::ObstacleWeightArgs,
    /// Print a summary of the learned skill as JSON on stdout (as `clamp prior --json`, plus
    /// timings)
    #[arg(long)]
    json: bool,
    /// Output skill file (JSON)
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Skip the leave-one-out scores (M fewer fits)
    #[arg(long)]
    no_leave_one_out: bool,
    /// Choose λ and the coupling by leave-one-out reproduction (`clamp evaluate --grid
    /// lambda=1e-10,1e-6,1e-3 --grid coupling=per-axis,full` on a point robot of the
    /// demonstrations' dimension), then learn with the choice; --lambda and --coupling are the
    /// default it keeps unless another setting is at least 5 % better on average and on most
    /// folds
    #[arg(long)]
    auto: bool,
    /// Add DEMOS to this skill file instead of learning from DEMOS alone. The learning settings,
    /// the alignment (method and reference demonstration) and the support states come from the
    /// skill, so --lambda, --coupling, --variance-floor, --auto, --align, --reference and
    /// --states cannot be given with it, nor the --demo-scene flags (an obstacle-weighted skill
    /// cannot be updated). Needs a skill file of version 2 (learned by this clamp)
    #[arg(
        long,
        value_name = "SKILL",
        conflicts_with_all = ["lambda", "coupling", "variance_floor", "auto", "align", "reference", "states", "demo_scene", "demo_scenes", "obstacle_epsilon", "obstacle_sigma"]
    )]
    update: Option<PathBuf>,
}

pub fn run(a: LearnArgs) -> anyhow::Result<()> {
    if let Some(path) = &a.update {
        return run_update(&a, path);
    }
    let demos = a.demos.load()?;
    let prepare = a.demos.prepare_settings(None)?;
    let start = std::time::Instant::now();
    let (set, clock) = demonstration::prepare_with_clock(&demos, &prepare)?;
    let prepare_ms = start.elapsed().as_secs_f64() * 1e3;
    let mut settings = LearnSettings {
        leave_one_out: !a.no_leave_one_out,
        ..a.fit.settings()?
    };
    let mut auto = None;
    if a.auto {
        let search = crate::evaluation::grid::auto_settings(&set, &settings)?;
        settings.lambda = search.best.lambda;
        settings.coupling = search.best.coupling;
        auto = Some(search);
    }
    let start = std::time::Instant::now();
    let skill = a.obstacles.learn(&set, &settings)?.with_clock(clock)?;
    let learn_ms = start.elapsed().as_secs_f64() * 1e3;
    save_and_warn(&skill, &a.out)?;
    if a.json {
        let summary = serde_json::json!({
            "skill": skill.summary(),
            "out": a.out.display().to_string(),
            "alignment_ms": prepare_ms,
            "learning_ms": learn_ms,
            "auto": auto,
        });
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    if let Some(search) = &auto {
        println!("{}", search.describe());
    }
    println!("learned a skill: {}", super::prior::describe(&skill));
    print_timing(
        prepare.alignment,
        prepare_ms,
        "learning",
        learn_ms,
        settings.leave_one_out,
        &a.out,
    );
    Ok(())
}

/// `clamp learn --update SKILL DEMOS --out FILE`.
fn run_update(a: &LearnArgs, path: &Path) -> anyhow::Result<()> {
    let old = Skill::load(path)?;
    let context = || format!("cannot add demonstrations to {}", path.display());
    let clock = old.update_clock().with_context(context)?;
    let demos = a.demos.load()?;
    let start = std::time::Instant::now();
    let new = demonstration::prepare_onto(clock, &demos, PrepareSettings::default().max_dtw_cells)?;
    let prepare_ms = start.elapsed().as_secs_f64() * 1e3;
    let start = std::time::Instant::now();
    let settings = UpdateSettings {
        leave_one_out: !a.no_leave_one_out,
    };
    let skill = skill::update(&old, &new, None, &settings).with_context(context)?;
    let learn_ms = start.elapsed().as_secs_f64() * 1e3;
    save_and_warn(&skill, &a.out)?;
    if a.json {
        let summary = serde_json::json!({
            "skill": skill.summary(),
            "out": a.out.display().to_string(),
            "updated": path.display().to_string(),
            "demonstrations_before": old.num_demos(),
            "alignment_ms": prepare_ms,
            "learning_ms": learn_ms,
        });
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    println!(
        "updated {}: {} → {} demonstrations (added {})",
        path.display(),
        old.num_demos(),
        skill.num_demos(),
        new.names().join(", ")
    );
    println!("learned a skill: {}", super::prior::describe(&skill));
    print_timing(
        clock.alignment,
        prepare_ms,
        "update",
        learn_ms,
        settings.leave_one_out,
        &a.out,
    );
    Ok(())
}

/// Writes the skill file and prints learning's warnings on stderr.
fn save_and_warn(skill: &Skill, out: &Path) -> anyhow::Result<()> {
    skill
        .save(out)
        .with_context(|| format!("cannot write the skill to {}", out.display()))?;
    for w in skill.warnings() {
        eprintln!("clamp: warning: {w}");
    }
    Ok(())
}

/// "alignment dtw 15.67 ms, learning 2.25 ms (with leave-one-out scores); wrote skill.json".
fn print_timing(
    alignment: Alignment,
    prepare_ms: f64,
    step: &str,
    step_ms: f64,
    leave_one_out: bool,
    out: &Path,
) {
    println!(
        "alignment {} {prepare_ms:.2} ms, {step} {step_ms:.2} ms{}; wrote {}",
        alignment.name(),
        if leave_one_out {
            " (with leave-one-out scores)"
        } else {
            ""
        },
        out.display()
    );
}
