//! From solution to robot: the dense trajectory is the library's GP interpolation, retiming keeps
//! the path and lands on the binding limit so that `check` passes it, every format reads back
//! what was written, and the CLI's `--rate`/`--retime`/`--export` and `clamp export` do the
//! same as the library, with clear errors.

mod common;

use clamp::check::{check_dense, check_trajectory, CheckSettings};
use clamp::gp;
use clamp::robot::builtin::builtin;
use clamp::robot::limits::LimitKind;
use clamp::trajectory::format::{self, TrajectoryFormat};
use clamp::trajectory::{peak_rates, retime, RetimeSettings, Trajectory};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn clamp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-dense-test-{}-{name}", std::process::id()));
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

/// GPMP2's WAM example planned by `clamp plan` (the README's command), once per test binary:
/// a real solution, 11 states 0.2 s apart, collision-free among the desk's boxes.
fn wam_plan() -> &'static (PathBuf, Trajectory) {
    static PLAN: OnceLock<(PathBuf, Trajectory)> = OnceLock::new();
    PLAN.get_or_init(|| {
        let path = scratch("wam").join("wam.csv");
        let out = clamp()
            .args(["plan", "--robot", "wam", "--dataset", "WAMDeskDataset"])
            .arg("--start-conf=-0.8,-1.7,1.64,1.29,1.1,-0.106,2.2")
            .arg("--goal-conf=0,0.94,0,1.6,0,-0.919,1.55")
            .args([
                "--total-time",
                "2",
                "--steps",
                "10",
                "--obs-check-inter",
                "9",
            ])
            .args([
                "--cost-sigma",
                "0.02",
                "--epsilon",
                "0.2",
                "--optimizer",
                "lm",
            ])
            .args(["--backend", "rust", "--out"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out));
        let traj = Trajectory::load_csv(&path).unwrap();
        (path, traj)
    })
}

/// The WAM's velocity and acceleration limits for these tests: slow enough that the plan (2 s)
/// breaks them.
const WAM_VELOCITY: &str = "0.8,0.8,0.8,0.8,1.2,1.2,1.2";
const WAM_ACCELERATION: &str = "1.5";

fn limited_wam() -> clamp::robot::RobotModel {
    let wam = builtin("wam").unwrap();
    let mut limits = wam.limits().clone();
    limits.velocity = vec![0.8, 0.8, 0.8, 0.8, 1.2, 1.2, 1.2];
    limits.acceleration = vec![1.5; 7];
    wam.with_limits(limits).unwrap()
}

#[test]
fn the_dense_trajectory_is_the_gp_interpolation_of_the_solution() {
    let (_, traj) = wam_plan();
    // 10 states per 0.2 s interval: 55 Hz puts a sample on every GP-interpolated state.
    let dense = traj.sample(55.0).unwrap();
    // The mean does not depend on Qc: a random SPD one gives the same states.
    let qc = common::Lcg::new(7).spd(7);
    let gp = gp::interpolate_dense(traj, &qc, 10).unwrap();
    assert_eq!(dense.len(), gp.len());
    for (k, g) in gp.iter().enumerate() {
        assert!((dense.times[k] - g.time).abs() < 1e-12, "{k}");
        assert!((&dense.positions[k] - &g.position).amax() < 1e-10, "{k}");
        assert!((&dense.velocities[k] - &g.velocity).amax() < 1e-10, "{k}");
    }
    // Support states are kept exactly, the last one included.
    assert_eq!(dense.positions[0], traj.positions[0]);
    assert_eq!(dense.positions[dense.len() - 1], traj.positions[10]);
    assert_eq!(dense.duration(), traj.duration());
    // Accelerations are the GP velocity's derivative (central differences inside intervals).
    let e = 1e-6;
    for t in [0.05, 0.33, 1.01, 1.77] {
        let s = traj.sample_at(&[t - e, t, t + e]).unwrap();
        let numeric = (&s.velocities[2] - &s.velocities[0]) / (2.0 * e);
        assert!((numeric - &s.accelerations[1]).amax() < 1e-5, "t = {t}");
    }
    // At 100 Hz: 201 samples, 10 ms apart, through the end.
    let at_100 = traj.sample(100.0).unwrap();
    assert_eq!(at_100.len(), 201);
    assert!((at_100.rate().unwrap() - 100.0).abs() < 1e-9);
}

