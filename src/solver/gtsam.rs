//! The GTSAM backend: the problem becomes a `gtsam::NonlinearFactorGraph` of the C++ factors in
//! `include/clamp/`, built and optimised in `cpp/bridge/graph.cc`. Every value is copied into C++
//! before the call and out of it after, so no reference into Rust memory outlives a call, and
//! every C++ exception comes back as [`SolverError::Gtsam`] with its message.

use super::{
    check_initial, Damping, Iteration, LambdaPolicy, Optimizer, Solution, SolverError,
    SolverSettings, StepControl,
};
use crate::problem::Problem;
use crate::robot::cpp::CppRobot;
use crate::scene::cpp::CppField;
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;
use std::time::Instant;

mod twins;
pub use twins::cpp_twin;

use crate::ffi::graph::{self as ffi, Graph, ProgressSink};

fn gtsam_err(e: cxx::Exception) -> SolverError {
    SolverError::Gtsam(e.what().to_string())
}

fn ffi_settings(s: &SolverSettings) -> ffi::SolveSettings {
    ffi::SolveSettings {
        optimizer: match s.optimizer {
            Optimizer::LevenbergMarquardt => ffi::Optimizer::LevenbergMarquardt,
            Optimizer::GaussNewton => ffi::Optimizer::GaussNewton,
            Optimizer::Dogleg => ffi::Optimizer::Dogleg,
        },
        lambda_initial: s.lambda_initial,
        lambda_factor: s.lambda_factor,
        lambda_upper_bound: s.lambda_upper_bound,
        lambda_lower_bound: s.lambda_lower_bound,
        max_iterations: s.max_iterations,
        relative_error_tol: s.relative_error_tol,
        absolute_error_tol: s.absolute_error_tol,
        diagonal_damping: matches!(s.damping, Damping::Diagonal { .. }),
        damping_min: match s.damping {
            Damping::Diagonal { min, .. } => min,
            Damping::Identity => 0.0,
        },
        damping_max: match s.damping {
            Damping::Diagonal { max, .. } => max,
            Damping::Identity => 0.0,
        },
        nielsen: s.lambda_policy == LambdaPolicy::Nielsen,
        corrections: s.corrections,
        correct_below_fidelity: s.correct_below_fidelity,
        restore_position_priors: s.restore_position_priors,
        delta_initial: s.delta_initial,
        revert_increase: s.revert_increase,
    }
}

/// The solver's [`Iteration`] of one GTSAM iteration, from the hook's raw values (`control`: 0
/// λ, 1 trust region, else none).
fn progress_of(iteration: usize, error: f64, control: u8, value: f64) -> Iteration {
    let control = match control {
        0 => StepControl::Lambda(value),
        1 => StepControl::Radius(value),
        _ => StepControl::None,
    };
    Iteration {
        iteration,
        error,
        control,
    }
}

/// Optimises `problem` from `initial` with GTSAM.
pub fn solve(
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
) -> Result<Solution, SolverError> {
    solve_with_progress(problem, initial, settings, &mut |_| {})
}

/// [`solve`], calling `progress` after every iteration (GTSAM's `iterationHook`).
pub fn solve_with_progress(
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
    progress: &mut dyn FnMut(&Iteration),
) -> Result<Solution, SolverError> {
    settings.validate()?;
    check_initial(problem, initial)?;
    // The field's C++ twin is made once per field and shared by every graph built on it, like
    // the field a GPMP2 user builds once and passes to every solve; its one-time copy is not
    // part of `solve_ms`.
    if let Some(field) = problem.field() {
        twins::cpp_twin(field).map_err(scene_err)?;
    }
    let started = Instant::now();
    let graph = build_graph(problem, initial)?;
    let mut report = |i, e, c, v| progress(&progress_of(i, e, c, v));
    let mut sink = ProgressSink::new(&mut report);
    let out = graph
        .optimize(&ffi_settings(settings), &mut sink)
        .map_err(gtsam_err)?;
    let solve_ms = started.elapsed().as_secs_f64() * 1e3;

    let n = problem.dof();
    let states = |flat: &[f64]| {
        flat.chunks(n)
            .map(DVector::from_column_slice)
            .collect::<Vec<_>>()
    };
    let variables = Trajectory::new(
        problem.delta_t(),
        states(&out.positions),
        states(&out.velocities),
    )?;
    let trajectory = super::from_solver_variables(problem, variables, initial);
    let mut errors = BTreeMap::new();
    for (factor, e) in problem.factors().iter().zip(&out.factor_errors) {
        *errors.entry(factor.kind().to_string()).or_insert(0.0) += e;
    }
    Ok(Solution {
        trajectory,
        iterations: out.iterations,
        initial_error: out.initial_error,
        final_error: out.final_error,
        errors,
        solve_ms,
    })
}

