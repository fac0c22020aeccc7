//! Self-collision: GPMP2's SelfCollisionArm (its reference values, Jacobians, C++ against Rust),
//! the pairs a robot derives (neighbours, allowed lists, robot files, SRDFs, the Panda), the
//! problems that add the factor, both solvers on a problem that needs it, and `clamp check`.

mod common;

use clamp::check::{check_trajectory, CheckSettings, Engine};
use clamp::factors::evaluate_all;
use clamp::problem::init;
use clamp::problem::planning::{robot_planning_problem, Boundary, PlanningSettings};
use clamp::problem::{Factor, Problem, SelfCollisionArm, SelfCollisionSettings};
use clamp::robot::builtin::builtin;
use clamp::robot::file::robot_from_json;
use clamp::robot::self_collision::SelfCollisionMode;
use clamp::robot::{BodySphere, RobotModel};
use clamp::trajectory::Trajectory;
use common::central_difference;
use nalgebra::{DVector, Vector3};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

fn sphere(link: usize, x: f64, radius: f64) -> BodySphere {
    BodySphere {
        link,
        center: Vector3::new(x, 0.0, 0.0),
        radius,
    }
}

/// A planar arm of unit DH links (alpha = d = 0) with `spheres`, from a robot file (so the test
/// does not depend on how a model is assembled).
fn unit_arm(links: usize, spheres: Vec<BodySphere>) -> RobotModel {
    let list = |v: f64| vec![v.to_string(); links].join(", ");
    let spheres: Vec<String> = spheres
        .iter()
        .map(|s| {
            format!(
                r#"{{"link": {}, "center": [{}, {}, {}], "radius": {}}}"#,
                s.link, s.center.x, s.center.y, s.center.z, s.radius
            )
        })
        .collect();
    let json = format!(
        r#"{{"name": "unit-arm", "dh": {{"a": [{}], "alpha": [{}], "d": [{}]}}, "spheres": [{}]}}"#,
        list(1.0),
        list(0.0),
        list(0.0),
        spheres.join(", ")
    );
    robot_from_json(&json, Path::new("unit-arm.json")).unwrap()
}

fn self_collision(state: usize, pairs: &[(usize, usize)], epsilon: f64, sigma: f64) -> Factor {
    Factor::SelfCollisionArm(SelfCollisionArm {
        state,
        pairs: pairs.into(),
        epsilon,
        cost_sigma: sigma,
    })
}

fn at_rest(q: &[f64]) -> Trajectory {
    let n = q.len();
    Trajectory::new(
        0.1,
        vec![DVector::from_row_slice(q); 2],
        vec![DVector::zeros(n); 2],
    )
    .unwrap()
}

#[test]
fn gpmp2_s_self_collision_test_values_hold_with_jacobians_matching_central_differences() {
    // GPMP2's testSelfCollision: three unit links, spheres of radius 0.1 at (−0.5, 0, 0) of links
    // 0 and 1 and at the origins of links 1 and 2; pair (0, 1) with ε = 2, pair (2, 3) with
    // ε = 5, at q = (0, π/2, 0): errors 1.4928932188134527 and 4.2.
    let robot = Arc::new(unit_arm(
        3,
        vec![
            sphere(0, -0.5, 0.1),
            sphere(1, -0.5, 0.1),
            sphere(1, 0.0, 0.1),
            sphere(2, 0.0, 0.1),
        ],
    ));
    let mut problem = Problem::for_robot(robot, 1, 0.1).unwrap();
    problem.add(self_collision(0, &[(0, 1)], 2.0, 0.1)).unwrap();
    problem.add(self_collision(0, &[(2, 3)], 5.0, 0.1)).unwrap();
    let q = [0.0, PI / 2.0, 0.0];
    let t = at_rest(&q);
    let evals = evaluate_all(&problem.context(), &t).unwrap();
    assert_eq!(problem.factors()[0].kind(), "SelfCollisionArm");
    assert!((evals[0].error[0] - 1.4928932188134527).abs() < 1e-12);
    assert!((evals[1].error[0] - 4.2).abs() < 1e-12);
    assert!((evals[0].whitened_error[0] - 14.928932188134527).abs() < 1e-10);
    for (index, eval) in evals.iter().enumerate() {
        let numeric = central_difference(
            |x| {
                let e = evaluate_all(&problem.context(), &at_rest(x.as_slice())).unwrap();
                e[index].error.clone()
            },
            &DVector::from_row_slice(&q),
            1e-6,
        );
        assert!(
            (&eval.jacobians[0] - &numeric).amax() < 1e-7,
            "factor {index}: {} vs {numeric}",
            eval.jacobians[0]
        );
    }
    #[cfg(feature = "gtsam")]
    {
        let cpp = clamp::solver::gtsam::evaluate_factors(&problem, &t).unwrap();
        for (r, c) in evals.iter().zip(&cpp) {
            assert!((&r.error - &c.error).amax() < 1e-12);
            assert!((&r.jacobians[0] - &c.jacobians[0]).amax() < 1e-12);
            assert!((r.cost - c.cost).abs() < 1e-9 * r.cost);
        }
    }
}

