//! Signed distance fields on regular grids, queried as GPMP2 queries them.
//!
//! One type, [`GridField<D>`](GridField), serves both dimensions: [`SignedDistanceField`] is
//! `GridField<3>` and [`PlanarSdf`] is `GridField<2>`. Node (i, j, k), 0-based, sits at
//! `origin + (i, j, k)·cell_size`, i along x, j along y, k along z; values are stored x fastest,
//! then y, then z (`data[i + nx·(j + ny·k)]`; in 2D `data[i + nx·j]`). A query is the trilinear
//! (bilinear in 2D) interpolant of the surrounding nodes and its gradient is the analytic
//! gradient of that interpolant. The arithmetic repeats `cpp/obstacle/*.cpp` operation for
//! operation (GPMP2's term order), so the two implementations agree to the last bit.
//!
//! Outside the grid (any coordinate outside `[origin, origin + (n − 1)·cell_size]`, or NaN):
//! - [`GridField::signed_distance`] and friends return [`OutOfRange`] (GPMP2 throws);
//! - [`GridField::query`] returns the value and gradient of the field extended constantly along
//!   the outward normals of the grid box — the point is clamped into the box (NaN to the lower
//!   face) and the gradient components along clamped axes are zero — with `in_range == false`.
//!   An obstacle factor applies GPMP2's rule (zero cost, zero Jacobian) when `in_range` is false;
//!   the clearance report ([`crate::clearance`]) counts such points.
//!
//! A query exactly on an upper face uses the last cell (GPMP2 would read past its data there).
//!
//! Each field also keeps a lower bound of itself over blocks of 8³ cells (`BlockBounds`, built
//! with the field), so that [`GridField::query_distance_below`] can tell that a point is farther
//! than some limit from every obstacle without reading the grid: most of an obstacle factor's
//! spheres are, and for a large grid the eight nodes of a query are cache misses.
//!
//! The C++ twin of a field (`crate::scene::cpp`) is not kept here: the GTSAM backend caches the
//! twins of the fields it solves on.

use super::SceneError;
use nalgebra::{SVector, Vector2, Vector3};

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

/// What [`GridField::query_distance_below`] found.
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

/// GPMP2's axis order, row (y), column (x), then z: its interpolants multiply a corner's weights
/// and add up the corners in this order, the first axis fastest, and so do these.
const GPMP2_AXES: [usize; 3] = [1, 0, 2];

/// A signed distance field on a regular grid of `D` = 2 or 3 dimensions, the twin of C++
/// `clamp::PlanarSDF` ([`PlanarSdf`]) and `clamp::SignedDistanceField`
/// ([`SignedDistanceField`]). Immutable after construction; share it with `Arc`.
#[derive(Clone)]
pub struct GridField<const D: usize> {
    origin: SVector<f64, D>,
    cell_size: f64,
    dims: [usize; D],
    data: Vec<f64>,
    /// `origin + (n − 1)·cell_size`, formed once: every query clamps against it.
    upper: SVector<f64, D>,
    bounds: BlockBounds,
    lipschitz: Lipschitz,
}

/// A 3D signed distance field (C++ `clamp::SignedDistanceField`); node (i, j, k) holds
/// `data[i + nx·(j + ny·k)]`.
pub type SignedDistanceField = GridField<3>;

/// A 2D signed distance field (C++ `clamp::PlanarSDF`); node (i, j) holds `data[i + nx·j]`.
pub type PlanarSdf = GridField<2>;

impl<const D: usize> std::fmt::Debug for GridField<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct(if D == 2 {
            "PlanarSdf"
        } else {
            "SignedDistanceField"
        })
        .field("origin", &self.origin.as_slice())
        .field("cell_size", &self.cell_size)
        .field("dims", &self.dims)
        .finish_non_exhaustive()
    }
}

/// The cell holding a fractional index: its lower node and the interpolation weights.
struct Cell<const D: usize> {
    /// The lower node, x first.
    lower: [usize; D],
    /// Flat index of the lower node in the data.
    base: usize,
    /// Per axis in GPMP2's order ([`GPMP2_AXES`]), the weights of the lower and the upper
    /// node: (l + 1 − t, t − l).
    weights: [[f64; 2]; D],
}

