//! Time scaling within joint limits: the same path, traversed uniformly slower (or faster) so
//! that every joint's velocity and acceleration stay within its limits ([`retime`]).
//!
//! A trajectory of support states Δt apart becomes one of the same positions k·Δt apart with
//! velocities q̇/k. Its GP mean (the cubic Hermite between states) is then the original mean
//! run k times slower, point for point: q_k(t) = q(t/k), so q̇ scales by 1/k and q̈ by 1/k². The
//! path in joint space (and so every checked collision distance) is exactly the original's; the
//! peaks are those of [`super::peak_rates`], exact on the continuous mean, so the smallest k
//! that keeps every peak within its limit is found in closed form.

use super::{peak_rates, Trajectory};

/// The range of a joint a trajectory may leave: its position, velocity or acceleration limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitKind {
    /// Its position range (URDF `lower`/`upper`).
    Position,
    /// Its velocity limit on |q̇|.
    Velocity,
    /// Its acceleration limit on |q̈|.
    Acceleration,
}

impl std::fmt::Display for LimitKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LimitKind::Position => "position",
            LimitKind::Velocity => "velocity",
            LimitKind::Acceleration => "acceleration",
        })
    }
}

/// How [`retime`] scales. `Default`: the full limits, and never faster than the solution.
#[derive(Clone, Debug, PartialEq)]
pub struct RetimeSettings {
    /// The fraction of each velocity limit the retimed trajectory may reach, in (0, 1] (MoveIt's
    /// velocity scaling factor).
    pub velocity_scaling: f64,
    /// The fraction of each acceleration limit it may reach, in (0, 1].
    pub acceleration_scaling: f64,
    /// Whether a trajectory already within its limits is sped up until a limit is reached; by
    /// default it keeps its timing (a solution is never made faster than it was planned).
    pub allow_speedup: bool,
}

impl Default for RetimeSettings {
    fn default() -> Self {
        RetimeSettings {
            velocity_scaling: 1.0,
            acceleration_scaling: 1.0,
            allow_speedup: false,
        }
    }
}

/// Which limit sets the new duration.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LimitingJoint {
    /// The joint's index, from 0.
    pub joint: usize,
    /// The joint's name.
    pub name: String,
    /// `velocity` or `acceleration`.
    pub kind: LimitKind,
    /// Its peak |q̇| or |q̈| before retiming.
    pub peak: f64,
    /// The limit it is held to (the robot's limit times the scaling).
    pub limit: f64,
    /// Where the peak is, seconds into the original trajectory.
    pub time: f64,
}

/// A retimed trajectory and what was done.
#[derive(Clone, Debug, PartialEq)]
pub struct Retiming {
    /// The retimed support states: the same positions, Δt·factor apart, velocities / factor.
    pub trajectory: Trajectory,
    /// New duration / old duration: > 1 slows down, < 1 (only with `allow_speedup`) speeds up.
    pub factor: f64,
    /// The original duration, seconds.
    pub duration_before: f64,
    /// The new duration, seconds.
    pub duration: f64,
    /// The smallest factor that keeps every limit (the shortest uniform timing within them).
    pub shortest_factor: f64,
    /// The limit that sets `shortest_factor`; `None` for a trajectory that does not move.
    pub limiting: Option<LimitingJoint>,
}

/// Why a trajectory could not be retimed.
#[derive(Debug, thiserror::Error)]
pub enum RetimeError {
    /// A scaling outside (0, 1].
    #[error("retiming: {name} is {value}; it must be in (0, 1]")]
    Scaling {
        /// Which setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The limits do not have one entry per joint of the trajectory.
    #[error("retiming: the limits are for {limits} joints, the trajectory has {dof}")]
    Dof {
        /// Joints in the limits.
        limits: usize,
        /// Joints in the trajectory.
        dof: usize,
    },
    /// No joint has a finite velocity or acceleration limit.
    #[error(
        "retiming: no joint has a finite velocity or acceleration limit; give them in the robot \
         file (\"limits\": {{\"velocity\": [..], \"acceleration\": [..]}}), the URDF's <limit \
         velocity>, or --max-velocity / --max-acceleration"
    )]
    NoLimits,
}

