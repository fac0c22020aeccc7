//! Mobile robots: a planar base (x, y, θ), alone or carrying an arm, as GPMP2's
//! `Pose2MobileBase` and `Pose2MobileArm`.
//!
//! A mobile robot is an ordinary chain whose first three joints are the base: a prismatic joint
//! along world x, one along world y and a revolute joint about z, all at the world origin. Its
//! configuration is therefore q = (x, y, θ, arm…), GPMP2's `Pose2Vector` flattened, and every
//! kinematics, collision and plotting routine of a chain serves it unchanged. A trajectory keeps
//! q̇ = dq/dt, the time derivative of those coordinates, like any other robot's, so that
//! interpolation, retiming, export and the checks read it as they read an arm's.
//!
//! The planners see the base the way GPMP2 does (docs/mobile.md): its position variable is a
//! Pose2, moved by GTSAM's retraction p · Pose2(δ) ([`super::pose2`]), and its velocity variable
//! is the base's body-frame twist (vx, vy, ω). The two velocity forms convert exactly at a state:
//! (ẋ, ẏ) = R(θ) (vx, vy), θ̇ = ω ([`body_to_world`], [`world_to_body`]); a Jacobian with respect
//! to q becomes one with respect to the tangent δ by M(θ) = blockdiag(R(θ), 1, I)
//! ([`to_tangent_jacobian`]).

use super::pose2::{rotation, wrap_angle, Pose2};
use super::{BodySphere, EndEffector, Joint, JointKind, RobotError, RobotModel};
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, Isometry3, Vector3};

/// The number of configuration entries the base takes: x, y, θ.
pub const BASE_DOF: usize = 3;

/// The three joints of a planar base: `base_x`, `base_y` (prismatic, m) and `base_theta`
/// (revolute about z, rad), moving link frames `base_x_link`, `base_y_link` and `base_link`.
pub fn planar_base_joints() -> Vec<Joint> {
    let joint = |name: &str, link: &str, kind, axis| Joint {
        name: name.to_string(),
        link_name: link.to_string(),
        kind,
        origin: Isometry3::identity(),
        axis,
        offset: 0.0,
        post: Isometry3::identity(),
    };
    vec![
        joint("base_x", "base_x_link", JointKind::Prismatic, Vector3::x()),
        joint("base_y", "base_y_link", JointKind::Prismatic, Vector3::y()),
        joint("base_theta", "base_link", JointKind::Revolute, Vector3::z()),
    ]
}

/// Whether `robot`'s chain starts with a planar base: the robot's base at the world origin, then
/// joints 0, 1 prismatic along x and y and joint 2 revolute about z, each with identity origin
/// and post transforms and no offset. The C++ twin is `clamp::checkPlanarBase`.
pub fn check_planar_base(robot: &RobotModel) -> Result<(), RobotError> {
    let bad = |field: String, reason: &str| {
        RobotError::Invalid {
        robot: robot.name().to_string(),
        field,
        reason: format!("{reason}; a planar mobile base is joints x (prismatic along x), y (prismatic along y) and θ (revolute about z), first in the chain, at the world origin"),
    }
    };
    if robot.dof() < BASE_DOF {
        return Err(bad("joints".into(), "fewer than three joints"));
    }
    let identity =
        |t: &Isometry3<f64>| (t.to_homogeneous() - nalgebra::Matrix4::identity()).amax() < 1e-12;
    if !identity(robot.base()) {
        return Err(bad(
            "base".into(),
            "the chain's base pose is not the identity",
        ));
    }
    let expected = [
        (JointKind::Prismatic, Vector3::x()),
        (JointKind::Prismatic, Vector3::y()),
        (JointKind::Revolute, Vector3::z()),
    ];
    for (i, (j, (kind, axis))) in robot.joints().iter().zip(expected).enumerate() {
        let field = format!("joint {i} ({})", j.name);
        if j.kind != kind || (j.axis - axis).amax() > 1e-12 {
            return Err(bad(field, "wrong kind or axis"));
        }
        if !identity(&j.origin) || !identity(&j.post) || j.offset != 0.0 {
            return Err(bad(field, "has an origin, post transform or offset"));
        }
    }
    Ok(())
}

