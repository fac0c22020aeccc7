//! `clamp bench` runs the fixed set and reports it as a table or as JSON.

use std::process::Command;

#[test]
fn bench_json_lists_every_problem_on_both_backends_with_its_figures() {
    let out = Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args([
            "bench",
            "--json",
            "--only",
            "point",
            "--point-sizes",
            "10,20",
            "--repeats",
            "2",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let problems = json["problems"].as_array().unwrap();
    assert_eq!(problems.len(), 4, "{json}");
    for (p, (name, backend)) in problems.iter().zip([
        ("2D point skill, N = 10", "gtsam"),
        ("2D point skill, N = 10", "rust"),
        ("2D point skill, N = 20", "gtsam"),
        ("2D point skill, N = 20", "rust"),
    ]) {
        assert_eq!(p["name"], name);
        assert_eq!(p["backend"], backend);
        // A backend this build lacks is listed with its reason instead of figures.
        if p["error"].is_null() {
            assert!(p["median_ms"].as_f64().unwrap() > 0.0);
            assert!(p["iterations"].as_u64().unwrap() >= 1);
            assert!(p["final_error"].as_f64().unwrap().is_finite());
            assert!(p["runs"].as_u64().unwrap() >= 1);
        } else {
            assert!(p["median_ms"].is_null());
        }
    }
    if cfg!(feature = "gtsam") {
        assert!(problems[0]["error"].is_null(), "{}", problems[0]);
    }
    assert!(json["ratios"].is_object());
    assert!(json["machine"]["cpus"].as_u64().unwrap() >= 1);
}

#[test]
fn bench_times_replanning_incrementally_and_from_scratch() {
    let out = Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args([
            "bench",
            "--json",
            "--only",
            "replanning, planar",
            "--repeats",
            "1",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let problems = json["problems"].as_array().unwrap();
    let names: Vec<(&str, &str)> = problems
        .iter()
        .map(|p| (p["name"].as_str().unwrap(), p["backend"].as_str().unwrap()))
        .collect();
    let case = "replanning, planar arm, moved ball";
    assert_eq!(
        names,
        [
            (
                format!("{case}: full solve of the remaining horizon"),
                "gtsam"
            ),
            (format!("{case}: incremental update"), "gtsam"),
            (
                format!("{case}: full solve of the remaining horizon"),
                "rust"
            ),
            (format!("{case}: incremental update"), "rust"),
        ]
        .iter()
        .map(|(n, b)| (n.as_str(), *b))
        .collect::<Vec<_>>()
    );
    for p in &problems[2..] {
        assert!(p["median_ms"].as_f64().unwrap() > 0.0, "{p}");
        assert!(p["final_error"].as_f64().unwrap().is_finite(), "{p}");
    }
    if cfg!(feature = "gtsam") {
        assert!(problems[1]["error"].is_null(), "{}", problems[1]);
    }
}

#[test]
fn bench_refuses_impossible_settings() {
    let out = Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args(["bench", "--repeats", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--repeats must be at least 1"));
}
