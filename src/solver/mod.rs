//! Solvers for a [`Problem`]: settings, the solution they return, and their errors.
//!
//! [`gtsam`] (feature `gtsam`) builds the problem as a GTSAM factor graph of the C++ factors in
//! `include/clamp/` and runs GTSAM's optimiser on it. [`rust`] answers the same problem with the
//! Rust factors of [`crate::factors`] and the same optimisers, exploiting the chain structure
//! ([`block_tridiagonal`]); it needs no C++.

pub mod block_tridiagonal;
#[cfg(feature = "gtsam")]
pub mod gtsam;
pub mod rust;

use crate::problem::Problem;

/// `$body` with `$n` bound to a size, written out in a match arm per size the solver's kernels
/// meet most: 2, 3, 6 and 7 joints, and blocks of 2n = 4, 6, 12 and 14. In each arm the size is
/// a constant, so an inlined kernel gets a copy whose loops have known lengths (unrolled, without
/// bounds checks); any other size runs the same code with the size unknown. A macro, not a
/// function taking a closure: the closure, called from eight arms, was not inlined into them.
macro_rules! with_size_known {
    ($size:expr, |$n:ident| $body:expr) => {
        match $size {
            2 => {
                let $n = 2;
                $body
            }
            3 => {
                let $n = 3;
                $body
            }
            4 => {
                let $n = 4;
                $body
            }
            6 => {
                let $n = 6;
                $body
            }
            7 => {
                let $n = 7;
                $body
            }
            12 => {
                let $n = 12;
                $body
            }
            14 => {
                let $n = 14;
                $body
            }
            size => {
                let $n = size;
                $body
            }
        }
    };
}
use crate::trajectory::{Trajectory, TrajectoryError};
use std::collections::BTreeMap;
pub(crate) use with_size_known;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Optimizer {
    LevenbergMarquardt,
    GaussNewton,
    Dogleg,
}

impl Optimizer {
    pub fn name(self) -> &'static str {
        match self {
            Optimizer::LevenbergMarquardt => "lm",
            Optimizer::GaussNewton => "gn",
            Optimizer::Dogleg => "dogleg",
        }
    }
}

/// Which implementation answers a problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// GTSAM's optimisers on the C++ factors of `include/clamp/` (feature `gtsam`).
    Gtsam,
    /// The pure-Rust solver.
    Rust,
}

impl Backend {
    pub fn name(self) -> &'static str {
        match self {
            Backend::Gtsam => "gtsam",
            Backend::Rust => "rust",
        }
    }
}

/// Optimises `problem` from `initial` with `backend`.
pub fn solve(
    backend: Backend,
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
) -> Result<Solution, SolverError> {
    match backend {
        #[cfg(feature = "gtsam")]
        Backend::Gtsam => gtsam::solve(problem, initial, settings),
        #[cfg(not(feature = "gtsam"))]
        Backend::Gtsam => Err(SolverError::Unavailable(
            "the GTSAM backend is not available: this clamp was built without the `gtsam` \
             feature; use the Rust backend, or rebuild with default features (after \
             scripts/install-deps.sh)"
                .into(),
        )),
        Backend::Rust => rust::solve(problem, initial, settings),
    }
    .and_then(finite)
}

/// A solution with a non-finite error or state is not an answer: it says the problem is broken
/// (a NaN from a factor, an overflow), never that the robot may move.
fn finite(solution: Solution) -> Result<Solution, SolverError> {
    let traj = &solution.trajectory;
    let bad_state = (0..traj.num_states()).find(|&i| {
        !(traj.positions[i].iter().all(|v| v.is_finite())
            && traj.velocities[i].iter().all(|v| v.is_finite()))
    });
    if !solution.final_error.is_finite() || bad_state.is_some() {
        return Err(SolverError::NonFinite(match bad_state {
            Some(i) => format!(
                "state {i} of the solution is not finite (final error {})",
                solution.final_error
            ),
            None => format!("the final error is {}", solution.final_error),
        }));
    }
    Ok(solution)
}

/// Optimiser settings with GTSAM's meaning; `Default` is GTSAM's `LevenbergMarquardtParams`.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    pub optimizer: Optimizer,
    /// LM: initial damping λ.
    pub lambda_initial: f64,
    /// LM: factor λ is multiplied or divided by after a rejected or accepted step.
    pub lambda_factor: f64,
    /// LM: λ above which the optimiser gives up.
    pub lambda_upper_bound: f64,
    /// LM: smallest λ.
    pub lambda_lower_bound: f64,
    pub max_iterations: u32,
    /// Stop when the relative decrease of the error is below this.
    pub relative_error_tol: f64,
    /// Stop when the absolute decrease of the error is below this.
    pub absolute_error_tol: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            optimizer: Optimizer::LevenbergMarquardt,
            lambda_initial: 1e-5,
            lambda_factor: 10.0,
            lambda_upper_bound: 1e5,
            lambda_lower_bound: 0.0,
            max_iterations: 100,
            relative_error_tol: 1e-5,
            absolute_error_tol: 1e-5,
        }
    }
}

