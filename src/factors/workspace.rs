//! Factors on the robot's end-effector workspace state C(θ) = [p(q); J_p(q) q̇] (2k values) and
//! position p(q) (k values); C and its Jacobians ∂C/∂q, ∂C/∂q̇ come from
//! [`crate::robot::RobotModel::workspace_state_into`].
//!
//! - LearnedWorkspacePrior (CLAMP, paper eq. 16): e = Φ C(θ1) + u − C(θ2), covariance Q;
//!   ∂e/∂q1 = Φ ∂C/∂q(θ1), ∂e/∂q̇1 = Φ ∂C/∂q̇(θ1), ∂e/∂q2 = −∂C/∂q(θ2), ∂e/∂q̇2 = −∂C/∂q̇(θ2).
//! - WorkspaceStatePrior: e = C(θ) − μ₀, covariance Q₀; ∂e/∂q = ∂C/∂q, ∂e/∂q̇ = ∂C/∂q̇.
//! - GaussianPriorWorkspacePosition (GPMP2): e = p(q) − p*, isotropic σ; ∂e/∂q = J_p(q).

use super::checks::{check_covariance, check_sigma, check_square, check_vector};
#[cfg(feature = "gtsam")]
use super::Graph;
use super::{
    gaussian, kinematics_buffer, multiply_into, negate_into, workspace_buffers, Built, Context,
    Evaluate, FactorError, FactorSpec, Io, Model, Noise, OnRobot, Scratch, Shared, Signature,
    Variable,
};
use nalgebra::{DMatrix, DVector};

/// CLAMP's learned skill prior on interval `from_state` → `from_state + 1` (paper eq. 16):
/// error = Φ C(θ1) + u − C(θ2), covariance Q, with C(θ) = [p(q); J_p(q) q̇] the robot's
/// end-effector workspace state (2k values).
#[derive(Clone, Debug, PartialEq)]
pub struct LearnedWorkspacePrior {
    /// The interval\'s first state.
    pub from_state: usize,
    /// The learned transition Φ, 2k × 2k.
    pub phi: DMatrix<f64>,
    /// The learned offset u, 2k values.
    pub u: DVector<f64>,
    /// The learned covariance Q, 2k × 2k.
    pub q: DMatrix<f64>,
}

impl FactorSpec for LearnedWorkspacePrior {
    fn signature(&self) -> Signature {
        Signature::on_interval("LearnedWorkspacePrior", self.from_state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        let d = problem.workspace_state_dim()?;
        problem.check_interval(self.from_state)?;
        check_square("Phi", &self.phi, d)?;
        check_vector("u", &self.u, d)?;
        check_covariance("Q", &self.q, d)
    }

    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let model = Model::LearnedWorkspacePrior(OnRobot::new(problem, self)?);
        Ok(Built::new(self.u.len(), gaussian(&self.q)?, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let (phi, u, q) = (self.phi.as_slice(), self.u.as_slice(), self.q.as_slice());
        graph
            .builder()
            .add_learned_workspace_prior(self.from_state, phi, u, q)
    }
}

impl Evaluate for OnRobot<LearnedWorkspacePrior> {
    /// x = [q1, q̇1, q2, q̇2].
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians, scratch) = (io.x, io.error, io.jacobians, io.scratch);
        let (kin, [c1, c2]) = workspace_buffers(scratch)?;
        if jacobians.is_some() {
            self.robot.workspace_state_into(x[0], x[1], kin, c1)?;
            self.robot.workspace_state_into(x[2], x[3], kin, c2)?;
        } else {
            // Without the Jacobians C(θ)'s derivatives are not needed: most of its cost.
            self.robot
                .workspace_state_value_into(x[0], x[1], kin, &mut c1.state)?;
            self.robot
                .workspace_state_value_into(x[2], x[3], kin, &mut c2.state)?;
        }
        let e = error.as_mut_slice();
        let phi = &self.spec.phi;
        multiply_into(e, phi, c1.state.as_slice(), false);
        for ((e, u), c) in e.iter_mut().zip(self.spec.u.iter()).zip(c2.state.iter()) {
            *e = *e + u - c;
        }
        if let Some(h) = jacobians {
            multiply_into(h[0].as_mut_slice(), phi, c1.d_q.as_slice(), false);
            multiply_into(h[1].as_mut_slice(), phi, c1.d_qd.as_slice(), false);
            negate_into(h[2].as_mut_slice(), c2.d_q.as_slice());
            negate_into(h[3].as_mut_slice(), c2.d_qd.as_slice());
        }
        Ok(())
    }
}

/// CLAMP's prior on one state's workspace state: error = C(θ) − mean, covariance `covariance`.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceStatePrior {
    /// The support state.
    pub state: usize,
    /// The mean workspace state, 2k values.
    pub mean: DVector<f64>,
    /// Its covariance, 2k × 2k.
    pub covariance: DMatrix<f64>,
}

