//! The timing loop the benchmarks share (plain `std::time`; the figures go to BENCHMARKS.md).

use std::time::{Duration, Instant};

/// Median and minimum over `runs` timed calls of `f`, after `warmups` untimed ones.
pub fn time(warmups: usize, runs: usize, mut f: impl FnMut()) -> (Duration, Duration) {
    for _ in 0..warmups {
        f();
    }
    let mut t: Vec<Duration> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed()
        })
        .collect();
    t.sort();
    (t[runs / 2], t[0])
}