impl SolverSettings {
    /// CLAMP's reproduction settings: LM with λ₀ = 1000, λ ≤ 1e10, at most 500 iterations.
    pub fn clamp() -> Self {
        Self {
            lambda_initial: 1000.0,
            lambda_upper_bound: 1e10,
            max_iterations: 500,
            ..Self::default()
        }
    }

    /// Checks every setting; the error names the field and its value.
    pub fn validate(&self) -> Result<(), SolverError> {
        let bad = |field: &'static str, value: f64, reason: &str| {
            Err(SolverError::InvalidSetting {
                field,
                value: value.to_string(),
                reason: reason.into(),
            })
        };
        if !(self.lambda_initial > 0.0 && self.lambda_initial.is_finite()) {
            return bad(
                "lambda_initial",
                self.lambda_initial,
                "must be finite and > 0",
            );
        }
        if !(self.lambda_factor > 1.0 && self.lambda_factor.is_finite()) {
            return bad(
                "lambda_factor",
                self.lambda_factor,
                "must be finite and > 1",
            );
        }
        if !(self.lambda_lower_bound >= 0.0 && self.lambda_lower_bound.is_finite()) {
            return bad(
                "lambda_lower_bound",
                self.lambda_lower_bound,
                "must be finite and >= 0",
            );
        }
        if !(self.lambda_upper_bound > self.lambda_lower_bound) || self.lambda_upper_bound.is_nan()
        {
            return bad(
                "lambda_upper_bound",
                self.lambda_upper_bound,
                "must exceed lambda_lower_bound",
            );
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0, "must be at least 1");
        }
        for (field, v) in [
            ("relative_error_tol", self.relative_error_tol),
            ("absolute_error_tol", self.absolute_error_tol),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return bad(field, v, "must be finite and >= 0");
            }
        }
        Ok(())
    }
}

/// What a solver returns.
#[derive(Clone, Debug)]
pub struct Solution {
    pub trajectory: Trajectory,
    pub iterations: usize,
    /// GTSAM's graph error, ½ Σ ‖whitened error‖², at the initial values.
    pub initial_error: f64,
    /// The same at the solution.
    pub final_error: f64,
    /// The final error split by factor kind ([`crate::problem::Factor::kind`]).
    pub errors: BTreeMap<String, f64>,
    /// Wall time of the solve alone (graph building included, I/O excluded), milliseconds.
    pub solve_ms: f64,
}

impl Solution {
    /// Whether the optimiser stopped by its own test (the error settled, or no step could lower
    /// it) rather than at `max_iterations`. An optimiser that reaches the limit on the very
    /// iteration its tolerance is met counts as stopped at the limit.
    pub fn converged(&self, settings: &SolverSettings) -> bool {
        self.iterations < settings.max_iterations as usize
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    #[error("solver setting {field} = {value}: {reason}")]
    InvalidSetting {
        field: &'static str,
        value: String,
        reason: String,
    },
    #[error("initial trajectory: {0}")]
    InitialTrajectory(String),
    #[error("GTSAM: {0}")]
    Gtsam(String),
    #[error("{0}")]
    Unavailable(String),
    #[error("the optimiser diverged: {0}")]
    NonFinite(String),
    /// The undamped normal equations (Gauss–Newton, dogleg) could not be factored, where GTSAM
    /// throws `IndeterminantLinearSystemException`.
    #[error("indeterminant linear system: {0}")]
    IndeterminantLinearSystem(String),
    #[error(transparent)]
    Factor(#[from] crate::factors::FactorError),
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
}

/// Checks that `initial` has one state per support state of `problem`, of the right dimension.
pub fn check_initial(problem: &Problem, initial: &Trajectory) -> Result<(), SolverError> {
    if initial.num_states() != problem.num_states() {
        return Err(SolverError::InitialTrajectory(format!(
            "{} states, the problem has {}",
            initial.num_states(),
            problem.num_states()
        )));
    }
    if initial.dof() != problem.dof() {
        return Err(SolverError::InitialTrajectory(format!(
            "{} dofs, the problem has {}",
            initial.dof(),
            problem.dof()
        )));
    }
    Ok(())
}
