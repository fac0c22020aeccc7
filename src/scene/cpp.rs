//! The C++ fields (`include/clamp/obstacle/`) through a `cxx` bridge (`cpp/bridge/field.*`),
//! so tests can hold the Rust and C++ implementations to one contract. Inputs are copied into
//! C++; every C++ exception comes back as [`SceneError::Cpp`]. The handles own the C++ field by
//! shared pointer, which is what the GTSAM obstacle factors share.
//!
//! The bridge has one C++ type per dimension ([`Sdf3`], [`Sdf2`]) with the same methods;
//! [`BridgeSdf`] names those methods once, so that one wrapper, [`CppGridField`], serves both.

use super::field::{Field, GridField, SdfQuery};
use super::SceneError;
use cxx::memory::UniquePtrTarget;
use cxx::UniquePtr;
use nalgebra::SVector;
use std::path::Path;

use crate::ffi::field as ffi;

pub use ffi::{FieldQuery, Sdf2, Sdf3};

// SAFETY: a C++ field is immutable after construction (it holds a `shared_ptr<const ...>` and
// every method the bridge exposes is `const` and touches no shared mutable state), so handles
// may move between and be shared by threads, as Rust fields are.
unsafe impl Send for ffi::Sdf3 {}
unsafe impl Sync for ffi::Sdf3 {}
unsafe impl Send for ffi::Sdf2 {}
unsafe impl Sync for ffi::Sdf2 {}

fn cpp_err(e: cxx::Exception) -> SceneError {
    SceneError::Cpp(e.what().to_string())
}

fn path_str(path: &Path) -> Result<&str, SceneError> {
    path.to_str()
        .ok_or_else(|| SceneError::file(path, "path is not valid UTF-8"))
}

/// A bridge type of a C++ field of `D` dimensions ([`Sdf3`] or [`Sdf2`]): the bridge's free
/// functions and methods for that dimension, under one name each.
pub trait BridgeSdf<const D: usize>: UniquePtrTarget + Sized {
    /// `new_sdf{D}`: a C++ field from a grid, validated by the C++ constructor.
    fn create(
        origin: &[f64],
        cell_size: f64,
        dims: &[usize],
        data: &[f64],
    ) -> Result<UniquePtr<Self>, cxx::Exception>;
    /// `load_sdf{D}`: clamp's binary format read by C++.
    fn load(path: &str) -> Result<UniquePtr<Self>, cxx::Exception>;
    /// The non-throwing query.
    fn query(&self, p: &[f64]) -> Result<ffi::FieldQuery, cxx::Exception>;
    /// GPMP2's throwing `getSignedDistance(p, g)`.
    fn signed_distance_gradient(&self, p: &[f64]) -> Result<ffi::FieldQuery, cxx::Exception>;
    /// GPMP2's throwing `getSignedDistance(p)`.
    fn signed_distance(&self, p: &[f64]) -> Result<f64, cxx::Exception>;
    /// The values, x fastest.
    fn data(&self) -> Vec<f64>;
    /// The position of node 0.
    fn origin(&self) -> Vec<f64>;
    /// Node counts per axis, x first.
    fn dims(&self) -> Vec<usize>;
    /// The distance between neighbouring nodes.
    fn cell_size(&self) -> f64;
}

/// Implements [`BridgeSdf`] for a bridge type by forwarding to its own functions.
macro_rules! bridge_sdf {
    ($ty:ident, $dim:literal, $create:ident, $load:ident) => {
        impl BridgeSdf<$dim> for ffi::$ty {
            fn create(
                origin: &[f64],
                cell_size: f64,
                dims: &[usize],
                data: &[f64],
            ) -> Result<UniquePtr<Self>, cxx::Exception> {
                ffi::$create(origin, cell_size, dims, data)
            }
            fn load(path: &str) -> Result<UniquePtr<Self>, cxx::Exception> {
                ffi::$load(path)
            }
            fn query(&self, p: &[f64]) -> Result<ffi::FieldQuery, cxx::Exception> {
                ffi::$ty::query(self, p)
            }
            fn signed_distance_gradient(
                &self,
                p: &[f64],
            ) -> Result<ffi::FieldQuery, cxx::Exception> {
                ffi::$ty::signed_distance_gradient(self, p)
            }
            fn signed_distance(&self, p: &[f64]) -> Result<f64, cxx::Exception> {
                ffi::$ty::signed_distance(self, p)
            }
            fn data(&self) -> Vec<f64> {
                ffi::$ty::data(self)
            }
            fn origin(&self) -> Vec<f64> {
                ffi::$ty::origin(self)
            }
            fn dims(&self) -> Vec<usize> {
                ffi::$ty::dims(self)
            }
            fn cell_size(&self) -> f64 {
                ffi::$ty::cell_size(self)
            }
        }
    };
}

