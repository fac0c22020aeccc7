//! GPMP2's SelfCollisionArm: one hinge per pair (a, b) of body spheres on one configuration,
//! isotropic σ.
//!
//! With c_a(q), c_b(q) the spheres' world centres, d = ‖c_a − c_b‖ and ε_ab = ε + r_a + r_b,
//!   e = ε_ab − d where d ≤ ε_ab, else 0;
//!   ∂e/∂q = −uᵀ (∂c_a/∂q − ∂c_b/∂q) where active, u = (c_a − c_b)/d.
//! Two coincident centres (d = 0) have no direction to separate along: GPMP2's distance
//! Jacobian divides by zero there; here the row is 0 (the error is still ε_ab).

use super::{FactorError, Robot, Scratch};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct SelfCollision {
    robot: Robot,
    pairs: Arc<[(usize, usize)]>,
    epsilon: f64,
}

impl SelfCollision {
    pub fn new(robot: Robot, spec: &crate::problem::SelfCollision) -> Self {
        Self {
            robot,
            pairs: spec.pairs.clone(),
            epsilon: spec.epsilon,
        }
    }

    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// One error per pair.
    pub fn dim(&self) -> usize {
        self.pairs.len()
    }

    pub fn evaluate(
        &self,
        q: &[f64],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
    ) -> Result<(), FactorError> {
        let robot = &*self.robot;
        let Scratch {
            kinematics,
            sphere_centers: centers,
            ..
        } = scratch;
        let frames = kinematics
            .as_mut()
            .ok_or_else(|| {
                FactorError::Values("scratch was made for a problem without a robot".into())
            })?
            .frames_at(robot, q)?;
        let spheres = robot.spheres();
        if centers.len() != spheres.len() {
            return Err(FactorError::Values(
                "scratch was made for a problem with another robot".into(),
            ));
        }
        // Every centre once: a sphere takes part in many pairs.
        for (s, c) in centers.iter_mut().enumerate() {
            *c = robot.sphere_center(frames, s);
        }
        let mut h = jacobians.map(|j| &mut j[0]);
        if let Some(h) = h.as_deref_mut() {
            h.as_mut_slice().fill(0.0);
        }
        for (row, &(a, b)) in self.pairs.iter().enumerate() {
            let (ca, cb) = (&centers[a], &centers[b]);
            let safety = self.epsilon + spheres[a].radius + spheres[b].radius;
            let diff = ca - cb;
            let d = diff.norm();
            if d > safety {
                error[row] = 0.0;
                continue;
            }
            error[row] = safety - d;
            let Some(h) = h.as_deref_mut() else {
                continue;
            };
            if d == 0.0 {
                continue;
            }
            let u = diff / d;
            for (i, column) in robot.point_jacobian_columns(frames, spheres[a].link, ca) {
                h[(row, i)] -= u.dot(&column);
            }
            for (i, column) in robot.point_jacobian_columns(frames, spheres[b].link, cb) {
                h[(row, i)] += u.dot(&column);
            }
        }
        Ok(())
    }
}
