//! GPMP2's constant-velocity GP prior between consecutive support states.
//!
//! e = Φ(Δt)[q1; q̇1] − [q2; q̇2] = [q1 + Δt q̇1 − q2; q̇1 − q̇2], covariance Q(Δt) (`crate::gp`).
//! The error is linear, so its Jacobians are constant:
//! ∂e/∂q1 = [I; 0], ∂e/∂q̇1 = [Δt I; I], ∂e/∂q2 = [−I; 0], ∂e/∂q̇2 = [0; −I].

use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct GpPrior {
    dof: usize,
    delta_t: f64,
}

impl GpPrior {
    pub fn new(dof: usize, delta_t: f64) -> Self {
        Self { dof, delta_t }
    }

    pub fn dof(&self) -> usize {
        self.dof
    }

    /// x = [q1, q̇1, q2, q̇2].
    pub fn evaluate(
        &self,
        x: [&[f64]; 4],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
    ) {
        let n = self.dof;
        let [q1, qd1, q2, qd2] = x;
        for j in 0..n {
            error[j] = q1[j] + self.delta_t * qd1[j] - q2[j];
            error[n + j] = qd1[j] - qd2[j];
        }
        if let Some(h) = jacobians {
            for m in h.iter_mut() {
                m.as_mut_slice().fill(0.0);
            }
            for j in 0..n {
                h[0][(j, j)] = 1.0;
                h[1][(j, j)] = self.delta_t;
                h[1][(n + j, j)] = 1.0;
                h[2][(j, j)] = -1.0;
                h[3][(n + j, j)] = -1.0;
            }
        }
    }
}
