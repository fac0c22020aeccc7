//! The pipeline through the library, as a Rust user calls it: a reproduction by `Reproducer` is
//! the low-level path's to the bit, a batch solves, checks and summarises its scenarios, the
//! demo comes out as expected, and the grid search finds the best learning settings.

use clamp::batch::{self, BatchJob, ScenarioVerdict};
use clamp::evaluation::grid::{
    auto_settings, evaluate_grid, point_robot, Candidate, GridAxes, GridSearch,
};
use clamp::evaluation::EvaluationSettings;
use clamp::prelude::*;
use clamp::{examples, solver};
use nalgebra::DVector;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-pipeline-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn jaco2() -> Arc<RobotModel> {
    Arc::new(load_robot("jaco2", &Default::default()).unwrap())
}

fn seed() -> DVector<f64> {
    DVector::from_row_slice(&examples::JACO2_SEED)
}

#[test]
fn a_reproducer_solves_exactly_what_the_low_level_calls_solve() {
    let skill = examples::box_closing_skill().unwrap();
    let example = examples::box_closing_reproduction(&skill, None).unwrap();
    let low = solver::solve(
        Backend::Rust,
        &example.problem,
        &example.initial,
        &example.settings,
    )
    .unwrap();

    let mut reproducer = Reproducer::new(&skill, jaco2());
    reproducer.solver = example.settings.clone();
    let options = RunOptions {
        backend: Backend::Rust,
        initialization: Initialization::TrackFrom(seed()),
        ..RunOptions::default()
    };
    let r = reproducer
        .run(&examples::box_closing_scenario(), &options)
        .unwrap();
    assert_eq!(r.initial, example.initial);
    assert_eq!(r.solution.trajectory, low.trajectory);
    assert_eq!(r.solution.final_error.to_bits(), low.final_error.to_bits());
    assert_eq!(r.report.iterations, low.iterations);
    assert!(r.check.is_none(), "no check was asked for");
    assert!(
        r.report.start_residual < 1e-3,
        "{}",
        r.report.start_residual
    );
}

