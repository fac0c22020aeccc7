//! From recorded demonstrations to a [`TrainingSet`]: time alignment (dynamic time warping to a
//! reference demonstration, or none), uniform resampling onto N + 1 support states, and
//! velocities from a not-a-knot cubic spline's derivative when they are not recorded.

use super::spline::CubicSpline;
use super::{Demonstration, DemonstrationError, TrainingSet};
use nalgebra::DMatrix;

/// How demonstrations are brought onto one clock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Alignment {
    /// Dynamic time warping of every demonstration's positions onto the reference's, applied as
    /// a smooth strictly increasing time map fitted to the warping path ([`TimeWarp`]). The
    /// warped demonstrations take the reference's duration; their velocities follow from the
    /// same map by the chain rule (recorded velocities, or the position spline's derivative,
    /// times τ').
    Dtw,
    /// No warping: each demonstration's time span is scaled linearly onto the reference's
    /// (recorded velocities scaled to match), for demonstrations that are already aligned.
    None,
}

impl Alignment {
    /// The `--align` value that selects it: `dtw` or `none`.
    pub fn name(self) -> &'static str {
        match self {
            Alignment::Dtw => "dtw",
            Alignment::None => "none",
        }
    }
}

/// Preprocessing settings; `Default` is the issue's: DTW to the median-length demonstration, as
/// many support states as the reference has samples.
#[derive(Clone, Debug, PartialEq)]
pub struct PrepareSettings {
    /// How the demonstrations are brought onto the reference's time axis.
    pub alignment: Alignment,
    /// Index of the reference demonstration; `None`: the one of median sample count (the lower
    /// median, first in input order among equals).
    pub reference: Option<usize>,
    /// Number of support states N + 1 (≥ 2); `None`: the reference's number of samples.
    pub num_states: Option<usize>,
    /// DTW memory guard: the largest reference × demonstration sample product aligned (one byte
    /// per cell). Longer inputs are an error asking to resample or align by `None`.
    pub max_dtw_cells: usize,
}

impl Default for PrepareSettings {
    fn default() -> Self {
        Self {
            alignment: Alignment::Dtw,
            reference: None,
            num_states: None,
            max_dtw_cells: 200_000_000,
        }
    }
}

/// The reference demonstration by default: median sample count.
pub fn median_length_index(demos: &[Demonstration]) -> usize {
    let mut order: Vec<usize> = (0..demos.len()).collect();
    order.sort_by_key(|&m| (demos[m].num_samples(), m));
    order[(demos.len() - 1) / 2]
}

/// Aligns, resamples and completes velocities; see [`PrepareSettings`].
pub fn prepare(
    demos: &[Demonstration],
    settings: &PrepareSettings,
) -> Result<TrainingSet, DemonstrationError> {
    prepare_with_clock(demos, settings).map(|(set, _)| set)
}

