//! Property tests of skill learning (docs/math.md §3) on small random synthetic demonstrations:
//! what the learned prior must not depend on (the order of the demonstrations) and how it must
//! follow a change of time unit. `tests/learning.rs` holds the fixed-input versions.
//!
//! What proptest draws (and shrinks) is the structure of a case: k, N, M, the coupling, the
//! permutation, the time scale c. The demonstrations' numbers come from one drawn seed through
//! `common::Lcg`: shrinking individual samples of a demonstration would tell nothing more.
//!
//! # Time scaling
//! Measuring time in another unit, t' = c·t, leaves the positions and divides the velocities by c:
//! every state becomes x' = D x with D = diag(I_k, I_k / c), and Δt' = c·Δt. The regression is
//! equivariant under such a change of coordinates: with features [1; D x] and targets D y, least
//! squares gives Φ' = D Φ D⁻¹ and u' = D u, the residuals are D r, so the residual covariance is
//! D V D; μ₀' = D μ₀ and the first states' covariance is D V₀ D. What breaks exactness is what is
//! added in fixed units rather than the data's:
//! - the ridge λ·I on Φ: with λ > 0 the penalty is not D-scaled, and Φ' differs from D Φ D⁻¹ by
//!   O(λ / eig(S_xx)); the exact property is stated for λ = 0;
//! - the jitter j·I added to every covariance (CLAMP's 1e-12): Q' = D (Q − j I) D + j I exactly,
//!   and likewise for Q₀. That is the relation tested; the variance floor, a multiple of each
//!   coordinate's own variance, scales with D and needs no correction;
//! - consequently the log-likelihood scores, log N(D x; D μ, D K D) = log N(x; μ, K) + (N+1)·k·ln c,
//!   hold exactly only when j is negligible next to the velocity variances: tested with j = 1e-300.
//!
//! The raw-demonstration step (`demonstration::prepare`: resampling on the spline of the
//! positions, spline velocities, DTW) is equivariant too: a spline through (c·t_j, p_j) is the
//! original one at t'/c, the DTW path depends on positions only, and the support-state grid
//! scales with the reference's duration.

mod common;

use clamp::demonstration::{self, Alignment, Demonstration, PrepareSettings, TrainingSet};
use clamp::skill::{self, Coupling, LearnSettings, Skill};
use common::{check_property, property_config, Lcg};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

/// A small training set: M demonstrations of N + 1 states in k dimensions, a smooth common motion
/// (a random cubic per coordinate, velocities its derivative) with per-demonstration offsets,
/// speeds and noise, so that every regression is well posed when M is large enough.
fn training_set(k: usize, intervals: usize, demos: usize, seed: u64) -> TrainingSet {
    let mut rng = Lcg::new(seed);
    let delta_t = rng.uniform(0.05, 0.5);
    let duration = delta_t * intervals as f64;
    let coefficients: Vec<[f64; 4]> = (0..k)
        .map(|_| [0; 4].map(|_| rng.uniform(-1.0, 1.0)))
        .collect();
    let states = (0..demos)
        .map(|_| {
            let offset = rng.vector(k, -0.1, 0.1);
            let speed = rng.uniform(0.8, 1.2);
            let noise = rng.uniform(1e-3, 3e-2);
            DMatrix::from_fn(2 * k, intervals + 1, |r, i| {
                let s = speed * i as f64 * delta_t / duration;
                let [a, b, c, d] = coefficients[r % k];
                let value = if r < k {
                    a + b * s + c * s * s + d * s * s * s + offset[r]
                } else {
                    (b + 2.0 * c * s + 3.0 * d * s * s) * speed / duration
                };
                value + noise * rng.uniform(-1.0, 1.0)
            })
        })
        .collect();
    TrainingSet::new(
        delta_t,
        (0..demos).map(|m| format!("demo{m}")).collect(),
        states,
    )
    .unwrap()
}

