//! A trajectory-optimisation problem as plain data: N + 1 support states Δt apart and the factors
//! that score them. Both solvers take the same `Problem`; nothing here knows how it is solved.
//!
//! The factor specs carry GPMP2's names; each is documented with its error so that the Rust and
//! C++ sides (`include/clamp/`) can be read side by side.

pub mod init;
pub mod limits;
pub mod planning;
pub mod reproduction;
pub mod self_collision;

use crate::robot::RobotModel;
use crate::scene::field::Field;
use nalgebra::{DMatrix, DVector};
pub use self_collision::{SelfCollision, SelfCollisionSettings};
use std::sync::Arc;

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

/// Refuses a configuration the problem pins (a start or goal) when one of the robot's body
/// spheres is inside an obstacle: the tight prior holds it there, so no trajectory from it can be
/// free. Sphere queries outside the field's grid count as free, as everywhere else.
pub fn refuse_configuration_in_collision(
    what: &'static str,
    robot: &RobotModel,
    field: &Field,
    q: &DVector<f64>,
) -> Result<(), ProblemError> {
    let c = crate::clearance::check_configuration(robot, field, q.as_slice()).map_err(|e| {
        ProblemError::InvalidSetting {
            field: what,
            value: format!("{:?}", q.as_slice()),
            reason: e.to_string(),
        }
    })?;
    if c.min_clearance < 0.0 {
        let sphere = &robot.spheres()[c.min_sphere];
        let link = robot
            .link_names()
            .get(sphere.link)
            .cloned()
            .unwrap_or_else(|| format!("#{}", sphere.link));
        return Err(ProblemError::InvalidSetting {
            field: what,
            value: format!("{:?}", q.as_slice()),
            reason: format!(
                "in collision: body sphere {} (link {link}, radius {} m) is {:.4} m inside an \
                 obstacle; the trajectory is pinned there, so move it out of the obstacle",
                c.min_sphere, sphere.radius, -c.min_clearance
            ),
        });
    }
    Ok(())
}

/// Refuses an end-effector position the problem pins when it lies inside an obstacle (negative
/// signed distance; positions outside the field's grid count as free).
pub fn refuse_position_in_obstacle(
    what: &'static str,
    field: &Field,
    p: &DVector<f64>,
) -> Result<(), ProblemError> {
    if p.len() != field.dim() {
        return Ok(()); // the factor's own validation names the dimension mismatch
    }
    let probe = field
        .probe(p.as_slice())
        .map_err(|e| ProblemError::InvalidSetting {
            field: what,
            value: format!("{:?}", p.as_slice()),
            reason: e.to_string(),
        })?;
    if probe.in_range && probe.distance < 0.0 {
        return Err(ProblemError::InvalidSetting {
            field: what,
            value: format!("{:?}", p.as_slice()),
            reason: format!(
                "inside an obstacle ({:.4} m deep): the end effector cannot be there",
                -probe.distance
            ),
        });
    }
    Ok(())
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

/// CLAMP's learned skill prior on interval `from_state` → `from_state + 1` (paper eq. 16):
/// error = Φ C(θ1) + u − C(θ2), covariance Q, with C(θ) = [p(q); J_p(q) q̇] the robot's
/// end-effector workspace state (2k values).
#[derive(Clone, Debug, PartialEq)]
pub struct LearnedWorkspacePrior {
    pub from_state: usize,
    pub phi: DMatrix<f64>,
    pub u: DVector<f64>,
    pub q: DMatrix<f64>,
}

/// CLAMP's prior on one state's workspace state: error = C(θ) − mean, covariance `covariance`.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceStatePrior {
    pub state: usize,
    pub mean: DVector<f64>,
    pub covariance: DMatrix<f64>,
}

/// GPMP2's GaussianPriorWorkspacePosition on the end effector: error = p(q) − target (k values),
/// isotropic σ.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspacePositionPrior {
    pub state: usize,
    pub target: DVector<f64>,
    pub sigma: f64,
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

/// GPMP2's VelocityLimitFactorVector on q̇_state: the same hinge with limits ±limit.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityLimit {
    pub state: usize,
    pub limit: DVector<f64>,
    pub threshold: DVector<f64>,
    pub sigma: f64,
}

