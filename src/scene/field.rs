//! Signed distance fields on regular grids, queried as GPMP2 queries them.
//!
//! Node (i, j, k), 0-based, sits at `origin + (i, j, k)·cell_size`, i along x, j along y, k along
//! z; values are stored x fastest, then y, then z (`data[i + nx·(j + ny·k)]`). A query is the
//! trilinear (bilinear in 2D) interpolant of the surrounding nodes and its gradient is the
//! analytic gradient of that interpolant. The arithmetic repeats `cpp/obstacle/*.cpp` operation
//! for operation (GPMP2's term order), so the two implementations agree to the last bit.
//!
//! Outside the grid (any coordinate outside `[origin, origin + (n − 1)·cell_size]`, or NaN):
//! - [`SignedDistanceField::signed_distance`] and friends return [`OutOfRange`] (GPMP2 throws);
//! - [`SignedDistanceField::query`] returns the value and gradient of the field extended
//!   constantly along the outward normals of the grid box — the point is clamped into the box
//!   (NaN to the lower face) and the gradient components along clamped axes are zero — with
//!   `in_range == false`, and increments the field's out-of-range counter. An obstacle factor
//!   applies GPMP2's rule (zero cost, zero Jacobian) when `in_range` is false; the solution
//!   reports the counter.
//!
//! A query exactly on an upper face uses the last cell (GPMP2 would read past its data there).
//!
//! Each field also keeps a lower bound of itself over blocks of 8³ cells (`BlockBounds`, built
//! with the field), so that [`SignedDistanceField::query_distance_below`] can tell that a point is
//! farther than some limit from every obstacle without reading the grid: most of an obstacle
//! factor's spheres are, and for a large grid the eight nodes of a query are cache misses.

use super::SceneError;
use nalgebra::{SVector, Vector2, Vector3};
use std::sync::atomic::{AtomicU64, Ordering};

/// The result of a non-panicking query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdfQuery<const D: usize> {
    /// Interpolated signed distance in metres (negative inside obstacles).
    pub distance: f64,
    /// Gradient of the interpolant, (∂/∂x, ∂/∂y[, ∂/∂z]).
    pub gradient: SVector<f64, D>,
    /// False when the point was outside the grid (then see the module docs for the value).
    pub in_range: bool,
}

/// What [`SignedDistanceField::query_distance_below`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceBelow {
    /// d(p), unless a bound showed it above the limit without reading the grid.
    pub distance: Option<f64>,
    /// A lower bound of d(p): the distance itself when it was computed.
    pub lower_bound: f64,
    /// False when the point was outside the grid (then see the module docs for the value).
    pub in_range: bool,
}

/// A GPMP2-style query outside the grid (GPMP2's `SDFQueryOutOfRange`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("Querying SDF out of range")]
pub struct OutOfRange;

/// Lower node of the cell for fractional index `t` on an axis of `n ≥ 2` nodes: ⌊t⌋ kept in
/// [0, n − 2] (NaN → 0), as `lowerNode` in the C++.
#[inline]
fn lower_node(t: f64, n: usize) -> usize {
    // Truncation is ⌊t⌋ for t ≥ 0, and below 0 (or NaN) the node is 0 either way. `floor` is a
    // libm call on baseline x86-64, a fifth of the time of a query.
    if !(t >= 0.0) {
        0
    } else {
        (t as usize).min(n - 2)
    }
}

/// Clamps `x` into [lo, hi] (NaN → lo) and says whether it moved, as `clampAxis` in the C++.
#[inline]
fn clamp_axis(x: f64, lo: f64, hi: f64) -> (f64, bool) {
    if !(x >= lo) {
        (lo, true)
    } else if x > hi {
        (hi, true)
    } else {
        (x, false)
    }
}

fn validate_grid(
    what: &str,
    origin: &[f64],
    cell_size: f64,
    dims: &[usize],
    data: &[f64],
) -> Result<(), SceneError> {
    if origin.iter().any(|v| !v.is_finite()) {
        return Err(SceneError::InvalidGrid(format!(
            "{what}: origin {origin:?} is not finite"
        )));
    }
    if !(cell_size > 0.0) || !cell_size.is_finite() {
        return Err(SceneError::InvalidGrid(format!(
            "{what}: cell size {cell_size} is not a positive finite number"
        )));
    }
    if dims.iter().any(|&n| n < 2) {
        return Err(SceneError::InvalidGrid(format!(
            "{what}: grid {dims:?} needs at least 2 nodes per axis"
        )));
    }
    let count = dims
        .iter()
        .try_fold(1usize, |acc, &n| acc.checked_mul(n))
        .ok_or_else(|| SceneError::InvalidGrid(format!("{what}: grid {dims:?} is too large")))?;
    if data.len() != count {
        return Err(SceneError::InvalidGrid(format!(
            "{what}: {} values for a grid of {dims:?} ({count} nodes)",
            data.len()
        )));
    }
    if let Some((i, v)) = data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SceneError::InvalidGrid(format!(
            "{what}: value {v} at flat index {i} is not finite"
        )));
    }
    Ok(())
}

/// max(m, v) for the finite values of a validated grid; unlike `f64::max` (which must handle
/// NaN) it vectorises, and these folds run over every node of a 27 M-node grid.
#[inline]
fn larger(m: f64, v: f64) -> f64 {
    if v > m {
        v
    } else {
        m
    }
}

/// Cells per axis of a [`BlockBounds`] block: 8³ cells of a 300³ grid leave 38³ bounds (440 kB,
/// about one core's L2), where the grid itself (216 MB) is read from memory.
const BOUND_BLOCK: usize = 8;

