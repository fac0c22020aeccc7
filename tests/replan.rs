//! Incremental replanning (`clamp::replan`, `clamp replan`): an obstacle that moves into the path
//! mid-motion is avoided from the fixed state on, the executed part is kept, and the two
//! backends (ISAM2 and the warm-started Rust solve of the remaining horizon) agree.

use clamp::examples::{replanning_example, ReplanningExample};
use clamp::plan::Planner;
use clamp::problem::planning::Boundary;
#[cfg(feature = "gtsam")]
use clamp::problem::planning::PlanningSettings;
#[cfg(feature = "gtsam")]
use clamp::replan::ReplanSettings;
use clamp::replan::{Replanner, StateEstimate};
use clamp::solver::Backend;
#[cfg(feature = "gtsam")]
use clamp::solver::SolverSettings;
use clamp::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};
use std::process::Command;

/// The backend a test plans with: GTSAM where it is built, else Rust.
fn default_backend() -> Backend {
    if cfg!(feature = "gtsam") {
        Backend::Gtsam
    } else {
        Backend::Rust
    }
}

fn plan(example: &ReplanningExample) -> Trajectory {
    let planner = Planner {
        robot: Some(example.robot.clone()),
        environment: Some(&example.before),
        settings: example.settings.clone(),
        solver: example.solver.clone(),
    };
    planner
        .run(&example.start, &example.goal, default_backend(), false)
        .unwrap()
        .solution
        .trajectory
}

/// The smallest clearance of `traj` among `example`'s moved obstacles, along the GP interpolation.
fn clearance_in_moved(example: &ReplanningExample, traj: &Trajectory) -> f64 {
    let qc = DMatrix::identity(2, 2);
    clamp::clearance::check(&example.robot, &example.moved.field, traj, &qc, 10)
        .unwrap()
        .min_clearance
}

fn replanner(example: &ReplanningExample, traj: Trajectory, backend: Backend) -> Replanner {
    Replanner::new(
        Some(example.robot.clone()),
        Some(&example.before),
        example.settings.clone(),
        example.solver.clone(),
        traj,
        backend,
    )
    .unwrap()
}

#[cfg(feature = "gtsam")]
fn max_diff(a: &[DVector<f64>], b: &[DVector<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).amax())
        .fold(0.0, f64::max)
}

fn replan_moved_obstacle(backend: Backend) {
    let example = replanning_example().unwrap();
    let original = plan(&example);
    assert!(
        clearance_in_moved(&example, &original) < -0.02,
        "the original plan must run into the moved obstacle"
    );
    let mut r = replanner(&example, original.clone(), backend);
    // t = 0.55 s is between states 5 and 6: state 6 is fixed.
    assert_eq!(r.state_index_at(example.at).unwrap(), 6);
    assert_eq!(r.state_index_at(0.6).unwrap(), 6);
    assert_eq!(r.fix_state_at(example.at).unwrap(), 6);
    r.set_environment(Some(&example.moved)).unwrap();
    let replan = r.update().unwrap();
    assert_eq!(replan.from_state, 6);
    assert_eq!(replan.solution.trajectory.num_states(), 15);
    assert!(replan.solution.converged(&example.solver));
    let traj = &replan.trajectory;
    assert_eq!(traj.num_states(), 21);
    // The executed part is the original's, the fixed state held, the goal reached.
    assert_eq!(traj.positions[..6], original.positions[..6]);
    assert!((&traj.positions[6] - &original.positions[6]).amax() < 1e-3);
    assert!((&traj.positions[20] - &example.goal.conf).amax() < 1e-3);
    let clearance = clearance_in_moved(&example, traj);
    assert!(
        clearance > 0.05,
        "{backend:?}: the replanned trajectory still collides ({clearance} m)"
    );
}

#[test]
fn an_obstacle_moving_into_the_path_is_avoided_by_the_rust_warm_start() {
    replan_moved_obstacle(Backend::Rust);
}

#[cfg(feature = "gtsam")]
#[test]
fn an_obstacle_moving_into_the_path_is_avoided_by_isam2() {
    replan_moved_obstacle(Backend::Gtsam);
}

/// Tight tolerances for comparing the optima: both optimisers run until the error is flat.
#[cfg(feature = "gtsam")]
fn tight() -> SolverSettings {
    SolverSettings {
        max_iterations: 200,
        relative_error_tol: 1e-9,
        absolute_error_tol: 1e-12,
        ..SolverSettings::gpmp2_planning()
    }
}

