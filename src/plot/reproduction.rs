//! The reproduction figure (the paper's Figure 5): per axis the end-effector position against
//! time, and the path in 2D or 3D, with the demonstrations in grey, the prior mean in blue, the
//! reproduction in red with its start marked, the obstacles' inside in yellow, and the arm at a
//! few instants from the start (light) to the goal (dark).

use super::canvas::{
    axis_name, chart, draw_timelines, err, group, legend, page, range, render, row_values, Axes,
    Curve, Draw,
};
use super::paths::{arm_instants, arm_points, draw_panel, has_links, PathPanel, View};
use super::style::{DEMO, MEAN, REPRODUCTION};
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
        let skill = figure.skill;
        let k = skill.dims();
        let (cells, right) = page(root, &figure.title, 0.5, (k, 1))?;
        let times = skill.times();
        let t_end = times[times.len() - 1];
        let mean = skill.mean();
        let demos: &[DMatrix<f64>] = skill.demonstrations().map_or(&[], |d| d.demos());
        let repro = figure.path;
        let curves: Vec<Curve> = group(demos, DEMO.mix(0.6).stroke_width(1), "demonstrations")
            .chain(group([&mean], MEAN.stroke_width(2), "prior mean"))
            .chain(group([repro], REPRODUCTION.stroke_width(3), "reproduction"))
            .collect();
        for a in 0..k {
            let name = axis_name(a, k);
            let mut chart = chart(
                &cells[a],
                Axes {
                    caption: format!("position {name}"),
                    x: 0.0..t_end,
                    y: range(row_values(&curves, a)),
                    x_desc: "time [s]".into(),
                    y_desc: format!("p_{name} [m]"),
                    equal: false,
                    grid: true,
                },
            )?;
            draw_timelines(&mut chart, &times, &curves, a)?;
            let start = Circle::new((0.0, repro[(a, 0)]), 5, REPRODUCTION.filled());
            chart.draw_series(std::iter::once(start)).map_err(err)?;
            if a == 0 {
                legend(&mut chart)?;
            }
        }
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
