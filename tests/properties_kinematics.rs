//! Property tests of the kinematics on random configurations of every built-in robot, far
//! outside any joint limit (the built-in models have none; a solver's trial step can take a
//! joint anywhere) and at large angles: what the Rust chain must satisfy on its own (revolute
//! joints are 2π-periodic, bodies are rigid) and, with the `gtsam` feature, that the C++ chain
//! (`include/clamp/kinematics/RobotModel.h`) gives the same sphere centres, Jacobians, link poses
//! and workspace states. `tests/kinematics.rs` holds the fixed-input versions.

mod common;

use clamp::robot::builtin::{builtin, BUILTIN_ROBOTS};
use clamp::robot::{pose_xyz_rpy, JointKind, RobotModel};
use common::{check_property, property_config};
use nalgebra::{DMatrix, DVector, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

/// A built-in robot on a random base pose, at a random configuration and joint velocity.
#[derive(Clone, Debug)]
struct Case {
    robot: &'static str,
    base_xyz: [f64; 3],
    base_rpy: [f64; 3],
    q: Vec<f64>,
    qd: Vec<f64>,
}

impl Case {
    fn robot(&self) -> RobotModel {
        builtin(self.robot)
            .unwrap()
            .with_base(pose_xyz_rpy(self.base_xyz, self.base_rpy))
    }
}

/// One joint value: mostly a turn or two either way, sometimes tens or a thousand radians
/// (metres, for the point robots' prismatic joints).
fn joint_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -2.0 * PI..2.0 * PI,
        1 => -50.0f64..50.0,
        1 => -1e3f64..1e3,
    ]
}

fn case() -> impl Strategy<Value = Case> {
    let names: Vec<&'static str> = BUILTIN_ROBOTS.iter().map(|(name, _, _)| *name).collect();
    prop::sample::select(names).prop_flat_map(|robot| {
        let n = builtin(robot).unwrap().dof();
        (
            prop::array::uniform3(-1.0f64..1.0),
            prop::array::uniform3(-PI..PI),
            prop::collection::vec(joint_value(), n),
            prop::collection::vec(-5.0f64..5.0, n),
        )
            .prop_map(move |(base_xyz, base_rpy, q, qd)| Case {
                robot,
                base_xyz,
                base_rpy,
                q,
                qd,
            })
    })
}

/// ‖a − b‖max ≤ tol · max(1, ‖a‖max): absolute at the scale of a metre or a unit Jacobian,
/// relative for a point robot a kilometre out.
fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> bool {
    a.shape() == b.shape() && (a - b).amax() <= tol * a.amax().max(1.0)
}

fn column(v: &Vector3<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(3, 1, v.as_slice())
}

#[test]
fn revolute_joints_are_two_pi_periodic() {
    // Sphere centres and Jacobians at q equal those at q with every revolute angle reduced into
    // [−π, π): nothing in the chain may depend on how many turns a joint has made. The reduction
    // itself is exact for |q| ≤ 1e3 up to ulp(1e3) ≈ 1e-13 rad, which moves a centre by ~1e-13 m.
    check_property(
        "revolute_joints_are_two_pi_periodic",
        property_config(256, file!()),
        case(),
        |case| {
            let robot = case.robot();
            let reduced: Vec<f64> = robot
                .joints()
                .iter()
                .zip(&case.q)
                .map(|(j, q)| match j.kind {
                    JointKind::Revolute => (q + PI).rem_euclid(2.0 * PI) - PI,
                    JointKind::Prismatic => *q,
                })
                .collect();
            let (c1, j1) = robot.sphere_centers_with_jacobians(&case.q).unwrap();
            let (c2, j2) = robot.sphere_centers_with_jacobians(&reduced).unwrap();
            for s in 0..c1.len() {
                prop_assert!(
                    close(&column(&c1[s]), &column(&c2[s]), 1e-10),
                    "sphere {s}: {} vs {}",
                    c1[s],
                    c2[s]
                );
                prop_assert!(
                    close(&j1[s], &j2[s], 1e-10),
                    "sphere {s}: {} vs {}",
                    j1[s],
                    j2[s]
                );
            }
            let w1 = robot.workspace_state(&case.q, &case.qd).unwrap();
            let w2 = robot.workspace_state(&reduced, &case.qd).unwrap();
            let state = |w: &DVector<f64>| DMatrix::from_column_slice(w.len(), 1, w.as_slice());
            prop_assert!(close(&state(&w1.state), &state(&w2.state), 1e-10));
            prop_assert!(close(&w1.d_q, &w2.d_q, 1e-10));
            prop_assert!(close(&w1.d_qd, &w2.d_qd, 1e-10));
            Ok(())
        },
    );
}