/// `traj` uniformly time-scaled so that every joint's |q̇| stays within
/// `velocity_scaling`·`velocity_limits` and |q̈| within `acceleration_scaling`·
/// `acceleration_limits` (one per joint, ∞ for none: a robot's `JointLimits::velocity` and
/// `acceleration`), along the continuous GP mean. `names` name the joints in the report (index
/// names where missing).
pub fn retime(
    traj: &Trajectory,
    velocity_limits: &[f64],
    acceleration_limits: &[f64],
    names: &[String],
    settings: &RetimeSettings,
) -> Result<Retiming, RetimeError> {
    for (name, value) in [
        ("velocity_scaling", settings.velocity_scaling),
        ("acceleration_scaling", settings.acceleration_scaling),
    ] {
        if !(value > 0.0 && value <= 1.0) {
            return Err(RetimeError::Scaling { name, value });
        }
    }
    let n = traj.dof();
    if velocity_limits.len() != n || acceleration_limits.len() != n {
        return Err(RetimeError::Dof {
            limits: velocity_limits.len().max(acceleration_limits.len()),
            dof: n,
        });
    }
    if !velocity_limits
        .iter()
        .chain(acceleration_limits)
        .any(|l| l.is_finite())
    {
        return Err(RetimeError::NoLimits);
    }
    let peaks = peak_rates(traj);
    let mut shortest = 0.0;
    let mut limiting = None;
    for j in 0..n {
        let name = names.get(j).cloned().unwrap_or_else(|| format!("joint{j}"));
        let v_limit = velocity_limits[j] * settings.velocity_scaling;
        let a_limit = acceleration_limits[j] * settings.acceleration_scaling;
        let (v_peak, v_time) = peaks.velocity[j];
        let (a_peak, a_time) = peaks.acceleration[j];
        // Velocities scale as 1/k, accelerations as 1/k².
        let candidates = [
            (
                v_peak / v_limit,
                LimitKind::Velocity,
                v_peak,
                v_limit,
                v_time,
            ),
            (
                (a_peak / a_limit).sqrt(),
                LimitKind::Acceleration,
                a_peak,
                a_limit,
                a_time,
            ),
        ];
        for (k, kind, peak, limit, time) in candidates {
            if limit.is_finite() && peak > 0.0 && k > shortest {
                shortest = k;
                limiting = Some(LimitingJoint {
                    joint: j,
                    name: name.clone(),
                    kind,
                    peak,
                    limit,
                    time,
                });
            }
        }
    }
    let factor = if limiting.is_none() {
        1.0
    } else if settings.allow_speedup {
        shortest
    } else {
        shortest.max(1.0)
    };
    let duration_before = traj.duration();
    let trajectory = Trajectory::new(
        traj.delta_t * factor,
        traj.positions.clone(),
        traj.velocities.iter().map(|v| v / factor).collect(),
    )
    .expect("scaling a valid trajectory by a finite factor > 0 keeps it valid");
    Ok(Retiming {
        duration: trajectory.duration(),
        trajectory,
        factor,
        duration_before,
        shortest_factor: if limiting.is_none() { 0.0 } else { shortest },
        limiting,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    fn sweep() -> Trajectory {
        let n = 21;
        let q: Vec<DVector<f64>> = (0..n)
            .map(|i| {
                let s = i as f64 / (n - 1) as f64;
                DVector::from_vec(vec![(std::f64::consts::PI * s).sin(), 2.0 * s * s])
            })
            .collect();
        let qd: Vec<DVector<f64>> = (0..n)
            .map(|i| {
                let s = i as f64 / (n - 1) as f64;
                DVector::from_vec(vec![
                    std::f64::consts::PI * (std::f64::consts::PI * s).cos(),
                    4.0 * s,
                ])
            })
            .collect();
        Trajectory::new(1.0 / (n - 1) as f64, q, qd).unwrap()
    }

    /// Velocity and acceleration limits of two joints.
    fn limits(v: [f64; 2], a: [f64; 2]) -> (Vec<f64>, Vec<f64>) {
        (v.to_vec(), a.to_vec())
    }

    #[test]
    fn the_retimed_peaks_sit_on_the_binding_limit() {
        let traj = sweep();
        for (v, a) in [([0.5, 10.0], [100.0, 100.0]), ([10.0, 10.0], [1.0, 0.5])] {
            let l = limits(v, a);
            let r = retime(&traj, &l.0, &l.1, &[], &RetimeSettings::default()).unwrap();
            assert!(r.factor > 1.0);
            let p = peak_rates(&r.trajectory);
            let mut tight: f64 = 0.0;
            for j in 0..2 {
                assert!(p.velocity[j].0 <= v[j] * (1.0 + 1e-12));
                assert!(p.acceleration[j].0 <= a[j] * (1.0 + 1e-12));
                tight = tight
                    .max(p.velocity[j].0 / v[j])
                    .max(p.acceleration[j].0 / a[j]);
            }
            assert!((tight - 1.0).abs() < 1e-9, "{tight}");
            assert!((r.duration - r.factor * r.duration_before).abs() < 1e-12);
            assert_eq!(r.trajectory.positions, traj.positions);
        }
    }

    #[test]
    fn a_slow_trajectory_keeps_its_timing_unless_speedup_is_allowed() {
        let traj = sweep();
        let l = limits([100.0, 100.0], [1e4, 1e4]);
        let kept = retime(&traj, &l.0, &l.1, &[], &RetimeSettings::default()).unwrap();
        assert_eq!(kept.factor, 1.0);
        assert_eq!(kept.trajectory, traj);
        let settings = RetimeSettings {
            allow_speedup: true,
            ..RetimeSettings::default()
        };
        let fast = retime(&traj, &l.0, &l.1, &[], &settings).unwrap();
        assert!(fast.factor < 1.0 && fast.factor == fast.shortest_factor);
    }

    #[test]
    fn bad_settings_and_missing_limits_are_errors() {
        let traj = sweep();
        let none = vec![f64::INFINITY; 2];
        assert!(matches!(
            retime(&traj, &none, &none, &[], &RetimeSettings::default()),
            Err(RetimeError::NoLimits)
        ));
        let l = limits([1.0, 1.0], [1.0, 1.0]);
        let bad = RetimeSettings {
            velocity_scaling: 0.0,
            ..RetimeSettings::default()
        };
        assert!(matches!(
            retime(&traj, &l.0, &l.1, &[], &bad),
            Err(RetimeError::Scaling { .. })
        ));
        assert!(matches!(
            retime(&traj, &[1.0; 3], &[1.0; 3], &[], &RetimeSettings::default()),
            Err(RetimeError::Dof { .. })
        ));
    }
}
