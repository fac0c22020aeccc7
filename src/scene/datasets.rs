//! GPMP2's named benchmark environments, built cell for cell as GPMP2's MATLAB scripts
//! (`generate2Ddataset.m`, `generate3Ddataset.m`) build them, and turned into fields by GPMP2's
//! rule ([`super::edt`]).
//!
//! GPMP2's `add_obstacle(position, size)` fills `position ± ⌊(size − 1)/2⌋` cells on every axis
//! (1-based MATLAB indices; cell i of an axis sits at `origin + (i − 1)·cell_size`). 2D maps are
//! given as (row = y, column = x), 3D maps as (x, y, z). The world-specified 2D datasets convert
//! a centre (x, y) to (row, col) = ((y − origin_y)/cell, (x − origin_x)/cell) and a width and
//! height (w, h) to (h/cell, w/cell).
//!
//! MATLAB grows a matrix when an assignment reaches past its end, and `MobileMap1` relies on it:
//! its map is declared 500 × 500 at 0.01 m from (−5, −5) but its walls reach index 999, so the
//! map GPMP2 actually builds, and this module builds, is 999 × 999 nodes.
//!
//! `ClampBoxClosing` is CLAMP's box-closing reproduction environment (200³ cells of 0.01 m from
//! (−1, −1, −1), one obstacle given as the CLAMP row [0.32, −0.32, 0.13, 0.09, 0.06, 0.28]),
//! rasterised as [`super::scene`]'s `occupancy` method does: the nodes strictly inside the box.

use super::edt::OccupancyGrid;
use super::field::{Field, PlanarSdf, SignedDistanceField};
use super::primitives::{Primitive, Primitive2};
use super::scene::{FieldMethod, Grid, Obstacle, Scene};
use super::SceneError;
use crate::progress::Progress;
use nalgebra::{Vector2, Vector3};

/// A named environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dataset {
    /// GPMP2's 2D map of one obstacle: 300 × 300 cells of 0.01 m from (−1, −1).
    OneObstacleDataset,
    /// GPMP2's 2D map of two obstacles, on the same grid.
    TwoObstaclesDataset,
    /// GPMP2's 2D map of three boxes: 400 × 300 cells of 0.1 m from (−20, −10).
    MultiObstacleDataset,
    /// GPMP2's 2D mobile-robot map: a 10 m room (walls 1 m thick) with a wall in its middle, at
    /// 0.01 m from (−5, −5), 999 × 999 nodes (see the module documentation).
    MobileMap1,
    /// GPMP2's 3D demo: one cube in 200³ cells of 0.01 m from (−1, −1, −1).
    SmallDemo,
    /// GPMP2's 3D scene of the WAM examples: a desk (top and four legs) and a shelf (three panels,
    /// four boards), 300³ cells of 0.01 m from (−1.5, −1.5, −1.5).
    WAMDeskDataset,
    /// CLAMP's box-closing environment (see the module documentation).
    ClampBoxClosing,
}

/// An occupancy map with its placement.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetMap {
    /// The occupied cells.
    pub map: OccupancyGrid,
    /// 2 or 3 entries.
    pub origin: Vec<f64>,
    /// The side of a cell, metres.
    pub cell_size: f64,
    /// 2 or 3.
    pub dim: usize,
    /// The obstacles as solids, axis-aligned boxes (lower, upper corner; z unused in 2D): each
    /// `add_obstacle` block as the union of its occupied cells, a cell reaching half a cell
    /// beyond its node on every side. This is what `clamp check` tests exactly with FCL.
    pub boxes: Vec<(Vector3<f64>, Vector3<f64>)>,
}

/// A MATLAB-style map that grows when written past its end. Indices here are 1-based (x, y, z).
struct MatlabMap {
    dims: [usize; 3],
    cells: Vec<bool>,
    /// Every `add_obstacle` block, 1-based inclusive (lo, hi) cell indices.
    blocks: Vec<([i64; 3], [i64; 3])>,
}

impl MatlabMap {
    fn new(dims: [usize; 3]) -> Self {
        MatlabMap {
            dims,
            cells: vec![false; dims[0] * dims[1] * dims[2]],
            blocks: Vec::new(),
        }
    }

