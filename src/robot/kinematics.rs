//! Forward kinematics of a [`RobotModel`] with analytic Jacobians: link poses, body-sphere
//! centres, the end-effector position p(q) and the workspace state C(θ) = [p(q); J_p(q) q̇].
//!
//! Velocity kinematics of a point x on link L, with joint i's world axis z_i through o_i:
//! column i of J(x) is z_i × (x − o_i) for a revolute joint, z_i for a prismatic one, and 0 for
//! i > L. Writing ω_i = z_i for revolute and 0 for prismatic joints, moving joint i rotates every
//! later frame by ω_i, so ∂J_j/∂q_i = ω_i × J_j for i ≤ j and ω_j × J_i for i > j. Hence
//! ∂(J q̇)/∂q_i = Σ_{j ≥ i} q̇_j ω_i × J_j + Σ_{j < i} q̇_j ω_j × J_i, which is what
//! `workspace_state` uses for the lower half of ∂C/∂q.

use super::{Joint, JointKind, RobotError, RobotModel};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

/// Every frame of the chain at one configuration.
#[derive(Clone, Debug, Default)]
pub struct ChainFrames {
    /// T_i = (R_i, t_i), the pose of link frame i in the world: R_i, one per joint.
    pub rotations: Vec<Matrix3<f64>>,
    /// t_i (m), link frame i's origin in the world, one per joint.
    pub translations: Vec<Vector3<f64>>,
    /// z_i, joint i's unit motion axis in the world.
    pub axes: Vec<Vector3<f64>>,
    /// o_i, a world point on joint i's axis (the joint frame's origin).
    pub origins: Vec<Vector3<f64>>,
}

impl ChainFrames {
    /// T_i as an isometry.
    pub fn link_pose(&self, i: usize) -> Isometry3<f64> {
        let rotation = Rotation3::from_matrix_unchecked(self.rotations[i]);
        Isometry3::from_parts(
            Translation3::from(self.translations[i]),
            UnitQuaternion::from_rotation_matrix(&rotation),
        )
    }

    /// T_i x for a point x in link frame i.
    #[inline]
    pub fn transform_point(&self, i: usize, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotations[i] * x + self.translations[i]
    }

    fn clear(&mut self) {
        self.rotations.clear();
        self.translations.clear();
        self.axes.clear();
        self.origins.clear();
    }

    /// self ← other, without allocating once self has room for other's joints.
    pub fn copy_from(&mut self, other: &ChainFrames) {
        self.clear();
        self.rotations.extend_from_slice(&other.rotations);
        self.translations.extend_from_slice(&other.translations);
        self.axes.extend_from_slice(&other.axes);
        self.origins.extend_from_slice(&other.origins);
    }

    /// Empty frames with room for `n` joints.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            rotations: Vec::with_capacity(n),
            translations: Vec::with_capacity(n),
            axes: Vec::with_capacity(n),
            origins: Vec::with_capacity(n),
        }
    }
}

/// The base and joints of a [`RobotModel`] as rotation matrices and translations, with the
/// products that do not depend on q formed once, so that a joint costs a sine, a cosine and
/// about sixty multiply-adds (composing quaternion isometries cost about three times that).
///
/// A revolute joint about unit axis a turns by R(θ) = I + sin θ K + (1 − cos θ) K², K = [a]×
/// (Rodrigues), so with the post transform (P, p) the link frame is
///   R_i = R_J (P + sin θ KP + (1 − cos θ) K²P),  t_i = R_J (p + sin θ Kp + (1 − cos θ) K²p) + t_J,
/// where (R_J, t_J) = T_{i−1} · origin_i is the joint frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Chain {
    base: (Matrix3<f64>, Vector3<f64>),
    joints: Vec<ChainJoint>,
}

#[derive(Clone, Debug, PartialEq)]
struct ChainJoint {
    kind: JointKind,
    offset: f64,
    axis: Vector3<f64>,
    /// None for the identity (every DH joint).
    origin: Option<(Matrix3<f64>, Vector3<f64>)>,
    post: (Matrix3<f64>, Vector3<f64>),
    /// K P, K² P, K p, K² p (revolute joints).
    k_post: (Matrix3<f64>, Vector3<f64>),
    k2_post: (Matrix3<f64>, Vector3<f64>),
}