#[cfg(feature = "gtsam")]
#[test]
fn isam2_and_the_rust_warm_start_reach_the_same_optimum() {
    let example = replanning_example().unwrap();
    let original = plan(&example);
    let answer = |backend| {
        let mut r = Replanner::with_settings(
            Some(example.robot.clone()),
            Some(&example.before),
            example.settings.clone(),
            tight(),
            ReplanSettings {
                relinearize_threshold: 1e-6,
            },
            original.clone(),
            backend,
        )
        .unwrap();
        r.fix_state_at(example.at).unwrap();
        r.set_environment(Some(&example.moved)).unwrap();
        r.change_goal(Boundary::at_rest(DVector::from_row_slice(&[1.5, 0.4])))
            .unwrap();
        r.update().unwrap()
    };
    let (isam, rust) = (answer(Backend::Gtsam), answer(Backend::Rust));
    let (a, b) = (&isam.solution, &rust.solution);
    // The fixed state cuts the chain: ISAM2's whole graph and the remaining horizon alone have
    // the same optimum after state 6, up to the pull of the states before it through the
    // fixing prior (σ = 1e-4), far below these bounds.
    let dq = max_diff(&a.trajectory.positions, &b.trajectory.positions);
    let dqd = max_diff(&a.trajectory.velocities, &b.trajectory.velocities);
    assert!(dq < 1e-4, "positions differ by {dq} rad");
    assert!(dqd < 1e-3, "velocities differ by {dqd} rad/s");
    let de = (a.final_error - b.final_error).abs() / b.final_error;
    assert!(de < 1e-4, "errors {} vs {}", a.final_error, b.final_error);
    assert!(a.final_error < a.initial_error);
}

#[cfg(feature = "gtsam")]
#[test]
fn replanning_twice_keeps_agreeing_and_the_estimates_pull_the_plan() {
    // A bare joint space: the minimum-acceleration trajectory, replanned at two times with a
    // measured state and an estimate; ISAM2 takes only the changes, Rust re-solves.
    let start = Boundary::at_rest(DVector::from_row_slice(&[0.0, 0.0, 0.0]));
    let goal = Boundary::at_rest(DVector::from_row_slice(&[1.0, -1.0, 0.5]));
    let settings = PlanningSettings {
        total_step: 12,
        total_time: 1.2,
        ..PlanningSettings::default()
    };
    let planner = Planner {
        robot: None,
        environment: None,
        settings: settings.clone(),
        solver: tight(),
    };
    let original = planner
        .run(&start, &goal, Backend::Rust, false)
        .unwrap()
        .solution
        .trajectory;
    let estimate = DVector::from_row_slice(&[0.9, -0.6, 0.2]);
    let answers: Vec<_> = [Backend::Gtsam, Backend::Rust]
        .into_iter()
        .map(|backend| {
            let mut r = Replanner::with_settings(
                None,
                None,
                settings.clone(),
                tight(),
                ReplanSettings {
                    relinearize_threshold: 1e-6,
                },
                original.clone(),
                backend,
            )
            .unwrap();
            r.fix_state(
                3,
                Boundary {
                    conf: &original.positions[3] + DVector::from_element(3, 0.05),
                    vel: original.velocities[3].clone(),
                },
            )
            .unwrap();
            let first = r.update().unwrap();
            r.fix_state_at(0.61).unwrap();
            r.add_state_estimate(StateEstimate {
                state: 9,
                conf: estimate.clone(),
                conf_sigma: 1e-3,
                vel: None,
                vel_sigma: 1.0,
            })
            .unwrap();
            let second = r.update().unwrap();
            (first, second)
        })
        .collect();
    let ((i1, i2), (r1, r2)) = (&answers[0], &answers[1]);
    assert_eq!((i1.from_state, i2.from_state), (3, 7));
    for (a, b) in [(i1, r1), (i2, r2)] {
        let dq = max_diff(&a.trajectory.positions, &b.trajectory.positions);
        assert!(
            dq < 1e-5,
            "state {}: positions differ by {dq}",
            a.from_state
        );
    }
    // The measured state is where the first replanning starts; the estimate pulls state 9.
    assert!((&i1.trajectory.positions[3] - &original.positions[3]).amax() > 0.049);
    assert!((&i2.trajectory.positions[9] - &estimate).amax() < 1e-2);
    assert!((&original.positions[9] - &estimate).amax() > 0.1);
}

