//! Robot kinematics: analytic Jacobians against central differences, known poses, URDF vs DH,
//! and (with the `gtsam` feature) the Rust and C++ implementations held to one contract.

mod common;

use approx::assert_relative_eq;
use clamp::robot::builtin::{builtin, BUILTIN_ROBOTS};
use clamp::robot::urdf::{urdf_from_str, UrdfChainOptions};
use clamp::robot::RobotModel;
use common::{central_difference, Lcg};
use nalgebra::{DVector, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;

fn all_robots() -> Vec<RobotModel> {
    BUILTIN_ROBOTS
        .iter()
        .map(|(name, _, _)| builtin(name).unwrap())
        .collect()
}

/// The WAM with its tool frame turned and moved against its last link (as a URDF tip link
/// through fixed joints would be): a non-identity tool orientation.
fn wam_with_turned_tool() -> RobotModel {
    let wam = builtin("wam").unwrap();
    let mut ee = wam.end_effector().clone();
    ee.point = Vector3::new(0.02, -0.01, 0.12);
    ee.orientation = nalgebra::UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
    RobotModel::new(
        "wam-turned-tool",
        *wam.base(),
        wam.joints().to_vec(),
        wam.spheres().to_vec(),
        ee,
        None,
        3,
    )
    .unwrap()
}

/// Every spatial built-in robot and the turned-tool WAM.
fn spatial_robots() -> Vec<RobotModel> {
    let mut robots: Vec<_> = all_robots()
        .into_iter()
        .filter(|r| r.workspace_dim() == 3)
        .collect();
    robots.push(wam_with_turned_tool());
    robots
}

#[test]
fn tool_pose_jacobians_match_central_differences() {
    // Ω: R(q + h e_i) R(q − h e_i)ᵀ ≈ Exp(2h Ω_i); J_p: central differences of p.
    let mut rng = Lcg::new(31);
    for robot in spatial_robots() {
        for _ in 0..5 {
            let q = rng.vector(robot.dof(), -3.0, 3.0);
            let tool = robot.tool_pose(q.as_slice()).unwrap();
            let ee = robot.end_effector();
            let poses = robot.link_poses(q.as_slice()).unwrap();
            let expected = poses[ee.link].rotation * ee.orientation;
            assert_relative_eq!(
                tool.rotation,
                expected.to_rotation_matrix().into_inner(),
                epsilon = 1e-12
            );
            let h = 1e-6;
            for i in 0..robot.dof() {
                let (mut plus, mut minus) = (q.clone(), q.clone());
                plus[i] += h;
                minus[i] -= h;
                let rp = robot.tool_pose(plus.as_slice()).unwrap();
                let rm = robot.tool_pose(minus.as_slice()).unwrap();
                let w = clamp::robot::lie::log_so3(&(rp.rotation * rm.rotation.transpose()));
                assert_relative_eq!(
                    w / (2.0 * h),
                    tool.angular.fixed_view::<3, 1>(0, i).into_owned(),
                    epsilon = 1e-7
                );
                let v = (rp.position - rm.position) / (2.0 * h);
                assert_relative_eq!(
                    v,
                    tool.linear.fixed_view::<3, 1>(0, i).into_owned(),
                    epsilon = 1e-7
                );
            }
        }
    }
}

fn random_state(rng: &mut Lcg, robot: &RobotModel) -> (DVector<f64>, DVector<f64>) {
    (
        rng.vector(robot.dof(), -3.0, 3.0),
        rng.vector(robot.dof(), -2.0, 2.0),
    )
}

#[test]
fn workspace_state_jacobians_match_central_differences() {
    let mut rng = Lcg::new(11);
    for robot in all_robots() {
        for _ in 0..5 {
            let (q, qd) = random_state(&mut rng, &robot);
            let ws = robot.workspace_state(q.as_slice(), qd.as_slice()).unwrap();
            let c = |q: &DVector<f64>, qd: &DVector<f64>| {
                robot
                    .workspace_state(q.as_slice(), qd.as_slice())
                    .unwrap()
                    .state
            };
            let num_q = central_difference(|x| c(x, &qd), &q, 1e-6);
            let num_qd = central_difference(|x| c(&q, x), &qd, 1e-6);
            assert_relative_eq!(ws.d_q, num_q, epsilon = 1e-7);
            assert_relative_eq!(ws.d_qd, num_qd, epsilon = 1e-7);
        }
    }
}

#[test]
fn sphere_and_end_effector_jacobians_match_central_differences() {
    let mut rng = Lcg::new(12);
    for robot in all_robots() {
        let (q, _) = random_state(&mut rng, &robot);
        let (_, jacobians) = robot.sphere_centers_with_jacobians(q.as_slice()).unwrap();
        for (s, jac) in jacobians.iter().enumerate() {
            let numeric = central_difference(
                |x| {
                    DVector::from_column_slice(
                        robot.sphere_centers(x.as_slice()).unwrap()[s].as_slice(),
                    )
                },
                &q,
                1e-6,
            );
            assert_relative_eq!(*jac, numeric, epsilon = 1e-7);
        }
        let (_, jp) = robot.end_effector_position(q.as_slice()).unwrap();
        let numeric = central_difference(
            |x| robot.end_effector_position(x.as_slice()).unwrap().0,
            &q,
            1e-6,
        );
        assert_relative_eq!(jp, numeric, epsilon = 1e-7);
    }
}

#[test]
fn workspace_velocity_is_the_time_derivative_of_the_position() {
    // ṗ = d/dt p(q + t q̇) at t = 0.
    let mut rng = Lcg::new(13);
    for robot in all_robots() {
        let (q, qd) = random_state(&mut rng, &robot);
        let k = robot.workspace_dim();
        let ws = robot.workspace_state(q.as_slice(), qd.as_slice()).unwrap();
        let h = 1e-6;
        let p = |t: f64| {
            robot
                .end_effector_position((&q + &qd * t).as_slice())
                .unwrap()
                .0
        };
        let numeric = (p(h) - p(-h)) / (2.0 * h);
        assert_relative_eq!(ws.state.rows(k, k).into_owned(), numeric, epsilon = 1e-7);
    }
}

#[test]
fn known_poses_of_the_planar_and_point_robots() {
    let arm = builtin("planar-2link").unwrap();
    let (p, _) = arm.end_effector_position(&[0.0, 0.0]).unwrap();
    assert_relative_eq!(p, DVector::from_vec(vec![1.0, 0.0]), epsilon = 1e-15);
    let (p, _) = arm
        .end_effector_position(&[std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2])
        .unwrap();
    assert_relative_eq!(p, DVector::from_vec(vec![0.5, 0.5]), epsilon = 1e-15);
    let point = builtin("point3d").unwrap();
    let ws = point
        .workspace_state(&[0.1, 0.2, 0.3], &[1.0, 2.0, 3.0])
        .unwrap();
    assert_relative_eq!(
        ws.state,
        DVector::from_vec(vec![0.1, 0.2, 0.3, 1.0, 2.0, 3.0]),
        epsilon = 1e-15
    );
    // WAM at zero: the DH chain stacks the 0.55 m and 0.3 m links and the 0.06 m flange on z.
    let wam = builtin("wam").unwrap();
    let (p, _) = wam.end_effector_position(&[0.0; 7]).unwrap();
    assert_relative_eq!(p, DVector::from_vec(vec![0.0, 0.0, 0.91]), epsilon = 1e-12);
}

#[test]
fn unknown_robots_and_wrong_dimensions_are_errors() {
    let err = builtin("wam8").unwrap_err().to_string();
    assert!(
        err.contains("unknown robot \"wam8\"") && err.contains("jaco2"),
        "{err}"
    );
    let wam = builtin("wam").unwrap();
    let err = wam
        .workspace_state(&[0.0; 6], &[0.0; 7])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("configuration has 6 values, the robot has 7 joints"),
        "{err}"
    );
}

