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
//! ObstacleSdfFactorGp applies the same error at the GP-interpolated configuration
//! q(τ) = Λ₁₁ q1 + Λ₁₂ q̇1 + Ψ₁₁ q2 + Ψ₁₂ q̇2 (the top block rows of Λ(τ), Ψ(τ), `crate::gp`),
//! so by the chain rule its Jacobians are ∂e/∂q(τ) times Λ₁₁, Λ₁₂, Ψ₁₁, Ψ₁₂, each a multiple
//! of the identity whatever Qc is ([`InterpolationBlocks`]).

use super::checks::{check_covariance, check_sigma};
use super::mobile::{on_mobile_robot, LieInterpolator};
#[cfg(feature = "gtsam")]
use super::Graph;
use super::{
    kinematics_buffer, Built, Context, Evaluate, FactorError, FactorSpec, Io, Model, Noise, Robot,
    Scratch, Shared, Signature,
};
use crate::robot::kinematics::{ChainFrames, KinematicsScratch};
use crate::robot::RobotModel;
use crate::scene::field::{DistanceBelow, Field};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use std::sync::Arc;

/// GPMP2's ObstacleSDFFactor on q_state: per body sphere s, max(0, ε + r_s − d(c_s(q))) in the
/// problem's field, isotropic σ_obs (`cost_sigma`).
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleSdfFactor {
    /// The support state.
    pub state: usize,
    /// The safety distance ε, metres.
    pub epsilon: f64,
    /// σ_obs of the isotropic noise.
    pub cost_sigma: f64,
}

impl FactorSpec for ObstacleSdfFactor {
    fn signature(&self) -> Signature {
        Signature::on_position("ObstacleSDFFactor", self.state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        check_obstacle(problem, self.epsilon, self.cost_sigma)?;
        problem.check_state(self.state)
    }

    /// One error per body sphere.
    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let obstacle = ObstacleModel::new(problem, self.epsilon)?;
        let noise = Noise::isotropic(self.cost_sigma);
        Ok(Built::new(
            obstacle.dim(),
            noise,
            Model::ObstacleSdfFactor(obstacle),
        ))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        graph
            .builder()
            .add_obstacle(self.state, self.epsilon, self.cost_sigma)
    }
}

/// GPMP2's ObstacleSDFFactorGP: the same cost at the GP-interpolated configuration at `tau`
/// (0 < τ < Δt) of interval `from_state` → `from_state + 1`, interpolated with PSD `qc`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleSdfFactorGp {
    /// The interval\'s first state.
    pub from_state: usize,
    /// The time τ into the interval, 0 < τ < Δt.
    pub tau: f64,
    /// The safety distance ε, metres.
    pub epsilon: f64,
    /// σ_obs of the isotropic noise.
    pub cost_sigma: f64,
    /// The acceleration PSD Qc of the interpolation, n × n.
    pub qc: DMatrix<f64>,
}

