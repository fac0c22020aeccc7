//! `clamp prior`: inspect a skill file; `--plot` draws the paper's Figure 4
//! ([`crate::plot::plot_prior`]).

use crate::plot::{figure_size, plot_prior};
use crate::skill::{Skill, StandardNormal};
use clap::Args;
use nalgebra::DMatrix;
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

pub fn run(a: PriorArgs) -> anyhow::Result<()> {
    let skill = Skill::load(&a.skill)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&skill.summary())?);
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
        let height = a.height.unwrap_or(figure_size(skill.dims()).1);
        // The error names the file.
        plot_prior(&skill, &samples, path, (a.width, height))?;
        if !a.json {
            println!("wrote {}", path.display());
        }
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
