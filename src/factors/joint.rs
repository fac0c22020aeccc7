//! Joint-space factors on one variable: the joint prior and GPMP2's limit hinges.
//!
//! - JointPrior: e = v − v*, ∂e/∂v = I.
//! - JointLimit / VelocityLimit: per joint, with the band [lo + thr, hi − thr],
//!   e = lo + thr − v below it (∂ = −1), v − hi + thr above it (∂ = +1), 0 inside (∂ = 0).
//!   A value exactly on the upper edge is inside; velocity limits are lo = −limit, hi = limit.

use crate::problem::{JointLimit, VelocityLimit};
use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct JointPrior {
    mean: DVector<f64>,
}

impl JointPrior {
    pub fn new(spec: &crate::problem::JointPrior) -> Self {
        Self {
            mean: spec.mean.clone(),
        }
    }

    pub fn dof(&self) -> usize {
        self.mean.len()
    }

    pub fn evaluate(
        &self,
        v: &[f64],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
    ) {
        for (j, (e, m)) in error.iter_mut().zip(self.mean.iter()).enumerate() {
            *e = v[j] - m;
        }
        if let Some(h) = jacobians {
            h[0].fill_with_identity();
        }
    }
}

/// The limit hinge on q (JointLimit) or q̇ (VelocityLimit).
#[derive(Clone, Debug)]
pub struct Hinge {
    lower: DVector<f64>,
    upper: DVector<f64>,
    threshold: DVector<f64>,
}

impl Hinge {
    pub fn joint_limit(spec: &JointLimit) -> Self {
        Self {
            lower: spec.lower.clone(),
            upper: spec.upper.clone(),
            threshold: spec.threshold.clone(),
        }
    }

    pub fn velocity_limit(spec: &VelocityLimit) -> Self {
        Self {
            lower: -&spec.limit,
            upper: spec.limit.clone(),
            threshold: spec.threshold.clone(),
        }
    }

    pub fn dof(&self) -> usize {
        self.lower.len()
    }

    pub fn evaluate(
        &self,
        v: &[f64],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
    ) {
        let mut h = jacobians;
        if let Some(h) = h.as_deref_mut() {
            h[0].as_mut_slice().fill(0.0);
        }
        for j in 0..self.dof() {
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
    }
}
