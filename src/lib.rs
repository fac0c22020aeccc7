//! clamp: teach a robot a skill from a few demonstrations and reproduce it in new situations, as
//! MAP inference on a factor graph (CLAMP, Rana et al., CoRL 2017), and plan as GPMP2 does.
//!
//! Data flows one way through the modules:
//! - [`gp`] holds the constant-velocity Gaussian-process motion model (Φ, Q, Q⁻¹) that the
//!   smoothness prior and the GP interpolation are built on.
//! - [`demonstration`] loads demonstrations (CSV, directories of CSV, JSON, NPY), aligns them in
//!   time by dynamic time warping, resamples them onto N + 1 support states and estimates
//!   velocities by cubic splines: a [`demonstration::TrainingSet`].
//! - [`skill`] learns the workspace trajectory prior from a training set (per-interval ridge
//!   regression, docs/math.md §3) and is that prior: Φ_i, u_i, Q_i, μ₀, Q₀, mean, marginal
//!   covariances, block-tridiagonal precision, sampling, log-likelihoods; saved as a versioned JSON
//!   skill file.
//! - [`problem`] describes a trajectory-optimisation problem as plain data: the number of support
//!   states, Δt, and a list of factor specifications; it also builds GPMP2-style planning problems
//!   and initial trajectories.
//! - [`factors`] are the factors of a problem in Rust: each one's error, Jacobians and noise.
//! - [`solver`] answers a [`problem::Problem`] from an initial [`trajectory::Trajectory`]:
//!   [`solver::gtsam`] (feature `gtsam`) hands it to the C++ factor library in `cpp/` and
//!   `include/clamp/` and runs GTSAM's optimisers through a `cxx` bridge; [`solver::rust`]
//!   runs the same optimisers on [`factors`] in pure Rust, and the two check each other.
//! - [`robot`] holds robot models (built-in DH arms, point robots, robot files, URDF chains) and
//!   their kinematics with analytic Jacobians; `robot::cpp` reaches the C++ twin for cross-checks.
//! - [`scene`] holds the obstacles (scene files, primitives, meshes, GPMP2's named datasets) and
//!   the signed distance fields the obstacle factors query, 2D and 3D, with GPMP2's
//!   interpolation; `scene::cpp` reaches the C++ fields for cross-checks.
//! - [`trajectory`] is the joint-space result (q, q̇ per support state) and its CSV form; the
//!   same trajectory sampled at a controller's rate, retimed within joint limits, and written as
//!   controllers read it.
//! - [`export`] makes a robot's solution ready for its controller: retimed within the robot's
//!   limits and sampled at the controller's rate ([`export::prepare`]).
//! - [`clearance`] checks a solved trajectory against the obstacles along a dense GP
//!   interpolation (the report's `min_clearance`, `collision_cost`, `out_of_grid`).
//! - [`progress`] is how long computations report how far they have got (a callback trait; the
//!   command line draws it as a bar).
//! - [`plot`] draws the figures as PNG or SVG: the learned prior, a reproduction (3D paths
//!   with equal axes, the obstacles' shapes, the arm at a few instants) and a field slice.
//! - [`animation`] shows the robot moving along a trajectory among the obstacles: a GIF or MP4,
//!   and a self-contained HTML viewer.
//! - [`check`] is the pre-execution check: exact collisions (FCL or the Rust engine), the
//!   robot's limits and the demonstration-based success score, with a verdict.
//! - [`evaluation`] scores learning by leave-one-out against the mean and ProMP baselines, and
//!   searches learning settings on a grid.
//!
//! The pipeline, what each `clamp` subcommand calls:
//! - [`environment`] loads a problem's obstacles (a scene file, a GPMP2 dataset, a saved field)
//!   into the field the factors query and the scene the check tests.
//! - [`report`] is a solve's report: the optimiser's numbers, the solution checked for
//!   clearance, self-collision and limits, warnings, the cross-check, and the [`report::Failure`]
//!   a script acts on.
//! - [`reproduce`] reproduces a skill in a scenario ([`reproduce::Reproducer`]); [`plan`] plans
//!   between two states as GPMP2 does ([`plan::Planner`]); [`replan`] replans the rest of a
//!   trajectory while it runs, incrementally on ISAM2 or by a warm-started Rust solve
//!   ([`replan::Replanner`]); [`batch`] runs many scenarios across
//!   all cores; [`demo`] is the built-in example end to end; [`bench`](mod@bench) times the fixed
//!   benchmark set.
//! - [`error`] is the crate's one error type, [`Error`]; [`prelude`] has the names most programs
//!   need.
//! - [`examples`] holds the built-in examples (CLAMP's box closing, GPMP2's WAM example,
//!   synthetic 2D skills) that benchmarks, tests and the demo share.
//! - [`cli`] maps the `clamp` command's flags onto those settings and prints the results.
//! - `ffi` (feature `gtsam`, crate-private) holds the cxx bridges, file for file the Rust halves
//!   of `cpp/bridge/`.
//!
//! Conventions (docs/math.md §1): support states i = 0..=N at t_i = i·Δt; state i is the pair
//! (q_i, q̇_i), GTSAM keys `Symbol('x', i)` and `Symbol('v', i)`; SI units, radians; matrices cross
//! the FFI column-major.

#![warn(missing_docs)]
pub mod animation;
pub mod batch;
pub mod bench;
pub mod check;
pub mod clearance;
pub mod cli;
pub mod demo;
pub mod demonstration;
pub mod environment;
pub mod error;
pub mod evaluation;
pub mod examples;
pub mod export;
pub mod factors;
#[cfg(feature = "gtsam")]
pub(crate) mod ffi;
pub mod gp;
pub mod input_file;
mod npy;
pub mod plan;
pub mod plot;
pub mod prelude;
pub mod problem;
pub mod progress;
pub mod replan;
pub mod report;
pub mod reproduce;
pub mod robot;
pub mod scene;
pub mod skill;
pub mod solver;
pub mod trajectory;

pub use error::{Error, Result};

// The README's Rust example runs as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
