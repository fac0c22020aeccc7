//! The built-in robots by name. The arms' DH parameters and body spheres are CLAMP's (originally
//! GPMP2's), shipped in `builtin_models.json` (see third_party_notes.md); point robots are chains
//! of prismatic joints along the world axes.

use super::{dh_joints, BodySphere, EndEffector, Joint, JointKind, RobotError, RobotModel};
use nalgebra::{Isometry3, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;

const MODELS_JSON: &str = include_str!("builtin_models.json");

/// Body-sphere radius of the built-in point robots, metres.
pub const POINT_ROBOT_RADIUS: f64 = 0.05;

/// (CLI name, name in builtin_models.json or "" for point robots, one-line description).
pub const BUILTIN_ROBOTS: &[(&str, &str, &str)] = &[
    ("wam", "WAMArm", "Barrett WAM, 7 dof (GPMP2's WAMArm)"),
    ("pr2-arm", "PR2Arm", "PR2 right arm, 7 dof (GPMP2's PR2Arm)"),
    (
        "jaco2",
        "JACO2Arm",
        "Kinova JACO2, 6 dof (CLAMP's JACO2Arm)",
    ),
    ("jaco2-7", "JACO2_7", "Kinova JACO2, 7 dof"),
    (
        "planar-2link",
        "SimpleTwoLinksArm",
        "planar 2-link arm, links 0.5 m (GPMP2's SimpleTwoLinksArm)",
    ),
    (
        "planar-3link",
        "SimpleThreeLinksArm",
        "planar 3-link arm, links 0.5 m (GPMP2's SimpleThreeLinksArm)",
    ),
    ("point2d", "", "point robot in the plane, q = (x, y)"),
    (
        "mobile-base",
        "Pose2MobileBase",
        "planar mobile base, q = (x, y, θ), one sphere r 0.2 m (GPMP2's MobileBaseFactorGraphExample)",
    ),
    (
        "mobile-2link",
        "Pose2MobileArm",
        "2-link arm (0.3 m links) on a 0.4 × 0.2 m planar base, q = (x, y, θ, q1, q2) (GPMP2's generateMobileArm('SimpleTwoLinksArm'))",
    ),
    (
        "mobile-2link-large",
        "2DMobileArm2",
        "2-link arm (1 m links) on a 1.0 × 0.7 m planar base, q = (x, y, θ, q1, q2) (GPMP2's generateMobileArm('2DMobileArm2'))",
    ),
    ("point3d", "", "point robot in space, q = (x, y, z)"),
];

#[derive(Deserialize)]
struct ModelsFile {
    arms: BTreeMap<String, ArmEntry>,
}

#[derive(Deserialize)]
struct ArmEntry {
    dof: usize,
    dh: DhEntry,
    spheres: Vec<SphereEntry>,
    end_effector: Vec<SphereEntry>,
}

#[derive(Deserialize)]
struct DhEntry {
    a: Vec<f64>,
    alpha: Vec<f64>,
    d: Vec<f64>,
    theta_offset: Vec<f64>,
}

#[derive(Deserialize)]
struct SphereEntry {
    link: usize,
    center: [f64; 3],
    radius: f64,
}

/// The built-in robot `name` (see [`BUILTIN_ROBOTS`]), base at the origin.
pub fn builtin(name: &str) -> Result<RobotModel, RobotError> {
    let Some(&(cli_name, model_name, _)) = BUILTIN_ROBOTS
        .iter()
        .find(|(n, m, _)| *n == name || (!m.is_empty() && *m == name))
    else {
        return Err(RobotError::UnknownRobot {
            name: name.to_string(),
            known: BUILTIN_ROBOTS
                .iter()
                .map(|r| r.0)
                .collect::<Vec<_>>()
                .join(", "),
        });
    };
    match cli_name {
        "point2d" => Ok(point_robot(2)),
        "point3d" => Ok(point_robot(3)),
        "mobile-base" | "mobile-2link" | "mobile-2link-large" => mobile(cli_name),
        _ => arm(cli_name, model_name),
    }
}

fn arm(cli_name: &str, model_name: &str) -> Result<RobotModel, RobotError> {
    let corrupt = |reason: String| RobotError::Invalid {
        robot: cli_name.to_string(),
        field: "builtin_models.json".into(),
        reason,
    };
    let models: ModelsFile =
        serde_json::from_str(MODELS_JSON).map_err(|e| corrupt(e.to_string()))?;
    let entry = models
        .arms
        .get(model_name)
        .ok_or_else(|| corrupt(format!("{model_name} missing")))?;
    let dh = &entry.dh;
    if [
        dh.a.len(),
        dh.alpha.len(),
        dh.d.len(),
        dh.theta_offset.len(),
    ]
    .iter()
    .any(|&l| l != entry.dof)
    {
        return Err(corrupt("DH rows do not match dof".into()));
    }
    let joints = dh_joints(&dh.a, &dh.alpha, &dh.d, &dh.theta_offset);
    let spheres = entry
        .spheres
        .iter()
        .map(|s| BodySphere {
            link: s.link,
            center: Vector3::from(s.center),
            radius: s.radius,
        })
        .collect();
    let ee = entry
        .end_effector
        .first()
        .ok_or_else(|| corrupt("no end effector".into()))?;
    let end_effector = EndEffector {
        link: ee.link,
        point: Vector3::from(ee.center),
        orientation: nalgebra::UnitQuaternion::identity(),
        frame: None,
    };
    let planar = cli_name.starts_with("planar");
    RobotModel::new(
        cli_name,
        Isometry3::identity(),
        joints,
        spheres,
        end_effector,
        None,
        if planar { 2 } else { 3 },
    )
}

/// GPMP2's mobile robots, with the geometry of its `MobileBaseFactorGraphExample` and
/// `generateMobileArm` (spheres as (GPMP2 link, centre, radius); link 0 is the base).
fn mobile(cli_name: &str) -> Result<RobotModel, RobotError> {
    use super::mobile::mobile_robot;
    let two_links = |a: f64| super::dh_joints(&[a, a], &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0]);
    let row = |link: usize, x: f64, r: f64| (link, [x, 0.0, 0.0], r);
    match cli_name {
        "mobile-base" => mobile_robot(cli_name, Vec::new(), &[row(0, 0.0, 0.2)], (0, [0.0; 3]), 2),
        "mobile-2link" => {
            let mut spheres = vec![row(0, -0.1, 0.12), row(0, 0.0, 0.12), row(0, 0.1, 0.12)];
            spheres.extend([-0.3, -0.2, -0.1].map(|x| row(1, x, 0.05)));
            spheres.extend([-0.3, -0.2, -0.1, 0.0].map(|x| row(2, x, 0.05)));
            mobile_robot(cli_name, two_links(0.3), &spheres, (2, [0.0; 3]), 2)
        }
        _ => {
            let mut spheres = vec![(0, [0.2, 0.0, 0.0], 0.35), (0, [-0.2, 0.0, 0.0], 0.35)];
            spheres.extend([-0.05, -0.25, -0.45].map(|x| row(1, x, 0.1)));
            spheres.extend([-0.05, -0.25, -0.45, -0.65, -0.85].map(|x| row(2, x, 0.1)));
            mobile_robot(cli_name, two_links(1.0), &spheres, (2, [0.0; 3]), 2)
        }
    }
}

/// A point robot of dimension `dim`: prismatic joints along x, y (, z), one sphere at the point.
pub fn point_robot(dim: usize) -> RobotModel {
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let joints: Vec<Joint> = axes[..dim]
        .iter()
        .zip(["x", "y", "z"])
        .map(|(axis, name)| Joint {
            name: name.to_string(),
            link_name: format!("{name}_link"),
            kind: JointKind::Prismatic,
            origin: Isometry3::identity(),
            axis: *axis,
            offset: 0.0,
            post: Isometry3::identity(),
        })
        .collect();
    let last = dim - 1;
    let spheres = vec![BodySphere {
        link: last,
        center: Vector3::zeros(),
        radius: POINT_ROBOT_RADIUS,
    }];
    let ee = EndEffector {
        link: last,
        point: Vector3::zeros(),
        orientation: nalgebra::UnitQuaternion::identity(),
        frame: None,
    };
    RobotModel::new(
        format!("point{dim}d"),
        Isometry3::identity(),
        joints,
        spheres,
        ee,
        None,
        dim,
    )
    .expect("the point robot model is valid by construction")
}
