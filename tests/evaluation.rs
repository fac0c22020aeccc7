//! Leave-one-out evaluation (`clamp evaluate`): known answers of the metrics, clamp against the
//! ProMP baseline on box closing, and the errors on a known LTV system against their expectation.

use clamp::demonstration::{self, PrepareSettings, TrainingSet};
use clamp::evaluation::{leave_one_out, EvaluationSettings, Metrics};
use clamp::robot::builtin::builtin;
use clamp::skill::{Coupling, Interval, Skill, SkillParts, StandardNormal};
use nalgebra::{DMatrix, DVector};
use std::process::Command;
use std::sync::Arc;

#[test]
fn metrics_have_known_answers() {
    // A straight 2D path and the same path shifted sideways by 3 cm, velocities off by 0.1.
    let n = 11;
    let path = DMatrix::from_fn(4, n, |r, c| match r {
        0 => c as f64 * 0.1,
        2 => 1.0,
        _ => 0.0,
    });
    let mut shifted = path.clone();
    for c in 0..n {
        shifted[(1, c)] += 0.03;
        shifted[(3, c)] += 0.1;
    }
    let m = Metrics::compare(&shifted, &path);
    assert!((m.mean_position_error - 0.03).abs() < 1e-12, "{m:?}");
    assert!((m.final_position_error - 0.03).abs() < 1e-12, "{m:?}");
    assert!((m.dtw_distance - 0.03).abs() < 1e-12, "{m:?}");
    // Only the y velocity is off: RMS over 2 axes of (0, 0.1).
    assert!((m.velocity_rmse - 0.1 / 2f64.sqrt()).abs() < 1e-12, "{m:?}");
    // A 1 m long strip 3 cm wide.
    assert!((m.swept_area.unwrap() - 0.03).abs() < 1e-12, "{m:?}");
    let same = Metrics::compare(&path, &path);
    assert_eq!(
        same.mean_position_error + same.dtw_distance + same.velocity_rmse,
        0.0
    );
}

#[test]
fn on_box_closing_clamp_generalises_better_than_promp_and_the_mean() {
    let demos = clamp::examples::box_closing_demonstrations().unwrap();
    let set = demonstration::prepare(&demos, &PrepareSettings::default()).unwrap();
    let settings = EvaluationSettings::new(Arc::new(builtin("point3d").unwrap()));
    let e = leave_one_out(&set, &settings).unwrap();
    assert_eq!(e.folds.len(), 6);
    let (clamp, promp, mean) = (
        e.clamp.mean_position_error,
        e.promp.mean_position_error,
        e.mean.mean_position_error,
    );
    // The figures: about 15 mm for clamp against about 21 mm for ProMP.
    assert!((0.010..0.020).contains(&clamp), "clamp {clamp}");
    assert!(
        clamp < promp && promp < mean,
        "clamp {clamp}, promp {promp}, mean {mean}"
    );
    // Every reproduction starts where the held-out demonstration starts.
    for f in &e.folds {
        assert!(
            f.clamp.mean_position_error < f.mean.mean_position_error,
            "{f:?}"
        );
    }
}

/// Per axis, white-noise acceleration of PSD q from a random start: the LTV system whose
/// leave-one-out errors have a closed form.
fn known_system(dt: f64, intervals: usize) -> Skill {
    let (q, sp, sv) = (0.02, 0.05, 0.1);
    let i2 = DMatrix::<f64>::identity(2, 2);
    let mut phi = DMatrix::identity(4, 4);
    phi.view_mut((0, 2), (2, 2)).copy_from(&(&i2 * dt));
    let mut noise = DMatrix::zeros(4, 4);
    noise
        .view_mut((0, 0), (2, 2))
        .copy_from(&(&i2 * (q * dt.powi(3) / 3.0)));
    noise
        .view_mut((0, 2), (2, 2))
        .copy_from(&(&i2 * (q * dt * dt / 2.0)));
    noise
        .view_mut((2, 0), (2, 2))
        .copy_from(&(&i2 * (q * dt * dt / 2.0)));
    noise.view_mut((2, 2), (2, 2)).copy_from(&(&i2 * (q * dt)));
    let interval = Interval {
        transition: phi,
        bias: DVector::from_row_slice(&[0.01, -0.005, 0.0, 0.0]),
        noise,
    };
    Skill::from_parts(SkillParts {
        dims: 2,
        delta_t: dt,
        lambda: 0.0,
        coupling: Coupling::PerAxis,
        num_demos: 0,
        initial_mean: DVector::from_row_slice(&[0.5, -0.2, 0.3, 0.1]),
        initial_covariance: DMatrix::from_diagonal(&DVector::from_row_slice(&[
            sp * sp,
            sp * sp,
            sv * sv,
            sv * sv,
        ])),
        intervals: vec![interval; intervals],
        demo_scores: Vec::new(),
        demonstrations: None,
        warnings: Vec::new(),
        record: None,
    })
    .unwrap()
}

