//! Property tests of the factors of docs/math.md §4: on random built-in robots, support states, Δt,
//! GP interpolation times, obstacle placements and fields, every factor's analytic Jacobian equals
//! the central difference of its own error — the Rust factors (`clamp::factors`) and, with the
//! `gtsam` feature, the C++ factors through the bridge (`clamp::solver::gtsam::evaluate_factors`).
//! `tests/rust_factors.rs` holds the fixed-input versions and the Rust-vs-C++ comparison.
//!
//! What proptest draws (and shrinks) is what decides where a factor is evaluated: the robot, the
//! number of intervals, Δt, the states, the τ of each interpolated obstacle factor, ε, the
//! obstacles and the grid. The factors' other constants (Qc, Φ_i, u_i, Q_i, means, limits) only
//! set the scale of smooth terms, so they come from one drawn seed through `common::Lcg`.

mod common;

use clamp::factors::{evaluate_all, Evaluation, FactorModel};
use clamp::problem::{
    Factor, GaussianPriorWorkspacePosition, GaussianProcessPriorLinear, JointLimitFactorVector,
    JointPrior, LearnedWorkspacePrior, ObstacleSdfFactor, ObstacleSdfFactorGp, Problem,
    SelfCollisionArm, StateVariable, VelocityLimitFactorVector, WorkspaceStatePrior,
};
use clamp::robot::builtin::{builtin, BUILTIN_ROBOTS};
use clamp::robot::RobotModel;
use clamp::scene::field::Field;
use clamp::trajectory::Trajectory;
use common::{balls_field, check_property, discs_field, property_config, Lcg};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use proptest::prelude::*;
use proptest::sample::Index;
use std::cell::Cell;
use std::f64::consts::PI;
use std::sync::Arc;

/// Central-difference step. The truncation error h²/6·|e'''| is below 1e-9 of the Jacobian's
/// scale here (kinematic chains of ≤ 7 joints, trilinear cells ≥ 1 cm), and the rounding error
/// of the difference quotient about 1e-16·|e|/h = 1e-10·|e|.
const H: f64 = 1e-6;

/// The allowed difference between an analytic and a numeric Jacobian entry: 1e-7 of the larger
/// of the factor's Jacobian block (w.r.t. that variable) and its error, and never below 1e-7.
/// That is ~100× the truncation and rounding bounds above, and ~1e5× below the size of a wrong
/// term (a missing ∂(J_p q̇)/∂q, a dropped interpolation block, a sign).
fn tolerance(jacobian: &DMatrix<f64>, error: &DVector<f64>) -> f64 {
    1e-7 * jacobian.amax().max(error.amax()).max(1.0)
}

/// One random obstacle: a ball (a disc for planar robots) of `radius` whose centre is that of a
/// body sphere of the robot at a support state, moved by `offset`. Placing obstacles on the
/// robot's own body is what puts the obstacle hinges in contact in most cases; a placement in
/// world coordinates would mostly miss a robot drawn at random.
#[derive(Clone, Debug)]
struct Obstacle {
    state: Index,
    sphere: Index,
    offset: [f64; 3],
    radius: f64,
}

/// The field's grid: the bounding box of the body spheres at the support states, each side moved
/// out by its margin (negative margins cut into it, so that some spheres lie outside the grid,
/// where GPMP2's rule makes their cost zero), sampled every `cell_size` metres.
#[derive(Clone, Debug)]
struct Grid {
    cell_size: f64,
    margins: [f64; 6],
}

#[derive(Clone, Debug)]
struct Case {
    robot: &'static str,
    delta_t: f64,
    positions: Vec<Vec<f64>>,
    velocities: Vec<Vec<f64>>,
    /// τ/Δt of the interpolated obstacle factor of each interval.
    tau_fractions: Vec<f64>,
    epsilon: f64,
    obstacles: Vec<Obstacle>,
    grid: Grid,
    /// Seeds the factors' constants.
    seed: u64,
}

