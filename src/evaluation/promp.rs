//! The ProMP baseline (Paraschos et al., 2013) for `clamp evaluate`: a Gaussian over the weights
//! of normalised radial basis functions of the phase z = t / T, fitted to the training
//! demonstrations and conditioned on the new start (and goal), the way ProMP libraries reproduce
//! a skill. Implemented here from the model's definition so the comparison runs on the same
//! folds and inputs as clamp.
//!
//! Per dimension d, position p_d(z) = φ(z)ᵀ w_d with K bases φ_j(z) = b_j(z) / Σ_l b_l(z),
//! b_j(z) = exp(−(z − c_j)² / (2h)), centres c_j evenly spaced on [0, 1] and h the square of
//! their spacing. Each demonstration's weights are fitted by ridge regression (λ_w = 1e-6); the
//! weights of all dimensions form one Gaussian N(μ_w, Σ_w) over the demonstrations (Σ_w with a
//! 1e-8 floor on its diagonal, as ProMP implementations regularise it). Conditioning on a
//! position p* at phase z*: μ_w ← μ_w + Σ_w Hᵀ (σ_y² I + H Σ_w Hᵀ)⁻¹ (p* − H μ_w), with
//! H = I_k ⊗ φ(z*)ᵀ and σ_y = 1e-5 m; velocities are dφ/dz · (1/T) times the weights.
//!
//! σ_y² (1e-10) sits below the weight floor (1e-8) on purpose: M − 1 training demonstrations
//! span at most M − 2 weight directions, which a start and a goal in 3D (six constraints) can
//! exhaust; the floor's directions then take up the rest, so the conditioned mean meets both.

use nalgebra::{DMatrix, DVector};

/// Settings of the baseline.
#[derive(Clone, Debug, PartialEq)]
pub struct PrompSettings {
    /// Basis functions per dimension.
    pub basis: usize,
    /// Ridge regularisation of each demonstration's weight fit.
    pub ridge: f64,
    /// Added to the diagonal of the weight covariance.
    pub covariance_floor: f64,
    /// σ of the conditioning observations, metres (see the module documentation).
    pub observation_sigma: f64,
}

impl Default for PrompSettings {
    fn default() -> Self {
        PrompSettings {
            basis: 30,
            ridge: 1e-6,
            covariance_floor: 1e-8,
            observation_sigma: 1e-5,
        }
    }
}

/// A ProMP fitted to demonstrations of `states` support states.
pub struct Promp {
    dims: usize,
    /// Φ, (N + 1) × K, and dΦ/dt.
    phi: DMatrix<f64>,
    dphi: DMatrix<f64>,
    mean: DVector<f64>,
    covariance: DMatrix<f64>,
    settings: PrompSettings,
}

/// Normalised bases and their time derivative at the phases of `states` states over `duration`.
fn basis_matrices(states: usize, basis: usize, duration: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let centres: Vec<f64> = (0..basis)
        .map(|j| j as f64 / (basis - 1).max(1) as f64)
        .collect();
    let h = (1.0 / (basis - 1).max(1) as f64).powi(2);
    let mut phi = DMatrix::zeros(states, basis);
    let mut dphi = DMatrix::zeros(states, basis);
    for i in 0..states {
        let z = i as f64 / (states - 1) as f64;
        let b: Vec<f64> = centres
            .iter()
            .map(|c| (-(z - c).powi(2) / (2.0 * h)).exp())
            .collect();
        let db: Vec<f64> = centres
            .iter()
            .zip(&b)
            .map(|(c, bj)| -(z - c) / h * bj)
            .collect();
        let (s, ds): (f64, f64) = (b.iter().sum(), db.iter().sum());
        for j in 0..basis {
            phi[(i, j)] = b[j] / s;
            // d/dz (b_j / s) = (b_j' s − b_j s') / s², and dz/dt = 1 / T.
            dphi[(i, j)] = (db[j] * s - b[j] * ds) / (s * s) / duration;
        }
    }
    (phi, dphi)
}

impl Promp {
    /// Fits to `demos` (each 2k × (N + 1), rows 0..k the positions), spaced `delta_t` apart.
    pub fn fit(
        demos: &[DMatrix<f64>],
        delta_t: f64,
        settings: &PrompSettings,
    ) -> Result<Self, String> {
        let first = demos
            .first()
            .ok_or("the ProMP baseline needs demonstrations")?;
        let (dims, states) = (first.nrows() / 2, first.ncols());
        if settings.basis < 2 {
            return Err(format!(
                "the ProMP baseline needs at least 2 basis functions, got {}",
                settings.basis
            ));
        }
        let duration = delta_t * (states - 1) as f64;
        let (phi, dphi) = basis_matrices(states, settings.basis, duration);
        let k = settings.basis;
        let gram = phi.transpose() * &phi + DMatrix::identity(k, k) * settings.ridge;
        let gram = gram
            .cholesky()
            .ok_or("the ProMP basis Gram matrix is not positive definite")?;
        let weights: Vec<DVector<f64>> = demos
            .iter()
            .map(|x| {
                let mut w = DVector::zeros(dims * k);
                for d in 0..dims {
                    let y = x.row(d).transpose();
                    w.rows_mut(d * k, k)
                        .copy_from(&gram.solve(&(phi.transpose() * y)));
                }
                w
            })
            .collect();
        let m = weights.len() as f64;
        let mean = weights.iter().fold(DVector::zeros(dims * k), |a, w| a + w) / m;
        let mut covariance = DMatrix::identity(dims * k, dims * k) * settings.covariance_floor;
        if weights.len() > 1 {
            for w in &weights {
                let e = w - &mean;
                covariance += &e * e.transpose() / (m - 1.0);
            }
        }
        Ok(Promp {
            dims,
            phi,
            dphi,
            mean,
            covariance,
            settings: settings.clone(),
        })
    }

    /// Conditions on the position `p` at support state `state`.
    pub fn condition(&mut self, state: usize, p: &DVector<f64>) {
        let (k, dims) = (self.settings.basis, self.dims);
        let mut h = DMatrix::zeros(dims, dims * k);
        for d in 0..dims {
            for j in 0..k {
                h[(d, d * k + j)] = self.phi[(state, j)];
            }
        }
        let s = &h * &self.covariance * h.transpose()
            + DMatrix::identity(dims, dims) * self.settings.observation_sigma.powi(2);
        let gain = &self.covariance
            * h.transpose()
            * s.try_inverse()
                .expect("σ_y² I + H Σ Hᵀ is positive definite");
        self.mean = &self.mean + &gain * (p - &h * &self.mean);
        self.covariance = &self.covariance - &gain * &h * &self.covariance;
    }

    /// The mean trajectory, 2k × (N + 1): positions and velocities.
    pub fn mean_trajectory(&self) -> DMatrix<f64> {
        let (k, dims) = (self.settings.basis, self.dims);
        let states = self.phi.nrows();
        let mut x = DMatrix::zeros(2 * dims, states);
        for d in 0..dims {
            let w = self.mean.rows(d * k, k);
            x.row_mut(d).copy_from(&(&self.phi * w).transpose());
            x.row_mut(dims + d).copy_from(&(&self.dphi * w).transpose());
        }
        x
    }
}