#[test]
fn leave_one_out_errors_on_a_known_ltv_system_match_their_expectation() {
    let (dt, intervals, m) = (0.1, 20, 200);
    let truth = known_system(dt, intervals);
    let mut normal = StandardNormal::new(11);
    let demos: Vec<DMatrix<f64>> = (0..m)
        .map(|_| truth.sample(&mut || normal.draw()))
        .collect();
    let names = (0..m).map(|i| format!("sample {i}")).collect();
    let set = TrainingSet::new(dt, names, demos).unwrap();

    // Given the start position, the position at state i is Gaussian about the prior's prediction
    // with covariance σ_i² I: the start velocity stays unknown (P₀ = diag(0, σ_v² I)), and the
    // process noise adds up. ‖error‖ is then Rayleigh-distributed, of mean σ_i √(π/2).
    let mut p = DMatrix::<f64>::zeros(4, 4);
    p[(2, 2)] = 0.01;
    p[(3, 3)] = 0.01;
    let mut expected = 0.0; // state 0: no error
    for iv in truth.intervals() {
        p = &iv.transition * &p * iv.transition.transpose() + &iv.noise;
        expected += p[(0, 0)].sqrt() * (std::f64::consts::PI / 2.0).sqrt();
    }
    expected /= (intervals + 1) as f64;

    // The reproduction must be the conditional mean: a negligible joint-space smoothness prior.
    let mut settings = EvaluationSettings::new(Arc::new(builtin("point2d").unwrap()));
    settings.reproduction.qc = 1e8;
    let e = leave_one_out(&set, &settings).unwrap();
    let measured = e.clamp.mean_position_error;
    // 200 folds: the sampling error of the mean is about 4 %; learning from 199 draws adds a
    // little on top.
    assert!(
        (measured / expected - 1.0).abs() < 0.12,
        "measured {measured}, expected {expected}"
    );
}

