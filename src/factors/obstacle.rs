//! GPMP2's obstacle factors: one hinge per body sphere s against the signed distance field d,
//! isotropic σ_obs.
//!
//! With c_s(q) the sphere's world centre and ε_s = ε + r_s,
//!   e_s = ε_s − d(c_s) where d(c_s) ≤ ε_s, else 0;   ∂e_s/∂q = −∇d(c_s)ᵀ ∂c_s/∂q where active.
//! A centre outside the field's grid counts as free space (GPMP2's rule): e_s = 0 with a zero
//! Jacobian row. A planar field is queried at the centre's (x, y), so ∇d has no z component.
//!
//! ObstacleSdfGp applies the same error at the GP-interpolated configuration
//! q(τ) = Λ₁₁ q1 + Λ₁₂ q̇1 + Ψ₁₁ q2 + Ψ₁₂ q̇2 (the top block rows of Λ(τ), Ψ(τ), `crate::gp`),
//! so by the chain rule its Jacobians are ∂e/∂q(τ) times Λ₁₁, Λ₁₂, Ψ₁₁, Ψ₁₂.

use super::{kinematics_buffer, FactorError, Robot, Scratch};
use crate::robot::kinematics::KinematicsScratch;
use crate::robot::RobotModel;
use crate::scene::field::Field;
use nalgebra::{DMatrix, DVector, DVectorView, Vector2, Vector3};
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct ObstacleSdf {
    robot: Robot,
    field: Arc<Field>,
    epsilon: f64,
}

impl ObstacleSdf {
    pub fn new(robot: Robot, field: Arc<Field>, epsilon: f64) -> Self {
        Self {
            robot,
            field,
            epsilon,
        }
    }

    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// One error per body sphere.
    pub fn dim(&self) -> usize {
        self.robot.spheres().len()
    }

    pub fn evaluate(
        &self,
        q: &[f64],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
    ) -> Result<(), FactorError> {
        let kin = kinematics_buffer(scratch)?;
        sphere_errors(
            &self.robot,
            &self.field,
            self.epsilon,
            q,
            error,
            jacobians.map(|h| &mut h[0]),
            kin,
        )
    }
}

#[derive(Clone, Debug)]
pub struct ObstacleSdfGp {
    obstacle: ObstacleSdf,
    /// Λ₁₁, Λ₁₂, Ψ₁₁, Ψ₁₂: ∂q(τ)/∂(q1, q̇1, q2, q̇2).
    blocks: [DMatrix<f64>; 4],
}

impl ObstacleSdfGp {
    /// `None` if the spec's Qc is singular.
    pub fn new(
        robot: Robot,
        field: Arc<Field>,
        spec: &crate::problem::ObstacleSdfGp,
        delta_t: f64,
    ) -> Option<Self> {
        let n = robot.dof();
        let (lambda, psi) = crate::gp::interpolation(&spec.qc, delta_t, spec.tau)?;
        let blocks = [
            lambda.view((0, 0), (n, n)).into_owned(),
            lambda.view((0, n), (n, n)).into_owned(),
            psi.view((0, 0), (n, n)).into_owned(),
            psi.view((0, n), (n, n)).into_owned(),
        ];
        Some(Self {
            obstacle: ObstacleSdf::new(robot, field, spec.epsilon),
            blocks,
        })
    }

    pub fn dof(&self) -> usize {
        self.obstacle.dof()
    }

    pub fn dim(&self) -> usize {
        self.obstacle.dim()
    }

    /// x = [q1, q̇1, q2, q̇2].
    pub fn evaluate(
        &self,
        x: [&[f64]; 4],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
    ) -> Result<(), FactorError> {
        let n = self.dof();
        let Scratch {
            kinematics,
            q_tau,
            obstacle_jacobian,
            ..
        } = scratch;
        let kin = kinematics.as_mut().ok_or_else(|| {
            FactorError::Values("scratch was made for a problem without a robot".into())
        })?;
        q_tau.fill(0.0);
        for (block, v) in self.blocks.iter().zip(x) {
            q_tau.gemv(1.0, block, &DVectorView::from_slice(v, n), 1.0);
        }
        let o = &self.obstacle;
        let h = jacobians.is_some().then_some(&mut *obstacle_jacobian);
        sphere_errors(
            &o.robot,
            &o.field,
            o.epsilon,
            q_tau.as_slice(),
            error,
            h,
            kin,
        )?;
        if let Some(jac) = jacobians {
            for (j, block) in jac.iter_mut().zip(&self.blocks) {
                j.gemm(1.0, obstacle_jacobian, block, 0.0);
            }
        }
        Ok(())
    }
}

/// The hinge error of every sphere at `q` into `error` and, if asked, ∂e/∂q into `jacobian`.
fn sphere_errors(
    robot: &RobotModel,
    field: &Field,
    epsilon: f64,
    q: &[f64],
    error: &mut DVector<f64>,
    mut jacobian: Option<&mut DMatrix<f64>>,
    kin: &mut KinematicsScratch,
) -> Result<(), FactorError> {
    let frames = kin.frames_at(robot, q)?;
    if let Some(h) = jacobian.as_deref_mut() {
        h.fill(0.0);
    }
    for (s, sphere) in robot.spheres().iter().enumerate() {
        let center = robot.sphere_center(frames, s);
        let safety = epsilon + sphere.radius;
        let (distance, gradient, in_range) = query(field, &center);
        if !in_range || distance > safety {
            error[s] = 0.0;
            continue;
        }
        error[s] = safety - distance;
        if let Some(h) = jacobian.as_deref_mut() {
            for (i, column) in robot.point_jacobian_columns(frames, sphere.link, &center) {
                h[(s, i)] = -gradient.dot(&column);
            }
        }
    }
    Ok(())
}

/// d(c), ∇d(c) as a 3-vector, and whether c was inside the grid.
fn query(field: &Field, c: &Vector3<f64>) -> (f64, Vector3<f64>, bool) {
    match field {
        Field::Spatial(f) => {
            let r = f.query(c);
            (r.distance, r.gradient, r.in_range)
        }
        Field::Planar(f) => {
            let r = f.query(&Vector2::new(c.x, c.y));
            (
                r.distance,
                Vector3::new(r.gradient.x, r.gradient.y, 0.0),
                r.in_range,
            )
        }
    }
}
