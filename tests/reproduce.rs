//! `clamp reproduce` end to end on the shipped box-closing demonstrations.
#![cfg(feature = "gtsam")]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn clamp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-reproduce-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The box-closing skill, learned once per test run.
fn skill() -> &'static Path {
    static SKILL: OnceLock<PathBuf> = OnceLock::new();
    SKILL.get_or_init(|| learn("box_closing.json", &[]))
}

/// The box-closing skill as CLAMP's code learns it (`--align none`: no time warping).
fn clamp_reference_skill() -> &'static Path {
    static SKILL: OnceLock<PathBuf> = OnceLock::new();
    SKILL.get_or_init(|| learn("box_closing_align_none.json", &["--align", "none"]))
}

fn learn(name: &str, args: &[&str]) -> PathBuf {
    let path = scratch().join(name);
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/box_closing");
    let out = clamp()
        .arg("learn")
        .arg(&data)
        .args(args)
        .arg("--out")
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    path
}

fn reproduce(args: &[&str], name: &str) -> (Vec<Vec<f64>>, serde_json::Value) {
    reproduce_with(skill(), args, name)
}

fn reproduce_with(skill: &Path, args: &[&str], name: &str) -> (Vec<Vec<f64>>, serde_json::Value) {
    let dir = scratch();
    let (csv, report) = (
        dir.join(format!("{name}.csv")),
        dir.join(format!("{name}.json")),
    );
    let out = clamp()
        .arg("reproduce")
        .arg("--skill")
        .arg(skill)
        .args(args)
        .arg("--out")
        .arg(&csv)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (
        rows,
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap(),
    )
}

const NEW_START: &str = "0.2054,-0.4722,0.2625";

#[test]
fn a_point_robot_reproduces_box_closing_from_clamp_s_new_start() {
    let (rows, report) = reproduce(&["--robot", "point3d", "--start-pos", NEW_START], "point");
    assert_eq!(rows.len(), 250);
    let first = &rows[0];
    // columns: t, q1..q3, qd1..qd3, px, py, pz
    for (got, want) in first[7..10].iter().zip([0.2054, -0.4722, 0.2625]) {
        assert!((got - want).abs() < 1e-6, "start {got} vs {want}");
    }
    assert!(
        report["final_error"].as_f64().unwrap() < 1e-3 * report["initial_error"].as_f64().unwrap()
    );
    assert!(report["start_residual"].as_f64().unwrap() < 1e-6);
    assert!(report["errors"]["LearnedWorkspacePrior"].as_f64().is_some());
}

