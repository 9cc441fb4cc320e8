//! Allocation-free dense kernels on column-major slices used in the hot loops
//! of the iterative solvers.
//!
//! [`product`] and [`inverse`] are the exceptions: `a b` and `M⁻¹` of
//! nalgebra matrices, allocating, by nalgebra's kernel below
//! [`BLOCKED_ORDER`] and faer's blocked one from there; and [`one_norm`],
//! the norm the exponential's and φ₁'s scalings read.
//!
//! The symmetric sweep ([`sym_neg_inverse_in_place`]) runs compiled for AVX2
//! where the CPU has it (selected at run time): the same operations without
//! fused multiply-adds, so the same bits, four lanes at a time — 0.72× the
//! baseline build's time at n = 192 and 0.70× at 600 (the Hamiltonians of the
//! 96- and 300-state systems), 0.75× at n = 24. (An AVX2+FMA variant, which
//! changes the bits, had measured no faster at n = 24 and was dropped.)
//! (An AVX-512 variant, 2026-12-25, measured no faster at n = 24 on a
//! Zen 5 VM.) Gauss–Jordan ([`invert_in_place`]) is compiled the same way.
//! Both apply each pivot's rank-one update through [`sub_outer`]: up to
//! order 64 ([`ROW_BLOCKS_UP_TO`]) row block by row block ([`CHUNK`] rows
//! across the columns, then the last `n mod 8` rows: half a chunk and a
//! scalar rest where no factor is zero, one by one otherwise), above it
//! column by column; the same bits either way.
//! Up to that order the sweep also takes two consecutive 1×1 pivots in one
//! pass ([`sub_outer2_upper`]), again with the bits of one at a time.

use nalgebra::DMatrix;

/// `‖m‖₁`, the largest column sum of `|m|` (0 for an empty matrix).
pub(crate) fn one_norm(m: &DMatrix<f64>) -> f64 {
    m.column_iter().map(|c| c.lp_norm(1)).fold(0.0, f64::max)
}

/// Matrices with at least this many rows are multiplied ([`product`]) and
/// inverted ([`inverse`]) by faer's blocked kernels.
pub(crate) const BLOCKED_ORDER: usize = 32;

/// `a b`. From [`BLOCKED_ORDER`] rows on by faer's gemm
/// (single-threaded), which measured 0.57× nalgebra's (`matrixmultiply`)
/// time at n = 96 and 0.79× at n = 300 (square, 2-vCPU AMD EPYC, AVX2 +
/// FMA, load 5; docs/PERFORMANCE.md, target 4); below it by nalgebra's,
/// which leaves the small loops quadlab reports the same bits as before.
/// The two sum in different orders: the results agree to rounding.
pub(crate) fn product(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, k) = (a.nrows(), a.ncols());
    assert_eq!(k, b.nrows(), "product: inner dimensions differ");
    if m < BLOCKED_ORDER {
        return a * b;
    }
    faer_product(a, false, b)
}

/// `aᵀ b` (with `transpose_a`) or `a b` by faer's gemm at any size
/// (single-threaded); [`product`] from [`BLOCKED_ORDER`] rows on. At 12
/// rows it takes about 0.4× the instructions of nalgebra's
/// (`matrixmultiply`), for callers without bits to keep
/// ([`super::lyapunov_sign`]).
pub(crate) fn faer_product(a: &DMatrix<f64>, transpose_a: bool, b: &DMatrix<f64>) -> DMatrix<f64> {
    let rows = if transpose_a { a.ncols() } else { a.nrows() };
    let mut c = DMatrix::<f64>::zeros(rows, b.ncols());
    faer_product_into(&mut c, a, transpose_a, b);
    c
}

/// [`faer_product`] into `c`, which has its shape (its entries are
/// overwritten, not read), for loops that keep their buffers.
pub(crate) fn faer_product_into(
    c: &mut DMatrix<f64>,
    a: &DMatrix<f64>,
    transpose_a: bool,
    b: &DMatrix<f64>,
) {
    let a_ref = faer::MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols());
    let a_ref = if transpose_a {
        a_ref.transpose()
    } else {
        a_ref
    };
    let (m, n) = (a_ref.nrows(), b.ncols());
    assert_eq!(c.shape(), (m, n), "product: the output's shape differs");
    faer::linalg::matmul::matmul(
        faer::MatMut::from_column_major_slice_mut(c.as_mut_slice(), m, n),
        faer::Accum::Replace,
        a_ref,
        faer::MatRef::from_column_major_slice(b.as_slice(), b.nrows(), n),
        1.0,
        faer::Par::Seq,
    );
}

/// `M⁻¹`, or `None` when M is singular or the inverse is not finite: from
/// [`BLOCKED_ORDER`] rows on by faer's blocked LU with partial pivoting
/// (the per-loop inverse of the margins' `zero_at_origin` was 7 % of
/// `lqr --system` at 300 states with nalgebra's unblocked one), below by
/// nalgebra's (the same bits as before for the small loops).
pub(crate) fn inverse(m: DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = m.nrows();
    if n < BLOCKED_ORDER {
        return m.try_inverse();
    }
    let lu = faer::MatRef::from_column_major_slice(m.as_slice(), n, n).partial_piv_lu();
    let inv = faer::linalg::solvers::DenseSolveCore::inverse(&lu);
    let out = DMatrix::from_fn(n, n, |i, j| inv[(i, j)]);
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// Scratch buffers of [`invert_in_place`] for matrices of order `n`.
pub(crate) struct GaussJordanWork {
    col: Vec<f64>,
    row: Vec<f64>,
    perm: Vec<usize>,
}

impl GaussJordanWork {
    pub(crate) fn new(n: usize) -> Self {
        GaussJordanWork {
            col: vec![0.0; n],
            row: vec![0.0; n],
            perm: vec![0; n],
        }
    }
}

/// Inverts the column-major `n×n` matrix `a` in place by Gauss–Jordan
/// elimination with partial (row) pivoting.
///
/// Returns `None` if a pivot is zero or not finite (`a` is then partly
/// overwritten). Entries that overflow are not detected here: the callers
/// see them in their norms or residuals.
pub(crate) fn invert_in_place(a: &mut [f64], n: usize, w: &mut GaussJordanWork) -> Option<()> {
    debug_assert_eq!(a.len(), n * n);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, the only feature the function enables.
        return unsafe { gauss_jordan_avx2(a, n, w) };
    }
    gauss_jordan(a, n, w)
}