/// A URDF that describes the same chain as GPMP2's DH rows: joint i's origin is the previous
/// link's Tz(d)·Tx(a)·Rx(α), its axis z, and a fixed joint adds the last link's transform.
fn urdf_of_dh(a: &[f64], alpha: &[f64], d: &[f64], theta: &[f64]) -> String {
    let n = a.len();
    let mut links = String::from("<link name=\"base\"/>");
    let mut joints = String::new();
    for i in 0..n {
        links += &format!("<link name=\"l{i}\"/>");
        let (xyz, rpy) = if i == 0 {
            ("0 0 0".to_string(), "0 0 0".to_string())
        } else {
            (
                format!("{} 0 {}", a[i - 1], d[i - 1]),
                format!("{} 0 0", alpha[i - 1]),
            )
        };
        let parent = if i == 0 {
            "base".to_string()
        } else {
            format!("r{}", i - 1)
        };
        joints += &format!(
            "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{xyz}\" rpy=\"{rpy}\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"2\"/></joint>"
        );
        // The DH θ offset as a fixed rotation about z right after the joint.
        links += &format!("<link name=\"r{i}\"/>");
        joints += &format!(
            "<joint name=\"o{i}\" type=\"fixed\"><parent link=\"l{i}\"/><child link=\"r{i}\"/>\
             <origin xyz=\"0 0 0\" rpy=\"0 0 {}\"/></joint>",
            theta[i]
        );
    }
    links += "<link name=\"tip\"/>";
    joints += &format!(
        "<joint name=\"tool\" type=\"fixed\"><parent link=\"r{}\"/><child link=\"tip\"/>\
         <origin xyz=\"{} 0 {}\" rpy=\"{} 0 0\"/></joint>",
        n - 1,
        a[n - 1],
        d[n - 1],
        alpha[n - 1]
    );
    format!("<robot name=\"dh_as_urdf\">{links}{joints}</robot>")
}