/// A lower bound of the interpolated field over each block of `BOUND_BLOCK` cells per axis, so
/// that a query that only needs to know whether d(p) ≤ some limit (an obstacle hinge) can often
/// answer from a small grid that stays in cache instead of the eight nodes of the big one.
///
/// Inside a cell the interpolant is a convex combination of the cell's corner nodes, so it is at
/// least their minimum, and so at least the minimum over the nodes of the block holding the cell.
/// Rounding can take the computed interpolant below that minimum by a few ulps of the largest
/// value (a weight can come out at −1e-16 on an upper face), so the stored bound is lowered by
/// `1e-9 · (1 + max |value|)`, far more than rounding can reach: a skipped query is always one
/// whose computed distance is above the limit, and the hinge is exactly 0 either way.
#[derive(Clone, Debug)]
struct BlockBounds {
    /// Blocks per axis, x fastest.
    dims: Vec<usize>,
    /// Minimum node value of each block minus the slack.
    bounds: Vec<f64>,
}

impl BlockBounds {
    /// `dims` are the grid's node counts (each ≥ 2), x fastest, as `data` is stored.
    fn new(dims: &[usize], data: &[f64]) -> Self {
        // Block b of an axis of n nodes covers nodes bB..=min((b+1)B, n−1), the nodes of its
        // cells. The grid itself is read once, row by row along x (contiguous); the other axes
        // then reduce the much smaller result, whole rows at a time.
        let min = |m: f64, v: f64| if v < m { v } else { m };
        let span = |b: usize, n: usize| b * BOUND_BLOCK..=((b + 1) * BOUND_BLOCK).min(n - 1);
        let mut shape = dims.to_vec();
        let blocks = (dims[0] - 1).div_ceil(BOUND_BLOCK);
        let mut values = Vec::with_capacity(data.len() / dims[0] * blocks);
        let mut largest = 0.0f64;
        for row in data.chunks_exact(dims[0]) {
            for b in 0..blocks {
                values.push(
                    row[span(b, dims[0])]
                        .iter()
                        .fold(f64::INFINITY, |m, &v| min(m, v)),
                );
            }
            largest = row.iter().fold(largest, |m, v| larger(m, v.abs()));
        }
        shape[0] = blocks;
        for axis in 1..dims.len() {
            let n = shape[axis];
            let blocks = (n - 1).div_ceil(BOUND_BLOCK);
            let inner: usize = shape[..axis].iter().product();
            let outer: usize = shape[axis + 1..].iter().product();
            let mut reduced = vec![f64::INFINITY; inner * blocks * outer];
            for o in 0..outer {
                for b in 0..blocks {
                    let dst = &mut reduced[inner * (b + blocks * o)..][..inner];
                    for t in span(b, n) {
                        let src = &values[inner * (t + n * o)..][..inner];
                        for (d, &v) in dst.iter_mut().zip(src) {
                            *d = min(*d, v);
                        }
                    }
                }
            }
            shape[axis] = blocks;
            values = reduced;
        }
        let slack = 1e-9 * (1.0 + largest);
        for v in &mut values {
            *v -= slack;
        }
        Self {
            dims: shape,
            bounds: values,
        }
    }

    /// The bound of the block holding the cell whose lower node is `lower` (x first).
    #[inline]
    fn at(&self, lower: &[usize]) -> f64 {
        let mut index = 0;
        for (axis, &l) in lower.iter().enumerate().rev() {
            index = index * self.dims[axis] + l / BOUND_BLOCK;
        }
        self.bounds[index]
    }
}

/// How fast the interpolated field can change along each axis, to bound d(p) near a point where
/// a lower bound is known without reading the grid at p.
///
/// Along an axis-aligned segment the interpolant is piecewise linear with slopes that are convex
/// combinations of the differences of neighbouring nodes along that axis over the cell size, so
/// |d(p) − d(p')| ≤ Σ_a L_a |p_a − p'_a| with L_a the largest such difference along axis a, for
/// p, p' in the grid box (the path axis by axis stays in the box). Rounding moves the computed
/// interpolant and its fractional index by a few ulps of the values and of the grid's extent;
/// `slack`, 1e-9 · (1 + max |value| + Σ_a L_a · extent_a), covers both many times over.
#[derive(Clone, Debug)]
struct Lipschitz {
    per_axis: Vec<f64>,
    slack: f64,
}

impl Lipschitz {
    /// `dims` are the node counts, x fastest, as `data` is stored.
    fn new(dims: &[usize], data: &[f64], cell_size: f64) -> Self {
        // One pass, row by row along x: each row against itself shifted by one node (x), the
        // next row (y) and the row one layer up (z), which are still in cache.
        let nx = dims[0];
        let ny = dims[1];
        let layer = nx * ny;
        let mut largest = [0.0f64; 3];
        let mut largest_value = 0.0f64;
        let differences = |m: f64, a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .fold(m, |m, (x, y)| larger(m, (y - x).abs()))
        };
        for (r, row) in data.chunks_exact(nx).enumerate() {
            let start = r * nx;
            largest[0] = differences(largest[0], &row[..nx - 1], &row[1..]);
            if (r + 1) % ny != 0 {
                largest[1] = differences(largest[1], row, &data[start + nx..start + 2 * nx]);
            }
            if start + layer < data.len() {
                largest[2] = differences(largest[2], row, &data[start + layer..][..nx]);
            }
            largest_value = row.iter().fold(largest_value, |m, v| larger(m, v.abs()));
        }
        let per_axis: Vec<f64> = largest[..dims.len()]
            .iter()
            .map(|l| l / cell_size)
            .collect();
        let extent: f64 = dims
            .iter()
            .zip(&per_axis)
            .map(|(&n, l)| l * (n - 1) as f64 * cell_size)
            .sum();
        Self {
            per_axis,
            slack: 1e-9 * (1.0 + largest_value + extent),
        }
    }

    /// A lower bound of d(p) given `known` ≤ d(anchor), both points in the grid box.
    #[inline]
    fn bound(&self, anchor: &[f64], known: f64, p: &[f64]) -> f64 {
        let mut change = 0.0;
        for ((l, a), x) in self.per_axis.iter().zip(anchor).zip(p) {
            change += l * (x - a).abs();
        }
        known - change - self.slack
    }
}

