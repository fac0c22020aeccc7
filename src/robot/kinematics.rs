//! Forward kinematics of a [`RobotModel`] with analytic Jacobians: link poses, body-sphere
//! centres, the end-effector position p(q) and the workspace state C(θ) = [p(q); J_p(q) q̇].
//!
//! Velocity kinematics of a point x on link L, with joint i's world axis z_i through o_i:
//! column i of J(x) is z_i × (x − o_i) for a revolute joint, z_i for a prismatic one, and 0 for
//! i > L. Writing ω_i = z_i for revolute and 0 for prismatic joints, moving joint i rotates every
//! later frame by ω_i, so ∂J_j/∂q_i = ω_i × J_j for i ≤ j and ω_j × J_i for i > j. Hence
//! ∂(J q̇)/∂q_i = Σ_{j ≥ i} q̇_j ω_i × J_j + Σ_{j < i} q̇_j ω_j × J_i, which is what
//! `workspace_state` uses for the lower half of ∂C/∂q.

use super::{JointKind, RobotError, RobotModel};
use nalgebra::{DMatrix, DVector, Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

/// Every frame of the chain at one configuration.
#[derive(Clone, Debug)]
pub struct ChainFrames {
    /// T_i, the pose of link frame i in the world.
    pub link_poses: Vec<Isometry3<f64>>,
    /// z_i, joint i's unit motion axis in the world.
    pub axes: Vec<Vector3<f64>>,
    /// o_i, a world point on joint i's axis (the joint frame's origin).
    pub origins: Vec<Vector3<f64>>,
}

/// C(θ) and its Jacobians.
#[derive(Clone, Debug)]
pub struct WorkspaceState {
    /// [p; ṗ], 2k values.
    pub state: DVector<f64>,
    /// ∂C/∂q, 2k × n: [J_p; ∂(J_p q̇)/∂q].
    pub d_q: DMatrix<f64>,
    /// ∂C/∂q̇, 2k × n: [0; J_p].
    pub d_qd: DMatrix<f64>,
}

impl RobotModel {
    /// All frames at configuration `q`.
    pub fn frames(&self, q: &[f64]) -> Result<ChainFrames, RobotError> {
        self.check_dof("configuration", q)?;
        let n = self.dof();
        let mut frames = ChainFrames {
            link_poses: Vec::with_capacity(n),
            axes: Vec::with_capacity(n),
            origins: Vec::with_capacity(n),
        };
        let mut parent = *self.base();
        for (joint, &qi) in self.joints().iter().zip(q) {
            let joint_frame = parent * joint.origin;
            let value = qi + joint.offset;
            let motion = match joint.kind {
                JointKind::Revolute => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&Unit::new_unchecked(joint.axis), value),
                ),
                JointKind::Prismatic => Isometry3::from_parts(
                    Translation3::from(joint.axis * value),
                    UnitQuaternion::identity(),
                ),
            };
            frames.axes.push(joint_frame.rotation * joint.axis);
            frames.origins.push(joint_frame.translation.vector);
            let link = joint_frame * motion * joint.post;
            frames.link_poses.push(link);
            parent = link;
        }
        Ok(frames)
    }

    /// T_i for every link.
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, RobotError> {
        Ok(self.frames(q)?.link_poses)
    }

    /// The world centre of every body sphere.
    pub fn sphere_centers(&self, q: &[f64]) -> Result<Vec<Vector3<f64>>, RobotError> {
        let frames = self.frames(q)?;
        Ok(self
            .spheres()
            .iter()
            .map(|s| frames.link_poses[s.link] * nalgebra::Point3::from(s.center))
            .map(|p| p.coords)
            .collect())
    }

    /// Sphere centres with ∂c_s/∂q (3 × n each).
    pub fn sphere_centers_with_jacobians(
        &self,
        q: &[f64],
    ) -> Result<(Vec<Vector3<f64>>, Vec<DMatrix<f64>>), RobotError> {
        let frames = self.frames(q)?;
        let mut centers = Vec::with_capacity(self.spheres().len());
        let mut jacobians = Vec::with_capacity(self.spheres().len());
        for s in self.spheres() {
            let c = (frames.link_poses[s.link] * nalgebra::Point3::from(s.center)).coords;
            jacobians.push(self.point_jacobian(&frames, s.link, &c));
            centers.push(c);
        }
        Ok((centers, jacobians))
    }

    /// J(x), 3 × n, of the world point `x` rigidly attached to link `link`.
    pub fn point_jacobian(
        &self,
        frames: &ChainFrames,
        link: usize,
        x: &Vector3<f64>,
    ) -> DMatrix<f64> {
        let mut jac = DMatrix::zeros(3, self.dof());
        for i in 0..=link {
            let col = self.joint_column(frames, i, x);
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&col);
        }
        jac
    }

    fn joint_column(&self, frames: &ChainFrames, i: usize, x: &Vector3<f64>) -> Vector3<f64> {
        match self.joints()[i].kind {
            JointKind::Revolute => frames.axes[i].cross(&(x - frames.origins[i])),
            JointKind::Prismatic => frames.axes[i],
        }
    }

    /// ω_i: the world angular velocity per unit q̇_i.
    fn angular_axis(&self, frames: &ChainFrames, i: usize) -> Vector3<f64> {
        match self.joints()[i].kind {
            JointKind::Revolute => frames.axes[i],
            JointKind::Prismatic => Vector3::zeros(),
        }
    }

    /// p(q) (k values) and J_p(q) (k × n) of the end-effector point.
    pub fn end_effector_position(
        &self,
        q: &[f64],
    ) -> Result<(DVector<f64>, DMatrix<f64>), RobotError> {
        let frames = self.frames(q)?;
        let (p, jac) = self.end_effector_from_frames(&frames);
        let k = self.workspace_dim();
        Ok((
            DVector::from_column_slice(&p.as_slice()[..k]),
            jac.rows(0, k).into_owned(),
        ))
    }

    fn end_effector_from_frames(&self, frames: &ChainFrames) -> (Vector3<f64>, DMatrix<f64>) {
        let ee = self.end_effector();
        let p = (frames.link_poses[ee.link] * nalgebra::Point3::from(ee.point)).coords;
        let jac = self.point_jacobian(frames, ee.link, &p);
        (p, jac)
    }

    /// C(θ) = [p(q); J_p(q) q̇] with its Jacobians in q and q̇.
    pub fn workspace_state(&self, q: &[f64], qd: &[f64]) -> Result<WorkspaceState, RobotError> {
        self.check_dof("velocity", qd)?;
        let frames = self.frames(q)?;
        let (p, jac) = self.end_effector_from_frames(&frames);
        let n = self.dof();
        let link = self.end_effector().link;
        let qd_vec = DVector::from_column_slice(qd);
        let pd = &jac * &qd_vec;

        // ∂(J q̇)/∂q_i = Σ_{j ≥ i} q̇_j ω_i × J_j + Σ_{j < i} q̇_j ω_j × J_i (J_j = 0 past the link).
        let columns: Vec<Vector3<f64>> = (0..n)
            .map(|j| jac.fixed_view::<3, 1>(0, j).into_owned())
            .collect();
        let omegas: Vec<Vector3<f64>> = (0..n).map(|i| self.angular_axis(&frames, i)).collect();
        let mut d_pd = DMatrix::zeros(3, n);
        for i in 0..=link {
            let mut later = Vector3::zeros();
            for j in i..=link {
                later += columns[j] * qd[j];
            }
            let mut earlier = Vector3::zeros();
            for j in 0..i {
                earlier += omegas[j] * qd[j];
            }
            let col = omegas[i].cross(&later) + earlier.cross(&columns[i]);
            d_pd.fixed_view_mut::<3, 1>(0, i).copy_from(&col);
        }

        let k = self.workspace_dim();
        let mut state = DVector::zeros(2 * k);
        let mut d_q = DMatrix::zeros(2 * k, n);
        let mut d_qd = DMatrix::zeros(2 * k, n);
        state.rows_mut(0, k).copy_from(&p.rows(0, k));
        state.rows_mut(k, k).copy_from(&pd.rows(0, k));
        d_q.view_mut((0, 0), (k, n)).copy_from(&jac.rows(0, k));
        d_q.view_mut((k, 0), (k, n)).copy_from(&d_pd.rows(0, k));
        d_qd.view_mut((k, 0), (k, n)).copy_from(&jac.rows(0, k));
        Ok(WorkspaceState { state, d_q, d_qd })
    }
}
