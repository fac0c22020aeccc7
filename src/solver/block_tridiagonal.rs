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
//!
//! Y_i is stored transposed, so that every kernel works on whole columns: each builds one
//! column at a time in a buffer of its own, which for blocks up to `STACK_COLUMN` (16) rows is
//! a local array the compiler keeps in registers (a column updated in place would go to memory
//! and back for every term).

use nalgebra::{DMatrix, DVector, DVectorView, DVectorViewMut};

/// The factorisation met a pivot that is not positive: H + λI is singular or indefinite.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "the linear system is not positive definite: pivot {pivot:e} at row {row} of block {block}"
)]
pub struct NotPositiveDefinite {
    /// The block row of the pivot (the support state, in a trajectory's normal equations).
    pub block: usize,
    /// Its row within the block, from 0 (q_i's rows first, then q̇_i's).
    pub row: usize,
    /// The pivot itself, the value whose square root would be that diagonal entry of L_i: not
    /// positive, or not finite.
    pub pivot: f64,
}

/// A symmetric block-tridiagonal H (diagonal blocks D_i, upper blocks B_i) and its block
/// Cholesky factor, with every buffer allocated once (see the module documentation).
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
    /// Y_iᵀ = (L_i⁻¹ B_i)ᵀ after [`Self::factor`].
    coupling: Vec<DMatrix<f64>>,
    /// The column buffer of blocks larger than [`STACK_COLUMN`].
    column: Vec<f64>,
    factored: bool,
}