/// The values at the 2^D corners of a cell; bit b of an index says whether GPMP2's axis b
/// ([`GPMP2_AXES`]) takes the upper node (unused entries of a 2D cell stay 0).
type Corners = [f64; 8];

impl<const D: usize> GridField<D> {
    /// A field from values stored x fastest, then y (then z). Refuses a non-finite origin or
    /// value, a cell size that is not positive and finite, fewer than 2 nodes on an axis, or a
    /// data length that does not match `dims`.
    pub fn new(
        origin: SVector<f64, D>,
        cell_size: f64,
        dims: [usize; D],
        data: Vec<f64>,
    ) -> Result<Self, SceneError> {
        const { assert!(D == 2 || D == 3, "a grid field has 2 or 3 dimensions") };
        validate_grid(
            &format!("{D}D field"),
            origin.as_slice(),
            cell_size,
            &dims,
            &data,
        )?;
        Ok(GridField {
            origin,
            cell_size,
            dims,
            upper: SVector::from_fn(|a, _| origin[a] + (dims[a] as f64 - 1.0) * cell_size),
            bounds: BlockBounds::new(&dims, &data),
            lipschitz: Lipschitz::new(&dims, &data, cell_size),
            data,
        })
    }

    /// A field with the same value at every node.
    pub fn constant(
        origin: SVector<f64, D>,
        cell_size: f64,
        dims: [usize; D],
        value: f64,
    ) -> Result<Self, SceneError> {
        let count = dims
            .iter()
            .try_fold(1usize, |a, &n| a.checked_mul(n))
            .ok_or_else(|| SceneError::InvalidGrid(format!("grid {dims:?} is too large")))?;
        Self::new(origin, cell_size, dims, vec![value; count])
    }

    /// The position of node 0.
    pub fn origin(&self) -> SVector<f64, D> {
        self.origin
    }
    /// The distance between neighbouring nodes, the same along every axis.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }
    /// Node counts per axis, x first.
    pub fn dims(&self) -> [usize; D] {
        self.dims
    }
    /// The values, x fastest, then y (then z).
    pub fn data(&self) -> &[f64] {
        &self.data
    }
    /// The values, as [`data`](Self::data), without a copy.
    pub fn into_data(self) -> Vec<f64> {
        self.data
    }
    /// The corner opposite the origin, `origin + (n − 1)·cell_size`.
    pub fn upper(&self) -> SVector<f64, D> {
        self.upper
    }

    /// Whether `p` lies inside the grid box (faces included); false for NaN.
    pub fn contains(&self, p: &SVector<f64, D>) -> bool {
        (0..D).all(|a| p[a] >= self.origin[a] && p[a] <= self.upper[a])
    }

    /// Signed distance at `p` (GPMP2's `getSignedDistance`); `Err(OutOfRange)` outside the grid.
    pub fn signed_distance(&self, p: &SVector<f64, D>) -> Result<f64, OutOfRange> {
        if !self.contains(p) {
            return Err(OutOfRange);
        }
        Ok(self.distance(&self.cell(&self.index(p))))
    }

    /// Signed distance and gradient at `p`; `Err(OutOfRange)` outside the grid.
    pub fn signed_distance_and_gradient(
        &self,
        p: &SVector<f64, D>,
    ) -> Result<(f64, SVector<f64, D>), OutOfRange> {
        if !self.contains(p) {
            return Err(OutOfRange);
        }
        let cell = self.cell(&self.index(p));
        let values = self.corners(&cell);
        let g = self.index_gradient(&cell, &values);
        Ok((
            self.interpolate(&cell, &values),
            SVector::from_fn(|a, _| g[a] / self.cell_size),
        ))
    }

    /// Value, gradient and whether `p` was inside; never fails (see the module docs for points
    /// outside).
    pub fn query(&self, p: &SVector<f64, D>) -> SdfQuery<D> {
        let (index, clamped) = self.clamped_index(p);
        let cell = self.cell(&index);
        let values = self.corners(&cell);
        SdfQuery {
            distance: self.interpolate(&cell, &values),
            gradient: self.clamped_gradient(&cell, &values, clamped),
            in_range: !clamped.contains(&true),
        }
    }

