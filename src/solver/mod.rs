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
        $crate::solver::with_size_known!(@sizes $size, $n, $body, [2, 3, 4, 6, 7, 12, 14])
    };
    (@sizes $size:expr, $n:ident, $body:expr, [$($known:literal),*]) => {
        match $size {
            $(
                $known => {
                    let $n = $known;
                    $body
                }
            )*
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

/// Which nonlinear least-squares optimiser iterates ([`SolverSettings::optimizer`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Optimizer {
    /// Levenberg–Marquardt as the λ settings configure it; on the GTSAM backend GTSAM's
    /// `LevenbergMarquardtOptimizer`, or `clamp::CorrectedLevenbergMarquardtOptimizer` when the
    /// settings ask for Nielsen's λ rule, corrections or restored position priors
    /// (docs/solver.md).
    LevenbergMarquardt,
    /// Gauss–Newton (GTSAM's `GaussNewtonOptimizer`): the undamped step, an error where the normal
    /// equations are not positive definite.
    GaussNewton,
    /// Powell's dogleg (GTSAM's `DoglegOptimizer`, initial trust region
    /// [`SolverSettings::delta_initial`]): GPMP2's planning default.
    Dogleg,
}

impl Optimizer {
    /// The `--optimizer` value that selects it, as reports print it: `lm`, `gn` or `dogleg`.
    pub fn name(self) -> &'static str {
        match self {
            Optimizer::LevenbergMarquardt => "lm",
            Optimizer::GaussNewton => "gn",
            Optimizer::Dogleg => "dogleg",
        }
    }
}

/// Which implementation answers a problem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// GTSAM's optimisers on the C++ factors of `include/clamp/` (feature `gtsam`): the
    /// default, as GPMP2 solves; a build without the feature says how to get it.
    #[default]
    Gtsam,
    /// The pure-Rust solver.
    Rust,
}

impl Backend {
    /// The `--backend` value that selects it, as reports print it: `gtsam` or `rust`.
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
    solve_with_progress(backend, problem, initial, settings, &mut |_| {})
}

/// What steps an optimiser's iteration: LM's damping, dogleg's trust region, or nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepControl {
    /// LM's damping λ.
    Lambda(f64),
    /// Dogleg's trust-region radius Δ, the bound on the step's norm.
    Radius(f64),
    /// Gauss–Newton: nothing steps the iteration.
    None,
}

/// Where a solve stands after an iteration, for a progress display.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iteration {
    /// Iterations done.
    pub iteration: usize,
    /// The error after them.
    pub error: f64,
    /// λ or the trust region after them.
    pub control: StepControl,
}

/// [`solve`], calling `progress` after every iteration (from the optimiser's own loop on both
/// backends; it must not panic).
pub fn solve_with_progress(
    backend: Backend,
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
    progress: &mut dyn FnMut(&Iteration),
) -> Result<Solution, SolverError> {
    match backend {
        #[cfg(feature = "gtsam")]
        Backend::Gtsam => gtsam::solve_with_progress(problem, initial, settings, progress),
        #[cfg(not(feature = "gtsam"))]
        Backend::Gtsam => Err(SolverError::Unavailable(
            "the GTSAM backend is not available: this clamp was built without the `gtsam` \
             feature; use the Rust backend, or rebuild with default features (after \
             scripts/install-deps.sh)"
                .into(),
        )),
        Backend::Rust => rust::solve_observed(problem, initial, settings, progress, &mut |_| {}),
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

/// What LM adds to the normal equations' matrix H, times λ
/// (GTSAM's `LevenbergMarquardtParams::diagonalDamping`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Damping {
    /// λI (GTSAM's default).
    Identity,
    /// Marquardt's λ·D, D = diag(H) with each entry clamped to [min, max] (GTSAM's
    /// `setDiagonalDamping(true)` with its `minDiagonal` and `maxDiagonal`, 1e-6 and 1e32 by
    /// default there).
    Diagonal {
        /// The smallest entry of D (GTSAM's `minDiagonal`).
        min: f64,
        /// The largest entry of D (GTSAM's `maxDiagonal`).
        max: f64,
    },
}

/// How LM moves λ after a try (GTSAM's `useFixedLambdaFactor` is the first).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LambdaPolicy {
    /// λ ÷ `lambda_factor` after a success, λ × `lambda_factor` after a failure (GTSAM's
    /// default).
    Fixed,
    /// Nielsen's rule: after a success with model fidelity ρ, λ × max(1/3, 1 − (2ρ − 1)³) and
    /// the factor back to `lambda_factor`; after a failure λ × the factor, which then doubles.
    /// (GTSAM's `useFixedLambdaFactor = false` differs: it also doubles the factor after every
    /// success, so that late in a solve one failure multiplies λ by 2^iterations and ends it.)
    Nielsen,
}

