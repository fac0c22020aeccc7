//! The JSON scene file (docs/scenes.md) and its signed distance field.
//!
//! ```json
//! {"grid": {"origin": [-1, -1, -1], "cell_size": 0.01, "dims": [200, 200, 200]},
//!  "boxes": [{"center": [0.32, -0.32, 0.13], "size": [0.09, 0.06, 0.28], "rpy": [0, 0, 0]}],
//!  "spheres": [{"center": [0.5, 0, 0.3], "radius": 0.05}],
//!  "cylinders": [{"center": [0, 0.4, 0.2], "radius": 0.04, "length": 0.3, "rpy": [0, 0, 0]}],
//!  "meshes": [{"path": "table.stl", "xyz": [0, 0, 0], "rpy": [0, 0, 0], "scale": [1, 1, 1]}],
//!  "clamp_boxes": [[0.32, -0.32, 0.13, 0.09, 0.06, 0.28]],
//!  "method": "exact"}
//! ```
//! Every key is optional, but a scene needs a grid or an obstacle. Positions are metres, `rpy`
//! radians in URDF order, `size` full side lengths; `clamp_boxes` are CLAMP's rows
//! [cx, cy, cz, l, w, h]; mesh paths are relative to the scene file. A 2D scene uses 2-vectors,
//! `rpy: [yaw]`, `spheres` as circles and `clamp_boxes` rows [cx, cy, l, w]; it has no cylinders
//! or meshes.
//!
//! `method` chooses how the field is made:
//! - `"exact"` (default): every node holds the exact signed distance to the union of the
//!   obstacles, the minimum of their signed distances (exact outside the obstacles; inside
//!   overlapping obstacles it is the depth in the deepest one);
//! - `"occupancy"`: GPMP2's way — nodes strictly inside an obstacle (by more than 10⁻⁶ cell) are
//!   occupied and the field is the signed EDT of that map (see [`super::edt`]). For a box centred
//!   on a node whose side is s cells this occupies 2⌊(s − 1)/2⌋ + 1 cells, as GPMP2's
//!   `add_obstacle` does.
//!
//! Without `grid`, the grid covers the obstacles' bounds and [`SceneSettings::include`] (e.g. the
//! robot's reach) plus [`SceneSettings::margin`], at [`SceneSettings::cell_size`].

use super::edt::{OccupancyGrid, EMPTY_MAP_DISTANCE};
use super::field::{Field, PlanarSdf, SignedDistanceField};
use super::mesh::{load_mesh_file, MeshObstacle};
use super::primitives::{Primitive, Primitive2};
use super::SceneError;
use crate::progress::Progress;
use nalgebra::{Vector2, Vector3};
use rayon::prelude::*;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// How a scene is turned into a grid; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FieldMethod {
    /// Every node holds the exact signed distance to the union of the obstacles.
    #[default]
    Exact,
    /// GPMP2's way: the signed EDT of the nodes strictly inside an obstacle.
    Occupancy,
}

/// Settings for the automatic grid and for the size guard.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSettings {
    /// Cell size of the automatic grid, metres (GPMP2's and CLAMP's datasets use 0.01).
    pub cell_size: f64,
    /// Margin added on every side of the covered bounds, metres.
    pub margin: f64,
    /// Extra bounds (min, max) the automatic grid must cover, such as the robot's reach; 2 or 3
    /// entries each, matching the scene.
    pub include: Option<(Vec<f64>, Vec<f64>)>,
    /// The largest grid (in nodes) a scene may ask for, explicitly or automatically.
    pub max_nodes: usize,
}

impl Default for SceneSettings {
    fn default() -> Self {
        SceneSettings {
            cell_size: 0.01,
            margin: 0.2,
            include: None,
            max_nodes: 100_000_000,
        }
    }
}

/// A grid: origin, cell size and node counts (2 or 3 axes).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The position of node (0, 0, 0), metres (2 or 3 entries): node (i, j, k) is at
    /// origin + (i, j, k) · cell_size.
    pub origin: Vec<f64>,
    /// The spacing of the nodes, metres.
    pub cell_size: f64,
    /// Nodes per axis (2 or 3 entries).
    pub dims: Vec<usize>,
}