#[test]
fn a_self_collision_factor_that_does_not_fit_its_problem_is_refused() {
    let robot = Arc::new(unit_arm(3, vec![sphere(0, -0.5, 0.1), sphere(2, 0.0, 0.1)]));
    let mut problem = Problem::for_robot(robot, 2, 0.1).unwrap();
    for (factor, needle) in [
        (
            self_collision(0, &[(0, 2)], 0.1, 0.1),
            "needs two different spheres",
        ),
        (
            self_collision(0, &[(1, 1)], 0.1, 0.1),
            "needs two different spheres",
        ),
        (self_collision(0, &[], 0.1, 0.1), "no sphere pairs"),
        (
            self_collision(3, &[(0, 1)], 0.1, 0.1),
            "state 3 out of range",
        ),
        (
            self_collision(0, &[(0, 1)], f64::NAN, 0.1),
            "epsilon must be finite",
        ),
        (
            self_collision(0, &[(0, 1)], 0.1, 0.0),
            "sigma must be finite and > 0",
        ),
    ] {
        let err = problem.add(factor).unwrap_err().to_string();
        assert!(err.contains(needle), "{err}");
        assert!(err.contains("SelfCollisionArm"), "{err}");
    }
    let mut free = Problem::new(3, 2, 0.1).unwrap();
    let err = free
        .add(self_collision(0, &[(0, 1)], 0.1, 0.1))
        .unwrap_err();
    assert!(err.to_string().contains("Problem::for_robot"), "{err}");
}

