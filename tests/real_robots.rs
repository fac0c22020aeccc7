//! Real robot descriptions as they are published: the Franka Panda of example-robot-data in its
//! package layout (tests/fixtures/robots/). Forward kinematics against Franka's own
//! Denavit–Hartenberg parameters, every collision body in the model (the fingers branch off the
//! chain), `check` failing a motion whose fingertips are in a slab, `plan` going around with the
//! fingers, and the joint limits honoured or refused.

use clamp::robot::urdf::{load_urdf, UrdfChainOptions};
use clamp::robot::RobotModel;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const PANDA: &str =
    "tests/fixtures/robots/example-robot-data/robots/panda_description/urdf/panda.urdf";
/// Franka's "ready" pose.
const READY: [f64; 7] = [
    0.0,
    -FRAC_PI_4,
    0.0,
    -3.0 * FRAC_PI_4,
    0.0,
    FRAC_PI_2,
    FRAC_PI_4,
];

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn panda(options: &UrdfChainOptions) -> RobotModel {
    load_urdf(&repo(PANDA), options).unwrap()
}

fn clamp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-real-robots-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn conf(q: &[f64]) -> String {
    q.iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

/// The Panda's tool frame (panda_hand_tcp) from Franka's published modified DH parameters
/// (Craig's convention: T_i = Rx(α)·Tx(a)·Rz(θ)·Tz(d)), the flange 0.107 m along z, the hand
/// turned −π/4 about z and the TCP 0.1034 m in front of it; written independently of the URDF.
fn franka_dh_tool(q: &[f64; 7]) -> Isometry3<f64> {
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
    let alpha = [
        0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2,
    ];
    let rx = |t: f64| {
        Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), t),
        )
    };
    let rz = |t: f64| {
        Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t),
        )
    };
    let mut t = Isometry3::identity();
    for i in 0..7 {
        t = t
            * rx(alpha[i])
            * Isometry3::translation(a[i], 0.0, 0.0)
            * rz(q[i])
            * Isometry3::translation(0.0, 0.0, d[i]);
    }
    t * Isometry3::translation(0.0, 0.0, 0.107)
        * rz(-FRAC_PI_4)
        * Isometry3::translation(0.0, 0.0, 0.1034)
}

#[test]
fn the_panda_s_tool_frame_matches_franka_s_dh_parameters_and_ready_pose() {
    let robot = panda(&UrdfChainOptions::default());
    // The tool frame is found without --tip-link: the only leaf that is a bare frame.
    assert_eq!(
        robot.end_effector().frame.as_deref(),
        Some("panda_hand_tcp")
    );
    assert_eq!(robot.dof(), 7);
    let mut rng = 0x2545F4914F6CDD1Du64;
    let mut configurations = vec![READY];
    for _ in 0..20 {
        let mut q = [0.0; 7];
        for (j, v) in q.iter_mut().enumerate() {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            let u = (rng >> 11) as f64 / (1u64 << 53) as f64;
            let l = robot.limits();
            *v = l.lower[j] + u * (l.upper[j] - l.lower[j]);
        }
        configurations.push(q);
    }
    for q in &configurations {
        let expected = franka_dh_tool(q);
        let poses = robot.link_poses(q).unwrap();
        let ee = robot.end_effector();
        let tool = poses[ee.link] * Isometry3::from_parts(ee.point.into(), ee.orientation);
        let dp = (tool.translation.vector - expected.translation.vector).norm();
        let dr = tool.rotation.angle_to(&expected.rotation);
        assert!(dp < 1e-6 && dr < 1e-6, "q {q:?}: {dp} m, {dr} rad");
    }
    // Franka's documented ready pose (to the millimetre): the TCP 0.307 m in front of the base
    // at 0.487 m height, pointing down (a half turn about x).
    let tool = {
        let poses = robot.link_poses(&READY).unwrap();
        let ee = robot.end_effector();
        poses[ee.link] * Isometry3::from_parts(ee.point.into(), ee.orientation)
    };
    let p = tool.translation.vector;
    assert!((p - Vector3::new(0.307, 0.0, 0.487)).norm() < 1e-3, "{p}");
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    assert!(tool.rotation.angle_to(&down) < 1e-6);
}