impl FactorSpec for ObstacleSdfFactorGp {
    fn signature(&self) -> Signature {
        Signature::on_interval("ObstacleSDFFactorGP", self.from_state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        check_obstacle(problem, self.epsilon, self.cost_sigma)?;
        problem.check_interval(self.from_state)?;
        if !(self.tau > 0.0 && self.tau < problem.delta_t) {
            return Err(format!(
                "tau {} must lie strictly inside (0, {})",
                self.tau, problem.delta_t
            ));
        }
        check_covariance("Qc", &self.qc, problem.dof)
    }

    /// The interpolation weights depend on Δt and τ only, not on Qc.
    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let obstacle = ObstacleModel::new(problem, self.epsilon)?;
        let dim = obstacle.dim();
        let blocks = InterpolationBlocks::new(problem.delta_t, self.tau);
        let lie = on_mobile_robot(problem).then(|| LieInterpolator::new(problem.delta_t, self.tau));
        let model = Model::ObstacleSdfFactorGp(ObstacleGpModel {
            obstacle,
            blocks,
            lie,
        });
        Ok(Built::new(dim, Noise::isotropic(self.cost_sigma), model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, problem: &Context) -> Result<(), cxx::Exception> {
        let (from, tau, qc) = (self.from_state, self.tau, self.qc.as_slice());
        let (epsilon, sigma) = (self.epsilon, self.cost_sigma);
        graph
            .builder()
            .add_obstacle_gp(from, problem.delta_t, tau, epsilon, sigma, qc)
    }
}

/// The checks both obstacle factors make: a robot with body spheres, a field, ε and σ.
fn check_obstacle(problem: &Context, epsilon: f64, cost_sigma: f64) -> Result<(), String> {
    let robot = problem
        .robot
        .ok_or("an obstacle factor needs a problem made with Problem::for_robot")?;
    if robot.spheres().is_empty() {
        return Err(format!("robot {} has no body spheres", robot.name()));
    }
    if problem.field.is_none() {
        return Err("an obstacle factor needs a field (Problem::set_field)".into());
    }
    if !epsilon.is_finite() {
        return Err(format!("epsilon must be finite, got {epsilon}"));
    }
    check_sigma(cost_sigma)
}

/// What a factor may remember between evaluations to skip work, never to change a result (see
/// the module's documentation: per sphere, where the field was last queried and a lower bound
/// of the distance there). Only obstacle factors keep anything; [`super::FactorModel::memo`]
/// makes one of the right shape, and `Memo::default()` remembers nothing.
#[derive(Clone, Debug, Default)]
pub struct Memo {
    anchors: Vec<Anchor>,
    /// The configuration of the last evaluation and what it found.
    last: LastEvaluation,
}

/// The Rust model of an ObstacleSdfFactor.
#[derive(Clone, Debug)]
pub struct ObstacleModel {
    robot: Robot,
    field: Arc<Field>,
    epsilon: f64,
}

impl ObstacleModel {
    fn new(problem: &Context, epsilon: f64) -> Result<Self, String> {
        Ok(Self {
            robot: problem.robot_arc()?,
            field: problem.field_arc()?,
            epsilon,
        })
    }

    /// One error per body sphere.
    fn dim(&self) -> usize {
        self.robot.spheres().len()
    }
}

impl Evaluate for ObstacleModel {
    /// A memo with no anchors yet.
    fn memo(&self) -> Memo {
        let dof = self.robot.dof();
        Memo {
            anchors: vec![Anchor::NONE; self.dim()],
            last: LastEvaluation {
                q: vec![0.0; dof],
                valid: false,
                errors: vec![0.0; self.dim()],
                contacts: Vec::with_capacity(self.dim()),
                frames: ChainFrames::with_capacity(dof),
            },
        }
    }

    /// On a mobile robot the Jacobian is with respect to the base's tangent δ.
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let kin = kinematics_buffer(io.scratch)?;
        let q = io.x[0];
        let mut jacobian = io.jacobians.map(|h| &mut h[0]);
        sphere_errors(
            &self.robot,
            &self.field,
            self.epsilon,
            q,
            io.error,
            jacobian.as_deref_mut(),
            kin,
            io.memo,
        )?;
        if let (Some(h), true) = (jacobian, self.robot.planar_base()) {
            super::mobile::to_tangent(q, h);
        }
        Ok(())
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

/// The Rust model of an ObstacleSdfFactorGp.
#[derive(Clone, Debug)]
pub struct ObstacleGpModel {
    obstacle: ObstacleModel,
    blocks: InterpolationBlocks,
    /// On a mobile robot, the interpolation on SE(2) × ℝⁿ that replaces `blocks`.
    lie: Option<LieInterpolator>,
}

/// ∂q(τ)/∂(q1, q̇1, q2, q̇2) = [β₁ I, β₂ I, β₃ I, β₄ I]: GP interpolation's Λ₁₁, Λ₁₂, Ψ₁₁,
/// Ψ₁₂ are scalar multiples of the identity whatever Qc is ([`crate::gp::interpolation_weights`]),
/// so q(τ) costs n multiply-adds per variable and AᵀA = (ββᵀ) ⊗ HᵀH for A = H [β₁ I … β₄ I].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterpolationBlocks {
    /// β₁ … β₄.
    pub weights: [f64; 4],
}

impl InterpolationBlocks {
    /// The blocks at `tau` in an interval of `delta_t`.
    pub fn new(delta_t: f64, tau: f64) -> Self {
        Self {
            weights: crate::gp::interpolation_weights(delta_t, tau),
        }
    }

    /// out ← Σ_k β_k x_k: q(τ) from x = [q1, q̇1, q2, q̇2], or its change from a step's.
    pub fn combine(&self, x: [&[f64]; 4], out: &mut [f64]) {
        out.fill(0.0);
        for (&beta, v) in self.weights.iter().zip(x) {
            for (o, v) in out.iter_mut().zip(v) {
                *o += beta * v;
            }
        }
    }

    /// out += B_kᵀ v = β_k v.
    #[inline(always)]
    pub fn add_transposed(&self, k: usize, v: &[f64], out: &mut [f64]) {
        let beta = self.weights[k];
        for (o, v) in out.iter_mut().zip(v) {
            *o += beta * v;
        }
    }

    /// target += B_uᵀ G B_w = β_u β_w G for an n × n `gram` G (column-major); `target` is
    /// column-major with `stride` rows, and the block starts at `offset` (its row, its column).
    /// A matrix AᵀA with A = H [B_1 … B_4] is made of these blocks with G = HᵀH. Inlined, so a
    /// caller that knows n gets a copy for it.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn add_congruence(
        &self,
        u: usize,
        w: usize,
        n: usize,
        gram: &[f64],
        target: &mut [f64],
        stride: usize,
        offset: (usize, usize),
    ) {
        let (r0, c0) = offset;
        let scale = self.weights[u] * self.weights[w];
        for (b, g) in gram[..n * n].chunks_exact(n).enumerate() {
            let column = &mut target[(c0 + b) * stride + r0..][..n];
            for (t, &g) in column.iter_mut().zip(g) {
                *t += scale * g;
            }
        }
    }
}

impl Evaluate for ObstacleGpModel {
    fn memo(&self) -> Memo {
        self.obstacle.memo()
    }

