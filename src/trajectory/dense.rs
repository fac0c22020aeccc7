//! A trajectory at a controller's rate: the GP posterior mean sampled between the support states
//! ([`Trajectory::sample`]), with positions, velocities and accelerations, and the exact peaks of
//! |q̇| and |q̈| along the continuous mean ([`peak_rates`]).
//!
//! Between two support states the mean of the white-noise-on-acceleration GP prior (CLAMP's and
//! GPMP2's joint-space prior) is the cubic Hermite polynomial through the two positions and
//! velocities, whatever Qc is (`gp::interpolation_weights` shows why Qc cancels). So
//! interpolation here needs no Qc and agrees with GPMP2's `interpolateArmTraj` and with
//! [`crate::gp::interpolate_dense`]. Its acceleration is linear within an interval and may jump at
//! a support state; at a support state the sample takes the acceleration of the interval that
//! starts there (of the last interval at the last state).

use super::{Trajectory, TrajectoryError};
use nalgebra::DVector;

/// The most samples a dense trajectory may have: 1 kHz for over 16 minutes. A typo such as
/// `--rate 1e9` must be an error, not an attempt to allocate gigabytes.
pub const MAX_DENSE_SAMPLES: usize = 1_000_000;

/// Joint positions, velocities and accelerations at increasing times (s from the start), e.g.
/// at a controller's rate; what a controller or a driver takes.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseTrajectory {
    /// t_k, seconds, strictly increasing.
    pub times: Vec<f64>,
    /// q(t_k) per joint (rad or m).
    pub positions: Vec<DVector<f64>>,
    /// q̇(t_k) per joint (rad/s or m/s).
    pub velocities: Vec<DVector<f64>>,
    /// q̈(t_k) per joint (rad/s² or m/s²).
    pub accelerations: Vec<DVector<f64>>,
}

impl DenseTrajectory {
    /// A dense trajectory from its parts: at least 2 samples, strictly increasing finite times
    /// from t ≥ 0, the same number of joints everywhere, finite values.
    pub fn new(
        times: Vec<f64>,
        positions: Vec<DVector<f64>>,
        velocities: Vec<DVector<f64>>,
        accelerations: Vec<DVector<f64>>,
    ) -> Result<Self, TrajectoryError> {
        let shape = |m: String| Err(TrajectoryError::Shape(m));
        let m = times.len();
        if m < 2 {
            return shape(format!(
                "{m} sample(s); a dense trajectory needs at least 2"
            ));
        }
        if m > MAX_DENSE_SAMPLES {
            return shape(format!(
                "{m} samples, more than the {MAX_DENSE_SAMPLES} a dense trajectory may have"
            ));
        }
        if positions.len() != m || velocities.len() != m || accelerations.len() != m {
            return shape(format!(
                "{m} times, {} positions, {} velocities and {} accelerations; need one of each \
                 per time",
                positions.len(),
                velocities.len(),
                accelerations.len()
            ));
        }
        if !(times[0].is_finite() && times[0] >= 0.0) {
            return shape(format!("the first time is {}; it must be ≥ 0", times[0]));
        }
        for (k, w) in times.windows(2).enumerate() {
            if !(w[1] > w[0] && w[1].is_finite()) {
                return shape(format!(
                    "times must increase: t[{}] = {} after t[{k}] = {}",
                    k + 1,
                    w[1],
                    w[0]
                ));
            }
        }
        let dof = positions[0].len();
        if dof == 0 {
            return shape("samples with no joint values".into());
        }
        for k in 0..m {
            let parts = [&positions[k], &velocities[k], &accelerations[k]];
            if parts.iter().any(|v| v.len() != dof) {
                return shape(format!(
                    "sample {k} has {}, {} and {} values, expected {dof} of each",
                    positions[k].len(),
                    velocities[k].len(),
                    accelerations[k].len()
                ));
            }
            if parts.iter().any(|v| v.iter().any(|x| !x.is_finite())) {
                return shape(format!("sample {k} has a non-finite value"));
            }
        }
        Ok(DenseTrajectory {
            times,
            positions,
            velocities,
            accelerations,
        })
    }

