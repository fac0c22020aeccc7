//! The obstacle-field flags `plan` and `reproduce` share: a GPMP2 dataset by name, a scene file,
//! or a saved field.

use crate::robot::RobotModel;
use crate::scene::datasets::Dataset;
use crate::scene::field::Field;
use crate::scene::io::load_field;
use crate::scene::scene::{Scene, SceneSettings};
use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget};
use std::path::PathBuf;
use std::sync::Arc;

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
        default_value_t = SceneSettings::default().margin,
        conflicts_with_all = ["sdf", "dataset"]
    )]
    pub grid_margin: f64,
    /// A scene without "grid": the automatic grid also covers the robot's reach (a box around
    /// the first joint as far as any body sphere can get), so that no body sphere leaves it
    #[arg(long, conflicts_with_all = ["sdf", "dataset"])]
    pub grid_covers_reach: bool,
}

impl FieldArgs {
    /// The field, if any flag names one, its automatic grid covering `robot`'s reach with
    /// `--grid-covers-reach`. Generation shows progress on a terminal only.
    pub fn field(&self, robot: Option<&RobotModel>) -> anyhow::Result<Option<Arc<Field>>> {
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
        let field = if let Some(name) = &self.dataset {
            let dataset = Dataset::from_name(name)?;
            bar.set_message(dataset.name());
            dataset
                .field(&bar)
                .with_context(|| format!("building dataset {name}"))?
        } else if let Some(path) = &self.scene {
            bar.set_message(path.display().to_string());
            let mut settings = SceneSettings {
                margin: self.grid_margin,
                ..SceneSettings::default()
            };
            if self.grid_covers_reach {
                let robot = robot.ok_or_else(|| {
                    anyhow::anyhow!(
                        "--grid-covers-reach needs --robot: its reach is what is covered"
                    )
                })?;
                let (origin, reach) = robot.body_reach_bound().ok_or_else(|| {
                    anyhow::anyhow!(
                        "--grid-covers-reach: robot {} has a prismatic joint, so its reach is not \
                         bounded; give the scene a \"grid\" instead",
                        robot.name()
                    )
                })?;
                let k = robot.workspace_dim();
                settings.include = Some((
                    (0..k).map(|i| origin[i] - reach).collect(),
                    (0..k).map(|i| origin[i] + reach).collect(),
                ));
            }
            Scene::load(path)?
                .field(&settings, &bar)
                .with_context(|| format!("building the field of {}", path.display()))?
        } else if let Some(path) = &self.sdf {
            load_field(path)?
        } else {
            return Ok(None);
        };
        bar.finish_and_clear();
        Ok(Some(Arc::new(field)))
    }
}
