//! `clamp prior`: inspect a skill file; `--plot` draws the paper's Figure 4 — per axis, position
//! and velocity against time with the prior mean, a 95 % envelope and the demonstrations, plus
//! the path in 2D or 3D — as PNG or SVG.

use super::figure::{axis_name, e, range, PlotError, DEMO, FAMILY, MEAN};
use crate::skill::{Skill, StandardNormal};
use anyhow::Context;
use clap::Args;
use nalgebra::DMatrix;
use plotters::coord::Shift;
use plotters::prelude::*;

const BAND: RGBColor = RGBColor(120, 160, 230);
const SAMPLE: RGBColor = RGBColor(214, 96, 40);
use std::path::{Path, PathBuf};

/// Summarise a learned skill and optionally plot it (the paper's Figure 4).
///
/// The summary: its size, the demonstrations' scores and what learning regularised. The plot:
/// for each axis, position and velocity against time with the prior mean, a 95 % envelope
/// (±1.96 σ of the marginal covariance) and the demonstrations, plus the path in 2D or 3D.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct PriorArgs {
    /// Skill file written by `clamp learn`
    #[arg(value_name = "SKILL")]
    skill: PathBuf,
    /// Write the figure to FILE; the extension picks the format: .png or .svg
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Also draw this many trajectories sampled from the prior
    #[arg(long, default_value_t = 0, value_name = "K")]
    samples: usize,
    /// Seed of the sampled trajectories
    #[arg(long, default_value_t = 1, value_name = "S")]
    seed: u64,
    /// Figure width in pixels
    #[arg(long, default_value_t = 1800, value_name = "PX")]
    width: u32,
    /// Figure height in pixels [default: 330 per axis]
    #[arg(long, value_name = "PX")]
    height: Option<u32>,
    /// Print the summary as JSON on stdout
    #[arg(long)]
    json: bool,
}

/// What a skill is, as `clamp learn --json` and `clamp prior --json` print it.
#[derive(serde::Serialize)]
pub struct SkillSummary {
    pub coupling: &'static str,
    pub demonstrations: usize,
    pub support_states: usize,
    pub intervals: usize,
    pub dims: usize,
    pub delta_t: f64,
    pub duration: f64,
    pub lambda: f64,
    pub demo_scores: Vec<crate::skill::DemoScore>,
    pub warnings: Vec<String>,
}

impl SkillSummary {
    pub fn new(skill: &Skill) -> Self {
        SkillSummary {
            coupling: skill.coupling().name(),
            demonstrations: skill.num_demos(),
            support_states: skill.num_states(),
            intervals: skill.num_intervals(),
            dims: skill.dims(),
            delta_t: skill.delta_t(),
            duration: skill.delta_t() * skill.num_intervals() as f64,
            lambda: skill.lambda(),
            demo_scores: skill.demo_scores().to_vec(),
            warnings: skill.warnings().to_vec(),
        }
    }
}

