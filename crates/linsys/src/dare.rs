//! Discrete-time algebraic Riccati equation (DARE).
//!
//! Method:
//! 0. Exact structural decomposition into independent sub-equations, as for
//!    the CARE ([`super::decouple`], [`super::solve_care`]).
//! 1. Cross-term elimination `Ã = A − B R⁻¹ Nᵀ`, `Q̃ = Q − N R⁻¹ Nᵀ`.
//! 2. Structure-preserving doubling algorithm (E. K.-W. Chu, H.-Y. Fan,
//!    W.-W. Lin, C.-S. Wang, "Structure-preserving algorithms for periodic
//!    discrete-time algebraic Riccati equations", *Int. J. Control* 77, 2004;
//!    E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, "A structure-preserving doubling
//!    algorithm for continuous-time algebraic Riccati equations", *Linear
//!    Algebra Appl.* 396, 2005), with `A₀ = Ã`, `G₀ = B R⁻¹ Bᵀ`, `H₀ = Q̃`:
//!    `Wₖ = I + GₖHₖ`, `Aₖ₊₁ = Aₖ Wₖ⁻¹ Aₖ`, `Gₖ₊₁ = Gₖ + Aₖ Wₖ⁻¹ Gₖ Aₖᵀ`,
//!    `Hₖ₊₁ = Hₖ + Aₖᵀ Hₖ Wₖ⁻¹ Aₖ`; `Hₖ → P` quadratically with rate
//!    `ρ(A − BK)^(2ᵏ)`.
//! 3. Newton refinement (G. Hewer, "An iterative technique for the computation
//!    of the steady state gains for the discrete optimal regulator", *IEEE TAC*
//!    16, 1971) in correction form `A_clᵀ Δ A_cl − Δ + Res(P) = 0` (a Stein
//!    equation, Bartels–Stewart), while the residual keeps improving.

use nalgebra::DMatrix;

use super::care::Residual;
use super::decouple::solve_split_or_whole;
use super::dense::{GaussJordanWork, invert_in_place};
use super::error::LinalgError;
use super::lyapunov::{rel, stein_unchecked};
use super::refine::{ACCEPT_TOL, refine};
use super::solution::RiccatiSolution;
use super::validate::{
    RiccatiInputs, cholesky_spd, eliminate_cross_term, riccati_inputs, solve_lower_in_place,
    solve_lower_tr_in_place, symmetrize,
};

/// Maximum number of doubling steps (quadratic convergence: 50 steps cover
/// closed-loop spectral radii up to 1 − 1e-14).
const MAX_SDA_ITERATIONS: usize = 50;
/// Doubling stops when `‖Hₖ₊₁ − Hₖ‖_F ≤ SDA_TOL ‖Hₖ₊₁‖_F`.
const SDA_TOL: f64 = 1e-15;
/// Maximum number of Newton refinement steps.
const MAX_REFINE: usize = 10;
/// Maximum number of Newton steps in the fallback path.
const MAX_NEWTON_FALLBACK: usize = 100;

/// Solves the DARE in SciPy's `solve_discrete_are` convention
///
/// `AᵀPA − P − (AᵀPB + N)(R + BᵀPB)⁻¹(BᵀPA + Nᵀ) + Q = 0`
///
/// for the stabilizing solution `P`, and returns
/// `K = (R + BᵀPB)⁻¹ (BᵀPA + Nᵀ)` (python-control `dlqr`, `u = −K x`).
///
/// Shapes and input requirements are those of [`super::solve_care`]. The
/// reported relative residual is
/// `‖Res‖_F / (‖AᵀPA‖_F + ‖P‖_F + ‖(AᵀPB + N)(R + BᵀPB)⁻¹(BᵀPA + Nᵀ)‖_F + ‖Q‖_F)`.
///
/// A system that decouples exactly (no nonzero entry of `A`, `B`, `Q`, `R`,
/// `N` between groups of states and inputs) is solved group by group, as
/// described for [`super::solve_care`]: the symplectic pencil is then block
/// diagonal up to a permutation, so the stabilizing `P` is block diagonal;
/// the assembled solution is checked on the full equation, with the same
/// rule for falling back to the whole-equation solve.
///
/// # Errors
/// As [`super::solve_care`]; [`LinalgError::EigenvaluesOnBoundary`] refers to
/// eigenvalues of the symplectic pencil on/near the unit circle.
pub fn solve_dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, LinalgError> {
    let inp = riccati_inputs(a, b, q, r, n)?;
    solve_split_or_whole(
        a,
        b,
        &inp,
        n,
        solve_dare,
        |p| dare_residual(a, b, &inp, n, p),
        || solve_whole(a, b, &inp, n),
    )
}

