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

/// A WAM plan to a tool goal (GPMP2's WAM start), solved by GTSAM and cross-checked by the Rust
/// solver: the two agree, and the tool reaches the goal.
fn wam_tool_plan(
    goals: clamp::problem::planning::WorkspaceGoals,
) -> (clamp::plan::Plan, clamp::report::CrossCheck) {
    let robot = Arc::new(builtin("wam").unwrap());
    let mut planner = clamp::plan::Planner::new(Some(robot));
    planner.settings.workspace = goals;
    let start = Boundary::at_rest(DVector::from_vec(vec![
        -0.8, -1.70, 1.64, 1.29, 1.1, -0.106, 2.2,
    ]));
    let goal = planner.seed_goal(&start).unwrap();
    let plan = planner
        .run(&start, &goal, clamp::solver::Backend::Gtsam, true)
        .unwrap();
    let cross = plan.report.cross_check.clone().unwrap();
    assert!(cross.max_abs_dq < 1e-6, "{cross:?}");
    assert!(cross.final_error_relative_difference < 1e-6, "{cross:?}");
    (plan, cross)
}

#[test]
fn a_goal_pose_and_a_whole_orientation_hold_agree_between_backends() {
    use clamp::problem::orientation::{KeepOrientation, OrientationHold, ToolGoal};
    use clamp::problem::planning::WorkspaceGoals;
    // The tool pose of GPMP2's WAM goal configuration.
    let wam = builtin("wam").unwrap();
    let tool = wam
        .tool_pose(&[0.0, 0.94, 0.0, 1.6, 0.0, -0.919, 1.55])
        .unwrap();
    let rotation = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(tool.rotation),
    );
    let target = nalgebra::Isometry3::from_parts(tool.position.into(), rotation);
    let (plan, _) = wam_tool_plan(WorkspaceGoals {
        goal: Some(ToolGoal::Pose(target)),
        free_goal_conf: true,
        ..Default::default()
    });
    let r = &plan.report;
    assert!(r.goal_position_error.unwrap() < 1e-3, "{r:?}");
    assert!(r.goal_rotation_error_deg.unwrap() < 0.5, "{r:?}");
    assert!(r.errors.contains_key("GaussianPriorWorkspacePose"));

    // 18 cm from the start's tool position, which the whole start orientation can reach.
    let (plan, _) = wam_tool_plan(WorkspaceGoals {
        goal: Some(ToolGoal::Position(DVector::from_vec(vec![
            -0.06, 0.76, -0.01,
        ]))),
        free_goal_conf: true,
        keep_orientation: Some(OrientationHold {
            keep: KeepOrientation::All,
            tolerance_deg: 5.0,
        }),
        ..Default::default()
    });
    let r = &plan.report;
    assert!(r.goal_position_error.unwrap() < 1e-3, "{r:?}");
    let o = r.orientation.as_ref().unwrap();
    assert!(o.pass && o.max_deg < 5.0, "{o:?}");
    assert!(r.errors.contains_key("GaussianPriorWorkspaceOrientation"));
}
