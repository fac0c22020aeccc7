//! The same inputs give byte-identical trajectories and skill files, and reports that differ in
//! nothing but their timings, across runs and across thread counts.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-determinism-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs clamp from the fixtures directory with `threads` worker threads; panics unless it exits
/// with one of `statuses`.
fn clamp_with(threads: usize, args: &[&str], statuses: &[i32]) {
    let out = Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args(args)
        .current_dir(root().join("tests/fixtures"))
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .expect("run clamp");
    assert!(
        out.status.code().is_some_and(|c| statuses.contains(&c)),
        "clamp {}: {:?}: {}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

fn clamp(threads: usize, args: &[&str]) {
    clamp_with(threads, args, &[0]);
}

/// A JSON report without what may differ between identical runs: wall-clock timings ("*_ms")
/// and the number of threads.
fn without_timings(value: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match value {
        Value::Object(map) => Value::Object(
            map.into_iter()
                .filter(|(k, _)| !k.ends_with("_ms") && k != "threads")
                .map(|(k, v)| (k, without_timings(v)))
                .collect(),
        ),
        Value::Array(items) => Value::Array(items.into_iter().map(without_timings).collect()),
        other => other,
    }
}

fn report(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    without_timings(serde_json::from_str(&text).unwrap())
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn learning_writes_the_same_skill_file_on_any_number_of_threads() {
    let dir = scratch("learn");
    let mut files = Vec::new();
    for (run, threads) in [1, 2, 2].into_iter().enumerate() {
        let path = dir.join(format!("skill-{run}.json"));
        clamp(
            threads,
            &[
                "learn",
                "../../data/box_closing",
                "--states",
                "40",
                "--out",
                path.to_str().unwrap(),
            ],
        );
        files.push(bytes(&path));
    }
    assert!(files.iter().all(|f| f == &files[0]), "skill files differ");
    std::fs::remove_dir_all(&dir).ok();
}

fn reproductions_agree(backend: &str) {
    let dir = scratch(&format!("reproduce-{backend}"));
    let mut runs = Vec::new();
    for (run, threads) in [1, 2, 2].into_iter().enumerate() {
        let csv = dir.join(format!("r-{run}.csv"));
        let json = dir.join(format!("r-{run}.json"));
        // The 8-state skill grazes the obstacle between its states (exit status 3); the files
        // are written all the same, and they are what is compared.
        clamp_with(
            threads,
            &[
                "reproduce",
                "--skill",
                "small.skill.json",
                "--robot",
                "jaco2",
                "--start-pos",
                "0.2054,-0.4722,0.2625",
                "--seed-conf=-1.24,2.70,5.26,-1.10,-0.09,-1.83",
                "--scene",
                "../../data/scenes/box_closing_obstacle.json",
                "--backend",
                backend,
                "--out",
                csv.to_str().unwrap(),
                "--report",
                json.to_str().unwrap(),
            ],
            &[0, 3],
        );
        runs.push((bytes(&csv), report(&json)));
    }
    for (csv, json) in &runs[1..] {
        assert!(csv == &runs[0].0, "{backend}: trajectories differ");
        assert_eq!(
            json, &runs[0].1,
            "{backend}: reports differ beyond their timings"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_rust_reproduction_is_the_same_on_any_number_of_threads() {
    reproductions_agree("rust");
}

#[cfg(feature = "gtsam")]
#[test]
fn a_gtsam_reproduction_is_the_same_on_any_number_of_threads() {
    reproductions_agree("gtsam");
}

fn batches_agree(backend: &str) {
    let dir = scratch(&format!("batch-{backend}"));
    let scenarios = dir.join("scenarios.json");
    std::fs::write(
        &scenarios,
        serde_json::json!({"scenarios": [
            {"name": "a", "start_pos": [0.20, -0.47, 0.26]},
            {"name": "b", "start_pos": [0.25, -0.45, 0.30], "goal_pos": [0.35, -0.35, 0.15]},
            {"name": "c", "start_pos": [0.22, -0.50, 0.25], "dataset": "ClampBoxClosing"},
            {"name": "d", "start_pos": [0.18, -0.40, 0.28], "via": [{"t": 20, "pos": [0.3, -0.4, 0.3]}]}
        ]})
        .to_string(),
    )
    .unwrap();
    let mut outputs = Vec::new();
    for threads in [1, 2] {
        let out = dir.join(format!("out-{threads}"));
        // A scenario may fail its check (3) or stop at the iteration limit (4); it is written
        // all the same, and that is what is compared.
        clamp_with(
            threads,
            &[
                "reproduce",
                "--skill",
                "small.skill.json",
                "--robot",
                "point3d",
                "--backend",
                backend,
                "--batch",
                scenarios.to_str().unwrap(),
                "--out-dir",
                out.to_str().unwrap(),
            ],
            &[0, 3, 4],
        );
        outputs.push(out);
    }
    for name in ["a", "b", "c", "d"] {
        let file = |i: usize, ext: &str| outputs[i].join(format!("{name}.{ext}"));
        assert!(
            bytes(&file(0, "csv")) == bytes(&file(1, "csv")),
            "{name}.csv differs"
        );
        for ext in ["report.json", "check.json"] {
            assert_eq!(
                report(&file(0, ext)),
                report(&file(1, ext)),
                "{name}.{ext} differs"
            );
        }
    }
    assert_eq!(
        report(&outputs[0].join("summary.json")),
        report(&outputs[1].join("summary.json")),
        "the summaries differ beyond their timings"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_rust_batch_gives_the_same_files_on_one_thread_as_on_two() {
    batches_agree("rust");
}

#[cfg(feature = "gtsam")]
#[test]
fn a_gtsam_batch_gives_the_same_files_on_one_thread_as_on_two() {
    batches_agree("gtsam");
}
