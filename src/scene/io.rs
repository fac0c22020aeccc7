//! Saving and loading fields.
//!
//! **clamp's binary field format** (`.sdf`, version 1; also read by the C++
//! `clamp::loadSignedDistanceField` / `clamp::loadPlanarSDF`; see `docs/field-format.md`). All
//! numbers little-endian:
//!
//! | offset | size | content |
//! |---|---|---|
//! | 0 | 8 | magic `CLAMPSDF` (ASCII) |
//! | 8 | 4 | u32 format version = 1 |
//! | 12 | 4 | u32 dimension, 2 or 3 |
//! | 16 | 24 | u64 node counts nx, ny, nz (nz = 1 in 2D) |
//! | 40 | 24 | f64 origin x, y, z (z = 0 in 2D): the position of node (0, 0, 0) |
//! | 64 | 8 | f64 cell size (metres) |
//! | 72 | 8·nx·ny·nz | f64 signed distances (metres), x fastest, then y, then z |
//!
//! The file ends right after the last value; anything shorter or longer is refused, as are a
//! non-finite origin or value, a cell size that is not positive, and fewer than 2 nodes on an
//! axis. numpy reads the values with
//! `np.fromfile(f, '<f8', offset=72).reshape((nz, ny, nx))` (index `[k, j, i]`).
//!
//! **NPY** (`.npy`): the values as an array of shape (nx, ny, nz) (or (nx, ny)) in Fortran order,
//! so `a[i, j, k]` is node (i, j, k); the origin and cell size go to a sidecar `<file>.npy.json`
//! (`{"origin": [...], "cell_size": c}`). Loading accepts either order and f64 or f32 values of
//! either byte order, and at least 2 nodes on every axis.
//!
//! **GPMP2's `.vol`**: `<prefix>.vol.head` holds "nx ny nz", "origin x y z" and the cell size as
//! text; `<prefix>.vol.data` the values as text with x outermost, then y, then z innermost
//! (GPMP2's `readSDFvolfile`). 3D only.

use super::field::{Field, SignedDistanceField};
use super::SceneError;
use nalgebra::Vector3;
use npyz::WriterBuilder;
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"CLAMPSDF";
const VERSION: u32 = 1;
const HEADER: usize = 72;

/// The file kinds a field can be saved as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldFormat {
    /// clamp's binary format (any extension other than the ones below; `.sdf` by convention).
    Binary,
    /// `.npy` plus the `.npy.json` sidecar.
    Npy,
    /// GPMP2's `.vol.head` + `.vol.data` (a path ending in `.vol`, `.vol.head` or `.vol.data`).
    Vol,
}

impl FieldFormat {
    /// The format a path names, by its ending, case-insensitively: `.npy` is NPY, `.vol`,
    /// `.vol.head` and `.vol.data` are GPMP2's, anything else is the binary format.
    pub fn for_path(path: &Path) -> FieldFormat {
        let name = path.to_string_lossy().to_ascii_lowercase();
        if name.ends_with(".npy") {
            FieldFormat::Npy
        } else if name.ends_with(".vol")
            || name.ends_with(".vol.head")
            || name.ends_with(".vol.data")
        {
            FieldFormat::Vol
        } else {
            FieldFormat::Binary
        }
    }
}

/// Saves in the format the path's extension names ([`FieldFormat::for_path`]).
pub fn save_field(field: &Field, path: &Path) -> Result<(), SceneError> {
    match FieldFormat::for_path(path) {
        FieldFormat::Binary => save_binary(field, path),
        FieldFormat::Npy => save_npy(field, path),
        FieldFormat::Vol => match field {
            Field::Spatial(f) => export_vol(f, &vol_prefix(path)),
            Field::Planar(_) => Err(SceneError::file(
                path,
                "GPMP2's .vol format holds 3D fields only",
            )),
        },
    }
}

/// Loads a field, recognising clamp's binary format and NPY by their magic bytes and GPMP2's
/// `.vol` by the path.
pub fn load_field(path: &Path) -> Result<Field, SceneError> {
    if FieldFormat::for_path(path) == FieldFormat::Vol {
        return import_vol(&vol_prefix(path)).map(Field::Spatial);
    }
    let bytes = crate::input_file::read(path).map_err(|e| SceneError::io(path, e))?;
    if bytes.starts_with(MAGIC) {
        read_binary(&bytes, path)
    } else if bytes.starts_with(b"\x93NUMPY") {
        let meta = read_npy_sidecar(path)?;
        npy_from_bytes(&bytes, path, &meta.0, meta.1)
    } else {
        Err(SceneError::file(
            path,
            "not a field file: neither clamp's binary format (CLAMPSDF), NPY, nor a .vol path",
        ))
    }
}

