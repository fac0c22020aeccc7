//! Obstacle-weighted learning (docs/learning.md): eight 2D demonstrations of a reach, each
//! recorded with a disc in the way at another place, learned unweighted and obstacle-weighted,
//! then reproduced by the point robot (a) with no obstacle and (b) around a disc where no
//! demonstration had one. Prints how far each reproduction strays from the demonstrations'
//! unobstructed mean, and writes into OUT_DIR (default: a temporary folder) the demonstrations
//! (CSV) and their scenes (JSON) — ready for `clamp learn --demo-scenes` — the two skills, the
//! reproductions (CSV) and the figures (PNG).
//!
//!     cargo run --release --example obstacle_weighted_learning -- OUT_DIR

use clamp::examples::obstacle_weighted::{self, Outcome};
use clamp::plot::{plot_reproduction, ReproductionFigure};
use std::fmt::Write as _;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let out: PathBuf = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("obstacle_weighted_learning"));
    std::fs::create_dir_all(&out)?;
    let study = obstacle_weighted::run()?;

    // The inputs, as files `clamp learn` reads.
    let (demo_files, scene_files) = study.write_inputs(&out)?;
    let list = |files: &[PathBuf], sep: &str| {
        files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(sep)
    };

    // The skills, the reproductions and the figures.
    let mut paths = String::from(
        "t,mean_x,mean_y,unweighted_free_x,unweighted_free_y,weighted_free_x,weighted_free_y,\
         unweighted_moved_x,unweighted_moved_y,weighted_moved_x,weighted_moved_y\n",
    );
    let (u, w) = (&study.unweighted, &study.weighted);
    for i in 0..study.set.num_states() {
        let mean = study.unobstructed_mean.column(i);
        writeln!(
            paths,
            "{},{},{},{},{},{},{},{},{},{},{}",
            i as f64 * study.set.delta_t(),
            mean[0],
            mean[1],
            u.free_path[(0, i)],
            u.free_path[(1, i)],
            w.free_path[(0, i)],
            w.free_path[(1, i)],
            u.moved_path[(0, i)],
            u.moved_path[(1, i)],
            w.moved_path[(0, i)],
            w.moved_path[(1, i)]
        )?;
    }
    std::fs::write(out.join("reproductions.csv"), paths)?;
    for (name, outcome) in [("unweighted", u), ("weighted", w)] {
        outcome
            .skill
            .save(&out.join(format!("skill_{name}.json")))?;
        plot_reproduction(
            &ReproductionFigure {
                skill: &outcome.skill,
                path: &outcome.moved_path,
                field: Some(&study.moved_field),
                arm: None,
                title: format!("{name} skill around a disc no demonstration had"),
            },
            &out.join(format!("obstacle_weighted-{name}.png")),
        )?;
    }

    println!(
        "{} demonstrations, {} support states; {} of {} samples down-weighted ({} at the floor), \
         {} interval(s) tempered; (b) scored on {} states",
        study.set.num_demos(),
        study.set.num_states(),
        study.weights.down_weighted(),
        study.weights.weights.len(),
        study.weights.floored(),
        study.weights.tempered_intervals().len(),
        w.moved.states
    );
    println!("distance to the demonstrations' unobstructed mean, metres (mean / max):");
    let row = |name: &str, o: &Outcome| {
        println!(
            "  {name:<10}  prior mean {:.4} / {:.4}   (a) no obstacle {:.4} / {:.4}   (b) moved \
             disc, away from it {:.4} / {:.4}, clearance {:+.4}",
            o.prior_mean.mean,
            o.prior_mean.max,
            o.free.mean,
            o.free.max,
            o.moved.mean,
            o.moved.max,
            o.moved_clearance
        );
    };
    row("unweighted", u);
    row("weighted", w);
    println!(
        "learn the weighted skill from the files:\n  clamp learn {} --align none --demo-scenes {} \
         --out {}",
        list(&demo_files, " "),
        list(&scene_files, ","),
        out.join("skill.json").display()
    );
    println!("wrote {}", out.display());
    Ok(())
}
