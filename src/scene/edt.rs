//! Exact signed Euclidean distance transforms of occupancy grids, in linear time.
//!
//! The squared distance transform is separable: a 1D transform along z, then the lower envelope
//! of parabolas along y and along x (Felzenszwalb & Huttenlocher, "Distance Transforms of
//! Sampled Functions", 2012). Each pass is O(n) per line and runs in parallel. Squared distances
//! are integers (in cells²) held exactly in f64, so every value is exact.
//!
//! The signed field follows GPMP2 (`signedDistanceField3D.m`):
//! `field = (EDT(to the nearest occupied cell) − EDT(to the nearest free cell)) · cell_size`,
//! so occupied cells are ≤ −cell_size and free cells ≥ +cell_size. A map with no occupied cell
//! is the constant 1000 (as GPMP2); a map with no free cell is the constant −1000 (GPMP2's
//! MATLAB gives +1000 there, which would call a solid block free).

use crate::progress::Progress;
use rayon::prelude::*;

/// The value GPMP2 gives every node of a map without obstacles.
pub const EMPTY_MAP_DISTANCE: f64 = 1000.0;

/// An occupancy grid with x fastest, then y, then z (`nz = 1` for a 2D map).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OccupancyGrid {
    dims: [usize; 3],
    cells: Vec<bool>,
}

impl OccupancyGrid {
    /// An all-free grid of `dims` cells (use `nz = 1` for 2D).
    pub fn new(dims: [usize; 3]) -> Self {
        OccupancyGrid {
            dims,
            cells: vec![false; dims[0] * dims[1] * dims[2]],
        }
    }

    /// From evidence values: occupied where the value is > 0.75 (GPMP2's rule); `None` when
    /// the length does not match `dims`.
    pub fn from_values(dims: [usize; 3], values: &[f64]) -> Option<Self> {
        (values.len() == dims[0] * dims[1] * dims[2]).then(|| OccupancyGrid {
            dims,
            cells: values.iter().map(|&v| v > 0.75).collect(),
        })
    }

    /// From occupied flags; `None` when the length does not match `dims`.
    pub fn from_cells(dims: [usize; 3], cells: Vec<bool>) -> Option<Self> {
        (cells.len() == dims[0] * dims[1] * dims[2]).then_some(OccupancyGrid { dims, cells })
    }

    /// Cells per axis, [nx, ny, nz].
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
    /// The occupied flags, x fastest, then y, then z.
    pub fn cells(&self) -> &[bool] {
        &self.cells
    }
    /// Whether cell (i, j, k) is occupied (0-based; panics outside the grid).
    pub fn get(&self, i: usize, j: usize, k: usize) -> bool {
        self.cells[i + self.dims[0] * (j + self.dims[1] * k)]
    }
    /// Marks cell (i, j, k) occupied or free (0-based; panics outside the grid).
    pub fn set(&mut self, i: usize, j: usize, k: usize, occupied: bool) {
        let idx = i + self.dims[0] * (j + self.dims[1] * k);
        self.cells[idx] = occupied;
    }

    /// Marks the cells lo..=hi (0-based, inclusive, per axis) occupied, cut to the grid.
    pub fn fill_box(&mut self, lo: [i64; 3], hi: [i64; 3]) {
        let range = |a: usize| {
            let l = lo[a].max(0);
            let h = hi[a].min(self.dims[a] as i64 - 1);
            (l, h)
        };
        let (rx, ry, rz) = (range(0), range(1), range(2));
        if rx.0 > rx.1 || ry.0 > ry.1 || rz.0 > rz.1 {
            return;
        }
        for k in rz.0..=rz.1 {
            for j in ry.0..=ry.1 {
                let row = (j as usize + self.dims[1] * k as usize) * self.dims[0];
                self.cells[row + rx.0 as usize..=row + rx.1 as usize].fill(true);
            }
        }
    }

    /// The number of occupied cells.
    pub fn occupied_count(&self) -> usize {
        self.cells.iter().filter(|&&c| c).count()
    }