fn vol_prefix(path: &Path) -> PathBuf {
    let s = path.to_string_lossy();
    for suffix in [".vol.head", ".vol.data", ".vol"] {
        if let Some(stripped) = s.strip_suffix(suffix) {
            return PathBuf::from(stripped);
        }
    }
    path.to_path_buf()
}

/// Header fields shared by both dimensions: (dimension, [nx, ny, nz], [ox, oy, oz], cell).
fn layout(field: &Field) -> (u32, [u64; 3], [f64; 3], f64) {
    match field {
        Field::Planar(f) => (
            2,
            [f.dims()[0] as u64, f.dims()[1] as u64, 1],
            [f.origin().x, f.origin().y, 0.0],
            f.cell_size(),
        ),
        Field::Spatial(f) => (
            3,
            f.dims().map(|n| n as u64),
            [f.origin().x, f.origin().y, f.origin().z],
            f.cell_size(),
        ),
    }
}

/// The bytes of a field in clamp's binary format.
pub fn to_binary(field: &Field) -> Vec<u8> {
    let (dim, n, origin, cell) = layout(field);
    let data = field.data();
    let mut out = Vec::with_capacity(HEADER + 8 * data.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&dim.to_le_bytes());
    for v in n {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in origin {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&cell.to_le_bytes());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Saves `field` in clamp's binary format (docs/field-format.md), whatever `path`'s extension.
pub fn save_binary(field: &Field, path: &Path) -> Result<(), SceneError> {
    std::fs::write(path, to_binary(field)).map_err(|e| SceneError::io(path, e))
}

/// Parses clamp's binary format; `path` is only used in messages.
pub fn read_binary(bytes: &[u8], path: &Path) -> Result<Field, SceneError> {
    let fail = |m: String| SceneError::file(path, m);
    if bytes.len() < HEADER {
        return Err(fail(format!(
            "{} bytes is too short for a clamp field header ({HEADER} bytes)",
            bytes.len()
        )));
    }
    if &bytes[..8] != MAGIC {
        return Err(fail("not a clamp field file (no CLAMPSDF magic)".into()));
    }
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap_or([0; 4]));
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap_or([0; 8]));
    let f64_at = |o: usize| f64::from_bits(u64_at(o));
    let version = u32_at(8);
    if version != VERSION {
        return Err(fail(format!(
            "unsupported field format version {version} (this build reads {VERSION})"
        )));
    }
    let dim = u32_at(12);
    if dim != 2 && dim != 3 {
        return Err(fail(format!("dimension {dim} is not 2 or 3")));
    }
    let n = [u64_at(16), u64_at(24), u64_at(32)];
    if dim == 2 && n[2] != 1 {
        return Err(fail(format!("a 2D field must have nz = 1, found {}", n[2])));
    }
    let count = n
        .iter()
        .try_fold(1u64, |a, &v| a.checked_mul(v))
        .and_then(|c| c.checked_mul(8).map(|b| (c, b)));
    let expected = count.and_then(|(_, b)| b.checked_add(HEADER as u64));
    if expected != Some(bytes.len() as u64) {
        return Err(fail(format!(
            "a grid of {} x {} x {} needs {} bytes, the file has {} (truncated or not a field)",
            n[0],
            n[1],
            n[2],
            expected.map_or("too many".to_string(), |e| e.to_string()),
            bytes.len()
        )));
    }
    let origin = [f64_at(40), f64_at(48), f64_at(56)];
    let cell = f64_at(64);
    let data: Vec<f64> = bytes[HEADER..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect();
    let nodes = n.map(|v| v as usize);
    let axes = dim as usize;
    Field::from_grid(&origin[..axes], cell, &nodes[..axes], data).map_err(|e| fail(e.to_string()))
}

/// The field of `data` (x fastest) on a grid of `nodes` from `origin` with cell size `cell`:
/// planar for two axes, spatial for three. Both readers end here once the file is parsed.
fn sidecar(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".json");
    PathBuf::from(s)
}