#[test]
fn spheres_on_one_link_keep_their_distances() {
    // The chain moves each link rigidly: the distance between two spheres of one link is the
    // distance between their centres in that link's frame, at every configuration.
    check_property(
        "spheres_on_one_link_keep_their_distances",
        property_config(256, file!()),
        case(),
        |case| {
            let robot = case.robot();
            let centers = robot.sphere_centers(&case.q).unwrap();
            let spheres = robot.spheres();
            for a in 0..spheres.len() {
                for b in a + 1..spheres.len() {
                    if spheres[a].link != spheres[b].link {
                        continue;
                    }
                    let world = (centers[a] - centers[b]).norm();
                    let local = (spheres[a].center - spheres[b].center).norm();
                    // Rounding of a chain of ≤ 7 rotations of points up to ~1e3 m out.
                    let scale = centers[a].amax().max(1.0);
                    prop_assert!(
                        (world - local).abs() <= 1e-12 * scale,
                        "spheres {a}, {b} on link {}: {world} apart, {local} in the link frame",
                        spheres[a].link
                    );
                }
            }
            Ok(())
        },
    );
}

#[cfg(feature = "gtsam")]
#[test]
fn rust_and_cpp_kinematics_agree_on_random_configurations() {
    use clamp::robot::cpp::CppRobot;
    // Both chains run the same operations in the same order on the same libm, so they agree to
    // rounding (~1e-15); 1e-9 is the contract the factors rely on, far above that and far below
    // any modelling difference (a wrong DH order or base pose moves a sphere by centimetres).
    const TOL: f64 = 1e-9;
    check_property(
        "rust_and_cpp_kinematics_agree_on_random_configurations",
        property_config(256, file!()),
        case(),
        |case| {
            let robot = case.robot();
            let cpp = CppRobot::new(&robot).unwrap();
            let (rc, rj) = robot.sphere_centers_with_jacobians(&case.q).unwrap();
            let (cc, cj) = cpp.sphere_centers(&case.q).unwrap();
            prop_assert_eq!(rc.len(), robot.spheres().len());
            prop_assert_eq!(rc.len(), cc.len());
            for s in 0..rc.len() {
                prop_assert!(
                    close(&column(&rc[s]), &column(&cc[s]), TOL),
                    "sphere {s}: Rust {}, C++ {}",
                    rc[s],
                    cc[s]
                );
                prop_assert!(
                    close(&rj[s], &cj[s], TOL),
                    "sphere {s} Jacobian: Rust {}, C++ {}",
                    rj[s],
                    cj[s]
                );
            }
            for (i, (a, b)) in robot
                .link_poses(&case.q)
                .unwrap()
                .iter()
                .zip(&cpp.link_poses(&case.q).unwrap())
                .enumerate()
            {
                let (a, b) = (
                    DMatrix::from_column_slice(4, 4, a.to_homogeneous().as_slice()),
                    DMatrix::from_column_slice(4, 4, b.as_slice()),
                );
                prop_assert!(close(&a, &b, TOL), "link {i}: Rust {a}, C++ {b}");
            }
            let (rp, rjp) = robot.end_effector_position(&case.q).unwrap();
            let (cp, cjp) = cpp.end_effector_position(&case.q).unwrap();
            prop_assert!(close(
                &DMatrix::from_column_slice(rp.len(), 1, rp.as_slice()),
                &DMatrix::from_column_slice(cp.len(), 1, cp.as_slice()),
                TOL
            ));
            prop_assert!(close(&rjp, &cjp, TOL), "J_p: Rust {rjp}, C++ {cjp}");
            let rw = robot.workspace_state(&case.q, &case.qd).unwrap();
            let cw = cpp.workspace_state(&case.q, &case.qd).unwrap();
            prop_assert!(close(
                &DMatrix::from_column_slice(rw.state.len(), 1, rw.state.as_slice()),
                &DMatrix::from_column_slice(cw.state.len(), 1, cw.state.as_slice()),
                TOL
            ));
            prop_assert!(
                close(&rw.d_q, &cw.d_q, TOL),
                "∂C/∂q: Rust {}, C++ {}",
                rw.d_q,
                cw.d_q
            );
            prop_assert!(
                close(&rw.d_qd, &cw.d_qd, TOL),
                "∂C/∂q̇: Rust {}, C++ {}",
                rw.d_qd,
                cw.d_qd
            );
            Ok(())
        },
    );
}
