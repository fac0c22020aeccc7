//! Obstacles: `Scene` (a scene file, a scene as a dict, or a GPMP2 dataset by name), `Field`
//! (a signed distance field: built from a scene, loaded, saved, made from an array, queried) and
//! `Environment` (a field and, where there is one, its scene, as `--scene`, `--dataset`,
//! `--sdf` load them), with `clamp sdf`'s flags and defaults.

use crate::convert;
use crate::errors::{invalid, OrRaise};
use crate::robots::robot_arg;
use clamp::environment::{Environment, GridSettings, ObstacleSource};
use clamp::progress::Silent;
use clamp::scene::io::{load_field, save_field};
use clamp::scene::scene::FieldMethod;
use clamp::scene::{Dataset, Field, Scene, SceneSettings};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

/// Obstacles as shapes: boxes, spheres, cylinders, meshes (docs/scenes.md), or a GPMP2
/// dataset's boxes on its own grid.
#[pyclass(name = "Scene", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyScene {
    pub inner: Arc<Scene>,
    /// The dataset the scene is, whose field is GPMP2's (the signed EDT of its occupancy map,
    /// as `clamp sdf --dataset` builds it) rather than a sampling of the boxes.
    dataset: Option<Dataset>,
}

#[pymethods]
impl PyScene {
    /// A scene from a dict in the scene-file format (docs/scenes.md), read by the same parser as
    /// a file; relative mesh paths are taken from `base` (default: the current folder).
    #[new]
    #[pyo3(signature = (scene, *, base = PathBuf::new()))]
    fn new(py: Python<'_>, scene: &Bound<'_, PyAny>, base: PathBuf) -> PyResult<Self> {
        // A path would be serialised as a JSON string and refused as "not a scene": say why.
        if scene.extract::<PathBuf>().is_ok() {
            return Err(invalid(
                "scene is a path, not a dict: read a scene file with Scene.load(path)",
            ));
        }
        let text: String = py
            .import("json")?
            .call_method1("dumps", (scene,))
            .map_err(|e| invalid(format!("scene is not a JSON-like dict: {e}")))?
            .extract()?;
        let scene = py
            .detach(|| Scene::from_json(&text, "scene", &base))
            .or_raise()?;
        Ok(Self {
            inner: Arc::new(scene),
            dataset: None,
        })
    }

    /// The same as `Scene(scene, base=base)`.
    #[staticmethod]
    #[pyo3(signature = (scene, *, base = PathBuf::new()))]
    fn from_dict(py: Python<'_>, scene: &Bound<'_, PyAny>, base: PathBuf) -> PyResult<Self> {
        Self::new(py, scene, base)
    }

    /// Reads a JSON scene file (docs/scenes.md), as `--scene`; mesh paths are relative to it.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let scene = py.detach(|| Scene::load(&path)).or_raise()?;
        Ok(Self {
            inner: Arc::new(scene),
            dataset: None,
        })
    }

    /// A GPMP2 dataset by name (`dataset_names()`, case-insensitive), as `--dataset`: its
    /// obstacles as boxes on its grid; its `field()` is GPMP2's, as `clamp sdf --dataset`.
    #[staticmethod]
    fn dataset(py: Python<'_>, name: &str) -> PyResult<Self> {
        let dataset = Dataset::from_name(name).or_raise()?;
        let scene = py.detach(|| dataset.map().scene());
        Ok(Self {
            inner: Arc::new(scene),
            dataset: Some(dataset),
        })
    }

    /// 2 or 3.
    #[getter]
    fn dims(&self) -> usize {
        self.inner.dim
    }
    /// The number of obstacles.
    #[getter]
    fn num_shapes(&self) -> usize {
        self.inner.obstacle_count()
    }
    /// The union of the obstacles' axis-aligned bounds, `(2, d)` rows min and max; None for a
    /// scene without obstacles.
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let (lo, hi) = self.inner.bounds()?;
        Some(PyArray2::from_vec2(py, &[lo, hi]).expect("two rows of d values"))
    }
    /// The scene's own grid, {"origin", "cell_size", "dims"}, or None when `field()` chooses
    /// one around the obstacles.
    #[getter]
    fn grid<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(grid) = &self.inner.grid else {
            return Ok(None);
        };
        let out = PyDict::new(py);
        out.set_item("origin", grid.origin.clone())?;
        out.set_item("cell_size", grid.cell_size)?;
        out.set_item("dims", grid.dims.clone())?;
        Ok(Some(out))
    }
    /// How the field is made: "exact" or "occupancy" (GPMP2's rule).
    #[getter]
    fn method(&self) -> &'static str {
        match self.inner.method {
            FieldMethod::Exact => "exact",
            FieldMethod::Occupancy => "occupancy",
        }
    }
    /// The dataset's name, for a scene made by `Scene.dataset`; else None.
    #[getter]
    fn dataset_name(&self) -> Option<&'static str> {
        self.dataset.map(|d| d.name())
    }

    /// The signed distance field, as `clamp sdf --scene` (or `--dataset`) builds it. A scene
    /// without a "grid" is sampled on a grid of `cell_size` around its obstacles plus `margin`
    /// on every side, covering `include` too (`(2, d)`, rows min and max, e.g. the robot's
    /// reach); a scene with a grid, and a dataset, use their own and ignore the three.
    #[pyo3(signature = (*, cell_size = SceneSettings::default().cell_size, margin = SceneSettings::default().margin, include = None))]
    fn field(
        &self,
        py: Python<'_>,
        cell_size: f64,
        margin: f64,
        include: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyField> {
        let d = self.inner.dim;
        let include = match include {
            Some(value) => {
                let what = format!("the scene is {d}-D");
                let m = convert::rows_as_columns("include", value, Some((d, &what)), 2)?;
                if m.ncols() != 2 {
                    return Err(invalid(format!(
                        "include has shape {}, expected (2, {d}): rows min and max",
                        convert::shape_text(&[m.ncols(), d])
                    )));
                }
                Some((
                    m.column(0).iter().copied().collect(),
                    m.column(1).iter().copied().collect(),
                ))
            }
            None => None,
        };
        let settings = SceneSettings {
            cell_size,
            margin,
            include,
            ..SceneSettings::default()
        };
        let field = py
            .detach(|| match self.dataset {
                Some(dataset) => dataset.field(&Silent),
                None => self.inner.field(&settings, &Silent),
            })
            .or_raise()?;
        Ok(PyField {
            inner: Arc::new(field),
        })
    }

    fn __repr__(&self) -> String {
        match self.dataset {
            Some(d) => format!("Scene(dataset {}, {}-D)", d.name(), self.inner.dim),
            None => format!(
                "Scene({}-D, {} obstacles)",
                self.inner.dim,
                self.inner.obstacle_count()
            ),
        }
    }
}

