//! Body spheres that cover collision primitives, for robots whose collision model comes as
//! shapes (URDF). Every cover is conservative: each point of the shape lies inside some sphere.
//!
//! - sphere: itself.
//! - cylinder (radius r, length L along its z) and capsule (radius r, segment length L): centres
//!   on the axis from −L/2 to L/2 at most s = r apart, radius √(r² + (s/2)²): a point at distance
//!   r from the axis halfway between two centres is just covered, and the end spheres (radius ≥ r)
//!   cover the capsule's caps.
//! - box: centres on a grid in the plane of its two longest sides, at most s apart with
//!   s = max(t, longest/12) for thickness t, radius √((t/2)² + 2(s/2)²).
//! - mesh: its axis-aligned bounding box, as a box.

use nalgebra::{Isometry3, Point3, Vector3};

/// A sphere in the shape's parent frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vector3<f64>,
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

pub fn cover_sphere(pose: &Isometry3<f64>, radius: f64) -> Vec<Sphere> {
    vec![placed(pose, Vector3::zeros(), radius)]
}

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

pub fn cover_box(pose: &Isometry3<f64>, size: [f64; 3]) -> Vec<Sphere> {
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| size[a].total_cmp(&size[b]));
    let (thin, mid, long) = (order[0], order[1], order[2]);
    let t = size[thin];
    let spacing = t.max(size[long] / 12.0).max(1e-6);
    let us = axis_points(size[long], spacing);
    let vs = axis_points(size[mid], spacing);
    let du = if us.len() > 1 { us[1] - us[0] } else { 0.0 };
    let dv = if vs.len() > 1 { vs[1] - vs[0] } else { 0.0 };
    let r = (t * t / 4.0 + du * du / 4.0 + dv * dv / 4.0).sqrt();
    let mut out = Vec::with_capacity(us.len() * vs.len());
    for &u in &us {
        for &v in &vs {
            let mut local = Vector3::zeros();
            local[long] = u;
            local[mid] = v;
            out.push(placed(pose, local, r));
        }
    }
    out
}

/// Bounds of a mesh's vertices, scaled.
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
    fn box_cover_contains_every_point_of_the_box() {
        let pose = crate::robot::pose_xyz_rpy([0.1, -0.2, 0.3], [0.3, -0.2, 1.0]);
        for size in [[0.4, 0.1, 0.2], [1.0, 1.0, 0.02], [0.05, 0.05, 0.05]] {
            let spheres = cover_box(&pose, size);
            for (a, b, c) in grid(10) {
                let p = pose * Point3::new(a * size[0], b * size[1], c * size[2]);
                assert!(covered(&spheres, p.coords), "{size:?}: {p}");
            }
            assert!(spheres.len() <= 13 * 13, "{} spheres", spheres.len());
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
}
