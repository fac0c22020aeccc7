//! GPMP2's WAM example through the Rust API: the 7-dof WAM from its start to its goal in free
//! space, with GPMP2's settings, on both solvers when the GTSAM backend is built.
//!
//!     cargo run --release --example plan_like_gpmp2

use clamp::examples::wam_planning;
use clamp::solver::{self, Backend};

fn main() -> anyhow::Result<()> {
    // The same problem `clamp plan` builds from GPMP2's TrajOptimizerSetting; `None` is free
    // space (pass `Some(field)` of WAMDeskDataset for the desk).
    let example = wam_planning(None)?;
    let backends: &[Backend] = if cfg!(feature = "gtsam") {
        &[Backend::Rust, Backend::Gtsam]
    } else {
        &[Backend::Rust]
    };
    let mut answers = Vec::new();
    for &backend in backends {
        let s = solver::solve(
            backend,
            &example.problem,
            &example.initial,
            &example.settings,
        )?;
        println!(
            "{}: {} iterations, error {:.6e} -> {:.6e}, {:.2} ms",
            backend.name(),
            s.iterations,
            s.initial_error,
            s.final_error,
            s.solve_ms
        );
        answers.push(s);
    }
    if let [rust, gtsam] = &answers[..] {
        let dq = rust
            .trajectory
            .positions
            .iter()
            .zip(&gtsam.trajectory.positions)
            .map(|(a, b)| (a - b).amax())
            .fold(0.0, f64::max);
        println!("largest joint difference between the two solvers: {dq:.2e} rad");
    }
    let last = example.initial.num_states() - 1;
    println!(
        "goal configuration reached: {:?}",
        answers[0].trajectory.positions[last].as_slice()
    );
    Ok(())
}
