//! What the figures share (the compiled-in font, colours, axis ranges), and the reproduction
//! figure (the paper's Figure 5): per axis the end-effector position against time, and the path
//! in 2D or 3D, with the demonstrations in grey, the prior mean in blue, the reproduction in red,
//! its start marked, and the obstacles' inside (where the field is negative) in yellow.

use crate::scene::field::Field;
use crate::skill::Skill;
use nalgebra::{DMatrix, Vector2, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
pub const FAMILY: &str = "sans-serif";

pub const MEAN: RGBColor = RGBColor(31, 86, 184);
pub const DEMO: RGBColor = RGBColor(90, 90, 90);
const REPRODUCTION: RGBColor = RGBColor(205, 30, 40);
const OBSTACLE: RGBColor = RGBColor(230, 180, 20);

/// plotters draws text through ab_glyph from the font compiled in, so no fontconfig or system
/// fonts are needed.
pub fn register_font() -> anyhow::Result<()> {
    static DONE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *DONE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if !ok {
        anyhow::bail!("the built-in font could not be loaded");
    }
    Ok(())
}

pub fn axis_name(a: usize, k: usize) -> String {
    if k <= 3 {
        ["x", "y", "z"][a].to_string()
    } else {
        format!("{}", a + 1)
    }
}

/// The finite values' range padded by 5 %.
pub fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * (1.0 + hi.abs()));
    (lo - pad)..(hi + pad)
}

pub type PlotError = anyhow::Error;

pub fn e<E: std::fmt::Display>(err: E) -> PlotError {
    anyhow::anyhow!("{err}")
}

/// What a reproduction figure shows.
pub struct ReproductionFigure<'a> {
    pub skill: &'a Skill,
    /// End-effector positions of the reproduction, k × (N + 1).
    pub path: &'a DMatrix<f64>,
    pub field: Option<&'a Field>,
    pub title: String,
}

/// Draws the reproduction figure to `path` (.png or .svg).
pub fn plot_reproduction(figure: &ReproductionFigure, path: &Path) -> anyhow::Result<()> {
    register_font()?;
    let k = figure.skill.dims();
    let size = (1800, 330 * k as u32 + 60);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw_reproduction(figure, &root)?;
            root.present().map_err(e)?;
        }
        Some("svg") => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw_reproduction(figure, &root)?;
            root.present().map_err(e)?;
        }
        _ => anyhow::bail!(
            "--plot: unknown format {:?}; use a .png or .svg file name",
            path
        ),
    }
    Ok(())
}

/// Index range of the nodes of an axis (origin `o`, cell `c`, `n` nodes) inside [lo, hi].
fn node_range(o: f64, c: f64, n: usize, lo: f64, hi: f64) -> std::ops::Range<usize> {
    let first = ((lo - o) / c).ceil().max(0.0) as usize;
    let last = (((hi - o) / c).floor().max(-1.0) + 1.0) as usize;
    first.min(n)..last.min(n)
}

/// Grid nodes inside obstacles (negative field) within the box `lo`..`hi`, on a lattice thinned
/// so that about `budget` points remain.
fn obstacle_points(field: &Field, lo: &[f64], hi: &[f64], budget: usize) -> Vec<Vec<f64>> {
    match field {
        Field::Spatial(f) => {
            let (o, c, dims) = (f.origin(), f.cell_size(), f.dims());
            let r: Vec<_> = (0..3)
                .map(|a| node_range(o[a], c, dims[a], lo[a], hi[a]))
                .collect();
            let inside = |stride: usize| {
                let mut out = Vec::new();
                for kz in r[2].clone().step_by(stride) {
                    for jy in r[1].clone().step_by(stride) {
                        for ix in r[0].clone().step_by(stride) {
                            if f.value(ix, jy, kz) < 0.0 {
                                let p: Vector3<f64> = f.node(ix, jy, kz);
                                out.push(vec![p.x, p.y, p.z]);
                            }
                        }
                    }
                }
                out
            };
            let all = inside(1);
            let stride = (all.len() as f64 / budget as f64).cbrt().ceil().max(1.0) as usize;
            if stride == 1 {
                all
            } else {
                inside(stride)
            }
        }
        Field::Planar(f) => {
            let (o, c, dims) = (f.origin(), f.cell_size(), f.dims());
            let r: Vec<_> = (0..2)
                .map(|a| node_range(o[a], c, dims[a], lo[a], hi[a]))
                .collect();
            let inside = |stride: usize| {
                let mut out = Vec::new();
                for jy in r[1].clone().step_by(stride) {
                    for ix in r[0].clone().step_by(stride) {
                        if f.value(ix, jy) < 0.0 {
                            let p: Vector2<f64> = f.node(ix, jy);
                            out.push(vec![p.x, p.y]);
                        }
                    }
                }
                out
            };
            let all = inside(1);
            let stride = (all.len() as f64 / budget as f64).sqrt().ceil().max(1.0) as usize;
            if stride == 1 {
                all
            } else {
                inside(stride)
            }
        }
    }
}

