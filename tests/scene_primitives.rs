//! Primitive and mesh distances against brute force: the distance to a densely sampled surface
//! bounds the exact distance from above and converges to it.

mod common;

use clamp::scene::mesh::{box_soup, MeshObstacle};
use clamp::scene::primitives::{rotation_from_rpy, Primitive, Primitive2};
use common::Lcg;
use nalgebra::{Vector2, Vector3};

/// Points on the surface of a box of half extents `h` (local frame), on a grid of step `s`.
fn box_surface(h: Vector3<f64>, s: f64) -> Vec<Vector3<f64>> {
    let mut pts = Vec::new();
    let n = |e: f64| (2.0 * e / s).ceil() as usize;
    let (nx, ny, nz) = (n(h.x), n(h.y), n(h.z));
    for i in 0..=nx {
        for j in 0..=ny {
            for k in 0..=nz {
                if i == 0 || j == 0 || k == 0 || i == nx || j == ny || k == nz {
                    pts.push(Vector3::new(
                        -h.x + 2.0 * h.x * i as f64 / nx as f64,
                        -h.y + 2.0 * h.y * j as f64 / ny as f64,
                        -h.z + 2.0 * h.z * k as f64 / nz as f64,
                    ));
                }
            }
        }
    }
    pts
}

fn cylinder_surface(r: f64, hl: f64, s: f64) -> Vec<Vector3<f64>> {
    let mut pts = Vec::new();
    let na = (2.0 * std::f64::consts::PI * r / s).ceil() as usize;
    let nz = (2.0 * hl / s).ceil() as usize;
    let nr = (r / s).ceil() as usize;
    for a in 0..na {
        let t = 2.0 * std::f64::consts::PI * a as f64 / na as f64;
        for k in 0..=nz {
            pts.push(Vector3::new(
                r * t.cos(),
                r * t.sin(),
                -hl + 2.0 * hl * k as f64 / nz as f64,
            ));
        }
        for q in 0..=nr {
            let rr = r * q as f64 / nr as f64;
            pts.push(Vector3::new(rr * t.cos(), rr * t.sin(), hl));
            pts.push(Vector3::new(rr * t.cos(), rr * t.sin(), -hl));
        }
    }
    pts
}

fn brute(surface: &[Vector3<f64>], p: &Vector3<f64>) -> f64 {
    surface
        .iter()
        .map(|s| (s - p).norm())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn rotated_box_and_cylinder_distances_match_brute_force() {
    let mut rng = Lcg::new(30);
    let step = 0.004;
    for trial in 0..6 {
        let center = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        let rpy = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        ];
        let rot = rotation_from_rpy(rpy);
        let (shape, local) = if trial % 2 == 0 {
            let size = Vector3::new(
                rng.uniform(0.1, 0.4),
                rng.uniform(0.1, 0.4),
                rng.uniform(0.1, 0.4),
            );
            (
                Primitive::cuboid(center, size, rpy),
                box_surface(size / 2.0, step),
            )
        } else {
            let (r, l) = (rng.uniform(0.05, 0.2), rng.uniform(0.1, 0.4));
            (
                Primitive::cylinder(center, r, l, rpy),
                cylinder_surface(r, l / 2.0, step),
            )
        };
        let surface: Vec<Vector3<f64>> = local.iter().map(|q| center + rot * q).collect();
        for _ in 0..150 {
            let p = center
                + Vector3::new(
                    rng.uniform(-0.5, 0.5),
                    rng.uniform(-0.5, 0.5),
                    rng.uniform(-0.5, 0.5),
                );
            let exact = shape.signed_distance(&p);
            let b = brute(&surface, &p);
            // The sampled surface is within step·√3/2 of every true surface point.
            assert!(
                b >= exact.abs() - 1e-12,
                "trial {trial}: brute {b} < exact {exact}"
            );
            assert!(
                b - exact.abs() < step,
                "trial {trial}: brute {b}, exact {exact}"
            );
        }
        let (lo, hi) = shape.bounds();
        for q in &surface {
            assert!(
                (0..3).all(|a| q[a] >= lo[a] - 1e-12 && q[a] <= hi[a] + 1e-12),
                "bounds miss {q:?}"
            );
        }
    }
}

#[test]
fn sphere_and_planar_distances_are_analytic() {
    let mut rng = Lcg::new(31);
    let s = Primitive::Sphere {
        center: Vector3::new(0.1, 0.2, 0.3),
        radius: 0.25,
    };
    let c = Primitive2::Circle {
        center: Vector2::new(-1.0, 2.0),
        radius: 0.5,
    };
    let r = Primitive2::rectangle(Vector2::new(0.5, -0.5), Vector2::new(0.6, 0.2), 0.7);
    for _ in 0..200 {
        let p = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        assert!(
            (s.signed_distance(&p) - ((p - Vector3::new(0.1, 0.2, 0.3)).norm() - 0.25)).abs()
                < 1e-15
        );
        let q = Vector2::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
        assert!(
            (c.signed_distance(&q) - ((q - Vector2::new(-1.0, 2.0)).norm() - 0.5)).abs() < 1e-15
        );
        // The rotated rectangle equals a box of the same shape seen through the inverse yaw.
        let b = Primitive::cuboid(
            Vector3::new(0.5, -0.5, 0.0),
            Vector3::new(0.6, 0.2, 10.0),
            [0.0, 0.0, 0.7],
        );
        let d3 = b.signed_distance(&Vector3::new(q.x, q.y, 0.0));
        assert!((r.signed_distance(&q) - d3).abs() < 1e-12);
    }
}

#[test]
fn scaled_rotated_mesh_box_matches_the_analytic_box() {
    let mut rng = Lcg::new(32);
    let unit = box_soup(Vector3::new(1.0, 1.0, 1.0));
    let scale = Vector3::new(0.3, 0.2, 0.5);
    let xyz = Vector3::new(0.2, 0.1, -0.3);
    let rpy = [0.4, 0.3, -1.1];
    let mesh = MeshObstacle::new(&unit, xyz, rpy, scale).unwrap();
    let exact = Primitive::cuboid(xyz, scale, rpy);
    for _ in 0..500 {
        let p = xyz
            + Vector3::new(
                rng.uniform(-0.6, 0.6),
                rng.uniform(-0.6, 0.6),
                rng.uniform(-0.6, 0.6),
            );
        assert!(
            (mesh.signed_distance(&p) - exact.signed_distance(&p)).abs() < 1e-12,
            "at {p:?}"
        );
    }
    assert!(
        MeshObstacle::new(&unit, xyz, rpy, Vector3::new(1.0, 0.0, 1.0))
            .unwrap_err()
            .contains("scale")
    );
}
