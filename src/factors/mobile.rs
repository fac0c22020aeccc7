//! The factors of a robot on a planar mobile base (GPMP2's `Pose2Vector` forms), for
//! [`crate::robot::mobile`]'s robots. The position variable is x = (p, q) ∈ SE(2) × ℝⁿ, stored
//! as (x, y, θ, q…) and perturbed by GTSAM's retraction, x ⊕ δ = (p · Pose2(δ₀, δ₁, δ₂), q + δ₃…);
//! the velocity variable v is the base's body twist (vx, vy, ω) then the arm's rates. Every
//! Jacobian here is with respect to δ (and v).
//!
//! - GaussianProcessPriorPose2Vector (GPMP2's `GaussianProcessPriorLie`): with
//!   r = (Log(p₁⁻¹p₂), q₂ − q₁), e = [r − Δt v₁; v₂ − v₁], covariance Q(Δt) as the linear prior's.
//!   ∂r/∂δ₁ = [J_r⁻¹(r) (−Ad(b⁻¹)) ⊕ −I], ∂r/∂δ₂ = [J_r⁻¹(r) ⊕ I], b = p₁⁻¹p₂.
//! - The position prior on a mobile robot is GTSAM's `PriorFactor<Pose2Vector>`:
//!   e = −Local(x, x*) = −(chart of x⁻¹x*), with GTSAM's Jacobian I.
//! - VehicleDynamicsFactorPose2Vector (GPMP2's): e = v₁ (the body's sideways speed), so a
//!   differential-drive or car-like base does not slide; ∂e/∂v = [0 1 0 …], ∂e/∂δ = 0.
//! - GP interpolation on the group ([`LieInterpolator`], GPMP2's `GaussianProcessInterpolatorLie`):
//!   x(τ) = x₁ · Exp(ξ), ξ = Λ₁₂ v₁ + Ψ₁₁ r + Ψ₁₂ v₂ with the scalar weights of
//!   [`crate::gp::interpolation_weights`]; the obstacle factor between support states evaluates
//!   at x(τ) and chains ∂e/∂δ(τ) through ∂δ(τ)/∂(δ₁, v₁, δ₂, v₂).

use super::checks::{check_covariance, check_sigma};
#[cfg(feature = "gtsam")]
use super::Graph;
use super::{
    Built, Context, Evaluate, FactorError, FactorSpec, Io, Model, Noise, Shared, Signature,
    Variable,
};
use crate::robot::mobile::{self, BASE_DOF};
use crate::robot::pose2::{right_jacobian, Pose2};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Whether the problem's robot stands on a planar mobile base, so that its positions are
/// Pose2Vector variables.
pub fn on_mobile_robot(problem: &Context) -> bool {
    problem.robot.is_some_and(|r| r.planar_base())
}

fn need_mobile(problem: &Context, kind: &str) -> Result<(), String> {
    if on_mobile_robot(problem) {
        Ok(())
    } else {
        Err(format!(
            "{kind} needs a robot on a planar mobile base (docs/mobile.md)"
        ))
    }
}

/// GPMP2's GaussianProcessPriorPose2Vector between states `from_state` and `from_state + 1`
/// of a mobile robot: the constant-velocity prior in the group's local coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianProcessPriorPose2Vector {
    /// The interval's first state.
    pub from_state: usize,
    /// The acceleration PSD Qc, n × n (n = 3 + the arm's joints).
    pub qc: DMatrix<f64>,
}

