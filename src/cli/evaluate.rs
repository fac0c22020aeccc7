//! `clamp evaluate`: leave-one-out evaluation of learning from demonstrations, with the mean and
//! ProMP baselines on the same folds, and a grid over learning settings (`clamp learn --auto`).

use super::args;
use super::fk::ChainArgs;
use super::learn::{DemoArgs, FitArgs};
use crate::evaluation::grid::{evaluate_grid, point_robot, GridAxes, GridSearch};
use crate::evaluation::{Evaluation, EvaluationSettings, Metrics};
use crate::skill::Coupling;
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
/// and names the one with the lowest mean position error; `clamp learn --auto` learns with it.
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
    /// Print the evaluation as JSON on stdout
    #[arg(long)]
    json: bool,
}

/// The grid's axes, each defaulting to the flags.
fn grid_axes(a: &EvaluateArgs) -> anyhow::Result<GridAxes> {
    let base = a.fit.settings()?;
    let mut lambdas = vec![base.lambda];
    let mut couplings = vec![base.coupling];
    let mut states = vec![a.demos.states];
    for axis in &a.grid {
        let (key, values) = axis
            .split_once('=')
            .ok_or_else(|| anyhow::anyhow!("--grid {axis:?}: expected KEY=V1,V2,.."))?;
        let values: Vec<&str> = values.split(',').map(str::trim).collect();
        match key.trim() {
            "lambda" => {
                lambdas = values
                    .iter()
                    .map(|v| match v.parse::<f64>() {
                        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
                        _ => Err(anyhow::anyhow!(
                            "--grid lambda: {v:?} is not a finite number ≥ 0"
                        )),
                    })
                    .collect::<anyhow::Result<_>>()?
            }
            "coupling" => {
                couplings = values
                    .iter()
                    .map(|v| match *v {
                        "per-axis" => Ok(Coupling::PerAxis),
                        "full" => Ok(Coupling::Full),
                        _ => Err(anyhow::anyhow!(
                            "--grid coupling: {v:?} is not per-axis or full"
                        )),
                    })
                    .collect::<anyhow::Result<_>>()?
            }
            "states" => {
                states = values
                    .iter()
                    .map(|v| match v.parse::<usize>() {
                        Ok(n) if n >= 2 => Ok(Some(n)),
                        _ => Err(anyhow::anyhow!("--grid states: {v:?} is not a count ≥ 2")),
                    })
                    .collect::<anyhow::Result<_>>()?
            }
            other => anyhow::bail!(
                "--grid {other:?}: unknown setting; the grid takes lambda, coupling and states"
            ),
        }
    }
    Ok(GridAxes {
        lambdas,
        couplings,
        states,
    })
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
    let prepare = a.demos.prepare_settings(None)?;
    let candidates = grid_axes(&a)?.candidates();
    let bar = super::progress_spinner();
    let evaluations = evaluate_grid(&demos, &prepare, &base, &settings, &candidates, &bar)?;
    bar.finish_and_clear();
    let grid = GridSearch::new(
        evaluations
            .iter()
            .map(|(c, e)| (c.clone(), e.clamp.clone()))
            .collect(),
    )?;
    let best = &evaluations
        .iter()
        .find(|(c, _)| *c == grid.best)
        .expect("the best is one of them")
        .1;
    if a.json {
        let all: Vec<serde_json::Value> = evaluations
            .iter()
            .map(|(c, e)| serde_json::json!({"settings": c, "evaluation": e}))
            .collect();
        let out = serde_json::json!({
            "robot": robot.name(),
            "goal": a.goal,
            "promp_basis": a.basis,
            "evaluations": all,
            "best": grid.best,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    print_table(best, dims);
    if evaluations.len() > 1 {
        println!("\n{}", grid.describe());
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