/// A 3D signed distance field (the twin of C++ `clamp::SignedDistanceField`). Immutable after
/// construction apart from its out-of-range counter; share it with `Arc`.
pub struct SignedDistanceField {
    origin: Vector3<f64>,
    cell_size: f64,
    dims: [usize; 3],
    data: Vec<f64>,
    /// `origin + (n − 1)·cell_size`, formed once: every query clamps against it.
    upper: Vector3<f64>,
    bounds: BlockBounds,
    lipschitz: Lipschitz,
    out_of_range: AtomicU64,
    /// The C++ twin, made on first use by the GTSAM backend and then shared by every graph
    /// built on this field, so a 216 MB grid is copied once rather than once per solve. The
    /// grid never changes after construction, so the twin never goes stale.
    #[cfg(feature = "gtsam")]
    cpp_twin: std::sync::OnceLock<super::cpp::CppSignedDistanceField>,
}

impl Clone for SignedDistanceField {
    /// A copy of the grid with its own counter (starting at the original's count).
    fn clone(&self) -> Self {
        SignedDistanceField {
            origin: self.origin,
            cell_size: self.cell_size,
            dims: self.dims,
            data: self.data.clone(),
            upper: self.upper,
            bounds: self.bounds.clone(),
            lipschitz: self.lipschitz.clone(),
            out_of_range: AtomicU64::new(self.out_of_range_queries()),
            #[cfg(feature = "gtsam")]
            cpp_twin: std::sync::OnceLock::new(),
        }
    }
}

impl std::fmt::Debug for SignedDistanceField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SignedDistanceField")
            .field("origin", &self.origin.as_slice())
            .field("cell_size", &self.cell_size)
            .field("dims", &self.dims)
            .finish_non_exhaustive()
    }
}

impl SignedDistanceField {
    /// A field from values stored x fastest, then y, then z. Refuses a non-finite origin or
    /// value, a cell size that is not positive and finite, fewer than 2 nodes on an axis, or a
    /// data length that does not match `dims`.
    pub fn new(
        origin: Vector3<f64>,
        cell_size: f64,
        dims: [usize; 3],
        data: Vec<f64>,
    ) -> Result<Self, SceneError> {
        validate_grid("3D field", origin.as_slice(), cell_size, &dims, &data)?;
        Ok(SignedDistanceField {
            origin,
            cell_size,
            dims,
            upper: Vector3::new(
                origin.x + (dims[0] as f64 - 1.0) * cell_size,
                origin.y + (dims[1] as f64 - 1.0) * cell_size,
                origin.z + (dims[2] as f64 - 1.0) * cell_size,
            ),
            bounds: BlockBounds::new(&dims, &data),
            lipschitz: Lipschitz::new(&dims, &data, cell_size),
            data,
            out_of_range: AtomicU64::new(0),
            #[cfg(feature = "gtsam")]
            cpp_twin: std::sync::OnceLock::new(),
        })
    }

    /// A field with the same value at every node.
    pub fn constant(
        origin: Vector3<f64>,
        cell_size: f64,
        dims: [usize; 3],
        value: f64,
    ) -> Result<Self, SceneError> {
        let count = dims
            .iter()
            .try_fold(1usize, |a, &n| a.checked_mul(n))
            .ok_or_else(|| SceneError::InvalidGrid(format!("grid {dims:?} is too large")))?;
        Self::new(origin, cell_size, dims, vec![value; count])
    }

    /// This field in C++, copied on the first call and kept for the field's lifetime.
    #[cfg(feature = "gtsam")]
    pub fn cpp_twin(&self) -> Result<&super::cpp::CppSignedDistanceField, SceneError> {
        if let Some(twin) = self.cpp_twin.get() {
            return Ok(twin);
        }
        // Two threads may race to build it; one copy wins and the other is dropped.
        let twin = super::cpp::CppSignedDistanceField::new(self)?;
        Ok(self.cpp_twin.get_or_init(|| twin))
    }

