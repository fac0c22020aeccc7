//! The built-in examples that `clamp bench` times answer alike on both backends.
#![cfg(feature = "gtsam")]

use clamp::examples::{self, Example};
use clamp::solver::{self, Backend};

fn agree(example: &Example, dq_tolerance: f64, error_tolerance: f64) {
    let solve = |b| solver::solve(b, &example.problem, &example.initial, &example.settings);
    let (g, r) = (
        solve(Backend::Gtsam).unwrap(),
        solve(Backend::Rust).unwrap(),
    );
    let dq = g
        .trajectory
        .positions
        .iter()
        .zip(&r.trajectory.positions)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    let de = (g.final_error - r.final_error).abs() / g.final_error.abs().max(1e-300);
    assert_eq!(g.iterations, r.iterations, "{}", example.name);
    assert!(dq < dq_tolerance, "{}: max |dq| {dq}", example.name);
    assert!(
        de < error_tolerance,
        "{}: final errors {} vs {}",
        example.name,
        g.final_error,
        r.final_error
    );
}

#[test]
fn the_synthetic_2d_skill_is_well_posed_and_both_backends_agree() {
    for n in [10, 100] {
        let skill = examples::point2d_skill(n + 1).unwrap();
        // Independent variations across the demonstrations: no covariance needed a floor.
        assert!(skill.warnings().is_empty(), "{:?}", skill.warnings());
        agree(&examples::point2d_reproduction(&skill).unwrap(), 1e-9, 1e-9);
    }
}

#[test]
fn gpmp2_s_wam_example_in_free_space_agrees_on_both_backends() {
    agree(&examples::wam_planning(None).unwrap(), 1e-9, 1e-9);
}
