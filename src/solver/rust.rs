//! The pure-Rust backend: Levenberg–Marquardt, Gauss–Newton and Powell's dogleg with GTSAM
//! 4.2's semantics, on the Rust factors of [`crate::factors`], exploiting the chain.
//!
//! Variables are ordered by time, (q_0, q̇_0, q_1, q̇_1, …), so the normal equations JᵀJ δ = −Jᵀr
//! are block tridiagonal with 2n × 2n blocks ([`super::block_tridiagonal`]). Everything a solve
//! touches in its iterations (factor errors, whitened Jacobians, the blocks, their factors) is
//! allocated once before the first iteration.
//!
//! What "GTSAM's semantics" means here, from `LevenbergMarquardtOptimizer`, `NonlinearOptimizer`,
//! `GaussNewtonOptimizer`, `DoglegOptimizer` and `DoglegOptimizerImpl` of GTSAM 4.2 with their
//! default parameters (the ones the GTSAM backend uses):
//! - The outer loop stops before iterating if the error is ≤ 0 (GTSAM's `errorTol`); then it
//!   iterates while `iterations < max_iterations`, the error before the iteration was finite,
//!   and the convergence test fails: the new error ≤ 0, or the decrease ≤ `absolute_error_tol`,
//!   or (with a non-zero tolerance) decrease / previous error ≤ `relative_error_tol`.
//! - An LM iteration linearises once and then tries λ, adding λ·I to the whole Hessian (no
//!   diagonal damping). A try that cannot be solved (the damped system is not positive
//!   definite) fails. Otherwise it compares the linearised cost change (the linear model's
//!   error at 0 minus at δ, each ½ Σ ‖A δ + r‖²) with the nonlinear one: if the linear change is
//!   negative the try fails; if it exceeds ε_machine × the linear error at 0 the model fidelity
//!   is nonlinear / linear change, and the step succeeds when the fidelity > 10⁻³. A step whose
//!   nonlinear change is below `relative_error_tol` × the error in magnitude ends the iteration
//!   (unsuccessfully) instead of trying a larger λ.
//! - Success: accept the step, λ ← max(λ_lower, λ / factor), and count an iteration (only
//!   successful steps count). Failure: λ ← λ · factor, and if λ ≥ λ_upper the iteration ends
//!   unchanged (so the outer loop sees no decrease and stops); else try again.
//! - Gauss–Newton: solve the undamped system (an error if it is not positive definite), step,
//!   count an iteration.
//! - Dogleg (trust region Δ₀ = `delta_initial`, GTSAM's default 1; one step per iteration): the Gauss–Newton point, the steepest
//!   descent (Cauchy) point −(gᵀg / gᵀHg) g, the dogleg point on the trust region, and the gain
//!   ratio ρ against the quadratic model; ρ ≥ 0.75 grows Δ to max(Δ, 3‖δ‖), 0.25 ≤ ρ < 0.75
//!   keeps it, 0 ≤ ρ < 0.25 halves it (down to 10⁻⁵), and ρ < 0 halves Δ and retries, or below
//!   Δ = 10⁻⁵ gives up with a zero step.
//! - With `revert_increase` (GPMP2's `final_iter_no_increase`, not GTSAM's): when the loop stops
//!   after an iteration that raised the error, the values before that iteration are the answer.

use super::block_tridiagonal::BlockTridiagonal;
use super::{
    check_initial, Attempt, Damping, Iteration, LambdaPolicy, Optimizer, Solution, SolverError,
    SolverSettings, StepControl,
};
use crate::factors::obstacle::InterpolationBlocks;
use crate::factors::{add_into, negate_into, FactorModel, Memo, Scratch};
use crate::problem::{Problem, StateVariable};
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;
use std::time::Instant;

/// GTSAM's `LevenbergMarquardtParams::minModelFidelity`.
const MIN_MODEL_FIDELITY: f64 = 1e-3;

/// Optimises `problem` from `initial` in pure Rust.
pub fn solve(
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
) -> Result<Solution, SolverError> {
    solve_observed(problem, initial, settings, &mut |_| {}, &mut |_| {})
}

/// [`solve`], telling `progress` where the solve stands after every iteration and `observer`
/// of every LM try as it is made (Gauss–Newton and dogleg make none).
pub fn solve_observed(
    problem: &Problem,
    initial: &Trajectory,
    settings: &SolverSettings,
    progress: &mut dyn FnMut(&Iteration),
    observer: &mut dyn FnMut(&Attempt),
) -> Result<Solution, SolverError> {
    settings.validate()?;
    check_initial(problem, initial)?;
    let started = Instant::now();
    let mut graph = Graph::new(problem)?;
    let mut x = graph.flatten(&super::solver_variables(problem, initial));
    let initial_error = graph.error(&x)?;
    let mut optimizer = Workspace::new(&graph);
    let iterations = match settings.optimizer {
        Optimizer::LevenbergMarquardt => levenberg_marquardt(
            &mut graph,
            &mut optimizer,
            &mut x,
            initial_error,
            settings,
            progress,
            observer,
        )?,
        // Neither makes tries for `observer` to see.
        Optimizer::GaussNewton => outer_loop(
            settings,
            &mut x,
            initial_error,
            progress,
            gauss_newton(&mut graph, &mut optimizer),
        )?,
        Optimizer::Dogleg => outer_loop(
            settings,
            &mut x,
            initial_error,
            progress,
            dogleg(&mut graph, &mut optimizer, settings.delta_initial),
        )?,
    };
    let factor_errors = graph.factor_errors(&x)?;
    let final_error = factor_errors.iter().sum();
    let solve_ms = started.elapsed().as_secs_f64() * 1e3;
    let errors = errors_by_kind(&graph.factors, &factor_errors);
    let variables = graph.unflatten(&x, problem.delta_t())?;
    Ok(Solution {
        trajectory: super::from_solver_variables(problem, variables, initial),
        iterations,
        initial_error,
        final_error,
        errors,
        solve_ms,
    })
}

/// The graph error ½ Σ ‖W e‖² of `problem` at `at`, by factor kind (as a solution's `errors`).
pub fn errors_at(problem: &Problem, at: &Trajectory) -> Result<BTreeMap<String, f64>, SolverError> {
    check_initial(problem, at)?;
    let mut graph = Graph::new(problem)?;
    let x = graph.flatten(&super::solver_variables(problem, at));
    let costs = graph.factor_errors(&x)?;
    Ok(errors_by_kind(&graph.factors, &costs))
}

/// Each factor's cost summed by its kind, in factor order (a solution's `errors`).
fn errors_by_kind(factors: &[FactorModel], costs: &[f64]) -> BTreeMap<String, f64> {
    let mut errors = BTreeMap::new();
    for (model, e) in factors.iter().zip(costs) {
        *errors.entry(model.kind().to_string()).or_insert(0.0) += e;
    }
    errors
}

