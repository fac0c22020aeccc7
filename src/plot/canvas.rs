//! The canvas every figure is drawn on: the format from the file name, the font registered
//! once, the backends, and the chart and legend builders in the one style.

use super::style::{DESC_SIZE, FAMILY, GRID, LABEL_SIZE, LEGEND_BORDER};
use super::PlotError;
use nalgebra::DMatrix;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;
use std::path::Path;

static FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/fonts/DejaVuSans.ttf"
));

/// The smallest figure side accepted, pixels.
pub const MIN_SIZE: u32 = 100;

/// The file formats a figure is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A PNG bitmap.
    Png,
    /// An SVG drawing.
    Svg,
}

impl Format {
    /// The extensions accepted, as an error message names them.
    pub const ACCEPTED: &'static str = ".png or .svg";

    /// The format `path`'s extension names (case does not matter), or
    /// [`PlotError::UnknownFormat`].
    pub fn of(path: &Path) -> Result<Format, PlotError> {
        let ext = path.extension().and_then(|e| e.to_str());
        match ext.map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(PlotError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// The default size of the prior and reproduction figures for a skill of `dims` axes: 1800
/// pixels wide, 330 pixels per axis (and 60 for the title) high.
pub fn figure_size(dims: usize) -> (u32, u32) {
    (1800, 330 * dims.max(1) as u32 + 60)
}

/// plotters draws text through ab_glyph from the font registered here; registered once per
/// process.
pub(crate) fn register_font() -> Result<(), PlotError> {
    static DONE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *DONE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    ok.then_some(()).ok_or(PlotError::Font)
}

/// What a figure draws onto a root area of either backend. Errors are the backend's message.
pub(crate) trait Draw {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static;
}

/// Draws `figure` at `size` pixels into `path`, in the format its extension names.
pub(crate) fn render(figure: &impl Draw, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    if size.0 < MIN_SIZE || size.1 < MIN_SIZE {
        return Err(PlotError::TooSmall {
            path: path.to_path_buf(),
            width: size.0,
            height: size.1,
            min: MIN_SIZE,
        });
    }
    register_font()?;
    let drawn = match format {
        Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            figure
                .draw(&root)
                .and_then(|()| root.present().map_err(err))
        }
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            figure
                .draw(&root)
                .and_then(|()| root.present().map_err(err))
        }
    };
    drawn.map_err(|message| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    })
}

/// The page of the prior and reproduction figures: white, `title` on top, then on the left
/// `left_share` of the width in a grid of `cells` (rows, columns) and the rest on the right.
pub(crate) type Page<DB> = (Vec<DrawingArea<DB, Shift>>, DrawingArea<DB, Shift>);

/// Lays out a [`Page`] on `root`.
pub(crate) fn page<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    left_share: f64,
    cells: (usize, usize),
) -> Result<Page<DB>, String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let (w, _) = root.dim_in_pixel();
    let root = root
        .titled(title, (FAMILY, super::style::TITLE_SIZE).into_font())
        .map_err(err)?;
    let (left, right) = root.split_horizontally((w as f64 * left_share) as u32);
    Ok((left.split_evenly(cells), right))
}

/// A backend's error as the message [`PlotError::Draw`] carries.
pub(crate) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// "x", "y", "z" for up to three axes, else "1", "2", ….
pub(crate) fn axis_name(a: usize, k: usize) -> String {
    if k <= 3 {
        ["x", "y", "z"][a].to_string()
    } else {
        format!("{}", a + 1)
    }
}

/// The finite values' range padded by 5 % on each side (0..1 if there are none).
pub(crate) fn range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * (1.0 + hi.abs()));
    (lo - pad)..(hi + pad)
}

/// The ranges `x` and `y` widened about their centres so that both axes show the same length
/// per pixel on a plotting area of `pixels` (width, height): the axis with less length per
/// pixel is widened, the other is kept.
pub fn equal_axes(x: Range<f64>, y: Range<f64>, pixels: (u32, u32)) -> (Range<f64>, Range<f64>) {
    let (w, h) = (pixels.0.max(1) as f64, pixels.1.max(1) as f64);
    let per_pixel = ((x.end - x.start) / w).max((y.end - y.start) / h);
    let around = |r: &Range<f64>, px: f64| {
        let (mid, half) = ((r.start + r.end) / 2.0, per_pixel * px / 2.0);
        (mid - half)..(mid + half)
    };
    (around(&x, w), around(&y, h))
}

/// A 2D chart of plain numbers on both axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// How a chart's axes are laid out.
pub(crate) struct Axes {
    pub caption: String,
    pub x: Range<f64>,
    pub y: Range<f64>,
    pub x_desc: String,
    pub y_desc: String,
    /// Widen the ranges so that both axes have the same length per pixel ([`equal_axes`]).
    pub equal: bool,
    /// Light grid lines (off for heat maps, which cover them).
    pub grid: bool,
}

