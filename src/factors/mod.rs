//! The factors of docs/math.md §4 for the pure-Rust solver, each written from its math: the
//! unwhitened error, its Jacobian with respect to every variable the factor touches, and the noise
//! model as a whitening matrix W, so that GTSAM's graph error is ½ Σ ‖W e‖².
//!
//! A [`FactorModel`] is a [`crate::problem::Factor`] made ready to evaluate: its noise and
//! constants (the GP interpolation weights, the whitening of a covariance) are computed once,
//! and [`FactorModel::evaluate`] writes into buffers the caller owns, so a solver's iterations
//! allocate nothing. Variables come in the C++ factor's key order (x1 v1 x2 v2, x v, x or v),
//! and the Jacobians in the same order, one m × n block per variable.
//!
//! - [`gp_prior`] holds GaussianProcessPriorLinear;
//! - [`workspace`] LearnedWorkspacePrior, WorkspaceStatePrior and WorkspacePositionPrior;
//! - [`joint`] the joint priors, JointLimit and VelocityLimit;
//! - [`obstacle`] ObstacleSdf and ObstacleSdfGp, for spatial and planar fields;
//! - [`self_collision`] SelfCollisionArm.

pub mod gp_prior;
pub mod joint;
pub mod obstacle;
pub mod self_collision;
pub mod workspace;

use crate::problem::{Factor, Problem, StateVariable};
use crate::robot::kinematics::{KinematicsScratch, WorkspaceState};
use crate::robot::{RobotError, RobotModel};
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

#[derive(Debug, thiserror::Error)]
pub enum FactorError {
    #[error("factor {index} ({kind}): {reason}")]
    Invalid {
        index: usize,
        kind: &'static str,
        reason: String,
    },
    #[error(transparent)]
    Robot(#[from] RobotError),
    #[error("evaluating factors: {0}")]
    Values(String),
}

/// One variable of the trajectory: q or q̇ of a support state (GTSAM's key x_i or v_i).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variable {
    pub state: usize,
    pub kind: StateVariable,
}

impl Variable {
    pub fn position(state: usize) -> Self {
        Self {
            state,
            kind: StateVariable::Position,
        }
    }
    pub fn velocity(state: usize) -> Self {
        Self {
            state,
            kind: StateVariable::Velocity,
        }
    }
}

/// A factor's noise model as its whitening W (whitened error = W e).
#[derive(Clone, Debug, PartialEq)]
pub enum Noise {
    /// σ·I: W = I/σ.
    Isotropic { inv_sigma: f64 },
    /// Covariance Σ: W = R, upper triangular with RᵀR = Σ⁻¹.
    Gaussian(Whitening),
}

/// The R of a Gaussian noise model. Upper triangular because then R v can overwrite v from the
/// top row down; stored row by row so that each row's product reads contiguous memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Whitening {
    dim: usize,
    rows: Vec<f64>,
}

impl Whitening {
    /// R as a matrix.
    pub fn matrix(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.dim, self.dim, &self.rows)
    }

    /// v ← R v, in place: row i reads only v_j, j ≥ i, not yet overwritten.
    fn apply(&self, v: &mut [f64]) {
        let d = self.dim;
        for i in 0..d {
            let row = &self.rows[i * d + i..(i + 1) * d];
            v[i] = row.iter().zip(&v[i..]).map(|(r, x)| r * x).sum();
        }
    }
}

impl Noise {
    pub fn isotropic(sigma: f64) -> Self {
        Noise::Isotropic {
            inv_sigma: 1.0 / sigma,
        }
    }

    /// The whitening of covariance `cov`; `None` unless it is positive definite.
    ///
    /// With P the reversal permutation, P Σ P = L Lᵀ gives Σ = U Uᵀ with U = P L P upper
    /// triangular, and R = U⁻¹ satisfies RᵀR = (U Uᵀ)⁻¹ = Σ⁻¹. This never forms Σ⁻¹, which for
    /// the learned priors' nearly singular covariances would lose digits.
    pub fn from_covariance(cov: &DMatrix<f64>) -> Option<Self> {
        let d = cov.nrows();
        if d == 0 || !cov.is_square() {
            return None;
        }
        let flipped = DMatrix::from_fn(d, d, |i, j| cov[(d - 1 - i, d - 1 - j)]);
        let l = flipped.cholesky()?.unpack();
        let u = DMatrix::from_fn(d, d, |i, j| l[(d - 1 - i, d - 1 - j)]);
        let r = u.solve_upper_triangular(&DMatrix::identity(d, d))?;
        if r.iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(Noise::Gaussian(Whitening {
            dim: d,
            rows: r.transpose().as_slice().to_vec(),
        }))
    }

