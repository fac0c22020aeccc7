//! The factors of docs/math.md §4, one file each: a factor's spec (the plain data a [`crate::problem::Problem`]
//! holds), the variables it touches, the length of its error, its noise, its validation, its Rust
//! model (the unwhitened error and its Jacobians, for the pure-Rust solver) and, with the `gtsam`
//! feature, how its C++ twin enters the GTSAM graph are one [`FactorSpec`] implementation in that
//! file. The closed set of factors is the [`Factor`] enum, declared by the one list at the
//! `factors!` call below: a new factor is a file and a line there.
//!
//! A [`FactorModel`] is a factor made ready to evaluate: its noise and constants (the GP
//! interpolation weights, the whitening of a covariance) are computed once, and
//! [`FactorModel::evaluate`] writes into buffers the caller owns, so a solver's iterations
//! allocate nothing. Variables come in the C++ factor's key order (x1 v1 x2 v2, x v, x or v),
//! and the Jacobians in the same order, one m × n block per variable. The noise model is a
//! whitening matrix W, so that GTSAM's graph error is ½ Σ ‖W e‖².
//!
//! - [`gp_prior`] holds GaussianProcessPriorLinear;
//! - [`mobile`] GaussianProcessPriorPose2Vector, VehicleDynamicsFactorPose2Vector and the
//!   Pose2Vector forms of the position prior and the GP interpolation, for mobile robots;
//! - [`workspace`] LearnedWorkspacePrior, WorkspaceStatePrior, GaussianPriorWorkspacePosition,
//!   GaussianPriorWorkspaceOrientation, GaussianPriorWorkspacePose and WorkspaceAxisPrior;
//! - [`joint`] the joint priors, JointLimitFactorVector and VelocityLimitFactorVector;
//! - [`obstacle`] ObstacleSdfFactor and ObstacleSdfFactorGp, for spatial and planar fields;
//! - [`self_collision`] SelfCollisionArm.

mod checks;
pub mod gp_prior;
pub mod joint;
pub mod mobile;
pub mod obstacle;
pub mod self_collision;
pub mod workspace;

use crate::robot::kinematics::{KinematicsScratch, ToolPose, WorkspaceState};
use crate::robot::{RobotError, RobotModel};
use crate::scene::field::Field;
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

pub use obstacle::Memo;

#[cfg(feature = "gtsam")]
pub use crate::ffi::graph::Graph;

