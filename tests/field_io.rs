//! Field files: save → load round trips are bit-exact in every format, and malformed files give
//! clear errors (never a panic).

mod common;

use clamp::scene::io::{load_field, load_npy, read_binary, save_field, to_binary};
use clamp::scene::{Field, PlanarSdf, SignedDistanceField};
use common::Lcg;
use nalgebra::{Vector2, Vector3};
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-field-io-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fields(rng: &mut Lcg) -> Vec<Field> {
    let d3 = [7, 4, 5];
    let data3 = (0..140).map(|_| rng.uniform(-1.0, 1.0) / 3.0).collect();
    let data2 = (0..24).map(|_| rng.uniform(-1.0, 1.0) * 1e-7).collect();
    vec![
        Field::Spatial(
            SignedDistanceField::new(Vector3::new(-0.1, 0.3, 1.0 / 3.0), 0.017, d3, data3).unwrap(),
        ),
        Field::Planar(PlanarSdf::new(Vector2::new(-5.0, 2.5), 0.1, [6, 4], data2).unwrap()),
    ]
}

fn same(a: &Field, b: &Field) {
    assert_eq!(a.dim(), b.dim());
    assert_eq!(a.dims(), b.dims());
    assert_eq!(
        a.origin().iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.origin().iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a.cell_size().to_bits(), b.cell_size().to_bits());
    let bits = |f: &Field| f.data().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a), bits(b));
}

#[test]
fn save_then_load_is_bit_exact_in_binary_npy_and_vol() {
    let dir = scratch("roundtrip");
    let mut rng = Lcg::new(1);
    for (i, f) in fields(&mut rng).iter().enumerate() {
        for ext in ["sdf", "npy", "vol"] {
            if ext == "vol" && f.dim() == 2 {
                let err = save_field(f, &dir.join("p.vol")).unwrap_err().to_string();
                assert!(err.contains("3D"), "{err}");
                continue;
            }
            let path = dir.join(format!("f{i}.{ext}"));
            save_field(f, &path).unwrap();
            same(f, &load_field(&path).unwrap());
        }
    }
}

#[test]
fn npy_files_are_numpy_arrays_indexed_by_node() {
    let dir = scratch("npy");
    let mut rng = Lcg::new(2);
    let f = fields(&mut rng).remove(0);
    let path = dir.join("f.npy");
    save_field(&f, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let header = String::from_utf8_lossy(&bytes[..128]);
    assert!(
        header.contains("'fortran_order': True") && header.contains("(7, 4, 5"),
        "{header}"
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("f.npy.json")).unwrap()).unwrap();
    assert_eq!(meta["cell_size"], 0.017);
    // Without the sidecar the placement is given explicitly.
    let again = load_npy(&path, &f.origin(), f.cell_size()).unwrap();
    same(&f, &again);
    assert!(load_npy(&path, &[0.0, 0.0], 0.1)
        .unwrap_err()
        .to_string()
        .contains("origin"));
}

#[test]
fn malformed_binary_files_are_refused_with_the_reason() {
    let mut rng = Lcg::new(3);
    let f = fields(&mut rng).remove(0);
    let good = to_binary(&f);
    let p = std::path::Path::new("x.sdf");
    let check = |bytes: &[u8], needle: &str| {
        let err = read_binary(bytes, p).unwrap_err().to_string();
        assert!(err.contains(needle), "{needle}: {err}");
    };
    check(&good[..good.len() - 8], "truncated");
    check(&good[..40], "too short");
    let mut extra = good.clone();
    extra.push(0);
    check(&extra, "bytes");
    let mut magic = good.clone();
    magic[0] = b'X';
    check(&magic, "CLAMPSDF");
    let mut version = good.clone();
    version[8] = 9;
    check(&version, "version 9");
    let mut dim = good.clone();
    dim[12] = 4;
    check(&dim, "dimension 4");
    let mut zero = good.clone();
    zero[16..24].copy_from_slice(&0u64.to_le_bytes());
    check(&zero, "needs");
    let mut huge = good.clone();
    huge[16..24].copy_from_slice(&u64::MAX.to_le_bytes());
    check(&huge, "too many");
    let mut cell = good.clone();
    cell[64..72].copy_from_slice(&(-0.5f64).to_le_bytes());
    check(&cell, "cell size -0.5");
    let mut nan = good.clone();
    nan[72 + 8 * 3..72 + 8 * 4].copy_from_slice(&f64::NAN.to_le_bytes());
    check(&nan, "index 3");
    let mut one = good;
    // A 1-node axis: 7 x 4 x 5 values re-declared as 28 x 1 x 5.
    one[16..24].copy_from_slice(&28u64.to_le_bytes());
    one[24..32].copy_from_slice(&1u64.to_le_bytes());
    check(&one, "at least 2");
}

#[test]
fn malformed_npy_and_vol_files_are_refused_with_the_reason() {
    let dir = scratch("bad");
    let mut rng = Lcg::new(4);
    let f = fields(&mut rng).remove(0);
    let npy = dir.join("f.npy");
    save_field(&f, &npy).unwrap();
    let bytes = std::fs::read(&npy).unwrap();
    std::fs::write(&npy, &bytes[..bytes.len() - 100]).unwrap();
    let err = load_field(&npy).unwrap_err().to_string();
    assert!(err.contains("f.npy"), "{err}");
    std::fs::remove_file(dir.join("f.npy.json")).unwrap();
    save_field(&f, &npy).unwrap();
    std::fs::remove_file(dir.join("f.npy.json")).unwrap();
    assert!(load_field(&npy)
        .unwrap_err()
        .to_string()
        .contains("f.npy.json"));

    let vol = dir.join("v.vol");
    save_field(&f, &vol).unwrap();
    let data = std::fs::read_to_string(dir.join("v.vol.data")).unwrap();
    let cut: Vec<&str> = data.lines().take(50).collect();
    std::fs::write(dir.join("v.vol.data"), cut.join("\n")).unwrap();
    assert!(load_field(&vol)
        .unwrap_err()
        .to_string()
        .contains("expected 140 values, found 50"));
    std::fs::write(dir.join("v.vol.head"), "7 -4 5\n0 0 0\n0.1\n").unwrap();
    assert!(load_field(&vol).unwrap_err().to_string().contains("-4"));
    std::fs::write(dir.join("v.vol.head"), "7 4 5\n0 0 0\n0\n").unwrap();
    std::fs::write(dir.join("v.vol.data"), data.replace('\n', " ")).unwrap();
    assert!(load_field(&vol)
        .unwrap_err()
        .to_string()
        .contains("cell size 0"));

    std::fs::write(dir.join("junk.sdf"), b"hello").unwrap();
    assert!(load_field(&dir.join("junk.sdf"))
        .unwrap_err()
        .to_string()
        .contains("not a field file"));
    assert!(load_field(&dir.join("missing.sdf"))
        .unwrap_err()
        .to_string()
        .contains("missing.sdf"));
}
