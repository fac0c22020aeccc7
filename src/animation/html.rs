//! The stage as one self-contained HTML page: the data as JSON in a `<script
//! type="application/json">`, drawn by our own small renderer (viewer.js, inlined) on a canvas.
//! No server, no network, no external script.

use super::raster::{
    AZIMUTH, BACKGROUND_COLOUR, BASE_COLOUR, ELEVATION, LINK_COLOUR, OBSTACLE_COLOUR,
    OBSTACLE_OPACITY, PATH_AHEAD_COLOUR, PATH_COLOUR,
};
use super::stage::{Role, Solid, Stage};
use nalgebra::Vector3;
use serde_json::{json, Value};

const SCRIPT: &str = include_str!("viewer.js");

/// Micrometres are plenty for drawing, and keep the page small.
fn r(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

fn xyz(v: &Vector3<f64>) -> [f64; 3] {
    [r(v.x), r(v.y), r(v.z)]
}

/// The stage as the JSON the renderer reads.
pub(crate) fn data(stage: &Stage) -> Value {
    let parts: Vec<Value> = stage
        .parts
        .iter()
        .map(|p| {
            let role = match p.role {
                Role::Link => "link",
                Role::Obstacle => "obstacle",
            };
            match &p.solid {
                Solid::Sphere { center, radius } => json!({
                    "link": p.link, "role": role,
                    "sphere": [r(center.x), r(center.y), r(center.z), r(*radius)],
                }),
                Solid::Faces {
                    vertices,
                    faces,
                    closed,
                } => json!({
                    "link": p.link, "role": role, "closed": closed,
                    "v": vertices.iter().flat_map(xyz).collect::<Vec<f64>>(),
                    "f": faces,
                }),
            }
        })
        .collect();
    // Each link pose as its rotation row by row, then its translation.
    let poses: Vec<Vec<f64>> = stage
        .links
        .iter()
        .map(|links| {
            links
                .iter()
                .flat_map(|pose| {
                    let m = pose.rotation.to_rotation_matrix().into_inner();
                    let t = pose.translation.vector;
                    let mut v: Vec<f64> = (0..3)
                        .flat_map(|i| (0..3).map(move |j| m[(i, j)]))
                        .collect();
                    v.extend(t.iter());
                    v.into_iter().map(r)
                })
                .collect()
        })
        .collect();
    let (azimuth, elevation) = if stage.planar {
        (-90.0, 90.0)
    } else {
        (AZIMUTH, ELEVATION)
    };
    json!({
        "title": stage.title,
        "planar": stage.planar,
        "azimuth": azimuth,
        "elevation": elevation,
        "colours": {
            "link": LINK_COLOUR, "obstacle": OBSTACLE_COLOUR, "path": PATH_COLOUR,
            "ahead": PATH_AHEAD_COLOUR, "base": BASE_COLOUR, "background": BACKGROUND_COLOUR,
        },
        "parts": parts,
        "times": stage.times.iter().map(|&t| r(t)).collect::<Vec<f64>>(),
        "poses": poses,
        "path": stage.path.iter().flat_map(xyz).collect::<Vec<f64>>(),
        "base": xyz(&stage.base),
        "skeleton": stage.skeleton,
        "obstacleOpacity": OBSTACLE_OPACITY,
        "bounds": [xyz(&stage.bounds.0), xyz(&stage.bounds.1)],
        "warnings": stage.warnings,
    })
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page.
pub(crate) fn page(stage: &Stage) -> String {
    // `<` only occurs inside JSON strings, where \u003c means the same; so no `</script>` or
    // `<!--` in the data can end the script element early.
    let json = data(stage).to_string().replace('<', "\\u003c");
    let title = escape_html(&stage.title);
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
html, body {{ margin: 0; height: 100%; overflow: hidden; background: #fff;
  font: 14px sans-serif; color: #282828; }}
#bar {{ display: flex; gap: 10px; align-items: center; padding: 6px 10px;
  border-bottom: 1px solid #ddd; white-space: nowrap; }}
#bar h1 {{ font-size: 15px; margin: 0 8px 0 0; overflow: hidden; text-overflow: ellipsis; }}
#slider {{ flex: 1; min-width: 80px; }}
#readout {{ font-variant-numeric: tabular-nums; min-width: 200px; }}
#hint, #status {{ color: #888; font-size: 12px; }}
#hint {{ position: absolute; left: 10px; bottom: 6px; }}
canvas {{ display: block; cursor: grab; }}
</style>
</head>
<body>
<div id="bar">
<h1>{title}</h1>
<button id="play" type="button">play</button>
<input id="slider" type="range" min="0" max="0" step="1" value="0" aria-label="frame">
<span id="readout"></span>
<span id="status">loading</span>
</div>
<span id="hint">drag: orbit · wheel: zoom · space: play · ←/→: step</span>
<canvas id="view" width="800" height="560"></canvas>
<script type="application/json" id="clamp-data">{json}</script>
<script>
{SCRIPT}
</script>
</body>
</html>
"#
    )
}
