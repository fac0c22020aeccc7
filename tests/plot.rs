//! The figures through the public API: each writes a real PNG and SVG, deterministically; the
//! format comes from the extension alone; the arm is drawn for arms and not for point robots.

use clamp::examples;
use clamp::plot::{
    figure_size, plot_prior, plot_reproduction, plot_slice, ArmMotion, Axis, PlotError,
    ReproductionFigure,
};
use clamp::robot::RobotModel;
use clamp::scene::field::Field;
use clamp::skill::{Skill, StandardNormal};
use clamp::solver::{self, Backend, SolverSettings};
use clamp::trajectory::Trajectory;
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn out(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("plot");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn field(json: &str, name: &str) -> Arc<Field> {
    Arc::new(examples::scene_field(&examples::scene(json, name).unwrap()).unwrap())
}

/// The end effector's path along `trajectory`, k × (N + 1).
fn end_effector_path(robot: &RobotModel, trajectory: &Trajectory) -> DMatrix<f64> {
    let k = robot.workspace_dim();
    let points: Vec<_> = trajectory
        .positions
        .iter()
        .map(|q| robot.end_effector_position(q.as_slice()).unwrap().0)
        .collect();
    DMatrix::from_fn(k, points.len(), |r, c| points[c][r])
}

/// Writes `stem`.png and `stem`.svg with `draw` and checks both are real figures; returns the
/// SVG's text.
fn both(stem: &str, draw: impl Fn(&Path) -> Result<(), PlotError>) -> String {
    let (png, svg) = (out(&format!("{stem}.png")), out(&format!("{stem}.svg")));
    draw(&png).unwrap();
    draw(&svg).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{stem}.png is no PNG"
    );
    assert!(bytes.len() > 20_000, "{stem}.png is an empty canvas");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") && text.len() > 20_000,
        "{stem}.svg"
    );
    text
}

fn planar_arm() -> (Skill, examples::Example, Trajectory) {
    let skill = examples::planar_arm_skill(101).unwrap();
    let scene = field(
        examples::PLANAR_ARM_OBSTACLE_SCENE,
        "planar_arm_obstacle.json",
    );
    let example = examples::planar_arm_reproduction(&skill, scene).unwrap();
    let solution = solver::solve(
        Backend::Rust,
        &example.problem,
        &example.initial,
        &SolverSettings::corrected(),
    )
    .unwrap();
    (skill, example, solution.trajectory)
}

#[test]
fn the_prior_figure_is_written_as_png_and_svg_in_2d_and_3d() {
    let skill = examples::point2d_skill(60).unwrap();
    let text = both("prior-2d", |p| plot_prior(&skill, &[], p, figure_size(2)));
    for label in ["prior mean", "95 % envelope", "path (x, y) [m]"] {
        assert!(text.contains(label), "SVG lacks {label:?}");
    }
    let skill = examples::box_closing_skill().unwrap();
    let mut normal = StandardNormal::new(1);
    let samples: Vec<_> = (0..2)
        .map(|_| skill.sample(&mut || normal.draw()))
        .collect();
    let text = both("prior-3d", |p| {
        plot_prior(&skill, &samples, p, figure_size(3))
    });
    for label in ["prior samples", "from above (x, y)", "z up"] {
        assert!(text.contains(label), "SVG lacks {label:?}");
    }
    // A sample of the wrong shape is refused, not drawn.
    let wrong = DMatrix::zeros(2, 3);
    let e = plot_prior(&skill, &[wrong], &out("bad.png"), (800, 600)).unwrap_err();
    assert!(matches!(e, PlotError::Input(_)), "{e}");
}

#[test]
fn the_reproduction_figure_draws_the_planar_arm_around_the_obstacle() {
    let (skill, example, trajectory) = planar_arm();
    let robot = example.problem.robot().unwrap().as_ref();
    let path = end_effector_path(robot, &trajectory);
    let figure = ReproductionFigure {
        skill: &skill,
        path: &path,
        field: example.problem.field().map(|f| f.as_ref()),
        arm: Some(ArmMotion {
            robot,
            trajectory: &trajectory,
        }),
        title: "planar arm around a circle".into(),
    };
    let text = both("reproduction-planar-arm", |p| plot_reproduction(&figure, p));
    assert!(text.contains("arm at 5 instants"), "no arm drawn");
    assert!(text.contains("#E6B414"), "no obstacle drawn");
}