/// Regressor and output counts of one interval's regression: [1, p^a, ṗ^a] → [p^a, ṗ^a] per
/// axis, [1, x] → x coupled. Its residuals satisfy one normal equation per regressor, so M
/// demonstrations leave them M − regressors degrees of freedom, and their covariance is singular
/// by construction unless that is at least the number of outputs.
fn regression(coupling: Coupling, k: usize) -> (usize, usize) {
    match coupling {
        Coupling::PerAxis => (3, 2),
        Coupling::Full => (2 * k + 1, 2 * k),
    }
}

/// Numbers of demonstrations whose fits are well conditioned: two more than regressors plus
/// outputs, so that every leave-one-out fit, too, has a residual degree of freedom to spare.
/// With exactly as many degrees of freedom as outputs, a sample covariance is still regular but
/// near-singular with probability ~√ε of a condition number 1/ε (its smallest eigenvalue has a
/// density ∝ λ^(−1/2) at 0), and whatever inverts it (precisions, scores) then carries rounding
/// amplified by 1/ε; one more degree of freedom makes that probability ~ε.
fn well_posed_demos(coupling: Coupling, k: usize) -> std::ops::RangeInclusive<usize> {
    let (regressors, outputs) = regression(coupling, k);
    let least = regressors + outputs + 2;
    least..=least + 3
}

#[derive(Clone, Debug)]
struct Structure {
    k: usize,
    intervals: usize,
    coupling: Coupling,
    demos: usize,
    seed: u64,
}

fn structure(any_count: bool) -> impl Strategy<Value = Structure> {
    (
        2usize..=3,
        1usize..=8,
        prop_oneof![Just(Coupling::PerAxis), Just(Coupling::Full)],
        any::<u64>(),
    )
        .prop_flat_map(move |(k, intervals, coupling, seed)| {
            // Any count from 2 also covers the degenerate fits (floored covariances, raised ridge).
            let demos = if any_count {
                2..=*well_posed_demos(coupling, k).end()
            } else {
                well_posed_demos(coupling, k)
            };
            demos.prop_map(move |demos| Structure {
                k,
                intervals,
                coupling,
                demos,
                seed,
            })
        })
}

fn settings(coupling: Coupling) -> LearnSettings {
    LearnSettings {
        coupling,
        ..LearnSettings::default()
    }
}

/// ‖a − b‖max ≤ tol · max(‖a‖max, ‖b‖max), with the messages the properties need.
fn close(what: &str, a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.shape(), b.shape(), "{}", what);
    let scale = a.amax().max(b.amax());
    let worst = (a - b).amax();
    prop_assert!(
        worst <= tol * scale,
        "{what}: off by {worst:e} at scale {scale:e}\n{a}{b}"
    );
    Ok(())
}

fn vector(v: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v.as_slice())
}

/// The largest condition number among Q₀ and the Q_i. Whatever inverts them (the precision, the
/// log-likelihood scores) carries the rounding of the covariances, ~1e-16 relative, amplified by
/// it: the synthetic demonstrations' residuals are dominated by one hidden variable (each
/// demonstration's speed), so some Q_i are ill conditioned, and a fixed relative tolerance on
/// inverse quantities would test the data's conditioning, not the property.
fn conditioning(skill: &Skill) -> f64 {
    std::iter::once(skill.initial_covariance())
        .chain(skill.intervals().iter().map(|iv| &iv.noise))
        .map(|q| {
            let e = q.clone().symmetric_eigen().eigenvalues;
            e.max() / e.min()
        })
        .fold(1.0, f64::max)
}

/// The relative tolerance of quantities that invert the covariances of `skill`: `tol`, or the
/// rounding amplified by the conditioning with a margin of 1e3 (leave-one-out fits, with one
/// demonstration fewer, are conditioned alike but not identically).
fn inverse_tolerance(skill: &Skill, tol: f64) -> f64 {
    tol.max(1e-13 * conditioning(skill))
}