/// The Gauss–Newton normal equations of `problem` at `at`, dense: H = Σ AᵀA and g = Σ Aᵀr
/// over the whitened factors, variables ordered (q_0, q̇_0, q_1, q̇_1, …). For diagnostics
/// (conditioning, spectra) and tests; the solver itself never forms H densely.
pub fn normal_equations(
    problem: &Problem,
    at: &Trajectory,
) -> Result<(DMatrix<f64>, DVector<f64>), SolverError> {
    check_initial(problem, at)?;
    let mut graph = Graph::new(problem)?;
    let x = graph.flatten(at);
    let mut system = BlockTridiagonal::new(graph.num_states, 2 * graph.dof);
    let mut gradient = DVector::zeros(graph.dim());
    graph.linearize(&x, &mut system, &mut gradient)?;
    let b = system.block_size();
    let mut h = DMatrix::zeros(graph.dim(), graph.dim());
    for i in 0..system.blocks() {
        h.view_mut((i * b, i * b), (b, b))
            .copy_from(system.diagonal(i));
        if i + 1 < system.blocks() {
            h.view_mut((i * b, (i + 1) * b), (b, b))
                .copy_from(system.upper(i));
            h.view_mut(((i + 1) * b, i * b), (b, b))
                .copy_from(&system.upper(i).transpose());
        }
    }
    Ok((h, gradient))
}

/// One factor's linearisation: whitened error r = W e and whitened Jacobians A_k = W J_k.
#[derive(Clone, Debug)]
struct Linearized {
    error: DVector<f64>,
    /// One block A_k per variable; for an interpolated factor, one matrix only, the whitened
    /// ∂e/∂q(τ) = H, with A_k = H B_k (see `interpolation`).
    jacobians: Vec<DMatrix<f64>>,
    /// The map B of a factor that sees its variables only through q(τ) = B x (an
    /// ObstacleSdfFactorGp). AᵀA = Bᵀ(HᵀH)B then costs an n × n HᵀH per active row instead of a
    /// 4n-wide outer product, and A δ = H (B δ) one n-wide product.
    interpolation: Option<InterpolationBlocks>,
    /// W e at a trial point (see `Graph::evaluate`).
    residual: DVector<f64>,
    /// A δ + r, the linear model's whitened error at the last step δ (`Graph::linear_error`).
    predicted: DVector<f64>,
    /// Where each variable starts in the flat vector of values.
    offsets: Vec<usize>,
    /// For a factor whose Jacobians do not depend on the values (the GP and joint priors):
    /// [A_1 … A_k]ᵀ[A_1 … A_k], and whether it and `jacobians` have been computed, so later
    /// linearisations only evaluate the error.
    constant: Option<(DMatrix<f64>, bool)>,
    /// The rows of [A_1 … A_k] that are not all zero at the last linearisation: the rest add
    /// nothing to the normal equations and leave A δ + r = r (most obstacle rows are such rows:
    /// a sphere out of contact).
    active: Vec<usize>,
    /// What the factor remembers from one evaluation to the next (see [`crate::factors::Memo`]).
    memo: Memo,
}

/// One factor's contribution to the normal equations, in buffers sized for the largest factor.
struct Stacked {
    /// One row of [A_1 … A_k].
    row: DVector<f64>,
    /// [A_1 … A_k]ᵀ[A_1 … A_k].
    outer: DMatrix<f64>,
    /// [A_1 … A_k]ᵀ r.
    projected: DVector<f64>,
    /// Σ |a_ij| over each row i of [A_1 … A_k]: zero exactly when the row is (NaN counts as
    /// non-zero). Sums of magnitudes, unlike flags, vectorise.
    magnitudes: Vec<f64>,
    /// An interpolated factor's HᵀH.
    gram: DMatrix<f64>,
}

/// Each factor's error ½‖W e‖² at one point, so that the solution's per-factor errors need no
/// extra pass when the final values were the last ones evaluated or linearised.
struct Costs {
    costs: Vec<f64>,
    at: DVector<f64>,
    valid: bool,
}

impl Costs {
    fn new(factors: usize, dim: usize) -> Self {
        Self {
            costs: vec![0.0; factors],
            at: DVector::zeros(dim),
            valid: false,
        }
    }

    /// The costs are at `x` from now on.
    fn set_point(&mut self, x: &DVector<f64>) {
        self.at.copy_from(x);
        self.valid = true;
    }

    fn at(&self, x: &DVector<f64>) -> Option<&[f64]> {
        (self.valid && self.at == *x).then_some(&self.costs)
    }

    /// GTSAM's graph error: the costs summed in factor order.
    fn total(&self) -> f64 {
        let mut total = 0.0;
        for c in &self.costs {
            total += c;
        }
        total
    }
}

/// The problem's factors with their buffers.
struct Graph {
    dof: usize,
    num_states: usize,
    /// Whether the positions are a mobile robot's Pose2Vectors, moved by retraction.
    mobile: bool,
    factors: Vec<FactorModel>,
    buffers: Vec<Linearized>,
    stacked: Stacked,
    scratch: Scratch,
    /// The order factors are evaluated in: by the first support state they touch (then by
    /// index), so the factors on one state follow each other and the kinematics scratch finds
    /// that state's frames still cached. Errors are still summed, and the normal equations
    /// accumulated, in factor order.
    order: Vec<usize>,
    /// `order` in runs of factors with the same first state, as ranges of it; the groups'
    /// costs at the last evaluated point, the groups by decreasing cost, and which of them
    /// [`Graph::error_unless_above`] evaluates first.
    groups: Vec<(usize, usize)>,
    group_costs: Vec<f64>,
    by_cost: Vec<usize>,
    first: Vec<bool>,
    /// The costs of the last [`Graph::error`] and of the last [`Graph::linearize`].
    evaluated: Costs,
    linearized: Costs,
    /// The GaussianPriorWorkspacePosition factors.
    position_priors: Vec<usize>,
}