/// Declares the closed set of factors: the [`Factor`] enum of their specs, the [`Model`] enum
/// of their Rust models, and the one `match` of each that forwards to the trait every variant
/// implements ([`FactorSpec`], [`Evaluate`]).
macro_rules! factors {
    ($($(#[$doc:meta])* $variant:ident($spec:ty) => $model:ty,)*) => {
        /// One factor of a problem, as plain data; everything about it is asked through
        /// [`Factor::spec`].
        #[derive(Clone, Debug, PartialEq)]
        pub enum Factor {
            $($(#[$doc])* $variant($spec),)*
        }

        impl Factor {
            /// The factor's definition: its signature, validation, Rust model and GTSAM
            /// insertion.
            pub fn spec(&self) -> &dyn FactorSpec {
                match self {
                    $(Factor::$variant(f) => f,)*
                }
            }
        }

        /// A factor's Rust model, the variant of its [`Factor`]'s.
        #[derive(Clone, Debug)]
        pub enum Model {
            $(#[doc = concat!("The model of [`Factor::", stringify!($variant), "`].")]
            $variant($model),)*
        }

        impl Model {
            fn as_dyn(&self) -> &dyn Evaluate {
                match self {
                    $(Model::$variant(m) => m,)*
                }
            }

            /// [`Evaluate::evaluate`] without dynamic dispatch: the solver's innermost call.
            #[inline]
            fn evaluate(&self, io: Io) -> Result<(), FactorError> {
                match self {
                    $(Model::$variant(m) => m.evaluate(io),)*
                }
            }

            /// [`Evaluate::evaluate_interpolated`] without dynamic dispatch.
            #[inline]
            fn evaluate_interpolated(&self, io: Io) -> Result<(), FactorError> {
                match self {
                    $(Model::$variant(m) => m.evaluate_interpolated(io),)*
                }
            }
        }
    };
}

factors! {
    /// GTSAM's PriorFactor on q or q̇ of one state (GPMP2's PriorFactorConf, PriorFactorVel).
    JointPrior(joint::JointPrior) => joint::PriorModel,
    /// GPMP2's constant-velocity GP prior between two consecutive states.
    GaussianProcessPriorLinear(gp_prior::GaussianProcessPriorLinear) => gp_prior::GpPrior,
    /// GPMP2's constant-velocity GP prior on SE(2) × ℝⁿ, for a robot on a mobile base.
    GaussianProcessPriorPose2Vector(mobile::GaussianProcessPriorPose2Vector) => mobile::LieGpPrior,
    /// GPMP2's non-holonomic constraint on a mobile base: no sideways body velocity.
    VehicleDynamicsFactorPose2Vector(mobile::VehicleDynamicsFactorPose2Vector)
        => mobile::VehicleDynamics,
    /// CLAMP's learned prior on the end effector's workspace states of an interval.
    LearnedWorkspacePrior(workspace::LearnedWorkspacePrior)
        => OnRobot<workspace::LearnedWorkspacePrior>,
    /// CLAMP's prior on one state's end-effector workspace state.
    WorkspaceStatePrior(workspace::WorkspaceStatePrior) => OnRobot<workspace::WorkspaceStatePrior>,
    /// GPMP2's GaussianPriorWorkspacePosition on the end effector's position.
    GaussianPriorWorkspacePosition(workspace::GaussianPriorWorkspacePosition)
        => OnRobot<workspace::GaussianPriorWorkspacePosition>,
    /// GPMP2's GaussianPriorWorkspaceOrientation on the tool frame's orientation.
    GaussianPriorWorkspaceOrientation(workspace::GaussianPriorWorkspaceOrientation)
        => OnRobot<workspace::GaussianPriorWorkspaceOrientation>,
    /// GPMP2's GaussianPriorWorkspacePose on the tool frame's pose.
    GaussianPriorWorkspacePose(workspace::GaussianPriorWorkspacePose)
        => OnRobot<workspace::GaussianPriorWorkspacePose>,
    /// CLAMP's prior on the world direction of one axis of the tool frame.
    WorkspaceAxisPrior(workspace::WorkspaceAxisPrior) => OnRobot<workspace::WorkspaceAxisPrior>,
    /// GPMP2's JointLimitFactorVector.
    JointLimitFactorVector(joint::JointLimitFactorVector) => joint::Hinge,
    /// GPMP2's VelocityLimitFactorVector.
    VelocityLimitFactorVector(joint::VelocityLimitFactorVector) => joint::Hinge,
    /// GPMP2's ObstacleSDFFactor on one state.
    ObstacleSdfFactor(obstacle::ObstacleSdfFactor) => obstacle::ObstacleModel,
    /// GPMP2's ObstacleSDFFactorGP between two support states.
    ObstacleSdfFactorGp(obstacle::ObstacleSdfFactorGp) => obstacle::ObstacleGpModel,
    /// GPMP2's SelfCollisionArm on one state.
    SelfCollisionArm(self_collision::SelfCollisionArm)
        => OnRobot<self_collision::SelfCollisionArm>,
}

impl Factor {
    /// [`Signature::kind`]: the name reports group errors by.
    pub fn kind(&self) -> &'static str {
        self.spec().signature().kind
    }

    /// [`Signature::variables`]: the variables it touches, in its key order.
    pub fn variables(&self) -> Vec<Variable> {
        self.spec().signature().variables
    }
}

/// One kind of factor, implemented in the factor's own file: everything the problem, the Rust
/// solver and the GTSAM backend need to know about it.
pub trait FactorSpec {
    /// The C++ class it mirrors and the variables it touches.
    fn signature(&self) -> Signature;

    /// Why it does not fit `problem`, if it does not. Runs once, when the factor is added to a
    /// problem ([`crate::problem::Problem::add`]); every later stage trusts it.
    fn validate(&self, problem: &Context) -> Result<(), String>;

    /// Its error's length, noise and Rust model in `problem`, which it was validated for;
    /// `shared` keeps what many factors of one problem share.
    fn model(&self, problem: &Context, shared: &mut Shared) -> Result<Built, String>;

    /// Adds its C++ twin (`include/clamp/`, through `cpp/bridge/graph.cc`) to `graph`, after
    /// the factors added before it.
    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, problem: &Context) -> Result<(), cxx::Exception>;
}

/// What a factor's C++ declaration says: its class and the keys it is built on.
#[derive(Clone, Debug, PartialEq)]
pub struct Signature {
    /// The name reports group errors by: the C++ class's name (GTSAM's or `include/clamp/`'s).
    pub kind: &'static str,
    /// The variables it touches, in the C++ factor's key order; their number is its arity.
    pub variables: Vec<Variable>,
}

impl Signature {
    /// Factor `kind` on `variables`.
    pub fn new(kind: &'static str, variables: Vec<Variable>) -> Self {
        Self { kind, variables }
    }

    /// Factor `kind` on q of `state` (key x).
    pub fn on_position(kind: &'static str, state: usize) -> Self {
        Self::new(kind, vec![Variable::position(state)])
    }

    /// Factor `kind` on q̇ of `state` (key v).
    pub fn on_velocity(kind: &'static str, state: usize) -> Self {
        Self::new(kind, vec![Variable::velocity(state)])
    }

    /// Factor `kind` on the interval from `from_state` to the next state: x1 v1 x2 v2.
    pub fn on_interval(kind: &'static str, from_state: usize) -> Self {
        Self::new(kind, Variable::interval(from_state))
    }
}

/// A factor made ready to evaluate, as its [`FactorSpec::model`] makes it.
#[derive(Clone, Debug)]
pub struct Built {
    /// The length of its error.
    pub dim: usize,
    /// Its noise model.
    pub noise: Noise,
    /// Its Rust model.
    pub model: Model,
}

impl Built {
    /// An error of `dim` values with `noise`, evaluated by `model`.
    pub fn new(dim: usize, noise: Noise, model: Model) -> Self {
        Self { dim, noise, model }
    }
}

/// One evaluation of a factor's model: the values of its variables, the buffers its error and
/// Jacobians go into, and the scratch and memo it may use.
pub struct Io<'a> {
    /// One slice of n values per variable, in key order, of the shapes [`FactorModel`] checked.
    pub x: &'a [&'a [f64]],
    /// The unwhitened error, `dim` values.
    pub error: &'a mut DVector<f64>,
    /// If asked, ∂error/∂(each variable), one dim × n matrix per variable; for
    /// [`Evaluate::evaluate_interpolated`] one matrix, ∂error/∂q(τ).
    pub jacobians: Option<&'a mut [DMatrix<f64>]>,
    /// Buffers shared by the factors of the problem.
    pub scratch: &'a mut Scratch,
    /// What this factor kept from its last evaluation.
    pub memo: &'a mut Memo,
}