    /// GPMP2's signed distance field of this map in metres (see the module docs), x fastest.
    ///
    /// The distance to the nearest free cell is zero outside the obstacles, so it is computed
    /// only in the occupied cells' bounding box grown by one cell: any free cell outside that
    /// box is at least as far from an occupied cell as its projection onto the box's free
    /// boundary layer, so the restriction is exact.
    pub fn signed_distance(&self, cell_size: f64, progress: &dyn Progress) -> Vec<f64> {
        let occupied = self.occupied_count();
        if occupied == 0 {
            return vec![EMPTY_MAP_DISTANCE; self.cells.len()];
        }
        if occupied == self.cells.len() {
            return vec![-EMPTY_MAP_DISTANCE; self.cells.len()];
        }
        let [nx, ny, _] = self.dims;
        let (lo, hi) = self.occupied_bounds();
        let lo: Vec<usize> = (0..3).map(|a| lo[a].saturating_sub(1)).collect();
        let hi: Vec<usize> = (0..3).map(|a| (hi[a] + 1).min(self.dims[a] - 1)).collect();
        let sub_dims = [hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1];
        let mut sub = Vec::with_capacity(sub_dims.iter().product());
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                let row = (j + ny * k) * nx;
                sub.extend_from_slice(&self.cells[row + lo[0]..=row + hi[0]]);
            }
        }
        progress.set_length(work_units(self.dims) + work_units(sub_dims));
        let (mut field, to_free) = rayon::join(
            || squared_distance_transform(&self.cells, self.dims, true, progress),
            || squared_distance_transform(&sub, sub_dims, false, progress),
        );
        field
            .par_chunks_mut(nx * ny)
            .enumerate()
            .for_each(|(k, slab)| {
                for v in slab.iter_mut() {
                    *v = v.sqrt() * cell_size;
                }
                if k < lo[2] || k > hi[2] {
                    return;
                }
                for j in lo[1]..=hi[1] {
                    let sub_row = ((j - lo[1]) + sub_dims[1] * (k - lo[2])) * sub_dims[0];
                    for i in lo[0]..=hi[0] {
                        let b = to_free[sub_row + i - lo[0]];
                        if b > 0.0 {
                            // An occupied cell: (EDT(occupied) − EDT(free)) · cell with EDT(occupied) = 0.
                            slab[i + nx * j] = -b.sqrt() * cell_size;
                        }
                    }
                }
            });
        field
    }

    /// Smallest and largest index of an occupied cell on each axis (some cell is occupied).
    fn occupied_bounds(&self) -> ([usize; 3], [usize; 3]) {
        let [nx, ny, _] = self.dims;
        let mut lo = [usize::MAX; 3];
        let mut hi = [0usize; 3];
        for (idx, _) in self.cells.iter().enumerate().filter(|(_, c)| **c) {
            let p = [idx % nx, (idx / nx) % ny, idx / (nx * ny)];
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        (lo, hi)
    }
}

fn work_units(dims: [usize; 3]) -> u64 {
    dims[2] as u64
}

/// Elements per parallel task in the slab-wide z sweeps.
const SWEEP_CHUNK: usize = 8192;

