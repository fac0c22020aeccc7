//! Not-a-knot cubic spline interpolation of one coordinate, used to resample demonstrations and to
//! estimate velocities as the spline's derivative when the input has none.
//!
//! Not-a-knot (MATLAB's `spline` default) rather than natural end conditions because it reproduces
//! any cubic exactly, derivative included; a natural spline forces zero curvature at the ends and
//! would bias the first and last velocities of every demonstration.

/// A C² piecewise cubic through (xᵢ, yᵢ), stored as knot values and knot slopes (Hermite form).
#[derive(Clone, Debug)]
pub struct CubicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    slopes: Vec<f64>,
}

impl CubicSpline {
    /// The not-a-knot spline through the points. `x` must be strictly increasing and finite, with
    /// at least 2 points and as many as `y` (the callers validate user data before this; these are
    /// checked again with `debug_assert`). Two points give the line, three the parabola.
    pub fn not_a_knot(x: &[f64], y: &[f64]) -> Self {
        debug_assert_eq!(x.len(), y.len());
        debug_assert!(x.len() >= 2);
        debug_assert!(x.windows(2).all(|w| w[1] > w[0]));
        let n = x.len() - 1; // intervals
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<f64> = (0..n).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let slopes = match n {
            1 => vec![d[0], d[0]],
            2 => {
                // The parabola through three points.
                let c = (d[1] - d[0]) / (h[0] + h[1]);
                vec![d[0] - c * h[0], d[0] + c * h[0], d[1] + c * h[1]]
            }
            _ => not_a_knot_slopes(&h, &d),
        };
        Self {
            x: x.to_vec(),
            y: y.to_vec(),
            slopes,
        }
    }

    /// A C¹ strictly increasing piecewise cubic through points whose `x` and `y` both strictly
    /// increase (at least 2): the Fritsch–Butland slopes of MATLAB's `pchip`, a weighted harmonic
    /// mean of the neighbouring secants inside, a one-sided three-point estimate at the ends held
    /// within half and twice the end secant. Every knot slope then lies strictly between 0 and
    /// three times both adjacent secants, the region where a Hermite cubic's derivative is
    /// positive throughout (Fritsch & Carlson 1980), so the curve never stalls or turns back.
    pub fn monotone(x: &[f64], y: &[f64]) -> Self {
        debug_assert_eq!(x.len(), y.len());
        debug_assert!(x.len() >= 2);
        debug_assert!(x.windows(2).all(|w| w[1] > w[0]));
        debug_assert!(y.windows(2).all(|w| w[1] > w[0]));
        let n = x.len() - 1;
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<f64> = (0..n).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        if n == 1 {
            return Self {
                x: x.to_vec(),
                y: y.to_vec(),
                slopes: vec![d[0], d[0]],
            };
        }
        let mut slopes = vec![0.0; n + 1];
        for i in 1..n {
            let (w1, w2) = (2.0 * h[i] + h[i - 1], h[i] + 2.0 * h[i - 1]);
            slopes[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i]);
        }
        let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
            (((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)).clamp(0.5 * d0, 2.0 * d0)
        };
        slopes[0] = end(h[0], h[1], d[0], d[1]);
        slopes[n] = end(h[n - 1], h[n - 2], d[n - 1], d[n - 2]);
        Self {
            x: x.to_vec(),
            y: y.to_vec(),
            slopes,
        }
    }

    /// The knot slopes s_i = y'(x_i).
    pub fn knot_slopes(&self) -> &[f64] {
        &self.slopes
    }

    fn interval(&self, t: f64) -> usize {
        // The end polynomials extend beyond the knots.
        let last = self.x.len() - 2;
        match self.x.partition_point(|&xi| xi <= t) {
            0 => 0,
            k => (k - 1).min(last),
        }
    }

    /// Value and first derivative at `t`.
    pub fn evaluate(&self, t: f64) -> (f64, f64) {
        let i = self.interval(t);
        let h = self.x[i + 1] - self.x[i];
        let s = (t - self.x[i]) / h;
        let (y0, y1) = (self.y[i], self.y[i + 1]);
        let (m0, m1) = (self.slopes[i] * h, self.slopes[i + 1] * h);
        let (s2, s3) = (s * s, s * s * s);
        let value = y0 * (2.0 * s3 - 3.0 * s2 + 1.0)
            + m0 * (s3 - 2.0 * s2 + s)
            + y1 * (-2.0 * s3 + 3.0 * s2)
            + m1 * (s3 - s2);
        let derivative = (y0 * (6.0 * s2 - 6.0 * s)
            + m0 * (3.0 * s2 - 4.0 * s + 1.0)
            + y1 * (-6.0 * s2 + 6.0 * s)
            + m1 * (3.0 * s2 - 2.0 * s))
            / h;
        (value, derivative)
    }

    /// Value at `t` (beyond the knots, the end cubics extended).
    pub fn value(&self, t: f64) -> f64 {
        self.evaluate(t).0
    }

    /// First derivative at `t` (beyond the knots, the end cubics' derivative).
    pub fn derivative(&self, t: f64) -> f64 {
        self.evaluate(t).1
    }
}