fn matrices(t: &Isometry3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    (
        t.rotation.to_rotation_matrix().into_inner(),
        t.translation.vector,
    )
}

impl Chain {
    pub(crate) fn new(base: &Isometry3<f64>, joints: &[Joint]) -> Self {
        let joints = joints
            .iter()
            .map(|j| {
                let post = matrices(&j.post);
                let k = j.axis.cross_matrix();
                let k2 = k * k;
                ChainJoint {
                    kind: j.kind,
                    offset: j.offset,
                    axis: j.axis,
                    origin: (j.origin != Isometry3::identity()).then(|| matrices(&j.origin)),
                    k_post: (k * post.0, k * post.1),
                    k2_post: (k2 * post.0, k2 * post.1),
                    post,
                }
            })
            .collect();
        Self {
            base: matrices(base),
            joints,
        }
    }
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

impl WorkspaceState {
    /// Zeros of the right sizes for `robot`, to be filled by [`RobotModel::workspace_state_into`].
    pub fn zeros(robot: &RobotModel) -> Self {
        let (k, n) = (robot.workspace_dim(), robot.dof());
        Self {
            state: DVector::zeros(2 * k),
            d_q: DMatrix::zeros(2 * k, n),
            d_qd: DMatrix::zeros(2 * k, n),
        }
    }
}

/// Buffers the allocation-free kinematics (`*_into`) reuse: a solver evaluates the kinematics
/// thousands of times per solve, and allocating the frames each time costs more than the math.
///
/// It also remembers the frames of the last two configurations it computed: the factors on one
/// support state (a workspace prior on each side, an obstacle factor) follow each other in a
/// solver's passes and each needs that state's frames. A configuration is recognised by its exact
/// bits, so a remembered result is the one the kinematics would compute again.
#[derive(Clone, Debug)]
pub struct KinematicsScratch {
    frames: FrameCache,
    /// J of the end-effector point, 3 × n.
    jacobian: DMatrix<f64>,
}

/// Two slots, each a configuration and its frames; `recent` is the one used last.
#[derive(Clone, Debug)]
struct FrameCache {
    keys: [Vec<f64>; 2],
    filled: [bool; 2],
    slots: [ChainFrames; 2],
    recent: usize,
}

impl KinematicsScratch {
    /// An empty scratch sized for `robot` (nothing remembered yet).
    pub fn new(robot: &RobotModel) -> Self {
        let n = robot.dof();
        Self {
            frames: FrameCache {
                keys: [vec![0.0; n], vec![0.0; n]],
                filled: [false; 2],
                slots: [ChainFrames::with_capacity(n), ChainFrames::with_capacity(n)],
                recent: 0,
            },
            jacobian: DMatrix::zeros(3, n),
        }
    }

    /// The frames of `robot` at `q`, remembered or computed into this scratch. The scratch must
    /// only ever be used with one robot.
    pub fn frames_at(&mut self, robot: &RobotModel, q: &[f64]) -> Result<&ChainFrames, RobotError> {
        self.frames.at(robot, q)
    }
}

impl FrameCache {
    fn at(&mut self, robot: &RobotModel, q: &[f64]) -> Result<&ChainFrames, RobotError> {
        robot.check_dof("configuration", q)?;
        let same = |key: &[f64]| key.iter().zip(q).all(|(a, b)| a.to_bits() == b.to_bits());
        for slot in [self.recent, 1 - self.recent] {
            if self.filled[slot] && same(&self.keys[slot]) {
                self.recent = slot;
                return Ok(&self.slots[slot]);
            }
        }
        let slot = 1 - self.recent;
        self.filled[slot] = false;
        robot.frames_into(q, &mut self.slots[slot])?;
        self.keys[slot].copy_from_slice(q);
        self.filled[slot] = true;
        self.recent = slot;
        Ok(&self.slots[slot])
    }
}

/// The body spheres' world centres c_s and, for each, ∂c_s/∂q (3 × n), as
/// [`RobotModel::sphere_centers_with_jacobians`] returns them.
pub type SphereCentersWithJacobians = (Vec<Vector3<f64>>, Vec<DMatrix<f64>>);

impl RobotModel {
    /// All frames at configuration `q`.
    pub fn frames(&self, q: &[f64]) -> Result<ChainFrames, RobotError> {
        let mut frames = ChainFrames::default();
        self.frames_into(q, &mut frames)?;
        Ok(frames)
    }