#[test]
fn the_jaco2_arm_and_the_point_robot_reproduce_the_same_end_effector_path() {
    let (point, _) = reproduce(
        &["--robot", "point3d", "--start-pos", NEW_START],
        "point-for-arm",
    );
    let (arm, report) = reproduce(
        &[
            "--robot",
            "jaco2",
            "--start-pos",
            NEW_START,
            "--seed-conf=-1.24,2.70,5.26,-1.10,-0.09,-1.83",
        ],
        "arm",
    );
    assert_eq!(report["robot"], "jaco2");
    let worst = point
        .iter()
        .zip(&arm)
        .map(|(p, a)| {
            (0..3)
                .map(|j| (p[7 + j] - a[13 + j]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    // The learned prior is the same; the joint-space smoothness prior differs between the robots
    // (q is the position for one, joint angles for the other), which moves the paths by about
    // a millimetre (1.1 mm measured).
    assert!(worst < 2e-3, "largest end-effector difference {worst} m");
}

#[test]
fn goals_and_via_points_are_reached() {
    let (rows, report) = reproduce(
        &[
            "--robot",
            "point3d",
            "--start-pos",
            NEW_START,
            "--goal-pos",
            "0.45,-0.1,0.1",
            "--via",
            "20:0.35,-0.3,0.2",
        ],
        "goal",
    );
    let last = rows.last().unwrap();
    for (got, want) in last[7..10].iter().zip([0.45, -0.1, 0.1]) {
        assert!((got - want).abs() < 1e-5, "goal {got} vs {want}");
    }
    assert!(report["goal_residual"].as_f64().unwrap() < 1e-5);
    let via = rows
        .iter()
        .min_by(|a, b| (a[0] - 20.0).abs().total_cmp(&(b[0] - 20.0).abs()))
        .unwrap();
    for (got, want) in via[7..10].iter().zip([0.35, -0.3, 0.2]) {
        assert!((got - want).abs() < 1e-5, "via {got} vs {want}");
    }
}

#[test]
fn impossible_reproductions_are_clear_errors() {
    let out_csv = scratch().join("bad.csv");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--robot", "planar-2link", "--start-conf", "0,0"],
            "moves its end effector in 2 dimensions",
        ),
        (
            &["--robot", "point3d"],
            "give the start as --start-conf or --start-pos",
        ),
        (
            &["--robot", "point3d", "--start-pos", "0,0"],
            "--start-pos has 2 values",
        ),
        (
            &[
                "--robot",
                "point3d",
                "--start-pos",
                NEW_START,
                "--via",
                "500:0,0,0",
            ],
            "a via-point's time must lie in",
        ),
        (
            &["--robot", "point3d", "--start-pos", NEW_START, "--via", "x"],
            "expected t:x,y[,z]",
        ),
        (
            &["--robot", "jaco2", "--start-pos", "2,2,2"],
            "out of reach: 3.464 m from the first joint of robot jaco2",
        ),
        (
            &[
                "--robot",
                "jaco2",
                "--start-pos",
                NEW_START,
                "--goal-pos",
                "0,0,-1.5",
            ],
            "goal = (0, 0, -1.5): out of reach",
        ),
        (
            &[
                "--robot",
                "point3d",
                "--start-pos",
                NEW_START,
                "--dataset",
                "NoSuchDataset",
            ],
            "unknown dataset \"NoSuchDataset\"; known datasets: OneObstacleDataset",
        ),
        (
            &[
                "--robot",
                "point3d",
                "--start-pos",
                NEW_START,
                "--init",
                "zigzag",
            ],
            "--init \"zigzag\"",
        ),
        (
            &[
                "--robot",
                "point3d",
                "--start-pos",
                NEW_START,
                "--fix-sigma",
                "-1",
            ],
            "fix_sigma",
        ),
    ];
    for (args, expected) in cases {
        let out = clamp()
            .arg("reproduce")
            .arg("--skill")
            .arg(skill())
            .args(*args)
            .arg("--out")
            .arg(&out_csv)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(expected) && !stderr.contains("panicked"),
            "{args:?}: expected {expected:?} in {stderr}"
        );
    }
    let missing = clamp()
        .args([
            "reproduce",
            "--skill",
            "/nonexistent/skill.json",
            "--robot",
            "point3d",
            "--start-pos",
            NEW_START,
            "--out",
        ])
        .arg(&out_csv)
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/skill.json"));
}

#[test]
fn the_new_obstacle_pushes_the_reproduction_away() {
    // CLAMP's box-closing obstacle (reference/gpmp2_datasets.md) on the point robot, whose body
    // is one 5 cm sphere: with the obstacle the path keeps its distance, without it it does not.
    use clamp::scene::field::Field;
    use clamp::scene::scene::{Scene, SceneSettings};
    let scene_path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/box_closing_obstacle.json");
    let field = Scene::load(&scene_path)
        .unwrap()
        .field(&SceneSettings::default(), &clamp::progress::Silent)
        .unwrap();
    let Field::Spatial(sdf) = &field else {
        panic!("a 3D scene gives a spatial field")
    };
    let clearance = |rows: &[Vec<f64>]| {
        rows.iter()
            .map(|r| {
                sdf.query(&nalgebra::Vector3::new(r[7], r[8], r[9]))
                    .distance
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (free, _) = reproduce(
        &["--robot", "point3d", "--start-pos", NEW_START],
        "no-obstacle",
    );
    let scene = scene_path.display().to_string();
    // σ_obs = 0.02: with the default 0.05 the MAP still grazes the obstacle by 4 mm, which
    // `reproduce` reports as a collision (exit status 3).
    let (avoiding, report) = reproduce(
        &[
            "--robot",
            "point3d",
            "--start-pos",
            NEW_START,
            "--scene",
            &scene,
            "--cost-sigma",
            "0.02",
        ],
        "obstacle",
    );
    let (before, after) = (clearance(&free), clearance(&avoiding));
    assert!(
        before < 0.05,
        "the learned path should pass the obstacle closely: {before}"
    );
    assert!(
        after > before + 0.01 && after > 0.04,
        "clearance {before} -> {after}"
    );
    assert!(report["errors"]["ObstacleSDFFactor"].as_f64().is_some());
}

const JACO2_SEED: &str = "--seed-conf=-1.24,2.70,5.26,-1.10,-0.09,-1.83";

fn obstacle_scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/scenes/box_closing_obstacle.json")
        .display()
        .to_string()
}

/// The demonstrations' last positions, one row each.
fn demo_final_positions() -> Vec<[f64; 3]> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/box_closing");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            let last: Vec<f64> = text
                .lines()
                .last()
                .unwrap()
                .split(',')
                .map(|v| v.parse().unwrap())
                .collect();
            [last[1], last[2], last[3]]
        })
        .collect()
}