/// The names `Scene.dataset` and `Environment.load(dataset=...)` know: GPMP2's datasets and
/// CLAMP's ClampBoxClosing.
#[pyfunction]
fn dataset_names() -> Vec<&'static str> {
    Dataset::ALL.iter().map(|d| d.name()).collect()
}

/// A signed distance field on a regular grid of 2 or 3 dimensions: metres to the nearest
/// obstacle surface, negative inside, interpolated between nodes as GPMP2 does (bilinear or
/// trilinear, with the interpolant's gradient). A point outside the grid gets the value and
/// gradient of the nearest point of the grid.
#[pyclass(name = "Field", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyField {
    pub inner: Arc<Field>,
}

impl PyField {
    /// `points` of the field's dimension: `(d,)` or `(P, d)`.
    fn points(&self, points: &Bound<'_, PyAny>) -> PyResult<(Vec<Vec<f64>>, bool)> {
        let d = self.inner.dim();
        convert::points("points", points, d, &format!("the field is {d}-D"))
    }
}

#[pymethods]
impl PyField {
    /// Reads a field file, as `clamp sdf FIELD` and `--sdf`: clamp's binary format, .npy (with
    /// its .npy.json sidecar) or GPMP2's .vol.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let field = py.detach(|| load_field(&path)).or_raise()?;
        Ok(Self {
            inner: Arc::new(field),
        })
    }

    /// A field from `values[i, j(, k)]`, the value at node (i, j(, k)) (x first: shape
    /// `(nx, ny)` or `(nx, ny, nz)`, at least 2 nodes per axis), node (0, 0(, 0)) at `origin`,
    /// `cell_size` metres between neighbouring nodes.
    #[staticmethod]
    fn from_array(
        py: Python<'_>,
        values: &Bound<'_, PyAny>,
        origin: &Bound<'_, PyAny>,
        cell_size: f64,
    ) -> PyResult<Self> {
        let (shape, data) = convert::grid_values("values", values)?;
        let what = format!("values has {} axes", shape.len());
        let origin = convert::vector("origin", origin, Some((shape.len(), &what)))?;
        let field = py
            .detach(|| Field::from_grid(origin.as_slice(), cell_size, &shape, data))
            .or_raise()?;
        Ok(Self {
            inner: Arc::new(field),
        })
    }

    /// Writes the field as `clamp sdf --out`: the format follows the extension (.npy plus a
    /// .npy.json sidecar, .vol for GPMP2's .vol.head/.vol.data, anything else clamp's binary
    /// format, docs/field-format.md).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| save_field(&self.inner, &path)).or_raise()
    }

    /// 2 or 3.
    #[getter]
    fn dims(&self) -> usize {
        self.inner.dim()
    }
    /// The position of node 0, `(d,)`, metres.
    #[getter]
    fn origin<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.origin())
    }
    /// The position of the last node, the far corner of the grid, `(d,)`, metres.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.upper())
    }
    /// The distance between neighbouring nodes, metres (the same on every axis).
    #[getter]
    fn cell_size(&self) -> f64 {
        self.inner.cell_size()
    }
    /// Nodes per axis, x first: `(nx, ny)` or `(nx, ny, nz)`.
    #[getter]
    fn shape(&self) -> Vec<usize> {
        self.inner.dims()
    }
    /// The node values as an array of `shape`: `values[i, j(, k)]` is node (i, j(, k)), at
    /// `origin + (i, j(, k)) * cell_size` (x first, as `Field.from_array` takes them).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::grid_out(py, &self.inner.dims(), self.inner.data())
    }

    /// The signed distance at `points`: a float for one point `(d,)`, `(P,)` for `(P, d)`.
    fn distance<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (points, one) = self.points(points)?;
        let field = &self.inner;
        let values = py
            .detach(|| {
                points
                    .iter()
                    .map(|p| field.probe(p).map(|q| q.distance))
                    .collect::<Result<Vec<f64>, _>>()
            })
            .or_raise()?;
        if one {
            return Ok(values[0].into_pyobject(py)?.into_any());
        }
        Ok(PyArray1::from_vec(py, values).into_any())
    }

    /// The gradient of the signed distance at `points`: `(d,)` for one point `(d,)`, `(P, d)`
    /// for `(P, d)`.
    fn gradient<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (points, one) = self.points(points)?;
        let field = &self.inner;
        let gradients = py
            .detach(|| {
                points
                    .iter()
                    .map(|p| field.probe(p).map(|q| q.gradient))
                    .collect::<Result<Vec<Vec<f64>>, _>>()
            })
            .or_raise()?;
        if one {
            return Ok(PyArray1::from_vec(py, gradients[0].clone()).into_any());
        }
        let d = self.inner.dim();
        if gradients.is_empty() {
            return Ok(PyArray2::<f64>::zeros(py, [0, d], false).into_any());
        }
        Ok(PyArray2::from_vec2(py, &gradients)
            .expect("rows of d values")
            .into_any())
    }

    /// What `clamp sdf --probe POINT --json` reports of one point `(d,)`: {"point",
    /// "distance", "gradient", "in_range"} (in_range false: outside the grid).
    fn probe<'py>(
        &self,
        py: Python<'py>,
        point: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = self.inner.dim();
        let what = format!("the field is {d}-D");
        let point = convert::vector("point", point, Some((d, &what)))?;
        let probe = self.inner.probe(point.as_slice()).or_raise()?;
        convert::to_python(py, &probe)
    }

    fn __repr__(&self) -> String {
        let shape: Vec<String> = self.inner.dims().iter().map(|n| n.to_string()).collect();
        format!(
            "Field({}-D, {} nodes, cell {} m, origin {:?})",
            self.inner.dim(),
            shape.join(" x "),
            self.inner.cell_size(),
            self.inner.origin()
        )
    }
}