pub fn run(a: PriorArgs) -> anyhow::Result<()> {
    let skill = Skill::load(&a.skill)?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&SkillSummary::new(&skill))?
        );
    } else {
        print_summary(&a.skill, &skill);
    }
    if let Some(path) = &a.plot {
        if a.width < 400 || a.height.is_some_and(|h| h < 200) {
            anyhow::bail!("--width must be at least 400 and --height at least 200 pixels");
        }
        let mut normal = StandardNormal::new(a.seed);
        let samples: Vec<DMatrix<f64>> = (0..a.samples)
            .map(|_| skill.sample(&mut || normal.draw()))
            .collect();
        let height = a.height.unwrap_or(330 * skill.dims().max(1) as u32 + 60);
        plot(&skill, &samples, path, (a.width, height))
            .with_context(|| format!("cannot plot to {}", path.display()))?;
        if !a.json {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// Draws the figure to `path` (.png or .svg).
pub fn plot(
    skill: &Skill,
    samples: &[DMatrix<f64>],
    path: &Path,
    size: (u32, u32),
) -> anyhow::Result<()> {
    super::figure::register_font()?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(skill, samples, &root)?;
            root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        Some("svg") => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw(skill, samples, &root)?;
            root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        _ => anyhow::bail!(
            "--plot: unknown format {:?}; use a .png or .svg file name",
            path
        ),
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    skill: &Skill,
    samples: &[DMatrix<f64>],
    root: &DrawingArea<DB, Shift>,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(e)?;
    let k = skill.dims();
    let (w, _) = root.dim_in_pixel();
    let root = root
        .titled(
            &format!(
                "Learned trajectory prior: mean, 95 % envelope and {} demonstrations",
                skill.num_demos()
            ),
            (FAMILY, 26).into_font(),
        )
        .map_err(e)?;
    let (left, right) = root.split_horizontally((w as f64 * 0.64) as u32);
    let cells = left.split_evenly((k, 2));
    let times = skill.times();
    let mean = skill.mean();
    let cov = skill.marginal_covariances();
    let demos = skill.demonstrations();
    for a in 0..k {
        for (col, (row, unit, what)) in [(a, "m", "position"), (k + a, "m/s", "velocity")]
            .into_iter()
            .enumerate()
        {
            let area = &cells[a * 2 + col];
            let sd: Vec<f64> = cov.iter().map(|p| p[(row, row)].max(0.0).sqrt()).collect();
            let upper: Vec<f64> = (0..times.len())
                .map(|i| mean[(row, i)] + 1.96 * sd[i])
                .collect();
            let lower: Vec<f64> = (0..times.len())
                .map(|i| mean[(row, i)] - 1.96 * sd[i])
                .collect();
            let mut all: Vec<f64> = upper.iter().chain(&lower).copied().collect();
            if let Some(d) = demos {
                for m in d.demos() {
                    all.extend(m.row(row).iter());
                }
            }
            let yr = range(all.into_iter());
            let t_end = times[times.len() - 1];
            let name = axis_name(a, k);
            let symbol = if col == 0 {
                format!("p_{name}")
            } else {
                format!("v_{name}")
            };
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .caption(format!("{what} {name}"), (FAMILY, 18))
                .x_label_area_size(42)
                .y_label_area_size(78)
                .build_cartesian_2d(0.0..t_end, yr)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("time [s]")
                .y_desc(format!("{symbol} [{unit}]"))
                .axis_desc_style((FAMILY, 16))
                .label_style((FAMILY, 13))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(e)?;
            let band: Vec<(f64, f64)> = times
                .iter()
                .zip(&upper)
                .map(|(t, v)| (*t, *v))
                .chain(times.iter().zip(&lower).rev().map(|(t, v)| (*t, *v)))
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(band, BAND.mix(0.35).filled())))
                .map_err(e)?
                .label("95 % envelope")
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 18, y + 5)], BAND.mix(0.35).filled())
                });
            if let Some(d) = demos {
                for (m, states) in d.demos().iter().enumerate() {
                    let s = chart
                        .draw_series(LineSeries::new(
                            times
                                .iter()
                                .zip(states.row(row).iter())
                                .map(|(t, v)| (*t, *v)),
                            DEMO.mix(0.7).stroke_width(1),
                        ))
                        .map_err(e)?;
                    if m == 0 {
                        s.label("demonstrations").legend(|(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], DEMO.stroke_width(1))
                        });
                    }
                }
            }
            for (j, smp) in samples.iter().enumerate() {
                let s = chart
                    .draw_series(LineSeries::new(
                        times.iter().zip(smp.row(row).iter()).map(|(t, v)| (*t, *v)),
                        SAMPLE.mix(0.6).stroke_width(1),
                    ))
                    .map_err(e)?;
                if j == 0 {
                    s.label("prior samples").legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], SAMPLE.stroke_width(1))
                    });
                }
            }
            chart
                .draw_series(LineSeries::new(
                    times
                        .iter()
                        .zip(mean.row(row).iter())
                        .map(|(t, v)| (*t, *v)),
                    MEAN.stroke_width(2),
                ))
                .map_err(e)?
                .label("prior mean")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], MEAN.stroke_width(2)));
            if a == 0 && col == 0 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .label_font((FAMILY, 13))
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(200, 200, 200))
                    .draw()
                    .map_err(e)?;
            }
        }
    }
    draw_path(skill, &mean, samples, &right)
}

