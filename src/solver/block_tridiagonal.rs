//! Symmetric block-tridiagonal systems, the normal equations of a trajectory whose variables are
//! ordered by time: every factor touches one support state or two consecutive ones, so with the
//! 2n variables (q_i, q̇_i) of state i in block i, H has diagonal blocks D_i and off-diagonal
//! blocks B_i = H[i, i + 1] only.
//!
//! Block Cholesky, H + λI = L Lᵀ with L block lower bidiagonal:
//!   L_0 L_0ᵀ = D_0 + λI,  Y_i = L_i⁻¹ B_i,  L_{i+1} L_{i+1}ᵀ = D_{i+1} + λI − Y_iᵀ Y_i,
//! and the sub-diagonal blocks of L are Y_iᵀ. Solving is one forward and one backward sweep:
//!   z_0 = L_0⁻¹ r_0,  z_{i+1} = L_{i+1}⁻¹ (r_{i+1} − Y_iᵀ z_i),
//!   x_N = L_N⁻ᵀ z_N,  x_i = L_i⁻ᵀ (z_i − Y_i x_{i+1}).
//! That is O(N·(2n)³) work, and every buffer is allocated once, in [`BlockTridiagonal::new`].

use nalgebra::{DMatrix, DVector, DVectorView, DVectorViewMut};

/// The factorisation met a pivot that is not positive: H + λI is singular or indefinite.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "the linear system is not positive definite: pivot {pivot:e} at row {row} of block {block}"
)]
pub struct NotPositiveDefinite {
    pub block: usize,
    pub row: usize,
    pub pivot: f64,
}

#[derive(Clone, Debug)]
pub struct BlockTridiagonal {
    size: usize,
    diagonal: Vec<DMatrix<f64>>,
    upper: Vec<DMatrix<f64>>,
    /// L_i after [`Self::factor`] (lower triangle; the strict upper triangle is zero).
    chol: Vec<DMatrix<f64>>,
    /// 1 / diag(L_i): the substitutions multiply by these, as a division per row would leave
    /// them waiting on the divider.
    inv_diag: Vec<Vec<f64>>,
    /// Y_i = L_i⁻¹ B_i after [`Self::factor`].
    coupling: Vec<DMatrix<f64>>,
    factored: bool,
}

impl BlockTridiagonal {
    /// A zero system of `blocks` diagonal blocks of `size` × `size` (`blocks` ≥ 1).
    pub fn new(blocks: usize, size: usize) -> Self {
        let zeros = |count: usize| vec![DMatrix::zeros(size, size); count];
        let off = blocks.saturating_sub(1);
        Self {
            size,
            diagonal: zeros(blocks),
            upper: zeros(off),
            chol: zeros(blocks),
            inv_diag: vec![vec![0.0; size]; blocks],
            coupling: zeros(off),
            factored: false,
        }
    }

    pub fn blocks(&self) -> usize {
        self.diagonal.len()
    }
    pub fn block_size(&self) -> usize {
        self.size
    }
    /// The number of unknowns.
    pub fn dim(&self) -> usize {
        self.blocks() * self.size
    }

    /// Sets H to zero.
    pub fn clear(&mut self) {
        for m in self.diagonal.iter_mut().chain(self.upper.iter_mut()) {
            m.as_mut_slice().fill(0.0);
        }
        self.factored = false;
    }

    /// D_i, to accumulate into (symmetric: fill both triangles).
    pub fn diagonal_mut(&mut self, i: usize) -> &mut DMatrix<f64> {
        self.factored = false;
        &mut self.diagonal[i]
    }
    /// B_i = H[i, i + 1].
    pub fn upper_mut(&mut self, i: usize) -> &mut DMatrix<f64> {
        self.factored = false;
        &mut self.upper[i]
    }