#[test]
fn the_reproduction_figure_draws_the_jaco2_in_3d_and_no_arm_for_a_point_robot() {
    let skill = examples::box_closing_skill().unwrap();
    let obstacle = Arc::new(examples::box_closing_obstacle_field().unwrap());
    let example = examples::box_closing_reproduction(&skill, Some(obstacle)).unwrap();
    let robot = example.problem.robot().unwrap().as_ref();
    // The initial trajectory is enough to draw: no solve.
    let trajectory = &example.initial;
    let path = end_effector_path(robot, trajectory);
    let mut figure = ReproductionFigure {
        skill: &skill,
        path: &path,
        field: example.problem.field().map(|f| f.as_ref()),
        arm: Some(ArmMotion { robot, trajectory }),
        title: "box closing on the JACO2".into(),
    };
    let text = both("reproduction-jaco2", |p| plot_reproduction(&figure, p));
    for label in ["arm at 5 instants", "from above (x, y)", "z up", "#E6B414"] {
        assert!(text.contains(label), "SVG lacks {label:?}");
    }
    // A point robot moving along the same path: its links are the path; no arm is drawn.
    let point = clamp::robot::builtin::point_robot(3);
    let along = Trajectory::new(
        trajectory.delta_t,
        (0..path.ncols())
            .map(|i| path.column(i).into_owned())
            .collect(),
        vec![nalgebra::DVector::zeros(3); path.ncols()],
    )
    .unwrap();
    figure.arm = Some(ArmMotion {
        robot: &point,
        trajectory: &along,
    });
    let text = both("reproduction-point3d", |p| plot_reproduction(&figure, p));
    assert!(!text.contains("arm at"), "a point robot has no arm to draw");
    // A path of the wrong dimension is refused.
    let flat = DMatrix::zeros(2, path.ncols());
    figure.path = &flat;
    let e = plot_reproduction(&figure, &out("bad.svg")).unwrap_err();
    assert!(matches!(e, PlotError::Input(_)), "{e}");
}

#[test]
fn the_field_slice_is_written_as_png_and_svg_and_refuses_a_slice_outside() {
    let planar = field(examples::POINT2D_OBSTACLE_SCENE, "point2d_obstacle.json");
    let text = both("slice-2d", |p| plot_slice(&planar, Axis::Z, 0.0, p));
    assert!(text.contains("signed distance [m]"));
    let spatial = examples::box_closing_obstacle_field().unwrap();
    let text = both("slice-3d", |p| plot_slice(&spatial, Axis::Z, 0.1, p));
    assert!(text.contains("at z = 0.1"));
    let e = plot_slice(&spatial, Axis::X, 99.0, &out("outside.png")).unwrap_err();
    assert!(
        matches!(e, PlotError::SliceOutside { axis: Axis::X, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("outside the field's range"), "{e}");
}

#[test]
fn an_unknown_extension_is_refused_with_the_path_named() {
    let skill = examples::point2d_skill(20).unwrap();
    let planar = field(examples::POINT2D_OBSTACLE_SCENE, "point2d_obstacle.json");
    let path = skill.mean().rows(0, 2).into_owned();
    let figure = ReproductionFigure {
        skill: &skill,
        path: &path,
        field: None,
        arm: None,
        title: String::new(),
    };
    for name in ["figure.gif", "figure", "figure.png.txt"] {
        let file = out(name);
        let errors = [
            plot_prior(&skill, &[], &file, (800, 600)).unwrap_err(),
            plot_reproduction(&figure, &file).unwrap_err(),
            plot_slice(&planar, Axis::Z, 0.0, &file).unwrap_err(),
        ];
        for e in errors {
            assert!(
                matches!(&e, PlotError::UnknownFormat { path } if path == &file),
                "{e}"
            );
            let text = e.to_string();
            assert!(text.contains(&file.display().to_string()), "{text}");
            assert!(text.contains(".png or .svg"), "{text}");
        }
        assert!(!file.exists(), "{name} was written");
    }
}

#[test]
fn figures_are_deterministic() {
    let skill = examples::point2d_skill(40).unwrap();
    let planar = field(examples::POINT2D_OBSTACLE_SCENE, "point2d_obstacle.json");
    let path = skill.mean().rows(0, 2).into_owned();
    let figure = ReproductionFigure {
        skill: &skill,
        path: &path,
        field: Some(&planar),
        arm: None,
        title: "twice".into(),
    };
    for ext in ["png", "svg"] {
        let (a, b) = (
            out(&format!("twice-a.{ext}")),
            out(&format!("twice-b.{ext}")),
        );
        plot_reproduction(&figure, &a).unwrap();
        plot_reproduction(&figure, &b).unwrap();
        assert_eq!(
            std::fs::read(&a).unwrap(),
            std::fs::read(&b).unwrap(),
            "{ext}"
        );
        plot_prior(&skill, &[], &a, (900, 700)).unwrap();
        plot_prior(&skill, &[], &b, (900, 700)).unwrap();
        assert_eq!(
            std::fs::read(&a).unwrap(),
            std::fs::read(&b).unwrap(),
            "{ext}"
        );
    }
}
