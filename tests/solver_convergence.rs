//! The default reproduction solver (`SolverSettings::corrected`, docs/solver.md) converges, by
//! GTSAM's relative-decrease test, to within 1 % of the lowest error any method reached from the
//! same initial trajectory, collision-free; CLAMP's own profile keeps its numbers to the bit.

use clamp::examples::{self, Example};
use clamp::problem::reproduction::ReproductionSettings;
use clamp::solver::{self, Backend, Solution, SolverSettings};
use std::sync::Arc;

/// The lowest final errors found by long runs of every variant of `examples/solver_study.rs`
/// from each task's initial trajectory (docs/solver.md, "Results").
const BOX_CLOSING_OBSTACLE_LOWEST: f64 = 14.9037;
const BOX_CLOSING_FREE_LOWEST: f64 = 0.229992;
const BOX_CLOSING_BLOCKED_LOWEST: f64 = 244.185;
const REACHING_LOWEST: f64 = 23.4564;
const POINT2D_CIRCLE_LOWEST: f64 = 6.99617;
const PLANAR_ARM_CIRCLE_LOWEST: f64 = 5.40709;

fn field(json: &str, name: &str) -> Arc<clamp::scene::field::Field> {
    Arc::new(examples::scene_field(&examples::scene(json, name).unwrap()).unwrap())
}

/// Solves `example` with the corrected profile on `backend` and checks the outcome: stopped by
/// its test within `max_iterations`, within 1 % of `lowest`, and clear of every obstacle.
fn converges(example: &Example, backend: Backend, lowest: f64, max_iterations: usize) -> Solution {
    let settings = SolverSettings::corrected();
    let s = solver::solve(backend, &example.problem, &example.initial, &settings).unwrap();
    let name = &example.name;
    assert!(
        s.converged(&settings) && s.iterations <= max_iterations,
        "{name} ({backend:?}): {} iterations",
        s.iterations
    );
    assert!(
        s.final_error <= lowest * 1.01,
        "{name} ({backend:?}): error {} against the lowest known {lowest}",
        s.final_error
    );
    // Nothing a solver finds may be below what long runs of every method found (a test of the
    // reference as much as of the solver: a lower error would mean the reference is stale).
    assert!(
        s.final_error >= lowest * 0.999,
        "{name}: {} < {lowest}",
        s.final_error
    );
    if let (Some(robot), Some(f)) = (example.problem.robot(), example.problem.field()) {
        let qc = nalgebra::DMatrix::identity(robot.dof(), robot.dof());
        let c = clamp::clearance::check(robot, f, &s.trajectory, &qc, 10).unwrap();
        assert!(
            c.min_clearance >= 0.0,
            "{name}: clearance {}",
            c.min_clearance
        );
    }
    s
}

#[test]
fn box_closing_converges_around_clamp_s_obstacle_on_both_backends() {
    let skill = examples::box_closing_skill().unwrap();
    let obstacle = Arc::new(examples::box_closing_obstacle_field().unwrap());
    let example = examples::box_closing_reproduction(&skill, Some(obstacle)).unwrap();
    let rust = converges(&example, Backend::Rust, BOX_CLOSING_OBSTACLE_LOWEST, 50);
    if cfg!(feature = "gtsam") {
        let gtsam = converges(&example, Backend::Gtsam, BOX_CLOSING_OBSTACLE_LOWEST, 50);
        // The paths differ in the flat null space (docs/solver.md); the optima agree.
        let relative = (gtsam.final_error - rust.final_error).abs() / rust.final_error;
        assert!(
            relative < 5e-3,
            "{} vs {}",
            gtsam.final_error,
            rust.final_error
        );
    }
}

#[test]
fn box_closing_converges_without_and_with_the_blocking_obstacle() {
    let skill = examples::box_closing_skill().unwrap();
    let free = examples::box_closing_reproduction(&skill, None).unwrap();
    converges(&free, Backend::Rust, BOX_CLOSING_FREE_LOWEST, 50);
    let blocked = examples::box_closing_reproduction_with(
        &skill,
        Some(field(
            examples::BOX_CLOSING_BLOCKED_SCENE,
            "box_closing_blocked.json",
        )),
        &ReproductionSettings {
            cost_sigma: examples::BOX_CLOSING_BLOCKED_COST_SIGMA,
            ..ReproductionSettings::default()
        },
    )
    .unwrap();
    // The initial trajectory crosses this obstacle; turning the arm out of it takes longer.
    converges(&blocked, Backend::Rust, BOX_CLOSING_BLOCKED_LOWEST, 120);
}

#[test]
fn the_seven_dof_reach_among_three_boxes_converges() {
    let skill = examples::reaching_skill().unwrap();
    let boxes = field(examples::REACHING_BOXES_SCENE, "reaching_boxes.json");
    let example = examples::reaching_reproduction(&skill, boxes).unwrap();
    converges(&example, Backend::Rust, REACHING_LOWEST, 160);
}

#[test]
fn two_d_skills_converge_around_a_circle_on_a_point_robot_and_a_planar_arm() {
    let point = examples::point2d_obstacle_reproduction(
        &examples::point2d_skill(101).unwrap(),
        field(examples::POINT2D_OBSTACLE_SCENE, "point2d_obstacle.json"),
    )
    .unwrap();
    converges(&point, Backend::Rust, POINT2D_CIRCLE_LOWEST, 50);
    let arm = examples::planar_arm_reproduction(
        &examples::planar_arm_skill(101).unwrap(),
        field(
            examples::PLANAR_ARM_OBSTACLE_SCENE,
            "planar_arm_obstacle.json",
        ),
    )
    .unwrap();
    converges(&arm, Backend::Rust, PLANAR_ARM_CIRCLE_LOWEST, 50);
}

#[test]
fn clamp_s_profile_keeps_clamp_s_numbers_to_the_bit() {
    // CLAMP's settings stop at their 500-iteration limit on the tutorial's reproduction, at the
    // error every earlier clamp reported (the README's 15.73).
    let skill = examples::box_closing_skill().unwrap();
    let obstacle = Arc::new(examples::box_closing_obstacle_field().unwrap());
    let example = examples::box_closing_reproduction(&skill, Some(obstacle)).unwrap();
    assert_eq!(example.settings, SolverSettings::clamp());
    let s = solver::solve(
        Backend::Rust,
        &example.problem,
        &example.initial,
        &example.settings,
    )
    .unwrap();
    assert_eq!(s.iterations, 500);
    assert_eq!(s.final_error.to_bits(), 15.728207965292935f64.to_bits());
}
