//! What is in the scene, written once for every output: the robot's collision shapes in their
//! link frames, the link poses at every frame (the robot's own forward kinematics), the
//! obstacles in the world, the base and the end effector's path.

use super::{state_at, AnimationError, Motion};
use crate::robot::collision::{CollisionShape, Geometry};
use crate::scene::primitives::{Primitive, Primitive2};
use crate::scene::scene::Obstacle;
use nalgebra::{Isometry3, Point3, Vector3};
use std::path::Path;

/// Triangles drawn of one mesh at most; bigger meshes are decimated (a warning says so).
pub(crate) const MAX_MESH_TRIANGLES: usize = 3000;
/// Sides of the prism a cylinder is drawn as.
const CYLINDER_SIDES: usize = 20;

/// Whose a part is, which decides its colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    /// A robot link.
    Link,
    /// An obstacle of the scene.
    Obstacle,
}

/// A shape to draw, in the frame it rides on.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Solid {
    /// A ball.
    Sphere { center: Vector3<f64>, radius: f64 },
    /// Planar convex polygons over shared vertices; `closed`: the faces bound a solid and are
    /// wound counter-clockwise seen from outside (so faces turned away can be skipped).
    Faces {
        vertices: Vec<Vector3<f64>>,
        faces: Vec<Vec<u32>>,
        closed: bool,
    },
}

impl Solid {
    fn transformed(&self, pose: &Isometry3<f64>) -> Solid {
        let map = |v: &Vector3<f64>| (pose * Point3::from(*v)).coords;
        match self {
            Solid::Sphere { center, radius } => Solid::Sphere {
                center: map(center),
                radius: *radius,
            },
            Solid::Faces {
                vertices,
                faces,
                closed,
            } => Solid::Faces {
                vertices: vertices.iter().map(map).collect(),
                faces: faces.clone(),
                closed: *closed,
            },
        }
    }

    /// Grows `bounds` (min, max) to hold the solid.
    fn extend(&self, bounds: &mut (Vector3<f64>, Vector3<f64>)) {
        let mut add = |p: Vector3<f64>, r: f64| {
            bounds.0 = bounds.0.inf(&p.add_scalar(-r));
            bounds.1 = bounds.1.sup(&p.add_scalar(r));
        };
        match self {
            Solid::Sphere { center, radius } => add(*center, *radius),
            Solid::Faces { vertices, .. } => vertices.iter().for_each(|v| add(*v, 0.0)),
        }
    }
}

/// A solid, whose it is, and the link it rides on (`None`: fixed in the world).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Part {
    pub link: Option<usize>,
    pub role: Role,
    pub solid: Solid,
}

/// Everything drawn, for every frame.
#[derive(Clone, Debug)]
pub(crate) struct Stage {
    pub title: String,
    /// A planar robot or scene: drawn in the x–y plane, seen from above.
    pub planar: bool,
    pub parts: Vec<Part>,
    /// The frames' times (s).
    pub times: Vec<f64>,
    /// Every link's world pose at every frame.
    pub links: Vec<Vec<Isometry3<f64>>>,
    /// The end effector at every frame.
    pub path: Vec<Vector3<f64>>,
    /// The robot's base.
    pub base: Vector3<f64>,
    /// Whether to draw the chain base → link origins → end effector as a line (robots with a
    /// revolute joint; a point robot's prismatic chain would only draw its axes).
    pub skeleton: bool,
    /// Bounds (min, max) of the robot over all frames, its path and the obstacles.
    pub bounds: (Vector3<f64>, Vector3<f64>),
    /// `"body spheres"` or `"exact shapes"`.
    pub robot_geometry: String,
    pub warnings: Vec<String>,
}

impl Stage {
    /// The stage of `motion` at `times` (for messages, the output is `path`).
    pub fn build(motion: &Motion, times: &[f64], path: &Path) -> Result<Stage, AnimationError> {
        let robot = motion.robot;
        let planar = robot.workspace_dim() == 2 || motion.scene.is_some_and(|s| s.dim == 2);
        let mut warnings = Vec::new();
        let mut parts: Vec<Part> = robot
            .collision_shapes()
            .iter()
            .flat_map(|s| robot_parts(s, &mut warnings))
            .collect();
        if let Some(scene) = motion.scene {
            if scene.dim == 2 {
                parts.extend(scene.obstacles_2d.iter().map(planar_obstacle));
            } else {
                for (i, o) in scene.obstacles.iter().enumerate() {
                    parts.push(obstacle(i, o, &mut warnings));
                }
            }
        }
        let ee = robot.end_effector();
        let mut links = Vec::with_capacity(times.len());
        let mut ee_path = Vec::with_capacity(times.len());
        for &t in times {
            let q = state_at(motion.times, motion.positions, t);
            let poses = robot
                .link_poses(q.as_slice())
                .map_err(|source| AnimationError::Robot {
                    path: path.to_path_buf(),
                    source,
                })?;
            ee_path.push((poses[ee.link] * Point3::from(ee.point)).coords);
            links.push(poses);
        }
        let base = robot.base().translation.vector;
        let mut stage = Stage {
            title: motion.title.clone(),
            planar,
            parts,
            times: times.to_vec(),
            links,
            path: ee_path,
            base,
            skeleton: robot
                .joints()
                .iter()
                .any(|j| j.kind == crate::robot::JointKind::Revolute),
            bounds: (base, base),
            robot_geometry: if robot.has_exact_collision_shapes() {
                "exact shapes".into()
            } else {
                "body spheres".into()
            },
            warnings,
        };
        let mut bounds = (base, base);
        for p in &stage.path {
            bounds.0 = bounds.0.inf(p);
            bounds.1 = bounds.1.sup(p);
        }
        for frame in 0..stage.times.len() {
            for (_, solid) in stage.posed(frame) {
                solid.extend(&mut bounds);
            }
        }
        stage.bounds = bounds;
        Ok(stage)
    }

