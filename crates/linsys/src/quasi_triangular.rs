//! Upper quasi-triangular matrices — the real Schur form `T` of a matrix
//! and every polynomial in it: their diagonal blocks, and their products at
//! about a sixth of the dense cost.
//!
//! An upper quasi-triangular matrix is zero below its subdiagonal, and its
//! subdiagonal is nonzero only inside the 2×2 diagonal blocks of complex
//! eigenvalue pairs ([`diagonal_blocks`]). Two such matrices with the same
//! blocks multiply into one with the same blocks again, and entry `(i, j)`
//! of the product needs only the `k` from the block of row `i` to the block
//! of column `j` (`n³/6` multiply-adds instead of `n³`). Sums, scalar
//! multiples and the identity keep the blocks too, so the Taylor series, the
//! doublings and the φ₁ of [`super::phi1`] stay in them throughout
//! ([`super::delta_form`]).

use nalgebra::DMatrix;

use faer::linalg::matmul::triangular::{BlockStructure, matmul};
use faer::{Accum, MatMut, MatRef, Par};

/// The diagonal blocks `(start, size)` of the quasi-triangular `t`, top
/// to bottom: a 2×2 block wherever the subdiagonal entry `(i + 1, i)` is
/// nonzero, 1×1 elsewhere (entries below the subdiagonal are not read).
pub(crate) fn diagonal_blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && t[(i + 1, i)] != 0.0 {
            2
        } else {
            1
        };
        out.push((i, size));
        i += size;
    }
    out
}

/// The nonzero pattern of an upper quasi-triangular matrix, for its
/// products: column `k` may be nonzero down to row `last_row[k]` (the last
/// row of `k`'s diagonal block).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BlockPattern {
    last_row: Vec<usize>,
}

impl BlockPattern {
    /// The pattern of `t`, or `None` unless `t` is square and upper
    /// quasi-triangular — exact zeros below each column's diagonal block,
    /// so also no two consecutive nonzero subdiagonal entries: what
    /// [`super::schur::real_schur`] returns.
    pub(crate) fn of(t: &DMatrix<f64>) -> Option<Self> {
        let n = t.nrows();
        if t.ncols() != n {
            return None;
        }
        let mut last_row = vec![0; n];
        for (start, size) in diagonal_blocks(t) {
            last_row[start..start + size].fill(start + size - 1);
        }
        for (k, &last) in last_row.iter().enumerate() {
            if (last + 1..n).any(|i| t[(i, k)] != 0.0) {
                return None;
            }
        }
        Some(Self { last_row })
    }

    /// The first rows `j` of the 2×2 blocks (subdiagonal entry `(j + 1, j)`).
    fn block_starts(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.last_row.len()).filter(|&j| self.last_row[j] == j + 1)
    }

    /// `a b` for `a` and `b` upper quasi-triangular with these blocks and
    /// exact zeros outside them; the result has them too. Each entry is
    /// `Σₖ a_ik b_kj` summed in increasing `k` (the structural zeros of the
    /// tile it is computed in add `±0`), without fused multiply-adds, so it
    /// has the same bits whatever the instruction set.
    pub(crate) fn product(&self, a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        let n = a.nrows();
        let mut c = DMatrix::<f64>::zeros(n, n);
        quasi_product(
            a.as_slice(),
            b.as_slice(),
            c.as_mut_slice(),
            n,
            &self.last_row,
        );
        c
    }

    /// `a b` for `a` upper quasi-triangular with these blocks and any
    /// `b` with as many rows: `U b` by faer's triangular product (`U` the
    /// upper triangle of `a`: half the dense flops), plus each block's
    /// subdiagonal entry times row `j` of `b` into row `j + 1`.
    pub(crate) fn left_product(&self, a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        let (n, m) = b.shape();
        let mut c = DMatrix::<f64>::zeros(n, m);
        matmul(
            MatMut::from_column_major_slice_mut(c.as_mut_slice(), n, m),
            BlockStructure::Rectangular,
            Accum::Replace,
            MatRef::from_column_major_slice(a.as_slice(), n, n),
            BlockStructure::TriangularUpper,
            MatRef::from_column_major_slice(b.as_slice(), n, m),
            BlockStructure::Rectangular,
            1.0,
            Par::Seq,
        );
        for j in self.block_starts() {
            let s = a[(j + 1, j)];
            for k in 0..m {
                c[(j + 1, k)] += s * b[(j, k)];
            }
        }
        c
    }
}

/// Rows of a register tile of [`quasi_product`] (two AVX2 vectors).
const TILE_ROWS: usize = 8;
/// Columns of a register tile of [`quasi_product`].
const TILE_COLS: usize = 4;

/// `c = a b` on column-major `n×n` slices of upper quasi-triangular
/// matrices whose column `k` is zero below row `last_row[k]` (`k`, or
/// `k + 1` where a 2×2 block starts); `c` is zero on entry. Compiled for
/// AVX2 where the CPU has it (the same operations, four lanes at a time),
/// for the baseline otherwise.
fn quasi_product(a: &[f64], b: &[f64], c: &mut [f64], n: usize, last_row: &[usize]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, the only feature the function enables.
        unsafe { quasi_product_avx2(a, b, c, n, last_row) };
        return;
    }
    quasi_product_tiles(a, b, c, n, last_row);
}

/// [`quasi_product_tiles`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn quasi_product_avx2(a: &[f64], b: &[f64], c: &mut [f64], n: usize, last_row: &[usize]) {
    quasi_product_tiles(a, b, c, n, last_row);
}

