//! From recorded demonstrations to a [`TrainingSet`]: time alignment (dynamic time warping to a
//! reference demonstration, or none), uniform resampling onto N + 1 support states, and
//! velocities from a not-a-knot cubic spline's derivative when they are not recorded.

use super::spline::CubicSpline;
use super::{Demonstration, DemonstrationError, TrainingSet};
use nalgebra::DMatrix;

/// How demonstrations are brought onto one clock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Alignment {
    /// Dynamic time warping of every demonstration's positions onto the reference's. The warped
    /// demonstrations take the reference's duration; their velocities are the spline derivative of
    /// the warped positions (recorded velocities would belong to the unwarped clock).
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

/// `query` warped onto the reference's clock by DTW and sampled at `grid` (seconds from the
/// reference's start), velocities from the spline of the warped positions.
fn warped(reference: &Demonstration, query: &Demonstration, grid: &[f64]) -> DMatrix<f64> {
    let k = reference.dims();
    let path = dtw_path(&reference.positions, &query.positions);
    let warp = warping_function(&path, reference.num_samples(), &query.times);
    // Positions of the query at the warped times, on the reference's sample times.
    let qs = splines(&query.positions, &query.times);
    let ref_times: Vec<f64> = reference
        .times
        .iter()
        .map(|t| t - reference.times[0])
        .collect();
    let mut aligned = DMatrix::zeros(k, ref_times.len());
    for (j, w) in warp.iter().enumerate() {
        for c in 0..k {
            aligned[(c, j)] = qs[c].value(*w);
        }
    }
    let ps = splines(&aligned, &ref_times);
    let mut out = DMatrix::zeros(2 * k, grid.len());
    for (i, g) in grid.iter().enumerate() {
        for c in 0..k {
            let (p, dp) = ps[c].evaluate(*g);
            out[(c, i)] = p;
            out[(k + c, i)] = dp;
        }
    }
    out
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

/// For every reference sample, the query time it corresponds to: the mean time of the query
/// samples the path matches to it, smoothed by a centred 5-sample moving average. Both steps keep
/// the warp monotone; the smoothing removes the plateaus a discrete path has where the query is
/// faster than the reference. The ends stay at the query's first and last times.
pub fn warping_function(
    path: &[(usize, usize)],
    reference_len: usize,
    query_times: &[f64],
) -> Vec<f64> {
    let mut sum = vec![0.0; reference_len];
    let mut count = vec![0usize; reference_len];
    for &(i, j) in path {
        sum[i] += query_times[j];
        count[i] += 1;
    }
    let raw: Vec<f64> = sum.iter().zip(&count).map(|(s, c)| s / *c as f64).collect();
    let n = raw.len();
    let half = 2usize;
    let mut w: Vec<f64> = (0..n)
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half).min(n - 1);
            raw[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64
        })
        .collect();
    w[0] = query_times[0];
    w[n - 1] = query_times[query_times.len() - 1];
    w
}

#[cfg(test)]
mod tests {
    use super::*;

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