    /// The skeleton at `frame`: the base, every link frame's origin, the end effector.
    pub fn skeleton_at(&self, frame: usize) -> Vec<Vector3<f64>> {
        std::iter::once(self.base)
            .chain(self.links[frame].iter().map(|p| p.translation.vector))
            .chain(std::iter::once(self.path[frame]))
            .collect()
    }

    /// Every part at `frame`, in world coordinates.
    pub fn posed(&self, frame: usize) -> Vec<(Role, Solid)> {
        self.parts
            .iter()
            .map(|p| match p.link {
                Some(l) => (p.role, p.solid.transformed(&self.links[frame][l])),
                None => (p.role, p.solid.clone()),
            })
            .collect()
    }
}

/// A robot shape as solids in its link's frame; a capsule is a cylinder and two balls.
fn robot_parts(shape: &CollisionShape, warnings: &mut Vec<String>) -> Vec<Part> {
    let part = |solid: Solid| Part {
        link: Some(shape.link),
        role: Role::Link,
        solid: solid.transformed(&shape.pose),
    };
    match &shape.geometry {
        Geometry::Sphere { radius } => vec![part(Solid::Sphere {
            center: Vector3::zeros(),
            radius: *radius,
        })],
        Geometry::Box { size } => vec![part(cuboid(Vector3::from(*size) / 2.0))],
        Geometry::Cylinder { radius, length } => vec![part(cylinder(*radius, length / 2.0))],
        Geometry::Capsule { radius, length } => {
            let ball = |z: f64| {
                part(Solid::Sphere {
                    center: Vector3::new(0.0, 0.0, z),
                    radius: *radius,
                })
            };
            vec![
                part(cylinder(*radius, length / 2.0)),
                ball(-length / 2.0),
                ball(length / 2.0),
            ]
        }
        Geometry::Mesh(soup) => vec![part(mesh(
            &soup.vertices,
            &soup.triangles,
            &shape.label,
            warnings,
        ))],
    }
}

fn obstacle(index: usize, o: &Obstacle, warnings: &mut Vec<String>) -> Part {
    let solid = match o {
        Obstacle::Primitive(Primitive::Box {
            center,
            half,
            rotation,
        }) => {
            cuboid(*half).transformed(&Isometry3::from_parts((*center).into(), (*rotation).into()))
        }
        Obstacle::Primitive(Primitive::Sphere { center, radius }) => Solid::Sphere {
            center: *center,
            radius: *radius,
        },
        Obstacle::Primitive(Primitive::Cylinder {
            center,
            radius,
            half_length,
            rotation,
        }) => cylinder(*radius, *half_length)
            .transformed(&Isometry3::from_parts((*center).into(), (*rotation).into())),
        Obstacle::Mesh(m) => {
            let (vertices, triangles) = m.world_triangles();
            mesh(
                &vertices,
                &triangles,
                &format!("obstacle {index} (mesh)"),
                warnings,
            )
        }
    };
    Part {
        link: None,
        role: Role::Obstacle,
        solid,
    }
}

/// A planar obstacle in the plane z = 0: a rectangle as one face, a circle as a ball.
fn planar_obstacle(o: &Primitive2) -> Part {
    let solid = match o {
        Primitive2::Box {
            center,
            half,
            rotation,
        } => {
            let corner = |sx: f64, sy: f64| {
                let p = center + rotation * nalgebra::Vector2::new(sx * half.x, sy * half.y);
                Vector3::new(p.x, p.y, 0.0)
            };
            Solid::Faces {
                vertices: vec![
                    corner(-1.0, -1.0),
                    corner(1.0, -1.0),
                    corner(1.0, 1.0),
                    corner(-1.0, 1.0),
                ],
                faces: vec![vec![0, 1, 2, 3]],
                closed: false,
            }
        }
        Primitive2::Circle { center, radius } => Solid::Sphere {
            center: Vector3::new(center.x, center.y, 0.0),
            radius: *radius,
        },
    };
    Part {
        link: None,
        role: Role::Obstacle,
        solid,
    }
}

