//! How close a solved trajectory comes to the obstacles: every body sphere checked against the
//! field at the support states and at GP-interpolated states between them, as GPMP2 densifies a
//! trajectory (`interpolateArmTraj`).

use crate::gp;
use crate::robot::{RobotError, RobotModel};
use crate::scene::field::Field;
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, Vector2};

/// The result of a clearance check.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Clearance {
    /// The smallest sphere-surface-to-obstacle distance, d(c_s) − r_s, metres; negative inside.
    pub min_clearance: f64,
    /// Time (s) and sphere index where it occurs.
    pub min_time: f64,
    /// Index of that sphere in the robot's body spheres.
    pub min_sphere: usize,
    /// Σ over checked states and spheres of the penetration depth max(0, r_s − d(c_s)), metres:
    /// 0 for a collision-free trajectory.
    pub collision_cost: f64,
    /// Sphere queries that fell outside the field's grid (treated as free, as GPMP2 does).
    pub out_of_grid: usize,
    /// Configurations checked (support states and interpolated ones).
    pub checked_states: usize,
}

fn empty() -> Clearance {
    Clearance {
        min_clearance: f64::INFINITY,
        min_time: 0.0,
        min_sphere: 0,
        collision_cost: 0.0,
        out_of_grid: 0,
        checked_states: 0,
    }
}

/// Adds configuration `q` (at `time`) to `out`.
fn visit_configuration(
    robot: &RobotModel,
    field: &Field,
    q: &[f64],
    time: f64,
    out: &mut Clearance,
) -> Result<(), RobotError> {
    let centers = robot.sphere_centers(q)?;
    for (s, (c, sphere)) in centers.iter().zip(robot.spheres()).enumerate() {
        let (distance, in_range) = match field {
            Field::Spatial(f) => {
                let r = f.query(c);
                (r.distance, r.in_range)
            }
            Field::Planar(f) => {
                let r = f.query(&Vector2::new(c.x, c.y));
                (r.distance, r.in_range)
            }
        };
        if !in_range {
            out.out_of_grid += 1;
            continue;
        }
        let clearance = distance - sphere.radius;
        out.collision_cost += (-clearance).max(0.0);
        if clearance < out.min_clearance {
            out.min_clearance = clearance;
            out.min_time = time;
            out.min_sphere = s;
        }
    }
    out.checked_states += 1;
    Ok(())
}

/// Checks one configuration (`min_time` is 0).
pub fn check_configuration(
    robot: &RobotModel,
    field: &Field,
    q: &[f64],
) -> Result<Clearance, RobotError> {
    let mut out = empty();
    visit_configuration(robot, field, q, 0.0, &mut out)?;
    Ok(out)
}

/// Checks `traj` with `per_interval` interpolated states in every interval (GP with PSD `qc`).
pub fn check(
    robot: &RobotModel,
    field: &Field,
    traj: &Trajectory,
    qc: &DMatrix<f64>,
    per_interval: usize,
) -> Result<Clearance, RobotError> {
    let states =
        gp::interpolate_dense(traj, qc, per_interval).ok_or_else(|| RobotError::Invalid {
            robot: robot.name().to_string(),
            field: "clearance check Qc".into(),
            reason: format!("must be a non-singular {0} × {0} matrix", traj.dof()),
        })?;
    let mut out = empty();
    for s in &states {
        visit_configuration(robot, field, s.position.as_slice(), s.time, &mut out)?;
    }
    Ok(out)
}
