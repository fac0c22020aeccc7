//! The prior figure (the paper's Figure 4): per axis, position and velocity against time with
//! the prior mean, a 95 % envelope (±1.96 σ of the marginal covariance), the demonstrations and
//! any sampled trajectories, plus the path in 2D or 3D (the phase plane for one axis).

use super::canvas::{
    axis_name, box_key, chart, err, legend, line_key, range, render, timeline, Axes, Draw,
};
use super::paths::{draw_panel, Curve, PathPanel, View};
use super::style::{BAND, DEMO, FAMILY, MEAN, SAMPLE, TITLE_SIZE};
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
        root.fill(&WHITE).map_err(err)?;
        let k = skill.dims();
        let (w, _) = root.dim_in_pixel();
        let title = format!(
            "Learned trajectory prior: mean, 95 % envelope and {} demonstrations",
            skill.num_demos()
        );
        let root = root
            .titled(&title, (FAMILY, TITLE_SIZE).into_font())
            .map_err(err)?;
        let (left, right) = root.split_horizontally((w as f64 * 0.64) as u32);
        let cells = left.split_evenly((k, 2));
        let times = skill.times();
        let t_end = times[times.len() - 1];
        let mean = skill.mean();
        let cov = skill.marginal_covariances();
        let demos: &[DMatrix<f64>] = skill.demonstrations().map_or(&[], |d| d.demos());
        for a in 0..k {
            for (col, (row, unit, what, symbol)) in
                [(a, "m", "position", "p"), (k + a, "m/s", "velocity", "v")]
                    .into_iter()
                    .enumerate()
            {
                let sd = cov.iter().map(|p| p[(row, row)].max(0.0).sqrt());
                let (upper, lower): (Vec<f64>, Vec<f64>) = mean
                    .row(row)
                    .iter()
                    .zip(sd)
                    .map(|(m, s)| (m + 1.96 * s, m - 1.96 * s))
                    .unzip();
                let others = demos
                    .iter()
                    .chain(samples)
                    .flat_map(|m| m.row(row).iter().copied().collect::<Vec<_>>());
                let name = axis_name(a, k);
                let mut chart = chart(
                    &cells[a * 2 + col],
                    Axes {
                        caption: format!("{what} {name}"),
                        x: 0.0..t_end,
                        y: range(upper.iter().chain(&lower).copied().chain(others)),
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
                let demo_style = DEMO.mix(0.7).stroke_width(1);
                for (m, states) in demos.iter().enumerate() {
                    let s = chart
                        .draw_series(LineSeries::new(
                            timeline(&times, states.row(row).iter()),
                            demo_style,
                        ))
                        .map_err(err)?;
                    if m == 0 {
                        s.label("demonstrations")
                            .legend(line_key(DEMO.stroke_width(1)));
                    }
                }
                for (j, smp) in samples.iter().enumerate() {
                    let s = chart
                        .draw_series(LineSeries::new(
                            timeline(&times, smp.row(row).iter()),
                            SAMPLE.mix(0.6).stroke_width(1),
                        ))
                        .map_err(err)?;
                    if j == 0 {
                        s.label("prior samples")
                            .legend(line_key(SAMPLE.stroke_width(1)));
                    }
                }
                chart
                    .draw_series(LineSeries::new(
                        timeline(&times, mean.row(row).iter()),
                        MEAN.stroke_width(2),
                    ))
                    .map_err(err)?
                    .label("prior mean")
                    .legend(line_key(MEAN.stroke_width(2)));
                if a == 0 && col == 0 {
                    legend(&mut chart)?;
                }
            }
        }

        let mut curves: Vec<Curve> = demos
            .iter()
            .map(|m| Curve {
                states: m,
                style: DEMO.mix(0.7).stroke_width(1),
            })
            .collect();
        curves.extend(samples.iter().map(|s| Curve {
            states: s,
            style: SAMPLE.mix(0.6).stroke_width(1),
        }));
        curves.push(Curve {
            states: &mean,
            style: MEAN.stroke_width(3),
        });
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