/// The product by [`TILE_ROWS`]×[`TILE_COLS`] tiles of `c` held in
/// registers, row tiles outermost (the tile rows of `a` stay in L1 while
/// the columns of `b` stream past). A tile's rows `i₀…` need `k` from the
/// first column of `a` nonzero in row `i₀` (`i₀ − 1` inside a block,
/// else `i₀`) and its columns up to `j` need `k ≤ last_row[j]`; tiles
/// left of the diagonal are zero and skipped. Edge tiles take the same sum
/// entry by entry.
#[inline(always)]
fn quasi_product_tiles(a: &[f64], b: &[f64], c: &mut [f64], n: usize, last_row: &[usize]) {
    for i0 in (0..n).step_by(TILE_ROWS) {
        let rows = TILE_ROWS.min(n - i0);
        let k_first = if i0 > 0 && last_row[i0 - 1] == i0 {
            i0 - 1
        } else {
            i0
        };
        for j0 in (k_first / TILE_COLS * TILE_COLS..n).step_by(TILE_COLS) {
            let cols = TILE_COLS.min(n - j0);
            let k_end = last_row[j0 + cols - 1] + 1;
            if rows == TILE_ROWS && cols == TILE_COLS {
                let mut acc = [[0.0f64; TILE_ROWS]; TILE_COLS];
                for k in k_first..k_end {
                    let a_k: &[f64; TILE_ROWS] = a[k * n + i0..k * n + i0 + TILE_ROWS]
                        .try_into()
                        .expect("a tile row range");
                    for (jj, acc_j) in acc.iter_mut().enumerate() {
                        let b_kj = b[(j0 + jj) * n + k];
                        for (acc_ij, a_ik) in acc_j.iter_mut().zip(a_k) {
                            *acc_ij += a_ik * b_kj;
                        }
                    }
                }
                for (jj, acc_j) in acc.iter().enumerate() {
                    let at = (j0 + jj) * n + i0;
                    c[at..at + TILE_ROWS].copy_from_slice(acc_j);
                }
            } else {
                for j in j0..j0 + cols {
                    for i in i0..i0 + rows {
                        let mut acc = 0.0;
                        for k in k_first..k_end {
                            acc += a[k * n + i] * b[j * n + k];
                        }
                        c[j * n + i] = acc;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schur::real_schur;
    use crate::test_matrices::xorshift_matrix;

    fn random(seed: u64, n: usize) -> DMatrix<f64> {
        xorshift_matrix(n, n, seed)
    }

    /// The Schur forms of random matrices (with complex pairs) and the
    /// polynomials in them: both products agree with the dense product
    /// to rounding and keep the blocks.
    #[test]
    fn products_agree_with_the_dense_product() {
        for (seed, n) in [(1, 1), (2, 2), (3, 5), (4, 17), (5, 40), (6, 97)] {
            let (_, t) = real_schur(random(seed, n), f64::EPSILON, 100 * n.max(10)).unwrap();
            let pattern = BlockPattern::of(&t).expect("a real Schur form");
            if n >= 17 {
                assert!(
                    pattern.block_starts().next().is_some(),
                    "n = {n}: complex pairs expected"
                );
            }
            let t2 = pattern.product(&t, &t);
            let t3 = pattern.product(&t2, &t);
            let dense = &t * &t * &t;
            let scale = t.norm().powi(3);
            assert!((&t3 - &dense).amax() <= 1e-14 * scale, "n = {n}");
            assert_eq!(BlockPattern::of(&t3), Some(pattern.clone()), "n = {n}");
            let b = xorshift_matrix(n, n.min(7), seed + 100);
            let c = pattern.left_product(&t3, &b);
            assert!(
                (&c - &t3 * &b).amax() <= 1e-14 * scale * b.norm(),
                "n = {n}"
            );
        }
    }

    /// Every entry is the ordered sum over the structural nonzeros, to the
    /// bit, in full and edge tiles alike (so the instruction set cannot
    /// change it).
    #[test]
    fn entries_are_the_ordered_sum() {
        for (seed, n) in [(11, 3), (12, 12), (13, 37), (14, 64)] {
            let (_, t) = real_schur(random(seed, n), f64::EPSILON, 100 * n.max(10)).unwrap();
            let pattern = BlockPattern::of(&t).unwrap();
            let b = pattern.product(&t, &t);
            let c = pattern.product(&t, &b);
            // The structure read off `t` itself, not from the pattern.
            let last = |k: usize| {
                if k + 1 < n && t[(k + 1, k)] != 0.0 {
                    k + 1
                } else {
                    k
                }
            };
            for j in 0..n {
                for i in 0..n {
                    let first = if i > 0 && last(i - 1) == i { i - 1 } else { i };
                    let mut want = 0.0;
                    for k in first..=last(j).max(first) {
                        if k <= last(j) {
                            want += t[(i, k)] * b[(k, j)];
                        }
                    }
                    assert!(c[(i, j)] == want, "n = {n}, ({i}, {j})");
                }
            }
        }
    }

    #[test]
    fn only_quasi_triangular_matrices_have_a_pattern() {
        let mut t = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.0, 0.0, 9.0]);
        assert_eq!(diagonal_blocks(&t), vec![(0, 2), (2, 1)]);
        assert_eq!(
            BlockPattern::of(&t).map(|p| p.last_row),
            Some(vec![1, 1, 2])
        );
        t[(2, 1)] = 1.0; // two consecutive subdiagonal entries
        assert!(BlockPattern::of(&t).is_none());
        t[(2, 1)] = 0.0;
        t[(2, 0)] = 1e-300; // below the subdiagonal
        assert!(BlockPattern::of(&t).is_none());
        assert!(BlockPattern::of(&DMatrix::zeros(2, 3)).is_none());
        assert_eq!(
            BlockPattern::of(&DMatrix::zeros(0, 0)).map(|p| p.last_row),
            Some(vec![])
        );
    }
}
