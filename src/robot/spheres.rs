//! Body spheres that cover collision primitives, for robots whose collision model comes as
//! shapes (URDF). Every cover is conservative: each point of the shape lies inside some sphere.
//!
//! - sphere: itself.
//! - cylinder (radius r, length L along its z) and capsule (radius r, segment length L): centres
//!   on the axis from −L/2 to L/2 at most s = r apart, radius √(r² + (s/2)²): a point at distance
//!   r from the axis halfway between two centres is just covered, and the end spheres (radius ≥ r)
//!   cover the capsule's caps.
//! - box: the centres of a grid of equal cells, each sphere the cell's half diagonal, the
//!   cells fine enough that no sphere reaches more than [`MESH_COVER_EXCESS`] beyond the box;
//!   cells that touch no face are left out (the surface is covered).
//! - mesh: [`cover_mesh`], spheres fitted to the mesh's own surface (see
//!   [`cover_mesh_local`]), each reaching at most [`MESH_COVER_EXCESS`] beyond the mesh;
//!   [`mesh_cover_excess`] measures how far they do. ([`cover_mesh_bounds`], the older cover of
//!   the mesh's bounding box, is kept for callers.)

use crate::scene::mesh::{MeshObstacle, TriangleSoup};
use nalgebra::{Isometry3, Point3, Vector3};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// A sphere in the shape's parent frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Sphere {
    /// Centre in the parent frame (m).
    pub center: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

fn axis_points(length: f64, spacing: f64) -> Vec<f64> {
    let count = ((length / spacing).ceil() as usize).max(1);
    (0..=count)
        .map(|k| -length / 2.0 + length * k as f64 / count as f64)
        .collect()
}

fn placed(pose: &Isometry3<f64>, local: Vector3<f64>, radius: f64) -> Sphere {
    Sphere {
        center: (pose * Point3::from(local)).coords,
        radius,
    }
}

/// A sphere of `radius` at `pose` (shape frame in the parent frame): itself.
pub fn cover_sphere(pose: &Isometry3<f64>, radius: f64) -> Vec<Sphere> {
    vec![placed(pose, Vector3::zeros(), radius)]
}

/// Spheres covering a cylinder of `radius` and `length` along the z of `pose` (the shape frame in
/// the parent frame), centred on its origin: centres on the axis at most `radius` apart (see the
/// module notes).
pub fn cover_cylinder(pose: &Isometry3<f64>, radius: f64, length: f64) -> Vec<Sphere> {
    let spacing = radius.max(1e-6);
    let points = axis_points(length, spacing);
    let step = if points.len() > 1 {
        points[1] - points[0]
    } else {
        0.0
    };
    let r = (radius * radius + step * step / 4.0).sqrt();
    points
        .into_iter()
        .map(|z| placed(pose, Vector3::new(0.0, 0.0, z), r))
        .collect()
}

/// A capsule needs no more than its cylinder's cover (see the module notes).
pub fn cover_capsule(pose: &Isometry3<f64>, radius: f64, length: f64) -> Vec<Sphere> {
    cover_cylinder(pose, radius, length)
}