/// GPMP2's ObstacleSDFFactor on q_state: per body sphere s, max(0, ε + r_s − d(c_s(q))) in the
/// problem's field, isotropic σ_obs (`cost_sigma`).
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleSdf {
    pub state: usize,
    pub epsilon: f64,
    pub cost_sigma: f64,
}

/// GPMP2's ObstacleSDFFactorGP: the same cost at the GP-interpolated configuration at `tau`
/// (0 < τ < Δt) of interval `from_state` → `from_state + 1`, interpolated with PSD `qc`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleSdfGp {
    pub from_state: usize,
    pub tau: f64,
    pub epsilon: f64,
    pub cost_sigma: f64,
    pub qc: DMatrix<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Factor {
    JointPrior(JointPrior),
    GaussianProcessPriorLinear(GaussianProcessPriorLinear),
    LearnedWorkspacePrior(LearnedWorkspacePrior),
    WorkspaceStatePrior(WorkspaceStatePrior),
    WorkspacePositionPrior(WorkspacePositionPrior),
    JointLimit(JointLimit),
    VelocityLimit(VelocityLimit),
    ObstacleSdf(ObstacleSdf),
    ObstacleSdfGp(ObstacleSdfGp),
    SelfCollision(SelfCollision),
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
            Factor::LearnedWorkspacePrior(_) => "LearnedWorkspacePrior",
            Factor::WorkspaceStatePrior(_) => "WorkspaceStatePrior",
            Factor::WorkspacePositionPrior(_) => "GaussianPriorWorkspacePosition",
            Factor::JointLimit(_) => "JointLimitFactorVector",
            Factor::VelocityLimit(_) => "VelocityLimitFactorVector",
            Factor::ObstacleSdf(_) => "ObstacleSDFFactor",
            Factor::ObstacleSdfGp(_) => "ObstacleSDFFactorGP",
            Factor::SelfCollision(_) => "SelfCollisionArm",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Problem {
    robot: Option<Arc<RobotModel>>,
    field: Option<Arc<Field>>,
    dof: usize,
    num_intervals: usize,
    delta_t: f64,
    factors: Vec<Factor>,
}

/// The most support states a problem (and so a skill) may have. GPMP2's problems have tens,
/// CLAMP's hundreds; a million states of a 7-dof arm would take gigabytes, and a typo such as
/// `--steps 1000000000` must be an error, not an attempt to allocate terabytes.
pub const MAX_SUPPORT_STATES: usize = 100_000;

/// The most GP-interpolated obstacle checks per interval (GPMP2's examples use up to 10).
pub const MAX_CHECKS_PER_INTERVAL: usize = 1_000;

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
        if num_intervals >= MAX_SUPPORT_STATES {
            return Err(invalid(
                "num_intervals",
                num_intervals,
                &format!("clamp solves at most {MAX_SUPPORT_STATES} support states"),
            ));
        }
        if !(delta_t > 0.0 && delta_t.is_finite()) {
            return Err(invalid("delta_t", delta_t, "must be finite and > 0"));
        }
        Ok(Self {
            robot: None,
            field: None,
            dof,
            num_intervals,
            delta_t,
            factors: Vec::new(),
        })
    }

    /// An empty problem for `robot`, whose kinematics the workspace factors use.
    pub fn for_robot(
        robot: Arc<RobotModel>,
        num_intervals: usize,
        delta_t: f64,
    ) -> Result<Self, ProblemError> {
        let mut problem = Self::new(robot.dof(), num_intervals, delta_t)?;
        problem.robot = Some(robot);
        Ok(problem)
    }

    pub fn robot(&self) -> Option<&Arc<RobotModel>> {
        self.robot.as_ref()
    }

    /// The signed distance field the obstacle factors query. A planar field serves robots whose
    /// workspace is 2D, a spatial one 3D robots.
    pub fn set_field(&mut self, field: Arc<Field>) -> Result<(), ProblemError> {
        let robot = self.robot.as_ref().ok_or_else(|| {
            invalid(
                "field",
                "set",
                "a field needs a problem made with Problem::for_robot",
            )
        })?;
        let field_dim = match field.as_ref() {
            Field::Planar(_) => 2,
            Field::Spatial(_) => 3,
        };
        if field_dim != robot.workspace_dim() {
            return Err(invalid(
                "field",
                format!("{field_dim}D"),
                &format!("robot {} moves in {}D", robot.name(), robot.workspace_dim()),
            ));
        }
        self.field = Some(field);
        Ok(())
    }

    pub fn field(&self) -> Option<&Arc<Field>> {
        self.field.as_ref()
    }

    /// GPMP2's obstacle factors: an ObstacleSDFFactor on every state in `states`, and on every
    /// interval `inter` GP-interpolated ones at τ = j·Δt/(inter + 1), j = 1..=inter.
    pub fn add_obstacle_factors(
        &mut self,
        states: std::ops::RangeInclusive<usize>,
        inter: usize,
        epsilon: f64,
        cost_sigma: f64,
        qc: &DMatrix<f64>,
    ) -> Result<(), ProblemError> {
        if inter > MAX_CHECKS_PER_INTERVAL {
            return Err(ProblemError::InvalidSetting {
                field: "obs_check_inter",
                value: inter.to_string(),
                reason: format!("at most {MAX_CHECKS_PER_INTERVAL} checks per interval"),
            });
        }
        if !epsilon.is_finite() {
            return Err(ProblemError::InvalidSetting {
                field: "epsilon",
                value: epsilon.to_string(),
                reason: "the obstacle safety distance must be finite (metres)".into(),
            });
        }
        if !(cost_sigma.is_finite() && cost_sigma > 0.0) {
            return Err(ProblemError::InvalidSetting {
                field: "cost_sigma",
                value: cost_sigma.to_string(),
                reason: "σ_obs of the obstacle factors must be finite and > 0".into(),
            });
        }
        for state in states {
            self.add(Factor::ObstacleSdf(ObstacleSdf {
                state,
                epsilon,
                cost_sigma,
            }))?;
        }
        for from_state in 0..self.num_intervals {
            for j in 1..=inter {
                let tau = j as f64 * self.delta_t / (inter + 1) as f64;
                self.add(Factor::ObstacleSdfGp(ObstacleSdfGp {
                    from_state,
                    tau,
                    epsilon,
                    cost_sigma,
                    qc: qc.clone(),
                }))?;
            }
        }
        Ok(())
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
            Factor::LearnedWorkspacePrior(f) => {
                let d = self.workspace_state_dim(&bad)?;
                if f.from_state >= self.num_intervals {
                    return Err(bad(format!(
                        "interval {} out of range 0..{}",
                        f.from_state, self.num_intervals
                    )));
                }
                check_square("Phi", &f.phi, d, &bad)?;
                check_vector("u", &f.u, d, &bad)?;
                check_covariance("Q", &f.q, d, &bad)?;
            }
            Factor::WorkspaceStatePrior(f) => {
                let d = self.workspace_state_dim(&bad)?;
                self.check_state(f.state, &bad)?;
                check_vector("mean", &f.mean, d, &bad)?;
                check_covariance("covariance", &f.covariance, d, &bad)?;
            }
            Factor::WorkspacePositionPrior(f) => {
                let k = self.workspace_state_dim(&bad)? / 2;
                self.check_state(f.state, &bad)?;
                check_vector("target", &f.target, k, &bad)?;
                check_sigma(f.sigma, &bad)?;
            }
            Factor::JointLimit(f) => {
                self.check_state(f.state, &bad)?;
                for (name, v) in [
                    ("lower", &f.lower),
                    ("upper", &f.upper),
                    ("threshold", &f.threshold),
                ] {
                    check_vector(name, v, self.dof, &bad)?;
                }
                if let Some(j) = (0..self.dof).find(|&j| f.lower[j] > f.upper[j]) {
                    return Err(bad(format!(
                        "joint {j}: lower {} > upper {}",
                        f.lower[j], f.upper[j]
                    )));
                }
                check_sigma(f.sigma, &bad)?;
            }
            Factor::ObstacleSdf(f) => {
                self.check_obstacle(f.epsilon, f.cost_sigma, &bad)?;
                self.check_state(f.state, &bad)?;
            }
            Factor::ObstacleSdfGp(f) => {
                self.check_obstacle(f.epsilon, f.cost_sigma, &bad)?;
                if f.from_state >= self.num_intervals {
                    return Err(bad(format!(
                        "interval {} out of range 0..{}",
                        f.from_state, self.num_intervals
                    )));
                }
                if !(f.tau > 0.0 && f.tau < self.delta_t) {
                    return Err(bad(format!(
                        "tau {} must lie strictly inside (0, {})",
                        f.tau, self.delta_t
                    )));
                }
                check_covariance("Qc", &f.qc, self.dof, &bad)?;
            }
            Factor::SelfCollision(f) => self.check_self_collision(f, &bad)?,
            Factor::VelocityLimit(f) => {
                self.check_state(f.state, &bad)?;
                check_vector("limit", &f.limit, self.dof, &bad)?;
                check_vector("threshold", &f.threshold, self.dof, &bad)?;
                if f.limit.iter().any(|v| *v <= 0.0) {
                    return Err(bad("every velocity limit must be > 0".into()));
                }
                check_sigma(f.sigma, &bad)?;
            }
        }
        self.factors.push(factor);
        Ok(())
    }
}

