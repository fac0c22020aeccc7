//! GPMP2's obstacle factors: one hinge per body sphere s against the signed distance field d,
//! isotropic σ_obs.
//!
//! With c_s(q) the sphere's world centre and ε_s = ε + r_s,
//!   e_s = ε_s − d(c_s) where d(c_s) ≤ ε_s, else 0;   ∂e_s/∂q = −∇d(c_s)ᵀ ∂c_s/∂q where active.
//! A centre outside the field's grid counts as free space (GPMP2's rule): e_s = 0 with a zero
//! Jacobian row. A planar field is queried at the centre's (x, y), so ∇d has no z component.
//! The field is asked for d(c_s) only where it may be ≤ ε_s (`query_distance_below`); elsewhere
//! e_s is 0 without reading the grid. With a [`Memo`], a factor also remembers for each sphere
//! where the field was last queried and a lower bound of d there; while the sphere stays close
//! enough to that point for the field's rate of change to keep d above ε_s
//! (`lower_bound_near`), the field is not asked at all. An optimiser's trial steps move spheres
//! by little, so most are skipped this way. Neither shortcut changes an error or a Jacobian.
//!
//! ObstacleSdfGp applies the same error at the GP-interpolated configuration
//! q(τ) = Λ₁₁ q1 + Λ₁₂ q̇1 + Ψ₁₁ q2 + Ψ₁₂ q̇2 (the top block rows of Λ(τ), Ψ(τ), `crate::gp`),
//! so by the chain rule its Jacobians are ∂e/∂q(τ) times Λ₁₁, Λ₁₂, Ψ₁₁, Ψ₁₂.

use super::{kinematics_buffer, multiply_into, FactorError, Memo, Robot, Scratch};
use crate::robot::kinematics::KinematicsScratch;
use crate::robot::RobotModel;
use crate::scene::field::{DistanceBelow, Field};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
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

    /// A memo with no anchors yet, for [`Self::evaluate`].
    pub fn memo(&self) -> Memo {
        Memo {
            anchors: vec![Anchor::NONE; self.dim()],
        }
    }

    pub fn evaluate(
        &self,
        q: &[f64],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
        memo: &mut Memo,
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
            &mut memo.anchors,
        )
    }
}

/// A sphere centre where the field was queried inside its grid, and a lower bound of d there
/// (the distance, or the block bound that spared computing it).
#[derive(Clone, Copy, Debug)]
pub(super) struct Anchor {
    center: Vector3<f64>,
    lower_bound: f64,
}

impl Anchor {
    /// No anchor: its bound proves nothing.
    const NONE: Anchor = Anchor {
        center: Vector3::new(0.0, 0.0, 0.0),
        lower_bound: f64::NEG_INFINITY,
    };
}

#[derive(Clone, Debug)]
pub struct ObstacleSdfGp {
    obstacle: ObstacleSdf,
    /// Shared by the factors at the same τ.
    blocks: Arc<InterpolationBlocks>,
}

/// Λ₁₁, Λ₁₂, Ψ₁₁, Ψ₁₂: ∂q(τ)/∂(q1, q̇1, q2, q̇2).
#[derive(Clone, Debug, PartialEq)]
pub struct InterpolationBlocks {
    pub matrices: [DMatrix<f64>; 4],
    /// The four diagonals when every block is diagonal, as they are for a diagonal Qc (GPMP2's
    /// is σ²I): then q(τ) and each Jacobian row cost n multiply-adds per block instead of n².
    /// The off-diagonal zeros would only add ±0 to the same sums, so both ways give the same
    /// values.
    diagonals: Option<[Vec<f64>; 4]>,
}

impl InterpolationBlocks {
    pub fn new(matrices: [DMatrix<f64>; 4]) -> Self {
        let diagonal = |m: &DMatrix<f64>| {
            m.is_square()
                && m.iter()
                    .enumerate()
                    .all(|(k, v)| *v == 0.0 || k % m.nrows() == k / m.nrows())
        };
        let diagonals = matrices
            .iter()
            .all(diagonal)
            .then(|| matrices.clone().map(|m| m.diagonal().as_slice().to_vec()));
        Self {
            matrices,
            diagonals,
        }
    }
}

/// Λ₁₁, Λ₁₂, Ψ₁₁, Ψ₁₂ of GP interpolation at `tau` in an interval of `delta_t` with PSD `qc`;
/// `None` if Qc is singular.
pub fn interpolation_blocks(
    qc: &DMatrix<f64>,
    delta_t: f64,
    tau: f64,
) -> Option<InterpolationBlocks> {
    let n = qc.nrows();
    let (lambda, psi) = crate::gp::interpolation(qc, delta_t, tau)?;
    Some(InterpolationBlocks::new([
        lambda.view((0, 0), (n, n)).into_owned(),
        lambda.view((0, n), (n, n)).into_owned(),
        psi.view((0, 0), (n, n)).into_owned(),
        psi.view((0, n), (n, n)).into_owned(),
    ]))
}

impl ObstacleSdfGp {
    pub fn new(
        robot: Robot,
        field: Arc<Field>,
        epsilon: f64,
        blocks: Arc<InterpolationBlocks>,
    ) -> Self {
        Self {
            obstacle: ObstacleSdf::new(robot, field, epsilon),
            blocks,
        }
    }

