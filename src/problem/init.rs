//! Initial trajectories for the solvers.

use crate::trajectory::{Trajectory, TrajectoryError};
use nalgebra::DVector;

/// GPMP2's `initArmTrajStraightLine`: q_i on the straight line from `start` to `goal`, and every
/// velocity (goal − start)/N. GPMP2 does not divide by Δt; neither do we, so that a GPMP2
/// problem starts from the same point and LM walks the same path.
pub fn straight_line(
    start: &DVector<f64>,
    goal: &DVector<f64>,
    num_intervals: usize,
    delta_t: f64,
) -> Result<Trajectory, TrajectoryError> {
    if start.len() != goal.len() {
        return Err(TrajectoryError::Shape(format!(
            "straight line from {} to {} joint values",
            start.len(),
            goal.len()
        )));
    }
    if num_intervals == 0 {
        return Err(TrajectoryError::Shape(
            "straight line over 0 intervals".into(),
        ));
    }
    let n = num_intervals as f64;
    let positions = (0..=num_intervals)
        .map(|i| match i {
            0 => start.clone(),
            i if i == num_intervals => goal.clone(),
            i => goal * (i as f64 / n) + start * (1.0 - i as f64 / n),
        })
        .collect();
    let avg_vel = (goal - start) / n;
    let velocities = vec![avg_vel; num_intervals + 1];
    Trajectory::new(delta_t, positions, velocities)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_hits_both_ends_with_gpmp2_velocities() {
        let a = DVector::from_vec(vec![0.0, 1.0]);
        let b = DVector::from_vec(vec![1.0, -1.0]);
        let t = straight_line(&a, &b, 4, 0.5).unwrap();
        assert_eq!(t.num_states(), 5);
        assert_eq!(t.positions[0], a);
        assert_eq!(t.positions[4], b);
        assert!((t.positions[2][1] - 0.0).abs() < 1e-15);
        assert_eq!(t.velocities[3], DVector::from_vec(vec![0.25, -0.5]));
    }
}