impl Graph {
    fn new(problem: &Problem) -> Result<Self, SolverError> {
        let n = problem.dof();
        let factors = FactorModel::all(&problem.context())?;
        let factors_len = factors.len();
        let buffers = factors
            .iter()
            .map(|f| Linearized {
                error: DVector::zeros(f.dim()),
                jacobians: vec![
                    DMatrix::zeros(f.dim(), n);
                    if f.interpolation().is_some() {
                        1
                    } else {
                        f.variables().len()
                    }
                ],
                interpolation: f.interpolation().copied(),
                residual: DVector::zeros(f.dim()),
                predicted: DVector::zeros(f.dim()),
                offsets: f
                    .variables()
                    .iter()
                    .map(|v| {
                        2 * n * v.state
                            + match v.kind {
                                StateVariable::Position => 0,
                                StateVariable::Velocity => n,
                            }
                    })
                    .collect(),
                constant: f.has_constant_jacobians().then(|| {
                    let cols = n * f.variables().len();
                    (DMatrix::zeros(cols, cols), false)
                }),
                active: Vec::with_capacity(f.dim()),
                memo: f.memo(),
            })
            .collect();
        let mut order: Vec<usize> = (0..factors.len()).collect();
        let first_state = |f: usize| factors[f].variables().iter().map(|v| v.state).min();
        order.sort_by_key(|&f| first_state(f));
        let mut groups: Vec<(usize, usize)> = Vec::new();
        for (i, &f) in order.iter().enumerate() {
            match groups.last_mut() {
                Some((start, end)) if first_state(order[*start]) == first_state(f) => *end = i + 1,
                _ => groups.push((i, i + 1)),
            }
        }
        let rows = factors.iter().map(|f| f.dim()).max().unwrap_or(0);
        let dim = 2 * n * problem.num_states();
        let cols = n * factors
            .iter()
            .map(|f| f.variables().len())
            .max()
            .unwrap_or(0);
        let position_priors = factors
            .iter()
            .enumerate()
            .filter(|(_, f)| f.kind() == "GaussianPriorWorkspacePosition")
            .map(|(i, _)| i)
            .collect();
        Ok(Self {
            dof: n,
            num_states: problem.num_states(),
            mobile: problem.robot().is_some_and(|r| r.planar_base()),
            factors,
            buffers,
            stacked: Stacked {
                row: DVector::zeros(cols),
                outer: DMatrix::zeros(cols, cols),
                projected: DVector::zeros(cols),
                magnitudes: vec![0.0; rows],
                gram: DMatrix::zeros(n, n),
            },
            scratch: Scratch::new(&problem.context()),
            order,
            group_costs: vec![0.0; groups.len()],
            by_cost: (0..groups.len()).collect(),
            first: vec![false; groups.len()],
            groups,
            evaluated: Costs::new(factors_len, dim),
            linearized: Costs::new(factors_len, dim),
            position_priors,
        })
    }

    /// The number of unknowns, 2n(N + 1).
    fn dim(&self) -> usize {
        2 * self.dof * self.num_states
    }

    /// out ← x ⊕ δ: x + δ, except that a mobile robot's positions are retracted on SE(2) × ℝⁿ
    /// ([`crate::robot::mobile::retract`]).
    fn retract_into(&self, out: &mut DVector<f64>, x: &DVector<f64>, delta: &DVector<f64>) {
        if !self.mobile {
            add_into(out.as_mut_slice(), x.as_slice(), delta.as_slice());
            return;
        }
        out.copy_from(x);
        self.retract_in_place(out, delta);
    }

    /// x ← x ⊕ δ ([`Graph::retract_into`]).
    fn retract_in_place(&self, x: &mut DVector<f64>, delta: &DVector<f64>) {
        if !self.mobile {
            *x += delta;
            return;
        }
        let n = self.dof;
        for i in 0..self.num_states {
            let (q, v) = (2 * n * i, 2 * n * i + n);
            crate::robot::mobile::retract(
                &mut x.as_mut_slice()[q..q + n],
                &delta.as_slice()[q..q + n],
            );
            for j in v..v + n {
                x[j] += delta[j];
            }
        }
    }

    fn flatten(&self, t: &Trajectory) -> DVector<f64> {
        let n = self.dof;
        let mut x = DVector::zeros(self.dim());
        for (i, (q, qd)) in t.positions.iter().zip(&t.velocities).enumerate() {
            x.rows_mut(2 * n * i, n).copy_from(q);
            x.rows_mut(2 * n * i + n, n).copy_from(qd);
        }
        x
    }

    fn unflatten(&self, x: &DVector<f64>, delta_t: f64) -> Result<Trajectory, SolverError> {
        let n = self.dof;
        let part = |offset: usize| -> Vec<DVector<f64>> {
            (0..self.num_states)
                .map(|i| x.rows(2 * n * i + offset, n).into_owned())
                .collect()
        };
        Ok(Trajectory::new(delta_t, part(0), part(n))?)
    }

    /// Evaluates factor `f` at `x`; returns ½‖r‖². With `jacobians` it is a linearisation:
    /// the whitened error and Jacobians go into the buffer's `error` and `jacobians`. Without,
    /// the error goes into `residual`, so trying steps leaves the linearisation intact.
    fn evaluate(
        &mut self,
        f: usize,
        x: &DVector<f64>,
        jacobians: bool,
    ) -> Result<f64, SolverError> {
        let n = self.dof;
        let model = &self.factors[f];
        let buffer = &mut self.buffers[f];
        // No factor touches more than four variables (x1 v1 x2 v2).
        let mut values: [&[f64]; 4] = [&[]; 4];
        for (v, &offset) in values.iter_mut().zip(&buffer.offsets) {
            *v = &x.as_slice()[offset..offset + n];
        }
        let values = &values[..buffer.offsets.len()];
        // A linearisation of a factor whose Jacobians are already known needs its error only.
        let known = matches!(buffer.constant, Some((_, true)));
        if !jacobians || known {
            let error = if jacobians {
                &mut buffer.error
            } else {
                &mut buffer.residual
            };
            model.evaluate_with_memo(values, error, None, &mut self.scratch, &mut buffer.memo)?;
            model.noise().whiten(error);
            return Ok(0.5 * error.norm_squared());
        }
        if buffer.interpolation.is_some() {
            model.evaluate_interpolated(
                values,
                &mut buffer.error,
                Some(&mut buffer.jacobians[0]),
                &mut self.scratch,
                &mut buffer.memo,
            )?;
        } else {
            model.evaluate_with_memo(
                values,
                &mut buffer.error,
                Some(&mut buffer.jacobians),
                &mut self.scratch,
                &mut buffer.memo,
            )?;
        }
        model.noise().whiten(&mut buffer.error);
        for j in &mut buffer.jacobians {
            model.noise().whiten_matrix(j);
        }
        Ok(0.5 * buffer.error.norm_squared())
    }

    /// GTSAM's graph error ½ Σ ‖W e‖² at `x`.
    fn error(&mut self, x: &DVector<f64>) -> Result<f64, SolverError> {
        Ok(self
            .error_unless_above(x, f64::INFINITY)?
            .unwrap_or(f64::INFINITY))
    }

