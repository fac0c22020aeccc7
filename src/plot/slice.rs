//! A slice of a signed distance field as a heat map (`clamp sdf --plot`): red inside obstacles,
//! blue outside, white at the surface, the cells where the sign changes in black, with a colour
//! bar; equal axes.

use super::canvas::{chart, err, render, Axes, Draw};
use super::style::{blend, FAMILY, LABEL_SIZE, SDF_INSIDE, SDF_OUTSIDE};
use super::PlotError;
use crate::scene::field::Field;
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// The axis a slice of a 3D field is taken across.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Across x: the slice shows (y, z).
    X,
    /// Across y: the slice shows (x, z).
    Y,
    /// Across z: the slice shows (x, y).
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

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        })
    }
}

/// The size of a slice figure, pixels.
const SIZE: (u32, u32) = (900, 760);

/// Draws a slice of `field` across `axis` at coordinate `at` (both ignored for 2D fields,
/// which are drawn whole) into `path`, `.png` or `.svg`.
pub fn plot_slice(field: &Field, axis: Axis, at: f64, path: &Path) -> Result<(), PlotError> {
    super::Format::of(path)?;
    render(&slice_of(field, axis, at)?, path, SIZE)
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

fn slice_of(field: &Field, axis: Axis, at: f64) -> Result<Slice, PlotError> {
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
            let (a, (ua, va), labels) = match axis {
                Axis::X => (0, (1, 2), ("y [m]", "z [m]")),
                Axis::Y => (1, (0, 2), ("x [m]", "z [m]")),
                Axis::Z => (2, (0, 1), ("x [m]", "y [m]")),
            };
            let (lo, hi) = (f.origin()[a], f.upper()[a]);
            if !(at >= lo && at <= hi) {
                return Err(PlotError::SliceOutside { axis, at, lo, hi });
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
                title: format!("signed distance [m] at {axis} = {at}"),
            })
        }
    }
}

/// Red (inside) – white (surface) – blue (outside), saturating at `lo` < 0 and `hi` > 0.
fn colour(d: f64, lo: f64, hi: f64) -> RGBColor {
    if d < 0.0 {
        blend(WHITE, SDF_INSIDE, if lo < 0.0 { d / lo } else { 1.0 })
    } else {
        // √ spreads the colours near the surface, where planning happens.
        blend(
            WHITE,
            SDF_OUTSIDE,
            if hi > 0.0 { (d / hi).sqrt() } else { 0.0 },
        )
    }
}

impl Draw for Slice {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let s = self;
        root.fill(&WHITE).map_err(err)?;
        let lo = s.values.iter().copied().fold(0.0f64, f64::min);
        let hi = s.values.iter().copied().fold(0.0f64, f64::max);
        let (main, bar) = root.split_horizontally(780);
        let (u1, v1) = (
            s.u0 + (s.nu - 1) as f64 * s.cell,
            s.v0 + (s.nv - 1) as f64 * s.cell,
        );
        let half = s.cell / 2.0;
        let mut chart = chart(
            &main,
            Axes {
                caption: s.title.clone(),
                x: s.u0 - half..u1 + half,
                y: s.v0 - half..v1 + half,
                x_desc: s.u_label.into(),
                y_desc: s.v_label.into(),
                equal: true,
                grid: false,
            },
        )?;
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

        // The colour bar.
        let steps = 100;
        let (lo_bar, hi_bar) = (lo.min(-1e-9), hi.max(1e-9));
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(48)
            .margin_bottom(57)
            .margin_right(10)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, lo_bar..hi_bar)
            .map_err(err)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .label_style((FAMILY, LABEL_SIZE))
            .draw()
            .map_err(err)?;
        let span = hi_bar - lo_bar;
        cb.draw_series((0..steps).map(|i| {
            let a = lo_bar + span * i as f64 / steps as f64;
            let b = a + span / steps as f64;
            Rectangle::new([(0.0, a), (1.0, b)], colour((a + b) / 2.0, lo, hi).filled())
        }))
        .map_err(err)?;
        Ok(())
    }
}
