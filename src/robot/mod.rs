//! Robots: serial chains of revolute and prismatic joints with body spheres for collision
//! checking and one end-effector point whose workspace state the learned prior scores.
//!
//! One representation serves every source: a DH arm in GPMP2's convention, a URDF chain and a
//! point robot (a chain of prismatic joints along x, y (, z)) all become a [`RobotModel`], so the
//! kinematics in [`kinematics`] (and their C++ twin in `include/clamp/kinematics/RobotModel.h`)
//! are written once.
//!
//! Joint i moves link frame i:
//! `T_i = T_{i-1} · origin_i · Motion_i(q_i + offset_i) · post_i`, with `T_{-1}` the base pose and
//! Motion a rotation about (revolute) or translation along (prismatic) the unit `axis_i`, given
//! in the frame `T_{-1}·origin_i`. A GPMP2 DH row (a, α, d, θ) is `origin = I`, `axis = z`,
//! `offset = θ`, `post = Tz(d)·Tx(a)·Rx(α)`; a URDF joint is `origin = <origin xyz rpy>`, its
//! axis, `post = I`.

pub mod builtin;
pub mod collision;
#[cfg(feature = "gtsam")]
pub mod cpp;
pub mod file;
pub mod fk_report;
pub mod kinematics;
pub mod lie;
pub mod limits;
pub mod mobile;
pub mod package;
pub mod pose2;
pub mod self_collision;
pub mod spheres;
pub mod urdf;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Why a robot could not be found, read or assembled, or a joint vector does not fit it.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum RobotError {
    /// A name that is not one of the built-in robots ([`builtin::BUILTIN_ROBOTS`]).
    #[error("unknown robot {name:?}; built-in robots are: {known}")]
    UnknownRobot {
        /// The name asked for.
        name: String,
        /// The built-in robots' names, comma-separated.
        known: String,
    },
    /// A model that fails [`RobotModel::new`]'s checks (or a shape's, a self-collision pair's).
    #[error("robot {robot}: {field}: {reason}")]
    Invalid {
        /// The robot's name.
        robot: String,
        /// The part at fault, e.g. `joint 2 (elbow)`, `sphere 4`, `limits.upper`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A robot file (robot JSON, URDF, SRDF) that cannot be read or understood; a URDF mesh
    /// that cannot be found or read is reported under the URDF, naming the link.
    #[error("{path}: {reason}")]
    File {
        /// The file's path (or, for a URDF given as text, its source name).
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An error from the C++ kinematics (`include/clamp/kinematics/RobotModel.h`), its message.
    #[error("C++ kinematics: {0}")]
    Cpp(String),
    /// A per-joint vector whose length is not the robot's number of joints.
    #[error("robot {robot}: {what} has {got} values, the robot has {expected} joints")]
    Dimension {
        /// The robot's name.
        robot: String,
        /// What the vector is, e.g. `"configuration"`, `"--conf"`.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The robot's number of joints (its [`RobotModel::dof`]).
        expected: usize,
    },
}

/// How a joint moves: a rotation about its axis (q in rad) or a translation along it (q in m).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// A rotation by q (rad) about the axis.
    Revolute,
    /// A translation by q (m) along the axis.
    Prismatic,
}

/// One movable joint of the chain (see the module documentation for the transform it applies).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name (URDF joint name; `joint<i>` for DH arms, `x`, `y`, `z` for a point
    /// robot), for messages and reports.
    pub name: String,
    /// Name of the link frame this joint moves (URDF child link; `link<i>` for DH arms).
    pub link_name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Fixed transform from the previous link frame to the joint frame.
    pub origin: Isometry3<f64>,
    /// Unit motion axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Added to q before the motion (DH θ offset).
    pub offset: f64,
    /// Fixed transform after the motion, into this joint's link frame.
    pub post: Isometry3<f64>,
}

/// A collision sphere rigidly attached to link frame `link`.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySphere {
    /// Index of the link frame (= of the joint that moves it), 0-based.
    pub link: usize,
    /// Centre in link frame `link` (m).
    pub center: Vector3<f64>,
    /// Radius (m), ≥ 0.
    pub radius: f64,
}