/// Writes `<path>` (NPY) and `<path>.json` (origin and cell size).
pub fn save_npy(field: &Field, path: &Path) -> Result<(), SceneError> {
    let io = |e: std::io::Error| SceneError::io(path, e);
    let shape: Vec<u64> = field.dims().iter().map(|&n| n as u64).collect();
    let file = std::fs::File::create(path).map_err(io)?;
    let mut writer = npyz::WriteOptions::<f64>::new()
        .default_dtype()
        .shape(&shape)
        .order(npyz::Order::Fortran)
        .writer(std::io::BufWriter::new(file))
        .begin_nd()
        .map_err(io)?;
    writer.extend(field.data().iter().copied()).map_err(io)?;
    writer.finish().map_err(io)?;
    let meta = serde_json::json!({
        "origin": field.origin(),
        "cell_size": field.cell_size(),
        "layout": "a[i, j(, k)] is node (i, j(, k)) at origin + (i, j(, k)) * cell_size",
    });
    let side = sidecar(path);
    let mut f = std::fs::File::create(&side).map_err(|e| SceneError::io(&side, e))?;
    writeln!(f, "{meta:#}").map_err(|e| SceneError::io(&side, e))?;
    Ok(())
}

fn read_npy_sidecar(path: &Path) -> Result<(Vec<f64>, f64), SceneError> {
    let side = sidecar(path);
    let text = crate::input_file::read_to_string(&side).map_err(|e| {
        SceneError::file(
            path,
            format!(
                "an NPY field needs its sidecar {} with \"origin\" and \"cell_size\" (as \
                 `clamp sdf --out x.npy` writes it): {e}",
                side.display()
            ),
        )
    })?;
    parse_npy_sidecar(&text, &side)
}

/// Parses the `<file>.npy.json` sidecar held in memory: (origin, cell size); `path` names it in
/// errors.
pub fn parse_npy_sidecar(text: &str, path: &Path) -> Result<(Vec<f64>, f64), SceneError> {
    #[derive(serde::Deserialize)]
    struct Meta {
        origin: Vec<f64>,
        cell_size: f64,
    }
    let meta: Meta = serde_json::from_str(text)
        .map_err(|e| SceneError::file(path, format!("not field metadata: {e}")))?;
    Ok((meta.origin, meta.cell_size))
}

/// Loads an NPY array placed at `origin` with `cell_size` (2 or 3 axes, matching the array).
pub fn load_npy(path: &Path, origin: &[f64], cell_size: f64) -> Result<Field, SceneError> {
    let bytes = crate::input_file::read(path).map_err(|e| SceneError::io(path, e))?;
    npy_from_bytes(&bytes, path, origin, cell_size)
}

/// Parses an NPY field held in memory ([`load_npy`]); `path` is only used in messages.
pub fn npy_from_bytes(
    bytes: &[u8],
    path: &Path,
    origin: &[f64],
    cell: f64,
) -> Result<Field, SceneError> {
    let fail = |m: String| SceneError::file(path, m);
    let npy = crate::npy::parse(bytes).map_err(fail)?;
    let shape = npy.shape.clone();
    if shape.len() != 2 && shape.len() != 3 {
        return Err(fail(format!(
            "an NPY field must have 2 or 3 axes, this one has shape {shape:?}"
        )));
    }
    if origin.len() != shape.len() {
        return Err(fail(format!(
            "origin {origin:?} does not match the array's {} axes",
            shape.len()
        )));
    }
    // Before the reordering loops run over the axes: with one empty axis the others could be
    // any size at no cost in data.
    if let Some(n) = shape.iter().find(|&&n| n < 2) {
        return Err(fail(format!(
            "shape {shape:?}: an axis of {n} node(s); a field needs at least 2 nodes on every axis"
        )));
    }
    let values = npy.values();
    // Node (i, j[, k]) is a[i, j[, k]]; bring C-ordered data to x fastest.
    let data = if npy.fortran_order {
        values
    } else {
        let mut out = vec![0.0; values.len()];
        let (nx, ny) = (shape[0], shape[1]);
        let nz = if shape.len() == 3 { shape[2] } else { 1 };
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    out[i + nx * (j + ny * k)] = values[(i * ny + j) * nz + k];
                }
            }
        }
        out
    };
    Field::from_grid(origin, cell, &shape, data).map_err(|e| fail(e.to_string()))
}

