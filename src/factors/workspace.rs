//! Factors on the robot's end-effector workspace state C(θ) = [p(q); J_p(q) q̇] (2k values) and
//! position p(q) (k values); C and its Jacobians ∂C/∂q, ∂C/∂q̇ come from
//! [`crate::robot::RobotModel::workspace_state_into`].
//!
//! - LearnedWorkspacePrior (CLAMP, paper eq. 16): e = Φ C(θ1) + u − C(θ2), covariance Q;
//!   ∂e/∂q1 = Φ ∂C/∂q(θ1), ∂e/∂q̇1 = Φ ∂C/∂q̇(θ1), ∂e/∂q2 = −∂C/∂q(θ2), ∂e/∂q̇2 = −∂C/∂q̇(θ2).
//! - WorkspaceStatePrior: e = C(θ) − μ₀, covariance Q₀; ∂e/∂q = ∂C/∂q, ∂e/∂q̇ = ∂C/∂q̇.
//! - GaussianPriorWorkspacePosition (GPMP2): e = p(q) − p*, isotropic σ; ∂e/∂q = J_p(q).
//!   GPMP2's GoalFactorArm (a goal position for the end effector) has the same error, so a
//!   position goal is this factor on the last state; clamp has no second Rust factor for it.
//!
//! The tool-frame factors below see the tool pose T(q) = (R(q), p(q)) of
//! [`crate::robot::RobotModel::tool_pose_into`], whose world angular Jacobian Ω (3 × n) turns R
//! into Exp([Ω dq]×) R, so R's body perturbation is Rᵀ Ω dq; [`crate::robot::lie`] has the maps.
//!
//! - GaussianPriorWorkspaceOrientation (GPMP2): e = Log(R*ᵀ R(q)), isotropic σ (rad);
//!   ∂e/∂q = J_r⁻¹(e) Rᵀ Ω.
//! - GaussianPriorWorkspacePose (GPMP2): e = Pose3::Logmap(T*⁻¹ T(q)) = [φ; u], φ = Log(R*ᵀR),
//!   u = V⁻¹(φ) R*ᵀ(p − p*), diagonal σ (rad for φ, m for u); ∂φ/∂q as above,
//!   ∂u/∂q = ∂(V⁻¹(φ) t)/∂φ · ∂φ/∂q + V⁻¹(φ) R*ᵀ J_p.
//! - WorkspaceAxisPrior (clamp's, not GPMP2's): e = R(q) a − b, for a unit axis a of the tool
//!   frame and a unit world direction b, isotropic σ; ∂e/∂q = −[R a]× Ω. It leaves the rotation
//!   about b free (‖e‖ = 2 sin(α/2) for the angle α between R a and b), so a glass can be kept
//!   upright while the arm turns it about the vertical.

use super::checks::{check_covariance, check_sigma, check_square, check_vector};
#[cfg(feature = "gtsam")]
use super::Graph;
use super::{
    gaussian, kinematics_buffer, multiply_into, negate_into, tool_buffers, workspace_buffers,
    Built, Context, Evaluate, FactorError, FactorSpec, Io, Model, Noise, OnRobot, Scratch, Shared,
    Signature, Variable,
};
use crate::robot::lie;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, UnitQuaternion, Vector3};

/// CLAMP's learned skill prior on interval `from_state` → `from_state + 1` (paper eq. 16):
/// error = Φ C(θ1) + u − C(θ2), covariance Q, with C(θ) = [p(q); J_p(q) q̇] the robot's
/// end-effector workspace state (2k values).
#[derive(Clone, Debug, PartialEq)]
pub struct LearnedWorkspacePrior {
    /// The interval\'s first state.
    pub from_state: usize,
    /// The learned transition Φ, 2k × 2k.
    pub phi: DMatrix<f64>,
    /// The learned offset u, 2k values.
    pub u: DVector<f64>,
    /// The learned covariance Q, 2k × 2k.
    pub q: DMatrix<f64>,
}

impl FactorSpec for LearnedWorkspacePrior {
    fn signature(&self) -> Signature {
        Signature::on_interval("LearnedWorkspacePrior", self.from_state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        let d = problem.workspace_state_dim()?;
        problem.check_interval(self.from_state)?;
        check_square("Phi", &self.phi, d)?;
        check_vector("u", &self.u, d)?;
        check_covariance("Q", &self.q, d)
    }

    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let model = Model::LearnedWorkspacePrior(OnRobot::new(problem, self)?);
        Ok(Built::new(self.u.len(), gaussian(&self.q)?, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let (phi, u, q) = (self.phi.as_slice(), self.u.as_slice(), self.q.as_slice());
        graph
            .builder()
            .add_learned_workspace_prior(self.from_state, phi, u, q)
    }
}

impl Evaluate for OnRobot<LearnedWorkspacePrior> {
    /// x = [q1, q̇1, q2, q̇2].
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians, scratch) = (io.x, io.error, io.jacobians, io.scratch);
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
        let phi = &self.spec.phi;
        multiply_into(e, phi, c1.state.as_slice(), false);
        for ((e, u), c) in e.iter_mut().zip(self.spec.u.iter()).zip(c2.state.iter()) {
            *e = *e + u - c;
        }
        if let Some(h) = jacobians {
            multiply_into(h[0].as_mut_slice(), phi, c1.d_q.as_slice(), false);
            multiply_into(h[1].as_mut_slice(), phi, c1.d_qd.as_slice(), false);
            negate_into(h[2].as_mut_slice(), c2.d_q.as_slice());
            negate_into(h[3].as_mut_slice(), c2.d_qd.as_slice());
        }
        Ok(())
    }
}

