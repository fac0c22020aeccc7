//! The cxx bridge of FCL's distance queries: the Rust half of `cpp/bridge/collision.cc` and `cpp/bridge/collision.h`, used by
//! `crate::check::fcl`.

#[cxx::bridge(namespace = "clamp::bridge")]
pub mod bridge {
    unsafe extern "C++" {
        include!("clamp/cpp/bridge/collision.h");

        type Collision;

        fn new_collision() -> UniquePtr<Collision>;
        fn add_robot_primitive(
            self: Pin<&mut Collision>,
            kind: u8,
            a: f64,
            b: f64,
            c: f64,
        ) -> Result<usize>;
        fn add_robot_mesh(
            self: Pin<&mut Collision>,
            vertices: &[f64],
            triangles: &[u32],
        ) -> Result<usize>;
        fn add_obstacle_primitive(
            self: Pin<&mut Collision>,
            kind: u8,
            pose: &[f64],
            a: f64,
            b: f64,
            c: f64,
        ) -> Result<usize>;
        fn add_obstacle_mesh(
            self: Pin<&mut Collision>,
            vertices: &[f64],
            triangles: &[u32],
        ) -> Result<usize>;
        fn distance(self: &Collision, shape: usize, pose: &[f64], obstacle: usize) -> Result<f64>;
        fn self_distance(
            self: &Collision,
            a: usize,
            pose_a: &[f64],
            b: usize,
            pose_b: &[f64],
        ) -> Result<f64>;
    }
}

pub use bridge::*;
