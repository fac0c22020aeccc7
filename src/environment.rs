//! Where a problem's obstacles come from: a GPMP2 dataset by name, a scene file, or a field
//! saved by `clamp sdf --out`, loaded into an [`Environment`] — the signed distance field the
//! obstacle factors query and, where the source has one, the exact scene the pre-execution check
//! tests collisions against.

use crate::error::{Error, Result, ResultExt};
use crate::progress::Progress;
use crate::robot::RobotModel;
use crate::scene::datasets::Dataset;
use crate::scene::field::Field;
use crate::scene::io::load_field;
use crate::scene::scene::{Scene, SceneSettings};
use std::path::PathBuf;
use std::sync::Arc;

/// Where obstacles come from.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ObstacleSource {
    /// A JSON scene file of boxes, spheres, cylinders, meshes and clamp_boxes (docs/scenes.md).
    Scene(PathBuf),
    /// A GPMP2 dataset by name (e.g. `WAMDeskDataset`).
    Dataset(String),
    /// A field saved by `clamp sdf --out` (binary or NPY) or GPMP2's `.vol`.
    Sdf(PathBuf),
}

impl std::fmt::Display for ObstacleSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ObstacleSource::Scene(p) => write!(f, "scene {}", p.display()),
            ObstacleSource::Dataset(name) => write!(f, "dataset {name}"),
            ObstacleSource::Sdf(p) => write!(f, "field {}", p.display()),
        }
    }
}

/// How a scene without a `"grid"` of its own is sampled.
#[derive(Clone, Debug, PartialEq)]
pub struct GridSettings {
    /// The automatic grid's margin around what it covers, metres.
    pub margin: f64,
    /// The automatic grid also covers the robot's reach (a box around its first joint as far
    /// as any body sphere can get), so that no body sphere leaves it.
    pub covers_reach: bool,
}

impl Default for GridSettings {
    fn default() -> Self {
        Self {
            margin: SceneSettings::default().margin,
            covers_reach: false,
        }
    }
}

/// A problem's obstacles, ready to use.
#[derive(Clone, Debug)]
pub struct Environment {
    /// The signed distance field the obstacle factors and the clearance check query.
    pub field: Arc<Field>,
    /// The exact scene, for the collision check; `None` for a saved field, which has none.
    pub scene: Option<Scene>,
}

impl Environment {
    /// Loads `source`; a scene without a grid is sampled on the automatic grid of `grid`, which
    /// with `grid.covers_reach` covers `robot`'s reach. Sampling reports to `progress`.
    pub fn load(
        source: &ObstacleSource,
        grid: &GridSettings,
        robot: Option<&RobotModel>,
        progress: &dyn Progress,
    ) -> Result<Self> {
        progress.set_message(&match source {
            ObstacleSource::Scene(path) => path.display().to_string(),
            ObstacleSource::Dataset(name) => name.clone(),
            ObstacleSource::Sdf(path) => path.display().to_string(),
        });
        Ok(match source {
            ObstacleSource::Dataset(name) => {
                let map = Dataset::from_name(name)?.map();
                let field = map
                    .field(progress)
                    .with_context(|| format!("building dataset {name}"))?;
                Environment {
                    field: Arc::new(field),
                    scene: Some(map.scene()),
                }
            }
            ObstacleSource::Scene(path) => {
                let settings = scene_settings(grid, robot)?;
                let scene = Scene::load(path)?;
                let field = scene
                    .field(&settings, progress)
                    .with_context(|| format!("building the field of {}", path.display()))?;
                Environment {
                    field: Arc::new(field),
                    scene: Some(scene),
                }
            }
            ObstacleSource::Sdf(path) => Environment {
                field: Arc::new(load_field(path)?),
                scene: None,
            },
        })
    }

    /// A field with no scene behind it (one built in memory, or already loaded).
    pub fn from_field(field: Arc<Field>) -> Self {
        Environment { field, scene: None }
    }
}

/// The scene sampling settings of `grid`: the default cell size and size guard, `grid`'s
/// margin and, with `covers_reach`, the robot's reach box included.
fn scene_settings(grid: &GridSettings, robot: Option<&RobotModel>) -> Result<SceneSettings> {
    let mut settings = SceneSettings {
        margin: grid.margin,
        ..SceneSettings::default()
    };
    if grid.covers_reach {
        let robot = robot.ok_or_else(|| {
            Error::invalid("--grid-covers-reach needs --robot: its reach is what is covered")
        })?;
        let (origin, reach) = robot.body_reach_bound().ok_or_else(|| {
            Error::invalid(format!(
                "--grid-covers-reach: robot {} has a prismatic joint, so its reach is not \
                 bounded; give the scene a \"grid\" instead",
                robot.name()
            ))
        })?;
        let k = robot.workspace_dim();
        settings.include = Some((
            (0..k).map(|i| origin[i] - reach).collect(),
            (0..k).map(|i| origin[i] + reach).collect(),
        ));
    }
    Ok(settings)
}