/// An axis-aligned box of half sides `half` centred on the origin: 8 corners (bit 0 of the
/// index is x, bit 1 y, bit 2 z), 6 quadrilaterals wound outwards.
fn cuboid(half: Vector3<f64>) -> Solid {
    let vertices = (0..8)
        .map(|i| {
            let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
            Vector3::new(s(1) * half.x, s(2) * half.y, s(4) * half.z)
        })
        .collect();
    let faces = [
        [0, 2, 3, 1], // z−
        [4, 5, 7, 6], // z+
        [0, 1, 5, 4], // y−
        [2, 6, 7, 3], // y+
        [0, 4, 6, 2], // x−
        [1, 3, 7, 5], // x+
    ]
    .iter()
    .map(|f| f.to_vec())
    .collect();
    Solid::Faces {
        vertices,
        faces,
        closed: true,
    }
}

/// A cylinder along z centred on the origin, as a prism of [`CYLINDER_SIDES`] sides.
fn cylinder(radius: f64, half_length: f64) -> Solid {
    let n = CYLINDER_SIDES;
    let ring = |z: f64| {
        (0..n).map(move |i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            Vector3::new(radius * a.cos(), radius * a.sin(), z)
        })
    };
    let vertices: Vec<Vector3<f64>> = ring(-half_length).chain(ring(half_length)).collect();
    let n32 = n as u32;
    let mut faces: Vec<Vec<u32>> = (0..n32)
        .map(|i| {
            let j = (i + 1) % n32;
            vec![i, j, n32 + j, n32 + i]
        })
        .collect();
    faces.push((n32..2 * n32).collect());
    faces.push((0..n32).rev().collect());
    Solid::Faces {
        vertices,
        faces,
        closed: true,
    }
}

/// Triangles as faces, every k-th one kept when there are more than [`MAX_MESH_TRIANGLES`];
/// only the vertices used are kept. Mesh winding is not trusted: both sides are drawn.
fn mesh(
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
    label: &str,
    warnings: &mut Vec<String>,
) -> Solid {
    let stride = triangles.len().div_ceil(MAX_MESH_TRIANGLES).max(1);
    if stride > 1 {
        warnings.push(format!(
            "{label}: drawn with every {stride}th of its {} triangles",
            triangles.len()
        ));
    }
    let mut index = vec![u32::MAX; vertices.len()];
    let mut kept = Vec::new();
    let faces = triangles
        .iter()
        .step_by(stride)
        .map(|t| {
            t.iter()
                .map(|&v| {
                    let slot = &mut index[v as usize];
                    if *slot == u32::MAX {
                        *slot = kept.len() as u32;
                        kept.push(vertices[v as usize]);
                    }
                    *slot
                })
                .collect()
        })
        .collect();
    Solid::Faces {
        vertices: kept,
        faces,
        closed: false,
    }
}

/// The soup of a mesh obstacle or shape, for tests.
#[cfg(test)]
pub(crate) fn soup_solid(soup: &crate::scene::mesh::TriangleSoup) -> Solid {
    mesh(&soup.vertices, &soup.triangles, "test", &mut Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn normal(vertices: &[Vector3<f64>], face: &[u32]) -> Vector3<f64> {
        let v = |i: usize| vertices[face[i] as usize];
        (v(1) - v(0)).cross(&(v(2) - v(0)))
    }

    #[test]
    fn boxes_and_cylinders_are_wound_outwards() {
        for solid in [cuboid(Vector3::new(0.1, 0.2, 0.3)), cylinder(0.2, 0.5)] {
            let Solid::Faces {
                vertices, faces, ..
            } = solid
            else {
                unreachable!()
            };
            for f in &faces {
                let centre: Vector3<f64> = f
                    .iter()
                    .map(|&i| vertices[i as usize])
                    .sum::<Vector3<f64>>()
                    / f.len() as f64;
                assert!(
                    normal(&vertices, f).dot(&centre) > 0.0,
                    "face {f:?} turns inwards"
                );
            }
        }
    }

    #[test]
    fn huge_meshes_are_decimated_with_a_warning() {
        let vertices: Vec<Vector3<f64>> = (0..3 * 7000)
            .map(|i| Vector3::new(i as f64, 0.0, 0.0))
            .collect();
        let triangles: Vec<[u32; 3]> = (0..7000u32)
            .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
            .collect();
        let mut warnings = Vec::new();
        let Solid::Faces {
            vertices: kept,
            faces,
            ..
        } = mesh(&vertices, &triangles, "link hand", &mut warnings)
        else {
            unreachable!()
        };
        assert!(faces.len() <= MAX_MESH_TRIANGLES, "{}", faces.len());
        assert_eq!(kept.len(), 3 * faces.len());
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("link hand") && warnings[0].contains("7000"));
        let small = soup_solid(&crate::scene::mesh::box_soup(Vector3::new(1.0, 1.0, 1.0)));
        assert!(matches!(small, Solid::Faces { ref faces, .. } if faces.len() == 12));
    }
}
