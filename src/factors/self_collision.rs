//! GPMP2's SelfCollisionArm: one hinge per pair (a, b) of body spheres on one configuration,
//! isotropic σ.
//!
//! With c_a(q), c_b(q) the spheres' world centres, d = ‖c_a − c_b‖ and ε_ab = ε + r_a + r_b,
//!   e = ε_ab − d where d ≤ ε_ab, else 0;
//!   ∂e/∂q = −uᵀ (∂c_a/∂q − ∂c_b/∂q) where active, u = (c_a − c_b)/d.
//! Two coincident centres (d = 0) have no direction to separate along: GPMP2's distance
//! Jacobian divides by zero there; here the row is 0 (the error is still ε_ab).

use super::checks::check_sigma;
#[cfg(feature = "gtsam")]
use super::Graph;
use super::{
    Built, Context, Evaluate, FactorError, FactorSpec, Io, Model, Noise, OnRobot, Scratch, Shared,
    Signature,
};
use std::sync::Arc;

/// GPMP2's SelfCollisionArm on q_state: per pair (a, b) of body spheres,
/// max(0, ε + r_a + r_b − ‖c_a(q) − c_b(q)‖), isotropic σ (`cost_sigma`). GPMP2 gives each pair
/// its own ε and σ (rows of its data matrix); the problems use one of each.
#[derive(Clone, Debug, PartialEq)]
pub struct SelfCollisionArm {
    /// The support state.
    pub state: usize,
    /// Body-sphere indices; shared by the factors of one problem.
    pub pairs: Arc<[(usize, usize)]>,
    /// The safety distance ε between two spheres\' surfaces, metres.
    pub epsilon: f64,
    /// σ of the isotropic noise.
    pub cost_sigma: f64,
}

impl FactorSpec for SelfCollisionArm {
    fn signature(&self) -> Signature {
        Signature::on_position("SelfCollisionArm", self.state)
    }

    fn validate(&self, problem: &Context) -> Result<(), String> {
        let robot = problem
            .robot
            .ok_or("a self-collision factor needs a problem made with Problem::for_robot")?;
        problem.check_state(self.state)?;
        if self.pairs.is_empty() {
            return Err("no sphere pairs".into());
        }
        let spheres = robot.spheres().len();
        if let Some((a, b)) = self
            .pairs
            .iter()
            .find(|(a, b)| a == b || *a >= spheres || *b >= spheres)
        {
            return Err(format!(
                "pair ({a}, {b}): needs two different spheres of the robot's {spheres}"
            ));
        }
        if !self.epsilon.is_finite() {
            return Err(format!("epsilon must be finite, got {}", self.epsilon));
        }
        check_sigma(self.cost_sigma)
    }

    /// One error per pair.
    fn model(&self, problem: &Context, _: &mut Shared) -> Result<Built, String> {
        let noise = Noise::isotropic(self.cost_sigma);
        let model = Model::SelfCollisionArm(OnRobot::new(problem, self)?);
        Ok(Built::new(self.pairs.len(), noise, model))
    }

    #[cfg(feature = "gtsam")]
    fn add_to_graph(&self, graph: &mut Graph, _: &Context) -> Result<(), cxx::Exception> {
        let (a, b): (Vec<usize>, Vec<usize>) = self.pairs.iter().copied().unzip();
        graph
            .builder()
            .add_self_collision(self.state, &a, &b, self.epsilon, self.cost_sigma)
    }
}

impl Evaluate for OnRobot<SelfCollisionArm> {
    fn evaluate(&self, io: Io) -> Result<(), FactorError> {
        let (x, error, jacobians, scratch) = (io.x, io.error, io.jacobians, io.scratch);
        let q = x[0];
        let robot = &*self.robot;
        let Scratch {
            kinematics,
            sphere_centers: centers,
            ..
        } = scratch;
        let frames = kinematics
            .as_mut()
            .ok_or_else(|| {
                FactorError::Values("scratch was made for a problem without a robot".into())
            })?
            .frames_at(robot, q)?;
        let spheres = robot.spheres();
        if centers.len() != spheres.len() {
            return Err(FactorError::Values(
                "scratch was made for a problem with another robot".into(),
            ));
        }
        // Every centre once: a sphere takes part in many pairs.
        for (s, c) in centers.iter_mut().enumerate() {
            *c = robot.sphere_center(frames, s);
        }
        let mut h = jacobians.map(|j| &mut j[0]);
        if let Some(h) = h.as_deref_mut() {
            h.as_mut_slice().fill(0.0);
        }
        for (row, &(a, b)) in self.spec.pairs.iter().enumerate() {
            let (ca, cb) = (&centers[a], &centers[b]);
            let safety = self.spec.epsilon + spheres[a].radius + spheres[b].radius;
            let diff = ca - cb;
            let d = diff.norm();
            if d > safety {
                error[row] = 0.0;
                continue;
            }
            error[row] = safety - d;
            let Some(h) = h.as_deref_mut() else {
                continue;
            };
            if d == 0.0 {
                continue;
            }
            let u = diff / d;
            for (i, column) in robot.point_jacobian_columns(frames, spheres[a].link, ca) {
                h[(row, i)] -= u.dot(&column);
            }
            for (i, column) in robot.point_jacobian_columns(frames, spheres[b].link, cb) {
                h[(row, i)] += u.dot(&column);
            }
        }
        Ok(())
    }
}