#[test]
fn every_collision_body_of_the_panda_counts_and_what_is_left_out_is_named() {
    let robot = panda(&UrdfChainOptions::default());
    let labels: Vec<String> = robot
        .collision_shapes()
        .iter()
        .map(|s| s.label.clone())
        .collect();
    for link in [
        "panda_link1",
        "panda_link7",
        "panda_hand",
        "panda_leftfinger",
        "panda_rightfinger",
    ] {
        assert!(
            labels.iter().any(|l| l.contains(&format!("link {link},"))),
            "{link} missing from {labels:?}"
        );
    }
    // Four boxes per finger, each covered by spheres riding on the last chain link.
    let fingers = labels.iter().filter(|l| l.contains("finger")).count();
    assert_eq!(fingers, 8);
    let held: Vec<(&str, f64)> = robot
        .held_joints()
        .iter()
        .map(|h| (h.name.as_str(), h.value))
        .collect();
    assert_eq!(
        held,
        vec![("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0)]
    );
    // The base link does not move: its mesh is left out, and the warning says so.
    assert_eq!(robot.warnings().len(), 1, "{:?}", robot.warnings());
    assert!(robot.warnings()[0].contains("panda_link0"));
}

#[test]
fn held_fingers_open_with_hold_and_the_mimic_follows() {
    let closed = panda(&UrdfChainOptions::default());
    let open = panda(&UrdfChainOptions {
        hold: [("panda_finger_joint1".to_string(), 0.04)].into(),
        ..Default::default()
    });
    let held: Vec<f64> = open.held_joints().iter().map(|h| h.value).collect();
    assert_eq!(held, vec![0.04, 0.04]);
    // The finger shapes moved apart by 4 cm each; the rest of the model did not move.
    let centers = |r: &RobotModel| r.sphere_centers(&READY).unwrap();
    let (c, o) = (centers(&closed), centers(&open));
    assert_eq!(c.len(), o.len());
    let moved: Vec<f64> = c
        .iter()
        .zip(&o)
        .map(|(a, b)| (a - b).norm())
        .filter(|d| *d > 1e-9)
        .collect();
    assert!(!moved.is_empty());
    assert!(moved.iter().all(|d| (d - 0.04).abs() < 1e-9), "{moved:?}");
    // Holding a planned joint, an unknown one, or outside the limits is refused by name.
    for (joint, value, expected) in [
        ("panda_joint4", -1.0, "is planned"),
        ("panda_joint9", 0.0, "does not have"),
        ("panda_finger_joint1", 0.05, "outside its limits [0, 0.04]"),
    ] {
        let err = load_urdf(
            &repo(PANDA),
            &UrdfChainOptions {
                hold: [(joint.to_string(), value)].into(),
                ..Default::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains(joint) && err.contains(expected), "{err}");
    }
}

/// A trajectory CSV that holds `q` for one second.
fn held_trajectory(dir: &Path, q: &[f64; 7]) -> PathBuf {
    let mut csv = String::from("t,q1,q2,q3,q4,q5,q6,q7,qd1,qd2,qd3,qd4,qd5,qd6,qd7\n");
    for t in [0.0, 0.5, 1.0] {
        csv += &format!("{t},{},0,0,0,0,0,0,0\n", conf(q));
    }
    let path = dir.join("held.csv");
    std::fs::write(&path, csv).unwrap();
    path
}

/// A slab whose top is 2 cm above the ready pose's fingertips and 2.5 cm below the hand.
const SLAB: &str = r#"{"grid": {"origin": [-0.3, -0.5, -0.1], "cell_size": 0.01, "dims": [100, 100, 90]},
 "boxes": [{"center": [0.307, 0.0, 0.40], "size": [0.3, 0.3, 0.214], "rpy": [0, 0, 0]}]}"#;

#[test]
fn check_fails_a_motion_whose_fingertips_are_in_a_slab_on_both_engines() {
    let dir = scratch("slab");
    let scene = dir.join("slab.json");
    std::fs::write(&scene, SLAB).unwrap();
    let traj = held_trajectory(&dir, &READY);
    let engines: &[&str] = if cfg!(feature = "gtsam") {
        &["fcl", "rust"]
    } else {
        &["rust"]
    };
    for &engine in engines {
        let out = clamp()
            .args([
                "check",
                "--robot",
                &repo(PANDA).display().to_string(),
                "--scene",
            ])
            .arg(&scene)
            .args(["--engine", engine])
            .arg(&traj)
            .output()
            .unwrap();
        let t = text(&out);
        assert_eq!(out.status.code(), Some(3), "{engine}: {t}");
        assert!(t.contains("FAIL") && t.contains("finger"), "{engine}: {t}");
    }
    // Lift the hand 5 cm (joint 4 less bent): the slab is clear of everything.
    let mut lifted = READY;
    lifted[3] += 0.25;
    lifted[5] -= 0.1;
    let out = clamp()
        .args([
            "check",
            "--robot",
            &repo(PANDA).display().to_string(),
            "--scene",
        ])
        .arg(&scene)
        .arg(held_trajectory(&dir, &lifted))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
}

/// A bar between two ready-like poses turned ±0.8 rad about the base: only the fingertips
/// would graze it on the way (its top is 2 cm above them, the hand clears it).
const BAR: &str = r#"{"grid": {"origin": [-0.3, -0.6, -0.1], "cell_size": 0.01, "dims": [110, 120, 100]},
 "boxes": [{"center": [0.33, 0.0, 0.40], "size": [0.2, 0.08, 0.214], "rpy": [0, 0, 0]}]}"#;

fn plan_around_the_bar(dir: &Path, total_time: &str) -> (Output, PathBuf) {
    let scene = dir.join("bar.json");
    std::fs::write(&scene, BAR).unwrap();
    let (mut start, mut goal) = (READY, READY);
    start[0] = -0.8;
    goal[0] = 0.8;
    let out_csv = dir.join(format!("plan-{total_time}.csv"));
    let out = clamp()
        .args([
            "plan",
            "--backend",
            "rust",
            "--robot",
            &repo(PANDA).display().to_string(),
        ])
        .arg("--scene")
        .arg(&scene)
        .args(["--epsilon", "0.05", "--total-time", total_time])
        .arg(format!("--start-conf={}", conf(&start)))
        .arg(format!("--goal-conf={}", conf(&goal)))
        .arg("--out")
        .arg(&out_csv)
        .output()
        .unwrap();
    (out, out_csv)
}

#[test]
fn plan_takes_the_fingers_around_the_bar_within_the_limits_and_says_when_it_cannot() {
    let dir = scratch("bar");
    let (out, csv) = plan_around_the_bar(&dir, "2");
    assert!(out.status.success(), "{}", text(&out));
    let scene = dir.join("bar.json");
    let check = clamp()
        .args([
            "check",
            "--robot",
            &repo(PANDA).display().to_string(),
            "--scene",
        ])
        .arg(&scene)
        .arg(&csv)
        .output()
        .unwrap();
    assert!(check.status.success(), "{}", text(&check));
    // The straight line between the two poses puts the fingertips through the bar.
    let straight = clamp()
        .args([
            "check",
            "--robot",
            &repo(PANDA).display().to_string(),
            "--scene",
        ])
        .arg(&scene)
        .arg(straight_line(&dir))
        .output()
        .unwrap();
    assert_eq!(straight.status.code(), Some(3), "{}", text(&straight));
    assert!(text(&straight).contains("finger"), "{}", text(&straight));
    // In one second the base joint would need more than its 2.175 rad/s: the plan is written,
    // the command fails, and it names the shortest duration within the limits.
    let (out, _) = plan_around_the_bar(&dir, "1");
    let t = text(&out);
    assert_eq!(out.status.code(), Some(3), "{t}");
    assert!(
        t.contains("velocity limit") && t.contains("panda_joint1"),
        "{t}"
    );
    assert!(t.contains("takes at least"), "{t}");
}

fn straight_line(dir: &Path) -> PathBuf {
    let mut csv = String::from("t,q1,q2,q3,q4,q5,q6,q7,qd1,qd2,qd3,qd4,qd5,qd6,qd7\n");
    for i in 0..=20 {
        let s = i as f64 / 20.0;
        let mut q = READY;
        q[0] = -0.8 + 1.6 * s;
        csv += &format!("{},{},0.8,0,0,0,0,0,0\n", 2.0 * s, conf(&q));
    }
    let path = dir.join("straight.csv");
    std::fs::write(&path, csv).unwrap();
    path
}

#[test]
fn plan_refuses_a_start_outside_the_joint_limits_by_name() {
    let dir = scratch("limits");
    let mut start = READY;
    start[3] = 0.0; // panda_joint4 ∈ [−3.0718, −0.0698]
    let out = clamp()
        .args([
            "plan",
            "--backend",
            "rust",
            "--robot",
            &repo(PANDA).display().to_string(),
        ])
        .arg(format!("--start-conf={}", conf(&start)))
        .arg(format!("--goal-conf={}", conf(&READY)))
        .arg("--out")
        .arg(dir.join("never.csv"))
        .output()
        .unwrap();
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(
        t.contains("panda_joint4") && t.contains("-3.0718") && t.contains("-0.0698"),
        "{t}"
    );
}

#[test]
fn reproduction_on_the_panda_starts_inside_the_limits_and_stays_there() {
    // No --seed-conf: IK starts from zeros moved inside the limits (zero itself is outside
    // joint 4's), and every IK step is projected into them.
    let robot = panda(&UrdfChainOptions::default());
    let seed = robot.default_seed();
    let l = robot.limits();
    for j in 0..7 {
        assert!(
            seed[j] > l.lower[j] && seed[j] < l.upper[j],
            "joint {j}: {}",
            seed[j]
        );
    }
    let skill = clamp::examples::box_closing_skill().unwrap();
    let scenario = clamp::problem::reproduction::Scenario {
        start: clamp::problem::reproduction::Start::Position(nalgebra::DVector::from_vec(vec![
            0.35, -0.3, 0.3,
        ])),
        goal: None,
        via: vec![],
    };
    let initial = clamp::problem::init::track_skill(
        &skill,
        &robot,
        &scenario,
        None,
        &clamp::problem::init::TrackingSettings::default(),
    )
    .unwrap();
    for q in &initial.positions {
        for j in 0..7 {
            assert!(
                q[j] >= l.lower[j] && q[j] <= l.upper[j],
                "joint {j}: {}",
                q[j]
            );
        }
    }
}

#[test]
fn plan_refuses_a_start_in_self_collision_by_the_links_that_touch() {
    // Joint 4 folded to −3.0 rad with the rest at zero puts the wrist into the base link.
    let dir = scratch("self");
    let out = clamp()
        .args([
            "plan",
            "--backend",
            "rust",
            "--robot",
            &repo(PANDA).display().to_string(),
        ])
        .arg("--start-conf=0,0,0,-3.0,0,0,0")
        .arg(format!("--goal-conf={}", conf(&READY)))
        .arg("--out")
        .arg(dir.join("never.csv"))
        .output()
        .unwrap();
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(
        t.contains("start configuration")
            && t.contains("in self-collision")
            && t.contains("panda_link1"),
        "{t}"
    );
    // With the self-collision factors switched off the start is not refused, but the result
    // still is not passed: it is written, and plan exits 3 because it starts in self-collision.
    let out = clamp()
        .args([
            "plan",
            "--backend",
            "rust",
            "--robot",
            &repo(PANDA).display().to_string(),
        ])
        .args(["--self-collision", "off"])
        .arg("--start-conf=0,0,0,-3.0,0,0,0")
        .arg(format!("--goal-conf={}", conf(&READY)))
        .arg("--out")
        .arg(dir.join("off.csv"))
        .output()
        .unwrap();
    let t = text(&out);
    assert_eq!(out.status.code(), Some(3), "{t}");
    assert!(
        !t.contains("pinned there") && t.contains("self-collision"),
        "{t}"
    );
}

#[test]
fn the_obstacle_factors_of_plan_and_reproduce_see_the_fingers() {
    // The body spheres the obstacle factors push out of obstacles (plan's and reproduce's alike)
    // include the fingers': in the slab above, the deepest sphere at the ready pose is a
    // finger's, more than a centimetre deep.
    let robot = panda(&UrdfChainOptions::default());
    let field =
        clamp::examples::scene_field(&clamp::examples::scene(SLAB, "slab.json").unwrap()).unwrap();
    let c = clamp::clearance::check_configuration(&robot, &field, &READY).unwrap();
    assert!(c.min_clearance < -0.01, "{}", c.min_clearance);
    assert!(
        robot.sphere_body(c.min_sphere).contains("finger"),
        "{}",
        robot.sphere_body(c.min_sphere)
    );
}