    /// The gradient of [`query`](Self::query) alone, for callers that already know the
    /// distance (the obstacle factors, from their hinge).
    pub fn query_gradient(&self, p: &SVector<f64, D>) -> SVector<f64, D> {
        let (index, clamped) = self.clamped_index(p);
        let cell = self.cell(&index);
        self.clamped_gradient(&cell, &self.corners(&cell), clamped)
    }

    /// The distance and `in_range` of [`query`](Self::query) without the gradient, for callers
    /// that need the gradient only where the distance is small (the obstacle factors).
    pub fn query_distance(&self, p: &SVector<f64, D>) -> (f64, bool) {
        let (index, clamped) = self.clamped_index(p);
        (self.distance(&self.cell(&index)), !clamped.contains(&true))
    }

    /// [`query_distance`](Self::query_distance) for a caller that only needs the distance
    /// where it is ≤ `limit`: `None` instead of the distance where a block lower bound proves
    /// it larger (see `BlockBounds`), without reading the grid.
    pub fn query_distance_below(&self, p: &SVector<f64, D>, limit: f64) -> DistanceBelow {
        let (index, clamped) = self.clamped_index(p);
        let in_range = !clamped.contains(&true);
        let cell = self.cell(&index);
        let bound = self.bounds.at(&cell.lower);
        if bound > limit {
            return DistanceBelow {
                distance: None,
                lower_bound: bound,
                in_range,
            };
        }
        let d = self.distance(&cell);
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
    pub fn lower_bound_near(
        &self,
        anchor: &SVector<f64, D>,
        known: f64,
        p: &SVector<f64, D>,
    ) -> f64 {
        self.lipschitz.bound(anchor.as_slice(), known, p.as_slice())
    }

    /// Flat index of `node` (x first) in the data; panics if the node does not exist (an
    /// internal index, not user input).
    #[inline]
    fn flat(&self, node: [usize; D]) -> usize {
        assert!((0..D).all(|a| node[a] < self.dims[a]), "no node {node:?}");
        (0..D)
            .rev()
            .fold(0, |flat, a| flat * self.dims[a] + node[a])
    }

    /// Position of `node` (x first).
    fn position(&self, node: [usize; D]) -> SVector<f64, D> {
        self.origin + SVector::from_fn(|a, _| node[a] as f64) * self.cell_size
    }

    /// Fractional index of `p` along each axis, x first.
    #[inline]
    fn index(&self, p: &SVector<f64, D>) -> [f64; D] {
        std::array::from_fn(|a| (p[a] - self.origin[a]) / self.cell_size)
    }

    /// The fractional index of `p` clamped into the grid, and which axes were clamped.
    #[inline]
    fn clamped_index(&self, p: &SVector<f64, D>) -> ([f64; D], [bool; D]) {
        let mut clamped = [false; D];
        let index = std::array::from_fn(|a| {
            let (x, moved) = clamp_axis(p[a], self.origin[a], self.upper[a]);
            clamped[a] = moved;
            (x - self.origin[a]) / self.cell_size
        });
        (index, clamped)
    }

    /// The cell of fractional index `t` (x first).
    #[inline]
    fn cell(&self, t: &[f64; D]) -> Cell<D> {
        let lower: [usize; D] = std::array::from_fn(|a| lower_node(t[a], self.dims[a]));
        let weights = std::array::from_fn(|b| {
            let a = GPMP2_AXES[b];
            let (l, h) = (lower[a] as f64, lower[a] as f64 + 1.0);
            [h - t[a], t[a] - l]
        });
        let mut base = 0;
        for a in (0..D).rev() {
            base = base * self.dims[a] + lower[a];
        }
        Cell {
            lower,
            base,
            weights,
        }
    }

    /// The node values at the corners of `cell`.
    #[inline]
    fn corners(&self, cell: &Cell<D>) -> Corners {
        let mut stride = [1; D];
        for a in 1..D {
            stride[a] = stride[a - 1] * self.dims[a - 1];
        }
        let mut values = [0.0; 8];
        for (corner, value) in values.iter_mut().enumerate().take(1 << D) {
            let mut offset = 0;
            for (b, &a) in GPMP2_AXES[..D].iter().enumerate() {
                offset += (corner >> b & 1) * stride[a];
            }
            *value = self.data[cell.base + offset];
        }
        values
    }

    /// The interpolant in `cell`.
    #[inline]
    fn distance(&self, cell: &Cell<D>) -> f64 {
        self.interpolate(cell, &self.corners(cell))
    }

    /// The interpolant in `cell` from its corner values: Σ over corners of the product of their weights times their
    /// value, the corners and the factors in GPMP2's order. The sum starts at −0 and the
    /// product at 1, where GPMP2 starts at the first term and factor: both are exact identities
    /// (−0 + x = x and 1·x = x for every x, signed zeros included), so the result is GPMP2's to
    /// the last bit.
    #[inline]
    fn interpolate(&self, cell: &Cell<D>, values: &Corners) -> f64 {
        let mut sum = -0.0;
        for (corner, value) in values.iter().enumerate().take(1 << D) {
            let mut weight = 1.0;
            for (b, w) in cell.weights.iter().enumerate() {
                weight *= w[corner >> b & 1];
            }
            sum += weight * value;
        }
        sum
    }

    /// Gradient of the interpolant with respect to the fractional index, x first: along each
    /// axis, Σ over the corners of the other axes of their weights times the difference across
    /// the axis, in GPMP2's order (and from −0 and 1, as [`interpolate`](Self::interpolate)).
    #[inline]
    fn index_gradient(&self, cell: &Cell<D>, values: &Corners) -> [f64; D] {
        let mut gradient = [0.0; D];
        for b in 0..D {
            let mut sum = -0.0;
            for others in 0..1usize << (D - 1) {
                // The lower corner across axis b: the bits of `others` with a 0 put in at b.
                let low = (others & ((1 << b) - 1)) | (others >> b) << (b + 1);
                let mut weight = 1.0;
                for (o, w) in cell.weights.iter().enumerate() {
                    if o != b {
                        weight *= w[low >> o & 1];
                    }
                }
                sum += weight * (values[low | 1 << b] - values[low]);
            }
            gradient[GPMP2_AXES[b]] = sum;
        }
        gradient
    }

    /// ∇d in `cell`, 0 along the axes that were clamped.
    #[inline]
    fn clamped_gradient(
        &self,
        cell: &Cell<D>,
        values: &Corners,
        clamped: [bool; D],
    ) -> SVector<f64, D> {
        let g = self.index_gradient(cell, values);
        SVector::from_fn(|a, _| {
            if clamped[a] {
                0.0
            } else {
                g[a] / self.cell_size
            }
        })
    }
}

impl GridField<3> {
    /// Value at node (i, j, k); panics if the node does not exist (an internal index, not user
    /// input).
    pub fn value(&self, i: usize, j: usize, k: usize) -> f64 {
        self.data[self.flat([i, j, k])]
    }
    /// Position of node (i, j, k).
    pub fn node(&self, i: usize, j: usize, k: usize) -> Vector3<f64> {
        self.position([i, j, k])
    }
}

impl GridField<2> {
    /// Value at node (i, j); panics if the node does not exist.
    pub fn value(&self, i: usize, j: usize) -> f64 {
        self.data[self.flat([i, j])]
    }
    /// Position of node (i, j).
    pub fn node(&self, i: usize, j: usize) -> Vector2<f64> {
        self.position([i, j])
    }
}

/// A field of either dimension, as files and scenes produce them.
#[derive(Debug, Clone)]
pub enum Field {
    /// A 2D field.
    Planar(PlanarSdf),
    /// A 3D field.
    Spatial(SignedDistanceField),
}

/// A probe of a [`Field`] of either dimension (the CLI's `--probe`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Probe {
    /// The point probed.
    pub point: Vec<f64>,
    /// The field's value there (see [`GridField::query`]).
    pub distance: f64,
    /// The field's gradient there, x first.
    pub gradient: Vec<f64>,
    /// False when the point was outside the grid.
    pub in_range: bool,
}