/// A captioned chart on `area` with its axes, descriptions and grid drawn; with `equal`, its
/// ranges are widened for equal axes (read them back with [`ranges`]).
pub(crate) fn chart<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axes: Axes,
) -> Result<Chart<'a, DB>, String>
where
    DB::ErrorType: 'static,
{
    let area = area
        .margin(8, 8, 8, 8)
        .titled(&axes.caption, (FAMILY, super::style::CAPTION_SIZE))
        .map_err(err)?;
    let build = |x: Range<f64>, y: Range<f64>| {
        ChartBuilder::on(&area)
            .x_label_area_size(42)
            .y_label_area_size(78)
            .build_cartesian_2d(x, y)
            .map_err(err)
    };
    let (x, y) = if axes.equal {
        // Building draws nothing without a caption: measure the plotting area first.
        let pixels = build(0.0..1.0, 0.0..1.0)?.plotting_area().dim_in_pixel();
        equal_axes(axes.x, axes.y, pixels)
    } else {
        (axes.x, axes.y)
    };
    let mut chart = build(x, y)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .axis_desc_style((FAMILY, DESC_SIZE))
        .label_style((FAMILY, LABEL_SIZE))
        .light_line_style(GRID)
        .max_light_lines(4);
    if !axes.grid {
        mesh.disable_mesh();
    }
    mesh.draw().map_err(err)?;
    Ok(chart)
}

/// The x and y ranges `chart` shows.
pub(crate) fn ranges<DB: DrawingBackend>(chart: &Chart<DB>) -> (Range<f64>, Range<f64>) {
    let spec = chart.as_coord_spec();
    (spec.x_spec().range(), spec.y_spec().range())
}

/// The legend of the labelled series, in the chart's upper right corner.
pub(crate) fn legend<'a, DB>(chart: &mut Chart<'a, DB>) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FAMILY, LABEL_SIZE))
        .background_style(WHITE.mix(0.85))
        .border_style(LEGEND_BORDER)
        .draw()
        .map_err(err)
}

/// A legend key: a short line in `style`.
pub(crate) fn line_key(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style)
}

/// A legend key: a small filled square in `style`.
pub(crate) fn box_key(style: ShapeStyle) -> impl Fn((i32, i32)) -> Rectangle<(i32, i32)> {
    move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], style)
}

/// A curve through the columns of a matrix of states (rows: coordinates), with its legend
/// entry if it has one.
pub(crate) struct Curve<'a> {
    pub states: &'a DMatrix<f64>,
    pub style: ShapeStyle,
    pub label: Option<&'static str>,
}

/// A curve per matrix of `states` in `style`, the first labelled `label` for the group.
pub(crate) fn group<'a>(
    states: impl IntoIterator<Item = &'a DMatrix<f64>>,
    style: ShapeStyle,
    label: &'static str,
) -> impl Iterator<Item = Curve<'a>> {
    states.into_iter().enumerate().map(move |(j, m)| Curve {
        states: m,
        style,
        label: (j == 0).then_some(label),
    })
}

/// Every value of row `row` of `curves`.
pub(crate) fn row_values<'a>(curves: &'a [Curve], row: usize) -> impl Iterator<Item = f64> + 'a {
    curves
        .iter()
        .flat_map(move |c| c.states.row(row).iter().copied().collect::<Vec<_>>())
}

/// Draws row `row` of each curve against `times`, in order, with the labelled ones in the
/// legend.
pub(crate) fn draw_timelines<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    times: &[f64],
    curves: &[Curve],
    row: usize,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    for c in curves {
        let series = chart
            .draw_series(LineSeries::new(
                timeline(times, c.states.row(row).iter()),
                c.style,
            ))
            .map_err(err)?;
        if let Some(label) = c.label {
            series.label(label).legend(line_key(c.style));
        }
    }
    Ok(())
}

/// A row of states against time: (t_i, row_i).
pub(crate) fn timeline<'a>(
    times: &'a [f64],
    row: impl IntoIterator<Item = &'a f64> + 'a,
) -> impl Iterator<Item = (f64, f64)> + 'a {
    times.iter().zip(row).map(|(t, v)| (*t, *v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_axes_give_both_axes_the_same_length_per_pixel() {
        // 2 m over 400 px is 5 mm/px; 1 m over 100 px is 10 mm/px: x widens to 4 m.
        let (x, y) = equal_axes(-1.0..1.0, 0.0..1.0, (400, 100));
        assert!(
            (x.start + 2.0).abs() < 1e-12 && (x.end - 2.0).abs() < 1e-12,
            "{x:?}"
        );
        assert_eq!(y, 0.0..1.0);
        let per = |r: &Range<f64>, px: f64| (r.end - r.start) / px;
        assert!((per(&x, 400.0) - per(&y, 100.0)).abs() < 1e-12);
        // The other way round: y widens about its centre.
        let (x, y) = equal_axes(0.0..4.0, 1.0..2.0, (200, 200));
        assert_eq!(x, 0.0..4.0);
        assert!(
            (y.start + 0.5).abs() < 1e-12 && (y.end - 3.5).abs() < 1e-12,
            "{y:?}"
        );
    }

    #[test]
    fn the_format_comes_from_the_extension_alone() {
        assert_eq!(Format::of(Path::new("a/b.png")).unwrap(), Format::Png);
        assert_eq!(Format::of(Path::new("B.SVG")).unwrap(), Format::Svg);
        for bad in ["figure.gif", "figure", "png"] {
            let e = Format::of(Path::new(bad)).unwrap_err();
            assert!(matches!(e, PlotError::UnknownFormat { .. }), "{bad}");
            let text = e.to_string();
            assert!(
                text.contains(bad) && text.contains(Format::ACCEPTED),
                "{text}"
            );
        }
    }
}