#[test]
fn box_closing_on_the_jaco2_ends_within_the_demonstrations_final_spread() {
    // CLAMP's scenario without the obstacle: a new start, the learned skill completes the task,
    // so the box is closed where the demonstrations closed it, with either solver profile.
    for solver in ["corrected", "clamp"] {
        let (rows, report) = reproduce(
            &[
                "--robot",
                "jaco2",
                "--start-pos",
                NEW_START,
                JACO2_SEED,
                "--solver",
                solver,
            ],
            &format!("jaco2-free-{solver}"),
        );
        assert!(report["start_residual"].as_f64().unwrap() < 1e-3);
        assert_eq!(report["warnings"].as_array().unwrap().len(), 1, "{report}"); // Q₀'s floor
        let last = rows.last().unwrap();
        let finals = demo_final_positions();
        for axis in 0..3 {
            let lo = finals.iter().map(|p| p[axis]).fold(f64::INFINITY, f64::min);
            let hi = finals
                .iter()
                .map(|p| p[axis])
                .fold(f64::NEG_INFINITY, f64::max);
            let got = last[13 + axis];
            assert!(
                (lo..=hi).contains(&got),
                "{solver}: final position axis {axis}: {got} outside the demonstrations' [{lo}, {hi}]"
            );
        }
        // The demonstrations end at rest; so does the reproduction's end effector.
        let before = &rows[rows.len() - 2];
        let ee_speed = (0..3)
            .map(|a| ((last[13 + a] - before[13 + a]) / (last[0] - before[0])).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            ee_speed < 1e-3,
            "{solver}: final end-effector speed {ee_speed} m/s"
        );
        // The joints too, to within what the model leaves free: the skill holds the end
        // effector only, and the GP prior charges accelerations, not a steady self-motion, so
        // the corrected optimum may end turning the wrist slowly about the resting end effector
        // (0.02 rad/s here); CLAMP's settings stop before they move the null space.
        let speed = last[7..13].iter().map(|v| v.abs()).fold(0.0, f64::max);
        let bound = if solver == "clamp" { 1e-2 } else { 3e-2 };
        assert!(speed < bound, "{solver}: final joint speed {speed} rad/s");
    }
}

#[test]
fn box_closing_on_the_jaco2_avoids_clamp_s_new_obstacle() {
    // CLAMP's scenario with its new obstacle: the reproduction starts at the requested
    // position, and no body sphere penetrates the obstacle anywhere along a dense GP
    // interpolation (10 states per interval, checked in the report).
    let scene = obstacle_scene();
    let (rows, report) = reproduce(
        &[
            "--robot",
            "jaco2",
            "--start-pos",
            NEW_START,
            JACO2_SEED,
            "--scene",
            &scene,
        ],
        "jaco2-obstacle",
    );
    let first = &rows[0];
    for (got, want) in first[13..16].iter().zip([0.2054, -0.4722, 0.2625]) {
        assert!((got - want).abs() < 1e-3, "start {got} vs {want}");
    }
    assert!(report["start_residual"].as_f64().unwrap() < 1e-3);
    let clearance = &report["clearance"];
    assert!(clearance["checked_states"].as_u64().unwrap() >= 249 * 11);
    assert_eq!(report["out_of_grid"].as_u64(), Some(0));
    assert_eq!(report["collision_cost"].as_f64(), Some(0.0));
    let min = report["min_clearance"].as_f64().unwrap();
    assert!(
        min > 0.0,
        "a sphere penetrates the obstacle: clearance {min} m"
    );
}

#[test]
fn a_start_inside_the_obstacle_is_refused_before_solving() {
    let out = clamp()
        .args(["reproduce", "--skill"])
        .arg(skill())
        .args([
            "--robot",
            "point3d",
            "--start-pos",
            "0.32,-0.32,0.13",
            "--scene",
        ])
        .arg(obstacle_scene())
        .arg("--out")
        .arg(scratch().join("start-inside.csv"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("start position = [0.32, -0.32, 0.13]: inside an obstacle"),
        "{stderr}"
    );
}

#[test]
fn plot_draws_the_reproduction_figure() {
    let scene = obstacle_scene();
    let dir = scratch();
    let (png, svg) = (dir.join("figure5.png"), dir.join("figure5.svg"));
    for (name, file) in [("plot-png", &png), ("plot-svg", &svg)] {
        let file = file.display().to_string();
        reproduce(
            &[
                "--robot",
                "point3d",
                "--start-pos",
                NEW_START,
                "--scene",
                &scene,
                "--cost-sigma",
                "0.02",
                "--plot",
                &file,
            ],
            name,
        );
    }
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    assert!(bytes.len() > 50_000, "a real figure, not an empty canvas");
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "reproduction",
        "prior mean",
        "demonstrations",
        "p_z [m]",
        "z up",
    ] {
        assert!(text.contains(label), "SVG lacks {label:?}");
    }
    // The obstacle is drawn: yellow marks (OBSTACLE colour) appear in the path panel.
    assert!(text.contains("#E6B414"), "no obstacle drawn");
}

