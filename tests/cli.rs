//! The `clamp` binary end to end: outputs, exit codes and error messages.

use std::path::PathBuf;
use std::process::Command;

fn clamp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-cli-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn help_explains_the_plan_command() {
    let out = clamp().args(["plan", "--help"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for flag in [
        "--start-conf",
        "--goal-conf",
        "--total-time",
        "--steps",
        "--qc",
        "--out",
        "--report",
    ] {
        assert!(text.contains(flag), "--help lacks {flag}:\n{text}");
    }
}

#[test]
fn bad_plan_input_exits_non_zero_with_a_message_naming_the_value() {
    let dir = scratch("bad");
    let out_csv = dir.join("t.csv");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--start-conf", "0,0", "--goal-conf", "1"],
            "--goal-conf has 1 values",
        ),
        (
            &["--start-conf", "0,x", "--goal-conf", "1,1"],
            "--start-conf: value 2",
        ),
        (
            &["--start-conf", "0,0", "--goal-conf", "1,nan"],
            "--goal-conf: value 2 is NaN",
        ),
        (
            &["--start-conf", "0,0", "--goal-conf", "1,1", "--steps", "0"],
            "--steps must be at least 1",
        ),
        (
            &[
                "--start-conf",
                "0,0",
                "--goal-conf",
                "1,1",
                "--total-time",
                "-1",
            ],
            "total_time",
        ),
        (
            &["--start-conf", "0,0", "--goal-conf", "1,1", "--qc", "1,2,3"],
            "--qc: 3 values",
        ),
        (
            &[
                "--start-conf",
                "0,0",
                "--goal-conf",
                "1,1",
                "--start-vel",
                "1",
            ],
            "--start-vel has 1 values",
        ),
    ];
    for (args, expected) in cases {
        let out = clamp()
            .arg("plan")
            .args(*args)
            .arg("--out")
            .arg(&out_csv)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(expected),
            "{args:?}: expected {expected:?} in {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[cfg(feature = "gtsam")]
#[test]
fn plan_writes_a_trajectory_and_a_report() {
    let dir = scratch("plan");
    let (csv, report) = (dir.join("traj.csv"), dir.join("report.json"));
    let out = clamp()
        .args([
            "plan",
            "--start-conf",
            "-0.8,-1.7",
            "--goal-conf",
            "0,0.94",
            "--total-time",
            "2",
        ])
        .args(["--steps", "10", "--optimizer", "lm", "--out"])
        .arg(&csv)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,q1,q2,qd1,qd2");
    assert_eq!(lines.len(), 12);
    let last: Vec<f64> = lines[11].split(',').map(|v| v.parse().unwrap()).collect();
    assert!((last[0] - 2.0).abs() < 1e-12);
    assert!((last[1] - 0.0).abs() < 1e-6 && (last[2] - 0.94).abs() < 1e-6);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(json["backend"], "gtsam");
    assert_eq!(json["support_states"], 11);
    assert!(json["final_error"].as_f64().unwrap() < json["initial_error"].as_f64().unwrap());
    assert!(json["goal_residual"].as_f64().unwrap() < 1e-6);
}

#[cfg(not(feature = "gtsam"))]
#[test]
fn plan_without_the_gtsam_feature_says_how_to_get_it() {
    let dir = scratch("nogtsam");
    let out = clamp()
        .args(["plan", "--start-conf", "0", "--goal-conf", "1", "--out"])
        .arg(dir.join("t.csv"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("without the `gtsam` feature"));
}

/// Output into a pipe nobody reads (`clamp fk ... | head -1` once head has gone) ends the
/// process quietly, by SIGPIPE as other Unix tools do, never with a panic.
#[cfg(unix)]
#[test]
fn printing_into_a_closed_pipe_is_not_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader); // every write now fails with EPIPE
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args(["fk", "--robot", "wam", "--conf", "0,0,0,0,0,0,0"])
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        out.status.signal(),
        Some(libc::SIGPIPE),
        "{:?}: {stderr}",
        out.status
    );
}