/// Optimiser settings with GTSAM's meaning; `Default` is GTSAM's `LevenbergMarquardtParams`.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// Which optimiser iterates; the λ settings below apply to LM alone.
    pub optimizer: Optimizer,
    /// LM: initial damping λ.
    pub lambda_initial: f64,
    /// LM: factor λ is multiplied or divided by after a rejected or accepted step.
    pub lambda_factor: f64,
    /// LM: λ above which the optimiser gives up.
    pub lambda_upper_bound: f64,
    /// LM: smallest λ.
    pub lambda_lower_bound: f64,
    /// Dogleg: the initial trust-region radius Δ₀ (GTSAM's `DoglegParams::deltaInitial`), in
    /// the variables' units (radians, metres and their rates; not whitened).
    pub delta_initial: f64,
    /// Return the values before the last iteration if that iteration raised the error (GPMP2's
    /// `TrajOptimizerSetting::final_iter_no_increase`; GTSAM returns the last values). Only
    /// Gauss–Newton raises the error in practice: LM and dogleg reject such steps themselves.
    pub revert_increase: bool,
    /// The most iterations (GTSAM's `maxIterations`; for LM only accepted steps count). A solve
    /// that reaches it has not converged ([`Solution::converged`]).
    pub max_iterations: u32,
    /// Stop when the relative decrease of the error is below this.
    pub relative_error_tol: f64,
    /// Stop when the absolute decrease of the error is below this.
    pub absolute_error_tol: f64,
    /// LM: what λ multiplies.
    pub damping: Damping,
    /// LM: how λ moves.
    pub lambda_policy: LambdaPolicy,
    /// LM: how many second-order corrections a try may make after its step (0: none, as GTSAM).
    /// A correction moves the trial point x + δ by c = −(H + λD)⁻¹ Σ Aᵀ(r(x + δ) − (r + A δ)),
    /// back towards where the linear model said each whitened residual would be, with the
    /// factorisation the step already made; corrections stop when one no longer halves the
    /// trial's excess error, and the try keeps the best point it evaluated.
    pub corrections: u32,
    /// LM: only steps whose model fidelity is below this get corrections (a step the linear
    /// model predicted well needs none).
    pub correct_below_fidelity: f64,
    /// LM: move every configuration a GaussianPriorWorkspacePosition pins (a reproduction's
    /// start, goal and via-points) onto the position the linear model predicts for it, by
    /// Newton steps of least norm, before a trial point is evaluated.
    pub restore_position_priors: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            optimizer: Optimizer::LevenbergMarquardt,
            lambda_initial: 1e-5,
            lambda_factor: 10.0,
            lambda_upper_bound: 1e5,
            lambda_lower_bound: 0.0,
            delta_initial: 1.0,
            revert_increase: false,
            max_iterations: 100,
            relative_error_tol: 1e-5,
            absolute_error_tol: 1e-5,
            damping: Damping::Identity,
            lambda_policy: LambdaPolicy::Fixed,
            corrections: 0,
            correct_below_fidelity: 0.75,
            restore_position_priors: false,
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

    /// The reproduction default (`docs/solver.md`): LM with Nielsen's λ rule from λ₀ = 0.01
    /// (factor 2, λ ≤ 1e10), up to two second-order corrections for steps the linear model
    /// predicted poorly, and the pinned end-effector positions restored after every step; at
    /// most 200 iterations, stopping by GTSAM's relative-decrease test at 1e-5.
    pub fn corrected() -> Self {
        Self {
            lambda_initial: 0.01,
            lambda_factor: 2.0,
            lambda_upper_bound: 1e10,
            max_iterations: 200,
            lambda_policy: LambdaPolicy::Nielsen,
            corrections: 2,
            correct_below_fidelity: 0.75,
            restore_position_priors: true,
            ..Self::default()
        }
    }

    /// GPMP2's planning settings, as its `TrajOptimizerSetting` defaults and `optimize()`
    /// (gpmp2/planner/TrajOptimizerSetting.cpp, BatchTrajOptimizer.cpp) set them: Powell's
    /// dogleg from a trust region Δ₀ = 0.2; λ₀ = 100 should LM be chosen instead (GTSAM's other
    /// LM defaults: factor 10, λ ≤ 1e5); at most 50 iterations, stopping when the error decreases
    /// by less than 1 % (`rel_thresh` 1e-2) or by less than GTSAM's absolute 1e-5; and the values
    /// before the last iteration returned if it raised the error (`final_iter_no_increase`).
    pub fn gpmp2_planning() -> Self {
        Self {
            optimizer: Optimizer::Dogleg,
            lambda_initial: 100.0,
            delta_initial: 0.2,
            revert_increase: true,
            max_iterations: 50,
            relative_error_tol: 1e-2,
            ..Self::default()
        }
    }

    /// The settings of a named profile.
    pub fn profile(profile: SolverProfile) -> Self {
        match profile {
            SolverProfile::Corrected => Self::corrected(),
            SolverProfile::Clamp => Self::clamp(),
        }
    }

    /// A reproduction's settings as `clamp reproduce` (and the Python package) take them: the
    /// named profile with `optimizer`, and `max_iterations` and `lambda_initial` where given
    /// (`None`: the profile's own).
    pub fn profile_with(
        profile: SolverProfile,
        optimizer: Optimizer,
        max_iterations: Option<u32>,
        lambda_initial: Option<f64>,
    ) -> Self {
        let base = Self::profile(profile);
        Self {
            optimizer,
            max_iterations: max_iterations.unwrap_or(base.max_iterations),
            lambda_initial: lambda_initial.unwrap_or(base.lambda_initial),
            ..base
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
        if !(self.delta_initial > 0.0 && self.delta_initial.is_finite()) {
            return bad(
                "delta_initial",
                self.delta_initial,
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
        if let Damping::Diagonal { min, max } = self.damping {
            if !(min > 0.0 && min.is_finite()) {
                return bad("damping.min", min, "must be finite and > 0");
            }
            if !(max >= min) {
                return bad("damping.max", max, "must be at least damping.min");
            }
        }
        if self.corrections > MAX_CORRECTIONS {
            return bad(
                "corrections",
                self.corrections as f64,
                &format!("must be at most {MAX_CORRECTIONS}"),
            );
        }
        if self.correct_below_fidelity.is_nan() {
            return bad("correct_below_fidelity", f64::NAN, "must be a number");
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

/// The most second-order corrections one try may make.
pub const MAX_CORRECTIONS: u32 = 16;

/// The named optimiser settings of a reproduction (`clamp reproduce --solver`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverProfile {
    /// [`SolverSettings::corrected`], the default.
    #[default]
    Corrected,
    /// [`SolverSettings::clamp`]: CLAMP's own LM, for its exact numbers.
    Clamp,
}

impl SolverProfile {
    /// The `--solver` value that selects it: `corrected` or `clamp`.
    pub fn name(self) -> &'static str {
        match self {
            SolverProfile::Corrected => "corrected",
            SolverProfile::Clamp => "clamp",
        }
    }
}

/// One LM try, as the Rust optimiser made it (see [`rust::solve_observed`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attempt {
    /// Successful iterations before this try.
    pub iteration: usize,
    /// The error at the current values.
    pub error: f64,
    /// The damping λ of this try.
    pub lambda: f64,
    /// The error at the trial point, after its corrections (∞ when the try failed before it
    /// was evaluated, or passed the limit that already rejects it).
    pub new_error: f64,
    /// Nonlinear over linearised decrease (NaN when not computed).
    pub fidelity: f64,
    /// The second-order corrections evaluated.
    pub corrections: u32,
    /// Whether the step was taken: its model fidelity exceeds GTSAM's `minModelFidelity`, 10⁻³.
    pub accepted: bool,
}

/// What a solver returns.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The optimised trajectory: the problem's support states, at its Δt.
    pub trajectory: Trajectory,
    /// Iterations made (GTSAM's `iterations()`; for LM the accepted steps), at most
    /// [`SolverSettings::max_iterations`].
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

/// Why a solve gave no solution.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    /// A [`SolverSettings`] value out of range ([`SolverSettings::validate`]).
    #[error("solver setting {field} = {value}: {reason}")]
    InvalidSetting {
        /// The setting, as its field is named (`damping.min` for a field of [`Damping`]).
        field: &'static str,
        /// The value given.
        value: String,
        /// What the value must be.
        reason: String,
    },
    /// The initial trajectory does not fit the problem: its number of states or its dimension
    /// ([`check_initial`]).
    #[error("initial trajectory: {0}")]
    InitialTrajectory(String),
    /// An error from the GTSAM backend: a C++ exception's message, brought back through the bridge.
    #[error("GTSAM: {0}")]
    Gtsam(String),
    /// The backend asked for is not in this build (the message says how to get it).
    #[error("{0}")]
    Unavailable(String),
    /// The solution's error or a state is NaN or infinite: the problem is broken (a NaN from a
    /// factor, an overflow), and the solution is not returned.
    #[error("the optimiser diverged: {0}")]
    NonFinite(String),
    /// The undamped normal equations (Gauss–Newton, dogleg) could not be factored, where GTSAM
    /// throws `IndeterminantLinearSystemException`.
    #[error("indeterminant linear system: {0}")]
    IndeterminantLinearSystem(String),
    /// A Rust factor could not be built or evaluated.
    #[error(transparent)]
    Factor(#[from] crate::factors::FactorError),
    /// The solution's states could not be made a [`Trajectory`] (their shapes disagree).
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
}

/// Checks that `initial` has one state per support state of `problem`, of the right dimension.
pub fn check_initial(problem: &Problem, initial: &Trajectory) -> Result<(), SolverError> {
    for (what, given, expected) in [
        ("states", initial.num_states(), problem.num_states()),
        ("dofs", initial.dof(), problem.dof()),
    ] {
        if given != expected {
            return Err(SolverError::InitialTrajectory(format!(
                "{given} {what}, the problem has {expected}"
            )));
        }
    }
    Ok(())
}

/// `trajectory` as `problem`'s variables: itself, or for a robot on a mobile base its
/// velocities as body twists ([`crate::robot::mobile::to_solver_variables`]). Both backends
/// start from this.
pub(crate) fn solver_variables(problem: &Problem, trajectory: &Trajectory) -> Trajectory {
    match problem.robot() {
        Some(r) if r.planar_base() => crate::robot::mobile::to_solver_variables(trajectory),
        _ => trajectory.clone(),
    }
}

/// The inverse of [`solver_variables`] for a solution: a mobile robot's velocities back to
/// dq/dt and its headings continuous from `initial`'s first one.
pub(crate) fn from_solver_variables(
    problem: &Problem,
    variables: Trajectory,
    initial: &Trajectory,
) -> Trajectory {
    match problem.robot() {
        Some(r) if r.planar_base() => {
            crate::robot::mobile::from_solver_variables(variables, initial.positions[0][2])
        }
        _ => variables,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_with_keeps_the_profile_but_what_is_given() {
        let kept = SolverSettings::profile_with(
            SolverProfile::Clamp,
            Optimizer::LevenbergMarquardt,
            None,
            None,
        );
        assert_eq!(kept, SolverSettings::clamp());
        let changed = SolverSettings::profile_with(
            SolverProfile::Corrected,
            Optimizer::Dogleg,
            Some(7),
            Some(3.0),
        );
        assert_eq!(
            changed,
            SolverSettings {
                optimizer: Optimizer::Dogleg,
                max_iterations: 7,
                lambda_initial: 3.0,
                ..SolverSettings::corrected()
            }
        );
    }

    #[test]
    fn switched_limits_turn_both_factors_together() {
        use crate::problem::limits::LimitSettings;
        let off = LimitSettings::switched(false, 0.02, 0.03);
        assert!(!off.position && !off.velocity);
        assert_eq!((off.position_margin, off.velocity_margin), (0.02, 0.03));
        assert_eq!(off.sigma, LimitSettings::default().sigma);
        let on = LimitSettings::switched(true, 0.01, 0.01);
        assert_eq!(on, LimitSettings::default());
    }
}
