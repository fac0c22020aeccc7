//! GPMP2's datasets are reproduced: WAMDeskDataset's occupancy and probe values from
//! gpmp2_datasets.md, and the extents of the others.

use clamp::scene::{Dataset, Field};

use nalgebra::Vector3;

#[test]
fn wam_desk_dataset_reproduces_gpmp2_probe_values_and_occupancy() {
    let ds = Dataset::WAMDeskDataset;
    assert_eq!(ds.map().map.occupied_count(), 325_160);
    let field = ds.field(&clamp::progress::Silent).unwrap();
    let Field::Spatial(f) = field else {
        panic!("WAMDeskDataset is 3D")
    };
    assert_eq!(f.dims(), [300, 300, 300]);
    for (p, expected) in [
        (Vector3::new(0.0, 0.0, 0.0), 0.442831797),
        (Vector3::new(0.4, 0.5, 0.0), 0.09),
        (Vector3::new(1.0, -0.1, -0.1), -0.02),
    ] {
        let d = f.signed_distance(&p).unwrap();
        assert!(
            (d - expected).abs() < 1e-9,
            "sdf({p:?}) = {d}, GPMP2 gives {expected}"
        );
    }
    // Occupied cells are at most −cell, free ones at least +cell.
    assert!(f.data().iter().all(|v| v.abs() >= 0.01 - 1e-15));
    let negative = f.data().iter().filter(|v| **v < 0.0).count();
    assert_eq!(negative, 325_160);
}

#[test]
fn every_dataset_builds_with_gpmp2_extents() {
    let expect: [(Dataset, &[usize], f64, &[f64]); 6] = [
        (
            Dataset::OneObstacleDataset,
            &[300, 300],
            0.01,
            &[-1.0, -1.0],
        ),
        (
            Dataset::TwoObstaclesDataset,
            &[300, 300],
            0.01,
            &[-1.0, -1.0],
        ),
        (
            Dataset::MultiObstacleDataset,
            &[400, 300],
            0.1,
            &[-20.0, -10.0],
        ),
        (Dataset::MobileMap1, &[999, 999], 0.01, &[-5.0, -5.0]),
        (
            Dataset::SmallDemo,
            &[200, 200, 200],
            0.01,
            &[-1.0, -1.0, -1.0],
        ),
        (
            Dataset::ClampBoxClosing,
            &[200, 200, 200],
            0.01,
            &[-1.0, -1.0, -1.0],
        ),
    ];
    for (ds, dims, cell, origin) in expect {
        let f = ds.field(&clamp::progress::Silent).unwrap();
        assert_eq!(f.dims(), dims, "{}", ds.name());
        assert_eq!(f.cell_size(), cell, "{}", ds.name());
        assert_eq!(f.origin(), origin, "{}", ds.name());
        assert!(
            f.data().iter().any(|v| *v < 0.0),
            "{} has no obstacle",
            ds.name()
        );
    }
    // SmallDemo: a 19-cell cube centred on 1-based index 150 (world 0.49).
    let f = Dataset::SmallDemo.field(&clamp::progress::Silent).unwrap();
    let f = f.as_spatial().unwrap();
    assert!((f.signed_distance(&Vector3::new(0.49, 0.49, 0.49)).unwrap() + 0.1).abs() < 1e-12);
    assert!(
        (f.signed_distance(&Vector3::new(0.49, 0.49, 0.49 + 0.10))
            .unwrap()
            - 0.01)
            .abs()
            < 1e-12
    );
    // CLAMP's box: 9 x 5 x 27 cells.
    assert_eq!(
        Dataset::ClampBoxClosing.map().map.occupied_count(),
        9 * 5 * 27
    );
}

/// `clamp check --dataset` tests the datasets' obstacles as boxes: each must be exactly the set
/// of occupied nodes it was made from, every node half a cell inside its box's faces.
#[test]
fn dataset_boxes_are_exactly_the_occupied_cells() {
    for ds in Dataset::ALL {
        if ds == Dataset::WAMDeskDataset {
            continue; // 27 M nodes; the same code path as SmallDemo
        }
        let m = ds.map();
        let [nx, ny, nz] = m.map.dims();
        let origin: Vec<f64> = (0..3)
            .map(|a| m.origin.get(a).copied().unwrap_or(0.0))
            .collect();
        let planar = m.dim == 2;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = Vector3::new(
                        origin[0] + i as f64 * m.cell_size,
                        origin[1] + j as f64 * m.cell_size,
                        origin[2] + k as f64 * m.cell_size,
                    );
                    let inside = m.boxes.iter().any(|(lo, hi)| {
                        (0..if planar { 2 } else { 3 }).all(|a| p[a] > lo[a] && p[a] < hi[a])
                    });
                    assert_eq!(
                        inside,
                        m.map.get(i, j, k),
                        "{}: node ({i}, {j}, {k}) at {p:?}",
                        ds.name()
                    );
                }
            }
        }
        let scene = m.scene();
        assert_eq!(scene.dim, m.dim);
        assert_eq!(
            scene.obstacles.len() + scene.obstacles_2d.len(),
            m.boxes.len(),
            "{}",
            ds.name()
        );
    }
}