#[test]
fn retiming_keeps_the_path_and_brings_the_solution_within_the_limits() {
    let (_, traj) = wam_plan();
    let robot = limited_wam();
    let settings = CheckSettings::default();
    // The plan itself leaves the limits.
    let before = check_trajectory(&robot, traj, None, None, &settings).unwrap();
    assert!(!before.passed());
    assert!(before
        .limit_violations
        .iter()
        .any(|v| v.kind == LimitKind::Acceleration));

    let names: Vec<String> = robot.joints().iter().map(|j| j.name.clone()).collect();
    let r = retime(
        traj,
        &robot.limits().velocity,
        &robot.limits().acceleration,
        &names,
        &RetimeSettings::default(),
    )
    .unwrap();
    assert!(r.factor > 1.0, "{}", r.factor);
    assert!((r.duration - 2.0 * r.factor).abs() < 1e-12);
    assert_eq!(r.trajectory.positions, traj.positions, "the same path");
    // The GP interpolation of the retimed trajectory passes check's limit test ...
    let after = check_trajectory(&robot, &r.trajectory, None, None, &settings).unwrap();
    assert!(after.limit_violations.is_empty(), "{:?}", after.reasons);
    // ... and is as fast as uniform scaling allows: the binding joint sits on its limit.
    let peaks = peak_rates(&r.trajectory);
    let l = robot.limits();
    let tightest = (0..7)
        .map(|j| {
            (peaks.velocity[j].0 / l.velocity[j]).max(peaks.acceleration[j].0 / l.acceleration[j])
        })
        .fold(0.0, f64::max);
    assert!((tightest - 1.0).abs() < 1e-9, "{tightest}");
    // A little faster breaks a limit.
    let faster = Trajectory::new(
        r.trajectory.delta_t * 0.99,
        r.trajectory.positions.clone(),
        r.trajectory.velocities.iter().map(|v| v / 0.99).collect(),
    )
    .unwrap();
    assert!(!check_trajectory(&robot, &faster, None, None, &settings)
        .unwrap()
        .limit_violations
        .is_empty());
    // At 100 Hz the retimed trajectory passes the dense check as well, collisions included.
    let desk = clamp::scene::datasets::Dataset::from_name("WAMDeskDataset")
        .unwrap()
        .map()
        .scene();
    let dense = r.trajectory.sample(100.0).unwrap();
    let report = check_dense(&robot, &dense, Some(&desk), &settings).unwrap();
    assert!(report.passed(), "{:?}", report.reasons);
    assert!(report.dense);
}