fn draw_reproduction<DB: DrawingBackend>(
    figure: &ReproductionFigure,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(e)?;
    let skill = figure.skill;
    let k = skill.dims();
    let (w, _) = root.dim_in_pixel();
    let root = root
        .titled(&figure.title, (FAMILY, 26).into_font())
        .map_err(e)?;
    let (left, right) = root.split_horizontally((w as f64 * 0.5) as u32);
    let cells = left.split_evenly((k, 1));
    let times = skill.times();
    let mean = skill.mean();
    let demos: Vec<&DMatrix<f64>> = skill
        .demonstrations()
        .map(|d| d.demos().iter().collect())
        .unwrap_or_default();
    let repro = figure.path;
    let t_end = times[times.len() - 1];
    for a in 0..k {
        let name = axis_name(a, k);
        let all: Vec<f64> = demos
            .iter()
            .flat_map(|m| m.row(a).iter().copied().collect::<Vec<_>>())
            .chain(mean.row(a).iter().copied())
            .chain(repro.row(a).iter().copied())
            .collect();
        let mut chart = ChartBuilder::on(&cells[a])
            .margin(8)
            .caption(format!("position {name}"), (FAMILY, 18))
            .x_label_area_size(42)
            .y_label_area_size(78)
            .build_cartesian_2d(0.0..t_end, range(all.into_iter()))
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(format!("p_{name} [m]"))
            .axis_desc_style((FAMILY, 16))
            .label_style((FAMILY, 13))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        let series = |m: &DMatrix<f64>| -> Vec<(f64, f64)> {
            times
                .iter()
                .zip(m.row(a).iter())
                .map(|(t, v)| (*t, *v))
                .collect()
        };
        for (j, m) in demos.iter().enumerate() {
            let s = chart
                .draw_series(LineSeries::new(series(m), DEMO.mix(0.6).stroke_width(1)))
                .map_err(e)?;
            if j == 0 {
                s.label("demonstrations").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], DEMO.stroke_width(1))
                });
            }
        }
        chart
            .draw_series(LineSeries::new(series(&mean), MEAN.stroke_width(2)))
            .map_err(e)?
            .label("prior mean")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], MEAN.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(series(repro), REPRODUCTION.stroke_width(3)))
            .map_err(e)?
            .label("reproduction")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], REPRODUCTION.stroke_width(3))
            });
        chart
            .draw_series(std::iter::once(Circle::new(
                (0.0, repro[(a, 0)]),
                5,
                REPRODUCTION.filled(),
            )))
            .map_err(e)?;
        if a == 0 {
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

    // The path: the view box covers the curves; obstacles are drawn where they fall inside it.
    let mut curves: Vec<(&DMatrix<f64>, ShapeStyle)> = demos
        .iter()
        .map(|m| (*m, DEMO.mix(0.6).stroke_width(1)))
        .collect();
    curves.push((&mean, MEAN.stroke_width(2)));
    curves.push((repro, REPRODUCTION.stroke_width(3)));
    let ranges: Vec<std::ops::Range<f64>> = (0..k.min(3))
        .map(|c| {
            let r = range(
                curves
                    .iter()
                    .flat_map(|(m, _)| m.row(c).iter().copied().collect::<Vec<_>>()),
            );
            let pad = 0.1 * (r.end - r.start);
            (r.start - pad)..(r.end + pad)
        })
        .collect();
    let lo: Vec<f64> = ranges.iter().map(|r| r.start).collect();
    let hi: Vec<f64> = ranges.iter().map(|r| r.end).collect();
    let obstacles = figure
        .field
        .map(|f| obstacle_points(f, &lo, &hi, 4000))
        .unwrap_or_default();
    if k >= 3 {
        let mut chart = ChartBuilder::on(&right)
            .margin(20)
            .caption("path [m], z up", (FAMILY, 20))
            // plotters draws its second axis upwards; put z there.
            .build_cartesian_3d(ranges[0].clone(), ranges[2].clone(), ranges[1].clone())
            .map_err(e)?;
        chart.with_projection(|mut p| {
            p.yaw = -0.9;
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
        chart
            .draw_series(
                obstacles
                    .iter()
                    .map(|p| Circle::new((p[0], p[2], p[1]), 2, OBSTACLE.mix(0.35).filled())),
            )
            .map_err(e)?;
        for (m, style) in &curves {
            chart
                .draw_series(LineSeries::new(
                    (0..m.ncols()).map(|i| (m[(0, i)], m[(2, i)], m[(1, i)])),
                    *style,
                ))
                .map_err(e)?;
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                (repro[(0, 0)], repro[(2, 0)], repro[(1, 0)]),
                6,
                REPRODUCTION.filled(),
            )))
            .map_err(e)?;
    } else if k == 2 {
        let mut chart = ChartBuilder::on(&right)
            .margin(20)
            .caption("path (x, y) [m]", (FAMILY, 20))
            .x_label_area_size(42)
            .y_label_area_size(78)
            .build_cartesian_2d(ranges[0].clone(), ranges[1].clone())
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("p_x [m]")
            .y_desc("p_y [m]")
            .axis_desc_style((FAMILY, 16))
            .label_style((FAMILY, 13))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(
                obstacles
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), 2, OBSTACLE.mix(0.6).filled())),
            )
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
                (repro[(0, 0)], repro[(1, 0)]),
                6,
                REPRODUCTION.filled(),
            )))
            .map_err(e)?;
    }
    Ok(())
}