    /// σ of an isotropic noise model, `None` for a full covariance.
    pub fn isotropic_sigma(&self) -> Option<f64> {
        match self {
            Noise::Isotropic { inv_sigma } => Some(1.0 / inv_sigma),
            Noise::Gaussian(_) => None,
        }
    }

    /// v ← W v.
    pub fn whiten(&self, v: &mut DVector<f64>) {
        match self {
            Noise::Isotropic { inv_sigma } => scale(v.as_mut_slice(), *inv_sigma),
            Noise::Gaussian(r) => r.apply(v.as_mut_slice()),
        }
    }

    /// m ← W m, column by column.
    pub fn whiten_matrix(&self, m: &mut DMatrix<f64>) {
        match self {
            Noise::Isotropic { inv_sigma } => scale(m.as_mut_slice(), *inv_sigma),
            Noise::Gaussian(r) => {
                let rows = m.nrows();
                for column in m.as_mut_slice().chunks_exact_mut(rows) {
                    r.apply(column);
                }
            }
        }
    }
}

/// The small dense operations of the factors and the solver on plain slices: nalgebra's general
/// versions go through strided iterators and cost more than they compute at these sizes (a
/// quarter of a WAM solve, measured with perf).
pub(crate) fn scale(v: &mut [f64], s: f64) {
    for x in v {
        *x *= s;
    }
}

/// out ← a·b, or out += a·b with `accumulate`; b and out column-major with b.len() / a.ncols()
/// columns (one for a vector).
pub(crate) fn multiply_into(out: &mut [f64], a: &DMatrix<f64>, b: &[f64], accumulate: bool) {
    let (m, k) = a.shape();
    if !accumulate {
        out.fill(0.0);
    }
    for (oc, bc) in out.chunks_exact_mut(m).zip(b.chunks_exact(k)) {
        for (ac, &bik) in a.as_slice().chunks_exact(m).zip(bc) {
            if bik != 0.0 {
                for (o, av) in oc.iter_mut().zip(ac) {
                    *o += av * bik;
                }
            }
        }
    }
}

/// out ← −v.
pub(crate) fn negate_into(out: &mut [f64], v: &[f64]) {
    for (o, x) in out.iter_mut().zip(v) {
        *o = -x;
    }
}

/// out ← a + b.
pub(crate) fn add_into(out: &mut [f64], a: &[f64], b: &[f64]) {
    for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
        *o = x + y;
    }
}

/// Buffers that factor evaluation reuses, sized once for a problem.
#[derive(Clone, Debug)]
pub struct Scratch {
    kinematics: Option<KinematicsScratch>,
    /// C(θ) of the first and second state of a workspace factor.
    workspace: Option<[WorkspaceState; 2]>,
    /// The GP-interpolated configuration of an ObstacleSdfGp.
    q_tau: DVector<f64>,
    /// ∂(obstacle error)/∂q at the interpolated configuration, #spheres × n.
    obstacle_jacobian: DMatrix<f64>,
    /// World centres of the body spheres (a SelfCollisionArm's).
    sphere_centers: Vec<nalgebra::Vector3<f64>>,
}

impl Scratch {
    pub fn new(problem: &Problem) -> Self {
        let n = problem.dof();
        let robot = problem.robot();
        Self {
            kinematics: robot.map(|r| KinematicsScratch::new(r)),
            workspace: robot.map(|r| [WorkspaceState::zeros(r), WorkspaceState::zeros(r)]),
            q_tau: DVector::zeros(n),
            obstacle_jacobian: DMatrix::zeros(robot.map_or(0, |r| r.spheres().len()), n),
            sphere_centers: vec![
                nalgebra::Vector3::zeros();
                robot.map_or(0, |r| r.spheres().len())
            ],
        }
    }
}

