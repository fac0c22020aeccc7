//! Mobile robots (docs/mobile.md): GPMP2's planar base and mobile arm as chains whose base is a
//! Pose2. Their factors' Jacobians against central differences along GTSAM's retraction, the
//! free-space plans against the cubic they must be, GPMP2's MobileBase and MobileArm example
//! set-ups on MobileMap1 planned collision-free and checked, and (feature `gtsam`) every factor
//! against its C++ twin and the two backends against each other.

mod common;

use clamp::environment::Environment;
use clamp::factors::mobile::{GaussianProcessPriorPose2Vector, VehicleDynamicsFactorPose2Vector};
use clamp::factors::{FactorModel, Scratch};
use clamp::plan::{Plan, Planner};
use clamp::problem::planning::Boundary;
use clamp::problem::{
    Factor, GaussianPriorWorkspacePosition, GaussianProcessPriorLinear, JointLimitFactorVector,
    JointPrior, LearnedWorkspacePrior, ObstacleSdfFactor, ObstacleSdfFactorGp, Problem,
    SelfCollisionArm, StateVariable, VelocityLimitFactorVector, WorkspaceStatePrior,
};
use clamp::robot::builtin::builtin;
use clamp::robot::mobile::{self, body_to_world, world_to_body};
use clamp::robot::pose2::wrap_angle;
use clamp::scene::datasets::Dataset;
use clamp::solver::Backend;
use clamp::trajectory::Trajectory;
use common::{balls_field, discs_field, Lcg};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

const MOBILE_ROBOTS: [&str; 3] = ["mobile-base", "mobile-2link", "mobile-2link-large"];