/// The largest block whose column buffer is a local array (2n for robots of up to 8 joints).
const STACK_COLUMN: usize = 16;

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
            column: vec![0.0; size],
            factored: false,
        }
    }

    /// The number of diagonal blocks (support states).
    pub fn blocks(&self) -> usize {
        self.diagonal.len()
    }
    /// The side of a block (2n for n joints).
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
    /// D_i.
    pub fn diagonal(&self, i: usize) -> &DMatrix<f64> {
        &self.diagonal[i]
    }
    /// B_i = H[i, i + 1].
    pub fn upper(&self, i: usize) -> &DMatrix<f64> {
        &self.upper[i]
    }

    /// Factors H + damping·I, keeping H itself.
    pub fn factor(&mut self, damping: f64) -> Result<(), NotPositiveDefinite> {
        // `factor_sized` and its kernels are compiled per common block size.
        super::with_size_known!(self.size, |n| self.factor_sized(n, damping, None))
    }

    /// Factors H + damping·diag(`scale`), keeping H itself: Marquardt's damping, `scale` one
    /// value per unknown.
    pub fn factor_scaled(
        &mut self,
        damping: f64,
        scale: &[f64],
    ) -> Result<(), NotPositiveDefinite> {
        assert_eq!(scale.len(), self.dim(), "one damping scale per unknown");
        super::with_size_known!(self.size, |n| self.factor_sized(n, damping, Some(scale)))
    }

    #[inline(always)]
    fn factor_sized(
        &mut self,
        n: usize,
        damping: f64,
        scale: Option<&[f64]>,
    ) -> Result<(), NotPositiveDefinite> {
        self.factored = false;
        let mut stack = [0.0; STACK_COLUMN];
        let column = if n <= STACK_COLUMN {
            &mut stack[..n]
        } else {
            &mut self.column[..n]
        };
        let blocks = self.diagonal.len();
        for i in 0..blocks {
            let l = &mut self.chol[i].as_mut_slice()[..n * n];
            l.copy_from_slice(&self.diagonal[i].as_slice()[..n * n]);
            match scale {
                None => {
                    for j in 0..n {
                        l[j * n + j] += damping;
                    }
                }
                Some(scale) => {
                    for (j, &d) in scale[i * n..(i + 1) * n].iter().enumerate() {
                        l[j * n + j] += damping * d;
                    }
                }
            }
            if i > 0 {
                subtract_outer(n, l, self.coupling[i - 1].as_slice(), column);
            }
            let inv = &mut self.inv_diag[i][..n];
            cholesky_in_place(n, l, inv, column).map_err(|(row, pivot)| NotPositiveDefinite {
                block: i,
                row,
                pivot,
            })?;
            if i + 1 < blocks {
                let z = self.coupling[i].as_mut_slice();
                coupling_transposed(n, l, inv, self.upper[i].as_slice(), z, column);
            }
        }
        self.factored = true;
        Ok(())
    }

    /// x ← (H + damping·D)⁻¹ x with the last [`Self::factor`] or [`Self::factor_scaled`];
    /// `false` (x untouched) if the system has not been factored since it last changed or x
    /// has the wrong length.
    pub fn solve_in_place(&self, x: &mut DVector<f64>) -> bool {
        if !self.factored || x.len() != self.dim() {
            return false;
        }
        super::with_size_known!(self.size, |n| self.solve_sized(n, x.as_mut_slice()));
        true
    }

    #[inline(always)]
    fn solve_sized(&self, b: usize, data: &mut [f64]) {
        for i in 0..self.blocks() {
            let (done, rest) = data.split_at_mut(i * b);
            let zi = &mut rest[..b];
            if i > 0 {
                // z_i −= Y_{i−1}ᵀ z_{i−1}, column by column of the stored Y_{i−1}ᵀ.
                let prev = &done[(i - 1) * b..][..b];
                for (column, &v) in self.coupling[i - 1].as_slice().chunks_exact(b).zip(prev) {
                    for (z, y) in zi.iter_mut().zip(column) {
                        *z -= y * v;
                    }
                }
            }
            forward_substitute(self.chol[i].as_slice(), &self.inv_diag[i], zi);
        }
        for i in (0..self.blocks()).rev() {
            let (head, later) = data.split_at_mut((i + 1) * b);
            let xi = &mut head[i * b..];
            if i + 1 < self.blocks() {
                // x_i −= Y_i x_{i+1}: row r of Y_i is column r of the stored Y_iᵀ.
                let next = &later[..b];
                for (x, column) in xi
                    .iter_mut()
                    .zip(self.coupling[i].as_slice().chunks_exact(b))
                {
                    *x -= dot(column, next);
                }
            }
            backward_substitute_transposed(self.chol[i].as_slice(), &self.inv_diag[i], xi);
        }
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

/// A ← L with A = L Lᵀ for the n × n column-major `a` (lower triangle; the strict upper
/// triangle is zeroed), and `inv` ← 1 / diag(L); `column` is n scratch. Fails with the row and
/// value of the first pivot that is not positive and finite, as Eigen's LLT (which GTSAM's
/// elimination uses) fails on a pivot ≤ 0.
#[inline(always)]
fn cholesky_in_place(
    n: usize,
    a: &mut [f64],
    inv: &mut [f64],
    column: &mut [f64],
) -> Result<(), (usize, f64)> {
    let a = &mut a[..n * n];
    let inv = &mut inv[..n];
    // Left-looking: column j of L is column j of A less L[j, k] · column k of L for k < j,
    // divided by the pivot. Whole columns are combined (the rows above j are discarded), so
    // every column has the same length.
    for j in 0..n {
        let (done, rest) = a.split_at_mut(j * n);
        column.copy_from_slice(&rest[..n]);
        for lk in done.chunks_exact(n) {
            let ljk = lk[j];
            for (c, &l) in column.iter_mut().zip(lk) {
                *c -= l * ljk;
            }
        }
        let pivot = column[j];
        if !(pivot > 0.0 && pivot.is_finite()) {
            return Err((j, pivot));
        }
        let ljj = pivot.sqrt();
        inv[j] = 1.0 / ljj;
        let target = &mut rest[..n];
        target[..j].fill(0.0);
        target[j] = ljj;
        for (t, &c) in target[j + 1..].iter_mut().zip(&column[j + 1..]) {
            *t = c * inv[j];
        }
    }
    Ok(())
}

/// A ← A − Z Zᵀ for n × n column-major A and Z (Z = Yᵀ, so this is A − YᵀY); `column` is n
/// scratch. Column c of A gains −Z[c, r] · column r of Z for every r.
#[inline(always)]
fn subtract_outer(n: usize, a: &mut [f64], z: &[f64], column: &mut [f64]) {
    let z = &z[..n * n];
    for (c, target) in a[..n * n].chunks_exact_mut(n).enumerate() {
        column.copy_from_slice(target);
        for zr in z.chunks_exact(n) {
            let s = zr[c];
            for (t, &v) in column.iter_mut().zip(zr) {
                *t -= s * v;
            }
        }
        target.copy_from_slice(column);
    }
}

/// v ← L⁻¹ v for lower-triangular L (column-major, v.len() square), `inv` = 1 / diag(L),
/// column-oriented.
#[inline(always)]
fn forward_substitute(l: &[f64], inv: &[f64], v: &mut [f64]) {
    let n = v.len();
    let data = &l[..n * n];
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

/// z ← (L⁻¹ B)ᵀ for n × n lower-triangular L (`inv` = 1 / diag(L)) and B, column-major;
/// `column` is n scratch. Row k of L⁻¹ B is (row k of B − Σ_{j<k} L[k, j] · row j of L⁻¹ B) /
/// L[k, k], so column k of z is row k of B less multiples of the columns of z before it.
#[inline(always)]
fn coupling_transposed(
    n: usize,
    l: &[f64],
    inv: &[f64],
    b: &[f64],
    z: &mut [f64],
    column: &mut [f64],
) {
    let l = &l[..n * n];
    let b = &b[..n * n];
    let z = &mut z[..n * n];
    for k in 0..n {
        let (done, rest) = z.split_at_mut(k * n);
        for (c, t) in column.iter_mut().enumerate() {
            *t = b[c * n + k];
        }
        for (j, zj) in done.chunks_exact(n).enumerate() {
            let lkj = l[j * n + k];
            for (t, &v) in column.iter_mut().zip(zj) {
                *t -= lkj * v;
            }
        }
        for (t, &c) in rest[..n].iter_mut().zip(column.iter()) {
            *t = c * inv[k];
        }
    }
}

/// v ← L⁻ᵀ v for lower-triangular L, `inv` = 1 / diag(L): row k of Lᵀ is column k of L.
#[inline(always)]
fn backward_substitute_transposed(l: &[f64], inv: &[f64], v: &mut [f64]) {
    let n = v.len();
    let data = &l[..n * n];
    for k in (0..n).rev() {
        let column = &data[k * n..(k + 1) * n];
        v[k] = (v[k] - dot(&column[k + 1..], &v[k + 1..])) * inv[k];
    }
}

/// aᵀb with four partial sums: a single running sum makes every add wait for the last, which
/// for blocks this small is most of the time spent.
#[inline(always)]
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
        // Sizes with a copy of their own (4, 6, 12, 14), others, and one past the local column.
        for (blocks, size, damping) in [
            (1, 3, 0.0),
            (2, 2, 0.5),
            (7, 4, 0.0),
            (12, 6, 1e3),
            (5, 12, 0.0),
            (11, 14, 0.1),
            (3, 18, 0.0),
        ] {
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