/// Spheres covering a box of full edge lengths `size` centred at `pose` (the shape frame in the
/// parent frame): a grid of cells fine enough that no sphere reaches more than
/// [`MESH_COVER_EXCESS`] beyond the box, cells that touch no face left out (see the module notes).
pub fn cover_box(pose: &Isometry3<f64>, size: [f64; 3]) -> Vec<Sphere> {
    // Cells: the box split into n_a equal slices along each axis. A ball of the cell's half
    // diagonal around its centre holds the cell, so the balls hold the box; one reaches beyond
    // the box by at most its half diagonal less the cell's smallest half side. Slices are added
    // along the longest cell side until that excess is at most MESH_COVER_EXCESS (a 22 mm
    // finger pad is one sphere, a 30 cm cube 7 × 7 × 7 cells).
    let mut counts = [1usize; 3];
    let cell = |counts: &[usize; 3]| -> [f64; 3] { [0, 1, 2].map(|a| size[a] / counts[a] as f64) };
    let excess = |c: &[f64; 3]| {
        let half_diagonal = 0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        half_diagonal - 0.5 * c.iter().copied().fold(f64::INFINITY, f64::min)
    };
    while excess(&cell(&counts)) > MESH_COVER_EXCESS {
        let c = cell(&counts);
        let longest = (0..3).max_by(|&a, &b| c[a].total_cmp(&c[b])).unwrap_or(0);
        counts[longest] += 1;
    }
    let c = cell(&counts);
    let radius = 0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    let mut out = Vec::new();
    for i in 0..counts[0] {
        for j in 0..counts[1] {
            for k in 0..counts[2] {
                // Cells inside the box, touching none of its faces, add nothing to the cover of
                // its surface (an obstacle reaches the box through its surface first).
                let inner = [(i, 0), (j, 1), (k, 2)]
                    .iter()
                    .all(|&(n, a)| n > 0 && n + 1 < counts[a]);
                if inner {
                    continue;
                }
                let local = Vector3::new(
                    -0.5 * size[0] + (i as f64 + 0.5) * c[0],
                    -0.5 * size[1] + (j as f64 + 0.5) * c[1],
                    -0.5 * size[2] + (k as f64 + 0.5) * c[2],
                );
                out.push(placed(pose, local, radius));
            }
        }
    }
    out
}

/// Bounds of a mesh's vertices, scaled: the mesh's axis-aligned bounding box, as a box. Coarse
/// (a mesh that does not fill its box leaves spheres far from it); [`cover_mesh`] is what URDFs use.
pub fn cover_mesh_bounds(
    pose: &Isometry3<f64>,
    min: Vector3<f64>,
    max: Vector3<f64>,
) -> Vec<Sphere> {
    let center = (min + max) / 2.0;
    let size = max - min;
    let shifted = pose * Isometry3::translation(center.x, center.y, center.z);
    cover_box(&shifted, [size.x, size.y, size.z])
}

/// How far at most (m) a sphere of [`cover_mesh`] reaches beyond the mesh's solid.
pub const MESH_COVER_EXCESS: f64 = 0.0175;

/// The solid a triangle mesh bounds, for clearances and excesses: the mesh itself when it is
/// closed (after merging equal vertices, every edge is shared by exactly two triangles), else
/// its convex hull; `None` when neither encloses a volume (a flat or degenerate mesh).
fn mesh_solid(soup: &TriangleSoup) -> Option<MeshObstacle> {
    let unit = Vector3::repeat(1.0);
    if is_closed(soup) {
        if let Ok(m) = MeshObstacle::new(soup, Vector3::zeros(), [0.0; 3], unit) {
            return Some(m);
        }
    }
    let points: Vec<parry3d_f64::math::Vector> = soup
        .vertices
        .iter()
        .map(|v| parry3d_f64::math::Vector::new(v.x, v.y, v.z))
        .collect();
    // parry's hull panics on some degenerate inputs instead of failing.
    let hull = std::panic::catch_unwind(|| parry3d_f64::transformation::try_convex_hull(&points))
        .ok()?
        .ok()?;
    let (vertices, triangles) = hull;
    let hull = TriangleSoup {
        vertices: vertices
            .iter()
            .map(|v| Vector3::new(v.x, v.y, v.z))
            .collect(),
        triangles,
    };
    let volume: f64 = hull
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| hull.vertices[i as usize]);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    let (lo, hi) = bounds(&soup.vertices);
    let extent = (hi - lo).max();
    // False for a NaN volume too.
    let encloses = volume.abs() > 1e-9 * extent.powi(3);
    if hull.triangles.len() < 4 || !encloses {
        return None;
    }
    MeshObstacle::new(&hull, Vector3::zeros(), [0.0; 3], unit).ok()
}