/// [`gauss_jordan`] compiled for AVX2 (no fused multiply-adds: the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn gauss_jordan_avx2(a: &mut [f64], n: usize, w: &mut GaussJordanWork) -> Option<()> {
    gauss_jordan(a, n, w)
}

#[inline(always)]
fn gauss_jordan(a: &mut [f64], n: usize, w: &mut GaussJordanWork) -> Option<()> {
    let GaussJordanWork { col, row, perm } = w;
    let (col, row, perm) = (&mut col[..n], &mut row[..n], &mut perm[..n]);
    for k in 0..n {
        // Pivot search in column k, rows k..n.
        let ck = &a[k * n..(k + 1) * n];
        let mut p = k;
        let mut best = ck[k].abs();
        for (i, v) in ck.iter().enumerate().skip(k + 1) {
            if v.abs() > best {
                best = v.abs();
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return None;
        }
        perm[k] = p;
        if p != k {
            for col in a.chunks_exact_mut(n) {
                col.swap(k, p);
            }
        }
        let pivot = a[k + k * n];
        let inv = 1.0 / pivot;
        // Multipliers (column k without the pivot); row k scaled, kept in
        // `row` as the update's factors; column k becomes the unit column
        // times `inv`.
        col.copy_from_slice(&a[k * n..(k + 1) * n]);
        col[k] = 0.0;
        for (col, r) in a.chunks_exact_mut(n).zip(row.iter_mut()) {
            col[k] *= inv;
            *r = col[k];
        }
        {
            let ck = &mut a[k * n..(k + 1) * n];
            ck.fill(0.0);
            ck[k] = inv;
        }
        row[k] = inv;
        // Rank-one update A −= col · rowᵀ; row k gets x − 0·f, which
        // leaves finite entries as they are (col[k] = 0).
        sub_outer(a, n, col, row, Columns::All);
    }
    // Undo the row interchanges as column interchanges, in reverse order.
    for k in (0..n).rev() {
        let p = perm[k];
        if p != k {
            let (lo, hi) = a.split_at_mut(p * n);
            lo[k * n..(k + 1) * n].swap_with_slice(&mut hi[..n]);
        }
    }
    Some(())
}

/// Bunch–Kaufman's pivot threshold `α = (1 + √17)/8` (bounds element growth).
const BK_ALPHA: f64 = 0.640_388_203_202_208_5;

/// Scratch buffers of [`sym_neg_inverse_in_place`] for matrices of order `n`.
/// The six vectors are interchangeable scratch of order `n`: the sweep
/// names them by role (the pivot's column and factors `cp`, `up`; a second
/// column `cr`, `ur`; the pending pivot's `c1`, `u1`, see
/// [`sym_neg_inverse_body`]) and swaps buffers between roles.
pub(crate) struct SymInvWork {
    cp: Vec<f64>,
    cr: Vec<f64>,
    up: Vec<f64>,
    ur: Vec<f64>,
    c1: Vec<f64>,
    u1: Vec<f64>,
    active: Vec<usize>,
}

impl SymInvWork {
    pub(crate) fn new(n: usize) -> Self {
        SymInvWork {
            cp: vec![0.0; n],
            cr: vec![0.0; n],
            up: vec![0.0; n],
            ur: vec![0.0; n],
            c1: vec![0.0; n],
            u1: vec![0.0; n],
            active: Vec::with_capacity(n),
        }
    }
}

/// Overwrites the symmetric column-major `n×n` matrix `a` by `−a⁻¹`, by the
/// symmetric Gauss–Jordan *sweep* (principal pivot transform) with
/// Bunch–Kaufman 1×1/2×2 diagonal pivoting, on the upper triangle: only
/// its values matter, and on return it holds the result; the lower one is
/// scratch ([`mirror_upper`] makes the result whole).
///
/// Sweeping pivot block `p` maps `[[D, Bᵀ], [B, C]]` to
/// `[[−D⁻¹, D⁻¹Bᵀ], [B D⁻¹, C − B D⁻¹ Bᵀ]]`; sweeps commute, no row or
/// column interchanges are needed, and sweeping every index yields `−a⁻¹`.
/// The unswept part is always the Schur complement, on which the pivot is
/// chosen exactly as in Bunch–Kaufman's `LDLᵀ` (LAPACK `dsytf2`). Updating
/// only one triangle costs `n³` flops, half of Gauss–Jordan's `2n³`.
///
/// Returns `Σ ln|det pivot| = ln|det a|`, or `None` if `a` is singular (zero
/// or non-finite pivot). Entries that overflow are not detected here (the
/// callers test the norm of the result).
pub(crate) fn sym_neg_inverse_in_place(a: &mut [f64], n: usize, w: &mut SymInvWork) -> Option<f64> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, the only feature the function enables.
        return unsafe { sym_neg_inverse_avx2(a, n, w) };
    }
    sym_neg_inverse_body(a, n, w, n <= ROW_BLOCKS_UP_TO)
}

/// [`sym_neg_inverse_body`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sym_neg_inverse_avx2(a: &mut [f64], n: usize, w: &mut SymInvWork) -> Option<f64> {
    sym_neg_inverse_body(a, n, w, n <= ROW_BLOCKS_UP_TO)
}