fn scene_err(e: crate::scene::SceneError) -> SolverError {
    SolverError::Gtsam(e.to_string())
}

/// The GTSAM graph of `problem` with `initial` as its initial values.
fn build_graph(
    problem: &Problem,
    initial: &Trajectory,
) -> Result<cxx::UniquePtr<ffi::GraphBuilder>, SolverError> {
    graph_builder(problem, Some(initial))
}

/// The GTSAM graph of `problem`'s factors, with `initial` as its initial values if given (an
/// incremental update adds factors on variables that already have values).
pub(crate) fn graph_builder(
    problem: &Problem,
    initial: Option<&Trajectory>,
) -> Result<cxx::UniquePtr<ffi::GraphBuilder>, SolverError> {
    if let Some(initial) = initial {
        check_initial(problem, initial)?;
    }
    let mut graph =
        ffi::new_graph_builder(problem.dof(), problem.num_states()).map_err(gtsam_err)?;
    let mobile = problem.robot().is_some_and(|r| r.planar_base());
    if mobile {
        // Positions become Pose2Vectors, velocities body twists (crate::robot::mobile).
        graph.pin_mut().set_mobile_base().map_err(gtsam_err)?;
    }
    // The C++ robot is shared with the factors, which keep it alive as long as the graph.
    if let Some(robot) = problem.robot() {
        let cpp = CppRobot::new(robot).map_err(|e| SolverError::Gtsam(e.to_string()))?;
        graph.pin_mut().set_robot(cpp.handle()).map_err(gtsam_err)?;
    }
    if let Some(field) = problem.field() {
        match twins::cpp_twin(field).map_err(scene_err)?.as_ref() {
            CppField::Spatial(f) => graph.pin_mut().set_field3(f.handle()),
            CppField::Planar(f) => graph.pin_mut().set_field2(f.handle()),
        }
    }
    for factor in problem.factors() {
        let context = problem.context();
        factor
            .spec()
            .add_to_graph(&mut Graph::new(graph.pin_mut()), &context)
            .map_err(gtsam_err)?;
    }
    let Some(initial) = initial else {
        return Ok(graph);
    };
    let initial = super::solver_variables(problem, initial);
    for (i, (q, qd)) in initial
        .positions
        .iter()
        .zip(&initial.velocities)
        .enumerate()
    {
        graph
            .pin_mut()
            .set_initial(i, q.as_slice(), qd.as_slice())
            .map_err(gtsam_err)?;
    }
    Ok(graph)
}

/// One factor's value as the C++ implementation computes it (the same record as the Rust
/// factors'); `jacobians` are ∂(unwhitened error)/∂(each key), in the factor's key order.
pub use crate::factors::Evaluation as FactorEvaluation;

/// Evaluates the C++ `clamp::GaussianProcessPriorLinear` at (q1, q̇1, q2, q̇2).
pub fn evaluate_gp_prior_linear(
    delta_t: f64,
    qc: &DMatrix<f64>,
    q1: &DVector<f64>,
    qd1: &DVector<f64>,
    q2: &DVector<f64>,
    qd2: &DVector<f64>,
) -> Result<FactorEvaluation, SolverError> {
    let out = ffi::evaluate_gp_prior_linear(
        delta_t,
        qc.as_slice(),
        q1.as_slice(),
        qd1.as_slice(),
        q2.as_slice(),
        qd2.as_slice(),
    )
    .map_err(gtsam_err)?;
    from_ffi(
        "GaussianProcessPriorLinear",
        out,
        &[q1.len(), qd1.len(), q2.len(), qd2.len()],
    )
}