/// A 3D obstacle of a scene.
#[derive(Debug, Clone)]
// The mesh variant (parry's TriMesh with its BVH inline) is ~400 bytes, but a scene holds a few
// obstacles in one Vec, built once; `signed_distance` is called per field node and per sphere in
// the hot loops, where a Box would add a pointer chase for no memory worth saving.
#[allow(clippy::large_enum_variant)]
pub enum Obstacle {
    /// A box, sphere or cylinder.
    Primitive(Primitive),
    /// A triangle mesh, placed in the world.
    Mesh(MeshObstacle),
}

impl Obstacle {
    /// Signed distance from `p` to the obstacle's surface, metres (negative inside).
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        match self {
            Obstacle::Primitive(s) => s.signed_distance(p),
            Obstacle::Mesh(m) => m.signed_distance(p),
        }
    }
    /// Axis-aligned bounds (min, max), metres.
    pub fn bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Obstacle::Primitive(s) => s.bounds(),
            Obstacle::Mesh(m) => m.bounds(),
        }
    }
}

/// A validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// 2 or 3.
    pub dim: usize,
    /// The grid the file gives; `None` to cover the obstacles (and [`SceneSettings::include`])
    /// automatically.
    pub grid: Option<Grid>,
    /// How the field is made from the obstacles.
    pub method: FieldMethod,
    /// The obstacles of a 3D scene.
    pub obstacles: Vec<Obstacle>,
    /// The obstacles of a 2D scene.
    pub obstacles_2d: Vec<Primitive2>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    grid: Option<GridFile>,
    #[serde(default)]
    boxes: Vec<BoxFile>,
    #[serde(default)]
    spheres: Vec<SphereFile>,
    #[serde(default)]
    cylinders: Vec<CylinderFile>,
    #[serde(default)]
    meshes: Vec<MeshFile>,
    #[serde(default)]
    clamp_boxes: Vec<Vec<f64>>,
    method: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    origin: Vec<f64>,
    cell_size: f64,
    /// As numbers, so that a negative or fractional count gets a clear message.
    dims: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxFile {
    center: Vec<f64>,
    size: Vec<f64>,
    rpy: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereFile {
    center: Vec<f64>,
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CylinderFile {
    center: Vec<f64>,
    radius: f64,
    length: f64,
    rpy: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshFile {
    path: String,
    xyz: Option<Vec<f64>>,
    rpy: Option<Vec<f64>>,
    scale: Option<Vec<f64>>,
}

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn err(&self, at: impl Into<String>, message: impl Into<String>) -> SceneError {
        SceneError::InvalidScene {
            file: self.file.to_string(),
            at: at.into(),
            message: message.into(),
        }
    }

    fn vector(&self, at: &str, v: &[f64], dim: usize) -> Result<Vec<f64>, SceneError> {
        if v.len() != dim {
            return Err(self.err(
                at,
                format!("expected {dim} numbers in a {dim}D scene, got {v:?}"),
            ));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.err(at, format!("every number must be finite, got {v:?}")));
        }
        Ok(v.to_vec())
    }

    fn positive(&self, at: &str, v: &[f64], dim: usize) -> Result<Vec<f64>, SceneError> {
        let v = self.vector(at, v, dim)?;
        if v.iter().any(|x| *x <= 0.0) {
            return Err(self.err(at, format!("every size must be positive, got {v:?}")));
        }
        Ok(v)
    }

    fn scalar(&self, at: &str, v: f64) -> Result<f64, SceneError> {
        if !(v > 0.0) || !v.is_finite() {
            return Err(self.err(at, format!("must be a positive finite number, got {v}")));
        }
        Ok(v)
    }

    fn rpy(&self, at: &str, v: &Option<Vec<f64>>, dim: usize) -> Result<[f64; 3], SceneError> {
        let Some(v) = v else { return Ok([0.0; 3]) };
        let want = if dim == 2 { 1 } else { 3 };
        if v.len() != want {
            return Err(self.err(
                at,
                format!(
                    "expected {} in a {dim}D scene, got {v:?}",
                    if dim == 2 {
                        "[yaw]"
                    } else {
                        "[roll, pitch, yaw]"
                    }
                ),
            ));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.err(at, format!("angles must be finite, got {v:?}")));
        }
        Ok(if dim == 2 {
            [0.0, 0.0, v[0]]
        } else {
            [v[0], v[1], v[2]]
        })
    }
}