    fn grow_to(&mut self, want: [usize; 3]) {
        let new = [
            self.dims[0].max(want[0]),
            self.dims[1].max(want[1]),
            self.dims[2].max(want[2]),
        ];
        if new == self.dims {
            return;
        }
        let mut cells = vec![false; new[0] * new[1] * new[2]];
        for k in 0..self.dims[2] {
            for j in 0..self.dims[1] {
                for i in 0..self.dims[0] {
                    cells[i + new[0] * (j + new[1] * k)] =
                        self.cells[i + self.dims[0] * (j + self.dims[1] * k)];
                }
            }
        }
        self.dims = new;
        self.cells = cells;
    }

    /// GPMP2's `add_obstacle`, axes in (x, y, z) order, 1-based centre, size in cells.
    fn add_obstacle(&mut self, center: [i64; 3], size: [i64; 3]) {
        let half: Vec<i64> = size.iter().map(|s| (s - 1).div_euclid(2)).collect();
        let lo: Vec<i64> = (0..3).map(|a| center[a] - half[a]).collect();
        let hi: Vec<i64> = (0..3).map(|a| center[a] + half[a]).collect();
        // MATLAB would refuse indices below 1; none of the datasets has any.
        debug_assert!(lo.iter().all(|&l| l >= 1));
        self.blocks
            .push(([lo[0], lo[1], lo[2]], [hi[0], hi[1], hi[2]]));
        self.grow_to([hi[0] as usize, hi[1] as usize, hi[2] as usize]);
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    let idx = (i - 1) as usize
                        + self.dims[0] * ((j - 1) as usize + self.dims[1] * (k - 1) as usize);
                    self.cells[idx] = true;
                }
            }
        }
    }

    /// A 2D obstacle given as GPMP2 gives it: centre (row, col), size (rows, cols).
    fn add_obstacle_2d(&mut self, center_rc: [i64; 2], size_rc: [i64; 2]) {
        self.add_obstacle([center_rc[1], center_rc[0], 1], [size_rc[1], size_rc[0], 1]);
    }
}

/// `x / cell` for the world-specified datasets; GPMP2's values are whole numbers of cells
/// (MATLAB would refuse fractional indices), and so are these after rounding.
fn cells(x: f64, cell: f64) -> i64 {
    let v = x / cell;
    debug_assert!(
        (v - v.round()).abs() < 1e-6,
        "{x} / {cell} is not a whole number"
    );
    v.round() as i64
}

impl Dataset {
    /// Every dataset, in the order the error for an unknown name lists them.
    pub const ALL: [Dataset; 7] = [
        Dataset::OneObstacleDataset,
        Dataset::TwoObstaclesDataset,
        Dataset::MultiObstacleDataset,
        Dataset::MobileMap1,
        Dataset::SmallDemo,
        Dataset::WAMDeskDataset,
        Dataset::ClampBoxClosing,
    ];