/// Knot slopes for n ≥ 3 intervals. Interior rows are C² continuity,
/// h_i s_{i−1} + 2(h_{i−1} + h_i) s_i + h_{i−1} s_{i+1} = 3(h_i δ_{i−1} + h_{i−1} δ_i);
/// the end rows make the third derivative continuous at x_1 and x_{n−1}. The system is
/// tridiagonal and its forward elimination keeps positive pivots, so the Thomas algorithm suffices.
fn not_a_knot_slopes(h: &[f64], d: &[f64]) -> Vec<f64> {
    let n = h.len();
    let m = n + 1;
    let (mut a, mut b, mut c, mut r) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    b[0] = h[1];
    c[0] = h[0] + h[1];
    r[0] = ((h[0] + 2.0 * c[0]) * h[1] * d[0] + h[0] * h[0] * d[1]) / c[0];
    for i in 1..n {
        a[i] = h[i];
        b[i] = 2.0 * (h[i - 1] + h[i]);
        c[i] = h[i - 1];
        r[i] = 3.0 * (h[i] * d[i - 1] + h[i - 1] * d[i]);
    }
    let e = h[n - 1] + h[n - 2];
    a[n] = e;
    b[n] = h[n - 2];
    r[n] = (h[n - 1] * h[n - 1] * d[n - 2] + (2.0 * e + h[n - 1]) * h[n - 2] * d[n - 1]) / e;
    for i in 1..m {
        let w = a[i] / b[i - 1];
        b[i] -= w * c[i - 1];
        r[i] -= w * r[i - 1];
    }
    let mut s = vec![0.0; m];
    s[n] = r[n] / b[n];
    for i in (0..n).rev() {
        s[i] = (r[i] - c[i] * s[i + 1]) / b[i];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cubic(t: f64) -> (f64, f64) {
        (
            0.5 - 1.2 * t + 0.7 * t * t - 0.3 * t * t * t,
            -1.2 + 1.4 * t - 0.9 * t * t,
        )
    }

    #[test]
    fn spline_derivative_of_a_cubic_is_exact_on_uneven_knots() {
        for count in [4, 5, 9, 40] {
            let x: Vec<f64> = (0..count)
                .map(|i| i as f64 * 0.37 + 0.05 * ((i * 7 % 5) as f64))
                .collect();
            let y: Vec<f64> = x.iter().map(|&t| cubic(t).0).collect();
            let s = CubicSpline::not_a_knot(&x, &y);
            let span = x[count - 1] - x[0];
            for k in 0..=200 {
                let t = x[0] + span * k as f64 / 200.0;
                let (v, dv) = s.evaluate(t);
                let (ev, edv) = cubic(t);
                assert!((v - ev).abs() < 1e-11, "count {count} t {t}: {v} vs {ev}");
                assert!(
                    (dv - edv).abs() < 1e-10,
                    "count {count} t {t}: {dv} vs {edv}"
                );
            }
        }
    }

    #[test]
    fn two_and_three_points_give_the_line_and_the_parabola() {
        let s = CubicSpline::not_a_knot(&[0.0, 2.0], &[1.0, 5.0]);
        assert!((s.derivative(0.3) - 2.0).abs() < 1e-15);
        let q = |t: f64| 1.0 + 2.0 * t - 3.0 * t * t;
        let x = [0.0, 0.5, 1.7];
        let s = CubicSpline::not_a_knot(&x, &x.map(q));
        for t in [0.0, 0.2, 0.5, 1.0, 1.7] {
            assert!((s.value(t) - q(t)).abs() < 1e-13);
            assert!((s.derivative(t) - (2.0 - 6.0 * t)).abs() < 1e-12);
        }
    }

    #[test]
    fn monotone_spline_interpolates_and_strictly_increases_through_sharp_turns() {
        // A staircase-like set of increasing points: a not-a-knot spline would overshoot.
        let x = [0.0, 1.0, 1.1, 3.0, 3.2, 6.0];
        let y = [0.0, 0.01, 2.0, 2.05, 5.0, 5.1];
        let s = CubicSpline::monotone(&x, &y);
        for (xi, yi) in x.iter().zip(&y) {
            assert!((s.value(*xi) - yi).abs() < 1e-14);
        }
        let mut last = f64::NEG_INFINITY;
        for k in 0..=6000 {
            let (v, dv) = s.evaluate(k as f64 * 1e-3);
            assert!(
                dv > 0.0 && v > last,
                "at {}: {v} after {last}, slope {dv}",
                k as f64 * 1e-3
            );
            last = v;
        }
        // A straight line is reproduced exactly.
        let line = CubicSpline::monotone(&[0.0, 0.5, 2.0, 2.5], &[1.0, 2.0, 5.0, 6.0]);
        assert!((line.derivative(1.3) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn spline_interpolates_its_knots() {
        let x: Vec<f64> = (0..30).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = x.iter().map(|t| (3.0 * t).sin()).collect();
        let s = CubicSpline::not_a_knot(&x, &y);
        for (xi, yi) in x.iter().zip(&y) {
            assert!((s.value(*xi) - yi).abs() < 1e-14);
        }
        // A smooth function's derivative is close to the truth away from the ends.
        assert!((s.derivative(1.55) - 3.0 * (4.65f64).cos()).abs() < 1e-3);
    }
}
