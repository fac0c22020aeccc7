//! GPMP2's constant-velocity GP prior between consecutive support states.
//!
//! e = Φ(Δt)[q1; q̇1] − [q2; q̇2] = [q1 + Δt q̇1 − q2; q̇1 − q̇2], covariance Q(Δt) (`crate::gp`).
//! The error is linear, so its Jacobians are constant:
//! ∂e/∂q1 = [I; 0], ∂e/∂q̇1 = [Δt I; I], ∂e/∂q2 = [−I; 0], ∂e/∂q̇2 = [0; −I].

#[cfg(feature = "gtsam")]
use super::Graph;
use super::{
    gaussian, Built, Context, Evaluate, FactorError, FactorSpec, Io, Model, Shared, Signature,
};
use nalgebra::DMatrix;

/// GPMP2's constant-velocity GP prior between states `from_state` and `from_state + 1`:
/// error = Φ(Δt)[q1; q̇1] − [q2; q̇2], covariance Q(Δt) built from the acceleration PSD `qc`.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianProcessPriorLinear {
    /// The interval\'s first state.
    pub from_state: usize,
    /// The acceleration PSD Qc, n × n.
    pub qc: DMatrix<f64>,
}

impl FactorSpec for GaussianProcessPriorLinear {
    fn signature(&self) -> Signature {
        Signature::on_interval("GaussianProcessPriorLinear", self.from_state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        problem.check_interval(self.from_state)?;
        let n = problem.dof;
        if self.qc.nrows() != n || self.qc.ncols() != n {
            return Err(format!(
                "Qc is {}x{}, expected {n}x{n}",
                self.qc.nrows(),
                self.qc.ncols(),
            ));
        }
        if !crate::gp::is_symmetric_positive_definite(&self.qc) {
            return Err("Qc must be finite, symmetric and positive definite".into());
        }
        Ok(())
    }

    fn model(&self, problem: &Context, shared: &mut Shared) -> Result<Built, String> {
        let (dof, delta_t) = (problem.dof, problem.delta_t);
        let noise = process_noise(&self.qc, delta_t, shared)?;
        let model = Model::GaussianProcessPriorLinear(GpPrior { dof, delta_t });
        Ok(Built::new(2 * dof, noise, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, problem: &Context) -> Result<(), cxx::Exception> {
        graph
            .builder()
            .add_gp_prior_linear(self.from_state, problem.delta_t, self.qc.as_slice())
    }
}

/// The noise Q(Δt) of a GP prior with PSD `qc`, linear or on SE(2) × ℝⁿ: the same for every
/// prior with the same Qc, so its whitening is computed once.
pub(super) fn process_noise(
    qc: &DMatrix<f64>,
    delta_t: f64,
    shared: &mut Shared,
) -> Result<super::Noise, String> {
    shared.noise(qc, || gaussian(&crate::gp::process_covariance(qc, delta_t)))
}

/// The Rust model of a GaussianProcessPriorLinear.
#[derive(Clone, Debug)]
pub struct GpPrior {
    dof: usize,
    delta_t: f64,
}

impl Evaluate for GpPrior {
    /// x = [q1, q̇1, q2, q̇2].
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians) = (io.x, io.error, io.jacobians);
        let n = self.dof;
        let [q1, qd1, q2, qd2] = [x[0], x[1], x[2], x[3]];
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
        Ok(())
    }

    fn has_constant_jacobians(&self) -> bool {
        true
    }
}