    pub fn origin(&self) -> Vector3<f64> {
        self.origin
    }
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }
    /// Node counts (nx, ny, nz).
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
    /// The values, x fastest, then y, then z.
    pub fn data(&self) -> &[f64] {
        &self.data
    }
    pub fn into_data(self) -> Vec<f64> {
        self.data
    }
    /// Value at node (i, j, k); panics if the node does not exist (an internal index, not user
    /// input).
    pub fn value(&self, i: usize, j: usize, k: usize) -> f64 {
        self.data[i + self.dims[0] * (j + self.dims[1] * k)]
    }
    /// Position of node (i, j, k).
    pub fn node(&self, i: usize, j: usize, k: usize) -> Vector3<f64> {
        self.origin + Vector3::new(i as f64, j as f64, k as f64) * self.cell_size
    }
    /// The corner opposite the origin, `origin + (n − 1)·cell_size`.
    pub fn upper(&self) -> Vector3<f64> {
        self.upper
    }

    /// Whether `p` lies inside the grid box (faces included); false for NaN.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        let hi = self.upper();
        (0..3).all(|a| p[a] >= self.origin[a] && p[a] <= hi[a])
    }

    /// Signed distance at `p` (GPMP2's `getSignedDistance`); `Err(OutOfRange)` outside the grid.
    pub fn signed_distance(&self, p: &Vector3<f64>) -> Result<f64, OutOfRange> {
        if !self.contains(p) {
            return Err(OutOfRange);
        }
        let (r, c, z) = self.float_index(p);
        Ok(self.interpolate(r, c, z))
    }

    /// Signed distance and gradient at `p`; `Err(OutOfRange)` outside the grid.
    pub fn signed_distance_and_gradient(
        &self,
        p: &Vector3<f64>,
    ) -> Result<(f64, Vector3<f64>), OutOfRange> {
        if !self.contains(p) {
            return Err(OutOfRange);
        }
        let (r, c, z) = self.float_index(p);
        let g = self.index_gradient(r, c, z);
        Ok((
            self.interpolate(r, c, z),
            Vector3::new(g[1], g[0], g[2]) / self.cell_size,
        ))
    }

    /// Value, gradient and whether `p` was inside; never fails (see the module docs for points
    /// outside). Counts the out-of-range queries.
    pub fn query(&self, p: &Vector3<f64>) -> SdfQuery<3> {
        let ((r, c, z), clamped) = self.clamped_index(p);
        SdfQuery {
            distance: self.interpolate(r, c, z),
            gradient: self.clamped_gradient((r, c, z), clamped),
            in_range: !clamped.contains(&true),
        }
    }

    /// The gradient of [`query`](Self::query) alone, for callers that already know the
    /// distance (the obstacle factors, from their hinge).
    pub fn query_gradient(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let (index, clamped) = self.clamped_index(p);
        self.clamped_gradient(index, clamped)
    }

    /// ∇d at fractional index (r, c, z), 0 along the axes that were clamped.
    #[inline]
    fn clamped_gradient(
        &self,
        (r, c, z): (f64, f64, f64),
        [cx, cy, cz]: [bool; 3],
    ) -> Vector3<f64> {
        let g = self.index_gradient(r, c, z);
        Vector3::new(
            if cx { 0.0 } else { g[1] / self.cell_size },
            if cy { 0.0 } else { g[0] / self.cell_size },
            if cz { 0.0 } else { g[2] / self.cell_size },
        )
    }

    /// The distance and `in_range` of [`query`](Self::query) without the gradient, for callers
    /// that need the gradient only where the distance is small (the obstacle factors).
    pub fn query_distance(&self, p: &Vector3<f64>) -> (f64, bool) {
        let ((r, c, z), clamped) = self.clamped_index(p);
        (self.interpolate(r, c, z), !clamped.contains(&true))
    }

    /// [`query_distance`](Self::query_distance) for a caller that only needs the distance
    /// where it is ≤ `limit`: `None` instead of the distance where a block lower bound proves
    /// it larger (see `BlockBounds`), without reading the grid.
    pub fn query_distance_below(&self, p: &Vector3<f64>, limit: f64) -> DistanceBelow {
        let ((r, c, z), clamped) = self.clamped_index(p);
        let in_range = !clamped.contains(&true);
        let cell = self.cell_of(r, c, z);
        let bound = self.bounds.at(&cell);
        if bound > limit {
            return DistanceBelow {
                distance: None,
                lower_bound: bound,
                in_range,
            };
        }
        let d = self.interpolate_in(r, c, z, cell);
        DistanceBelow {
            distance: Some(d),
            lower_bound: d,
            in_range,
        }
    }

    /// A lower bound of d(p) from `known` ≤ d(anchor), for `anchor` and `p` inside the grid
    /// (see [`Self::contains`]); no grid access. The field changes by at most its largest node
    /// difference per cell along each axis, so this is `known` less that rate times the
    /// distance along each axis (and a rounding margin).
    pub fn lower_bound_near(&self, anchor: &Vector3<f64>, known: f64, p: &Vector3<f64>) -> f64 {
        self.lipschitz.bound(anchor.as_slice(), known, p.as_slice())
    }

    /// The fractional index of `p` clamped into the grid, and which axes were clamped; counts
    /// the query as out of range if any was.
    fn clamped_index(&self, p: &Vector3<f64>) -> ((f64, f64, f64), [bool; 3]) {
        let hi = self.upper();
        let (x, cx) = clamp_axis(p.x, self.origin.x, hi.x);
        let (y, cy) = clamp_axis(p.y, self.origin.y, hi.y);
        let (z, cz) = clamp_axis(p.z, self.origin.z, hi.z);
        if cx || cy || cz {
            self.out_of_range.fetch_add(1, Ordering::Relaxed);
        }
        (self.float_index(&Vector3::new(x, y, z)), [cx, cy, cz])
    }

    /// How many [`query`](Self::query) calls fell outside the grid since construction or the
    /// last reset.
    pub fn out_of_range_queries(&self) -> u64 {
        self.out_of_range.load(Ordering::Relaxed)
    }
    pub fn reset_out_of_range_queries(&self) {
        self.out_of_range.store(0, Ordering::Relaxed);
    }

    /// Fractional index in GPMP2's order (row = y, col = x, z).
    #[inline]
    fn float_index(&self, p: &Vector3<f64>) -> (f64, f64, f64) {
        (
            (p.y - self.origin.y) / self.cell_size,
            (p.x - self.origin.x) / self.cell_size,
            (p.z - self.origin.z) / self.cell_size,
        )
    }

    /// Node value at (row = y, col = x, z), GPMP2's accessor order.
    #[inline]
    fn d(&self, r: usize, c: usize, z: usize) -> f64 {
        self.data[c + self.dims[0] * (r + self.dims[1] * z)]
    }

    #[inline]
    fn interpolate(&self, r: f64, c: f64, z: f64) -> f64 {
        self.interpolate_in(r, c, z, self.cell_of(r, c, z))
    }

    /// The lower node of the cell of fractional index (r, c, z), x first.
    #[inline]
    fn cell_of(&self, r: f64, c: f64, z: f64) -> [usize; 3] {
        [
            lower_node(c, self.dims[0]),
            lower_node(r, self.dims[1]),
            lower_node(z, self.dims[2]),
        ]
    }

    /// The interpolant at (r, c, z) in the cell whose lower node is `cell` (x first).
    #[inline]
    fn interpolate_in(&self, r: f64, c: f64, z: f64, cell: [usize; 3]) -> f64 {
        let [lci, lri, lzi] = cell;
        let (hri, hci, hzi) = (lri + 1, lci + 1, lzi + 1);
        let (lr, lc, lz) = (lri as f64, lci as f64, lzi as f64);
        let (hr, hc, hz) = (lr + 1.0, lc + 1.0, lz + 1.0);
        (hr - r) * (hc - c) * (hz - z) * self.d(lri, lci, lzi)
            + (r - lr) * (hc - c) * (hz - z) * self.d(hri, lci, lzi)
            + (hr - r) * (c - lc) * (hz - z) * self.d(lri, hci, lzi)
            + (r - lr) * (c - lc) * (hz - z) * self.d(hri, hci, lzi)
            + (hr - r) * (hc - c) * (z - lz) * self.d(lri, lci, hzi)
            + (r - lr) * (hc - c) * (z - lz) * self.d(hri, lci, hzi)
            + (hr - r) * (c - lc) * (z - lz) * self.d(lri, hci, hzi)
            + (r - lr) * (c - lc) * (z - lz) * self.d(hri, hci, hzi)
    }

    /// Gradient of the interpolant with respect to the fractional index, (row, col, z) order.
    #[inline]
    fn index_gradient(&self, r: f64, c: f64, z: f64) -> [f64; 3] {
        let (lri, lci, lzi) = (
            lower_node(r, self.dims[1]),
            lower_node(c, self.dims[0]),
            lower_node(z, self.dims[2]),
        );
        let (hri, hci, hzi) = (lri + 1, lci + 1, lzi + 1);
        let (lr, lc, lz) = (lri as f64, lci as f64, lzi as f64);
        let (hr, hc, hz) = (lr + 1.0, lc + 1.0, lz + 1.0);
        let d = |rr, cc, zz| self.d(rr, cc, zz);
        [
            (hc - c) * (hz - z) * (d(hri, lci, lzi) - d(lri, lci, lzi))
                + (c - lc) * (hz - z) * (d(hri, hci, lzi) - d(lri, hci, lzi))
                + (hc - c) * (z - lz) * (d(hri, lci, hzi) - d(lri, lci, hzi))
                + (c - lc) * (z - lz) * (d(hri, hci, hzi) - d(lri, hci, hzi)),
            (hr - r) * (hz - z) * (d(lri, hci, lzi) - d(lri, lci, lzi))
                + (r - lr) * (hz - z) * (d(hri, hci, lzi) - d(hri, lci, lzi))
                + (hr - r) * (z - lz) * (d(lri, hci, hzi) - d(lri, lci, hzi))
                + (r - lr) * (z - lz) * (d(hri, hci, hzi) - d(hri, lci, hzi)),
            (hr - r) * (hc - c) * (d(lri, lci, hzi) - d(lri, lci, lzi))
                + (r - lr) * (hc - c) * (d(hri, lci, hzi) - d(hri, lci, lzi))
                + (hr - r) * (c - lc) * (d(lri, hci, hzi) - d(lri, hci, lzi))
                + (r - lr) * (c - lc) * (d(hri, hci, hzi) - d(hri, hci, lzi)),
        ]
    }
}

