//! Learning a skill and the prior it defines, checked against known systems, dense formulas and
//! the real box_closing demonstrations.

mod common;

use clamp::demonstration::{self, Alignment, LoadSettings, PrepareSettings, TrainingSet};
use clamp::skill::{self, Coupling, Interval, LearnSettings, Skill, SkillParts, StandardNormal};
use common::Lcg;
use nalgebra::{DMatrix, DVector};
use std::path::Path;

fn box_closing() -> TrainingSet {
    let load = LoadSettings {
        delta_t: Some(0.16),
        ..LoadSettings::default()
    };
    let demos = demonstration::load(Path::new("data/box_closing"), &load).unwrap();
    let prepare = PrepareSettings {
        alignment: Alignment::None,
        ..PrepareSettings::default()
    };
    demonstration::prepare(&demos, &prepare).unwrap()
}

/// Gaussian draws from the common generator (Box–Muller), so the tests need no RNG crate.
fn normal(rng: &mut Lcg) -> f64 {
    let u1 = rng.uniform(1e-12, 1.0);
    let u2 = rng.uniform(0.0, 1.0);
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

fn chol_sample(q: &DMatrix<f64>, rng: &mut Lcg) -> DVector<f64> {
    let l = q.clone().cholesky().unwrap().l();
    let n = q.nrows();
    l * DVector::from_fn(n, |_, _| normal(rng))
}

/// A known LTV system with 2k-dimensional states and per-axis (block) or full structure.
fn known_system(
    k: usize,
    intervals: usize,
    per_axis: bool,
    rng: &mut Lcg,
) -> (DVector<f64>, DMatrix<f64>, Vec<Interval>) {
    let n = 2 * k;
    let mask = |r: usize, c: usize| !per_axis || r % k == c % k;
    let mu0 = rng.vector(n, -1.0, 1.0);
    let q0 = {
        let a = DMatrix::from_fn(n, n, |r, c| {
            if mask(r, c) {
                rng.uniform(-0.3, 0.3)
            } else {
                0.0
            }
        });
        &a * a.transpose() + DMatrix::identity(n, n) * 0.05
    };
    let ivs = (0..intervals)
        .map(|_| {
            let phi = DMatrix::from_fn(n, n, |r, c| {
                if !mask(r, c) {
                    0.0
                } else if r == c {
                    rng.uniform(0.7, 1.1)
                } else {
                    rng.uniform(-0.3, 0.3)
                }
            });
            let a = DMatrix::from_fn(n, n, |r, c| {
                if mask(r, c) {
                    rng.uniform(-0.2, 0.2)
                } else {
                    0.0
                }
            });
            Interval {
                transition: phi,
                bias: rng.vector(n, -0.5, 0.5),
                noise: &a * a.transpose() + DMatrix::identity(n, n) * 0.01,
            }
        })
        .collect();
    (mu0, q0, ivs)
}

fn simulate(
    mu0: &DVector<f64>,
    q0: &DMatrix<f64>,
    ivs: &[Interval],
    m: usize,
    rng: &mut Lcg,
) -> TrainingSet {
    let n = mu0.len();
    let states = (0..m)
        .map(|_| {
            let mut s = DMatrix::zeros(n, ivs.len() + 1);
            s.set_column(0, &(mu0 + chol_sample(q0, rng)));
            for (i, iv) in ivs.iter().enumerate() {
                let next = &iv.transition * s.column(i) + &iv.bias + chol_sample(&iv.noise, rng);
                s.set_column(i + 1, &next);
            }
            s
        })
        .collect();
    TrainingSet::new(0.1, (0..m).map(|j| format!("sim{j}")).collect(), states).unwrap()
}

/// Checks the learned parameters against the truth within `z` standard errors of the estimators,
/// computed from the sample itself: SE(Φ_rc)² = Q_rr (S⁻¹)_cc with S the centred Gram over the
/// demonstrations of the coupled coordinates, SE(u_r)² = Q_rr (1/M + x̄ᵀ S⁻¹ x̄), and
/// SE(Q_rc)² = (Q_rr Q_cc + Q_rc²)/(M − 1) (Wishart).
fn assert_recovered(
    set: &TrainingSet,
    learned: &Skill,
    truth: &[Interval],
    per_axis: bool,
    z: f64,
) {
    let m = set.num_demos() as f64;
    let n = 2 * set.dims();
    let k = set.dims();
    let mut worst: f64 = 0.0;
    for (i, (got, want)) in learned.intervals().iter().zip(truth).enumerate() {
        for r in 0..n {
            // Coordinates the regression of output r uses.
            let cols: Vec<usize> = (0..n).filter(|&c| !per_axis || c % k == r % k).collect();
            let mean = DVector::from_fn(cols.len(), |j, _| {
                set.demos().iter().map(|d| d[(cols[j], i)]).sum::<f64>() / m
            });
            let mut s = DMatrix::zeros(cols.len(), cols.len());
            for d in set.demos() {
                let x = DVector::from_fn(cols.len(), |j, _| d[(cols[j], i)]) - &mean;
                s += &x * x.transpose();
            }
            let s_inv = s.try_inverse().unwrap();
            let qrr = want.noise[(r, r)];
            for (j, &c) in cols.iter().enumerate() {
                let se = (qrr * s_inv[(j, j)]).sqrt();
                let dev = (got.transition[(r, c)] - want.transition[(r, c)]).abs() / se;
                assert!(
                    dev < z,
                    "interval {i}: Φ[{r}][{c}] = {} vs {} ({dev:.1} SE)",
                    got.transition[(r, c)],
                    want.transition[(r, c)]
                );
                worst = worst.max(dev);
            }
            let se_u = (qrr * (1.0 / m + (mean.transpose() * &s_inv * &mean)[(0, 0)])).sqrt();
            let dev = (got.bias[r] - want.bias[r]).abs() / se_u;
            assert!(
                dev < z,
                "interval {i}: u[{r}] = {} vs {} ({dev:.1} SE)",
                got.bias[r],
                want.bias[r]
            );
            for c in cols.iter().copied() {
                let se = ((want.noise[(r, r)] * want.noise[(c, c)] + want.noise[(r, c)].powi(2))
                    / (m - 1.0))
                    .sqrt();
                let dev = (got.noise[(r, c)] - want.noise[(r, c)]).abs() / se;
                assert!(
                    dev < z,
                    "interval {i}: Q[{r}][{c}] = {} vs {} ({dev:.1} SE)",
                    got.noise[(r, c)],
                    want.noise[(r, c)]
                );
            }
            if per_axis {
                for c in (0..n).filter(|c| !cols.contains(c)) {
                    assert_eq!(got.transition[(r, c)], 0.0);
                    assert_eq!(got.noise[(r, c)], 0.0);
                }
            }
        }
    }
    assert!(worst > 0.0);
}

#[test]
fn ltv_parameters_are_recovered_from_many_simulated_demonstrations() {
    // 5 standard errors: with ~300 estimated numbers per case, a false alarm has probability
    // about 300 × 6e-7; a wrong estimator (a biased Q normalisation, a regularised bias, a
    // swapped Φ) is off by far more at M = 3000.
    for (per_axis, coupling, seed) in [(true, Coupling::PerAxis, 11), (false, Coupling::Full, 12)] {
        let mut rng = Lcg::new(seed);
        let (mu0, q0, truth) = known_system(2, 6, per_axis, &mut rng);
        let set = simulate(&mu0, &q0, &truth, 3000, &mut rng);
        let settings = LearnSettings {
            coupling,
            leave_one_out: false,
            ..LearnSettings::default()
        };
        let learned = skill::learn(&set, &settings).unwrap();
        assert!(learned.warnings().is_empty(), "{:?}", learned.warnings());
        assert_recovered(&set, &learned, &truth, per_axis, 5.0);
        // μ₀ and Q₀ are the sample mean and covariance of the first states.
        let m = 3000f64;
        for r in 0..4 {
            let se = (q0[(r, r)] / m).sqrt();
            assert!((learned.initial_mean()[r] - mu0[r]).abs() < 5.0 * se);
            let se = (2.0 * q0[(r, r)].powi(2) / (m - 1.0)).sqrt();
            assert!((learned.initial_covariance()[(r, r)] - q0[(r, r)]).abs() < 5.0 * se);
        }
    }
}

#[test]
fn per_axis_learning_of_a_coupled_system_is_detectably_wrong() {
    // The recovery check can fail: fitting a fully coupled system per axis leaves out the
    // cross terms and the check must notice.
    let mut rng = Lcg::new(5);
    let (mu0, q0, truth) = known_system(2, 3, false, &mut rng);
    let set = simulate(&mu0, &q0, &truth, 3000, &mut rng);
    let settings = LearnSettings {
        leave_one_out: false,
        ..LearnSettings::default()
    };
    let learned = skill::learn(&set, &settings).unwrap();
    let caught = std::panic::catch_unwind(|| assert_recovered(&set, &learned, &truth, false, 5.0));
    assert!(caught.is_err());
}

/// A random small skill (k = 2, N = 4), built from parts.
fn small_skill(seed: u64) -> Skill {
    let mut rng = Lcg::new(seed);
    let (mu0, q0, ivs) = known_system(2, 4, false, &mut rng);
    Skill::from_parts(SkillParts {
        dims: 2,
        delta_t: 0.2,
        lambda: 1e-10,
        coupling: Coupling::Full,
        num_demos: 0,
        initial_mean: mu0,
        initial_covariance: q0,
        intervals: ivs,
        demo_scores: Vec::new(),
        demonstrations: None,
        warnings: Vec::new(),
        record: None,
    })
    .unwrap()
}

/// K = A Q Aᵀ with A built densely from the transitions, as the paper's eq. 8 writes it.
fn dense_k(skill: &Skill) -> DMatrix<f64> {
    let n = skill.state_dim();
    let s = skill.num_states();
    let mut a = DMatrix::zeros(n * s, n * s);
    for j in 0..s {
        let mut block = DMatrix::identity(n, n);
        for i in j..s {
            if i > j {
                block = &skill.interval(i - 1).transition * block;
            }
            a.view_mut((i * n, j * n), (n, n)).copy_from(&block);
        }
    }
    let mut q = DMatrix::zeros(n * s, n * s);
    q.view_mut((0, 0), (n, n))
        .copy_from(skill.initial_covariance());
    for i in 0..skill.num_intervals() {
        q.view_mut(((i + 1) * n, (i + 1) * n), (n, n))
            .copy_from(&skill.interval(i).noise);
    }
    &a * q * a.transpose()
}

#[test]
fn block_tridiagonal_precision_equals_the_dense_inverse_of_k() {
    let skill = small_skill(3);
    let k = dense_k(&skill);
    let k_inv = k.clone().try_inverse().unwrap();
    let precision = skill.precision();
    assert_eq!(precision.diagonal.len(), skill.num_states());
    assert_eq!(precision.lower.len(), skill.num_intervals());
    let dense = precision.to_dense();
    let err = (&dense - &k_inv).amax() / k_inv.amax();
    assert!(err < 1e-10, "relative error {err:e}");
    // Blocks beyond the first off-diagonal of K⁻¹ vanish; K itself is dense.
    let n = skill.state_dim();
    assert!(k_inv.view((3 * n, 0), (n, n)).amax() < 1e-9 * k_inv.amax());
    assert!(k.view((3 * n, 0), (n, n)).amax() > 1e-3);
    // The prior's own dense covariance and marginals agree with A Q Aᵀ.
    assert!((skill.dense_covariance() - &k).amax() < 1e-12 * k.amax());
    for (i, p) in skill.marginal_covariances().iter().enumerate() {
        assert!((p - k.view((i * n, i * n), (n, n))).amax() < 1e-12 * k.amax());
    }
    let x = DVector::from_fn(n * skill.num_states(), |r, _| (r as f64 * 0.7).sin());
    assert!((precision.mul_vector(&x) - &dense * &x).amax() < 1e-9 * dense.amax());
}

#[test]
fn log_likelihood_equals_the_dense_gaussian_density() {
    let skill = small_skill(4);
    let k = dense_k(&skill);
    let n = skill.state_dim();
    let s = skill.num_states();
    let mean = skill.mean();
    // μ = A u: the mean recursion against the dense product.
    let mut rng = Lcg::new(9);
    let x = DMatrix::from_fn(n, s, |r, c| mean[(r, c)] + rng.uniform(-0.5, 0.5));
    let d = DVector::from_iterator(n * s, (&x - &mean).iter().copied());
    let chol = k.cholesky().unwrap();
    let quad = (d.transpose() * chol.solve(&d))[(0, 0)];
    let log_det = 2.0 * chol.l().diagonal().iter().map(|v| v.ln()).sum::<f64>();
    let dense =
        -0.5 * quad - 0.5 * log_det - 0.5 * (n * s) as f64 * (2.0 * std::f64::consts::PI).ln();
    let ll = skill.log_likelihood(&x).unwrap();
    assert!(
        (ll - dense).abs() < 1e-9 * dense.abs().max(1.0),
        "{ll} vs {dense}"
    );
    assert!(skill.log_likelihood(&mean).unwrap() > ll);
    assert!(skill.log_likelihood(&DMatrix::zeros(n, s + 1)).is_err());
}

#[test]
fn samples_have_the_prior_mean_and_marginal_covariances() {
    let skill = small_skill(6);
    let mut normal = StandardNormal::new(42);
    let count = 20000;
    let n = skill.state_dim();
    let samples: Vec<DMatrix<f64>> = (0..count)
        .map(|_| skill.sample(&mut || normal.draw()))
        .collect();
    let mean = skill.mean();
    let cov = skill.marginal_covariances();
    for i in 0..skill.num_states() {
        for r in 0..n {
            let m = samples.iter().map(|s| s[(r, i)]).sum::<f64>() / count as f64;
            let se = (cov[i][(r, r)] / count as f64).sqrt();
            assert!((m - mean[(r, i)]).abs() < 5.0 * se, "state {i} coord {r}");
            let v =
                samples.iter().map(|s| (s[(r, i)] - m).powi(2)).sum::<f64>() / (count - 1) as f64;
            let se = (2.0 / count as f64).sqrt() * cov[i][(r, r)];
            assert!(
                (v - cov[i][(r, r)]).abs() < 5.0 * se,
                "state {i} coord {r}: {v} vs {}",
                cov[i][(r, r)]
            );
        }
    }
}

/// docs/math.md §3 written out densely for one interval and axis:
/// A = (Y Zᵀ)(Z Zᵀ + λ diag(0, 1, 1))⁻¹, V = (Y − A Z)(Y − A Z)ᵀ / (M − 1) + 1e-12·I.
fn dense_per_axis(
    set: &TrainingSet,
    i: usize,
    a: usize,
    lambda: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let k = set.dims();
    let m = set.num_demos();
    let z = DMatrix::from_fn(3, m, |r, c| match r {
        0 => 1.0,
        1 => set.demo(c)[(a, i)],
        _ => set.demo(c)[(k + a, i)],
    });
    let y = DMatrix::from_fn(2, m, |r, c| {
        set.demo(c)[(if r == 0 { a } else { k + a }, i + 1)]
    });
    let reg = DMatrix::from_diagonal(&DVector::from_vec(vec![0.0, lambda, lambda]));
    let gram = &z * z.transpose() + reg;
    let a_mat = (&y * z.transpose()) * gram.lu().try_inverse().unwrap();
    let r = &y - &a_mat * &z;
    let v = &r * r.transpose() / (m - 1) as f64 + DMatrix::identity(2, 2) * 1e-12;
    (a_mat, v)
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

#[test]
fn box_closing_per_axis_fit_equals_the_dense_spec_formulas() {
    let set = box_closing();
    assert_eq!((set.num_demos(), set.num_states(), set.dims()), (6, 250, 3));
    assert!((set.delta_t() - 0.16).abs() < 1e-12);
    // The training data are the recorded numbers: demo_01's second row.
    assert_eq!(set.demo(0)[(0, 1)], 0.1117824173);
    assert_eq!(set.demo(0)[(3, 1)], -0.000821533905);
    let clamp_like = LearnSettings {
        variance_floor: 0.0,
        leave_one_out: false,
        ..LearnSettings::default()
    };
    let learned = skill::learn(&set, &clamp_like).unwrap();
    let k = 3;
    let mut worst = [0.0f64; 3];
    for i in 0..set.num_intervals() {
        let iv = learned.interval(i);
        for a in 0..k {
            let (am, v) = dense_per_axis(&set, i, a, 1e-10);
            let idx = [a, k + a];
            for r in 0..2 {
                // u_i is A's first column, Φ_i the rest; scaled by the size of the terms they
                // multiply so that the comparison is about predictions, not raw coefficients.
                let target_scale = set
                    .demos()
                    .iter()
                    .map(|d| d[(idx[r], i + 1)].abs())
                    .fold(1e-300, f64::max);
                worst[0] = worst[0].max(rel(iv.bias[idx[r]], am[(r, 0)], target_scale));
                for c in 0..2 {
                    let x_scale = set
                        .demos()
                        .iter()
                        .map(|d| d[(idx[c], i)].abs())
                        .fold(1e-300, f64::max);
                    worst[1] = worst[1].max(rel(
                        iv.transition[(idx[r], idx[c])],
                        am[(r, c + 1)],
                        target_scale / x_scale,
                    ));
                    let q_scale = (v[(r, r)] * v[(c, c)]).sqrt();
                    worst[2] = worst[2].max(rel(iv.noise[(idx[r], idx[c])], v[(r, c)], q_scale));
                }
            }
            // Per axis: no coupling across axes.
            for other in (0..2 * k).filter(|c| c % k != a) {
                assert_eq!(iv.transition[(a, other)], 0.0);
                assert_eq!(iv.noise[(a, other)], 0.0);
            }
        }
    }
    assert!(
        worst[0] < 1e-6 && worst[1] < 1e-6 && worst[2] < 1e-6,
        "relative errors u, Φ, Q: {worst:?}"
    );
    // μ₀ and Q₀: mean and covariance (M − 1) of the first states, plus 1e-12·I.
    let m = set.num_demos() as f64;
    let mu0 = set
        .demos()
        .iter()
        .map(|d| d.column(0).into_owned())
        .sum::<DVector<f64>>()
        / m;
    let mut q0 = DMatrix::identity(6, 6) * 1e-12;
    for d in set.demos() {
        let e = d.column(0) - &mu0;
        q0 += &e * e.transpose() / (m - 1.0);
    }
    assert!((learned.initial_mean() - &mu0).amax() < 1e-15);
    assert!((learned.initial_covariance() - &q0).amax() < 1e-15);

    // The defaults differ only where the data cannot determine the covariance: 6 first states
    // cannot span 6 dimensions, so Q₀ is floored (and learning says so); every Q_i is CLAMP's.
    let default = skill::learn(
        &set,
        &LearnSettings {
            leave_one_out: false,
            ..LearnSettings::default()
        },
    )
    .unwrap();
    for (a, b) in default.intervals().iter().zip(learned.intervals()) {
        assert_eq!(a, b);
    }
    assert_eq!(default.warnings().len(), 1, "{:?}", default.warnings());
    assert!(default.warnings()[0].contains("Q₀"));
    let eig = default
        .initial_covariance()
        .clone()
        .symmetric_eigen()
        .eigenvalues;
    let eig_clamp = learned
        .initial_covariance()
        .clone()
        .symmetric_eigen()
        .eigenvalues;
    assert!(eig.min() > 100.0 * eig_clamp.min());
}

#[test]
fn demonstrations_score_higher_than_a_displaced_trajectory_and_scores_are_consistent() {
    let set = box_closing();
    let learned = skill::learn(&set, &LearnSettings::default()).unwrap();
    assert_eq!(learned.demo_scores().len(), 6);
    for (m, score) in learned.demo_scores().iter().enumerate() {
        assert_eq!(score.name, set.names()[m]);
        assert!((score.log_likelihood - learned.log_likelihood(set.demo(m)).unwrap()).abs() < 1e-6);
        // Leave-one-out: the skill learned from the other five.
        let rest = skill::learn(
            &set.without(m).unwrap(),
            &LearnSettings {
                leave_one_out: false,
                ..LearnSettings::default()
            },
        )
        .unwrap();
        let loo = rest.log_likelihood(set.demo(m)).unwrap();
        assert!((score.leave_one_out.unwrap() - loo).abs() < 1e-6 * loo.abs());
        assert!(score.leave_one_out.unwrap() < score.log_likelihood);
    }
    let mut shifted = learned.mean();
    for i in 0..shifted.ncols() {
        shifted[(2, i)] += 0.05;
    }
    let worst_demo = learned
        .demo_scores()
        .iter()
        .map(|s| s.log_likelihood)
        .fold(f64::INFINITY, f64::min);
    assert!(learned.log_likelihood(&shifted).unwrap() < worst_demo);
}

#[test]
fn learning_from_a_subset_uses_only_those_demonstrations() {
    let set = box_closing();
    let sub = set.subset(&[0, 2, 4, 5]).unwrap();
    assert_eq!(
        sub.names(),
        &[
            set.names()[0].clone(),
            set.names()[2].clone(),
            set.names()[4].clone(),
            set.names()[5].clone()
        ]
    );
    let learned = skill::learn(&sub, &LearnSettings::default()).unwrap();
    assert_eq!(learned.num_demos(), 4);
    assert!(set.subset(&[0, 9]).is_err());
    // The mean trajectory starts at the mean of the subset's first states.
    let mean = learned.mean_positions();
    let p0 = (0..4).map(|m| sub.demo(m)[(0, 0)]).sum::<f64>() / 4.0;
    assert!((mean[(0, 0)] - p0).abs() < 1e-12);
}

#[test]
fn zero_weights_exclude_a_demonstration_and_equal_weights_change_nothing() {
    let set = box_closing();
    let settings = LearnSettings {
        leave_one_out: false,
        ..LearnSettings::default()
    };
    // Scaling all weights changes nothing but the relative size of λ, so compare at λ = 0.
    let unridged = LearnSettings {
        lambda: 0.0,
        ..settings.clone()
    };
    let plain = skill::learn(&set, &unridged).unwrap();
    let ones = DMatrix::from_element(6, set.num_intervals(), 2.5);
    let weighted = skill::learn_weighted(&set, &unridged, &ones).unwrap();
    assert_eq!(plain.warnings(), weighted.warnings());
    for (a, b) in plain.intervals().iter().zip(weighted.intervals()) {
        assert!((&a.transition - &b.transition).amax() < 1e-8 * a.transition.amax());
        assert!((&a.noise - &b.noise).amax() < 1e-8 * a.noise.amax());
    }
    let mut w = DMatrix::from_element(6, set.num_intervals(), 1.0);
    w.row_mut(3).fill(0.0);
    let weighted = skill::learn_weighted(&set, &settings, &w).unwrap();
    let without = skill::learn(&set.without(3).unwrap(), &settings).unwrap();
    for (a, b) in without.intervals().iter().zip(weighted.intervals()) {
        assert!((&a.bias - &b.bias).amax() < 1e-9);
        assert!((&a.noise - &b.noise).amax() < 1e-9 * a.noise.amax());
    }
    let mut bad = w.clone();
    bad[(0, 5)] = f64::NAN;
    assert!(skill::learn_weighted(&set, &settings, &bad).is_err());
    let mut bad = DMatrix::zeros(6, set.num_intervals());
    bad[(0, 0)] = 1.0;
    let err = skill::learn_weighted(&set, &settings, &bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("interval 0"), "{err}");
}

fn assert_healthy(skill: &Skill) {
    let check = |m: &DMatrix<f64>, what: &str| {
        assert!(m.iter().all(|v| v.is_finite()), "{what} not finite");
        let e = m.clone().symmetric_eigen().eigenvalues;
        assert!(
            e.min() > 0.0 && e.max() / e.min() < 1e9,
            "{what}: eigenvalues {e}"
        );
    };
    check(skill.initial_covariance(), "Q0");
    for (i, iv) in skill.intervals().iter().enumerate() {
        check(&iv.noise, &format!("Q_{i}"));
        assert!(iv
            .transition
            .iter()
            .chain(iv.bias.iter())
            .all(|v| v.is_finite()));
    }
    let mean = skill.mean();
    assert!(skill.log_likelihood(&mean).unwrap().is_finite());
}

#[test]
fn identical_demonstrations_give_a_finite_well_conditioned_model_and_a_warning() {
    let set = box_closing();
    let same = TrainingSet::new(
        0.16,
        vec!["a".into(), "b".into(), "c".into(), "d".into()],
        vec![set.demo(1).clone(); 4],
    )
    .unwrap();
    for coupling in [Coupling::PerAxis, Coupling::Full] {
        for lambda in [1e-10, 0.0] {
            let learned = skill::learn(
                &same,
                &LearnSettings {
                    coupling,
                    lambda,
                    ..LearnSettings::default()
                },
            )
            .unwrap();
            assert_healthy(&learned);
            assert!(!learned.warnings().is_empty());
            assert!(
                learned.warnings().iter().any(|w| w.contains("identical")),
                "{:?}",
                learned.warnings()
            );
            // The mean is the demonstration.
            assert!((learned.mean() - set.demo(1)).amax() < 1e-9);
        }
    }
}

#[test]
fn too_few_demonstrations_are_regularised_with_a_warning() {
    let set = box_closing();
    let two = set.subset(&[0, 3]).unwrap();
    let learned = skill::learn(&two, &LearnSettings::default()).unwrap();
    assert_healthy(&learned);
    let text = learned.warnings().join("\n");
    assert!(
        text.contains("not identifiable") && text.contains("Q₀"),
        "{text}"
    );
    assert!(text.contains("leave-one-out"), "{text}");
    assert!(learned
        .demo_scores()
        .iter()
        .all(|s| s.leave_one_out.is_none()));
    // Full coupling needs (2k + 1) + 2k = 13 demonstrations (`regression_shape`); with 6 it warns
    // and stays healthy.
    let full = skill::learn(
        &set,
        &LearnSettings {
            coupling: Coupling::Full,
            ..LearnSettings::default()
        },
    )
    .unwrap();
    assert_healthy(&full);
    assert!(
        full.warnings().iter().any(|w| w.contains("at least 13")),
        "{:?}",
        full.warnings()
    );
    // One demonstration cannot be learned from.
    let err = set.subset(&[2]).unwrap_err().to_string();
    assert!(err.contains("at least 2"), "{err}");
}

#[test]
fn learning_settings_are_validated() {
    let set = box_closing();
    for s in [
        LearnSettings {
            lambda: -1.0,
            ..LearnSettings::default()
        },
        LearnSettings {
            lambda: f64::NAN,
            ..LearnSettings::default()
        },
        LearnSettings {
            jitter: 0.0,
            ..LearnSettings::default()
        },
        LearnSettings {
            variance_floor: -1.0,
            ..LearnSettings::default()
        },
    ] {
        assert!(skill::learn(&set, &s).is_err());
    }
}

#[test]
fn settings_that_overflow_the_covariances_are_refused_not_asserted() {
    // A variance floor this large makes every density underflow: an error, never a panic (the
    // Python package found it as a PanicException) nor a skill whose file would not load.
    let s = LearnSettings {
        variance_floor: 1e300,
        ..LearnSettings::default()
    };
    // Three 2-D demonstrations of 20 samples, as test_errors.py's.
    let demos: Vec<demonstration::Demonstration> = (0..3)
        .map(|m| {
            let p = DMatrix::from_fn(2, 20, |r, j| {
                let (x, y) = (j as f64 / 19.0, 3.0 * j as f64 / 19.0);
                if r == 0 {
                    x * (1.0 + 0.1 * m as f64)
                } else {
                    y.sin() + 0.01 * m as f64
                }
            });
            let t = (0..20).map(|j| j as f64 * 0.1).collect();
            demonstration::Demonstration::new(format!("demo {m}"), t, p, None).unwrap()
        })
        .collect();
    let set = demonstration::prepare(&demos, &PrepareSettings::default()).unwrap();
    let err = skill::learn(&set, &s).unwrap_err().to_string();
    assert!(err.contains("out of floating-point range"), "{err}");
}

#[test]
fn the_built_in_box_closing_example_is_the_shipped_data() {
    let demos = clamp::examples::box_closing_demonstrations().unwrap();
    assert_eq!(demos.len(), 6);
    for d in &demos {
        assert_eq!(d.num_samples(), 250);
        assert!(d.velocities.is_some());
        assert!((d.times[1] - clamp::examples::BOX_CLOSING_DT).abs() < 1e-15);
    }
    let skill = clamp::examples::box_closing_skill().unwrap();
    assert_eq!((skill.num_states(), skill.dims()), (250, 3));
    // Synthetic 2D skills of any length.
    let skill = clamp::examples::point2d_skill(12).unwrap();
    assert_eq!(
        (skill.num_states(), skill.dims(), skill.num_demos()),
        (12, 2, 7)
    );
}

/// A skill file holds the learned numbers to the last bit: a reproduction from a loaded skill is
/// the reproduction from the one in memory (serde_json's default parser can be an ulp off).
#[test]
fn a_skill_file_round_trips_bit_for_bit() {
    let skill = clamp::examples::box_closing_skill().unwrap();
    let text = clamp::skill::file::to_json(&skill).unwrap();
    let back = clamp::skill::file::from_json(&text).unwrap();
    assert!(
        back.parts() == skill.parts(),
        "a loaded skill differs from the saved one"
    );
}

/// max |a − b| over max |b|, for comparing learned matrices.
fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

/// Φ_i, u_i, Q_i, μ₀ and Q₀ of `a` equal `b`'s to a relative `tol`: each matrix against its
/// largest entry, u_i against the size of the states it moves (u_i = ȳ − Φ_i x̄ is a difference
/// of state-sized numbers, and rounds as they do).
fn assert_same_model(a: &Skill, b: &Skill, tol: f64, what: &str) {
    let vec = |v: &DVector<f64>| DMatrix::from_column_slice(v.len(), 1, v.as_slice());
    let state_scale = b.demonstrations().map_or(0.0, |set| {
        set.demos().iter().map(|d| d.amax()).fold(0.0, f64::max)
    });
    let mut worst = [0.0f64; 5];
    worst[0] = rel_diff(&vec(a.initial_mean()), &vec(b.initial_mean()));
    worst[1] = rel_diff(a.initial_covariance(), b.initial_covariance());
    for (x, y) in a.intervals().iter().zip(b.intervals()) {
        worst[2] = worst[2].max(rel_diff(&x.transition, &y.transition));
        worst[3] = worst[3].max((&x.bias - &y.bias).amax() / y.bias.amax().max(state_scale));
        worst[4] = worst[4].max(rel_diff(&x.noise, &y.noise));
    }
    assert_eq!(a.num_intervals(), b.num_intervals(), "{what}");
    assert!(
        worst.iter().all(|w| *w <= tol),
        "{what}: relative differences μ₀ {:e}, Q₀ {:e}, Φ {:e}, u {:e}, Q {:e} exceed {tol:e}",
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        worst[4]
    );
}

/// With the flat prior, adding demonstrations to a skill is learning from all of them at once:
/// box_closing's 3 + 3 per axis, and 6 + 6 simulated 2D demonstrations coupled (box_closing's 6
/// cannot determine a coupled fit in 3D, whose Φ_i would then be set by the ridge alone), with
/// equal weights and with per-sample weights; the scores, warnings and the statistics kept for
/// the next update agree too.
#[test]
fn an_update_with_the_flat_prior_equals_batch_learning_on_the_union() {
    let mut rng = Lcg::new(20);
    let (mu0, q0, truth) = known_system(2, 30, false, &mut rng);
    let simulated = simulate(&mu0, &q0, &truth, 12, &mut rng);
    for (set, coupling) in [
        (box_closing(), Coupling::PerAxis),
        (simulated, Coupling::Full),
    ] {
        let half = set.num_demos() / 2;
        let first = set.subset(&(0..half).collect::<Vec<_>>()).unwrap();
        let added = set
            .subset(&(half..set.num_demos()).collect::<Vec<_>>())
            .unwrap();
        let weights = DMatrix::from_fn(set.num_demos(), set.num_intervals(), |_, _| {
            rng.uniform(0.2, 1.5)
        });
        let top = weights.rows(0, half).into_owned();
        let bottom = weights.rows(half, half).into_owned();
        let settings = LearnSettings {
            coupling,
            ..LearnSettings::default()
        };
        let update = skill::UpdateSettings::default();
        // Equal weights.
        let batch = skill::learn(&set, &settings).unwrap();
        let updated = skill::learn(&first, &settings)
            .unwrap()
            .update(&added, None, &update)
            .unwrap();
        let what = format!("{} coupling, equal weights", coupling.name());
        assert_same_model(&updated, &batch, 1e-9, &what);
        assert_eq!(updated.num_demos(), set.num_demos());
        assert_eq!(updated.demonstrations(), batch.demonstrations());
        assert_eq!(updated.warnings(), batch.warnings(), "{what}");
        for (u, b) in updated.demo_scores().iter().zip(batch.demo_scores()) {
            assert_eq!(u.name, b.name);
            assert!((u.log_likelihood - b.log_likelihood).abs() < 1e-9 * b.log_likelihood.abs());
            // Leave-one-out scores are fitted from the kept demonstrations, as batch does.
            assert_eq!(u.leave_one_out, b.leave_one_out, "{what}");
        }
        let (ru, rb) = (updated.record().unwrap(), batch.record().unwrap());
        assert_eq!(ru.initial.count, set.num_demos());
        for (iu, ib) in ru.intervals.iter().zip(&rb.intervals) {
            for (u, b) in iu.iter().zip(ib) {
                assert_eq!(u.positive, b.positive);
                assert!(rel_diff(&u.sxx(), &b.sxx()) < 1e-9 && rel_diff(&u.syx(), &b.syx()) < 1e-9);
            }
        }
        // Per-sample weights.
        let batch = skill::learn_weighted(&set, &settings, &weights).unwrap();
        let updated = skill::learn_weighted(&first, &settings, &top)
            .unwrap()
            .update(&added, Some(&bottom), &update)
            .unwrap();
        let what = format!("{} coupling, weighted", coupling.name());
        assert_same_model(&updated, &batch, 1e-9, &what);
        assert_eq!(updated.record().unwrap().weights.as_ref(), Some(&weights));
        for (u, b) in updated.demo_scores().iter().zip(batch.demo_scores()) {
            assert!((u.log_likelihood - b.log_likelihood).abs() < 1e-9 * b.log_likelihood.abs());
        }
    }
}

/// Updates commute: A then B, B then A, and A ∪ B at once give the same model, and so does
/// adding demonstrations one at a time (as CLAMP's mainIncrementalCLAMP does) from a skill of 2.
#[test]
fn the_order_of_updates_does_not_matter() {
    let set = box_closing();
    let settings = LearnSettings {
        leave_one_out: false,
        ..LearnSettings::default()
    };
    let update = skill::UpdateSettings {
        leave_one_out: false,
    };
    let start = skill::learn(&set.subset(&[0, 1]).unwrap(), &settings).unwrap();
    let a = set.subset(&[2, 3]).unwrap();
    let b = set.subset(&[4, 5]).unwrap();
    let ab = start
        .update(&a, None, &update)
        .unwrap()
        .update(&b, None, &update)
        .unwrap();
    let ba = start
        .update(&b, None, &update)
        .unwrap()
        .update(&a, None, &update)
        .unwrap();
    let union = start
        .update(&set.subset(&[2, 3, 4, 5]).unwrap(), None, &update)
        .unwrap();
    assert_same_model(&ab, &union, 1e-9, "A then B against A ∪ B");
    assert_same_model(&ba, &union, 1e-9, "B then A against A ∪ B");
    assert_eq!(ba.demonstrations().unwrap().names()[2], set.names()[4]);
    let mut one_at_a_time = start.clone();
    for m in 2..6 {
        let one = TrainingSet::additions(
            set.delta_t(),
            vec![set.names()[m].clone()],
            vec![set.demo(m).clone()],
        )
        .unwrap();
        one_at_a_time = one_at_a_time.update(&one, None, &update).unwrap();
    }
    let batch = skill::learn(&set, &settings).unwrap();
    assert_same_model(&one_at_a_time, &batch, 1e-9, "one at a time against batch");
    assert_same_model(&union, &batch, 1e-9, "A ∪ B against batch");
}

/// What cannot be updated says why: a skill without learning statistics (a version-1 file),
/// demonstrations of another dimension or on other support states, bad weights.
#[test]
fn updates_refuse_what_does_not_fit_the_skill() {
    let set = box_closing();
    let update = skill::UpdateSettings::default();
    let learned =
        skill::learn(&set.subset(&[0, 1, 2]).unwrap(), &LearnSettings::default()).unwrap();
    let old = Skill::load(Path::new("tests/fixtures/small.skill.json")).unwrap();
    assert!(old.record().is_none());
    let err = old.update(&set, None, &update).unwrap_err().to_string();
    assert!(
        err.contains("version-1 skill file") && err.contains("learn it again"),
        "{err}"
    );
    let flat = |k: usize, states: usize| {
        TrainingSet::additions(
            0.16,
            vec!["two.csv".into()],
            vec![DMatrix::from_element(2 * k, states, 0.1)],
        )
        .unwrap()
    };
    let err = learned
        .update(&flat(2, set.num_states()), None, &update)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("2 position dimension(s)") && err.contains("the skill has 3"),
        "{err}"
    );
    let err = learned
        .update(&flat(3, 40), None, &update)
        .unwrap_err()
        .to_string();
    assert!(err.contains("40 support states"), "{err}");
    let added = set.subset(&[3, 4]).unwrap();
    let wrong = DMatrix::from_element(3, set.num_intervals(), 1.0);
    let err = learned
        .update(&added, Some(&wrong), &update)
        .unwrap_err()
        .to_string();
    assert!(err.contains("3 × 249") && err.contains("2 × 249"), "{err}");
    let mut negative = DMatrix::from_element(2, set.num_intervals(), 1.0);
    negative[(1, 7)] = -1.0;
    let err = learned
        .update(&added, Some(&negative), &update)
        .unwrap_err()
        .to_string();
    assert!(err.contains("[1][7] = -1"), "{err}");
    // A learned skill's record survives its file, and a loaded skill updates as the original.
    let text = clamp::skill::file::to_json(&learned).unwrap();
    let back = clamp::skill::file::from_json(&text).unwrap();
    assert!(back.parts() == learned.parts());
    let a = back.update(&added, None, &update).unwrap();
    let b = learned.update(&added, None, &update).unwrap();
    assert!(a.parts() == b.parts());
}

/// The mean distance of a skill's mean positions to `reference` (k × (N + 1)), metres.
fn mean_distance(skill: &Skill, reference: &DMatrix<f64>) -> f64 {
    let mean = skill.mean();
    let k = skill.dims();
    (0..skill.num_states())
        .map(|i| (mean.column(i).rows(0, k) - reference.column(i)).norm())
        .sum::<f64>()
        / skill.num_states() as f64
}

#[test]
fn obstacle_weighted_learning_follows_the_unobstructed_demonstrations_not_their_detours() {
    use clamp::examples::obstacle_weighted;
    let study = obstacle_weighted::run().unwrap();
    let (u, w) = (&study.unweighted, &study.weighted);
    let report = format!(
        "unweighted {:?} {:?} {:?} {:+.4}; weighted {:?} {:?} {:?} {:+.4}",
        u.prior_mean,
        u.free,
        u.moved,
        u.moved_clearance,
        w.prior_mean,
        w.free,
        w.moved,
        w.moved_clearance
    );
    // The prior mean itself (measured: 0.0016 m weighted, 0.0266 m unweighted, on average).
    assert!(w.prior_mean.mean < 0.2 * u.prior_mean.mean, "{report}");
    // (a) No obstacle (measured: mean 0.0064 m weighted, 0.0245 m unweighted; max 0.0236 and
    // 0.0506 m): the unweighted skill keeps an eighth of every detour, the weighted one not.
    assert!(w.free.mean < 0.4 * u.free.mean, "{report}");
    assert!(w.free.max < 0.6 * u.free.max, "{report}");
    // (b) Around a disc no demonstration had, both clear it (measured: by 0.062 and 0.093 m).
    // Away from it the weighted reproduction strays more (0.143 against 0.026 m): once pushed
    // off, it returns slowly, its demonstrations having never shown a return from a detour
    // (docs/learning.md).
    assert!(
        w.moved_clearance > 0.0 && u.moved_clearance > 0.0,
        "{report}"
    );
    // Every sample near its disc weighs less, and every interval keeps two demonstrations.
    assert!(study.weights.down_weighted() > 100, "{report}");
    // Where fewer than 5 demonstrations (a per-axis regression's parameters plus outputs) keep
    // their weight, the weights are tempered; the skill says so.
    assert!(study.weights.tempered_intervals().len() < 15, "{report}");
    assert!(w
        .skill
        .warnings()
        .iter()
        .any(|n| n.starts_with("obstacle-weighted learning (epsilon 0.3 m, sigma 0.001)")));
    assert!(!u
        .skill
        .warnings()
        .iter()
        .any(|n| n.contains("obstacle-weighted")));

    // The coupled fit gets the weights too, but 8 demonstrations are fewer than the 4k + 1 = 9
    // its regression needs: tempering makes it (nearly) the unweighted fit, instead of a mean
    // that interpolates the few free demonstrations and runs off (0.55 m with a 2k + 2 = 6
    // threshold, 330 m untempered, measured).
    let full = LearnSettings {
        coupling: Coupling::Full,
        leave_one_out: false,
        ..LearnSettings::default()
    };
    let scenes: Vec<_> = study
        .scene_files
        .iter()
        .map(|json| {
            skill::RecordedScene::from_scene(
                "disc",
                clamp::scene::Scene::from_json(json, "disc", Path::new(".")).unwrap(),
            )
        })
        .collect();
    let (weighted_full, full_weights) = skill::learn_obstacle_weighted(
        &study.set,
        &full,
        skill::DemoScenes::PerDemo(&scenes),
        &Default::default(),
    )
    .unwrap();
    let unweighted_full = skill::learn(&study.set, &full).unwrap();
    let (dw, du) = (
        mean_distance(&weighted_full, &study.unobstructed_mean),
        mean_distance(&unweighted_full, &study.unobstructed_mean),
    );
    assert!(dw <= 1.01 * du, "coupled: weighted {dw}, unweighted {du}");
    assert!(!full_weights.tempered_intervals().is_empty());
    assert!(weighted_full
        .warnings()
        .iter()
        .any(|n| n.contains("were tempered to w^α")));
}

#[test]
fn a_scene_without_obstacles_weighs_every_sample_alike_and_learns_the_unweighted_skill() {
    let set = box_closing();
    let empty = skill::RecordedScene::from_scene(
        "empty.json",
        clamp::scene::Scene::from_json(
            r#"{"grid": {"origin": [-1, -1, -1], "cell_size": 0.5, "dims": [5, 5, 5]}}"#,
            "empty.json",
            Path::new("."),
        )
        .unwrap(),
    );
    for coupling in [Coupling::PerAxis, Coupling::Full] {
        let settings = LearnSettings {
            coupling,
            ..LearnSettings::default()
        };
        let (weighted, weights) = skill::learn_obstacle_weighted(
            &set,
            &settings,
            skill::DemoScenes::Shared(&empty),
            &Default::default(),
        )
        .unwrap();
        assert!(weights.weights.iter().all(|&v| v == 1.0));
        // Equal weights: the same regression, and re-anchoring the biases to the states' plain
        // means changes them only by rounding.
        let plain = skill::learn(&set, &settings).unwrap();
        for (a, b) in weighted.intervals().iter().zip(plain.intervals()) {
            assert_eq!(a.transition, b.transition, "{coupling:?}");
            assert!((&a.bias - &b.bias).amax() <= 1e-12 * b.bias.amax().max(1.0));
            assert!((&a.noise - &b.noise).amax() <= 1e-12 * b.noise.amax());
        }
        // Its anchored biases are not a function of the summed statistics: adding
        // demonstrations to it is refused, not done as if it were the plain fit.
        let err = skill::update(&weighted, &set, None, &Default::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("obstacle-weighted skill"), "{err}");
        for (a, b) in weighted.demo_scores().iter().zip(plain.demo_scores()) {
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-6 * y.abs().max(1.0);
            assert!(close(a.log_likelihood, b.log_likelihood), "{a:?} {b:?}");
            match (a.leave_one_out, b.leave_one_out) {
                (Some(x), Some(y)) => assert!(close(x, y), "{a:?} {b:?}"),
                (x, y) => assert_eq!(x.is_some(), y.is_some()),
            }
        }
    }
}