#[test]
fn a_batch_solves_every_scenario_checks_it_and_summarises() {
    let dir = scratch("batch");
    // Three scenarios: one that passes, one that fails its check, one that cannot be solved.
    let file = repo("tests/fixtures/batch/box_closing_scenarios.json");
    let job = BatchJob {
        skill: examples::box_closing_skill().unwrap(),
        robot: jaco2(),
        settings: ReproductionSettings::default(),
        solver: SolverSettings::corrected(),
        backend: Backend::Rust,
        cross_check: false,
        grid: GridSettings::default(),
        // Each solution also for a controller: a ROS JointTrajectory at 50 Hz.
        export: Some(batch::BatchExport {
            settings: clamp::export::ExportSettings {
                rate: Some(50.0),
                retime: None,
            },
            format: clamp::trajectory::TrajectoryFormat::RosYaml,
        }),
    };
    let scenarios = batch::read_scenarios(&job, &file).unwrap();
    assert_eq!(scenarios.len(), 3);
    assert_eq!(scenarios[1].cost_sigma, Some(0.01));
    let envs = batch::load_environments(&job, &scenarios, &Silent).unwrap();
    assert_eq!(envs.len(), 1, "one distinct obstacle source");
    let out = dir.join("out");
    let summary = batch::run(&job, &scenarios, &envs, &file, &out, &Silent).unwrap();

    let verdicts: Vec<ScenarioVerdict> = summary.scenarios.iter().map(|s| s.verdict).collect();
    assert_eq!(
        verdicts,
        [
            ScenarioVerdict::Pass,
            ScenarioVerdict::Fail,
            ScenarioVerdict::Error
        ]
    );
    assert_eq!((summary.passed, summary.failed, summary.errors), (1, 1, 1));
    let error = summary.scenarios[2].error.as_deref().unwrap();
    assert!(error.contains("out of reach"), "{error}");
    for name in ["clamp-start", "blocked"] {
        for ext in ["csv", "report.json", "check.json"] {
            assert!(out.join(format!("{name}.{ext}")).is_file(), "{name}.{ext}");
        }
    }
    assert!(out.join("summary.json").is_file());

    // A scenario of the batch is the single reproduction of the same scenario.
    let reproducer = Reproducer {
        solver: job.solver.clone(),
        ..Reproducer::new(&job.skill, job.robot.clone())
    };
    let single = reproducer
        .run(
            &scenarios[0].scenario,
            &RunOptions {
                backend: Backend::Rust,
                initialization: Initialization::TrackFrom(scenarios[0].seed.clone().unwrap()),
                ..RunOptions::default()
            },
        )
        .unwrap();
    assert_eq!(
        summary.scenarios[0].iterations,
        Some(single.report.iterations)
    );
    assert_eq!(
        summary.scenarios[0].final_error.map(f64::to_bits),
        Some(single.solution.final_error.to_bits())
    );
    // Its export is the single solution sampled at 50 Hz.
    let exported = clamp::trajectory::format::load(&out.join("clamp-start.export.yaml")).unwrap();
    let want = single.solution.trajectory.sample(50.0).unwrap();
    assert_eq!(exported.trajectory.positions, want.positions);
    assert_eq!(exported.trajectory.accelerations, want.accelerations);
    assert!((exported.trajectory.rate().unwrap() - 50.0).abs() < 1e-6);
    assert_eq!(exported.joint_names.len(), 6);
    assert!(!out.join("unreachable.export.yaml").exists());

    // Bad scenario files are named.
    for (body, want) in [
        (
            r#"{"scenarios": [{"name": "a"}]}"#,
            "give exactly one of start_conf and start_pos",
        ),
        (
            r#"{"scenarios": [{"name": "a", "start_pos": [0, 0]}]}"#,
            "start_pos has 2 values",
        ),
        (
            r#"{"scenarios": [{"name": "a", "start_pos": [0.2, -0.4, 0.2], "speed": 1}]}"#,
            "unknown field `speed`",
        ),
        (
            r#"{"scenarios": [{"name": "a b", "start_pos": [0.2, -0.4, 0.2]}]}"#,
            "scenario name \"a b\"",
        ),
        (r#"{"scenarios": []}"#, "`scenarios` is empty"),
    ] {
        let err = batch::parse_scenarios(body, &file, 6, 3, "jaco2").unwrap_err();
        let message = clamp::error::one_line(&err);
        assert!(message.contains(want), "{body}: {message}");
        assert!(message.contains("scenarios.json"), "{body}: {message}");
    }
}

#[test]
fn the_demo_comes_out_as_expected_and_writes_every_file() {
    let dir = scratch("demo");
    let run = clamp::demo::run(&clamp::demo::DemoSettings::default(), &dir, &Silent).unwrap();
    let summary = &run.summary;
    assert!(summary.all_as_expected);
    let verdicts: Vec<Verdict> = summary.scenes.iter().map(|s| s.verdict).collect();
    assert_eq!(verdicts, [Verdict::Pass, Verdict::Pass, Verdict::Fail]);
    // The obstacle scene is collision-free by the exact check, the blocked one too: its failure
    // is the skill's, which only the success score sees.
    for scene in &summary.scenes[1..] {
        assert!(scene.closest_distance.unwrap() > 0.0, "{}", scene.scene);
    }
    let blocked = &summary.scenes[2];
    assert!(blocked.success_score.unwrap() < blocked.success_threshold.unwrap());
    for scene in &summary.scenes {
        assert_eq!(scene.files.len(), 4);
        for f in &scene.files {
            assert!(Path::new(f).is_file(), "missing {f}");
        }
    }
    for figure in [
        "box_closing-prior.png",
        "box_closing-free.png",
        "box_closing-obstacle.png",
        "box_closing-blocked.png",
    ] {
        let bytes = std::fs::read(dir.join(figure)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{figure}");
        // A blank canvas compresses to a few kB; a figure with curves does not.
        assert!(bytes.len() > 50_000, "{figure}: {} bytes", bytes.len());
    }
    assert_eq!(run.checks.len(), 3);
    assert!(!run.checks[2].1.passed());
    assert!(dir.join("summary.json").is_file());
}

#[test]
fn the_grid_search_scores_every_candidate_and_names_the_best() {
    let load = LoadSettings {
        delta_t: Some(examples::BOX_CLOSING_DT),
        ..LoadSettings::default()
    };
    let demos = clamp::demonstration::load(&repo("data/box_closing"), &load).unwrap();
    let prepare = PrepareSettings::default();
    let base = LearnSettings::default();
    let settings = EvaluationSettings::new(Arc::new(point_robot(3).unwrap()));
    let axes = GridAxes {
        lambdas: vec![1e-10, 1e-3],
        couplings: vec![Coupling::PerAxis, Coupling::Full],
        states: vec![None],
    };
    let candidates = axes.candidates();
    assert_eq!(candidates.len(), 4);
    let evaluations =
        evaluate_grid(&demos, &prepare, &base, &settings, &candidates, &Silent).unwrap();
    assert_eq!(evaluations.len(), 4);
    assert!(evaluations.iter().all(|(_, e)| e.folds.len() == 6));
    let default = Candidate::of(&base, None);
    let grid = GridSearch::new(&evaluations, &default).unwrap();
    // The rule, restated: a non-default candidate must be 5 % better on average and better on
    // most folds; the lowest such mean wins, else the default stays.
    let error = |c: &Candidate| {
        let e = &evaluations.iter().find(|(x, _)| x == c).unwrap().1;
        (
            e.clamp.mean_position_error,
            e.folds
                .iter()
                .map(|f| f.clamp.mean_position_error)
                .collect::<Vec<_>>(),
        )
    };
    let (default_mean, default_folds) = error(&default);
    let expected = evaluations
        .iter()
        .filter(|(c, e)| {
            let won = e
                .folds
                .iter()
                .zip(&default_folds)
                .filter(|(f, d)| f.clamp.mean_position_error < **d)
                .count();
            *c != default && 2 * won > 6 && e.clamp.mean_position_error <= 0.95 * default_mean
        })
        .min_by(|a, b| {
            a.1.clamp
                .mean_position_error
                .total_cmp(&b.1.clamp.mean_position_error)
        })
        .map_or(default.clone(), |(c, _)| c.clone());
    assert_eq!(grid.best, expected);
    assert_eq!(grid.default, default);
    assert!(grid.describe().contains("best: lambda"));
    assert!(GridSearch::new(&[], &default).is_err());

    // `learn --auto`'s search: six candidates on the prepared set.
    let set = clamp::demonstration::prepare(&demos, &prepare).unwrap();
    let auto = auto_settings(&set, &base).unwrap();
    assert_eq!(auto.results.len(), 6);
    // The default is among them, and the choice is never worse on average than the default.
    let default_result = auto.results.iter().find(|(c, _)| *c == default).unwrap();
    let chosen = auto.results.iter().find(|(c, _)| *c == auto.best).unwrap();
    assert!(chosen.1.mean_position_error <= default_result.1.mean_position_error);
}