/// The fixed-base built-ins: the workspace and self-collision factors every case carries are
/// refused on a mobile base, whose factors tests/mobile.rs checks.
fn robot_names() -> Vec<&'static str> {
    BUILTIN_ROBOTS
        .iter()
        .map(|(name, _, _)| *name)
        .filter(|name| !builtin(name).unwrap().planar_base())
        .collect()
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::sample::select(robot_names()),
        1usize..=3,
        0.01f64..1.0,
    )
        .prop_flat_map(|(robot, intervals, delta_t)| {
            let n = builtin(robot).unwrap().dof();
            // Arms: any angle over two turns either way, far outside the joint limits; point
            // robots: positions in metres.
            let range = if robot.starts_with("point") {
                1.0
            } else {
                2.0 * PI
            };
            let states = intervals + 1;
            (
                prop::collection::vec(prop::collection::vec(-range..range, n), states),
                prop::collection::vec(prop::collection::vec(-2.0f64..2.0, n), states),
                prop::collection::vec(0.05f64..0.95, intervals),
                0.0f64..0.2,
                prop::collection::vec(
                    (
                        any::<Index>(),
                        any::<Index>(),
                        prop::array::uniform3(-0.2f64..0.2),
                        0.02f64..0.25,
                    )
                        .prop_map(|(state, sphere, offset, radius)| Obstacle {
                            state,
                            sphere,
                            offset,
                            radius,
                        }),
                    1..=4,
                ),
                (0.01f64..0.08, prop::array::uniform6(-0.3f64..0.4))
                    .prop_map(|(cell_size, margins)| Grid { cell_size, margins }),
                any::<u64>(),
            )
                .prop_map(
                    move |(
                        positions,
                        velocities,
                        tau_fractions,
                        epsilon,
                        obstacles,
                        grid,
                        seed,
                    )| Case {
                        robot,
                        delta_t,
                        positions,
                        velocities,
                        tau_fractions,
                        epsilon,
                        obstacles,
                        grid,
                        seed,
                    },
                )
        })
}

fn trajectory(case: &Case) -> Trajectory {
    Trajectory::new(
        case.delta_t,
        case.positions
            .iter()
            .map(|q| DVector::from_column_slice(q))
            .collect(),
        case.velocities
            .iter()
            .map(|q| DVector::from_column_slice(q))
            .collect(),
    )
    .unwrap()
}

/// The field of `case`: the signed distance to its obstacles, sampled on its grid.
fn field(case: &Case, robot: &RobotModel) -> Field {
    let k = robot.workspace_dim();
    let centers: Vec<Vec<Vector3<f64>>> = case
        .positions
        .iter()
        .map(|q| robot.sphere_centers(q).unwrap())
        .collect();
    let balls: Vec<(Vector3<f64>, f64)> = case
        .obstacles
        .iter()
        .map(|o| {
            let at = &centers[o.state.index(centers.len())];
            (
                at[o.sphere.index(at.len())] + Vector3::from(o.offset),
                o.radius,
            )
        })
        .collect();
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for c in centers.iter().flatten() {
        lo = lo.inf(c);
        hi = hi.sup(c);
    }
    let m = &case.grid.margins;
    lo -= Vector3::new(m[0], m[1], m[2]);
    hi += Vector3::new(m[3], m[4], m[5]);
    // At least two cells per axis, and at most 60 (a WAM's reach at 1 cm would be 10⁶ nodes).
    let extent = (hi - lo).sup(&Vector3::repeat(2.0 * case.grid.cell_size));
    let cell = case.grid.cell_size.max(extent.max() / 60.0);
    let nodes = |a: usize| (extent[a] / cell).ceil() as usize + 1;
    if k == 3 {
        balls_field(&balls, lo, cell, [nodes(0), nodes(1), nodes(2)])
    } else {
        let discs: Vec<(Vector2<f64>, f64)> = balls.iter().map(|(c, r)| (c.xy(), *r)).collect();
        discs_field(&discs, lo.xy(), cell, [nodes(0), nodes(1)])
    }
}

