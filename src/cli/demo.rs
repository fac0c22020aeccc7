//! `clamp demo`: the built-in example end to end — learn CLAMP's box-closing skill from the
//! shipped demonstrations, reproduce it on the JACO2 from CLAMP's new start without and with
//! CLAMP's new obstacle, and with an obstacle in front of the box (the paper's failure case),
//! check each reproduction before execution, and write the trajectories, reports and figures.

use super::check::summary as check_summary;
use super::solve::{solve, write_json, write_trajectory, BackendArg, Report, SolverArg};
use crate::check::{check_trajectory, CheckReport, CheckSettings};
use crate::examples;
use crate::plot::{plot_prior, plot_reproduction, ArmMotion, ReproductionFigure};
use crate::problem::reproduction::ReproductionSettings;
use crate::scene::scene::Scene;
use crate::solver::SolverSettings;
use anyhow::Context;
use clap::Args;
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
/// (figure), plus summary.json.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct DemoArgs {
    /// Output directory (created if missing)
    #[arg(long, value_name = "DIR", default_value = "clamp-demo")]
    out: PathBuf,
    /// Solver backend
    #[arg(long, value_enum, default_value = "rust")]
    backend: BackendArg,
    /// Optimiser settings (see docs/solver.md)
    #[arg(long, value_enum, default_value = "corrected")]
    solver: SolverArg,
    /// Also solve with the other backend and report how far the two solutions are apart
    #[arg(long)]
    cross_check: bool,
    /// Print the summary as JSON on stdout instead of the table
    #[arg(long)]
    json: bool,
}

/// One scene of the demo.
struct Case {
    name: &'static str,
    what: &'static str,
    /// A built-in scene (JSON text) and its file name.
    scene: Option<(&'static str, &'static str)>,
    settings: ReproductionSettings,
    expect_pass: bool,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "free",
            what: "from CLAMP's new start",
            scene: None,
            settings: ReproductionSettings::default(),
            expect_pass: true,
        },
        Case {
            name: "obstacle",
            what: "from CLAMP's new start, around CLAMP's new obstacle",
            scene: Some((
                examples::BOX_CLOSING_OBSTACLE_SCENE,
                "box_closing_obstacle.json",
            )),
            settings: ReproductionSettings::default(),
            expect_pass: true,
        },
        Case {
            name: "blocked",
            what: "from CLAMP's new start, with an obstacle in front of the box",
            scene: Some((
                examples::BOX_CLOSING_BLOCKED_SCENE,
                "box_closing_blocked.json",
            )),
            settings: ReproductionSettings {
                cost_sigma: examples::BOX_CLOSING_BLOCKED_COST_SIGMA,
                ..ReproductionSettings::default()
            },
            expect_pass: false,
        },
    ]
}

/// One row of the summary.
#[derive(serde::Serialize)]
struct Row {
    scene: &'static str,
    description: &'static str,
    iterations: usize,
    /// False when the optimiser stopped at its iteration limit.
    converged: bool,
    final_error: f64,
    solve_ms: f64,
    start_residual: f64,
    /// The closest approach to an obstacle (exact check), metres; `None` without obstacles.
    closest_distance: Option<f64>,
    success_score: Option<f64>,
    /// The worst demonstration's score: the success threshold.
    success_threshold: Option<f64>,
    verdict: &'static str,
    expected: &'static str,
    reasons: Vec<String>,
    files: Vec<String>,
}

#[derive(serde::Serialize)]
struct Summary {
    backend: &'static str,
    solver: &'static str,
    skill: String,
    prior_figure: String,
    scenes: Vec<Row>,
    all_as_expected: bool,
}

