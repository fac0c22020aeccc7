//! Robot files and `clamp fk`: a DH file equals the built-in, bad files are clear errors.

mod common;

use approx::assert_relative_eq;
use clamp::robot::builtin::builtin;
use clamp::robot::file::load_robot_file;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-robot-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

const PLANAR_DH: &str = r#"{"name": "two", "dh": {"a": [0.5, 0.5], "alpha": [0, 0], "d": [0, 0]},
  "spheres": [{"link": 0, "center": [-0.25, 0, 0], "radius": 0.05}, {"link": "joint2", "center": [0, 0, 0], "radius": 0.05}],
  "end_effector": {"link": 1}, "workspace_dim": 2,
  "limits": {"lower": [-3, -3], "upper": [3, 3], "velocity": [1, 1]}}"#;

#[test]
fn a_dh_robot_file_matches_the_builtin_arm() {
    let dir = scratch("dh");
    let robot = load_robot_file(&write(&dir, "two.json", PLANAR_DH)).unwrap();
    let reference = builtin("planar-2link").unwrap();
    for q in [[0.3, -0.7], [2.0, 1.0]] {
        let a = robot.workspace_state(&q, &[0.5, 0.1]).unwrap();
        let b = reference.workspace_state(&q, &[0.5, 0.1]).unwrap();
        assert_relative_eq!(a.state, b.state, epsilon = 1e-15);
    }
    assert_eq!(robot.spheres()[1].link, 1);
    assert_eq!(robot.limits().velocity, vec![1.0, 1.0]);
}

#[test]
fn a_joints_robot_file_with_a_base_pose_moves_the_robot() {
    let dir = scratch("joints");
    let text = r#"{"base": {"xyz": [1, 2, 3]}, "joints": [{"type": "revolute", "axis": [0, 0, 1]},
        {"type": "prismatic", "xyz": [0.5, 0, 0], "axis": [1, 0, 0]}], "end_effector": {"link": 1, "point": [0.1, 0, 0]}}"#;
    let robot = load_robot_file(&write(&dir, "rp.json", text)).unwrap();
    let (p, _) = robot
        .end_effector_position(&[std::f64::consts::FRAC_PI_2, 0.2])
        .unwrap();
    assert_relative_eq!(p.as_slice(), &[1.0, 2.8, 3.0][..], epsilon = 1e-12);
}

#[test]
fn malformed_robot_files_name_the_file_and_the_problem() {
    let dir = scratch("bad");
    let cases = [
        (
            r#"{"dh": {"a": [1], "alpha": [0, 0], "d": [0]}}"#,
            "dh.alpha has 2 values",
        ),
        (
            r#"{"dh": {"a": [1], "alpha": [0], "d": [0]}, "joints": []}"#,
            "exactly one of",
        ),
        (
            r#"{"dh": {"a": [1], "alpha": [0], "d": [0]}, "colour": 1}"#,
            "unknown field `colour`",
        ),
        (
            r#"{"dh": {"a": [1], "alpha": [0], "d": [0]}, "spheres": [{"link": 0, "center": [0,0,0], "radius": -1}]}"#,
            "radius must be finite and >= 0",
        ),
        (
            r#"{"dh": {"a": [1], "alpha": [0], "d": [0]}, "spheres": [{"link": 3, "center": [0,0,0], "radius": 1}]}"#,
            "link 3 out of range",
        ),
        (
            r#"{"dh": {"a": [1], "alpha": [0], "d": [0]}, "spheres": [{"link": "wrist", "center": [0,0,0], "radius": 1}]}"#,
            "link \"wrist\" is not a link",
        ),
        (
            r#"{"dh": {"a": [1], "alpha": [0], "d": [0]}, "limits": {"lower": [1], "upper": [0]}}"#,
            "lower 1 > upper 0",
        ),
        (
            r#"{"joints": [{"type": "revolute", "axis": [0, 0, 0]}]}"#,
            "has no direction",
        ),
        (
            r#"{"joints": [{"type": "ball"}]}"#,
            "unknown variant `ball`",
        ),
        (r#"{"dh": {"a": [NaN], "alpha": [0], "d": [0]}}"#, "line 1"),
        (
            r#"{"dh": {"a": [], "alpha": [], "d": []}}"#,
            "at least one joint",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let path = write(&dir, &format!("bad{i}.json"), text);
        let err = load_robot_file(&path).unwrap_err().to_string();
        assert!(
            err.contains(&format!("bad{i}.json")) && err.contains(expected),
            "case {i}: expected {expected:?} in {err}"
        );
    }
    let err = load_robot_file(&dir.join("missing.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing.json: cannot read"), "{err}");
}

#[test]
fn fk_prints_json_that_matches_the_library() {
    let out = Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args([
            "fk",
            "--robot",
            "planar-2link",
            "--conf",
            "1.5707963267948966,-1.5707963267948966",
            "--vel",
            "1,0",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let p: Vec<f64> = serde_json::from_value(json["end_effector_position"].clone()).unwrap();
    assert_relative_eq!(p.as_slice(), &[0.5, 0.5][..], epsilon = 1e-12);
    let v: Vec<f64> = serde_json::from_value(json["end_effector_velocity"].clone()).unwrap();
    assert_relative_eq!(v.as_slice(), &[-0.5, 0.5][..], epsilon = 1e-12);
    assert_eq!(json["spheres"].as_array().unwrap().len(), 11);
}

#[test]
fn fk_rejects_bad_robots_and_configurations() {
    let dir = scratch("fkbad");
    let urdf = write(
        &dir,
        "broken.urdf",
        "<robot name=\"x\"><link name=\"a\"/></robot>",
    );
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--robot".into(), "r2d2".into(), "--conf".into(), "0".into()],
            "unknown robot \"r2d2\"",
        ),
        (
            vec![
                "--robot".into(),
                "wam".into(),
                "--conf".into(),
                "0,0".into(),
            ],
            "--conf has 2 values, the robot has 7 joints",
        ),
        (
            vec![
                "--robot".into(),
                "point2d".into(),
                "--conf".into(),
                "0,nan".into(),
            ],
            "--conf: value 2 is NaN",
        ),
        (
            vec![
                "--robot".into(),
                urdf.display().to_string(),
                "--conf".into(),
                "0".into(),
            ],
            "broken.urdf",
        ),
        (
            vec![
                "--robot".into(),
                "point2d".into(),
                "--conf".into(),
                "0,0".into(),
                "--vel".into(),
                "1".into(),
            ],
            "--vel has 1 values",
        ),
    ];
    for (args, expected) in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_clamp"))
            .arg("fk")
            .args(&args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(expected) && !stderr.contains("panicked"),
            "{args:?}: expected {expected:?} in {stderr}"
        );
    }
}