    pub fn dof(&self) -> usize {
        self.obstacle.dof()
    }

    pub fn dim(&self) -> usize {
        self.obstacle.dim()
    }

    pub fn memo(&self) -> Memo {
        self.obstacle.memo()
    }

    /// x = [q1, q̇1, q2, q̇2].
    pub fn evaluate(
        &self,
        x: [&[f64]; 4],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
        memo: &mut Memo,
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
        let q = q_tau.as_mut_slice();
        q.fill(0.0);
        match &self.blocks.diagonals {
            Some(diagonals) => {
                for (d, v) in diagonals.iter().zip(x) {
                    for ((q, d), v) in q.iter_mut().zip(d).zip(v) {
                        *q += d * v;
                    }
                }
            }
            None => {
                for (block, v) in self.blocks.matrices.iter().zip(x) {
                    multiply_into(q, block, v, true);
                }
            }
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
            &mut memo.anchors,
        )?;
        if let Some(jac) = jacobians {
            // J_k = H B_k, row by row over the spheres in contact only: the other rows of H are
            // zero, and most spheres are out of contact.
            let h = &*obstacle_jacobian;
            for j in jac.iter_mut() {
                j.as_mut_slice().fill(0.0);
            }
            for s in 0..h.nrows() {
                if h.row(s).iter().all(|v| *v == 0.0) {
                    continue;
                }
                match &self.blocks.diagonals {
                    Some(diagonals) => {
                        for (j, d) in jac.iter_mut().zip(diagonals) {
                            for (c, d) in d.iter().enumerate() {
                                j[(s, c)] = h[(s, c)] * d;
                            }
                        }
                    }
                    None => {
                        for (j, block) in jac.iter_mut().zip(&self.blocks.matrices) {
                            for (c, column) in block.as_slice().chunks_exact(n).enumerate() {
                                j[(s, c)] = (0..n).map(|i| h[(s, i)] * column[i]).sum();
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// The hinge error of every sphere at `q` into `error` and, if asked, ∂e/∂q into `jacobian`;
/// `anchors` holds one anchor per sphere, or none (then every sphere is queried).
#[allow(clippy::too_many_arguments)]
fn sphere_errors(
    robot: &RobotModel,
    field: &Field,
    epsilon: f64,
    q: &[f64],
    error: &mut DVector<f64>,
    mut jacobian: Option<&mut DMatrix<f64>>,
    kin: &mut KinematicsScratch,
    anchors: &mut [Anchor],
) -> Result<(), FactorError> {
    let frames = kin.frames_at(robot, q)?;
    if let Some(h) = jacobian.as_deref_mut() {
        h.as_mut_slice().fill(0.0);
    }
    let remember = anchors.len() == robot.spheres().len();
    for (s, sphere) in robot.spheres().iter().enumerate() {
        let center = robot.sphere_center(frames, s);
        let safety = epsilon + sphere.radius;
        if remember && bound_near(field, &anchors[s], &center) > safety {
            error[s] = 0.0;
            continue;
        }
        let found = distance_below(field, &center, safety);
        if remember && found.in_range {
            anchors[s] = Anchor {
                center,
                lower_bound: found.lower_bound,
            };
        }
        let distance = match found.distance {
            Some(d) if found.in_range && d <= safety => d,
            _ => {
                error[s] = 0.0;
                continue;
            }
        };
        error[s] = safety - distance;
        // The gradient only where the sphere is in contact: most are not.
        if let Some(h) = jacobian.as_deref_mut() {
            let g = gradient(field, &center);
            for (i, column) in robot.point_jacobian_columns(frames, sphere.link, &center) {
                h[(s, i)] = -g.dot(&column);
            }
        }
    }
    Ok(())
}

/// d(c) unless the field can tell it is above `limit` without reading its grid, a lower bound
/// of it, and whether c was inside the grid.
fn distance_below(field: &Field, c: &Vector3<f64>, limit: f64) -> DistanceBelow {
    match field {
        Field::Spatial(f) => f.query_distance_below(c, limit),
        Field::Planar(f) => f.query_distance_below(&Vector2::new(c.x, c.y), limit),
    }
}

/// A lower bound of d(c) from `anchor`, without reading the grid; −∞ unless c is in the grid
/// (outside it the field must be asked, which counts the query as out of range).
fn bound_near(field: &Field, anchor: &Anchor, c: &Vector3<f64>) -> f64 {
    let (a, known) = (&anchor.center, anchor.lower_bound);
    match field {
        Field::Spatial(f) if f.contains(c) => f.lower_bound_near(a, known, c),
        Field::Planar(f) if f.contains(&Vector2::new(c.x, c.y)) => {
            f.lower_bound_near(&Vector2::new(a.x, a.y), known, &Vector2::new(c.x, c.y))
        }
        _ => f64::NEG_INFINITY,
    }
}

/// ∇d(c) as a 3-vector (a planar field's has no z component).
fn gradient(field: &Field, c: &Vector3<f64>) -> Vector3<f64> {
    match field {
        Field::Spatial(f) => f.query(c).gradient,
        Field::Planar(f) => {
            let g = f.query(&Vector2::new(c.x, c.y)).gradient;
            Vector3::new(g.x, g.y, 0.0)
        }
    }
}
