//! URDF robots: the serial chain from a base link to a tip link, its joint limits, and the
//! collision geometry of every link that moves with the chain (docs/robots.md).
//!
//! - Revolute, continuous and prismatic joints between the base and the tip are planned; fixed
//!   joints fold into the next joint's origin (or, past the last movable joint, into the tool
//!   frame). A planar joint first on the chain, at the base link's origin with the plane's normal
//!   along z, is a mobile base: it becomes the joints x, y and θ of [`super::mobile`] (a
//!   `Pose2` to the planners). Floating and spherical joints, and planar ones elsewhere, are
//!   refused.
//! - The base link defaults to the tree's root; the tip link to the only leaf below the base, or
//!   of several leaves the only bare frame (a TCP without geometry).
//! - Every other link below the base rides on the chain link it branches from: links behind
//!   fixed joints, and side branches (fingers) whose movable joints are *held* at a value (the
//!   user's `hold`, the mimicked joint's, else zero clamped into the limits). Their collision
//!   geometry becomes body spheres and exact shapes on that chain link. Geometry that does not
//!   move with the chain (links fixed to the base, links not below it, links below a joint that
//!   cannot be held) is left out with a warning naming it ([`RobotModel::warnings`]).
//! - Spheres come from `<collision>` shapes via [`super::spheres`]; meshes are read by
//!   [`crate::scene::mesh`], their `package://` paths resolved by [`super::package`].
//! - The end effector is the tip link's origin; its orientation is the tool frame's.

use super::collision::{CollisionShape, Geometry};
use super::package::{self, PackageEnv, PackageSearch};
use super::spheres::{self, Sphere};
use super::{
    pose_xyz_rpy, BodySphere, EndEffector, HeldJoint, Joint, JointKind, JointLimits, RobotError,
    RobotModel,
};
use nalgebra::{Isometry3, Vector3};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Which part of the URDF tree becomes the robot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UrdfChainOptions {
    /// The link the chain starts at (its frame is the robot's base); default: the tree's root.
    pub base_link: Option<String>,
    /// The link the chain ends at (the end effector); default: the only leaf below the base, or
    /// of several, the only one that is a bare frame (no visual or collision geometry: a TCP).
    pub tip_link: Option<String>,
    /// Values (rad or m) at which movable joints off the chain (fingers, side branches) are
    /// held, by joint name; a joint not named is held at its mimicked joint's value when it
    /// mimics one, else at zero clamped into its limits.
    pub hold: BTreeMap<String, f64>,
    /// `package://NAME/...` lookups: NAME → the package's folder (`--package NAME=DIR`, a robot
    /// file's `"packages"`), tried before the environment and the URDF's parent folders
    /// ([`super::package`]).
    pub packages: BTreeMap<String, PathBuf>,
    /// `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH` for `package://` lookups; `None` reads this
    /// process's environment ([`PackageEnv::from_process`]) when a mesh is looked up.
    pub package_env: Option<PackageEnv>,
}

fn err(source: &str, reason: impl Into<String>) -> RobotError {
    RobotError::File {
        path: source.to_string(),
        reason: reason.into(),
    }
}

/// Reads a URDF file.
pub fn load_urdf(path: &Path, options: &UrdfChainOptions) -> Result<RobotModel, RobotError> {
    let text = crate::input_file::read_to_string(path)
        .map_err(|e| err(&path.display().to_string(), format!("cannot read: {e}")))?;
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    urdf_from_str(&text, &path.display().to_string(), &dir, options)
}

