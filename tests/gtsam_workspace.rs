//! Robot-based factors through the GTSAM backend: the learned workspace prior, the workspace
//! start/goal priors and the limit factors on whole problems.
#![cfg(feature = "gtsam")]

mod common;

use approx::assert_relative_eq;
use clamp::gp;
use clamp::problem::planning::{planning_problem, Boundary, PlanningSettings};
use clamp::problem::{
    init, Factor, GaussianPriorWorkspacePosition, GaussianProcessPriorLinear,
    JointLimitFactorVector, JointPrior, LearnedWorkspacePrior, Problem, StateVariable,
    WorkspaceStatePrior,
};
use clamp::robot::builtin::builtin;
use clamp::solver::gtsam::solve;
use clamp::solver::SolverSettings;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

fn prior(state: usize, variable: StateVariable, mean: DVector<f64>, sigma: f64) -> Factor {
    Factor::JointPrior(JointPrior {
        state,
        variable,
        mean,
        sigma,
    })
}

#[test]
fn on_a_point_robot_the_learned_prior_of_a_constant_velocity_model_is_the_gp_prior() {
    // For a point robot C(θ) = θ, so LearnedWorkspacePrior(Φ(Δt), 0, Q(Δt)) is the GP prior.
    let robot = Arc::new(builtin("point2d").unwrap());
    let start = Boundary {
        conf: DVector::from_vec(vec![0.1, -0.3]),
        vel: DVector::from_vec(vec![0.5, 0.0]),
    };
    let goal = Boundary {
        conf: DVector::from_vec(vec![1.2, 0.8]),
        vel: DVector::zeros(2),
    };
    let settings = PlanningSettings {
        total_step: 12,
        total_time: 2.4,
        ..PlanningSettings::default()
    };
    let gp_problem = planning_problem(&start, &goal, &settings).unwrap();
    let dt = gp_problem.delta_t();

    let mut learned = Problem::for_robot(robot, settings.total_step, dt).unwrap();
    for f in gp_problem.factors() {
        match f {
            Factor::GaussianProcessPriorLinear(g) => learned
                .add(Factor::LearnedWorkspacePrior(LearnedWorkspacePrior {
                    from_state: g.from_state,
                    phi: gp::transition(2, dt),
                    u: DVector::zeros(4),
                    q: gp::process_covariance(&DMatrix::identity(2, 2), dt),
                }))
                .unwrap(),
            other => learned.add(other.clone()).unwrap(),
        }
    }
    let initial = init::straight_line(&start.conf, &goal.conf, settings.total_step, dt).unwrap();
    let a = solve(&gp_problem, &initial, &SolverSettings::default()).unwrap();
    let b = solve(&learned, &initial, &SolverSettings::default()).unwrap();
    assert_relative_eq!(a.initial_error, b.initial_error, max_relative = 1e-12);
    assert_relative_eq!(
        a.final_error,
        b.final_error,
        max_relative = 1e-9,
        epsilon = 1e-12
    );
    for i in 0..a.trajectory.num_states() {
        assert_relative_eq!(
            a.trajectory.positions[i],
            b.trajectory.positions[i],
            epsilon = 1e-9
        );
        assert_relative_eq!(
            a.trajectory.velocities[i],
            b.trajectory.velocities[i],
            epsilon = 1e-9
        );
    }
    assert!(b.errors.contains_key("LearnedWorkspacePrior"));
}

