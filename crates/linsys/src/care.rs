//! Continuous-time algebraic Riccati equation (CARE).
//!
//! Method:
//! 0. Exact structural decomposition ([`super::decouple`]): if no nonzero
//!    entry of `A`, `B`, `Q`, `R`, `N` links one group of states and inputs to
//!    the rest, the equation splits into independent sub-equations, each
//!    solved by the steps below on its own indices (see [`solve_care`]).
//! 1. The cross term `N` is eliminated by the standard substitution
//!    `Ã = A − B R⁻¹ Nᵀ`, `Q̃ = Q − N R⁻¹ Nᵀ` (same solution `P`).
//! 2. The stabilizing solution is obtained from the matrix sign function of the
//!    Hamiltonian `H = [[Ã, −G], [−Q̃, −Ãᵀ]]`, `G = B R⁻¹ Bᵀ`, computed by the
//!    Newton iteration `Hₖ₊₁ = (cₖ Hₖ + (cₖ Hₖ)⁻¹)/2` with determinant scaling
//!    `cₖ = |det Hₖ|^(−1/2n)` (J. D. Roberts, "Linear model reduction and
//!    solution of the algebraic Riccati equation by use of the sign function",
//!    *Int. J. Control* 32, 1980 (report 1971); R. Byers, "Solving the algebraic
//!    Riccati equation with the matrix sign function", *Linear Algebra Appl.*
//!    85, 1987). Following Byers, the iteration runs on the symmetric matrix
//!    `W = J H`, `J = [[0, I], [−I, 0]]`: `Wₖ₊₁ = (c Wₖ + c⁻¹ J Wₖ⁻¹ J)/2`, which
//!    keeps the Hamiltonian structure exact. `W` is symmetric indefinite, so
//!    its inverse is computed by a symmetric Gauss–Jordan sweep with
//!    Bunch–Kaufman pivoting on one triangle (`n³` flops for order `n`, half
//!    of Gauss–Jordan with partial pivoting), and `ln|det|` is accumulated
//!    from its pivots, so the scale never overflows. The iteration keeps
//!    the upper triangle of `W` only (the sweep reads nothing else) and
//!    mirrors it once it has converged.
//! 3. `P` solves `(W + J) [I; P] = 0` (the stable invariant subspace is the
//!    kernel of `sign(H) + I`). First by its second block row alone,
//!    `W₂₂ P = I − W₂₁` with the symmetric `W₂₂ = −sign(H)₁₂` (Cholesky of
//!    `±W₂₂`, `n×n`, when it is definite); if that is not possible or its
//!    relative residual is above 1e-10 (from there step 4 reaches rounding
//!    level either way), by Householder QR least squares on the whole
//!    overdetermined consistent `2n×n` system, keeping the better of the two.
//!    `P` is then symmetrized.
//! 4. If the relative residual is not yet at rounding level, Newton–Kleinman
//!    steps (D. L. Kleinman, "On an iterative technique for Riccati equation
//!    computations", *IEEE TAC* 13, 1968) in correction form
//!    `(Ã − G P)ᵀ Δ + Δ (Ã − G P) = −Res(P)` are applied while the residual
//!    keeps improving. Each is a Lyapunov solve by the sign function of the
//!    closed loop, stopped at the few digits a correction needs and checked
//!    by its own residual ([`super::lyapunov_sign`]), or by Bartels–Stewart
//!    where that check fails.
//!
//! Before the sign iteration the problem is scaled, `P = s Y` with
//! `s = √(‖Q̃‖/‖G‖)`, so that the `G` and `Q̃` blocks of the Hamiltonian have
//! equal norm.

use nalgebra::DMatrix;

use super::decouple::solve_split_or_whole;
use super::dense::{SymInvWork, mirror_upper, sym_neg_inverse_in_place};
use super::error::LinalgError;
use super::lyapunov::{lyap_unchecked, rel};
use super::lyapunov_sign::{SCALING_OFF, settled, stable_lyapunov_by_sign};
use super::norm::frobenius;
use super::refine::{ACCEPT_TOL, refine};
use super::solution::RiccatiSolution;
use super::validate::{
    RiccatiInputs, cholesky_lower, eliminate_cross_term, riccati_inputs, solve_lower_in_place,
    solve_lower_tr_in_place, symmetrize,
};