    /// The interpolation map B = [Λ₁₁ Λ₁₂ Ψ₁₁ Ψ₁₂]: q(τ) = B [q1; q̇1; q2; q̇2]; none on a
    /// mobile robot, whose interpolation is not linear.
    fn interpolation(&self) -> Option<&InterpolationBlocks> {
        match self.lie {
            Some(_) => None,
            None => Some(&self.blocks),
        }
    }

    /// x = [q1, q̇1, q2, q̇2]; the Jacobians J_k = H B_k with H = ∂e/∂q(τ).
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        if let Some(lie) = &self.lie {
            return self.evaluate_on_group(lie, io);
        }
        let n = self.obstacle.robot.dof();
        let Some(jac) = io.jacobians else {
            return self.evaluate_interpolated(io);
        };
        let (x, error, scratch, memo) = (io.x, io.error, io.scratch, io.memo);
        let Scratch {
            kinematics,
            q_tau,
            obstacle_jacobian: h,
            ..
        } = scratch;
        self.errors_at(x, error, Some(&mut *h), kinematics, q_tau, memo)?;
        let h = &*h;
        // J_k = β_k H, row by row over the spheres in contact only: the other rows of H are
        // zero, and most spheres are out of contact.
        for j in jac.iter_mut() {
            j.as_mut_slice().fill(0.0);
        }
        for s in 0..h.nrows() {
            if h.row(s).iter().all(|v| *v == 0.0) {
                continue;
            }
            for (j, &beta) in jac.iter_mut().zip(&self.blocks.weights) {
                for c in 0..n {
                    j[(s, c)] = h[(s, c)] * beta;
                }
            }
        }
        Ok(())
    }

    /// The error at q(τ) and, if asked, H = ∂e/∂q(τ) (#spheres × n) instead of the Jacobians
    /// with respect to x: a solver can form JᵀJ = Bᵀ(HᵀH)B from an n × n HᵀH rather than from
    /// 4n-wide rows.
    fn evaluate_interpolated(&self, io: Io) -> Result<(), FactorError> {
        let Scratch {
            kinematics, q_tau, ..
        } = io.scratch;
        let h = io.jacobians.map(|h| &mut h[0]);
        self.errors_at(io.x, io.error, h, kinematics, q_tau, io.memo)
    }
}

impl ObstacleGpModel {
    /// A mobile robot's error at x(τ) on SE(2) × ℝⁿ and its Jacobians
    /// ∂e/∂δ(τ) · ∂δ(τ)/∂(δ₁, v₁, δ₂, v₂).
    fn evaluate_on_group(&self, lie: &LieInterpolator, io: Io) -> Result<(), FactorError> {
        let (x, error, scratch, memo) = (io.x, io.error, io.scratch, io.memo);
        let Scratch {
            kinematics,
            q_tau,
            obstacle_jacobian: h,
            ..
        } = scratch;
        let kin = kinematics.as_mut().ok_or_else(|| {
            FactorError::Values("scratch was made for a problem without a robot".into())
        })?;
        let n = self.obstacle.robot.dof();
        let mut parts: Option<[DMatrix<f64>; 4]> = io
            .jacobians
            .is_some()
            .then(|| std::array::from_fn(|_| DMatrix::zeros(n, n)));
        lie.interpolate(
            [x[0], x[1], x[2], x[3]],
            q_tau.as_mut_slice(),
            parts.as_mut(),
        );
        let o = &self.obstacle;
        let want = io.jacobians.is_some();
        sphere_errors(
            &o.robot,
            &o.field,
            o.epsilon,
            q_tau.as_slice(),
            error,
            want.then_some(&mut *h),
            kin,
            memo,
        )?;
        if let (Some(jac), Some(parts)) = (io.jacobians, parts) {
            super::mobile::to_tangent(q_tau.as_slice(), h);
            for (j, part) in jac.iter_mut().zip(&parts) {
                h.mul_to(part, j);
            }
        }
        Ok(())
    }