#[test]
fn a_urdf_chain_built_from_dh_gives_the_dh_poses() {
    let a = [0.0, 0.41, 0.0, 0.0, 0.0, 0.0];
    // 1.0472 is the JACO2 DH table's own rounding of 60° (as in builtin_models.json), not π/3.
    #[allow(clippy::approx_constant)]
    let alpha = [FRAC_PI_2, PI, FRAC_PI_2, 1.0472, 1.0472, PI];
    let d = [0.2755, 0.0, -0.0098, -0.2501, -0.0856, -0.2228];
    let theta = [0.0, -FRAC_PI_2, FRAC_PI_2, 0.0, -PI, FRAC_PI_2];
    let urdf = urdf_of_dh(&a, &alpha, &d, &theta);
    let from_urdf = urdf_from_str(
        &urdf,
        "test.urdf",
        Path::new("."),
        &UrdfChainOptions::default(),
    )
    .unwrap();
    let jaco = builtin("jaco2").unwrap();
    assert_eq!(from_urdf.dof(), 6);
    let mut rng = Lcg::new(14);
    for _ in 0..10 {
        let (q, qd) = random_state(&mut rng, &jaco);
        let dh = jaco.workspace_state(q.as_slice(), qd.as_slice()).unwrap();
        let ur = from_urdf
            .workspace_state(q.as_slice(), qd.as_slice())
            .unwrap();
        assert_relative_eq!(dh.state, ur.state, epsilon = 1e-12);
        assert_relative_eq!(dh.d_q, ur.d_q, epsilon = 1e-12);
        // The URDF's link frames sit before the θ offset; compare each link's origin.
        let dh_links = jaco.link_poses(q.as_slice()).unwrap();
        let ur_links = from_urdf.link_poses(q.as_slice()).unwrap();
        for i in 0..5 {
            let next_origin_dh = dh_links[i].translation.vector;
            let next_origin_ur = ur_links[i + 1].translation.vector;
            assert_relative_eq!(next_origin_dh, next_origin_ur, epsilon = 1e-12);
        }
    }
    assert_eq!(from_urdf.limits().lower, vec![-3.0; 6]);
    assert_eq!(from_urdf.limits().velocity, vec![2.0; 6]);
}