impl FactorSpec for GaussianProcessPriorPose2Vector {
    fn signature(&self) -> Signature {
        Signature::on_interval("GaussianProcessPriorPose2Vector", self.from_state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        need_mobile(problem, "GaussianProcessPriorPose2Vector")?;
        problem.check_interval(self.from_state)?;
        check_covariance("Qc", &self.qc, problem.dof)
    }

    fn model(&self, problem: &Context, shared: &mut Shared) -> Result<Built, String> {
        let (dof, delta_t) = (problem.dof, problem.delta_t);
        let noise = super::gp_prior::process_noise(&self.qc, delta_t, shared)?;
        let model = Model::GaussianProcessPriorPose2Vector(LieGpPrior { dof, delta_t });
        Ok(Built::new(2 * dof, noise, model))
    }

    /// On a mobile graph the bridge's GP prior is GaussianProcessPriorPose2Vector.
    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, problem: &Context) -> Result<(), cxx::Exception> {
        graph
            .builder()
            .add_gp_prior_linear(self.from_state, problem.delta_t, self.qc.as_slice())
    }
}

/// r = (Log(p₁⁻¹p₂), q₂ − q₁) and, if asked, ∂r/∂δ₁ and ∂r/∂δ₂ (n × n each).
fn relative(
    x1: &[f64],
    x2: &[f64],
    jacobians: Option<(&mut DMatrix<f64>, &mut DMatrix<f64>)>,
) -> DVector<f64> {
    let n = x1.len();
    let (p1, p2) = (Pose2::from_slice(x1), Pose2::from_slice(x2));
    let b = p1.between(&p2);
    let log = b.logmap();
    let mut r = DVector::zeros(n);
    r.fixed_rows_mut::<3>(0).copy_from(&log);
    for j in BASE_DOF..n {
        r[j] = x2[j] - x1[j];
    }
    if let Some((d1, d2)) = jacobians {
        let jinv = crate::robot::pose2::right_jacobian_inverse(&log);
        d1.fill(0.0);
        d2.fill(0.0);
        d1.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(-(jinv * b.inverse().adjoint())));
        d2.fixed_view_mut::<3, 3>(0, 0).copy_from(&jinv);
        for j in BASE_DOF..n {
            d1[(j, j)] = -1.0;
            d2[(j, j)] = 1.0;
        }
    }
    r
}

/// The Rust model of a GaussianProcessPriorPose2Vector.
#[derive(Clone, Debug)]
pub struct LieGpPrior {
    dof: usize,
    delta_t: f64,
}

impl Evaluate for LieGpPrior {
    /// x = [x1, v1, x2, v2].
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians) = (io.x, io.error, io.jacobians);
        let n = self.dof;
        let [x1, v1, x2, v2] = [x[0], x[1], x[2], x[3]];
        let mut d1 = DMatrix::zeros(n, n);
        let mut d2 = DMatrix::zeros(n, n);
        let want = jacobians.is_some();
        let r = relative(x1, x2, want.then_some((&mut d1, &mut d2)));
        for j in 0..n {
            error[j] = r[j] - self.delta_t * v1[j];
            error[n + j] = v2[j] - v1[j];
        }
        if let Some(h) = jacobians {
            for m in h.iter_mut() {
                m.fill(0.0);
            }
            h[0].view_mut((0, 0), (n, n)).copy_from(&d1);
            h[2].view_mut((0, 0), (n, n)).copy_from(&d2);
            for j in 0..n {
                h[1][(j, j)] = -self.delta_t;
                h[1][(n + j, j)] = -1.0;
                h[3][(n + j, j)] = 1.0;
            }
        }
        Ok(())
    }
}

/// GTSAM's `PriorFactor<Pose2Vector>` (the position prior of a mobile robot): e = −Local(x, x*),
/// Jacobian I as GTSAM takes it.
#[derive(Clone, Debug)]
pub struct Pose2VectorPrior {
    /// x*, as (x, y, θ, q…).
    pub mean: DVector<f64>,
}

impl Pose2VectorPrior {
    /// The error at `x` into `error`; the Jacobian, if asked, is I.
    pub fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error) = (io.x[0], io.error);
        let m = self.mean.as_slice();
        let local = Pose2::from_slice(x).local(&Pose2::from_slice(m));
        for j in 0..BASE_DOF {
            error[j] = -local[j];
        }
        for j in BASE_DOF..x.len() {
            error[j] = x[j] - m[j];
        }
        if let Some(h) = io.jacobians {
            h[0].fill_with_identity();
        }
        Ok(())
    }
}