/// A problem with every factor kind of docs/math.md §4 on every state or interval it can sit on.
fn problem(case: &Case) -> Problem {
    let robot = Arc::new(builtin(case.robot).unwrap());
    let (n, k) = (robot.dof(), robot.workspace_dim());
    let intervals = case.positions.len() - 1;
    let mut rng = Lcg::new(case.seed);
    let field = field(case, &robot);
    let mut p = Problem::for_robot(robot, intervals, case.delta_t).unwrap();
    p.set_field(Arc::new(field)).unwrap();
    let qc = rng.spd(n);
    // Self-collision on every pair of spheres two or more links apart (none on the point robots
    // and the 2-link arm).
    let spheres = p.robot().unwrap().spheres().to_vec();
    let pairs: Arc<[(usize, usize)]> = (0..spheres.len())
        .flat_map(|a| (a + 1..spheres.len()).map(move |b| (a, b)))
        .filter(|&(a, b)| spheres[a].link.abs_diff(spheres[b].link) >= 2)
        .collect();
    let mut add = |f: Factor| p.add(f).unwrap();
    for state in 0..=intervals {
        for variable in [StateVariable::Position, StateVariable::Velocity] {
            add(Factor::JointPrior(JointPrior {
                state,
                variable,
                mean: rng.vector(n, -1.0, 1.0),
                sigma: 0.01,
            }));
        }
        add(Factor::WorkspaceStatePrior(WorkspaceStatePrior {
            state,
            mean: rng.vector(2 * k, -0.5, 0.5),
            covariance: rng.spd(2 * k),
        }));
        add(Factor::GaussianPriorWorkspacePosition(
            GaussianPriorWorkspacePosition {
                state,
                target: rng.vector(k, -0.5, 0.5),
                sigma: 1e-3,
            },
        ));
        // Bands narrower than the drawn values, so that both sides of every hinge occur.
        add(Factor::JointLimitFactorVector(JointLimitFactorVector {
            state,
            lower: rng.vector(n, -2.0, -0.2),
            upper: rng.vector(n, 0.2, 2.0),
            threshold: rng.vector(n, 0.0, 0.2),
            sigma: 0.1,
        }));
        add(Factor::VelocityLimitFactorVector(
            VelocityLimitFactorVector {
                state,
                limit: rng.vector(n, 0.3, 1.5),
                threshold: rng.vector(n, 0.0, 0.2),
                sigma: 0.1,
            },
        ));
        add(Factor::ObstacleSdfFactor(ObstacleSdfFactor {
            state,
            epsilon: case.epsilon,
            cost_sigma: 0.05,
        }));
        if !pairs.is_empty() {
            add(Factor::SelfCollisionArm(SelfCollisionArm {
                state,
                pairs: pairs.clone(),
                epsilon: 0.3,
                cost_sigma: 0.05,
            }));
        }
    }
    for (from_state, fraction) in case.tau_fractions.iter().enumerate() {
        add(Factor::GaussianProcessPriorLinear(
            GaussianProcessPriorLinear {
                from_state,
                qc: qc.clone(),
            },
        ));
        add(Factor::LearnedWorkspacePrior(LearnedWorkspacePrior {
            from_state,
            phi: DMatrix::from_fn(2 * k, 2 * k, |_, _| rng.uniform(-1.0, 1.0)),
            u: rng.vector(2 * k, -0.2, 0.2),
            q: rng.spd(2 * k) * 0.01,
        }));
        add(Factor::ObstacleSdfFactorGp(ObstacleSdfFactorGp {
            from_state,
            tau: case.delta_t * fraction,
            epsilon: case.epsilon,
            cost_sigma: 0.05,
            qc: qc.clone(),
        }));
    }
    p
}

/// Where a body-sphere centre sits in the field's grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Place {
    /// In the cell whose lower node is this.
    Cell([i64; 3]),
    /// Outside the grid, where GPMP2's rule makes its error and Jacobian zero.
    Outside,
    /// Within 1e-9 of a cell of a cell face (the grid's boundary included).
    OnFace,
}

/// Per factor (None for the kinds without spheres), per sphere, where its centre is.
///
/// The field is trilinear (bilinear in 2D) per cell, so an obstacle error is smooth in q only
/// while every sphere centre stays in one cell, or outside the grid, and on one side of its
/// hinge. A central difference whose stencil straddles a cell face, the grid's boundary or a
/// hinge differentiates two pieces at once and is no test of the analytic Jacobian there; the
/// checker compares only the entries whose stencil stays on one smooth piece. A centre within
/// 1e-9 of a cell of a face counts as straddling, so that rounding differences between the Rust
/// and C++ kinematics (< 1e-12 m) cannot put the two on different pieces. Such stencils are rare
/// (H·|∂c/∂q|/cell ≲ 1e-4 of a cell on each side of each face), which the coverage checks.
type Places = Vec<Option<Vec<Place>>>;

