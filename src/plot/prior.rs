//! The prior figure (the paper's Figure 4): per axis, position and velocity against time with
//! the prior mean, a 95 % envelope (±1.96 σ of the marginal covariance), the demonstrations and
//! any sampled trajectories, plus the path in 2D or 3D (the phase plane for one axis).

use super::canvas::{
    axis_name, box_key, chart, draw_timelines, err, group, legend, page, range, render, row_values,
    timeline, Axes, Curve, Draw,
};
use super::paths::{draw_panel, PathPanel, View};
use super::style::{BAND, DEMO, MEAN, SAMPLE};
use super::PlotError;
use crate::skill::Skill;
use nalgebra::DMatrix;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Draws the prior of `skill`, with `samples` (state matrices 2k × (N + 1) drawn from it), at
/// `size` pixels (see [`super::figure_size`]) into `path`, `.png` or `.svg`.
pub fn plot_prior(
    skill: &Skill,
    samples: &[DMatrix<f64>],
    path: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    let rows = 2 * skill.dims();
    if let Some(bad) = samples
        .iter()
        .find(|s| s.nrows() != rows || s.ncols() != skill.num_states())
    {
        return Err(PlotError::Input(format!(
            "a prior sample is {} × {}, the skill's states are {rows} × {}",
            bad.nrows(),
            bad.ncols(),
            skill.num_states()
        )));
    }
    render(&PriorFigure { skill, samples }, path, size)
}

struct PriorFigure<'a> {
    skill: &'a Skill,
    samples: &'a [DMatrix<f64>],
}

impl Draw for PriorFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let (skill, samples) = (self.skill, self.samples);
        let k = skill.dims();
        let title = format!(
            "Learned trajectory prior: mean, 95 % envelope and {} demonstrations",
            skill.num_demos()
        );
        let (cells, right) = page(root, &title, 0.64, (k, 2))?;
        let times = skill.times();
        let t_end = times[times.len() - 1];
        let mean = skill.mean();
        let cov = skill.marginal_covariances();
        let demos: &[DMatrix<f64>] = skill.demonstrations().map_or(&[], |d| d.demos());
        let curves: Vec<Curve> = group(demos, DEMO.mix(0.7).stroke_width(1), "demonstrations")
            .chain(group(
                samples,
                SAMPLE.mix(0.6).stroke_width(1),
                "prior samples",
            ))
            .chain(group([&mean], MEAN.stroke_width(2), "prior mean"))
            .collect();
        for a in 0..k {
            let name = axis_name(a, k);
            let rows = [(a, "m", "position", "p"), (k + a, "m/s", "velocity", "v")];
            for (col, (row, unit, what, symbol)) in rows.into_iter().enumerate() {
                let sd = cov.iter().map(|p| p[(row, row)].max(0.0).sqrt());
                let (upper, lower): (Vec<f64>, Vec<f64>) = mean
                    .row(row)
                    .iter()
                    .zip(sd)
                    .map(|(m, s)| (m + 1.96 * s, m - 1.96 * s))
                    .unzip();
                let envelope = upper.iter().chain(&lower).copied();
                let mut chart = chart(
                    &cells[a * 2 + col],
                    Axes {
                        caption: format!("{what} {name}"),
                        x: 0.0..t_end,
                        y: range(envelope.chain(row_values(&curves, row))),
                        x_desc: "time [s]".into(),
                        y_desc: format!("{symbol}_{name} [{unit}]"),
                        equal: false,
                        grid: true,
                    },
                )?;
                let band: Vec<(f64, f64)> = timeline(&times, &upper)
                    .chain(
                        timeline(&times, &lower)
                            .collect::<Vec<_>>()
                            .into_iter()
                            .rev(),
                    )
                    .collect();
                let band_style = BAND.mix(0.35).filled();
                chart
                    .draw_series(std::iter::once(Polygon::new(band, band_style)))
                    .map_err(err)?
                    .label("95 % envelope")
                    .legend(box_key(band_style));
                draw_timelines(&mut chart, &times, &curves, row)?;
                if a == 0 && col == 0 {
                    legend(&mut chart)?;
                }
            }
        }
        let views = if k == 1 {
            vec![View::phase()]
        } else {
            View::workspace(k)
        };
        let panel = PathPanel {
            dims: k,
            views,
            curves,
            start: (&mean, MEAN),
            field: None,
            arms: &[],
        };
        draw_panel(&panel, &right)
    }
}
