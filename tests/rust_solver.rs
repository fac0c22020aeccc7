//! The pure-Rust solver (`clamp::solver::rust`): answers known in closed form, clear errors on
//! singular systems and bad input, and (feature `gtsam`) the same path as GTSAM's optimisers on
//! GPMP2's WAM example and on random planar point-robot problems.

mod common;

use clamp::gp;
use clamp::problem::planning::{planning_problem, Boundary, PlanningSettings};
use clamp::problem::{
    init, Factor, GaussianProcessPriorLinear, JointPrior, LearnedWorkspacePrior, Problem,
    StateVariable, WorkspaceStatePrior,
};
use clamp::robot::builtin::builtin;
use clamp::solver::{rust, Optimizer, SolverError, SolverSettings};
use common::{cubic_hermite, Lcg};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

const OPTIMIZERS: [Optimizer; 3] = [
    Optimizer::LevenbergMarquardt,
    Optimizer::GaussNewton,
    Optimizer::Dogleg,
];

fn with(optimizer: Optimizer) -> SolverSettings {
    SolverSettings {
        optimizer,
        ..SolverSettings::default()
    }
}

/// A point robot (C(θ) = θ) under a learned prior alone: the problem is linear and Gaussian, and
/// its MAP is the prior mean, x_0 = μ₀, x_{i+1} = Φ_i x_i + u_i.
#[test]
fn a_linear_gaussian_problem_is_solved_to_its_closed_form_mean() {
    let mut rng = Lcg::new(17);
    let (n, intervals, dt) = (2, 12, 0.1);
    let robot = Arc::new(builtin("point2d").unwrap());
    let mut problem = Problem::for_robot(robot, intervals, dt).unwrap();
    let mu0 = rng.vector(2 * n, -1.0, 1.0);
    problem
        .add(Factor::WorkspaceStatePrior(WorkspaceStatePrior {
            state: 0,
            mean: mu0.clone(),
            covariance: rng.spd(2 * n) * 1e-2,
        }))
        .unwrap();
    let mut mean = vec![mu0];
    for i in 0..intervals {
        let phi =
            gp::transition(n, dt) + DMatrix::from_fn(2 * n, 2 * n, |_, _| rng.uniform(-0.1, 0.1));
        let u = rng.vector(2 * n, -0.1, 0.1);
        mean.push(&phi * &mean[i] + &u);
        problem
            .add(Factor::LearnedWorkspacePrior(LearnedWorkspacePrior {
                from_state: i,
                phi,
                u,
                q: rng.spd(2 * n) * 1e-3,
            }))
            .unwrap();
    }
    let initial = init::straight_line(
        &DVector::zeros(n),
        &DVector::from_element(n, 1.0),
        intervals,
        dt,
    )
    .unwrap();
    for optimizer in OPTIMIZERS {
        let s = rust::solve(&problem, &initial, &with(optimizer)).unwrap();
        assert!(s.initial_error > 10.0, "{optimizer:?}: {}", s.initial_error);
        assert!(
            s.final_error < 1e-12,
            "{optimizer:?}: {} -> {} in {}",
            s.initial_error,
            s.final_error,
            s.iterations
        );
        for (i, m) in mean.iter().enumerate() {
            let got = DVector::from_iterator(
                2 * n,
                s.trajectory.positions[i]
                    .iter()
                    .chain(s.trajectory.velocities[i].iter())
                    .copied(),
            );
            assert!(
                (&got - m).amax() < 1e-9,
                "{optimizer:?}, state {i}: {got} vs {m}"
            );
        }
        if optimizer == Optimizer::GaussNewton {
            // One Newton step solves a linear problem; the second only confirms it.
            assert!(s.iterations <= 2, "{}", s.iterations);
        }
    }
}

