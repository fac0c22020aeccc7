//! An obstacle moves into the path mid-motion: the planar 2-link arm is planned among a scene
//! whose ball is out of the way; at t = 0.55 s the ball is seen in the arm's path, and the rest
//! of the trajectory is replanned from the state the arm is heading to — incrementally on ISAM2
//! (when the GTSAM backend is built) and by the warm-started Rust solve of the remaining horizon.
//!
//!     cargo run --release --example replan_moving_obstacle

use clamp::clearance;
use clamp::examples::replanning_example;
use clamp::plan::Planner;
use clamp::replan::Replanner;
use clamp::solver::Backend;
use nalgebra::DMatrix;

pub fn main() -> anyhow::Result<()> {
    let example = replanning_example()?;
    let backends: &[Backend] = if cfg!(feature = "gtsam") {
        &[Backend::Gtsam, Backend::Rust]
    } else {
        &[Backend::Rust]
    };
    // 1. The plan, among the obstacles as they were.
    let planner = Planner {
        robot: Some(example.robot.clone()),
        environment: Some(&example.before),
        settings: example.settings.clone(),
        solver: example.solver.clone(),
    };
    let plan = planner.run(&example.start, &example.goal, backends[0], false)?;
    let qc = DMatrix::identity(2, 2);
    let in_moved = |traj: &clamp::trajectory::Trajectory| {
        clearance::check(&example.robot, &example.moved.field, traj, &qc, 10)
    };
    let before = in_moved(&plan.solution.trajectory)?;
    println!(
        "plan: {:.2} ms; among the moved ball its clearance is {:.4} m at t = {:.2} s",
        plan.solution.solve_ms, before.min_clearance, before.min_time
    );
    if before.min_clearance >= 0.0 {
        anyhow::bail!("the ball was meant to move into the planned path");
    }
    // 2. At t the ball has moved: fix the state the arm is heading to, swap the obstacles in,
    //    and replan the rest.
    let mut answers = Vec::new();
    for &backend in backends {
        let mut replanner = Replanner::new(
            Some(example.robot.clone()),
            Some(&example.before),
            example.settings.clone(),
            example.solver.clone(),
            plan.solution.trajectory.clone(),
            backend,
        )?;
        let k = replanner.fix_state_at(example.at)?;
        replanner.set_environment(Some(&example.moved))?;
        let replan = replanner.update()?;
        let after = in_moved(&replan.trajectory)?;
        println!(
            "{}: replanned states {k}..={} in {:.2} ms ({} iterations); clearance now {:.4} m",
            backend.name(),
            replan.trajectory.num_states() - 1,
            replan.solution.solve_ms,
            replan.solution.iterations,
            after.min_clearance
        );
        if after.min_clearance <= 0.0 {
            anyhow::bail!("{}: the replanned trajectory collides", backend.name());
        }
        if replan.trajectory.positions[..k] != plan.solution.trajectory.positions[..k] {
            anyhow::bail!("the executed part of the trajectory changed");
        }
        answers.push(replan);
    }
    if let [isam, rust] = &answers[..] {
        let dq = isam
            .solution
            .trajectory
            .positions
            .iter()
            .zip(&rust.solution.trajectory.positions)
            .map(|(a, b)| (a - b).amax())
            .fold(0.0, f64::max);
        println!("largest joint difference between ISAM2 and the Rust warm start: {dq:.2e} rad");
    }
    Ok(())
}