/// CLAMP's prior on one state's workspace state: error = C(θ) − mean, covariance `covariance`.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceStatePrior {
    /// The support state.
    pub state: usize,
    /// The mean workspace state, 2k values.
    pub mean: DVector<f64>,
    /// Its covariance, 2k × 2k.
    pub covariance: DMatrix<f64>,
}

impl FactorSpec for WorkspaceStatePrior {
    /// On x and v of one state.
    fn signature(&self) -> Signature {
        let (x, v) = (
            Variable::position(self.state),
            Variable::velocity(self.state),
        );
        Signature::new("WorkspaceStatePrior", vec![x, v])
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        let d = problem.workspace_state_dim()?;
        problem.check_state(self.state)?;
        check_vector("mean", &self.mean, d)?;
        check_covariance("covariance", &self.covariance, d)
    }

    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let noise = gaussian(&self.covariance)?;
        let model = Model::WorkspaceStatePrior(OnRobot::new(problem, self)?);
        Ok(Built::new(self.mean.len(), noise, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let covariance = self.covariance.as_slice();
        graph
            .builder()
            .add_workspace_state_prior(self.state, self.mean.as_slice(), covariance)
    }
}

impl Evaluate for OnRobot<WorkspaceStatePrior> {
    /// x = [q, q̇].
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians) = (io.x, io.error, io.jacobians);
        let (kin, [c, _]) = workspace_buffers(io.scratch)?;
        if jacobians.is_some() {
            self.robot.workspace_state_into(x[0], x[1], kin, c)?;
        } else {
            self.robot
                .workspace_state_value_into(x[0], x[1], kin, &mut c.state)?;
        }
        for ((e, c), m) in error
            .iter_mut()
            .zip(c.state.iter())
            .zip(self.spec.mean.iter())
        {
            *e = c - m;
        }
        if let Some(h) = jacobians {
            h[0].as_mut_slice().copy_from_slice(c.d_q.as_slice());
            h[1].as_mut_slice().copy_from_slice(c.d_qd.as_slice());
        }
        Ok(())
    }
}

/// GPMP2's GaussianPriorWorkspacePosition on the end effector: error = p(q) − target (k values),
/// isotropic σ.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianPriorWorkspacePosition {
    /// The support state.
    pub state: usize,
    /// The end effector\'s target position, k values.
    pub target: DVector<f64>,
    /// σ of the isotropic noise.
    pub sigma: f64,
}

impl FactorSpec for GaussianPriorWorkspacePosition {
    fn signature(&self) -> Signature {
        let x = Variable::position(self.state);
        Signature::new("GaussianPriorWorkspacePosition", vec![x])
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        let k = problem.workspace_state_dim()? / 2;
        problem.check_state(self.state)?;
        check_vector("target", &self.target, k)?;
        check_sigma(self.sigma)
    }

    /// k errors, one per coordinate of the end effector's position.
    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let model = Model::GaussianPriorWorkspacePosition(OnRobot::new(problem, self)?);
        let noise = Noise::isotropic(self.sigma);
        Ok(Built::new(self.target.len(), noise, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        graph
            .builder()
            .add_workspace_position_prior(self.state, self.target.as_slice(), self.sigma)
    }
}

/// The most Newton steps a GaussianPriorWorkspacePosition's restore takes
/// ([`crate::factors::FactorModel::restore`]).
pub const RESTORE_STEPS: usize = 8;

impl Evaluate for OnRobot<GaussianPriorWorkspacePosition> {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let kin = kinematics_buffer(io.scratch)?;
        let (x, error) = (io.x, io.error);
        let jacobian = io.jacobians.map(|h| &mut h[0]);
        self.robot
            .end_effector_position_into(x[0], kin, error, jacobian)?;
        *error -= &self.spec.target;
        Ok(())
    }