/// Evaluates the C++ `clamp::GaussianProcessPriorPose2Vector` at (x1, v1, x2, v2): positions as
/// (x, y, θ, arm…), velocities as the solver's body twists ([`crate::robot::mobile`]).
pub fn evaluate_gp_prior_pose2_vector(
    delta_t: f64,
    qc: &DMatrix<f64>,
    x1: &DVector<f64>,
    v1: &DVector<f64>,
    x2: &DVector<f64>,
    v2: &DVector<f64>,
) -> Result<FactorEvaluation, SolverError> {
    let out = ffi::evaluate_gp_prior_pose2_vector(
        delta_t,
        qc.as_slice(),
        x1.as_slice(),
        v1.as_slice(),
        x2.as_slice(),
        v2.as_slice(),
    )
    .map_err(gtsam_err)?;
    from_ffi(
        "GaussianProcessPriorPose2Vector",
        out,
        &[x1.len(), v1.len(), x2.len(), v2.len()],
    )
}

/// A bridge evaluation with its Jacobians split into blocks of `cols` columns each.
fn from_ffi(
    kind: &str,
    out: ffi::FactorEvaluation,
    cols: &[usize],
) -> Result<FactorEvaluation, SolverError> {
    let rows = out.error.len();
    let mut jacobians = Vec::with_capacity(cols.len());
    let mut offset = 0;
    for &c in cols {
        let block = out
            .jacobians
            .get(offset..offset + rows * c)
            .ok_or_else(|| SolverError::Gtsam(format!("{kind} returned short Jacobians")))?;
        jacobians.push(DMatrix::from_column_slice(rows, c, block));
        offset += rows * c;
    }
    Ok(FactorEvaluation {
        error: DVector::from_vec(out.error),
        whitened_error: DVector::from_vec(out.whitened_error),
        jacobians,
        cost: out.cost,
    })
}

/// Every factor of `problem` as the C++ implementation evaluates it at `at`, in order, with its
/// Jacobians in the C++ factor's key order; for comparing the Rust factors with the C++ ones.
pub fn evaluate_factors(
    problem: &Problem,
    at: &Trajectory,
) -> Result<Vec<FactorEvaluation>, SolverError> {
    let graph = build_graph(problem, at)?;
    let n = problem.dof();
    problem
        .factors()
        .iter()
        .enumerate()
        .map(|(i, factor)| {
            let out = graph.evaluate_factor(i).map_err(gtsam_err)?;
            let keys = factor.variables().len();
            from_ffi(factor.kind(), out, &vec![n; keys])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Asserts that the C++ exception's message contains `expected`, showing it if not.
    fn assert_mentions(err: &cxx::Exception, expected: &str) {
        assert!(err.what().contains(expected), "{}", err.what());
    }

    #[test]
    fn invalid_input_reaching_cpp_comes_back_as_an_error_with_its_message() {
        // Bypass the Rust-side checks: hand the C++ builder a state that does not exist.
        let mut graph = ffi::new_graph_builder(2, 3).unwrap();
        let err = graph
            .pin_mut()
            .add_joint_prior(false, 7, &[0.0, 0.0], 1e-3)
            .unwrap_err();
        assert_mentions(&err, "state 7 out of range");
        let err = graph
            .pin_mut()
            .add_gp_prior_linear(0, 0.1, &[1.0, 0.0, 0.0])
            .unwrap_err();
        assert_mentions(&err, "expected a square matrix");
        let err = graph
            .pin_mut()
            .add_gp_prior_linear(0, 0.1, &[1.0, 2.0, 2.0, 1.0])
            .unwrap_err();
        assert_mentions(&err, "positive definite");
        let err = graph
            .pin_mut()
            .add_gp_prior_linear(0, -0.1, &[1.0, 0.0, 0.0, 1.0])
            .unwrap_err();
        assert_mentions(&err, "delta_t must be finite and > 0");
        let err = ffi::new_graph_builder(0, 3)
            .err()
            .expect("dof 0 must be rejected");
        assert_mentions(&err, "dof must be at least 1");
        let err = graph
            .optimize(
                &ffi_settings(&SolverSettings::default()),
                &mut ProgressSink::new(&mut |_, _, _, _| {}),
            )
            .err()
            .expect("unset states must be rejected");
        assert_mentions(&err, "state 0 was not set");
    }
}
