//! Joint-space factors on one variable: the joint prior and GPMP2's limit hinges.
//!
//! - JointPrior: e = v − v*, ∂e/∂v = I.
//! - JointLimitFactorVector / VelocityLimitFactorVector: per joint, with the band
//!   [lo + thr, hi − thr], e = lo + thr − v below it (∂ = −1), v − hi + thr above it
//!   (∂ = +1), 0 inside (∂ = 0). A value exactly on the upper edge is inside; velocity limits
//!   are lo = −limit, hi = limit.

use super::checks::{check_sigma, check_vector};
use super::mobile::{on_mobile_robot, Pose2VectorPrior};
#[cfg(feature = "gtsam")]
use super::Graph;
use super::{
    Built, Context, Evaluate, FactorError, FactorSpec, Io, Model, Noise, Shared, Signature,
    StateVariable, Variable,
};
use nalgebra::DVector;

/// Isotropic Gaussian prior on q_state or q̇_state: error = value − mean, noise σ·I (GTSAM's
/// PriorFactor, GPMP2's PriorFactorConf and PriorFactorVel). Its own Rust model.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPrior {
    /// The support state.
    pub state: usize,
    /// q (key x) or q̇ (key v).
    pub variable: StateVariable,
    /// The prior\'s mean, n values.
    pub mean: DVector<f64>,
    /// σ of the isotropic noise.
    pub sigma: f64,
}

impl FactorSpec for JointPrior {
    fn signature(&self) -> Signature {
        let kind = match self.variable {
            StateVariable::Position => "PriorFactorConf",
            StateVariable::Velocity => "PriorFactorVel",
        };
        let variable = Variable {
            state: self.state,
            kind: self.variable,
        };
        Signature::new(kind, vec![variable])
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

    /// The prior is its own model; a mobile robot's position prior is on its Pose2Vector.
    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let noise = Noise::isotropic(self.sigma);
        let model = if self.variable == StateVariable::Position && on_mobile_robot(problem) {
            PriorModel::Pose2Vector(Pose2VectorPrior {
                mean: self.mean.clone(),
            })
        } else {
            PriorModel::Vector(self.clone())
        };
        Ok(Built::new(problem.dof, noise, Model::JointPrior(model)))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let velocity = self.variable == StateVariable::Velocity;
        let mean = self.mean.as_slice();
        graph
            .builder()
            .add_joint_prior(velocity, self.state, mean, self.sigma)
    }
}

/// The Rust model of a JointPrior: on a vector, or on a mobile robot's Pose2Vector position.
#[derive(Clone, Debug)]
pub enum PriorModel {
    /// e = v − v*.
    Vector(JointPrior),
    /// GTSAM's `PriorFactor<Pose2Vector>` ([`super::mobile`]).
    Pose2Vector(Pose2VectorPrior),
}

impl Evaluate for PriorModel {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        match self {
            PriorModel::Vector(p) => p.evaluate(io),
            PriorModel::Pose2Vector(p) => p.evaluate(io),
        }
    }

    /// GTSAM takes the Pose2Vector prior's Jacobian as I too.
    fn has_constant_jacobians(&self) -> bool {
        true
    }
}

impl JointPrior {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians) = (io.x, io.error, io.jacobians);
        let v = x[0];
        for (j, (e, m)) in error.iter_mut().zip(self.mean.iter()).enumerate() {
            *e = v[j] - m;
        }
        if let Some(h) = jacobians {
            h[0].fill_with_identity();
        }
        Ok(())
    }
}

/// GPMP2's JointLimitFactorVector on q_state: per joint max(0, lower + threshold − q) or
/// max(0, q − upper + threshold), isotropic σ.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimitFactorVector {
    /// The support state whose q is limited.
    pub state: usize,
    /// The joints\' lower limits, n values.
    pub lower: DVector<f64>,
    /// The joints\' upper limits, n values.
    pub upper: DVector<f64>,
    /// How far inside each limit the hinge starts, n values.
    pub threshold: DVector<f64>,
    /// σ of the isotropic noise.
    pub sigma: f64,
}

impl FactorSpec for JointLimitFactorVector {
    fn signature(&self) -> Signature {
        Signature::on_position("JointLimitFactorVector", self.state)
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

    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let hinge = Hinge {
            lower: self.lower.clone(),
            upper: self.upper.clone(),
            threshold: self.threshold.clone(),
        };
        let noise = Noise::isotropic(self.sigma);
        Ok(Built::new(
            problem.dof,
            noise,
            Model::JointLimitFactorVector(hinge),
        ))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let (lower, upper) = (self.lower.as_slice(), self.upper.as_slice());
        let threshold = self.threshold.as_slice();
        graph
            .builder()
            .add_joint_limit(self.state, lower, upper, threshold, self.sigma)
    }
}

/// GPMP2's VelocityLimitFactorVector on q̇_state: the same hinge with limits ±limit.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityLimitFactorVector {
    /// The support state whose q̇ is limited.
    pub state: usize,
    /// The joints\' speed limits (> 0), n values.
    pub limit: DVector<f64>,
    /// How far inside each limit the hinge starts, n values.
    pub threshold: DVector<f64>,
    /// σ of the isotropic noise.
    pub sigma: f64,
}

impl FactorSpec for VelocityLimitFactorVector {
    fn signature(&self) -> Signature {
        Signature::on_velocity("VelocityLimitFactorVector", self.state)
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

    /// The joint limits' hinge with limits ±limit.
    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let hinge = Hinge {
            lower: -&self.limit,
            upper: self.limit.clone(),
            threshold: self.threshold.clone(),
        };
        let noise = Noise::isotropic(self.sigma);
        Ok(Built::new(
            problem.dof,
            noise,
            Model::VelocityLimitFactorVector(hinge),
        ))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let (limit, threshold) = (self.limit.as_slice(), self.threshold.as_slice());
        graph
            .builder()
            .add_velocity_limit(self.state, limit, threshold, self.sigma)
    }
}

/// The Rust model of a JointLimitFactorVector (on q) or a VelocityLimitFactorVector (on q̇):
/// the limit hinge.
#[derive(Clone, Debug)]
pub struct Hinge {
    lower: DVector<f64>,
    upper: DVector<f64>,
    threshold: DVector<f64>,
}

impl Evaluate for Hinge {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians) = (io.x, io.error, io.jacobians);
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