/// Every factor a mobile robot takes, on a short problem whose field puts obstacles where the
/// random states below reach them.
fn every_mobile_factor(name: &str, planar: bool) -> Problem {
    let r = builtin(name).unwrap();
    // The built-in mobile robots are planar; in a 3D field the same chain moves in 3D, its
    // spheres at z = 0.
    let robot = if planar {
        r
    } else {
        clamp::robot::RobotModel::new(
            r.name(),
            *r.base(),
            r.joints().to_vec(),
            r.spheres().to_vec(),
            r.end_effector().clone(),
            None,
            3,
        )
        .unwrap()
        .with_planar_base()
        .unwrap()
    };
    let n = robot.dof();
    let (intervals, dt) = (3, 0.4);
    let mut p = Problem::for_robot(Arc::new(robot), intervals, dt).unwrap();
    let field = if planar {
        discs_field(
            &[
                (Vector2::new(0.3, 0.2), 0.4),
                (Vector2::new(-0.8, -0.6), 0.3),
            ],
            Vector2::new(-2.0, -2.0),
            0.05,
            [80, 80],
        )
    } else {
        balls_field(
            &[(Vector3::new(0.3, 0.2, 0.0), 0.4)],
            Vector3::new(-2.0123, -2.0123, -0.6123),
            0.05,
            [80, 80, 24],
        )
    };
    p.set_field(Arc::new(field)).unwrap();
    let qc = {
        let mut rng = Lcg::new(5);
        rng.spd(n)
    };
    for state in 0..=intervals {
        for variable in [StateVariable::Position, StateVariable::Velocity] {
            p.add(Factor::JointPrior(JointPrior {
                state,
                variable,
                mean: DVector::from_fn(n, |i, _| 0.1 * i as f64 - 0.2),
                sigma: 0.1,
            }))
            .unwrap();
        }
        p.add(Factor::ObstacleSdfFactor(ObstacleSdfFactor {
            state,
            epsilon: 0.3,
            cost_sigma: 0.1,
        }))
        .unwrap();
        p.add(Factor::VehicleDynamicsFactorPose2Vector(
            VehicleDynamicsFactorPose2Vector {
                state,
                cost_sigma: 0.01,
            },
        ))
        .unwrap();
        // The arm's joints limited (the base's x, y, θ never are), the body twist's speeds too.
        let arm_limit =
            |v: f64| DVector::from_fn(n, |j, _| if j < 3 { v * f64::INFINITY } else { v });
        p.add(Factor::JointLimitFactorVector(JointLimitFactorVector {
            state,
            lower: arm_limit(-0.5),
            upper: arm_limit(0.5),
            threshold: DVector::from_element(n, 0.05),
            sigma: 0.01,
        }))
        .unwrap();
        p.add(Factor::VelocityLimitFactorVector(
            VelocityLimitFactorVector {
                state,
                limit: DVector::from_element(n, 0.8),
                threshold: DVector::from_element(n, 0.05),
                sigma: 0.01,
            },
        ))
        .unwrap();
    }
    // The end effector's factors, through the adapter from (q, dq/dt) to (Pose2Vector, twist).
    let k = p.robot().unwrap().workspace_dim();
    let mut wrng = Lcg::new(7);
    for state in 0..=intervals {
        p.add(Factor::WorkspaceStatePrior(WorkspaceStatePrior {
            state,
            mean: wrng.vector(2 * k, -0.5, 0.5),
            covariance: wrng.spd(2 * k),
        }))
        .unwrap();
        p.add(Factor::GaussianPriorWorkspacePosition(
            GaussianPriorWorkspacePosition {
                state,
                target: wrng.vector(k, -0.5, 0.5),
                sigma: 0.1,
            },
        ))
        .unwrap();
    }
    for from_state in 0..intervals {
        p.add(Factor::LearnedWorkspacePrior(LearnedWorkspacePrior {
            from_state,
            phi: DMatrix::from_fn(2 * k, 2 * k, |_, _| wrng.uniform(-1.0, 1.0)),
            u: wrng.vector(2 * k, -0.2, 0.2),
            q: wrng.spd(2 * k),
        }))
        .unwrap();
    }
    let spheres = p.robot().unwrap().spheres().to_vec();
    let pairs: Arc<[(usize, usize)]> = (0..spheres.len())
        .flat_map(|a| (a + 1..spheres.len()).map(move |b| (a, b)))
        .filter(|&(a, b)| spheres[a].link.abs_diff(spheres[b].link) >= 2)
        .collect();
    if !pairs.is_empty() {
        for state in 0..=intervals {
            p.add(Factor::SelfCollisionArm(SelfCollisionArm {
                state,
                pairs: pairs.clone(),
                epsilon: 0.3,
                cost_sigma: 0.05,
            }))
            .unwrap();
        }
    }
    for from_state in 0..intervals {
        p.add(Factor::GaussianProcessPriorPose2Vector(
            GaussianProcessPriorPose2Vector {
                from_state,
                qc: qc.clone(),
            },
        ))
        .unwrap();
        for tau in [0.1, 0.25] {
            p.add(Factor::ObstacleSdfFactorGp(ObstacleSdfFactorGp {
                from_state,
                tau,
                epsilon: 0.3,
                cost_sigma: 0.1,
                qc: qc.clone(),
            }))
            .unwrap();
        }
    }
    p
}

/// Random solver variables: base poses anywhere in the field with any heading (±π included),
/// body twists and arm states.
fn random_variables(p: &Problem, rng: &mut Lcg) -> Trajectory {
    let n = p.dof();
    let states = p.num_states();
    let position = |rng: &mut Lcg| {
        let mut q = rng.vector(n, -1.2, 1.2);
        // Up to a milliradian from ±π, where Log(p₁⁻¹p₂) may jump by 2π.
        q[2] = rng.uniform(-std::f64::consts::PI + 1e-3, std::f64::consts::PI - 1e-3);
        q
    };
    Trajectory::new(
        p.delta_t(),
        (0..states).map(|_| position(rng)).collect(),
        (0..states).map(|_| rng.vector(n, -1.5, 1.5)).collect(),
    )
    .unwrap()
}

