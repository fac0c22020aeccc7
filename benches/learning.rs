//! Learning speed, measured with plain `std::time` (no timing assertions anywhere: the figures
//! go to BENCHMARKS.md). Run: `cargo bench --no-default-features --bench learning`.

mod common;

use clamp::demonstration::{self, Alignment, LoadSettings, PrepareSettings, TrainingSet};
use clamp::skill::{self, LearnSettings};
use nalgebra::DMatrix;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

/// Median and minimum over `runs` timed calls, after three warm-up calls.
fn time(runs: usize, f: impl FnMut()) -> (Duration, Duration) {
    common::time(3, runs, f)
}

fn report(name: &str, (median, min): (Duration, Duration)) {
    println!(
        "{name:<58} median {:>8.3} ms   min {:>8.3} ms",
        median.as_secs_f64() * 1e3,
        min.as_secs_f64() * 1e3
    );
}

/// M smooth 2-D demonstrations of T samples: sums of a few sines with per-demo phases, and
/// their exact derivatives.
fn synthetic(m: usize, t: usize) -> TrainingSet {
    let dt = 0.01;
    let states = (0..m)
        .map(|d| {
            let ph = 0.3 * d as f64;
            DMatrix::from_fn(4, t, |r, c| {
                let s = c as f64 * dt;
                match r {
                    0 => (s + ph).sin() + 0.3 * (3.1 * s).cos(),
                    1 => (0.7 * s - ph).cos() + 0.2 * (2.3 * s + ph).sin(),
                    2 => (s + ph).cos() - 0.93 * (3.1 * s).sin(),
                    _ => -0.7 * (0.7 * s - ph).sin() + 0.46 * (2.3 * s + ph).cos(),
                }
            })
        })
        .collect();
    TrainingSet::new(
        dt,
        (0..m).map(|d| format!("synthetic{d}")).collect(),
        states,
    )
    .unwrap()
}

fn main() {
    let load = LoadSettings {
        delta_t: Some(0.16),
        ..LoadSettings::default()
    };
    let demos = demonstration::load(Path::new("data/box_closing"), &load).unwrap();
    let none = PrepareSettings {
        alignment: Alignment::None,
        ..PrepareSettings::default()
    };
    let box_closing = demonstration::prepare(&demos, &none).unwrap();
    let fit_only = LearnSettings {
        leave_one_out: false,
        ..LearnSettings::default()
    };
    let full = LearnSettings::default();
    println!("learning (release build, one thread)");
    report(
        "box_closing 6 x 250 x 3D, per-axis fit",
        time(200, || {
            black_box(skill::learn(&box_closing, &fit_only).unwrap());
        }),
    );
    report(
        "box_closing 6 x 250 x 3D, per-axis fit + leave-one-out",
        time(100, || {
            black_box(skill::learn(&box_closing, &full).unwrap());
        }),
    );
    let syn = synthetic(7, 1000);
    report(
        "synthetic 7 x 1000 x 2D, per-axis fit",
        time(100, || {
            black_box(skill::learn(&syn, &fit_only).unwrap());
        }),
    );
    report(
        "synthetic 7 x 1000 x 2D, per-axis fit + leave-one-out",
        time(50, || {
            black_box(skill::learn(&syn, &full).unwrap());
        }),
    );
    let full_coupling = LearnSettings {
        coupling: skill::Coupling::Full,
        leave_one_out: false,
        ..LearnSettings::default()
    };
    report(
        "synthetic 7 x 1000 x 2D, full coupling fit",
        time(50, || {
            black_box(skill::learn(&syn, &full_coupling).unwrap());
        }),
    );
    println!("preprocessing");
    report(
        "box_closing alignment none (copy, recorded velocities)",
        time(100, || {
            black_box(demonstration::prepare(&demos, &none).unwrap());
        }),
    );
    report(
        "box_closing DTW to the median demo + spline velocities",
        time(20, || {
            black_box(demonstration::prepare(&demos, &PrepareSettings::default()).unwrap());
        }),
    );
    let skill = skill::learn(&box_closing, &fit_only).unwrap();
    report(
        "box_closing log-likelihood of one trajectory",
        time(500, || {
            black_box(skill.log_likelihood(box_closing.demo(0)).unwrap());
        }),
    );
    report(
        "box_closing block-tridiagonal precision",
        time(200, || {
            black_box(skill.precision());
        }),
    );
}
