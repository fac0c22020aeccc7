//! The one style every figure is drawn in: the font family and sizes, and the palette.

use plotters::style::RGBColor;

/// The font family text is drawn in (DejaVu Sans, compiled in).
pub const FAMILY: &str = "sans-serif";
/// Figure titles, pixels.
pub const TITLE_SIZE: u32 = 26;
/// Panel captions, pixels.
pub const CAPTION_SIZE: u32 = 18;
/// Axis descriptions (such as `time [s]`), pixels.
pub const DESC_SIZE: u32 = 16;
/// Tick labels and legends, pixels.
pub const LABEL_SIZE: u32 = 13;

/// The demonstrations.
pub const DEMO: RGBColor = RGBColor(90, 90, 90);
/// The prior mean.
pub const MEAN: RGBColor = RGBColor(31, 86, 184);
/// The prior's 95 % envelope (drawn translucent).
pub const BAND: RGBColor = RGBColor(120, 160, 230);
/// Trajectories sampled from the prior.
pub const SAMPLE: RGBColor = RGBColor(214, 96, 40);
/// The reproduction.
pub const REPRODUCTION: RGBColor = RGBColor(205, 30, 40);
/// Obstacles: their outline, and (blended with white) their inside.
pub const OBSTACLE: RGBColor = RGBColor(230, 180, 20);
/// The arm at the start; later instants fade towards [`ARM_GOAL`].
pub const ARM_START: RGBColor = RGBColor(175, 185, 200);
/// The arm at the goal.
pub const ARM_GOAL: RGBColor = RGBColor(25, 35, 55);
/// Light grid lines.
pub const GRID: RGBColor = RGBColor(235, 235, 235);
/// Legend borders.
pub const LEGEND_BORDER: RGBColor = RGBColor(200, 200, 200);
/// A field slice's inside (most negative distance).
pub const SDF_INSIDE: RGBColor = RGBColor(178, 24, 43);
/// A field slice's far outside (largest distance).
pub const SDF_OUTSIDE: RGBColor = RGBColor(33, 102, 172);

/// The colour `t` of the way from `a` to `b` (`t` clamped into [0, 1]).
pub fn blend(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let mix = |x: u8, y: u8| (x as f64 + t * (y as f64 - x as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}
