//! `clamp sdf`: build a signed distance field from a GPMP2 dataset or a scene file, save it,
//! plot a slice, and probe values and gradients.

use super::args;
use crate::plot::{plot_slice, Axis};
use crate::scene::field::{Field, Probe};
use crate::scene::io::{load_field, save_field};
use crate::scene::{Dataset, Scene, SceneSettings};
use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

/// Build, save, plot or probe a signed distance field.
///
///   clamp sdf --dataset WAMDeskDataset --out desk.sdf --plot slice.png --axis z --at 0.1
///   clamp sdf --scene scene.json --out scene.sdf
///   clamp sdf --probe "0,0,0" desk.sdf
///
/// Datasets are GPMP2's (OneObstacleDataset, TwoObstaclesDataset, MultiObstacleDataset,
/// MobileMap1, SmallDemo, WAMDeskDataset) and CLAMP's ClampBoxClosing. The output format
/// follows the extension: .npy (plus a .npy.json sidecar), .vol (GPMP2's .vol.head/.vol.data),
/// anything else clamp's binary format (docs/field-format.md).
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct SdfArgs {
    /// A GPMP2 dataset by name
    #[arg(long, value_name = "NAME", conflicts_with_all = ["scene", "field"])]
    dataset: Option<String>,
    /// A JSON scene file (docs/scenes.md)
    #[arg(long, value_name = "FILE", conflicts_with = "field")]
    scene: Option<PathBuf>,
    /// An existing field file to probe or plot (clamp binary, .npy, or .vol)
    #[arg(value_name = "FIELD")]
    field: Option<PathBuf>,
    /// Where to save the field
    #[arg(long, value_name = "FIELD")]
    out: Option<PathBuf>,
    /// Draw a slice to this PNG or SVG file
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Axis the slice is taken across (3D fields)
    #[arg(long, default_value = "z", value_parser = ["x", "y", "z"])]
    axis: String,
    /// Coordinate of the slice along --axis, metres [default: the middle of the grid]
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    at: Option<f64>,
    /// Print the value and gradient at a point, "x,y,z" (or "x,y"); repeatable
    #[arg(long, value_name = "POINT", allow_hyphen_values = true)]
    probe: Vec<String>,
    /// Cell size of a scene's automatic grid, metres
    #[arg(long, default_value_t = SceneSettings::default().cell_size, value_name = "M")]
    cell_size: f64,
    /// Margin of a scene's automatic grid around what it covers, metres
    #[arg(long, default_value_t = SceneSettings::default().margin, value_name = "M")]
    margin: f64,
    /// Bounds a scene's automatic grid must also cover (e.g. the robot's reach),
    /// "xmin,ymin,zmin,xmax,ymax,zmax" (or 4 values in 2D)
    #[arg(long, value_name = "BOUNDS", allow_hyphen_values = true)]
    include: Option<String>,
    /// Print JSON instead of text
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct Summary {
    source: String,
    dim: usize,
    dims: Vec<usize>,
    origin: Vec<f64>,
    cell_size: f64,
    min: f64,
    max: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    occupied_cells: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    seconds: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    saved: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plot: Option<String>,
    probes: Vec<Probe>,
}

fn progress_bar(what: &str) -> ProgressBar {
    // Drawn on a terminal only; piped or redirected stderr stays quiet.
    let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:40}] {percent}% ({elapsed})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

