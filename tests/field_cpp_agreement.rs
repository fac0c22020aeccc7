//! The Rust and C++ fields are two implementations of one contract: same values and gradients
//! (to 1e-12; in practice bit for bit), same out-of-range behaviour, and each reads the files the
//! other side writes.
#![cfg(feature = "gtsam")]

mod common;

use clamp::scene::cpp::{CppField, CppPlanarSdf, CppSignedDistanceField};
use clamp::scene::io::{export_vol, save_binary};
use clamp::scene::{Field, PlanarSdf, SignedDistanceField};
use clamp::solver::gtsam::cpp_twin;
use common::Lcg;
use nalgebra::{Vector2, Vector3};
use std::sync::Arc;

fn random_field(rng: &mut Lcg, dims: [usize; 3]) -> SignedDistanceField {
    let origin = Vector3::new(
        rng.uniform(-2.0, 0.0),
        rng.uniform(-2.0, 0.0),
        rng.uniform(-1.0, 1.0),
    );
    let n = dims.iter().product();
    let data = (0..n).map(|_| rng.uniform(-0.5, 1.5)).collect();
    SignedDistanceField::new(origin, rng.uniform(0.01, 0.2), dims, data).unwrap()
}

fn random_planar(rng: &mut Lcg, dims: [usize; 2]) -> PlanarSdf {
    let origin = Vector2::new(rng.uniform(-2.0, 0.0), rng.uniform(-2.0, 0.0));
    let data = (0..dims[0] * dims[1])
        .map(|_| rng.uniform(-0.5, 1.5))
        .collect();
    PlanarSdf::new(origin, rng.uniform(0.01, 0.2), dims, data).unwrap()
}

/// Points inside, on nodes and faces, and outside (including far away and NaN).
fn points_3d(rng: &mut Lcg, f: &SignedDistanceField, n: usize) -> Vec<Vector3<f64>> {
    let (lo, hi) = (f.origin(), f.upper());
    let mut pts: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let margin = if i % 4 == 0 { 0.3 } else { 0.0 };
            Vector3::from_fn(|a, _| rng.uniform(lo[a] - margin, hi[a] + margin))
        })
        .collect();
    pts.push(lo);
    pts.push(hi);
    pts.push(f.node(1, 0, 1));
    pts.push(Vector3::new(hi.x, lo.y, (lo.z + hi.z) / 2.0));
    pts.push(Vector3::new(1e6, -1e6, 0.0));
    pts.push(Vector3::new(f64::NAN, lo.y, lo.z));
    pts
}

#[test]
fn rust_and_cpp_3d_fields_agree_on_values_gradients_and_range() {
    let mut rng = Lcg::new(20);
    for dims in [[2, 2, 2], [7, 5, 4], [13, 9, 11], [3, 17, 2]] {
        let f = random_field(&mut rng, dims);
        let c = CppSignedDistanceField::new(&f).unwrap();
        assert_eq!(c.data(), f.data());
        for p in points_3d(&mut rng, &f, 400) {
            let r = f.query(&p);
            let q = c.query(&p).unwrap();
            assert_eq!(r.in_range, q.in_range, "at {p:?}");
            assert!(
                (r.distance - q.distance).abs() <= 1e-12,
                "at {p:?}: {} vs {}",
                r.distance,
                q.distance
            );
            assert!((r.gradient - q.gradient).abs().max() <= 1e-12, "at {p:?}");
            match (
                f.signed_distance_and_gradient(&p),
                c.signed_distance_and_gradient(&p),
            ) {
                (Ok((d1, g1)), Ok((d2, g2))) => {
                    assert!((d1 - d2).abs() <= 1e-12 && (g1 - g2).abs().max() <= 1e-12);
                    assert_eq!(d1, r.distance);
                    assert!((c.signed_distance(&p).unwrap() - d1).abs() <= 1e-12);
                }
                (Err(_), Err(e)) => {
                    assert!(!r.in_range);
                    assert!(e.to_string().contains("out of range"), "{e}");
                    assert!(c.signed_distance(&p).is_err());
                }
                (a, b) => panic!("at {p:?}: Rust {a:?}, C++ {:?}", b.map(|_| ())),
            }
        }
    }
}