    /// The stored block at block row `row` and block column `col` ≥ `row`: the diagonal block,
    /// the block above it (`col = row + 1`), or `None` for blocks that are not stored (the
    /// lower ones are the transposes of the upper, the rest are zero).
    pub fn block_mut(&mut self, row: usize, col: usize) -> Option<&mut DMatrix<f64>> {
        if col == row {
            Some(self.diagonal_mut(row))
        } else if col == row + 1 {
            Some(self.upper_mut(row))
        } else {
            None
        }
    }
    pub fn diagonal(&self, i: usize) -> &DMatrix<f64> {
        &self.diagonal[i]
    }
    pub fn upper(&self, i: usize) -> &DMatrix<f64> {
        &self.upper[i]
    }

    /// Factors H + damping·I, keeping H itself.
    pub fn factor(&mut self, damping: f64) -> Result<(), NotPositiveDefinite> {
        self.factored = false;
        let blocks = self.blocks();
        for i in 0..blocks {
            let l = &mut self.chol[i];
            l.as_mut_slice()
                .copy_from_slice(self.diagonal[i].as_slice());
            for j in 0..self.size {
                l[(j, j)] += damping;
            }
            if i > 0 {
                subtract_gram(l, &self.coupling[i - 1]);
            }
            let inv = &mut self.inv_diag[i];
            cholesky_in_place(l, inv).map_err(|(row, pivot)| NotPositiveDefinite {
                block: i,
                row,
                pivot,
            })?;
            if i + 1 < blocks {
                let y = &mut self.coupling[i];
                y.as_mut_slice().copy_from_slice(self.upper[i].as_slice());
                forward_substitute_columns(l, inv, y);
            }
        }
        self.factored = true;
        Ok(())
    }

    /// x ← (H + damping·I)⁻¹ x with the last [`Self::factor`]; `false` (x untouched) if the
    /// system has not been factored since it last changed or x has the wrong length.
    pub fn solve_in_place(&self, x: &mut DVector<f64>) -> bool {
        if !self.factored || x.len() != self.dim() {
            return false;
        }
        let b = self.size;
        let data = x.as_mut_slice();
        for i in 0..self.blocks() {
            let (done, rest) = data.split_at_mut(i * b);
            let zi = &mut rest[..b];
            if i > 0 {
                // z_i −= Y_{i−1}ᵀ z_{i−1}: row j of Yᵀ is column j of Y.
                let prev = &done[(i - 1) * b..];
                for (z, column) in zi
                    .iter_mut()
                    .zip(self.coupling[i - 1].as_slice().chunks_exact(b))
                {
                    *z -= dot(column, prev);
                }
            }
            forward_substitute(&self.chol[i], &self.inv_diag[i], zi);
        }
        for i in (0..self.blocks()).rev() {
            let (head, later) = data.split_at_mut((i + 1) * b);
            let xi = &mut head[i * b..];
            if i + 1 < self.blocks() {
                // x_i −= Y_i x_{i+1}, column by column of Y_i.
                let next = &later[..b];
                for (column, &v) in self.coupling[i].as_slice().chunks_exact(b).zip(next) {
                    for (x, y) in xi.iter_mut().zip(column) {
                        *x -= y * v;
                    }
                }
            }
            backward_substitute_transposed(&self.chol[i], &self.inv_diag[i], xi);
        }
        true
    }

    /// out ← H x (H without damping); `false` if a length is wrong.
    pub fn multiply(&self, x: &DVector<f64>, out: &mut DVector<f64>) -> bool {
        if x.len() != self.dim() || out.len() != self.dim() {
            return false;
        }
        let b = self.size;
        let block = |i: usize| DVectorView::from_slice(&x.as_slice()[i * b..(i + 1) * b], b);
        for i in 0..self.blocks() {
            let mut oi = DVectorViewMut::from_slice(&mut out.as_mut_slice()[i * b..(i + 1) * b], b);
            oi.gemv(1.0, &self.diagonal[i], &block(i), 0.0);
            if i + 1 < self.blocks() {
                oi.gemv(1.0, &self.upper[i], &block(i + 1), 1.0);
            }
            if i > 0 {
                oi.gemv_tr(1.0, &self.upper[i - 1], &block(i - 1), 1.0);
            }
        }
        true
    }
}

