//! The Rust side of the Python binding's overhead benchmark (python/benchmarks/binding_overhead.py):
//! GPMP2's WAM example in the WAMDeskDataset through `clamp::plan::Planner::run`, the call
//! `clamp.plan` makes, timed over repeated runs on one backend. Prints one JSON object.
//!
//!     cargo run --release --example plan_timing -- [RUNS] [rust|gtsam]

use clamp::environment::{Environment, GridSettings, ObstacleSource};
use clamp::examples::{WAM_GOAL, WAM_START};
use clamp::plan::Planner;
use clamp::prelude::*;
use clamp::problem::planning::Boundary;
use nalgebra::DVector;
use std::sync::Arc;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(20);
    let backend = match args.next().as_deref() {
        None | Some("rust") => Backend::Rust,
        Some("gtsam") => Backend::Gtsam,
        Some(other) => anyhow::bail!("backend {other:?}: expected rust or gtsam"),
    };
    let robot = Arc::new(load_robot("wam", &Default::default())?);
    let environment = Environment::load(
        &ObstacleSource::Dataset("WAMDeskDataset".into()),
        &GridSettings::default(),
        Some(&robot),
        &Silent,
    )?;
    // `clamp plan --total-time 2 --steps 10 --obs-check-inter 9 --cost-sigma 0.02 --epsilon 0.2`
    // with GPMP2's solver defaults: what python/benchmarks/binding_overhead.py passes.
    let mut planner = Planner::new(Some(robot));
    planner.environment = Some(&environment);
    planner.settings.total_step = 10;
    planner.settings.total_time = 2.0;
    planner.settings.obs_check_inter = 9;
    planner.settings.cost_sigma = 0.02;
    planner.settings.epsilon = 0.2;
    let start = Boundary::at_rest(DVector::from_row_slice(&WAM_START));
    let goal = Boundary::at_rest(DVector::from_row_slice(&WAM_GOAL));
    let mut times = Vec::with_capacity(runs);
    // The optimiser's own time (the report's solve_ms), to tell the binding's cost from the solve's.
    let mut solve_times = Vec::with_capacity(runs);
    let mut final_error = 0.0;
    for _ in 0..runs.max(1) {
        let started = Instant::now();
        let plan = planner.run(&start, &goal, backend, false)?;
        times.push(started.elapsed().as_secs_f64() * 1e3);
        final_error = plan.solution.final_error;
        solve_times.push(plan.solution.solve_ms);
    }
    times.sort_by(f64::total_cmp);
    solve_times.sort_by(f64::total_cmp);
    println!(
        "{}",
        serde_json::json!({
            "backend": backend.name(),
            "runs": times.len(),
            "median_ms": times[times.len() / 2],
            "min_ms": times[0],
            "solve_median_ms": solve_times[solve_times.len() / 2],
            "final_error": final_error,
        })
    );
    Ok(())
}
