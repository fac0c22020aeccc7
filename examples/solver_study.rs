//! How the reproduction solvers behave on clamp's test tasks: iterations, tries, final errors,
//! time and clearance for several LM variants, and the λ trace of one of them. The numbers in
//! docs/solver.md come from this program:
//!
//!   cargo run --release --example solver_study                 # every task, every variant
//!   cargo run --release --example solver_study -- 0 corrected  # task 0, one variant, its trace
use clamp::examples::{self, Example};
use clamp::solver::{rust, Attempt, Damping, LambdaPolicy, SolverSettings};
use std::sync::Arc;

/// The variants compared, by name.
fn variants() -> Vec<(&'static str, SolverSettings)> {
    let clamp = SolverSettings::clamp;
    let corrected = SolverSettings::corrected;
    vec![
        ("clamp", clamp()),
        (
            "clamp-2000",
            SolverSettings {
                max_iterations: 2000,
                ..clamp()
            },
        ),
        (
            "clamp-diagonal",
            SolverSettings {
                damping: Damping::Diagonal {
                    min: 1e-6,
                    max: 1e32,
                },
                ..clamp()
            },
        ),
        (
            "clamp-nielsen",
            SolverSettings {
                lambda_policy: LambdaPolicy::Nielsen,
                lambda_factor: 2.0,
                ..clamp()
            },
        ),
        (
            "gauss-newton",
            SolverSettings {
                optimizer: clamp::solver::Optimizer::GaussNewton,
                ..clamp()
            },
        ),
        (
            "dogleg",
            SolverSettings {
                optimizer: clamp::solver::Optimizer::Dogleg,
                ..clamp()
            },
        ),
        ("corrected", corrected()),
        (
            "corrected-no-restore",
            SolverSettings {
                restore_position_priors: false,
                ..corrected()
            },
        ),
        (
            "corrected-no-corrections",
            SolverSettings {
                corrections: 0,
                ..corrected()
            },
        ),
        (
            "corrected-1",
            SolverSettings {
                corrections: 1,
                ..corrected()
            },
        ),
        (
            "corrected-fid0.5",
            SolverSettings {
                correct_below_fidelity: 0.5,
                ..corrected()
            },
        ),
        (
            "corrected-fid0.25",
            SolverSettings {
                correct_below_fidelity: 0.25,
                ..corrected()
            },
        ),
        (
            "corrected-4",
            SolverSettings {
                corrections: 4,
                ..corrected()
            },
        ),
        (
            "corrected-diagonal",
            SolverSettings {
                damping: Damping::Diagonal {
                    min: 1e-6,
                    max: 1e32,
                },
                ..corrected()
            },
        ),
        (
            "nielsen-0.01",
            SolverSettings {
                corrections: 0,
                restore_position_priors: false,
                ..corrected()
            },
        ),
        (
            "nielsen-0.01-restore",
            SolverSettings {
                corrections: 0,
                ..corrected()
            },
        ),
        (
            "corrected-2000",
            SolverSettings {
                max_iterations: 2000,
                ..corrected()
            },
        ),
        (
            "corrected-tol0",
            SolverSettings {
                max_iterations: 3000,
                relative_error_tol: 0.0,
                absolute_error_tol: 0.0,
                ..corrected()
            },
        ),
        (
            "clamp-tol0",
            SolverSettings {
                max_iterations: 5000,
                relative_error_tol: 0.0,
                absolute_error_tol: 0.0,
                ..clamp()
            },
        ),
    ]
}

fn field(json: &str, name: &str) -> anyhow::Result<Arc<clamp::scene::field::Field>> {
    Ok(Arc::new(examples::scene_field(&examples::scene(
        json, name,
    )?)?))
}