#[test]
fn workspace_priors_put_an_arm_s_end_effector_on_its_targets() {
    let robot = Arc::new(builtin("planar-2link").unwrap());
    let (n, dt) = (10, 0.1);
    let q_start = DVector::from_vec(vec![0.3, 0.9]);
    let (p_start, _) = robot.end_effector_position(q_start.as_slice()).unwrap();
    let p_goal = DVector::from_vec(vec![-0.2, 0.8]);
    let mut problem = Problem::for_robot(robot.clone(), n, dt).unwrap();
    // The start as a workspace state (position and zero velocity), the goal as a position.
    let mut mu = DVector::zeros(4);
    mu.rows_mut(0, 2).copy_from(&p_start);
    problem
        .add(Factor::WorkspaceStatePrior(WorkspaceStatePrior {
            state: 0,
            mean: mu,
            covariance: DMatrix::identity(4, 4) * 1e-10,
        }))
        .unwrap();
    problem
        .add(Factor::GaussianPriorWorkspacePosition(
            GaussianPriorWorkspacePosition {
                state: n,
                target: p_goal.clone(),
                sigma: 1e-5,
            },
        ))
        .unwrap();
    problem
        .add(prior(n, StateVariable::Velocity, DVector::zeros(2), 1e-5))
        .unwrap();
    for from_state in 0..n {
        problem
            .add(Factor::GaussianProcessPriorLinear(
                GaussianProcessPriorLinear {
                    from_state,
                    qc: DMatrix::identity(2, 2),
                },
            ))
            .unwrap();
    }
    let initial = init::straight_line(&q_start, &DVector::from_vec(vec![1.5, 0.9]), n, dt).unwrap();
    let solution = solve(
        &problem,
        &initial,
        &SolverSettings {
            max_iterations: 200,
            ..SolverSettings::default()
        },
    )
    .unwrap();
    let traj = &solution.trajectory;
    let (p0, _) = robot
        .end_effector_position(traj.positions[0].as_slice())
        .unwrap();
    let (pn, _) = robot
        .end_effector_position(traj.positions[n].as_slice())
        .unwrap();
    assert_relative_eq!(p0, p_start, epsilon = 1e-4);
    assert_relative_eq!(pn, p_goal, epsilon = 1e-4);
    let ws0 = robot
        .workspace_state(traj.positions[0].as_slice(), traj.velocities[0].as_slice())
        .unwrap();
    assert!(
        ws0.state.rows(2, 2).norm() < 1e-3,
        "start velocity {}",
        ws0.state
    );
    assert!(solution.final_error < solution.initial_error);
}

#[test]
fn a_joint_limit_factor_keeps_the_trajectory_inside_the_limits() {
    // Rest to rest from 0 to 1 overshoots nothing, but a velocity at the start pushes joint 0
    // below zero; a limit at [−0.05, 1.05] with margin 0 keeps it there (up to σ).
    let start = Boundary {
        conf: DVector::from_vec(vec![0.0]),
        vel: DVector::from_vec(vec![-3.0]),
    };
    let goal = Boundary::at_rest(DVector::from_vec(vec![1.0]));
    let settings = PlanningSettings {
        total_step: 20,
        total_time: 1.0,
        ..PlanningSettings::default()
    };
    let mut problem = planning_problem(&start, &goal, &settings).unwrap();
    let initial = init::straight_line(&start.conf, &goal.conf, 20, problem.delta_t()).unwrap();
    let free = solve(&problem, &initial, &SolverSettings::default()).unwrap();
    let lowest = |t: &clamp::trajectory::Trajectory| {
        t.positions
            .iter()
            .map(|q| q[0])
            .fold(f64::INFINITY, f64::min)
    };
    assert!(
        lowest(&free.trajectory) < -0.1,
        "the free trajectory should dip: {}",
        lowest(&free.trajectory)
    );
    for state in 1..20 {
        problem
            .add(Factor::JointLimitFactorVector(JointLimitFactorVector {
                state,
                lower: DVector::from_vec(vec![-0.05]),
                upper: DVector::from_vec(vec![1.05]),
                threshold: DVector::zeros(1),
                sigma: 1e-4,
            }))
            .unwrap();
    }
    let limited = solve(
        &problem,
        &initial,
        &SolverSettings {
            max_iterations: 200,
            ..SolverSettings::default()
        },
    )
    .unwrap();
    assert!(
        lowest(&limited.trajectory) > -0.06,
        "lowest {}",
        lowest(&limited.trajectory)
    );
    assert!(limited.errors.contains_key("JointLimitFactorVector"));
}

#[test]
fn workspace_factors_without_a_robot_or_with_wrong_sizes_are_rejected() {
    let mut problem = Problem::new(2, 4, 0.1).unwrap();
    let err = problem
        .add(Factor::GaussianPriorWorkspacePosition(
            GaussianPriorWorkspacePosition {
                state: 0,
                target: DVector::zeros(2),
                sigma: 1.0,
            },
        ))
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("needs a problem made with Problem::for_robot"),
        "{err}"
    );
    let mut problem =
        Problem::for_robot(Arc::new(builtin("planar-2link").unwrap()), 4, 0.1).unwrap();
    let err = problem
        .add(Factor::LearnedWorkspacePrior(LearnedWorkspacePrior {
            from_state: 0,
            phi: DMatrix::identity(6, 6),
            u: DVector::zeros(6),
            q: DMatrix::identity(6, 6),
        }))
        .unwrap_err();
    assert!(
        err.to_string().contains("Phi is 6x6, expected 4x4"),
        "{err}"
    );
    let err = problem
        .add(Factor::WorkspaceStatePrior(WorkspaceStatePrior {
            state: 0,
            mean: DVector::zeros(4),
            covariance: -DMatrix::<f64>::identity(4, 4),
        }))
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("covariance must be symmetric positive definite"),
        "{err}"
    );
}