/// Squared Euclidean distance (in cells²) from every cell to the nearest cell whose flag equals
/// `site`; `f64::INFINITY` everywhere when there is none. `dims = [nx, ny, nz]`, x fastest.
///
/// Pass 1 is the exact 1D distance along z, as forward and backward sweeps over whole z slabs
/// (each slab depends on its neighbour, the cells of a slab are independent); passes 2 (y) and 3
/// (x) are lower envelopes of parabolas inside each z slab, so slabs run in parallel and no
/// pass needs memory beyond the output.
pub fn squared_distance_transform(
    cells: &[bool],
    dims: [usize; 3],
    site: bool,
    progress: &dyn Progress,
) -> Vec<f64> {
    let [nx, ny, nz] = dims;
    assert_eq!(
        cells.len(),
        nx * ny * nz,
        "occupancy length does not match dims"
    );
    if cells.is_empty() {
        return Vec::new();
    }
    let slab = nx * ny;
    let mut out = vec![0.0; cells.len()];

    // Pass 1 (z): linear distance in cells to the nearest site in the same z line.
    out[..slab]
        .par_chunks_mut(SWEEP_CHUNK)
        .zip(cells[..slab].par_chunks(SWEEP_CHUNK))
        .for_each(|(o, c)| {
            for (o, &c) in o.iter_mut().zip(c) {
                *o = if c == site { 0.0 } else { f64::INFINITY };
            }
        });
    for z in 1..nz {
        let (done, rest) = out.split_at_mut(z * slab);
        let prev = &done[(z - 1) * slab..];
        rest[..slab]
            .par_chunks_mut(SWEEP_CHUNK)
            .zip(prev.par_chunks(SWEEP_CHUNK))
            .zip(cells[z * slab..(z + 1) * slab].par_chunks(SWEEP_CHUNK))
            .for_each(|((o, p), c)| {
                for ((o, &p), &c) in o.iter_mut().zip(p).zip(c) {
                    *o = if c == site { 0.0 } else { p + 1.0 };
                }
            });
    }
    for z in (0..nz.saturating_sub(1)).rev() {
        let (lower, upper) = out.split_at_mut((z + 1) * slab);
        let next = &upper[..slab];
        lower[z * slab..]
            .par_chunks_mut(SWEEP_CHUNK)
            .zip(next.par_chunks(SWEEP_CHUNK))
            .for_each(|(o, n)| {
                for (o, &n) in o.iter_mut().zip(n) {
                    let d = n + 1.0;
                    if d < *o {
                        *o = d;
                    }
                }
            });
    }

    // Passes 2 (y) and 3 (x) inside each z slab.
    out.par_chunks_mut(slab).for_each(|o| {
        let mut env = Envelope::new(nx.max(ny));
        let mut column = vec![0.0; ny];
        let mut result = vec![0.0; nx.max(ny)];
        for x in 0..nx {
            for y in 0..ny {
                let d = o[x + nx * y];
                column[y] = d * d;
            }
            env.transform(&column, &mut result[..ny]);
            for y in 0..ny {
                o[x + nx * y] = result[y];
            }
        }
        for row in o.chunks_mut(nx) {
            env.transform(row, &mut result[..nx]);
            row.copy_from_slice(&result[..nx]);
        }
        progress.inc(1);
    });
    out
}

/// Scratch space for the lower envelope of parabolas q ↦ (q − v)² + f(v).
struct Envelope {
    v: Vec<usize>,
    z: Vec<f64>,
}

impl Envelope {
    fn new(n: usize) -> Self {
        Envelope {
            v: vec![0; n],
            z: vec![0.0; n + 1],
        }
    }