/// The tasks: box closing with CLAMP's obstacle, without it, and blocked; the 7-dof reach among
/// three boxes; the 2D skill around a circle on a point robot and on a planar 3-link arm.
fn tasks() -> anyhow::Result<Vec<Example>> {
    let skill = examples::box_closing_skill()?;
    let blocked = field(
        examples::BOX_CLOSING_BLOCKED_SCENE,
        "box_closing_blocked.json",
    )?;
    let mut b = examples::box_closing_reproduction_with(
        &skill,
        Some(blocked),
        &clamp::problem::reproduction::ReproductionSettings {
            cost_sigma: examples::BOX_CLOSING_BLOCKED_COST_SIGMA,
            ..Default::default()
        },
    )?;
    b.name = "box closing (jaco2, blocked)".into();
    Ok(vec![
        examples::box_closing_reproduction(
            &skill,
            Some(Arc::new(examples::box_closing_obstacle_field()?)),
        )?,
        examples::box_closing_reproduction(&skill, None)?,
        b,
        examples::reaching_reproduction(
            &examples::reaching_skill()?,
            field(examples::REACHING_BOXES_SCENE, "reaching_boxes.json")?,
        )?,
        examples::point2d_obstacle_reproduction(
            &examples::point2d_skill(101)?,
            field(examples::POINT2D_OBSTACLE_SCENE, "point2d_obstacle.json")?,
        )?,
        examples::planar_arm_reproduction(
            &examples::planar_arm_skill(101)?,
            field(
                examples::PLANAR_ARM_OBSTACLE_SCENE,
                "planar_arm_obstacle.json",
            )?,
        )?,
    ])
}

/// Both backends on every task with the named variant: iterations, errors, and how far apart.
fn backends(variant: &str) -> anyhow::Result<()> {
    let (_, settings) = variants()
        .into_iter()
        .find(|(n, _)| *n == variant)
        .ok_or_else(|| anyhow::anyhow!("no variant {variant}"))?;
    let limits: Vec<u32> = std::env::var("LIMITS")
        .ok()
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .unwrap_or_default();
    for (t, task) in tasks()?.iter().enumerate() {
        for &max in &limits {
            let s = SolverSettings {
                max_iterations: max,
                ..settings.clone()
            };
            let r = clamp::solver::solve(
                clamp::solver::Backend::Rust,
                &task.problem,
                &task.initial,
                &s,
            )?;
            let g = clamp::solver::solve(
                clamp::solver::Backend::Gtsam,
                &task.problem,
                &task.initial,
                &s,
            )?;
            let dq = r
                .trajectory
                .positions
                .iter()
                .zip(&g.trajectory.positions)
                .map(|(a, b)| (a - b).amax())
                .fold(0.0, f64::max);
            println!("  task {t} limit {max}: rust {} its {:.12} | gtsam {} its {:.12} | max |dq| {dq:.2e}", r.iterations, r.final_error, g.iterations, g.final_error);
        }
        let r = clamp::solver::solve(
            clamp::solver::Backend::Rust,
            &task.problem,
            &task.initial,
            &settings,
        )?;
        let g = clamp::solver::solve(
            clamp::solver::Backend::Gtsam,
            &task.problem,
            &task.initial,
            &settings,
        )?;
        let dq = r
            .trajectory
            .positions
            .iter()
            .zip(&g.trajectory.positions)
            .map(|(a, b)| (a - b).amax())
            .fold(0.0, f64::max);
        println!("task {t}: rust {:4} its {:.9} {:8.1} ms | gtsam {:4} its {:.9} {:8.1} ms | max |dq| {dq:.2e}", r.iterations, r.final_error, r.solve_ms, g.iterations, g.final_error, g.solve_ms);
    }
    Ok(())
}

