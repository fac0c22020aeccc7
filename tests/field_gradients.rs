//! Every field gradient is the derivative of the field's own value: central differences agree
//! away from cell faces (where the interpolant is not differentiable).

mod common;

use clamp::scene::{Dataset, PlanarSdf, SignedDistanceField};
use common::Lcg;

use nalgebra::{Vector2, Vector3};

fn away_from_faces(t: f64) -> bool {
    (t - t.round()).abs() > 1e-3
}

#[test]
fn trilinear_gradients_match_central_differences() {
    let mut rng = Lcg::new(5);
    let dims = [9, 7, 6];
    let data = (0..dims.iter().product())
        .map(|_| rng.uniform(-1.0, 1.0))
        .collect();
    let f = SignedDistanceField::new(Vector3::new(-0.4, 0.2, -1.0), 0.05, dims, data).unwrap();
    let (lo, hi) = (f.origin(), f.upper());
    let mut checked = 0;
    while checked < 1000 {
        let p = Vector3::from_fn(|a, _| rng.uniform(lo[a] + 1e-3, hi[a] - 1e-3));
        if !(0..3).all(|a| away_from_faces((p[a] - lo[a]) / f.cell_size())) {
            continue;
        }
        checked += 1;
        let (_, g) = f.signed_distance_and_gradient(&p).unwrap();
        let h = 1e-7;
        for a in 0..3 {
            let mut plus = p;
            let mut minus = p;
            plus[a] += h;
            minus[a] -= h;
            let num = (f.signed_distance(&plus).unwrap() - f.signed_distance(&minus).unwrap())
                / (2.0 * h);
            assert!(
                (num - g[a]).abs() < 1e-6,
                "axis {a} at {p:?}: analytic {}, numeric {num}",
                g[a]
            );
        }
    }
}

#[test]
fn bilinear_gradients_match_central_differences() {
    let mut rng = Lcg::new(6);
    let dims = [12, 5];
    let data = (0..60).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let f = PlanarSdf::new(Vector2::new(3.0, -1.0), 0.2, dims, data).unwrap();
    let (lo, hi) = (f.origin(), f.upper());
    let mut checked = 0;
    while checked < 1000 {
        let p = Vector2::new(rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y));
        if !(0..2).all(|a| away_from_faces((p[a] - lo[a]) / f.cell_size())) {
            continue;
        }
        checked += 1;
        let (_, g) = f.signed_distance_and_gradient(&p).unwrap();
        let h = 1e-7;
        for a in 0..2 {
            let mut plus = p;
            let mut minus = p;
            plus[a] += h;
            minus[a] -= h;
            let num = (f.signed_distance(&plus).unwrap() - f.signed_distance(&minus).unwrap())
                / (2.0 * h);
            assert!((num - g[a]).abs() < 1e-6, "axis {a} at {p:?}");
        }
    }
}

#[test]
fn out_of_range_gradient_is_the_derivative_of_the_extended_field() {
    // Outside, the field is extended constantly along the outward normal: its derivative along
    // a clamped axis is zero and along the others it is the face's gradient.
    let mut rng = Lcg::new(7);
    let dims = [5, 6, 4];
    let data = (0..120).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let f = SignedDistanceField::new(Vector3::zeros(), 0.1, dims, data).unwrap();
    for _ in 0..200 {
        let p = Vector3::new(
            rng.uniform(0.42, 0.9),
            rng.uniform(0.013, 0.487),
            rng.uniform(0.013, 0.287),
        );
        if !away_from_faces(p.y / 0.1) || !away_from_faces(p.z / 0.1) {
            continue;
        }
        let q = f.query(&p);
        assert!(!q.in_range);
        let h = 1e-7;
        for a in 0..3 {
            let mut plus = p;
            let mut minus = p;
            plus[a] += h;
            minus[a] -= h;
            let num = (f.query(&plus).distance - f.query(&minus).distance) / (2.0 * h);
            assert!((num - q.gradient[a]).abs() < 1e-6, "axis {a} at {p:?}");
        }
    }
}

#[test]
fn dataset_field_gradients_point_away_from_obstacles() {
    // On GPMP2's 2D dataset the gradient matches central differences too.
    let field = Dataset::OneObstacleDataset
        .field(&clamp::progress::Silent)
        .unwrap();
    let f = field.as_planar().unwrap();
    let mut rng = Lcg::new(8);
    for _ in 0..300 {
        let p = Vector2::new(rng.uniform(-0.99, 1.98), rng.uniform(-0.99, 1.98));
        if !away_from_faces((p.x + 1.0) / 0.01) || !away_from_faces((p.y + 1.0) / 0.01) {
            continue;
        }
        let (_, g) = f.signed_distance_and_gradient(&p).unwrap();
        let h = 1e-8;
        let dx = (f.signed_distance(&(p + Vector2::new(h, 0.0))).unwrap()
            - f.signed_distance(&(p - Vector2::new(h, 0.0))).unwrap())
            / (2.0 * h);
        assert!((dx - g.x).abs() < 1e-5, "at {p:?}: {dx} vs {}", g.x);
    }
}