#[test]
fn every_format_reads_back_what_was_written() {
    let (_, traj) = wam_plan();
    let dense = traj.sample(100.0).unwrap();
    let names: Vec<String> = (1..=7).map(|j| format!("wam_joint_{j}")).collect();
    let dir = scratch("formats");
    for (format, file) in [
        (TrajectoryFormat::Csv, "t.csv"),
        (TrajectoryFormat::Json, "t.json"),
        (TrajectoryFormat::RosYaml, "t.yaml"),
        (TrajectoryFormat::RosJson, "t.ros.json"),
    ] {
        let path = dir.join(file);
        format::save(&dense, &names, format, &path).unwrap();
        let back = format::load(&path).unwrap();
        let t = &back.trajectory;
        assert_eq!(t.positions, dense.positions, "{file}");
        assert_eq!(t.velocities, dense.velocities, "{file}");
        assert_eq!(t.accelerations, dense.accelerations, "{file}");
        // ROS holds time to the nanosecond; CSV and clamp's JSON to the bit.
        let tolerance = match format {
            TrajectoryFormat::RosYaml | TrajectoryFormat::RosJson => 5e-10,
            _ => 0.0,
        };
        for (a, b) in t.times.iter().zip(&dense.times) {
            assert!((a - b).abs() <= tolerance, "{file}: {a} vs {b}");
        }
        let want_names: &[String] = if format == TrajectoryFormat::Csv {
            &[]
        } else {
            &names
        };
        assert_eq!(back.joint_names, want_names, "{file}");
    }
    // The YAML is a JointTrajectory message: its keys, ROS 2's Duration, numbers a YAML 1.1
    // reader takes as floats (a point and a signed exponent).
    let yaml = std::fs::read_to_string(dir.join("t.yaml")).unwrap();
    for key in [
        "joint_names:",
        "points:",
        "time_from_start:",
        "nanosec:",
        "accelerations:",
    ] {
        assert!(yaml.contains(key), "{key}");
    }
    let exponent = yaml_1_1_unreadable_number(&yaml);
    assert!(
        exponent.is_none(),
        "a YAML 1.1 reader would not take {exponent:?} as a float"
    );
    // ROS 1's Duration field names are read too.
    let ros1 = r#"{"joint_names": ["a"], "points": [
        {"positions": [0.0], "velocities": [0.0], "accelerations": [0.0], "time_from_start": {"secs": 0, "nsecs": 0}},
        {"positions": [1.0], "velocities": [0.5], "accelerations": [0.0], "time_from_start": {"secs": 1, "nsecs": 500000000}}]}"#;
    let back = format::parse(ros1, TrajectoryFormat::Json).unwrap();
    assert_eq!(back.trajectory.times, vec![0.0, 1.5]);
}

/// A number written like `1e-5` (no point) or `2.5e5` (unsigned exponent), if any.
fn yaml_1_1_unreadable_number(text: &str) -> Option<String> {
    text.split([' ', ',', '[', ']', '\n'])
        .filter(|w| w.contains('e') && w.parse::<f64>().is_ok())
        .find(|w| {
            let (m, e) = w.split_once('e').unwrap();
            !m.contains('.') || !(e.starts_with('-') || e.starts_with('+'))
        })
        .map(str::to_string)
}