/// The Lyapunov solves of the Newton–Kleinman steps stop once their sign
/// iteration changes by at most this (relative): the correction is then
/// accurate to about its square, 1e-4, and the step removes all but that
/// fraction of the residual it aims at. (1e-3, one more iteration, ended
/// with the same residuals on the 256 solvable of 270 random CAREs of 1–40
/// states.)
const CORRECTION_TOL: f64 = 1e-2;
/// At most this many sign iterations per correction (with the scaling, a
/// stable closed loop takes 5–10; more means eigenvalues near the
/// imaginary axis, and Bartels–Stewart takes over).
const MAX_CORRECTION_ITERATIONS: usize = 30;

/// A `P` from the fast block solve whose relative residual is at most this
/// is kept without the least-squares solve: from there one or two
/// Newton–Kleinman steps reach the rounding floor, which depends on the
/// equation, not on the start (a dense 12-state CARE: 6.7e-14 → 5.5e-16 in
/// one step). Above it the least-squares solve is tried as well, and the
/// better start kept.
const FAST_ENOUGH: f64 = 1e-10;

/// Maximum number of sign-function iterations.
const MAX_SIGN_ITERATIONS: usize = 100;
/// The sign iteration stops once the relative change `‖Wₖ₊₁ − Wₖ‖_F/‖Wₖ₊₁‖_F`
/// is below this value (quadratic convergence: the next error would be ~1e-20).
const SIGN_TOL: f64 = 1e-10;
/// Maximum number of Newton–Kleinman refinement steps.
const MAX_REFINE: usize = 10;

/// Solves the CARE in SciPy's `solve_continuous_are` convention
///
/// `AᵀP + PA − (PB + N) R⁻¹ (BᵀP + Nᵀ) + Q = 0`
///
/// for the stabilizing solution `P`, and returns the gain
/// `K = R⁻¹ (BᵀP + Nᵀ)` (python-control `lqr`, `u = −K x`).
///
/// Shapes: `A` n×n, `B` n×m, `Q` n×n symmetric PSD, `R` m×m symmetric PD,
/// `N` n×m (then `[[Q N];[Nᵀ R]]` must be PSD). Symmetry is checked with a
/// relative tolerance of 1e-10 and the symmetric parts are used.
///
/// The reported relative residual is
/// `‖Res‖_F / (‖Q‖_F + ‖AᵀP‖_F + ‖PA‖_F + ‖(PB + N) R⁻¹ (BᵀP + Nᵀ)‖_F)`
/// with `Res` the left-hand side above. See the module documentation for the
/// method (sign function + Newton–Kleinman refinement).
///
/// # Decoupled systems
/// The states and inputs are first split into the connected components of
/// the graph whose edges are the entries of `A`, `B`, `Q`, `R` and `N` that
/// are not exactly zero (no threshold). With no coupling between components
/// the Hamiltonian is block diagonal up to a permutation, so its stable
/// invariant subspace, hence the stabilizing `P`, is block diagonal too, with
/// the stabilizing solutions of the sub-equations as blocks: the split is
/// exact. When there are two or more components with states, each
/// sub-equation is solved on its own indices, `P` is assembled, and `K` and
/// the relative residual above are computed from the full matrices. That
/// solution is returned if its residual is at rounding level (≤ 1e-14, where
/// the whole-equation path stops refining); otherwise the equation is also
/// solved as a whole and the solution with the smaller residual is returned.
/// [`RiccatiSolution::blocks`] tells which path was taken. The paper's
/// 12-state hover model splits into its four channels (z; x–θ; y–φ; ψ).
///
/// # Errors
/// [`LinalgError::ShapeMismatch`], [`LinalgError::NonFinite`],
/// [`LinalgError::NotSymmetric`], [`LinalgError::NotPositiveDefinite`] (R),
/// [`LinalgError::NotPositiveSemidefinite`] (Q or `[[Q N];[Nᵀ R]]`),
/// [`LinalgError::EigenvaluesOnBoundary`] (Hamiltonian eigenvalues on/near the
/// imaginary axis), [`LinalgError::NotStabilizable`],
/// [`LinalgError::NoConvergence`] (final residual above 1e-8).
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, LinalgError> {
    let inp = riccati_inputs(a, b, q, r, n)?;
    let mut sol = solve_split_or_whole(
        a,
        b,
        &inp,
        n,
        solve_care,
        |p| Ok(care_residual(a, b, &inp, n, p)),
        || solve_whole(a, b, &inp, n),
    )?;
    sol.residual = independent_residual(a, b, &inp, n, &sol.p, sol.residual);
    Ok(sol)
}