    /// The graph error at `x`, or `None` as soon as the costs evaluated so far add up to more
    /// than `limit`: every cost is ≥ 0, so the error is above `limit` too, whatever the factors
    /// not yet evaluated add.
    ///
    /// With a finite limit the groups of factors on one first state (runs of `order`) go in
    /// decreasing order of their costs at the last evaluated point, as far as those costs
    /// reach the limit, and the other groups follow in `order`: an optimiser's successive trial
    /// points are close, a rejected one's error is mostly in a few factors (18 of the WAM
    /// example's 115), and in `order` the sum passes the limit only near the end. A group
    /// keeps its factors' shared kinematics. The order changes no cost: each factor's
    /// evaluation depends on its values and its memo only.
    fn error_unless_above(
        &mut self,
        x: &DVector<f64>,
        limit: f64,
    ) -> Result<Option<f64>, SolverError> {
        self.evaluated.valid = false;
        let mut first = 0;
        if limit.is_finite() {
            let costs = &self.evaluated.costs;
            let order = &self.order;
            let group_cost = |g: &(usize, usize)| order[g.0..g.1].iter().map(|&f| costs[f]).sum();
            for (c, g) in self.group_costs.iter_mut().zip(&self.groups) {
                *c = group_cost(g);
            }
            let group_costs = &self.group_costs;
            self.by_cost
                .sort_unstable_by(|&a, &b| group_costs[b].total_cmp(&group_costs[a]));
            let mut predicted = 0.0;
            while first < self.by_cost.len() && predicted <= limit {
                predicted += group_costs[self.by_cost[first]];
                first += 1;
            }
        }
        self.first.fill(false);
        let mut partial = 0.0;
        for k in 0..first {
            let g = self.by_cost[k];
            self.first[g] = true;
            if self.evaluate_group(g, x, limit, &mut partial)? {
                return Ok(None);
            }
        }
        for g in 0..self.groups.len() {
            if !self.first[g] && self.evaluate_group(g, x, limit, &mut partial)? {
                return Ok(None);
            }
        }
        self.evaluated.set_point(x);
        Ok(Some(self.evaluated.total()))
    }