    /// The errors at q(τ) = B x and, if asked, ∂e/∂q(τ) into `h`.
    fn errors_at(
        &self,
        x: &[&[f64]],
        error: &mut DVector<f64>,
        h: Option<&mut DMatrix<f64>>,
        kinematics: &mut Option<KinematicsScratch>,
        q_tau: &mut DVector<f64>,
        memo: &mut Memo,
    ) -> Result<(), FactorError> {
        let kin = kinematics.as_mut().ok_or_else(|| {
            FactorError::Values("scratch was made for a problem without a robot".into())
        })?;
        self.blocks
            .combine([x[0], x[1], x[2], x[3]], q_tau.as_mut_slice());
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

/// An obstacle factor's last evaluation, recognised by its configuration's exact bits: evaluated
/// there again (a linearisation at the trial point the optimiser just accepted), its errors are
/// copied, and its Jacobian needs the field's gradient at the spheres in contact only, without
/// kinematics or distance queries. Both give the same values as evaluating afresh.
#[derive(Clone, Debug, Default)]
pub(super) struct LastEvaluation {
    q: Vec<f64>,
    valid: bool,
    /// e_s of every sphere.
    errors: Vec<f64>,
    /// The spheres in contact (inside the grid with d ≤ ε_s, so with a Jacobian row), and their
    /// centres.
    contacts: Vec<(usize, Vector3<f64>)>,
    /// The frames at `q`, kept only when some sphere is in contact.
    frames: ChainFrames,
}

/// The hinge error of every sphere at `q` into `error` and, if asked, ∂e/∂q into `jacobian`;
/// `memo` holds one anchor per sphere and a [`LastEvaluation`], or nothing (then every sphere
/// is queried).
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
    let Memo { anchors, last } = memo;
    let remember = anchors.len() == robot.spheres().len()
        && last.q.len() == q.len()
        && last.errors.len() == error.len();
    if let Some(h) = jacobian.as_deref_mut() {
        h.as_mut_slice().fill(0.0);
    }
    if remember
        && last.valid
        && last
            .q
            .iter()
            .zip(q)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    {
        error.as_mut_slice().copy_from_slice(&last.errors);
        if let Some(h) = jacobian.as_deref_mut() {
            for (s, center) in &last.contacts {
                contact_row(robot, field, &last.frames, *s, center, h);
            }
        }
        return Ok(());
    }
    if remember {
        last.valid = false;
        last.contacts.clear();
    }
    let frames = kin.frames_at(robot, q)?;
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
        if remember {
            last.contacts.push((s, center));
        }
        // The gradient only where the sphere is in contact: most are not.
        if let Some(h) = jacobian.as_deref_mut() {
            contact_row(robot, field, frames, s, &center, h);
        }
    }
    if remember {
        last.q.copy_from_slice(q);
        last.errors.copy_from_slice(error.as_slice());
        if !last.contacts.is_empty() {
            last.frames.copy_from(frames);
        }
        last.valid = true;
    }
    Ok(())
}

/// Row `s` of ∂e/∂q for a sphere in contact centred at `center`: −∇d(c)ᵀ ∂c/∂q.
fn contact_row(
    robot: &RobotModel,
    field: &Field,
    frames: &ChainFrames,
    s: usize,
    center: &Vector3<f64>,
    h: &mut DMatrix<f64>,
) {
    let g = gradient(field, center);
    for (i, column) in robot.point_jacobian_columns(frames, robot.spheres()[s].link, center) {
        h[(s, i)] = -g.dot(&column);
    }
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

    #[test]
    fn interpolation_products_match_dense_matrix_products() {
        let n = 3;
        let blocks = InterpolationBlocks::new(0.4, 0.1);
        let b: Vec<DMatrix<f64>> = blocks
            .weights
            .iter()
            .map(|&beta| DMatrix::identity(n, n) * beta)
            .collect();
        let x: Vec<DVector<f64>> = (0..4)
            .map(|k| DVector::from_fn(n, |i, _| (k * n + i) as f64 * 0.37 - 1.0))
            .collect();
        let h = DMatrix::from_fn(5, n, |i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
        let gram = h.transpose() * &h;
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
        for u in 0..4 {
            let mut g = vec![1.0; n];
            blocks.add_transposed(u, x[3].as_slice(), &mut g);
            let expected = b[u].transpose() * &x[3] + DVector::from_element(n, 1.0);
            assert!((DVector::from_vec(g) - expected).amax() < 1e-12);
            for w in 0..4 {
                // Into the block at (1, 2) of a 5 × 6 target that already holds ones.
                let mut target = DMatrix::from_element(5, 6, 1.0);
                let stride = target.nrows();
                let g = gram.as_slice();
                blocks.add_congruence(u, w, n, g, target.as_mut_slice(), stride, (1, 2));
                let mut expected = DMatrix::from_element(5, 6, 1.0);
                let product = b[u].transpose() * &gram * &b[w];
                let mut block = expected.view_mut((1, 2), (n, n));
                block += &product;
                assert!((target - expected).amax() < 1e-12, "u = {u}, w = {w}");
            }
        }
    }
}
