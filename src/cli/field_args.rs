//! The obstacle-field flags `plan` and `reproduce` share: a GPMP2 dataset by name, a scene file,
//! or a saved field.

use crate::environment::{Environment, GridSettings, ObstacleSource};
use crate::robot::RobotModel;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct FieldArgs {
    /// Obstacles: a GPMP2 dataset by name (e.g. WAMDeskDataset, OneObstacleDataset)
    #[arg(long, value_name = "NAME", conflicts_with_all = ["scene", "sdf"])]
    pub dataset: Option<String>,
    /// Obstacles: a JSON scene file of boxes, spheres, cylinders, meshes and clamp_boxes
    /// (docs/scenes.md)
    #[arg(long, value_name = "FILE", conflicts_with = "sdf")]
    pub scene: Option<PathBuf>,
    /// Obstacles: a field saved by `clamp sdf --out` (binary or NPY)
    #[arg(long, value_name = "FIELD")]
    pub sdf: Option<PathBuf>,
    /// A scene without "grid": the automatic grid's margin around what it covers, metres
    /// (docs/scenes.md)
    #[arg(
        long,
        value_name = "M",
        default_value_t = GridSettings::default().margin,
        conflicts_with_all = ["sdf", "dataset"]
    )]
    pub grid_margin: f64,
    /// A scene without "grid": the automatic grid also covers the robot's reach (a box around
    /// the first joint as far as any body sphere can get), so that no body sphere leaves it
    #[arg(long, conflicts_with_all = ["sdf", "dataset"])]
    pub grid_covers_reach: bool,
}

impl FieldArgs {
    /// The obstacle source the flags name, if any.
    pub fn source(&self) -> Option<ObstacleSource> {
        if let Some(name) = &self.dataset {
            Some(ObstacleSource::Dataset(name.clone()))
        } else if let Some(path) = &self.scene {
            Some(ObstacleSource::Scene(path.clone()))
        } else {
            self.sdf.clone().map(ObstacleSource::Sdf)
        }
    }

    /// How a scene without a grid is sampled.
    pub fn grid(&self) -> GridSettings {
        GridSettings {
            margin: self.grid_margin,
            covers_reach: self.grid_covers_reach,
        }
    }

    /// The environment, if any flag names one, its automatic grid covering `robot`'s reach with
    /// `--grid-covers-reach`. Generation shows progress on a terminal only.
    pub fn environment(&self, robot: Option<&RobotModel>) -> anyhow::Result<Option<Environment>> {
        let Some(source) = self.source() else {
            return Ok(None);
        };
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
        let environment = Environment::load(&source, &self.grid(), robot, &bar)?;
        bar.finish_and_clear();
        Ok(Some(environment))
    }
}