/// The sweep of [`sym_neg_inverse_in_place`], inlined into each
/// instruction-set variant.
///
/// Up to [`ROW_BLOCKS_UP_TO`], two consecutive 1×1 pivots whose factors
/// have no zero share one pass over the triangle ([`sub_outer2_upper`]):
/// the first is left *pending* (its column `c₁` and factors `u₁` kept, the
/// matrix not yet updated), every column read meanwhile gets its update
/// entry by entry ([`apply_pending`]), and the second pivot's pass applies
/// both, each entry `(x − c₁ᵢu₁ⱼ) − c₂ᵢu₂ⱼ` as the two passes would, so the
/// bits are the same. The first pivot's row and column, which its scatter
/// would have overwritten before the second update, are then written as
/// that scatter updated by the second pivot. Any other pivot first applies
/// the pending one alone.
#[inline(always)]
fn sym_neg_inverse_body(a: &mut [f64], n: usize, w: &mut SymInvWork, pairs: bool) -> Option<f64> {
    debug_assert_eq!(a.len(), n * n);
    let SymInvWork {
        cp,
        cr,
        up,
        ur,
        c1,
        u1,
        active,
    } = w;
    let (mut cp, cr, mut up, ur) = (&mut cp[..n], &mut cr[..n], &mut up[..n], &mut ur[..n]);
    let (mut c1, mut u1) = (&mut c1[..n], &mut u1[..n]);
    // The pending pivot and its 1/d.
    let mut pending: Option<(usize, f64)> = None;
    // Unswept indices, in decreasing order: the next pivot candidate, the
    // smallest, is the last, and leaves the list without moving the others.
    active.clear();
    active.extend((0..n).rev());
    // ln|det| = ln(mant) + acc: the product of the pivots is kept in `mant`
    // and moved into `acc` only when it leaves [1e-100, 1e100].
    let (mut mant, mut acc) = (1.0f64, 0.0f64);
    while let Some(&k) = active.last() {
        gather_column(a, n, k, cp);
        if let Some((p1, _)) = pending {
            apply_pending(cp, k, p1, c1, u1);
        }
        // λ = largest off-diagonal magnitude of column k in the unswept part.
        let (mut lambda, mut r) = (0.0f64, k);
        for &i in active[..active.len() - 1].iter().rev() {
            let v = cp[i].abs();
            if v > lambda {
                lambda = v;
                r = i;
            }
        }
        let akk = cp[k].abs();
        if lambda == 0.0 && akk == 0.0 || !(akk.is_finite() && lambda.is_finite()) {
            return None;
        }
        let pivot = if akk >= BK_ALPHA * lambda {
            Pivot::One(k)
        } else {
            gather_column(a, n, r, cr);
            if let Some((p1, _)) = pending {
                apply_pending(cr, r, p1, c1, u1);
            }
            let sigma = active
                .iter()
                .filter(|&&i| i != r)
                .fold(0.0f64, |m, &i| m.max(cr[i].abs()));
            if akk * sigma >= BK_ALPHA * lambda * lambda {
                Pivot::One(k)
            } else if cr[r].abs() >= BK_ALPHA * sigma {
                Pivot::One(r)
            } else {
                Pivot::Two(k, r)
            }
        };
        match pivot {
            Pivot::One(p) => {
                if p != k {
                    cp.copy_from_slice(cr);
                }
                let d = cp[p];
                if d == 0.0 {
                    return None;
                }
                let inv = 1.0 / d;
                mant *= d.abs();
                for (u, c) in up.iter_mut().zip(cp.iter()) {
                    *u = c * inv;
                }
                let fusable = pairs && !up.contains(&0.0);
                match pending {
                    Some((p1, inv1)) if fusable => {
                        apply_with_pending(a, n, (p1, inv1), c1, u1, cp, up);
                        pending = None;
                        up[p] = -inv;
                        scatter_column(a, n, p, up);
                    }
                    _ => {
                        if let Some((p1, inv1)) = pending.take() {
                            apply_one(a, n, (p1, inv1), c1, u1);
                        }
                        if fusable {
                            // Left pending for the next pivot's pass.
                            std::mem::swap(&mut cp, &mut c1);
                            std::mem::swap(&mut up, &mut u1);
                            pending = Some((p, inv));
                        } else {
                            apply_one(a, n, (p, inv), cp, up);
                        }
                    }
                }
                remove_index(active, p);
            }
            Pivot::Two(p, r) => {
                if let Some((p1, inv1)) = pending.take() {
                    apply_one(a, n, (p1, inv1), c1, u1);
                }
                // D = [[a, b], [b, c]]; with |b| dominant, D⁻¹ = (t/b)·[[c/b, −1], [−1, a/b]],
                // t = 1/((a/b)(c/b) − 1), det D = b²/t (LAPACK dsytf2).
                let b = cp[r];
                let (d11, d22) = (cr[r] / b, cp[p] / b);
                let t = 1.0 / (d11 * d22 - 1.0);
                if !t.is_finite() || t == 0.0 {
                    return None;
                }
                let tb = t / b;
                let (e00, e01, e11) = (tb * d11, -tb, tb * d22);
                mant *= (b * b / t).abs();
                for j in 0..n {
                    up[j] = e00 * cp[j] + e01 * cr[j];
                    ur[j] = e01 * cp[j] + e11 * cr[j];
                }
                // A −= [c_p c_r] D⁻¹ [c_p c_r]ᵀ on the upper triangle.
                sub_outer_pair_upper(a, n, (cp, cr), (up, ur));
                up[p] = -e00;
                up[r] = -e01;
                ur[p] = -e01;
                ur[r] = -e11;
                scatter_column(a, n, p, up);
                scatter_column(a, n, r, ur);
                remove_index(active, p);
                remove_index(active, r);
            }
        }
        if !(1e-100..=1e100).contains(&mant) {
            acc += mant.ln();
            mant = 1.0;
        }
    }
    if let Some((p1, inv1)) = pending {
        apply_one(a, n, (p1, inv1), c1, u1);
    }
    // Overflow inside the updates is not checked here: the caller sees it as a
    // non-finite norm of the result.
    let logdet = acc + mant.ln();
    logdet.is_finite().then_some(logdet)
}

/// Column `k` as read from the matrix (`col`, before the pending pivot
/// `p₁`) brought to its state after that pivot: entry `i` is stored in
/// column `k` for `i ≤ k`, where the pass gives it `x − c₁ᵢ u₁ₖ`, and in row
/// `k` of column `i` for `i > k`, `x − c₁ₖ u₁ᵢ` (`u₁` has no zero, so no
/// entry is skipped); entry `p₁` is its scatter's, `u₁ₖ`.
#[inline(always)]
fn apply_pending(col: &mut [f64], k: usize, p1: usize, c1: &[f64], u1: &[f64]) {
    let fk = u1[k];
    for (x, c) in col[..=k].iter_mut().zip(&c1[..=k]) {
        *x -= c * fk;
    }
    let ck = c1[k];
    for (x, f) in col[k + 1..].iter_mut().zip(&u1[k + 1..]) {
        *x -= ck * f;
    }
    col[p1] = u1[k];
}

/// The pass of the pending pivot `p₁` and of the next 1×1 pivot (column
/// `c`, factors `u`) in one, `A −= c₁u₁ᵀ + c uᵀ` ([`sub_outer2_upper`]);
/// then row and column `p₁` as its scatter `s₁` (`u₁` with `−1/d₁` at `p₁`)
/// updated by the second pass: `s₁ᵢ − cᵢ·u_{p₁}` in column `p₁` (rows
/// `i ≤ p₁`), `s₁ⱼ − c_{p₁}·uⱼ` along row `p₁` (columns `j > p₁`), as that
/// pass gives the entries it finds there. `u₁` becomes `s₁`.
#[inline(always)]
fn apply_with_pending(
    a: &mut [f64],
    n: usize,
    (p1, inv1): (usize, f64),
    c1: &[f64],
    u1: &mut [f64],
    c: &[f64],
    u: &[f64],
) {
    sub_outer2_upper(a, n, (c1, u1), (c, u));
    u1[p1] = -inv1;
    let (c_p1, u_p1) = (c[p1], u[p1]);
    let column = a[p1 * n..p1 * n + p1 + 1].iter_mut();
    for (x, (s, ci)) in column.zip(u1[..=p1].iter().zip(&c[..=p1])) {
        *x = s - ci * u_p1;
    }
    let row = a[(p1 + 1) * n..].chunks_exact_mut(n);
    for (col, (s, uj)) in row.zip(u1[p1 + 1..].iter().zip(&u[p1 + 1..])) {
        col[p1] = s - c_p1 * uj;
    }
}