#[test]
fn bad_files_are_named_with_what_is_wrong() {
    let dir = scratch("bad");
    let cases = [
        (
            "no_acc.yaml",
            "joint_names: [a]\npoints:\n  - positions: [0.0]\n    time_from_start: {sec: 0, nanosec: 0}\n  - positions: [1.0]\n    time_from_start: {sec: 1, nanosec: 0}\n",
            "points[0].velocities has 0 values for 1 joint names",
        ),
        (
            "backwards.csv",
            "t,q1,qd1,qdd1\n0,0,0,0\n0.5,1,0,0\n0.2,1,0,0\n",
            "times must increase",
        ),
        ("other.json", r#"{"format": "something", "version": 1}"#, "clamp trajectory"),
        ("t.txt", "", "unknown trajectory format"),
    ];
    for (file, body, want) in cases {
        let path = dir.join(file);
        std::fs::write(&path, body).unwrap();
        let err = format::load(&path).unwrap_err().to_string();
        assert!(err.contains(want), "{file}: expected {want:?} in {err}");
        assert!(err.contains(file), "{file}: the file is named in {err}");
    }
}

#[test]
fn the_cli_retimes_samples_exports_and_checks() {
    let (plan, traj) = wam_plan();
    let dir = scratch("cli");
    let exported = dir.join("wam.yaml");
    let limits = [
        "--max-velocity",
        WAM_VELOCITY,
        "--max-acceleration",
        WAM_ACCELERATION,
    ];
    let (gif, html) = (dir.join("wam.gif"), dir.join("wam.html"));
    let out = clamp()
        .arg("export")
        .arg(plan)
        .args(["--robot", "wam", "--retime", "--rate", "100", "--export"])
        .arg(&exported)
        .args(limits)
        .args(["--dataset", "WAMDeskDataset", "--fps", "10", "--animate"])
        .arg(&gif)
        .arg("--view")
        .arg(&html)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let t = text(&out);
    assert!(t.contains("retimed: 2.000 s -> "), "{t}");
    assert!(t.contains("exported: "), "{t}");
    // The animation and the viewer of the retimed motion (tests/viewer.rs looks at what they draw).
    assert!(t.contains("animated: ") && t.contains("viewer: "), "{t}");
    assert!(std::fs::read(&gif).unwrap().starts_with(b"GIF89a"));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<canvas"), "the viewer draws on a canvas");
    // The same as the library.
    let robot = limited_wam();
    let names: Vec<String> = robot.joints().iter().map(|j| j.name.clone()).collect();
    let r = retime(
        traj,
        &robot.limits().velocity,
        &robot.limits().acceleration,
        &names,
        &RetimeSettings::default(),
    )
    .unwrap();
    let want = r.trajectory.sample(100.0).unwrap();
    let got = format::load(&exported).unwrap();
    assert_eq!(got.trajectory.positions, want.positions);
    assert_eq!(got.joint_names, names);
    assert!(t.contains(&format!("{:.3} s", r.duration)), "{t}");

    // `clamp check` takes the export: within the limits and clear of the desk.
    let check = |file: &Path, extra: &[&str]| {
        clamp()
            .arg("check")
            .arg(file)
            .args(["--robot", "wam", "--dataset", "WAMDeskDataset"])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = check(&exported, &limits);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(text(&out).contains("samples over"), "{}", text(&out));
    // The plan itself fails the same limits (exit 3), and so does the export held to tighter ones.
    assert_eq!(check(plan, &limits).status.code(), Some(3));
    let tight = ["--max-velocity", WAM_VELOCITY, "--max-acceleration", "1.0"];
    let out = check(&exported, &tight);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    assert!(text(&out).contains("acceleration limit"), "{}", text(&out));

    // A dense file converts to another format as it is.
    let json = dir.join("wam.json");
    let out = clamp()
        .arg("export")
        .arg(&exported)
        .args(["--robot", "wam", "--export"])
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(
        format::load(&json).unwrap().trajectory.positions,
        want.positions
    );
}

#[test]
fn reproduce_writes_the_controller_file_beside_the_solution() {
    let dir = scratch("reproduce");
    let skill = dir.join("skill.json");
    let out = clamp()
        .args([
            "learn",
            &repo("data/box_closing"),
            "--align",
            "none",
            "--dt",
            "0.16",
            "--out",
        ])
        .arg(&skill)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let (solution, exported) = (dir.join("r.csv"), dir.join("r.csv.export.csv"));
    let out = clamp()
        .args([
            "reproduce",
            "--robot",
            "jaco2",
            "--backend",
            "rust",
            "--skill",
        ])
        .arg(&skill)
        .arg("--start-conf=-1.4,2.7,5.1,-1.1,-0.2,-1.9")
        .args(["--json", "--rate", "100", "--out"])
        .arg(&solution)
        .arg("--export")
        .arg(&exported)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    // --json keeps stdout JSON; the export's line goes to stderr.
    serde_json::from_slice::<serde_json::Value>(&out.stdout).expect("stdout is the JSON report");
    assert!(String::from_utf8_lossy(&out.stderr).contains("exported: 3985 samples"));
    let traj = Trajectory::load_csv(&solution).unwrap();
    let got = format::load(&exported).unwrap().trajectory;
    let want = traj.sample(100.0).unwrap();
    // The solution CSV is written to full precision, so the two agree to rounding.
    assert_eq!(got.len(), want.len());
    let worst = got
        .positions
        .iter()
        .zip(&want.positions)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn bad_flags_are_refused_before_any_work() {
    let (plan, _) = wam_plan();
    let dir = scratch("flags");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--rate".into(), "100".into()], "give --export FILE"),
        (
            vec!["--export".into(), dir.join("x.txt").display().to_string()],
            "unknown trajectory format",
        ),
        (
            vec![
                "--export".into(),
                dir.join("x.csv").display().to_string(),
                "--rate".into(),
                "0".into(),
            ],
            "--rate 0",
        ),
        (
            vec![
                "--export".into(),
                dir.join("x.csv").display().to_string(),
                "--retime".into(),
            ],
            "no joint has a finite velocity or acceleration limit",
        ),
        (
            vec![
                "--export".into(),
                dir.join("x.csv").display().to_string(),
                "--max-velocity".into(),
                "1,2".into(),
            ],
            "--max-velocity has 2 values",
        ),
        (
            vec!["--animate".into(), dir.join("x.avi").display().to_string()],
            ".gif or an .mp4",
        ),
        (
            vec![
                "--animate".into(),
                dir.join("x.gif").display().to_string(),
                "--fps".into(),
                "-1".into(),
            ],
            "--fps -1: the frame rate must be a number in (0, 1000]",
        ),
        (
            vec![
                "--export".into(),
                dir.join("x.yaml").display().to_string(),
                "--joint-names".into(),
                "a,b".into(),
            ],
            "--joint-names has 2 name(s)",
        ),
        (vec![], "nothing to do"),
    ];
    for (args, want) in cases {
        let out = clamp()
            .arg("export")
            .arg(plan)
            .args(["--robot", "wam"])
            .args(&args)
            .output()
            .unwrap();
        let t = text(&out);
        assert!(
            matches!(out.status.code(), Some(1) | Some(2)),
            "{args:?}: {t}"
        );
        assert!(t.contains(want), "{args:?}: expected {want:?} in:\n{t}");
        assert!(!t.contains("panicked"), "{t}");
    }
}

/// The README's tutorial runs as written: every `clamp` command of its shell blocks, in order,
/// in a scratch folder where `data/` is the repository's, and every line of a `text` block that
/// follows a command's block is in that command's output. (With GTSAM only: the check's lines name
/// the FCL engine.)
#[cfg(feature = "gtsam")]
#[test]
fn the_readme_tutorial_runs_as_written() {
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    let start = readme.find("## Tutorial").expect("the tutorial");
    let end = start + readme[start..].find("\n## ").unwrap();
    let tutorial = &readme[start..end];
    let dir = scratch("readme");
    let data = dir.join("data");
    if !data.exists() {
        std::os::unix::fs::symlink(repo("data"), &data).unwrap();
    }
    // The blocks in order: ("sh" | "text", body).
    let mut blocks = Vec::new();
    let mut rest = tutorial;
    while let Some(open) = rest.find("```") {
        let after = &rest[open + 3..];
        let kind_end = after.find('\n').unwrap();
        let kind = after[..kind_end].trim().to_string();
        let body_end = after.find("```").unwrap();
        let body = after[kind_end + 1..body_end].to_string();
        blocks.push((kind, body));
        rest = &after[body_end + 3..];
    }
    let mut checked = 0;
    let mut last_output = String::new();
    for (kind, body) in &blocks {
        match kind.as_str() {
            "sh" => {
                let joined = body.replace("\\\n", " ");
                for line in joined.lines().map(str::trim) {
                    let Some(args) = line.strip_prefix("clamp ") else {
                        continue;
                    };
                    let out = clamp()
                        .args(args.split_whitespace())
                        .current_dir(&dir)
                        .output()
                        .unwrap();
                    last_output = text(&out);
                    assert!(
                        matches!(out.status.code(), Some(0) | Some(3)),
                        "README: clamp {args}: {last_output}"
                    );
                }
            }
            "text" => {
                for want in body.lines().map(str::trim).filter(|l| !l.is_empty()) {
                    assert!(
                        last_output.contains(want),
                        "README: {want:?} is not in the output:\n{last_output}"
                    );
                    checked += 1;
                }
            }
            _ => {}
        }
    }
    assert!(
        checked >= 10,
        "only {checked} lines of the tutorial checked"
    );
    // What the export step wrote, and that `check` took it.
    assert!(dir.join("reproduction.yaml").is_file());
    assert!(dir.join("reproduction.gif").is_file());
    assert!(dir.join("reproduction.html").is_file());
}