#[derive(Clone, Debug)]
enum Model {
    JointPrior(joint::JointPrior),
    GpPrior(gp_prior::GpPrior),
    LearnedWorkspacePrior(workspace::LearnedWorkspacePrior),
    WorkspaceStatePrior(workspace::WorkspaceStatePrior),
    WorkspacePositionPrior(workspace::WorkspacePositionPrior),
    JointLimit(joint::Hinge),
    VelocityLimit(joint::Hinge),
    ObstacleSdf(obstacle::ObstacleSdf),
    ObstacleSdfGp(obstacle::ObstacleSdfGp),
    SelfCollision(self_collision::SelfCollision),
}

/// What a factor may remember between evaluations to skip work, never to change a result (see
/// [`obstacle`]: per sphere, where the field was last queried and a lower bound of the distance
/// there). Only obstacle factors keep anything; [`FactorModel::memo`] makes one of the right
/// shape, and `Memo::default()` remembers nothing.
#[derive(Clone, Debug, Default)]
pub struct Memo {
    anchors: Vec<obstacle::Anchor>,
    /// The configuration of the last evaluation and what it found.
    last: obstacle::LastEvaluation,
}

/// A factor ready to evaluate.
#[derive(Clone, Debug)]
pub struct FactorModel {
    kind: &'static str,
    variables: Vec<Variable>,
    dim: usize,
    noise: Noise,
    model: Model,
}

/// Constants that many factors share, computed once per [`FactorModel::all`]: every GP prior of
/// a problem usually has the same Qc.
#[derive(Default)]
struct Shared {
    /// Qc → the noise of a GaussianProcessPriorLinear.
    gp_noises: Vec<(DMatrix<f64>, Noise)>,
}

impl FactorModel {
    /// The evaluable form of factor `index` of `problem`.
    pub fn new(problem: &Problem, index: usize) -> Result<Self, FactorError> {
        Self::build(problem, index, &mut Shared::default())
    }

    /// Every factor of `problem`, in order.
    pub fn all(problem: &Problem) -> Result<Vec<Self>, FactorError> {
        let mut shared = Shared::default();
        (0..problem.factors().len())
            .map(|i| Self::build(problem, i, &mut shared))
            .collect()
    }

