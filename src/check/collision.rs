//! Exact collision checking of a trajectory: the robot's collision shapes
//! ([`crate::robot::collision`]) against the scene's obstacles as they are, not against the
//! sampled field the optimiser used, at every support state and at GP-interpolated states
//! between them.
//!
//! Two engines answer the same pair query with the same contract ([`DistanceEngine`]): FCL
//! through the C++ bridge ([`super::fcl`], feature `gtsam`), and a Rust one here, analytic for
//! spheres (the built-in robots) and parry3d for the other shapes. The sign convention: the
//! separation when apart (≥ 0); when overlapping, minus the penetration depth where the engine
//! knows it exactly, 0 (an overlap of unknown depth) where it does not. Both know it for a body
//! sphere against a primitive; the Rust engine also inside meshes and in planar scenes.

use crate::gp::DenseState;
use crate::robot::collision::{CollisionShape, Geometry};
use crate::robot::RobotModel;
use crate::scene::primitives::{Primitive, Primitive2};
use crate::scene::scene::{Obstacle, Scene};
use nalgebra::{Isometry3, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector as PVector};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Shape, TriMesh};

use super::CheckError;

/// One obstacle of the checked scene, 3D or planar.
#[derive(Clone, Debug)]
// Large only through `Obstacle::Mesh` (see the allow on `Obstacle`): a check holds a few of these
// in one Vec, built once, and queries them per shape and state in its inner loop.
#[allow(clippy::large_enum_variant)]
pub enum SceneObstacle {
    /// An obstacle of a 3D scene.
    Spatial(Obstacle),
    /// A rectangle or circle of a planar scene (a shape's z is ignored).
    Planar(Primitive2),
}

impl SceneObstacle {
    /// "obstacle 0 (box)", "obstacle 2 (mesh)", … (`index` among all the scene's obstacles).
    pub fn label(&self, index: usize) -> String {
        let kind = match self {
            SceneObstacle::Spatial(Obstacle::Primitive(Primitive::Box { .. })) => "box",
            SceneObstacle::Spatial(Obstacle::Primitive(Primitive::Sphere { .. })) => "sphere",
            SceneObstacle::Spatial(Obstacle::Primitive(Primitive::Cylinder { .. })) => "cylinder",
            SceneObstacle::Spatial(Obstacle::Mesh(_)) => "mesh",
            SceneObstacle::Planar(Primitive2::Box { .. }) => "rectangle",
            SceneObstacle::Planar(Primitive2::Circle { .. }) => "circle",
        };
        format!("obstacle {index} ({kind})")
    }
}

/// The obstacles of `scene`, in file order.
pub fn scene_obstacles(scene: &Scene) -> Vec<SceneObstacle> {
    if scene.dim == 2 {
        scene
            .obstacles_2d
            .iter()
            .cloned()
            .map(SceneObstacle::Planar)
            .collect()
    } else {
        scene
            .obstacles
            .iter()
            .cloned()
            .map(SceneObstacle::Spatial)
            .collect()
    }
}

/// A pair-distance query: robot shape `shape` (an index into the robot's collision shapes) at
/// world pose `pose` against obstacle `obstacle`, signed as the module documentation says.
pub trait DistanceEngine {
    /// "fcl" or "rust".
    fn name(&self) -> &'static str;
    /// The distance of robot shape `shape` at world pose `pose` to obstacle `obstacle` (an index
    /// into the engine's obstacles), metres, signed as the module documentation says.
    fn distance(
        &self,
        shape: usize,
        pose: &Isometry3<f64>,
        obstacle: usize,
    ) -> Result<f64, CheckError>;
    /// Robot shape `a` at `pose_a` against robot shape `b` at `pose_b` (self-collision), with the
    /// same sign convention; the depth is exact for two spheres.
    fn self_distance(
        &self,
        a: usize,
        pose_a: &Isometry3<f64>,
        b: usize,
        pose_b: &Isometry3<f64>,
    ) -> Result<f64, CheckError>;
}

/// The closest approach of the whole trajectory.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Closest {
    /// Signed distance (see the module documentation), metres.
    pub distance: f64,
    /// When, seconds from the trajectory's start.
    pub time: f64,
    /// The support state at or before it.
    pub state: usize,
    /// Where in the interval after `state`: 0 at the support state, in (0, 1) between.
    pub fraction: f64,
    /// The robot shape ("sphere 12", "link wrist, collision 0").
    pub robot_shape: String,
    /// The link the shape is on.
    pub link: String,
    /// The obstacle, as [`SceneObstacle::label`] names it ("obstacle 2 (box)").
    pub obstacle: String,
}