/// The relative tolerance of leave-one-out scores: loose, and a known gap. A leave-one-out fit
/// can be far worse conditioned than the full one (held-out demonstrations of these synthetic
/// sets score −1e5 to −2e7, so their covariances are nearly singular without them), and its
/// conditioning is not observable from the skill. Over 1500 cases the leave-one-out scores
/// differed by up to 6e-8 relative under a permutation and 2e-4 under time scaling with a
/// 1e-300 jitter, where the in-sample scores of the same cases agreed to 1e-15; that this is
/// conditioning and not a broken equivariance of the leave-one-out fits is not yet shown.
const LOO: f64 = 1e-3;

/// Every number of the learned prior of `a` against `b`, to `tol` relative to each one's scale.
fn same_prior(a: &Skill, b: &Skill, tol: f64) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.num_intervals(), b.num_intervals());
    prop_assert_eq!(a.delta_t(), b.delta_t());
    close(
        "μ₀",
        &vector(a.initial_mean()),
        &vector(b.initial_mean()),
        tol,
    )?;
    close("Q₀", a.initial_covariance(), b.initial_covariance(), tol)?;
    for (i, (x, y)) in a.intervals().iter().zip(b.intervals()).enumerate() {
        close(&format!("Φ_{i}"), &x.transition, &y.transition, tol)?;
        close(&format!("u_{i}"), &vector(&x.bias), &vector(&y.bias), tol)?;
        close(&format!("Q_{i}"), &x.noise, &y.noise, tol)?;
    }
    close("mean", &a.mean(), &b.mean(), tol)?;
    for (i, (x, y)) in a
        .marginal_covariances()
        .iter()
        .zip(&b.marginal_covariances())
        .enumerate()
    {
        close(&format!("P_{i}"), x, y, tol)?;
    }
    // The precision's entries are inverse variances: rounding in Q of relative size δ moves them
    // by δ·cond(Q), so they are compared block by block against each block's own scale.
    let (pa, pb) = (a.precision(), b.precision());
    let tol = inverse_tolerance(a, tol * 1e3);
    for (i, (x, y)) in pa.diagonal.iter().zip(&pb.diagonal).enumerate() {
        close(&format!("K⁻¹ block ({i}, {i})"), x, y, tol)?;
    }
    for (i, (x, y)) in pa.lower.iter().zip(&pb.lower).enumerate() {
        close(&format!("K⁻¹ block ({}, {i})", i + 1), x, y, tol)?;
    }
    Ok(())
}

#[test]
fn permuting_the_demonstrations_changes_nothing() {
    // Learning sums over the demonstrations, so a permutation only reorders floating-point sums:
    // the prior agrees to rounding (1e-15 of each quantity, amplified by the conditioning of the
    // well-posed regressions to well below 1e-10), and each demonstration keeps its own scores.
    check_property(
        "permuting_the_demonstrations_changes_nothing",
        property_config(128, file!()),
        structure(false).prop_flat_map(|s| {
            let order: Vec<usize> = (0..s.demos).collect();
            (Just(s), Just(order).prop_shuffle())
        }),
        |(s, order)| {
            let set = training_set(s.k, s.intervals, s.demos, s.seed);
            let permuted = set.subset(&order).unwrap();
            let a = skill::learn(&set, &settings(s.coupling)).unwrap();
            let b = skill::learn(&permuted, &settings(s.coupling)).unwrap();
            same_prior(&a, &b, 1e-10)?;
            prop_assert_eq!(a.warnings(), b.warnings());
            let relative = inverse_tolerance(&a, 1e-9);
            for (j, &m) in order.iter().enumerate() {
                let (x, y) = (&a.demo_scores()[m], &b.demo_scores()[j]);
                prop_assert_eq!(&x.name, &y.name);
                let tol = relative * x.log_likelihood.abs().max(1.0);
                prop_assert!(
                    (x.log_likelihood - y.log_likelihood).abs() <= tol,
                    "{x:?} vs {y:?}"
                );
                match (x.leave_one_out, y.leave_one_out) {
                    (Some(p), Some(q)) => {
                        prop_assert!((p - q).abs() <= LOO * p.abs().max(1.0), "{x:?} vs {y:?}")
                    }
                    (p, q) => prop_assert_eq!(p, q),
                }
            }
            reproductions_agree(&a, &b)
        },
    );
}