#[test]
fn bad_times_states_and_estimates_are_refused_with_what_is_wrong() {
    let example = replanning_example().unwrap();
    let traj =
        clamp::problem::init::straight_line(&example.start.conf, &example.goal.conf, 20, 0.1)
            .unwrap();
    let mut r = replanner(&example, traj, Backend::Rust);
    let msg = |e: clamp::Error| e.to_string();
    assert!(msg(r.state_index_at(-0.1).unwrap_err()).contains(">= 0"));
    assert!(msg(r.state_index_at(f64::NAN).unwrap_err()).contains("finite"));
    assert!(msg(r.state_index_at(1.95).unwrap_err()).contains("nothing remains to replan"));
    assert_eq!(r.state_index_at(0.0).unwrap(), 0);
    assert_eq!(r.state_index_at(0.3 + 1e-12).unwrap(), 3);
    assert_eq!(r.fix_state_at(0.75).unwrap(), 8);
    assert!(msg(r.fix_state_at(0.2).unwrap_err()).contains("already fixed"));
    let bad = Boundary::at_rest(DVector::from_row_slice(&[0.0]));
    assert!(msg(r.fix_state(9, bad.clone()).unwrap_err()).contains("1 values"));
    assert!(msg(r.change_goal(bad).unwrap_err()).contains("goal"));
    let estimate = |state, conf_sigma| StateEstimate {
        state,
        conf: DVector::zeros(2),
        conf_sigma,
        vel: None,
        vel_sigma: 1.0,
    };
    assert!(msg(r.add_state_estimate(estimate(2, 0.1)).unwrap_err()).contains("remaining horizon"));
    assert!(msg(r.add_state_estimate(estimate(10, 0.0)).unwrap_err()).contains("conf_sigma"));
}

fn clamp_cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-replan-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn clamp_replan_avoids_the_moved_obstacle_and_exits_3_if_it_cannot() {
    let dir = scratch("cli");
    let before = dir.join("before.json");
    let moved = dir.join("moved.json");
    std::fs::write(&before, clamp::examples::REPLAN_SCENE).unwrap();
    std::fs::write(&moved, clamp::examples::REPLAN_MOVED_SCENE).unwrap();
    let (plan_csv, new_csv) = (dir.join("plan.csv"), dir.join("new.csv"));
    let backend = default_backend().name();
    let common = [
        "--robot",
        "planar-2link",
        "--cost-sigma",
        "0.05",
        "--backend",
        backend,
    ];
    let out = clamp_cli()
        .args(["plan", "--start-conf", "-0.2,0.9", "--goal-conf", "1.6,0.3"])
        .args(["--steps", "20", "--total-time", "2", "--scene"])
        .arg(&before)
        .args(common)
        .arg("--out")
        .arg(&plan_csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let replan = |scene: &std::path::Path, at: &str, extra: &[&str]| {
        clamp_cli()
            .arg("replan")
            .arg("--from")
            .arg(&plan_csv)
            .args(["--at", at, "--scene"])
            .arg(scene)
            .args(common)
            .args(extra)
            .arg("--out")
            .arg(&new_csv)
            .output()
            .unwrap()
    };
    let out = replan(&moved, "0.55", &["--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(report["min_clearance"].as_f64().unwrap() > 0.05, "{report}");
    assert_eq!(
        report["optimizer"],
        if cfg!(feature = "gtsam") {
            "isam2"
        } else {
            "dogleg"
        }
    );
    assert_eq!(report["support_states"], 15);
    let new = Trajectory::load_csv(&new_csv).unwrap();
    assert_eq!(new.num_states(), 21);
    // The state the arm is in is kept; a goal inside the obstacle is refused.
    let out = replan(&moved, "0.55", &["--goal-conf", "1.05,0.0"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("goal configuration"));
    let out = replan(&moved, "5", &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing remains to replan"));
    // With one iteration the Rust optimiser cannot get clear: collision, exit status 3; one
    // ISAM2 update is an iteration limit reached, 4.
    let out = clamp_cli()
        .arg("replan")
        .arg("--from")
        .arg(&plan_csv)
        .args([
            "--at",
            "0.55",
            "--robot",
            "planar-2link",
            "--cost-sigma",
            "0.05",
        ])
        .args(["--backend", "rust", "--max-iter", "1", "--scene"])
        .arg(&moved)
        .arg("--out")
        .arg(&new_csv)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    if cfg!(feature = "gtsam") {
        let out = replan(&moved, "0.55", &["--max-iter", "1"]);
        assert_eq!(
            out.status.code(),
            Some(4),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn clamp_replan_help_explains_time_and_flags() {
    let out = clamp_cli().args(["replan", "--help"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for flag in [
        "--from",
        "--at",
        "--goal-conf",
        "--state-conf",
        "--scene",
        "--out",
        "--backend",
    ] {
        assert!(text.contains(flag), "--help lacks {flag}:\n{text}");
    }
    assert!(text.contains("⌈t/Δt⌉"), "{text}");
}

/// `examples/replan_moving_obstacle.rs`, compiled in: it fails when the replanned trajectory
/// collides or the executed part changes.
#[path = "../examples/replan_moving_obstacle.rs"]
mod replan_moving_obstacle;

#[test]
fn the_moving_obstacle_example_runs() {
    replan_moving_obstacle::main().unwrap();
}
