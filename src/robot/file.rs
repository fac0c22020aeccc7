//! Robot files (JSON) and the `--robot` argument: a built-in name, a robot file or a URDF.
//!
//! A robot file describes the chain either by GPMP2 DH rows or by URDF-like joints:
//! ```json
//! {"name": "my-arm",
//!  "base": {"xyz": [0, 0, 0], "rpy": [0, 0, 0]},
//!  "dh": {"a": [0.5, 0.5], "alpha": [0, 0], "d": [0, 0], "theta_offset": [0, 0]},
//!  "joints": [{"name": "j1", "type": "revolute", "xyz": [0, 0, 0.1], "rpy": [0, 0, 0],
//!              "axis": [0, 0, 1], "offset": 0}],
//!  "spheres": [{"link": 0, "center": [-0.25, 0, 0], "radius": 0.05}],
//!  "end_effector": {"link": 1, "point": [0, 0, 0]},
//!  "limits": {"lower": [-3, -3], "upper": [3, 3], "velocity": [2, 2]},
//!  "workspace_dim": 3}
//! ```
//! Exactly one of `dh` and `joints`. A sphere's (and the end effector's) `link` is a 0-based
//! index or a joint name. Or a URDF by reference: `{"urdf": "arm.urdf", "base_link": "base",
//! "tip_link": "tool0", "hold": {"finger_joint1": 0.02}, "spheres": [...]}` (paths relative to
//! the robot file); `hold` sets the values of joints off the chain (docs/robots.md), `spheres`
//! replaces the spheres generated from the URDF's collision geometry, and
//! `"packages": {"my_robot_description": "../my_robot_description"}` says where the URDF's
//! `package://NAME/...` meshes are (folders relative to the robot file; `--package` overrides).
//!
//! `"mobile_base": true` puts a `dh` or `joints` chain on a planar mobile base (GPMP2's
//! `Pose2MobileArm`, [`super::mobile`]): the configuration becomes (x, y, θ, arm…), `base` is the
//! arm's mount on the base (GPMP2's `base_T_arm`), a sphere's or the end effector's `link` 0 (or
//! `"base"`) is the base and k the arm's link k, as in GPMP2's sphere tables, and `limits` lists
//! the arm's joints only, or 3 + n values with the base's first (the planners leave x, y and θ
//! unbounded). A URDF's mobile base is a planar joint at its root (docs/mobile.md).
//!
//! Either kind may list link pairs that never need a self-collision check,
//! `"allowed_collisions": [["link_a", "link_b"], ...]`, and name an SRDF whose
//! `<disable_collisions>` join them, `"srdf": "arm.srdf"` (see [`super::self_collision`]).