pub fn run(a: SdfArgs) -> anyhow::Result<()> {
    if a.out.is_none() && a.plot.is_none() && a.probe.is_empty() {
        anyhow::bail!("nothing to do: give --out, --plot or --probe");
    }
    let started = Instant::now();
    let mut occupied_cells = None;
    let (field, source, generated) = if let Some(name) = &a.dataset {
        let dataset = Dataset::from_name(name)?;
        let bar = progress_bar(dataset.name());
        let map = dataset.map();
        occupied_cells = Some(map.map.occupied_count());
        let field = map
            .field(&bar)
            .with_context(|| format!("building dataset {name}"))?;
        bar.finish_and_clear();
        (field, format!("dataset {}", dataset.name()), true)
    } else if let Some(path) = &a.scene {
        let scene = Scene::load(path)?;
        let include = match &a.include {
            None => None,
            Some(text) => {
                let v = args::vector("--include", text)?;
                if v.len() != 2 * scene.dim {
                    anyhow::bail!(
                        "--include: expected {} values (min then max) for a {}D scene, got {}",
                        2 * scene.dim,
                        scene.dim,
                        v.len()
                    );
                }
                Some((
                    v.as_slice()[..scene.dim].to_vec(),
                    v.as_slice()[scene.dim..].to_vec(),
                ))
            }
        };
        let settings = SceneSettings {
            cell_size: a.cell_size,
            margin: a.margin,
            include,
            ..SceneSettings::default()
        };
        let bar = progress_bar(&path.display().to_string());
        let field = scene
            .field(&settings, &bar)
            .with_context(|| format!("building the field of {}", path.display()))?;
        bar.finish_and_clear();
        (field, format!("scene {}", path.display()), true)
    } else if let Some(path) = &a.field {
        (
            load_field(path)?,
            format!("field {}", path.display()),
            false,
        )
    } else {
        anyhow::bail!("give --dataset NAME, --scene FILE or a FIELD file");
    };
    let seconds = generated.then(|| started.elapsed().as_secs_f64());

    if let Some(out) = &a.out {
        save_field(&field, out)
            .with_context(|| format!("saving the field to {}", out.display()))?;
    }
    if let Some(plot) = &a.plot {
        let axis: Axis = a
            .axis
            .parse()
            .map_err(|e: String| anyhow::anyhow!("--axis: {e}"))?;
        let at = match a.at {
            Some(v) => v,
            None => middle(&field, axis),
        };
        plot_slice(&field, axis, at, plot)?;
    }
    let mut probes = Vec::new();
    for text in &a.probe {
        let p = args::vector("--probe", text)?;
        probes.push(
            field
                .probe(p.as_slice())
                .with_context(|| format!("--probe {text:?}"))?,
        );
    }

    let data = field.data();
    let summary = Summary {
        source,
        dim: field.dim(),
        dims: field.dims(),
        origin: field.origin(),
        cell_size: field.cell_size(),
        min: data.iter().copied().fold(f64::INFINITY, f64::min),
        max: data.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        occupied_cells,
        seconds,
        saved: a.out.as_ref().map(|p| p.display().to_string()),
        plot: a.plot.as_ref().map(|p| p.display().to_string()),
        probes,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_text(&summary);
    }
    Ok(())
}

fn middle(field: &Field, axis: Axis) -> f64 {
    let a = match axis {
        Axis::X => 0,
        Axis::Y => 1,
        Axis::Z => 2,
    };
    let dims = field.dims();
    if a >= dims.len() {
        return 0.0;
    }
    // A node coordinate, so the slice shows node values.
    field.origin()[a] + ((dims[a] - 1) / 2) as f64 * field.cell_size()
}

fn join(v: &[f64], precision: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.precision$}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn print_text(s: &Summary) {
    let dims: Vec<String> = s.dims.iter().map(|n| n.to_string()).collect();
    println!(
        "{}: {}D field, {} nodes, cell {} m, origin ({})",
        s.source,
        s.dim,
        dims.join(" x "),
        s.cell_size,
        join(&s.origin, 4)
    );
    println!("  values from {:.6} to {:.6} m", s.min, s.max);
    if let Some(n) = s.occupied_cells {
        println!("  occupied cells: {n}");
    }
    if let Some(t) = s.seconds {
        println!("  built in {t:.2} s");
    }
    if let Some(p) = &s.saved {
        println!("  saved to {p}");
    }
    if let Some(p) = &s.plot {
        println!("  slice drawn to {p}");
    }
    for p in &s.probes {
        println!(
            "sdf({}) = {:.9}  gradient ({}){}",
            join(&p.point, 4),
            p.distance,
            join(&p.gradient, 6),
            if p.in_range {
                ""
            } else {
                "  [outside the grid: value of the nearest grid point]"
            }
        );
    }
}