/// Applies the 1×1 pivot `p` (column `c`, factors `u = c/d`, `inv = 1/d`)
/// alone, a pending one or one that is not paired: `A −= c uᵀ` on the upper
/// triangle, then its scatter (`u` becomes the scattered vector, `−1/d` at
/// `p`).
#[inline(always)]
fn apply_one(a: &mut [f64], n: usize, (p, inv): (usize, f64), c: &[f64], u: &mut [f64]) {
    sub_outer(a, n, c, u, Columns::Upper);
    u[p] = -inv;
    scatter_column(a, n, p, u);
}

/// Copies the upper triangle of the column-major `n×n` `a` into the lower
/// one: column `j` below the diagonal from row `j` of the columns after it
/// (`chunks_exact` lets the compiler drop the bounds checks an index
/// `j + i n` needs).
pub(crate) fn mirror_upper(a: &mut [f64], n: usize) {
    for j in 0..n {
        let (lo, hi) = a.split_at_mut((j + 1) * n);
        for (x, col) in lo[j * n + j + 1..].iter_mut().zip(hi.chunks_exact(n)) {
            *x = col[j];
        }
    }
}

/// Rows per chunk of the updates of the sweep and of Gauss–Jordan, and the
/// height of a row block: two AVX2 registers.
const CHUNK: usize = 8;
/// Half a [`CHUNK`]: one AVX2 register, the row blocks' tail of 4–7 rows.
const HALF: usize = CHUNK / 2;

/// The columns a rank-one update of [`sub_outer`] covers.
#[derive(Clone, Copy)]
enum Columns {
    /// All of them (Gauss–Jordan).
    All,
    /// Those of the upper triangle (the symmetric sweep). Rows below the
    /// diagonal inside the diagonal's chunk are updated too, as scratch, so
    /// that every update above the last `n mod 8` rows is a whole chunk:
    /// the sweep never reads its lower triangle.
    Upper,
}

impl Columns {
    /// The first column the row block from row `r0` covers.
    #[inline(always)]
    fn first(self, r0: usize) -> usize {
        match self {
            Columns::All => 0,
            Columns::Upper => r0,
        }
    }

    /// The rows of column `j` a column-by-column update covers.
    #[inline(always)]
    fn rows(self, j: usize, n: usize) -> usize {
        match self {
            Columns::All => n,
            Columns::Upper => chunked_rows(j, n),
        }
    }
}

/// Up to this order [`sub_outer`] goes row block by row block, above it
/// column by column. Row blocks cost about 17 instructions a chunk (AVX2),
/// one column's setup about 38 and its chunks 11 each, so they pay where
/// the columns are short: at n = 24 (the Hamiltonian of 12 states) the
/// sweeps took 0.75× the instructions, at n = 192 (96 states) 1.2× the
/// time. Gauss–Jordan shares the threshold; its own crossing was not
/// measured (at n = 12, the CARE's corrections, the two orders cost about
/// the same).
const ROW_BLOCKS_UP_TO: usize = 64;

/// `A ← A − c fᵀ` on the columns `cols` of the column-major `n×n` `a`: up
/// to [`ROW_BLOCKS_UP_TO`] by [`sub_outer_by_row_blocks`], above it by
/// [`sub_outer_by_columns`]. Both give each entry the same operation,
/// `x − c·f`, hence the same bits, and cover the same rows below the
/// diagonal of [`Columns::Upper`].
///
/// A column whose `f` is zero is skipped: `x − c·0` would change bits (a −0
/// becomes +0 where `c < 0`, and a non-finite `c` gives NaN).
#[inline(always)]
fn sub_outer(a: &mut [f64], n: usize, c: &[f64], f: &[f64], cols: Columns) {
    if n > ROW_BLOCKS_UP_TO {
        sub_outer_by_columns(a, n, c, f, cols);
    } else {
        sub_outer_by_row_blocks(a, n, c, f, cols);
    }
}

/// [`sub_outer`] column by column ([`sub_scaled`]).
#[inline(always)]
fn sub_outer_by_columns(a: &mut [f64], n: usize, c: &[f64], f: &[f64], cols: Columns) {
    for (j, (col, &fj)) in a.chunks_exact_mut(n).zip(f).enumerate() {
        if fj != 0.0 {
            let rows = cols.rows(j, n);
            sub_scaled(&mut col[..rows], &c[..rows], fj);
        }
    }
}

/// [`sub_outer`] row block by row block: the [`CHUNK`] rows of a block are
/// updated in every column it covers, with the block of `c` held in
/// registers, then the last rows (fewer than a chunk). The test for a zero
/// factor is made per column only when `f` has a zero at all: without it
/// the column loop is a third shorter (dense matrices rarely have one).
#[inline(always)]
fn sub_outer_by_row_blocks(a: &mut [f64], n: usize, c: &[f64], f: &[f64], cols: Columns) {
    if f[..n].contains(&0.0) {
        sub_outer_by_row_blocks_skipping::<true>(a, n, c, f, cols);
    } else {
        sub_outer_by_row_blocks_skipping::<false>(a, n, c, f, cols);
    }
}