impl Problem {
    fn check_state(
        &self,
        state: usize,
        bad: &dyn Fn(String) -> ProblemError,
    ) -> Result<(), ProblemError> {
        if state >= self.num_states() {
            return Err(bad(format!(
                "state {state} out of range 0..={}",
                self.num_intervals
            )));
        }
        Ok(())
    }

    fn check_obstacle(
        &self,
        epsilon: f64,
        cost_sigma: f64,
        bad: &dyn Fn(String) -> ProblemError,
    ) -> Result<(), ProblemError> {
        let robot = self.robot.as_ref().ok_or_else(|| {
            bad("an obstacle factor needs a problem made with Problem::for_robot".into())
        })?;
        if robot.spheres().is_empty() {
            return Err(bad(format!("robot {} has no body spheres", robot.name())));
        }
        if self.field.is_none() {
            return Err(bad(
                "an obstacle factor needs a field (Problem::set_field)".into()
            ));
        }
        if !epsilon.is_finite() {
            return Err(bad(format!("epsilon must be finite, got {epsilon}")));
        }
        check_sigma(cost_sigma, bad)
    }

    /// 2k for the problem's robot; an error when the problem has none.
    fn workspace_state_dim(
        &self,
        bad: &dyn Fn(String) -> ProblemError,
    ) -> Result<usize, ProblemError> {
        match &self.robot {
            Some(robot) => Ok(2 * robot.workspace_dim()),
            None => Err(bad(
                "a workspace factor needs a problem made with Problem::for_robot".into(),
            )),
        }
    }
}

