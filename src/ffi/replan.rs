//! The cxx bridge of incremental replanning on GTSAM's ISAM2: the Rust half of
//! `cpp/bridge/replan.cc`, used by `crate::replan`.

#[cxx::bridge(namespace = "clamp::bridge")]
pub mod bridge {
    struct Isam2Output {
        /// q of every state, state after state, at ISAM2's estimate.
        positions: Vec<f64>,
        /// q̇ of every state, state after state.
        velocities: Vec<f64>,
        /// ISAM2 updates made (the one that took the changes counts).
        iterations: usize,
        /// The graph error before the changes' update (for the first, at the initial values).
        initial_error: f64,
        /// The graph error at the estimate returned.
        final_error: f64,
        /// The index ISAM2 gave each of the builder's factors, in the order they were added.
        new_factor_indices: Vec<usize>,
    }

    unsafe extern "C++" {
        include!("clamp/cpp/bridge/replan.h");

        type Isam2Session;
        type GraphBuilder = crate::ffi::graph::GraphBuilder;

        fn new_isam2_session(
            dof: usize,
            num_states: usize,
            relinearize_threshold: f64,
        ) -> Result<UniquePtr<Isam2Session>>;
        fn update(
            self: Pin<&mut Isam2Session>,
            builder: &GraphBuilder,
            remove: &[usize],
            max_iterations: u32,
            relative_error_tol: f64,
            absolute_error_tol: f64,
        ) -> Result<Isam2Output>;
    }
}

pub use bridge::*;
