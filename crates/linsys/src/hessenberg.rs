//! nalgebra's Householder reduction to upper Hessenberg form, `m = Q H Qᵀ`
//! (`Hessenberg::new_with_workspace`, then `unpack` or `unpack_h`), with
//! the floating-point operations nalgebra performs, in its order, on
//! contiguous column-major slices: the same bits. Written out so that it
//! compiles inside [`super::schur`]'s AVX2 build with the Francis iteration
//! (nalgebra's own generic code is compiled for the baseline wherever it
//! is called from); Rust fuses no multiply-adds, so the bits are the same
//! on any CPU.
//!
//! Column `k` of the reduction (nalgebra's `clear_column_unchecked`): the
//! unit axis `v` of the reflection that clears rows `k+2..` of column `k`
//! and its signed norm by nalgebra's own `reflection_axis_mut` (`O(n)`),
//! `s` = the norm's sign; then, on columns `k+1..` of all rows
//! (`reflect_rows_with_sign`), `w = Σⱼ colⱼ vⱼ` (nalgebra's `gemv`, column
//! by column) and `colⱼ ← (−2s vⱼ) w + s colⱼ` (its `gerc`); then, on rows
//! `k+1..` of those columns (`reflect_with_sign`), `f = −2s (v · col)` (its
//! `dotc`: eight interleaved partial sums) and `col ← f v + s col`. `Q`
//! applies the same reflections to the identity, last first
//! (`assemble_q`).

use nalgebra::DMatrix;
use nalgebra::linalg::householder::reflection_axis_mut;

/// `(Q, H)` of `m` (`Q` only with `want_q`): nalgebra's
/// `Hessenberg::new_with_workspace(m, ·)` unpacked, to the bit. `m` is
/// square and not empty.
#[inline(always)]
pub(crate) fn hessenberg(
    mut m: DMatrix<f64>,
    want_q: bool,
) -> (Option<DMatrix<f64>>, DMatrix<f64>) {
    let n = m.nrows();
    let mut subdiag = vec![0.0; n - 1];
    let mut work = vec![0.0; n];
    for (k, s) in subdiag.iter_mut().enumerate() {
        *s = clear_column(&mut m, k, &mut work);
    }
    let q = want_q.then(|| assemble_q(&m, &subdiag));
    // nalgebra's `unpack_h`: zeros from the second subdiagonal down, the
    // subdiagonal's moduli on it.
    for j in 0..n {
        for i in j + 2..n {
            m[(i, j)] = 0.0;
        }
    }
    for (k, s) in subdiag.iter().enumerate() {
        m[(k + 1, k)] = s.abs();
    }
    (q, m)
}

/// nalgebra's `clear_column_unchecked(m, k, 1, Some(work))`: reflects
/// column `k` onto rows `..=k+1` from both sides; returns the signed norm.
#[inline(always)]
fn clear_column(m: &mut DMatrix<f64>, k: usize, work: &mut [f64]) -> f64 {
    let n = m.nrows();
    let (norm, not_zero) = reflection_axis_mut(&mut m.column_mut(k).rows_range_mut(k + 1..));
    if !not_zero {
        return norm;
    }
    let sign = norm.signum();
    let m_two = sign * -2.0;
    let (left, right) = m.as_mut_slice().split_at_mut((k + 1) * n);
    let axis = &left[k * n + k + 1..];
    // `reflect_rows_with_sign`: work = right · axis, then the rank-one
    // update. Each entry of w is its sum in column order; four columns per
    // pass keep it in a register meanwhile.
    gemv(work, right, axis);
    // Then `reflect_with_sign` on rows k+1.. of the same columns. Column j
    // of it reads column j of the update alone, so each column gets both
    // while it is in the L1 cache: the same operations on each entry, in
    // the same order.
    for (col, &v) in right.chunks_exact_mut(n).zip(axis) {
        axpy(col, m_two * v, work, sign);
        let part = &mut col[k + 1..];
        let factor = (dot(axis, part) - 0.0) * m_two;
        axpy(part, factor, axis, sign);
    }
    norm
}