impl FactorSpec for WorkspaceStatePrior {
    /// On x and v of one state.
    fn signature(&self) -> Signature {
        let (x, v) = (
            Variable::position(self.state),
            Variable::velocity(self.state),
        );
        Signature::new("WorkspaceStatePrior", vec![x, v])
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        let d = problem.workspace_state_dim()?;
        problem.check_state(self.state)?;
        check_vector("mean", &self.mean, d)?;
        check_covariance("covariance", &self.covariance, d)
    }

    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let noise = gaussian(&self.covariance)?;
        let model = Model::WorkspaceStatePrior(OnRobot::new(problem, self)?);
        Ok(Built::new(self.mean.len(), noise, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let covariance = self.covariance.as_slice();
        graph
            .builder()
            .add_workspace_state_prior(self.state, self.mean.as_slice(), covariance)
    }
}

impl Evaluate for OnRobot<WorkspaceStatePrior> {
    /// x = [q, q̇].
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians) = (io.x, io.error, io.jacobians);
        let (kin, [c, _]) = workspace_buffers(io.scratch)?;
        if jacobians.is_some() {
            self.robot.workspace_state_into(x[0], x[1], kin, c)?;
        } else {
            self.robot
                .workspace_state_value_into(x[0], x[1], kin, &mut c.state)?;
        }
        for ((e, c), m) in error
            .iter_mut()
            .zip(c.state.iter())
            .zip(self.spec.mean.iter())
        {
            *e = c - m;
        }
        if let Some(h) = jacobians {
            h[0].as_mut_slice().copy_from_slice(c.d_q.as_slice());
            h[1].as_mut_slice().copy_from_slice(c.d_qd.as_slice());
        }
        Ok(())
    }
}

/// GPMP2's GaussianPriorWorkspacePosition on the end effector: error = p(q) − target (k values),
/// isotropic σ.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianPriorWorkspacePosition {
    /// The support state.
    pub state: usize,
    /// The end effector\'s target position, k values.
    pub target: DVector<f64>,
    /// σ of the isotropic noise.
    pub sigma: f64,
}

impl FactorSpec for GaussianPriorWorkspacePosition {
    fn signature(&self) -> Signature {
        let x = Variable::position(self.state);
        Signature::new("GaussianPriorWorkspacePosition", vec![x])
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        let k = problem.workspace_state_dim()? / 2;
        problem.check_state(self.state)?;
        check_vector("target", &self.target, k)?;
        check_sigma(self.sigma)
    }

    /// k errors, one per coordinate of the end effector's position.
    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let model = Model::GaussianPriorWorkspacePosition(OnRobot::new(problem, self)?);
        let noise = Noise::isotropic(self.sigma);
        Ok(Built::new(self.target.len(), noise, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        graph
            .builder()
            .add_workspace_position_prior(self.state, self.target.as_slice(), self.sigma)
    }
}

/// The most Newton steps a GaussianPriorWorkspacePosition's restore takes
/// ([`crate::factors::FactorModel::restore`]).
pub const RESTORE_STEPS: usize = 8;

impl Evaluate for OnRobot<GaussianPriorWorkspacePosition> {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let kin = kinematics_buffer(io.scratch)?;
        let (x, error) = (io.x, io.error);
        let jacobian = io.jacobians.map(|h| &mut h[0]);
        self.robot
            .end_effector_position_into(x[0], kin, error, jacobian)?;
        *error -= &self.spec.target;
        Ok(())
    }

    /// Moves `q` to where the error p(q) − p* is `wanted` (k values), by Newton steps of least
    /// norm, Δq = Jᵀ(J Jᵀ)⁻¹ (p* + wanted − p(q)), until the miss stops shrinking or falls
    /// below 1e-13 m (at most [`RESTORE_STEPS`] steps); a singular J J ᵀ stops it where it is.
    fn restore(
        &self,
        q: &mut [f64],
        wanted: &[f64],
        scratch: &mut Scratch,
    ) -> Result<bool, FactorError> {
        let kin = kinematics_buffer(scratch)?;
        let target = &self.spec.target;
        let k = target.len();
        let mut p = DVector::zeros(k);
        let mut jac = DMatrix::zeros(k, q.len());
        let mut last = f64::INFINITY;
        for _ in 0..RESTORE_STEPS {
            self.robot
                .end_effector_position_into(q, kin, &mut p, Some(&mut jac))?;
            let miss = DVector::from_fn(k, |i, _| target[i] + wanted[i] - p[i]);
            let norm = miss.norm();
            if !(norm < last) || norm < 1e-13 {
                return Ok(true);
            }
            last = norm;
            let Some(chol) = (&jac * jac.transpose()).cholesky() else {
                return Ok(true);
            };
            let step = jac.transpose() * chol.solve(&miss);
            for (v, d) in q.iter_mut().zip(step.iter()) {
                *v += d;
            }
        }
        Ok(true)
    }
}