/// GPMP2's VehicleDynamicsFactorPose2Vector on state `state` of a mobile robot: the body's
/// sideways speed vy, isotropic σ (GPMP2's `dynamics_sigma`), so the base drives like a
/// differential-drive or car-like vehicle and does not slide sideways.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleDynamicsFactorPose2Vector {
    /// The support state.
    pub state: usize,
    /// σ of the constraint (GPMP2's examples: 0.001).
    pub cost_sigma: f64,
}

impl FactorSpec for VehicleDynamicsFactorPose2Vector {
    fn signature(&self) -> Signature {
        Signature::new(
            "VehicleDynamicsFactorPose2Vector",
            vec![
                Variable::position(self.state),
                Variable::velocity(self.state),
            ],
        )
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        need_mobile(problem, "VehicleDynamicsFactorPose2Vector")?;
        problem.check_state(self.state)?;
        check_sigma(self.cost_sigma)
    }

    fn model(&self, _: &Context, _: &mut Shared) -> Result<Built, String> {
        Ok(Built::new(
            1,
            Noise::isotropic(self.cost_sigma),
            Model::VehicleDynamicsFactorPose2Vector(VehicleDynamics),
        ))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        graph
            .builder()
            .add_vehicle_dynamics(self.state, self.cost_sigma)
    }
}

/// The Rust model of a VehicleDynamicsFactorPose2Vector.
#[derive(Clone, Debug)]
pub struct VehicleDynamics;

impl Evaluate for VehicleDynamics {
    /// x = [x, v].
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        io.error[0] = io.x[1][1];
        if let Some(h) = io.jacobians {
            h[0].fill(0.0);
            h[1].fill(0.0);
            h[1][(0, 1)] = 1.0;
        }
        Ok(())
    }

    fn has_constant_jacobians(&self) -> bool {
        true
    }
}

/// GP interpolation on SE(2) × ℝⁿ at τ inside an interval (GPMP2's
/// `GaussianProcessInterpolatorPose2Vector`'s pose).
#[derive(Clone, Debug, PartialEq)]
pub struct LieInterpolator {
    /// Λ₁₁, Λ₁₂, Ψ₁₁, Ψ₁₂ ([`crate::gp::interpolation_weights`]).
    pub weights: [f64; 4],
}

impl LieInterpolator {
    /// The interpolator at `tau` in an interval of `delta_t`.
    pub fn new(delta_t: f64, tau: f64) -> Self {
        Self {
            weights: crate::gp::interpolation_weights(delta_t, tau),
        }
    }

    /// x(τ) into `out` and, if asked, ∂δ(τ)/∂(δ₁, v₁, δ₂, v₂) into `jacobians` (n × n each).
    pub fn interpolate(
        &self,
        x: [&[f64]; 4],
        out: &mut [f64],
        jacobians: Option<&mut [DMatrix<f64>; 4]>,
    ) {
        let [_, l12, p11, p12] = self.weights;
        let [x1, v1, x2, v2] = x;
        let n = x1.len();
        let want = jacobians.is_some();
        let (mut d1, mut d2) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let r = relative(x1, x2, want.then_some((&mut d1, &mut d2)));
        let xi: DVector<f64> = DVector::from_fn(n, |j, _| l12 * v1[j] + p11 * r[j] + p12 * v2[j]);
        let xi_pose = Vector3::new(xi[0], xi[1], xi[2]);
        let e = Pose2::expmap(&xi_pose);
        let pose = Pose2::from_slice(x1).compose(&e);
        out[0] = pose.x;
        out[1] = pose.y;
        out[2] = pose.theta;
        for j in BASE_DOF..n {
            out[j] = x1[j] + xi[j];
        }
        if let Some(h) = jacobians {
            let jr: Matrix3<f64> = right_jacobian(&xi_pose);
            for m in h.iter_mut() {
                m.fill(0.0);
            }
            let ad = e.inverse().adjoint();
            let pose_block = |m: &DMatrix<f64>| m.fixed_view::<3, 3>(0, 0).into_owned();
            h[0].fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(ad + jr * pose_block(&d1) * p11));
            h[1].fixed_view_mut::<3, 3>(0, 0).copy_from(&(jr * l12));
            h[2].fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(jr * pose_block(&d2) * p11));
            h[3].fixed_view_mut::<3, 3>(0, 0).copy_from(&(jr * p12));
            for j in BASE_DOF..n {
                h[0][(j, j)] = 1.0 - p11;
                h[1][(j, j)] = l12;
                h[2][(j, j)] = p11;
                h[3][(j, j)] = p12;
            }
        }
    }
}