fn v3(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}
fn v2(v: &[f64]) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}

impl Scene {
    /// Reads and validates a scene file; mesh paths are taken relative to its folder.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = crate::input_file::read_to_string(path).map_err(|e| SceneError::io(path, e))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scene::from_json(&text, &path.display().to_string(), &base)
    }

    /// Parses and validates scene JSON; `name` is used in messages, `base` resolves mesh paths.
    pub fn from_json(text: &str, name: &str, base: &Path) -> Result<Scene, SceneError> {
        let ck = Checker { file: name };
        let file: SceneFile =
            serde_json::from_str(text).map_err(|e| ck.err("JSON", e.to_string()))?;
        let dim = file
            .grid
            .as_ref()
            .map(|g| g.origin.len())
            .or_else(|| file.boxes.first().map(|b| b.center.len()))
            .or_else(|| file.spheres.first().map(|s| s.center.len()))
            .or_else(|| file.cylinders.first().map(|c| c.center.len()))
            .or_else(|| (!file.meshes.is_empty()).then_some(3))
            .or_else(|| {
                file.clamp_boxes
                    .first()
                    .map(|r| if r.len() == 4 { 2 } else { 3 })
            })
            .ok_or_else(|| ck.err("scene", "has neither a grid nor any obstacle"))?;
        if dim != 2 && dim != 3 {
            return Err(ck.err(
                "scene",
                format!("positions must have 2 or 3 coordinates, got {dim}"),
            ));
        }
        let method = match file.method.as_deref() {
            None | Some("exact") => FieldMethod::Exact,
            Some("occupancy") => FieldMethod::Occupancy,
            Some(other) => {
                return Err(ck.err(
                    "method",
                    format!("expected \"exact\" or \"occupancy\", got {other:?}"),
                ))
            }
        };
        let grid = match &file.grid {
            None => None,
            Some(g) => {
                let origin = ck.vector("grid.origin", &g.origin, dim)?;
                let cell_size = ck.scalar("grid.cell_size", g.cell_size)?;
                if g.dims.len() != dim {
                    return Err(ck.err(
                        "grid.dims",
                        format!("expected {dim} node counts, got {:?}", g.dims),
                    ));
                }
                let mut dims = Vec::new();
                for &n in &g.dims {
                    if !(n >= 2.0) || n.fract() != 0.0 || n > 1e9 {
                        return Err(ck.err(
                            "grid.dims",
                            format!("node counts must be whole numbers ≥ 2, got {:?}", g.dims),
                        ));
                    }
                    dims.push(n as usize);
                }
                Some(Grid {
                    origin,
                    cell_size,
                    dims,
                })
            }
        };

        let mut obstacles = Vec::new();
        let mut obstacles_2d = Vec::new();
        for (i, b) in file.boxes.iter().enumerate() {
            let at = |f: &str| format!("boxes[{i}].{f}");
            let c = ck.vector(&at("center"), &b.center, dim)?;
            let s = ck.positive(&at("size"), &b.size, dim)?;
            let rpy = ck.rpy(&at("rpy"), &b.rpy, dim)?;
            if dim == 3 {
                obstacles.push(Obstacle::Primitive(Primitive::cuboid(v3(&c), v3(&s), rpy)));
            } else {
                obstacles_2d.push(Primitive2::rectangle(v2(&c), v2(&s), rpy[2]));
            }
        }
        for (i, s) in file.spheres.iter().enumerate() {
            let c = ck.vector(&format!("spheres[{i}].center"), &s.center, dim)?;
            let radius = ck.scalar(&format!("spheres[{i}].radius"), s.radius)?;
            if dim == 3 {
                obstacles.push(Obstacle::Primitive(Primitive::Sphere {
                    center: v3(&c),
                    radius,
                }));
            } else {
                obstacles_2d.push(Primitive2::Circle {
                    center: v2(&c),
                    radius,
                });
            }
        }
        for (i, cy) in file.cylinders.iter().enumerate() {
            if dim == 2 {
                return Err(ck.err(
                    format!("cylinders[{i}]"),
                    "a 2D scene has no cylinders (use spheres as circles)",
                ));
            }
            let c = ck.vector(&format!("cylinders[{i}].center"), &cy.center, 3)?;
            let radius = ck.scalar(&format!("cylinders[{i}].radius"), cy.radius)?;
            let length = ck.scalar(&format!("cylinders[{i}].length"), cy.length)?;
            let rpy = ck.rpy(&format!("cylinders[{i}].rpy"), &cy.rpy, 3)?;
            obstacles.push(Obstacle::Primitive(Primitive::cylinder(
                v3(&c),
                radius,
                length,
                rpy,
            )));
        }
        for (i, m) in file.meshes.iter().enumerate() {
            if dim == 2 {
                return Err(ck.err(format!("meshes[{i}]"), "a 2D scene has no meshes"));
            }
            let at = |f: &str| format!("meshes[{i}].{f}");
            let xyz = match &m.xyz {
                Some(v) => ck.vector(&at("xyz"), v, 3)?,
                None => vec![0.0; 3],
            };
            let rpy = ck.rpy(&at("rpy"), &m.rpy, 3)?;
            let scale = match &m.scale {
                Some(v) if v.len() == 1 => vec![ck.scalar(&at("scale"), v[0])?; 3],
                Some(v) => ck.positive(&at("scale"), v, 3)?,
                None => vec![1.0; 3],
            };
            let path: PathBuf = base.join(&m.path);
            let soup = load_mesh_file(&path).map_err(|e| ck.err(at("path"), e.to_string()))?;
            let mesh = MeshObstacle::new(&soup, v3(&xyz), rpy, v3(&scale))
                .map_err(|e| ck.err(at("path"), format!("{}: {e}", path.display())))?;
            obstacles.push(Obstacle::Mesh(mesh));
        }
        for (i, row) in file.clamp_boxes.iter().enumerate() {
            let at = format!("clamp_boxes[{i}]");
            let want = 2 * dim;
            if row.len() != want {
                return Err(ck.err(
                    &at,
                    format!(
                        "expected {want} numbers {} in a {dim}D scene, got {row:?}",
                        if dim == 3 {
                            "[cx, cy, cz, l, w, h]"
                        } else {
                            "[cx, cy, l, w]"
                        }
                    ),
                ));
            }
            let c = ck.vector(&at, &row[..dim], dim)?;
            let s = ck.positive(&at, &row[dim..], dim)?;
            if dim == 3 {
                obstacles.push(Obstacle::Primitive(Primitive::cuboid(
                    v3(&c),
                    v3(&s),
                    [0.0; 3],
                )));
            } else {
                obstacles_2d.push(Primitive2::rectangle(v2(&c), v2(&s), 0.0));
            }
        }
        Ok(Scene {
            dim,
            grid,
            method,
            obstacles,
            obstacles_2d,
        })
    }

    /// The exact signed distance from `p` (the scene's 2 or 3 coordinates) to the union of its
    /// obstacles, metres: the least of their signed distances, as the `"exact"` field holds at
    /// its nodes; +∞ for a scene without obstacles. `None` when `p` has the wrong number of
    /// coordinates.
    pub fn signed_distance(&self, p: &[f64]) -> Option<f64> {
        match (self.dim, p.len()) {
            (2, 2) => Some(
                self.obstacles_2d
                    .iter()
                    .map(|o| o.signed_distance(&v2(p)))
                    .fold(f64::INFINITY, f64::min),
            ),
            (3, 3) => Some(
                self.obstacles
                    .iter()
                    .map(|o| o.signed_distance(&v3(p)))
                    .fold(f64::INFINITY, f64::min),
            ),
            _ => None,
        }
    }

    /// The number of obstacles.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len() + self.obstacles_2d.len()
    }

    /// The union of the obstacles' axis-aligned bounds, if there is any obstacle.
    pub fn bounds(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let mut lo = vec![f64::INFINITY; self.dim];
        let mut hi = vec![f64::NEG_INFINITY; self.dim];
        let mut any = false;
        let mut add = |l: &[f64], h: &[f64]| {
            any = true;
            for a in 0..l.len() {
                lo[a] = lo[a].min(l[a]);
                hi[a] = hi[a].max(h[a]);
            }
        };
        for o in &self.obstacles {
            let (l, h) = o.bounds();
            add(l.as_slice(), h.as_slice());
        }
        for o in &self.obstacles_2d {
            let (l, h) = o.bounds();
            add(l.as_slice(), h.as_slice());
        }
        any.then_some((lo, hi))
    }

    /// The scene's grid, or the automatic one (module docs); refuses grids over
    /// `settings.max_nodes`.
    pub fn grid(&self, settings: &SceneSettings) -> Result<Grid, SceneError> {
        let grid = match &self.grid {
            Some(g) => g.clone(),
            None => {
                if !(settings.cell_size > 0.0) || !settings.cell_size.is_finite() {
                    return Err(SceneError::InvalidGrid(format!(
                        "automatic grid: cell size {} is not a positive finite number",
                        settings.cell_size
                    )));
                }
                if !(settings.margin >= 0.0) || !settings.margin.is_finite() {
                    return Err(SceneError::InvalidGrid(format!(
                        "automatic grid: margin {} is not a non-negative finite number",
                        settings.margin
                    )));
                }
                let mut bounds = self.bounds();
                if let Some((l, h)) = &settings.include {
                    if l.len() != self.dim
                        || h.len() != self.dim
                        || l.iter().chain(h).any(|v| !v.is_finite())
                    {
                        return Err(SceneError::InvalidGrid(format!(
                            "automatic grid: bounds to include {l:?}..{h:?} must be finite {}-vectors",
                            self.dim
                        )));
                    }
                    bounds = Some(match bounds {
                        None => (l.clone(), h.clone()),
                        Some((bl, bh)) => (
                            bl.iter().zip(l).map(|(a, b)| a.min(*b)).collect(),
                            bh.iter().zip(h).map(|(a, b)| a.max(*b)).collect(),
                        ),
                    });
                }
                let (lo, hi) = bounds.ok_or_else(|| {
                    SceneError::InvalidGrid(
                        "automatic grid: the scene has no obstacle and nothing to cover".into(),
                    )
                })?;
                let c = settings.cell_size;
                let origin: Vec<f64> = lo
                    .iter()
                    .map(|l| ((l - settings.margin) / c).floor() * c)
                    .collect();
                let dims = hi
                    .iter()
                    .zip(&origin)
                    .map(|(h, o)| (((h + settings.margin - o) / c).ceil() as usize + 1).max(2))
                    .collect();
                Grid {
                    origin,
                    cell_size: c,
                    dims,
                }
            }
        };
        let nodes = grid.dims.iter().try_fold(1usize, |a, &n| a.checked_mul(n));
        match nodes {
            Some(n) if n <= settings.max_nodes => Ok(grid),
            _ => Err(SceneError::InvalidGrid(format!(
                "a grid of {:?} nodes at cell size {} exceeds the limit of {} nodes; use a larger cell size",
                grid.dims, grid.cell_size, settings.max_nodes
            ))),
        }
    }

    /// Samples the scene on its grid (see the module docs for the two methods).
    pub fn field(
        &self,
        settings: &SceneSettings,
        progress: &dyn Progress,
    ) -> Result<Field, SceneError> {
        let grid = self.grid(settings)?;
        let c = grid.cell_size;
        if self.dim == 3 {
            let dims = [grid.dims[0], grid.dims[1], grid.dims[2]];
            let origin = v3(&grid.origin);
            let values = self.sample_3d(origin, c, dims, progress);
            let data = match self.method {
                FieldMethod::Exact => values,
                FieldMethod::Occupancy => occupancy_field(&values, dims, c, progress),
            };
            Ok(Field::Spatial(SignedDistanceField::new(
                origin, c, dims, data,
            )?))
        } else {
            let dims = [grid.dims[0], grid.dims[1]];
            let origin = v2(&grid.origin);
            let values = self.sample_2d(origin, c, dims);
            let data = match self.method {
                FieldMethod::Exact => values,
                FieldMethod::Occupancy => {
                    occupancy_field(&values, [dims[0], dims[1], 1], c, progress)
                }
            };
            Ok(Field::Planar(PlanarSdf::new(origin, c, dims, data)?))
        }
    }

    /// Exact union distance at every node (1000 with no obstacle), x fastest.
    fn sample_3d(
        &self,
        origin: Vector3<f64>,
        c: f64,
        dims: [usize; 3],
        progress: &dyn Progress,
    ) -> Vec<f64> {
        let [nx, ny, nz] = dims;
        progress.set_length(nz as u64);
        let mut data = vec![EMPTY_MAP_DISTANCE; nx * ny * nz];
        if self.obstacles.is_empty() {
            return data;
        }
        let (primitives, meshes): (Vec<&Obstacle>, Vec<&Obstacle>) = self
            .obstacles
            .iter()
            .partition(|o| matches!(o, Obstacle::Primitive(_)));
        data.par_chunks_mut(nx * ny)
            .enumerate()
            .for_each(|(k, slab)| {
                for j in 0..ny {
                    for i in 0..nx {
                        let p = origin + Vector3::new(i as f64, j as f64, k as f64) * c;
                        let mut d = f64::INFINITY;
                        for o in &primitives {
                            d = d.min(o.signed_distance(&p));
                        }
                        for o in &meshes {
                            if let Obstacle::Mesh(m) = o {
                                // A mesh farther than the current minimum cannot lower it.
                                let candidate = if d > 0.0 && d.is_finite() {
                                    m.signed_distance_below(&p, d)
                                } else {
                                    Some(m.signed_distance(&p))
                                };
                                if let Some(v) = candidate {
                                    d = d.min(v);
                                }
                            }
                        }
                        slab[i + nx * j] = d;
                    }
                }
                progress.inc(1);
            });
        data
    }

    fn sample_2d(&self, origin: Vector2<f64>, c: f64, dims: [usize; 2]) -> Vec<f64> {
        let [nx, ny] = dims;
        let mut data = vec![EMPTY_MAP_DISTANCE; nx * ny];
        if self.obstacles_2d.is_empty() {
            return data;
        }
        data.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            for (i, v) in row.iter_mut().enumerate() {
                let p = origin + Vector2::new(i as f64, j as f64) * c;
                *v = self
                    .obstacles_2d
                    .iter()
                    .map(|o| o.signed_distance(&p))
                    .fold(f64::INFINITY, f64::min);
            }
        });
        data
    }
}