    /// All frames at configuration `q`, written into `frames` (no allocation once its vectors
    /// have room for every joint).
    pub fn frames_into(&self, q: &[f64], frames: &mut ChainFrames) -> Result<(), RobotError> {
        self.check_dof("configuration", q)?;
        frames.clear();
        let (mut rotation, mut translation) = self.chain.base;
        for (joint, &qi) in self.chain.joints.iter().zip(q) {
            // The joint frame T_{i−1} · origin_i.
            if let Some((r, t)) = &joint.origin {
                translation += rotation * t;
                rotation *= r;
            }
            frames.axes.push(rotation * joint.axis);
            frames.origins.push(translation);
            let value = qi + joint.offset;
            let (r, t) = match joint.kind {
                JointKind::Revolute => {
                    let (s, c) = value.sin_cos();
                    let v = 1.0 - c;
                    (
                        joint.post.0 + joint.k_post.0 * s + joint.k2_post.0 * v,
                        joint.post.1 + joint.k_post.1 * s + joint.k2_post.1 * v,
                    )
                }
                JointKind::Prismatic => (joint.post.0, joint.post.1 + joint.axis * value),
            };
            translation += rotation * t;
            rotation *= r;
            frames.rotations.push(rotation);
            frames.translations.push(translation);
        }
        Ok(())
    }

    /// T_i for every link.
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, RobotError> {
        let frames = self.frames(q)?;
        Ok((0..self.dof()).map(|i| frames.link_pose(i)).collect())
    }

    /// The world centre of body sphere `sphere` in `frames`.
    #[inline]
    pub fn sphere_center(&self, frames: &ChainFrames, sphere: usize) -> Vector3<f64> {
        let s = &self.spheres()[sphere];
        frames.transform_point(s.link, &s.center)
    }

    /// The world centre of every body sphere.
    pub fn sphere_centers(&self, q: &[f64]) -> Result<Vec<Vector3<f64>>, RobotError> {
        let frames = self.frames(q)?;
        Ok((0..self.spheres().len())
            .map(|s| self.sphere_center(&frames, s))
            .collect())
    }

    /// Sphere centres with ∂c_s/∂q (3 × n each).
    pub fn sphere_centers_with_jacobians(
        &self,
        q: &[f64],
    ) -> Result<SphereCentersWithJacobians, RobotError> {
        let frames = self.frames(q)?;
        let mut centers = Vec::with_capacity(self.spheres().len());
        let mut jacobians = Vec::with_capacity(self.spheres().len());
        for (i, s) in self.spheres().iter().enumerate() {
            let c = self.sphere_center(&frames, i);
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
        self.point_jacobian_into(frames, link, x, &mut jac);
        jac
    }

    /// J(x) written into `jac` (3 × n).
    pub fn point_jacobian_into(
        &self,
        frames: &ChainFrames,
        link: usize,
        x: &Vector3<f64>,
        jac: &mut DMatrix<f64>,
    ) {
        jac.as_mut_slice().fill(0.0);
        for (i, col) in self.point_jacobian_columns(frames, link, x) {
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&col);
        }
    }