    fn transform(&mut self, f: &[f64], d: &mut [f64]) {
        let n = f.len();
        let Some(first) = f.iter().position(|x| x.is_finite()) else {
            d.fill(f64::INFINITY);
            return;
        };
        let (v, z) = (&mut self.v, &mut self.z);
        let mut k = 0usize;
        v[0] = first;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in first + 1..n {
            if !f[q].is_finite() {
                continue;
            }
            let fq = f[q] + (q * q) as f64;
            let mut s;
            loop {
                let vk = v[k];
                s = (fq - (f[vk] + (vk * vk) as f64)) / (2.0 * (q as f64 - vk as f64));
                if s <= z[k] {
                    k -= 1;
                } else {
                    break;
                }
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
        }
        let mut k = 0usize;
        for (q, dq) in d.iter_mut().enumerate().take(n) {
            while z[k + 1] < q as f64 {
                k += 1;
            }
            let dv = q as f64 - v[k] as f64;
            *dq = dv * dv + f[v[k]];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> u64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            self.0 >> 33
        }

        /// A random occupancy grid for the comparisons with brute force: `min` plus up to
        /// `spread - 1` nodes on each axis (one layer when `flat`), its cells occupied with a
        /// chance drawn from 1 % to `max_percent` %.
        fn grid(
            &mut self,
            min: usize,
            spread: [u64; 3],
            flat: bool,
            max_percent: u64,
        ) -> ([usize; 3], Vec<bool>) {
            let mut axis = |s: u64| min + (self.next() % s) as usize;
            let dims = [
                axis(spread[0]),
                axis(spread[1]),
                if flat { 1 } else { axis(spread[2]) },
            ];
            let density = 1 + self.next() % max_percent;
            let cells = (0..dims.iter().product::<usize>())
                .map(|_| self.next() % 100 < density)
                .collect();
            (dims, cells)
        }
    }

    fn brute_force(cells: &[bool], dims: [usize; 3], site: bool) -> Vec<f64> {
        let [nx, ny, nz] = dims;
        let mut out = vec![f64::INFINITY; cells.len()];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let mut best = f64::INFINITY;
                    for c in 0..nz {
                        for b in 0..ny {
                            for a in 0..nx {
                                if cells[a + nx * (b + ny * c)] == site {
                                    let d = (i as f64 - a as f64).powi(2)
                                        + (j as f64 - b as f64).powi(2)
                                        + (k as f64 - c as f64).powi(2);
                                    best = best.min(d);
                                }
                            }
                        }
                    }
                    out[i + nx * (j + ny * k)] = best;
                }
            }
        }
        out
    }

    #[test]
    fn squared_edt_equals_brute_force_on_random_grids() {
        let mut rng = Lcg(42);
        let hidden = crate::progress::Silent;
        for trial in 0..60 {
            let (dims, cells) = rng.grid(1, [9, 8, 7], trial % 3 == 0, 20);
            for site in [true, false] {
                let fast = squared_distance_transform(&cells, dims, site, &hidden);
                let slow = brute_force(&cells, dims, site);
                assert_eq!(fast, slow, "dims {dims:?} site {site} trial {trial}");
            }
        }
    }

    #[test]
    fn signed_field_equals_the_full_grid_formula_on_random_maps() {
        // The free-cell transform runs on the obstacles' bounding box only; that must not
        // change a single bit of GPMP2's (EDT(occupied) − EDT(free)) · cell.
        let mut rng = Lcg(7);
        let hidden = crate::progress::Silent;
        for trial in 0..80 {
            let (dims, cells) = rng.grid(2, [12, 9, 8], trial % 4 == 0, 40);
            let map = OccupancyGrid::from_cells(dims, cells.clone()).unwrap();
            if map.occupied_count() == 0 || map.occupied_count() == cells.len() {
                continue;
            }
            let a = brute_force(&cells, dims, true);
            let b = brute_force(&cells, dims, false);
            let expected: Vec<f64> = a
                .iter()
                .zip(&b)
                .map(|(a, b)| (a.sqrt() - b.sqrt()) * 0.05)
                .collect();
            assert_eq!(
                map.signed_distance(0.05, &hidden),
                expected,
                "dims {dims:?} trial {trial}"
            );
        }
    }

    #[test]
    fn signed_field_follows_gpmp2_rule_and_constant_cases() {
        let hidden = crate::progress::Silent;
        let mut g = OccupancyGrid::new([5, 4, 3]);
        assert!(g.signed_distance(0.1, &hidden).iter().all(|&v| v == 1000.0));
        g.fill_box([1, 1, 1], [2, 2, 1]);
        let f = g.signed_distance(0.1, &hidden);
        // An occupied cell next to free ones is −1 cell, a free neighbour +1 cell.
        assert!((f[1 + 5 * (1 + 4)] + 0.1).abs() < 1e-15);
        assert!((f[4 + 5 * (1 + 4)] - 0.2).abs() < 1e-15);
        assert!(f.iter().all(|&v| v.abs() >= 0.1 - 1e-15));
        let full = OccupancyGrid::from_cells([2, 2, 1], vec![true; 4]).unwrap();
        assert!(full
            .signed_distance(0.1, &hidden)
            .iter()
            .all(|&v| v == -1000.0));
    }
}