/// [`solve_dare`] without the structural decomposition (tests compare with it).
#[cfg(test)]
pub(crate) fn solve_dare_whole(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, LinalgError> {
    let inp = riccati_inputs(a, b, q, r, n)?;
    solve_whole(a, b, &inp, n)
}

/// [`solve_dare`] on the equation as a whole (validated inputs, `n ≥ 1`).
fn solve_whole(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    inp: &RiccatiInputs,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, LinalgError> {
    let (at, qt, f) = eliminate_cross_term(a, b, inp, n);
    let g = &f * f.transpose();
    let (mut p, mut iterations) = match doubling(&at, &g, &qt) {
        Ok(v) => v,
        Err(_) => newton_from_detectable(a, b, inp, n, &at, &g, &qt)?,
    };
    symmetrize(&mut p);

    let best = dare_residual(a, b, inp, n, &p)?;
    let (p, best, steps) = refine(
        p,
        best,
        MAX_REFINE,
        |_, best| stein_unchecked(&(a - b * &best.k).transpose(), &best.res).ok(),
        |p| dare_residual(a, b, inp, n, p),
    );
    iterations += steps;
    if best.rel.is_nan() || best.rel > ACCEPT_TOL {
        return Err(LinalgError::NoConvergence {
            method: "DARE (structured doubling + Newton)",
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

/// Fallback when doubling fails although a stabilizing solution may exist.
///
/// Doubling needs the dual equation to be solvable too, which fails when
/// `(Q̃, Ã)` has unstable unobservable modes (e.g. `Q = 0` with unstable `A`).
/// A stabilizing starting point is then taken from the detectable problem with
/// `Q̃ + δI` (`δ = ‖Q̃‖_F`, or 1), followed by Newton–Hewer iterations on the
/// original equation, which converge monotonically to its maximal solution.
/// That solution is accepted only if it is stabilizing.
fn newton_from_detectable(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    inp: &RiccatiInputs,
    n: Option<&DMatrix<f64>>,
    at: &DMatrix<f64>,
    g: &DMatrix<f64>,
    qt: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, usize), LinalgError> {
    let dim = a.nrows();
    let qn = qt.norm();
    let delta = if qn > 0.0 { qn } else { 1.0 };
    let q_shift = qt + DMatrix::<f64>::identity(dim, dim) * delta;
    let (mut p, mut iterations) = doubling(at, g, &q_shift)?;
    let mut converged = false;
    for _ in 0..MAX_NEWTON_FALLBACK {
        let cur = dare_residual(a, b, inp, n, &p)?;
        let acl = a - b * &cur.k;
        let d = stein_unchecked(&acl.transpose(), &cur.res)?;
        p += &d;
        symmetrize(&mut p);
        iterations += 1;
        if d.norm() <= 1e-14 * p.norm() {
            converged = true;
            break;
        }
    }
    let k = dare_residual(a, b, inp, n, &p)?.k;
    let rho = (a - b * k)
        .complex_eigenvalues()
        .iter()
        .fold(0.0f64, |m, z| m.max(z.norm()));
    if !converged || rho.is_nan() || rho >= 1.0 - 1e-9 {
        return Err(LinalgError::EigenvaluesOnBoundary {
            matrix: "symplectic pencil",
            boundary: "unit circle",
        });
    }
    Ok((p, iterations))
}

/// DARE residual in the original form, and the gain.
fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    inp: &RiccatiInputs,
    n: Option<&DMatrix<f64>>,
    p: &DMatrix<f64>,
) -> Result<Residual, LinalgError> {
    let pa = p * a;
    let apa = a.transpose() * &pa;
    let pb = p * b;
    let mut s = &inp.r + b.transpose() * &pb;
    symmetrize(&mut s);
    let ls = cholesky_spd(&s, "R + BᵀPB")?;
    // Zᵀ = Lₛ⁻¹ (BᵀPA + Nᵀ); quadratic term Z Zᵀ; K = Lₛ⁻ᵀ Zᵀ.
    let mut zt = pb.transpose() * a;
    if let Some(nc) = n {
        zt += nc.transpose();
    }
    solve_lower_in_place(&ls, &mut zt);
    let quad = zt.transpose() * &zt;
    let mut k = zt;
    solve_lower_tr_in_place(&ls, &mut k);
    let mut res = &apa - p - &quad + &inp.q;
    symmetrize(&mut res);
    let den = apa.norm() + p.norm() + quad.norm() + inp.q.norm();
    Ok(Residual {
        rel: rel(res.norm(), den),
        res,
        k,
    })
}

/// Structure-preserving doubling; returns `(H_∞, iterations)`.
fn doubling(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, usize), LinalgError> {
    let n = a.nrows();
    let (mut ak, mut gk, mut hk) = (a.clone(), g.clone(), q.clone());
    let mut w = DMatrix::<f64>::zeros(n, n);
    let mut v1 = DMatrix::<f64>::zeros(n, n);
    let mut v2 = DMatrix::<f64>::zeros(n, n);
    let mut tmp = DMatrix::<f64>::zeros(n, n);
    let mut gj = GaussJordanWork::new(n);
    let a_scale = 1.0 + a.norm();
    for it in 1..=MAX_SDA_ITERATIONS {
        // W = I + G H, inverted in place.
        w.gemm(1.0, &gk, &hk, 0.0);
        for i in 0..n {
            w[(i, i)] += 1.0;
        }
        invert_in_place(w.as_mut_slice(), n, &mut gj).ok_or(
            LinalgError::EigenvaluesOnBoundary {
                matrix: "symplectic pencil",
                boundary: "unit circle",
            },
        )?;
        v1.gemm(1.0, &w, &ak, 0.0); // W⁻¹ A
        v2.gemm(1.0, &w, &gk, 0.0); // W⁻¹ G
        // H ← H + Aᵀ (H W⁻¹ A)
        tmp.gemm(1.0, &hk, &v1, 0.0);
        let mut dh = ak.transpose() * &tmp;
        symmetrize(&mut dh);
        // G ← G + A (W⁻¹ G) Aᵀ
        tmp.gemm(1.0, &ak, &v2, 0.0);
        gk.gemm(1.0, &tmp, &ak.transpose(), 1.0);
        symmetrize(&mut gk);
        // A ← A W⁻¹ A
        tmp.gemm(1.0, &ak, &v1, 0.0);
        std::mem::swap(&mut ak, &mut tmp);
        hk += &dh;
        let change = dh.norm() / hk.norm().max(f64::MIN_POSITIVE);
        if !change.is_finite() || !hk.iter().all(|v| v.is_finite()) {
            return Err(LinalgError::NotStabilizable);
        }
        // Aₖ → 0 only for a stabilizing solution; with eigenvalues of the pencil
        // on the unit circle it does not (and convergence is only linear).
        if change <= SDA_TOL && ak.norm() <= 1e-6 * a_scale {
            return Ok((hk, it));
        }
    }
    Err(LinalgError::EigenvaluesOnBoundary {
        matrix: "symplectic pencil",
        boundary: "unit circle",
    })
}