/// Builds the chain of a URDF document; `source` names it in errors, `mesh_dir` anchors mesh paths.
pub fn urdf_from_str(
    text: &str,
    source: &str,
    mesh_dir: &Path,
    options: &UrdfChainOptions,
) -> Result<RobotModel, RobotError> {
    // urdf-rs's XML layer (RustyXML) panics on some malformed namespace uses instead of failing,
    // e.g. an attribute `:name` under `xmlns="..."` (found by fuzzing, tests/fuzz_regressions/urdf/).
    // The document is only read here, so nothing is left half-changed when it unwinds.
    let parsed = std::panic::catch_unwind(|| urdf_rs::read_from_string(text)).map_err(|_| {
        err(
            source,
            "not a valid URDF: the XML reader gave up on it (malformed XML namespaces?)",
        )
    })?;
    let urdf = parsed.map_err(|e| err(source, format!("not a valid URDF: {e}")))?;
    let links: BTreeSet<&str> = urdf.links.iter().map(|l| l.name.as_str()).collect();
    if links.is_empty() {
        return Err(err(source, "the URDF has no links"));
    }
    // child link -> its joint; a link with two parents is not a tree.
    let mut parent_joint: BTreeMap<&str, &urdf_rs::Joint> = BTreeMap::new();
    for joint in &urdf.joints {
        for end in [&joint.parent.link, &joint.child.link] {
            if !links.contains(end.as_str()) {
                return Err(err(
                    source,
                    format!(
                        "joint {:?} names link {end:?}, which does not exist",
                        joint.name
                    ),
                ));
            }
        }
        if let Some(other) = parent_joint.insert(joint.child.link.as_str(), joint) {
            return Err(err(
                source,
                format!(
                    "link {:?} is the child of joints {:?} and {:?}: not a tree",
                    joint.child.link, other.name, joint.name
                ),
            ));
        }
    }
    let roots: Vec<&str> = links
        .iter()
        .copied()
        .filter(|l| !parent_joint.contains_key(l))
        .collect();
    if roots.is_empty() {
        return Err(err(
            source,
            "every link has a parent: the joints form a loop",
        ));
    }
    // A link the options name (`which` of the chain), if the URDF has it.
    let named_link = |which: &str, name: &str| {
        links.get(name).copied().ok_or_else(|| {
            err(
                source,
                format!(
                    "{which} link {name:?} does not exist (links: {})",
                    join(&links)
                ),
            )
        })
    };
    let base = match &options.base_link {
        Some(b) => named_link("base", b)?,
        None if roots.len() == 1 => roots[0],
        None => {
            return Err(err(
                source,
                format!(
                    "several root links ({}); choose one with --base-link",
                    roots.join(", ")
                ),
            ))
        }
    };
    // The path from a link up to the base, or None if the base is not above it.
    let path_to_base = |link: &str| -> Result<Option<Vec<&urdf_rs::Joint>>, RobotError> {
        let mut chain = Vec::new();
        let mut current = link;
        let mut seen = BTreeSet::new();
        while current != base {
            if !seen.insert(current) {
                return Err(err(
                    source,
                    format!("the joints above link {link:?} form a loop"),
                ));
            }
            match parent_joint.get(current) {
                Some(j) => {
                    chain.push(*j);
                    current = j.parent.link.as_str();
                }
                None => return Ok(None),
            }
        }
        chain.reverse();
        Ok(Some(chain))
    };
    let tip = match &options.tip_link {
        Some(t) => named_link("tip", t)?,
        None => {
            let parents: BTreeSet<&str> =
                urdf.joints.iter().map(|j| j.parent.link.as_str()).collect();
            let mut leaves = Vec::new();
            for l in links.iter().copied().filter(|l| !parents.contains(l)) {
                if path_to_base(l)?.is_some() {
                    leaves.push(l);
                }
            }
            // Several leaves (a hand with fingers and a tool frame): the tool frame, a leaf
            // that is only a frame (no visual, no collision geometry), if exactly one is.
            let frames: Vec<&str> = leaves
                .iter()
                .copied()
                .filter(|l| {
                    urdf.links
                        .iter()
                        .any(|k| k.name == *l && k.visual.is_empty() && k.collision.is_empty())
                })
                .collect();
            match (leaves.as_slice(), frames.as_slice()) {
                ([one], _) | (_, [one]) => *one,
                _ => {
                    return Err(err(
                        source,
                        format!(
                            "links {} are all leaves below {base:?}; choose one with --tip-link",
                            leaves.join(", ")
                        ),
                    ))
                }
            }
        }
    };
    let chain = path_to_base(tip)?.ok_or_else(|| {
        err(
            source,
            format!("tip link {tip:?} is not below base link {base:?}"),
        )
    })?;

    // Walk the chain: movable joints become chain joints; fixed transforms accumulate in `pending`.
    let mut joints = Vec::new();
    let mut lower = Vec::new();
    let mut upper = Vec::new();
    let mut velocity = Vec::new();
    // link name -> (chain link index or None for the base side, transform from that frame).
    let mut attached: BTreeMap<&str, (Option<usize>, Isometry3<f64>)> = BTreeMap::new();
    attached.insert(base, (None, Isometry3::identity()));
    let mut pending = Isometry3::identity();
    let mut planar_base = false;
    for j in &chain {
        let origin = pose_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
        if matches!(j.joint_type, urdf_rs::JointType::Planar) {
            let normal = Vector3::from(j.axis.xyz.0);
            let at_root = joints.is_empty()
                && ((pending * origin).to_homogeneous() - nalgebra::Matrix4::identity()).amax()
                    < 1e-12;
            if !at_root || (normal.normalize() - Vector3::z()).amax() > 1e-9 {
                return Err(err(source, format!("joint {:?} is planar; clamp takes a planar joint only as a mobile base: first on the chain, at the base link's origin (no xyz or rpy), its axis (the plane's normal) along z", j.name)));
            }
            // `<name>_x`, `_y`, `_theta`, moving `<child>_x`, `<child>_y` and the child link.
            for (mut base_joint, axis) in super::mobile::planar_base_joints()
                .into_iter()
                .zip(["x", "y", "theta"])
            {
                base_joint.name = format!("{}_{axis}", j.name);
                base_joint.link_name = match axis {
                    "theta" => j.child.link.clone(),
                    _ => format!("{}_{axis}", j.child.link),
                };
                joints.push(base_joint);
                lower.push(f64::NEG_INFINITY);
                upper.push(f64::INFINITY);
                velocity.push(if j.limit.velocity > 0.0 {
                    j.limit.velocity
                } else {
                    f64::INFINITY
                });
            }
            pending = Isometry3::identity();
            attached.insert(
                j.child.link.as_str(),
                (Some(joints.len() - 1), Isometry3::identity()),
            );
            planar_base = true;
            continue;
        }
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending *= origin;
                let frame = joints.len().checked_sub(1);
                attached.insert(j.child.link.as_str(), (frame, pending));
                continue;
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(err(source, format!("joint {:?} is {other:?}; a serial chain takes revolute, continuous, prismatic and fixed joints", j.name)))
            }
        };
        let axis = Vector3::from(j.axis.xyz.0);
        if !(axis.norm() > 1e-12) {
            return Err(err(source, format!("joint {:?} has a zero axis", j.name)));
        }
        let continuous = matches!(j.joint_type, urdf_rs::JointType::Continuous);
        if !continuous && j.limit.lower > j.limit.upper {
            return Err(err(
                source,
                format!(
                    "joint {:?}: limit lower {} > upper {}",
                    j.name, j.limit.lower, j.limit.upper
                ),
            ));
        }
        // lower = upper (both 0 when <limit> leaves them out) means no position limits.
        let limited = !continuous && j.limit.lower < j.limit.upper;
        lower.push(if limited {
            j.limit.lower
        } else {
            f64::NEG_INFINITY
        });
        upper.push(if limited {
            j.limit.upper
        } else {
            f64::INFINITY
        });
        velocity.push(if j.limit.velocity > 0.0 {
            j.limit.velocity
        } else {
            f64::INFINITY
        });
        joints.push(Joint {
            name: j.name.clone(),
            link_name: j.child.link.clone(),
            kind,
            origin: pending * origin,
            axis,
            offset: 0.0,
            post: Isometry3::identity(),
        });
        pending = Isometry3::identity();
        attached.insert(
            j.child.link.as_str(),
            (Some(joints.len() - 1), Isometry3::identity()),
        );
    }
    if joints.is_empty() {
        return Err(err(
            source,
            format!("no movable joint between {base:?} and {tip:?}"),
        ));
    }
    let (ee_link, ee_frame) = match attached.get(tip) {
        Some((Some(i), t)) => (*i, *t),
        _ => {
            return Err(err(
                source,
                format!("tip link {tip:?} is not moved by any joint"),
            ))
        }
    };

    // Everything else the tree hangs off the chain moves with it: links behind fixed joints, and
    // side branches (fingers, a second tool) whose movable joints are not planned and are held at
    // a fixed value. Their collision geometry rides on the chain link they branch from.
    let planned: BTreeSet<&str> = chain
        .iter()
        .filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .map(|j| j.name.as_str())
        .collect();
    let by_name: BTreeMap<&str, &urdf_rs::Joint> =
        urdf.joints.iter().map(|j| (j.name.as_str(), j)).collect();
    for name in options.hold.keys() {
        match by_name.get(name.as_str()) {
            None => {
                return Err(err(
                    source,
                    format!("--hold names joint {name:?}, which the URDF does not have"),
                ))
            }
            Some(_) if planned.contains(name.as_str()) => {
                return Err(err(
                    source,
                    format!(
                        "--hold names joint {name:?}, which is planned (it lies between {base:?} \
                         and {tip:?}); only joints off the chain are held"
                    ),
                ))
            }
            Some(j) if matches!(j.joint_type, urdf_rs::JointType::Fixed) => {
                return Err(err(
                    source,
                    format!("--hold names joint {name:?}, which is fixed"),
                ))
            }
            Some(_) => {}
        }
    }
    let mut held: Vec<HeldJoint> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    loop {
        let mut grew = false;
        for j in &urdf.joints {
            if attached.contains_key(j.child.link.as_str()) {
                continue;
            }
            let Some(&(frame, t)) = attached.get(j.parent.link.as_str()) else {
                continue;
            };
            let origin = pose_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
            let motion = match j.joint_type {
                urdf_rs::JointType::Fixed => Isometry3::identity(),
                urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic => {
                    let value = match held_value(j, options, &held, &planned, source)? {
                        Some(v) => v,
                        // Its mimicked joint is not held yet: try again on the next pass.
                        None => continue,
                    };
                    held.push(HeldJoint {
                        name: j.name.clone(),
                        value,
                    });
                    joint_motion(j, value)
                        .ok_or_else(|| err(source, format!("joint {:?} has a zero axis", j.name)))?
                }
                ref other => {
                    // The subtree stays out (warned about below with every other link left out).
                    warnings.push(format!(
                        "joint {:?} is {other:?}: clamp cannot hold it, so link {:?} and what \
                         hangs below it are left out of the collision model",
                        j.name, j.child.link
                    ));
                    continue;
                }
            };
            attached.insert(j.child.link.as_str(), (frame, t * origin * motion));
            grew = true;
        }
        if !grew {
            break;
        }
    }
    // A mimic chain that never resolves (a joint mimicking a planned one, or a loop of mimics).
    for j in &urdf.joints {
        let holdable = matches!(
            j.joint_type,
            urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic
        );
        if holdable
            && !attached.contains_key(j.child.link.as_str())
            && attached.contains_key(j.parent.link.as_str())
        {
            return Err(err(
                source,
                format!(
                    "joint {:?} mimics {:?}, which is neither held nor a joint off the chain; \
                     hold it explicitly with --hold {}=VALUE",
                    j.name,
                    j.mimic.as_ref().map_or("", |m| m.joint.as_str()),
                    j.name
                ),
            ));
        }
    }

    let mut body = Vec::new();
    let mut shapes = Vec::new();
    // The URDF link each sphere and shape comes from (it may ride on another chain link), so
    // that allowed self-collision pairs can name hands and fingers.
    let mut sphere_bodies = Vec::new();
    let mut shape_bodies = Vec::new();
    for link in &urdf.links {
        let (frame, to_frame) = match attached.get(link.name.as_str()) {
            Some(&(Some(frame), to_frame)) => (frame, to_frame),
            _ if link.collision.is_empty() => continue,
            Some((None, _)) => {
                warnings.push(format!(
                    "link {:?} does not move with the chain (it is fixed to the base link \
                     {base:?}): its {} collision shape(s) are not part of the robot's collision \
                     model; put what the robot stands on in the scene instead",
                    link.name,
                    link.collision.len()
                ));
                continue;
            }
            _ => {
                warnings.push(format!(
                    "link {:?} is not below the base link {base:?} (or hangs below a joint \
                     clamp cannot hold): its {} collision shape(s) are left out",
                    link.name,
                    link.collision.len()
                ));
                continue;
            }
        };
        for (c, collision) in link.collision.iter().enumerate() {
            let pose = to_frame * pose_xyz_rpy(collision.origin.xyz.0, collision.origin.rpy.0);
            let (covered, geometry) = cover_geometry(
                &collision.geometry,
                &pose,
                mesh_dir,
                source,
                &link.name,
                options,
            )?;
            sphere_bodies.extend(std::iter::repeat_n(link.name.clone(), covered.len()));
            body.extend(covered.into_iter().map(|s: Sphere| BodySphere {
                link: frame,
                center: s.center,
                radius: s.radius,
            }));
            shape_bodies.push(link.name.clone());
            shapes.push(CollisionShape {
                link: frame,
                pose,
                geometry,
                label: format!("link {}, collision {c}", link.name),
            });
        }
    }
    let end_effector = EndEffector {
        link: ee_link,
        point: ee_frame.translation.vector,
        orientation: ee_frame.rotation,
        frame: Some(tip.to_string()),
    };
    // URDF's <limit> has no acceleration; a robot file or --max-acceleration gives it.
    let acceleration = vec![f64::INFINITY; velocity.len()];
    let limits = JointLimits {
        lower,
        upper,
        velocity,
        acceleration,
    };
    RobotModel::new(
        urdf.name.clone(),
        Isometry3::identity(),
        joints,
        body,
        end_effector,
        Some(limits),
        3,
    )
    .and_then(|model| model.with_collision_shapes(shapes))
    .and_then(|model| model.with_body_names(sphere_bodies, shape_bodies))
    .and_then(|model| match planar_base {
        true => model.with_planar_base(),
        false => Ok(model),
    })
    .map(|model| model.with_held_joints(held).with_warnings(warnings))
    .map_err(|e| err(source, e.to_string()))
}

