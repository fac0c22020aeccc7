//! Obstacles: `Environment` (a scene file, a GPMP2 dataset by name, or a saved field, as
//! `--scene`, `--dataset`, `--sdf`), with its signed distance field and scene.

use crate::errors::{invalid, OrRaise};
use crate::robots::robot_arg;
use clamp::environment::{Environment, GridSettings, ObstacleSource};
use clamp::progress::Silent;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A problem's obstacles: the signed distance field the obstacle factors query and, where the
/// source has one, the exact scene the check tests collisions against.
#[pyclass(name = "Environment", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyEnvironment {
    pub inner: Arc<Environment>,
}

#[pymethods]
impl PyEnvironment {
    /// Loads obstacles from exactly one of `scene` (a JSON scene file, docs/scenes.md),
    /// `dataset` (a GPMP2 dataset by name) or `sdf` (a field saved by `clamp sdf --out`). A
    /// scene without a "grid" is sampled with `grid_margin` around what it covers and, with
    /// `grid_covers_reach`, around `robot`'s reach.
    #[staticmethod]
    #[pyo3(signature = (*, scene = None, dataset = None, sdf = None, robot = None, grid_margin = GridSettings::default().margin, grid_covers_reach = GridSettings::default().covers_reach))]
    fn load(
        py: Python<'_>,
        scene: Option<PathBuf>,
        dataset: Option<String>,
        sdf: Option<PathBuf>,
        robot: Option<&Bound<'_, PyAny>>,
        grid_margin: f64,
        grid_covers_reach: bool,
    ) -> PyResult<Self> {
        let source = match (scene, dataset, sdf) {
            (Some(p), None, None) => ObstacleSource::Scene(p),
            (None, Some(d), None) => ObstacleSource::Dataset(d),
            (None, None, Some(p)) => ObstacleSource::Sdf(p),
            _ => return Err(invalid("give exactly one of scene=, dataset= or sdf=")),
        };
        let robot = robot.map(robot_arg).transpose()?;
        let grid = GridSettings {
            margin: grid_margin,
            covers_reach: grid_covers_reach,
        };
        let environment = py
            .detach(|| Environment::load(&source, &grid, robot.as_deref(), &Silent))
            .or_raise()?;
        Ok(Self {
            inner: Arc::new(environment),
        })
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEnvironment>()?;
    Ok(())
}
