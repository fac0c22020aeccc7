//! The Rust solver's linear algebra: one block-Cholesky factorisation of H + λI and one solve,
//! at the sizes of the `clamp bench` problems, with plain `std::time` (the figures go to
//! BENCHMARKS.md). Run: `cargo bench --no-default-features --bench block_tridiagonal`.

mod common;

use clamp::solver::block_tridiagonal::BlockTridiagonal;
use nalgebra::DVector;
use std::hint::black_box;
use std::time::Duration;

/// Median and minimum over `runs` timed calls, after three warm-up calls.
fn time(runs: usize, f: impl FnMut()) -> (Duration, Duration) {
    common::time(3, runs, f)
}

/// A diagonally dominant SPD system of `blocks` blocks of `size` × `size`, deterministic.
fn system(blocks: usize, size: usize) -> BlockTridiagonal {
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let mut h = BlockTridiagonal::new(blocks, size);
    for i in 0..blocks {
        if i + 1 < blocks {
            let b = h.upper_mut(i);
            for v in b.iter_mut() {
                *v = next();
            }
        }
        let d = h.diagonal_mut(i);
        for r in 0..size {
            for c in 0..=r {
                let v = next();
                d[(r, c)] = v;
                d[(c, r)] = v;
            }
            d[(r, r)] = 4.0 * size as f64;
        }
    }
    h
}

fn main() {
    println!("one factorisation of H + λI and one solve (release build, one thread)");
    for (name, blocks, size) in [
        ("GPMP2 WAM example: 11 blocks of 14 × 14", 11, 14),
        ("box closing (JACO2): 250 blocks of 14 × 14", 250, 14),
        ("2D point skill, N = 1000: 1001 blocks of 4 × 4", 1001, 4),
    ] {
        let mut h = system(blocks, size);
        let rhs = DVector::from_fn(blocks * size, |i, _| (i as f64 * 0.37).sin());
        let mut x = rhs.clone();
        let runs = (200_000 / blocks).max(50);
        let (median, min) = time(runs, || {
            h.factor(black_box(1e-3))
                .expect("the system is positive definite");
            x.copy_from(&rhs);
            h.solve_in_place(&mut x);
            black_box(&x);
        });
        println!(
            "{name:<50} median {:>9.2} µs   min {:>9.2} µs",
            median.as_secs_f64() * 1e6,
            min.as_secs_f64() * 1e6
        );
    }
}