/// A factor written on (q, dq/dt) evaluated on a mobile robot's variables `x` (positions as
/// (x, y, θ, arm…), velocities as body twists), in `variables`' key order: `evaluate` is given
/// each velocity as its world rates w = M(θ) v, θ its state's heading, and the Jacobians it
/// returns (H_q = ∂e/∂q, H_w = ∂e/∂w) become ∂e/∂δ = H_q M(θ) + H_w D(θ, v) and
/// ∂e/∂v = H_w M(θ), where D = ∂(M(θ) v)/∂δ has only its θ column,
/// (−sin θ v₀ − cos θ v₁, cos θ v₀ − sin θ v₁, 0, …). A velocity's position must be among the
/// variables (the workspace factors' x v and x1 v1 x2 v2 are).
pub(super) fn adapt(
    variables: &[Variable],
    x: &[&[f64]],
    mut jacobians: Option<&mut [DMatrix<f64>]>,
    evaluate: impl FnOnce(&[&[f64]], Option<&mut [DMatrix<f64>]>) -> Result<(), FactorError>,
) -> Result<(), FactorError> {
    use super::StateVariable;
    let position_of = |k: usize| {
        let state = variables[k].state;
        variables
            .iter()
            .position(|v| v.kind == StateVariable::Position && v.state == state)
            .ok_or_else(|| {
                FactorError::Values(format!(
                    "the velocity of state {state} has no position among the factor's variables"
                ))
            })
    };
    let mut world: Vec<Vec<f64>> = x.iter().map(|v| v.to_vec()).collect();
    let mut heading = vec![0.0; variables.len()];
    for (k, var) in variables.iter().enumerate() {
        let p = match var.kind {
            StateVariable::Position => k,
            StateVariable::Velocity => position_of(k)?,
        };
        heading[k] = x[p][2];
        if var.kind == StateVariable::Velocity {
            mobile::body_to_world(heading[k], &mut world[k]);
        }
    }
    let slices: Vec<&[f64]> = world.iter().map(|v| v.as_slice()).collect();
    evaluate(&slices, jacobians.as_deref_mut())?;
    let Some(h) = jacobians else {
        return Ok(());
    };
    for (k, var) in variables.iter().enumerate() {
        if var.kind == StateVariable::Velocity {
            // The heading's effect through the world rates, on the position's θ column.
            let p = position_of(k)?;
            let (s, c) = heading[k].sin_cos();
            let v = x[k];
            let d = [-s * v[0] - c * v[1], c * v[0] - s * v[1]];
            for r in 0..h[k].nrows() {
                let add = h[k][(r, 0)] * d[0] + h[k][(r, 1)] * d[1];
                h[p][(r, 2)] += add;
            }
        }
    }
    for (k, m) in h.iter_mut().enumerate() {
        mobile::to_tangent_jacobian(heading[k], m);
    }
    Ok(())
}

/// ∂e/∂q made ∂e/∂δ at a mobile robot's configuration `q` ([`mobile::to_tangent_jacobian`]).
pub(super) fn to_tangent(q: &[f64], jacobian: &mut DMatrix<f64>) {
    mobile::to_tangent_jacobian(q[2], jacobian);
}