/// What the collision sweep found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CollisionReport {
    /// "fcl" or "rust".
    pub engine: String,
    /// "exact shapes" (a URDF's collision elements) or "body spheres".
    pub robot_geometry: String,
    /// States checked: the support states and the GP-interpolated ones between them.
    pub checked_states: usize,
    /// Obstacles in the scene.
    pub obstacles: usize,
    /// `None` when the scene has no obstacle.
    pub closest: Option<Closest>,
    /// Checked states in which some shape touches or enters an obstacle (distance ≤ 0).
    pub colliding_states: usize,
    /// The first such state's time.
    pub first_collision_time: Option<f64>,
}

/// Sweeps `states` of `robot` against `obstacles` with `engine`.
pub fn sweep(
    robot: &RobotModel,
    shapes: &[CollisionShape],
    obstacles: &[SceneObstacle],
    states: &[DenseState],
    engine: &dyn DistanceEngine,
) -> Result<CollisionReport, CheckError> {
    let mut report = CollisionReport {
        engine: engine.name().into(),
        robot_geometry: if robot.has_exact_collision_shapes() {
            "exact shapes".into()
        } else {
            "body spheres".into()
        },
        checked_states: states.len(),
        obstacles: obstacles.len(),
        closest: None,
        colliding_states: 0,
        first_collision_time: None,
    };
    let link_names = robot.link_names();
    for s in states {
        let links = robot.link_poses(s.position.as_slice())?;
        let mut colliding = false;
        for (k, shape) in shapes.iter().enumerate() {
            let pose = links[shape.link] * shape.pose;
            for (o, obstacle) in obstacles.iter().enumerate() {
                let d = engine.distance(k, &pose, o)?;
                colliding |= d <= 0.0;
                if report.closest.as_ref().is_none_or(|c| d < c.distance) {
                    report.closest = Some(Closest {
                        distance: d,
                        time: s.time,
                        state: s.interval,
                        fraction: s.fraction,
                        robot_shape: shape.label.clone(),
                        link: link_names[shape.link].clone(),
                        obstacle: obstacle.label(o),
                    });
                }
            }
        }
        if colliding {
            report.colliding_states += 1;
            report.first_collision_time.get_or_insert(s.time);
        }
    }
    Ok(report)
}

/// The Rust engine: analytic signed distances for spheres and planar circles, parry3d for the
/// other robot shapes.
pub struct RustEngine {
    shapes: Vec<CollisionShape>,
    obstacles: Vec<SceneObstacle>,
    /// parry versions of the shapes and obstacles, built once (`None` for planar obstacles).
    parry_shapes: Vec<(Box<dyn Shape>, Isometry3<f64>)>,
    parry_obstacles: Vec<Option<(Box<dyn Shape>, Pose)>>,
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.coords; // i, j, k, w
    Pose::from_parts(
        PVector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.x, q.y, q.z, q.w),
    )
}

/// parry's cylinders run along y, ours along z: this turns y onto z.
fn y_to_z() -> Isometry3<f64> {
    Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
}

/// The error for a robot shape other than a body sphere in a planar scene: both engines check
/// a planar robot as circles in the plane.
pub(super) fn planar_needs_spheres(shape: &CollisionShape) -> CheckError {
    CheckError::Geometry(format!(
        "robot shape {} is a {}; a planar scene takes body spheres only",
        shape.label,
        shape.geometry.kind()
    ))
}

/// The distance between two parry shapes, or `None` where parry has no query for the pair.
/// Overlapping shapes are at 0: parry's depths for these pairs are iterative estimates, so by
/// the contract an overlap is reported as of unknown depth.
fn separation(pose1: &Pose, g1: &dyn Shape, pose2: &Pose, g2: &dyn Shape) -> Option<f64> {
    let d = query::distance(pose1, g1, pose2, g2).ok()?.distance;
    Some(d.max(0.0))
}

