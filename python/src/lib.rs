//! The native half of the Python package `clamp` (`clamp._clamp`): thin wrappers that turn
//! numpy arrays and keyword arguments into the library's settings, call the library, and turn its
//! results back into arrays and dicts. Nothing here computes anything the library does not.
//!
//! Conventions of the Python side (docs/python.md):
//! - arrays are row per sample: positions of T samples in k dimensions are `(T, k)`, a trajectory
//!   of N + 1 support states of an n-joint robot `(N + 1, n)`;
//! - keyword arguments are the CLI's flags with `-` written `_` (`--start-pos` is `start_pos`),
//!   with the CLI's defaults, which come from the library's `Default`s;
//! - errors are the library's, raised as the exceptions of `clamp.errors`;
//! - the GIL is released while the library works, so solves run in parallel from Python threads.

use pyo3::prelude::*;

mod checking;
mod convert;
mod errors;
mod evaluating;
mod exporting;
mod learning;
mod obstacles;
mod robots;
mod solving;

#[pymodule]
fn _clamp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // Whether this build has the C++ side: GTSAM's optimisers (backend="gtsam") and FCL.
    m.add("HAS_GTSAM", cfg!(feature = "gtsam"))?;
    learning::register(m)?;
    robots::register(m)?;
    obstacles::register(m)?;
    solving::register(m)?;
    exporting::register(m)?;
    checking::register(m)?;
    evaluating::register(m)?;
    Ok(())
}
