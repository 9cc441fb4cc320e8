//! Real Schur form `A = U T Uᵀ` by nalgebra's algorithm, with its
//! reflections applied in tight loops, and `U` only when asked for.
//!
//! nalgebra's [`nalgebra::Schur`] reduces `A` (scaled by its largest
//! entry) to Hessenberg form and runs implicit double-shift Francis steps
//! (Golub & Van Loan, *Matrix Computations*, 4th ed., alg. 7.5.1), each a
//! chase of 3-element Householder reflections down the subdiagonal. It
//! applies every reflection through generic views (`Reflection::reflect`,
//! `reflect_rows`: a matrix–vector product and a rank-one update per
//! 3-column strip), which costs more than the 15 flops per row or column it
//! does, and it accumulates `U` even where only eigenvalues are wanted
//! (`Schur::try_new` is the only entry point with an iteration budget).
//!
//! [`real_schur`] is the same algorithm, step for step: the Householder
//! axes and the Givens rotations of 2×2 blocks are nalgebra's own
//! functions, the Hessenberg reduction is nalgebra's rewritten to the bit
//! ([`super::hessenberg`]); the reflections are applied here with the
//! floating-point operations nalgebra performs, in its order (for a column
//! `x` and axis `v`: `f = −2 ((v₀x₀ + v₁x₁) + v₂x₂)`, `xᵢ ← f vᵢ + xᵢ`; for a
//! row: `w = (x₀v₀ + x₁v₁) + x₂v₂`, `xⱼ ← (−2vⱼ) w + xⱼ`), on contiguous
//! column-major slices. So `T` and `U` have nalgebra's bits (tested on
//! random matrices of every size up to 100, and on matrices with real and
//! complex eigenvalue pairs), and without `U` the iteration does about half
//! the work. It runs compiled for AVX2 where the CPU has it (selected at
//! run time; no fused multiply-adds, so the same bits — the test compares
//! with nalgebra's baseline build on the machine it runs on).

use nalgebra::linalg::givens::GivensRotation;
use nalgebra::linalg::householder::reflection_axis_mut;
use std::ops::Range;

use nalgebra::{Complex, Const, DMatrix, Dyn, Schur, Vector2, Vector3};

use super::hessenberg::hessenberg;

/// The real Schur form `(U, T)` of the square `m`, `m = U T Uᵀ`; `None` when
/// the Francis iteration has not converged after `max_iterations` steps
/// (`max_iterations ≥ 1`). `eps` is the relative deflation tolerance, as for
/// [`Schur::try_new`], whose result this is to the bit.
pub(crate) fn real_schur(
    m: DMatrix<f64>,
    eps: f64,
    max_iterations: usize,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let (u, t) = decompose(m, eps, max_iterations, true)?;
    Some((u?, t))
}

/// The eigenvalues of [`real_schur`]'s `T`, the same bits (in the order
/// of its diagonal, as nalgebra's `Schur::complex_eigenvalues`), without
/// accumulating `U` and with each step applied to the active block alone:
/// the block's entries never depend on those outside it, so it evolves as
/// in the full iteration, but rows above it and columns right of it are
/// left as they are (LAPACK `dhseqr` without `T`).
pub(crate) fn schur_eigenvalues(
    m: DMatrix<f64>,
    eps: f64,
    max_iterations: usize,
) -> Option<Vec<Complex<f64>>> {
    decompose(m, eps, max_iterations, false).map(|(_, t)| quasi_triangular_eigenvalues(&t))
}

/// The Francis iteration of [`real_schur`]; with `want_u`, `(U, T)`, and
/// without, `(None, T)` where only the diagonal blocks of `T` are its
/// Schur form's ([`schur_eigenvalues`]); compiled for AVX2 where the CPU
/// has it (selected at run time, the same bits).
fn decompose(
    m: DMatrix<f64>,
    eps: f64,
    max_iterations: usize,
    want_u: bool,
) -> Option<(Option<DMatrix<f64>>, DMatrix<f64>)> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, the only feature the function enables.
        return unsafe { decompose_avx2(m, eps, max_iterations, want_u) };
    }
    decompose_body(m, eps, max_iterations, want_u)
}

/// [`decompose_body`] compiled for AVX2: the same operations (Rust does not
/// fuse multiply-adds), so the same bits, in wider lanes where the loops
/// vectorize.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn decompose_avx2(
    m: DMatrix<f64>,
    eps: f64,
    max_iterations: usize,
    want_u: bool,
) -> Option<(Option<DMatrix<f64>>, DMatrix<f64>)> {
    decompose_body(m, eps, max_iterations, want_u)
}

