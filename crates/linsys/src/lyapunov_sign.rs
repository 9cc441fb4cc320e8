//! A stable continuous Lyapunov equation solved by the matrix sign function,
//! to the few digits a Newton correction needs.
//!
//! For a stable `F`, `FᵀX + XF = −C` has the unique solution read off the
//! sign of the block upper triangular `Z = [[Fᵀ, C], [0, −F]]`:
//! `sign(Z) = [[−I, 2X], [0, I]]` (J. D. Roberts, "Linear model reduction
//! and solution of the algebraic Riccati equation by use of the sign
//! function", *Int. J. Control* 32, 1980; P. Benner and E. S.
//! Quintana-Ortí, "Solving stable generalized Lyapunov equations with the
//! matrix sign function", *Numer. Algorithms* 20, 1999). Newton's iteration
//! `Z ← (μZ + Z⁻¹/μ)/2` keeps the block structure, with
//! `Z⁻¹ = [[F⁻ᵀ, F⁻ᵀ C F⁻¹], [0, −F⁻¹]]`, so it runs on the `n×n` blocks:
//!
//! `Fₖ₊₁ = (μFₖ + Fₖ⁻¹/μ)/2`, `Cₖ₊₁ = (μCₖ + Fₖ⁻ᵀ Cₖ Fₖ⁻¹/μ)/2`,
//! `X = lim Cₖ/2`,
//!
//! with the Frobenius-norm scaling `μ = √(‖Fₖ⁻¹‖_F / ‖Fₖ‖_F)` (N. J.
//! Higham, *Functions of Matrices*, SIAM 2008, §5.5) until the iteration
//! settles. Each step is an inverse (Gauss–Jordan below 32 states, faer's
//! blocked LU from there) and two products (faer's), dense kernels with
//! long inner loops, where Bartels–Stewart's real Schur form is a chain of
//! 3-element reflections (at 12 states, that Schur form and the solve on
//! it had been 30 % of the whole CARE).
//!
//! The iteration converges quadratically: once the relative change of `F`
//! is `δ`, the error left in `X` is of the order of `δ²` (times the
//! equation's condition). A Newton–Kleinman correction computed to relative
//! accuracy `δ'` leaves about `δ'` of the residual it aims at (the step's
//! own `Δ G Δ` term is of the order of the residual squared), so a loose
//! stop suffices. Every solution is checked by its own residual before it
//! is returned ([`ACCEPT`]), and the Riccati refinement keeps a step only
//! if the Riccati residual falls.

use nalgebra::DMatrix;

use super::dense::{
    BLOCKED_ORDER, GaussJordanWork, faer_product, faer_product_into, inverse, invert_in_place,
};
use super::norm::frobenius;
use super::validate::symmetrize;

/// The relative change of the iterate below which a sign iteration's
/// scaling is switched off (the iteration is then in its quadratic phase):
/// this one's and the CARE's (`care.rs`).
pub(crate) const SCALING_OFF: f64 = 1e-2;

/// Whether a sign iteration whose relative change went from `last` to
/// `change` has settled: at `tol`, or once it no longer falls after having
/// reached 1e-6 (rounding). The stop of this iteration and of the CARE's.
pub(crate) fn settled(change: f64, last: f64, tol: f64) -> bool {
    change <= tol || (change >= last && last <= 1e-6)
}

/// A solution is returned only if its relative residual
/// `‖FᵀX + XF + C‖_F / ‖C‖_F` is at most this. That residual is the part of
/// the next Riccati residual a Newton correction leaves (the linear term,
/// `L(X̃) + C` for the Lyapunov operator `L`), so an accepted correction
/// lowers the Riccati residual a hundredfold at least, up to the step's
/// quadratic term `X̃ G X̃` (of the order of the residual squared). It also
/// rejects the
/// solution of another equation the iteration finds when `F` is not
/// stable (it settles on a sign with `+1`s).
const ACCEPT: f64 = 1e-2;

/// Whether `x` solves `FᵀX + XF = −C` (`x` symmetric) to [`ACCEPT`].
fn accurate(f: &DMatrix<f64>, x: &DMatrix<f64>, c: &DMatrix<f64>) -> bool {
    let ftx = faer_product(f, true, x);
    let res = &ftx + ftx.transpose() + c;
    let r = frobenius(&res);
    r.is_finite() && r <= ACCEPT * frobenius(c)
}

