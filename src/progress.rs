//! How a long computation (a distance transform, a field sampled node by node, a batch of
//! reproductions) tells whoever waits for it how far it has got.
//!
//! The library only calls the [`Progress`] trait; what is drawn is the caller's choice. The
//! `clamp` command draws a bar on a terminal (indicatif, in `cli/`), tests and library users pass
//! [`Silent`].

/// Receives the progress of a computation. Every method has an empty default, so an
/// implementation overrides only what it shows. Implementations must be `Sync`: parallel work
/// (rayon) reports from several threads at once.
pub trait Progress: Sync {
    /// What is being done now, in a few words ("building the field of scene.json").
    fn set_message(&self, _text: &str) {}
    /// The amount of work the current step will report, in its own units.
    fn set_length(&self, _units: u64) {}
    /// `units` more of the current step's work are done.
    fn inc(&self, _units: u64) {}
}

/// Progress that goes nowhere.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {}