/// GP interpolation between two fixed states: the minimum-acceleration (cubic) trajectory.
#[test]
fn planning_without_obstacles_gives_the_cubic_between_the_ends() {
    let start = Boundary {
        conf: DVector::from_vec(vec![0.3, -1.0, 2.0]),
        vel: DVector::from_vec(vec![0.0, 0.5, -0.2]),
    };
    let goal = Boundary {
        conf: DVector::from_vec(vec![-0.4, 1.2, 0.5]),
        vel: DVector::zeros(3),
    };
    let settings = PlanningSettings {
        total_step: 20,
        total_time: 2.0,
        conf_prior_sigma: 1e-7,
        vel_prior_sigma: 1e-7,
        ..PlanningSettings::default()
    };
    let problem = planning_problem(&start, &goal, &settings).unwrap();
    let dt = problem.delta_t();
    let initial = init::straight_line(&start.conf, &goal.conf, 20, dt).unwrap();
    for optimizer in OPTIMIZERS {
        let s = rust::solve(&problem, &initial, &with(optimizer)).unwrap();
        for i in 0..=20 {
            let (p, v) = cubic_hermite(
                &start.conf,
                &start.vel,
                &goal.conf,
                &goal.vel,
                2.0,
                i as f64 * dt,
            );
            assert!(
                (&s.trajectory.positions[i] - p).amax() < 1e-6,
                "{optimizer:?}, state {i}"
            );
            assert!(
                (&s.trajectory.velocities[i] - v).amax() < 1e-6,
                "{optimizer:?}, state {i}"
            );
        }
        assert_eq!(s.errors.len(), 3, "{:?}", s.errors);
        let sum: f64 = s.errors.values().sum();
        assert!((sum - s.final_error).abs() <= 1e-12 * s.final_error.max(1.0));
    }
}

#[test]
fn an_unconstrained_variable_is_a_clear_error_for_the_undamped_optimizers() {
    // Only q_0 is pinned: constant-velocity motions from q_0 are all equally likely, so JᵀJ is
    // singular. GTSAM throws IndeterminantLinearSystemException here for Gauss–Newton and dogleg;
    // LM's damping makes every try solvable.
    let mut problem = Problem::new(2, 4, 0.1).unwrap();
    problem
        .add(Factor::JointPrior(JointPrior {
            state: 0,
            variable: StateVariable::Position,
            mean: DVector::zeros(2),
            sigma: 1e-3,
        }))
        .unwrap();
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
    let initial =
        init::straight_line(&DVector::zeros(2), &DVector::from_element(2, 1.0), 4, 0.1).unwrap();
    for optimizer in [Optimizer::GaussNewton, Optimizer::Dogleg] {
        let err = rust::solve(&problem, &initial, &with(optimizer)).unwrap_err();
        assert!(
            matches!(err, SolverError::IndeterminantLinearSystem(_))
                && err.to_string().contains("singular or indefinite"),
            "{optimizer:?}: {err}"
        );
    }
    let s = rust::solve(&problem, &initial, &with(Optimizer::LevenbergMarquardt)).unwrap();
    assert!(s.final_error < s.initial_error);
}

#[test]
fn bad_settings_and_initial_values_are_errors() {
    let problem = planning_problem(
        &Boundary::at_rest(DVector::zeros(2)),
        &Boundary::at_rest(DVector::from_element(2, 1.0)),
        &PlanningSettings::default(),
    )
    .unwrap();
    let good =
        init::straight_line(&DVector::zeros(2), &DVector::from_element(2, 1.0), 10, 0.1).unwrap();
    let short =
        init::straight_line(&DVector::zeros(2), &DVector::from_element(2, 1.0), 9, 0.1).unwrap();
    let err = rust::solve(&problem, &short, &SolverSettings::default()).unwrap_err();
    assert!(
        err.to_string().contains("10 states, the problem has 11"),
        "{err}"
    );
    let bad = SolverSettings {
        lambda_factor: 0.5,
        ..SolverSettings::default()
    };
    let err = rust::solve(&problem, &good, &bad).unwrap_err();
    assert!(err.to_string().contains("lambda_factor"), "{err}");
    let bad = SolverSettings {
        optimizer: Optimizer::Dogleg,
        delta_initial: 0.0,
        ..SolverSettings::default()
    };
    let err = rust::solve(&problem, &good, &bad).unwrap_err();
    assert!(err.to_string().contains("delta_initial"), "{err}");
}

