//! A slice of a field as a PNG or SVG heat map (the CLI's `--plot`): red inside obstacles, blue
//! outside, white at the surface, the zero level set drawn in black, with a colour bar.
//!
//! Text is drawn with ab_glyph from the DejaVu Sans font shipped in `assets/fonts`, so plotting
//! needs no fontconfig or system font.

use super::field::Field;
use super::SceneError;
use nalgebra::Vector3;
use plotters::prelude::*;
use std::path::Path;

static FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/fonts/DejaVuSans.ttf"
));

/// Makes "sans-serif" available to plotters' ab_glyph text backend.
fn register_font() -> Result<(), SceneError> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| SceneError::Plot("the bundled font could not be loaded".into()))
}

/// The axis a 3D slice is taken across.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl std::str::FromStr for Axis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "x" => Ok(Axis::X),
            "y" => Ok(Axis::Y),
            "z" => Ok(Axis::Z),
            _ => Err(format!("axis must be x, y or z, got {s:?}")),
        }
    }
}

/// A 2D array of values to draw: `values[u + nu·v]` at (u0 + u·cell, v0 + v·cell).
struct Slice {
    nu: usize,
    nv: usize,
    u0: f64,
    v0: f64,
    cell: f64,
    values: Vec<f64>,
    u_label: &'static str,
    v_label: &'static str,
    title: String,
}

fn slice_of(field: &Field, axis: Axis, at: f64) -> Result<Slice, SceneError> {
    match field {
        Field::Planar(f) => {
            let [nx, ny] = f.dims();
            Ok(Slice {
                nu: nx,
                nv: ny,
                u0: f.origin().x,
                v0: f.origin().y,
                cell: f.cell_size(),
                values: f.data().to_vec(),
                u_label: "x [m]",
                v_label: "y [m]",
                title: "signed distance [m]".into(),
            })
        }
        Field::Spatial(f) => {
            let (a, (ua, va), name, labels) = match axis {
                Axis::X => (0, (1, 2), "x", ("y [m]", "z [m]")),
                Axis::Y => (1, (0, 2), "y", ("x [m]", "z [m]")),
                Axis::Z => (2, (0, 1), "z", ("x [m]", "y [m]")),
            };
            let (lo, hi) = (f.origin()[a], f.upper()[a]);
            if !(at >= lo && at <= hi) {
                return Err(SceneError::Plot(format!(
                    "slice {name} = {at} is outside the field's range [{lo}, {hi}]"
                )));
            }
            let dims = f.dims();
            let (nu, nv) = (dims[ua], dims[va]);
            let mut values = Vec::with_capacity(nu * nv);
            for v in 0..nv {
                for u in 0..nu {
                    let mut p = Vector3::zeros();
                    p[a] = at;
                    p[ua] = f.origin()[ua] + u as f64 * f.cell_size();
                    p[va] = f.origin()[va] + v as f64 * f.cell_size();
                    values.push(
                        f.signed_distance(&p)
                            .unwrap_or_else(|_| f.query(&p).distance),
                    );
                }
            }
            Ok(Slice {
                nu,
                nv,
                u0: f.origin()[ua],
                v0: f.origin()[va],
                cell: f.cell_size(),
                values,
                u_label: labels.0,
                v_label: labels.1,
                title: format!("signed distance [m] at {name} = {at}"),
            })
        }
    }
}

/// Red (inside) – white (surface) – blue (outside), saturating at `lo` < 0 and `hi` > 0.
fn colour(d: f64, lo: f64, hi: f64) -> RGBColor {
    let mix = |t: f64, c: (f64, f64, f64)| {
        let t = t.clamp(0.0, 1.0);
        RGBColor(
            (255.0 + t * (c.0 - 255.0)) as u8,
            (255.0 + t * (c.1 - 255.0)) as u8,
            (255.0 + t * (c.2 - 255.0)) as u8,
        )
    };
    if d < 0.0 {
        mix(if lo < 0.0 { d / lo } else { 1.0 }, (178.0, 24.0, 43.0))
    } else {
        // √ spreads the colours near the surface, where planning happens.
        mix(
            if hi > 0.0 { (d / hi).sqrt() } else { 0.0 },
            (33.0, 102.0, 172.0),
        )
    }
}

/// Draws a slice of `field` across `axis` at coordinate `at` (ignored for 2D fields) to `path`:
/// SVG when it ends in `.svg`, PNG otherwise.
pub fn plot_slice(field: &Field, axis: Axis, at: f64, path: &Path) -> Result<(), SceneError> {
    register_font()?;
    let slice = slice_of(field, axis, at)?;
    let svg = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    let size = (900, 760);
    let result = if svg {
        draw(&slice, SVGBackend::new(path, size).into_drawing_area())
    } else {
        draw(&slice, BitMapBackend::new(path, size).into_drawing_area())
    };
    result.map_err(|e| SceneError::Plot(format!("{}: {e}", path.display())))
}

fn draw<DB: DrawingBackend>(
    s: &Slice,
    root: DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let lo = s.values.iter().copied().fold(0.0f64, f64::min);
    let hi = s.values.iter().copied().fold(0.0f64, f64::max);
    let (main, bar) = root.split_horizontally(780);
    let (u1, v1) = (
        s.u0 + (s.nu - 1) as f64 * s.cell,
        s.v0 + (s.nv - 1) as f64 * s.cell,
    );
    let half = s.cell / 2.0;
    let mut chart = ChartBuilder::on(&main)
        .caption(&s.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(s.u0 - half..u1 + half, s.v0 - half..v1 + half)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(s.u_label)
        .y_desc(s.v_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(err)?;
    let at = |u: usize, v: usize| s.values[u + s.nu * v];
    let surface = |u: usize, v: usize| {
        let d = at(u, v);
        (u + 1 < s.nu && (at(u + 1, v) < 0.0) != (d < 0.0))
            || (v + 1 < s.nv && (at(u, v + 1) < 0.0) != (d < 0.0))
    };
    chart
        .draw_series(
            (0..s.nv)
                .flat_map(|v| (0..s.nu).map(move |u| (u, v)))
                .map(|(u, v)| {
                    let (x, y) = (s.u0 + u as f64 * s.cell, s.v0 + v as f64 * s.cell);
                    let c = if surface(u, v) {
                        BLACK
                    } else {
                        colour(at(u, v), lo, hi)
                    };
                    Rectangle::new([(x - half, y - half), (x + half, y + half)], c.filled())
                }),
        )
        .map_err(err)?;

    // Colour bar.
    let steps = 100;
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(48)
        .margin_bottom(57)
        .margin_right(10)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo.min(-1e-9)..hi.max(1e-9))
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let span = hi.max(1e-9) - lo.min(-1e-9);
    cb.draw_series((0..steps).map(|i| {
        let a = lo.min(-1e-9) + span * i as f64 / steps as f64;
        let b = a + span / steps as f64;
        Rectangle::new([(0.0, a), (1.0, b)], colour((a + b) / 2.0, lo, hi).filled())
    }))
    .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}