/// The robot point whose workspace state [p; ṗ] the skill describes.
#[derive(Clone, Debug, PartialEq)]
pub struct EndEffector {
    /// Index of the link frame the point is attached to, 0-based.
    pub link: usize,
    /// The point in link frame `link` (m).
    pub point: Vector3<f64>,
    /// The tool frame's orientation in link frame `link` (a URDF tip link's, through the fixed
    /// joints after the last movable one); reported by `fk`, not used by the skill.
    pub orientation: UnitQuaternion<f64>,
    /// The tool frame's name (a URDF's tip link); `None`: the link frame's own name.
    pub frame: Option<String>,
}

/// A movable joint that is not planned (a finger, a side branch off the chain), held at `value`
/// (rad or m): the links below it ride rigidly on the chain link it branches from.
#[derive(Clone, Debug, PartialEq)]
pub struct HeldJoint {
    /// The joint's name in the description.
    pub name: String,
    /// The value it is held at (rad for a revolute joint, m for a prismatic one).
    pub value: f64,
}

/// Per-joint position, velocity and acceleration limits; ±∞ where a joint has none.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest position of each joint (rad or m), one per joint.
    pub lower: Vec<f64>,
    /// Highest position of each joint (rad or m), one per joint.
    pub upper: Vec<f64>,
    /// Largest speed |q̇| of each joint (rad/s or m/s), > 0, one per joint.
    pub velocity: Vec<f64>,
    /// Largest |q̈| of each joint (rad/s² or m/s²), > 0, one per joint. URDF has no field for it
    /// (MoveIt keeps it in joint_limits.yaml); robot files give it as `limits.acceleration`.
    /// Only retiming and the pre-execution check use it: the planners' factors bound position
    /// and velocity.
    pub acceleration: Vec<f64>,
}

impl JointLimits {
    /// No limit on any of `n` joints.
    pub fn unlimited(n: usize) -> Self {
        JointLimits {
            lower: vec![f64::NEG_INFINITY; n],
            upper: vec![f64::INFINITY; n],
            velocity: vec![f64::INFINITY; n],
            acceleration: vec![f64::INFINITY; n],
        }
    }
}

/// Limits fit for `n` joints: one entry per joint in each list, no NaN, lower ≤ upper, velocity
/// and acceleration limits > 0.
fn check_limits(name: &str, n: usize, limits: &JointLimits) -> Result<(), RobotError> {
    let bad = |field: String, reason: String| RobotError::Invalid {
        robot: name.to_string(),
        field,
        reason,
    };
    for (what, v) in [
        ("lower", &limits.lower),
        ("upper", &limits.upper),
        ("velocity", &limits.velocity),
        ("acceleration", &limits.acceleration),
    ] {
        if v.len() != n {
            return Err(bad(
                format!("limits.{what}"),
                format!("{} values for {n} joints", v.len()),
            ));
        }
        if v.iter().any(|x| x.is_nan()) {
            return Err(bad(format!("limits.{what}"), "NaN".into()));
        }
    }
    for i in 0..n {
        if limits.lower[i] > limits.upper[i] {
            return Err(bad(
                format!("limits of joint {i}"),
                format!("lower {} > upper {}", limits.lower[i], limits.upper[i]),
            ));
        }
        if limits.velocity[i] <= 0.0 {
            return Err(bad(
                format!("limits.velocity of joint {i}"),
                "must be > 0".into(),
            ));
        }
        if limits.acceleration[i] <= 0.0 {
            return Err(bad(
                format!("limits.acceleration of joint {i}"),
                "must be > 0".into(),
            ));
        }
    }
    Ok(())
}