    /// n, the number of joints.
    pub fn dof(&self) -> usize {
        self.positions[0].len()
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Never true: [`DenseTrajectory::new`] builds at least 2 samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The last sample's time, seconds.
    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The rate (Hz) at which the samples are spaced, if every step but possibly the last (which
    /// ends the trajectory at its end state) is 1/rate within 1e-9 s; `None` otherwise.
    pub fn rate(&self) -> Option<f64> {
        let m = self.times.len();
        let step = self.times[1] - self.times[0];
        let uniform = self.times[..m - 1]
            .windows(2)
            .all(|w| (w[1] - w[0] - step).abs() <= 1e-9);
        let last = self.times[m - 1] - self.times[m - 2];
        (uniform && last <= step + 1e-9).then_some(1.0 / step)
    }

    /// Every joint's largest |q̇| and |q̈| among the samples, with when they happen: what a
    /// controller is given. (A cubic through two samples that straddle a support state would
    /// have to jump the mean's acceleration within one step, so it is no measure of the
    /// acceleration the samples describe.)
    pub fn peaks(&self) -> PeakRates {
        let mut peaks = PeakRates::zero(self.dof());
        for k in 0..self.len() {
            peaks.update(self.times[k], &self.velocities[k], &self.accelerations[k]);
        }
        peaks
    }
}

/// Each joint's largest |q̇| and |q̈| and the time it occurs (the earliest where it ties).
#[derive(Clone, Debug, PartialEq)]
pub struct PeakRates {
    /// (peak |q̇|, t) per joint.
    pub velocity: Vec<(f64, f64)>,
    /// (peak |q̈|, t) per joint.
    pub acceleration: Vec<(f64, f64)>,
}

impl PeakRates {
    fn zero(n: usize) -> Self {
        PeakRates {
            velocity: vec![(0.0, 0.0); n],
            acceleration: vec![(0.0, 0.0); n],
        }
    }

    fn update(&mut self, t: f64, velocity: &DVector<f64>, acceleration: &DVector<f64>) {
        for j in 0..self.velocity.len() {
            if velocity[j].abs() > self.velocity[j].0 {
                self.velocity[j] = (velocity[j].abs(), t);
            }
            if acceleration[j].abs() > self.acceleration[j].0 {
                self.acceleration[j] = (acceleration[j].abs(), t);
            }
        }
    }
}

/// The cubic Hermite polynomial through (q0, v0) and (q1, v1) over an interval of `h` seconds,
/// at s = τ/h ∈ [0, 1]: position, velocity and acceleration.
pub(crate) fn hermite(
    h: f64,
    s: f64,
    (q0, v0): (&DVector<f64>, &DVector<f64>),
    (q1, v1): (&DVector<f64>, &DVector<f64>),
) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let (s2, s3) = (s * s, s * s * s);
    // Basis functions and their first and second derivatives in s.
    let b = [
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    ];
    let db = [
        6.0 * s2 - 6.0 * s,
        3.0 * s2 - 4.0 * s + 1.0,
        -6.0 * s2 + 6.0 * s,
        3.0 * s2 - 2.0 * s,
    ];
    let ddb = [
        12.0 * s - 6.0,
        6.0 * s - 4.0,
        -12.0 * s + 6.0,
        6.0 * s - 2.0,
    ];
    let combine = |w: &[f64; 4], scale: f64| {
        (q0 * w[0] + v0 * (w[1] * h) + q1 * w[2] + v1 * (w[3] * h)) * scale
    };
    (
        combine(&b, 1.0),
        combine(&db, 1.0 / h),
        combine(&ddb, 1.0 / (h * h)),
    )
}

impl Trajectory {
    /// The trajectory's duration, N·Δt seconds.
    pub fn duration(&self) -> f64 {
        self.time(self.num_states() - 1)
    }

    /// The GP posterior mean at `rate` Hz: samples at t = k / rate from 0 up to the duration,
    /// and the last support state itself when the duration is not a whole number of steps (the
    /// last step is then shorter). Positions, velocities and accelerations of the mean.
    pub fn sample(&self, rate: f64) -> Result<DenseTrajectory, TrajectoryError> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(TrajectoryError::Shape(format!(
                "the rate must be finite and > 0 Hz, got {rate}"
            )));
        }
        let duration = self.duration();
        let steps = duration * rate;
        if steps + 1.0 > MAX_DENSE_SAMPLES as f64 {
            return Err(TrajectoryError::Shape(format!(
                "{rate} Hz over {duration} s is {} samples, more than the {MAX_DENSE_SAMPLES} a \
                 dense trajectory may have",
                steps.ceil() + 1.0
            )));
        }
        // A duration within a nanosecond of a whole number of steps ends on that step.
        let whole = (steps + 1e-9 * rate).floor() as usize;
        let mut times: Vec<f64> = (0..=whole).map(|k| k as f64 / rate).collect();
        if duration - times[whole] > 1e-9 {
            times.push(duration);
        } else {
            times[whole] = duration;
        }
        self.sample_at(&times)
    }

    /// The GP posterior mean at the given times (seconds, increasing, within [0, duration]).
    pub fn sample_at(&self, times: &[f64]) -> Result<DenseTrajectory, TrajectoryError> {
        let duration = self.duration();
        if let Some(t) = times
            .iter()
            .find(|t| !(t.is_finite() && **t >= 0.0 && **t <= duration + 1e-9))
        {
            return Err(TrajectoryError::Shape(format!(
                "sample time {t} is outside the trajectory's [0, {duration}] s"
            )));
        }
        let last = self.num_states() - 1;
        let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
        for &t in times {
            // The interval that starts at or before t; the last state belongs to the last one.
            let i = ((t / self.delta_t).floor() as usize).min(last.saturating_sub(1));
            let s = ((t - self.time(i)) / self.delta_t).clamp(0.0, 1.0);
            let (p, v, a) = if last == 0 {
                let z = DVector::zeros(self.dof());
                (self.positions[0].clone(), self.velocities[0].clone(), z)
            } else {
                hermite(
                    self.delta_t,
                    s,
                    (&self.positions[i], &self.velocities[i]),
                    (&self.positions[i + 1], &self.velocities[i + 1]),
                )
            };
            q.push(p);
            qd.push(v);
            qdd.push(a);
        }
        DenseTrajectory::new(times.to_vec(), q, qd, qdd)
    }
}