/// The spectrum of the normal equations of task `t` at its initial trajectory and at the
/// corrected solver's solution: extreme eigenvalues, condition numbers with λ added, and how
/// many eigenvalues lie in each decade.
fn conditioning(t: usize) -> anyhow::Result<()> {
    let task = &tasks()?[t];
    let solution = rust::solve(&task.problem, &task.initial, &SolverSettings::corrected())?;
    for (what, at) in [
        ("initial", &task.initial),
        ("solution", &solution.trajectory),
    ] {
        let (h, _) = rust::normal_equations(&task.problem, at)?;
        let mut values: Vec<f64> = h.symmetric_eigenvalues().iter().copied().collect();
        values.sort_by(f64::total_cmp);
        let (lo, hi) = (values[0], values[values.len() - 1]);
        println!(
            "{}: {what}: {} unknowns, eigenvalues {lo:.3e} .. {hi:.3e}",
            task.name,
            values.len()
        );
        for lambda in [1e3, 1.0, 1e-2] {
            println!(
                "  cond(H + {lambda:e} I) = {:.3e}",
                (hi + lambda) / (lo.max(0.0) + lambda)
            );
        }
        let mut decades = std::collections::BTreeMap::new();
        for v in &values {
            let d = if *v <= 0.0 {
                i32::MIN
            } else {
                v.log10().floor() as i32
            };
            *decades.entry(d).or_insert(0) += 1;
        }
        let parts: Vec<String> = decades
            .iter()
            .map(|(d, n)| {
                if *d == i32::MIN {
                    format!("≤0: {n}")
                } else {
                    format!("1e{d}: {n}")
                }
            })
            .collect();
        println!("  eigenvalues per decade: {}", parts.join(", "));
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("time") {
        // `time TASK VARIANT REPEATS`: the solve alone, repeated (for profilers).
        let task = &tasks()?[args[1].parse::<usize>()?];
        let (_, settings) = variants()
            .into_iter()
            .find(|(n, _)| *n == args[2])
            .ok_or_else(|| anyhow::anyhow!("no variant {}", args[2]))?;
        // Alternately on every thread of the global pool and on one, so that both see the same
        // machine (a virtual machine's speed drifts by tens of percent over minutes).
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
        let (mut all, mut single) = (Vec::new(), Vec::new());
        for _ in 0..args[3].parse::<usize>()? {
            all.push(rust::solve(&task.problem, &task.initial, &settings)?.solve_ms);
            single.push(
                one.install(|| rust::solve(&task.problem, &task.initial, &settings))?
                    .solve_ms,
            );
        }
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        println!(
            "{}: median {:.1} ms on {} threads, {:.1} ms on one, over {} runs",
            task.name,
            median(all),
            rayon::current_num_threads(),
            median(single.clone()),
            single.len()
        );
        return Ok(());
    }
    if args.first().map(String::as_str) == Some("conditioning") {
        return conditioning(args.get(1).map_or(Ok(0), |a| a.parse())?);
    }
    if args.first().map(String::as_str) == Some("backends") {
        return backends(args.get(1).map_or("corrected", String::as_str));
    }
    let only_task: Option<usize> = args.first().map(|a| a.parse()).transpose()?;
    let only_variants = &args[args.len().min(1)..];
    let trace = only_task.is_some() && only_variants.len() == 1;
    for (t, task) in tasks()?.iter().enumerate() {
        if only_task.is_some_and(|o| o != t) {
            continue;
        }
        let robot = task.problem.robot().expect("a reproduction").clone();
        let qc = nalgebra::DMatrix::identity(robot.dof(), robot.dof());
        println!(
            "== task {t}: {} (initial error {:.4e})",
            task.name,
            rust::errors_at(&task.problem, &task.initial)?
                .values()
                .sum::<f64>()
        );
        for (name, settings) in variants() {
            if !only_variants.is_empty() && !only_variants.iter().any(|v| v == name) {
                continue;
            }
            let mut tries: Vec<Attempt> = Vec::new();
            let sol = match rust::solve_observed(
                &task.problem,
                &task.initial,
                &settings,
                &mut |_| {},
                &mut |a| tries.push(*a),
            ) {
                Ok(sol) => sol,
                Err(e) => {
                    println!("  {name:26} failed: {e}");
                    continue;
                }
            };
            let clearance = task
                .problem
                .field()
                .map(|f| clamp::clearance::check(&robot, f, &sol.trajectory, &qc, 10))
                .transpose()?
                .map_or(String::from("   -   "), |c| {
                    format!("{:+.4}", c.min_clearance)
                });
            let rejected = tries.iter().filter(|a| !a.accepted).count();
            let corrections: u32 = tries.iter().map(|a| a.corrections).sum();
            println!(
                "  {name:26} {} {:5} its {:5} tries ({:4} rejected, {:4} corrections) error {:12.6} {:8.1} ms  clearance {clearance} m",
                if sol.converged(&settings) { "converged" } else { "at limit " },
                sol.iterations, tries.len(), rejected, corrections, sol.final_error, sol.solve_ms
            );
            if trace {
                println!(
                    "    {:>5} {:>13} {:>10} {:>13} {:>9} {:>4} ok",
                    "it", "error", "lambda", "trial error", "fidelity", "corr"
                );
                for a in &tries {
                    println!(
                        "    {:5} {:13.6e} {:10.3e} {:13.6e} {:9.3} {:4} {}",
                        a.iteration,
                        a.error,
                        a.lambda,
                        a.new_error,
                        a.fidelity,
                        a.corrections,
                        if a.accepted { "yes" } else { "no" }
                    );
                }
            }
        }
    }
    Ok(())
}