fn sphere_places(problem: &Problem, t: &Trajectory) -> Places {
    let robot = problem.robot().unwrap();
    let field = problem.field().unwrap();
    let (origin, cell, dims) = (field.origin(), field.cell_size(), field.dims());
    let places_of = |q: &DVector<f64>| -> Vec<Place> {
        robot
            .sphere_centers(q.as_slice())
            .unwrap()
            .iter()
            .map(|c| {
                let mut id = [0i64; 3];
                let mut outside = false;
                for a in 0..dims.len() {
                    let x = (c[a] - origin[a]) / cell;
                    if (x - x.round()).abs() < 1e-9 {
                        return Place::OnFace;
                    }
                    outside |= x < 0.0 || x > (dims[a] - 1) as f64;
                    id[a] = x.floor() as i64;
                }
                if outside {
                    Place::Outside
                } else {
                    Place::Cell(id)
                }
            })
            .collect()
    };
    problem
        .factors()
        .iter()
        .map(|f| match f {
            Factor::ObstacleSdfFactor(o) => Some(places_of(&t.positions[o.state])),
            Factor::ObstacleSdfFactorGp(o) => {
                let n = problem.dof();
                let (lambda, psi) =
                    clamp::gp::interpolation(&o.qc, problem.delta_t(), o.tau).unwrap();
                let i = o.from_state;
                let q = lambda.view((0, 0), (n, n)) * &t.positions[i]
                    + lambda.view((0, n), (n, n)) * &t.velocities[i]
                    + psi.view((0, 0), (n, n)) * &t.positions[i + 1]
                    + psi.view((0, n), (n, n)) * &t.velocities[i + 1];
                Some(places_of(&q))
            }
            _ => None,
        })
        .collect()
}

/// What a run of the checker covered.
#[derive(Default)]
struct Coverage {
    /// Entries compared, and (next) those of them in rows of an obstacle sphere in contact.
    compared: Cell<usize>,
    obstacle_contacts: Cell<usize>,
    /// Entries compared in rows of a limit hinge in its active branch.
    limit_contacts: Cell<usize>,
    /// Entries compared in rows of a self-collision pair in contact.
    self_contacts: Cell<usize>,
    /// Entries skipped because their stencil straddles a non-differentiable point.
    straddling: Cell<usize>,
}

impl Coverage {
    fn add(cell: &Cell<usize>, n: usize) {
        cell.set(cell.get() + n);
    }

    fn assert_meaningful(&self, what: &str) {
        let (compared, straddling) = (self.compared.get(), self.straddling.get());
        eprintln!(
            "{what}: {compared} Jacobian entries compared ({} in obstacle contact, {} on active \
             limit hinges, {} in self-collision), {straddling} straddling a non-differentiable \
             point",
            self.obstacle_contacts.get(),
            self.limit_contacts.get(),
            self.self_contacts.get()
        );
        // The steering must not hollow the property out.
        assert!(
            straddling * 100 < compared,
            "{what}: {straddling} of {compared} skipped"
        );
        assert!(
            self.obstacle_contacts.get() > 0,
            "{what}: no obstacle contact"
        );
        assert!(
            self.limit_contacts.get() > 0,
            "{what}: no active limit hinge"
        );
        assert!(
            self.self_contacts.get() > 0,
            "{what}: no self-collision pair in contact"
        );
    }
}

/// The value of trajectory variable (state, kind) as a mutable vector.
fn variable_mut(t: &mut Trajectory, state: usize, kind: StateVariable) -> &mut DVector<f64> {
    match kind {
        StateVariable::Position => &mut t.positions[state],
        StateVariable::Velocity => &mut t.velocities[state],
    }
}

