//! Factors on the robot's end-effector workspace state C(θ) = [p(q); J_p(q) q̇] (2k values) and
//! position p(q) (k values); C and its Jacobians ∂C/∂q, ∂C/∂q̇ come from
//! [`crate::robot::RobotModel::workspace_state_into`].
//!
//! - LearnedWorkspacePrior (CLAMP, paper eq. 16): e = Φ C(θ1) + u − C(θ2), covariance Q;
//!   ∂e/∂q1 = Φ ∂C/∂q(θ1), ∂e/∂q̇1 = Φ ∂C/∂q̇(θ1), ∂e/∂q2 = −∂C/∂q(θ2), ∂e/∂q̇2 = −∂C/∂q̇(θ2).
//! - WorkspaceStatePrior: e = C(θ) − μ₀, covariance Q₀; ∂e/∂q = ∂C/∂q, ∂e/∂q̇ = ∂C/∂q̇.
//! - WorkspacePositionPrior (GPMP2): e = p(q) − p*, isotropic σ; ∂e/∂q = J_p(q).

use super::{
    kinematics_buffer, multiply_into, negate_into, workspace_buffers, FactorError, Robot, Scratch,
};
use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct LearnedWorkspacePrior {
    robot: Robot,
    phi: DMatrix<f64>,
    u: DVector<f64>,
}

impl LearnedWorkspacePrior {
    pub fn new(robot: Robot, spec: &crate::problem::LearnedWorkspacePrior) -> Self {
        Self {
            robot,
            phi: spec.phi.clone(),
            u: spec.u.clone(),
        }
    }

    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// x = [q1, q̇1, q2, q̇2].
    pub fn evaluate(
        &self,
        x: [&[f64]; 4],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
    ) -> Result<(), FactorError> {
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
        multiply_into(e, &self.phi, c1.state.as_slice(), false);
        for ((e, u), c) in e.iter_mut().zip(self.u.iter()).zip(c2.state.iter()) {
            *e = *e + u - c;
        }
        if let Some(h) = jacobians {
            multiply_into(h[0].as_mut_slice(), &self.phi, c1.d_q.as_slice(), false);
            multiply_into(h[1].as_mut_slice(), &self.phi, c1.d_qd.as_slice(), false);
            negate_into(h[2].as_mut_slice(), c2.d_q.as_slice());
            negate_into(h[3].as_mut_slice(), c2.d_qd.as_slice());
        }
        Ok(())
    }
}

#[derive(Clone, Debug)]
pub struct WorkspaceStatePrior {
    robot: Robot,
    mean: DVector<f64>,
}

impl WorkspaceStatePrior {
    pub fn new(robot: Robot, spec: &crate::problem::WorkspaceStatePrior) -> Self {
        Self {
            robot,
            mean: spec.mean.clone(),
        }
    }

    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// x = [q, q̇].
    pub fn evaluate(
        &self,
        x: [&[f64]; 2],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
    ) -> Result<(), FactorError> {
        let (kin, [c, _]) = workspace_buffers(scratch)?;
        if jacobians.is_some() {
            self.robot.workspace_state_into(x[0], x[1], kin, c)?;
        } else {
            self.robot
                .workspace_state_value_into(x[0], x[1], kin, &mut c.state)?;
        }
        for ((e, c), m) in error.iter_mut().zip(c.state.iter()).zip(self.mean.iter()) {
            *e = c - m;
        }
        if let Some(h) = jacobians {
            h[0].as_mut_slice().copy_from_slice(c.d_q.as_slice());
            h[1].as_mut_slice().copy_from_slice(c.d_qd.as_slice());
        }
        Ok(())
    }
}

/// The most Newton steps [`WorkspacePositionPrior::restore`] takes.
pub const RESTORE_STEPS: usize = 8;

#[derive(Clone, Debug)]
pub struct WorkspacePositionPrior {
    robot: Robot,
    target: DVector<f64>,
}

impl WorkspacePositionPrior {
    pub fn new(robot: Robot, spec: &crate::problem::WorkspacePositionPrior) -> Self {
        Self {
            robot,
            target: spec.target.clone(),
        }
    }

    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// Moves `q` to where the error p(q) − p* is `wanted` (k values), by Newton steps of least
    /// norm, Δq = Jᵀ(J Jᵀ)⁻¹ (p* + wanted − p(q)), until the miss stops shrinking or falls
    /// below 1e-13 m (at most [`RESTORE_STEPS`] steps); a singular J J ᵀ stops it where it is.
    pub fn restore(
        &self,
        q: &mut [f64],
        wanted: &[f64],
        scratch: &mut Scratch,
    ) -> Result<(), FactorError> {
        let kin = kinematics_buffer(scratch)?;
        let k = self.target.len();
        let mut p = DVector::zeros(k);
        let mut jac = DMatrix::zeros(k, q.len());
        let mut last = f64::INFINITY;
        for _ in 0..RESTORE_STEPS {
            self.robot
                .end_effector_position_into(q, kin, &mut p, Some(&mut jac))?;
            let miss = DVector::from_fn(k, |i, _| self.target[i] + wanted[i] - p[i]);
            let norm = miss.norm();
            if !(norm < last) || norm < 1e-13 {
                return Ok(());
            }
            last = norm;
            let Some(chol) = (&jac * jac.transpose()).cholesky() else {
                return Ok(());
            };
            let step = jac.transpose() * chol.solve(&miss);
            for (v, d) in q.iter_mut().zip(step.iter()) {
                *v += d;
            }
        }
        Ok(())
    }

    pub fn evaluate(
        &self,
        q: &[f64],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
    ) -> Result<(), FactorError> {
        let kin = kinematics_buffer(scratch)?;
        let jacobian = jacobians.map(|h| &mut h[0]);
        self.robot
            .end_effector_position_into(q, kin, error, jacobian)?;
        *error -= &self.target;
        Ok(())
    }
}