#[test]
fn pairs_skip_one_link_neighbours_allowed_bodies_and_contacts_in_the_reference_configuration() {
    // Four unit links, stretched along x at q = 0. Spheres:
    //   0: link 0 mid   1: link 0 tip   2: link 1 mid   3: link 2 mid   4: link 3 base
    //   5: link 3 mid (radius 0.6, so it reaches sphere 3's link-2 neighbour 4 only)
    let robot = unit_arm(
        4,
        vec![
            sphere(0, -0.5, 0.1),
            sphere(0, 0.0, 0.1),
            sphere(1, -0.5, 0.1),
            sphere(2, -0.5, 0.1),
            sphere(3, -1.0, 0.1),
            sphere(3, -0.5, 0.6),
        ],
    );
    // World x at q = 0: 0.5, 1.0, 1.5, 2.5, 3.0, 3.5. Spheres on the same link (0 and 1, 4 and
    // 5) or on neighbours (2 with 0, 1 and 3; 3 with 4 and 5) are never paired; the rest are
    // apart at q = 0 (the closest, 2 and 5, by 2.0 > 0.7).
    let pairs = robot.self_collision_pairs();
    assert_eq!(
        pairs,
        vec![
            (0, 3),
            (0, 4),
            (0, 5),
            (1, 3),
            (1, 4),
            (1, 5),
            (2, 4),
            (2, 5)
        ]
    );
    // Sphere 1 (x = 1, link 0's tip) grows to touch sphere 3 (x = 2.5) at q = 0: left out.
    let mut spheres = robot.spheres().to_vec();
    spheres[1].radius = 1.45;
    let touching = robot.clone().with_spheres(spheres).unwrap();
    assert!(!touching.self_collision_pairs().contains(&(1, 3)));
    assert!(touching.self_collision_pairs().contains(&(1, 4)));
    // Allowing link1 with link4 (links 0 and 3) removes every pair between them.
    assert!(!robot.declares_self_collision());
    let allowed = robot
        .clone()
        .with_allowed_collisions([("link4".to_string(), "link1".to_string())]);
    assert!(allowed.declares_self_collision());
    assert!(allowed.collision_allowed("link1", "link4"));
    assert_eq!(
        allowed.self_collision_pairs(),
        vec![(0, 3), (1, 3), (2, 4), (2, 5)]
    );
    // The reference configuration is zero clamped into the limits.
    let json = r#"{"dh": {"a": [1, 1], "alpha": [0, 0], "d": [0, 0]},
                   "limits": {"lower": [0.5, -2], "upper": [1, -1]}}"#;
    let limited = robot_from_json(json, Path::new("limited.json")).unwrap();
    assert_eq!(limited.reference_configuration(), vec![0.5, -1.0]);
}