use super::urdf::{self, UrdfChainOptions};
use super::{
    builtin, dh_joints, pose_xyz_rpy, BodySphere, EndEffector, Joint, JointKind, JointLimits,
    RobotError, RobotModel,
};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: Option<String>,
    base: Option<PoseEntry>,
    dh: Option<DhEntry>,
    joints: Option<Vec<JointEntry>>,
    urdf: Option<String>,
    base_link: Option<String>,
    tip_link: Option<String>,
    /// Joints off the URDF chain held at these values (see `UrdfChainOptions::hold`).
    hold: Option<std::collections::BTreeMap<String, f64>>,
    /// `package://NAME/...` lookups of the URDF's meshes: NAME → folder, relative to the robot
    /// file (see `UrdfChainOptions::packages`).
    packages: Option<std::collections::BTreeMap<String, String>>,
    spheres: Option<Vec<SphereEntry>>,
    /// Link-name pairs never checked for self-collision (robot::self_collision).
    allowed_collisions: Option<Vec<[String; 2]>>,
    /// An SRDF whose `<disable_collisions>` pairs join `allowed_collisions`.
    srdf: Option<String>,
    end_effector: Option<EndEffectorEntry>,
    limits: Option<LimitsEntry>,
    workspace_dim: Option<usize>,
    /// The chain (`dh` or `joints`) is an arm on a planar mobile base: GPMP2's
    /// `Pose2MobileArm` (robot::mobile). `base` is then the arm's mount on the base.
    mobile_base: Option<bool>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct PoseEntry {
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhEntry {
    a: Vec<f64>,
    alpha: Vec<f64>,
    d: Vec<f64>,
    theta_offset: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointEntry {
    name: Option<String>,
    #[serde(rename = "type")]
    kind: JointKind,
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
    axis: Option<[f64; 3]>,
    #[serde(default)]
    offset: f64,
}

#[derive(Deserialize, Clone)]
#[serde(untagged)]
enum LinkRef {
    Index(usize),
    Name(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereEntry {
    link: LinkRef,
    center: [f64; 3],
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EndEffectorEntry {
    link: LinkRef,
    #[serde(default)]
    point: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsEntry {
    lower: Option<Vec<f64>>,
    upper: Option<Vec<f64>>,
    velocity: Option<Vec<f64>>,
    acceleration: Option<Vec<f64>>,
}

fn file_err(path: &Path, reason: impl Into<String>) -> RobotError {
    RobotError::File {
        path: path.display().to_string(),
        reason: reason.into(),
    }
}

/// Resolves `--robot`: a built-in name, a `.json` robot file or a `.urdf` (chain from
/// `urdf_options`; for robot files the file's own fields).
pub fn load_robot(spec: &str, urdf_options: &UrdfChainOptions) -> Result<RobotModel, RobotError> {
    let path = Path::new(spec);
    let lower = spec.to_ascii_lowercase();
    if lower.ends_with(".urdf") || lower.ends_with(".xml") {
        return urdf::load_urdf(path, urdf_options);
    }
    if lower.ends_with(".json") || path.exists() {
        return load_robot_file_with(path, urdf_options);
    }
    builtin::builtin(spec)
}

/// Reads a robot file.
pub fn load_robot_file(path: &Path) -> Result<RobotModel, RobotError> {
    load_robot_file_with(path, &UrdfChainOptions::default())
}

/// Reads a robot file; for one that references a URDF, `overrides`' held joints (the CLI's
/// `--hold`) take precedence over the file's.
pub fn load_robot_file_with(
    path: &Path,
    overrides: &UrdfChainOptions,
) -> Result<RobotModel, RobotError> {
    let text = crate::input_file::read_to_string(path)
        .map_err(|e| file_err(path, format!("cannot read: {e}")))?;
    let file: RobotFile = parse(&text, path)?;
    robot_from_file(path, file, overrides)
}

fn parse(text: &str, path: &Path) -> Result<RobotFile, RobotError> {
    serde_json::from_str(text).map_err(|e| {
        file_err(
            path,
            format!("line {}, column {}: {e}", e.line(), e.column()),
        )
    })
}

/// Parses robot-file JSON held in memory; `path` names it in errors, gives the default name and
/// anchors a referenced `"urdf"`.
pub fn robot_from_json(text: &str, path: &Path) -> Result<RobotModel, RobotError> {
    robot_from_file(path, parse(text, path)?, &UrdfChainOptions::default())
}

fn robot_from_file(
    path: &Path,
    f: RobotFile,
    overrides: &UrdfChainOptions,
) -> Result<RobotModel, RobotError> {
    let name = f.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "robot".into())
    });
    if let Some(urdf_path) = &f.urdf {
        if f.dh.is_some() || f.joints.is_some() {
            return Err(file_err(
                path,
                "give one of \"urdf\", \"dh\" and \"joints\", not several",
            ));
        }
        if f.mobile_base.is_some() {
            return Err(file_err(
                path,
                "\"mobile_base\" applies to \"dh\" and \"joints\"; a URDF's mobile base is a planar joint at its root (docs/mobile.md)",
            ));
        }
        let full = path.parent().unwrap_or(Path::new(".")).join(urdf_path);
        let mut hold = f.hold.clone().unwrap_or_default();
        hold.extend(overrides.hold.iter().map(|(k, v)| (k.clone(), *v)));
        // The file's package folders (relative to it), then the CLI's `--package`, which win.
        let here = path.parent().unwrap_or(Path::new("."));
        let mut packages: std::collections::BTreeMap<String, std::path::PathBuf> = f
            .packages
            .iter()
            .flatten()
            .map(|(name, dir)| (name.clone(), here.join(dir)))
            .collect();
        packages.extend(overrides.packages.clone());
        let options = UrdfChainOptions {
            base_link: f.base_link.clone(),
            tip_link: f.tip_link.clone(),
            hold,
            packages,
            ..overrides.clone()
        };
        let mut robot = urdf::load_urdf(&full, &options)?;
        if let Some(base) = &f.base {
            let placed = pose_xyz_rpy(base.xyz, base.rpy) * robot.base();
            robot = robot.with_base(placed);
        }
        if let Some(spheres) = &f.spheres {
            let names: Vec<String> = robot.joints().iter().map(|j| j.name.clone()).collect();
            let links = robot.link_names();
            let spheres = convert_spheres(path, spheres, &names, Some(&links))?;
            robot = robot.with_spheres(spheres)?;
        }
        return with_allowed_collisions(path, &f, robot);
    }
    let joints: Vec<Joint> = match (&f.dh, &f.joints) {
        (Some(dh), None) => {
            let n = dh.a.len();
            let theta = dh.theta_offset.clone().unwrap_or_else(|| vec![0.0; n]);
            for (field, len) in [
                ("dh.alpha", dh.alpha.len()),
                ("dh.d", dh.d.len()),
                ("dh.theta_offset", theta.len()),
            ] {
                if len != n {
                    return Err(file_err(
                        path,
                        format!("{field} has {len} values, dh.a has {n}"),
                    ));
                }
            }
            dh_joints(&dh.a, &dh.alpha, &dh.d, &theta)
        }
        (None, Some(joints)) => joints
            .iter()
            .enumerate()
            .map(|(i, j)| Joint {
                name: j.name.clone().unwrap_or_else(|| format!("joint{}", i + 1)),
                link_name: format!("link{}", i + 1),
                kind: j.kind,
                origin: pose_xyz_rpy(j.xyz, j.rpy),
                axis: Vector3::from(j.axis.unwrap_or([0.0, 0.0, 1.0])),
                offset: j.offset,
                post: Isometry3::identity(),
            })
            .collect(),
        _ => {
            return Err(file_err(
                path,
                "give exactly one of \"dh\", \"joints\" and \"urdf\"",
            ))
        }
    };
    if f.mobile_base == Some(true) {
        return mobile_from_file(path, &f, name, joints);
    }
    if f.base_link.is_some() || f.tip_link.is_some() || f.hold.is_some() || f.packages.is_some() {
        return Err(file_err(
            path,
            "\"base_link\", \"tip_link\", \"hold\" and \"packages\" only apply with \"urdf\"",
        ));
    }
    let n = joints.len();
    let names: Vec<String> = joints.iter().map(|j| j.name.clone()).collect();
    let spheres = convert_spheres(path, f.spheres.as_deref().unwrap_or(&[]), &names, None)?;
    let end_effector = match &f.end_effector {
        Some(e) => EndEffector {
            link: resolve_link(path, &e.link, &names, None)?,
            point: Vector3::from(e.point),
            orientation: UnitQuaternion::identity(),
            frame: None,
        },
        None => EndEffector {
            link: n.saturating_sub(1),
            point: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            frame: None,
        },
    };
    let limits = f.limits.as_ref().map(|l| JointLimits {
        lower: l
            .lower
            .clone()
            .unwrap_or_else(|| vec![f64::NEG_INFINITY; n]),
        upper: l.upper.clone().unwrap_or_else(|| vec![f64::INFINITY; n]),
        velocity: l.velocity.clone().unwrap_or_else(|| vec![f64::INFINITY; n]),
        acceleration: l
            .acceleration
            .clone()
            .unwrap_or_else(|| vec![f64::INFINITY; n]),
    });
    let base = f
        .base
        .as_ref()
        .map_or(Isometry3::identity(), |b| pose_xyz_rpy(b.xyz, b.rpy));
    RobotModel::new(
        name,
        base,
        joints,
        spheres,
        end_effector,
        limits,
        f.workspace_dim.unwrap_or(3),
    )
    .map_err(|e| file_err(path, e.to_string()))
    .and_then(|robot| with_allowed_collisions(path, &f, robot))
}

/// A robot file's chain `arm` on a planar mobile base (`"mobile_base": true`).
fn mobile_from_file(
    path: &Path,
    f: &RobotFile,
    name: String,
    mut arm: Vec<Joint>,
) -> Result<RobotModel, RobotError> {
    use super::mobile::BASE_DOF;
    if f.allowed_collisions.is_some() || f.srdf.is_some() {
        return Err(file_err(
            path,
            "\"allowed_collisions\" and \"srdf\" are not supported with \"mobile_base\" yet",
        ));
    }
    if let (Some(mount), Some(first)) = (&f.base, arm.first_mut()) {
        first.origin = pose_xyz_rpy(mount.xyz, mount.rpy) * first.origin;
    }
    // GPMP2's link numbering: 0 (or "base") is the base, k the arm's link k.
    let mut names = vec!["base".to_string()];
    names.extend(arm.iter().map(|j| j.name.clone()));
    let to_chain = |k: usize| k + BASE_DOF - 1;
    let spheres = convert_spheres(path, f.spheres.as_deref().unwrap_or(&[]), &names, None)?
        .into_iter()
        .map(|s| BodySphere {
            link: to_chain(s.link),
            ..s
        })
        .collect();
    let n = arm.len();
    let ee_link = match &f.end_effector {
        Some(e) => resolve_link(path, &e.link, &names, None)?,
        None => n,
    };
    let ee_point = f.end_effector.as_ref().map_or([0.0; 3], |e| e.point);
    let total = n + BASE_DOF;
    let limit = |v: &Option<Vec<f64>>, what: &str, none: f64| -> Result<Vec<f64>, RobotError> {
        match v {
            None => Ok(vec![none; total]),
            Some(v) if v.len() == total => Ok(v.clone()),
            Some(v) if v.len() == n => Ok([vec![none; BASE_DOF], v.clone()].concat()),
            Some(v) => Err(file_err(
                path,
                format!(
                    "limits.{what} has {} values: give the arm's {n} joints, or 3 + {n} with the base's x, y and θ first",
                    v.len()
                ),
            )),
        }
    };
    let limits = match &f.limits {
        None => None,
        Some(l) => Some(JointLimits {
            lower: limit(&l.lower, "lower", f64::NEG_INFINITY)?,
            upper: limit(&l.upper, "upper", f64::INFINITY)?,
            velocity: limit(&l.velocity, "velocity", f64::INFINITY)?,
            acceleration: limit(&l.acceleration, "acceleration", f64::INFINITY)?,
        }),
    };
    let mut joints = super::mobile::planar_base_joints();
    joints.append(&mut arm);
    RobotModel::new(
        name,
        Isometry3::identity(),
        joints,
        spheres,
        EndEffector {
            link: to_chain(ee_link),
            point: Vector3::from(ee_point),
            orientation: UnitQuaternion::identity(),
            frame: None,
        },
        limits,
        f.workspace_dim.unwrap_or(3),
    )
    .and_then(RobotModel::with_planar_base)
    .map_err(|e| file_err(path, e.to_string()))
}

/// `robot` with the file's allowed self-collision pairs, its own and its SRDF's (a path relative
/// to the file). The file's pairs must name the robot's links; an SRDF describes a whole robot,
/// so its pairs naming links the model does not have (the base, other branches) are kept but
/// never match.
fn with_allowed_collisions(
    path: &Path,
    f: &RobotFile,
    robot: RobotModel,
) -> Result<RobotModel, RobotError> {
    if f.allowed_collisions.is_none() && f.srdf.is_none() {
        return Ok(robot);
    }
    let known = robot.body_names();
    let mut pairs = Vec::new();
    for [a, b] in f.allowed_collisions.iter().flatten() {
        if let Some(name) = [a, b].into_iter().find(|n| !known.contains(n.as_str())) {
            let known: Vec<&str> = known.iter().copied().collect();
            return Err(file_err(
                path,
                format!(
                    "allowed_collisions: {name:?} is not a link of robot {} (its links: {})",
                    robot.name(),
                    known.join(", ")
                ),
            ));
        }
        pairs.push((a.clone(), b.clone()));
    }
    if let Some(srdf) = &f.srdf {
        let full = path.parent().unwrap_or(Path::new(".")).join(srdf);
        pairs.extend(super::self_collision::load_srdf(&full)?);
    }
    Ok(robot.with_allowed_collisions(pairs))
}

fn resolve_link(
    path: &Path,
    link: &LinkRef,
    joint_names: &[String],
    link_names: Option<&[String]>,
) -> Result<usize, RobotError> {
    match link {
        LinkRef::Index(i) => Ok(*i),
        LinkRef::Name(name) => joint_names
            .iter()
            .position(|n| n == name)
            .or_else(|| link_names.and_then(|l| l.iter().position(|n| n == name)))
            .ok_or_else(|| {
                file_err(
                    path,
                    format!(
                        "link {name:?} is not a link of this robot (links: {})",
                        link_names.unwrap_or(joint_names).join(", ")
                    ),
                )
            }),
    }
}

fn convert_spheres(
    path: &Path,
    spheres: &[SphereEntry],
    joint_names: &[String],
    link_names: Option<&[String]>,
) -> Result<Vec<BodySphere>, RobotError> {
    spheres
        .iter()
        .map(|s| {
            Ok(BodySphere {
                link: resolve_link(path, &s.link, joint_names, link_names)?,
                center: Vector3::from(s.center),
                radius: s.radius,
            })
        })
        .collect()
}