/// The value a joint off the chain is held at: the user's (`hold`), else its mimicked joint's
/// (multiplier · value + offset) once that one is held (`None` until then), else zero clamped
/// into its limits. Values outside the joint's limits are refused.
fn held_value(
    j: &urdf_rs::Joint,
    options: &UrdfChainOptions,
    held: &[HeldJoint],
    planned: &BTreeSet<&str>,
    source: &str,
) -> Result<Option<f64>, RobotError> {
    let continuous = matches!(j.joint_type, urdf_rs::JointType::Continuous);
    let limited = !continuous && j.limit.lower < j.limit.upper;
    let value = if let Some(v) = options.hold.get(&j.name) {
        *v
    } else if let Some(m) = &j.mimic {
        if planned.contains(m.joint.as_str()) {
            return Err(err(
                source,
                format!(
                    "joint {:?} mimics the planned joint {:?}: its links would move with the \
                     plan, which a serial chain cannot express; hold it with --hold {}=VALUE",
                    j.name, m.joint, j.name
                ),
            ));
        }
        match held.iter().find(|h| h.name == m.joint) {
            Some(h) => m.multiplier.unwrap_or(1.0) * h.value + m.offset.unwrap_or(0.0),
            None => return Ok(None),
        }
    } else if limited {
        0.0_f64.clamp(j.limit.lower, j.limit.upper)
    } else {
        0.0
    };
    if !value.is_finite() {
        return Err(err(
            source,
            format!("joint {:?}: held value {value} is not finite", j.name),
        ));
    }
    if limited && !(j.limit.lower..=j.limit.upper).contains(&value) {
        return Err(err(
            source,
            format!(
                "joint {:?}: held value {value} is outside its limits [{}, {}]",
                j.name, j.limit.lower, j.limit.upper
            ),
        ));
    }
    Ok(Some(value))
}