bridge_sdf!(Sdf3, 3, new_sdf3, load_sdf3);
bridge_sdf!(Sdf2, 2, new_sdf2, load_sdf2);

/// A C++ field of `D` dimensions held through its bridge type `T`: the twin of
/// [`GridField<D>`](GridField).
pub struct CppGridField<const D: usize, T: BridgeSdf<D>>(UniquePtr<T>);

/// A C++ `clamp::SignedDistanceField`.
pub type CppSignedDistanceField = CppGridField<3, ffi::Sdf3>;

/// A C++ `clamp::PlanarSDF`.
pub type CppPlanarSdf = CppGridField<2, ffi::Sdf2>;

impl<const D: usize, T: BridgeSdf<D>> std::fmt::Debug for CppGridField<D, T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct(if D == 2 {
            "CppPlanarSdf"
        } else {
            "CppSignedDistanceField"
        })
        .field("dims", &self.dims())
        .field("origin", &self.origin())
        .field("cell_size", &self.cell_size())
        .finish()
    }
}

impl<const D: usize, T: BridgeSdf<D>> CppGridField<D, T> {
    /// A copy of a Rust field in C++.
    pub fn new(field: &GridField<D>) -> Result<Self, SceneError> {
        Self::from_parts(
            field.origin().as_slice(),
            field.cell_size(),
            &field.dims(),
            field.data(),
        )
    }

    /// From raw parts, validated by the C++ constructor (for tests of its checks).
    pub fn from_parts(
        origin: &[f64],
        cell_size: f64,
        dims: &[usize],
        data: &[f64],
    ) -> Result<Self, SceneError> {
        T::create(origin, cell_size, dims, data)
            .map(Self)
            .map_err(cpp_err)
    }

    /// `clamp::loadSignedDistanceField` / `clamp::loadPlanarSDF`: clamp's binary format read by
    /// C++.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        T::load(path_str(path)?).map(Self).map_err(cpp_err)
    }

    /// The C++ handle, for bridges that build factors on this field.
    pub fn handle(&self) -> &T {
        &self.0
    }

    /// C++ `query` (never throws).
    pub fn query(&self, p: &SVector<f64, D>) -> Result<SdfQuery<D>, SceneError> {
        let q = self.0.query(p.as_slice()).map_err(cpp_err)?;
        Ok(SdfQuery {
            distance: q.distance,
            gradient: SVector::from_column_slice(&q.gradient),
            in_range: q.in_range,
        })
    }

    /// C++ `getSignedDistance(p, g)` (throws outside the grid).
    pub fn signed_distance_and_gradient(
        &self,
        p: &SVector<f64, D>,
    ) -> Result<(f64, SVector<f64, D>), SceneError> {
        let q = self
            .0
            .signed_distance_gradient(p.as_slice())
            .map_err(cpp_err)?;
        Ok((q.distance, SVector::from_column_slice(&q.gradient)))
    }

    /// C++ `getSignedDistance(p)` (throws outside the grid).
    pub fn signed_distance(&self, p: &SVector<f64, D>) -> Result<f64, SceneError> {
        self.0.signed_distance(p.as_slice()).map_err(cpp_err)
    }

    /// The values as C++ holds them, x fastest.
    pub fn data(&self) -> Vec<f64> {
        self.0.data()
    }
    /// The position of node 0 as C++ holds it.
    pub fn origin(&self) -> Vec<f64> {
        self.0.origin()
    }
    /// Node counts per axis, x first, as C++ holds them.
    pub fn dims(&self) -> Vec<usize> {
        self.0.dims()
    }
    /// The cell size as C++ holds it.
    pub fn cell_size(&self) -> f64 {
        self.0.cell_size()
    }
}

impl CppSignedDistanceField {
    /// `clamp::readSDFvolfile`: GPMP2's `.vol` files read by C++.
    pub fn read_vol(prefix: &Path) -> Result<Self, SceneError> {
        ffi::read_vol(path_str(prefix)?).map(Self).map_err(cpp_err)
    }
}

/// The C++ twin of a [`Field`] of either dimension, as the GTSAM backend hands it to a graph.
#[derive(Debug)]
pub enum CppField {
    /// The twin of a 2D field.
    Planar(CppPlanarSdf),
    /// The twin of a 3D field.
    Spatial(CppSignedDistanceField),
}

impl CppField {
    /// A copy of `field` in C++.
    pub fn new(field: &Field) -> Result<Self, SceneError> {
        Ok(match field {
            Field::Planar(f) => CppField::Planar(CppGridField::new(f)?),
            Field::Spatial(f) => CppField::Spatial(CppGridField::new(f)?),
        })
    }
}