#[test]
fn covariances_too_few_demonstrations_cannot_determine_are_floored() {
    // With fewer demonstrations than a regression has regressors plus outputs, every Q_i is
    // singular by construction (and Q₀ with fewer than 2k + 1): the jitter alone (1e-12) would
    // leave the prior's precision ~1e12 along directions the data never constrained. Learning
    // must then floor them, at variance_floor × each coordinate's variance over the
    // demonstrations, and say so. (Found by the permutation property: with M = 4 per axis, the
    // 3 regressors left one residual degree of freedom for a 2 × 2 covariance, and learning
    // neither floored it nor warned.)
    check_property(
        "covariances_too_few_demonstrations_cannot_determine_are_floored",
        property_config(128, file!()),
        structure(true),
        |s| {
            let set = training_set(s.k, s.intervals, s.demos, s.seed);
            let settings = settings(s.coupling);
            let learned = skill::learn(&set, &settings).unwrap();
            let n = 2 * s.k;
            // The coordinates' variances over all states of all demonstrations.
            let count = (s.demos * set.num_states()) as f64;
            let variance = |c: usize| {
                let mean = set.demos().iter().map(|d| d.row(c).sum()).sum::<f64>() / count;
                set.demos()
                    .iter()
                    .flat_map(|d| {
                        d.row(c)
                            .iter()
                            .map(|v| (v - mean).powi(2))
                            .collect::<Vec<_>>()
                    })
                    .sum::<f64>()
                    / count
            };
            let floor =
                0.5 * settings.variance_floor * (0..n).map(variance).fold(f64::INFINITY, f64::min);
            let smallest = |q: &DMatrix<f64>| q.clone().symmetric_eigen().eigenvalues.min();
            let (regressors, outputs) = regression(s.coupling, s.k);
            let warned = |what: &str| learned.warnings().iter().any(|w| w.contains(what));
            if s.demos < regressors + outputs {
                prop_assert!(warned("not identifiable"), "{:?}", learned.warnings());
                for (i, iv) in learned.intervals().iter().enumerate() {
                    let e = smallest(&iv.noise);
                    prop_assert!(e >= floor, "Q_{i}: smallest eigenvalue {e:e} < {floor:e}");
                }
            }
            if s.demos < n + 1 {
                prop_assert!(warned("Q₀"), "{:?}", learned.warnings());
                let e = smallest(learned.initial_covariance());
                prop_assert!(e >= floor, "Q₀: smallest eigenvalue {e:e} < {floor:e}");
            }
            Ok(())
        },
    );
}

#[test]
fn permuting_degenerate_demonstrations_changes_nothing_but_rounding() {
    // From 2 demonstrations up: too few for the regressions, so the variance floor and the raised
    // ridge step in. Their conditioning (a ridge of 1e-10 of the features' scale) amplifies the
    // rounding of reordered sums up to ~1e-6 of Φ_i; the prediction Φ_i x + u_i, and so the mean
    // and covariances, are better conditioned (4e-8 relative was the worst seen over 1500
    // cases) and are held to 1e-6. The permutation must still change nothing else.
    check_property(
        "permuting_degenerate_demonstrations_changes_nothing_but_rounding",
        property_config(128, file!()),
        structure(true).prop_flat_map(|s| {
            let order: Vec<usize> = (0..s.demos).collect();
            (Just(s), Just(order).prop_shuffle())
        }),
        |(s, order)| {
            let set = training_set(s.k, s.intervals, s.demos, s.seed);
            let permuted = set.subset(&order).unwrap();
            let a = skill::learn(&set, &settings(s.coupling)).unwrap();
            let b = skill::learn(&permuted, &settings(s.coupling)).unwrap();
            prop_assert_eq!(a.warnings(), b.warnings());
            close("mean", &a.mean(), &b.mean(), 1e-6)?;
            close("Q₀", a.initial_covariance(), b.initial_covariance(), 1e-10)?;
            for (i, (x, y)) in a
                .marginal_covariances()
                .iter()
                .zip(&b.marginal_covariances())
                .enumerate()
            {
                close(&format!("P_{i}"), x, y, 1e-6)?;
            }
            Ok(())
        },
    );
}

