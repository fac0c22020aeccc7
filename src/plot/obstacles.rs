//! The obstacles as shapes on a panel: the field seen along the panel's depth axis (in 3D the
//! least distance over the depth range, whose negative set is the occupied region's silhouette;
//! in 2D the field itself), its inside filled and its zero level set outlined by marching
//! squares over the grid's nodes, with the crossings interpolated linearly, clipped to the view.

use crate::scene::field::Field;
use std::ops::Range;

/// A point of a panel (across, up), metres.
pub(crate) type Point = (f64, f64);

/// A field on a panel's plane: `values[iu + n[0]·iv]` at node `first + (iu, iv)·cell`.
pub(crate) struct Projection {
    first: [f64; 2],
    cell: f64,
    n: [usize; 2],
    values: Vec<f64>,
}

impl Projection {
    /// `field` on the plane of its axes `axes`, over the nodes that cover `ranges` (one node
    /// beyond each side); in 3D (`depth`: the third axis and its range) the least value over
    /// the nodes along the third axis within its range (+∞ where there are none).
    pub fn of(
        field: &Field,
        axes: [usize; 2],
        ranges: [&Range<f64>; 2],
        depth: Option<(usize, Range<f64>)>,
    ) -> Projection {
        let (dims, origin, cell) = (field.dims(), field.origin(), field.cell_size());
        let data = field.data();
        let index = |a: usize, x: f64| x.clamp(0.0, dims[a] as f64) as usize;
        let covering = |a: usize, r: &Range<f64>| {
            index(a, ((r.start - origin[a]) / cell).floor())
                ..index(a, ((r.end - origin[a]) / cell).ceil() + 1.0)
        };
        let mut nodes: Vec<Range<usize>> = dims.iter().map(|&n| 0..n).collect();
        nodes.push(0..1); // a 2D field's third axis
        for (a, r) in axes.iter().zip(ranges) {
            nodes[*a] = covering(*a, r);
        }
        if let Some((w, r)) = &depth {
            nodes[*w] = index(*w, ((r.start - origin[*w]) / cell).ceil())
                ..index(*w, ((r.end - origin[*w]) / cell).floor() + 1.0);
        }
        let n = [nodes[axes[0]].len(), nodes[axes[1]].len()];
        let mut values = vec![f64::INFINITY; n[0] * n[1]];
        let (nx, ny) = (dims[0], dims.get(1).copied().unwrap_or(1));
        for k in nodes[2].clone() {
            for j in nodes[1].clone() {
                for i in nodes[0].clone() {
                    let at = [i, j, k];
                    let slot = &mut values[(at[axes[0]] - nodes[axes[0]].start)
                        + n[0] * (at[axes[1]] - nodes[axes[1]].start)];
                    *slot = slot.min(data[i + nx * (j + ny * k)]);
                }
            }
        }
        Projection {
            first: [0, 1].map(|s| origin[axes[s]] + nodes[axes[s]].start as f64 * cell),
            cell,
            n,
            values,
        }
    }

    fn value(&self, iu: usize, iv: usize) -> f64 {
        self.values[iu + self.n[0] * iv]
    }

    fn node(&self, iu: usize, iv: usize) -> Point {
        (
            self.first[0] + iu as f64 * self.cell,
            self.first[1] + iv as f64 * self.cell,
        )
    }
}

/// An obstacle's inside as polygons and its surface as segments.
#[derive(Default)]
pub(crate) struct Shapes {
    pub fills: Vec<Vec<Point>>,
    pub edges: Vec<[Point; 2]>,
}