    /// Evaluates the factors of group `g` at `x` into the costs, adding them to `partial`;
    /// true as soon as `partial` passes `limit`.
    fn evaluate_group(
        &mut self,
        g: usize,
        x: &DVector<f64>,
        limit: f64,
        partial: &mut f64,
    ) -> Result<bool, SolverError> {
        let (start, end) = self.groups[g];
        for i in start..end {
            let f = self.order[i];
            let cost = self.evaluate(f, x, false)?;
            self.evaluated.costs[f] = cost;
            *partial += cost;
            if *partial > limit {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Each factor's ½‖W e‖² at `x`.
    fn factor_errors(&mut self, x: &DVector<f64>) -> Result<Vec<f64>, SolverError> {
        if let Some(costs) = self.evaluated.at(x).or_else(|| self.linearized.at(x)) {
            return Ok(costs.to_vec());
        }
        self.error(x)?;
        Ok(self.evaluated.costs.clone())
    }

    /// Linearises at `x`: H = Σ AᵀA into `system`, g = Σ Aᵀr into `gradient`; returns the error.
    fn linearize(
        &mut self,
        x: &DVector<f64>,
        system: &mut BlockTridiagonal,
        gradient: &mut DVector<f64>,
    ) -> Result<f64, SolverError> {
        self.linearized.valid = false;
        for i in 0..self.order.len() {
            let f = self.order[i];
            self.linearized.costs[f] = self.evaluate(f, x, true)?;
        }
        self.linearized.set_point(x);
        system.clear();
        gradient.as_mut_slice().fill(0.0);
        for f in 0..self.factors.len() {
            self.accumulate(f, system, gradient);
        }
        // `add_rows` filled the upper triangles of the diagonal blocks only.
        for s in 0..self.num_states {
            let d = system.diagonal_mut(s);
            let b = d.nrows();
            mirror_upper_triangle(d.as_mut_slice(), b, b);
        }
        Ok(self.linearized.total())
    }

    /// Adds factor `f`'s AᵀA and Aᵀr from its last linearisation to `system` and `gradient`.
    fn accumulate(&mut self, f: usize, system: &mut BlockTridiagonal, gradient: &mut DVector<f64>) {
        let n = self.dof;
        let block = 2 * n;
        let buffer = &mut self.buffers[f];
        let Stacked {
            row,
            outer,
            projected,
            magnitudes,
            gram,
        } = &mut self.stacked;
        // AᵀA and Aᵀr of A = [A_1 … A_k] as sums over A's rows, a_i a_iᵀ and a_i r_i: each is a
        // run of contiguous multiply-adds, where AᵀA by dot products would be chains of tiny
        // sums. Rows of zeros (a sphere out of contact, a joint inside its limits) add nothing
        // and are skipped; they are found column by column, down contiguous memory.
        let m = buffer.error.len();
        let magnitudes = &mut magnitudes[..m];
        magnitudes.fill(0.0);
        for a in &buffer.jacobians {
            for column in a.as_slice().chunks_exact(m) {
                for (z, &v) in magnitudes.iter_mut().zip(column) {
                    *z += v.abs();
                }
            }
        }
        buffer.active.clear();
        buffer
            .active
            .extend((0..m).filter(|&i| magnitudes[i] != 0.0));
        if buffer.active.is_empty() {
            return;
        }
        if let Some(blocks) = &buffer.interpolation {
            let row = &mut row.as_mut_slice()[..n];
            let projected = &mut projected.as_mut_slice()[..n];
            let g = gram.as_mut_slice();
            // Compiled per common number of joints.
            super::with_size_known!(n, |n| {
                Self::add_interpolated(n, buffer, blocks, row, projected, g, system, gradient)
            });
            return;
        }
        if buffer.constant.is_none() {
            Self::add_rows(n, buffer, &mut row.as_mut_slice()[..], system, gradient);
            return;
        }
        let cols = buffer.offsets.len() * n;
        // A factor with constant Jacobians has its AᵀA from the first linearisation.
        let known = matches!(buffer.constant, Some((_, true)));
        let stride = outer.nrows();
        let outer_data = outer.as_mut_slice();
        if !known {
            for j in 0..cols {
                outer_data[j * stride..j * stride + cols].fill(0.0);
            }
        }
        let projected = &mut projected.as_mut_slice()[..cols];
        projected.fill(0.0);
        for &i in &buffer.active {
            let row = &mut row.as_mut_slice()[..cols];
            gather_row(row, &buffer.jacobians, n, m, i);
            if !known {
                add_upper_outer(outer_data, stride, row);
            }
            add_scaled(projected, row, buffer.error[i]);
        }
        if !known {
            mirror_upper_triangle(outer_data, stride, cols);
        }
        let outer: &DMatrix<f64> = match &mut buffer.constant {
            Some((cached, ready)) => {
                if !*ready {
                    cached.copy_from(&outer.view((0, 0), (cols, cols)));
                    *ready = true;
                }
                cached
            }
            None => outer,
        };
        let (ostride, od) = (outer.nrows(), outer.as_slice());
        for (va, &oa) in buffer.offsets.iter().enumerate() {
            let g = &mut gradient.as_mut_slice()[oa..oa + n];
            for (g, p) in g.iter_mut().zip(&projected[va * n..(va + 1) * n]) {
                *g += p;
            }
        }
        for b in upper_blocks(&buffer.offsets, block) {
            let Some(target) = system.block_mut(b.block.0, b.block.1) else {
                continue;
            };
            let ((ra, rc), (va, vc)) = (b.at, (b.u, b.w));
            // target[ra.., rc..] += outer[va·n.., vc·n..], column by column.
            let td = target.as_mut_slice();
            for c in 0..n {
                let dst = &mut td[(rc + c) * block + ra..][..n];
                let src = &od[(vc * n + c) * ostride + va * n..][..n];
                for (d, s) in dst.iter_mut().zip(src) {
                    *d += s;
                }
            }
        }
    }

    /// Adds a_i a_iᵀ and a_i r_i of each active row a_i of A = [A_1 … A_k] straight into H's
    /// blocks and g, `row` holding one row at a time. For variables u, w of the factor with u
    /// not after w in the ordering, H[u, w] += a_u a_wᵀ: the blocks above the diagonal, and the
    /// upper triangles of the diagonal blocks (mirrored once per linearisation). Each product is
    /// a run of contiguous multiply-adds down a column; there is no intermediate AᵀA to clear,
    /// mirror and scatter.
    fn add_rows(
        n: usize,
        buffer: &Linearized,
        row: &mut [f64],
        system: &mut BlockTridiagonal,
        gradient: &mut DVector<f64>,
    ) {
        let block = 2 * n;
        let m = buffer.error.len();
        let cols = buffer.offsets.len() * n;
        let row = &mut row[..cols];
        for &i in &buffer.active {
            gather_row(row, &buffer.jacobians, n, m, i);
            let ri = buffer.error[i];
            for (va, &oa) in buffer.offsets.iter().enumerate() {
                let au = &row[va * n..(va + 1) * n];
                for (g, &a) in gradient.as_mut_slice()[oa..oa + n].iter_mut().zip(au) {
                    *g += a * ri;
                }
            }
            for b in upper_blocks(&buffer.offsets, block) {
                let Some(target) = system.block_mut(b.block.0, b.block.1) else {
                    continue;
                };
                let (ra, rc) = b.at;
                let au = &row[b.u * n..(b.u + 1) * n];
                let aw = &row[b.w * n..(b.w + 1) * n];
                let td = target.as_mut_slice();
                for (q, &wq) in aw.iter().enumerate() {
                    if wq == 0.0 {
                        continue;
                    }
                    // Column rc + q, rows ra.. (up to the diagonal within one variable).
                    let rows = if b.u == b.w { q + 1 } else { n };
                    let column = &mut td[(rc + q) * block + ra..][..rows];
                    for (t, &up) in column.iter_mut().zip(au) {
                        *t += up * wq;
                    }
                }
            }
        }
    }

    /// Adds AᵀA and Aᵀr of an interpolated factor, A = H [B_1 … B_4], into H's blocks and g as
    /// B_uᵀ (HᵀH) B_w and B_uᵀ (Hᵀr), HᵀH summed over H's active rows (`row` holding one at a
    /// time, `projected` Hᵀr). The blocks go where `add_rows` puts them.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add_interpolated(
        n: usize,
        buffer: &Linearized,
        blocks: &InterpolationBlocks,
        row: &mut [f64],
        projected: &mut [f64],
        gram: &mut [f64],
        system: &mut BlockTridiagonal,
        gradient: &mut DVector<f64>,
    ) {
        let row = &mut row[..n];
        let projected = &mut projected[..n];
        let block = 2 * n;
        let m = buffer.error.len();
        let h = buffer.jacobians[0].as_slice();
        let g = &mut gram[..n * n];
        g.fill(0.0);
        projected.fill(0.0);
        for &i in &buffer.active {
            for (c, value) in row.iter_mut().enumerate() {
                *value = h[c * m + i];
            }
            add_upper_outer(g, n, row);
            add_scaled(projected, row, buffer.error[i]);
        }
        mirror_upper_triangle(g, n, n);
        for (va, &oa) in buffer.offsets.iter().enumerate() {
            blocks.add_transposed(va, projected, &mut gradient.as_mut_slice()[oa..oa + n]);
        }
        for b in upper_blocks(&buffer.offsets, block) {
            let Some(target) = system.block_mut(b.block.0, b.block.1) else {
                continue;
            };
            blocks.add_congruence(b.u, b.w, n, g, target.as_mut_slice(), block, b.at);
        }
    }

    /// The linear model's error ½ Σ ‖A δ + r‖² at step `delta`, from the last linearisation.
    fn linear_error(&mut self, delta: &DVector<f64>) -> f64 {
        let n = self.dof;
        let mut total = 0.0;
        let delta_tau = &mut self.stacked.row.as_mut_slice()[..n];
        for buffer in &mut self.buffers {
            let residual = buffer.predicted.as_mut_slice();
            residual.copy_from_slice(buffer.error.as_slice());
            if let Some(blocks) = &buffer.interpolation {
                // A δ = H (B δ): B δ is the step of q(τ).
                let d = |k: usize| &delta.as_slice()[buffer.offsets[k]..buffer.offsets[k] + n];
                blocks.combine([d(0), d(1), d(2), d(3)], delta_tau);
                let m = residual.len();
                let h = buffer.jacobians[0].as_slice();
                for &i in &buffer.active {
                    let mut r = residual[i];
                    for (c, &dc) in delta_tau.iter().enumerate() {
                        r += h[c * m + i] * dc;
                    }
                    residual[i] = r;
                }
                total += 0.5 * buffer.predicted.norm_squared();
                continue;
            }
            // A δ column by column (variable by variable, skipping zeros of δ), on the rows
            // that are not all zero: each row's sum runs in the order of a column-wise
            // product, so it is the same to the last bit, while the rows' sums, independent of
            // each other, overlap instead of each add waiting on the one before.
            let m = residual.len();
            for (a, &offset) in buffer.jacobians.iter().zip(&buffer.offsets) {
                let a = a.as_slice();
                for (column, &d) in a.chunks_exact(m).zip(&delta.as_slice()[offset..offset + n]) {
                    if d != 0.0 {
                        for &i in &buffer.active {
                            residual[i] += column[i] * d;
                        }
                    }
                }
            }
            total += 0.5 * buffer.predicted.norm_squared();
        }
        total
    }

    /// out ← Σ_f A_fᵀ (r_f(trial) − (r_f + A_f δ)): what the linear model missed at the last
    /// evaluated point (each factor's `residual`) against its prediction for the last step
    /// (`predicted`), projected by the last linearisation's Jacobians.
    fn project_miss(&mut self, out: &mut DVector<f64>) {
        let n = self.dof;
        out.as_mut_slice().fill(0.0);
        let t = &mut self.stacked.projected.as_mut_slice()[..n];
        for buffer in &mut self.buffers {
            let m = buffer.error.len();
            let miss = &mut buffer.residual;
            *miss -= &buffer.predicted;
            let miss = miss.as_slice();
            if let Some(blocks) = &buffer.interpolation {
                // Aᵀ v = Bᵀ (Hᵀ v).
                let h = buffer.jacobians[0].as_slice();
                for (c, tc) in t.iter_mut().enumerate() {
                    *tc = buffer.active.iter().map(|&i| h[c * m + i] * miss[i]).sum();
                }
                for (va, &oa) in buffer.offsets.iter().enumerate() {
                    blocks.add_transposed(va, t, &mut out.as_mut_slice()[oa..oa + n]);
                }
                continue;
            }
            for (a, &offset) in buffer.jacobians.iter().zip(&buffer.offsets) {
                let columns = a.as_slice().chunks_exact(m);
                for (column, o) in columns.zip(&mut out.as_mut_slice()[offset..offset + n]) {
                    *o += buffer
                        .active
                        .iter()
                        .map(|&i| column[i] * miss[i])
                        .sum::<f64>();
                }
            }
        }
    }

    /// Moves every configuration a GaussianPriorWorkspacePosition pins in `x` to where the
    /// linear model predicted that factor's error for the last step (its `predicted`).
    fn restore_position_priors(&mut self, x: &mut DVector<f64>) -> Result<(), SolverError> {
        let n = self.dof;
        for &f in &self.position_priors {
            let buffer = &self.buffers[f];
            let model = &self.factors[f];
            let sigma = model.noise().isotropic_sigma().unwrap_or(1.0);
            let wanted: Vec<f64> = buffer.predicted.iter().map(|r| r * sigma).collect();
            let offset = buffer.offsets[0];
            model.restore(
                &mut x.as_mut_slice()[offset..offset + n],
                &wanted,
                &mut self.scratch,
            )?;
        }
        Ok(())
    }
}

/// row ← row `i` of [A_1 … A_k] (each A_v m × n, column-major), n values per variable.
#[inline(always)]
fn gather_row(row: &mut [f64], jacobians: &[DMatrix<f64>], n: usize, m: usize, i: usize) {
    for (v, a) in jacobians.iter().enumerate() {
        let a = a.as_slice();
        for (c, value) in row[v * n..(v + 1) * n].iter_mut().enumerate() {
            *value = a[c * m + i];
        }
    }
}

/// outer += row rowᵀ, the upper triangle only (rows 0..=j of column j, column-major with
/// `stride` rows): [`mirror_upper_triangle`] completes it once all rows are in. Zeros of `row`
/// skip their column.
#[inline(always)]
fn add_upper_outer(outer: &mut [f64], stride: usize, row: &[f64]) {
    for (j, &aj) in row.iter().enumerate() {
        if aj != 0.0 {
            let column = &mut outer[j * stride..j * stride + j + 1];
            for (o, &ak) in column.iter_mut().zip(row) {
                *o += aj * ak;
            }
        }
    }
}

/// out += row · r.
#[inline(always)]
fn add_scaled(out: &mut [f64], row: &[f64], r: f64) {
    for (o, &a) in out.iter_mut().zip(row) {
        *o += a * r;
    }
}

/// Copies the upper triangle of the leading `size` × `size` block of a column-major matrix
/// with `stride` rows onto its lower triangle.
#[inline(always)]
fn mirror_upper_triangle(data: &mut [f64], stride: usize, size: usize) {
    for j in 0..size {
        for k in j + 1..size {
            data[j * stride + k] = data[k * stride + j];
        }
    }
}

/// Where a factor's variables u and w (u's offset ≤ w's) meet in H: the block (row, column) of
/// the chain's blocks that holds H[u, w], and where H[u, w] starts inside it (row, column).
struct UpperBlock {
    u: usize,
    w: usize,
    block: (usize, usize),
    at: (usize, usize),
}

/// Every pair of a factor's variables (by their `offsets` in the flat values) whose H[u, w]
/// lies on or above the diagonal, for blocks of `block` unknowns: each pair once, in that
/// orientation. Only the diagonal blocks and the ones just above them are stored
/// ([`BlockTridiagonal::block_mut`]); a diagonal block's lower triangle is mirrored from its
/// upper one after accumulating.
fn upper_blocks(offsets: &[usize], block: usize) -> impl Iterator<Item = UpperBlock> + '_ {
    offsets.iter().enumerate().flat_map(move |(u, &ou)| {
        offsets
            .iter()
            .enumerate()
            .filter(move |&(_, &ow)| ow >= ou)
            .map(move |(w, &ow)| UpperBlock {
                u,
                w,
                block: (ou / block, ow / block),
                at: (ou % block, ow % block),
            })
    })
}

/// The optimiser's buffers, allocated once per solve.
struct Workspace {
    system: BlockTridiagonal,
    gradient: DVector<f64>,
    delta: DVector<f64>,
    /// The candidate values x + step.
    trial: DVector<f64>,
    /// Dogleg: the steepest-descent point, the dogleg step, and H times a vector.
    steepest: DVector<f64>,
    step: DVector<f64>,
    hessian_times: DVector<f64>,
    /// LM's diagonal damping D ([`Damping::Diagonal`]).
    scale: Vec<f64>,
    /// Second-order corrections: Σ Aᵀ(miss), and the best point a try has evaluated.
    miss: DVector<f64>,
    best: DVector<f64>,
}

impl Workspace {
    fn new(graph: &Graph) -> Self {
        let dim = graph.dim();
        Self {
            system: BlockTridiagonal::new(graph.num_states, 2 * graph.dof),
            gradient: DVector::zeros(dim),
            delta: DVector::zeros(dim),
            trial: DVector::zeros(dim),
            steepest: DVector::zeros(dim),
            step: DVector::zeros(dim),
            hessian_times: DVector::zeros(dim),
            scale: Vec::new(),
            miss: DVector::zeros(dim),
            best: DVector::zeros(dim),
        }
    }