/// A problem's obstacles: the signed distance field the obstacle factors query and, where the
/// source has one, the exact scene the check tests collisions against.
#[pyclass(name = "Environment", module = "clamp", frozen)]
#[derive(Clone)]
pub struct PyEnvironment {
    pub inner: Arc<Environment>,
}

#[pymethods]
impl PyEnvironment {
    /// Obstacles from a field and, optionally, the scene it was built from (which `check` tests
    /// collisions against; without one, the check uses the field).
    #[new]
    #[pyo3(signature = (field, scene = None))]
    fn new(field: &PyField, scene: Option<&PyScene>) -> PyResult<Self> {
        if let Some(scene) = scene {
            if scene.inner.dim != field.inner.dim() {
                return Err(invalid(format!(
                    "scene is {}-D, field {}-D: they must be of one dimension",
                    scene.inner.dim,
                    field.inner.dim()
                )));
            }
        }
        Ok(Self {
            inner: Arc::new(Environment {
                field: field.inner.clone(),
                scene: scene.map(|s| s.inner.as_ref().clone()),
            }),
        })
    }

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

    /// The signed distance field.
    #[getter]
    fn field(&self) -> PyField {
        PyField {
            inner: self.inner.field.clone(),
        }
    }
    /// The scene the field was built from, or None (a saved field has none). A dataset's scene
    /// is its boxes on its grid.
    #[getter]
    fn scene(&self) -> Option<PyScene> {
        self.inner.scene.as_ref().map(|s| PyScene {
            inner: Arc::new(s.clone()),
            dataset: None,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Environment({}-D field{})",
            self.inner.field.dim(),
            if self.inner.scene.is_some() {
                ", with its scene"
            } else {
                ""
            }
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScene>()?;
    m.add_class::<PyField>()?;
    m.add_class::<PyEnvironment>()?;
    m.add_function(wrap_pyfunction!(dataset_names, m)?)?;
    Ok(())
}