    /// The columns of J(x) that can be non-zero, (i, ∂x/∂q_i) for i = 0..=link, without storing
    /// the matrix: an obstacle factor only needs ∇dᵀ J, and only for spheres in contact.
    pub fn point_jacobian_columns<'a>(
        &'a self,
        frames: &'a ChainFrames,
        link: usize,
        x: &'a Vector3<f64>,
    ) -> impl Iterator<Item = (usize, Vector3<f64>)> + 'a {
        (0..=link).map(move |i| (i, self.joint_column(frames, i, x)))
    }

    #[inline]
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
        let mut scratch = KinematicsScratch::new(self);
        let k = self.workspace_dim();
        let mut p = DVector::zeros(k);
        let mut jac = DMatrix::zeros(k, self.dof());
        self.end_effector_position_into(q, &mut scratch, &mut p, Some(&mut jac))?;
        Ok((p, jac))
    }

    /// p(q) into `p` (k values) and, if asked, J_p(q) into `jac` (k × n).
    pub fn end_effector_position_into(
        &self,
        q: &[f64],
        scratch: &mut KinematicsScratch,
        p: &mut DVector<f64>,
        jac: Option<&mut DMatrix<f64>>,
    ) -> Result<(), RobotError> {
        let frames = scratch.frames.at(self, q)?;
        let point = self.end_effector_point(frames);
        let k = self.workspace_dim();
        p.copy_from(&point.rows(0, k));
        if let Some(jac) = jac {
            let link = self.end_effector().link;
            self.point_jacobian_into(frames, link, &point, &mut scratch.jacobian);
            jac.copy_from(&scratch.jacobian.rows(0, k));
        }
        Ok(())
    }

    /// The end-effector point in `frames`.
    fn end_effector_point(&self, frames: &ChainFrames) -> Vector3<f64> {
        let ee = self.end_effector();
        frames.transform_point(ee.link, &ee.point)
    }

    /// C(θ) = [p(q); J_p(q) q̇] with its Jacobians in q and q̇.
    pub fn workspace_state(&self, q: &[f64], qd: &[f64]) -> Result<WorkspaceState, RobotError> {
        let mut scratch = KinematicsScratch::new(self);
        let mut out = WorkspaceState::zeros(self);
        self.workspace_state_into(q, qd, &mut scratch, &mut out)?;
        Ok(out)
    }

    /// C(θ) and its Jacobians written into `out` (sized by [`WorkspaceState::zeros`]).
    pub fn workspace_state_into(
        &self,
        q: &[f64],
        qd: &[f64],
        scratch: &mut KinematicsScratch,
        out: &mut WorkspaceState,
    ) -> Result<(), RobotError> {
        self.check_dof("velocity", qd)?;
        let frames = scratch.frames.at(self, q)?;
        let jac = &mut scratch.jacobian;
        let p = self.end_effector_point(frames);
        let link = self.end_effector().link;
        self.point_jacobian_into(frames, link, &p, jac);
        let k = self.workspace_dim();
        let column = |j: usize| -> Vector3<f64> { jac.fixed_view::<3, 1>(0, j).into_owned() };

        // ∂(J q̇)/∂q_i = ω_i × Σ_{j ≥ i} q̇_j J_j + (Σ_{j < i} q̇_j ω_j) × J_i (J_j = 0 past the
        // link). The first sum runs down from the link and the second up from the base, so each
        // column costs O(1) rather than O(n).
        out.d_q.as_mut_slice().fill(0.0);
        out.d_qd.as_mut_slice().fill(0.0);
        let mut later = Vector3::zeros();
        for i in (0..=link).rev() {
            later += column(i) * qd[i];
            let col = self.angular_axis(frames, i).cross(&later);
            out.d_q.view_mut((k, i), (k, 1)).copy_from(&col.rows(0, k));
        }
        let mut earlier = Vector3::zeros();
        for (i, &v) in qd.iter().enumerate().take(link + 1) {
            let col = earlier.cross(&column(i));
            let mut target = out.d_q.view_mut((k, i), (k, 1));
            target += col.rows(0, k);
            earlier += self.angular_axis(frames, i) * v;
        }

        let mut pd = Vector3::zeros();
        for (j, &v) in qd.iter().enumerate().take(link + 1) {
            pd += column(j) * v;
        }
        out.state.rows_mut(0, k).copy_from(&p.rows(0, k));
        out.state.rows_mut(k, k).copy_from(&pd.rows(0, k));
        out.d_q
            .view_mut((0, 0), (k, self.dof()))
            .copy_from(&jac.rows(0, k));
        out.d_qd
            .view_mut((k, 0), (k, self.dof()))
            .copy_from(&jac.rows(0, k));
        Ok(())
    }

    /// C(θ) alone into `state` (2k values), for evaluating an error without its Jacobians; the
    /// same operations as [`Self::workspace_state_into`], so the same values to the last bit.
    pub fn workspace_state_value_into(
        &self,
        q: &[f64],
        qd: &[f64],
        scratch: &mut KinematicsScratch,
        state: &mut DVector<f64>,
    ) -> Result<(), RobotError> {
        self.check_dof("velocity", qd)?;
        let frames = scratch.frames.at(self, q)?;
        let p = self.end_effector_point(frames);
        let link = self.end_effector().link;
        let mut pd = Vector3::zeros();
        for (j, &v) in qd.iter().enumerate().take(link + 1) {
            pd += self.joint_column(frames, j, &p) * v;
        }
        let k = self.workspace_dim();
        state.rows_mut(0, k).copy_from(&p.rows(0, k));
        state.rows_mut(k, k).copy_from(&pd.rows(0, k));
        Ok(())
    }
}

