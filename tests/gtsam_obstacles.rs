//! Obstacle factors on whole problems through the GTSAM backend, including GPMP2's WAM example.
#![cfg(feature = "gtsam")]

use clamp::problem::init;
use clamp::problem::planning::{robot_planning_problem, Boundary, PlanningSettings};
use clamp::robot::builtin::builtin;
use clamp::scene::datasets::Dataset;
use clamp::solver::gtsam::solve;
use clamp::solver::{Optimizer, SolverSettings};

use nalgebra::DVector;
use std::sync::Arc;

#[test]
fn gpmp2_s_wam_example_starts_from_gpmp2_s_initial_error() {
    // reference/gpmp2_datasets.md: GPMP2's BatchTrajOptimize3DArm reports 12,697,459.09.
    let field = Dataset::from_name("WAMDeskDataset")
        .unwrap()
        .field(&clamp::progress::Silent)
        .unwrap();
    let robot = Arc::new(builtin("wam").unwrap());
    let start = Boundary::at_rest(DVector::from_vec(vec![
        -0.8, -1.70, 1.64, 1.29, 1.1, -0.106, 2.2,
    ]));
    let goal = Boundary::at_rest(DVector::from_vec(vec![
        0.0, 0.94, 0.0, 1.6, 0.0, -0.919, 1.55,
    ]));
    let settings = PlanningSettings {
        total_step: 10,
        total_time: 2.0,
        epsilon: 0.2,
        cost_sigma: 0.02,
        obs_check_inter: 9,
        ..PlanningSettings::default()
    };
    let problem =
        robot_planning_problem(robot, Some(Arc::new(field)), &start, &goal, &settings).unwrap();
    assert_eq!(problem.factors().len(), 4 + 10 + 11 + 90);
    let initial = init::straight_line(&start.conf, &goal.conf, 10, problem.delta_t()).unwrap();
    let lm = SolverSettings {
        optimizer: Optimizer::LevenbergMarquardt,
        max_iterations: 100,
        relative_error_tol: 1e-2,
        ..SolverSettings::default()
    };
    let solution = solve(&problem, &initial, &lm).unwrap();
    let expected = 12_697_459.09;
    assert!(
        (solution.initial_error - expected).abs() < 0.01,
        "initial error {} vs GPMP2's {expected}",
        solution.initial_error
    );
    assert!(solution.final_error < 1e-2 * solution.initial_error);
    assert!(
        solution.errors["ObstacleSDFFactor"] >= 0.0
            && solution.errors.contains_key("ObstacleSDFFactorGP")
    );
}

/// `clamp plan`'s `--json` report for GPMP2's WAM example with the migration guide's flags
/// (GPMP2's settings only: no `--lambda-initial`, no `--delta-initial`) and `extra`.
fn plan_wam(extra: &[&str]) -> serde_json::Value {
    let out = std::env::temp_dir().join(format!(
        "clamp-gpmp2-wam-{}-{}.csv",
        std::process::id(),
        extra.join("_").replace(['/', '-'], "")
    ));
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args([
            "plan",
            "--robot",
            "wam",
            "--dataset",
            "WAMDeskDataset",
            "--start-conf=-0.8,-1.7,1.64,1.29,1.1,-0.106,2.2",
            "--goal-conf=0,0.94,0,1.6,0,-0.919,1.55",
            "--total-time",
            "2",
            "--steps",
            "10",
            "--epsilon",
            "0.2",
            "--cost-sigma",
            "0.02",
            "--obs-check-inter",
            "9",
            "--prior-sigma",
            "1e-4",
            "--qc",
            "1",
            "--json",
            "--out",
        ])
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&out);
    assert!(
        output.status.success(),
        "clamp plan {extra:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

#[test]
fn clamp_plan_with_gpmp2_s_lm_ends_at_gpmp2_s_final_error_on_both_backends() {
    // GPMP2's optimize() starts LM at λ = 100; GPMP2's WAM example then ends at 1808.356641.
    // GTSAM's own default, λ = 1e-5, ends at 1840.10: the test fails if the default drifts.
    for backend in ["gtsam", "rust"] {
        let report = plan_wam(&["--optimizer", "lm", "--backend", backend]);
        let final_error = report["final_error"].as_f64().unwrap();
        assert!(
            (final_error - 1808.356641).abs() < 1e-6,
            "{backend}: final error {final_error}, GPMP2's 1808.356641"
        );
        assert_eq!(report["iterations"], 5, "{backend}");
    }
}

#[test]
fn clamp_plan_s_dogleg_starts_from_gpmp2_s_trust_region_on_both_backends() {
    // Dogleg from Δ₀ = 0.2 (GPMP2's) ends at 1803.568019 in 8 iterations on this problem; from
    // GTSAM's Δ₀ = 1 it takes another path.
    let mut ends = Vec::new();
    for backend in ["gtsam", "rust"] {
        let report = plan_wam(&["--backend", backend]);
        let final_error = report["final_error"].as_f64().unwrap();
        assert!(
            (final_error - 1803.568019).abs() < 1e-6,
            "{backend}: final error {final_error}"
        );
        assert_eq!(report["iterations"], 8, "{backend}");
        ends.push(final_error);
    }
    let wide = plan_wam(&["--delta-initial", "1"]);
    assert!((wide["final_error"].as_f64().unwrap() - ends[0]).abs() > 1e-3);
}

#[test]
fn gauss_newton_s_last_increase_is_undone_as_gpmp2_s_final_iter_no_increase() {
    // On GPMP2's WAM example Gauss–Newton's fifth iteration raises the error: with GPMP2's
    // final_iter_no_increase the answer is the fourth iteration's values, as GPMP2 returns.
    let field = Dataset::from_name("WAMDeskDataset")
        .unwrap()
        .field(&clamp::progress::Silent)
        .unwrap();
    let example = clamp::examples::wam_planning(Some(Arc::new(field))).unwrap();
    let gn = |max_iterations, revert_increase| SolverSettings {
        optimizer: Optimizer::GaussNewton,
        max_iterations,
        revert_increase,
        ..SolverSettings::gpmp2_planning()
    };
    type Solve = fn(
        &clamp::problem::Problem,
        &clamp::trajectory::Trajectory,
        &SolverSettings,
    ) -> Result<clamp::solver::Solution, clamp::solver::SolverError>;
    let backends: [(&str, Solve); 2] = [("gtsam", solve), ("rust", clamp::solver::rust::solve)];
    for (name, solve) in backends {
        let four = solve(&example.problem, &example.initial, &gn(4, true)).unwrap();
        let kept = solve(&example.problem, &example.initial, &gn(5, true)).unwrap();
        let raised = solve(&example.problem, &example.initial, &gn(5, false)).unwrap();
        assert_eq!(kept.iterations, 5, "{name}");
        assert!(
            raised.final_error > four.final_error + 1.0,
            "{name}: the fifth iteration should raise the error: {} then {}",
            four.final_error,
            raised.final_error
        );
        assert_eq!(kept.final_error, four.final_error, "{name}");
        assert_eq!(kept.trajectory, four.trajectory, "{name}");
    }
}