    fn build(problem: &Problem, index: usize, shared: &mut Shared) -> Result<Self, FactorError> {
        let factor = problem.factors().get(index).ok_or_else(|| {
            FactorError::Values(format!(
                "factor {index} does not exist; the problem has {}",
                problem.factors().len()
            ))
        })?;
        let kind = factor.kind();
        let bad = |reason: String| FactorError::Invalid {
            index,
            kind,
            reason,
        };
        let robot = || {
            problem
                .robot()
                .cloned()
                .ok_or_else(|| bad("the problem has no robot".into()))
        };
        let n = problem.dof();
        let interval = |from: usize| {
            vec![
                Variable::position(from),
                Variable::velocity(from),
                Variable::position(from + 1),
                Variable::velocity(from + 1),
            ]
        };
        let gaussian = |cov: &DMatrix<f64>| {
            Noise::from_covariance(cov)
                .ok_or_else(|| bad("the covariance is not positive definite".into()))
        };
        let (variables, dim, noise, model) = match factor {
            Factor::JointPrior(p) => (
                vec![Variable {
                    state: p.state,
                    kind: p.variable,
                }],
                n,
                Noise::isotropic(p.sigma),
                Model::JointPrior(joint::JointPrior::new(p)),
            ),
            Factor::GaussianProcessPriorLinear(g) => {
                let noise = match shared.gp_noises.iter().find(|(qc, _)| *qc == g.qc) {
                    Some((_, noise)) => noise.clone(),
                    None => {
                        let q = crate::gp::process_covariance(&g.qc, problem.delta_t());
                        let noise = gaussian(&q)?;
                        shared.gp_noises.push((g.qc.clone(), noise.clone()));
                        noise
                    }
                };
                (
                    interval(g.from_state),
                    2 * n,
                    noise,
                    Model::GpPrior(gp_prior::GpPrior::new(n, problem.delta_t())),
                )
            }
            Factor::LearnedWorkspacePrior(f) => (
                interval(f.from_state),
                f.u.len(),
                gaussian(&f.q)?,
                Model::LearnedWorkspacePrior(workspace::LearnedWorkspacePrior::new(robot()?, f)),
            ),
            Factor::WorkspaceStatePrior(f) => (
                vec![Variable::position(f.state), Variable::velocity(f.state)],
                f.mean.len(),
                gaussian(&f.covariance)?,
                Model::WorkspaceStatePrior(workspace::WorkspaceStatePrior::new(robot()?, f)),
            ),
            Factor::WorkspacePositionPrior(f) => (
                vec![Variable::position(f.state)],
                f.target.len(),
                Noise::isotropic(f.sigma),
                Model::WorkspacePositionPrior(workspace::WorkspacePositionPrior::new(robot()?, f)),
            ),
            Factor::JointLimit(f) => (
                vec![Variable::position(f.state)],
                n,
                Noise::isotropic(f.sigma),
                Model::JointLimit(joint::Hinge::joint_limit(f)),
            ),
            Factor::VelocityLimit(f) => (
                vec![Variable::velocity(f.state)],
                n,
                Noise::isotropic(f.sigma),
                Model::VelocityLimit(joint::Hinge::velocity_limit(f)),
            ),
            Factor::ObstacleSdf(f) => {
                let o = obstacle::ObstacleSdf::new(robot()?, field(problem, &bad)?, f.epsilon);
                (
                    vec![Variable::position(f.state)],
                    o.dim(),
                    Noise::isotropic(f.cost_sigma),
                    Model::ObstacleSdf(o),
                )
            }
            Factor::ObstacleSdfGp(f) => {
                let blocks = obstacle::InterpolationBlocks::new(problem.delta_t(), f.tau);
                let o = obstacle::ObstacleSdfGp::new(
                    robot()?,
                    field(problem, &bad)?,
                    f.epsilon,
                    blocks,
                );
                (
                    interval(f.from_state),
                    o.dim(),
                    Noise::isotropic(f.cost_sigma),
                    Model::ObstacleSdfGp(o),
                )
            }
            Factor::SelfCollision(f) => {
                let s = self_collision::SelfCollision::new(robot()?, f);
                (
                    vec![Variable::position(f.state)],
                    s.dim(),
                    Noise::isotropic(f.cost_sigma),
                    Model::SelfCollision(s),
                )
            }
        };
        Ok(Self {
            kind,
            variables,
            dim,
            noise,
            model,
        })
    }