#[test]
fn every_mobile_factor_s_jacobians_match_central_differences_along_the_retraction() {
    let mut rng = Lcg::new(3);
    let mut active = 0;
    let h = 1e-6;
    for (name, planar) in MOBILE_ROBOTS.iter().flat_map(|n| [(*n, true), (*n, false)]) {
        let problem = every_mobile_factor(name, planar);
        let context = problem.context();
        let mut scratch = Scratch::new(&context);
        let n = problem.dof();
        for _ in 0..4 {
            let t = random_variables(&problem, &mut rng);
            for index in 0..problem.factors().len() {
                let model = FactorModel::new(&context, index).unwrap();
                let values: Vec<DVector<f64>> = model
                    .variables()
                    .iter()
                    .map(|v| match v.kind {
                        StateVariable::Position => t.positions[v.state].clone(),
                        StateVariable::Velocity => t.velocities[v.state].clone(),
                    })
                    .collect();
                let slices: Vec<&[f64]> = values.iter().map(|x| x.as_slice()).collect();
                let mut error = DVector::zeros(model.dim());
                let mut jacobians = vec![DMatrix::zeros(model.dim(), n); values.len()];
                model
                    .evaluate(&slices, &mut error, Some(&mut jacobians), &mut scratch)
                    .unwrap();
                if model.kind().starts_with("Obstacle") {
                    active += error.iter().filter(|e| **e > 0.0).count();
                }
                for (v, var) in model.variables().iter().enumerate() {
                    let mut numeric = DMatrix::zeros(model.dim(), n);
                    for j in 0..n {
                        let at = |step: f64, scratch: &mut Scratch| {
                            let mut vals = values.clone();
                            let mut delta = vec![0.0; n];
                            delta[j] = step;
                            match var.kind {
                                StateVariable::Position => {
                                    mobile::retract(vals[v].as_mut_slice(), &delta)
                                }
                                StateVariable::Velocity => vals[v][j] += step,
                            }
                            let slices: Vec<&[f64]> = vals.iter().map(|x| x.as_slice()).collect();
                            let mut e = DVector::zeros(model.dim());
                            model.evaluate(&slices, &mut e, None, scratch).unwrap();
                            e
                        };
                        let column = (at(h, &mut scratch) - at(-h, &mut scratch)) / (2.0 * h);
                        numeric.set_column(j, &column);
                    }
                    // The position prior's Jacobian is GTSAM's I, exact only at the mean.
                    if model.kind() == "PriorFactorConf" {
                        continue;
                    }
                    let worst = (&jacobians[v] - &numeric).amax();
                    assert!(
                        worst < 1e-6 * jacobians[v].amax().max(1.0),
                        "{name} ({}), factor {index} ({}), variable {v}: off by {worst}\n\
                         analytic {}numeric {numeric}difference {}",
                        if planar { "planar" } else { "3D" },
                        model.kind(),
                        jacobians[v],
                        &jacobians[v] - &numeric
                    );
                }
            }
        }
    }
    assert!(active > 50, "{active} active obstacle errors");
}

#[test]
fn body_twists_and_world_rates_convert_both_ways() {
    let mut v = [0.3, -0.2, 0.7, 0.1];
    world_to_body(2.5, &mut v);
    body_to_world(2.5, &mut v);
    assert!((v[0] - 0.3).abs() < 1e-15 && (v[1] + 0.2).abs() < 1e-15);
    // Facing +y, driving forwards is moving along world y.
    let mut forward = [1.0, 0.0, 0.0];
    body_to_world(FRAC_PI_2, &mut forward);
    assert!(forward[0].abs() < 1e-15 && (forward[1] - 1.0).abs() < 1e-15);
}

#[test]
fn the_built_in_mobile_robots_mirror_gpmp2_s_and_wrong_bases_are_refused() {
    for name in MOBILE_ROBOTS {
        let r = builtin(name).unwrap();
        assert!(r.planar_base(), "{name}");
        assert_eq!(&r.joints()[2].name, "base_theta");
    }
    let base = builtin("mobile-2link").unwrap();
    assert_eq!(base.dof(), 5);
    assert_eq!(base.spheres().len(), 10);
    // GPMP2's sphere 0 of link 0 is the base's, 0.1 m behind its centre.
    let centers = base
        .sphere_centers(&[1.0, 2.0, FRAC_PI_2, 0.0, 0.0])
        .unwrap();
    assert!((centers[0] - Vector3::new(1.0, 1.9, 0.0)).norm() < 1e-12);
    // The arm's tip: two 0.3 m links straight along the base's heading.
    let tip = centers.last().unwrap();
    assert!((tip - Vector3::new(1.0, 2.6, 0.0)).norm() < 1e-12, "{tip}");
    // A planar arm is not a mobile base: its first joint turns, it does not slide.
    let err = builtin("planar-3link")
        .unwrap()
        .with_planar_base()
        .unwrap_err();
    assert!(err.to_string().contains("planar mobile base"), "{err}");
}

