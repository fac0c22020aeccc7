//! The two engines of the exact collision check — FCL through the C++ bridge and the Rust one
//! (analytic spheres, parry3d) — held to one contract on random placements, and the check's
//! sweep on known answers.
#![cfg(feature = "gtsam")]

mod common;

use clamp::check::collision::{scene_obstacles, DistanceEngine, RustEngine, SceneObstacle};
use clamp::check::fcl::FclEngine;
use clamp::robot::builtin::builtin;
use clamp::robot::collision::{CollisionShape, Geometry};
use clamp::robot::urdf::{urdf_from_str, UrdfChainOptions};
use clamp::scene::mesh::{box_soup, MeshObstacle};
use clamp::scene::primitives::{Primitive, Primitive2};
use clamp::scene::scene::{Obstacle, Scene};
use common::Lcg;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use std::path::Path;
use std::sync::Arc;

fn spatial_obstacles() -> Vec<SceneObstacle> {
    let soup = box_soup(Vector3::new(0.2, 0.1, 0.3));
    let mesh = MeshObstacle::new(
        &soup,
        Vector3::new(-0.3, 0.3, 0.2),
        [0.2, -0.4, 0.9],
        Vector3::repeat(1.0),
    )
    .unwrap();
    vec![
        SceneObstacle::Spatial(Obstacle::Primitive(Primitive::cuboid(
            Vector3::new(0.4, -0.2, 0.3),
            Vector3::new(0.2, 0.1, 0.15),
            [0.3, 0.5, -0.7],
        ))),
        SceneObstacle::Spatial(Obstacle::Primitive(Primitive::Sphere {
            center: Vector3::new(0.0, 0.5, 0.5),
            radius: 0.12,
        })),
        SceneObstacle::Spatial(Obstacle::Primitive(Primitive::cylinder(
            Vector3::new(-0.4, -0.3, 0.4),
            0.08,
            0.5,
            [0.9, 0.1, 0.4],
        ))),
        SceneObstacle::Spatial(Obstacle::Mesh(mesh)),
    ]
}

fn random_pose(rng: &mut Lcg, half: f64) -> Isometry3<f64> {
    let t = Translation3::new(
        rng.uniform(-half, half),
        rng.uniform(-half, half),
        rng.uniform(0.0, 2.0 * half),
    );
    let r = UnitQuaternion::from_euler_angles(
        rng.uniform(-3.0, 3.0),
        rng.uniform(-1.5, 1.5),
        rng.uniform(-3.0, 3.0),
    );
    Isometry3::from_parts(t, r)
}

/// Compares the engines over random poses of every shape against every obstacle; returns the
/// number of separated and overlapping pairs seen.
fn compare(
    shapes: &[CollisionShape],
    obstacles: &[SceneObstacle],
    planar: bool,
    separated_tol: f64,
    poses: usize,
) -> (usize, usize, usize) {
    let fcl = FclEngine::new(shapes, obstacles, planar).unwrap();
    let rust = RustEngine::new(shapes, obstacles).unwrap();
    let mut rng = Lcg::new(7);
    let (mut apart, mut overlapping, mut known_depths) = (0, 0, 0);
    for _ in 0..poses {
        let mut pose = random_pose(&mut rng, 0.7);
        if planar {
            let t = pose.translation.vector;
            pose = Isometry3::translation(t.x - 0.0, t.y, 0.0);
        }
        for (s, shape) in shapes.iter().enumerate() {
            for (o, obstacle) in obstacles.iter().enumerate() {
                let (a, b) = (
                    fcl.distance(s, &pose, o).unwrap(),
                    rust.distance(s, &pose, o).unwrap(),
                );
                let label = format!("{} vs {}", shape.label, obstacle.label(o));
                assert_eq!(
                    a > 0.0,
                    b > 0.0,
                    "{label}: fcl {a}, rust {b} disagree on contact"
                );
                if a > 0.0 {
                    apart += 1;
                    assert!((a - b).abs() <= separated_tol, "{label}: fcl {a}, rust {b}");
                } else {
                    overlapping += 1;
                    // 0 is an overlap of unknown depth; where both engines know the depth, it
                    // must be the same.
                    assert!(a <= 0.0 && b <= 0.0, "{label}: fcl {a}, rust {b}");
                    if a < 0.0 && b < 0.0 {
                        known_depths += 1;
                        assert!((a - b).abs() <= 1e-9, "{label}: depth fcl {a}, rust {b}");
                    }
                }
            }
        }
    }
    (apart, overlapping, known_depths)
}

fn sphere(radius: f64, i: usize) -> CollisionShape {
    CollisionShape {
        link: 0,
        pose: Isometry3::identity(),
        geometry: Geometry::Sphere { radius },
        label: format!("sphere {i}"),
    }
}

#[test]
fn spheres_agree_with_fcl_against_every_obstacle_kind() {
    let shapes: Vec<CollisionShape> = [0.02, 0.08, 0.2]
        .iter()
        .enumerate()
        .map(|(i, &r)| sphere(r, i))
        .collect();
    let (apart, overlapping, depths) = compare(&shapes, &spatial_obstacles(), false, 1e-9, 400);
    assert!(
        apart > 1000 && overlapping > 20,
        "{apart} apart, {overlapping} overlapping"
    );
    // Spheres in primitives: both engines know the depth (FCL not inside the mesh).
    assert!(depths > 20, "{depths} known depths");
}