/// A factor's Rust model: its unwhitened error and Jacobians at given values.
pub trait Evaluate {
    /// The unwhitened error at `io.x` into `io.error` and, if asked, its Jacobians.
    fn evaluate(&self, io: Io) -> Result<(), FactorError>;

    /// An empty memo of the right shape; only obstacle factors remember anything.
    fn memo(&self) -> Memo {
        Memo::default()
    }

    /// Whether the Jacobians are the same at every value (the error is linear in the values).
    fn has_constant_jacobians(&self) -> bool {
        false
    }

    /// For a factor that sees its variables only through a GP-interpolated configuration
    /// q(τ) = B x, the map B.
    fn interpolation(&self) -> Option<&obstacle::InterpolationBlocks> {
        None
    }

    /// For a factor with an [`Self::interpolation`]: the error and ∂error/∂q(τ).
    fn evaluate_interpolated(&self, _: Io) -> Result<(), FactorError> {
        Err(FactorError::Values(
            "not evaluated at an interpolated configuration".into(),
        ))
    }

    /// Moves configuration `q` to where the unwhitened error is `wanted` and returns `true`, for
    /// a factor that can; any other leaves `q` alone and returns `false`.
    fn restore(&self, _: &mut [f64], _: &[f64], _: &mut Scratch) -> Result<bool, FactorError> {
        Ok(false)
    }
}