/// A ← L with A = L Lᵀ (lower triangle; the strict upper triangle is zeroed), and `inv` ← 1 /
/// diag(L). Fails with the row and value of the first pivot that is not positive and finite, as
/// Eigen's LLT (which GTSAM's elimination uses) fails on a pivot ≤ 0.
fn cholesky_in_place(a: &mut DMatrix<f64>, inv: &mut [f64]) -> Result<(), (usize, f64)> {
    let n = a.nrows();
    let data = a.as_mut_slice();
    // Column by column (left-looking): column j −= L[j, k] · column k for k < j, each a run
    // down contiguous memory.
    for j in 0..n {
        let (done, rest) = data.split_at_mut(j * n);
        let column = &mut rest[..n];
        for k in 0..j {
            let lk = &done[k * n..(k + 1) * n];
            let ljk = lk[j];
            if ljk != 0.0 {
                for (c, l) in column[j..].iter_mut().zip(&lk[j..]) {
                    *c -= l * ljk;
                }
            }
        }
        let pivot = column[j];
        if !(pivot > 0.0 && pivot.is_finite()) {
            return Err((j, pivot));
        }
        let ljj = pivot.sqrt();
        column[j] = ljj;
        inv[j] = 1.0 / ljj;
        for c in &mut column[j + 1..] {
            *c *= inv[j];
        }
        column[..j].fill(0.0);
    }
    Ok(())
}

/// A ← A − YᵀY for symmetric A (both triangles).
fn subtract_gram(a: &mut DMatrix<f64>, y: &DMatrix<f64>) {
    let n = a.nrows();
    let yd = y.as_slice();
    let ad = a.as_mut_slice();
    for j in 0..n {
        let yj = &yd[j * n..(j + 1) * n];
        for k in j..n {
            let g = dot(yj, &yd[k * n..(k + 1) * n]);
            ad[j * n + k] -= g;
            if k != j {
                ad[k * n + j] -= g;
            }
        }
    }
}

/// v ← L⁻¹ v for lower-triangular L, `inv` = 1 / diag(L), column-oriented.
fn forward_substitute(l: &DMatrix<f64>, inv: &[f64], v: &mut [f64]) {
    let n = v.len();
    let data = l.as_slice();
    for k in 0..n {
        let column = &data[k * n..(k + 1) * n];
        v[k] *= inv[k];
        let vk = v[k];
        if vk != 0.0 {
            for (x, lk) in v[k + 1..].iter_mut().zip(&column[k + 1..]) {
                *x -= lk * vk;
            }
        }
    }
}

/// Y ← L⁻¹ Y, all columns at once: step k of every column's substitution is independent of
/// the other columns', so interleaving them keeps the processor busy where one column alone
/// would wait on each step.
fn forward_substitute_columns(l: &DMatrix<f64>, inv: &[f64], y: &mut DMatrix<f64>) {
    let n = l.nrows();
    let data = l.as_slice();
    for k in 0..n {
        let lk = &data[k * n + k + 1..(k + 1) * n];
        for column in y.as_mut_slice().chunks_exact_mut(n) {
            let ykc = column[k] * inv[k];
            column[k] = ykc;
            if ykc != 0.0 {
                for (x, l) in column[k + 1..].iter_mut().zip(lk) {
                    *x -= l * ykc;
                }
            }
        }
    }
}

/// v ← L⁻ᵀ v for lower-triangular L, `inv` = 1 / diag(L): row k of Lᵀ is column k of L.
fn backward_substitute_transposed(l: &DMatrix<f64>, inv: &[f64], v: &mut [f64]) {
    let n = v.len();
    let data = l.as_slice();
    for k in (0..n).rev() {
        let column = &data[k * n..(k + 1) * n];
        v[k] = (v[k] - dot(&column[k + 1..], &v[k + 1..])) * inv[k];
    }
}

