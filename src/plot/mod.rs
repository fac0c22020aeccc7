//! The figures, drawn as PNG or SVG on one canvas in one style: the learned prior (the paper's
//! Figure 4, `clamp prior --plot`), a reproduction (Figure 5, `clamp reproduce --plot` and
//! `clamp demo`), a plan seen from above with a mobile base's footprint and heading
//! (`clamp plan --plot`) and a slice of a signed distance field (`clamp sdf --plot`).
//!
//! The file name's extension picks the format, `.png` or `.svg` (any case), and nothing else is
//! accepted ([`PlotError::UnknownFormat`]). Text is drawn from the DejaVu Sans font compiled in
//! from `assets/fonts`, so plotting needs no fontconfig or system font. Paths in the workspace
//! are drawn with equal axes (the same metres per pixel across and up a panel); 3D paths as a
//! top view (x, y) and a side view (x, z). Obstacles are drawn as their shapes: the field's
//! negative region filled and its zero level set outlined (marching squares); in 3D the
//! silhouette of the region within the panel's depth range. Figures are deterministic: the same input draws the same
//! bytes.

mod canvas;
mod obstacles;
mod paths;
mod plan;
mod prior;
mod reproduction;
mod slice;
pub mod style;

pub use canvas::{equal_axes, figure_size, Format, MIN_SIZE};
// The animation module draws its frame captions with the same font.
pub(crate) use canvas::register_font;
pub use paths::{arm_instants, arm_points};
pub use plan::{plot_plan, PlanFigure};
pub use prior::plot_prior;
pub use reproduction::{plot_reproduction, ArmMotion, ReproductionFigure, ARM_INSTANTS};
pub use slice::{plot_slice, Axis};

use std::path::PathBuf;

/// What can go wrong drawing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The file name's extension is not one of [`Format::ACCEPTED`].
    #[error(
        "{}: unknown figure format; the file name must end in {}",
        .path.display(),
        Format::ACCEPTED
    )]
    UnknownFormat {
        /// The file the figure was to be written to.
        path: PathBuf,
    },
    /// The figure is smaller than [`MIN_SIZE`] pixels on a side.
    #[error(
        "{}: a figure of {width} × {height} pixels is too small (at least {min} on each side)",
        .path.display()
    )]
    TooSmall {
        /// The file the figure was to be written to.
        path: PathBuf,
        /// Requested width, pixels.
        width: u32,
        /// Requested height, pixels.
        height: u32,
        /// The smallest side accepted, pixels.
        min: u32,
    },
    /// The compiled-in font could not be registered with the text renderer.
    #[error("the built-in font (assets/fonts/DejaVuSans.ttf) could not be loaded")]
    Font,
    /// Drawing or writing the file failed.
    #[error("{}: {message}", .path.display())]
    Draw {
        /// The file the figure was to be written to.
        path: PathBuf,
        /// What the drawing backend reported.
        message: String,
    },
    /// A slice of a 3D field was asked for outside the field's grid.
    #[error("slice {axis} = {at} is outside the field's range [{lo}, {hi}]")]
    SliceOutside {
        /// The axis the slice is taken across.
        axis: Axis,
        /// The requested coordinate along `axis`, metres.
        at: f64,
        /// The grid's first node along `axis`.
        lo: f64,
        /// The grid's last node along `axis`.
        hi: f64,
    },
    /// The figure's inputs do not fit together (a path of the wrong dimension, an empty
    /// trajectory).
    #[error("figure input: {0}")]
    Input(String),
    /// The arm's forward kinematics refused a configuration of the trajectory.
    #[error("drawing the arm: {0}")]
    Robot(#[from] crate::robot::RobotError),
}