fn with_suffix(prefix: &Path, suffix: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// Reads GPMP2's `<prefix>.vol.head` and `<prefix>.vol.data`.
pub fn import_vol(prefix: &Path) -> Result<SignedDistanceField, SceneError> {
    let head_path = with_suffix(prefix, ".vol.head");
    let data_path = with_suffix(prefix, ".vol.data");
    let head =
        crate::input_file::read_to_string(&head_path).map_err(|e| SceneError::io(&head_path, e))?;
    let data =
        crate::input_file::read_to_string(&data_path).map_err(|e| SceneError::io(&data_path, e))?;
    parse_vol(&head, &head_path, &data, &data_path)
}

/// Parses GPMP2's `.vol` pair held in memory ([`import_vol`]); the paths are only used in
/// messages.
pub fn parse_vol(
    head: &str,
    head_path: &Path,
    text: &str,
    data_path: &Path,
) -> Result<SignedDistanceField, SceneError> {
    let words: Vec<&str> = head.split_whitespace().collect();
    if words.len() < 7 {
        return Err(SceneError::file(
            head_path,
            format!(
                "expected nx ny nz, origin x y z and the cell size (7 numbers), found {}",
                words.len()
            ),
        ));
    }
    let mut dims = [0usize; 3];
    for a in 0..3 {
        dims[a] = words[a]
            .parse::<usize>()
            .ok()
            .filter(|&n| (2..=1 << 20).contains(&n))
            .ok_or_else(|| {
                SceneError::file(
                    head_path,
                    format!(
                        "node count {:?} is not a whole number from 2 to 2^20",
                        words[a]
                    ),
                )
            })?;
    }
    let num = |i: usize| {
        words[i]
            .parse::<f64>()
            .map_err(|_| SceneError::file(head_path, format!("{:?} is not a number", words[i])))
    };
    let origin = Vector3::new(num(3)?, num(4)?, num(5)?);
    let cell = num(6)?;
    let [nx, ny, nz] = dims;
    let total = nx * ny * nz;
    // The head alone must not make us allocate gigabytes: the same limit as a scene's grid.
    let limit = super::scene::SceneSettings::default().max_nodes;
    if total > limit {
        return Err(SceneError::file(
            head_path,
            format!("a grid of {nx} x {ny} x {nz} nodes exceeds the limit of {limit} nodes"),
        ));
    }
    // Every value takes at least one character and a separator: refuse a head that announces more
    // than the data could hold before allocating for it.
    if total > text.len() / 2 + 1 {
        return Err(SceneError::file(
            data_path,
            format!(
                "the head announces {nx} x {ny} x {nz} = {total} values, more than {} bytes of \
                 data can hold",
                text.len()
            ),
        ));
    }
    let mut data = vec![0.0; total];
    let mut values = text.split_whitespace();
    for x in 0..nx {
        for y in 0..ny {
            for z in 0..nz {
                let n = (x * ny + y) * nz + z + 1;
                let word = values.next().ok_or_else(|| {
                    SceneError::file(
                        data_path,
                        format!("expected {total} values, found {}", n - 1),
                    )
                })?;
                data[x + nx * (y + ny * z)] = word.parse::<f64>().map_err(|_| {
                    SceneError::file(data_path, format!("value {n} ({word:?}) is not a number"))
                })?;
            }
        }
    }
    if values.next().is_some() {
        return Err(SceneError::file(
            data_path,
            format!("more than the {total} values the head announces"),
        ));
    }
    SignedDistanceField::new(origin, cell, dims, data)
        .map_err(|e| SceneError::file(head_path, e.to_string()))
}

/// Writes GPMP2's `<prefix>.vol.head` and `<prefix>.vol.data` (values with 17 significant
/// digits, so they read back exactly).
pub fn export_vol(field: &SignedDistanceField, prefix: &Path) -> Result<(), SceneError> {
    let head_path = with_suffix(prefix, ".vol.head");
    let data_path = with_suffix(prefix, ".vol.data");
    let [nx, ny, nz] = field.dims();
    let o = field.origin();
    std::fs::write(
        &head_path,
        format!(
            "{nx} {ny} {nz}\n{:?} {:?} {:?}\n{:?}\n",
            o.x,
            o.y,
            o.z,
            field.cell_size()
        ),
    )
    .map_err(|e| SceneError::io(&head_path, e))?;
    let file = std::fs::File::create(&data_path).map_err(|e| SceneError::io(&data_path, e))?;
    let mut w = std::io::BufWriter::new(file);
    let io = |e: std::io::Error| SceneError::io(&data_path, e);
    for x in 0..nx {
        for y in 0..ny {
            for z in 0..nz {
                writeln!(w, "{:?}", field.value(x, y, z)).map_err(io)?;
            }
        }
    }
    w.flush().map_err(io)
}