/// The reported relative residual of `p` (see [`solve_care`]), computed
/// independently of the solver: from the returned `P` directly, with
/// `R⁻¹ (BᵀP + Nᵀ)` from a fresh LU solve on `R` rather than through the
/// Cholesky factor the solver iterated with. Measured through that same
/// rounded factor, the residual understates the error of `P` on an
/// ill-conditioned `R` (CAREX 2.2, `R = [[1+ε, 1], [1, 1]]`, ε = 1e-8:
/// 2.3e-13 through the factor, 6.3e-10 here, 5.6e-10 in exact arithmetic).
fn independent_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    inp: &RiccatiInputs,
    n: Option<&DMatrix<f64>>,
    p: &DMatrix<f64>,
    solver: f64,
) -> f64 {
    if inp.n == 0 || inp.m == 0 {
        // nothing to invert (a block without inputs or states)
        return solver;
    }
    let pa = p * a;
    let mut bt_p = b.transpose() * p;
    if let Some(nc) = n {
        bt_p += nc.transpose();
    }
    let Some(gain) = inp.r.clone().lu().solve(&bt_p) else {
        return f64::NAN;
    };
    let quad = bt_p.transpose() * gain;
    relative_residual(pa, &quad, &inp.q, false).0
}

/// [`solve_care`] without the structural decomposition (tests compare with it).
#[cfg(test)]
pub(crate) fn solve_care_whole(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, LinalgError> {
    let inp = riccati_inputs(a, b, q, r, n)?;
    let mut sol = solve_whole(a, b, &inp, n)?;
    sol.residual = independent_residual(a, b, &inp, n, &sol.p, sol.residual);
    Ok(sol)
}

/// [`solve_care`] on the equation as a whole (validated inputs, `n ≥ 1`).
fn solve_whole(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    inp: &RiccatiInputs,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, LinalgError> {
    let dim = inp.n;
    let (at, qt, f) = eliminate_cross_term(a, b, inp, n);
    let g = &f * f.transpose();

    let (gn, qn) = (frobenius(&g), frobenius(&qt));
    let s = if gn > 0.0 && qn > 0.0 {
        (qn / gn).sqrt()
    } else {
        1.0
    };
    let (w, mut iterations) = sign_function_solution(&at, &g, &qt, s)?;
    let to_p = |y: DMatrix<f64>| {
        let mut p = y * s;
        symmetrize(&mut p);
        p
    };
    // Fast n×n solve for P; the 2n×n least-squares solve when that is not
    // possible or not accurate enough for the Newton–Kleinman steps to take
    // it to rounding level.
    let fast = y_from_block(&w, dim).map(|y| {
        let p = to_p(y);
        let r = care_residual(a, b, inp, n, &p);
        (p, r)
    });
    let (p, best) = match fast {
        Some((p, r)) if r.rel <= FAST_ENOUGH => (p, r),
        fast => {
            let p = to_p(y_least_squares(&w, dim)?);
            let r = care_residual(a, b, inp, n, &p);
            match fast {
                Some((pf, rf)) if rf.rel < r.rel => (pf, rf),
                _ => (p, r),
            }
        }
    };
    if !best.rel.is_finite() {
        return Err(LinalgError::NotStabilizable);
    }
    // Each Newton–Kleinman step solves `Acᵀ Δ + Δ Ac = −Res(P)` with the
    // closed loop `Ac = Ã − G P` of the current P: by the sign function, to
    // the accuracy a correction needs (`lyapunov_sign`), or, where that
    // does not settle on a stable Ac (a P still far from the solution), by
    // Bartels–Stewart.
    let (p, best, steps) = refine(
        p,
        best,
        MAX_REFINE,
        |p, best| {
            let ac = &*at - &g * p;
            stable_lyapunov_by_sign(&ac, &best.res, CORRECTION_TOL, MAX_CORRECTION_ITERATIONS)
                .or_else(|| lyap_unchecked(&ac.transpose(), &(-&best.res)).ok())
        },
        |p| Ok(care_residual(a, b, inp, n, p)),
    );
    iterations += steps;
    if best.rel.is_nan() || best.rel > ACCEPT_TOL {
        return Err(LinalgError::NoConvergence {
            method: "CARE (sign function + Newton–Kleinman)",
            iterations,
            residual: best.rel,
        });
    }
    Ok(RiccatiSolution {
        p,
        k: best.k,
        residual: best.rel,
        iterations,
        blocks: 1,
    })
}

pub(crate) struct Residual {
    /// Relative residual.
    pub rel: f64,
    /// Residual matrix.
    pub res: DMatrix<f64>,
    /// Gain for this `P`.
    pub k: DMatrix<f64>,
}

/// CARE residual in the original (`A, B, Q, R, N`) form, and the gain.
fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    inp: &RiccatiInputs,
    n: Option<&DMatrix<f64>>,
    p: &DMatrix<f64>,
) -> Residual {
    let pa = p * a;
    // Zᵀ = L⁻¹ (BᵀP + Nᵀ), so (PB + N) R⁻¹ (BᵀP + Nᵀ) = Z Zᵀ and K = L⁻ᵀ Zᵀ.
    let mut zt = b.transpose() * p;
    if let Some(nc) = n {
        zt += nc.transpose();
    }
    solve_lower_in_place(&inp.r_chol, &mut zt);
    let quad = zt.transpose() * &zt;
    let mut k = zt;
    solve_lower_tr_in_place(&inp.r_chol, &mut k);
    let (rel, res) = relative_residual(pa, &quad, &inp.q, true);
    Residual { rel, res, k }
}

/// The relative residual `‖Res‖_F / (‖Q‖_F + 2‖PA‖_F + ‖quad‖_F)` (see
/// [`solve_care`]) and the residual `Res` itself ([`riccati_sum`]), from
/// `PA`, the quadratic term and `Q`; the solver's residual and the
/// independent one differ only in how they form `quad`.
fn relative_residual(
    pa: DMatrix<f64>,
    quad: &DMatrix<f64>,
    q: &DMatrix<f64>,
    symmetrize: bool,
) -> (f64, DMatrix<f64>) {
    let den = frobenius(q) + 2.0 * frobenius(&pa) + frobenius(quad);
    let res = riccati_sum(pa, quad, q, symmetrize);
    (rel(frobenius(&res), den), res)
}

/// The Riccati residual `PA + (PA)ᵀ − quad + Q` from `PA`, the quadratic
/// term and `Q`, in the place of `PA`, entry by entry in that order: the
/// bits of nalgebra's `&pa + pa.transpose() - &quad + q` (and, with
/// `symmetrize`, of [`symmetrize`] on it), without its transposed copy
/// and intermediate matrices. Entries `(i, j)` and `(j, i)` are done
/// together, since each reads both entries of `PA`.
fn riccati_sum(
    mut pa: DMatrix<f64>,
    quad: &DMatrix<f64>,
    q: &DMatrix<f64>,
    symmetrize: bool,
) -> DMatrix<f64> {
    let n = pa.nrows();
    debug_assert!(pa.is_square() && quad.shape() == pa.shape() && q.shape() == pa.shape());
    let (res, quad, q) = (pa.as_mut_slice(), quad.as_slice(), q.as_slice());
    for j in 0..n {
        for i in 0..=j {
            let (ij, ji) = (i + j * n, j + i * n);
            let (x, y) = (res[ij], res[ji]);
            let upper = ((x + y) - quad[ij]) + q[ij];
            let lower = ((y + x) - quad[ji]) + q[ji];
            if symmetrize && i != j {
                let v = 0.5 * (upper + lower);
                (res[ij], res[ji]) = (v, v);
            } else {
                (res[ij], res[ji]) = (upper, lower);
            }
        }
    }
    pa
}

/// Matrix sign function in Byers' symmetric form: returns `W ≈ J sign(H)` for
/// the Hamiltonian of `ÃᵀY + YÃ − Y (sG) Y + Q̃/s = 0`, and the number of
/// iterations.
fn sign_function_solution(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    s: f64,
) -> Result<(DMatrix<f64>, usize), LinalgError> {
    let n = a.nrows();
    let n2 = 2 * n;
    // W = J H = [[−Q, −Aᵀ], [−A, G]] (symmetric), with the scaled G and Q.
    let mut w = DMatrix::<f64>::zeros(n2, n2);
    for j in 0..n {
        for i in 0..n {
            w[(i, j)] = -q[(i, j)] / s;
            w[(i, j + n)] = -a[(j, i)];
            w[(i + n, j)] = -a[(i, j)];
            w[(i + n, j + n)] = g[(i, j)] * s;
        }
    }
    // `G = F Fᵀ` from a matrix product need not be symmetric to the last bit.
    symmetrize(&mut w);
    let mut ninv = w.clone();
    let mut row = vec![0.0; n];
    let mut work = SymInvWork::new(n2);
    let mut scaling = true;
    let mut iterations = 0;
    let mut last_change = f64::INFINITY;
    loop {
        if iterations >= MAX_SIGN_ITERATIONS {
            return Err(LinalgError::EigenvaluesOnBoundary {
                matrix: "Hamiltonian matrix",
                boundary: "imaginary axis",
            });
        }
        iterations += 1;
        ninv.as_mut_slice().copy_from_slice(w.as_slice());
        // ninv = N = −W⁻¹.
        let logdet = sym_neg_inverse_in_place(ninv.as_mut_slice(), n2, &mut work).ok_or(
            LinalgError::EigenvaluesOnBoundary {
                matrix: "Hamiltonian matrix",
                boundary: "imaginary axis",
            },
        )?;
        let c = if scaling {
            (-logdet / n2 as f64).exp()
        } else {
            1.0
        };
        let (hc, hic) = (0.5 * c, 0.5 / c);
        let (diff2, norm2) = sign_step(w.as_mut_slice(), ninv.as_slice(), &mut row, n, hc, hic);
        let change = (diff2 / norm2).sqrt();
        if !change.is_finite() {
            return Err(LinalgError::EigenvaluesOnBoundary {
                matrix: "Hamiltonian matrix",
                boundary: "imaginary axis",
            });
        }
        if change < SCALING_OFF {
            scaling = false;
        }
        if settled(change, last_change, SIGN_TOL) {
            break;
        }
        last_change = change;
    }
    // The steps kept the upper triangle only.
    mirror_upper(w.as_mut_slice(), n2);
    Ok((w, iterations))
}

/// `Y` from the converged `W ≈ J sign(H)` by the `n×n` block row
/// `W₂₂ Y = I − W₂₁` of `(W + J) [I; Y] = 0` (`W₂₂ = −sign(H)₁₂` is symmetric
/// and usually definite), by Cholesky of `±W₂₂`. `None` when `±W₂₂` is not
/// numerically definite (Cholesky pivot ratio below 1e-7, i.e. a condition
/// number above ~1e14); the caller then uses [`y_least_squares`].
fn y_from_block(w: &DMatrix<f64>, n: usize) -> Option<DMatrix<f64>> {
    let sgn = if w[(n, n)] >= 0.0 { 1.0 } else { -1.0 };
    let w22 = scaled_block(w, n, n, sgn);
    let l = cholesky_lower(w22, 0.0)?;
    let diag = l.diagonal();
    let (lmin, lmax) = (diag.min(), diag.max());
    if lmin.is_nan() || lmin <= 1e-7 * lmax {
        return None;
    }
    let mut y = scaled_block(w, n, 0, -sgn);
    for i in 0..n {
        y[(i, i)] += sgn;
    }
    solve_lower_in_place(&l, &mut y);
    solve_lower_tr_in_place(&l, &mut y);
    Some(y)
}

/// The `n×n` block of `w` from row `n` and column `col`, times `factor`,
/// column by column on the slices (nalgebra's `view * factor` built it
/// through an iterator, about 30 instructions an entry).
fn scaled_block(w: &DMatrix<f64>, n: usize, col: usize, factor: f64) -> DMatrix<f64> {
    let rows = w.nrows();
    let mut out = DMatrix::zeros(n, n);
    if n == 0 {
        return out;
    }
    let columns = w.as_slice()[col * rows..].chunks_exact(rows);
    for (dst, src) in out.as_mut_slice().chunks_exact_mut(n).zip(columns) {
        for (d, s) in dst.iter_mut().zip(&src[n..2 * n]) {
            *d = s * factor;
        }
    }
    out
}

/// `Y` from `(W + J) [I; Y] = 0`, i.e. the consistent overdetermined system
/// `[W₁₂ + I; W₂₂] Y = −[W₁₁; W₂₁ − I]`, by Householder QR least squares.
fn y_least_squares(w: &DMatrix<f64>, n: usize) -> Result<DMatrix<f64>, LinalgError> {
    let mut lhs = w.columns(n, n).into_owned();
    let mut rhs = -w.columns(0, n).into_owned();
    for i in 0..n {
        lhs[(i, i)] += 1.0;
        rhs[(i + n, i)] += 1.0;
    }
    let qr = lhs.qr();
    qr.q_tr_mul(&mut rhs);
    let r = qr.r();
    let rmax = r.diagonal().amax();
    let rmin = r
        .diagonal()
        .iter()
        .fold(f64::INFINITY, |m, v| m.min(v.abs()));
    if rmin.is_nan() || rmin <= 1e-13 * rmax {
        return Err(LinalgError::NotStabilizable);
    }
    r.solve_upper_triangular(&rhs.rows(0, n))
        .ok_or(LinalgError::NotStabilizable)
}

/// One step of the sign iteration on the upper triangle of the
/// column-major `2n×2n` `ws`, given `N = −W⁻¹` in the upper triangle of
/// `vs` (`row`: scratch of `n`):
/// `W ← (c W + c⁻¹ J W⁻¹ J)/2` with
/// `J W⁻¹ J = −J N J = [[N₂₂, −N₂₁], [−N₁₂, N₁₁]]`, column by column
/// (`hc = c/2`, `hic = 1/(2c)`). `W` and `N` are exactly symmetric, hence
/// so is the update: the lower triangle of `ws` is left as it was (the
/// sweep reads only the upper one; the caller mirrors `W` at the end).
/// Returns `(‖ΔW‖², ‖W_new‖²)` (Frobenius, for the relative change), the
/// entries above the diagonal counted twice. Compiled for AVX2 where the
/// CPU has it (no fused multiply-adds: the same bits).
fn sign_step(
    ws: &mut [f64],
    vs: &[f64],
    row: &mut [f64],
    n: usize,
    hc: f64,
    hic: f64,
) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, the only feature the function enables.
        return unsafe { sign_step_avx2(ws, vs, row, n, hc, hic) };
    }
    sign_step_body(ws, vs, row, n, hc, hic)
}