/// A 2D signed distance field (the twin of C++ `clamp::PlanarSDF`).
pub struct PlanarSdf {
    origin: Vector2<f64>,
    cell_size: f64,
    dims: [usize; 2],
    data: Vec<f64>,
    upper: Vector2<f64>,
    bounds: BlockBounds,
    lipschitz: Lipschitz,
    out_of_range: AtomicU64,
    /// The C++ twin, made on first use by the GTSAM backend and then shared by every graph
    /// built on this field, so a 216 MB grid is copied once rather than once per solve. The
    /// grid never changes after construction, so the twin never goes stale.
    #[cfg(feature = "gtsam")]
    cpp_twin: std::sync::OnceLock<super::cpp::CppPlanarSdf>,
}

impl Clone for PlanarSdf {
    fn clone(&self) -> Self {
        PlanarSdf {
            origin: self.origin,
            cell_size: self.cell_size,
            dims: self.dims,
            data: self.data.clone(),
            upper: self.upper,
            bounds: self.bounds.clone(),
            lipschitz: self.lipschitz.clone(),
            out_of_range: AtomicU64::new(self.out_of_range_queries()),
            #[cfg(feature = "gtsam")]
            cpp_twin: std::sync::OnceLock::new(),
        }
    }
}

impl std::fmt::Debug for PlanarSdf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanarSdf")
            .field("origin", &self.origin.as_slice())
            .field("cell_size", &self.cell_size)
            .field("dims", &self.dims)
            .finish_non_exhaustive()
    }
}

impl PlanarSdf {
    /// A field from values stored x fastest (`data[i + nx·j]`); validated as
    /// [`SignedDistanceField::new`].
    pub fn new(
        origin: Vector2<f64>,
        cell_size: f64,
        dims: [usize; 2],
        data: Vec<f64>,
    ) -> Result<Self, SceneError> {
        validate_grid("2D field", origin.as_slice(), cell_size, &dims, &data)?;
        Ok(PlanarSdf {
            origin,
            cell_size,
            dims,
            upper: Vector2::new(
                origin.x + (dims[0] as f64 - 1.0) * cell_size,
                origin.y + (dims[1] as f64 - 1.0) * cell_size,
            ),
            bounds: BlockBounds::new(&dims, &data),
            lipschitz: Lipschitz::new(&dims, &data, cell_size),
            data,
            out_of_range: AtomicU64::new(0),
            #[cfg(feature = "gtsam")]
            cpp_twin: std::sync::OnceLock::new(),
        })
    }

