//! The Rust factors (`clamp::factors`): every factor's Jacobians against central differences of
//! its error, and (feature `gtsam`) every factor's error, Jacobians and cost against the C++
//! factor's through the bridge, on random states of arms and point robots in spatial and planar
//! fields.

mod common;

use clamp::factors::{evaluate_all, FactorModel, Scratch};
use clamp::problem::{
    Factor, GaussianPriorWorkspaceOrientation, GaussianPriorWorkspacePose,
    GaussianPriorWorkspacePosition, GaussianProcessPriorLinear, JointLimitFactorVector, JointPrior,
    LearnedWorkspacePrior, ObstacleSdfFactor, ObstacleSdfFactorGp, Problem, SelfCollisionArm,
    StateVariable, VelocityLimitFactorVector, WorkspaceAxisPrior, WorkspaceStatePrior,
};
use clamp::robot::builtin::builtin;
use clamp::trajectory::Trajectory;
use common::{balls_field, central_difference, discs_field, Lcg};
use nalgebra::{DMatrix, DVector, Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use std::sync::Arc;

const INTERVALS: usize = 3;
const DT: f64 = 0.2;

/// Built-in robot `name`, or `panda`: the Franka Panda's URDF, whose tool frame
/// (panda_hand_tcp) is turned against its link frame.
fn robot_named(name: &str) -> clamp::robot::RobotModel {
    if name == "panda" {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(
            "tests/fixtures/robots/example-robot-data/robots/panda_description/urdf/panda.urdf",
        );
        let options = clamp::robot::urdf::UrdfChainOptions::default();
        return clamp::robot::urdf::load_urdf(&path, &options).unwrap();
    }
    builtin(name).unwrap()
}

/// A random rotation (a random rotation vector of norm below 2.5 rad).
fn random_rotation(rng: &mut Lcg) -> UnitQuaternion<f64> {
    let v = rng.vector(3, -1.0, 1.0);
    UnitQuaternion::from_scaled_axis(Vector3::new(v[0], v[1], v[2]) * 1.4)
}

/// A problem with every factor kind of docs/math.md §4 for built-in robot `name`.
fn every_factor(name: &str, rng: &mut Lcg) -> Problem {
    let robot = Arc::new(robot_named(name));
    let (n, k) = (robot.dof(), robot.workspace_dim());
    let robot_spheres = robot.spheres().to_vec();
    // Grids that cover only part of the robots' reach, so that some spheres fall outside.
    let field = if k == 3 {
        balls_field(
            &[(Vector3::new(0.3, 0.1, 0.35), 0.25)],
            Vector3::new(-0.3, -0.7, -0.3),
            0.05,
            [27, 29, 27],
        )
    } else {
        discs_field(
            &[(Vector2::new(0.3, 0.2), 0.25)],
            Vector2::new(-0.6, -0.9),
            0.05,
            [29, 31],
        )
    };
    let mut p = Problem::for_robot(robot, INTERVALS, DT).unwrap();
    p.set_field(Arc::new(field)).unwrap();
    // Tiny covariances on the point robots: GTSAM's "smart" noise constructor would take them
    // for diagonal (every off-diagonal entry within 1e-9 of zero), which the C++ factors must not.
    let scale = if name.starts_with("point") { 1e-9 } else { 1.0 };
    let qc = rng.spd(n) * scale;
    let mut add = |f: Factor| p.add(f).unwrap();
    for (state, variable) in [
        (0, StateVariable::Position),
        (INTERVALS, StateVariable::Velocity),
    ] {
        add(Factor::JointPrior(JointPrior {
            state,
            variable,
            mean: rng.vector(n, -1.0, 1.0),
            sigma: 0.01,
        }));
    }
    for i in 0..INTERVALS {
        add(Factor::GaussianProcessPriorLinear(
            GaussianProcessPriorLinear {
                from_state: i,
                qc: qc.clone(),
            },
        ));
        add(Factor::LearnedWorkspacePrior(LearnedWorkspacePrior {
            from_state: i,
            phi: DMatrix::from_fn(2 * k, 2 * k, |_, _| rng.uniform(-1.0, 1.0)),
            u: rng.vector(2 * k, -0.2, 0.2),
            q: rng.spd(2 * k) * (0.01 * scale),
        }));
        add(Factor::ObstacleSdfFactorGp(ObstacleSdfFactorGp {
            from_state: i,
            tau: DT * rng.uniform(0.1, 0.9),
            epsilon: 0.1,
            cost_sigma: 0.05,
            qc: qc.clone(),
        }));
    }
    add(Factor::WorkspaceStatePrior(WorkspaceStatePrior {
        state: 0,
        mean: rng.vector(2 * k, -0.5, 0.5),
        covariance: rng.spd(2 * k) * (0.1 * scale),
    }));
    add(Factor::GaussianPriorWorkspacePosition(
        GaussianPriorWorkspacePosition {
            state: INTERVALS,
            target: rng.vector(k, -0.5, 0.5),
            sigma: 1e-3,
        },
    ));
    if k == 3 {
        // The tool-frame factors; their targets are random, so the errors are large rotations.
        add(Factor::GaussianPriorWorkspaceOrientation(
            GaussianPriorWorkspaceOrientation {
                state: 1,
                target: random_rotation(rng),
                sigma: 0.02,
            },
        ));
        let t = rng.vector(3, -0.6, 0.6);
        add(Factor::GaussianPriorWorkspacePose(
            GaussianPriorWorkspacePose {
                state: 2,
                target: Isometry3::from_parts(
                    Translation3::new(t[0], t[1], t[2]),
                    random_rotation(rng),
                ),
                sigmas: [0.02, 0.03, 0.04, 1e-3, 2e-3, 3e-3],
            },
        ));
        let (a, b) = (rng.vector(3, -1.0, 1.0), rng.vector(3, -1.0, 1.0));
        add(Factor::WorkspaceAxisPrior(WorkspaceAxisPrior {
            state: INTERVALS,
            tool_axis: Vector3::new(a[0], a[1], a[2]).normalize(),
            world_axis: Vector3::new(b[0], b[1], b[2]).normalize(),
            sigma: 0.05,
        }));
    }
    for state in 0..=INTERVALS {
        // Limits narrower than the sampled values, so every hinge branch occurs.
        add(Factor::JointLimitFactorVector(JointLimitFactorVector {
            state,
            lower: rng.vector(n, -1.2, -0.4),
            upper: rng.vector(n, 0.4, 1.2),
            threshold: rng.vector(n, 0.0, 0.2),
            sigma: 0.1,
        }));
        add(Factor::VelocityLimitFactorVector(
            VelocityLimitFactorVector {
                state,
                limit: rng.vector(n, 0.5, 1.5),
                threshold: rng.vector(n, 0.0, 0.2),
                sigma: 0.1,
            },
        ));
        add(Factor::ObstacleSdfFactor(ObstacleSdfFactor {
            state,
            epsilon: 0.1,
            cost_sigma: 0.05,
        }));
    }
    // Every pair of spheres on links two or more apart, with an ε large enough for random
    // configurations to bring some into contact (robots with no such pair get no factor).
    let spheres = robot_spheres.len();
    let pairs: Vec<(usize, usize)> = (0..spheres)
        .flat_map(|a| (a + 1..spheres).map(move |b| (a, b)))
        .filter(|&(a, b)| robot_spheres[a].link.abs_diff(robot_spheres[b].link) >= 2)
        .collect();
    if !pairs.is_empty() {
        for state in [0, INTERVALS] {
            add(Factor::SelfCollisionArm(SelfCollisionArm {
                state,
                pairs: pairs.clone().into(),
                epsilon: 0.3,
                cost_sigma: 0.05,
            }));
        }
    }
    p
}

fn random_trajectory(p: &Problem, rng: &mut Lcg) -> Trajectory {
    let n = p.dof();
    let states = p.num_states();
    Trajectory::new(
        p.delta_t(),
        (0..states).map(|_| rng.vector(n, -1.5, 1.5)).collect(),
        (0..states).map(|_| rng.vector(n, -2.0, 2.0)).collect(),
    )
    .unwrap()
}

const ROBOTS: [&str; 7] = [
    "wam",
    "panda",
    "jaco2",
    "planar-2link",
    "planar-3link",
    "point2d",
    "point3d",
];

/// The value of variable `v` (key order) of `factor` in `t`, as a vector.
fn variable(t: &Trajectory, model: &FactorModel, v: usize) -> DVector<f64> {
    let var = model.variables()[v];
    match var.kind {
        StateVariable::Position => t.positions[var.state].clone(),
        StateVariable::Velocity => t.velocities[var.state].clone(),
    }
}

#[test]
fn every_rust_factor_s_jacobians_match_central_differences() {
    let mut rng = Lcg::new(11);
    let mut active_obstacles = 0;
    let mut active_self = 0;
    for name in ROBOTS {
        let problem = every_factor(name, &mut rng);
        let scratch = std::cell::RefCell::new(Scratch::new(&problem.context()));
        for _ in 0..3 {
            let t = random_trajectory(&problem, &mut rng);
            let evaluations = evaluate_all(&problem.context(), &t).unwrap();
            for (index, eval) in evaluations.iter().enumerate() {
                let model = FactorModel::new(&problem.context(), index).unwrap();
                if model.kind().starts_with("Obstacle") {
                    active_obstacles += eval.error.iter().filter(|e| **e > 0.0).count();
                }
                if model.kind() == "SelfCollisionArm" {
                    active_self += eval.error.iter().filter(|e| **e > 0.0).count();
                }
                let values: Vec<DVector<f64>> = (0..model.variables().len())
                    .map(|v| variable(&t, &model, v))
                    .collect();
                for v in 0..values.len() {
                    let numeric = central_difference(
                        |x| {
                            let mut vals = values.clone();
                            vals[v] = x.clone();
                            let slices: Vec<&[f64]> = vals.iter().map(|x| x.as_slice()).collect();
                            let mut e = DVector::zeros(model.dim());
                            model
                                .evaluate(&slices, &mut e, None, &mut scratch.borrow_mut())
                                .unwrap();
                            e
                        },
                        &values[v],
                        1e-6,
                    );
                    let analytic = &eval.jacobians[v];
                    let worst = (analytic - &numeric).amax();
                    assert!(
                        worst < 1e-6 * analytic.amax().max(1.0),
                        "{name}, factor {index} ({}), variable {v}: Jacobian off by {worst}\n\
                         analytic {analytic}numeric {numeric}",
                        model.kind()
                    );
                }
            }
        }
    }
    // The obstacle hinges must actually have been exercised.
    assert!(
        active_obstacles > 20,
        "{active_obstacles} active obstacle errors"
    );
    assert!(
        active_self > 20,
        "{active_self} active self-collision errors"
    );
}

#[test]
fn an_obstacle_factor_s_memo_changes_no_error_or_jacobian() {
    // A walk of small steps (where remembered bounds spare most queries) and occasional jumps
    // (where they must not), each evaluated with one memo kept across the walk and without;
    // every point is then evaluated again with Jacobians (as an optimiser linearises at the
    // trial point it accepted), where the memo answers from its last evaluation.
    let mut rng = Lcg::new(21);
    for name in ROBOTS {
        let problem = every_factor(name, &mut rng);
        let mut scratch = Scratch::new(&problem.context());
        let mut t = random_trajectory(&problem, &mut rng);
        let models: Vec<FactorModel> = FactorModel::all(&problem.context())
            .unwrap()
            .into_iter()
            .filter(|m| m.kind().starts_with("Obstacle"))
            .collect();
        let mut memos: Vec<_> = models.iter().map(|m| m.memo()).collect();
        for step in 0..60 {
            let size = if step % 10 == 9 { 0.5 } else { 1e-3 };
            for q in t.positions.iter_mut().chain(t.velocities.iter_mut()) {
                *q += rng.vector(q.len(), -size, size);
            }
            for (model, memo) in models.iter().zip(&mut memos) {
                let values: Vec<DVector<f64>> = (0..model.variables().len())
                    .map(|v| variable(&t, model, v))
                    .collect();
                let slices: Vec<&[f64]> = values.iter().map(|x| x.as_slice()).collect();
                let n = problem.dof();
                let mut evaluate = |memo: Option<&mut clamp::factors::Memo>,
                                    with_jacobians: bool| {
                    let mut e = DVector::zeros(model.dim());
                    let mut j = vec![DMatrix::zeros(model.dim(), n); slices.len()];
                    let jac = with_jacobians.then_some(&mut j[..]);
                    match memo {
                        Some(memo) => model
                            .evaluate_with_memo(&slices, &mut e, jac, &mut scratch, memo)
                            .unwrap(),
                        None => model.evaluate(&slices, &mut e, jac, &mut scratch).unwrap(),
                    }
                    (e, j)
                };
                let with_jacobians = step % 3 == 0;
                let remembered = evaluate(Some(&mut *memo), with_jacobians);
                let fresh = evaluate(None, with_jacobians);
                assert_eq!(remembered, fresh, "{name}, step {step}, {}", model.kind());
                let again = evaluate(Some(&mut *memo), true);
                let fresh = evaluate(None, true);
                assert_eq!(again, fresh, "{name}, step {step} again, {}", model.kind());
            }
        }
    }
}

#[test]
fn obstacle_spheres_outside_the_grid_cost_nothing() {
    let mut rng = Lcg::new(3);
    let problem = every_factor("wam", &mut rng);
    // Far outside the 1.3 m grid: every sphere is out of range.
    let t = random_trajectory(&problem, &mut rng);
    let robot = problem.robot().unwrap();
    let far = clamp::robot::RobotModel::new(
        "far",
        nalgebra::Isometry3::translation(10.0, 0.0, 0.0) * *robot.base(),
        robot.joints().to_vec(),
        robot.spheres().to_vec(),
        robot.end_effector().clone(),
        None,
        3,
    )
    .unwrap();
    let mut moved = Problem::for_robot(Arc::new(far), INTERVALS, DT).unwrap();
    moved.set_field(problem.field().unwrap().clone()).unwrap();
    for f in problem.factors() {
        if matches!(
            f,
            Factor::ObstacleSdfFactor(_) | Factor::ObstacleSdfFactorGp(_)
        ) {
            moved.add(f.clone()).unwrap();
        }
    }
    for eval in evaluate_all(&moved.context(), &t).unwrap() {
        assert_eq!(eval.cost, 0.0);
        assert!(eval.jacobians.iter().all(|j| j.amax() == 0.0));
    }
}

#[test]
fn mismatched_buffers_are_errors_not_panics() {
    let mut rng = Lcg::new(5);
    let problem = every_factor("point2d", &mut rng);
    let model = FactorModel::new(&problem.context(), 2).unwrap();
    let mut scratch = Scratch::new(&problem.context());
    let q = [0.0, 0.0];
    let mut e = DVector::zeros(model.dim());
    let err = model
        .evaluate(&[&q[..]], &mut e, None, &mut scratch)
        .unwrap_err();
    assert!(
        err.to_string().contains("values given for 4 variables"),
        "{err}"
    );
    let short = [0.0];
    let err = model
        .evaluate(
            &[&q[..], &q[..], &short[..], &q[..]],
            &mut e,
            None,
            &mut scratch,
        )
        .unwrap_err();
    assert!(err.to_string().contains("expected 2"), "{err}");
    assert!(FactorModel::new(&problem.context(), 999).is_err());
}

#[cfg(feature = "gtsam")]
#[test]
fn every_rust_factor_equals_the_cpp_factor() {
    let mut rng = Lcg::new(29);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
    let mut compared = std::collections::BTreeSet::new();
    for name in ROBOTS {
        let problem = every_factor(name, &mut rng);
        for _ in 0..3 {
            let t = random_trajectory(&problem, &mut rng);
            let rust = evaluate_all(&problem.context(), &t).unwrap();
            let cpp = clamp::solver::gtsam::evaluate_factors(&problem, &t).unwrap();
            assert_eq!(rust.len(), cpp.len());
            for (index, (r, c)) in rust.iter().zip(&cpp).enumerate() {
                let kind = problem.factors()[index].kind();
                compared.insert(kind);
                let what = format!("{name}, factor {index} ({kind})");
                assert_eq!(r.error.len(), c.error.len(), "{what}");
                for (a, b) in r.error.iter().zip(c.error.iter()) {
                    assert!(
                        close(*a, *b),
                        "{what}: error {} vs C++ {}",
                        r.error,
                        c.error
                    );
                }
                assert!(
                    close(r.cost, c.cost),
                    "{what}: cost {} vs {}",
                    r.cost,
                    c.cost
                );
                assert_eq!(r.jacobians.len(), c.jacobians.len(), "{what}");
                for (v, (a, b)) in r.jacobians.iter().zip(&c.jacobians).enumerate() {
                    assert_eq!(a.shape(), b.shape(), "{what}, variable {v}");
                    assert!(
                        a.iter().zip(b.iter()).all(|(x, y)| close(*x, *y)),
                        "{what}, variable {v}: {a} vs C++ {b}"
                    );
                }
            }
        }
    }
    assert_eq!(compared.len(), 14, "{compared:?}");
}