#[test]
fn urdf_spheres_cover_collision_shapes_and_follow_their_links() {
    let urdf = r#"<robot name="r">
      <link name="base"/>
      <link name="upper"><collision><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
        <geometry><cylinder radius="0.04" length="0.5"/></geometry></collision></link>
      <link name="fore"><collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision></link>
      <link name="hand"><collision><geometry><sphere radius="0.03"/></geometry></collision></link>
      <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/></joint>
      <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/>
        <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1.5"/></joint>
      <joint name="wrist" type="fixed"><parent link="fore"/><child link="hand"/><origin xyz="0.4 0 0"/></joint>
    </robot>"#;
    let robot = urdf_from_str(
        urdf,
        "arm.urdf",
        Path::new("."),
        &UrdfChainOptions::default(),
    )
    .unwrap();
    assert_eq!(robot.dof(), 2);
    assert!(robot.limits().lower[0].is_infinite() && robot.limits().upper[1] == 2.0);
    let centers = robot.sphere_centers(&[0.0, 0.0]).unwrap();
    // At q = 0 every shape lies along the x axis from 0 to 0.93 m, within 0.04 m of it, and so
    // does every sphere centre.
    assert!(centers.len() >= 3);
    for c in &centers {
        assert!(
            c.y.abs() <= 0.04 && c.z.abs() <= 0.04 && c.x > -1e-9 && c.x < 0.93,
            "{c}"
        );
    }
    let (p, _) = robot.end_effector_position(&[0.0, 0.0]).unwrap();
    assert_relative_eq!(p, DVector::from_vec(vec![0.9, 0.0, 0.0]), epsilon = 1e-12);
    let (p, _) = robot
        .end_effector_position(&[std::f64::consts::FRAC_PI_2, 0.0])
        .unwrap();
    assert_relative_eq!(p, DVector::from_vec(vec![0.0, 0.9, 0.0]), epsilon = 1e-12);
    let hand = robot.spheres().last().unwrap();
    assert_eq!(hand.link, 1);
    assert_relative_eq!(hand.center, Vector3::new(0.4, 0.0, 0.0), epsilon = 1e-12);
}