    /// This field in C++, copied on the first call and kept for the field's lifetime.
    #[cfg(feature = "gtsam")]
    pub fn cpp_twin(&self) -> Result<&super::cpp::CppPlanarSdf, SceneError> {
        if let Some(twin) = self.cpp_twin.get() {
            return Ok(twin);
        }
        // Two threads may race to build it; one copy wins and the other is dropped.
        let twin = super::cpp::CppPlanarSdf::new(self)?;
        Ok(self.cpp_twin.get_or_init(|| twin))
    }

    pub fn origin(&self) -> Vector2<f64> {
        self.origin
    }
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }
    /// Node counts (nx, ny).
    pub fn dims(&self) -> [usize; 2] {
        self.dims
    }
    pub fn data(&self) -> &[f64] {
        &self.data
    }
    pub fn into_data(self) -> Vec<f64> {
        self.data
    }
    pub fn value(&self, i: usize, j: usize) -> f64 {
        self.data[i + self.dims[0] * j]
    }
    pub fn node(&self, i: usize, j: usize) -> Vector2<f64> {
        self.origin + Vector2::new(i as f64, j as f64) * self.cell_size
    }
    pub fn upper(&self) -> Vector2<f64> {
        self.upper
    }
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        let hi = self.upper();
        (0..2).all(|a| p[a] >= self.origin[a] && p[a] <= hi[a])
    }

    pub fn signed_distance(&self, p: &Vector2<f64>) -> Result<f64, OutOfRange> {
        if !self.contains(p) {
            return Err(OutOfRange);
        }
        let (r, c) = self.float_index(p);
        Ok(self.interpolate(r, c))
    }

    pub fn signed_distance_and_gradient(
        &self,
        p: &Vector2<f64>,
    ) -> Result<(f64, Vector2<f64>), OutOfRange> {
        if !self.contains(p) {
            return Err(OutOfRange);
        }
        let (r, c) = self.float_index(p);
        let g = self.index_gradient(r, c);
        Ok((
            self.interpolate(r, c),
            Vector2::new(g[1], g[0]) / self.cell_size,
        ))
    }

    /// As [`SignedDistanceField::query`], in 2D.
    pub fn query(&self, p: &Vector2<f64>) -> SdfQuery<2> {
        let ((r, c), clamped) = self.clamped_index(p);
        SdfQuery {
            distance: self.interpolate(r, c),
            gradient: self.clamped_gradient((r, c), clamped),
            in_range: !clamped.contains(&true),
        }
    }

    /// As [`SignedDistanceField::query_gradient`], in 2D.
    pub fn query_gradient(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let (index, clamped) = self.clamped_index(p);
        self.clamped_gradient(index, clamped)
    }

    #[inline]
    fn clamped_gradient(&self, (r, c): (f64, f64), [cx, cy]: [bool; 2]) -> Vector2<f64> {
        let g = self.index_gradient(r, c);
        Vector2::new(
            if cx { 0.0 } else { g[1] / self.cell_size },
            if cy { 0.0 } else { g[0] / self.cell_size },
        )
    }

    /// As [`SignedDistanceField::query_distance`], in 2D.
    pub fn query_distance(&self, p: &Vector2<f64>) -> (f64, bool) {
        let ((r, c), clamped) = self.clamped_index(p);
        (self.interpolate(r, c), !clamped.contains(&true))
    }

    /// As [`SignedDistanceField::query_distance_below`], in 2D.
    pub fn query_distance_below(&self, p: &Vector2<f64>, limit: f64) -> DistanceBelow {
        let ((r, c), clamped) = self.clamped_index(p);
        let in_range = !clamped.contains(&true);
        let cell = self.cell_of(r, c);
        let bound = self.bounds.at(&cell);
        if bound > limit {
            return DistanceBelow {
                distance: None,
                lower_bound: bound,
                in_range,
            };
        }
        let d = self.interpolate_in(r, c, cell);
        DistanceBelow {
            distance: Some(d),
            lower_bound: d,
            in_range,
        }
    }

    /// As [`SignedDistanceField::lower_bound_near`], in 2D.
    pub fn lower_bound_near(&self, anchor: &Vector2<f64>, known: f64, p: &Vector2<f64>) -> f64 {
        self.lipschitz.bound(anchor.as_slice(), known, p.as_slice())
    }

    fn clamped_index(&self, p: &Vector2<f64>) -> ((f64, f64), [bool; 2]) {
        let hi = self.upper();
        let (x, cx) = clamp_axis(p.x, self.origin.x, hi.x);
        let (y, cy) = clamp_axis(p.y, self.origin.y, hi.y);
        if cx || cy {
            self.out_of_range.fetch_add(1, Ordering::Relaxed);
        }
        (self.float_index(&Vector2::new(x, y)), [cx, cy])
    }

    pub fn out_of_range_queries(&self) -> u64 {
        self.out_of_range.load(Ordering::Relaxed)
    }
    pub fn reset_out_of_range_queries(&self) {
        self.out_of_range.store(0, Ordering::Relaxed);
    }

    #[inline]
    fn float_index(&self, p: &Vector2<f64>) -> (f64, f64) {
        (
            (p.y - self.origin.y) / self.cell_size,
            (p.x - self.origin.x) / self.cell_size,
        )
    }

    #[inline]
    fn d(&self, r: usize, c: usize) -> f64 {
        self.data[c + self.dims[0] * r]
    }

    #[inline]
    fn interpolate(&self, r: f64, c: f64) -> f64 {
        self.interpolate_in(r, c, self.cell_of(r, c))
    }

    /// The lower node of the cell of fractional index (r, c), x first.
    #[inline]
    fn cell_of(&self, r: f64, c: f64) -> [usize; 2] {
        [lower_node(c, self.dims[0]), lower_node(r, self.dims[1])]
    }

    #[inline]
    fn interpolate_in(&self, r: f64, c: f64, cell: [usize; 2]) -> f64 {
        let [lci, lri] = cell;
        let (hri, hci) = (lri + 1, lci + 1);
        let (lr, lc) = (lri as f64, lci as f64);
        let (hr, hc) = (lr + 1.0, lc + 1.0);
        (hr - r) * (hc - c) * self.d(lri, lci)
            + (r - lr) * (hc - c) * self.d(hri, lci)
            + (hr - r) * (c - lc) * self.d(lri, hci)
            + (r - lr) * (c - lc) * self.d(hri, hci)
    }

    #[inline]
    fn index_gradient(&self, r: f64, c: f64) -> [f64; 2] {
        let (lri, lci) = (lower_node(r, self.dims[1]), lower_node(c, self.dims[0]));
        let (hri, hci) = (lri + 1, lci + 1);
        let (lr, lc) = (lri as f64, lci as f64);
        let (hr, hc) = (lr + 1.0, lc + 1.0);
        [
            (hc - c) * (self.d(hri, lci) - self.d(lri, lci))
                + (c - lc) * (self.d(hri, hci) - self.d(lri, hci)),
            (hr - r) * (self.d(lri, hci) - self.d(lri, lci))
                + (r - lr) * (self.d(hri, hci) - self.d(hri, lci)),
        ]
    }
}

