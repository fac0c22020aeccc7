//! Reproductions whose answer is known in closed form. A point robot's workspace state is its
//! joint state (C(θ) = θ), so without obstacles the reproduction is linear-Gaussian and its MAP
//! is the Gaussian conditional of the learned prior given the start.
#![cfg(feature = "gtsam")]

use clamp::examples;
use clamp::problem::reproduction::{reproduction_problem, ReproductionSettings, Scenario, Start};
use clamp::robot::builtin::builtin;
use clamp::solver::{self, Backend, Optimizer, SolverSettings};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

#[test]
fn a_2d_point_skill_reproduces_as_the_gaussian_conditional_of_its_prior_on_the_start() {
    let skill = examples::point2d_skill(31).unwrap();
    let start = skill.initial_mean().rows(0, 2) + DVector::from_row_slice(&[0.03, -0.04]);
    let scenario = Scenario {
        start: Start::Configuration(start.clone()),
        goal: None,
        via: Vec::new(),
    };
    // The joint-space smoothness prior is a second prior CLAMP multiplies in; make it flat
    // (Qc = 1e9: its precision is ~1e-12 of the learned one's) so that the MAP is the learned
    // prior's conditional alone.
    let settings = ReproductionSettings {
        qc: 1e9,
        ..ReproductionSettings::default()
    };
    let robot = Arc::new(builtin("point2d").unwrap());
    let problem = reproduction_problem(&skill, robot, None, &scenario, &settings).unwrap();
    let initial = clamp::problem::init::straight_line(
        &start,
        &(&start + DVector::from_row_slice(&[1.0, 0.0])),
        skill.num_intervals(),
        skill.delta_t(),
    )
    .unwrap();

    // Closed form: x ~ N(μ, K) over all states [p; ṗ]; condition on p_0 = start.
    let mu = skill.mean();
    let mu = DVector::from_column_slice(mu.as_slice());
    let k = skill.dense_covariance();
    let observed = [0usize, 1];
    let k_oo = DMatrix::from_fn(2, 2, |r, c| k[(observed[r], observed[c])]);
    let k_xo = DMatrix::from_fn(k.nrows(), 2, |r, c| k[(r, observed[c])]);
    let innovation = &start - mu.rows(0, 2);
    let conditional = &mu + &k_xo * k_oo.lu().solve(&innovation).unwrap();

    // A linear problem: Gauss–Newton lands on the MAP in one step; LM with CLAMP's settings
    // gets there too, more slowly. With CLAMP's Qc = 1 the smoothness prior moves the
    // MAP by 1e-2 (measured), which this tolerance catches.
    for (optimizer, tolerance) in [
        (Optimizer::GaussNewton, 1e-8),
        (Optimizer::LevenbergMarquardt, 1e-8),
    ] {
        let solver_settings = SolverSettings {
            optimizer,
            relative_error_tol: 1e-12,
            absolute_error_tol: 1e-12,
            ..SolverSettings::clamp()
        };
        let solution = solver::solve(Backend::Gtsam, &problem, &initial, &solver_settings).unwrap();
        let traj = &solution.trajectory;
        let mut worst = 0.0f64;
        for i in 0..traj.num_states() {
            let want = conditional.rows(4 * i, 4);
            for d in 0..2 {
                worst = worst.max((traj.positions[i][d] - want[d]).abs());
                worst = worst.max((traj.velocities[i][d] - want[2 + d]).abs());
            }
        }
        assert!(
            worst < tolerance,
            "{optimizer:?}: largest difference from the conditional mean {worst}"
        );
    }
}