/// The Francis iteration, inlined into each instruction-set variant of
/// [`decompose`].
#[inline(always)]
fn decompose_body(
    mut m: DMatrix<f64>,
    eps: f64,
    max_iterations: usize,
    want_u: bool,
) -> Option<(Option<DMatrix<f64>>, DMatrix<f64>)> {
    let dim = m.nrows();
    if dim <= 2 {
        // nalgebra's closed forms for the trivial sizes.
        let (u, t) = Schur::try_new(m, eps, max_iterations)?.unpack();
        return Some((want_u.then_some(u), t));
    }
    let amax = m.camax();
    if amax != 0.0 {
        m.unscale_mut(amax);
    }
    let (mut u, mut t) = hessenberg(m, want_u);
    let mut work = vec![0.0; dim];
    let mut iterations = 0;
    let (mut start, mut end) = delimit_subproblem(&mut t, eps, dim - 1);
    while end != start {
        if end - start + 1 > 2 {
            francis_step(&mut t, u.as_mut(), &mut work, start, end, want_u);
        } else {
            split_real_pair(&mut t, u.as_mut(), start, end, want_u);
            if end > 2 {
                end -= 2;
            } else {
                break;
            }
        }
        (start, end) = delimit_subproblem(&mut t, eps, end);
        iterations += 1;
        if iterations == max_iterations {
            return None;
        }
    }
    t.scale_mut(amax);
    Some((u, t))
}

/// The eigenvalues of a quasi-triangular `T` from [`real_schur`], in the
/// order of its diagonal (nalgebra's `Schur::complex_eigenvalues`).
pub(crate) fn quasi_triangular_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let dim = t.nrows();
    let mut out = Vec::with_capacity(dim);
    let mut m = 0;
    while m + 1 < dim {
        let n = m + 1;
        if t[(n, m)] == 0.0 {
            out.push(Complex::new(t[(m, m)], 0.0));
            m += 1;
        } else {
            let (hmm, hnm, hmn, hnn) = (t[(m, m)], t[(n, m)], t[(m, n)], t[(n, n)]);
            let val = (hmm - hnn) * 0.5;
            let discr = hnm * hmn + val * val;
            // Blocks with real eigenvalues were split, so discr < 0.
            let sqrt_discr = Complex::new(0.0, (-discr).sqrt());
            let half_tra = (hnn + hmm) * 0.5;
            out.push(Complex::new(half_tra, 0.0) + sqrt_discr);
            out.push(Complex::new(half_tra, 0.0) - sqrt_discr);
            m += 2;
        }
    }
    if m + 1 == dim {
        out.push(Complex::new(t[(m, m)], 0.0));
    }
    out
}

/// One implicit double-shift step on the active block `start..=end`
/// (`end − start ≥ 2`): the bulge is introduced from the shifts of the
/// trailing 2×2 block and chased down by 3-element reflections, the last
/// one a 2-element reflection. With `whole`, the reflections go across the
/// whole of `T`'s rows and columns (a Schur form), without it across the
/// active block alone (its eigenvalues).
#[inline(always)]
fn francis_step(
    t: &mut DMatrix<f64>,
    mut u: Option<&mut DMatrix<f64>>,
    work: &mut [f64],
    start: usize,
    end: usize,
    whole: bool,
) {
    let dim = t.nrows();
    let (first_row, last_col) = if whole { (0, dim) } else { (start, end + 1) };
    let (m, n) = (end - 1, end);
    let (h11, h12, h21, h22) = (
        t[(start, start)],
        t[(start, start + 1)],
        t[(start + 1, start)],
        t[(start + 1, start + 1)],
    );
    let h32 = t[(start + 2, start + 1)];
    let (hnn, hmm, hnm, hmn) = (t[(n, n)], t[(m, m)], t[(n, m)], t[(m, n)]);
    let tra = hnn + hmm;
    let det = hnn * hmm - hnm * hmn;
    let mut axis = Vector3::new(
        h11 * h11 + h12 * h21 - tra * h11 + det,
        h21 * (h11 + h22 - tra),
        h21 * h32,
    );
    for k in start..n - 1 {
        let (norm, not_zero) = reflection_axis_mut(&mut axis);
        if not_zero {
            if k > start {
                t[(k, k - 1)] = norm;
                t[(k + 1, k - 1)] = 0.0;
                t[(k + 2, k - 1)] = 0.0;
            }
            let v = [axis.x, axis.y, axis.z];
            reflect_columns3(t.as_mut_slice(), dim, k, k..last_col, &v);
            reflect_rows3(
                t.as_mut_slice(),
                dim,
                first_row..(k + 4).min(end + 1),
                k,
                &v,
                work,
            );
            if let Some(u) = u.as_deref_mut() {
                reflect_rows3(u.as_mut_slice(), dim, 0..dim, k, &v, work);
            }
        }
        axis.x = t[(k + 1, k)];
        axis.y = t[(k + 2, k)];
        if k < n - 2 {
            axis.z = t[(k + 3, k)];
        }
    }
    let mut axis = Vector2::new(axis.x, axis.y);
    let (norm, not_zero) = reflection_axis_mut(&mut axis);
    if not_zero {
        t[(m, m - 1)] = norm;
        t[(n, m - 1)] = 0.0;
        let v = [axis.x, axis.y];
        reflect_columns2(t.as_mut_slice(), dim, m, m..last_col, &v);
        reflect_rows2(t.as_mut_slice(), dim, first_row..end + 1, m, &v, work);
        if let Some(u) = u {
            reflect_rows2(u.as_mut_slice(), dim, 0..dim, m, &v, work);
        }
    }
}