pub fn run(a: DemoArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the output directory {}", a.out.display()))?;
    let file = |name: &str| a.out.join(name);
    let bar = super::progress_spinner();

    bar.set_message("learning the box-closing skill from 6 demonstrations");
    let skill = examples::box_closing_skill()?;
    let skill_path = file("box_closing.skill.json");
    skill.save(&skill_path)?;
    let prior_path = file("box_closing-prior.png");
    bar.set_message("drawing the learned prior");
    plot_prior(
        &skill,
        &[],
        &prior_path,
        crate::plot::figure_size(skill.dims()),
    )
    .with_context(|| format!("cannot plot to {}", prior_path.display()))?;

    let mut rows = Vec::new();
    let mut checks: Vec<(String, CheckReport)> = Vec::new();
    for case in cases() {
        let stem = format!("box_closing-{}", case.name);
        let (scene, field) = match case.scene {
            None => (None, None),
            Some((json, name)) => {
                bar.set_message(format!("{}: sampling the field of {name}", case.name));
                let scene: Scene = examples::scene(json, name)?;
                let field = examples::scene_field(&scene)?;
                (Some(scene), Some(Arc::new(field)))
            }
        };
        bar.set_message(format!("{}: reproducing {}", case.name, case.what));
        let mut example = examples::box_closing_reproduction_with(&skill, field, &case.settings)?;
        example.settings = SolverSettings::profile(a.solver.into());
        let solution = solve(
            a.backend,
            &example.problem,
            &example.initial,
            &example.settings,
        )
        .with_context(|| format!("reproducing scene {}", case.name))?;
        let traj = &solution.trajectory;
        let robot = example
            .problem
            .robot()
            .expect("a reproduction has a robot")
            .clone();

        let csv = file(&format!("{stem}.csv"));
        let ee = write_trajectory(traj, Some(&robot), &csv)?;
        let scenario = example
            .scenario
            .as_ref()
            .expect("a reproduction has a scenario");
        let mut report = Report::reproduction(
            a.backend,
            &example.settings,
            &example.problem,
            scenario,
            &solution,
            case.settings.qc,
        )?;
        if a.cross_check {
            bar.set_message(format!(
                "{}: solving again with the other backend",
                case.name
            ));
            report.cross_check(
                a.backend,
                &example.problem,
                &example.initial,
                &example.settings,
                &solution,
            )?;
        }
        let report_path = file(&format!("{stem}.report.json"));
        write_json(&report_path, &report)?;

        bar.set_message(format!("{}: checking before execution", case.name));
        let check = check_trajectory(
            &robot,
            traj,
            scene.as_ref(),
            Some(&skill),
            &CheckSettings::default(),
        )
        .with_context(|| format!("checking scene {}", case.name))?;
        let check_path = file(&format!("{stem}.check.json"));
        write_json(&check_path, &check)?;

        bar.set_message(format!("{}: drawing", case.name));
        let figure_path = file(&format!("{stem}.png"));
        let k = robot.workspace_dim();
        let ee_path = DMatrix::from_fn(k, ee.len(), |r, c| ee[c][r]);
        plot_reproduction(
            &ReproductionFigure {
                skill: &skill,
                path: &ee_path,
                field: example.problem.field().map(|f| f.as_ref()),
                arm: Some(ArmMotion {
                    robot: &robot,
                    trajectory: traj,
                }),
                title: format!("box closing on the JACO2 {}: {}", case.what, check.verdict),
            },
            &figure_path,
        )
        .with_context(|| format!("cannot plot to {}", figure_path.display()))?;

        rows.push(Row {
            scene: case.name,
            description: case.what,
            iterations: solution.iterations,
            converged: report.converged,
            final_error: solution.final_error,
            solve_ms: solution.solve_ms,
            start_residual: report.start_residual,
            closest_distance: check
                .collision
                .as_ref()
                .and_then(|c| c.closest.as_ref().map(|cl| cl.distance)),
            success_score: check.success.as_ref().map(|s| s.trajectory.score),
            success_threshold: check.success.as_ref().map(|s| s.threshold),
            verdict: check.verdict,
            expected: if case.expect_pass { "pass" } else { "fail" },
            reasons: check.reasons.clone(),
            files: [&csv, &report_path, &check_path, &figure_path]
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
        });
        checks.push((stem, check));
    }
    bar.finish_and_clear();

    let all_as_expected = rows.iter().all(|r| r.verdict == r.expected);
    let summary = Summary {
        backend: a.backend.name(),
        solver: crate::solver::SolverProfile::from(a.solver).name(),
        skill: skill_path.display().to_string(),
        prior_figure: prior_path.display().to_string(),
        scenes: rows,
        all_as_expected,
    };
    write_json(&file("summary.json"), &summary)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_table(&summary, &checks, &a.out);
    }
    if !all_as_expected {
        anyhow::bail!(
            "the demo's checks did not come out as expected (free and obstacle pass, blocked \
             fails); see {}",
            file("summary.json").display()
        );
    }
    Ok(())
}

fn print_table(summary: &Summary, checks: &[(String, CheckReport)], dir: &Path) {
    println!(
        "CLAMP box closing on the JACO2, learned from 6 demonstrations and reproduced from a new \
         start ({} backend, {} solver)\n",
        summary.backend, summary.solver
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
            r.scene, iterations, r.final_error, r.solve_ms, closest, success, r.verdict, r.expected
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
         solve report (.report.json), the check (.check.json) and the figure (.png); summary.json",
        dir.display()
    );
}