#[test]
fn the_rust_and_gtsam_backends_reproduce_box_closing_alike() {
    // CLAMP's JACO2 reproduction without and with the new obstacle, of the skill as CLAMP
    // learns it (--align none), solved by both backends (--cross-check) with CLAMP's settings,
    // which walk the same path on both. With the obstacle LM converges in 43 iterations; the
    // limit of 150 keeps a debug build quick should that change.
    let scene = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/scenes/box_closing_obstacle.json")
        .display()
        .to_string();
    let jaco2 = [
        "--robot",
        "jaco2",
        "--start-pos",
        NEW_START,
        "--seed-conf=-1.24,2.70,5.26,-1.10,-0.09,-1.83",
        "--backend",
        "rust",
        "--cross-check",
        "--solver",
        "clamp",
    ];
    let obstacle = ["--scene", scene.as_str(), "--max-iter", "150"];
    for (name, extra) in [
        ("jaco2-both", &[][..]),
        ("jaco2-obstacle-both", &obstacle[..]),
    ] {
        let args: Vec<&str> = jaco2.iter().chain(extra).copied().collect();
        let (_, report) = reproduce_with(clamp_reference_skill(), &args, name);
        assert_eq!(report["backend"], "rust");
        let c = &report["cross_check"];
        assert_eq!(c["gtsam_iterations"], c["rust_iterations"], "{name}: {c}");
        // Several iterations, so that the two backends are compared step by step (the free
        // reproduction converges in 3, the one around the obstacle in 43).
        assert!(c["rust_iterations"].as_u64().unwrap() >= 3, "{name}: {c}");
        assert!(c["max_abs_dq"].as_f64().unwrap() < 1e-5, "{name}: {c}");
        assert!(
            c["final_error_relative_difference"].as_f64().unwrap() < 1e-6,
            "{name}: {c}"
        );
    }
}

#[test]
fn a_goal_pose_puts_the_tool_frame_on_it() {
    // The tool pose where the free reproduction ends, rolled by 0.2 rad: reachable, and not
    // where the skill alone goes.
    let start = "--start-conf=0.5,3.5,1.5,-1.0,1.0,0.5";
    // From this start LM needs more than its default 200 iterations: 229 with CLAMP's own
    // preprocessing (--align none), 292 with the default smooth DTW alignment.
    let start = &[start, "--max-iter", "400"];
    let (rows, _) = reproduce(&[&["--robot", "jaco2"][..], start].concat(), "pose-free");
    let robot = clamp::robot::builtin::builtin("jaco2").unwrap();
    let last_q = |rows: &[Vec<f64>]| rows.last().unwrap()[1..7].to_vec();
    let tool = clamp::robot::fk_report::ToolPose::at(&robot, &last_q(&rows)).unwrap();
    let [x, y, z] = tool.position;
    let [roll, pitch, yaw] = tool.rpy;
    let pose = format!("--goal-pose={x},{y},{z},{},{pitch},{yaw}", roll + 0.2);
    let (rows, report) = reproduce(
        &[&["--robot", "jaco2", &pose][..], start].concat(),
        "pose-goal",
    );
    assert!(
        report["errors"]["GaussianPriorWorkspacePose"].is_number(),
        "{report}"
    );
    let reached = robot.tool_pose(&last_q(&rows)).unwrap();
    let target = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(x, y, z),
        nalgebra::UnitQuaternion::from_euler_angles(roll + 0.2, pitch, yaw),
    );
    let miss = (reached.position - target.translation.vector).norm();
    let turn = clamp::robot::lie::angle_so3(
        &(target
            .rotation
            .to_rotation_matrix()
            .into_inner()
            .transpose()
            * reached.rotation),
    );
    assert!(
        miss < 1e-3 && turn < 1e-3,
        "missed by {miss} m and {turn} rad"
    );
}