/// The tool frame's world pose T(q) = (R, p) and, if asked, its Jacobians: the end-effector point
/// p with the end effector's orientation ([`super::EndEffector::orientation`]) on top of its link
/// frame.
#[derive(Clone, Debug)]
pub struct ToolPose {
    /// R(q), the tool frame's orientation in the world.
    pub rotation: Matrix3<f64>,
    /// p(q), its origin in the world (m): the end-effector point.
    pub position: Vector3<f64>,
    /// ∂ω/∂q (3 × n): the world angular velocity per unit q̇_i, ω_i for i ≤ link, else 0.
    pub angular: DMatrix<f64>,
    /// ∂p/∂q (3 × n).
    pub linear: DMatrix<f64>,
}

impl ToolPose {
    /// Identity and zeros sized for `robot`, to be filled by [`RobotModel::tool_pose_into`].
    pub fn zeros(robot: &RobotModel) -> Self {
        Self {
            rotation: Matrix3::identity(),
            position: Vector3::zeros(),
            angular: DMatrix::zeros(3, robot.dof()),
            linear: DMatrix::zeros(3, robot.dof()),
        }
    }
}

impl RobotModel {
    /// T(q) of the tool frame with its world Jacobians (a perturbation dq turns R into
    /// Exp([ω dq]×) R and moves p by J_p dq, with ω = `angular`, J_p = `linear`).
    pub fn tool_pose(&self, q: &[f64]) -> Result<ToolPose, RobotError> {
        let mut scratch = KinematicsScratch::new(self);
        let mut out = ToolPose::zeros(self);
        self.tool_pose_into(q, &mut scratch, &mut out, true)?;
        Ok(out)
    }

    /// [`Self::tool_pose`] into `out` (Jacobians 3 × n), the Jacobians only `with_jacobians`.
    pub fn tool_pose_into(
        &self,
        q: &[f64],
        scratch: &mut KinematicsScratch,
        out: &mut ToolPose,
        with_jacobians: bool,
    ) -> Result<(), RobotError> {
        let frames = scratch.frames.at(self, q)?;
        let ee = self.end_effector();
        out.rotation = frames.rotations[ee.link] * ee.orientation.to_rotation_matrix().into_inner();
        out.position = self.end_effector_point(frames);
        if with_jacobians {
            self.point_jacobian_into(frames, ee.link, &out.position, &mut out.linear);
            out.angular.as_mut_slice().fill(0.0);
            for i in 0..=ee.link {
                let w = self.angular_axis(frames, i);
                out.angular.fixed_view_mut::<3, 1>(0, i).copy_from(&w);
            }
        }
        Ok(())
    }
}