/// `$body` with `$grid` bound to the grid of `$field`, whichever its dimension.
macro_rules! on_grid {
    ($field:expr, $grid:ident => $body:expr) => {
        match $field {
            Field::Planar($grid) => $body,
            Field::Spatial($grid) => $body,
        }
    };
}

impl Field {
    /// A field of 2 or 3 dimensions from its grid: node 0 at `origin`, `cell_size` between
    /// neighbouring nodes, `dims` nodes per axis (x first), `data` x fastest, then y (then z).
    /// Refuses what [`GridField::new`] refuses, and an origin whose length is not the number of
    /// axes.
    pub fn from_grid(
        origin: &[f64],
        cell_size: f64,
        dims: &[usize],
        data: Vec<f64>,
    ) -> Result<Field, SceneError> {
        if origin.len() != dims.len() {
            return Err(SceneError::InvalidGrid(format!(
                "origin {origin:?} has {} coordinates, the grid {dims:?} {} axes",
                origin.len(),
                dims.len()
            )));
        }
        Ok(match *dims {
            [nx, ny] => Field::Planar(PlanarSdf::new(
                Vector2::new(origin[0], origin[1]),
                cell_size,
                [nx, ny],
                data,
            )?),
            [nx, ny, nz] => Field::Spatial(SignedDistanceField::new(
                Vector3::new(origin[0], origin[1], origin[2]),
                cell_size,
                [nx, ny, nz],
                data,
            )?),
            _ => {
                return Err(SceneError::InvalidGrid(format!(
                    "{} axes; a field has 2 or 3",
                    dims.len()
                )))
            }
        })
    }

