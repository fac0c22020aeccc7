//! URDF robots: the serial chain from a base link to a tip link, its joint limits, and body
//! spheres covering the collision geometry of every link that moves with the chain.
//!
//! - Revolute, continuous and prismatic joints become chain joints; fixed joints fold into the
//!   next joint's origin (or, past the last movable joint, into the end-effector point). Floating,
//!   planar and spherical joints are refused.
//! - The base link defaults to the tree's root, the tip link to its only leaf below the base.
//! - Spheres come from `<collision>` shapes via [`super::spheres`] on every link of the chain
//!   and every link rigidly attached to one (through fixed joints only). Links fixed to the base
//!   never move, so their geometry is not part of the robot's spheres. Meshes (binary/ASCII STL
//!   or OBJ) are covered by their scaled bounding box; `package://NAME/rest` is looked up as
//!   `<urdf dir>/../NAME/rest`, `<urdf dir>/NAME/rest`, then `<urdf dir>/rest`.
//! - The end effector is the tip link's origin.

use super::collision::{CollisionShape, Geometry};
use super::spheres::{self, Sphere};
use super::{
    pose_xyz_rpy, BodySphere, EndEffector, Joint, JointKind, JointLimits, RobotError, RobotModel,
};
use nalgebra::{Isometry3, Vector3};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Which part of the URDF tree becomes the robot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UrdfChainOptions {
    /// The link the chain starts at (its frame is the robot's base); default: the tree's root.
    pub base_link: Option<String>,
    /// The link the chain ends at (the end effector); default: the only leaf below the base.
    pub tip_link: Option<String>,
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
    let base = match &options.base_link {
        Some(b) if links.contains(b.as_str()) => b.as_str(),
        Some(b) => {
            return Err(err(
                source,
                format!("base link {b:?} does not exist (links: {})", join(&links)),
            ))
        }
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
        Some(t) if links.contains(t.as_str()) => t.as_str(),
        Some(t) => {
            return Err(err(
                source,
                format!("tip link {t:?} does not exist (links: {})", join(&links)),
            ))
        }
        None => {
            let parents: BTreeSet<&str> =
                urdf.joints.iter().map(|j| j.parent.link.as_str()).collect();
            let mut leaves = Vec::new();
            for l in links.iter().copied().filter(|l| !parents.contains(l)) {
                if path_to_base(l)?.is_some() {
                    leaves.push(l);
                }
            }
            match leaves.as_slice() {
                [one] => *one,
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
    for j in &chain {
        let origin = pose_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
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

    // Links hanging off the chain through fixed joints move with it too.
    loop {
        let mut grew = false;
        for j in &urdf.joints {
            if matches!(j.joint_type, urdf_rs::JointType::Fixed)
                && !attached.contains_key(j.child.link.as_str())
            {
                if let Some(&(frame, t)) = attached.get(j.parent.link.as_str()) {
                    attached.insert(
                        j.child.link.as_str(),
                        (frame, t * pose_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0)),
                    );
                    grew = true;
                }
            }
        }
        if !grew {
            break;
        }
    }

    let mut body = Vec::new();
    let mut shapes = Vec::new();
    for link in &urdf.links {
        let Some(&(Some(frame), to_frame)) = attached.get(link.name.as_str()) else {
            continue;
        };
        for (c, collision) in link.collision.iter().enumerate() {
            let pose = to_frame * pose_xyz_rpy(collision.origin.xyz.0, collision.origin.rpy.0);
            let (covered, geometry) =
                cover_geometry(&collision.geometry, &pose, mesh_dir, source, &link.name)?;
            body.extend(covered.into_iter().map(|s: Sphere| BodySphere {
                link: frame,
                center: s.center,
                radius: s.radius,
            }));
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
    };
    let limits = JointLimits {
        lower,
        upper,
        velocity,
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
    .map_err(|e| err(source, e.to_string()))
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
            let file = resolve_mesh(filename, mesh_dir).map_err(|tried| {
                let tried: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
                err(
                    source,
                    format!(
                        "link {link:?}: mesh {filename:?} not found (looked for {})",
                        tried.join(", ")
                    ),
                )
            })?;
            let scale = Vector3::from(scale.as_ref().map_or([1.0; 3], |s| s.0));
            let mut soup = crate::scene::mesh::load_mesh_file(&file)
                .map_err(|e| err(&file.display().to_string(), e.to_string()))?;
            for v in &mut soup.vertices {
                *v = v.component_mul(&scale);
            }
            let (min, max) = soup_bounds(&soup);
            (
                spheres::cover_mesh_bounds(pose, min, max),
                Geometry::Mesh(std::sync::Arc::new(soup)),
            )
        }
    })
}

/// The mesh file a URDF names, or the paths tried.
fn resolve_mesh(filename: &str, dir: &Path) -> Result<PathBuf, Vec<PathBuf>> {
    let candidates: Vec<PathBuf> = if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        vec![
            dir.join("..").join(package).join(inner),
            dir.join(package).join(inner),
            dir.join(inner),
        ]
    } else if let Some(p) = filename.strip_prefix("file://") {
        vec![PathBuf::from(p)]
    } else {
        vec![dir.join(filename)]
    };
    match candidates.iter().find(|p| p.is_file()) {
        Some(p) => Ok(p.clone()),
        None => Err(candidates),
    }
}

/// Vertex bounds of a triangle soup.
fn soup_bounds(soup: &crate::scene::mesh::TriangleSoup) -> (Vector3<f64>, Vector3<f64>) {
    let init = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    soup.vertices
        .iter()
        .fold(init, |(lo, hi), v| (lo.inf(v), hi.sup(v)))
}