/// A mobile robot: the planar base, then `arm` (DH or URDF joints; the first one's `origin` is
/// the arm's mount on the base, GPMP2's `base_T_arm`). `spheres` use GPMP2's link numbering: 0 is
/// the base, k ≥ 1 arm link k; so does `end_effector.link`.
pub fn mobile_robot(
    name: &str,
    arm: Vec<Joint>,
    spheres: &[(usize, [f64; 3], f64)],
    end_effector: (usize, [f64; 3]),
    workspace_dim: usize,
) -> Result<RobotModel, RobotError> {
    let mut joints = planar_base_joints();
    joints.extend(arm);
    // GPMP2's link 0 is the base frame, our link frame 2 (after θ); arm link k is frame k + 2.
    let link = |k: usize| k + BASE_DOF - 1;
    let spheres = spheres
        .iter()
        .map(|&(k, c, r)| BodySphere {
            link: link(k),
            center: Vector3::from(c),
            radius: r,
        })
        .collect();
    let end_effector = EndEffector {
        link: link(end_effector.0),
        point: Vector3::from(end_effector.1),
        orientation: nalgebra::UnitQuaternion::identity(),
        frame: None,
    };
    RobotModel::new(
        name,
        Isometry3::identity(),
        joints,
        spheres,
        end_effector,
        None,
        workspace_dim,
    )?
    .with_planar_base()
}

/// The base's world velocity (ẋ, ẏ, θ̇) of body twist (vx, vy, ω) at heading `theta`, in place;
/// the arm's rates after the first three entries are the same in both forms.
pub fn body_to_world(theta: f64, v: &mut [f64]) {
    let w = rotation(theta) * nalgebra::Vector2::new(v[0], v[1]);
    v[0] = w.x;
    v[1] = w.y;
}

/// The inverse of [`body_to_world`]: the body twist of world rates (ẋ, ẏ, θ̇), in place.
pub fn world_to_body(theta: f64, v: &mut [f64]) {
    let b = rotation(theta).transpose() * nalgebra::Vector2::new(v[0], v[1]);
    v[0] = b.x;
    v[1] = b.y;
}

/// J·M(θ), in place: a Jacobian with respect to q = (x, y, θ, …) made one with respect to the
/// tangent δ of the base's Pose2 (p ⊕ δ = p · Pose2(δ)), whose x and y move along the body axes.
pub fn to_tangent_jacobian(theta: f64, jacobian: &mut DMatrix<f64>) {
    let (s, c) = theta.sin_cos();
    for r in 0..jacobian.nrows() {
        let (jx, jy) = (jacobian[(r, 0)], jacobian[(r, 1)]);
        jacobian[(r, 0)] = c * jx + s * jy;
        jacobian[(r, 1)] = -s * jx + c * jy;
    }
}

/// q ← q ⊕ δ: the base by GTSAM's Pose2 retraction (θ kept in (−π, π]), the arm additively.
pub fn retract(q: &mut [f64], delta: &[f64]) {
    let p = Pose2::from_slice(q).retract(&delta[..BASE_DOF]);
    q[0] = p.x;
    q[1] = p.y;
    q[2] = p.theta;
    for (a, d) in q[BASE_DOF..].iter_mut().zip(&delta[BASE_DOF..]) {
        *a += d;
    }
}

/// `theta` moved by whole turns to lie within π of `reference`: applied state by state (each
/// against the one before, the first against the start the user gave), it makes a solver's
/// headings, reported in (−π, π], continuous in time, so the trajectory never jumps by 2π.
pub fn unwrap_heading(reference: f64, theta: f64) -> f64 {
    reference + wrap_angle(theta - reference)
}

/// A mobile robot's trajectory as the planners' variables: the same positions, and each
/// state's velocity as the base's body twist (GPMP2's), not dq/dt ([`world_to_body`]).
pub fn to_solver_variables(trajectory: &Trajectory) -> Trajectory {
    let mut variables = trajectory.clone();
    for (q, v) in variables
        .positions
        .iter()
        .zip(variables.velocities.iter_mut())
    {
        world_to_body(q[2], v.as_mut_slice());
    }
    variables
}

/// The inverse of [`to_solver_variables`] for a solver's answer: velocities back to dq/dt, and
/// the headings, which a solver reports in (−π, π], made continuous from `start_heading` on
/// ([`unwrap_heading`]).
pub fn from_solver_variables(mut variables: Trajectory, start_heading: f64) -> Trajectory {
    let mut previous = start_heading;
    for (q, v) in variables
        .positions
        .iter_mut()
        .zip(variables.velocities.iter_mut())
    {
        body_to_world(q[2], v.as_mut_slice());
        q[2] = unwrap_heading(previous, q[2]);
        previous = q[2];
    }
    variables
}