/// nalgebra's `assemble_q`: the reflections stored below the subdiagonal
/// of `m`, applied to the identity, last first.
#[inline(always)]
fn assemble_q(m: &DMatrix<f64>, subdiag: &[f64]) -> DMatrix<f64> {
    let n = m.nrows();
    let mut q = DMatrix::<f64>::identity(n, n);
    for (i, s) in subdiag.iter().enumerate().rev() {
        let axis = &m.as_slice()[i * n + i + 1..(i + 1) * n];
        let sign = s.signum();
        let m_two = sign * -2.0;
        for col in q.as_mut_slice()[i * n..].chunks_exact_mut(n) {
            let part = &mut col[i + 1..];
            let factor = (dot(axis, part) - 0.0) * m_two;
            axpy(part, factor, axis, sign);
        }
    }
    q
}

/// nalgebra's `gemv` (`mul_to`) of the column-major `a` (`w.len()` rows)
/// and `v`: `wᵢ = a_{i0} v₀`, then `wᵢ += a_{ij} vⱼ` column after column.
#[inline(always)]
fn gemv(w: &mut [f64], a: &[f64], v: &[f64]) {
    let n = w.len();
    for (i, wi) in w.iter_mut().enumerate() {
        *wi = a[i] * v[0];
    }
    let mut j = 1;
    while j + 4 <= v.len() {
        let cols = &a[j * n..(j + 4) * n];
        let (c0, rest) = cols.split_at(n);
        let (c1, rest) = rest.split_at(n);
        let (c2, c3) = rest.split_at(n);
        let (v0, v1, v2, v3) = (v[j], v[j + 1], v[j + 2], v[j + 3]);
        for i in 0..n {
            let mut x = w[i];
            x += c0[i] * v0;
            x += c1[i] * v1;
            x += c2[i] * v2;
            x += c3[i] * v3;
            w[i] = x;
        }
        j += 4;
    }
    for (col, &vj) in a[j * n..].chunks_exact(n).zip(&v[j..]) {
        for (wi, &c) in w.iter_mut().zip(col) {
            *wi += c * vj;
        }
    }
}

/// nalgebra's `dotc` of two real slices of equal length: eight partial
/// sums over blocks of eight, combined as `((((0 + (s₀ + s₄)) + (s₁ + s₅))
/// + (s₂ + s₆)) + (s₃ + s₇))`, then the remainder in order.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let blocks = a.len() / 8;
    for (x, y) in a.chunks_exact(8).zip(b.chunks_exact(8)) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for (x, y) in a[blocks * 8..].iter().zip(&b[blocks * 8..]) {
        res += x * y;
    }
    res
}

/// nalgebra's `axpy(a, x, b)` with `b ≠ 0`: `yᵢ ← (a xᵢ)·1 + b yᵢ`.
#[inline(always)]
fn axpy(y: &mut [f64], a: f64, x: &[f64], b: f64) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        *yi = a * xi + b * *yi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_matrices::{same_bits, xorshift_matrix};
    use nalgebra::{DVector, Hessenberg};

    /// `Q` and `H` are nalgebra's to the bit, on dense random matrices of
    /// every size up to 70 (blocks of eight and remainders in the dot
    /// products), symmetric ones, and ones with zero columns (no
    /// reflection needed).
    #[test]
    fn same_bits_as_nalgebra() {
        for n in 1..=70usize {
            for kind in 0..3 {
                let mut a = xorshift_matrix(n, n, n as u64 * 3 + kind);
                match kind {
                    1 => a = &a + a.transpose(),
                    2 => a.column_mut(n / 2).fill(0.0),
                    _ => {}
                }
                let mut work = DVector::zeros(n);
                let (q0, h0) = Hessenberg::new_with_workspace(a.clone(), &mut work).unpack();
                let (q1, h1) = hessenberg(a.clone(), true);
                let (none, h2) = hessenberg(a, false);
                assert!(none.is_none());
                assert!(
                    same_bits(&h0, &h1) && same_bits(&h0, &h2),
                    "H, n = {n}, kind {kind}"
                );
                assert!(same_bits(&q0, &q1.unwrap()), "Q, n = {n}, kind {kind}");
            }
        }
    }
}