fn clamp_cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn evaluate_prints_folds_searches_a_grid_and_learn_auto_uses_the_best() {
    let data = format!("{}/data/box_closing", env!("CARGO_MANIFEST_DIR"));
    let out = clamp_cli(&[
        "evaluate",
        &data,
        "--robot",
        "point3d",
        "--loo",
        "--grid",
        "lambda=1e-10,1e-3",
        "--grid",
        "coupling=per-axis,full",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let evaluations = v["evaluations"].as_array().unwrap();
    assert_eq!(evaluations.len(), 4);
    let error = |e: &serde_json::Value| {
        e["evaluation"]["clamp"]["mean_position_error"]
            .as_f64()
            .unwrap()
    };
    // The default (the flags' settings) is kept unless another setting is clearly better.
    let of = |c: &serde_json::Value| evaluations.iter().find(|e| e["settings"] == *c).unwrap();
    let (best, default) = (of(&v["best"]), of(&v["default"]));
    assert_eq!(v["default"]["lambda"], 1e-10);
    assert!(
        v["best"] == v["default"] || error(best) <= 0.95 * error(default),
        "{v}"
    );
    assert_eq!(
        evaluations[0]["evaluation"]["folds"]
            .as_array()
            .unwrap()
            .len(),
        6
    );

    let dir = std::env::temp_dir().join(format!("clamp-evaluate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let skill = dir.join("auto.json");
    let out = clamp_cli(&[
        "learn",
        &data,
        "--auto",
        "--json",
        "--out",
        skill.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let learned: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let chosen = &learned["auto"]["best"];
    assert_eq!(learned["auto"]["results"].as_array().unwrap().len(), 6);
    assert_eq!(learned["skill"]["lambda"], chosen["lambda"]);
    assert_eq!(learned["skill"]["coupling"], chosen["coupling"]);

    // Nested leave-one-out of the choice, on few states to stay quick.
    let out = clamp_cli(&[
        "evaluate",
        &data,
        "--nested",
        "--states",
        "12",
        "--grid",
        "lambda=1e-10,1e-3",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let nested: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(nested["candidates"].as_array().unwrap().len(), 2);
    let folds = nested["folds"].as_array().unwrap();
    assert_eq!(folds.len(), 6);
    for f in folds {
        assert!(f["chosen"]["lambda"].is_number() && f["auto"]["mean_position_error"].is_number());
    }
    let mean = folds
        .iter()
        .map(|f| f["default"]["mean_position_error"].as_f64().unwrap())
        .sum::<f64>()
        / 6.0;
    let reported = nested["default_mean"]["mean_position_error"]
        .as_f64()
        .unwrap();
    assert!((mean - reported).abs() < 1e-12);
    let out = clamp_cli(&[
        "evaluate",
        &format!("{data}/demo_01.csv"),
        &format!("{data}/demo_02.csv"),
        &format!("{data}/demo_03.csv"),
        "--nested",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 4 demonstrations"));

    // Bad grids are named.
    for (grid, want) in [
        ("speed=1,2", "unknown setting"),
        ("lambda=-1", "lambda: \"-1\""),
        ("coupling=diagonal", "not per-axis or full"),
        ("states=1", "count ≥ 2"),
        ("lambda", "expected KEY=V1,V2"),
    ] {
        let out = clamp_cli(&["evaluate", &data, "--grid", grid]);
        assert_eq!(out.status.code(), Some(1), "{grid}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{grid}: {err}");
    }
    let out = clamp_cli(&[
        "evaluate",
        &format!("{data}/demo_01.csv"),
        &format!("{data}/demo_02.csv"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 3 demonstrations"));
}

#[test]
fn with_a_goal_every_method_that_conditions_on_it_ends_there() {
    let demos = clamp::examples::box_closing_demonstrations().unwrap();
    let set = demonstration::prepare(&demos, &PrepareSettings::default()).unwrap();
    let mut settings = EvaluationSettings::new(Arc::new(builtin("point3d").unwrap()));
    settings.goal = true;
    let e = leave_one_out(&set, &settings).unwrap();
    // clamp's goal likelihood (σ_fix = 1e-6) and ProMP's conditioning (σ_y = 1e-5) both hold;
    // the mean of the training demonstrations does not condition on anything.
    assert!(e.clamp.final_position_error < 1e-4, "{:?}", e.clamp);
    assert!(e.promp.final_position_error < 1e-3, "{:?}", e.promp);
    assert!(e.mean.final_position_error > 5e-3, "{:?}", e.mean);
}

#[test]
fn grid_axes_read_the_text_of_grid_flags() {
    use clamp::evaluation::grid::GridAxes;
    use clamp::evaluation::EvaluationError;
    use clamp::skill::LearnSettings;
    let base = LearnSettings::default();
    let mut axes = GridAxes::single(&base, None);
    axes.set_axis("lambda=1e-6, 0").unwrap();
    axes.set_axis("coupling=full,per-axis").unwrap();
    axes.set_axis(" states =20,30").unwrap();
    assert_eq!(axes.lambdas, vec![1e-6, 0.0]);
    assert_eq!(axes.couplings, vec![Coupling::Full, Coupling::PerAxis]);
    assert_eq!(axes.states, vec![Some(20), Some(30)]);
    assert_eq!(axes.candidates().len(), 8);
    // A later axis of the same key replaces the earlier one.
    axes.set_axis("lambda=1").unwrap();
    assert_eq!(axes.lambdas, vec![1.0]);
    for (bad, says) in [
        (
            "lambda=-1",
            "--grid lambda: \"-1\" is not a finite number ≥ 0",
        ),
        (
            "lambda=inf",
            "--grid lambda: \"inf\" is not a finite number ≥ 0",
        ),
        (
            "coupling=diag",
            "--grid coupling: \"diag\" is not per-axis or full",
        ),
        ("states=1", "--grid states: \"1\" is not a count ≥ 2"),
        ("gamma=1", "--grid \"gamma\": unknown setting"),
        ("lambda", "--grid \"lambda\": expected KEY=V1,V2,.."),
    ] {
        let err = axes.set_axis(bad).unwrap_err();
        assert!(matches!(err, EvaluationError::Grid(_)), "{bad}: {err:?}");
        assert!(err.to_string().starts_with(says), "{bad}: {err}");
    }
    // A refused axis leaves the grid as it was.
    assert_eq!(axes.lambdas, vec![1.0]);
}

/// Eight 2D demonstrations of one reaching motion, deterministic: each from its own start (up to
/// 5 cm apart, the offset carried through the motion as a demonstrator who starts elsewhere
/// does), with its own small bend (±1 cm) and pace (±15 %), recorded at 61 samples over 3 s
/// without velocities. `varied`: the start's offset fades out instead, towards an end that
/// varies by ±5 cm, and the bends vary by ±10 cm: little of a demonstration follows from its
/// start, and every setting generalises about equally badly (the few-demonstrations case where
/// the lowest leave-one-out mean is noise).
fn synthetic_2d(varied: bool) -> Vec<clamp::demonstration::Demonstration> {
    let pi = std::f64::consts::PI;
    (0..8)
        .map(|m| {
            let f = |k: usize| ((m * k + 3) % 11) as f64 / 10.0 - 0.5; // in [-0.5, 0.5]
            let (dx, dy, warp) = (0.1 * f(3), 0.1 * f(5), 0.3 * f(1));
            let (bend, end) = if varied {
                (0.2 * f(2), 0.1 * f(4))
            } else {
                (0.02 * f(2), 0.0)
            };
            let n = 61;
            let times: Vec<f64> = (0..n).map(|j| 3.0 * j as f64 / (n - 1) as f64).collect();
            let positions = DMatrix::from_fn(2, n, |r, j| {
                let s = j as f64 / (n - 1) as f64;
                let u = s + warp * (pi * s).sin() / pi; // the demonstrator's own pace
                let fade = if varied { 1.0 - u } else { 1.0 };
                match r {
                    0 => dx * fade + (1.0 + end) * u,
                    _ => dy * fade + (0.4 + bend) * (pi * u).sin() + 0.3 * end * u,
                }
            });
            clamp::demonstration::Demonstration::new(
                format!("synthetic {m}"),
                times,
                positions,
                None,
            )
            .unwrap()
        })
        .collect()
}

#[test]
fn nested_leave_one_out_the_auto_choice_is_within_2_percent_of_the_defaults() {
    use clamp::evaluation::grid::{nested_leave_one_out, point_robot, Candidate, GridAxes};
    use clamp::progress::Silent;
    use clamp::skill::LearnSettings;
    let states = Some(25);
    for (name, demos) in [
        (
            "box closing",
            clamp::examples::box_closing_demonstrations().unwrap(),
        ),
        ("synthetic 2D", synthetic_2d(false)),
        ("synthetic 2D, varied", synthetic_2d(true)),
    ] {
        let prepare = PrepareSettings {
            num_states: states,
            ..PrepareSettings::default()
        };
        let base = LearnSettings::default();
        let settings = EvaluationSettings::new(Arc::new(point_robot(demos[0].dims()).unwrap()));
        let default = Candidate::of(&base, states);
        let candidates = GridAxes::auto(&base, states).candidates_with(&default);
        let nested =
            nested_leave_one_out(&demos, &prepare, &settings, &candidates, &default, &Silent)
                .unwrap();
        println!("{name}:\n{}", nested.describe());
        assert_eq!(nested.folds.len(), demos.len());
        assert!(
            nested.relative_difference <= 0.02,
            "{name}: {}",
            nested.describe()
        );
        // The reported means are the folds' means.
        let mean = nested
            .folds
            .iter()
            .map(|f| f.auto.mean_position_error)
            .sum::<f64>()
            / demos.len() as f64;
        assert!((mean - nested.auto_mean.mean_position_error).abs() < 1e-15);
    }
}

#[test]
fn a_clearly_better_setting_than_a_bad_default_is_still_chosen() {
    use clamp::evaluation::grid::auto_settings;
    use clamp::skill::LearnSettings;
    // A ridge of λ = 10 shrinks every transition toward zero: the skill forgets where it starts
    // and reproduces the demonstrations' mean, centimetres off for a start elsewhere.
    let base = LearnSettings {
        lambda: 10.0,
        ..LearnSettings::default()
    };
    let prepare = PrepareSettings {
        num_states: Some(25),
        ..PrepareSettings::default()
    };
    let set = demonstration::prepare(&synthetic_2d(false), &prepare).unwrap();
    let search = auto_settings(&set, &base).unwrap();
    println!("{}", search.describe());
    assert_eq!(search.default.lambda, 10.0);
    assert_ne!(search.best.lambda, 10.0, "{}", search.describe());
    let error = |c| {
        search
            .results
            .iter()
            .find(|(x, _)| x == c)
            .unwrap()
            .1
            .mean_position_error
    };
    assert!(
        error(&search.best) < 0.5 * error(&search.default),
        "{}",
        search.describe()
    );
}