fn soup_trimesh(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> Result<TriMesh, CheckError> {
    let v = vertices
        .iter()
        .map(|p| PVector::new(p.x, p.y, p.z))
        .collect();
    TriMesh::new(v, triangles.to_vec())
        .map_err(|e| CheckError::Geometry(format!("not a usable triangle mesh: {e:?}")))
}

impl RustEngine {
    /// The engine for the robot's `shapes` and the scene's `obstacles` (in the order the
    /// [`DistanceEngine`] queries index), their parry versions built once; an error for a robot
    /// mesh parry cannot use.
    pub fn new(shapes: &[CollisionShape], obstacles: &[SceneObstacle]) -> Result<Self, CheckError> {
        let mut parry_shapes = Vec::with_capacity(shapes.len());
        for s in shapes {
            let (shape, local): (Box<dyn Shape>, Isometry3<f64>) = match &s.geometry {
                Geometry::Sphere { radius } => {
                    (Box::new(Ball::new(*radius)), Isometry3::identity())
                }
                Geometry::Box { size } => (
                    Box::new(Cuboid::new(PVector::new(size[0], size[1], size[2]) / 2.0)),
                    Isometry3::identity(),
                ),
                Geometry::Cylinder { radius, length } => {
                    (Box::new(Cylinder::new(length / 2.0, *radius)), y_to_z())
                }
                Geometry::Capsule { radius, length } => (
                    Box::new(Capsule::new_z(length / 2.0, *radius)),
                    Isometry3::identity(),
                ),
                Geometry::Mesh(soup) => (
                    Box::new(soup_trimesh(&soup.vertices, &soup.triangles)?),
                    Isometry3::identity(),
                ),
            };
            parry_shapes.push((shape, local));
        }
        let mut parry_obstacles = Vec::with_capacity(obstacles.len());
        for o in obstacles {
            parry_obstacles.push(match o {
                SceneObstacle::Planar(_) => None,
                SceneObstacle::Spatial(Obstacle::Mesh(m)) => Some((
                    Box::new(m.trimesh().clone()) as Box<dyn Shape>,
                    Pose::IDENTITY,
                )),
                SceneObstacle::Spatial(Obstacle::Primitive(p)) => {
                    let (shape, pose): (Box<dyn Shape>, Isometry3<f64>) = match *p {
                        Primitive::Box { half, .. } => (
                            Box::new(Cuboid::new(PVector::new(half.x, half.y, half.z))),
                            p.pose(),
                        ),
                        Primitive::Sphere { radius, .. } => (Box::new(Ball::new(radius)), p.pose()),
                        Primitive::Cylinder {
                            radius,
                            half_length,
                            ..
                        } => (
                            Box::new(Cylinder::new(half_length, radius)),
                            p.pose() * y_to_z(),
                        ),
                    };
                    Some((shape, to_pose(&pose)))
                }
            });
        }
        Ok(RustEngine {
            shapes: shapes.to_vec(),
            obstacles: obstacles.to_vec(),
            parry_shapes,
            parry_obstacles,
        })
    }
}

impl DistanceEngine for RustEngine {
    fn name(&self) -> &'static str {
        "rust"
    }

    fn distance(
        &self,
        shape: usize,
        pose: &Isometry3<f64>,
        obstacle: usize,
    ) -> Result<f64, CheckError> {
        let s = &self.shapes[shape];
        let center = pose.translation.vector;
        // A sphere's signed distance to any obstacle is the obstacle's signed distance at its
        // centre minus its radius: exact, inside as well as outside.
        if let Geometry::Sphere { radius } = s.geometry {
            return Ok(match &self.obstacles[obstacle] {
                SceneObstacle::Spatial(o) => o.signed_distance(&center) - radius,
                SceneObstacle::Planar(o) => o.signed_distance(&center.xy()) - radius,
            });
        }
        let Some((g2, pose2)) = &self.parry_obstacles[obstacle] else {
            return Err(planar_needs_spheres(s));
        };
        let (g1, local) = &self.parry_shapes[shape];
        separation(&to_pose(&(pose * local)), g1.as_ref(), pose2, g2.as_ref()).ok_or_else(|| {
            CheckError::Geometry(format!(
                "no distance query between {} ({}) and obstacle {obstacle}",
                s.label,
                s.geometry.kind()
            ))
        })
    }

    fn self_distance(
        &self,
        a: usize,
        pose_a: &Isometry3<f64>,
        b: usize,
        pose_b: &Isometry3<f64>,
    ) -> Result<f64, CheckError> {
        let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
        if let (Geometry::Sphere { radius: ra }, Geometry::Sphere { radius: rb }) =
            (&sa.geometry, &sb.geometry)
        {
            let d = (pose_a.translation.vector - pose_b.translation.vector).norm();
            return Ok(d - ra - rb);
        }
        let ((ga, la), (gb, lb)) = (&self.parry_shapes[a], &self.parry_shapes[b]);
        separation(
            &to_pose(&(pose_a * la)),
            ga.as_ref(),
            &to_pose(&(pose_b * lb)),
            gb.as_ref(),
        )
        .ok_or_else(|| {
            CheckError::Geometry(format!(
                "no distance query between {} ({}) and {} ({})",
                sa.label,
                sa.geometry.kind(),
                sb.label,
                sb.geometry.kind()
            ))
        })
    }
}