/// A checked robot: base pose, joint chain, body spheres, end effector, limits and, for URDF
/// robots, exact collision shapes and a self-collision model. Built by [`RobotModel::new`] or by
/// the loaders ([`builtin`], [`mod@file`], [`urdf`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RobotModel {
    name: String,
    base: Isometry3<f64>,
    joints: Vec<Joint>,
    spheres: Vec<BodySphere>,
    end_effector: EndEffector,
    limits: JointLimits,
    workspace_dim: usize,
    /// Exact collision shapes (from a URDF); empty when the spheres are the geometry.
    collision: Vec<collision::CollisionShape>,
    /// Allowed self-collision pairs and the bodies of spheres and shapes ([`self_collision`]).
    self_collision: self_collision::SelfCollisionModel,
    /// Joints of the description that are not planned, and the values they are held at.
    held: Vec<HeldJoint>,
    /// What of the description the model leaves out or could not honour, for the user.
    warnings: Vec<String>,
    /// Whether the first three joints are a planar mobile base (x, y, θ) whose pose the
    /// planners treat as a Pose2 ([`mobile`]).
    planar_base: bool,
    /// The base and joints as matrices, for the forward kinematics (derived from the above).
    chain: kinematics::Chain,
}

impl RobotModel {
    /// Checks and assembles a model. `limits` of `None` means unlimited joints;
    /// `workspace_dim` is 2 for planar robots (the end effector's x, y) or 3.
    pub fn new(
        name: impl Into<String>,
        base: Isometry3<f64>,
        joints: Vec<Joint>,
        spheres: Vec<BodySphere>,
        end_effector: EndEffector,
        limits: Option<JointLimits>,
        workspace_dim: usize,
    ) -> Result<Self, RobotError> {
        let name = name.into();
        let bad = |field: String, reason: String| RobotError::Invalid {
            robot: name.clone(),
            field,
            reason,
        };
        let n = joints.len();
        if n == 0 {
            return Err(bad(
                "joints".into(),
                "a robot needs at least one joint".into(),
            ));
        }
        if !(workspace_dim == 2 || workspace_dim == 3) {
            return Err(bad(
                "workspace_dim".into(),
                format!("must be 2 or 3, got {workspace_dim}"),
            ));
        }
        if !isometry_is_finite(&base) {
            return Err(bad("base".into(), "non-finite pose".into()));
        }
        let mut joints = joints;
        for (i, j) in joints.iter_mut().enumerate() {
            let field = format!("joint {i} ({})", j.name);
            if !isometry_is_finite(&j.origin)
                || !isometry_is_finite(&j.post)
                || !j.offset.is_finite()
            {
                return Err(bad(
                    field,
                    "non-finite origin, offset or post transform".into(),
                ));
            }
            let norm = j.axis.norm();
            if !(norm.is_finite() && norm > 1e-12) {
                return Err(bad(
                    field,
                    format!("axis {:?} has no direction", j.axis.as_slice()),
                ));
            }
            j.axis /= norm;
        }
        for (s, sphere) in spheres.iter().enumerate() {
            let field = format!("sphere {s}");
            if sphere.link >= n {
                return Err(bad(
                    field,
                    format!("link {} out of range 0..{n}", sphere.link),
                ));
            }
            if !(sphere.radius >= 0.0 && sphere.radius.is_finite()) {
                return Err(bad(
                    field,
                    format!("radius must be finite and >= 0, got {}", sphere.radius),
                ));
            }
            if sphere.center.iter().any(|v| !v.is_finite()) {
                return Err(bad(field, "non-finite centre".into()));
            }
        }
        if end_effector.link >= n {
            return Err(bad(
                "end_effector".into(),
                format!("link {} out of range 0..{n}", end_effector.link),
            ));
        }
        if end_effector.point.iter().any(|v| !v.is_finite()) {
            return Err(bad("end_effector".into(), "non-finite point".into()));
        }
        let limits = limits.unwrap_or_else(|| JointLimits::unlimited(n));
        check_limits(&name, n, &limits)?;
        let chain = kinematics::Chain::new(&base, &joints);
        Ok(Self {
            name,
            base,
            joints,
            spheres,
            end_effector,
            limits,
            workspace_dim,
            collision: Vec::new(),
            self_collision: Default::default(),
            held: Vec::new(),
            warnings: Vec::new(),
            planar_base: false,
            chain,
        })
    }

