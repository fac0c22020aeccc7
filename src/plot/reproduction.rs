//! The reproduction figure (the paper's Figure 5): per axis the end-effector position against
//! time, and the path in 2D or 3D, with the demonstrations in grey, the prior mean in blue, the
//! reproduction in red with its start marked, the obstacles' inside in yellow, and the arm at a
//! few instants from the start (light) to the goal (dark).

use super::canvas::{axis_name, chart, err, legend, line_key, range, render, timeline, Axes, Draw};
use super::paths::{arm_instants, arm_points, draw_panel, has_links, Curve, PathPanel, View};
use super::style::{DEMO, FAMILY, MEAN, REPRODUCTION, TITLE_SIZE};
use super::PlotError;
use crate::robot::RobotModel;
use crate::scene::field::Field;
use crate::skill::Skill;
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// How many instants of the arm the reproduction figure draws.
pub const ARM_INSTANTS: usize = 5;

/// The robot and its joint trajectory, for drawing the arm.
#[derive(Clone, Copy)]
pub struct ArmMotion<'a> {
    /// The robot that moves.
    pub robot: &'a RobotModel,
    /// Its joint trajectory (the reproduction's).
    pub trajectory: &'a Trajectory,
}

/// What a reproduction figure shows.
pub struct ReproductionFigure<'a> {
    /// The skill reproduced: its demonstrations and prior mean are drawn.
    pub skill: &'a Skill,
    /// End-effector positions of the reproduction, k × (N + 1).
    pub path: &'a DMatrix<f64>,
    /// The obstacles, drawn where they fall inside the path panels.
    pub field: Option<&'a Field>,
    /// The arm, drawn at [`ARM_INSTANTS`] instants; nothing for a point robot.
    pub arm: Option<ArmMotion<'a>>,
    /// The figure's title.
    pub title: String,
}

/// Draws the reproduction figure at [`super::figure_size`] into `path`, `.png` or `.svg`.
pub fn plot_reproduction(figure: &ReproductionFigure, path: &Path) -> Result<(), PlotError> {
    let skill = figure.skill;
    let k = skill.dims();
    if figure.path.nrows() != k || figure.path.ncols() == 0 {
        return Err(PlotError::Input(format!(
            "the reproduction path is {} × {}; the skill needs {k} rows and at least one column",
            figure.path.nrows(),
            figure.path.ncols()
        )));
    }
    let arms = match figure.arm {
        Some(arm) if has_links(arm.robot) => {
            let positions = &arm.trajectory.positions;
            arm_instants(positions.len(), ARM_INSTANTS)
                .into_iter()
                .map(|i| arm_points(arm.robot, positions[i].as_slice()))
                .collect::<Result<Vec<_>, _>>()?
        }
        _ => Vec::new(),
    };
    render(&Drawing { figure, arms }, path, super::figure_size(k))
}

struct Drawing<'a> {
    figure: &'a ReproductionFigure<'a>,
    arms: Vec<Vec<Vector3<f64>>>,
}

impl Draw for Drawing<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let figure = self.figure;
        root.fill(&WHITE).map_err(err)?;
        let skill = figure.skill;
        let k = skill.dims();
        let (w, _) = root.dim_in_pixel();
        let root = root
            .titled(&figure.title, (FAMILY, TITLE_SIZE).into_font())
            .map_err(err)?;
        let (left, right) = root.split_horizontally((w as f64 * 0.5) as u32);
        let cells = left.split_evenly((k, 1));
        let times = skill.times();
        let t_end = times[times.len() - 1];
        let mean = skill.mean();
        let demos: &[DMatrix<f64>] = skill.demonstrations().map_or(&[], |d| d.demos());
        let repro = figure.path;
        let demo_style = DEMO.mix(0.6).stroke_width(1);
        for a in 0..k {
            let name = axis_name(a, k);
            let all: Vec<f64> = demos
                .iter()
                .chain([&mean, repro])
                .flat_map(|m| m.row(a).iter().copied().collect::<Vec<_>>())
                .collect();
            let mut chart = chart(
                &cells[a],
                Axes {
                    caption: format!("position {name}"),
                    x: 0.0..t_end,
                    y: range(all),
                    x_desc: "time [s]".into(),
                    y_desc: format!("p_{name} [m]"),
                    equal: false,
                    grid: true,
                },
            )?;
            for (j, m) in demos.iter().enumerate() {
                let s = chart
                    .draw_series(LineSeries::new(
                        timeline(&times, m.row(a).iter()),
                        demo_style,
                    ))
                    .map_err(err)?;
                if j == 0 {
                    s.label("demonstrations")
                        .legend(line_key(DEMO.stroke_width(1)));
                }
            }
            chart
                .draw_series(LineSeries::new(
                    timeline(&times, mean.row(a).iter()),
                    MEAN.stroke_width(2),
                ))
                .map_err(err)?
                .label("prior mean")
                .legend(line_key(MEAN.stroke_width(2)));
            chart
                .draw_series(LineSeries::new(
                    timeline(&times, repro.row(a).iter()),
                    REPRODUCTION.stroke_width(3),
                ))
                .map_err(err)?
                .label("reproduction")
                .legend(line_key(REPRODUCTION.stroke_width(3)));
            chart
                .draw_series(std::iter::once(Circle::new(
                    (0.0, repro[(a, 0)]),
                    5,
                    REPRODUCTION.filled(),
                )))
                .map_err(err)?;
            if a == 0 {
                legend(&mut chart)?;
            }
        }

        let mut curves: Vec<Curve> = demos
            .iter()
            .map(|m| Curve {
                states: m,
                style: demo_style,
            })
            .collect();
        curves.push(Curve {
            states: &mean,
            style: MEAN.stroke_width(2),
        });
        curves.push(Curve {
            states: repro,
            style: REPRODUCTION.stroke_width(3),
        });
        let panel = PathPanel {
            dims: k,
            views: View::workspace(k),
            curves,
            start: (repro, REPRODUCTION),
            field: figure.field,
            arms: &self.arms,
        };
        draw_panel(&panel, &right)
    }
}