    /// GPMP2's name for the dataset.
    pub fn name(&self) -> &'static str {
        match self {
            Dataset::OneObstacleDataset => "OneObstacleDataset",
            Dataset::TwoObstaclesDataset => "TwoObstaclesDataset",
            Dataset::MultiObstacleDataset => "MultiObstacleDataset",
            Dataset::MobileMap1 => "MobileMap1",
            Dataset::SmallDemo => "SmallDemo",
            Dataset::WAMDeskDataset => "WAMDeskDataset",
            Dataset::ClampBoxClosing => "ClampBoxClosing",
        }
    }

    /// The dataset of that name (GPMP2's spelling, case-insensitive).
    pub fn from_name(name: &str) -> Result<Dataset, SceneError> {
        Dataset::ALL
            .into_iter()
            .find(|d| d.name().eq_ignore_ascii_case(name))
            .ok_or_else(|| SceneError::UnknownDataset {
                name: name.to_string(),
                known: Dataset::ALL.map(|d| d.name()).join(", "),
            })
    }

    /// 2 or 3.
    pub fn dim(&self) -> usize {
        match self {
            Dataset::OneObstacleDataset
            | Dataset::TwoObstaclesDataset
            | Dataset::MultiObstacleDataset
            | Dataset::MobileMap1 => 2,
            _ => 3,
        }
    }

    /// The occupancy map, exactly as GPMP2 builds it.
    pub fn map(&self) -> DatasetMap {
        let planar = |cols: usize, rows: usize, origin: [f64; 2], cell: f64| {
            (MatlabMap::new([cols, rows, 1]), origin.to_vec(), cell)
        };
        // The exact solid where the map is sampled from one (CLAMP's box); else the blocks.
        let mut solid: Option<(Vector3<f64>, Vector3<f64>)> = None;
        let (m, origin, cell) = match self {
            Dataset::OneObstacleDataset => {
                let (mut m, o, c) = planar(300, 300, [-1.0, -1.0], 0.01);
                m.add_obstacle_2d([190, 160], [60, 80]);
                (m, o, c)
            }
            Dataset::TwoObstaclesDataset => {
                let (mut m, o, c) = planar(300, 300, [-1.0, -1.0], 0.01);
                m.add_obstacle_2d([200, 200], [80, 100]);
                m.add_obstacle_2d([160, 80], [30, 80]);
                (m, o, c)
            }
            Dataset::MultiObstacleDataset | Dataset::MobileMap1 => {
                let (cols, rows, origin, cell, boxes): (usize, usize, [f64; 2], f64, &[[f64; 4]]) =
                    if *self == Dataset::MultiObstacleDataset {
                        (
                            400,
                            300,
                            [-20.0, -10.0],
                            0.1,
                            &[
                                [12.0, 10.0, 5.0, 7.0],
                                [-7.0, 10.0, 10.0, 7.0],
                                [0.0, -5.0, 10.0, 5.0],
                            ],
                        )
                    } else {
                        (
                            500,
                            500,
                            [-5.0, -5.0],
                            0.01,
                            &[
                                [0.0, 0.0, 1.0, 5.0],
                                [0.0, 4.5, 10.0, 1.0],
                                [0.0, -4.5, 10.0, 1.0],
                                [4.5, 0.0, 1.0, 10.0],
                                [-4.5, 0.0, 1.0, 10.0],
                            ],
                        )
                    };
                let (mut m, o, c) = planar(cols, rows, origin, cell);
                for &[x, y, w, h] in boxes {
                    let center = [cells(y - origin[1], cell), cells(x - origin[0], cell)];
                    let size = [cells(h, cell), cells(w, cell)];
                    m.add_obstacle_2d(center, size);
                }
                (m, o, c)
            }
            Dataset::SmallDemo => {
                let mut m = MatlabMap::new([200, 200, 200]);
                m.add_obstacle([150, 150, 150], [20, 20, 20]);
                (m, vec![-1.0; 3], 0.01)
            }
            Dataset::WAMDeskDataset => {
                let mut m = MatlabMap::new([300, 300, 300]);
                for (c, s) in [
                    ([170, 220, 130], [140, 60, 5]),
                    ([105, 195, 90], [10, 10, 80]),
                    ([235, 195, 90], [10, 10, 80]),
                    ([105, 245, 90], [10, 10, 80]),
                    ([235, 245, 90], [10, 10, 80]),
                    ([250, 190, 145], [60, 5, 190]),
                    ([250, 90, 145], [60, 5, 190]),
                    ([200, 190, 145], [40, 5, 190]),
                    ([250, 140, 240], [60, 100, 5]),
                    ([250, 140, 190], [60, 100, 5]),
                    ([250, 140, 140], [60, 100, 5]),
                    ([250, 140, 90], [60, 100, 5]),
                ] {
                    m.add_obstacle(c, s);
                }
                (m, vec![-1.5; 3], 0.01)
            }
            Dataset::ClampBoxClosing => {
                let (origin, cell, dims) = ([-1.0; 3], 0.01, [200usize; 3]);
                let obstacle = Primitive::cuboid(
                    Vector3::new(0.32, -0.32, 0.13),
                    Vector3::new(0.09, 0.06, 0.28),
                    [0.0; 3],
                );
                solid = Some(obstacle.bounds());
                let mut m = MatlabMap::new(dims);
                for k in 0..dims[2] {
                    for j in 0..dims[1] {
                        for i in 0..dims[0] {
                            let p = Vector3::new(origin[0], origin[1], origin[2])
                                + Vector3::new(i as f64, j as f64, k as f64) * cell;
                            if obstacle.signed_distance(&p) < -1e-6 * cell {
                                m.cells[i + dims[0] * (j + dims[1] * k)] = true;
                            }
                        }
                    }
                }
                (m, origin.to_vec(), cell)
            }
        };
        let dim = self.dim();
        let node = |i: i64, axis: usize| {
            let o = if axis < origin.len() {
                origin[axis]
            } else {
                0.0
            };
            o + (i - 1) as f64 * cell
        };
        let boxes = match solid {
            Some(b) => vec![b],
            None => m
                .blocks
                .iter()
                .map(|(lo, hi)| {
                    let corner = |idx: &[i64; 3], side: f64| {
                        Vector3::from_fn(|a, _| node(idx[a], a) + side * 0.5 * cell)
                    };
                    (corner(lo, -1.0), corner(hi, 1.0))
                })
                .collect(),
        };
        DatasetMap {
            map: OccupancyGrid::from_cells(m.dims, m.cells)
                .expect("MatlabMap keeps its cells and dims consistent"),
            origin,
            cell_size: cell,
            dim,
            boxes,
        }
    }

    /// The signed distance field GPMP2 makes from the map.
    pub fn field(&self, progress: &dyn Progress) -> Result<Field, SceneError> {
        self.map().field(progress)
    }
}