    /// [`crate::problem::Factor::kind`].
    pub fn kind(&self) -> &'static str {
        self.kind
    }
    /// The variables the factor touches, in its key order.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }
    /// The length of its error.
    pub fn dim(&self) -> usize {
        self.dim
    }
    pub fn noise(&self) -> &Noise {
        &self.noise
    }
    /// An empty memo for [`Self::evaluate_with_memo`].
    pub fn memo(&self) -> Memo {
        match &self.model {
            Model::ObstacleSdf(f) => f.memo(),
            Model::ObstacleSdfGp(f) => f.memo(),
            _ => Memo::default(),
        }
    }

    /// For a GaussianPriorWorkspacePosition, moves its configuration `q` to where its
    /// unwhitened error is `wanted` ([`workspace::WorkspacePositionPrior::restore`]) and returns
    /// `true`; any other factor leaves `q` alone and returns `false`.
    pub fn restore(
        &self,
        q: &mut [f64],
        wanted: &[f64],
        scratch: &mut Scratch,
    ) -> Result<bool, FactorError> {
        match &self.model {
            Model::WorkspacePositionPrior(f) => f.restore(q, wanted, scratch).map(|()| true),
            _ => Ok(false),
        }
    }

    /// Whether the Jacobians are the same at every value (the error is linear in the values).
    pub fn has_constant_jacobians(&self) -> bool {
        matches!(self.model, Model::JointPrior(_) | Model::GpPrior(_))
    }

    /// The unwhitened error at `x` (one slice of n values per variable, in key order) into
    /// `error` (`dim` values) and, if asked, ∂error/∂(each variable) into `jacobians` (one
    /// dim × n matrix per variable). Slices of the wrong length are an error, not a panic.
    pub fn evaluate(
        &self,
        x: &[&[f64]],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
    ) -> Result<(), FactorError> {
        self.evaluate_with_memo(x, error, jacobians, scratch, &mut Memo::default())
    }

    /// [`Self::evaluate`] with a memo (from [`Self::memo`]) kept by the caller from one
    /// evaluation of this factor to the next, to skip work; the results are the same.
    pub fn evaluate_with_memo(
        &self,
        x: &[&[f64]],
        error: &mut DVector<f64>,
        jacobians: Option<&mut [DMatrix<f64>]>,
        scratch: &mut Scratch,
        memo: &mut Memo,
    ) -> Result<(), FactorError> {
        self.check_shapes(x, error, jacobians.as_deref())?;
        match &self.model {
            Model::JointPrior(f) => f.evaluate(x[0], error, jacobians),
            Model::GpPrior(f) => f.evaluate([x[0], x[1], x[2], x[3]], error, jacobians),
            Model::LearnedWorkspacePrior(f) => {
                f.evaluate([x[0], x[1], x[2], x[3]], error, jacobians, scratch)?
            }
            Model::WorkspaceStatePrior(f) => f.evaluate([x[0], x[1]], error, jacobians, scratch)?,
            Model::WorkspacePositionPrior(f) => f.evaluate(x[0], error, jacobians, scratch)?,
            Model::JointLimit(f) | Model::VelocityLimit(f) => f.evaluate(x[0], error, jacobians),
            Model::ObstacleSdf(f) => f.evaluate(x[0], error, jacobians, scratch, memo)?,
            Model::ObstacleSdfGp(f) => {
                f.evaluate([x[0], x[1], x[2], x[3]], error, jacobians, scratch, memo)?
            }
            Model::SelfCollision(f) => f.evaluate(x[0], error, jacobians, scratch)?,
        }
        Ok(())
    }

    /// For a factor that sees its variables only through the GP-interpolated configuration
    /// q(τ) = B x (an ObstacleSdfGp), the map B; see [`Self::evaluate_interpolated`].
    pub fn interpolation(&self) -> Option<&obstacle::InterpolationBlocks> {
        match &self.model {
            Model::ObstacleSdfGp(f) => Some(f.blocks()),
            _ => None,
        }
    }

    /// For a factor with an [`Self::interpolation`] B: the unwhitened error into `error` and,
    /// if asked, ∂error/∂q(τ) into `h` (dim × n), so that the Jacobian with respect to
    /// variable k is H B_k. An error for any other factor.
    pub fn evaluate_interpolated(
        &self,
        x: &[&[f64]],
        error: &mut DVector<f64>,
        h: Option<&mut DMatrix<f64>>,
        scratch: &mut Scratch,
        memo: &mut Memo,
    ) -> Result<(), FactorError> {
        self.check_shapes(x, error, None)?;
        let Model::ObstacleSdfGp(f) = &self.model else {
            return Err(FactorError::Values(format!(
                "{} is not evaluated at an interpolated configuration",
                self.kind
            )));
        };
        if let Some(h) = &h {
            if h.shape() != (self.dim, f.dof()) {
                return Err(FactorError::Values(format!(
                    "{}: expected a {}x{} Jacobian buffer",
                    self.kind,
                    self.dim,
                    f.dof()
                )));
            }
        }
        f.evaluate_interpolated([x[0], x[1], x[2], x[3]], error, h, scratch, memo)
    }

    fn check_shapes(
        &self,
        x: &[&[f64]],
        error: &DVector<f64>,
        jacobians: Option<&[DMatrix<f64>]>,
    ) -> Result<(), FactorError> {
        let n = match &self.model {
            Model::JointPrior(f) => f.dof(),
            Model::GpPrior(f) => f.dof(),
            Model::JointLimit(f) | Model::VelocityLimit(f) => f.dof(),
            Model::LearnedWorkspacePrior(f) => f.dof(),
            Model::WorkspaceStatePrior(f) => f.dof(),
            Model::WorkspacePositionPrior(f) => f.dof(),
            Model::ObstacleSdf(f) => f.dof(),
            Model::ObstacleSdfGp(f) => f.dof(),
            Model::SelfCollision(f) => f.dof(),
        };
        let bad = |what: String| Err(FactorError::Values(format!("{}: {what}", self.kind)));
        if x.len() != self.variables.len() {
            return bad(format!(
                "{} values given for {} variables",
                x.len(),
                self.variables.len()
            ));
        }
        if let Some(v) = x.iter().find(|v| v.len() != n) {
            return bad(format!("a variable has {} values, expected {n}", v.len()));
        }
        if error.len() != self.dim {
            return bad(format!(
                "error buffer has {} rows, expected {}",
                error.len(),
                self.dim
            ));
        }
        if let Some(j) = jacobians {
            if j.len() != self.variables.len()
                || j.iter().any(|m| m.nrows() != self.dim || m.ncols() != n)
            {
                return bad(format!(
                    "expected {} Jacobian buffers of {}x{n}",
                    self.variables.len(),
                    self.dim
                ));
            }
        }
        Ok(())
    }
}