/// A field of either dimension, as files and scenes produce them.
#[derive(Debug, Clone)]
pub enum Field {
    Planar(PlanarSdf),
    Spatial(SignedDistanceField),
}

/// A probe of a [`Field`] of either dimension (the CLI's `--probe`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Probe {
    pub point: Vec<f64>,
    pub distance: f64,
    pub gradient: Vec<f64>,
    pub in_range: bool,
}

impl Field {
    /// 2 or 3.
    pub fn dim(&self) -> usize {
        match self {
            Field::Planar(_) => 2,
            Field::Spatial(_) => 3,
        }
    }
    pub fn origin(&self) -> Vec<f64> {
        match self {
            Field::Planar(f) => f.origin().as_slice().to_vec(),
            Field::Spatial(f) => f.origin().as_slice().to_vec(),
        }
    }
    /// The grid's last node (the far corner of its bounds).
    pub fn upper(&self) -> Vec<f64> {
        match self {
            Field::Planar(f) => f.upper().as_slice().to_vec(),
            Field::Spatial(f) => f.upper().as_slice().to_vec(),
        }
    }
    pub fn cell_size(&self) -> f64 {
        match self {
            Field::Planar(f) => f.cell_size(),
            Field::Spatial(f) => f.cell_size(),
        }
    }
    /// Node counts per axis (2 or 3 entries).
    pub fn dims(&self) -> Vec<usize> {
        match self {
            Field::Planar(f) => f.dims().to_vec(),
            Field::Spatial(f) => f.dims().to_vec(),
        }
    }
    pub fn data(&self) -> &[f64] {
        match self {
            Field::Planar(f) => f.data(),
            Field::Spatial(f) => f.data(),
        }
    }

    /// The non-panicking query at a point of the field's dimension.
    pub fn probe(&self, point: &[f64]) -> Result<Probe, SceneError> {
        if point.len() != self.dim() {
            return Err(SceneError::Dimension(format!(
                "a {}D field needs a point with {} coordinates, got {point:?}",
                self.dim(),
                self.dim()
            )));
        }
        let (distance, gradient, in_range) = match self {
            Field::Planar(f) => {
                let q = f.query(&Vector2::new(point[0], point[1]));
                (q.distance, q.gradient.as_slice().to_vec(), q.in_range)
            }
            Field::Spatial(f) => {
                let q = f.query(&Vector3::new(point[0], point[1], point[2]));
                (q.distance, q.gradient.as_slice().to_vec(), q.in_range)
            }
        };
        Ok(Probe {
            point: point.to_vec(),
            distance,
            gradient,
            in_range,
        })
    }

    pub fn as_spatial(&self) -> Option<&SignedDistanceField> {
        match self {
            Field::Spatial(f) => Some(f),
            Field::Planar(_) => None,
        }
    }
    pub fn as_planar(&self) -> Option<&PlanarSdf> {
        match self {
            Field::Planar(f) => Some(f),
            Field::Spatial(_) => None,
        }
    }
}

impl From<SignedDistanceField> for Field {
    fn from(f: SignedDistanceField) -> Self {
        Field::Spatial(f)
    }
}
impl From<PlanarSdf> for Field {
    fn from(f: PlanarSdf) -> Self {
        Field::Planar(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> SignedDistanceField {
        let dims = [4, 3, 3];
        let mut data = Vec::new();
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..4 {
                    data.push(0.1 * i as f64 - 0.2 * j as f64 + 0.05 * (i * k) as f64);
                }
            }
        }
        SignedDistanceField::new(Vector3::new(-1.0, 0.0, 0.5), 0.25, dims, data).unwrap()
    }

    #[test]
    fn node_values_are_reproduced_at_nodes_including_upper_faces() {
        let f = small();
        for (i, j, k) in [(0, 0, 0), (3, 2, 2), (1, 2, 0), (3, 0, 1)] {
            let p = f.node(i, j, k);
            assert!((f.signed_distance(&p).unwrap() - f.value(i, j, k)).abs() < 1e-14);
        }
    }