/// Checks every factor's Jacobians (from `evaluate` at `t`) against central differences of the
/// errors `evaluate` gives: one trajectory coordinate is moved by ±H at a time and every factor
/// touching it is differentiated from the same two evaluations.
fn check_jacobians(
    problem: &Problem,
    t: &Trajectory,
    evaluate: &dyn Fn(&Trajectory) -> Vec<Evaluation>,
    coverage: &Coverage,
) -> Result<(), TestCaseError> {
    let base = evaluate(t);
    let base_places = sphere_places(problem, t);
    let models = FactorModel::all(&problem.context()).unwrap();
    prop_assert_eq!(base.len(), models.len());
    let hinge = |f: &Factor| {
        matches!(
            f,
            Factor::JointLimitFactorVector(_)
                | Factor::VelocityLimitFactorVector(_)
                | Factor::ObstacleSdfFactor(_)
                | Factor::ObstacleSdfFactorGp(_)
                | Factor::SelfCollisionArm(_)
        )
    };
    for state in 0..problem.num_states() {
        for kind in [StateVariable::Position, StateVariable::Velocity] {
            for j in 0..problem.dof() {
                let moved = |step: f64| {
                    let mut m = t.clone();
                    variable_mut(&mut m, state, kind)[j] += step;
                    m
                };
                let (plus, minus) = (moved(H), moved(-H));
                let (e_plus, e_minus) = (evaluate(&plus), evaluate(&minus));
                let (places_plus, places_minus) = (
                    sphere_places(problem, &plus),
                    sphere_places(problem, &minus),
                );
                for (f, model) in models.iter().enumerate() {
                    let Some(v) = model
                        .variables()
                        .iter()
                        .position(|x| x.state == state && x.kind == kind)
                    else {
                        continue;
                    };
                    let factor = &problem.factors()[f];
                    let analytic = &base[f].jacobians[v];
                    let tol = tolerance(analytic, &base[f].error);
                    for r in 0..model.dim() {
                        let active = [&base[f], &e_plus[f], &e_minus[f]].map(|e| e.error[r] != 0.0);
                        if hinge(factor) {
                            let one_piece =
                                match (&base_places[f], &places_plus[f], &places_minus[f]) {
                                    (Some(b), Some(p), Some(m)) => {
                                        b[r] != Place::OnFace && b[r] == p[r] && b[r] == m[r]
                                    }
                                    _ => true,
                                };
                            if !one_piece || active[0] != active[1] || active[0] != active[2] {
                                Coverage::add(&coverage.straddling, 1);
                                continue;
                            }
                            if active[0] {
                                match factor {
                                    Factor::ObstacleSdfFactor(_)
                                    | Factor::ObstacleSdfFactorGp(_) => {
                                        Coverage::add(&coverage.obstacle_contacts, 1)
                                    }
                                    Factor::SelfCollisionArm(_) => {
                                        Coverage::add(&coverage.self_contacts, 1)
                                    }
                                    _ => Coverage::add(&coverage.limit_contacts, 1),
                                }
                            }
                        }
                        let numeric = (e_plus[f].error[r] - e_minus[f].error[r]) / (2.0 * H);
                        let a = analytic[(r, j)];
                        Coverage::add(&coverage.compared, 1);
                        prop_assert!(
                            (a - numeric).abs() <= tol,
                            "{} (factor {f}), ∂e[{r}]/∂{kind:?}[{state}][{j}]: analytic {a}, \
                             central difference {numeric} (tolerance {tol})",
                            factor.kind()
                        );
                    }
                }
            }
        }
    }
    Ok(())
}

#[test]
fn every_rust_factor_s_jacobian_matches_central_differences_on_random_inputs() {
    let coverage = Coverage::default();
    check_property(
        "every_rust_factor_s_jacobian_matches_central_differences_on_random_inputs",
        property_config(64, file!()),
        case(),
        |case| {
            let problem = problem(&case);
            let evaluate = |t: &Trajectory| evaluate_all(&problem.context(), t).unwrap();
            check_jacobians(&problem, &trajectory(&case), &evaluate, &coverage)
        },
    );
    coverage.assert_meaningful("Rust factors");
}

#[cfg(feature = "gtsam")]
#[test]
fn every_cpp_factor_s_jacobian_matches_central_differences_on_random_inputs() {
    let coverage = Coverage::default();
    check_property(
        "every_cpp_factor_s_jacobian_matches_central_differences_on_random_inputs",
        property_config(48, file!()),
        case(),
        |case| {
            let problem = problem(&case);
            let evaluate =
                |t: &Trajectory| clamp::solver::gtsam::evaluate_factors(&problem, t).unwrap();
            check_jacobians(&problem, &trajectory(&case), &evaluate, &coverage)
        },
    );
    coverage.assert_meaningful("C++ factors");
}