/// Solves `FᵀX + XF = −C` (`C` symmetric) for a stable `F` by the sign
/// iteration of the module documentation, stopping once the relative
/// change of `Fₖ` (Frobenius) is at most `tol`, or once it no longer falls
/// after having reached 1e-6 (rounding); `X` is symmetrized. `None`
/// when an iterate is singular or not finite, when the solution's residual
/// is above [`ACCEPT`] (an ill-conditioned or unstable `F`), or after
/// `max_iterations` steps (eigenvalues on or near the imaginary axis, where
/// the sign is undefined or ill-conditioned).
pub(crate) fn stable_lyapunov_by_sign(
    f: &DMatrix<f64>,
    c: &DMatrix<f64>,
    tol: f64,
    max_iterations: usize,
) -> Option<DMatrix<f64>> {
    let n = f.nrows();
    // The iterates Fₖ and Cₖ, and the loop's buffers: Fₖ⁻¹ (then Fₖ₊₁),
    // Cₖ Fₖ⁻¹ and Fₖ⁻ᵀ Cₖ Fₖ⁻¹ (then Cₖ₊₁). Below the blocked order
    // nothing is allocated in the loop (at 12 states it had allocated three
    // 12×12 matrices an iteration, fifteen a CARE solve, each beyond the
    // size glibc's thread cache keeps).
    let (mut fk, mut ck) = (f.clone(), c.clone());
    let mut fi = DMatrix::zeros(n, n);
    let mut cfi = DMatrix::zeros(n, n);
    let mut next = DMatrix::zeros(n, n);
    let mut scaling = true;
    let mut last_change = f64::INFINITY;
    let mut gj = GaussJordanWork::new(n);
    for _ in 0..max_iterations {
        // Below the blocked kernels' order, Gauss–Jordan in place (nalgebra's
        // LU-based inverse took about twice its instructions at 12 states).
        if n < BLOCKED_ORDER {
            fi.as_mut_slice().copy_from_slice(fk.as_slice());
            invert_in_place(fi.as_mut_slice(), n, &mut gj)?;
        } else {
            fi = inverse(fk.clone())?;
        }
        let mu = if scaling {
            (frobenius(&fi) / frobenius(&fk)).sqrt()
        } else {
            1.0
        };
        if !mu.is_finite() || mu == 0.0 {
            return None;
        }
        // Cₖ₊₁ = (μCₖ + Fₖ⁻ᵀ Cₖ Fₖ⁻¹/μ)/2, into the product.
        faer_product_into(&mut cfi, &ck, false, &fi);
        faer_product_into(&mut next, &fi, true, &cfi);
        average_into(next.as_mut_slice(), ck.as_slice(), mu);
        std::mem::swap(&mut ck, &mut next);
        // Fₖ₊₁ into `fi`, then the change entry by entry, in order.
        average_into(fi.as_mut_slice(), fk.as_slice(), mu);
        let (mut diff2, mut norm2) = (0.0, 0.0);
        for (new, old) in fi.as_slice().iter().zip(fk.as_slice()) {
            diff2 += (new - old) * (new - old);
            norm2 += new * new;
        }
        std::mem::swap(&mut fk, &mut fi);
        let change = (diff2 / norm2).sqrt();
        if !change.is_finite() {
            return None;
        }
        if change < SCALING_OFF {
            scaling = false;
        }
        if settled(change, last_change, tol) {
            let mut x = ck * 0.5;
            symmetrize(&mut x);
            return accurate(f, &x, c).then_some(x);
        }
        last_change = change;
    }
    None
}

/// `y ← (μx + y/μ)/2` entry by entry, for an iterate `x` and its
/// transformed inverse `y` (a slice loop, which the compiler vectorizes,
/// divisions included; through nalgebra's `zip_apply` it had been one
/// entry at a time).
fn average_into(y: &mut [f64], x: &[f64], mu: f64) {
    for (y, x) in y.iter_mut().zip(x) {
        *y = (*x * mu + *y / mu) * 0.5;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lyapunov::solve_continuous_lyapunov;

    /// A stable matrix with a spread spectrum, real and complex pairs.
    fn stable(n: usize, seed: u64) -> DMatrix<f64> {
        let m = crate::test_matrices::xorshift_matrix(n, n, seed);
        let shift = m
            .clone()
            .complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::MIN, f64::max);
        m - DMatrix::identity(n, n) * (shift + 0.3)
    }

    #[test]
    fn agrees_with_bartels_stewart_to_the_tolerance_asked_for() {
        for (n, seed) in [(1, 3), (4, 5), (12, 7), (40, 9)] {
            let f = stable(n, seed);
            let c = crate::test_matrices::xorshift_matrix(n, n, seed + 1);
            let c = &c * c.transpose();
            // Bartels–Stewart in SciPy's convention A X + X Aᵀ = Q, A = Fᵀ, Q = −C.
            let (want, _) = solve_continuous_lyapunov(&f.transpose(), &(-&c)).unwrap();
            for (tol, within) in [(1e-2, 1e-3), (1e-3, 1e-5), (1e-8, 1e-12)] {
                let got = stable_lyapunov_by_sign(&f, &c, tol, 100).unwrap();
                let err = (&got - &want).norm() / want.norm();
                assert!(
                    err <= within,
                    "n = {n}, tol = {tol}: relative error {err:.1e}"
                );
            }
        }
    }

    #[test]
    fn refuses_an_unstable_or_marginal_matrix() {
        // Eigenvalues ±i: the sign is undefined, the iteration never settles.
        let rotation = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        assert!(stable_lyapunov_by_sign(&rotation, &DMatrix::identity(2, 2), 1e-3, 60).is_none());
        // Unstable (eigenvalues 1 and −2): the iteration settles on diag(1, −1).
        let unstable = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, -2.0]);
        assert!(stable_lyapunov_by_sign(&unstable, &DMatrix::identity(2, 2), 1e-3, 60).is_none());
        // Singular: no inverse.
        let zero = DMatrix::zeros(3, 3);
        assert!(stable_lyapunov_by_sign(&zero, &DMatrix::identity(3, 3), 1e-3, 60).is_none());
    }
}