/// Splits the 2×2 block at `start` (`end = start + 1`) into two 1×1 blocks
/// by a Givens rotation if its eigenvalues are real; across the whole of
/// `T` with `whole`, the block alone without (as [`francis_step`]).
fn split_real_pair(
    t: &mut DMatrix<f64>,
    u: Option<&mut DMatrix<f64>>,
    start: usize,
    end: usize,
    whole: bool,
) {
    let dim = t.nrows();
    let Some(rot) = real_pair_rotation(t, start) else {
        return;
    };
    let (first_row, last_col) = if whole { (0, dim) } else { (start, end + 1) };
    rot.inverse()
        .rotate(&mut t.generic_view_mut((start, start), (Const::<2>, Dyn(last_col - start))));
    rot.rotate_rows(
        &mut t.generic_view_mut((first_row, start), (Dyn(end + 1 - first_row), Const::<2>)),
    );
    t[(end, start)] = 0.0;
    if let Some(u) = u {
        rot.rotate_rows(&mut u.generic_view_mut((0, start), (Dyn(dim), Const::<2>)));
    }
}

/// The rotation that upper-triangulates the 2×2 block at `(s, s)` when its
/// eigenvalues are real; `None` if they are complex or the block is already
/// triangular (nalgebra's `compute_2x2_basis`).
fn real_pair_rotation(t: &DMatrix<f64>, s: usize) -> Option<GivensRotation<f64>> {
    let (h00, h10, h01, h11) = (t[(s, s)], t[(s + 1, s)], t[(s, s + 1)], t[(s + 1, s + 1)]);
    if h10 == 0.0 {
        return None;
    }
    let val = (h00 - h11) * 0.5;
    let discr = h10 * h01 + val * val;
    // nalgebra's `try_sqrt`: a square root only of `discr ≥ 0` (not of NaN).
    let sqrt_discr = (discr >= 0.0).then(|| discr.sqrt())?;
    let half_tra = (h00 + h11) * 0.5;
    let x1 = (half_tra + sqrt_discr) - h11;
    let x2 = (half_tra - sqrt_discr) - h11;
    let x = if x1.abs() > x2.abs() { x1 } else { x2 };
    Some(GivensRotation::new(x, h10).0)
}

/// `H x` for each column `x` of rows `row..row+3`, columns `cols`, of the
/// column-major `dim×dim` matrix `a`, with `H = I − 2vvᵀ`.
#[inline(always)]
fn reflect_columns3(a: &mut [f64], dim: usize, row: usize, cols: Range<usize>, v: &[f64; 3]) {
    for x in a[cols.start * dim..cols.end * dim].chunks_exact_mut(dim) {
        let x = &mut x[row..row + 3];
        let f = (v[0] * x[0] + v[1] * x[1] + v[2] * x[2]) * -2.0;
        x[0] += f * v[0];
        x[1] += f * v[1];
        x[2] += f * v[2];
    }
}

/// [`reflect_columns3`] with a 2-element axis.
#[inline(always)]
fn reflect_columns2(a: &mut [f64], dim: usize, row: usize, cols: Range<usize>, v: &[f64; 2]) {
    for x in a[cols.start * dim..cols.end * dim].chunks_exact_mut(dim) {
        let x = &mut x[row..row + 2];
        let f = (v[0] * x[0] + v[1] * x[1]) * -2.0;
        x[0] += f * v[0];
        x[1] += f * v[1];
    }
}

/// `x H` for each row `x` of rows `rows`, columns `col..col+3`, of the
/// column-major `dim×dim` matrix `a`: `w = X v` into `work`, then
/// `X ← X − 2 w vᵀ` column by column.
#[inline(always)]
fn reflect_rows3(
    a: &mut [f64],
    dim: usize,
    rows: Range<usize>,
    col: usize,
    v: &[f64; 3],
    work: &mut [f64],
) {
    let (c0, rest) = a[col * dim..(col + 3) * dim].split_at_mut(dim);
    let (c1, c2) = rest.split_at_mut(dim);
    let len = rows.len();
    let (c0, c1, c2, w) = (
        &mut c0[rows.clone()],
        &mut c1[rows.clone()],
        &mut c2[rows],
        &mut work[..len],
    );
    for i in 0..len {
        w[i] = c0[i] * v[0] + c1[i] * v[1] + c2[i] * v[2];
    }
    for (c, vj) in [(c0, v[0]), (c1, v[1]), (c2, v[2])] {
        let s = -2.0 * vj;
        for i in 0..len {
            c[i] += s * w[i];
        }
    }
}