/// Every edge of the soup (vertices merged by exact coordinates) is shared by exactly two
/// triangles.
fn is_closed(soup: &TriangleSoup) -> bool {
    let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
    let id: Vec<u32> = soup
        .vertices
        .iter()
        .map(|v| {
            let key = [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
            let next = ids.len() as u32;
            *ids.entry(key).or_insert(next)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &soup.triangles {
        let [a, b, c] = t.map(|i| id[i as usize]);
        if a == b || b == c || a == c {
            continue;
        }
        for (p, q) in [(a, b), (b, c), (c, a)] {
            *edges.entry((p.min(q), p.max(q))).or_insert(0) += 1;
        }
    }
    soup.triangles.len() >= 4 && !edges.is_empty() && edges.values().all(|&n| n == 2)
}

fn bounds(points: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    points.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}

/// Depth of `p` inside the solid (0 outside it, or when there is no solid).
fn clearance(solid: Option<&MeshObstacle>, p: &Vector3<f64>) -> f64 {
    solid.map_or(0.0, |s| (-s.signed_distance(p)).max(0.0))
}

/// The mesh's triangles cut into pieces whose edges are at most `max_edge` long, as corner
/// triples: each triangle is halved across its longest edge until every edge is short enough,
/// so the pieces tile the triangles (and a long sliver becomes a row of pieces, not n² of them).
fn pieces(soup: &TriangleSoup, max_edge: f64) -> Vec<[Vector3<f64>; 3]> {
    let mut out = Vec::new();
    let mut stack: Vec<([Vector3<f64>; 3], u32)> = soup
        .triangles
        .iter()
        .map(|t| (t.map(|i| soup.vertices[i as usize]), 0))
        .collect();
    while let Some((t, depth)) = stack.pop() {
        let lengths = [0, 1, 2].map(|k| (t[(k + 1) % 3] - t[k]).norm());
        let k = (0..3)
            .max_by(|&a, &b| lengths[a].total_cmp(&lengths[b]))
            .unwrap_or(0);
        // 40 halvings shrink any edge of a finite mesh far below any useful `max_edge`.
        if lengths[k] <= max_edge || depth >= 40 {
            out.push(t);
            continue;
        }
        let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
        let m = (a + b) / 2.0;
        stack.push(([a, m, c], depth + 1));
        stack.push(([m, b, c], depth + 1));
    }
    out
}

/// Longest edge of the pieces the surface is cut into, as a fraction of the allowed excess.
const PIECE_EDGE: f64 = 1.0;
/// Cells of the grid of candidate centres along the mesh's longest side.
const GRID_CELLS: f64 = 24.0;

/// A candidate sphere of the cover: its centre and the radius it may grow to (its clearance
/// plus the allowed excess).
struct Candidate {
    center: Vector3<f64>,
    reach: f64,
    clearance: f64,
}

/// Spheres covering a triangle mesh's surface, fitted to the mesh itself (in the mesh's frame,
/// `soup` already scaled), each reaching at most `max_excess` beyond the mesh's solid (the mesh
/// when closed, else its convex hull; see [`mesh_cover_excess`]).
///
/// Method: the triangles are cut into pieces (halved across their longest edge) until no edge
/// is longer than `max_excess`. Candidate centres are the points of a grid (24 cells along the
/// mesh's longest side) that lie inside the solid, at depth d, each of which may take radius
/// d + `max_excess`; a piece that none of them holds gets its centroid as a candidate too
/// (depth 0, radius `max_excess`). A greedy set cover then picks, again and again, the
/// candidate whose ball holds the most pieces not yet covered (a piece counts only when all
/// three corners are in the ball; ties go to the deeper centre) until every piece is covered,
/// drops the chosen spheres whose pieces others hold too, and shrinks each sphere to the
/// farthest corner of the pieces assigned to it.
///
/// Why it is conservative: a ball is convex, so a ball holding a piece's three corners holds
/// the whole piece; the pieces tile every triangle, and every piece is assigned to a kept
/// sphere that holds it, so every point of the mesh's surface lies inside some sphere. (An
/// obstacle can meet the link only by crossing its surface first, unless it lies wholly inside
/// the link; the deep, medial spheres the greedy cover prefers fill most of the inside too.)
/// Why the excess is bounded: a centre at depth d inside the solid has the open ball of radius
/// d inside the solid, so no point of a sphere of radius ≤ d + `max_excess` about it is farther
/// than `max_excess` from the solid. Feasibility: a piece's centroid lies within ⅔ of its
/// longest edge of each corner, so every piece has a candidate that holds it.
pub fn cover_mesh_local(soup: &TriangleSoup, max_excess: f64) -> Vec<Sphere> {
    use rayon::prelude::*;
    let max_excess = max_excess.max(1e-6);
    if soup.triangles.is_empty() {
        return Vec::new();
    }
    let solid = mesh_solid(soup);
    let pieces = pieces(soup, PIECE_EDGE * max_excess);
    // Each piece's centroid and the distance from it to its farthest corner.
    let hubs: Vec<(Vector3<f64>, f64)> = pieces
        .iter()
        .map(|p| {
            let c = (p[0] + p[1] + p[2]) / 3.0;
            (c, p.iter().map(|v| (v - c).norm()).fold(0.0, f64::max))
        })
        .collect();
    let (lo, hi) = bounds(&soup.vertices);
    let extent = (hi - lo).max().max(1e-9);

    // Deep candidates: grid points inside the solid.
    let mut candidates: Vec<Candidate> = Vec::new();
    if let Some(s) = solid.as_ref() {
        let step = (extent / GRID_CELLS).max(1e-4);
        let count = |k: usize| ((hi[k] - lo[k]) / step).floor() as usize + 1;
        let (nx, ny, nz) = (count(0), count(1), count(2));
        let offset = |k: usize, n: usize| lo[k] + ((hi[k] - lo[k]) - (n - 1) as f64 * step) / 2.0;
        let origin = Vector3::new(offset(0, nx), offset(1, ny), offset(2, nz));
        candidates = (0..nx * ny * nz)
            .into_par_iter()
            .filter_map(|n| {
                let (i, j, k) = (n / (ny * nz), (n / nz) % ny, n % nz);
                let p = origin + Vector3::new(i as f64, j as f64, k as f64) * step;
                let d = clearance(Some(s), &p);
                (d > 0.0).then_some(Candidate {
                    center: p,
                    reach: d + max_excess,
                    clearance: d,
                })
            })
            .collect();
    }

    // Pieces by cell of a dense grid over the mesh's bounds (by their centroids), for range
    // queries.
    let cell = max_excess.max(extent / 64.0);
    let dims = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / cell).floor() as usize + 1);
    let index = |i: [usize; 3]| (i[0] * dims[1] + i[1]) * dims[2] + i[2];
    let clamp_cell = |p: &Vector3<f64>| -> [usize; 3] {
        [0, 1, 2].map(|k| (((p[k] - lo[k]) / cell).floor().max(0.0) as usize).min(dims[k] - 1))
    };
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
    for (i, (c, _)) in hubs.iter().enumerate() {
        grid[index(clamp_cell(c))].push(i as u32);
    }
    // The pieces a candidate's ball holds (all three corners inside it).
    let holds_of = |c: &Candidate| -> Vec<u32> {
        let (a, b) = (
            clamp_cell(&c.center.add_scalar(-c.reach)),
            clamp_cell(&c.center.add_scalar(c.reach)),
        );
        let reach2 = c.reach * c.reach;
        let mut list = Vec::new();
        for x in a[0]..=b[0] {
            for y in a[1]..=b[1] {
                for z in a[2]..=b[2] {
                    for &i in &grid[index([x, y, z])] {
                        let (hub, spread) = hubs[i as usize];
                        let d = (hub - c.center).norm();
                        if d - spread > c.reach {
                            continue;
                        }
                        if d + spread <= c.reach
                            || pieces[i as usize]
                                .iter()
                                .all(|v| (v - c.center).norm_squared() <= reach2)
                        {
                            list.push(i);
                        }
                    }
                }
            }
        }
        list
    };
    let mut covers: Vec<Vec<u32>> = candidates.par_iter().map(holds_of).collect();
    // Shallow candidates, for the pieces no deep one holds: the piece's centroid, depth 0.
    let mut held = vec![false; pieces.len()];
    for list in &covers {
        for &p in list {
            held[p as usize] = true;
        }
    }
    for (p, (hub, _)) in hubs.iter().enumerate() {
        if !held[p] {
            let c = Candidate {
                center: *hub,
                // `spread` ≤ ⅔·`max_excess` (see above); the max only guards the cover.
                reach: max_excess.max(hubs[p].1 + 1e-12),
                clearance: 0.0,
            };
            covers.push(holds_of(&c));
            candidates.push(c);
        }
    }

    // Lazy greedy set cover: a candidate's gain only falls as pieces get covered, so a popped
    // candidate whose recounted gain still beats the next one's bound is the best.
    #[derive(PartialEq)]
    struct Entry(usize, f64, usize);
    impl Eq for Entry {}
    impl PartialOrd for Entry {
        fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Entry {
        // More pieces first, then the deeper centre, then the lower index.
        fn cmp(&self, other: &Self) -> Ordering {
            self.0
                .cmp(&other.0)
                .then(self.1.total_cmp(&other.1))
                .then(other.2.cmp(&self.2))
        }
    }
    let mut covered = vec![false; pieces.len()];
    let mut left = pieces.len();
    let mut heap: BinaryHeap<Entry> = covers
        .iter()
        .enumerate()
        .map(|(i, list)| Entry(list.len(), candidates[i].clearance, i))
        .collect();
    let mut chosen: Vec<usize> = Vec::new();
    while left > 0 {
        let Some(Entry(_, depth, i)) = heap.pop() else {
            break;
        };
        let gain = covers[i].iter().filter(|&&p| !covered[p as usize]).count();
        if gain == 0 {
            continue;
        }
        if heap
            .peek()
            .is_some_and(|next| next > &Entry(gain, depth, i))
        {
            heap.push(Entry(gain, depth, i));
            continue;
        }
        for &p in &covers[i] {
            if !covered[p as usize] {
                covered[p as usize] = true;
                left -= 1;
            }
        }
        chosen.push(i);
    }

    // Drop spheres whose every piece another chosen sphere also holds (latest first).
    let mut holders = vec![0u32; pieces.len()];
    for &i in &chosen {
        for &p in &covers[i] {
            holders[p as usize] += 1;
        }
    }
    let mut keep = vec![true; chosen.len()];
    for k in (0..chosen.len()).rev() {
        let list = &covers[chosen[k]];
        if list.iter().all(|&p| holders[p as usize] >= 2) {
            keep[k] = false;
            for &p in list {
                holders[p as usize] -= 1;
            }
        }
    }

    // Each piece goes to the first kept sphere holding it; each sphere shrinks to its pieces.
    let mut assigned = vec![false; pieces.len()];
    let mut out = Vec::new();
    for (k, &i) in chosen.iter().enumerate() {
        if !keep[k] {
            continue;
        }
        let c = candidates[i].center;
        let mut radius = 0.0_f64;
        for &p in &covers[i] {
            if !assigned[p as usize] {
                assigned[p as usize] = true;
                for v in &pieces[p as usize] {
                    radius = radius.max((v - c).norm());
                }
            }
        }
        if radius > 0.0 {
            // Rounding in the norms above is far below a nanometre.
            out.push(Sphere {
                center: c,
                radius: radius + 1e-9,
            });
        }
    }
    out
}

/// [`cover_mesh_local`] with [`MESH_COVER_EXCESS`], placed by `pose` (the mesh's frame in the
/// link's); `soup` is already scaled.
pub fn cover_mesh(pose: &Isometry3<f64>, soup: &TriangleSoup) -> Vec<Sphere> {
    cover_mesh_local(soup, MESH_COVER_EXCESS)
        .into_iter()
        .map(|s| placed(pose, s.center, s.radius))
        .collect()
}

/// The worst excess of a sphere cover over a mesh (both in the mesh's frame): the largest
/// distance from a point of any sphere to the mesh's solid (the mesh when it is closed, else its
/// convex hull; for a mesh that encloses no volume, the distance to its surface). Measured at
/// 642 directions on each sphere's surface and on two inner shells, refined by a local search
/// around the worst point, so it is a close lower bound of the true maximum.
pub fn mesh_cover_excess(spheres: &[Sphere], soup: &TriangleSoup) -> f64 {
    let solid = mesh_solid(soup);
    let surface = if solid.is_none() && !soup.triangles.is_empty() {
        MeshObstacle::new(soup, Vector3::zeros(), [0.0; 3], Vector3::repeat(1.0)).ok()
    } else {
        None
    };
    let outside = |p: &Vector3<f64>| -> f64 {
        match (&solid, &surface) {
            (Some(s), _) => s.signed_distance(p).max(0.0),
            (None, Some(m)) => m.signed_distance(p).abs(),
            (None, None) => 0.0,
        }
    };
    let directions = fibonacci_directions(642);
    let mut worst = 0.0_f64;
    for s in spheres {
        let mut best = (0.0_f64, Vector3::z(), 1.0_f64);
        for shell in [1.0, 0.8, 0.5] {
            for u in &directions {
                let e = outside(&(s.center + u * (s.radius * shell)));
                if e > best.0 {
                    best = (e, *u, shell);
                }
            }
        }
        // Pattern search around the worst direction (on its shell), halving the step.
        let (mut e, mut u, shell) = best;
        let mut step = 0.15;
        while step > 1e-4 {
            let mut moved = false;
            let (a, b) = perpendiculars(&u);
            for d in [a, -a, b, -b] {
                let v = (u + d * step).normalize();
                let ev = outside(&(s.center + v * (s.radius * shell)));
                if ev > e {
                    (e, u, moved) = (ev, v, true);
                }
            }
            if !moved {
                step /= 2.0;
            }
        }
        worst = worst.max(e);
    }
    worst
}

fn fibonacci_directions(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

fn perpendiculars(u: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let other = if u.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let a = u.cross(&other).normalize();
    (a, u.cross(&a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn covered(spheres: &[Sphere], p: Vector3<f64>) -> bool {
        spheres
            .iter()
            .any(|s| (s.center - p).norm() <= s.radius + 1e-12)
    }

    fn grid(n: usize) -> impl Iterator<Item = (f64, f64, f64)> {
        let f = move |i: usize| i as f64 / n as f64 - 0.5;
        (0..=n)
            .flat_map(move |i| (0..=n).flat_map(move |j| (0..=n).map(move |k| (f(i), f(j), f(k)))))
    }

    #[test]
    fn box_cover_contains_the_box_s_surface_and_reaches_little_beyond_it() {
        let pose = crate::robot::pose_xyz_rpy([0.1, -0.2, 0.3], [0.3, -0.2, 1.0]);
        for (size, most) in [
            ([0.4, 0.1, 0.2], 200),
            ([0.3, 0.3, 0.02], 100),
            ([0.05, 0.05, 0.05], 8),
            // The Panda's finger pads.
            ([0.022, 0.015, 0.020], 1),
            ([0.022, 0.0088, 0.0038], 1),
        ] {
            let spheres = cover_box(&pose, size);
            for (a, b, c) in grid(10) {
                // Points on the faces (one coordinate at ±½), where obstacles arrive.
                if ![a, b, c].iter().any(|v| (v.abs() - 0.5).abs() < 1e-12) {
                    continue;
                }
                let p = pose * Point3::new(a * size[0], b * size[1], c * size[2]);
                assert!(covered(&spheres, p.coords), "{size:?}: {p}");
            }
            assert!(spheres.len() <= most, "{size:?}: {} spheres", spheres.len());
            let inverse = pose.inverse();
            for sphere in &spheres {
                // How far the sphere gets past the box: its radius less the distance from its
                // centre to the nearest face, along that face's normal.
                let local = inverse * Point3::from(sphere.center);
                let inset = (0..3)
                    .map(|a| 0.5 * size[a] - local[a].abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(inset >= -1e-12, "{size:?}: a centre outside the box");
                assert!(
                    sphere.radius - inset <= MESH_COVER_EXCESS + 1e-12,
                    "{size:?}: reaches {} beyond",
                    sphere.radius - inset
                );
            }
        }
    }

    #[test]
    fn cylinder_and_capsule_covers_contain_their_shapes() {
        let pose = crate::robot::pose_xyz_rpy([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]);
        let (r, l) = (0.05, 0.33);
        let cyl = cover_cylinder(&pose, r, l);
        let cap = cover_capsule(&pose, r, l);
        for (a, b, c) in grid(12) {
            let (x, y) = (2.0 * a * r, 2.0 * b * r);
            if x * x + y * y > r * r {
                continue;
            }
            let p = pose * Point3::new(x, y, c * l);
            assert!(covered(&cyl, p.coords), "cylinder misses {p}");
            assert!(covered(&cap, p.coords), "capsule misses {p}");
            // The capsule's caps: the same disc pushed out along the axis, inside the cap ball.
            let cap_z = l / 2.0 + (r * r - x * x - y * y).sqrt() * (c + 0.5);
            let q = pose * Point3::new(x, y, cap_z);
            assert!(covered(&cap, q.coords), "capsule cap misses {q}");
        }
    }
    /// Points spread over every triangle of a soup (corners, edge midpoints and a grid of
    /// barycentric points).
    fn surface_points(soup: &TriangleSoup, n: usize) -> Vec<Vector3<f64>> {
        let mut out = Vec::new();
        for t in &soup.triangles {
            let [a, b, c] = t.map(|i| soup.vertices[i as usize]);
            for i in 0..=n {
                for j in 0..=n - i {
                    let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                    out.push(a + (b - a) * u + (c - a) * v);
                }
            }
        }
        out
    }

    #[test]
    fn mesh_cover_holds_the_surface_and_keeps_within_its_excess() {
        let pose = crate::robot::pose_xyz_rpy([0.1, 0.0, -0.2], [0.4, 0.1, -0.3]);
        let boxy = crate::scene::mesh::box_soup(Vector3::new(0.3, 0.1, 0.06));
        let local = cover_mesh_local(&boxy, MESH_COVER_EXCESS);
        let placed = cover_mesh(&pose, &boxy);
        assert_eq!(local.len(), placed.len());
        for p in surface_points(&boxy, 40) {
            assert!(covered(&local, p), "{p}");
            assert!(covered(&placed, (pose * Point3::from(p)).coords), "{p}");
        }
        let excess = mesh_cover_excess(&local, &boxy);
        assert!(excess <= MESH_COVER_EXCESS + 1e-9, "{excess}");
        assert!(
            excess > 0.0 && local.len() <= 40,
            "{excess}, {}",
            local.len()
        );
        // The bounding-box cover of a box-shaped mesh is the box's own cover, as tight, and the
        // measure agrees with the box cover's bound.
        let bounds = cover_mesh_bounds(
            &Isometry3::identity(),
            Vector3::new(-0.15, -0.05, -0.03),
            Vector3::new(0.15, 0.05, 0.03),
        );
        assert!(mesh_cover_excess(&bounds, &boxy) <= MESH_COVER_EXCESS + 1e-9);
        // The cover is tight: with every sphere 3 mm smaller, part of the surface is left out.
        let smaller: Vec<Sphere> = local
            .iter()
            .map(|s| Sphere {
                center: s.center,
                radius: s.radius - 0.003,
            })
            .collect();
        assert!(surface_points(&boxy, 40)
            .iter()
            .any(|p| !covered(&smaller, *p)));
    }

    #[test]
    fn an_open_or_flat_mesh_is_still_covered() {
        // One triangle: no solid at all, so only shallow spheres of radius ≤ the excess.
        let flat = TriangleSoup {
            vertices: vec![
                Vector3::zeros(),
                Vector3::new(0.2, 0.0, 0.05),
                Vector3::new(0.0, 0.2, 0.0),
            ],
            triangles: vec![[0, 1, 2]],
        };
        let cover = cover_mesh_local(&flat, MESH_COVER_EXCESS);
        for p in surface_points(&flat, 60) {
            assert!(covered(&cover, p), "{p}");
        }
        assert!(cover.iter().all(|s| s.radius <= MESH_COVER_EXCESS + 1e-9));
        assert!(mesh_cover_excess(&cover, &flat) <= MESH_COVER_EXCESS + 1e-9);
        // An open box (one face missing) is measured against its convex hull.
        let mut open = crate::scene::mesh::box_soup(Vector3::new(0.2, 0.2, 0.2));
        open.triangles.truncate(10);
        let cover = cover_mesh_local(&open, MESH_COVER_EXCESS);
        for p in surface_points(&open, 30) {
            assert!(covered(&cover, p), "{p}");
        }
        assert!(mesh_cover_excess(&cover, &open) <= MESH_COVER_EXCESS + 1e-9);
    }
}