    /// 2 or 3.
    pub fn dim(&self) -> usize {
        on_grid!(self, f => f.dims().len())
    }
    /// The position of node 0.
    pub fn origin(&self) -> Vec<f64> {
        on_grid!(self, f => f.origin().as_slice().to_vec())
    }
    /// The grid's last node (the far corner of its bounds).
    pub fn upper(&self) -> Vec<f64> {
        on_grid!(self, f => f.upper().as_slice().to_vec())
    }
    /// The distance between neighbouring nodes.
    pub fn cell_size(&self) -> f64 {
        on_grid!(self, f => f.cell_size())
    }
    /// Node counts per axis (2 or 3 entries).
    pub fn dims(&self) -> Vec<usize> {
        on_grid!(self, f => f.dims().to_vec())
    }
    /// The values, x fastest.
    pub fn data(&self) -> &[f64] {
        on_grid!(self, f => f.data())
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
        let (distance, gradient, in_range) = on_grid!(self, f => {
            let q = f.query(&SVector::from_column_slice(point));
            (q.distance, q.gradient.as_slice().to_vec(), q.in_range)
        });
        Ok(Probe {
            point: point.to_vec(),
            distance,
            gradient,
            in_range,
        })
    }

    /// The 3D field, if this is one.
    pub fn as_spatial(&self) -> Option<&SignedDistanceField> {
        match self {
            Field::Spatial(f) => Some(f),
            Field::Planar(_) => None,
        }
    }
    /// The 2D field, if this is one.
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
    fn query_outside_is_the_clamped_value_with_zeroed_gradient() {
        let f = small();
        let inside = Vector3::new(-0.3, 0.5, 0.5);
        let outside = Vector3::new(-0.3, 0.5, -4.0);
        let q = f.query(&outside);
        let (d, g) = f.signed_distance_and_gradient(&inside).unwrap();
        assert!(!q.in_range);
        assert_eq!(q.distance, d);
        assert_eq!(q.gradient, Vector3::new(g.x, g.y, 0.0));
        assert!(f.query(&inside).in_range);
        let nan = f.query(&Vector3::new(f64::NAN, 0.5, 0.5));
        assert!(!nan.in_range && nan.distance.is_finite());
        assert_eq!(f.signed_distance(&outside), Err(OutOfRange));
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