#[test]
fn factors_without_a_mobile_form_are_refused_with_a_reason() {
    let robot = Arc::new(builtin("mobile-2link").unwrap());
    let mut p = Problem::for_robot(robot, 2, 0.5).unwrap();
    let err = p
        .add(Factor::GaussianProcessPriorLinear(
            GaussianProcessPriorLinear {
                from_state: 0,
                qc: DMatrix::identity(5, 5),
            },
        ))
        .unwrap_err();
    assert!(
        err.to_string().contains("GaussianProcessPriorPose2Vector"),
        "{err}"
    );
    // The base's pose is a Pose2, not three joints with ranges.
    let mut limits = DVector::from_element(5, 1.0);
    let err = p
        .add(Factor::JointLimitFactorVector(JointLimitFactorVector {
            state: 0,
            lower: -limits.clone(),
            upper: limits.clone(),
            threshold: DVector::from_element(5, 0.01),
            sigma: 0.01,
        }))
        .unwrap_err();
    assert!(err.to_string().contains("take no position limits"), "{err}");
    limits.rows_mut(0, 3).fill(f64::INFINITY);
    p.add(Factor::JointLimitFactorVector(JointLimitFactorVector {
        state: 0,
        lower: -limits.clone(),
        upper: limits,
        threshold: DVector::from_element(5, 0.01),
        sigma: 0.01,
    }))
    .unwrap();
    let mut fixed = Problem::for_robot(Arc::new(builtin("planar-2link").unwrap()), 2, 0.5).unwrap();
    let err = fixed
        .add(Factor::VehicleDynamicsFactorPose2Vector(
            VehicleDynamicsFactorPose2Vector {
                state: 0,
                cost_sigma: 0.001,
            },
        ))
        .unwrap_err();
    assert!(err.to_string().contains("planar mobile base"), "{err}");
}

fn backends() -> Vec<Backend> {
    if cfg!(feature = "gtsam") {
        vec![Backend::Rust, Backend::Gtsam]
    } else {
        vec![Backend::Rust]
    }
}

fn conf(v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(v)
}

/// A plan of `robot` from `start` to `goal` at rest, GPMP2's planner settings with `edit`.
fn plan(
    robot: &str,
    environment: Option<&Environment>,
    start: &[f64],
    goal: &[f64],
    backend: Backend,
    edit: impl FnOnce(&mut Planner),
) -> Plan {
    let mut planner = Planner::new(Some(Arc::new(builtin(robot).unwrap())));
    planner.environment = environment;
    edit(&mut planner);
    planner
        .run(
            &Boundary::at_rest(conf(start)),
            &Boundary::at_rest(conf(goal)),
            backend,
            false,
        )
        .unwrap()
}

#[test]
fn in_free_space_the_base_drives_the_minimum_acceleration_cubic_along_its_heading() {
    // Rest to rest along the heading, 2 m in 2 s: the Lie prior's optimum is the linear one's,
    // x(s) = 2 (3s² − 2s³) along the heading, no sideways motion, no turn; at θ0 = π/3 the
    // motion runs along (cos, sin)(π/3), which exercises the body/world conversions.
    for backend in backends() {
        for heading in [0.0, std::f64::consts::FRAC_PI_3, -3.0] {
            let (c, s) = (heading.cos(), heading.sin());
            let start = [0.5, -0.5, heading];
            let goal = [0.5 + 2.0 * c, -0.5 + 2.0 * s, heading];
            let p = plan("mobile-base", None, &start, &goal, backend, |planner| {
                planner.settings.total_time = 2.0;
                planner.settings.total_step = 10;
            });
            let t = &p.solution.trajectory;
            for (i, (q, qd)) in t.positions.iter().zip(&t.velocities).enumerate() {
                let s_ = i as f64 / 10.0;
                let along = 2.0 * (3.0 * s_ * s_ - 2.0 * s_.powi(3));
                let speed = 2.0 * 6.0 * s_ * (1.0 - s_) / 2.0;
                let expected = [0.5 + along * c, -0.5 + along * s, heading];
                for j in 0..2 {
                    assert!(
                        (q[j] - expected[j]).abs() < 1e-5,
                        "{backend:?} θ0 {heading}: state {i} q {q} vs {expected:?}"
                    );
                }
                assert!(wrap_angle(q[2] - heading).abs() < 1e-5, "{backend:?} {q}");
                assert!((qd[0] - speed * c).abs() < 1e-5 && (qd[1] - speed * s).abs() < 1e-5);
            }
        }
    }
}

