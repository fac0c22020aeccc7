//! The Gaussian-process prior a skill defines over its N + 1 support states (paper eq. 8):
//! mean μ = A u, covariance K = A Q Aᵀ with A the lower block-triangular transition matrix and
//! Q = diag(Q₀, Q_0, …, Q_{N−1}), and precision K⁻¹ = A⁻ᵀ Q⁻¹ A⁻¹, which is block tridiagonal
//! because A⁻¹ is block bidiagonal (identity, −Φ_i). Nothing here forms an (N+1)·2k square
//! matrix, except [`SymmetricBlockTridiagonal::to_dense`] for tests and small cases.

use super::{Skill, SkillError};
use nalgebra::{Cholesky, DMatrix, DVector, DVectorView, Dyn};

/// A symmetric block-tridiagonal matrix: `diagonal[i]` is block (i, i), `lower[i]` is block
/// (i + 1, i) (so block (i, i + 1) is `lower[i]ᵀ`).
#[derive(Clone, Debug, PartialEq)]
pub struct SymmetricBlockTridiagonal {
    /// The diagonal blocks, each symmetric (for a skill's precision, N + 1 blocks of 2k × 2k).
    pub diagonal: Vec<DMatrix<f64>>,
    /// The sub-diagonal blocks, one fewer than `diagonal` (for a skill's precision, N of
    /// 2k × 2k).
    pub lower: Vec<DMatrix<f64>>,
}

impl SymmetricBlockTridiagonal {
    /// The dense matrix; for tests and small problems only.
    pub fn to_dense(&self) -> DMatrix<f64> {
        let b = self.diagonal[0].nrows();
        let n = self.diagonal.len() * b;
        let mut out = DMatrix::zeros(n, n);
        for (i, d) in self.diagonal.iter().enumerate() {
            out.view_mut((i * b, i * b), (b, b)).copy_from(d);
        }
        for (i, l) in self.lower.iter().enumerate() {
            out.view_mut(((i + 1) * b, i * b), (b, b)).copy_from(l);
            out.view_mut((i * b, (i + 1) * b), (b, b))
                .copy_from(&l.transpose());
        }
        out
    }

    /// y = M x for a stacked vector x (block size b).
    pub fn mul_vector(&self, x: &DVector<f64>) -> DVector<f64> {
        let b = self.diagonal[0].nrows();
        let mut y = DVector::zeros(x.len());
        for (i, d) in self.diagonal.iter().enumerate() {
            let xi = x.rows(i * b, b);
            let mut yi = d * xi;
            if i > 0 {
                yi += &self.lower[i - 1] * x.rows((i - 1) * b, b);
            }
            if i + 1 < self.diagonal.len() {
                yi += self.lower[i].transpose() * x.rows((i + 1) * b, b);
            }
            y.rows_mut(i * b, b).copy_from(&yi);
        }
        y
    }
}

/// log N(e; 0, LLᵀ) = −½ |L⁻¹e|² − Σ log L_jj − (d/2) log 2π.
pub(crate) fn gaussian_log_density(chol: &Cholesky<f64, Dyn>, e: &DVector<f64>) -> f64 {
    let l = chol.l_dirty();
    let mut z = e.clone();
    // Forward substitution on the lower factor (l_dirty's upper part is not read).
    let n = z.len();
    let mut log_det_half = 0.0;
    for r in 0..n {
        let mut s = z[r];
        for c in 0..r {
            s -= l[(r, c)] * z[c];
        }
        z[r] = s / l[(r, r)];
        log_det_half += l[(r, r)].ln();
    }
    -0.5 * z.norm_squared() - log_det_half - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln()
}

/// A deterministic standard-normal generator (SplitMix64 and Box–Muller), so that sampled
/// trajectories are reproducible from a seed without an RNG dependency.
#[derive(Clone, Debug)]
pub struct StandardNormal {
    state: u64,
    spare: Option<f64>,
}