#[test]
fn lm_counts_only_accepted_steps_and_stops_at_max_iterations() {
    let problem = planning_problem(
        &Boundary::at_rest(DVector::zeros(2)),
        &Boundary::at_rest(DVector::from_element(2, 1.0)),
        &PlanningSettings::default(),
    )
    .unwrap();
    let initial =
        init::straight_line(&DVector::zeros(2), &DVector::from_element(2, 1.0), 10, 0.1).unwrap();
    let one = SolverSettings {
        max_iterations: 1,
        ..SolverSettings::default()
    };
    let s = rust::solve(&problem, &initial, &one).unwrap();
    assert_eq!(s.iterations, 1);
    // At the solution nothing decreases the error: the next try stops without a step.
    let again = rust::solve(&problem, &s.trajectory, &SolverSettings::default()).unwrap();
    let full = rust::solve(&problem, &initial, &SolverSettings::default()).unwrap();
    let settled = rust::solve(&problem, &full.trajectory, &SolverSettings::default()).unwrap();
    assert!(again.final_error <= s.final_error);
    assert!(settled.iterations <= 1, "{}", settled.iterations);
    assert!((settled.final_error - full.final_error).abs() <= 1e-9 * full.final_error.max(1e-12));
}

/// The straight-line start of a planning problem.
#[cfg(feature = "gtsam")]
fn straight(problem: &Problem, start: &Boundary, goal: &Boundary) -> clamp::trajectory::Trajectory {
    init::straight_line(
        &start.conf,
        &goal.conf,
        problem.num_intervals(),
        problem.delta_t(),
    )
    .unwrap()
}

/// The two backends walked the same path: same iterations, q to 1e-5, final errors to 1e-6.
#[cfg(feature = "gtsam")]
fn assert_same_path(what: &str, gtsam: &clamp::solver::Solution, rust: &clamp::solver::Solution) {
    assert_eq!(gtsam.iterations, rust.iterations, "{what}: iterations");
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    assert!(
        rel(gtsam.initial_error, rust.initial_error) < 1e-9,
        "{what}: initial errors {} vs {}",
        gtsam.initial_error,
        rust.initial_error
    );
    assert!(
        rel(gtsam.final_error, rust.final_error) < 1e-6,
        "{what}: final errors {} vs {}",
        gtsam.final_error,
        rust.final_error
    );
    for (i, (a, b)) in gtsam
        .trajectory
        .positions
        .iter()
        .zip(&rust.trajectory.positions)
        .enumerate()
    {
        assert!((a - b).amax() < 1e-5, "{what}: state {i}: {a} vs {b}");
    }
    for (kind, e) in &gtsam.errors {
        assert!(
            (e - rust.errors[kind]).abs() <= 1e-6 * gtsam.final_error.max(1e-12),
            "{what}: {kind} {e} vs {}",
            rust.errors[kind]
        );
    }
}

#[cfg(feature = "gtsam")]
#[test]
fn gpmp2_s_wam_example_takes_the_same_path_in_both_backends() {
    use clamp::scene::datasets::Dataset;
    let field = Dataset::from_name("WAMDeskDataset")
        .unwrap()
        .field(&clamp::progress::Silent)
        .unwrap();
    let example = clamp::examples::wam_planning(Some(Arc::new(field))).unwrap();
    for optimizer in OPTIMIZERS {
        // GPMP2's optimiser settings (at most 50 iterations, relative tolerance 1e-2, LM from
        // λ = 100, dogleg from Δ = 0.2, a last iteration that raises the error undone) with
        // each optimiser.
        let s = SolverSettings {
            optimizer,
            ..example.settings.clone()
        };
        let g = clamp::solver::gtsam::solve(&example.problem, &example.initial, &s).unwrap();
        let r = rust::solve(&example.problem, &example.initial, &s).unwrap();
        assert!(r.iterations >= 3, "{optimizer:?}: {}", r.iterations);
        assert_same_path(&format!("WAM, {optimizer:?}"), &g, &r);
    }
}