/// [`reflect_rows3`] with a 2-element axis.
#[inline(always)]
fn reflect_rows2(
    a: &mut [f64],
    dim: usize,
    rows: Range<usize>,
    col: usize,
    v: &[f64; 2],
    work: &mut [f64],
) {
    let (c0, c1) = a[col * dim..(col + 2) * dim].split_at_mut(dim);
    let len = rows.len();
    let (c0, c1, w) = (&mut c0[rows.clone()], &mut c1[rows], &mut work[..len]);
    for i in 0..len {
        w[i] = c0[i] * v[0] + c1[i] * v[1];
    }
    for (c, vj) in [(c0, v[0]), (c1, v[1])] {
        let s = -2.0 * vj;
        for i in 0..len {
            c[i] += s * w[i];
        }
    }
}

/// nalgebra's deflation test: zeroes negligible subdiagonal entries from
/// `end` up and returns the active block `(start, end)` (`(0, 0)` when
/// everything has deflated).
fn delimit_subproblem(t: &mut DMatrix<f64>, eps: f64, end: usize) -> (usize, usize) {
    let tiny = eps * eps;
    let mut n = end;
    while n > 0 {
        let m = n - 1;
        let off = t[(n, m)].abs();
        if off <= tiny || off <= eps * (t[(n, n)].abs() + t[(m, m)].abs()) {
            t[(n, m)] = 0.0;
        } else {
            break;
        }
        n -= 1;
    }
    if n == 0 {
        return (0, 0);
    }
    let mut start = n - 1;
    while start > 0 {
        let m = start - 1;
        let off = t[(start, m)];
        if off == 0.0
            || off.abs() <= tiny
            || off.abs() <= eps * (t[(start, start)].abs() + t[(m, m)].abs())
        {
            t[(start, m)] = 0.0;
            break;
        }
        start -= 1;
    }
    (start, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_matrices::same_bits;

    fn random(seed: u64, n: usize) -> DMatrix<f64> {
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        DMatrix::from_fn(n, n, |_, _| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
    }

    /// `T`, `U` and the eigenvalues are nalgebra's to the bit, with and
    /// without `U`, on dense random matrices (complex pairs), symmetric
    /// ones (real eigenvalues, 2×2 blocks split by rotations), and
    /// triangular-plus-noise ones (early deflation).
    #[test]
    fn same_bits_as_nalgebra() {
        for n in 0..=100usize {
            for kind in 0..3 {
                let mut a = random(n as u64 * 7 + kind, n);
                match kind {
                    1 => a = &a + a.transpose(),
                    2 => a = a.upper_triangle() + a.lower_triangle() * 1e-9,
                    _ => {}
                }
                let budget = 30 * n.max(10);
                let (u0, t0) = Schur::try_new(a.clone(), f64::EPSILON, budget)
                    .expect("nalgebra converges")
                    .unpack();
                let (u1, t1) = real_schur(a.clone(), f64::EPSILON, budget).unwrap();
                let ev2 = schur_eigenvalues(a.clone(), f64::EPSILON, budget).unwrap();
                assert!(same_bits(&t0, &t1), "T, n = {n}, kind {kind}");
                assert!(same_bits(&u0, &u1), "U, n = {n}, kind {kind}");
                if n == 0 {
                    // nalgebra's eigenvalue loop underflows on an empty T.
                    assert!(ev2.is_empty());
                    continue;
                }
                let ev0 = Schur::try_new(a, f64::EPSILON, budget)
                    .unwrap()
                    .complex_eigenvalues();
                // The eigenvalues of the full form and of the block-only one.
                for ev in [quasi_triangular_eigenvalues(&t1), ev2] {
                    assert_eq!(ev0.len(), ev.len());
                    for (x, y) in ev0.iter().zip(&ev) {
                        assert!(
                            x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits(),
                            "eigenvalues, n = {n}, kind {kind}"
                        );
                    }
                }
            }
        }
    }

    /// The budget is honoured as nalgebra's is: too few steps give `None`.
    #[test]
    fn budget_exhausted_is_none() {
        let a = random(3, 40);
        assert!(Schur::try_new(a.clone(), f64::EPSILON, 5).is_none());
        assert!(real_schur(a.clone(), f64::EPSILON, 5).is_none());
        assert!(schur_eigenvalues(a, f64::EPSILON, 5).is_none());
    }
}