/// [`sub_outer_by_row_blocks`], testing each column's factor for zero
/// where `SKIP_ZEROS`.
#[inline(always)]
fn sub_outer_by_row_blocks_skipping<const SKIP_ZEROS: bool>(
    a: &mut [f64],
    n: usize,
    c: &[f64],
    f: &[f64],
    cols: Columns,
) {
    let whole = n / CHUNK * CHUNK;
    for r0 in (0..whole).step_by(CHUNK) {
        let cb = chunk(&c[r0..]);
        let j0 = cols.first(r0);
        for (col, &fj) in a[j0 * n..].chunks_exact_mut(n).zip(&f[j0..n]) {
            if SKIP_ZEROS && fj == 0.0 {
                continue;
            }
            // `chunks_exact_mut(n)` gives whole columns: the chunk is there.
            if let Some((x, _)) = col[r0..].split_first_chunk_mut() {
                let mut v: [f64; CHUNK] = *x;
                for l in 0..CHUNK {
                    v[l] -= cb[l] * fj;
                }
                *x = v;
            }
        }
    }
    let j0 = cols.first(whole);
    let tail = &c[whole..n];
    if let (false, Some(&cq)) = (SKIP_ZEROS, tail.first_chunk::<HALF>()) {
        // Half a chunk (one AVX2 register) held in registers, then the rest.
        for (col, &fj) in a[j0 * n..].chunks_exact_mut(n).zip(&f[j0..n]) {
            if let Some((x, rest)) = col[whole..].split_first_chunk_mut::<HALF>() {
                let mut v: [f64; HALF] = *x;
                for l in 0..HALF {
                    v[l] -= cq[l] * fj;
                }
                *x = v;
                for (x, c) in rest.iter_mut().zip(&tail[HALF..]) {
                    *x -= c * fj;
                }
            }
        }
        return;
    }
    for (col, &fj) in a[j0 * n..].chunks_exact_mut(n).zip(&f[j0..n]) {
        if !(SKIP_ZEROS && fj == 0.0) {
            for (x, c) in col[whole..].iter_mut().zip(tail) {
                *x -= c * fj;
            }
        }
    }
}

/// `A ← (A − c₁ f₁ᵀ) − c₂ f₂ᵀ` on the upper triangle
/// ([`rank_two_by_row_blocks`]), each entry `(x − c₁ᵢ·f₁ⱼ) − c₂ᵢ·f₂ⱼ`: the
/// bits of the two rank-one passes, with one load and store per entry
/// instead of two. No factor may be zero (the passes would skip its
/// column).
#[inline(always)]
fn sub_outer2_upper(
    a: &mut [f64],
    n: usize,
    (c1, f1): (&[f64], &[f64]),
    (c2, f2): (&[f64], &[f64]),
) {
    rank_two_by_row_blocks(a, n, (c1, c2), (f1, f2), |x, (p, q), (g, h)| {
        (x - p * g) - q * h
    });
}

/// `A ← A − (c₁ f₁ᵀ + c₂ f₂ᵀ)` on the upper triangle (a 2×2 pivot of the
/// sweep), entry by entry `x − (c₁·f₁ + c₂·f₂)`, in the order [`sub_outer`]
/// chooses: [`sub_outer_pair_by_row_blocks`] or
/// [`sub_outer_pair_by_columns`]. No column is skipped (as before).
#[inline(always)]
fn sub_outer_pair_upper(a: &mut [f64], n: usize, c: (&[f64], &[f64]), f: (&[f64], &[f64])) {
    if n > ROW_BLOCKS_UP_TO {
        sub_outer_pair_by_columns(a, n, c, f);
    } else {
        sub_outer_pair_by_row_blocks(a, n, c, f);
    }
}

/// [`sub_outer_pair_upper`] column by column ([`sub_scaled_pair`]).
#[inline(always)]
fn sub_outer_pair_by_columns(
    a: &mut [f64],
    n: usize,
    (c1, c2): (&[f64], &[f64]),
    (f1, f2): (&[f64], &[f64]),
) {
    for j in 0..n {
        let rows = chunked_rows(j, n);
        sub_scaled_pair(
            &mut a[j * n..j * n + rows],
            (&c1[..rows], &c2[..rows]),
            (f1[j], f2[j]),
        );
    }
}

/// [`sub_outer_pair_upper`] row block by row block
/// ([`rank_two_by_row_blocks`]), each entry `x − (c₁ᵢ·f₁ⱼ + c₂ᵢ·f₂ⱼ)`.
#[inline(always)]
fn sub_outer_pair_by_row_blocks(a: &mut [f64], n: usize, c: (&[f64], &[f64]), f: (&[f64], &[f64])) {
    rank_two_by_row_blocks(a, n, c, f, |x, (p, q), (g, h)| x - (p * g + q * h));
}

/// The traversal of the rank-two updates on the upper triangle, row block
/// by row block as [`sub_outer_by_row_blocks`] (the same entries): each
/// entry `x` at row `i` of column `j` becomes `entry(x, (c₁ᵢ, c₂ᵢ), (f₁ⱼ, f₂ⱼ))`.
#[inline(always)]
fn rank_two_by_row_blocks(
    a: &mut [f64],
    n: usize,
    (c1, c2): (&[f64], &[f64]),
    (f1, f2): (&[f64], &[f64]),
    entry: impl Fn(f64, (f64, f64), (f64, f64)) -> f64,
) {
    let whole = n / CHUNK * CHUNK;
    for r0 in (0..whole).step_by(CHUNK) {
        let (b1, b2) = (chunk(&c1[r0..]), chunk(&c2[r0..]));
        let cols = a[r0 * n..].chunks_exact_mut(n);
        for (col, (&g1, &g2)) in cols.zip(f1[r0..n].iter().zip(&f2[r0..n])) {
            // `chunks_exact_mut(n)` gives whole columns: the chunk is there.
            if let Some((x, _)) = col[r0..].split_first_chunk_mut::<CHUNK>() {
                let mut v: [f64; CHUNK] = *x;
                for l in 0..CHUNK {
                    v[l] = entry(v[l], (b1[l], b2[l]), (g1, g2));
                }
                *x = v;
            }
        }
    }
    let cols = a[whole * n..].chunks_exact_mut(n);
    for (col, (&g1, &g2)) in cols.zip(f1[whole..n].iter().zip(&f2[whole..n])) {
        let tail = c1[whole..n].iter().zip(&c2[whole..n]);
        for (x, (&p, &q)) in col[whole..].iter_mut().zip(tail) {
            *x = entry(*x, (p, q), (g1, g2));
        }
    }
}

/// The rows of column `j` the sweep updates column by column: its upper
/// triangle (rows `0..=j`) rounded up to whole [`CHUNK`]s, at most `n` (the
/// rows below the diagonal are scratch, as in [`Columns::Upper`]), so that
/// every column update is a run of whole chunks.
#[inline(always)]
fn chunked_rows(j: usize, n: usize) -> usize {
    // `CHUNK` is a power of two: the round-up is a mask, not a division.
    ((j + CHUNK) & !(CHUNK - 1)).min(n)
}