impl StandardNormal {
    /// A generator whose sequence is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }
    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^= z >> 31;
        // In (0, 1]: never 0, so the logarithm below is finite.
        ((z >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }
    /// The next N(0, 1) draw.
    pub fn draw(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let a = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}

impl Skill {
    /// The prior mean μ_i, i = 0..=N: μ_0 = μ₀, μ_{i+1} = Φ_i μ_i + u_i; 2k × (N + 1).
    pub fn mean(&self) -> DMatrix<f64> {
        let n = self.state_dim();
        let mut out = DMatrix::zeros(n, self.num_states());
        out.set_column(0, self.initial_mean());
        for (i, iv) in self.intervals().iter().enumerate() {
            let next = &iv.transition * out.column(i) + &iv.bias;
            out.set_column(i + 1, &next);
        }
        out
    }

    /// The mean positions p_i (k × (N + 1)), e.g. as the path a reproduction should follow.
    pub fn mean_positions(&self) -> DMatrix<f64> {
        self.mean().rows(0, self.dims()).into_owned()
    }

    /// The marginal covariance P_i of each state: P_0 = Q₀, P_{i+1} = Φ_i P_i Φ_iᵀ + Q_i (the
    /// diagonal blocks of K).
    pub fn marginal_covariances(&self) -> Vec<DMatrix<f64>> {
        self.propagate_covariance(self.initial_covariance().clone())
    }

    /// The covariance of each state when the first one's is `initial`: P_0 = `initial`,
    /// P_{i+1} = Φ_i P_i Φ_iᵀ + Q_i, symmetrised at every step. With `initial` = 0 it is the
    /// spread of the states about the prior's prediction from a known first state.
    pub fn propagate_covariance(&self, initial: DMatrix<f64>) -> Vec<DMatrix<f64>> {
        let mut out = Vec::with_capacity(self.num_states());
        out.push(initial);
        for iv in self.intervals() {
            let prev = &out[out.len() - 1];
            let p = &iv.transition * prev * iv.transition.transpose() + &iv.noise;
            out.push((&p + p.transpose()) * 0.5);
        }
        out
    }

    /// Q_i⁻¹ for every interval (and Q₀⁻¹ first), from the kept Cholesky factors.
    fn noise_inverses(&self) -> (DMatrix<f64>, Vec<DMatrix<f64>>) {
        (
            self.initial_chol.inverse(),
            self.noise_chol.iter().map(|c| c.inverse()).collect(),
        )
    }

    /// The precision K⁻¹ = A⁻ᵀ Q⁻¹ A⁻¹ as its blocks:
    /// (i, i) = \[i = 0\] Q₀⁻¹ + \[i > 0\] Q_{i−1}⁻¹ + \[i < N\] Φ_iᵀ Q_i⁻¹ Φ_i and
    /// (i + 1, i) = −Q_i⁻¹ Φ_i.
    pub fn precision(&self) -> SymmetricBlockTridiagonal {
        let (q0_inv, q_inv) = self.noise_inverses();
        let mut diagonal = vec![q0_inv];
        let mut lower = Vec::with_capacity(self.num_intervals());
        for (iv, qi) in self.intervals().iter().zip(&q_inv) {
            let qi_phi = qi * &iv.transition;
            if let Some(last) = diagonal.last_mut() {
                *last += iv.transition.transpose() * &qi_phi;
            }
            diagonal.push(qi.clone());
            lower.push(-qi_phi);
        }
        SymmetricBlockTridiagonal { diagonal, lower }
    }

    /// The dense covariance K = A Q Aᵀ; for tests and small cases only, O((N·2k)²) memory.
    pub fn dense_covariance(&self) -> DMatrix<f64> {
        let n = self.state_dim();
        let s = self.num_states();
        // Block (i, j), j ≤ i, is Φ(t_i, t_j) P_j, with Φ(t_i, t_j) = Φ_{i−1} ⋯ Φ_j.
        let p = self.marginal_covariances();
        let mut k = DMatrix::zeros(n * s, n * s);
        for (j, p_j) in p.iter().enumerate() {
            let mut block = p_j.clone();
            for i in j..s {
                if i > j {
                    block = &self.interval(i - 1).transition * block;
                }
                k.view_mut((i * n, j * n), (n, n)).copy_from(&block);
                k.view_mut((j * n, i * n), (n, n))
                    .copy_from(&block.transpose());
            }
        }
        k
    }

    fn check_trajectory(&self, states: &DMatrix<f64>) -> Result<(), SkillError> {
        let want = (self.state_dim(), self.num_states());
        if states.shape() != want {
            return Err(SkillError::InvalidSetting {
                setting: "trajectory",
                value: format!("{} × {}", states.nrows(), states.ncols()),
                reason: format!(
                    "the skill's states are 2k × (N + 1) = {} × {}",
                    want.0, want.1
                ),
            });
        }
        if let Some(p) = states.iter().position(|v| !v.is_finite()) {
            return Err(SkillError::InvalidSetting {
                setting: "trajectory",
                value: format!("state {}, coordinate {}", p / want.0, p % want.0),
                reason: "is not finite".into(),
            });
        }
        Ok(())
    }

    /// The log-likelihood log N(X; μ, K) of a workspace trajectory X (2k × (N + 1), column i =
    /// [p_i; ṗ_i]), evaluated factor by factor in O(N·k³):
    /// log N(x_0; μ₀, Q₀) + Σ_i log N(x_{i+1} − Φ_i x_i − u_i; 0, Q_i).
    pub fn log_likelihood(&self, states: &DMatrix<f64>) -> Result<f64, SkillError> {
        self.check_trajectory(states)?;
        Ok(self.log_likelihood_unchecked(states))
    }

    pub(crate) fn log_likelihood_unchecked(&self, states: &DMatrix<f64>) -> f64 {
        let col = |i: usize| -> DVectorView<'_, f64> { states.column(i) };
        gaussian_log_density(&self.initial_chol, &(col(0) - self.initial_mean()))
            + self.transition_log_likelihood_unchecked(states)
    }

    /// The log-likelihood of X's motion alone: Σ_i log N(x_{i+1} − Φ_i x_i − u_i; 0, Q_i),
    /// without the term of the first state. This is the success score of a reproduction: a new
    /// start is the point of reproducing a skill, so where the trajectory starts must not count
    /// against it, only how it moves from there.
    pub fn transition_log_likelihood(&self, states: &DMatrix<f64>) -> Result<f64, SkillError> {
        self.check_trajectory(states)?;
        Ok(self.transition_log_likelihood_unchecked(states))
    }

    pub(crate) fn transition_log_likelihood_unchecked(&self, states: &DMatrix<f64>) -> f64 {
        let col = |i: usize| -> DVectorView<'_, f64> { states.column(i) };
        let mut ll = 0.0;
        for (i, (iv, chol)) in self.intervals().iter().zip(&self.noise_chol).enumerate() {
            let e = col(i + 1) - &iv.transition * col(i) - &iv.bias;
            ll += gaussian_log_density(chol, &e);
        }
        ll
    }

    /// One trajectory drawn from the prior, 2k × (N + 1): x_0 = μ₀ + L₀ξ, x_{i+1} = Φ_i x_i +
    /// u_i + L_i ξ with Q = LLᵀ and ξ standard normal draws from `normal`.
    pub fn sample(&self, normal: &mut impl FnMut() -> f64) -> DMatrix<f64> {
        let n = self.state_dim();
        let mut xi = || DVector::from_fn(n, |_, _| normal());
        let mut out = DMatrix::zeros(n, self.num_states());
        out.set_column(0, &(self.initial_mean() + self.initial_chol.l() * xi()));
        for (i, (iv, chol)) in self.intervals().iter().zip(&self.noise_chol).enumerate() {
            let next = &iv.transition * out.column(i) + &iv.bias + chol.l() * xi();
            out.set_column(i + 1, &next);
        }
        out
    }
}
