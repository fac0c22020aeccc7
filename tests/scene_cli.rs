//! `clamp sdf` end to end: scene files and datasets become fields, probes print values and
//! gradients, slices are drawn, and malformed input exits non-zero with a clear message.

use clamp::scene::mesh::{box_soup, to_binary_stl};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn clamp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
        .arg("sdf")
        .args(args)
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-sdf-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_scene_file_becomes_a_field_with_exact_primitive_and_mesh_distances() {
    let dir = scratch("scene");
    std::fs::write(
        dir.join("cube.stl"),
        to_binary_stl(&box_soup(Vector3::new(0.2, 0.2, 0.2))),
    )
    .unwrap();
    let scene = r#"{
        "grid": {"origin": [-1, -1, -1], "cell_size": 0.02, "dims": [101, 101, 101]},
        "boxes": [{"center": [0.5, 0.5, 0.5], "size": [0.2, 0.4, 0.2], "rpy": [0, 0, 0.3]}],
        "spheres": [{"center": [-0.5, 0, 0.3], "radius": 0.1}],
        "cylinders": [{"center": [0, -0.5, 0], "radius": 0.1, "length": 0.4, "rpy": [0, 0, 0]}],
        "meshes": [{"path": "cube.stl", "xyz": [-0.5, -0.5, -0.5]}],
        "clamp_boxes": [[0.32, -0.32, 0.13, 0.09, 0.06, 0.28]]
    }"#;
    std::fs::write(dir.join("scene.json"), scene).unwrap();
    let field = dir.join("scene.sdf");
    let out = clamp(&[
        "--scene",
        s(&dir.join("scene.json")),
        "--out",
        s(&field),
        "--probe",
        "-0.5,0,0.6",
        "--probe",
        "0,-0.5,0.4",
        "--probe",
        "-0.5,-0.5,-0.2",
        "--probe",
        "0,0,3",
        "--json",
    ]);
    let v = json(&out);
    assert_eq!(v["dims"], serde_json::json!([101, 101, 101]));
    let probes = v["probes"].as_array().unwrap();
    // On nodes: sphere top + 0.2, cylinder cap + 0.2, mesh cube top + 0.2 (STL stores f32).
    for (i, expected, tol) in [(0, 0.2, 1e-12), (1, 0.2, 1e-12), (2, 0.2, 1e-7)] {
        let d = probes[i]["distance"].as_f64().unwrap();
        assert!((d - expected).abs() < tol, "probe {i}: {d}");
        assert!(probes[i]["in_range"].as_bool().unwrap());
        let gz = probes[i]["gradient"][2].as_f64().unwrap();
        assert!(gz > 0.9, "probe {i}: gradient {:?}", probes[i]["gradient"]);
    }
    assert!(!probes[3]["in_range"].as_bool().unwrap());

    // The saved field answers the same probe.
    let again = json(&clamp(&["--probe", "-0.5,0,0.6", s(&field), "--json"]));
    assert_eq!(again["probes"][0]["distance"], probes[0]["distance"]);
}

#[test]
fn a_dataset_is_saved_plotted_and_probed() {
    let dir = scratch("dataset");
    let field = dir.join("one.npy");
    let png = dir.join("one.png");
    let v = json(&clamp(&[
        "--dataset",
        "OneObstacleDataset",
        "--out",
        s(&field),
        "--plot",
        s(&png),
        "--probe",
        "0.6,0.9",
        "--json",
    ]));
    assert_eq!(v["occupied_cells"], 59 * 79);
    assert!(v["probes"][0]["distance"].as_f64().unwrap() < 0.0);
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 10_000);
    let svg = dir.join("slice.svg");
    let small = clamp(&[
        "--dataset",
        "SmallDemo",
        "--plot",
        s(&svg),
        "--axis",
        "x",
        "--at",
        "0.49",
    ]);
    assert!(
        small.status.success(),
        "{}",
        String::from_utf8_lossy(&small.stderr)
    );
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    let text = String::from_utf8_lossy(&small.stdout);
    assert!(
        text.contains("SmallDemo") && text.contains("200 x 200 x 200"),
        "{text}"
    );
}

#[test]
fn bad_input_exits_non_zero_with_a_message_and_no_panic() {
    let dir = scratch("bad");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let zero = write(
        "zero.json",
        r#"{"boxes": [{"center": [0, 0, 0], "size": [0.1, 0, 0.1]}]}"#,
    );
    let negative = write(
        "neg.json",
        r#"{"spheres": [{"center": [0, 0, 0], "radius": -1}]}"#,
    );
    let nan = write(
        "nan.json",
        r#"{"grid": {"origin": [0, 0, 0], "cell_size": -0.01, "dims": [5, 5, 5]}}"#,
    );
    let dims = write(
        "dims.json",
        r#"{"grid": {"origin": [0, 0, 0], "cell_size": 0.1, "dims": [5, 0, 5]}}"#,
    );
    let syntax = write("syntax.json", r#"{"boxes": [ "#);
    let huge = write(
        "huge.json",
        r#"{"grid": {"origin": [0, 0, 0], "cell_size": 0.001, "dims": [5000, 5000, 5000]}}"#,
    );
    let truncated = dir.join("t.sdf");
    let ok = clamp(&["--dataset", "OneObstacleDataset", "--out", s(&truncated)]);
    assert!(ok.status.success());
    let bytes = std::fs::read(&truncated).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let wrong_dim = dir.join("w.sdf");
    std::fs::write(&wrong_dim, &bytes).unwrap();

    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--scene", s(&zero), "--out", "/dev/null"],
            "boxes[0].size",
        ),
        (
            vec!["--scene", s(&negative), "--out", "/dev/null"],
            "spheres[0].radius",
        ),
        (
            vec!["--scene", s(&nan), "--out", "/dev/null"],
            "grid.cell_size",
        ),
        (vec!["--scene", s(&dims), "--out", "/dev/null"], "grid.dims"),
        (
            vec!["--scene", s(&syntax), "--out", "/dev/null"],
            "syntax.json",
        ),
        (
            vec!["--scene", s(&huge), "--out", "/dev/null"],
            "exceeds the limit",
        ),
        (
            vec!["--scene", "no/such/scene.json", "--out", "/dev/null"],
            "no/such/scene.json",
        ),
        (
            vec!["--dataset", "NoSuchDataset", "--out", "/dev/null"],
            "unknown dataset \"NoSuchDataset\"",
        ),
        (vec!["--probe", "0,0", s(&truncated)], "truncated"),
        (
            vec!["--probe", "0,0,0", s(&wrong_dim)],
            "2D field needs a point with 2 coordinates",
        ),
        (vec!["--probe", "0,nan", s(&wrong_dim)], "--probe"),
        (
            vec![
                "--dataset",
                "SmallDemo",
                "--plot",
                "/tmp/x.png",
                "--at",
                "7",
            ],
            "outside the field's range",
        ),
        (vec!["--dataset", "SmallDemo"], "nothing to do"),
        (
            vec!["--out", "/dev/null"],
            "--dataset NAME, --scene FILE or a FIELD",
        ),
    ];
    for (args, needle) in cases {
        let out = clamp(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: expected {needle:?} in {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
