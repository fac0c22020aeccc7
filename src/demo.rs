//! The built-in example end to end (`clamp demo`): CLAMP's box-closing skill learned from the six
//! shipped demonstrations and reproduced on the JACO2 from CLAMP's new start in three scenes —
//! free, around CLAMP's new obstacle, and with an obstacle in front of the box (the paper's
//! failure case, which the pre-execution check must reject) — each checked as `clamp check`
//! does and drawn, with a summary.

use crate::check::{CheckReport, CheckSettings, Verdict};
use crate::environment::Environment;
use crate::error::{Result, ResultExt};
use crate::examples;
use crate::problem::reproduction::ReproductionSettings;
use crate::progress::Progress;
use crate::report::write_json;
use crate::reproduce::{Initialization, Reproducer, RunOptions};
use crate::solver::{Backend, SolverProfile, SolverSettings};
use nalgebra::{DMatrix, DVector};
use std::path::Path;
use std::sync::Arc;

/// How the demo runs.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoSettings {
    /// The solver backend.
    pub backend: Backend,
    /// The optimiser's settings profile.
    pub solver: SolverProfile,
    /// Also solve with the other backend and report how far the answers are apart.
    pub cross_check: bool,
}

impl Default for DemoSettings {
    /// The Rust backend (fast, and built in every configuration) with the corrected profile.
    fn default() -> Self {
        Self {
            backend: Backend::Rust,
            solver: SolverProfile::Corrected,
            cross_check: false,
        }
    }
}

/// One scene of the demo.
struct Case {
    name: &'static str,
    what: &'static str,
    /// A built-in scene (JSON text) and its file name.
    scene: Option<(&'static str, &'static str)>,
    settings: ReproductionSettings,
    expected: Verdict,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "free",
            what: "from CLAMP's new start",
            scene: None,
            settings: ReproductionSettings::default(),
            expected: Verdict::Pass,
        },
        Case {
            name: "obstacle",
            what: "from CLAMP's new start, around CLAMP's new obstacle",
            scene: Some((
                examples::BOX_CLOSING_OBSTACLE_SCENE,
                "box_closing_obstacle.json",
            )),
            settings: ReproductionSettings::default(),
            expected: Verdict::Pass,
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
            expected: Verdict::Fail,
        },
    ]
}

/// One row of the summary: a scene.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DemoScene {
    /// The scene's name (free, obstacle, blocked).
    pub scene: &'static str,
    /// What the scene is.
    pub description: &'static str,
    /// Optimiser iterations.
    pub iterations: usize,
    /// False when the optimiser stopped at its iteration limit.
    pub converged: bool,
    /// The graph error at the solution.
    pub final_error: f64,
    /// Solve time, milliseconds.
    pub solve_ms: f64,
    /// Distance of the first state from the requested start.
    pub start_residual: f64,
    /// The closest approach to an obstacle (exact check), metres; `None` without obstacles.
    pub closest_distance: Option<f64>,
    /// The demonstration-based success score.
    pub success_score: Option<f64>,
    /// The worst demonstration's score: the success threshold.
    pub success_threshold: Option<f64>,
    /// The pre-execution check's verdict.
    pub verdict: Verdict,
    /// The verdict the scene must get.
    pub expected: Verdict,
    /// Why the check failed.
    pub reasons: Vec<String>,
    /// The files written for this scene.
    pub files: Vec<String>,
}

/// The demo's summary (`summary.json`).
#[derive(Clone, Debug, serde::Serialize)]
pub struct DemoSummary {
    /// The backend.
    pub backend: Backend,
    /// The solver profile.
    pub solver: SolverProfile,
    /// The learned skill's file.
    pub skill: String,
    /// The prior figure's file.
    pub prior_figure: String,
    /// One row per scene.
    pub scenes: Vec<DemoScene>,
    /// Every verdict is the expected one.
    pub all_as_expected: bool,
}

/// What the demo produced: the summary and each scene's full check.
#[derive(Clone, Debug)]
pub struct DemoRun {
    /// The summary, also written to `summary.json`.
    pub summary: DemoSummary,
    /// Each scene's file stem and pre-execution check.
    pub checks: Vec<(String, CheckReport)>,
}

