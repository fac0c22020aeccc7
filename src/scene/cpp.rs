//! The C++ fields (`include/clamp/obstacle/`) through a `cxx` bridge (`cpp/bridge/field.*`),
//! so tests can hold the Rust and C++ implementations to one contract. Inputs are copied into
//! C++; every C++ exception comes back as [`SceneError::Cpp`]. The handles own the C++ field by
//! shared pointer, which is what the GTSAM obstacle factors share.

use super::field::{PlanarSdf, SdfQuery, SignedDistanceField};
use super::SceneError;
use cxx::UniquePtr;
use nalgebra::{Vector2, Vector3};
use std::path::Path;

#[cxx::bridge(namespace = "clamp::bridge")]
mod ffi {
    struct FieldQuery {
        distance: f64,
        gradient: Vec<f64>,
        in_range: bool,
    }

    unsafe extern "C++" {
        include!("clamp/cpp/bridge/field.h");

        type Sdf3;
        type Sdf2;

        fn new_sdf3(
            origin: &[f64],
            cell_size: f64,
            dims: &[usize],
            data: &[f64],
        ) -> Result<UniquePtr<Sdf3>>;
        fn new_sdf2(
            origin: &[f64],
            cell_size: f64,
            dims: &[usize],
            data: &[f64],
        ) -> Result<UniquePtr<Sdf2>>;
        fn load_sdf3(path: &str) -> Result<UniquePtr<Sdf3>>;
        fn load_sdf2(path: &str) -> Result<UniquePtr<Sdf2>>;
        fn read_vol(prefix: &str) -> Result<UniquePtr<Sdf3>>;

        fn query(self: &Sdf3, p: &[f64]) -> Result<FieldQuery>;
        fn signed_distance_gradient(self: &Sdf3, p: &[f64]) -> Result<FieldQuery>;
        fn signed_distance(self: &Sdf3, p: &[f64]) -> Result<f64>;
        fn data(self: &Sdf3) -> Vec<f64>;
        fn origin(self: &Sdf3) -> Vec<f64>;
        fn dims(self: &Sdf3) -> Vec<usize>;
        fn cell_size(self: &Sdf3) -> f64;

        fn query(self: &Sdf2, p: &[f64]) -> Result<FieldQuery>;
        fn signed_distance_gradient(self: &Sdf2, p: &[f64]) -> Result<FieldQuery>;
        fn signed_distance(self: &Sdf2, p: &[f64]) -> Result<f64>;
        fn data(self: &Sdf2) -> Vec<f64>;
        fn origin(self: &Sdf2) -> Vec<f64>;
        fn dims(self: &Sdf2) -> Vec<usize>;
        fn cell_size(self: &Sdf2) -> f64;
    }
}

pub use ffi::{Sdf2, Sdf3};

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

/// A C++ `clamp::SignedDistanceField`.
pub struct CppSignedDistanceField(UniquePtr<ffi::Sdf3>);

impl std::fmt::Debug for CppSignedDistanceField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CppSignedDistanceField")
            .field("dims", &self.dims())
            .field("origin", &self.origin())
            .field("cell_size", &self.cell_size())
            .finish()
    }
}

impl CppSignedDistanceField {
    /// A copy of a Rust field in C++.
    pub fn new(field: &SignedDistanceField) -> Result<Self, SceneError> {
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
        ffi::new_sdf3(origin, cell_size, dims, data)
            .map(Self)
            .map_err(cpp_err)
    }

