//! `clamp check` and `clamp demo` end to end: the demo's reproductions pass the pre-execution
//! check, the paper's failure case (an obstacle in front of the box) fails it, and bad input is
//! named.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn clamp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-check-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn repo(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(path)
        .display()
        .to_string()
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// `clamp demo`, run once per test binary.
fn demo() -> &'static (PathBuf, String) {
    static DEMO: OnceLock<(PathBuf, String)> = OnceLock::new();
    DEMO.get_or_init(|| {
        let dir = scratch().join("demo");
        let out = clamp().arg("demo").arg("--out").arg(&dir).output().unwrap();
        assert!(out.status.success(), "{}", text(&out));
        (dir, String::from_utf8_lossy(&out.stdout).into_owned())
    })
}

fn demo_file(name: &str) -> String {
    demo().0.join(name).display().to_string()
}

fn check(args: &[&str]) -> Output {
    clamp().arg("check").args(args).output().unwrap()
}

/// The demo's files and verdicts are tested through the library (tests/pipeline.rs); here, that
/// the command writes them and prints its table.
#[test]
fn the_demo_command_writes_its_files_and_prints_its_table() {
    let (dir, stdout) = demo();
    for scene in ["free", "obstacle", "blocked"] {
        for ext in ["csv", "report.json", "check.json", "png"] {
            let f = dir.join(format!("box_closing-{scene}.{ext}"));
            assert!(f.is_file(), "missing {}", f.display());
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["all_as_expected"], true);
    for word in [
        "scene", "verdict", "free", "obstacle", "blocked", "success:",
    ] {
        assert!(stdout.contains(word), "summary lacks {word:?}:\n{stdout}");
    }
}

#[test]
fn check_passes_the_reproduction_around_clamp_s_obstacle() {
    let out = check(&[
        "--robot",
        "jaco2",
        "--scene",
        &repo("data/scenes/box_closing_obstacle.json"),
        "--skill",
        &demo_file("box_closing.skill.json"),
        &demo_file("box_closing-obstacle.csv"),
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["verdict"], "pass");
    let collision = &report["collision"];
    assert_eq!(collision["checked_states"], 249 * 11 + 1);
    assert_eq!(collision["colliding_states"], 0);
    let closest = collision["closest"]["distance"].as_f64().unwrap();
    assert!(closest > 0.0 && closest < 0.05, "{closest}");
    assert!(report["limit_violations"].as_array().unwrap().is_empty());
    let success = &report["success"];
    assert_eq!(success["demonstrations"].as_array().unwrap().len(), 6);
    assert_eq!(success["pass"], true);
}

#[test]
fn check_fails_the_paper_s_failure_case_on_its_success_score() {
    let out = check(&[
        "--robot",
        "jaco2",
        "--scene",
        &repo("data/scenes/box_closing_blocked.json"),
        "--skill",
        &demo_file("box_closing.skill.json"),
        &demo_file("box_closing-blocked.csv"),
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    let t = text(&out);
    assert!(t.contains("verdict     FAIL"), "{t}");
    assert!(t.contains("success: the end effector's path scores"), "{t}");
    assert!(!t.contains("collision:"), "{t}");
}

#[test]
fn check_finds_the_collision_of_the_unobstructed_reproduction_with_the_obstacle() {
    // Reproduced without the obstacle, the skill runs straight through it.
    let out = check(&[
        "--robot",
        "jaco2",
        "--scene",
        &repo("data/scenes/box_closing_obstacle.json"),
        &demo_file("box_closing-free.csv"),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["verdict"], "fail");
    let c = &report["collision"];
    assert!(c["colliding_states"].as_u64().unwrap() > 10, "{c}");
    // A body sphere inside a box: the depth is known exactly.
    assert!(c["closest"]["distance"].as_f64().unwrap() < -0.01, "{c}");
    assert!(
        c["closest"]["link"].as_str().unwrap().starts_with("link"),
        "{c}"
    );
    assert!(report["success"].is_null());
    let reason = report["reasons"][0].as_str().unwrap();
    assert!(reason.starts_with("collision:"), "{reason}");
}

#[cfg(feature = "gtsam")]
#[test]
fn the_fcl_and_rust_engines_report_the_same_closest_approach() {
    let closest = |engine: &str| {
        let out = check(&[
            "--robot",
            "jaco2",
            "--scene",
            &repo("data/scenes/box_closing_obstacle.json"),
            &demo_file("box_closing-obstacle.csv"),
            "--engine",
            engine,
            "--json",
        ]);
        assert!(out.status.success(), "{}", text(&out));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(report["collision"]["engine"], engine);
        report["collision"]["closest"].clone()
    };
    let (fcl, rust) = (closest("fcl"), closest("rust"));
    let d = |v: &serde_json::Value| v["distance"].as_f64().unwrap();
    assert!((d(&fcl) - d(&rust)).abs() < 1e-9, "{fcl} vs {rust}");
    assert_eq!(fcl["time"], rust["time"]);
    assert_eq!(fcl["robot_shape"], rust["robot_shape"]);
}

const URDF: &str = r#"<robot name="limited">
  <link name="base"/>
  <link name="a"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="b"><collision><origin xyz="0.2 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="0.5"/></joint>
</robot>"#;

#[test]
fn check_reports_joint_and_velocity_limit_violations() {
    let dir = scratch();
    let urdf = dir.join("limited.urdf");
    std::fs::write(&urdf, URDF).unwrap();
    // j1 goes to 1.2 (beyond 1); j2 moves at 0.8 rad/s (beyond 0.5).
    let traj = dir.join("limits.csv");
    let mut csv = String::from("t,q1,q2,qd1,qd2\n");
    for i in 0..=10 {
        let t = i as f64 * 0.1;
        csv += &format!("{t},{},{},1.2,0.8\n", 1.2 * t, 0.8 * t);
    }
    std::fs::write(&traj, csv).unwrap();
    let out = check(&[
        "--robot",
        &urdf.display().to_string(),
        traj.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let v = report["limit_violations"].as_array().unwrap();
    let kinds: Vec<(u64, &str)> = v
        .iter()
        .map(|x| (x["joint"].as_u64().unwrap(), x["kind"].as_str().unwrap()))
        .collect();
    assert_eq!(kinds, [(0, "position"), (1, "velocity")]);
    let position = &v[0];
    assert!(
        (position["value"].as_f64().unwrap() - 1.2).abs() < 1e-9,
        "{position}"
    );
    assert_eq!(position["limit"], 1.0);
    assert_eq!(position["name"], "j1");
}

#[test]
fn bad_input_is_named() {
    let dir = scratch();
    let write = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        p.display().to_string()
    };
    let malformed = write(
        "malformed.csv",
        "t,q1,q2,qd1,qd2\n0,0,0,0,0\n0.1,0,abc,0,0\n",
    );
    let two_dof = write("two.csv", "t,q1,q2,qd1,qd2\n0,0,0,0,0\n0.1,0,0,0,0\n");
    let uneven = write("uneven.csv", "t,q1,qd1\n0,0,0\n0.1,0,0\n0.3,0,0\n");
    let planar_scene = write(
        "planar.json",
        r#"{"boxes": [{"center": [0, 0], "size": [1, 1]}]}"#,
    );
    let jaco_short = write(
        "short.csv",
        "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6\n0,0,0,0,0,0,0,0,0,0,0,0,0\n0.16,0,0,0,0,0,0,0,0,0,0,0,0\n",
    );
    let skill = demo_file("box_closing.skill.json");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--robot", "jaco2", &malformed],
            "line 3, column q2: \"abc\" is not a number",
        ),
        (
            vec!["--robot", "jaco2", &two_dof],
            "2 values, the robot has 6 joints",
        ),
        (
            vec!["--robot", "point1d", &two_dof],
            "unknown robot \"point1d\"",
        ),
        (vec!["--robot", "point2d", &uneven], "equally spaced"),
        (
            vec!["--robot", "jaco2", "--scene", &planar_scene, &jaco_short],
            "the scene is 2-D but robot jaco2 works in 3-D",
        ),
        (
            vec!["--robot", "jaco2", "--skill", &skill, &jaco_short],
            "the trajectory has 2 states",
        ),
        (
            vec![
                "--robot",
                "jaco2",
                "--dataset",
                "NoSuchDataset",
                &jaco_short,
            ],
            "NoSuchDataset",
        ),
        (
            vec![
                "--robot",
                "jaco2",
                "--states-per-interval",
                "5000",
                &jaco_short,
            ],
            "states_per_interval",
        ),
        (vec!["--robot", "jaco2", "missing.csv"], "missing.csv"),
    ];
    for (args, want) in cases {
        let out = check(&args);
        // 1 for a value the command refuses, 2 for one clap's parser refuses; never a panic.
        assert!(
            matches!(out.status.code(), Some(1) | Some(2)),
            "{args:?}: {}",
            text(&out)
        );
        let t = text(&out);
        assert!(t.contains(want), "{args:?}: expected {want:?} in:\n{t}");
        assert!(!t.contains("panicked"), "{t}");
    }
}

#[test]
/// What the batch writes is tested through the library (tests/pipeline.rs); here, the command's
/// table and exit status.
fn the_batch_command_prints_its_table_and_fails_on_an_unsolvable_scenario() {
    let dir = scratch().join("batch");
    std::fs::create_dir_all(&dir).unwrap();
    // One scenario passes, one fails its check, one cannot be solved.
    let file = repo("tests/fixtures/batch/box_closing_scenarios.json");
    let out_dir = dir.join("out");
    let batch = || {
        clamp()
            .args([
                "reproduce",
                "--robot",
                "jaco2",
                "--backend",
                "rust",
                "--skill",
            ])
            .arg(demo_file("box_closing.skill.json"))
            .arg("--batch")
            .arg(&file)
            .arg("--out-dir")
            .arg(&out_dir)
            .output()
            .unwrap()
    };
    let out = batch();
    // One scenario cannot be solved: the batch says so and fails, after writing the others.
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let t = text(&out);
    assert!(
        t.contains("unreachable: error: ") && t.contains("out of reach"),
        "{t}"
    );
    for name in ["clamp-start", "blocked"] {
        for ext in ["csv", "report.json", "check.json"] {
            assert!(
                out_dir.join(format!("{name}.{ext}")).is_file(),
                "{name}.{ext}"
            );
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(
        (&summary["passed"], &summary["failed"], &summary["errors"]),
        (&1.into(), &1.into(), &1.into()),
        "{summary}"
    );
    let scenarios = summary["scenarios"].as_array().unwrap();
    let verdicts: Vec<&str> = scenarios
        .iter()
        .map(|s| s["verdict"].as_str().unwrap())
        .collect();
    assert_eq!(verdicts, ["pass", "fail", "error"]);
    // The batch's answer for a scenario is the single run's: the demo solved the same one.
    let single: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(demo_file("box_closing-free.report.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(scenarios[0]["iterations"], single["iterations"]);
    assert_eq!(scenarios[0]["final_error"], single["final_error"]);
}

/// GPMP2's WAM start (WAMPlannerExample) and a goal position for its tool.
const WAM_START: &str = "-0.8,-1.70,1.64,1.29,1.1,-0.106,2.2";
const WAM_GOAL_POS: &str = "0.5,0.3,0.2";

/// `clamp plan` on the WAM to WAM_GOAL_POS with `extra` flags and `backend`: its output, the
/// trajectory and the report.
fn plan_to_position(
    name: &str,
    backend: &str,
    extra: &[&str],
) -> (Output, String, serde_json::Value) {
    let dir = scratch();
    let (traj, report) = (
        dir.join(format!("{name}.csv")),
        dir.join(format!("{name}.json")),
    );
    let out = clamp()
        .args(["plan", "--robot", "wam", "--backend", backend])
        .arg(format!("--start-conf={WAM_START}"))
        .arg(format!("--goal-pos={WAM_GOAL_POS}"))
        .args(extra)
        .arg("--out")
        .arg(&traj)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    let json = std::fs::read_to_string(&report)
        .map(|t| serde_json::from_str(&t).unwrap())
        .unwrap_or(serde_json::Value::Null);
    (out, traj.display().to_string(), json)
}

#[test]
fn a_plan_keeping_the_tool_s_z_axis_passes_check_s_orientation_report_and_one_without_fails() {
    let backends: &[&str] = if cfg!(feature = "gtsam") {
        &["gtsam", "rust"]
    } else {
        &["rust"]
    };
    for &backend in backends {
        let (out, held, report) = plan_to_position(
            &format!("held-{backend}"),
            backend,
            &["--keep-orientation", "z"],
        );
        assert!(out.status.success(), "{}", text(&out));
        // The goal position is reached within 1 mm, with the tool's z axis kept within 5 deg.
        let miss = report["goal_position_error"].as_f64().unwrap();
        assert!(miss < 1e-3, "{backend}: goal missed by {miss} m");
        assert_eq!(report["orientation"]["pass"], true, "{report}");
        let out = check(&["--robot", "wam", &held, "--keep-orientation", "z", "--json"]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out));
        let checked: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let o = &checked["orientation"];
        assert!(o["max_deg"].as_f64().unwrap() < 5.0, "{o}");
        assert_eq!(o["per_state_deg"].as_array().unwrap().len(), 11);

        let (out, free, report) = plan_to_position(&format!("free-{backend}"), backend, &[]);
        assert!(out.status.success(), "{}", text(&out));
        let miss = report["goal_position_error"].as_f64().unwrap();
        assert!(miss < 1e-3, "{backend}: goal missed by {miss} m");
        let out = check(&["--robot", "wam", &free, "--keep-orientation", "z"]);
        assert_eq!(out.status.code(), Some(3), "{}", text(&out));
        let said = text(&out);
        assert!(
            said.contains("FAIL") && said.contains("orientation: the tool's z axis departs"),
            "{said}"
        );
        // A looser tolerance than the free plan's tilt passes it.
        let out = check(&[
            "--robot",
            "wam",
            &free,
            "--keep-orientation",
            "z",
            "--orientation-tolerance",
            "179",
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    }
}

#[test]
fn tool_goal_and_orientation_flags_name_their_bad_values() {
    let cases: [(&[&str], &str); 5] = [
        (
            &["--goal-pos=0.5,0.3,0.2", "--keep-orientation", "w"],
            "give x, y or z",
        ),
        (
            &[
                "--goal-pos=0.5,0.3,0.2",
                "--keep-orientation",
                "z",
                "--orientation-tolerance",
                "0",
            ],
            "--orientation-tolerance must be in (0, 180)",
        ),
        (
            &["--goal-pose=0.5,0.3,0.2,0,0"],
            "--goal-pose: a goal pose is 6 finite values",
        ),
        (
            &["--goal-pos=0.5,0.3"],
            "--goal-pos has 2 values; robot wam works in 3-D",
        ),
        (
            &["--goal-pos=0.5,0.3,0.2", "--goal-sigma", "-1"],
            "--goal-sigma must be finite and > 0",
        ),
    ];
    for (args, expected) in cases {
        let out = clamp()
            .args(["plan", "--robot", "wam"])
            .arg(format!("--start-conf={WAM_START}"))
            .args(args)
            .arg("--out")
            .arg(scratch().join("bad.csv"))
            .output()
            .unwrap();
        // 1 for a value the command refuses, 2 for one clap's parser refuses; never a panic.
        assert!(
            matches!(out.status.code(), Some(1) | Some(2)),
            "{args:?}: {}",
            text(&out)
        );
        assert!(text(&out).contains(expected), "{args:?}: {}", text(&out));
    }
    // A tool goal with no robot, and no goal at all.
    let out = clamp()
        .args(["plan", "--start-conf=0,0", "--goal-pos=1,1", "--out"])
        .arg(scratch().join("bad.csv"))
        .output()
        .unwrap();
    assert!(text(&out).contains("give --robot too"), "{}", text(&out));
    let out = clamp().args(["plan", "--start-conf=0,0"]).output().unwrap();
    assert!(!out.status.success());
}