/// aᵀb with four partial sums: a single running sum makes every add wait for the last, which
/// for blocks this small is most of the time spent.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = a4
        .remainder()
        .iter()
        .zip(b4.remainder())
        .map(|(x, y)| x * y)
        .sum();
    let mut sums = [0.0; 4];
    for (x, y) in a4.zip(b4) {
        for k in 0..4 {
            sums[k] += x[k] * y[k];
        }
    }
    (sums[0] + sums[1]) + (sums[2] + sums[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    /// A random SPD block-tridiagonal system and its dense form.
    fn random_system(blocks: usize, size: usize, seed: u64) -> (BlockTridiagonal, DMatrix<f64>) {
        let mut s = seed;
        let dim = blocks * size;
        // H = AᵀA + I for A with the chain's sparsity: each row touches blocks i and i + 1.
        let rows = 2 * dim;
        let mut a = DMatrix::zeros(rows, dim);
        for r in 0..rows {
            let i = (r / (2 * size)).min(blocks - 1);
            let span = if i + 1 < blocks { 2 * size } else { size };
            for c in 0..span {
                a[(r, i * size + c)] = lcg(&mut s);
            }
        }
        let dense = a.transpose() * &a + DMatrix::identity(dim, dim);
        let mut system = BlockTridiagonal::new(blocks, size);
        for i in 0..blocks {
            system
                .diagonal_mut(i)
                .copy_from(&dense.view((i * size, i * size), (size, size)));
            if i + 1 < blocks {
                system
                    .upper_mut(i)
                    .copy_from(&dense.view((i * size, (i + 1) * size), (size, size)));
            }
        }
        (system, dense)
    }

    #[test]
    fn block_cholesky_solves_what_a_dense_solve_solves() {
        for (blocks, size, damping) in [(1, 3, 0.0), (2, 2, 0.5), (7, 4, 0.0), (12, 6, 1e3)] {
            let (mut system, dense) = random_system(blocks, size, (blocks * size) as u64);
            let dim = blocks * size;
            let rhs = DVector::from_fn(dim, |i, _| (i as f64 * 0.37).sin());
            system.factor(damping).unwrap();
            let mut x = rhs.clone();
            assert!(system.solve_in_place(&mut x));
            let damped = &dense + DMatrix::identity(dim, dim) * damping;
            let expected = damped.clone().lu().solve(&rhs).unwrap();
            assert!((&x - &expected).amax() < 1e-10 * expected.amax().max(1.0));
            let mut hx = DVector::zeros(dim);
            assert!(system.multiply(&x, &mut hx));
            assert!((hx - &dense * &x).amax() < 1e-10);
        }
    }

    #[test]
    fn an_indefinite_system_is_an_error_naming_the_block() {
        let (mut system, _) = random_system(4, 3, 5);
        system.diagonal_mut(2)[(1, 1)] = -1e6;
        let err = system.factor(0.0).unwrap_err();
        assert_eq!(err.block, 2);
        assert!(err.to_string().contains("not positive definite"), "{err}");
        // A failed factorisation leaves nothing to solve with.
        let mut x = DVector::zeros(12);
        assert!(!system.solve_in_place(&mut x));
        // Enough damping makes it definite again.
        system.factor(2e6).unwrap();
        assert!(system.solve_in_place(&mut x));
    }

    #[test]
    fn a_singular_system_and_nan_are_errors_not_panics() {
        let mut system = BlockTridiagonal::new(3, 2);
        assert!(system.factor(0.0).is_err());
        system.diagonal_mut(0)[(0, 0)] = f64::NAN;
        assert!(system.factor(1.0).is_err());
    }
}