/// Like [`prepare`], and also returns the [`Clock`] the demonstrations were prepared onto.
pub fn prepare_with_clock(
    demos: &[Demonstration],
    settings: &PrepareSettings,
) -> Result<(TrainingSet, Clock), DemonstrationError> {
    if demos.len() < 2 {
        return Err(DemonstrationError::TooFewDemos { count: demos.len() });
    }
    for d in demos {
        d.validate()?;
        if d.dims() != demos[0].dims() {
            return Err(DemonstrationError::DimensionMismatch {
                name: d.name.clone(),
                found: d.dims(),
                first: demos[0].name.clone(),
                expected: demos[0].dims(),
            });
        }
    }
    // Copies of one recording carry no variation to learn from: they count as one.
    let same_recording = |a: &Demonstration, b: &Demonstration| {
        a.times == b.times && a.positions == b.positions && a.velocities == b.velocities
    };
    if demos.iter().all(|d| same_recording(d, &demos[0])) {
        return Err(DemonstrationError::IdenticalDemos {
            count: demos.len(),
            names: demos
                .iter()
                .map(|d| d.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        });
    }
    let r = match settings.reference {
        Some(r) if r >= demos.len() => {
            return Err(DemonstrationError::InvalidSetting {
                setting: "reference",
                value: r.to_string(),
                reason: format!("there are {} demonstrations (indices from 0)", demos.len()),
            })
        }
        Some(r) => r,
        None => median_length_index(demos),
    };
    let reference = &demos[r];
    let num_states = settings.num_states.unwrap_or(reference.num_samples());
    if num_states < 2 {
        return Err(DemonstrationError::InvalidSetting {
            setting: "states",
            value: num_states.to_string(),
            reason: "need at least 2 support states".into(),
        });
    }
    // A skill becomes a reproduction problem with as many support states.
    if num_states > crate::trajectory::MAX_SUPPORT_STATES {
        return Err(DemonstrationError::InvalidSetting {
            setting: "states",
            value: num_states.to_string(),
            reason: format!(
                "at most {} support states (the largest problem clamp solves)",
                crate::trajectory::MAX_SUPPORT_STATES
            ),
        });
    }
    let clock = Clock {
        alignment: settings.alignment,
        num_states,
        reference: reference.clone(),
    };
    let states = clock.align(demos, Some(r), settings.max_dtw_cells)?;
    let set = TrainingSet::new(
        clock.delta_t(),
        demos.iter().map(|d| d.name.clone()).collect(),
        states,
    )?;
    Ok((set, clock))
}

/// The clock a [`TrainingSet`] was prepared onto: how demonstrations were aligned, to which
/// reference recording, onto how many support states. A skill keeps it so that demonstrations
/// added later ([`prepare_onto`]) land on the same support states.
#[derive(Clone, Debug, PartialEq)]
pub struct Clock {
    /// How demonstrations are brought onto the reference's time axis.
    pub alignment: Alignment,
    /// N + 1 support states over the reference's duration.
    pub num_states: usize,
    /// The reference demonstration as recorded (DTW warps onto its positions; its duration is
    /// the skill's).
    pub reference: Demonstration,
}

impl Clock {
    /// N·Δt, the reference's duration (s).
    pub fn duration(&self) -> f64 {
        self.reference.duration()
    }

    /// Δt = duration / N.
    pub fn delta_t(&self) -> f64 {
        self.duration() / (self.num_states - 1) as f64
    }

    /// Every demonstration aligned and resampled onto this clock; `reference_index` is the
    /// demonstration that is the reference itself (rescaled, not warped onto itself).
    fn align(
        &self,
        demos: &[Demonstration],
        reference_index: Option<usize>,
        max_dtw_cells: usize,
    ) -> Result<Vec<DMatrix<f64>>, DemonstrationError> {
        let reference = &self.reference;
        let num_states = self.num_states;
        let duration = self.duration();
        let delta_t = self.delta_t();
        let grid: Vec<f64> = (0..num_states).map(|i| i as f64 * delta_t).collect();
        let k = reference.dims();
        let mut states = Vec::with_capacity(demos.len());
        for (m, d) in demos.iter().enumerate() {
            let s = match self.alignment {
                Alignment::None => rescaled(d, duration, &grid),
                Alignment::Dtw if Some(m) == reference_index => rescaled(d, duration, &grid),
                Alignment::Dtw => {
                    let cells = reference.num_samples().saturating_mul(d.num_samples());
                    if cells > max_dtw_cells {
                        return Err(DemonstrationError::InvalidSetting {
                            setting: "align",
                            value: "dtw".into(),
                            reason: format!(
                                "{} × {} samples ({} and {}) exceed the DTW limit of {} cells; \
                                 resample the inputs or use --align none",
                                reference.num_samples(),
                                d.num_samples(),
                                reference.name,
                                d.name,
                                max_dtw_cells
                            ),
                        });
                    }
                    warped(reference, d, &grid)
                }
            };
            debug_assert_eq!(s.shape(), (2 * k, num_states));
            states.push(s);
        }
        Ok(states)
    }
}

/// New demonstrations prepared onto an existing clock (a skill's, to add them to it): aligned to
/// the same reference by the same method and resampled onto the same N + 1 support states. One
/// demonstration is enough; each must have the reference's position dimension.
pub fn prepare_onto(
    clock: &Clock,
    demos: &[Demonstration],
    max_dtw_cells: usize,
) -> Result<TrainingSet, DemonstrationError> {
    if demos.is_empty() {
        return Err(DemonstrationError::TooFewDemos { count: 0 });
    }
    for d in demos {
        d.validate()?;
        if d.dims() != clock.reference.dims() {
            return Err(DemonstrationError::DimensionMismatch {
                name: d.name.clone(),
                found: d.dims(),
                first: clock.reference.name.clone(),
                expected: clock.reference.dims(),
            });
        }
    }
    let states = clock.align(demos, None, max_dtw_cells)?;
    TrainingSet::additions(
        clock.delta_t(),
        demos.iter().map(|d| d.name.clone()).collect(),
        states,
    )
}

fn splines(m: &DMatrix<f64>, times: &[f64]) -> Vec<CubicSpline> {
    (0..m.nrows())
        .map(|c| {
            let y: Vec<f64> = m.row(c).iter().copied().collect();
            CubicSpline::not_a_knot(times, &y)
        })
        .collect()
}

/// `d` with its time span mapped linearly onto [0, duration], sampled at `grid`.
fn rescaled(d: &Demonstration, duration: f64, grid: &[f64]) -> DMatrix<f64> {
    let k = d.dims();
    let scale = d.duration() / duration; // demo seconds per skill second
    let t0 = d.times[0];
    let mut out = DMatrix::zeros(2 * k, grid.len());
    // Already on the grid (the common case of aligned, equally sampled data): copy, so that the
    // training data are the recorded numbers bit for bit.
    let on_grid = d.num_samples() == grid.len()
        && d.times
            .iter()
            .zip(grid)
            .all(|(t, g)| ((t - t0) / scale - g).abs() <= 1e-9 * duration);
    if on_grid {
        out.rows_mut(0, k).copy_from(&d.positions);
        match &d.velocities {
            Some(v) => out.rows_mut(k, k).copy_from(&(v * scale)),
            None => {
                for (c, s) in splines(&d.positions, &d.times).iter().enumerate() {
                    for (j, t) in d.times.iter().enumerate() {
                        out[(k + c, j)] = s.derivative(*t) * scale;
                    }
                }
            }
        }
        return out;
    }
    let pos = splines(&d.positions, &d.times);
    let vel = d.velocities.as_ref().map(|v| splines(v, &d.times));
    for (i, g) in grid.iter().enumerate() {
        let t = t0 + g * scale;
        for c in 0..k {
            let (p, dp) = pos[c].evaluate(t);
            out[(c, i)] = p;
            out[(k + c, i)] = match &vel {
                Some(v) => v[c].value(t) * scale,
                None => dp * scale,
            };
        }
    }
    out
}

/// `query` warped onto the reference's clock and sampled at `grid` (seconds from the reference's
/// start): a smooth time map τ fitted to the DTW path ([`TimeWarp`]), positions p_q(τ(t)) from the
/// query's position spline and velocities by the chain rule, v_q(τ(t))·τ'(t), with v_q the
/// recorded velocities' spline or else the position spline's derivative. Nothing is re-splined
/// after warping, so the warped velocities are as smooth as the query's and τ'.
fn warped(reference: &Demonstration, query: &Demonstration, grid: &[f64]) -> DMatrix<f64> {
    let k = reference.dims();
    let path = dtw_path(&reference.positions, &query.positions);
    let ref_times: Vec<f64> = reference
        .times
        .iter()
        .map(|t| t - reference.times[0])
        .collect();
    let warp = TimeWarp::fit(&path, &ref_times, &query.times);
    let pos = splines(&query.positions, &query.times);
    let vel = query.velocities.as_ref().map(|v| splines(v, &query.times));
    let mut out = DMatrix::zeros(2 * k, grid.len());
    for (i, g) in grid.iter().enumerate() {
        let (tau, rate) = (warp.time(*g), warp.rate(*g));
        for c in 0..k {
            let (p, dp) = pos[c].evaluate(tau);
            out[(c, i)] = p;
            out[(k + c, i)] = rate
                * match &vel {
                    Some(v) => v[c].value(tau),
                    None => dp,
                };
        }
    }
    out
}

/// A smooth, strictly increasing map τ from the reference's clock to a query's, fitted to a DTW
/// path, with the reference's ends mapped to the query's ends.
///
/// A discrete path is a staircase: it repeats a sample wherever one sequence is faster than the
/// other, and a warp that follows it steps. The path is therefore smoothed first: both of its
/// coordinates (reference time, query time), as functions of the position s along the path,
/// are fitted by local linear regression with a Gaussian kernel of [`TimeWarp::bandwidth`] path
/// points (a kernel smoother that stays unbiased at the ends and on straight stretches), at
/// knots every half bandwidth. The smoothed points, thinned to strictly increasing ones and
/// framed by the two ends, are the knots of a monotone piecewise cubic
/// ([`CubicSpline::monotone`]). τ is C¹ and τ' > 0 everywhere: the warped demonstration repeats no
/// sample and its velocities do not step.
#[derive(Clone, Debug)]
pub struct TimeWarp {
    map: CubicSpline,
    first: f64,
    last: f64,
}

impl TimeWarp {
    /// The smoothing scale as a fraction of the path: a path of L points is smoothed with a
    /// kernel of standard deviation max(3, L / 15) points. A staircase's steps are one sample
    /// high, so its centre line is only recovered over several steps; L / 15 spans them for
    /// paces that differ by 15 % or more, and still follows a pace that changes within the
    /// motion (a wider kernel smooths such changes away: L / 10 misses the end of a warp that
    /// slows to a stop by 3 samples; a narrower one lets the steps through).
    pub const SCALE: usize = 15;

    /// Kernel standard deviation, in path points, for a path of `path_len` points.
    pub fn bandwidth(path_len: usize) -> f64 {
        (path_len as f64 / Self::SCALE as f64).max(3.0)
    }

    /// The map fitted to `path` ((reference index, query index) pairs from (0, 0) to both ends,
    /// as [`dtw_path`] returns), with `reference_times` the reference's sample times on the
    /// skill's clock and `query_times` the query's (both strictly increasing).
    pub fn fit(path: &[(usize, usize)], reference_times: &[f64], query_times: &[f64]) -> Self {
        let (r0, r1) = (
            reference_times[0],
            reference_times[reference_times.len() - 1],
        );
        let (q0, q1) = (query_times[0], query_times[query_times.len() - 1]);
        let h = Self::bandwidth(path.len());
        let step = ((h / 2.0).ceil() as usize).max(1);
        let reach = (3.0 * h).ceil() as usize;
        let mut xs = vec![r0];
        let mut ys = vec![q0];
        for centre in (step..path.len().saturating_sub(1)).step_by(step) {
            let lo = centre.saturating_sub(reach);
            let hi = (centre + reach).min(path.len() - 1);
            // Weighted least squares of x and y on (1, s − centre): the intercepts.
            let (mut sw, mut sws, mut swss) = (0.0, 0.0, 0.0);
            let (mut swx, mut swsx, mut swy, mut swsy) = (0.0, 0.0, 0.0, 0.0);
            for (s, &(i, j)) in path.iter().enumerate().take(hi + 1).skip(lo) {
                let d = s as f64 - centre as f64;
                let w = (-0.5 * (d / h).powi(2)).exp();
                let (x, y) = (reference_times[i], query_times[j]);
                sw += w;
                sws += w * d;
                swss += w * d * d;
                swx += w * x;
                swsx += w * d * x;
                swy += w * y;
                swsy += w * d * y;
            }
            let det = sw * swss - sws * sws;
            let x = (swss * swx - sws * swsx) / det;
            let y = (swss * swy - sws * swsy) / det;
            let (px, py) = (xs[xs.len() - 1], ys[ys.len() - 1]);
            if x > px && y > py && x < r1 && y < q1 {
                xs.push(x);
                ys.push(y);
            }
        }
        xs.push(r1);
        ys.push(q1);
        TimeWarp {
            map: CubicSpline::monotone(&xs, &ys),
            first: q0,
            last: q1,
        }
    }

    /// τ(t): the query time matching reference time `t` (held within the query's span where
    /// rounding puts `t` a hair beyond the reference's).
    pub fn time(&self, t: f64) -> f64 {
        self.map.value(t).clamp(self.first, self.last)
    }

    /// τ'(t) > 0: query seconds per reference second at `t`.
    pub fn rate(&self, t: f64) -> f64 {
        self.map.derivative(t)
    }
}

/// The DTW path between the columns of `a` (reference) and `b` under the Euclidean distance, with
/// steps (1, 0), (0, 1), (1, 1), from (0, 0) to the two ends, as (index in a, index in b) pairs.
/// Memory: one byte per cell for the back-pointers plus two rows of costs.
pub fn dtw_path(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let (n, m) = (a.ncols(), b.ncols());
    let dist = |i: usize, j: usize| (a.column(i) - b.column(j)).norm();
    let mut back = vec![0u8; n * m]; // 0 diagonal, 1 from (i−1, j), 2 from (i, j−1)
    let mut prev = vec![f64::INFINITY; m];
    let mut cur = vec![f64::INFINITY; m];
    for i in 0..n {
        for j in 0..m {
            let d = dist(i, j);
            let (best, dir) = if i == 0 && j == 0 {
                (0.0, 0)
            } else {
                let diag = if i > 0 && j > 0 {
                    prev[j - 1]
                } else {
                    f64::INFINITY
                };
                let up = if i > 0 { prev[j] } else { f64::INFINITY };
                let left = if j > 0 { cur[j - 1] } else { f64::INFINITY };
                if diag <= up && diag <= left {
                    (diag, 0)
                } else if up <= left {
                    (up, 1)
                } else {
                    (left, 2)
                }
            };
            cur[j] = best + d;
            back[i * m + j] = dir;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    let (mut i, mut j) = (n - 1, m - 1);
    let mut path = vec![(i, j)];
    while i > 0 || j > 0 {
        match back[i * m + j] {
            0 => {
                i -= 1;
                j -= 1;
            }
            1 => i -= 1,
            _ => j -= 1,
        }
        path.push((i, j));
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth 2D motion that never revisits a place, and its velocity.
    fn motion(t: f64) -> ([f64; 2], [f64; 2]) {
        let p = [
            0.3 * t + 0.05 * (1.3 * t).sin(),
            0.2 * (0.6 * t).sin() + 0.02 * t * t,
        ];
        let v = [
            0.3 + 0.065 * (1.3 * t).cos(),
            0.12 * (0.6 * t).cos() + 0.04 * t,
        ];
        (p, v)
    }

    /// The motion recorded at `n` equally spaced times over [0, T] on the clock `s`, where the
    /// motion's own time is w(s) = s + 0.1·sin(πs/T)·T/π (a smooth warp: w' ∈ [0.9, 1.1], ends
    /// fixed); `warped` false records it on its own clock.
    fn recording(
        name: &str,
        n: usize,
        duration: f64,
        warped: bool,
        with_velocities: bool,
    ) -> Demonstration {
        let times: Vec<f64> = (0..n)
            .map(|j| duration * j as f64 / (n - 1) as f64)
            .collect();
        let pi = std::f64::consts::PI;
        let mut pos = DMatrix::zeros(2, n);
        let mut vel = DMatrix::zeros(2, n);
        for (j, &s) in times.iter().enumerate() {
            let (w, dw) = if warped {
                (
                    s + 0.1 * (pi * s / duration).sin() * duration / pi,
                    1.0 + 0.1 * (pi * s / duration).cos(),
                )
            } else {
                (s, 1.0)
            };
            let (p, v) = motion(w);
            for c in 0..2 {
                pos[(c, j)] = p[c];
                vel[(c, j)] = v[c] * dw;
            }
        }
        Demonstration::new(name, times, pos, with_velocities.then_some(vel)).unwrap()
    }

    #[test]
    fn a_time_warped_copy_aligns_back_to_its_own_smooth_positions_and_velocities() {
        let duration = 6.0;
        let reference = recording("reference", 121, duration, false, true);
        for with_velocities in [true, false] {
            let query = recording("warped", 121, duration, true, with_velocities);
            let settings = PrepareSettings {
                reference: Some(0),
                ..PrepareSettings::default()
            };
            let set = prepare(&[reference.clone(), query], &settings).unwrap();
            let (own, aligned) = (set.demo(0), set.demo(1));
            let dt = set.delta_t();
            let (mut dp, mut dv) = (0.0f64, 0.0f64);
            for i in 0..set.num_states() {
                let (p, v) = motion(i as f64 * dt);
                for c in 0..2 {
                    dp = dp.max((aligned[(c, i)] - p[c]).abs());
                    dv = dv.max((aligned[(2 + c, i)] - v[c]).abs());
                    assert_eq!(own[(c, i)], reference.positions[(c, i)]);
                }
            }
            // The motion spans about 2 m at up to 0.37 m/s, a sample is 0.05 s: within 0.2 % of
            // the extent and 4 % of the speed (a DTW path is only exact to a sample; a repeated
            // sample would put a velocity off by its whole value).
            assert!(
                dp < 4e-3,
                "velocities recorded {with_velocities}: position error {dp}"
            );
            assert!(
                dv < 1.5e-2,
                "velocities recorded {with_velocities}: velocity error {dv}"
            );
            // No steps: the second differences of the aligned velocities stay within a few
            // times the motion's own (|v''|·Δt² ≈ 2e-4 here), a hundred times below a repeated
            // sample's jump (of the order of the speed, 0.3 m/s).
            for c in 0..2 {
                let v: Vec<f64> = (0..set.num_states()).map(|i| aligned[(2 + c, i)]).collect();
                let worst = v
                    .windows(3)
                    .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
                    .fold(0.0, f64::max);
                assert!(worst < 3e-3, "axis {c}: second difference {worst}");
            }
        }
    }

    #[test]
    fn the_time_warp_is_strictly_increasing_and_maps_the_ends_to_the_ends() {
        let duration = 6.0;
        let reference = recording("reference", 121, duration, false, true);
        // A query of another length and a strong warp: the path has long plateaus.
        let query = recording("warped", 77, duration * 1.3, true, true);
        let path = dtw_path(&reference.positions, &query.positions);
        let warp = TimeWarp::fit(&path, &reference.times, &query.times);
        assert_eq!(warp.time(0.0), 0.0);
        assert!((warp.time(duration) - duration * 1.3).abs() < 1e-12);
        let mut last = f64::NEG_INFINITY;
        for k in 0..=6000 {
            let t = duration * k as f64 / 6000.0;
            let (tau, rate) = (warp.time(t), warp.rate(t));
            assert!(
                rate > 0.0 && tau > last,
                "t {t}: τ {tau} after {last}, τ' {rate}"
            );
            last = tau;
        }
    }

    #[test]
    fn dtw_path_of_identical_sequences_is_the_diagonal() {
        let a = DMatrix::from_fn(2, 20, |r, c| (c as f64 * 0.3 + r as f64).sin());
        let p = dtw_path(&a, &a);
        assert_eq!(p, (0..20).map(|i| (i, i)).collect::<Vec<_>>());
    }

    #[test]
    fn dtw_path_is_monotone_and_spans_both_ends() {
        let a = DMatrix::from_fn(1, 30, |_, c| (c as f64 / 29.0).powi(2));
        let b = DMatrix::from_fn(1, 17, |_, c| c as f64 / 16.0);
        let p = dtw_path(&a, &b);
        assert_eq!(p[0], (0, 0));
        assert_eq!(*p.last().unwrap(), (29, 16));
        for w in p.windows(2) {
            let (di, dj) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            assert!(di <= 1 && dj <= 1 && di + dj >= 1);
        }
    }
}