#[test]
fn malformed_urdfs_are_clear_errors() {
    let opts = UrdfChainOptions::default();
    let two_links =
        |joint: &str| format!(r#"<robot name="r"><link name="a"/><link name="b"/>{joint}</robot>"#);
    let cases = [
        (two_links(""), "no movable joint".to_string(), UrdfChainOptions { base_link: Some("a".into()), tip_link: Some("a".into()), ..Default::default() }),
        (two_links(r#"<joint name="j" type="revolute"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/></joint>"#), "names link \"c\"".into(), opts.clone()),
        (two_links(r#"<joint name="j" type="floating"><parent link="a"/><child link="b"/></joint>"#), "is Floating".into(), opts.clone()),
        (two_links(r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>"#), "tip link \"x\" does not exist".into(), UrdfChainOptions { base_link: None, tip_link: Some("x".into()), ..Default::default() }),
        (two_links(r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint><joint name="k" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/></joint>"#), "loop".into(), opts.clone()),
        (two_links(r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint>"#), "zero axis".into(), opts.clone()),
        ("<robot name=\"r\"><link name=\"a\"><collision><geometry><box size=\"0 1 1\"/></geometry></collision></link></robot>".into(), "".into(), opts.clone()),
        ("not xml".into(), "not a valid URDF".into(), opts.clone()),
    ];
    for (text, expected, options) in cases {
        let err = urdf_from_str(&text, "bad.urdf", Path::new("."), &options)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("bad.urdf: ") && err.contains(&expected),
            "expected {expected:?}, got {err}"
        );
    }
    let box_link = r#"<robot name="r"><link name="a"/><link name="b"><collision><geometry><box size="0 1 1"/></geometry></collision></link>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#;
    let err = urdf_from_str(box_link, "bad.urdf", Path::new("."), &opts)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("box size must be finite and > 0, got 0"),
        "{err}"
    );
}

#[cfg(feature = "gtsam")]
mod cpp_twin {
    use super::*;
    use clamp::robot::cpp::CppRobot;

    #[test]
    fn rust_and_cpp_kinematics_agree_to_1e12() {
        let mut rng = Lcg::new(15);
        for robot in all_robots().into_iter().chain([wam_with_turned_tool()]) {
            let cpp = CppRobot::new(&robot).unwrap();
            for _ in 0..20 {
                let (q, qd) = random_state(&mut rng, &robot);
                let rs = robot.workspace_state(q.as_slice(), qd.as_slice()).unwrap();
                let cs = cpp.workspace_state(q.as_slice(), qd.as_slice()).unwrap();
                assert_relative_eq!(rs.state, cs.state, epsilon = 1e-12);
                assert_relative_eq!(rs.d_q, cs.d_q, epsilon = 1e-12);
                assert_relative_eq!(rs.d_qd, cs.d_qd, epsilon = 1e-12);
                let (rc, rj) = robot.sphere_centers_with_jacobians(q.as_slice()).unwrap();
                let (cc, cj) = cpp.sphere_centers(q.as_slice()).unwrap();
                assert_eq!(rc.len(), cc.len());
                for s in 0..rc.len() {
                    assert_relative_eq!(rc[s], cc[s], epsilon = 1e-12);
                    assert_relative_eq!(rj[s], cj[s], epsilon = 1e-12);
                }
                let (rp, rjp) = robot.end_effector_position(q.as_slice()).unwrap();
                let (cp, cjp) = cpp.end_effector_position(q.as_slice()).unwrap();
                assert_relative_eq!(rp, cp, epsilon = 1e-12);
                assert_relative_eq!(rjp, cjp, epsilon = 1e-12);
                if robot.workspace_dim() == 3 {
                    let (rt, ct) = (
                        robot.tool_pose(q.as_slice()).unwrap(),
                        cpp.tool_pose(q.as_slice()).unwrap(),
                    );
                    assert_relative_eq!(rt.rotation, ct.rotation, epsilon = 1e-12);
                    assert_relative_eq!(rt.position, ct.position, epsilon = 1e-12);
                    assert_relative_eq!(rt.angular, ct.angular, epsilon = 1e-12);
                    assert_relative_eq!(rt.linear, ct.linear, epsilon = 1e-12);
                }
                let rl = robot.link_poses(q.as_slice()).unwrap();
                let cl = cpp.link_poses(q.as_slice()).unwrap();
                for (a, b) in rl.iter().zip(&cl) {
                    assert_relative_eq!(a.to_homogeneous(), *b, epsilon = 1e-12);
                }
            }
        }
    }

    #[test]
    fn cpp_rejects_bad_input_with_a_message() {
        let robot = builtin("wam").unwrap();
        let cpp = CppRobot::new(&robot).unwrap();
        let err = cpp
            .workspace_state(&[0.0; 3], &[0.0; 7])
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("configuration has 3 values, the robot has 7 joints"),
            "{err}"
        );
    }
}

#[test]
fn urdf_mesh_collisions_are_covered_on_their_scaled_surface() {
    let dir = std::env::temp_dir().join(format!("clamp-urdf-mesh-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    // One triangle spanning x ∈ [0, 0.1], y ∈ [0, 0.2], z ∈ [0, 0.05] before scaling.
    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0.05\nvertex 0 0.2 0\nendloop\nendfacet\nendsolid t\n";
    std::fs::write(dir.join("meshes/part.stl"), stl).unwrap();
    let urdf = r#"<robot name="m"><link name="a"/><link name="b"><collision>
        <geometry><mesh filename="package://m/meshes/part.stl" scale="2 1 1"/></geometry></collision></link>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#;
    let robot = urdf_from_str(urdf, "m.urdf", &dir, &UrdfChainOptions::default()).unwrap();
    let centers = robot.sphere_centers(&[0.0]).unwrap();
    assert!(!centers.is_empty());
    for (c, s) in centers.iter().zip(robot.spheres()) {
        // Every centre lies in the scaled box [0, 0.2] × [0, 0.2] × [0, 0.05].
        assert!(
            c.x >= -1e-12 && c.x <= 0.2 + 1e-12 && c.y >= -1e-12 && c.y <= 0.2 + 1e-12,
            "{c}"
        );
        assert!(
            c.z >= -1e-12 && c.z <= 0.05 + 1e-12 && s.radius > 0.0,
            "{c}"
        );
    }
    // The scaled triangle (0,0,0), (0.2,0,0.05), (0,0.2,0) is covered, corners and inside; the
    // spheres hug it (robot::spheres::cover_mesh), so the far corner of its bounding box is not.
    let (a, b, c) = (
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.2, 0.0, 0.05),
        Vector3::new(0.0, 0.2, 0.0),
    );
    let covered = |p: Vector3<f64>| {
        centers
            .iter()
            .zip(robot.spheres())
            .any(|(q, s)| (q - p).norm() <= s.radius + 1e-12)
    };
    for i in 0..=10 {
        for j in 0..=10 - i {
            let p = a + (b - a) * (i as f64 / 10.0) + (c - a) * (j as f64 / 10.0);
            assert!(covered(p), "{p}");
        }
    }
    assert!(!covered(Vector3::new(0.2, 0.2, 0.05)));
    let missing = urdf.replace("part.stl", "absent.stl");
    let err = urdf_from_str(&missing, "m.urdf", &dir, &UrdfChainOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("absent.stl") && err.contains("not found"),
        "{err}"
    );
}