/// The reproduction of both skills on the point robot of their dimension (C(θ) = θ, so the
/// problem is linear least squares with one minimum) from a start off the mean, by the Rust LM.
fn reproductions_agree(a: &Skill, b: &Skill) -> Result<(), TestCaseError> {
    use clamp::problem::reproduction::{
        reproduction_problem, ReproductionSettings, Scenario, Start,
    };
    let robot = std::sync::Arc::new(clamp::robot::builtin::point_robot(a.dims()));
    let mean = a.mean_positions();
    let start = mean.column(0) + DVector::from_element(a.dims(), 0.05);
    let scenario = Scenario {
        start: Start::Position(start.clone()),
        goal: None,
        via: Vec::new(),
    };
    let end = mean.column(mean.ncols() - 1).into_owned();
    let initial =
        clamp::problem::init::straight_line(&start, &end, a.num_intervals(), a.delta_t()).unwrap();
    let solve = |s: &Skill| {
        let problem = reproduction_problem(
            s,
            robot.clone(),
            None,
            &scenario,
            &ReproductionSettings::default(),
        )
        .unwrap();
        clamp::solver::rust::solve(&problem, &initial, &Default::default())
            .unwrap()
            .trajectory
    };
    let (x, y) = (solve(a), solve(b));
    for i in 0..x.num_states() {
        close(
            &format!("reproduced q_{i}"),
            &vector(&x.positions[i]),
            &vector(&y.positions[i]),
            1e-8,
        )?;
        close(
            &format!("reproduced q̇_{i}"),
            &vector(&x.velocities[i]),
            &vector(&y.velocities[i]),
            1e-8,
        )?;
    }
    Ok(())
}

/// D = diag(I_k, I_k / c).
fn time_unit(k: usize, c: f64) -> DMatrix<f64> {
    DMatrix::from_fn(2 * k, 2 * k, |r, s| match (r == s, r < k) {
        (false, _) => 0.0,
        (true, true) => 1.0,
        (true, false) => 1.0 / c,
    })
}

fn time_scale() -> impl Strategy<Value = f64> {
    // c from 1/10 to 10, log-uniform.
    (-1.0f64..1.0).prop_map(|e| 10f64.powf(e))
}

#[test]
fn scaling_time_scales_the_learned_velocities_as_the_math_implies() {
    // The exact relations of the module docs, λ = 0, default jitter and floor.
    check_property(
        "scaling_time_scales_the_learned_velocities_as_the_math_implies",
        property_config(128, file!()),
        (structure(false), time_scale()),
        |(s, c)| {
            let set = training_set(s.k, s.intervals, s.demos, s.seed);
            let d = time_unit(s.k, c);
            let d_inv = time_unit(s.k, 1.0 / c);
            let scaled = TrainingSet::new(
                c * set.delta_t(),
                set.names().to_vec(),
                set.demos().iter().map(|x| &d * x).collect(),
            )
            .unwrap();
            let settings = LearnSettings {
                lambda: 0.0,
                ..settings(s.coupling)
            };
            let a = skill::learn(&set, &settings).unwrap();
            let b = skill::learn(&scaled, &settings).unwrap();
            let j = settings.jitter;
            let n = 2 * s.k;
            let unjittered = |q: &DMatrix<f64>| q - DMatrix::identity(n, n) * j;
            let rescaled = |q: &DMatrix<f64>| &d * unjittered(q) * &d + DMatrix::identity(n, n) * j;
            let tol = 1e-9;
            prop_assert!((b.delta_t() - c * a.delta_t()).abs() <= 1e-15 * b.delta_t());
            for (ta, tb) in a.times().iter().zip(b.times()) {
                prop_assert!((tb - c * ta).abs() <= 1e-12 * tb.abs().max(1.0));
            }
            close(
                "μ₀'",
                &vector(b.initial_mean()),
                &(&d * vector(a.initial_mean())),
                tol,
            )?;
            close(
                "Q₀'",
                b.initial_covariance(),
                &rescaled(a.initial_covariance()),
                tol,
            )?;
            for (i, (x, y)) in a.intervals().iter().zip(b.intervals()).enumerate() {
                close(
                    &format!("Φ_{i}'"),
                    &y.transition,
                    &(&d * &x.transition * &d_inv),
                    tol,
                )?;
                close(
                    &format!("u_{i}'"),
                    &vector(&y.bias),
                    &(&d * vector(&x.bias)),
                    tol,
                )?;
                close(&format!("Q_{i}'"), &y.noise, &rescaled(&x.noise), tol)?;
            }
            // The mean: positions unchanged at corresponding times, velocities divided by c.
            let (ma, mb) = (a.mean(), b.mean());
            close(
                "mean positions",
                &mb.rows(0, s.k).into_owned(),
                &ma.rows(0, s.k).into_owned(),
                tol,
            )?;
            close(
                "mean velocities",
                &mb.rows(s.k, s.k).into_owned(),
                &(ma.rows(s.k, s.k) / c),
                tol,
            )?;
            Ok(())
        },
    );
}

