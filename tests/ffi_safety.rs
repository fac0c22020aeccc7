//! Nothing handed to the C++ side aborts the process: each refusal by our C++ code, by GTSAM or
//! by FCL comes back as a Rust error carrying the C++ message. (Unit tests in
//! `src/solver/gtsam.rs` do the same for the graph builder's own checks.)
#![cfg(feature = "gtsam")]

use clamp::check::collision::DistanceEngine;
use clamp::check::fcl::FclEngine;
use clamp::problem::{Factor, GaussianProcessPriorLinear, Problem};
use clamp::robot::builtin;
use clamp::robot::collision::{CollisionShape, Geometry};
use clamp::robot::cpp::CppRobot;
use clamp::scene::cpp::{CppPlanarSdf, CppSignedDistanceField};
use clamp::scene::mesh::TriangleSoup;
use clamp::solver::{solve, Backend, Optimizer, SolverError, SolverSettings};
use nalgebra::{DMatrix, DVector, Isometry3, Vector3};
use std::path::Path;
use std::sync::Arc;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bad")
        .join(name)
}

#[test]
fn inconsistent_field_parts_are_refused_by_the_cpp_constructors() {
    let cube = vec![0.5; 8];
    // (what is wrong, origin, cell size, dims, data)
    type BadParts<'a> = (&'a str, Vec<f64>, f64, Vec<usize>, Vec<f64>);
    let cases: Vec<BadParts> = vec![
        (
            "data shorter than the grid",
            vec![0.0; 3],
            0.1,
            vec![2, 2, 2],
            vec![0.5; 7],
        ),
        ("a zero axis", vec![0.0; 3], 0.1, vec![2, 0, 2], vec![]),
        (
            "a zero cell",
            vec![0.0; 3],
            0.0,
            vec![2, 2, 2],
            cube.clone(),
        ),
        (
            "a NaN cell",
            vec![0.0; 3],
            f64::NAN,
            vec![2, 2, 2],
            cube.clone(),
        ),
        ("a NaN value", vec![0.0; 3], 0.1, vec![2, 2, 2], {
            let mut d = cube.clone();
            d[3] = f64::NAN;
            d
        }),
        (
            "a 2-D origin",
            vec![0.0; 2],
            0.1,
            vec![2, 2, 2],
            cube.clone(),
        ),
        ("two axes", vec![0.0; 3], 0.1, vec![2, 4], cube.clone()),
        // A node count that overflows 64 bits must not wrap round to a small, "matching" size.
        (
            "an overflowing grid",
            vec![0.0; 3],
            0.1,
            vec![1 << 32, 1 << 32, 1 << 1],
            vec![],
        ),
    ];
    for (what, origin, cell, dims, data) in cases {
        let err = CppSignedDistanceField::from_parts(&origin, cell, &dims, &data)
            .err()
            .unwrap_or_else(|| panic!("{what}: accepted"));
        assert!(err.to_string().starts_with("C++ field: "), "{what}: {err}");
    }
    let planar = CppPlanarSdf::from_parts(&[0.0, 0.0], 0.1, &[2, 2], &[0.5; 3]);
    assert!(
        planar.is_err(),
        "a planar field with too little data was accepted"
    );
    let overflow = CppPlanarSdf::from_parts(&[0.0, 0.0], 0.1, &[1 << 63, 2], &[]);
    assert!(
        overflow.is_err(),
        "a planar grid that overflows was accepted"
    );
}

#[test]
fn malformed_field_files_read_by_cpp_are_errors() {
    for name in [
        "field_garbage.sdf",
        "field_truncated.sdf",
        "field_text.bin",
        "nowhere.sdf",
    ] {
        let err = CppSignedDistanceField::load(&fixture(name))
            .err()
            .unwrap_or_else(|| panic!("{name}: accepted as a 3-D field"));
        assert!(!err.to_string().is_empty());
        assert!(
            CppPlanarSdf::load(&fixture(name)).is_err(),
            "{name}: accepted as a 2-D field"
        );
    }
    assert!(CppSignedDistanceField::read_vol(&fixture("nowhere")).is_err());
}

#[test]
fn kinematics_of_the_wrong_size_are_refused_by_cpp() {
    let robot = CppRobot::new(&builtin::builtin("jaco2").unwrap()).unwrap();
    for q in [vec![], vec![0.0; 3], vec![0.0; 7]] {
        assert!(
            robot.link_poses(&q).is_err(),
            "link poses of {} values",
            q.len()
        );
        assert!(
            robot.sphere_centers(&q).is_err(),
            "spheres of {} values",
            q.len()
        );
        assert!(
            robot.end_effector_position(&q).is_err(),
            "end effector of {} values",
            q.len()
        );
        assert!(
            robot.workspace_state(&q, &[0.0; 6]).is_err(),
            "state of {} values",
            q.len()
        );
    }
    assert!(robot.workspace_state(&[0.0; 6], &[0.0; 2]).is_err());
}

#[test]
fn gtsams_own_exceptions_come_back_as_errors() {
    // Two states joined by a GP prior and nothing else: the normal equations are singular, and
    // Gauss–Newton in GTSAM throws IndeterminantLinearSystemException.
    let mut problem = Problem::new(1, 1, 1.0).unwrap();
    problem
        .add(Factor::GaussianProcessPriorLinear(
            GaussianProcessPriorLinear {
                from_state: 0,
                qc: DMatrix::identity(1, 1),
            },
        ))
        .unwrap();
    let mut initial = clamp::problem::init::straight_line(
        &DVector::from_element(1, 0.0),
        &DVector::from_element(1, 1.0),
        1,
        1.0,
    )
    .unwrap();
    // Off the prior's mean, so that GTSAM has an error to reduce and linearises.
    initial.velocities[0][0] = 0.0;
    let settings = SolverSettings {
        optimizer: Optimizer::GaussNewton,
        ..SolverSettings::default()
    };
    match solve(Backend::Gtsam, &problem, &initial, &settings) {
        Err(SolverError::Gtsam(message)) => {
            assert!(message.contains("Indeterminant"), "{message}")
        }
        other => panic!("expected GTSAM's exception as an error, got {other:?}"),
    }
}

#[test]
fn fcl_refuses_malformed_geometry_and_indices() {
    let broken_mesh = TriangleSoup {
        vertices: vec![Vector3::zeros(), Vector3::x(), Vector3::y()],
        triangles: vec![[0, 1, 7]],
    };
    let shape = CollisionShape {
        link: 0,
        pose: Isometry3::identity(),
        geometry: Geometry::Mesh(Arc::new(broken_mesh)),
        label: "a mesh with a missing vertex".into(),
    };
    let err = FclEngine::new(&[shape], &[], false)
        .err()
        .expect("accepted");
    assert!(err.to_string().contains("missing vertex"), "{err}");

    let sphere = CollisionShape {
        link: 0,
        pose: Isometry3::identity(),
        geometry: Geometry::Sphere { radius: 0.1 },
        label: "sphere 0".into(),
    };
    let engine = FclEngine::new(&[sphere], &[], false).unwrap();
    assert!(
        engine.distance(3, &Isometry3::identity(), 0).is_err(),
        "shape 3 of 1"
    );
    assert!(
        engine.distance(0, &Isometry3::identity(), 0).is_err(),
        "obstacle 0 of 0"
    );
}