    /// `clamp::loadSignedDistanceField`: clamp's binary format read by C++.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        ffi::load_sdf3(path_str(path)?).map(Self).map_err(cpp_err)
    }

    /// `clamp::readSDFvolfile`: GPMP2's `.vol` files read by C++.
    pub fn read_vol(prefix: &Path) -> Result<Self, SceneError> {
        ffi::read_vol(path_str(prefix)?).map(Self).map_err(cpp_err)
    }

    /// The C++ handle, for bridges that build factors on this field.
    pub fn handle(&self) -> &ffi::Sdf3 {
        &self.0
    }

    /// C++ `query` (never throws).
    pub fn query(&self, p: &Vector3<f64>) -> Result<SdfQuery<3>, SceneError> {
        let q = self.0.query(p.as_slice()).map_err(cpp_err)?;
        Ok(SdfQuery {
            distance: q.distance,
            gradient: Vector3::from_column_slice(&q.gradient),
            in_range: q.in_range,
        })
    }

    /// C++ `getSignedDistance(p, g)` (throws outside the grid).
    pub fn signed_distance_and_gradient(
        &self,
        p: &Vector3<f64>,
    ) -> Result<(f64, Vector3<f64>), SceneError> {
        let q = self
            .0
            .signed_distance_gradient(p.as_slice())
            .map_err(cpp_err)?;
        Ok((q.distance, Vector3::from_column_slice(&q.gradient)))
    }

    /// C++ `getSignedDistance(p)` (throws outside the grid).
    pub fn signed_distance(&self, p: &Vector3<f64>) -> Result<f64, SceneError> {
        self.0.signed_distance(p.as_slice()).map_err(cpp_err)
    }

    pub fn data(&self) -> Vec<f64> {
        self.0.data()
    }
    pub fn origin(&self) -> Vec<f64> {
        self.0.origin()
    }
    pub fn dims(&self) -> Vec<usize> {
        self.0.dims()
    }
    pub fn cell_size(&self) -> f64 {
        self.0.cell_size()
    }
}

/// A C++ `clamp::PlanarSDF`.
pub struct CppPlanarSdf(UniquePtr<ffi::Sdf2>);

impl std::fmt::Debug for CppPlanarSdf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CppPlanarSdf")
            .field("dims", &self.dims())
            .field("origin", &self.origin())
            .field("cell_size", &self.cell_size())
            .finish()
    }
}

impl CppPlanarSdf {
    pub fn new(field: &PlanarSdf) -> Result<Self, SceneError> {
        Self::from_parts(
            field.origin().as_slice(),
            field.cell_size(),
            &field.dims(),
            field.data(),
        )
    }

    pub fn from_parts(
        origin: &[f64],
        cell_size: f64,
        dims: &[usize],
        data: &[f64],
    ) -> Result<Self, SceneError> {
        ffi::new_sdf2(origin, cell_size, dims, data)
            .map(Self)
            .map_err(cpp_err)
    }

    /// `clamp::loadPlanarSDF`.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        ffi::load_sdf2(path_str(path)?).map(Self).map_err(cpp_err)
    }

    pub fn handle(&self) -> &ffi::Sdf2 {
        &self.0
    }

    pub fn query(&self, p: &Vector2<f64>) -> Result<SdfQuery<2>, SceneError> {
        let q = self.0.query(p.as_slice()).map_err(cpp_err)?;
        Ok(SdfQuery {
            distance: q.distance,
            gradient: Vector2::from_column_slice(&q.gradient),
            in_range: q.in_range,
        })
    }

    pub fn signed_distance_and_gradient(
        &self,
        p: &Vector2<f64>,
    ) -> Result<(f64, Vector2<f64>), SceneError> {
        let q = self
            .0
            .signed_distance_gradient(p.as_slice())
            .map_err(cpp_err)?;
        Ok((q.distance, Vector2::from_column_slice(&q.gradient)))
    }

    pub fn signed_distance(&self, p: &Vector2<f64>) -> Result<f64, SceneError> {
        self.0.signed_distance(p.as_slice()).map_err(cpp_err)
    }

    pub fn data(&self) -> Vec<f64> {
        self.0.data()
    }
    pub fn origin(&self) -> Vec<f64> {
        self.0.origin()
    }
    pub fn dims(&self) -> Vec<usize> {
        self.0.dims()
    }
    pub fn cell_size(&self) -> f64 {
        self.0.cell_size()
    }
}