/// A problem as its factors see it: its sizes, its robot and field, and the factors it holds
/// ([`crate::problem::Problem::context`]).
#[derive(Clone, Copy, Debug)]
pub struct Context<'a> {
    /// The robot's degrees of freedom n.
    pub dof: usize,
    /// N: the problem has N + 1 support states.
    pub num_intervals: usize,
    /// Δt between consecutive support states.
    pub delta_t: f64,
    /// The robot whose kinematics the workspace, obstacle and self-collision factors use.
    pub robot: Option<&'a Arc<RobotModel>>,
    /// The signed distance field the obstacle factors query.
    pub field: Option<&'a Arc<Field>>,
    /// The problem's factors, in the order they were added.
    pub factors: &'a [Factor],
}

impl Context<'_> {
    /// N + 1.
    pub fn num_states(&self) -> usize {
        self.num_intervals + 1
    }

    /// The robot, for a model of a factor validated to need one.
    fn robot_arc(&self) -> Result<Robot, String> {
        self.robot
            .cloned()
            .ok_or_else(|| "the problem has no robot".into())
    }

    /// The field, for a model of a factor validated to need one.
    fn field_arc(&self) -> Result<Arc<Field>, String> {
        self.field
            .cloned()
            .ok_or_else(|| "the problem has no field".into())
    }
}

/// Why a factor could not be made ready or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum FactorError {
    /// Factor `index` (of `kind`) has no model in its problem.
    #[error("factor {index} ({kind}): {reason}")]
    Invalid {
        /// Its index in the problem.
        index: usize,
        /// [`Factor::kind`].
        kind: &'static str,
        /// Why.
        reason: String,
    },
    /// The robot's kinematics failed.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// Values or buffers of the wrong shape.
    #[error("evaluating factors: {0}")]
    Values(String),
}

/// Which half of a support state a variable is: q (GTSAM key 'x') or q̇ (key 'v').
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateVariable {
    /// q.
    Position,
    /// q̇.
    Velocity,
}

/// One variable of the trajectory: q or q̇ of a support state (GTSAM's key x_i or v_i).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variable {
    /// The support state.
    pub state: usize,
    /// Its q or its q̇.
    pub kind: StateVariable,
}

impl Variable {
    /// q of `state` (key x).
    pub fn position(state: usize) -> Self {
        Self {
            state,
            kind: StateVariable::Position,
        }
    }

    /// q̇ of `state` (key v).
    pub fn velocity(state: usize) -> Self {
        Self {
            state,
            kind: StateVariable::Velocity,
        }
    }

    /// The variables of interval `from` → `from + 1` in key order: x1 v1 x2 v2.
    pub fn interval(from: usize) -> Vec<Self> {
        vec![
            Self::position(from),
            Self::velocity(from),
            Self::position(from + 1),
            Self::velocity(from + 1),
        ]
    }
}

/// What the factors of one problem share, computed once per [`FactorModel::all`]: every GP
/// prior of a problem usually has the same Qc, so the same noise.
#[derive(Default)]
pub struct Shared {
    noises: Vec<(DMatrix<f64>, Noise)>,
}

impl Shared {
    /// The noise made by `make` for `key`, made once per distinct key.
    pub fn noise(
        &mut self,
        key: &DMatrix<f64>,
        make: impl FnOnce() -> Result<Noise, String>,
    ) -> Result<Noise, String> {
        if let Some((_, noise)) = self.noises.iter().find(|(k, _)| k == key) {
            return Ok(noise.clone());
        }
        let noise = make()?;
        self.noises.push((key.clone(), noise.clone()));
        Ok(noise)
    }
}

/// The Gaussian noise of covariance `cov`, or why there is none.
fn gaussian(cov: &DMatrix<f64>) -> Result<Noise, String> {
    Noise::from_covariance(cov).ok_or_else(|| "the covariance is not positive definite".into())
}

/// A factor's spec with the robot whose kinematics its error goes through: the Rust model of
/// the workspace and self-collision factors.
#[derive(Clone, Debug)]
pub struct OnRobot<S> {
    robot: Robot,
    spec: S,
}