/// `x ← x − c·f` elementwise, [`CHUNK`] rows at a time. Each chunk is
/// loaded into a local before it is stored, which makes it one vector
/// operation per register (in place, the compiler had made it one scalar
/// operation per entry).
#[inline(always)]
fn sub_scaled(x: &mut [f64], c: &[f64], f: f64) {
    debug_assert_eq!(x.len(), c.len());
    let mut xs = x.chunks_exact_mut(CHUNK);
    let mut cs = c.chunks_exact(CHUNK);
    for (xk, ck) in (&mut xs).zip(&mut cs) {
        // `chunks_exact` gives whole chunks: the conversions cannot fail.
        if let (Ok(xk), Ok(ck)) = (
            <&mut [f64; CHUNK]>::try_from(xk),
            <&[f64; CHUNK]>::try_from(ck),
        ) {
            let mut v = *xk;
            for l in 0..CHUNK {
                v[l] -= ck[l] * f;
            }
            *xk = v;
        }
    }
    for (x, c) in xs.into_remainder().iter_mut().zip(cs.remainder()) {
        *x -= c * f;
    }
}

/// `x ← x − (c₁·f₁ + c₂·f₂)` elementwise, [`CHUNK`] rows at a time (as
/// [`sub_scaled`]).
#[inline(always)]
fn sub_scaled_pair(x: &mut [f64], (c1, c2): (&[f64], &[f64]), (f1, f2): (f64, f64)) {
    debug_assert!(x.len() == c1.len() && x.len() == c2.len());
    let mut xs = x.chunks_exact_mut(CHUNK);
    let (mut c1s, mut c2s) = (c1.chunks_exact(CHUNK), c2.chunks_exact(CHUNK));
    for ((xk, ak), bk) in (&mut xs).zip(&mut c1s).zip(&mut c2s) {
        if let (Ok(xk), Ok(ak), Ok(bk)) = (
            <&mut [f64; CHUNK]>::try_from(xk),
            <&[f64; CHUNK]>::try_from(ak),
            <&[f64; CHUNK]>::try_from(bk),
        ) {
            let mut v = *xk;
            for l in 0..CHUNK {
                v[l] -= ak[l] * f1 + bk[l] * f2;
            }
            *xk = v;
        }
    }
    let tail = c1s.remainder().iter().zip(c2s.remainder());
    for (x, (a, b)) in xs.into_remainder().iter_mut().zip(tail) {
        *x -= a * f1 + b * f2;
    }
}

/// The first [`CHUNK`] entries of `s` (at least that long).
#[inline(always)]
fn chunk(s: &[f64]) -> [f64; CHUNK] {
    let mut v = [0.0; CHUNK];
    v.copy_from_slice(&s[..CHUNK]);
    v
}

/// Removes the index `i` from the list `v` of unswept indices (where it
/// is; the pivot is usually the last, which is popped).
#[inline(always)]
fn remove_index(v: &mut Vec<usize>, i: usize) {
    if v.last() == Some(&i) {
        v.pop();
    } else if let Some(at) = v.iter().position(|&x| x == i) {
        v.remove(at);
    }
}

#[derive(Clone, Copy)]
enum Pivot {
    One(usize),
    Two(usize, usize),
}

/// Column `k` of the symmetric matrix whose upper triangle is stored in `a`:
/// rows `0..=k` from column `k`, the rest along row `k` (entry `k` of each
/// later column: `chunks_exact` lets the compiler drop the bounds checks an
/// index `k + i n` needed, 0.93× the sweep's instructions at n = 24 with
/// the scatter and the mirror, then part of the sweep, written the same
/// way).
#[inline(always)]
fn gather_column(a: &[f64], n: usize, k: usize, out: &mut [f64]) {
    out[..=k].copy_from_slice(&a[k * n..k * n + k + 1]);
    for (o, col) in out[k + 1..n]
        .iter_mut()
        .zip(a[(k + 1) * n..].chunks_exact(n))
    {
        *o = col[k];
    }
}