impl DatasetMap {
    /// The map's obstacles as a scene of boxes ([`DatasetMap::boxes`]) on the map's grid.
    pub fn scene(&self) -> Scene {
        let (d, o) = (self.map.dims(), &self.origin);
        let dims = if self.dim == 2 {
            vec![d[0], d[1]]
        } else {
            d.to_vec()
        };
        let grid = Grid {
            origin: o.clone(),
            cell_size: self.cell_size,
            dims,
        };
        let mut scene = Scene {
            dim: self.dim,
            grid: Some(grid),
            method: FieldMethod::Occupancy,
            obstacles: Vec::new(),
            obstacles_2d: Vec::new(),
        };
        for (lo, hi) in &self.boxes {
            let (center, size) = ((lo + hi) / 2.0, hi - lo);
            if self.dim == 2 {
                scene
                    .obstacles_2d
                    .push(Primitive2::rectangle(center.xy(), size.xy(), 0.0));
            } else {
                scene.obstacles.push(Obstacle::Primitive(Primitive::cuboid(
                    center, size, [0.0; 3],
                )));
            }
        }
        scene
    }

    /// The signed distance field of this map by GPMP2's rule, placed at its origin.
    pub fn field(&self, progress: &dyn Progress) -> Result<Field, SceneError> {
        let data = self.map.signed_distance(self.cell_size, progress);
        let (d, o) = (self.map.dims(), &self.origin);
        Ok(if self.dim == 2 {
            Field::Planar(PlanarSdf::new(
                Vector2::new(o[0], o[1]),
                self.cell_size,
                [d[0], d[1]],
                data,
            )?)
        } else {
            Field::Spatial(SignedDistanceField::new(
                Vector3::new(o[0], o[1], o[2]),
                self.cell_size,
                d,
                data,
            )?)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_known_ones() {
        for d in Dataset::ALL {
            assert_eq!(Dataset::from_name(d.name()).unwrap(), d);
        }
        let err = Dataset::from_name("WAMDesk").unwrap_err().to_string();
        assert!(err.contains("WAMDesk") && err.contains("WAMDeskDataset"));
    }

    #[test]
    fn planar_maps_have_gpmp2_extents() {
        let one = Dataset::OneObstacleDataset.map();
        assert_eq!(one.map.dims(), [300, 300, 1]);
        // Rows 161..219 (y) and columns 121..199 (x), 1-based: 59 x 79 cells.
        assert_eq!(one.map.occupied_count(), 59 * 79);
        assert!(one.map.get(120, 160, 0) && !one.map.get(119, 160, 0) && !one.map.get(120, 159, 0));
        let multi = Dataset::MultiObstacleDataset.map();
        assert_eq!(multi.map.dims(), [400, 300, 1]);
        assert_eq!(multi.map.occupied_count(), 69 * 49 + 69 * 99 + 49 * 99);
        let mobile = Dataset::MobileMap1.map();
        assert_eq!(mobile.map.dims(), [999, 999, 1]);
    }
}