    /// The robot's name (a built-in robot's, or the file's), for messages and reports.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The number of planned joints n (held joints not counted).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// The world pose of the chain's base, `T_{-1}`.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.base
    }
    /// The planned joints, base to tip; joint i moves link frame i.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The body spheres, the collision model of the obstacle and self-collision factors.
    pub fn spheres(&self) -> &[BodySphere] {
        &self.spheres
    }
    /// The point whose workspace state the skill describes.
    pub fn end_effector(&self) -> &EndEffector {
        &self.end_effector
    }
    /// Position and velocity limits, one entry per joint (±∞ where there is none).
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }
    /// The joints of the description that are not planned, at the values they are held at.
    pub fn held_joints(&self) -> &[HeldJoint] {
        &self.held
    }
    /// What of the robot's description this model leaves out (collision geometry that does not
    /// move with the chain, joints it cannot hold); the CLI prints these as warnings.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// The same robot with other joint limits (e.g. a controller's velocity and acceleration
    /// limits in place of the description's), checked as [`RobotModel::new`] checks them.
    pub fn with_limits(mut self, limits: JointLimits) -> Result<Self, RobotError> {
        check_limits(&self.name, self.dof(), &limits)?;
        self.limits = limits;
        Ok(self)
    }
    /// Whether the robot stands on a planar mobile base: its first three joints are x, y and θ
    /// ([`RobotModel::with_planar_base`]).
    pub fn planar_base(&self) -> bool {
        self.planar_base
    }
    /// The same robot with its first three joints marked as a planar mobile base, after
    /// checking that they are one ([`mobile::check_planar_base`]): the planners then give the
    /// base a Pose2 variable and its velocity as a body twist (docs/mobile.md).
    pub fn with_planar_base(mut self) -> Result<Self, RobotError> {
        mobile::check_planar_base(&self)?;
        self.planar_base = true;
        Ok(self)
    }
    /// The same robot with the joints it holds recorded.
    pub fn with_held_joints(mut self, held: Vec<HeldJoint>) -> Self {
        self.held = held;
        self
    }
    /// The same robot with `warnings` added to its own.
    pub fn with_warnings(mut self, warnings: Vec<String>) -> Self {
        self.warnings.extend(warnings);
        self
    }
    /// The name of every link frame, in joint order.
    pub fn link_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.link_name.clone()).collect()
    }

    /// An upper bound on how far the end effector can get from the first joint's origin, with
    /// that origin in the world: the sum of the chain's segment lengths up to the end-effector
    /// point (rotations keep lengths). `None` when a prismatic joint makes the reach depend on
    /// its travel.
    pub fn reach_bound(&self) -> Option<(Vector3<f64>, f64)> {
        let first = self.joints.first()?;
        let link = self.end_effector.link;
        let chain = &self.joints[..=link.min(self.joints.len() - 1)];
        if chain.iter().any(|j| j.kind == JointKind::Prismatic) {
            return None;
        }
        let origin = (self.base * first.origin).translation.vector;
        let segments: f64 = chain
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let before = if i == 0 {
                    0.0
                } else {
                    j.origin.translation.vector.norm()
                };
                before + j.post.translation.vector.norm()
            })
            .sum();
        Some((origin, segments + self.end_effector.point.norm()))
    }

    /// An upper bound on how far any part of the robot (every body sphere, whole, and the end
    /// effector) gets from the first joint's origin, with that origin in the world: for each,
    /// the chain's segment lengths up to its link plus its offset from that link (and radius).
    /// `None` when a prismatic joint makes it depend on the joint's travel.
    pub fn body_reach_bound(&self) -> Option<(Vector3<f64>, f64)> {
        let (origin, ee_reach) = self.reach_bound()?;
        if self.joints.iter().any(|j| j.kind == JointKind::Prismatic) {
            return None;
        }
        // to_link[i]: the segment lengths from the first joint's origin to link frame i.
        let mut to_link = Vec::with_capacity(self.joints.len());
        let mut sum = 0.0;
        for (i, j) in self.joints.iter().enumerate() {
            if i > 0 {
                sum += j.origin.translation.vector.norm();
            }
            sum += j.post.translation.vector.norm();
            to_link.push(sum);
        }
        let spheres = self
            .spheres
            .iter()
            .map(|s| to_link[s.link] + s.center.norm() + s.radius)
            .fold(0.0, f64::max);
        Some((origin, ee_reach.max(spheres)))
    }

    /// k: 2 for planar robots, 3 otherwise.
    pub fn workspace_dim(&self) -> usize {
        self.workspace_dim
    }

    /// The same robot with another base pose.
    pub fn with_base(mut self, base: Isometry3<f64>) -> Self {
        self.base = base;
        self.chain = kinematics::Chain::new(&self.base, &self.joints);
        self
    }

    /// The same robot with other body spheres (e.g. a hand-made collision model).
    pub fn with_spheres(self, spheres: Vec<BodySphere>) -> Result<Self, RobotError> {
        let limits = Some(self.limits.clone());
        let collision = self.collision;
        let self_collision = self.self_collision.without_sphere_bodies();
        let (held, warnings) = (self.held, self.warnings);
        let mut model = Self::new(
            self.name,
            self.base,
            self.joints,
            spheres,
            self.end_effector,
            limits,
            self.workspace_dim,
        )?;
        model.collision = collision;
        model.self_collision = self_collision;
        model.held = held;
        model.warnings = warnings;
        Ok(model)
    }

    /// Moves each joint value into its position limits (a no-op for joints without).
    pub fn clamp_into_limits(&self, q: &mut nalgebra::DVector<f64>) {
        for (j, v) in q.iter_mut().enumerate().take(self.dof()) {
            *v = v.clamp(self.limits.lower[j], self.limits.upper[j]);
        }
    }

    /// The IK seed when the user gives none: every joint at zero, or, where zero is not at least
    /// 5 % of the joint's range inside its limits, at that distance inside the nearer limit
    /// (a seed on a limit would make the first IK steps push against it).
    pub fn default_seed(&self) -> nalgebra::DVector<f64> {
        let l = &self.limits;
        nalgebra::DVector::from_iterator(
            self.dof(),
            (0..self.dof()).map(|j| {
                let (lo, hi) = (l.lower[j], l.upper[j]);
                let inset = if (hi - lo).is_finite() {
                    0.05 * (hi - lo)
                } else {
                    0.0
                };
                let (lo, hi) = (lo + inset, hi - inset);
                if lo <= hi {
                    0.0_f64.clamp(lo, hi)
                } else {
                    0.5 * (l.lower[j] + l.upper[j])
                }
            }),
        )
    }

    /// Fails unless `values` has one entry per joint.
    pub fn check_dof(&self, what: &'static str, values: &[f64]) -> Result<(), RobotError> {
        if values.len() != self.dof() {
            return Err(RobotError::Dimension {
                robot: self.name.clone(),
                what,
                got: values.len(),
                expected: self.dof(),
            });
        }
        Ok(())
    }
}

fn isometry_is_finite(t: &Isometry3<f64>) -> bool {
    t.translation
        .vector
        .iter()
        .chain(t.rotation.coords.iter())
        .all(|v| v.is_finite())
}

/// A pose from a translation and URDF roll-pitch-yaw (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
pub fn pose_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// GPMP2's DH link transform after the joint rotation: Tz(d)·Tx(a)·Rx(α).
pub fn dh_post(a: f64, alpha: f64, d: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(0.0, 0.0, d), UnitQuaternion::identity())
        * Isometry3::from_parts(
            Translation3::new(a, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
        )
}

/// Revolute joints from one row of DH parameters each (GPMP2's `Arm`).
pub fn dh_joints(a: &[f64], alpha: &[f64], d: &[f64], theta_offset: &[f64]) -> Vec<Joint> {
    (0..a.len())
        .map(|i| Joint {
            name: format!("joint{}", i + 1),
            link_name: format!("link{}", i + 1),
            kind: JointKind::Revolute,
            origin: Isometry3::identity(),
            axis: Vector3::z(),
            offset: theta_offset[i],
            post: dh_post(a[i], alpha[i], d[i]),
        })
        .collect()
}
