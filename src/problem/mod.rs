//! A trajectory-optimisation problem as plain data: N + 1 support states Δt apart and the factors
//! that score them. Both solvers take the same `Problem`; nothing here knows how it is solved.
//!
//! The factor specs carry GPMP2's names; each is documented with its error so that the Rust and
//! C++ sides (`include/clamp/`) can be read side by side.

pub mod init;
pub mod planning;

use nalgebra::{DMatrix, DVector};

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ProblemError {
    #[error("problem: {field} = {value}: {reason}")]
    InvalidSetting {
        field: &'static str,
        value: String,
        reason: String,
    },
    #[error("problem: factor {index} ({kind}): {reason}")]
    InvalidFactor {
        index: usize,
        kind: &'static str,
        reason: String,
    },
}

/// Which half of a support state a factor touches: q (GTSAM key 'x') or q̇ (key 'v').
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateVariable {
    Position,
    Velocity,
}

/// Isotropic Gaussian prior on q_state or q̇_state: error = value − mean, noise σ·I.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPrior {
    pub state: usize,
    pub variable: StateVariable,
    pub mean: DVector<f64>,
    pub sigma: f64,
}

/// GPMP2's constant-velocity GP prior between states `from_state` and `from_state + 1`:
/// error = Φ(Δt)[q1; q̇1] − [q2; q̇2], covariance Q(Δt) built from the acceleration PSD `qc`.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianProcessPriorLinear {
    pub from_state: usize,
    pub qc: DMatrix<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Factor {
    JointPrior(JointPrior),
    GaussianProcessPriorLinear(GaussianProcessPriorLinear),
}

impl Factor {
    /// The name reports group errors by; a factor's C++ class name where it has one.
    pub fn kind(&self) -> &'static str {
        match self {
            Factor::JointPrior(p) => match p.variable {
                StateVariable::Position => "PriorFactorConf",
                StateVariable::Velocity => "PriorFactorVel",
            },
            Factor::GaussianProcessPriorLinear(_) => "GaussianProcessPriorLinear",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    dof: usize,
    num_intervals: usize,
    delta_t: f64,
    factors: Vec<Factor>,
}

impl Problem {
    /// An empty problem over `num_intervals` + 1 support states of a `dof`-dimensional robot.
    pub fn new(dof: usize, num_intervals: usize, delta_t: f64) -> Result<Self, ProblemError> {
        if dof == 0 {
            return Err(invalid("dof", dof, "must be at least 1"));
        }
        if num_intervals == 0 {
            return Err(invalid(
                "num_intervals",
                num_intervals,
                "must be at least 1",
            ));
        }
        if !(delta_t > 0.0 && delta_t.is_finite()) {
            return Err(invalid("delta_t", delta_t, "must be finite and > 0"));
        }
        Ok(Self {
            dof,
            num_intervals,
            delta_t,
            factors: Vec::new(),
        })
    }

    pub fn dof(&self) -> usize {
        self.dof
    }
    pub fn num_intervals(&self) -> usize {
        self.num_intervals
    }
    /// N + 1.
    pub fn num_states(&self) -> usize {
        self.num_intervals + 1
    }
    pub fn delta_t(&self) -> f64 {
        self.delta_t
    }
    pub fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// Adds a factor after checking it against the problem's dimensions.
    pub fn add(&mut self, factor: Factor) -> Result<(), ProblemError> {
        let index = self.factors.len();
        let kind = factor.kind();
        let bad = |reason: String| ProblemError::InvalidFactor {
            index,
            kind,
            reason,
        };
        match &factor {
            Factor::JointPrior(p) => {
                if p.state >= self.num_states() {
                    return Err(bad(format!(
                        "state {} out of range 0..={}",
                        p.state, self.num_intervals
                    )));
                }
                if p.mean.len() != self.dof {
                    return Err(bad(format!(
                        "mean has {} values, the robot has {} dofs",
                        p.mean.len(),
                        self.dof
                    )));
                }
                if p.mean.iter().any(|v| !v.is_finite()) {
                    return Err(bad("mean has a non-finite value".into()));
                }
                if !(p.sigma > 0.0 && p.sigma.is_finite()) {
                    return Err(bad(format!(
                        "sigma must be finite and > 0, got {}",
                        p.sigma
                    )));
                }
            }
            Factor::GaussianProcessPriorLinear(g) => {
                if g.from_state >= self.num_intervals {
                    return Err(bad(format!(
                        "interval {} out of range 0..{}",
                        g.from_state, self.num_intervals
                    )));
                }
                if g.qc.nrows() != self.dof || g.qc.ncols() != self.dof {
                    return Err(bad(format!(
                        "Qc is {}x{}, expected {}x{}",
                        g.qc.nrows(),
                        g.qc.ncols(),
                        self.dof,
                        self.dof
                    )));
                }
                if !crate::gp::is_symmetric_positive_definite(&g.qc) {
                    return Err(bad(
                        "Qc must be finite, symmetric and positive definite".into()
                    ));
                }
            }
        }
        self.factors.push(factor);
        Ok(())
    }
}

fn invalid(field: &'static str, value: impl std::fmt::Display, reason: &str) -> ProblemError {
    ProblemError::InvalidSetting {
        field,
        value: value.to_string(),
        reason: reason.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_that_do_not_fit_the_problem_are_rejected_with_their_index() {
        let mut p = Problem::new(2, 3, 0.1).unwrap();
        let prior = |state, mean: Vec<f64>, sigma| {
            Factor::JointPrior(JointPrior {
                state,
                variable: StateVariable::Position,
                mean: DVector::from_vec(mean),
                sigma,
            })
        };
        p.add(prior(0, vec![0.0, 0.0], 1e-4)).unwrap();
        let err = p.add(prior(4, vec![0.0, 0.0], 1e-4)).unwrap_err();
        assert!(
            err.to_string()
                .contains("factor 1 (PriorFactorConf): state 4 out of range"),
            "{err}"
        );
        assert!(p.add(prior(1, vec![0.0], 1e-4)).is_err());
        assert!(p.add(prior(1, vec![0.0, f64::INFINITY], 1e-4)).is_err());
        assert!(p.add(prior(1, vec![0.0, 0.0], 0.0)).is_err());
        let gp = |from_state, qc| {
            Factor::GaussianProcessPriorLinear(GaussianProcessPriorLinear { from_state, qc })
        };
        p.add(gp(2, DMatrix::identity(2, 2))).unwrap();
        assert!(p.add(gp(3, DMatrix::identity(2, 2))).is_err());
        assert!(p.add(gp(0, DMatrix::identity(3, 3))).is_err());
        assert!(p.add(gp(0, -DMatrix::<f64>::identity(2, 2))).is_err());
        assert_eq!(p.factors().len(), 2);
    }

    #[test]
    fn impossible_sizes_are_rejected() {
        assert!(Problem::new(0, 3, 0.1).is_err());
        assert!(Problem::new(2, 0, 0.1).is_err());
        assert!(Problem::new(2, 3, f64::NAN).is_err());
        assert!(Problem::new(2, 3, -1.0).is_err());
    }
}
