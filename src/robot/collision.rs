//! The robot's exact collision geometry, for the pre-execution check (`clamp check`): shapes
//! rigidly attached to link frames. A URDF robot keeps its `<collision>` primitives and meshes as
//! they are written; a robot defined by body spheres (the built-in models, GPMP2's arms) is its
//! spheres. The optimiser never sees these shapes: it works on the spheres that cover them.

use super::{BodySphere, RobotModel};
use crate::scene::mesh::TriangleSoup;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use std::sync::Arc;

/// A collision shape in its own frame: boxes and cylinders are centred on the origin, cylinders
/// and capsules run along z, sizes are full lengths (as in URDF).
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// An axis-aligned box centred on the origin.
    Box {
        /// Full edge lengths along x, y, z (m).
        size: [f64; 3],
    },
    /// A cylinder along z centred on the origin.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length along z (m).
        length: f64,
    },
    /// A cylinder of `length` with hemispherical caps of `radius` beyond its ends.
    Capsule {
        /// Radius of the cylinder and of the caps (m).
        radius: f64,
        /// Length of the cylindrical part along z, caps excluded (m).
        length: f64,
    },
    /// Vertices already scaled into the shape's frame.
    Mesh(Arc<TriangleSoup>),
}

impl Geometry {
    /// The shape's kind in lower case (`"sphere"`, `"box"`, `"cylinder"`, `"capsule"`,
    /// `"mesh"`), for messages and reports.
    pub fn kind(&self) -> &'static str {
        match self {
            Geometry::Sphere { .. } => "sphere",
            Geometry::Box { .. } => "box",
            Geometry::Cylinder { .. } => "cylinder",
            Geometry::Capsule { .. } => "capsule",
            Geometry::Mesh(_) => "mesh",
        }
    }
}

/// A shape attached to link frame `link` at `pose` (link frame ← shape frame).
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionShape {
    /// Index of the link frame the shape rides on, 0-based.
    pub link: usize,
    /// The shape frame's pose in link frame `link` (translations in m).
    pub pose: Isometry3<f64>,
    /// The shape, in its own frame.
    pub geometry: Geometry,
    /// Where it came from, for messages: "link wrist, collision 0" or "sphere 12".
    pub label: String,
}

impl CollisionShape {
    /// Body sphere `index` as a shape (labelled `sphere <index>`), for robots whose spheres are
    /// their geometry.
    pub fn from_sphere(index: usize, sphere: &BodySphere) -> Self {
        CollisionShape {
            link: sphere.link,
            pose: Isometry3::from_parts(
                Translation3::from(sphere.center),
                UnitQuaternion::identity(),
            ),
            geometry: Geometry::Sphere {
                radius: sphere.radius,
            },
            label: format!("sphere {index}"),
        }
    }
}

impl RobotModel {
    /// The exact collision geometry: the URDF's collision shapes when the model has them, its
    /// body spheres otherwise.
    pub fn collision_shapes(&self) -> Vec<CollisionShape> {
        if !self.collision.is_empty() {
            return self.collision.clone();
        }
        self.spheres()
            .iter()
            .enumerate()
            .map(|(i, s)| CollisionShape::from_sphere(i, s))
            .collect()
    }

    /// Whether `collision_shapes` are the model's own shapes rather than its body spheres.
    pub fn has_exact_collision_shapes(&self) -> bool {
        !self.collision.is_empty()
    }

    /// The same robot with exact collision shapes (a URDF's `<collision>` elements).
    pub fn with_collision_shapes(
        mut self,
        shapes: Vec<CollisionShape>,
    ) -> Result<Self, super::RobotError> {
        let n = self.dof();
        for s in &shapes {
            let bad = |reason: String| super::RobotError::Invalid {
                robot: self.name().to_string(),
                field: format!("collision shape {}", s.label),
                reason,
            };
            if s.link >= n {
                return Err(bad(format!("link {} out of range 0..{n}", s.link)));
            }
            let ok = match &s.geometry {
                Geometry::Sphere { radius } => radius.is_finite() && *radius >= 0.0,
                Geometry::Box { size } => size.iter().all(|v| v.is_finite() && *v > 0.0),
                Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => {
                    radius.is_finite() && *radius > 0.0 && length.is_finite() && *length >= 0.0
                }
                Geometry::Mesh(soup) => {
                    !soup.triangles.is_empty()
                        && soup
                            .vertices
                            .iter()
                            .all(|v| v.iter().all(|x| x.is_finite()))
                }
            };
            if !ok {
                return Err(bad(format!(
                    "invalid {} (sizes must be finite and positive; meshes need triangles)",
                    s.geometry.kind()
                )));
            }
        }
        self.collision = shapes;
        self.self_collision.clear_shape_bodies();
        Ok(self)
    }
}