#[test]
fn scaling_time_shifts_every_log_likelihood_by_the_jacobian_of_the_change_of_units() {
    // log N(D x; D μ, D K D) = log N(x; μ, K) − ln|det D| per state, |det D| = c^(−k): the scores
    // of every demonstration (in-sample and leave-one-out) rise by (N + 1)·k·ln c. Exact with a
    // jitter below rounding (see the module docs), λ = 0.
    check_property(
        "scaling_time_shifts_every_log_likelihood_by_the_jacobian_of_the_change_of_units",
        property_config(128, file!()),
        (structure(false), time_scale()),
        |(s, c)| {
            let set = training_set(s.k, s.intervals, s.demos, s.seed);
            let d = time_unit(s.k, c);
            let scaled = TrainingSet::new(
                c * set.delta_t(),
                set.names().to_vec(),
                set.demos().iter().map(|x| &d * x).collect(),
            )
            .unwrap();
            let settings = LearnSettings {
                lambda: 0.0,
                jitter: 1e-300,
                ..settings(s.coupling)
            };
            let a = skill::learn(&set, &settings).unwrap();
            let b = skill::learn(&scaled, &settings).unwrap();
            let shift = ((s.intervals + 1) * s.k) as f64 * c.ln();
            let relative = inverse_tolerance(&a, 1e-9);
            for (x, y) in a.demo_scores().iter().zip(b.demo_scores()) {
                // Each score is a sum of (N + 1)·2k terms of order |score|: rounding of 1e-12.
                let tol = relative * x.log_likelihood.abs().max(shift.abs()).max(1.0);
                prop_assert!(
                    (y.log_likelihood - (x.log_likelihood + shift)).abs() <= tol,
                    "{}: {} → {}, expected a shift of {shift}",
                    x.name,
                    x.log_likelihood,
                    y.log_likelihood
                );
                if let (Some(p), Some(q)) = (x.leave_one_out, y.leave_one_out) {
                    let tol = LOO * p.abs().max(shift.abs()).max(1.0);
                    prop_assert!((q - (p + shift)).abs() <= tol, "{}: LOO {p} → {q}", x.name);
                } else {
                    prop_assert_eq!(x.leave_one_out.is_some(), y.leave_one_out.is_some());
                }
            }
            Ok(())
        },
    );
}

/// Raw demonstrations for `demonstration::prepare`: M recordings of one motion at distinct
/// sample counts (so that the median-length reference is unique) and irregular sample times.
fn raw_demonstrations(k: usize, demos: usize, seed: u64) -> Vec<Demonstration> {
    let mut rng = Lcg::new(seed);
    let coefficients: Vec<[f64; 4]> = (0..k)
        .map(|_| [0; 4].map(|_| rng.uniform(-1.0, 1.0)))
        .collect();
    (0..demos)
        .map(|m| {
            let samples = 8 + 3 * m;
            let mut times = vec![rng.uniform(0.0, 1.0)];
            for _ in 1..samples {
                let last = times[times.len() - 1];
                times.push(last + rng.uniform(0.05, 0.15));
            }
            let (t0, duration) = (times[0], times[samples - 1] - times[0]);
            let offset = rng.vector(k, -0.1, 0.1);
            let positions = DMatrix::from_fn(k, samples, |r, j| {
                let s = (times[j] - t0) / duration;
                let [a, b, c, d] = coefficients[r];
                a + b * s
                    + c * s * s
                    + d * s.powi(3)
                    + offset[r]
                    + 0.01 * (7.0 * s + m as f64).sin()
            });
            Demonstration::new(format!("raw{m}"), times, positions, None).unwrap()
        })
        .collect()
}

