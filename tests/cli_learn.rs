//! `clamp learn` and `clamp prior` through the binary: outputs, figures, exit codes and messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn clamp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args(args)
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-cli-learn-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn learn_box_closing_writes_a_skill_and_prior_plots_it() {
    let dir = scratch("box");
    let skill = dir.join("skill.json");
    let out = clamp(&[
        "learn",
        "data/box_closing",
        "--out",
        s(&skill),
        "--align",
        "none",
        "--dt",
        "0.16",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for w in [
        "6 demonstrations",
        "250 support states",
        "N = 249",
        "3 dimensions",
        "dt 0.1600 s",
        "learning",
    ] {
        assert!(stdout.contains(w), "summary lacks {w:?}: {stdout}");
    }
    let text = std::fs::read_to_string(&skill).unwrap();
    assert!(text.contains("\"format\": \"clamp-skill\"") && text.contains("\"version\": 2"));
    assert!(text.contains("\"leave_one_out\""));
    let loaded = clamp::skill::Skill::load(&skill).unwrap();
    assert_eq!(
        (loaded.num_intervals(), loaded.dims(), loaded.num_demos()),
        (249, 3, 6)
    );
    assert!(loaded
        .demo_scores()
        .iter()
        .all(|d| d.leave_one_out.is_some()));

    let png = dir.join("prior.png");
    let svg = dir.join("prior.svg");
    for f in [&png, &svg] {
        let out = clamp(&["prior", s(&skill), "--plot", s(f), "--samples", "2"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("leave-one-out"));
    }
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    assert!(bytes.len() > 50_000, "a real figure, not an empty canvas");
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    // The 3D path is drawn from above and from the side.
    for label in [
        "time [s]",
        "p_x [m]",
        "v_z [m/s]",
        "path from above (x, y)",
        "path from the side (x, z)",
    ] {
        assert!(svg_text.contains(label), "SVG lacks the label {label:?}");
    }
    let out = clamp(&["prior", s(&skill), "--plot", s(&dir.join("prior.gif"))]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains(".png or .svg"));
}

#[test]
fn learn_aligns_a_2d_json_input_by_dtw_and_plots_the_path() {
    let dir = scratch("json");
    let demos: Vec<String> = (0..4)
        .map(|m| {
            let n = 60 + 10 * m;
            let pos: Vec<String> = (0..n)
                .map(|j| {
                    let u = (j as f64 / (n - 1) as f64).powf(1.0 + 0.2 * m as f64);
                    format!("[{}, {}]", u + 0.01 * m as f64, (3.0 * u).sin())
                })
                .collect();
            format!("{{\"pos\": [{}]}}", pos.join(","))
        })
        .collect();
    let input = dir.join("demos.json");
    std::fs::write(
        &input,
        format!("{{\"dt\": 0.05, \"demos\": [{}]}}", demos.join(",")),
    )
    .unwrap();
    let skill = dir.join("s.json");
    let out = clamp(&[
        "learn",
        s(&input),
        "--out",
        s(&skill),
        "--states",
        "50",
        "--coupling",
        "full",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("full coupling, 4 demonstrations") && stdout.contains("50 support states"),
        "{stdout}"
    );
    // Full coupling over 2k = 4 coordinates needs 6 demonstrations: regularised, with a warning.
    assert!(String::from_utf8_lossy(&out.stderr).contains("clamp: warning:"));
    let png = dir.join("p.png");
    let out = clamp(&["prior", s(&skill), "--plot", s(&png)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}

#[test]
fn malformed_inputs_exit_non_zero_with_a_message_naming_the_problem() {
    let dir = scratch("bad");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let good = write("good.csv", "t,px,py\n0,0,0\n1,1,1\n2,2,1\n");
    let good2 = write("good2.csv", "t,px,py\n0,0,1\n1,1,2\n2,2,2\n");
    let nan = write("nan.csv", "t,px,py\n0,0,0\n1,NaN,1\n2,2,1\n");
    let ragged = write("ragged.csv", "t,px,py\n0,0,0\n1,1\n2,2,1\n");
    let three_d = write("three.csv", "t,px,py,pz\n0,0,0,0\n1,1,1,1\n2,2,1,1\n");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let absent = dir.join("absent.csv").to_str().unwrap().to_string();
    let out_file = dir.join("o.json");
    let o = out_file.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec![&nan, &good],
            vec!["nan.csv", "line 3", "\"px\"", "not finite"],
        ),
        (
            vec![&ragged, &good],
            vec!["ragged.csv", "line 3", "2 fields"],
        ),
        (vec![&good], vec!["1 demonstration(s)", "at least 2"]),
        (
            vec![&good, &three_d],
            vec!["three.csv has 3 position dimension(s)"],
        ),
        (vec![empty.to_str().unwrap()], vec!["empty", "no .csv"]),
        (
            vec![&good, &good2, "--pos-columns", "px,pw"],
            vec!["good.csv", "no column \"pw\""],
        ),
        (vec![&good, &good2, "--lambda", "-1"], vec!["--lambda"]),
        (vec![&good, &good2, "--states", "1"], vec!["--states"]),
        (
            vec![&good, &good2, "--reference", "7"],
            vec!["reference = 7"],
        ),
        (vec![&absent, &good], vec!["absent.csv"]),
    ];
    for (args, wanted) in cases {
        let mut full = vec!["learn"];
        full.extend(args.iter().copied());
        full.extend(["--out", o]);
        let out = clamp(&full);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.starts_with("clamp: error:"), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        for w in wanted {
            assert!(stderr.contains(w), "{args:?}: {stderr:?} lacks {w:?}");
        }
    }
    assert!(!out_file.exists());
}

#[test]
fn a_corrupted_skill_file_is_rejected_with_the_field_named() {
    let dir = scratch("skillfile");
    let skill = dir.join("s.json");
    let out = clamp(&[
        "learn",
        "data/box_closing",
        "--out",
        s(&skill),
        "--align",
        "none",
        "--dt",
        "0.16",
        "--no-leave-one-out",
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&skill).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    // An edit that breaks the skill file, and what the error must name.
    type Corruption<'a> = (Box<dyn Fn(&mut serde_json::Value)>, &'a str);
    let cases: Vec<Corruption> = vec![
        (Box::new(|v| v["version"] = 3.into()), "version"),
        (
            Box::new(|v| v["learning"]["intervals"][2][1]["root"][1] = serde_json::json!([1, 2])),
            "learning.intervals[2][1].root[1]",
        ),
        (
            Box::new(|v| v["learning"]["initial"]["count"] = 5.into()),
            "learning.initial.count",
        ),
        (Box::new(|v| v["format"] = "other".into()), "format"),
        (
            Box::new(|v| v["intervals"][7]["q"][0][0] = (-1.0).into()),
            "intervals[7].q",
        ),
        (
            Box::new(|v| v["intervals"][3]["phi"][1] = serde_json::json!([1, 2])),
            "intervals[3].phi[1]",
        ),
        (
            Box::new(|v| v["initial_mean"] = serde_json::json!([0, 0])),
            "initial_mean",
        ),
        (
            Box::new(|v| v["num_intervals"] = 5.into()),
            "num_intervals is 5",
        ),
        (Box::new(|v| v["delta_t"] = 0.into()), "delta_t"),
    ];
    for (edit, field) in cases {
        let mut v = value.clone();
        edit(&mut v);
        let bad = dir.join("bad.json");
        std::fs::write(&bad, serde_json::to_string(&v).unwrap()).unwrap();
        let out = clamp(&["prior", s(&bad)]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{field}: {stderr}");
        assert!(
            stderr.contains("bad.json") && stderr.contains(field),
            "{stderr:?} lacks {field:?}"
        );
    }
    std::fs::write(dir.join("t.json"), "{ not json").unwrap();
    let out = clamp(&["prior", s(&dir.join("t.json"))]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 1"));
}

#[test]
fn help_explains_the_learn_and_prior_commands() {
    let out = clamp(&["learn", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for flag in [
        "--out",
        "--align",
        "--states",
        "--lambda",
        "--coupling",
        "--dt",
        "--pos-columns",
        "--vel-columns",
        "--update",
    ] {
        assert!(text.contains(flag), "learn --help lacks {flag}");
    }
    let out = clamp(&["prior", "--help"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("--plot"));
}

#[test]
fn learn_and_prior_print_json_summaries() {
    let dir = scratch("json-summary");
    let skill = dir.join("s.json");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/box_closing");
    let json = |out: Output| -> serde_json::Value {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let learned = json(clamp(&["learn", s(&data), "--out", s(&skill), "--json"]));
    assert_eq!(learned["skill"]["demonstrations"], 6);
    assert_eq!(learned["skill"]["dims"], 3);
    assert!(learned["learning_ms"].as_f64().unwrap() > 0.0);
    let prior = json(clamp(&["prior", s(&skill), "--json"]));
    assert_eq!(prior, learned["skill"]);
    assert_eq!(prior["demo_scores"].as_array().unwrap().len(), 6);
}

/// `learn --update` adds demonstrations: learning 3 and adding 3 writes the skill that learning
/// all 6 writes, to rounding; what cannot be updated fails with a message and status.
#[test]
fn learn_update_adds_demonstrations_as_batch_learning_would() {
    use clamp::skill::Skill;
    let dir = scratch("update");
    let d = |m: usize| format!("data/box_closing/demo_0{m}.csv");
    let (first, updated, batch) = (dir.join("3.json"), dir.join("6.json"), dir.join("all.json"));
    let mut args = vec![
        "learn",
        "--align",
        "none",
        "--dt",
        "0.16",
        "--out",
        s(&first),
    ];
    let first_demos: Vec<String> = (1..=3).map(d).collect();
    args.extend(first_demos.iter().map(|p| p.as_str()));
    assert!(clamp(&args).status.success());
    let added: Vec<String> = (4..=6).map(d).collect();
    let mut args = vec![
        "learn",
        "--update",
        s(&first),
        "--dt",
        "0.16",
        "--out",
        s(&updated),
    ];
    args.extend(added.iter().map(|p| p.as_str()));
    let out = clamp(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("3 → 6 demonstrations"), "{text}");
    let all: Vec<String> = (1..=6).map(d).collect();
    let mut args = vec![
        "learn",
        "--align",
        "none",
        "--dt",
        "0.16",
        "--out",
        s(&batch),
    ];
    args.extend(all.iter().map(|p| p.as_str()));
    assert!(clamp(&args).status.success());
    let (u, b) = (Skill::load(&updated).unwrap(), Skill::load(&batch).unwrap());
    assert_eq!(u.num_demos(), 6);
    assert_eq!(u.demonstrations(), b.demonstrations());
    assert_eq!(u.warnings(), b.warnings());
    let close = |x: &nalgebra::DMatrix<f64>, y: &nalgebra::DMatrix<f64>, scale: f64| {
        (x - y).amax() <= 1e-9 * scale.max(y.amax())
    };
    assert!(close(u.initial_covariance(), b.initial_covariance(), 0.0));
    for (x, y) in u.intervals().iter().zip(b.intervals()) {
        assert!(close(&x.transition, &y.transition, 0.0));
        assert!(close(&x.noise, &y.noise, 0.0));
        // u_i = ȳ − Φ_i x̄ rounds as the states do (box_closing's are below 1 m).
        assert!((&x.bias - &y.bias).amax() <= 1e-9);
    }
    for (x, y) in u.demo_scores().iter().zip(b.demo_scores()) {
        assert!((x.log_likelihood - y.log_likelihood).abs() <= 1e-9 * y.log_likelihood.abs());
    }
    // With DTW the new demonstrations are warped onto the skill's reference (demo_02, the median
    // of the first 3): learning all 6 onto that reference gives the same skill.
    let (dtw3, dtw6, dtw_all) = (
        dir.join("d3.json"),
        dir.join("d6.json"),
        dir.join("dall.json"),
    );
    let mut args = vec!["learn", "--out", s(&dtw3)];
    args.extend(first_demos.iter().map(|p| p.as_str()));
    assert!(clamp(&args).status.success());
    let mut args = vec!["learn", "--update", s(&dtw3), "--out", s(&dtw6)];
    args.extend(added.iter().map(|p| p.as_str()));
    assert!(clamp(&args).status.success());
    let mut args = vec!["learn", "--reference", "1", "--out", s(&dtw_all)];
    args.extend(all.iter().map(|p| p.as_str()));
    assert!(clamp(&args).status.success());
    let (u, b) = (Skill::load(&dtw6).unwrap(), Skill::load(&dtw_all).unwrap());
    assert_eq!(u.demonstrations(), b.demonstrations());
    for (x, y) in u.intervals().iter().zip(b.intervals()) {
        assert!(close(&x.transition, &y.transition, 0.0) && close(&x.noise, &y.noise, 0.0));
    }

    // The updated file can be updated again, and says how many demonstrations it had.
    let again = dir.join("7.json");
    let out = clamp(&[
        "learn",
        "--update",
        s(&updated),
        "--dt",
        "0.16",
        &d(1),
        "--out",
        s(&again),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["demonstrations_before"], 6);
    assert_eq!(summary["skill"]["demonstrations"], 7);

    // A version-1 file cannot be updated; the message says to learn again.
    let out = clamp(&[
        "learn",
        "--update",
        "tests/fixtures/small.skill.json",
        &d(4),
        "--out",
        s(&again),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("version-1 skill file") && err.contains("learn it again"),
        "{err}"
    );
    // Demonstrations of another dimension, and settings that belong to the skill.
    let out = clamp(&[
        "learn",
        "--update",
        s(&first),
        "tests/fixtures/bad/demo_2d.csv",
        "--out",
        s(&again),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("2 position dimension(s)"), "{err}");
    for flag in [
        ["--lambda", "1"],
        ["--coupling", "full"],
        ["--align", "dtw"],
        ["--states", "9"],
    ] {
        let out = clamp(&[
            "learn",
            "--update",
            s(&first),
            &d(4),
            flag[0],
            flag[1],
            "--out",
            s(&again),
        ]);
        assert_eq!(out.status.code(), Some(2), "{flag:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("cannot be used with"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn learn_with_demo_scenes_writes_the_librarys_obstacle_weighted_skill() {
    let dir = scratch("obstacles");
    let study = clamp::examples::obstacle_weighted::run().unwrap();
    let (demos, scenes) = study.write_inputs(&dir).unwrap();
    let skill = dir.join("skill.json");
    let scene_list = scenes
        .iter()
        .map(|p| s(p).to_string())
        .collect::<Vec<_>>()
        .join(",");
    let mut args = vec!["learn", "--align", "none", "--out", s(&skill)];
    args.extend(demos.iter().map(|p| s(p)));
    args.extend(["--demo-scenes", &scene_list]);
    let out = clamp(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("obstacle-weighted learning (epsilon 0.3 m, sigma 0.001)"),
        "{stderr}"
    );
    let learned = clamp::skill::Skill::load(&skill).unwrap();
    let expected = study.weighted.skill.mean();
    let difference = (learned.mean() - &expected).amax();
    assert!(difference < 1e-12, "{difference}");

    // One scene for all, with another ε: learned, and a different skill.
    let shared = dir.join("shared.json");
    let mut args = vec!["learn", "--align", "none", "--out", s(&shared)];
    args.extend(demos.iter().map(|p| s(p)));
    args.extend(["--demo-scene", s(&scenes[3]), "--obstacle-epsilon", "0.2"]);
    let out = clamp(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let other = clamp::skill::Skill::load(&shared).unwrap();
    assert!((other.mean() - &expected).amax() > 1e-3);
    assert!(String::from_utf8_lossy(&out.stderr).contains("epsilon 0.2 m"));

    // ε without a scene is refused rather than ignored.
    let mut args = vec!["learn", "--align", "none", "--out", s(&shared)];
    args.extend(demos.iter().map(|p| s(p)));
    args.extend(["--obstacle-sigma", "0.01"]);
    let out = clamp(&args);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("give --demo-scene or --demo-scenes"));
}