#[test]
fn primitives_and_meshes_agree_with_fcl() {
    let tetra = clamp::scene::mesh::TriangleSoup {
        vertices: vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.1, 0.0, 0.0),
            Vector3::new(0.0, 0.12, 0.0),
            Vector3::new(0.0, 0.0, 0.08),
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    };
    let offset = Isometry3::from_parts(
        Translation3::new(0.01, -0.02, 0.03),
        UnitQuaternion::from_euler_angles(0.3, 0.2, 0.1),
    );
    let shapes = vec![
        CollisionShape {
            link: 0,
            pose: offset,
            geometry: Geometry::Box {
                size: [0.1, 0.05, 0.2],
            },
            label: "box".into(),
        },
        CollisionShape {
            link: 0,
            pose: offset,
            geometry: Geometry::Cylinder {
                radius: 0.04,
                length: 0.2,
            },
            label: "cylinder".into(),
        },
        CollisionShape {
            link: 0,
            pose: offset,
            geometry: Geometry::Capsule {
                radius: 0.03,
                length: 0.15,
            },
            label: "capsule".into(),
        },
        CollisionShape {
            link: 0,
            pose: offset,
            geometry: Geometry::Mesh(Arc::new(tetra)),
            label: "mesh".into(),
        },
    ];
    // Curved shapes other than spheres go through iterative GJK in both libraries: separations
    // agree to 50 µm (FCL and parry differ by up to 1e-5 m on box-cylinder pairs).
    let (apart, overlapping, _) = compare(&shapes, &spatial_obstacles(), false, 5e-5, 300);
    assert!(
        apart > 1000 && overlapping > 10,
        "{apart} apart, {overlapping} overlapping"
    );
}

#[test]
fn planar_circles_agree_with_fcl_extrusions() {
    let obstacles = vec![
        SceneObstacle::Planar(Primitive2::rectangle(
            Vector2::new(0.3, -0.2),
            Vector2::new(0.3, 0.1),
            0.6,
        )),
        SceneObstacle::Planar(Primitive2::Circle {
            center: Vector2::new(-0.2, 0.4),
            radius: 0.15,
        }),
    ];
    let shapes: Vec<CollisionShape> = [0.03, 0.1]
        .iter()
        .enumerate()
        .map(|(i, &r)| sphere(r, i))
        .collect();
    let (apart, overlapping, _) = compare(&shapes, &obstacles, true, 1e-6, 500);
    assert!(
        apart > 500 && overlapping > 10,
        "{apart} apart, {overlapping} overlapping"
    );
}

const URDF: &str = r#"<robot name="boxy">
  <link name="base"/>
  <link name="upper">
    <collision><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><box size="0.08 0.08 0.4"/></geometry></collision>
    <collision><origin xyz="0 0 0.4" rpy="1.5708 0 0"/><geometry><cylinder radius="0.05" length="0.12"/></geometry></collision>
  </link>
  <link name="lower">
    <collision><origin xyz="0.15 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.03" length="0.25"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="lower"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="2"/>
  </joint>
</robot>"#;

#[test]
fn a_urdf_robot_is_checked_with_its_own_collision_shapes() {
    let robot = urdf_from_str(
        URDF,
        "boxy.urdf",
        Path::new("."),
        &UrdfChainOptions::default(),
    )
    .unwrap();
    assert!(robot.has_exact_collision_shapes());
    let shapes = robot.collision_shapes();
    let kinds: Vec<&str> = shapes.iter().map(|s| s.geometry.kind()).collect();
    assert_eq!(kinds, ["box", "cylinder", "capsule"]);
    // The covering spheres are what the optimiser sees; there are more of them.
    assert!(robot.spheres().len() > shapes.len());

    // A box the upper arm's box reaches into at q = 0 (its face at x = 0.04), and one the
    // capsule of the lower arm clears by a known gap.
    let scene = Scene::from_json(
        r#"{"boxes": [{"center": [0.09, 0, 0.3], "size": [0.1, 0.4, 0.1]},
                      {"center": [0.15, 0, 0.6], "size": [0.3, 0.2, 0.1]}]}"#,
        "boxy-scene.json",
        Path::new("."),
    )
    .unwrap();
    let obstacles = scene_obstacles(&scene);
    let fcl = FclEngine::new(&shapes, &obstacles, false).unwrap();
    let rust = RustEngine::new(&shapes, &obstacles).unwrap();
    let links = robot.link_poses(&[0.0, 0.0]).unwrap();
    for engine in [&fcl as &dyn DistanceEngine, &rust] {
        let at = |s: usize, o: usize| {
            engine
                .distance(s, &(links[shapes[s].link] * shapes[s].pose), o)
                .unwrap()
        };
        // Box [−0.04, 0.04] in x against the obstacle from x = 0.04: touching, 0 apart.
        assert!(at(0, 0).abs() < 1e-6, "{}: {}", engine.name(), at(0, 0));
        // The capsule runs along x at z = 0.5 with radius 0.03; the second box starts at
        // z = 0.55: a 0.02 m gap.
        assert!(
            (at(2, 1) - 0.02).abs() < 1e-6,
            "{}: {}",
            engine.name(),
            at(2, 1)
        );
    }
}

#[test]
fn the_fcl_world_rejects_bad_shapes_with_an_error() {
    let bad = vec![sphere(-1.0, 0)];
    let err = FclEngine::new(&bad, &spatial_obstacles(), false)
        .err()
        .expect("a negative radius");
    assert!(err.to_string().contains("radius"), "{err}");
    let fcl = FclEngine::new(&[sphere(0.1, 0)], &spatial_obstacles(), false).unwrap();
    let err = fcl.distance(3, &Isometry3::identity(), 0).unwrap_err();
    assert!(err.to_string().contains("robot shape 3"), "{err}");
    let jaco = builtin("jaco2").unwrap();
    assert!(!jaco.has_exact_collision_shapes());
    assert_eq!(jaco.collision_shapes().len(), jaco.spheres().len());
}
