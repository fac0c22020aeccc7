//! The Rust API end to end: learn CLAMP's box-closing skill from the shipped demonstrations,
//! reproduce it on the JACO2 from a new start around a new obstacle, and check the result
//! before execution.
//!
//!     cargo run --release --example reproduce_with_obstacle
//!
//! Everything here is built from files: swap in your own demonstrations, robot and scene.

use clamp::check::{check_trajectory, CheckSettings};
use clamp::demonstration::{self, io::LoadSettings, Alignment, PrepareSettings};
use clamp::problem::init::{self, TrackingSettings};
use clamp::problem::reproduction::{reproduction_problem, ReproductionSettings, Scenario, Start};
use clamp::robot::builtin::builtin;
use clamp::scene::{Scene, SceneSettings};
use clamp::skill::{self, LearnSettings};
use clamp::solver::{self, Backend, SolverSettings};

use nalgebra::DVector;
use std::path::Path;
use std::sync::Arc;

fn main() -> anyhow::Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));

    // 1. Learn: read the demonstrations (t, p, ṗ columns), keep their timing, fit the prior.
    let load = LoadSettings {
        delta_t: Some(0.16),
        ..LoadSettings::default()
    };
    let demos = demonstration::load_all(&[root.join("data/box_closing")], &load)?;
    let set = demonstration::prepare(
        &demos,
        &PrepareSettings {
            alignment: Alignment::None,
            ..PrepareSettings::default()
        },
    )?;
    let skill = skill::learn(&set, &LearnSettings::default())?;
    println!(
        "learned from {} demonstrations: {} support states, dt {} s",
        skill.num_demos(),
        skill.num_states(),
        skill.delta_t()
    );

    // 2. The new situation: the JACO2, CLAMP's new start and new obstacle.
    let robot = Arc::new(builtin("jaco2")?);
    let scene = Scene::load(&root.join("data/scenes/box_closing_obstacle.json"))?;
    let field = Arc::new(scene.field(&SceneSettings::default(), &clamp::progress::Silent)?);
    let scenario = Scenario {
        start: Start::Position(DVector::from_row_slice(&[0.2054, -0.4722, 0.2625])),
        goal: None,
        via: Vec::new(),
    };
    let problem = reproduction_problem(
        &skill,
        robot.clone(),
        Some(field),
        &scenario,
        &ReproductionSettings::default(),
    )?;

    // 3. Solve: prior-tracking initialisation from a seed configuration, CLAMP's LM settings,
    //    the pure-Rust solver (Backend::Gtsam gives the same answer through GTSAM).
    let seed = DVector::from_row_slice(&[-1.24, 2.70, 5.26, -1.10, -0.09, -1.83]);
    let initial = init::track_skill(
        &skill,
        &robot,
        &scenario,
        Some(&seed),
        &TrackingSettings::default(),
    )?;
    let solution = solver::solve(Backend::Rust, &problem, &initial, &SolverSettings::clamp())?;
    println!(
        "solved in {} iterations, {:.0} ms: error {:.3e} -> {:.3e}",
        solution.iterations, solution.solve_ms, solution.initial_error, solution.final_error
    );

    // 4. Check before execution: exact collisions, limits, the success score.
    let report = check_trajectory(
        &robot,
        &solution.trajectory,
        Some(&scene),
        Some(&skill),
        &CheckSettings::default(),
    )?;
    let closest = report.collision.as_ref().and_then(|c| c.closest.clone());
    if let Some(c) = closest {
        println!(
            "closest approach {:+.4} m ({} of {} at t = {:.2} s)",
            c.distance, c.robot_shape, c.link, c.time
        );
    }
    if let Some(s) = &report.success {
        println!(
            "success score {:.2} per state; the demonstrations score {:.2} at worst",
            s.trajectory.score, s.threshold
        );
    }
    println!("verdict: {}", report.verdict);
    for r in &report.reasons {
        println!("  {r}");
    }
    solution
        .trajectory
        .save_csv(&std::env::temp_dir().join("box_closing_reproduction.csv"))?;
    Ok(())
}