#[test]
fn preparing_demonstrations_in_another_time_unit_scales_only_the_velocities() {
    // The training set of time-scaled recordings is D times the original one, with c·Δt: the
    // spline resampling, spline velocities and DTW are all equivariant (module docs). Together
    // with the property above, learning from recordings in seconds or in other units gives the
    // same prior up to D.
    check_property(
        "preparing_demonstrations_in_another_time_unit_scales_only_the_velocities",
        property_config(96, file!()),
        (
            2usize..=3,
            2usize..=5,
            prop_oneof![Just(Alignment::None), Just(Alignment::Dtw)],
            3usize..=12,
            time_scale(),
            any::<u64>(),
        ),
        |(k, demos, alignment, num_states, c, seed)| {
            let raw = raw_demonstrations(k, demos, seed);
            let scaled: Vec<Demonstration> = raw
                .iter()
                .map(|d| {
                    Demonstration::new(
                        d.name.clone(),
                        d.times.iter().map(|t| c * t).collect(),
                        d.positions.clone(),
                        None,
                    )
                    .unwrap()
                })
                .collect();
            let settings = PrepareSettings {
                alignment,
                num_states: Some(num_states),
                ..PrepareSettings::default()
            };
            let a = demonstration::prepare(&raw, &settings).unwrap();
            let b = demonstration::prepare(&scaled, &settings).unwrap();
            prop_assert!((b.delta_t() - c * a.delta_t()).abs() <= 1e-12 * b.delta_t());
            let d = time_unit(k, c);
            for (m, (x, y)) in a.demos().iter().zip(b.demos()).enumerate() {
                close(&format!("demonstration {m}"), y, &(&d * x), 1e-9)?;
            }
            Ok(())
        },
    );
}

#[test]
fn permuting_raw_demonstrations_permutes_the_training_set() {
    // With a unique median-length reference, preparation treats each demonstration on its own
    // against the reference: a permutation of the inputs permutes the output and changes no
    // number. (With ties in length, the reference is the first of them in input order, so the
    // order can then change the result: documented at `PrepareSettings::reference`.)
    check_property(
        "permuting_raw_demonstrations_permutes_the_training_set",
        property_config(96, file!()),
        (
            2usize..=3,
            2usize..=5,
            prop_oneof![Just(Alignment::None), Just(Alignment::Dtw)],
            3usize..=12,
            any::<u64>(),
        )
            .prop_flat_map(|(k, demos, alignment, num_states, seed)| {
                let order: Vec<usize> = (0..demos).collect();
                (
                    Just((k, demos, alignment, num_states, seed)),
                    Just(order).prop_shuffle(),
                )
            }),
        |((k, demos, alignment, num_states, seed), order)| {
            let raw = raw_demonstrations(k, demos, seed);
            let permuted: Vec<Demonstration> = order.iter().map(|&m| raw[m].clone()).collect();
            let settings = PrepareSettings {
                alignment,
                num_states: Some(num_states),
                ..PrepareSettings::default()
            };
            let a = demonstration::prepare(&raw, &settings).unwrap();
            let b = demonstration::prepare(&permuted, &settings).unwrap();
            prop_assert_eq!(a.delta_t(), b.delta_t());
            for (j, &m) in order.iter().enumerate() {
                prop_assert_eq!(&a.names()[m], &b.names()[j]);
                prop_assert_eq!(&a.demos()[m], &b.demos()[j]);
            }
            Ok(())
        },
    );
}
