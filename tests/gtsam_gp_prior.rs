//! The C++ GaussianProcessPriorLinear and GTSAM's optimisers, driven from Rust through the bridge.
#![cfg(feature = "gtsam")]

mod common;

use approx::assert_relative_eq;
use clamp::gp;
use clamp::problem::planning::{planning_problem, Boundary, PlanningSettings};
use clamp::problem::{init, Factor, GaussianProcessPriorLinear, Problem};
use clamp::solver::gtsam::{evaluate_gp_prior_linear, solve};
use clamp::solver::{Optimizer, SolverError, SolverSettings};
use common::{central_difference, cubic_hermite, Lcg};
use nalgebra::{DMatrix, DVector};

#[test]
fn gp_prior_jacobians_match_central_differences() {
    let mut rng = Lcg::new(1);
    for trial in 0..20 {
        let n = 1 + trial % 7;
        let dt = rng.uniform(0.01, 1.0);
        let qc = rng.spd(n);
        let x: Vec<DVector<f64>> = (0..4).map(|_| rng.vector(n, -2.0, 2.0)).collect();
        let eval = evaluate_gp_prior_linear(dt, &qc, &x[0], &x[1], &x[2], &x[3]).unwrap();
        for key in 0..4 {
            let numeric = central_difference(
                |xk| {
                    let mut args = x.clone();
                    args[key] = xk.clone();
                    evaluate_gp_prior_linear(dt, &qc, &args[0], &args[1], &args[2], &args[3])
                        .unwrap()
                        .error
                },
                &x[key],
                1e-6,
            );
            assert_relative_eq!(eval.jacobians[key], numeric, epsilon = 1e-8);
        }
    }
}

#[test]
fn gp_prior_error_and_cost_match_the_rust_model() {
    let mut rng = Lcg::new(2);
    for trial in 0..20 {
        let n = 1 + trial % 7;
        let dt = rng.uniform(0.01, 1.0);
        let qc = rng.spd(n);
        let x: Vec<DVector<f64>> = (0..4).map(|_| rng.vector(n, -2.0, 2.0)).collect();
        let eval = evaluate_gp_prior_linear(dt, &qc, &x[0], &x[1], &x[2], &x[3]).unwrap();
        let e = gp::prior_error(dt, &x[0], &x[1], &x[2], &x[3]);
        assert_relative_eq!(eval.error, e, epsilon = 1e-12);
        let q_inv = gp::process_precision(&qc, dt).unwrap();
        let cost = 0.5 * (e.transpose() * &q_inv * &e)[(0, 0)];
        assert_relative_eq!(eval.cost, cost, max_relative = 1e-9);
        assert_relative_eq!(
            0.5 * eval.whitened_error.norm_squared(),
            cost,
            max_relative = 1e-9
        );
    }
}

#[test]
fn optimised_trajectory_matches_the_closed_form_cubic() {
    let mut rng = Lcg::new(3);
    for (trial, optimizer) in [
        Optimizer::LevenbergMarquardt,
        Optimizer::GaussNewton,
        Optimizer::Dogleg,
    ]
    .iter()
    .cycle()
    .take(9)
    .enumerate()
    {
        let n = 1 + trial % 4;
        let start = Boundary {
            conf: rng.vector(n, -2.0, 2.0),
            vel: rng.vector(n, -1.0, 1.0),
        };
        let goal = Boundary {
            conf: rng.vector(n, -2.0, 2.0),
            vel: rng.vector(n, -1.0, 1.0),
        };
        let settings = PlanningSettings {
            total_step: 5 + 3 * trial,
            total_time: rng.uniform(0.5, 3.0),
            // The cubic does not depend on Qc: any SPD weighting of ∫‖q̈‖² has the same minimiser.
            qc: Some(rng.spd(n)),
            conf_prior_sigma: 1e-6,
            vel_prior_sigma: 1e-6,
            ..PlanningSettings::default()
        };
        let problem = planning_problem(&start, &goal, &settings).unwrap();
        let initial = init::straight_line(
            &start.conf,
            &goal.conf,
            settings.total_step,
            problem.delta_t(),
        )
        .unwrap();
        let solver = SolverSettings {
            optimizer: *optimizer,
            ..SolverSettings::default()
        };
        let solution = solve(&problem, &initial, &solver).unwrap();
        let traj = &solution.trajectory;
        assert_eq!(traj.num_states(), settings.total_step + 1);
        for i in 0..traj.num_states() {
            let (p, v) = cubic_hermite(
                &start.conf,
                &start.vel,
                &goal.conf,
                &goal.vel,
                settings.total_time,
                traj.time(i),
            );
            assert_relative_eq!(traj.positions[i], p, epsilon = 1e-6);
            assert_relative_eq!(traj.velocities[i], v, epsilon = 1e-6);
        }
        assert!(solution.final_error < solution.initial_error);
        let by_kind: f64 = solution.errors.values().sum();
        assert_relative_eq!(by_kind, solution.final_error, max_relative = 1e-9);
    }
}

#[test]
fn a_gtsam_exception_surfaces_as_an_err_with_its_message() {
    // GP priors alone leave the trajectory's absolute position free: Gauss-Newton's elimination
    // meets a singular system and GTSAM throws IndeterminantLinearSystemException.
    let mut problem = Problem::new(2, 4, 0.1).unwrap();
    for from_state in 0..4 {
        problem
            .add(Factor::GaussianProcessPriorLinear(
                GaussianProcessPriorLinear {
                    from_state,
                    qc: DMatrix::identity(2, 2),
                },
            ))
            .unwrap();
    }
    let zero = DVector::zeros(2);
    let initial = init::straight_line(&zero, &DVector::from_vec(vec![1.0, 1.0]), 4, 0.1).unwrap();
    let settings = SolverSettings {
        optimizer: Optimizer::GaussNewton,
        ..SolverSettings::default()
    };
    match solve(&problem, &initial, &settings) {
        Err(SolverError::Gtsam(message)) => {
            assert!(
                message.contains("Indeterminant"),
                "unexpected message: {message}"
            )
        }
        other => panic!("expected a GTSAM error, got {other:?}"),
    }
}

#[test]
fn mismatched_initial_values_and_bad_settings_are_rejected_before_gtsam() {
    let start = Boundary::at_rest(DVector::zeros(3));
    let goal = Boundary::at_rest(DVector::from_element(3, 1.0));
    let problem = planning_problem(&start, &goal, &PlanningSettings::default()).unwrap();
    let short = init::straight_line(&start.conf, &goal.conf, 4, 0.1).unwrap();
    let err = solve(&problem, &short, &SolverSettings::default()).unwrap_err();
    assert!(matches!(err, SolverError::InitialTrajectory(_)), "{err}");
    let initial = init::straight_line(&start.conf, &goal.conf, 10, 0.1).unwrap();
    let bad = SolverSettings {
        lambda_factor: 0.5,
        ..SolverSettings::default()
    };
    let err = solve(&problem, &initial, &bad).unwrap_err();
    assert!(err.to_string().contains("lambda_factor = 0.5"), "{err}");
}