#[test]
fn rust_and_cpp_2d_fields_agree_on_values_gradients_and_range() {
    let mut rng = Lcg::new(21);
    for dims in [[2, 2], [9, 4], [31, 17]] {
        let f = random_planar(&mut rng, dims);
        let c = CppPlanarSdf::new(&f).unwrap();
        let (lo, hi) = (f.origin(), f.upper());
        let mut pts: Vec<Vector2<f64>> = (0..500)
            .map(|i| {
                let m = if i % 3 == 0 { 0.5 } else { 0.0 };
                Vector2::new(
                    rng.uniform(lo.x - m, hi.x + m),
                    rng.uniform(lo.y - m, hi.y + m),
                )
            })
            .collect();
        pts.extend([lo, hi, Vector2::new(f64::NAN, 0.0)]);
        for p in pts {
            let r = f.query(&p);
            let q = c.query(&p).unwrap();
            assert_eq!(r.in_range, q.in_range, "at {p:?}");
            assert!((r.distance - q.distance).abs() <= 1e-12, "at {p:?}");
            assert!((r.gradient - q.gradient).abs().max() <= 1e-12, "at {p:?}");
            assert_eq!(f.signed_distance(&p).is_ok(), c.signed_distance(&p).is_ok());
            if let (Ok((d1, g1)), Ok((d2, g2))) = (
                f.signed_distance_and_gradient(&p),
                c.signed_distance_and_gradient(&p),
            ) {
                assert!((d1 - d2).abs() <= 1e-12 && (g1 - g2).abs().max() <= 1e-12);
            }
        }
    }
}

