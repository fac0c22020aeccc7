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
            clear: ClearAt {
                q: vec![0.0; self.dof()],
                valid: false,
            },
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
            memo,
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

    /// out ← Σ_k B_k x_k: q(τ) from x = [q1, q̇1, q2, q̇2], or its change from a step's.
    pub fn combine(&self, x: [&[f64]; 4], out: &mut [f64]) {
        out.fill(0.0);
        match &self.diagonals {
            Some(diagonals) => {
                for (d, v) in diagonals.iter().zip(x) {
                    for ((o, d), v) in out.iter_mut().zip(d).zip(v) {
                        *o += d * v;
                    }
                }
            }
            None => {
                for (block, v) in self.matrices.iter().zip(x) {
                    multiply_into(out, block, v, true);
                }
            }
        }
    }

    /// out += B_kᵀ v.
    pub fn add_transposed(&self, k: usize, v: &[f64], out: &mut [f64]) {
        match &self.diagonals {
            Some(diagonals) => {
                for ((o, d), v) in out.iter_mut().zip(&diagonals[k]).zip(v) {
                    *o += d * v;
                }
            }
            None => {
                let n = v.len();
                for (o, column) in out
                    .iter_mut()
                    .zip(self.matrices[k].as_slice().chunks_exact(n))
                {
                    *o += column.iter().zip(v).map(|(b, v)| b * v).sum::<f64>();
                }
            }
        }
    }

    /// target += B_uᵀ G B_w, for a symmetric n × n `gram` G; `target` is column-major with
    /// `stride` rows, and the block starts at `offset` (its row, its column). A matrix AᵀA with
    /// A = H [B_1 … B_4] is made of these blocks with G = HᵀH. `work` is n × n scratch.
    #[allow(clippy::too_many_arguments)]
    pub fn add_congruence(
        &self,
        u: usize,
        w: usize,
        gram: &DMatrix<f64>,
        target: &mut [f64],
        stride: usize,
        offset: (usize, usize),
        work: &mut DMatrix<f64>,
    ) {
        let n = gram.nrows();
        let (r0, c0) = offset;
        let g = gram.as_slice();
        match &self.diagonals {
            Some(diagonals) => {
                // (B_uᵀ G B_w)[a, b] = d_u[a] G[a, b] d_w[b].
                let (du, dw) = (&diagonals[u], &diagonals[w]);
                for (b, &wb) in dw.iter().enumerate() {
                    let column = &mut target[(c0 + b) * stride + r0..][..n];
                    for ((t, &ga), &ua) in column.iter_mut().zip(&g[b * n..(b + 1) * n]).zip(du) {
                        *t += ua * ga * wb;
                    }
                }
            }
            None => {
                // work ← G B_w, then column b of the block += B_uᵀ (column b of work).
                multiply_into(
                    work.as_mut_slice(),
                    gram,
                    self.matrices[w].as_slice(),
                    false,
                );
                let bu = self.matrices[u].as_slice();
                for (b, wc) in work.as_slice().chunks_exact(n).enumerate() {
                    let column = &mut target[(c0 + b) * stride + r0..][..n];
                    for (t, uc) in column.iter_mut().zip(bu.chunks_exact(n)) {
                        *t += uc.iter().zip(wc).map(|(x, y)| x * y).sum::<f64>();
                    }
                }
            }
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

    /// The interpolation map B = [Λ₁₁ Λ₁₂ Ψ₁₁ Ψ₁₂]: q(τ) = B [q1; q̇1; q2; q̇2].
    pub fn blocks(&self) -> &Arc<InterpolationBlocks> {
        &self.blocks
    }

    /// x = [q1, q̇1, q2, q̇2]; the Jacobians J_k = H B_k with H = ∂e/∂q(τ).
    pub fn evaluate(
        &self,
        x: [&[f64]; 4],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
        memo: &mut Memo,
    ) -> Result<(), FactorError> {
        let n = self.dof();
        let Some(jac) = jacobians else {
            return self.evaluate_interpolated(x, error, None, scratch, memo);
        };
        let Scratch {
            kinematics,
            q_tau,
            obstacle_jacobian: h,
            ..
        } = scratch;
        self.errors_at(x, error, Some(&mut *h), kinematics, q_tau, memo)?;
        let h = &*h;
        // J_k = H B_k, row by row over the spheres in contact only: the other rows of H
        // are zero, and most spheres are out of contact.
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
        Ok(())
    }

    /// The error at q(τ) and, if asked, H = ∂e/∂q(τ) (#spheres × n) instead of the Jacobians
    /// with respect to x: a solver can form JᵀJ = Bᵀ(HᵀH)B from an n × n HᵀH rather than from
    /// 4n-wide rows.
    pub fn evaluate_interpolated(
        &self,
        x: [&[f64]; 4],
        error: &mut DVector<f64>,
        h: Option<&mut DMatrix<f64>>,
        scratch: &mut Scratch,
        memo: &mut Memo,
    ) -> Result<(), FactorError> {
        let Scratch {
            kinematics, q_tau, ..
        } = scratch;
        self.errors_at(x, error, h, kinematics, q_tau, memo)
    }

    fn errors_at(
        &self,
        x: [&[f64]; 4],
        error: &mut DVector<f64>,
        h: Option<&mut DMatrix<f64>>,
        kinematics: &mut Option<KinematicsScratch>,
        q_tau: &mut DVector<f64>,
        memo: &mut Memo,
    ) -> Result<(), FactorError> {
        let kin = kinematics.as_mut().ok_or_else(|| {
            FactorError::Values("scratch was made for a problem without a robot".into())
        })?;
        self.blocks.combine(x, q_tau.as_mut_slice());
        let o = &self.obstacle;
        sphere_errors(
            &o.robot,
            &o.field,
            o.epsilon,
            q_tau.as_slice(),
            error,
            h,
            kin,
            memo,
        )
    }
}

/// A configuration where an obstacle factor's last evaluation found every sphere inside the
/// field with d > ε_s: evaluated there again (a linearisation at the trial point just accepted),
/// its errors and Jacobian are zero without kinematics or field. Recognised by its exact bits.
#[derive(Clone, Debug, Default)]
pub(super) struct ClearAt {
    q: Vec<f64>,
    valid: bool,
}

/// The hinge error of every sphere at `q` into `error` and, if asked, ∂e/∂q into `jacobian`;
/// `memo` holds one anchor per sphere and a [`ClearAt`], or nothing (then every sphere is
/// queried).
#[allow(clippy::too_many_arguments)]
fn sphere_errors(
    robot: &RobotModel,
    field: &Field,
    epsilon: f64,
    q: &[f64],
    error: &mut DVector<f64>,
    mut jacobian: Option<&mut DMatrix<f64>>,
    kin: &mut KinematicsScratch,
    memo: &mut Memo,
) -> Result<(), FactorError> {
    let Memo { anchors, clear } = memo;
    let remember = anchors.len() == robot.spheres().len() && clear.q.len() == q.len();
    if let Some(h) = jacobian.as_deref_mut() {
        h.as_mut_slice().fill(0.0);
    }
    if remember
        && clear.valid
        && clear
            .q
            .iter()
            .zip(q)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    {
        error.as_mut_slice().fill(0.0);
        return Ok(());
    }
    let frames = kin.frames_at(robot, q)?;
    let mut all_clear = true;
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
        if !found.in_range {
            all_clear = false;
        }
        let distance = match found.distance {
            Some(d) if found.in_range && d <= safety => d,
            _ => {
                error[s] = 0.0;
                continue;
            }
        };
        all_clear = false;
        error[s] = safety - distance;
        // The gradient only where the sphere is in contact: most are not.
        if let Some(h) = jacobian.as_deref_mut() {
            let g = gradient(field, &center);
            for (i, column) in robot.point_jacobian_columns(frames, sphere.link, &center) {
                h[(s, i)] = -g.dot(&column);
            }
        }
    }
    if remember {
        clear.q.copy_from_slice(q);
        clear.valid = all_clear;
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
        Field::Spatial(f) => f.query_gradient(c),
        Field::Planar(f) => {
            let g = f.query_gradient(&Vector2::new(c.x, c.y));
            Vector3::new(g.x, g.y, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Diagonal blocks (GPMP2's σ²I) and full ones (a general Qc) take different paths.
    fn both_kinds() -> [InterpolationBlocks; 2] {
        let qc = DMatrix::from_row_slice(3, 3, &[2.0, 0.3, 0.1, 0.3, 1.0, -0.2, 0.1, -0.2, 0.5]);
        [
            interpolation_blocks(&DMatrix::identity(3, 3), 0.4, 0.1).unwrap(),
            interpolation_blocks(&qc, 0.4, 0.1).unwrap(),
        ]
    }

    #[test]
    fn interpolation_products_match_dense_matrix_products() {
        let n = 3;
        let x: Vec<DVector<f64>> = (0..4)
            .map(|k| DVector::from_fn(n, |i, _| (k * n + i) as f64 * 0.37 - 1.0))
            .collect();
        let h = DMatrix::from_fn(5, n, |i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
        let gram = h.transpose() * &h;
        for blocks in both_kinds() {
            let b = &blocks.matrices;
            let mut q = vec![0.0; n];
            blocks.combine(
                [
                    x[0].as_slice(),
                    x[1].as_slice(),
                    x[2].as_slice(),
                    x[3].as_slice(),
                ],
                &mut q,
            );
            let expected: DVector<f64> = (0..4).map(|k| &b[k] * &x[k]).sum();
            assert!((DVector::from_vec(q) - expected).amax() < 1e-12);
            let mut work = DMatrix::zeros(n, n);
            for u in 0..4 {
                let mut g = vec![1.0; n];
                blocks.add_transposed(u, x[3].as_slice(), &mut g);
                let expected = b[u].transpose() * &x[3] + DVector::from_element(n, 1.0);
                assert!((DVector::from_vec(g) - expected).amax() < 1e-12);
                for w in 0..4 {
                    // Into the block at (1, 2) of a 5 × 6 target that already holds ones.
                    let mut target = DMatrix::from_element(5, 6, 1.0);
                    let stride = target.nrows();
                    blocks.add_congruence(
                        u,
                        w,
                        &gram,
                        target.as_mut_slice(),
                        stride,
                        (1, 2),
                        &mut work,
                    );
                    let mut expected = DMatrix::from_element(5, 6, 1.0);
                    let product = b[u].transpose() * &gram * &b[w];
                    let mut block = expected.view_mut((1, 2), (n, n));
                    block += &product;
                    assert!((target - expected).amax() < 1e-12, "u = {u}, w = {w}");
                }
            }
        }
    }
}