/// The motion of a movable joint at `value`: a rotation about (revolute, continuous) or a
/// translation along (prismatic) its axis; `None` for a zero axis.
fn joint_motion(j: &urdf_rs::Joint, value: f64) -> Option<Isometry3<f64>> {
    let axis = Vector3::from(j.axis.xyz.0);
    let unit = nalgebra::Unit::try_new(axis, 1e-12)?;
    Some(match j.joint_type {
        urdf_rs::JointType::Prismatic => {
            Isometry3::translation(unit.x * value, unit.y * value, unit.z * value)
        }
        _ => Isometry3::from_parts(
            nalgebra::Translation3::identity(),
            nalgebra::UnitQuaternion::from_axis_angle(&unit, value),
        ),
    })
}

fn join(links: &BTreeSet<&str>) -> String {
    links.iter().copied().collect::<Vec<_>>().join(", ")
}

fn cover_geometry(
    geometry: &urdf_rs::Geometry,
    pose: &Isometry3<f64>,
    mesh_dir: &Path,
    source: &str,
    link: &str,
    options: &UrdfChainOptions,
) -> Result<(Vec<Sphere>, Geometry), RobotError> {
    let positive = |what: &str, v: f64| {
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(err(
                source,
                format!("link {link:?}: collision {what} must be finite and > 0, got {v}"),
            ))
        }
    };
    Ok(match geometry {
        urdf_rs::Geometry::Sphere { radius } => {
            let radius = positive("sphere radius", *radius)?;
            (
                spheres::cover_sphere(pose, radius),
                Geometry::Sphere { radius },
            )
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            let radius = positive("cylinder radius", *radius)?;
            let length = positive("cylinder length", *length)?;
            (
                spheres::cover_cylinder(pose, radius, length),
                Geometry::Cylinder { radius, length },
            )
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            let radius = positive("capsule radius", *radius)?;
            let length = positive("capsule length", *length)?;
            (
                spheres::cover_capsule(pose, radius, length),
                Geometry::Capsule { radius, length },
            )
        }
        urdf_rs::Geometry::Box { size } => {
            for v in size.0 {
                positive("box size", v)?;
            }
            (
                spheres::cover_box(pose, size.0),
                Geometry::Box { size: size.0 },
            )
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let file = resolve_mesh(filename, mesh_dir, options).map_err(|tried| {
                err(
                    source,
                    format!(
                        "link {link:?}: mesh {filename:?} not found; looked at: {}",
                        tried.join("; ")
                    ),
                )
            })?;
            let scale = Vector3::from(scale.as_ref().map_or([1.0; 3], |s| s.0));
            // The mesh's error names its file (once) and the format; this adds the link.
            let mut soup = crate::scene::mesh::load_mesh_file(&file)
                .map_err(|e| err(source, format!("link {link:?}: {e}")))?;
            for v in &mut soup.vertices {
                *v = v.component_mul(&scale);
            }
            (
                spheres::cover_mesh(pose, &soup),
                Geometry::Mesh(std::sync::Arc::new(soup)),
            )
        }
    })
}

/// The mesh file a URDF names (`package://`, `file://` or relative to the URDF's folder), or
/// every place looked at ([`super::package`]).
fn resolve_mesh(
    filename: &str,
    urdf_dir: &Path,
    options: &UrdfChainOptions,
) -> Result<PathBuf, Vec<String>> {
    let from_process;
    let env = match &options.package_env {
        Some(env) => env,
        None => {
            from_process = PackageEnv::from_process();
            &from_process
        }
    };
    let search = PackageSearch {
        mapping: &options.packages,
        env,
    };
    package::resolve_mesh_path(filename, urdf_dir, search)
}