/// Marching squares over `p`, clipped to the view `x` × `y`: the cells wholly inside merged
/// along rows into rectangles, the cells the surface crosses as the polygon of their inside.
pub(crate) fn shapes(p: &Projection, x: &Range<f64>, y: &Range<f64>) -> Shapes {
    let mut out = Shapes::default();
    if p.n[0] < 2 || p.n[1] < 2 {
        return out;
    }
    let inside = |iu: usize, iv: usize| p.value(iu, iv) < 0.0;
    let keep = |polygon: Vec<Point>, out: &mut Shapes| {
        let clipped = clip_polygon(polygon, x, y);
        if clipped.len() >= 3 {
            out.fills.push(clipped);
        }
    };
    for iv in 0..p.n[1] - 1 {
        let mut run: Option<usize> = None;
        for iu in 0..p.n[0] {
            let full = iu + 1 < p.n[0]
                && inside(iu, iv)
                && inside(iu + 1, iv)
                && inside(iu + 1, iv + 1)
                && inside(iu, iv + 1);
            match (full, run) {
                (true, None) => run = Some(iu),
                (false, Some(start)) => {
                    let ((x0, y0), (x1, y1)) = (p.node(start, iv), p.node(iu, iv + 1));
                    keep(vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)], &mut out);
                    run = None;
                }
                _ => {}
            }
            if full || iu + 1 == p.n[0] {
                continue;
            }
            // The cell's corners counter-clockwise, with the crossings between them.
            let corners = [(iu, iv), (iu + 1, iv), (iu + 1, iv + 1), (iu, iv + 1)];
            let mut polygon: Vec<(Point, bool)> = Vec::new();
            for c in 0..4 {
                let (a, b) = (corners[c], corners[(c + 1) % 4]);
                let (va, vb) = (p.value(a.0, a.1), p.value(b.0, b.1));
                if va < 0.0 {
                    polygon.push((p.node(a.0, a.1), false));
                }
                if (va < 0.0) != (vb < 0.0) {
                    let t = va / (va - vb);
                    let (pa, pb) = (p.node(a.0, a.1), p.node(b.0, b.1));
                    let t = if t.is_finite() {
                        t.clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    polygon.push(((pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1)), true));
                }
            }
            if polygon.len() < 3 {
                continue;
            }
            // The surface: the polygon's sides between two crossings.
            for s in 0..polygon.len() {
                let (a, b) = (polygon[s], polygon[(s + 1) % polygon.len()]);
                if a.1 && b.1 {
                    if let Some(edge) = clip_segment(a.0, b.0, x, y) {
                        out.edges.push(edge);
                    }
                }
            }
            keep(polygon.into_iter().map(|(q, _)| q).collect(), &mut out);
        }
    }
    out
}

/// `polygon` clipped to the box `x` × `y` (Sutherland–Hodgman, one side at a time).
fn clip_polygon(mut polygon: Vec<Point>, x: &Range<f64>, y: &Range<f64>) -> Vec<Point> {
    // Each side: the coordinate it bounds, its value, and whether inside is above it.
    let sides = [
        (0, x.start, true),
        (0, x.end, false),
        (1, y.start, true),
        (1, y.end, false),
    ];
    for (axis, at, above) in sides {
        let coord = |q: &Point| if axis == 0 { q.0 } else { q.1 };
        let keeps = |q: &Point| {
            if above {
                coord(q) >= at
            } else {
                coord(q) <= at
            }
        };
        let mut next = Vec::with_capacity(polygon.len() + 2);
        for (i, a) in polygon.iter().enumerate() {
            let b = &polygon[(i + 1) % polygon.len()];
            if keeps(a) {
                next.push(*a);
            }
            if keeps(a) != keeps(b) {
                let t = (at - coord(a)) / (coord(b) - coord(a));
                next.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
            }
        }
        polygon = next;
        if polygon.is_empty() {
            break;
        }
    }
    polygon
}

