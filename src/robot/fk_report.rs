//! What `clamp fk` reports of a robot at one configuration ([`FkReport`]): every link frame's
//! origin, the joints held off the chain, every body sphere's centre, the tool frame's pose and
//! the end-effector position (and velocity). The CLI prints it as a table or as JSON; the Python
//! package returns the same JSON as a dict, so both read it from here.

use super::{RobotError, RobotModel};
use nalgebra::Isometry3;

/// A body sphere's world centre.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SphereReport {
    /// The index of the link frame it rides on.
    pub link: usize,
    /// That link frame's name.
    pub link_name: String,
    /// The centre in the world, metres.
    pub center: [f64; 3],
    /// The radius, metres.
    pub radius: f64,
}

/// A link frame's origin in the world.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LinkReport {
    /// The link frame's name.
    pub name: String,
    /// The joint that moves it.
    pub joint: String,
    /// Its origin in the world, metres.
    pub origin: [f64; 3],
}

/// A joint held off the chain, and its value.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HeldReport {
    /// The joint's name.
    pub joint: String,
    /// The value it is held at (rad or m).
    pub value: f64,
}

/// The tool frame (the end-effector point with the tip link's orientation) in the world.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ToolPose {
    /// The tool frame's name (a URDF's tip link, else the end effector's link frame).
    pub link: String,
    /// Its position, metres.
    pub position: [f64; 3],
    /// Unit quaternion, scalar last: [x, y, z, w].
    pub quaternion_xyzw: [f64; 4],
    /// URDF roll, pitch, yaw (R = Rz(yaw)·Ry(pitch)·Rx(roll)), rad.
    pub rpy: [f64; 3],
}

impl ToolPose {
    /// The tool frame of `robot` given its link poses (from [`RobotModel::link_poses`]).
    fn from_link_poses(robot: &RobotModel, poses: &[Isometry3<f64>]) -> Self {
        let ee = robot.end_effector();
        let tool = poses[ee.link] * Isometry3::from_parts(ee.point.into(), ee.orientation);
        let (roll, pitch, yaw) = tool.rotation.euler_angles();
        let q = tool.rotation.coords;
        ToolPose {
            link: ee
                .frame
                .clone()
                .unwrap_or_else(|| robot.joints()[ee.link].link_name.clone()),
            position: tool.translation.vector.into(),
            quaternion_xyzw: [q.x, q.y, q.z, q.w],
            rpy: [roll, pitch, yaw],
        }
    }

    /// The tool frame of `robot` at configuration `q`.
    pub fn at(robot: &RobotModel, q: &[f64]) -> Result<Self, RobotError> {
        Ok(Self::from_link_poses(robot, &robot.link_poses(q)?))
    }
}

/// Forward kinematics at one configuration, as `clamp fk` reports it (its JSON is this struct).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FkReport {
    /// The robot's name.
    pub robot: String,
    /// Its number of planned joints.
    pub dof: usize,
    /// Every link frame, base to tip.
    pub links: Vec<LinkReport>,
    /// The joints held off the chain.
    pub held_joints: Vec<HeldReport>,
    /// Every body sphere.
    pub spheres: Vec<SphereReport>,
    /// The tool frame.
    pub tool: ToolPose,
    /// The end-effector point, k values (2 for a planar robot), metres.
    pub end_effector_position: Vec<f64>,
    /// J_p(q) q̇, k values, m/s, when joint velocities were given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_effector_velocity: Option<Vec<f64>>,
}

impl FkReport {
    /// The report of `robot` at `q` and, if given, joint velocities `qd`; `what` names `q` and
    /// `qd` in the error for a vector of the wrong length (as `("--conf", "--vel")`).
    pub fn new(
        robot: &RobotModel,
        q: &[f64],
        qd: Option<&[f64]>,
        what: (&'static str, &'static str),
    ) -> Result<Self, RobotError> {
        robot.check_dof(what.0, q)?;
        if let Some(v) = qd {
            robot.check_dof(what.1, v)?;
        }
        let poses = robot.link_poses(q)?;
        let centers = robot.sphere_centers(q)?;
        let (p, _) = robot.end_effector_position(q)?;
        let k = robot.workspace_dim();
        let velocity = match qd {
            Some(v) => Some(
                robot
                    .workspace_state(q, v)?
                    .state
                    .rows(k, k)
                    .iter()
                    .copied()
                    .collect(),
            ),
            None => None,
        };
        let names = robot.link_names();
        Ok(FkReport {
            robot: robot.name().to_string(),
            dof: robot.dof(),
            links: poses
                .iter()
                .zip(robot.joints())
                .map(|(t, j)| LinkReport {
                    name: j.link_name.clone(),
                    joint: j.name.clone(),
                    origin: t.translation.vector.into(),
                })
                .collect(),
            held_joints: robot
                .held_joints()
                .iter()
                .map(|h| HeldReport {
                    joint: h.name.clone(),
                    value: h.value,
                })
                .collect(),
            spheres: robot
                .spheres()
                .iter()
                .zip(&centers)
                .map(|(s, c)| SphereReport {
                    link: s.link,
                    link_name: names[s.link].clone(),
                    center: (*c).into(),
                    radius: s.radius,
                })
                .collect(),
            tool: ToolPose::from_link_poses(robot, &poses),
            end_effector_position: p.iter().copied().collect(),
            end_effector_velocity: velocity,
        })
    }
}