fn mobile_map() -> Environment {
    let map = Dataset::from_name("MobileMap1").unwrap().map();
    let field = map.field(&clamp::progress::Silent).unwrap();
    Environment {
        field: Arc::new(field),
        scene: Some(map.scene()),
    }
}

/// GPMP2's MobileBaseFactorGraphExample: from (−1, 0, π/2) to (1, 0, π/2) around MobileMap1's
/// central wall in 2 s, 10 intervals, 5 checks per interval, ε 0.2, σ_obs 0.01, the vehicle
/// dynamics at σ 0.001, Dogleg.
fn mobile_base_example(
    environment: &Environment,
    backend: Backend,
    optimizer: clamp::solver::Optimizer,
) -> Plan {
    plan(
        "mobile-base",
        Some(environment),
        &[-1.0, 0.0, FRAC_PI_2],
        &[1.0, 0.0, FRAC_PI_2],
        backend,
        |p| {
            p.settings.total_time = 2.0;
            p.settings.total_step = 10;
            p.settings.obs_check_inter = 5;
            p.settings.epsilon = 0.2;
            p.settings.cost_sigma = 0.01;
            p.settings.vehicle_dynamics = Some(0.001);
            p.solver.optimizer = optimizer;
        },
    )
}

/// GPMP2's MobileArm2FactorGraphExample: the 2-link mobile arm from (−1, 0, π/2, 0, 0) to
/// (1, 0, π/2, 0, 0) in 5 s, 50 intervals, no GP checks, ε 0.1, σ_obs 0.1, vehicle dynamics.
fn mobile_arm_example(
    environment: &Environment,
    backend: Backend,
    optimizer: clamp::solver::Optimizer,
) -> Plan {
    plan(
        "mobile-2link",
        Some(environment),
        &[-1.0, 0.0, FRAC_PI_2, 0.0, 0.0],
        &[1.0, 0.0, FRAC_PI_2, 0.0, 0.0],
        backend,
        |p| {
            p.settings.total_time = 5.0;
            p.settings.total_step = 50;
            p.settings.obs_check_inter = 0;
            p.settings.epsilon = 0.1;
            p.settings.cost_sigma = 0.1;
            p.settings.vehicle_dynamics = Some(0.001);
            p.solver.optimizer = optimizer;
        },
    )
}

#[test]
fn gpmp2_s_mobile_examples_plan_around_the_wall_without_sliding_and_pass_the_check() {
    use clamp::solver::Optimizer::Dogleg;
    let environment = mobile_map();
    let scene = environment.scene.as_ref().unwrap();
    for backend in backends() {
        for (what, p) in [
            (
                "MobileBase",
                mobile_base_example(&environment, backend, Dogleg),
            ),
            (
                "MobileArm2",
                mobile_arm_example(&environment, backend, Dogleg),
            ),
        ] {
            let t = &p.solution.trajectory;
            let robot = p.problem.robot().unwrap();
            let report = clamp::check::check_trajectory(
                robot,
                t,
                Some(scene),
                None,
                &clamp::check::CheckSettings::default(),
            )
            .unwrap();
            assert_eq!(
                report.verdict,
                clamp::check::Verdict::Pass,
                "{what} {backend:?}: {:?}",
                report.reasons
            );
            // Around the wall (x = 0 is blocked for |y| < 2.5 + the base's reach).
            let crossing = t
                .positions
                .windows(2)
                .find(|w| w[0][0] < 0.0 && w[1][0] >= 0.0)
                .unwrap();
            assert!(
                crossing.iter().all(|q| q[1].abs() > 2.5),
                "{what} {backend:?}: crosses x = 0 between {} and {}",
                crossing[0],
                crossing[1]
            );
            // No sideways body velocity anywhere (σ 0.001 against speeds of metres a second).
            for (q, qd) in t.positions.iter().zip(&t.velocities) {
                let mut v = qd.clone();
                world_to_body(q[2], v.as_mut_slice());
                assert!(v[1].abs() < 0.05, "{what} {backend:?}: sideways {}", v[1]);
            }
            assert!(p.report.start_residual < 1e-3 && p.report.goal_residual.unwrap() < 1e-3);
        }
    }
}