fn check_vector(
    name: &str,
    v: &DVector<f64>,
    len: usize,
    bad: &dyn Fn(String) -> ProblemError,
) -> Result<(), ProblemError> {
    if v.len() != len {
        return Err(bad(format!(
            "{name} has {} values, expected {len}",
            v.len()
        )));
    }
    if v.iter().any(|x| x.is_nan()) {
        return Err(bad(format!("{name} has a NaN")));
    }
    Ok(())
}

fn check_square(
    name: &str,
    m: &DMatrix<f64>,
    d: usize,
    bad: &dyn Fn(String) -> ProblemError,
) -> Result<(), ProblemError> {
    if m.nrows() != d || m.ncols() != d {
        return Err(bad(format!(
            "{name} is {}x{}, expected {d}x{d}",
            m.nrows(),
            m.ncols()
        )));
    }
    if m.iter().any(|x| !x.is_finite()) {
        return Err(bad(format!("{name} has a non-finite entry")));
    }
    Ok(())
}

fn check_covariance(
    name: &str,
    m: &DMatrix<f64>,
    d: usize,
    bad: &dyn Fn(String) -> ProblemError,
) -> Result<(), ProblemError> {
    check_square(name, m, d, bad)?;
    if !crate::gp::is_symmetric_positive_definite(m) {
        return Err(bad(format!("{name} must be symmetric positive definite")));
    }
    Ok(())
}

fn check_sigma(sigma: f64, bad: &dyn Fn(String) -> ProblemError) -> Result<(), ProblemError> {
    if !(sigma > 0.0 && sigma.is_finite()) {
        return Err(bad(format!("sigma must be finite and > 0, got {sigma}")));
    }
    Ok(())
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
