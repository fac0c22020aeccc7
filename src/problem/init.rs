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

/// GPMP2's `initPose2VectorTrajStraightLine` for a robot on a mobile base, q = (x, y, θ, arm…):
/// the base on the geodesic of SE(2) from `start` to `goal` (GTSAM's `interpolate<Pose2>`,
/// s ↦ p₀ · Exp(s · Log(p₀⁻¹ p₁))), the arm on the straight line, and as every state's velocity
/// GPMP2's (goal − start)/N, which GPMP2 inserts as the solver's velocity variable, the body
/// twist. The trajectory holds dq/dt, so that body twist is stored converted
/// ([`crate::robot::mobile::body_to_world`]); the solver sees exactly GPMP2's initial values. The
/// headings are continuous from the start's.
pub fn pose2_vector_straight_line(
    start: &DVector<f64>,
    goal: &DVector<f64>,
    num_intervals: usize,
    delta_t: f64,
) -> Result<Trajectory, TrajectoryError> {
    use crate::robot::mobile::{body_to_world, unwrap_heading, BASE_DOF};
    use crate::robot::pose2::Pose2;
    let mut line = straight_line(start, goal, num_intervals, delta_t)?;
    if start.len() < BASE_DOF {
        return Err(TrajectoryError::Shape(format!(
            "a mobile base's straight line needs (x, y, θ, …), got {} values",
            start.len()
        )));
    }
    let (p0, p1) = (
        Pose2::from_slice(start.as_slice()),
        Pose2::from_slice(goal.as_slice()),
    );
    let xi = p0.between(&p1).logmap();
    let mut previous = start[2];
    for (i, (q, v)) in line
        .positions
        .iter_mut()
        .zip(line.velocities.iter_mut())
        .enumerate()
    {
        let s = i as f64 / num_intervals as f64;
        let p = p0.compose(&Pose2::expmap(&(xi * s)));
        q[0] = p.x;
        q[1] = p.y;
        q[2] = unwrap_heading(previous, p.theta);
        previous = q[2];
        body_to_world(q[2], v.as_mut_slice());
    }
    Ok(line)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mobile_straight_line_follows_the_geodesic_and_ends_on_the_goal() {
        let a = DVector::from_vec(vec![-1.0, 0.0, 3.0, 0.2]);
        let b = DVector::from_vec(vec![1.0, 0.5, -3.0, -0.2]);
        let t = pose2_vector_straight_line(&a, &b, 4, 0.5).unwrap();
        let last = &t.positions[4];
        assert!((last[0] - 1.0).abs() < 1e-12 && (last[1] - 0.5).abs() < 1e-12);
        // Through ±π, the short way: 3 → 2π − 3, not back through 0.
        assert!(
            (last[2] - (2.0 * std::f64::consts::PI - 3.0)).abs() < 1e-12,
            "{last}"
        );
        assert!((t.positions[2][3]).abs() < 1e-15);
        // The solver's velocity is GPMP2's (goal − start)/N as a body twist.
        let mut v = t.velocities[1].clone();
        crate::robot::mobile::world_to_body(t.positions[1][2], v.as_mut_slice());
        assert!((v[0] - 0.5).abs() < 1e-12 && (v[1] - 0.125).abs() < 1e-12);
        assert!((v[2] + 1.5).abs() < 1e-12 && (v[3] + 0.1).abs() < 1e-12);
    }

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

/// Damped least-squares IK settings for [`track_prior`].
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingSettings {
    /// Damping λ of Δq = Jᵀ(J Jᵀ + λ²I)⁻¹ Δp.
    pub damping: f64,
    /// IK iterations per support state.
    pub iterations: usize,
}

impl Default for TrackingSettings {
    fn default() -> Self {
        Self {
            damping: 0.05,
            iterations: 20,
        }
    }
}

/// A prior-tracking initial trajectory: from `start_conf`, follow `path` (k × (N + 1) end-effector
/// positions, e.g. the learned mean shifted to the new start) by damped least-squares IK, each
/// state seeded with the previous one and every step projected into the joint limits;
/// velocities by finite differences of the configurations.
pub fn track_prior(
    robot: &crate::robot::RobotModel,
    start_conf: &DVector<f64>,
    path: &nalgebra::DMatrix<f64>,
    delta_t: f64,
    settings: &TrackingSettings,
) -> Result<Trajectory, TrajectoryError> {
    let k = robot.workspace_dim();
    if path.nrows() != k || path.ncols() < 2 {
        return Err(TrajectoryError::Shape(format!(
            "a tracked path needs {k} rows and at least 2 columns, got {}x{}",
            path.nrows(),
            path.ncols()
        )));
    }
    if start_conf.len() != robot.dof() {
        return Err(TrajectoryError::Shape(format!(
            "start configuration has {} values, the robot has {} joints",
            start_conf.len(),
            robot.dof()
        )));
    }
    let mut positions = Vec::with_capacity(path.ncols());
    let mut q = start_conf.clone();
    robot.clamp_into_limits(&mut q);
    for i in 0..path.ncols() {
        track_position(robot, &mut q, &path.column(i).into_owned(), settings)?;
        positions.push(q.clone());
    }
    let last = positions.len() - 1;
    let velocities = (0..=last)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(last));
            (&positions[b] - &positions[a]) / ((b - a) as f64 * delta_t)
        })
        .collect();
    Trajectory::new(delta_t, positions, velocities)
}

