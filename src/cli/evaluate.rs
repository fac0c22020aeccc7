//! `clamp evaluate`: leave-one-out evaluation of learning from demonstrations, with the mean and
//! ProMP baselines on the same folds, and a grid over learning settings (`clamp learn --auto`).

use super::args;
use super::fk::ChainArgs;
use super::learn::{DemoArgs, FitArgs};
use crate::evaluation::grid::{
    evaluate_grid, nested_leave_one_out, point_robot, Candidate, GridAxes, GridEvaluation,
};
use crate::evaluation::{Evaluation, EvaluationSettings, Metrics};
use clap::Args;
use std::sync::Arc;

/// Evaluate how well a skill learned from these demonstrations generalises (leave-one-out).
///
/// Before any robot moves: for each demonstration in turn (leave-one-out), learn from the others, reproduce from
/// the held-out demonstration's start (with --goal, also its goal) and compare with what the
/// demonstrator did. The same folds score two baselines: the mean of the training
/// demonstrations, and a ProMP (a Gaussian over --basis radial-basis weights per dimension)
/// conditioned on the same start.
///
/// Metrics per fold and method: mean position error (m, over the support states), final
/// position error, DTW distance (the mean distance along the paths' DTW alignment: shape,
/// forgiving timing), velocity RMSE (m/s) and, in 2D, the area swept between the paths (m²).
///
/// --grid KEY=V1,V2,.. (repeatable; keys lambda, coupling, states) evaluates every combination
/// (the flags' settings, the default, always among them) and chooses by leave-one-out mean
/// position error: the default stays unless another setting is at least 5 % better on average
/// and better on most folds. `clamp learn --auto` chooses the same way.
///
/// --nested checks that choice on unseen data (nested leave-one-out): for each demonstration in
/// turn, the choice is made from the others alone (their own leave-one-out), a skill is learned
/// from them with it and reproduces the held-out one. It prints, per held-out demonstration, the
/// settings chosen and the held-out error with them next to the default's. It searches the grid
/// of `learn --auto` unless --grid is given, and needs 4 or more demonstrations; it costs about
/// M × settings × (M − 1) reproductions, so few --states keep it quick.
/// The reproduction is clamp's MAP inference on a point robot of the demonstrations' dimension
/// unless --robot names an arm (then give --seed-conf for its inverse kinematics).
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct EvaluateArgs {
    #[command(flatten)]
    demos: DemoArgs,
    #[command(flatten)]
    fit: FitArgs,
    /// Robot whose end effector reproduces the skill [default: point2d or point3d]
    #[arg(long, value_name = "R")]
    robot: Option<String>,
    #[command(flatten)]
    chain: ChainArgs,
    /// IK seed for an arm's start configuration
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    seed_conf: Option<String>,
    /// Also hold the reproduction to the held-out demonstration's final position
    #[arg(long)]
    goal: bool,
    /// Leave-one-out folds (the protocol `clamp evaluate` runs; accepted for explicitness)
    #[arg(long)]
    loo: bool,
    /// ProMP basis functions per dimension
    #[arg(long, default_value_t = crate::evaluation::promp::PrompSettings::default().basis, value_name = "K")]
    basis: usize,
    /// A grid axis KEY=V1,V2,..: lambda, coupling (per-axis, full) or states; repeatable
    #[arg(long, value_name = "KEY=VALUES")]
    grid: Vec<String>,
    /// Nested leave-one-out of the settings search (the `learn --auto` grid unless --grid):
    /// held-out error of the chosen settings next to the default's
    #[arg(long)]
    nested: bool,
    /// Print the evaluation as JSON on stdout
    #[arg(long)]
    json: bool,
}

/// The grid's axes, each defaulting to the flags.
fn grid_axes(a: &EvaluateArgs) -> anyhow::Result<GridAxes> {
    let mut axes = GridAxes::single(&a.fit.settings()?, a.demos.states);
    for axis in &a.grid {
        axes.set_axis(axis)?;
    }
    Ok(axes)
}

pub fn run(a: EvaluateArgs) -> anyhow::Result<()> {
    let demos = a.demos.load()?;
    let dims = demos.first().map_or(0, |d| d.dims());
    let robot = match &a.robot {
        Some(r) => Arc::new(a.chain.robot(r)?),
        None => Arc::new(point_robot(dims)?),
    };
    let mut settings = EvaluationSettings::new(robot.clone());
    settings.goal = a.goal;
    settings.promp.basis = a.basis;
    if a.basis < 2 {
        anyhow::bail!("--basis must be at least 2, got {}", a.basis);
    }
    if let Some(text) = &a.seed_conf {
        let q = args::vector("--seed-conf", text)?;
        robot.check_dof("--seed-conf", q.as_slice())?;
        settings.seed = Some(q);
    }
    let base = a.fit.settings()?;
    settings.learn = base.clone();
    let prepare = a.demos.prepare_settings(None)?;
    let default = Candidate::of(&base, a.demos.states);
    if a.nested {
        let axes = if a.grid.is_empty() {
            GridAxes::auto(&base, a.demos.states)
        } else {
            grid_axes(&a)?
        };
        let candidates = axes.candidates_with(&default);
        let bar = super::progress_spinner();
        let nested =
            nested_leave_one_out(&demos, &prepare, &settings, &candidates, &default, &bar)?;
        bar.finish_and_clear();
        if a.json {
            println!("{}", serde_json::to_string_pretty(&nested)?);
        } else {
            println!("{}", nested.describe());
        }
        return Ok(());
    }
    let candidates = grid_axes(&a)?.candidates_with(&default);
    let bar = super::progress_spinner();
    let evaluations = evaluate_grid(&demos, &prepare, &base, &settings, &candidates, &bar)?;
    bar.finish_and_clear();
    let grid = GridEvaluation::new(evaluations, &default)?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&grid.to_json(&settings))?
        );
        return Ok(());
    }
    print_table(grid.best(), dims);
    if grid.evaluations.len() > 1 {
        println!("\n{}", grid.search.describe());
    }
    Ok(())
}

fn print_table(e: &Evaluation, dims: usize) {
    let area = dims == 2;
    let header = format!(
        "{:<28} {:<6} {:>10} {:>10} {:>10} {:>10}{}",
        "held out",
        "method",
        "mean mm",
        "final mm",
        "dtw mm",
        "vel mm/s",
        if area {
            format!(" {:>10}", "area cm²")
        } else {
            String::new()
        }
    );
    println!("{header}");
    let row = |name: &str, method: &str, m: &Metrics| {
        println!(
            "{:<28} {:<6} {:>10.2} {:>10.2} {:>10.2} {:>10.2}{}",
            name,
            method,
            m.mean_position_error * 1e3,
            m.final_position_error * 1e3,
            m.dtw_distance * 1e3,
            m.velocity_rmse * 1e3,
            m.swept_area
                .map_or(String::new(), |a| format!(" {:>10.2}", a * 1e4))
        );
    };
    let short = |s: &str| {
        std::path::Path::new(s)
            .file_name()
            .map_or(s.to_string(), |f| f.to_string_lossy().into_owned())
    };
    for f in &e.folds {
        let name = short(&f.held_out);
        row(&name, "clamp", &f.clamp);
        row("", "mean", &f.mean);
        row("", "promp", &f.promp);
    }
    println!();
    row("mean over folds", "clamp", &e.clamp);
    row("", "mean", &e.mean);
    row("", "promp", &e.promp);
}