/// The part of segment `a`–`b` inside the box `x` × `y`, if any (Liang–Barsky).
fn clip_segment(a: Point, b: Point, x: &Range<f64>, y: &Range<f64>) -> Option<[Point; 2]> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x.start),
        (dx, x.end - a.0),
        (-dy, a.1 - y.start),
        (dy, y.end - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    (t0 <= t1).then_some([at(t0), at(t1)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::field::{PlanarSdf, SignedDistanceField};
    use nalgebra::{Vector2, Vector3};

    fn area(polygon: &[Point]) -> f64 {
        let n = polygon.len();
        (0..n)
            .map(|i| {
                let (a, b) = (polygon[i], polygon[(i + 1) % n]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn a_3d_field_is_seen_as_its_least_value_over_the_depth_range() {
        // A 10 × 10 × 10 grid, 0.1 m cells, negative in the box x ∈ [0.3, 0.5], z ∈ [0.6, 0.8].
        let n = 10;
        let mut data = vec![1.0; n * n * n];
        for k in 6..=8 {
            for j in 0..n {
                for i in 3..=5 {
                    data[i + n * (j + n * k)] = -0.05;
                }
            }
        }
        let f = SignedDistanceField::new(Vector3::zeros(), 0.1, [n, n, n], data).unwrap();
        let field = Field::Spatial(f);
        let all = 0.0..0.9;
        let top = Projection::of(&field, [0, 1], [&all, &all], Some((2, all.clone())));
        assert_eq!(top.n, [n, n]);
        assert!(top.value(3, 0) < 0.0 && top.value(5, 9) < 0.0);
        assert!(top.value(2, 4) > 0.0 && top.value(6, 4) > 0.0);
        // From above, but only z ≤ 0.45: nothing inside.
        let low = Projection::of(&field, [0, 1], [&all, &all], Some((2, 0.0..0.45)));
        assert!(low.values.iter().all(|v| *v > 0.0));
        // A view of x ∈ [0.42, 0.7] keeps the nodes covering it: x = 0.4 ..= 0.7.
        let part = Projection::of(&field, [0, 2], [&(0.42..0.7), &all], Some((1, all.clone())));
        assert_eq!(part.n, [4, n]);
        assert!((part.first[0] - 0.4).abs() < 1e-12);
        assert!(part.value(0, 6) < 0.0 && part.value(1, 8) < 0.0);
        assert!(part.value(2, 6) > 0.0 && part.value(0, 5) > 0.0);
        // The silhouette is the box's side: 0.2 m × 0.2 m.
        let s = shapes(&part, &(0.42..0.7), &all);
        let filled: f64 = s.fills.iter().map(|p| area(p).abs()).sum();
        assert!((filled - 0.085 * 0.21).abs() < 0.001, "{filled}");
    }

    #[test]
    fn marching_squares_outline_a_disc_and_fill_its_area_inside_the_view() {
        // d = |p| − 0.3 on a 2 cm grid over [−0.5, 0.5]².
        let (n, c) = (51, 0.02);
        let data = (0..n * n)
            .map(|i| {
                let p = Vector2::new((i % n) as f64 * c - 0.5, (i / n) as f64 * c - 0.5);
                p.norm() - 0.3
            })
            .collect();
        let field =
            Field::Planar(PlanarSdf::new(Vector2::new(-0.5, -0.5), c, [n, n], data).unwrap());
        let view = -0.5..0.5;
        let s = shapes(
            &Projection::of(&field, [0, 1], [&view, &view], None),
            &view,
            &view,
        );
        let filled: f64 = s.fills.iter().map(|p| area(p)).sum();
        let disc = std::f64::consts::PI * 0.09;
        assert!((filled - disc).abs() < 0.005 * disc, "{filled} vs {disc}");
        for [a, b] in &s.edges {
            for q in [a, b] {
                assert!(
                    ((q.0 * q.0 + q.1 * q.1).sqrt() - 0.3).abs() < 0.002,
                    "{q:?}"
                );
            }
        }
        let perimeter: f64 = s
            .edges
            .iter()
            .map(|[a, b]| (b.0 - a.0).hypot(b.1 - a.1))
            .sum();
        assert!(
            (perimeter - 0.6 * std::f64::consts::PI).abs() < 0.01,
            "{perimeter}"
        );
        // Half the view: half the disc, every vertex inside the view.
        let right = 0.0..0.5;
        let s = shapes(
            &Projection::of(&field, [0, 1], [&right, &view], None),
            &right,
            &view,
        );
        let filled: f64 = s.fills.iter().map(|p| area(p)).sum();
        assert!((filled - disc / 2.0).abs() < 0.005 * disc, "{filled}");
        assert!(s.fills.iter().flatten().all(|q| q.0 >= 0.0 && q.0 <= 0.5));
    }
}