/// Damped least-squares IK towards the end-effector position `target` (k values), from `q` and
/// into `q`: at most `settings.iterations` steps Δq = Jᵀ(J Jᵀ + λ²I)⁻¹ (target − p(q)), each
/// projected into the joint limits, stopping once p(q) is within 1e-9 m of the target. This is
/// one support state of [`track_prior`], and how a start given as a position
/// ([`Start::Position`](super::reproduction::Start::Position)) becomes a configuration. It does
/// not fail when the target is out of reach: `q` is then as close as the steps got.
pub fn track_position(
    robot: &crate::robot::RobotModel,
    q: &mut DVector<f64>,
    target: &DVector<f64>,
    settings: &TrackingSettings,
) -> Result<(), TrajectoryError> {
    let k = robot.workspace_dim();
    if target.len() != k {
        return Err(TrajectoryError::Shape(format!(
            "a target position needs {k} values, got {}",
            target.len()
        )));
    }
    let lambda2 = settings.damping * settings.damping;
    for _ in 0..settings.iterations {
        let (p, jac) = robot
            .end_effector_position(q.as_slice())
            .map_err(|e| TrajectoryError::Shape(e.to_string()))?;
        let err = target - p;
        if err.norm() < 1e-9 {
            break;
        }
        let jjt = &jac * jac.transpose() + nalgebra::DMatrix::identity(k, k) * lambda2;
        let Some(step) = jjt.cholesky().map(|c| c.solve(&err)) else {
            break;
        };
        *q += jac.transpose() * step;
        // A projected step: the tracked configurations stay within the joint limits (a
        // no-op for joints without limits).
        robot.clamp_into_limits(q);
    }
    Ok(())
}

/// CLAMP reproduction's default initial trajectory: the skill's mean path, shifted to begin at
/// the scenario's start (and, with a goal position, to end at it; the shift blends linearly in
/// between), tracked by [`track_prior`] from `seed` — the start configuration when the scenario
/// gives one, else `seed` (when `None`, [`RobotModel::default_seed`](crate::robot::RobotModel::default_seed):
/// zeros moved inside the joint limits).
pub fn track_skill(
    skill: &crate::skill::Skill,
    robot: &crate::robot::RobotModel,
    scenario: &super::reproduction::Scenario,
    seed: Option<&DVector<f64>>,
    settings: &TrackingSettings,
) -> Result<Trajectory, TrajectoryError> {
    use super::reproduction::{Goal, Start};
    let shape = |e: crate::robot::RobotError| TrajectoryError::Shape(e.to_string());
    let seed = match (&scenario.start, seed) {
        (Start::Configuration(q), _) => q.clone(),
        (Start::Position(_), Some(s)) => s.clone(),
        (Start::Position(_), None) => robot.default_seed(),
    };
    let start = match &scenario.start {
        Start::Position(p) => p.clone(),
        Start::Configuration(q) => robot.end_effector_position(q.as_slice()).map_err(shape)?.0,
    };
    let goal_position = scenario.goal.as_ref().and_then(Goal::position);
    let goal = goal_position.as_ref();
    let mean = skill.mean_positions();
    if mean.nrows() != start.len() {
        return Err(TrajectoryError::Shape(format!(
            "the skill is {}-D, the start position {}-D",
            mean.nrows(),
            start.len()
        )));
    }
    let path = shifted_path(&mean, &start, goal);
    track_prior(robot, &seed, &path, skill.delta_t(), settings)
}

/// The learned mean path (k × (N + 1)) moved onto the new start, and (with a goal position) onto
/// the goal: p_i = m_i + (1 − s_i)(p_start − m_0) + s_i (p_goal − m_N), s_i = i / N; without a
/// goal the start offset fades out and the path ends on the learned mean.
fn shifted_path(
    mean: &nalgebra::DMatrix<f64>,
    start: &DVector<f64>,
    goal: Option<&DVector<f64>>,
) -> nalgebra::DMatrix<f64> {
    let last = mean.ncols() - 1;
    let start_offset = start - mean.column(0);
    let goal_offset = goal.map_or_else(|| DVector::zeros(mean.nrows()), |g| g - mean.column(last));
    let mut path = mean.clone();
    for i in 0..=last {
        let s = i as f64 / last.max(1) as f64;
        let shift = &start_offset * (1.0 - s) + &goal_offset * s;
        path.set_column(i, &(mean.column(i) + shift));
    }
    path
}