#[cfg(feature = "gtsam")]
#[test]
fn random_planar_point_robot_problems_take_the_same_path_in_both_backends() {
    use clamp::problem::planning::robot_planning_problem;
    use nalgebra::Vector2;
    let mut rng = Lcg::new(2024);
    let robot = Arc::new(builtin("point2d").unwrap());
    for case in 0..6 {
        let discs: Vec<(Vector2<f64>, f64)> = (0..4)
            .map(|_| {
                (
                    Vector2::new(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)),
                    rng.uniform(0.05, 0.2),
                )
            })
            .collect();
        // The grid stops short of the start, so some queries fall outside it. Its odd origin
        // and cell size keep the straight-line start off the cell faces: the field's gradient
        // jumps across a face, so a state on one (as every third state would be on a 0.02 m
        // grid from −0.8) takes its gradient from whichever cell the last bit of its coordinate
        // picks, and the backends' different rounding would send them down different paths.
        let field = common::discs_field(&discs, Vector2::new(-0.8137, -0.8071), 0.0203, [81, 81]);
        let start = Boundary::at_rest(DVector::from_vec(vec![-0.9, rng.uniform(-0.7, 0.7)]));
        let goal = Boundary::at_rest(DVector::from_vec(vec![0.7, rng.uniform(-0.7, 0.7)]));
        let settings = PlanningSettings {
            total_step: 15,
            total_time: 3.0,
            epsilon: 0.1,
            cost_sigma: 0.05,
            obs_check_inter: 3,
            ..PlanningSettings::default()
        };
        let problem = robot_planning_problem(
            robot.clone(),
            Some(Arc::new(field)),
            &start,
            &goal,
            &settings,
        )
        .unwrap();
        let initial = straight(&problem, &start, &goal);
        for optimizer in OPTIMIZERS {
            let s = with(optimizer);
            let g = clamp::solver::gtsam::solve(&problem, &initial, &s).unwrap();
            let r = rust::solve(&problem, &initial, &s).unwrap();
            assert_same_path(&format!("case {case}, {optimizer:?}"), &g, &r);
        }
    }
}

fn clamp_plan(extra: &[&str], name: &str) -> std::process::Output {
    let dir = std::env::temp_dir().join(format!("clamp-rust-solver-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::process::Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args([
            "plan",
            "--start-conf=0,0.5",
            "--goal-conf=1,-0.5",
            "--json",
            "--out",
        ])
        .arg(dir.join(format!("{name}.csv")))
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn clamp_plan_runs_on_the_rust_backend_with_every_optimizer() {
    for optimizer in ["lm", "gn", "dogleg"] {
        let out = clamp_plan(&["--backend", "rust", "--optimizer", optimizer], optimizer);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{optimizer}: {stderr}");
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(report["backend"], "rust");
        assert!(report["iterations"].as_u64().unwrap() >= 1);
        assert!(report["goal_residual"].as_f64().unwrap() < 1e-3);
    }
}

#[cfg(feature = "gtsam")]
#[test]
fn cross_check_reports_how_far_the_backends_are_apart() {
    let out = clamp_plan(&["--backend", "rust", "--cross-check"], "cross");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &report["cross_check"];
    assert!(c["max_abs_dq"].as_f64().unwrap() < 1e-9, "{c}");
    assert!(c["max_abs_dqd"].as_f64().unwrap() < 1e-9, "{c}");
    assert!(
        c["final_error_relative_difference"].as_f64().unwrap() < 1e-9,
        "{c}"
    );
    assert_eq!(c["gtsam_iterations"], c["rust_iterations"]);
    assert!(
        c["gtsam_solve_ms"].as_f64().unwrap() > 0.0 && c["rust_solve_ms"].as_f64().unwrap() > 0.0
    );
}

#[cfg(not(feature = "gtsam"))]
#[test]
fn cross_check_without_the_gtsam_feature_is_a_clear_error() {
    let out = clamp_plan(&["--backend", "rust", "--cross-check"], "cross");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("--cross-check") && stderr.contains("without the `gtsam` feature"),
        "{stderr}"
    );
}