    /// delta ← −(H + damping·I)⁻¹ g; the error names the variable whose pivot failed.
    fn newton_step(&mut self, damping: f64, dof: usize) -> Result<(), SolverError> {
        self.system
            .factor(damping)
            .map_err(|e| indeterminant(e, dof))?;
        self.solve_for_delta();
        Ok(())
    }

    /// delta ← −(H + λD)⁻¹ g, D = I or the scale of the last [`Self::set_diagonal_scale`].
    fn damped_step(
        &mut self,
        lambda: f64,
        damping: Damping,
        dof: usize,
    ) -> Result<(), SolverError> {
        if damping == Damping::Identity {
            return self.newton_step(lambda, dof);
        }
        self.system
            .factor_scaled(lambda, &self.scale)
            .map_err(|e| indeterminant(e, dof))?;
        self.solve_for_delta();
        Ok(())
    }

    /// delta ← −(the factored system)⁻¹ g.
    fn solve_for_delta(&mut self) {
        negate_into(self.delta.as_mut_slice(), self.gradient.as_slice());
        self.system.solve_in_place(&mut self.delta);
    }

    /// D ← diag(H) with each entry clamped to [min, max] (GTSAM's diagonal damping).
    fn set_diagonal_scale(&mut self, min: f64, max: f64) {
        let b = self.system.block_size();
        self.scale.resize(self.system.dim(), 0.0);
        for i in 0..self.system.blocks() {
            let d = self.system.diagonal(i);
            for j in 0..b {
                self.scale[i * b + j] = d[(j, j)].max(min).min(max);
            }
        }
    }
}

fn indeterminant(e: super::block_tridiagonal::NotPositiveDefinite, dof: usize) -> SolverError {
    let (key, joint) = if e.row < dof {
        ('x', e.row)
    } else {
        ('v', e.row - dof)
    };
    SolverError::IndeterminantLinearSystem(format!(
        "the normal equations are singular or indefinite near variable {key}{} (joint {joint}, \
         pivot {:e}); the problem may leave a variable unconstrained",
        e.block, e.pivot
    ))
}

/// GTSAM's `checkConvergence` with `errorTol` = 0.
fn converged(settings: &SolverSettings, current: f64, new: f64) -> bool {
    if new <= 0.0 {
        return true;
    }
    let absolute = current - new;
    let relative = absolute / current;
    (settings.relative_error_tol != 0.0 && relative <= settings.relative_error_tol)
        || absolute <= settings.absolute_error_tol
}

/// `NonlinearOptimizer::defaultOptimize`: runs `iterate` (which returns the new error and
/// what steps the next iteration, and updates `iterations`) until GTSAM would stop, telling
/// `progress` after each iteration (as GTSAM's `iterationHook`); returns the iteration count.
fn outer_loop(
    settings: &SolverSettings,
    x: &mut DVector<f64>,
    initial_error: f64,
    progress: &mut dyn FnMut(&Iteration),
    mut iterate: impl FnMut(
        &mut DVector<f64>,
        &mut usize,
        f64,
    ) -> Result<(f64, StepControl), SolverError>,
) -> Result<usize, SolverError> {
    let mut iterations = 0;
    let max = settings.max_iterations as usize;
    if initial_error <= 0.0 || iterations >= max {
        return Ok(iterations);
    }
    // GPMP2's `final_iter_no_increase`: the values before each iteration, to go back to.
    let mut previous = if settings.revert_increase {
        x.clone()
    } else {
        DVector::zeros(0)
    };
    let mut new_error = initial_error;
    loop {
        let current = new_error;
        if settings.revert_increase {
            previous.copy_from(x);
        }
        let control;
        (new_error, control) = iterate(x, &mut iterations, current)?;
        progress(&Iteration {
            iteration: iterations,
            error: new_error,
            control,
        });
        if !(iterations < max && !converged(settings, current, new_error) && current.is_finite()) {
            if settings.revert_increase && new_error > current {
                x.copy_from(&previous);
            }
            return Ok(iterations);
        }
    }
}

fn levenberg_marquardt(
    graph: &mut Graph,
    ws: &mut Workspace,
    x: &mut DVector<f64>,
    initial_error: f64,
    settings: &SolverSettings,
    progress: &mut dyn FnMut(&Iteration),
    observer: &mut dyn FnMut(&Attempt),
) -> Result<usize, SolverError> {
    let mut lambda = settings.lambda_initial;
    let mut factor = settings.lambda_factor;
    outer_loop(
        settings,
        x,
        initial_error,
        progress,
        |x, iterations, error| {
            let old_linear = graph.linearize(x, &mut ws.system, &mut ws.gradient)?;
            if let Damping::Diagonal { min, max } = settings.damping {
                ws.set_diagonal_scale(min, max);
            }
            loop {
                let mut success = false;
                let mut stop = false;
                let mut new_error = f64::INFINITY;
                let mut fidelity = f64::NAN;
                let mut corrections = 0;
                // A damped system that cannot be factored is a failed try (GTSAM catches the
                // IndeterminantLinearSystemException and raises λ).
                if ws.damped_step(lambda, settings.damping, graph.dof).is_ok() {
                    let new_linear = graph.linear_error(&ws.delta);
                    let linear_change = old_linear - new_linear;
                    if linear_change >= 0.0 {
                        graph.retract_into(&mut ws.trial, x, &ws.delta);
                        if settings.restore_position_priors {
                            graph.restore_position_priors(&mut ws.trial)?;
                        }
                        // A trial error above `limit` means a change below −tolerance × error: a
                        // negative fidelity (failure) that does not stop the iteration. So once the
                        // costs evaluated so far pass it, the try has failed, and the rest of the
                        // graph need not be evaluated (most rejected tries raise the error a lot).
                        // The margin covers summing in another order than the total's. A try that
                        // may correct its step needs every residual, so it evaluates them all.
                        let limit = if settings.corrections > 0 {
                            f64::INFINITY
                        } else {
                            error * (1.0 + settings.relative_error_tol.max(0.0)) * (1.0 + 1e-9)
                        };
                        if let Some(mut trial_error) = graph.error_unless_above(&ws.trial, limit)? {
                            let measured = linear_change > f64::EPSILON * old_linear;
                            let plain_fidelity = (error - trial_error) / linear_change;
                            if settings.corrections > 0
                                && trial_error.is_finite()
                                && !(measured && plain_fidelity >= settings.correct_below_fidelity)
                            {
                                (trial_error, corrections) =
                                    correct(graph, ws, error, trial_error, settings)?;
                            }
                            new_error = trial_error;
                            let change = error - new_error;
                            if measured {
                                fidelity = change / linear_change;
                                success = fidelity > MIN_MODEL_FIDELITY;
                            }
                            if change.abs() < settings.relative_error_tol * error {
                                stop = true;
                            }
                        }
                    }
                }
                observer(&Attempt {
                    iteration: *iterations,
                    error,
                    lambda,
                    new_error,
                    fidelity,
                    corrections,
                    accepted: success,
                });
                if success {
                    lambda = match settings.lambda_policy {
                        LambdaPolicy::Fixed => lambda / settings.lambda_factor,
                        LambdaPolicy::Nielsen => {
                            factor = settings.lambda_factor;
                            lambda * (1.0f64 / 3.0).max(1.0 - (2.0 * fidelity - 1.0).powi(3))
                        }
                    }
                    .max(settings.lambda_lower_bound);
                    std::mem::swap(x, &mut ws.trial);
                    *iterations += 1;
                    return Ok((new_error, StepControl::Lambda(lambda)));
                }
                if stop {
                    return Ok((error, StepControl::Lambda(lambda)));
                }
                lambda *= factor;
                if settings.lambda_policy == LambdaPolicy::Nielsen {
                    factor *= 2.0;
                }
                if lambda >= settings.lambda_upper_bound {
                    return Ok((error, StepControl::Lambda(lambda)));
                }
            }
        },
    )
}

/// How much of a trial point's excess error (over the current error) a second-order correction
/// must remove for the next one to be tried.
const CORRECTION_PROGRESS: f64 = 0.5;

/// Second-order corrections of the trial point `ws.trial` (error `trial_error`, every residual
/// evaluated), made with the step's factorisation: c = −(H + λD)⁻¹ Σ Aᵀ(r(trial) − (r + A δ)),
/// each followed by the position priors' restoration when they are restored. Leaves the best
/// point evaluated in `ws.trial` and returns its error and the number of corrections made.
fn correct(
    graph: &mut Graph,
    ws: &mut Workspace,
    error: f64,
    trial_error: f64,
    settings: &SolverSettings,
) -> Result<(f64, u32), SolverError> {
    let mut best = trial_error;
    let mut best_at = None;
    let mut previous = trial_error;
    let mut made = 0;
    ws.best.copy_from(&ws.trial);
    while made < settings.corrections {
        graph.project_miss(&mut ws.miss);
        negate_into(ws.step.as_mut_slice(), ws.miss.as_slice());
        ws.system.solve_in_place(&mut ws.step);
        graph.retract_in_place(&mut ws.trial, &ws.step);
        if settings.restore_position_priors {
            graph.restore_position_priors(&mut ws.trial)?;
        }
        let corrected = graph.error(&ws.trial)?;
        made += 1;
        if corrected < best {
            best = corrected;
            best_at = Some(made);
            ws.best.copy_from(&ws.trial);
        }
        if !(corrected < previous - CORRECTION_PROGRESS * (previous - error).max(0.0)) {
            break;
        }
        previous = corrected;
    }
    if best_at != Some(made) {
        ws.trial.copy_from(&ws.best);
    }
    Ok((best, made))
}

/// A Gauss–Newton iteration on `x`, for [`outer_loop`].
fn gauss_newton<'a>(
    graph: &'a mut Graph,
    ws: &'a mut Workspace,
) -> impl FnMut(&mut DVector<f64>, &mut usize, f64) -> Result<(f64, StepControl), SolverError> + 'a
{
    |x: &mut DVector<f64>, iterations: &mut usize, _| {
        graph.linearize(x, &mut ws.system, &mut ws.gradient)?;
        ws.newton_step(0.0, graph.dof)?;
        graph.retract_in_place(x, &ws.delta);
        *iterations += 1;
        Ok((graph.error(x)?, StepControl::None))
    }
}