impl<S: Clone> OnRobot<S> {
    /// `spec` on the robot of `problem`.
    fn new(problem: &Context, spec: &S) -> Result<Self, String> {
        Ok(Self {
            robot: problem.robot_arc()?,
            spec: spec.clone(),
        })
    }
}

/// A factor's noise model as its whitening W (whitened error = W e).
#[derive(Clone, Debug, PartialEq)]
pub enum Noise {
    /// σ·I: W = I/σ.
    Isotropic {
        /// 1/σ.
        inv_sigma: f64,
    },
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
    /// σ·I.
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
    /// The GP-interpolated configuration of an ObstacleSdfFactorGp.
    q_tau: DVector<f64>,
    /// ∂(obstacle error)/∂q at the interpolated configuration, #spheres × n.
    obstacle_jacobian: DMatrix<f64>,
    /// World centres of the body spheres (a SelfCollisionArm's).
    sphere_centers: Vec<nalgebra::Vector3<f64>>,
    /// The tool frame's pose and Jacobians (the orientation and pose priors').
    tool: Option<ToolPose>,
}

impl Scratch {
    /// Buffers for the factors of `problem`.
    pub fn new(problem: &Context) -> Self {
        let n = problem.dof;
        let robot = problem.robot;
        Self {
            kinematics: robot.map(|r| KinematicsScratch::new(r)),
            workspace: robot.map(|r| [WorkspaceState::zeros(r), WorkspaceState::zeros(r)]),
            q_tau: DVector::zeros(n),
            obstacle_jacobian: DMatrix::zeros(robot.map_or(0, |r| r.spheres().len()), n),
            sphere_centers: vec![
                nalgebra::Vector3::zeros();
                robot.map_or(0, |r| r.spheres().len())
            ],
            tool: robot.map(|r| ToolPose::zeros(r)),
        }
    }
}

/// A factor ready to evaluate.
#[derive(Clone, Debug)]
pub struct FactorModel {
    kind: &'static str,
    variables: Vec<Variable>,
    dof: usize,
    dim: usize,
    noise: Noise,
    model: Model,
    /// A model written on (q, dq/dt) of a robot on a mobile base, whose variables are
    /// (Pose2Vector, body twist): evaluated through [`mobile::adapt`].
    on_mobile_base: bool,
}

impl FactorModel {
    /// The evaluable form of factor `index` of `problem`.
    pub fn new(problem: &Context, index: usize) -> Result<Self, FactorError> {
        Self::build(problem, index, &mut Shared::default())
    }

    /// Every factor of `problem`, in order.
    pub fn all(problem: &Context) -> Result<Vec<Self>, FactorError> {
        let mut shared = Shared::default();
        (0..problem.factors.len())
            .map(|i| Self::build(problem, i, &mut shared))
            .collect()
    }

    fn build(problem: &Context, index: usize, shared: &mut Shared) -> Result<Self, FactorError> {
        let factor = problem.factors.get(index).ok_or_else(|| {
            FactorError::Values(format!(
                "factor {index} does not exist; the problem has {}",
                problem.factors.len()
            ))
        })?;
        let spec = factor.spec();
        let Signature { kind, variables } = spec.signature();
        let built = spec
            .model(problem, shared)
            .map_err(|reason| FactorError::Invalid {
                index,
                kind,
                reason,
            })?;
        let on_mobile_base = mobile::on_mobile_robot(problem)
            && matches!(
                factor,
                Factor::LearnedWorkspacePrior(_)
                    | Factor::WorkspaceStatePrior(_)
                    | Factor::GaussianPriorWorkspacePosition(_)
                    | Factor::GaussianPriorWorkspaceOrientation(_)
                    | Factor::GaussianPriorWorkspacePose(_)
                    | Factor::WorkspaceAxisPrior(_)
                    | Factor::SelfCollisionArm(_)
            );
        Ok(Self {
            kind,
            variables,
            dof: problem.dof,
            dim: built.dim,
            noise: built.noise,
            model: built.model,
            on_mobile_base,
        })
    }

