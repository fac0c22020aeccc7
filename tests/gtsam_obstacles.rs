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