    /// Moves `q` to where the error p(q) − p* is `wanted` (k values), by Newton steps of least
    /// norm, Δq = Jᵀ(J Jᵀ)⁻¹ (p* + wanted − p(q)), until the miss stops shrinking or falls
    /// below 1e-13 m (at most [`RESTORE_STEPS`] steps); a singular J J ᵀ stops it where it is.
    fn restore(
        &self,
        q: &mut [f64],
        wanted: &[f64],
        scratch: &mut Scratch,
    ) -> Result<bool, FactorError> {
        let kin = kinematics_buffer(scratch)?;
        let target = &self.spec.target;
        let k = target.len();
        let mut p = DVector::zeros(k);
        let mut jac = DMatrix::zeros(k, q.len());
        let mut last = f64::INFINITY;
        for _ in 0..RESTORE_STEPS {
            self.robot
                .end_effector_position_into(q, kin, &mut p, Some(&mut jac))?;
            let miss = DVector::from_fn(k, |i, _| target[i] + wanted[i] - p[i]);
            let norm = miss.norm();
            if !(norm < last) || norm < 1e-13 {
                return Ok(true);
            }
            last = norm;
            let Some(chol) = (&jac * jac.transpose()).cholesky() else {
                return Ok(true);
            };
            let step = jac.transpose() * chol.solve(&miss);
            for (v, d) in q.iter_mut().zip(step.iter()) {
                *v += d;
            }
        }
        Ok(true)
    }
}

/// The orientation and pose factors need a spatial robot: a planar one has no tool orientation
/// to speak of.
fn check_spatial(problem: &Context) -> Result<(), String> {
    if problem.workspace_state_dim()? != 6 {
        return Err("the tool frame's orientation needs a spatial (3D) robot".into());
    }
    Ok(())
}

fn check_unit(name: &str, v: &Vector3<f64>) -> Result<(), String> {
    if !v.iter().all(|x| x.is_finite()) || (v.norm() - 1.0).abs() > 1e-9 {
        return Err(format!("{name} must be a finite unit vector, got {v:?}"));
    }
    Ok(())
}

fn check_rotation(name: &str, r: &UnitQuaternion<f64>) -> Result<(), String> {
    if !r.coords.iter().all(|x| x.is_finite()) {
        return Err(format!("{name} has a non-finite entry"));
    }
    Ok(())
}

/// GPMP2's GaussianPriorWorkspaceOrientation on the tool frame: error = Log(targetᵀ R(q)) (3
/// values, rad; GTSAM's Rot3 local coordinates), isotropic σ.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianPriorWorkspaceOrientation {
    /// The support state.
    pub state: usize,
    /// The tool frame's target orientation in the world.
    pub target: UnitQuaternion<f64>,
    /// σ of the isotropic noise, rad.
    pub sigma: f64,
}

impl FactorSpec for GaussianPriorWorkspaceOrientation {
    fn signature(&self) -> Signature {
        Signature::on_position("GaussianPriorWorkspaceOrientation", self.state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        check_spatial(problem)?;
        problem.check_state(self.state)?;
        check_rotation("target", &self.target)?;
        check_sigma(self.sigma)
    }

    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let model = Model::GaussianPriorWorkspaceOrientation(OnRobot::new(problem, self)?);
        Ok(Built::new(3, Noise::isotropic(self.sigma), model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        graph.builder().add_workspace_orientation_prior(
            self.state,
            &quaternion_wxyz(&self.target),
            self.sigma,
        )
    }
}

/// A rotation as [w, x, y, z], the order the bridge passes it in (gtsam::Rot3::Quaternion's).
#[cfg(feature = "gtsam")]
fn quaternion_wxyz(r: &UnitQuaternion<f64>) -> [f64; 4] {
    [r.w, r.i, r.j, r.k]
}

impl Evaluate for OnRobot<GaussianPriorWorkspaceOrientation> {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (kin, tool) = tool_buffers(io.scratch)?;
        let with_jacobians = io.jacobians.is_some();
        self.robot
            .tool_pose_into(io.x[0], kin, tool, with_jacobians)?;
        let target = self.spec.target.to_rotation_matrix().into_inner();
        let phi = lie::log_so3(&(target.transpose() * tool.rotation));
        io.error.copy_from_slice(phi.as_slice());
        if let Some(h) = io.jacobians {
            let left = lie::right_jacobian_inverse(&phi) * tool.rotation.transpose();
            h[0].copy_from(&(left * &tool.angular));
        }
        Ok(())
    }
}

/// GPMP2's GaussianPriorWorkspacePose on the tool frame: error = Pose3::Logmap(target⁻¹ T(q)),
/// 6 values [rotation (rad); translation (m)] in GTSAM's order, σ per value.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussianPriorWorkspacePose {
    /// The support state.
    pub state: usize,
    /// The tool frame's target pose in the world.
    pub target: Isometry3<f64>,
    /// σ of each error value: three for the rotation (rad), three for the translation (m).
    pub sigmas: [f64; 6],
}