/// A dogleg iteration on `x` for [`outer_loop`], keeping the trust region from one iteration to the next.
fn dogleg<'a>(
    graph: &'a mut Graph,
    ws: &'a mut Workspace,
    delta_initial: f64,
) -> impl FnMut(&mut DVector<f64>, &mut usize, f64) -> Result<(f64, StepControl), SolverError> + 'a
{
    let mut radius = delta_initial;
    move |x: &mut DVector<f64>, iterations: &mut usize, error: f64| {
        graph.linearize(x, &mut ws.system, &mut ws.gradient)?;
        // The Gauss–Newton point, in ws.delta.
        ws.newton_step(0.0, graph.dof)?;
        // The Cauchy point −(gᵀg / gᵀHg) g.
        ws.system.multiply(&ws.gradient, &mut ws.hessian_times);
        let gg = ws.gradient.norm_squared();
        let ghg = ws.gradient.dot(&ws.hessian_times);
        ws.steepest.copy_from(&ws.gradient);
        ws.steepest *= -gg / ghg;

        let new_error = loop {
            dogleg_point(radius, &ws.steepest, &ws.delta, &mut ws.step);
            let decrease =
                model_decrease(&ws.system, &ws.gradient, &ws.step, &mut ws.hessian_times);
            graph.retract_into(&mut ws.trial, x, &ws.step);
            let new_error = graph.error(&ws.trial)?;
            let rho = if (error - new_error).abs() < 1e-15 || decrease.abs() < 1e-15 {
                0.5
            } else {
                (error - new_error) / decrease
            };
            if rho >= 0.75 {
                radius = radius.max(3.0 * ws.step.norm());
            } else if (0.0..0.25).contains(&rho) && radius > 1e-5 {
                radius *= 0.5;
            } else if rho < 0.0 || rho.is_nan() {
                // The error grew (or the step is undefined): shrink and retry, down to 1e-5,
                // then give up on this iteration with a zero step.
                if radius > 1e-5 {
                    radius *= 0.5;
                    continue;
                }
                ws.step.as_mut_slice().fill(0.0);
                break error;
            }
            break new_error;
        };
        graph.retract_in_place(x, &ws.step);
        *iterations += 1;
        Ok((new_error, StepControl::Radius(radius)))
    }
}