/// Writes `v` as column (and row) `k` of the upper triangle stored in `a`
/// (rows `0..=k` into column `k`, the rest along row `k`, as
/// [`gather_column`] reads them).
#[inline(always)]
fn scatter_column(a: &mut [f64], n: usize, k: usize, v: &[f64]) {
    a[k * n..k * n + k + 1].copy_from_slice(&v[..=k]);
    for (col, y) in a[(k + 1) * n..].chunks_exact_mut(n).zip(&v[k + 1..n]) {
        col[k] = *y;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocked_product_is_the_product() {
        // Both kernels (below and from BLOCKED_ORDER rows), square
        // and rectangular, against an exactly representable reference:
        // small integers multiply and add without rounding in either order.
        for (m, k, n) in [(5, 7, 3), (BLOCKED_ORDER, 40, 9), (70, 33, 70)] {
            let a = DMatrix::from_fn(m, k, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
            let b = DMatrix::from_fn(k, n, |i, j| ((i * 5 + j * 13) % 9) as f64 - 4.0);
            let want = DMatrix::from_fn(m, n, |i, j| (0..k).map(|l| a[(i, l)] * b[(l, j)]).sum());
            assert_eq!(product(&a, &b), want, "{m}x{k} · {k}x{n}");
        }
    }

    #[test]
    fn blocked_inverse_agrees_with_nalgebra_and_refuses_singular_matrices() {
        let n = BLOCKED_ORDER + 8;
        let a = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 40.0 } else { 0.0 }
        });
        let want = a.clone().try_inverse().unwrap();
        let got = inverse(a.clone()).unwrap();
        assert!((&got - &want).norm() <= 1e-12 * want.norm());
        let mut singular = a;
        for j in 0..n {
            singular[(3, j)] = 0.0;
        }
        assert!(inverse(singular).is_none());
    }

    #[test]
    fn gauss_jordan_inverse_is_the_inverse() {
        let n = 7;
        let m = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 0.5 } else { 0.0 }
        });
        let mut a = m.clone();
        assert!(invert_in_place(a.as_mut_slice(), n, &mut GaussJordanWork::new(n)).is_some());
        let id = &m * &a;
        assert!((id - DMatrix::identity(n, n)).norm() < 1e-12);
    }

    /// Gauss–Jordan as the textbook writes it, column after column, with
    /// the same operations as [`gauss_jordan`] on each entry.
    fn textbook_gauss_jordan(a: &mut DMatrix<f64>) {
        let n = a.nrows();
        let mut perm = vec![0; n];
        for k in 0..n {
            let p = (k..n).fold(k, |p, i| {
                if a[(i, k)].abs() > a[(p, k)].abs() {
                    i
                } else {
                    p
                }
            });
            perm[k] = p;
            a.swap_rows(k, p);
            let inv = 1.0 / a[(k, k)];
            let mut col = a.column(k).into_owned();
            col[k] = 0.0;
            for j in 0..n {
                a[(k, j)] *= inv;
            }
            a.column_mut(k).fill(0.0);
            a[(k, k)] = inv;
            for j in 0..n {
                let f = a[(k, j)];
                if f != 0.0 {
                    for i in 0..n {
                        a[(i, j)] -= col[i] * f;
                    }
                }
            }
        }
        for k in (0..n).rev() {
            a.swap_columns(k, perm[k]);
        }
    }

    /// The update row block by row block gives the bits of the column
    /// order, whole chunks and tails alike.
    #[test]
    fn gauss_jordan_has_the_bits_of_the_column_order() {
        for (n, seed) in [(1, 3), (5, 5), (8, 7), (12, 9), (17, 11), (24, 13)] {
            let a = crate::test_matrices::xorshift_matrix(n, n, seed);
            let (mut x, mut y) = (a.clone(), a);
            assert!(invert_in_place(x.as_mut_slice(), n, &mut GaussJordanWork::new(n)).is_some());
            textbook_gauss_jordan(&mut y);
            assert!(crate::test_matrices::same_bits(&x, &y), "n = {n}");
        }
    }

    /// Gauss–Jordan compiled for AVX2 (where the CPU has it) has the
    /// baseline build's bits, as the sweep below.
    #[test]
    fn gauss_jordan_has_the_same_bits_on_any_cpu() {
        for (n, seed) in [(1, 3), (7, 5), (12, 7), (24, 9), (61, 11)] {
            let a = crate::test_matrices::xorshift_matrix(n, n, seed);
            let (mut x, mut y) = (a.clone(), a);
            let dx = invert_in_place(x.as_mut_slice(), n, &mut GaussJordanWork::new(n));
            let dy = gauss_jordan(y.as_mut_slice(), n, &mut GaussJordanWork::new(n));
            assert_eq!(dx, dy, "n = {n}");
            assert!(crate::test_matrices::same_bits(&x, &y), "n = {n}");
        }
    }

    /// Row blocks and columns give the same bits everywhere, the scratch
    /// rows below the diagonal included, and leave a column whose factor
    /// is zero as it is (with an infinite entry in `c`, `x − c·0` would be
    /// NaN).
    #[test]
    fn rank_one_update_has_the_same_bits_in_either_order() {
        use crate::test_matrices::{same_bits, xorshift_matrix};
        // With zero factors (the row blocks test each column) and without
        // (they do not).
        for (n, zeros) in [1, 7, 8, 12, 24, 31, 70]
            .into_iter()
            .flat_map(|n| [(n, true), (n, false)])
        {
            let a = xorshift_matrix(n, n, 3 + n as u64);
            let mut c = xorshift_matrix(n, 1, 5 + n as u64);
            c[0] = f64::INFINITY;
            let mut f = xorshift_matrix(n, 1, 7 + n as u64);
            if zeros {
                for j in (0..n).step_by(3) {
                    f[j] = 0.0;
                }
            }
            assert_eq!(f.iter().any(|&v| v == 0.0), zeros);
            for cols in [Columns::All, Columns::Upper] {
                let (mut x, mut y) = (a.clone(), a.clone());
                sub_outer_by_row_blocks(x.as_mut_slice(), n, c.as_slice(), f.as_slice(), cols);
                sub_outer_by_columns(y.as_mut_slice(), n, c.as_slice(), f.as_slice(), cols);
                assert!(same_bits(&x, &y), "n = {n}");
                for j in 0..n {
                    let kept = x
                        .column(j)
                        .iter()
                        .zip(a.column(j).iter())
                        .all(|(p, q)| p.to_bits() == q.to_bits());
                    assert_eq!(kept, f[j] == 0.0, "n = {n}, column {j}");
                }
            }
        }
    }

    /// The same for the update of a 2×2 pivot.
    #[test]
    fn rank_two_update_has_the_same_bits_in_either_order() {
        use crate::test_matrices::{same_bits, xorshift_matrix};
        for n in [2, 7, 8, 12, 24, 31, 70] {
            let a = xorshift_matrix(n, n, 11 + n as u64);
            let c = xorshift_matrix(n, 2, 13 + n as u64);
            let f = xorshift_matrix(n, 2, 17 + n as u64);
            let (c1, c2) = c.as_slice().split_at(n);
            let (f1, f2) = f.as_slice().split_at(n);
            let (mut x, mut y) = (a.clone(), a.clone());
            sub_outer_pair_by_row_blocks(x.as_mut_slice(), n, (c1, c2), (f1, f2));
            sub_outer_pair_by_columns(y.as_mut_slice(), n, (c1, c2), (f1, f2));
            assert!(same_bits(&x, &y), "n = {n}");
            assert!(!same_bits(&x, &a), "n = {n}");
        }
    }

    #[test]
    fn singular_matrix_is_reported() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(invert_in_place(a.as_mut_slice(), 2, &mut GaussJordanWork::new(2)).is_none());
    }

    #[test]
    fn symmetric_sweep_inverse_matches_nalgebra() {
        // Indefinite, with zero diagonal blocks (forces 2×2 pivots), like J·H.
        for (n, seed) in [
            (1usize, 3u64),
            (2, 5),
            (7, 11),
            (24, 13),
            (31, 17),
            (70, 19),
        ] {
            let mut s = seed;
            let mut m = DMatrix::from_fn(n, n, |_, _| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            });
            m = &m + m.transpose();
            let h = n / 2;
            for i in 0..h {
                for j in 0..h {
                    m[(i, j)] = 0.0;
                }
            }
            let mut a = m.clone();
            let mut w = SymInvWork::new(n);
            let logdet = sym_neg_inverse_in_place(a.as_mut_slice(), n, &mut w).unwrap();
            mirror_upper(a.as_mut_slice(), n);
            let id = -(&m * &a);
            assert!((id - DMatrix::identity(n, n)).norm() < 1e-11, "n={n}");
            assert_eq!(a, a.transpose());
            assert!((logdet - m.determinant().abs().ln()).abs() < 1e-10, "n={n}");
        }
    }

    /// The lower triangle is scratch: filled with NaN, the result has the
    /// bits of the symmetric input's (sizes below, at and across the
    /// updates' chunks of 8 rows; indefinite, so 2×2 pivots occur).
    #[test]
    fn symmetric_sweep_reads_only_the_upper_triangle() {
        for (n, seed) in [(3, 21), (8, 23), (13, 25), (24, 27), (31, 29)] {
            let a = crate::test_matrices::xorshift_matrix(n, n, seed);
            let mut sym = &a + a.transpose();
            for i in 0..n / 2 {
                sym[(i, i)] = 0.0;
            }
            let mut upper = sym.clone();
            for j in 0..n {
                for i in j + 1..n {
                    upper[(i, j)] = f64::NAN;
                }
            }
            let mut w = SymInvWork::new(n);
            let dx = sym_neg_inverse_in_place(sym.as_mut_slice(), n, &mut w);
            let dy = sym_neg_inverse_in_place(upper.as_mut_slice(), n, &mut w);
            mirror_upper(sym.as_mut_slice(), n);
            mirror_upper(upper.as_mut_slice(), n);
            assert_eq!(dx.map(f64::to_bits), dy.map(f64::to_bits), "n = {n}");
            assert!(crate::test_matrices::same_bits(&sym, &upper), "n = {n}");
        }
    }

    /// The sweep compiled for AVX2 (where the CPU has it) has the
    /// baseline build's bits: no fused multiply-adds, the same operations.
    #[test]
    fn symmetric_sweep_has_the_same_bits_on_any_cpu() {
        for (n, seed) in [(1, 3), (7, 5), (24, 7), (61, 9), (70, 11)] {
            let a = crate::test_matrices::xorshift_matrix(n, n, seed);
            let a = &a + a.transpose();
            let mut w = SymInvWork::new(n);
            let (mut x, mut y) = (a.clone(), a.clone());
            let dx = sym_neg_inverse_in_place(x.as_mut_slice(), n, &mut w);
            let dy = sym_neg_inverse_body(y.as_mut_slice(), n, &mut w, n <= ROW_BLOCKS_UP_TO);
            mirror_upper(x.as_mut_slice(), n);
            mirror_upper(y.as_mut_slice(), n);
            assert_eq!(dx.map(f64::to_bits), dy.map(f64::to_bits), "n = {n}");
            assert!(
                x.iter()
                    .zip(y.iter())
                    .all(|(p, q)| p.to_bits() == q.to_bits()),
                "n = {n}"
            );
        }
    }

    /// Two 1×1 pivots in one pass, the first left pending, give the bits
    /// of one pivot at a time: on dense matrices (1×1 pivots, pairs), with
    /// half the diagonal zero (2×2 pivots between them, which apply a
    /// pending pivot alone), with zeros off the diagonal (factors with a
    /// zero, which are not paired), and on the sign iteration's `W`.
    #[test]
    fn symmetric_sweep_in_pairs_has_the_bits_of_one_pivot_at_a_time() {
        use crate::test_matrices::{same_bits, xorshift_matrix};
        let mut cases = after_a_pending_pivot();
        for n in [1, 2, 3, 5, 8, 12, 13, 24, 31, 64] {
            let a = xorshift_matrix(n, n, 11 + n as u64);
            let dense = &a + a.transpose();
            let mut two_by_two = dense.clone();
            for i in 0..n / 2 {
                two_by_two[(i, i)] = 0.0;
            }
            // Not symmetric: only its upper triangle is read.
            let mut sparse = dense.clone();
            for j in 0..n {
                for i in 0..n {
                    if (i + 2 * j) % 5 == 0 && i != j {
                        sparse[(i, j)] = 0.0;
                    }
                }
            }
            let h = n / 2;
            let mut w_sign = DMatrix::<f64>::zeros(2 * h, 2 * h);
            if h > 0 {
                let c = xorshift_matrix(h, h, 5 + n as u64);
                let q = &c * c.transpose();
                let b = xorshift_matrix(h, 1, 7 + n as u64);
                let g = &b * b.transpose();
                w_sign.view_mut((0, 0), (h, h)).copy_from(&(-q));
                w_sign
                    .view_mut((0, h), (h, h))
                    .copy_from(&(-a.view((0, 0), (h, h)).transpose()));
                w_sign
                    .view_mut((h, 0), (h, h))
                    .copy_from(&(-a.view((0, 0), (h, h))));
                w_sign.view_mut((h, h), (h, h)).copy_from(&g);
                crate::validate::symmetrize(&mut w_sign);
            }
            cases.extend([dense, two_by_two, sparse, w_sign]);
        }
        for m in cases {
            let k = m.nrows();
            let mut w = SymInvWork::new(k);
            let (mut x, mut y) = (m.clone(), m.clone());
            let dx = sym_neg_inverse_body(x.as_mut_slice(), k, &mut w, true);
            let dy = sym_neg_inverse_body(y.as_mut_slice(), k, &mut w, false);
            mirror_upper(x.as_mut_slice(), k);
            mirror_upper(y.as_mut_slice(), k);
            assert_eq!(dx.map(f64::to_bits), dy.map(f64::to_bits), "{m}");
            assert!(same_bits(&x, &y), "{m}");
        }
    }

    /// 4×4 matrices (exact in binary) whose first pivot (`a₀₀ = 4`, the
    /// column `0.5`, so the factors `1, 0.125, 0.125, 0.125`) is left
    /// pending and whose second is then, in turn: a 2×2 pivot (the Schur
    /// complement's `s₁₁ = s₂₂ = 0`, `s₁₂ = 2.9375`), which applies the
    /// pending pivot alone; a 1×1 pivot at `r = 2 ≠ k = 1` (`s₂₂ = 9.9375`),
    /// paired with it; a 1×1 pivot whose factors have a zero (`s₁₃ = 0`),
    /// which applies it alone.
    fn after_a_pending_pivot() -> Vec<DMatrix<f64>> {
        let with = |a11: f64, a12: f64, a13: f64, a22: f64| {
            DMatrix::from_row_slice(
                4,
                4,
                &[
                    4.0, 0.5, 0.5, 0.5, //
                    0.5, a11, a12, a13, //
                    0.5, a12, a22, 1.0, //
                    0.5, a13, 1.0, 5.0,
                ],
            )
        };
        vec![
            with(0.0625, 3.0, 1.0, 0.0625),
            with(0.0625, 3.0, 1.0, 10.0),
            with(8.0, 1.0, 0.0625, 6.0),
        ]
    }

    #[test]
    fn symmetric_sweep_reports_singular_matrix() {
        let mut a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 3.0, 6.0, 9.0]);
        let mut w = SymInvWork::new(3);
        assert!(sym_neg_inverse_in_place(a.as_mut_slice(), 3, &mut w).is_none());
        let mut z = DMatrix::<f64>::zeros(2, 2);
        assert!(sym_neg_inverse_in_place(z.as_mut_slice(), 2, &mut w).is_none());
    }
}
