//! The cxx bridge of the signed distance fields: the Rust half of `cpp/bridge/field.cc` and `cpp/bridge/field.h`, used by
//! `crate::scene::cpp`.

#[cxx::bridge(namespace = "clamp::bridge")]
pub mod bridge {
    /// A C++ query's answer.
    struct FieldQuery {
        /// Interpolated signed distance.
        distance: f64,
        /// Its gradient, x first.
        gradient: Vec<f64>,
        /// False when the point was outside the grid.
        in_range: bool,
    }

    unsafe extern "C++" {
        include!("clamp/cpp/bridge/field.h");

        /// A handle on a C++ `clamp::SignedDistanceField` (shared pointer).
        type Sdf3;
        /// A handle on a C++ `clamp::PlanarSDF` (shared pointer).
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

        // The two types have the same methods (named once by `BridgeSdf`), here side by side.
        /// The non-throwing query.
        fn query(self: &Sdf3, p: &[f64]) -> Result<FieldQuery>;
        /// The non-throwing query.
        fn query(self: &Sdf2, p: &[f64]) -> Result<FieldQuery>;
        /// GPMP2's `getSignedDistance(p, g)`; throws outside the grid.
        fn signed_distance_gradient(self: &Sdf3, p: &[f64]) -> Result<FieldQuery>;
        /// GPMP2's `getSignedDistance(p, g)`; throws outside the grid.
        fn signed_distance_gradient(self: &Sdf2, p: &[f64]) -> Result<FieldQuery>;
        /// GPMP2's `getSignedDistance(p)`; throws outside the grid.
        fn signed_distance(self: &Sdf3, p: &[f64]) -> Result<f64>;
        /// GPMP2's `getSignedDistance(p)`; throws outside the grid.
        fn signed_distance(self: &Sdf2, p: &[f64]) -> Result<f64>;
        /// The values, x fastest.
        fn data(self: &Sdf3) -> Vec<f64>;
        /// The values, x fastest.
        fn data(self: &Sdf2) -> Vec<f64>;
        /// The position of node 0.
        fn origin(self: &Sdf3) -> Vec<f64>;
        /// The position of node 0.
        fn origin(self: &Sdf2) -> Vec<f64>;
        /// Node counts per axis, x first.
        fn dims(self: &Sdf3) -> Vec<usize>;
        /// Node counts per axis, x first.
        fn dims(self: &Sdf2) -> Vec<usize>;
        /// The distance between neighbouring nodes.
        fn cell_size(self: &Sdf3) -> f64;
        /// The distance between neighbouring nodes.
        fn cell_size(self: &Sdf2) -> f64;
    }
}

pub use bridge::*;