/// GPMP2's field of the map whose occupied nodes are strictly inside (by 10⁻⁶ cell).
fn occupancy_field(values: &[f64], dims: [usize; 3], c: f64, progress: &dyn Progress) -> Vec<f64> {
    let cells: Vec<bool> = values.iter().map(|&d| d < -1e-6 * c).collect();
    match OccupancyGrid::from_cells(dims, cells) {
        Some(map) => map.signed_distance(c, progress),
        None => values.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scene, SceneError> {
        Scene::from_json(text, "test.json", Path::new("."))
    }

    #[test]
    fn malformed_scenes_name_the_entry_and_value() {
        let cases = [
            (r#"{}"#, "neither a grid nor any obstacle"),
            (
                r#"{"boxes": [{"center": [0, 0, 0], "size": [0.1, 0, 0.1]}]}"#,
                "boxes[0].size",
            ),
            (
                r#"{"boxes": [{"center": [0, 0, 0], "size": [0.1, -1, 0.1]}]}"#,
                "positive",
            ),
            (
                r#"{"spheres": [{"center": [0, 0, 0], "radius": -0.1}]}"#,
                "spheres[0].radius",
            ),
            (
                r#"{"grid": {"origin": [0, 0, 0], "cell_size": 0, "dims": [3, 3, 3]}}"#,
                "grid.cell_size",
            ),
            (
                r#"{"grid": {"origin": [0, 0, 0], "cell_size": 0.1, "dims": [3, -3, 3]}}"#,
                "grid.dims",
            ),
            (
                r#"{"grid": {"origin": [0, 0], "cell_size": 0.1, "dims": [3, 3, 3]}}"#,
                "grid.dims",
            ),
            (
                r#"{"clamp_boxes": [[0.3, 0.1, 0.2, 0.1, 0.1]]}"#,
                "clamp_boxes[0]",
            ),
            (
                r#"{"boxes": [{"center": [0, 0], "size": [1, 1]}], "cylinders": [{"center": [0, 0], "radius": 1, "length": 1}]}"#,
                "2D scene has no cylinders",
            ),
            (
                r#"{"boxes": [{"centre": [0, 0, 0], "size": [1, 1, 1]}]}"#,
                "unknown field",
            ),
            (
                r#"{"spheres": [{"center": [0, 0, 0], "radius": 1}], "method": "fast"}"#,
                "method",
            ),
            (
                r#"{"meshes": [{"path": "no/such/mesh.stl"}]}"#,
                "no/such/mesh.stl",
            ),
        ];
        for (text, needle) in cases {
            let err = parse(text).unwrap_err().to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
    }

    #[test]
    fn automatic_grid_covers_obstacles_and_included_bounds_with_margin() {
        let scene = parse(r#"{"spheres": [{"center": [0.5, 0, 0.3], "radius": 0.05}]}"#).unwrap();
        let settings = SceneSettings {
            include: Some((vec![-0.5, -0.5, 0.0], vec![0.5, 0.5, 1.0])),
            ..SceneSettings::default()
        };
        let g = scene.grid(&settings).unwrap();
        for a in 0..3 {
            let lo = [-0.5, -0.5, 0.0][a] - 0.2;
            let hi = [0.55, 0.5, 1.0][a] + 0.2;
            assert!(g.origin[a] <= lo + 1e-12);
            assert!(g.origin[a] + (g.dims[a] - 1) as f64 * g.cell_size >= hi - 1e-12);
        }
        let tiny = SceneSettings {
            cell_size: 1e-4,
            ..SceneSettings::default()
        };
        assert!(scene
            .grid(&tiny)
            .unwrap_err()
            .to_string()
            .contains("exceeds the limit"));
    }

    #[test]
    fn occupancy_method_rasterises_like_gpmp2_add_obstacle() {
        // A box centred on a node with sides of 9, 6 and 28 cells occupies 9, 5 and 27 cells.
        let scene = parse(
            r#"{"grid": {"origin": [-1, -1, -1], "cell_size": 0.01, "dims": [200, 200, 200]},
                "clamp_boxes": [[0.32, -0.32, 0.13, 0.09, 0.06, 0.28]], "method": "occupancy"}"#,
        )
        .unwrap();
        let g = scene.grid(&SceneSettings::default()).unwrap();
        let origin = v3(&g.origin);
        let dims = [g.dims[0], g.dims[1], g.dims[2]];
        let values = scene.sample_3d(origin, g.cell_size, dims, &crate::progress::Silent);
        let occupied = values.iter().filter(|&&d| d < -1e-6 * g.cell_size).count();
        assert_eq!(occupied, 9 * 5 * 27);
    }
}