/// [`sign_step_body`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sign_step_avx2(
    ws: &mut [f64],
    vs: &[f64],
    row: &mut [f64],
    n: usize,
    hc: f64,
    hic: f64,
) -> (f64, f64) {
    sign_step_body(ws, vs, row, n, hc, hic)
}

/// The step of [`sign_step`], inlined into each instruction-set variant.
/// Column `j < n` (block `W₁₁`) takes rows `0..=j` of `N₂₂`'s column `j`;
/// column `j ≥ n` takes `−N₂₁`'s column `j − n`, which is row `j − n` of
/// `N₁₂` (gathered into `row`), for its rows `0..n` (`W₁₂`), and rows
/// `0..=j − n` of `N₁₁`'s column `j − n` for the rest (`W₂₂`).
#[inline(always)]
fn sign_step_body(
    ws: &mut [f64],
    vs: &[f64],
    row: &mut [f64],
    n: usize,
    hc: f64,
    hic: f64,
) -> (f64, f64) {
    let n2 = 2 * n;
    // Entries above the diagonal, and on it.
    let (mut off, mut diag) = (Sums::default(), Sums::default());
    for (j, col) in ws.chunks_exact_mut(n2).enumerate() {
        // The diagonal entry of W and the entry of N it takes.
        let (w_diag, n_diag) = if j < n {
            let v = &vs[(j + n) * n2 + n..];
            let (above, w_diag) = col[..=j].split_at_mut(j);
            off.combine(above, v, hc, hic);
            (w_diag, &v[j..=j])
        } else {
            let jj = j - n;
            let (top, bot) = col.split_at_mut(n);
            for (r, ncol) in row.iter_mut().zip(vs[n * n2..].chunks_exact(n2)) {
                *r = ncol[jj];
            }
            off.combine(top, row, hc, -hic);
            let v = &vs[jj * n2..];
            let (above, w_diag) = bot[..=jj].split_at_mut(jj);
            off.combine(above, v, hc, hic);
            (w_diag, &v[jj..=jj])
        };
        diag.combine(w_diag, n_diag, hc, hic);
    }
    (
        2.0 * off.change() + diag.change(),
        2.0 * off.norm() + diag.norm(),
    )
}