#[test]
fn robot_files_name_allowed_pairs_directly_or_through_an_srdf() {
    let dir = std::env::temp_dir().join(format!("clamp-self-collision-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let arm = |extra: &str| {
        format!(
            r#"{{"dh": {{"a": [1, 1, 1], "alpha": [0, 0, 0], "d": [0, 0, 0]}},
               "spheres": [{{"link": 0, "center": [-0.5, 0, 0], "radius": 0.1}},
                           {{"link": 2, "center": [-0.5, 0, 0], "radius": 0.1}}]{extra}}}"#
        )
    };
    let path = dir.join("arm.json");
    let plain = robot_from_json(&arm(""), &path).unwrap();
    assert_eq!(plain.self_collision_pairs(), vec![(0, 1)]);
    assert!(!plain.declares_self_collision());
    // An empty list declares a self-collision model without allowing anything.
    let declared = robot_from_json(&arm(r#", "allowed_collisions": []"#), &path).unwrap();
    assert!(declared.declares_self_collision());
    assert_eq!(declared.self_collision_pairs(), vec![(0, 1)]);
    let listed = robot_from_json(
        &arm(r#", "allowed_collisions": [["link3", "link1"]]"#),
        &path,
    )
    .unwrap();
    assert!(listed.self_collision_pairs().is_empty());
    let err = robot_from_json(
        &arm(r#", "allowed_collisions": [["link1", "lnk3"]]"#),
        &path,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("\"lnk3\" is not a link") && err.contains("link3"),
        "{err}"
    );
    std::fs::write(
        dir.join("arm.srdf"),
        r#"<robot name="arm"><disable_collisions link1="link1" link2="link3" reason="Never"/>
           <disable_collisions link1="base" link2="link1" reason="Adjacent"/></robot>"#,
    )
    .unwrap();
    let srdf = robot_from_json(&arm(r#", "srdf": "arm.srdf""#), &path).unwrap();
    assert!(srdf.self_collision_pairs().is_empty());
    assert!(srdf.collision_allowed("base", "link1"));
    let err = robot_from_json(&arm(r#", "srdf": "missing.srdf""#), &path)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("missing.srdf") && err.contains("cannot read"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A robot file for a robot of example-robot-data (`robots/<package>/urdf/<urdf>`, chain to
/// `tip`, with `srdf/<srdf>` if given), written into `dir`, and the robot it loads: the URDF in
/// the package's own layout, or, where `package://` does not resolve there, a copy of it beside
/// a link to the package (`<dir>/example-robot-data/...`).
fn described_file(
    dir: &Path,
    package: &str,
    urdf: &str,
    tip: &str,
    srdf: Option<&str>,
) -> (std::path::PathBuf, RobotModel) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/robots");
    let description = root.join("example-robot-data/robots").join(package);
    std::fs::create_dir_all(dir).unwrap();
    let file = dir.join(format!("{package}.json"));
    let write = |urdf: &Path| {
        let srdf = match srdf {
            Some(name) => format!(
                r#", "srdf": "{}""#,
                description.join("srdf").join(name).display()
            ),
            None => String::new(),
        };
        let json = format!(
            r#"{{"urdf": "{}", "tip_link": "{tip}"{srdf}}}"#,
            urdf.display()
        );
        std::fs::write(&file, json).unwrap();
        clamp::robot::file::load_robot_file(&file)
    };
    let urdf = description.join("urdf").join(urdf);
    let robot = match write(&urdf) {
        Ok(robot) => robot,
        Err(e) if e.to_string().contains("not found") => {
            let link = dir.join("example-robot-data");
            if !link.exists() {
                std::os::unix::fs::symlink(root.join("example-robot-data"), &link).unwrap();
            }
            let copy = dir.join(urdf.file_name().unwrap());
            std::fs::copy(&urdf, &copy).unwrap();
            write(&copy).unwrap()
        }
        Err(e) => panic!("{e}"),
    };
    (file, robot)
}

fn described(package: &str, urdf: &str, tip: &str, srdf: Option<&str>) -> RobotModel {
    let dir = std::env::temp_dir().join(format!("clamp-erd-{}-{package}", std::process::id()));
    let name = srdf.unwrap_or("none");
    described_file(&dir.join(name), package, urdf, tip, srdf).1
}

fn panda(srdf: bool) -> RobotModel {
    let srdf = srdf.then_some("panda.srdf");
    described("panda_description", "panda.urdf", "panda_hand_tcp", srdf)
}

/// The body pairs `pairs` of `robot` span.
fn body_pairs(
    robot: &RobotModel,
    pairs: &[(usize, usize)],
) -> std::collections::BTreeSet<(String, String)> {
    pairs
        .iter()
        .map(|&(a, b)| {
            (
                robot.sphere_body(a).to_string(),
                robot.sphere_body(b).to_string(),
            )
        })
        .collect()
}

#[test]
fn the_panda_s_and_the_ur5_s_pairs_come_from_their_urdfs_and_srdfs() {
    let urdf_only = panda(false);
    let with_srdf = panda(true);
    assert!(urdf_only.declares_self_collision());
    let (all, allowed) = (
        urdf_only.self_collision_pairs(),
        with_srdf.self_collision_pairs(),
    );
    println!(
        "Panda: {} spheres; {} pairs from the URDF alone, on {:?}; {} with its SRDF, on {:?}",
        urdf_only.spheres().len(),
        all.len(),
        body_pairs(&urdf_only, &all),
        allowed.len(),
        body_pairs(&with_srdf, &allowed),
    );
    assert!(!all.is_empty());
    assert!(allowed.len() < all.len());
    for (a, b) in body_pairs(&with_srdf, &allowed) {
        assert!(!with_srdf.collision_allowed(&a, &b), "{a} {b}");
    }
    // The SRDF disables link 3 with link 5, which the URDF alone checks.
    assert!(with_srdf.collision_allowed("panda_link5", "panda_link3"));
    assert!(body_pairs(&urdf_only, &all).contains(&("panda_link3".into(), "panda_link5".into())));

    let ur5 = described("ur_description", "ur5_robot.urdf", "tool0", None);
    let ur5_srdf = described(
        "ur_description",
        "ur5_robot.urdf",
        "tool0",
        Some("ur5.srdf"),
    );
    let (all, allowed) = (ur5.self_collision_pairs(), ur5_srdf.self_collision_pairs());
    println!(
        "UR5: {} spheres; {} pairs from the URDF alone, on {:?}; {} with its SRDF, on {:?}",
        ur5.spheres().len(),
        all.len(),
        body_pairs(&ur5, &all),
        allowed.len(),
        body_pairs(&ur5_srdf, &allowed),
    );
    // The SRDF lets the forearm and the wrists touch one another.
    for (a, b) in body_pairs(&ur5_srdf, &allowed) {
        assert!(a != "forearm_link" || !b.starts_with("wrist"), "{a} {b}");
        assert!(
            !(a.starts_with("wrist") && b.starts_with("wrist")),
            "{a} {b}"
        );
    }
    assert!(allowed.len() < all.len());
}

#[test]
fn plan_and_reproduce_add_self_collision_for_robots_that_declare_it() {
    let count = |p: &Problem| {
        p.factors()
            .iter()
            .filter(|f| f.kind() == "SelfCollisionArm")
            .count()
    };
    let plan = |robot: RobotModel, mode: SelfCollisionMode| {
        let n = robot.dof();
        let settings = PlanningSettings {
            self_collision: SelfCollisionSettings {
                mode,
                ..Default::default()
            },
            ..PlanningSettings::default()
        };
        let ends = Boundary::at_rest(DVector::zeros(n));
        robot_planning_problem(Arc::new(robot), None, &ends, &ends, &settings).unwrap()
    };
    // The built-in GPMP2 arms declare nothing: their problems stay GPMP2's unless asked.
    let wam = builtin("wam").unwrap();
    assert!(!wam.self_collision_pairs().is_empty());
    assert_eq!(count(&plan(wam.clone(), SelfCollisionMode::Auto)), 0);
    let on = plan(wam.clone(), SelfCollisionMode::On);
    assert_eq!(count(&on), 11);
    let states: Vec<usize> = on
        .factors()
        .iter()
        .filter_map(|f| match f {
            Factor::SelfCollisionArm(s) => Some(s.state),
            _ => None,
        })
        .collect();
    assert_eq!(states, (0..=10).collect::<Vec<_>>());
    let declared = wam.with_allowed_collisions(Vec::new());
    assert_eq!(count(&plan(declared.clone(), SelfCollisionMode::Auto)), 11);
    assert_eq!(count(&plan(declared, SelfCollisionMode::Off)), 0);
    // A robot with no pair gets no factor even when asked.
    let point = builtin("point2d").unwrap();
    assert_eq!(count(&plan(point, SelfCollisionMode::On)), 0);
    let bad = PlanningSettings {
        self_collision: SelfCollisionSettings {
            mode: SelfCollisionMode::On,
            epsilon: 0.02,
            cost_sigma: -1.0,
        },
        ..PlanningSettings::default()
    };
    let ends = Boundary::at_rest(DVector::zeros(7));
    let err = robot_planning_problem(Arc::new(builtin("wam").unwrap()), None, &ends, &ends, &bad)
        .unwrap_err();
    assert!(
        err.to_string().contains("self_collision.cost_sigma"),
        "{err}"
    );

    // Reproduction: on every state, the start's too (a start position leaves it free).
    use clamp::problem::reproduction::{
        reproduction_problem, ReproductionSettings, Scenario, Start,
    };
    let skill = clamp::examples::planar_arm_skill(6).unwrap();
    let scenario = Scenario {
        start: Start::Position(skill.initial_mean().rows(0, 2).into_owned()),
        goal: None,
        via: Vec::new(),
    };
    let reproduce = |robot: RobotModel| {
        let p = reproduction_problem(
            &skill,
            Arc::new(robot),
            None,
            &scenario,
            &ReproductionSettings::default(),
        )
        .unwrap();
        count(&p)
    };
    let arm = builtin("planar-3link").unwrap();
    assert!(!arm.self_collision_pairs().is_empty());
    assert_eq!(reproduce(arm.clone()), 0);
    assert_eq!(
        reproduce(arm.with_allowed_collisions(Vec::new())),
        skill.num_states()
    );
}

/// Three unit links with a sphere at the middle of link 0 and one at the tip of link 2, and a
/// motion of the last two joints that sweeps the tip through the first sphere halfway.
fn folding_arm() -> (RobotModel, Boundary, Boundary) {
    let robot = unit_arm(
        3,
        vec![
            sphere(0, -0.5, 0.1),
            sphere(1, -0.5, 0.1),
            sphere(2, 0.0, 0.1),
        ],
    );
    let (q1, q12) = (2.0 * PI / 3.0, -PI / 2.0);
    let start = Boundary::at_rest(DVector::from_vec(vec![0.0, q1, q12 - q1 + 0.8]));
    let goal = Boundary::at_rest(DVector::from_vec(vec![0.0, q1, q12 - q1 - 0.8]));
    (robot, start, goal)
}

fn folding_problem(robot: RobotModel, start: &Boundary, goal: &Boundary) -> Problem {
    let settings = PlanningSettings {
        total_step: 8,
        total_time: 2.0,
        self_collision: SelfCollisionSettings {
            mode: SelfCollisionMode::On,
            epsilon: 0.05,
            cost_sigma: 0.01,
        },
        ..PlanningSettings::default()
    };
    robot_planning_problem(Arc::new(robot), None, start, goal, &settings).unwrap()
}

/// The smallest surface distance between the two end spheres along `t`.
fn closest_approach(robot: &RobotModel, t: &Trajectory) -> f64 {
    t.positions
        .iter()
        .map(|q| {
            let c = robot.sphere_centers(q.as_slice()).unwrap();
            (c[0] - c[2]).norm() - 0.2
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_rust_solver_moves_a_folding_arm_out_of_self_collision() {
    let (robot, start, goal) = folding_arm();
    let problem = folding_problem(robot.clone(), &start, &goal);
    assert!(problem
        .factors()
        .iter()
        .any(|f| f.kind() == "SelfCollisionArm"));
    let initial = init::straight_line(&start.conf, &goal.conf, 8, problem.delta_t()).unwrap();
    assert!(closest_approach(&robot, &initial) < -0.05);
    let settings = clamp::solver::SolverSettings::default();
    let s = clamp::solver::rust::solve(&problem, &initial, &settings).unwrap();
    let clearance = closest_approach(&robot, &s.trajectory);
    assert!(clearance > 0.0, "still in self-collision: {clearance}");
    assert!(s.errors["SelfCollisionArm"] < 1e-2 * s.initial_error);
}

#[cfg(feature = "gtsam")]
#[test]
fn both_solvers_take_the_same_path_out_of_self_collision() {
    let (robot, start, goal) = folding_arm();
    let problem = folding_problem(robot, &start, &goal);
    let initial = init::straight_line(&start.conf, &goal.conf, 8, problem.delta_t()).unwrap();
    let settings = clamp::solver::SolverSettings::default();
    let g = clamp::solver::gtsam::solve(&problem, &initial, &settings).unwrap();
    let r = clamp::solver::rust::solve(&problem, &initial, &settings).unwrap();
    assert_eq!(g.iterations, r.iterations);
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    assert!(rel(g.initial_error, r.initial_error) < 1e-9);
    assert!(
        rel(g.final_error, r.final_error) < 1e-6,
        "{} vs {}",
        g.final_error,
        r.final_error
    );
    for (a, b) in g.trajectory.positions.iter().zip(&r.trajectory.positions) {
        assert!((a - b).amax() < 1e-5, "{a} vs {b}");
    }
    let (ge, re) = (g.errors["SelfCollisionArm"], r.errors["SelfCollisionArm"]);
    assert!(
        (ge - re).abs() <= 1e-6 * g.final_error.max(1e-12),
        "{ge} vs {re}"
    );
}

#[test]
fn check_fails_a_motion_through_the_robot_itself_and_names_the_pair_and_the_state() {
    let (robot, start, goal) = folding_arm();
    let initial = init::straight_line(&start.conf, &goal.conf, 8, 0.25).unwrap();
    let mut engines = vec![Engine::Rust];
    if cfg!(feature = "gtsam") {
        engines.push(Engine::Fcl);
    }
    let mut closest = Vec::new();
    for engine in engines {
        let settings = CheckSettings {
            engine,
            self_collision: SelfCollisionMode::On,
            ..CheckSettings::default()
        };
        let report = check_trajectory(&robot, &initial, None, None, &settings).unwrap();
        assert!(!report.passed());
        let reason = report
            .reasons
            .iter()
            .find(|r| r.starts_with("self-collision"))
            .expect("a self-collision reason");
        assert!(
            reason.contains("sphere 0 of link link1") && reason.contains("sphere 2 of link link3"),
            "{reason}"
        );
        assert!(reason.contains("support state 4"), "{reason}");
        let sc = report.self_collision.unwrap();
        assert_eq!((sc.pairs, sc.touching_at_reference), (1, 0));
        closest.push(sc.closest.unwrap().distance);
        // Off by default for a robot of body spheres alone, and allowed pairs are skipped.
        let auto = check_trajectory(
            &robot,
            &initial,
            None,
            None,
            &CheckSettings {
                engine,
                ..CheckSettings::default()
            },
        )
        .unwrap();
        assert!(auto.passed() && auto.self_collision.is_none());
        let allowed = robot
            .clone()
            .with_allowed_collisions([("link1".to_string(), "link3".to_string())]);
        let skipped = check_trajectory(
            &allowed,
            &initial,
            None,
            None,
            &CheckSettings {
                engine,
                ..CheckSettings::default()
            },
        )
        .unwrap();
        assert!(skipped.passed(), "{:?}", skipped.reasons);
        assert_eq!(skipped.self_collision.unwrap().pairs, 0);
    }
    // Both engines find the same depth (spheres: exact).
    assert!(
        closest
            .iter()
            .all(|d| (d - closest[0]).abs() < 1e-9 && *d < -0.05),
        "{closest:?}"
    );
}

#[cfg(feature = "gtsam")]
#[test]
fn the_fcl_and_rust_engines_agree_on_distances_between_robot_shapes() {
    use clamp::check::collision::{DistanceEngine, RustEngine};
    use clamp::check::fcl::FclEngine;
    use clamp::robot::collision::{CollisionShape, Geometry};
    use nalgebra::{Translation3, UnitQuaternion};
    let tetra = clamp::scene::mesh::TriangleSoup {
        vertices: vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.1, 0.0, 0.0),
            Vector3::new(0.0, 0.12, 0.0),
            Vector3::new(0.0, 0.0, 0.08),
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    };
    let shape = |geometry: Geometry, label: &str| CollisionShape {
        link: 0,
        pose: nalgebra::Isometry3::identity(),
        geometry,
        label: label.into(),
    };
    let shapes = vec![
        shape(Geometry::Sphere { radius: 0.05 }, "sphere a"),
        shape(Geometry::Sphere { radius: 0.08 }, "sphere b"),
        shape(
            Geometry::Box {
                size: [0.1, 0.05, 0.2],
            },
            "box",
        ),
        shape(
            Geometry::Capsule {
                radius: 0.03,
                length: 0.15,
            },
            "capsule",
        ),
        shape(Geometry::Mesh(Arc::new(tetra)), "mesh"),
    ];
    let fcl = FclEngine::new(&shapes, &[], false).unwrap();
    let rust = RustEngine::new(&shapes, &[]).unwrap();
    let mut rng = common::Lcg::new(17);
    let mut pose = || {
        nalgebra::Isometry3::from_parts(
            Translation3::new(
                rng.uniform(-0.2, 0.2),
                rng.uniform(-0.2, 0.2),
                rng.uniform(-0.2, 0.2),
            ),
            UnitQuaternion::from_euler_angles(
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.5, 1.5),
                rng.uniform(-3.0, 3.0),
            ),
        )
    };
    let (mut apart, mut overlapping) = (0, 0);
    for _ in 0..200 {
        for a in 0..shapes.len() {
            for b in a + 1..shapes.len() {
                let (pa, pb) = (pose(), pose());
                let f = fcl.self_distance(a, &pa, b, &pb).unwrap();
                let r = rust.self_distance(a, &pa, b, &pb).unwrap();
                let what = format!("{} vs {}", shapes[a].label, shapes[b].label);
                if a < 2 && b < 2 {
                    // Two spheres: exact, overlapping or not.
                    assert!((f - r).abs() < 1e-9, "{what}: fcl {f}, rust {r}");
                } else if f > 1e-4 && r > 1e-4 {
                    // Iterative GJK in both libraries (see tests/check_engines.rs).
                    assert!((f - r).abs() < 5e-5, "{what}: fcl {f}, rust {r}");
                } else {
                    assert!(f <= 1e-4 && r <= 1e-4, "{what}: fcl {f}, rust {r}");
                }
                if f > 0.0 {
                    apart += 1;
                } else {
                    overlapping += 1;
                }
            }
        }
    }
    assert!(
        apart > 500 && overlapping > 100,
        "{apart} apart, {overlapping} overlapping"
    );
}

#[test]
fn plan_keeps_the_panda_s_hand_off_its_own_base_and_check_tells_the_two_apart() {
    // A motion whose straight line drives the hand into link 1 (the sphere covers of the two
    // overlap by 4 cm halfway); both ends are clear.
    let dir = std::env::temp_dir().join(format!("clamp-panda-plan-{}", std::process::id()));
    let (robot_file, _) = described_file(
        &dir,
        "panda_description",
        "panda.urdf",
        "panda_hand_tcp",
        Some("panda.srdf"),
    );
    let clamp = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_clamp"))
            .args(args)
            .output()
            .unwrap()
    };
    let robot = robot_file.to_str().unwrap();
    let mut verdicts = Vec::new();
    for mode in ["off", "auto"] {
        let out = dir.join(format!("fold-{mode}.csv"));
        let out = out.to_str().unwrap();
        let plan = clamp(&[
            "plan",
            "--robot",
            robot,
            "--start-conf=0.97,1.34,-1.02,-2.68,1.68,0.51,0.36",
            "--goal-conf=-0.50,1.60,1.33,-2.55,-0.98,1.78,1.99",
            "--total-time",
            "4",
            "--self-collision",
            mode,
            "--backend",
            "rust",
            "--out",
            out,
        ]);
        // With the factors off the plan goes through the base, and plan itself says so: the
        // outputs are written, the exit status is 3, as check's.
        let stderr = String::from_utf8_lossy(&plan.stderr).to_string();
        if mode == "off" {
            assert_eq!(plan.status.code(), Some(3), "{stderr}");
            assert!(
                stderr.contains("self-collision") && stderr.contains("panda_hand"),
                "{stderr}"
            );
        } else {
            assert!(plan.status.success(), "{stderr}");
        }
        for engine in ["fcl", "rust"] {
            if engine == "fcl" && !cfg!(feature = "gtsam") {
                continue;
            }
            let check = clamp(&["check", "--robot", robot, "--engine", engine, out]);
            let stdout = String::from_utf8_lossy(&check.stdout).to_string();
            verdicts.push((mode, engine, check.status.code(), stdout));
        }
    }
    for (mode, engine, code, stdout) in &verdicts {
        if *mode == "off" {
            assert_eq!(*code, Some(3), "{engine}: {stdout}");
            assert!(
                stdout.contains("- self-collision: link panda_link1, collision 0")
                    && stdout.contains("link panda_hand"),
                "{engine}: {stdout}"
            );
        } else {
            assert_eq!(*code, Some(0), "{engine}: {stdout}");
            assert!(stdout.contains("verdict     PASS"), "{engine}: {stdout}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
