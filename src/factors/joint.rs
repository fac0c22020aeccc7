//! Joint-space factors on one variable: the joint prior and GPMP2's limit hinges.
//!
//! - JointPrior: e = v − v*, ∂e/∂v = I.
//! - JointLimit / VelocityLimit: per joint, with the band [lo + thr, hi − thr],
//!   e = lo + thr − v below it (∂ = −1), v − hi + thr above it (∂ = +1), 0 inside (∂ = 0).
//!   A value exactly on the upper edge is inside; velocity limits are lo = −limit, hi = limit.

use super::checks::{check_sigma, check_vector};
#[cfg(feature = "gtsam")]
use super::Graph;
use super::{
    Context, Evaluate, FactorError, FactorSpec, Memo, Model, Noise, Scratch, Shared, StateVariable,
    Variable,
};
use nalgebra::{DMatrix, DVector};

/// Isotropic Gaussian prior on q_state or q̇_state: error = value − mean, noise σ·I (GTSAM's
/// PriorFactor, GPMP2's PriorFactorConf and PriorFactorVel). Its own Rust model.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPrior {
    pub state: usize,
    pub variable: StateVariable,
    pub mean: DVector<f64>,
    pub sigma: f64,
}

impl FactorSpec for JointPrior {
    fn kind(&self) -> &'static str {
        match self.variable {
            StateVariable::Position => "PriorFactorConf",
            StateVariable::Velocity => "PriorFactorVel",
        }
    }

    fn variables(&self) -> Vec<Variable> {
        vec![Variable {
            state: self.state,
            kind: self.variable,
        }]
    }

    fn dim(&self, problem: &Context) -> usize {
        problem.dof
    }

    fn noise(&self, _: &Context, _: &mut Shared) -> Result<Noise, String> {
        Ok(Noise::isotropic(self.sigma))
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        problem.check_state(self.state)?;
        if self.mean.len() != problem.dof {
            return Err(format!(
                "mean has {} values, the robot has {} dofs",
                self.mean.len(),
                problem.dof
            ));
        }
        if self.mean.iter().any(|v| !v.is_finite()) {
            return Err("mean has a non-finite value".into());
        }
        check_sigma(self.sigma)
    }

    fn model(&self, _: &Context) -> Result<Model, String> {
        Ok(Model::JointPrior(self.clone()))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        graph.builder().add_joint_prior(
            self.variable == StateVariable::Velocity,
            self.state,
            self.mean.as_slice(),
            self.sigma,
        )
    }
}

impl Evaluate for JointPrior {
    fn evaluate(
        &self,
        x: &[&[f64]],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        _: &mut Scratch,
        _: &mut Memo,
    ) -> Result<(), FactorError> {
        let v = x[0];
        for (j, (e, m)) in error.iter_mut().zip(self.mean.iter()).enumerate() {
            *e = v[j] - m;
        }
        if let Some(h) = jacobians {
            h[0].fill_with_identity();
        }
        Ok(())
    }

    fn has_constant_jacobians(&self) -> bool {
        true
    }
}

/// GPMP2's JointLimitFactorVector on q_state: per joint max(0, lower + threshold − q) or
/// max(0, q − upper + threshold), isotropic σ.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimit {
    pub state: usize,
    pub lower: DVector<f64>,
    pub upper: DVector<f64>,
    pub threshold: DVector<f64>,
    pub sigma: f64,
}

impl FactorSpec for JointLimit {
    fn kind(&self) -> &'static str {
        "JointLimitFactorVector"
    }

    fn variables(&self) -> Vec<Variable> {
        vec![Variable::position(self.state)]
    }

    fn dim(&self, problem: &Context) -> usize {
        problem.dof
    }

    fn noise(&self, _: &Context, _: &mut Shared) -> Result<Noise, String> {
        Ok(Noise::isotropic(self.sigma))
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        problem.check_state(self.state)?;
        for (name, v) in [
            ("lower", &self.lower),
            ("upper", &self.upper),
            ("threshold", &self.threshold),
        ] {
            check_vector(name, v, problem.dof)?;
        }
        if let Some(j) = (0..problem.dof).find(|&j| self.lower[j] > self.upper[j]) {
            return Err(format!(
                "joint {j}: lower {} > upper {}",
                self.lower[j], self.upper[j]
            ));
        }
        check_sigma(self.sigma)
    }

    fn model(&self, _: &Context) -> Result<Model, String> {
        Ok(Model::JointLimit(Hinge {
            lower: self.lower.clone(),
            upper: self.upper.clone(),
            threshold: self.threshold.clone(),
        }))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        graph.builder().add_joint_limit(
            self.state,
            self.lower.as_slice(),
            self.upper.as_slice(),
            self.threshold.as_slice(),
            self.sigma,
        )
    }
}

/// GPMP2's VelocityLimitFactorVector on q̇_state: the same hinge with limits ±limit.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityLimit {
    pub state: usize,
    pub limit: DVector<f64>,
    pub threshold: DVector<f64>,
    pub sigma: f64,
}

impl FactorSpec for VelocityLimit {
    fn kind(&self) -> &'static str {
        "VelocityLimitFactorVector"
    }

    fn variables(&self) -> Vec<Variable> {
        vec![Variable::velocity(self.state)]
    }

    fn dim(&self, problem: &Context) -> usize {
        problem.dof
    }

    fn noise(&self, _: &Context, _: &mut Shared) -> Result<Noise, String> {
        Ok(Noise::isotropic(self.sigma))
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        problem.check_state(self.state)?;
        check_vector("limit", &self.limit, problem.dof)?;
        check_vector("threshold", &self.threshold, problem.dof)?;
        if self.limit.iter().any(|v| *v <= 0.0) {
            return Err("every velocity limit must be > 0".into());
        }
        check_sigma(self.sigma)
    }

    fn model(&self, _: &Context) -> Result<Model, String> {
        Ok(Model::VelocityLimit(Hinge {
            lower: -&self.limit,
            upper: self.limit.clone(),
            threshold: self.threshold.clone(),
        }))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        graph.builder().add_velocity_limit(
            self.state,
            self.limit.as_slice(),
            self.threshold.as_slice(),
            self.sigma,
        )
    }
}

/// The Rust model of a JointLimit (on q) or a VelocityLimit (on q̇): the limit hinge.
#[derive(Clone, Debug)]
pub struct Hinge {
    lower: DVector<f64>,
    upper: DVector<f64>,
    threshold: DVector<f64>,
}

impl Evaluate for Hinge {
    fn evaluate(
        &self,
        x: &[&[f64]],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        _: &mut Scratch,
        _: &mut Memo,
    ) -> Result<(), FactorError> {
        let v = x[0];
        let mut h = jacobians;
        if let Some(h) = h.as_deref_mut() {
            h[0].as_mut_slice().fill(0.0);
        }
        for j in 0..self.lower.len() {
            let (low, high) = (
                self.lower[j] + self.threshold[j],
                self.upper[j] - self.threshold[j],
            );
            let (e, slope) = if v[j] < low {
                (low - v[j], -1.0)
            } else if v[j] <= high {
                (0.0, 0.0)
            } else {
                (v[j] - self.upper[j] + self.threshold[j], 1.0)
            };
            error[j] = e;
            if let Some(h) = h.as_deref_mut() {
                h[0][(j, j)] = slope;
            }
        }
        Ok(())
    }
}
