//! The FCL engine of the collision check: `clamp::FclWorld` (`include/clamp/collision/`)
//! through a `cxx` bridge (`cpp/bridge/collision.*`). Every C++ exception comes back as
//! [`CheckError::Cpp`].

use super::collision::{planar_needs_spheres, DistanceEngine, SceneObstacle};
use super::CheckError;
use crate::robot::collision::{CollisionShape, Geometry};
use crate::scene::primitives::{Primitive, Primitive2};
use crate::scene::scene::Obstacle;
use cxx::UniquePtr;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::ffi::collision as ffi;

// The bridge's shape kinds (cpp/bridge/collision.h).
const SPHERE: u8 = 0;
const BOX: u8 = 1;
const CYLINDER: u8 = 2;
const CAPSULE: u8 = 3;
const CIRCLE: u8 = 4;
const RECTANGLE: u8 = 5;

fn cpp_err(e: cxx::Exception) -> CheckError {
    CheckError::Cpp(e.what().to_string())
}

fn pose7(iso: &Isometry3<f64>) -> [f64; 7] {
    let t = iso.translation.vector;
    let q = iso.rotation.coords; // i, j, k, w
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

fn flatten(vertices: &[Vector3<f64>]) -> Vec<f64> {
    vertices.iter().flat_map(|v| [v.x, v.y, v.z]).collect()
}

fn flatten_triangles(triangles: &[[u32; 3]]) -> Vec<u32> {
    triangles.iter().flatten().copied().collect()
}

/// The robot's shapes and the scene's obstacles, copied into an FCL world.
pub struct FclEngine {
    world: UniquePtr<ffi::Collision>,
    planar: bool,
}

impl FclEngine {
    /// `planar`: the scene is 2D, so body spheres are circles in the plane.
    pub fn new(
        shapes: &[CollisionShape],
        obstacles: &[SceneObstacle],
        planar: bool,
    ) -> Result<Self, CheckError> {
        let mut world = ffi::new_collision();
        for s in shapes {
            let w = world.pin_mut();
            match &s.geometry {
                Geometry::Sphere { radius } => {
                    let kind = if planar { CIRCLE } else { SPHERE };
                    w.add_robot_primitive(kind, *radius, 0.0, 0.0)
                }
                _ if planar => return Err(planar_needs_spheres(s)),
                Geometry::Box { size } => w.add_robot_primitive(BOX, size[0], size[1], size[2]),
                Geometry::Cylinder { radius, length } => {
                    w.add_robot_primitive(CYLINDER, *radius, *length, 0.0)
                }
                Geometry::Capsule { radius, length } => {
                    w.add_robot_primitive(CAPSULE, *radius, *length, 0.0)
                }
                Geometry::Mesh(soup) => w.add_robot_mesh(
                    &flatten(&soup.vertices),
                    &flatten_triangles(&soup.triangles),
                ),
            }
            .map_err(cpp_err)?;
        }
        for o in obstacles {
            let w = world.pin_mut();
            match o {
                SceneObstacle::Spatial(Obstacle::Primitive(p)) => {
                    let pose = pose7(&p.pose());
                    match *p {
                        Primitive::Box { half, .. } => {
                            let size = half * 2.0;
                            w.add_obstacle_primitive(BOX, &pose, size.x, size.y, size.z)
                        }
                        Primitive::Sphere { radius, .. } => {
                            w.add_obstacle_primitive(SPHERE, &pose, radius, 0.0, 0.0)
                        }
                        Primitive::Cylinder {
                            radius,
                            half_length,
                            ..
                        } => w.add_obstacle_primitive(
                            CYLINDER,
                            &pose,
                            radius,
                            2.0 * half_length,
                            0.0,
                        ),
                    }
                }
                SceneObstacle::Spatial(Obstacle::Mesh(m)) => {
                    let (vertices, triangles) = m.world_triangles();
                    w.add_obstacle_mesh(&flatten(&vertices), &flatten_triangles(&triangles))
                }
                SceneObstacle::Planar(p) => match p {
                    Primitive2::Box {
                        center,
                        half,
                        rotation,
                    } => {
                        let pose = Isometry3::from_parts(
                            Translation3::new(center.x, center.y, 0.0),
                            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rotation.angle()),
                        );
                        w.add_obstacle_primitive(
                            RECTANGLE,
                            &pose7(&pose),
                            2.0 * half.x,
                            2.0 * half.y,
                            0.0,
                        )
                    }
                    Primitive2::Circle { center, radius } => {
                        let pose = Isometry3::translation(center.x, center.y, 0.0);
                        w.add_obstacle_primitive(CIRCLE, &pose7(&pose), *radius, 0.0, 0.0)
                    }
                },
            }
            .map_err(cpp_err)?;
        }
        Ok(FclEngine { world, planar })
    }
}

impl DistanceEngine for FclEngine {
    fn name(&self) -> &'static str {
        "fcl"
    }

    fn distance(
        &self,
        shape: usize,
        pose: &Isometry3<f64>,
        obstacle: usize,
    ) -> Result<f64, CheckError> {
        // A planar circle goes in the plane z = 0, where the extruded obstacles are centred.
        let pose = if self.planar {
            let t = pose.translation.vector;
            Isometry3::translation(t.x, t.y, 0.0)
        } else {
            *pose
        };
        self.world
            .distance(shape, &pose7(&pose), obstacle)
            .map_err(cpp_err)
    }

    fn self_distance(
        &self,
        a: usize,
        pose_a: &Isometry3<f64>,
        b: usize,
        pose_b: &Isometry3<f64>,
    ) -> Result<f64, CheckError> {
        self.world
            .self_distance(a, &pose7(pose_a), b, &pose7(pose_b))
            .map_err(cpp_err)
    }
}