/// Runs the demo, writing into `dir` (created if missing) the skill, the prior figure and, per
/// scene, the trajectory (.csv), the solve report (.report.json), the check (.check.json) and
/// the figure (.png) and the HTML viewer of the motion (.html), then `summary.json`. What is being done goes to `progress`.
pub fn run(settings: &DemoSettings, dir: &Path, progress: &dyn Progress) -> Result<DemoRun> {
    std::fs::create_dir_all(dir)
        .map_err(|e| crate::error::Error::io("cannot create the output directory", dir, e))?;
    let file = |name: &str| dir.join(name);

    progress.set_message("learning the box-closing skill from 6 demonstrations");
    let skill = examples::box_closing_skill()?;
    let skill_path = file("box_closing.skill.json");
    skill.save(&skill_path)?;
    let prior_path = file("box_closing-prior.png");
    progress.set_message("drawing the learned prior");
    crate::plot::plot_prior(
        &skill,
        &[],
        &prior_path,
        crate::plot::figure_size(skill.dims()),
    )?;

    let robot = Arc::new(crate::robot::builtin::builtin("jaco2")?);
    let scenario = examples::box_closing_scenario();
    let mut scenes = Vec::new();
    let mut checks = Vec::new();
    for case in cases() {
        let stem = format!("box_closing-{}", case.name);
        let environment = match case.scene {
            None => None,
            Some((json, name)) => {
                progress.set_message(&format!("{}: sampling the field of {name}", case.name));
                let scene = examples::scene(json, name)?;
                let field = examples::scene_field(&scene)?;
                Some(Environment {
                    field: Arc::new(field),
                    scene: Some(scene),
                })
            }
        };
        progress.set_message(&format!("{}: reproducing {}", case.name, case.what));
        let reproducer = Reproducer {
            skill: &skill,
            robot: robot.clone(),
            environment: environment.as_ref(),
            settings: case.settings.clone(),
            solver: SolverSettings::profile(settings.solver),
        };
        let options = RunOptions {
            backend: settings.backend,
            initialization: Initialization::TrackFrom(DVector::from_row_slice(
                &examples::JACO2_SEED,
            )),
            cross_check: settings.cross_check,
            check: Some(CheckSettings::default()),
        };
        let r = reproducer
            .run(&scenario, &options)
            .with_context(|| format!("reproducing scene {}", case.name))?;
        let check = r.check.clone().expect("asked for");

        let csv = file(&format!("{stem}.csv"));
        let ee = crate::report::save_trajectory(&r.solution.trajectory, Some(&robot), &csv)?;
        let report_path = file(&format!("{stem}.report.json"));
        write_json(&report_path, &r.report)?;
        let check_path = file(&format!("{stem}.check.json"));
        write_json(&check_path, &check)?;

        progress.set_message(&format!("{}: drawing", case.name));
        let figure_path = file(&format!("{stem}.png"));
        let k = robot.workspace_dim();
        let ee_path = DMatrix::from_fn(k, ee.len(), |r, c| ee[c][r]);
        crate::plot::plot_reproduction(
            &crate::plot::ReproductionFigure {
                skill: &skill,
                path: &ee_path,
                field: r.problem.field().map(|f| f.as_ref()),
                arm: Some(crate::plot::ArmMotion {
                    robot: &robot,
                    trajectory: &r.solution.trajectory,
                }),
                title: format!("box closing on the JACO2 {}: {}", case.what, check.verdict),
            },
            &figure_path,
        )?;

        // The motion to watch before running it: the viewer of the solution at 50 Hz.
        let viewer_path = file(&format!("{stem}.html"));
        let motion = r.solution.trajectory.sample(50.0)?;
        crate::animation::write_viewer(
            &crate::animation::Motion {
                robot: &robot,
                times: &motion.times,
                positions: &motion.positions,
                scene: environment.as_ref().and_then(|e| e.scene.as_ref()),
                title: format!("box closing on the JACO2 {}: {}", case.what, check.verdict),
            },
            &viewer_path,
        )?;

        scenes.push(DemoScene {
            scene: case.name,
            description: case.what,
            iterations: r.solution.iterations,
            converged: r.report.converged,
            final_error: r.solution.final_error,
            solve_ms: r.solution.solve_ms,
            start_residual: r.report.start_residual,
            closest_distance: check
                .collision
                .as_ref()
                .and_then(|c| c.closest.as_ref().map(|cl| cl.distance)),
            success_score: check.success.as_ref().map(|s| s.trajectory.score),
            success_threshold: check.success.as_ref().map(|s| s.threshold),
            verdict: check.verdict,
            expected: case.expected,
            reasons: check.reasons.clone(),
            files: [&csv, &report_path, &check_path, &figure_path, &viewer_path]
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
        });
        checks.push((stem, check));
    }
    let all_as_expected = scenes.iter().all(|r| r.verdict == r.expected);
    let summary = DemoSummary {
        backend: settings.backend,
        solver: settings.solver,
        skill: path_text(&skill_path),
        prior_figure: path_text(&prior_path),
        scenes,
        all_as_expected,
    };
    write_json(&file("summary.json"), &summary)?;
    Ok(DemoRun { summary, checks })
}

fn path_text(p: &Path) -> String {
    p.display().to_string()
}