fn field(
    problem: &Problem,
    bad: &dyn Fn(String) -> FactorError,
) -> Result<Arc<crate::scene::field::Field>, FactorError> {
    problem
        .field()
        .cloned()
        .ok_or_else(|| bad("the problem has no field".into()))
}

/// One factor evaluated at a trajectory, as [`evaluate_all`] returns it.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Unwhitened error.
    pub error: DVector<f64>,
    /// W · error.
    pub whitened_error: DVector<f64>,
    /// ∂(unwhitened error)/∂(each variable), in key order.
    pub jacobians: Vec<DMatrix<f64>>,
    /// GTSAM's factor error ½‖W e‖².
    pub cost: f64,
}

/// Every factor of `problem` evaluated at `at` (for tests and diagnostics; it allocates).
pub fn evaluate_all(problem: &Problem, at: &Trajectory) -> Result<Vec<Evaluation>, FactorError> {
    if at.num_states() != problem.num_states() || at.dof() != problem.dof() {
        return Err(FactorError::Values(format!(
            "trajectory of {} states of {} dofs for a problem of {} states of {} dofs",
            at.num_states(),
            at.dof(),
            problem.num_states(),
            problem.dof()
        )));
    }
    let mut scratch = Scratch::new(problem);
    let mut out = Vec::with_capacity(problem.factors().len());
    for model in FactorModel::all(problem)? {
        let x: Vec<&[f64]> = model
            .variables()
            .iter()
            .map(|v| match v.kind {
                StateVariable::Position => at.positions[v.state].as_slice(),
                StateVariable::Velocity => at.velocities[v.state].as_slice(),
            })
            .collect();
        let mut error = DVector::zeros(model.dim());
        let mut jacobians = vec![DMatrix::zeros(model.dim(), problem.dof()); x.len()];
        model.evaluate(&x, &mut error, Some(&mut jacobians), &mut scratch)?;
        let mut whitened_error = error.clone();
        model.noise().whiten(&mut whitened_error);
        let cost = 0.5 * whitened_error.norm_squared();
        out.push(Evaluation {
            error,
            whitened_error,
            jacobians,
            cost,
        });
    }
    Ok(out)
}

/// The robot's workspace-state buffers, or an error naming the factor that needs them.
fn workspace_buffers(
    scratch: &mut Scratch,
) -> Result<(&mut KinematicsScratch, &mut [WorkspaceState; 2]), FactorError> {
    match (&mut scratch.kinematics, &mut scratch.workspace) {
        (Some(k), Some(w)) => Ok((k, w)),
        _ => Err(FactorError::Values(
            "scratch was made for a problem without a robot".into(),
        )),
    }
}

fn kinematics_buffer(scratch: &mut Scratch) -> Result<&mut KinematicsScratch, FactorError> {
    scratch
        .kinematics
        .as_mut()
        .ok_or_else(|| FactorError::Values("scratch was made for a problem without a robot".into()))
}

/// A robot handle shared by the robot-based factors.
type Robot = Arc<RobotModel>;