/// Sums of squares of the changes and of the new entries over four lanes
/// (entry `4i + l` of a run into lane `l`, the last `len mod 4` into lane
/// 0): the partial sums break the floating-point dependency chain.
#[derive(Default)]
struct Sums {
    d: [f64; 4],
    s: [f64; 4],
}

impl Sums {
    /// `x ← α x + β v` elementwise (over `x`, with the first `x.len()`
    /// entries of `v`), adding the squares of the changes and of the new
    /// entries.
    #[inline(always)]
    fn combine(&mut self, x: &mut [f64], v: &[f64], alpha: f64, beta: f64) {
        let v = &v[..x.len()];
        let mut xc = x.chunks_exact_mut(4);
        let mut vc = v.chunks_exact(4);
        for (xs, vs) in (&mut xc).zip(&mut vc) {
            for l in 0..4 {
                let new = alpha * xs[l] + beta * vs[l];
                let d = new - xs[l];
                self.d[l] += d * d;
                self.s[l] += new * new;
                xs[l] = new;
            }
        }
        for (xi, vi) in xc.into_remainder().iter_mut().zip(vc.remainder()) {
            let new = alpha * *xi + beta * vi;
            let d = new - *xi;
            self.d[0] += d * d;
            self.s[0] += new * new;
            *xi = new;
        }
    }

    fn change(&self) -> f64 {
        (self.d[0] + self.d[1]) + (self.d[2] + self.d[3])
    }

    fn norm(&self) -> f64 {
        (self.s[0] + self.s[1]) + (self.s[2] + self.s[3])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_matrices::{same_bits, xorshift_matrix};

    #[test]
    fn riccati_sum_has_the_bits_of_nalgebras_expression() {
        for (n, seed) in [(0, 1), (1, 2), (2, 3), (5, 4), (12, 5), (31, 6)] {
            let pa = xorshift_matrix(n, n, seed) * 1e3;
            let quad = xorshift_matrix(n, n, seed + 20);
            let quad = &quad * quad.transpose();
            let q = xorshift_matrix(n, n, seed + 40) * 1e-3;
            let want = &pa + pa.transpose() - &quad + &q;
            assert!(
                same_bits(&riccati_sum(pa.clone(), &quad, &q, false), &want),
                "n = {n}"
            );
            let mut want = want;
            symmetrize(&mut want);
            assert!(
                same_bits(&riccati_sum(pa, &quad, &q, true), &want),
                "n = {n}, symmetrized"
            );
        }
    }
}