fn draw_path<DB: DrawingBackend>(
    skill: &Skill,
    mean: &DMatrix<f64>,
    samples: &[DMatrix<f64>],
    area: &DrawingArea<DB, Shift>,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let k = skill.dims();
    let demos = skill.demonstrations();
    let mut curves: Vec<(&DMatrix<f64>, ShapeStyle)> = Vec::new();
    if let Some(d) = demos {
        for m in d.demos() {
            curves.push((m, DEMO.mix(0.7).stroke_width(1)));
        }
    }
    for s in samples {
        curves.push((s, SAMPLE.mix(0.6).stroke_width(1)));
    }
    curves.push((mean, MEAN.stroke_width(3)));
    let coord_range = |c: usize| {
        range(
            curves
                .iter()
                .flat_map(|(m, _)| m.row(c).iter().copied().collect::<Vec<_>>()),
        )
    };
    if k >= 3 {
        let (xr, yr, zr) = (coord_range(0), coord_range(1), coord_range(2));
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .caption("path (x, y, z) [m]", (FAMILY, 20))
            .build_cartesian_3d(xr, yr, zr)
            .map_err(e)?;
        chart.with_projection(|mut p| {
            p.yaw = 0.6;
            p.pitch = 0.35;
            p.scale = 0.85;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .label_style((FAMILY, 13))
            .light_grid_style(RGBColor(235, 235, 235))
            .max_light_lines(3)
            .draw()
            .map_err(e)?;
        for (m, style) in &curves {
            chart
                .draw_series(LineSeries::new(
                    (0..m.ncols()).map(|i| (m[(0, i)], m[(1, i)], m[(2, i)])),
                    *style,
                ))
                .map_err(e)?;
        }
        let start = (mean[(0, 0)], mean[(1, 0)], mean[(2, 0)]);
        chart
            .draw_series(std::iter::once(Circle::new(start, 5, MEAN.filled())))
            .map_err(e)?;
    } else {
        let (xr, yr, xdesc, ydesc) = if k == 2 {
            (coord_range(0), coord_range(1), "p_x [m]", "p_y [m]")
        } else {
            (coord_range(0), coord_range(1), "p [m]", "v [m/s]")
        };
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .caption(
                if k == 2 {
                    "path (x, y)"
                } else {
                    "phase (p, v)"
                },
                (FAMILY, 20),
            )
            .x_label_area_size(42)
            .y_label_area_size(78)
            .build_cartesian_2d(xr, yr)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(xdesc)
            .y_desc(ydesc)
            .axis_desc_style((FAMILY, 16))
            .label_style((FAMILY, 13))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        for (m, style) in &curves {
            chart
                .draw_series(LineSeries::new(
                    (0..m.ncols()).map(|i| (m[(0, i)], m[(1, i)])),
                    *style,
                ))
                .map_err(e)?;
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                (mean[(0, 0)], mean[(1, 0)]),
                5,
                MEAN.filled(),
            )))
            .map_err(e)?;
    }
    Ok(())
}

/// "per-axis coupling, 6 demonstrations, 250 support states (N = 249), …": what a skill is.
pub fn describe(skill: &Skill) -> String {
    format!(
        "{} coupling, {} demonstrations, {} support states (N = {}), {} dimensions, dt {:.4} s, \
         lambda {:e}",
        skill.coupling().name(),
        skill.num_demos(),
        skill.num_states(),
        skill.num_intervals(),
        skill.dims(),
        skill.delta_t(),
        skill.lambda()
    )
}

/// The skill's size, its demonstrations' scores and what learning had to regularise.
fn print_summary(file: &Path, skill: &Skill) {
    println!("skill {}: {}", file.display(), describe(skill));
    for s in skill.demo_scores() {
        match s.leave_one_out {
            Some(loo) => println!(
                "  {}: log-likelihood {:.6e}, leave-one-out {:.6e}",
                s.name, s.log_likelihood, loo
            ),
            None => println!("  {}: log-likelihood {:.6e}", s.name, s.log_likelihood),
        }
    }
    for w in skill.warnings() {
        println!("  learning warned: {w}");
    }
}