#[test]
fn cpp_reads_the_files_rust_writes_bit_exact() {
    let mut rng = Lcg::new(22);
    let dir = std::env::temp_dir().join(format!("clamp-field-cpp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = random_field(&mut rng, [6, 5, 4]);
    let path = dir.join("f.sdf");
    save_binary(&Field::Spatial(f.clone()), &path).unwrap();
    let c = CppSignedDistanceField::load(&path).unwrap();
    assert_eq!(c.data(), f.data());
    assert_eq!(c.origin(), f.origin().as_slice());
    assert_eq!(c.dims(), f.dims());
    assert_eq!(c.cell_size(), f.cell_size());
    let prefix = dir.join("f");
    export_vol(&f, &prefix).unwrap();
    let v = CppSignedDistanceField::read_vol(&prefix).unwrap();
    assert_eq!(v.data(), f.data());
    assert_eq!(v.origin(), f.origin().as_slice());

    let p = random_planar(&mut rng, [5, 8]);
    let path2 = dir.join("p.sdf");
    save_binary(&Field::Planar(p.clone()), &path2).unwrap();
    let c2 = CppPlanarSdf::load(&path2).unwrap();
    assert_eq!(c2.data(), p.data());
    assert!(CppSignedDistanceField::load(&path2)
        .unwrap_err()
        .to_string()
        .contains("2D"));

    // A truncated file is refused by C++ too.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
    assert!(CppSignedDistanceField::load(&path)
        .unwrap_err()
        .to_string()
        .contains("bytes"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cpp_refuses_invalid_grids_with_a_message_instead_of_aborting() {
    // (origin, cell size, dims, number of values, what the error must mention)
    type BadGrid<'a> = (&'a [f64], f64, &'a [usize], usize, &'a str);
    let cases: [BadGrid; 5] = [
        (&[0.0, 0.0, 0.0], 0.0, &[2, 2, 2], 8, "cell size"),
        (&[0.0, 0.0, 0.0], -0.1, &[2, 2, 2], 8, "cell size"),
        (&[0.0, 0.0, 0.0], 0.1, &[2, 2, 2], 7, "values for a grid"),
        (&[0.0, f64::NAN, 0.0], 0.1, &[2, 2, 2], 8, "origin"),
        (&[0.0, 0.0], 0.1, &[2, 2, 2], 8, "origin"),
    ];
    for (origin, cell, dims, n, needle) in cases {
        let err = CppSignedDistanceField::from_parts(origin, cell, dims, &vec![0.0; n])
            .map(|_| ())
            .expect_err("C++ accepted an invalid grid")
            .to_string();
        assert!(err.contains(needle), "{err}");
    }
    let err = CppPlanarSdf::from_parts(&[0.0, 0.0], 0.1, &[1, 4], &[0.0; 4])
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("at least 2"), "{err}");
}

#[test]
fn the_gtsam_backend_makes_one_cpp_twin_per_field_and_it_agrees_with_the_field() {
    let mut rng = Lcg::new(41);
    let field = Arc::new(Field::from(random_field(&mut rng, [6, 5, 4])));
    let first = cpp_twin(&field).unwrap();
    assert!(
        Arc::ptr_eq(&first, &cpp_twin(&Arc::clone(&field)).unwrap()),
        "every solve on one field must reuse its twin"
    );
    // A copy of the field in another `Arc` is another field, with its own twin.
    let copy = Arc::new(field.as_ref().clone());
    assert!(!Arc::ptr_eq(&first, &cpp_twin(&copy).unwrap()));
    let (Field::Spatial(rust), CppField::Spatial(cpp)) = (field.as_ref(), first.as_ref()) else {
        panic!("a 3D field's twin is 3D");
    };
    for p in points_3d(&mut rng, rust, 50) {
        let (r, c) = (rust.query(&p), cpp.query(&p).unwrap());
        assert_eq!(r.in_range, c.in_range);
        assert!((r.distance - c.distance).abs() <= 1e-12);
    }
    let planar = Arc::new(Field::from(random_planar(&mut rng, [5, 7])));
    let twin = cpp_twin(&planar).unwrap();
    assert!(matches!(twin.as_ref(), CppField::Planar(_)));
    assert!(Arc::ptr_eq(&twin, &cpp_twin(&planar).unwrap()));
    // The cache holds no field alive, and lets a dropped field's twin go at the next lookup.
    let (gone, cache_only) = (Arc::downgrade(&field), Arc::downgrade(&first));
    drop((field, first));
    assert!(gone.upgrade().is_none());
    cpp_twin(&planar).unwrap();
    assert!(
        cache_only.upgrade().is_none(),
        "a dropped field's twin was kept"
    );
}

/// 64-bit FNV-1a over the values' bit patterns, little-endian bytes in order: the digest
/// `clamp::fieldDigest` computes on the C++ side (include/clamp/obstacle/Datasets.h).
fn field_digest(values: &[f64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for byte in v.to_bits().to_le_bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

#[test]
fn the_cpp_dataset_fields_equal_the_rust_ones_cell_for_cell() {
    // cpp/tests/testGpmp2Compat.cpp asserts the same digests of the fields C++'s
    // generate3Ddataset + signedDistanceField3D build: equal digests of all 27 M (8 M) values.
    for (name, occupied, digest) in [
        ("WAMDeskDataset", 325_160, 0x1a87_dc20_6efe_f58a_u64),
        ("SmallDemo", 6_859, 0x0fd6_3b3b_7986_599b),
    ] {
        let dataset = clamp::scene::datasets::Dataset::from_name(name).unwrap();
        assert_eq!(dataset.map().map.occupied_count(), occupied, "{name}");
        let Field::Spatial(field) = dataset.field(&clamp::progress::Silent).unwrap() else {
            panic!("{name} is a 3D dataset");
        };
        assert_eq!(field_digest(field.data()), digest, "{name}");
    }
}