/// The two backends' solutions of `example` with `optimizer`: the largest difference of their
/// support states, the relative difference of their final errors, and their iteration counts.
#[cfg(feature = "gtsam")]
fn backend_difference(
    example: fn(&Environment, Backend, clamp::solver::Optimizer) -> Plan,
    environment: &Environment,
    optimizer: clamp::solver::Optimizer,
) -> (f64, f64, usize, usize) {
    let rust = example(environment, Backend::Rust, optimizer).solution;
    let gtsam = example(environment, Backend::Gtsam, optimizer).solution;
    let worst = rust
        .trajectory
        .positions
        .iter()
        .zip(&gtsam.trajectory.positions)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    let relative = (rust.final_error - gtsam.final_error).abs() / gtsam.final_error;
    (worst, relative, rust.iterations, gtsam.iterations)
}

#[cfg(feature = "gtsam")]
#[test]
fn the_backends_agree_on_gpmp2_s_mobile_examples() {
    use clamp::solver::Optimizer::{Dogleg, LevenbergMarquardt};
    let environment = mobile_map();
    // LM's damping keeps the two factorisations' rounding where it is: 13 digits of the final
    // error on the base's example, measured.
    let (path, error, ir, ig) =
        backend_difference(mobile_base_example, &environment, LevenbergMarquardt);
    assert!(
        path < 1e-8 && error < 1e-10 && ir == ig,
        "MobileBase LM: {path} {error} {ir} {ig}"
    );
    // Dogleg, GPMP2's choice: its Gauss–Newton point is ill-conditioned on the base's example
    // (σ 1e-4 pose priors against σ 1e-3 dynamics), and the trust-region step turns the two
    // backends' 1e-11 difference after the first iteration into 4e-7 of the error after the
    // second; they still take the same 19 steps to the same optimum (2.2e-6 m apart, measured).
    let (path, error, ir, ig) = backend_difference(mobile_base_example, &environment, Dogleg);
    assert!(
        path < 1e-5 && error < 1e-6 && ir == ig,
        "MobileBase dogleg: {path} {error} {ir} {ig}"
    );
    let (path, error, ir, ig) = backend_difference(mobile_arm_example, &environment, Dogleg);
    assert!(
        path < 1e-8 && error < 1e-10 && ir == ig,
        "MobileArm2 dogleg: {path} {error} {ir} {ig}"
    );
}