impl FactorSpec for GaussianPriorWorkspacePose {
    fn signature(&self) -> Signature {
        Signature::on_position("GaussianPriorWorkspacePose", self.state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        check_spatial(problem)?;
        problem.check_state(self.state)?;
        check_rotation("target rotation", &self.target.rotation)?;
        check_vector(
            "target translation",
            &DVector::from_column_slice(self.target.translation.vector.as_slice()),
            3,
        )?;
        if !self.target.translation.vector.iter().all(|x| x.is_finite()) {
            return Err("target translation has a non-finite entry".into());
        }
        self.sigmas.iter().try_for_each(|s| check_sigma(*s))
    }

    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let variances = DVector::from_iterator(6, self.sigmas.iter().map(|s| s * s));
        let noise = gaussian(&DMatrix::from_diagonal(&variances))?;
        let model = Model::GaussianPriorWorkspacePose(OnRobot::new(problem, self)?);
        Ok(Built::new(6, noise, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let t = self.target.translation.vector;
        graph.builder().add_workspace_pose_prior(
            self.state,
            &quaternion_wxyz(&self.target.rotation),
            &[t.x, t.y, t.z],
            &self.sigmas,
        )
    }
}

impl Evaluate for OnRobot<GaussianPriorWorkspacePose> {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (kin, tool) = tool_buffers(io.scratch)?;
        let with_jacobians = io.jacobians.is_some();
        self.robot
            .tool_pose_into(io.x[0], kin, tool, with_jacobians)?;
        let target_r: Matrix3<f64> = self.spec.target.rotation.to_rotation_matrix().into_inner();
        let target_t = self.spec.target.translation.vector;
        let dr = target_r.transpose() * tool.rotation;
        let dt = target_r.transpose() * (tool.position - target_t);
        let (phi, u) = lie::log_se3(&dr, &dt);
        io.error.rows_mut(0, 3).copy_from(&phi);
        io.error.rows_mut(3, 3).copy_from(&u);
        if let Some(h) = io.jacobians {
            let jr_inv = lie::right_jacobian_inverse(&phi);
            let d_phi = jr_inv * tool.rotation.transpose() * &tool.angular;
            // V⁻¹ = J_r⁻¹ − Φ (lie's module documentation).
            let v_inv = jr_inv - phi.cross_matrix();
            let d_u = lie::d_v_inverse_times(&phi, &dt) * &d_phi
                + v_inv * target_r.transpose() * &tool.linear;
            h[0].rows_mut(0, 3).copy_from(&d_phi);
            h[0].rows_mut(3, 3).copy_from(&d_u);
        }
        Ok(())
    }
}

/// CLAMP's prior on one axis of the tool frame (not a GPMP2 factor): error = R(q) a − b (3
/// values), isotropic σ, for the unit `tool_axis` a in the tool frame and the unit
/// `world_axis` b. Rotations about b cost nothing; an angle α between R a and b costs
/// ‖e‖ = 2 sin(α/2) ≈ α.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceAxisPrior {
    /// The support state.
    pub state: usize,
    /// The axis of the tool frame, a unit vector in the tool frame.
    pub tool_axis: Vector3<f64>,
    /// The world direction it should point in, a unit vector.
    pub world_axis: Vector3<f64>,
    /// σ of the isotropic noise (of a difference of unit vectors, ≈ rad for small angles).
    pub sigma: f64,
}

impl FactorSpec for WorkspaceAxisPrior {
    fn signature(&self) -> Signature {
        Signature::on_position("WorkspaceAxisPrior", self.state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        check_spatial(problem)?;
        problem.check_state(self.state)?;
        check_unit("tool_axis", &self.tool_axis)?;
        check_unit("world_axis", &self.world_axis)?;
        check_sigma(self.sigma)
    }

    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let model = Model::WorkspaceAxisPrior(OnRobot::new(problem, self)?);
        Ok(Built::new(3, Noise::isotropic(self.sigma), model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let (a, b) = (self.tool_axis, self.world_axis);
        graph.builder().add_workspace_axis_prior(
            self.state,
            &[a.x, a.y, a.z],
            &[b.x, b.y, b.z],
            self.sigma,
        )
    }
}

impl Evaluate for OnRobot<WorkspaceAxisPrior> {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (kin, tool) = tool_buffers(io.scratch)?;
        let with_jacobians = io.jacobians.is_some();
        self.robot
            .tool_pose_into(io.x[0], kin, tool, with_jacobians)?;
        let axis = tool.rotation * self.spec.tool_axis;
        io.error.copy_from(&(axis - self.spec.world_axis));
        if let Some(h) = io.jacobians {
            h[0].copy_from(&(-axis.cross_matrix() * &tool.angular));
        }
        Ok(())
    }
}