/// The quadratic model's decrease for `step`: −(gᵀδ + ½ δᵀHδ).
fn model_decrease(
    system: &BlockTridiagonal,
    gradient: &DVector<f64>,
    step: &DVector<f64>,
    hessian_times: &mut DVector<f64>,
) -> f64 {
    system.multiply(step, hessian_times);
    -(gradient.dot(step) + 0.5 * step.dot(hessian_times))
}

/// GTSAM's `ComputeDoglegPoint`: the steepest-descent step cut to the radius, the blend of the
/// two points on the radius, or the Gauss–Newton step, into `out`.
fn dogleg_point(
    radius: f64,
    steepest: &DVector<f64>,
    newton: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let radius_sq = radius * radius;
    let uu = steepest.norm_squared();
    let nn = newton.norm_squared();
    if radius_sq < uu {
        out.copy_from(steepest);
        *out *= (radius_sq / uu).sqrt();
    } else if radius_sq < nn {
        // τ ∈ [0, 1] with ‖(1 − τ) u + τ n‖ = radius.
        let un = steepest.dot(newton);
        let a = uu - 2.0 * un + nn;
        let b = 2.0 * (un - uu);
        let c = uu - radius_sq;
        let root = (b * b - 4.0 * a * c).sqrt();
        let tau1 = (-b + root) / (2.0 * a);
        let tau = if (0.0..=1.0).contains(&tau1) {
            tau1
        } else {
            (-b - root) / (2.0 * a)
        };
        out.copy_from(steepest);
        *out *= 1.0 - tau;
        out.axpy(tau, newton, 1.0);
    } else {
        out.copy_from(newton);
    }
}