#[cfg(feature = "gtsam")]
#[test]
fn every_mobile_factor_equals_the_cpp_factor() {
    let mut rng = Lcg::new(17);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
    for (name, planar) in MOBILE_ROBOTS.iter().flat_map(|n| [(*n, true), (*n, false)]) {
        let problem = every_mobile_factor(name, planar);
        let n = problem.dof();
        for _ in 0..3 {
            // The GP prior alone, through its own bridge function, at arbitrary values.
            let t = random_variables(&problem, &mut rng);
            let qc = rng.spd(n);
            let cpp = clamp::solver::gtsam::evaluate_gp_prior_pose2_vector(
                0.4,
                &qc,
                &t.positions[0],
                &t.velocities[0],
                &t.positions[1],
                &t.velocities[1],
            )
            .unwrap();
            let mut alone = Problem::for_robot(problem.robot().unwrap().clone(), 1, 0.4).unwrap();
            alone
                .add(Factor::GaussianProcessPriorPose2Vector(
                    GaussianProcessPriorPose2Vector { from_state: 0, qc },
                ))
                .unwrap();
            let model = FactorModel::new(&alone.context(), 0).unwrap();
            let x = [
                &t.positions[0],
                &t.velocities[0],
                &t.positions[1],
                &t.velocities[1],
            ];
            let slices: Vec<&[f64]> = x.iter().map(|v| v.as_slice()).collect();
            let mut error = DVector::zeros(2 * n);
            let mut jac = vec![DMatrix::zeros(2 * n, n); 4];
            let mut scratch = Scratch::new(&alone.context());
            model
                .evaluate(&slices, &mut error, Some(&mut jac), &mut scratch)
                .unwrap();
            assert!(
                (&error - &cpp.error).amax() < 1e-9,
                "{name}: {error} vs {}",
                cpp.error
            );
            for (a, b) in jac.iter().zip(&cpp.jacobians) {
                assert!((a - b).amax() < 1e-9, "{name}: {a} vs {b}");
            }
            // evaluate_all and evaluate_factors take dq/dt and convert it as the solvers do.
            let t = random_variables(&problem, &mut rng);
            let rust = clamp::factors::evaluate_all(&problem.context(), &t).unwrap();
            let cpp = clamp::solver::gtsam::evaluate_factors(&problem, &t).unwrap();
            for (index, (r, c)) in rust.iter().zip(&cpp).enumerate() {
                let what = format!(
                    "{name}, factor {index} ({})",
                    problem.factors()[index].kind()
                );
                assert!(
                    r.error
                        .iter()
                        .zip(c.error.iter())
                        .all(|(a, b)| close(*a, *b)),
                    "{what}: error {} vs C++ {}",
                    r.error,
                    c.error
                );
                assert!(
                    close(r.cost, c.cost),
                    "{what}: cost {} vs {}",
                    r.cost,
                    c.cost
                );
                for (v, (a, b)) in r.jacobians.iter().zip(&c.jacobians).enumerate() {
                    assert!(
                        a.iter().zip(b.iter()).all(|(x, y)| close(*x, *y)),
                        "{what}, variable {v}: {a} vs C++ {b}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_robot_file_and_a_urdf_describe_the_same_mobile_arm_as_the_built_in() {
    let builtin_arm = builtin("mobile-2link").unwrap();
    let file = r#"{"name": "my-mobile-arm", "mobile_base": true, "workspace_dim": 2,
        "dh": {"a": [0.3, 0.3], "alpha": [0, 0], "d": [0, 0]},
        "spheres": [
            {"link": "base", "center": [-0.1, 0, 0], "radius": 0.12},
            {"link": 0, "center": [0, 0, 0], "radius": 0.12},
            {"link": 0, "center": [0.1, 0, 0], "radius": 0.12},
            {"link": 1, "center": [-0.3, 0, 0], "radius": 0.05},
            {"link": 1, "center": [-0.2, 0, 0], "radius": 0.05},
            {"link": 1, "center": [-0.1, 0, 0], "radius": 0.05},
            {"link": 2, "center": [-0.3, 0, 0], "radius": 0.05},
            {"link": 2, "center": [-0.2, 0, 0], "radius": 0.05},
            {"link": "joint2", "center": [-0.1, 0, 0], "radius": 0.05},
            {"link": 2, "center": [0, 0, 0], "radius": 0.05}],
        "limits": {"lower": [-2, -2], "upper": [2, 2]}}"#;
    let from_file =
        clamp::robot::file::robot_from_json(file, std::path::Path::new("my-mobile-arm.json"))
            .unwrap();
    assert!(from_file.planar_base());
    // The base takes no position limits; the arm keeps its own.
    assert_eq!(from_file.limits().lower[..3], [f64::NEG_INFINITY; 3]);
    assert_eq!(from_file.limits().upper[3..], [2.0, 2.0]);
    let urdf = r#"<robot name="planar-mobile-arm">
        <link name="world"/><link name="base"/><link name="l1"/><link name="l2"/>
        <joint name="drive" type="planar"><parent link="world"/><child link="base"/>
            <axis xyz="0 0 1"/></joint>
        <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>
            <axis xyz="0 0 1"/></joint>
        <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
            <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/></joint>
        </robot>"#;
    let from_urdf = clamp::robot::urdf::urdf_from_str(
        urdf,
        "planar-mobile-arm.urdf",
        std::path::Path::new("."),
        &clamp::robot::urdf::UrdfChainOptions::default(),
    )
    .unwrap();
    assert!(from_urdf.planar_base());
    assert_eq!(from_urdf.dof(), 5);
    let mut rng = Lcg::new(9);
    for _ in 0..5 {
        let q = rng.vector(5, -3.0, 3.0);
        let a = builtin_arm.sphere_centers(q.as_slice()).unwrap();
        let b = from_file.sphere_centers(q.as_slice()).unwrap();
        assert!(a.iter().zip(&b).all(|(a, b)| (a - b).norm() < 1e-12), "{q}");
        // The URDF's l2 frame is the DH arm's link-1 frame end: 0.3 m out along link 1.
        let urdf_frames = from_urdf.link_poses(q.as_slice()).unwrap();
        let dh_frames = builtin_arm.link_poses(q.as_slice()).unwrap();
        let (u, d) = (
            urdf_frames[4].translation.vector,
            dh_frames[3].translation.vector,
        );
        assert!((u - d).norm() < 1e-12, "{q}: {u} vs {d}");
    }
    let elsewhere = urdf.replace(
        r#"<joint name="drive" type="planar"><parent link="world"/><child link="base"/>
            <axis xyz="0 0 1"/></joint>"#,
        r#"<joint name="drive" type="planar"><parent link="world"/><child link="base"/>
            <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/></joint>"#,
    );
    let err = clamp::robot::urdf::urdf_from_str(
        &elsewhere,
        "raised.urdf",
        std::path::Path::new("."),
        &clamp::robot::urdf::UrdfChainOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("mobile base"), "{err}");
}

#[test]
fn a_mobile_base_reproduces_a_2d_skill_as_the_gaussian_conditional_of_its_prior() {
    // The base's centre is its end effector, so its workspace state is (x, y, ẋ, ẏ): with the
    // joint-space prior made flat (Qc = 1e9), the reproduction's MAP is the learned prior's
    // Gaussian conditional on the start, as for a point robot (tests/reproduce_known_answers.rs),
    // whatever the heading does; here the heading starts at 0.3 rad and the world velocities of
    // the trajectory are what the prior describes.
    use clamp::problem::reproduction::{
        reproduction_problem, ReproductionSettings, Scenario, Start,
    };
    use clamp::solver::{Optimizer, SolverSettings};
    let skill = clamp::examples::point2d_skill(31).unwrap();
    let p0 = skill.initial_mean().rows(0, 2) + DVector::from_row_slice(&[0.03, -0.04]);
    let start = DVector::from_row_slice(&[p0[0], p0[1], 0.3]);
    let scenario = Scenario {
        start: Start::Configuration(start.clone()),
        goal: None,
        via: Vec::new(),
    };
    let settings = ReproductionSettings {
        qc: 1e9,
        ..ReproductionSettings::default()
    };
    let robot = Arc::new(builtin("mobile-base").unwrap());
    let problem = reproduction_problem(&skill, robot, None, &scenario, &settings).unwrap();
    let goal = &start + DVector::from_row_slice(&[1.0, 0.0, 0.0]);
    let initial = clamp::problem::init::pose2_vector_straight_line(
        &start,
        &goal,
        skill.num_intervals(),
        skill.delta_t(),
    )
    .unwrap();
    let mu = DVector::from_column_slice(skill.mean().as_slice());
    let k = skill.dense_covariance();
    let k_oo = DMatrix::from_fn(2, 2, |r, c| k[(r, c)]);
    let k_xo = DMatrix::from_fn(k.nrows(), 2, |r, c| k[(r, c)]);
    let conditional = &mu + &k_xo * k_oo.lu().solve(&(&p0 - mu.rows(0, 2))).unwrap();
    for backend in backends() {
        let solver_settings = SolverSettings {
            optimizer: Optimizer::LevenbergMarquardt,
            relative_error_tol: 1e-12,
            absolute_error_tol: 1e-12,
            ..SolverSettings::clamp()
        };
        let solution = clamp::solver::solve(backend, &problem, &initial, &solver_settings).unwrap();
        let t = &solution.trajectory;
        let mut worst = 0.0f64;
        for i in 0..t.num_states() {
            let want = conditional.rows(4 * i, 4);
            for d in 0..2 {
                worst = worst.max((t.positions[i][d] - want[d]).abs());
                worst = worst.max((t.velocities[i][d] - want[2 + d]).abs());
            }
        }
        assert!(
            worst < 1e-6,
            "{backend:?}: {worst} from the conditional mean"
        );
    }
}