    /// [`Factor::kind`].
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
    /// Its noise model.
    pub fn noise(&self) -> &Noise {
        &self.noise
    }
    /// An empty memo for [`Self::evaluate_with_memo`].
    pub fn memo(&self) -> Memo {
        self.model.as_dyn().memo()
    }

    /// For a GaussianPriorWorkspacePosition, moves its configuration `q` to where its
    /// unwhitened error is `wanted` ([`workspace::GaussianPriorWorkspacePosition`]'s restore) and
    /// returns `true`; any other factor leaves `q` alone and returns `false`. Not on a mobile
    /// base, whose C++ twin (an adapted factor) is not restored either.
    pub fn restore(
        &self,
        q: &mut [f64],
        wanted: &[f64],
        scratch: &mut Scratch,
    ) -> Result<bool, FactorError> {
        if self.on_mobile_base {
            return Ok(false);
        }
        self.model.as_dyn().restore(q, wanted, scratch)
    }

    /// Whether the Jacobians are the same at every value (the error is linear in the values).
    pub fn has_constant_jacobians(&self) -> bool {
        self.model.as_dyn().has_constant_jacobians()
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
        if self.on_mobile_base {
            return mobile::adapt(&self.variables, x, jacobians, |x, jacobians| {
                self.model.evaluate(Io {
                    x,
                    error,
                    jacobians,
                    scratch,
                    memo,
                })
            });
        }
        self.model.evaluate(Io {
            x,
            error,
            jacobians,
            scratch,
            memo,
        })
    }

    /// For a factor that sees its variables only through the GP-interpolated configuration
    /// q(τ) = B x (an ObstacleSdfFactorGp), the map B; see [`Self::evaluate_interpolated`].
    pub fn interpolation(&self) -> Option<&obstacle::InterpolationBlocks> {
        self.model.as_dyn().interpolation()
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
        if self.interpolation().is_none() {
            return Err(FactorError::Values(format!(
                "{} is not evaluated at an interpolated configuration",
                self.kind
            )));
        }
        if let Some(h) = &h {
            if h.shape() != (self.dim, self.dof) {
                return Err(FactorError::Values(format!(
                    "{}: expected a {}x{} Jacobian buffer",
                    self.kind, self.dim, self.dof
                )));
            }
        }
        self.model.evaluate_interpolated(Io {
            x,
            error,
            jacobians: h.map(std::slice::from_mut),
            scratch,
            memo,
        })
    }

    fn check_shapes(
        &self,
        x: &[&[f64]],
        error: &DVector<f64>,
        jacobians: Option<&[DMatrix<f64>]>,
    ) -> Result<(), FactorError> {
        let n = self.dof;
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

/// Every factor of `problem` evaluated at `at` (for tests and diagnostics; it allocates). A
/// mobile robot's velocities in `at` are dq/dt, as in every trajectory, and are given to its
/// factors as the body twists its solver variables are.
pub fn evaluate_all(problem: &Context, at: &Trajectory) -> Result<Vec<Evaluation>, FactorError> {
    if at.num_states() != problem.num_states() || at.dof() != problem.dof {
        return Err(FactorError::Values(format!(
            "trajectory of {} states of {} dofs for a problem of {} states of {} dofs",
            at.num_states(),
            at.dof(),
            problem.num_states(),
            problem.dof
        )));
    }
    // A mobile robot's factors see its velocities as body twists, as the solvers do.
    let converted;
    let at = if mobile::on_mobile_robot(problem) {
        converted = crate::robot::mobile::to_solver_variables(at);
        &converted
    } else {
        at
    };
    let mut scratch = Scratch::new(problem);
    let mut out = Vec::with_capacity(problem.factors.len());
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
        let mut jacobians = vec![DMatrix::zeros(model.dim(), problem.dof); x.len()];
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

/// The kinematics scratch and the tool-pose buffer, or an error when the problem has no robot.
fn tool_buffers(
    scratch: &mut Scratch,
) -> Result<(&mut KinematicsScratch, &mut ToolPose), FactorError> {
    match (&mut scratch.kinematics, &mut scratch.tool) {
        (Some(k), Some(t)) => Ok((k, t)),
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