/// Every joint's exact largest |q̇| and |q̈| along the continuous GP mean of `traj`: per interval
/// the acceleration is linear, so its peak is at an end, and the velocity is quadratic, so its
/// peak is at an end or where the acceleration crosses zero.
pub fn peak_rates(traj: &Trajectory) -> PeakRates {
    let times: Vec<f64> = (0..traj.num_states()).map(|i| traj.time(i)).collect();
    hermite_peaks(&times, &traj.positions, &traj.velocities)
}

/// [`peak_rates`] of the cubic Hermite through (t_k, q_k, q̇_k), intervals of any length.
fn hermite_peaks(
    times: &[f64],
    positions: &[DVector<f64>],
    velocities: &[DVector<f64>],
) -> PeakRates {
    let n = positions[0].len();
    let mut peaks = PeakRates::zero(n);
    if times.len() < 2 {
        peaks.update(times[0], &velocities[0], &DVector::zeros(n));
        return peaks;
    }
    for i in 0..times.len() - 1 {
        let h = times[i + 1] - times[i];
        let ends = (&positions[i], &velocities[i]);
        let next = (&positions[i + 1], &velocities[i + 1]);
        let (_, v0, a0) = hermite(h, 0.0, ends, next);
        let (_, v1, a1) = hermite(h, 1.0, ends, next);
        peaks.update(times[i], &v0, &a0);
        peaks.update(times[i + 1], &v1, &a1);
        for j in 0..n {
            // The velocity's extremum inside the interval, where the acceleration is zero.
            if a0[j] * a1[j] < 0.0 {
                let s = a0[j] / (a0[j] - a1[j]);
                let (_, v, _) = hermite(h, s, ends, next);
                if v[j].abs() > peaks.velocity[j].0 {
                    peaks.velocity[j] = (v[j].abs(), times[i] + s * h);
                }
            }
        }
    }
    peaks
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_joint() -> Trajectory {
        let q = |a: f64, b: f64| DVector::from_vec(vec![a, b]);
        Trajectory::new(
            0.4,
            vec![q(0.0, 1.0), q(0.3, 0.8), q(0.5, 0.2), q(0.4, -0.1)],
            vec![q(0.0, 0.0), q(0.9, -1.1), q(0.2, -1.4), q(0.0, 0.0)],
        )
        .unwrap()
    }

    #[test]
    fn samples_interpolate_the_support_states() {
        let traj = two_joint();
        // tests/dense_output.rs compares with the library's GP interpolation; here, the ends
        // and the midpoint of an interval: (q0 + q1)/2 + h(v0 − v1)/8.
        let dense = traj.sample(5.0).unwrap(); // 0.2 s steps, the midpoints of 0.4 s intervals
        for i in 0..3 {
            assert_eq!(dense.positions[2 * i], traj.positions[i]);
            let mid = (&traj.positions[i] + &traj.positions[i + 1]) * 0.5
                + (&traj.velocities[i] - &traj.velocities[i + 1]) * (0.4 / 8.0);
            assert!((&dense.positions[2 * i + 1] - mid).amax() < 1e-12);
        }
        // The acceleration is the velocity's derivative.
        let e = 1e-6;
        let t = 0.5;
        let d = traj.sample_at(&[t - e, t, t + e]).unwrap();
        let numeric = (&d.velocities[2] - &d.velocities[0]) / (2.0 * e);
        assert!((numeric - &d.accelerations[1]).amax() < 1e-6);
    }

    #[test]
    fn the_last_sample_is_the_last_state_and_steps_are_exact() {
        let traj = two_joint(); // 1.2 s
        let dense = traj.sample(7.0).unwrap();
        assert_eq!(dense.times.len(), 10); // 0, 1/7, .., 8/7, then 1.2
        assert_eq!(dense.times[8], 8.0 / 7.0);
        assert_eq!(dense.duration(), traj.duration());
        assert_eq!(dense.positions[9], traj.positions[3]);
        assert!((dense.rate().unwrap() - 7.0).abs() < 1e-9);
        assert_eq!(traj.sample(10.0).unwrap().len(), 13);
        assert!(traj.sample(0.0).is_err() && traj.sample(f64::NAN).is_err());
        assert!(traj.sample(1e9).is_err());
    }

    #[test]
    fn peaks_are_exact_on_the_continuous_mean() {
        let traj = two_joint();
        let peaks = peak_rates(&traj);
        let fine = traj.sample(100_000.0).unwrap().peaks();
        for j in 0..2 {
            assert!(peaks.velocity[j].0 >= fine.velocity[j].0 - 1e-12);
            assert!(peaks.velocity[j].0 - fine.velocity[j].0 < 1e-8);
            assert!((peaks.acceleration[j].0 - fine.acceleration[j].0).abs() < 1e-3);
        }
    }
}
