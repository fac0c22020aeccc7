//! Scenes and signed distance fields: what the obstacle factors query.
//!
//! - [`field`] holds the grid, one type for both dimensions ([`GridField`]; [`PlanarSdf`] in 2D,
//!   [`SignedDistanceField`] in 3D), with GPMP2's bilinear/trilinear interpolation and the
//!   analytic gradient of the interpolant; it is the Rust twin of
//!   `include/clamp/obstacle/{PlanarSDF,SignedDistanceField}.h` and agrees with them to the last
//!   bit. A query outside the grid returns a defined value and a flag; it never panics.
//! - [`edt`] builds a field from an occupancy grid by an exact signed Euclidean distance
//!   transform in linear time (GPMP2's rule: EDT to the occupied cells minus EDT to the free
//!   ones, times the cell size).
//! - [`primitives`] and [`mesh`] give exact signed distances to boxes (rotatable), spheres,
//!   cylinders, 2D boxes and circles, and to triangle meshes (STL, OBJ; signed with parry3d-f64).
//! - [`scene`] reads the JSON scene file (docs/scenes.md) and samples it on a grid;
//!   [`datasets`] builds GPMP2's named environments exactly as GPMP2 does.
//! - [`io`] saves and loads fields (clamp's binary format, NPY) and imports GPMP2's `.vol` files
//!   (a slice is drawn by [`crate::plot::plot_slice`]).
//! - `cpp` (feature `gtsam`) is the bridge to the C++ fields, used by the tests that hold both
//!   implementations to one contract.

pub mod datasets;
pub mod edt;
pub mod field;
pub mod io;
pub mod mesh;
pub mod primitives;
#[allow(clippy::module_inception)]
pub mod scene;

#[cfg(feature = "gtsam")]
pub mod cpp;

pub use datasets::Dataset;
pub use field::{Field, GridField, PlanarSdf, SdfQuery, SignedDistanceField};
pub use scene::{Scene, SceneSettings};

use std::path::PathBuf;

/// Everything that can go wrong reading, building, saving or loading a scene or a field. Each
/// variant names the file or field and the offending value.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// A grid or field parameter is unusable (zero/negative size, NaN, mismatched data).
    #[error("invalid grid: {0}")]
    InvalidGrid(String),
    /// A scene file entry is malformed; `at` says which entry (e.g. `boxes[2].size`).
    #[error("{file}: {at}: {message}")]
    InvalidScene {
        /// The scene file's path, or the name [`Scene::from_json`] was given.
        file: String,
        /// The entry at fault, as a JSON path (`boxes[2].size`), or `scene` or `JSON` for the
        /// file as a whole.
        at: String,
        /// What is wrong with it.
        message: String,
    },
    /// A dataset name [`Dataset::from_name`] does not know.
    #[error("unknown dataset {name:?}; known datasets: {known}")]
    UnknownDataset {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// A field or mesh file could not be read or is malformed.
    #[error("{path}: {message}")]
    File {
        /// The field or mesh file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file read or written.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A query or operation needs a field of the other dimension.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// The C++ field refused its input or a query (through the bridge).
    #[error("C++ field: {0}")]
    Cpp(String),
}

impl SceneError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        SceneError::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        SceneError::File {
            path: path.into(),
            message: message.into(),
        }
    }
}