    #[test]
    fn query_outside_is_the_clamped_value_with_zeroed_gradient_and_counts() {
        let f = small();
        let inside = Vector3::new(-0.3, 0.5, 0.5);
        let outside = Vector3::new(-0.3, 0.5, -4.0);
        let q = f.query(&outside);
        let (d, g) = f.signed_distance_and_gradient(&inside).unwrap();
        assert!(!q.in_range);
        assert_eq!(q.distance, d);
        assert_eq!(q.gradient, Vector3::new(g.x, g.y, 0.0));
        assert_eq!(f.out_of_range_queries(), 1);
        assert!(f.query(&inside).in_range);
        assert_eq!(f.out_of_range_queries(), 1);
        let nan = f.query(&Vector3::new(f64::NAN, 0.5, 0.5));
        assert!(!nan.in_range && nan.distance.is_finite());
        assert_eq!(f.signed_distance(&outside), Err(OutOfRange));
        f.reset_out_of_range_queries();
        assert_eq!(f.out_of_range_queries(), 0);
    }

    #[test]
    fn block_bounds_never_exceed_the_interpolant_and_skip_only_above_the_limit() {
        // A rough field of 21 × 13 × 11 nodes (blocks of 8 cells, the last ones partial), probed
        // densely, faces and out-of-range points included.
        let dims = [21, 13, 11];
        let mut seed = 7u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        // Distance to a ball at one corner, roughened, so that far blocks have large minima.
        let mut data = Vec::new();
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let r = ((i * i + j * j + k * k) as f64).sqrt() * 0.1;
                    data.push(r - 0.3 + 0.05 * next());
                }
            }
        }
        let f = SignedDistanceField::new(Vector3::new(-0.3, 0.2, 0.0), 0.1, dims, data).unwrap();
        let hi = f.upper();
        let mut skipped = 0;
        for step in 0..20_000 {
            // Mostly inside, some outside, and every 5th coordinate exactly on the upper face.
            let lo = f.origin();
            let mut coordinate = |a: usize| {
                if step % 5 == a {
                    hi[a]
                } else {
                    lo[a] + (next() * 1.1 - 0.05) * (hi[a] - lo[a])
                }
            };
            let p = Vector3::new(coordinate(0), coordinate(1), coordinate(2));
            let (d, in_range) = f.query_distance(&p);
            for limit in [-0.4, 0.0, 0.2, 0.9, 1.5] {
                let q = f.query_distance_below(&p, limit);
                assert_eq!(q.in_range, in_range);
                assert!(q.lower_bound <= d);
                match q.distance {
                    Some(e) => assert_eq!(e, d),
                    None => {
                        assert!(d > limit, "skipped {p:?}: d = {d} ≤ {limit}");
                        skipped += 1;
                    }
                }
            }
        }
        assert!(skipped > 10_000, "{skipped}");
        let p2 = PlanarSdf::new(
            Vector2::new(0.0, 0.0),
            0.5,
            [19, 10],
            (0..190)
                .map(|i| ((i * 37 % 19) as f64) * 0.1 - 0.3)
                .collect(),
        )
        .unwrap();
        for i in 0..2000 {
            let p = Vector2::new((i % 50) as f64 * 0.19 - 0.1, (i / 50) as f64 * 0.12 - 0.1);
            let (d, in_range) = p2.query_distance(&p);
            let q = p2.query_distance_below(&p, 0.5);
            assert!(q.in_range == in_range && q.lower_bound <= d);
            match q.distance {
                Some(e) => assert_eq!(e, d),
                None => assert!(d > 0.5),
            }
        }
    }

    #[test]
    fn lipschitz_bounds_hold_between_any_two_points_of_the_grid() {
        // A field with a sharp step (a signed field's jump across an obstacle's surface) and
        // noise, so the largest rates differ per axis.
        let dims = [12, 9, 7];
        let mut data = Vec::new();
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let step = if i < 5 { -0.2 } else { 0.3 };
                    data.push(
                        step + 0.05 * j as f64 + 0.01 * ((i * 7 + j * 3 + k * 5) % 11) as f64,
                    );
                }
            }
        }
        let f = SignedDistanceField::new(Vector3::new(0.1, -0.2, 0.3), 0.05, dims, data).unwrap();
        let (lo, hi) = (f.origin(), f.upper());
        let mut seed = 3u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut point = || {
            Vector3::new(
                lo.x + next() * (hi.x - lo.x),
                lo.y + next() * (hi.y - lo.y),
                lo.z + next() * (hi.z - lo.z),
            )
        };
        let mut tight = 0;
        for _ in 0..20_000 {
            let (a, p) = (point(), point());
            let (da, db) = (f.query_distance(&a).0, f.query_distance(&p).0);
            let bound = f.lower_bound_near(&a, da, &p);
            assert!(bound <= db, "{a:?} → {p:?}: {bound} > {db}");
            tight += usize::from(db - bound < 0.05);
        }
        // Not vacuous: some bounds come close.
        assert!(tight > 0);
    }

    #[test]
    fn invalid_grids_are_refused_with_the_reason() {
        let o = Vector3::zeros();
        let msg = |r: Result<SignedDistanceField, SceneError>| r.unwrap_err().to_string();
        assert!(msg(SignedDistanceField::new(o, 0.0, [2, 2, 2], vec![0.0; 8])).contains("cell"));
        assert!(msg(SignedDistanceField::new(o, -1.0, [2, 2, 2], vec![0.0; 8])).contains("cell"));
        assert!(msg(SignedDistanceField::new(o, 0.1, [2, 2, 1], vec![0.0; 4])).contains("2 nodes"));
        assert!(
            msg(SignedDistanceField::new(o, 0.1, [2, 2, 2], vec![0.0; 7])).contains("7 values")
        );
        let mut v = vec![0.0; 8];
        v[5] = f64::NAN;
        assert!(msg(SignedDistanceField::new(o, 0.1, [2, 2, 2], v)).contains("index 5"));
        let bad = Vector3::new(f64::INFINITY, 0.0, 0.0);
        assert!(
            msg(SignedDistanceField::new(bad, 0.1, [2, 2, 2], vec![0.0; 8])).contains("origin")
        );
    }
}
