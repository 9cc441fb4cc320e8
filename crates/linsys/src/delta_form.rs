//! The delta form `D(T) = φ₁(A T) A_cl` of one continuous loop, for every
//! period of a sampled-data scan, in a basis where it is cheap.
//!
//! A continuous loop `ẋ = A x + B u`, `u = −K x` run through a zero-order
//! hold at period `T` is `x[k+1] = (I + T D(T)) x[k]` with
//! `D(T) = φ₁(A T) A_cl`, `A_cl = A − B K` (see [`super::phi1`]). A scan
//! over periods needs `D(T)` at a hundred periods, each a dense `φ₁` (a
//! dozen `n×n` products at the longer periods) and one more product.
//!
//! Any orthogonal change of basis `x = U z` gives `Uᵀ D(T) U =
//! φ₁(Uᵀ A U · T) · Uᵀ A_cl U`: the same eigenvalues, and the same
//! Lyapunov certificates (`Uᵀ X U` for `X`, congruent, so
//! [`super::StabilityCertificate`] built on `Uᵀ A_cl U` proves exactly
//! what it proves on `A_cl`, up to rounding). From [`SCHUR_BASIS_STATES`]
//! states on, the form takes `U` from the real Schur form `A = U R Uᵀ`
//! (once, [`super::schur::real_schur`]): `R` is upper quasi-triangular, and
//! so is every power and polynomial of it, so `φ₁(R T)` costs products of
//! quasi-triangular matrices (a sixth of the dense flops,
//! [`super::quasi_triangular`]) and `φ₁(R T) · Uᵀ A_cl U` half a dense
//! product. Below it, or when the Schur iteration does not converge, the
//! form stays in the given basis with dense products — which leaves the
//! scans of the small loops quadlab reports (the 12-state quadrotor, its
//! loops with motor lag and delay) the same bits as before.

use nalgebra::DMatrix;

use super::dense::product;
use super::error::LinalgError;
use super::phi1::{phi1, phi1_with};
use super::quasi_triangular::BlockPattern;
use super::schur::real_schur;

/// Systems with at least this many states are scanned in the Schur basis
/// of `A` (see the module documentation). The same order as the other
/// dense thresholds ([`super::phi1::PATERSON_STOCKMEYER_ORDER`],
/// [`super::margins::SHARED_SCHUR_STATES`]).
pub const SCHUR_BASIS_STATES: usize = 32;

/// `D(T) = φ₁(A T) A_cl` of one loop at any period, in the basis chosen
/// once by [`DeltaForm::new`].
#[derive(Debug, Clone)]
pub struct DeltaForm {
    /// `A` in the form's basis (`R`, quasi-triangular, in the Schur basis).
    a: DMatrix<f64>,
    /// `A_cl` in the form's basis.
    a_cl: DMatrix<f64>,
    /// The blocks of `R` in the Schur basis; `None` in the given basis.
    schur: Option<BlockPattern>,
}

impl DeltaForm {
    /// The delta form of the loop with open-loop matrix `a` and closed-loop
    /// matrix `a_cl` (both `n×n` and finite: the caller checks).
    pub fn new(a: &DMatrix<f64>, a_cl: &DMatrix<f64>) -> Self {
        let n = a.nrows();
        let given = || Self {
            a: a.clone(),
            a_cl: a_cl.clone(),
            schur: None,
        };
        if n < SCHUR_BASIS_STATES {
            return given();
        }
        let Some((u, r)) = real_schur(a.clone(), f64::EPSILON, 30 * n.max(10)) else {
            return given();
        };
        let Some(pattern) = BlockPattern::of(&r) else {
            return given();
        };
        Self {
            a_cl: product(&u.transpose(), &product(a_cl, &u)),
            a: r,
            schur: Some(pattern),
        }
    }

    /// `A_cl` in the form's basis: build the stability certificate on this
    /// matrix, so that it lives in the same basis as [`DeltaForm::at`].
    pub fn loop_matrix(&self) -> &DMatrix<f64> {
        &self.a_cl
    }

    /// `D(T)` at period `t` in the form's basis (similar to `φ₁(A T) A_cl`
    /// by the form's orthogonal `U`).
    ///
    /// # Errors
    /// As [`phi1`] (a `φ₁(A T)` that overflows).
    pub fn at(&self, t: f64) -> Result<DMatrix<f64>, LinalgError> {
        let m = &self.a * t;
        match &self.schur {
            None => Ok(phi1(&m)? * &self.a_cl),
            Some(pattern) => {
                let f = phi1_with(&m, &|x, y| pattern.product(x, y))?;
                Ok(pattern.left_product(&f, &self.a_cl))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_matrices::xorshift_matrix;

    /// A dense random loop (`A` with complex pairs, `A_cl = A − B K` for a
    /// random `B K`).
    fn random_loop(n: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>) {
        let a = xorshift_matrix(n, n, seed) * (3.0 / (n as f64).sqrt());
        let bk = xorshift_matrix(n, 3, seed + 1) * xorshift_matrix(3, n, seed + 2);
        let a_cl = &a - bk;
        (a, a_cl)
    }

    fn spectral_radius(m: &DMatrix<f64>) -> f64 {
        crate::eigenvalues(m.clone())
            .unwrap()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// In the Schur basis, `U D̃ Uᵀ` is the dense `φ₁(A T) A_cl` to
    /// rounding, at short and long periods (no doubling, many); below the
    /// threshold the form is the dense product to the bit.
    #[test]
    fn schur_basis_is_the_dense_delta_form() {
        for n in [SCHUR_BASIS_STATES, 61] {
            let (a, a_cl) = random_loop(n, n as u64);
            let form = DeltaForm::new(&a, &a_cl);
            assert!(form.schur.is_some(), "n = {n}");
            let (u, _) = real_schur(a.clone(), f64::EPSILON, 30 * n).unwrap();
            for t in [1e-6, 1e-3, 0.1, 2.0] {
                let dense = phi1(&(&a * t)).unwrap() * &a_cl;
                let back = &u * form.at(t).unwrap() * u.transpose();
                let err = (&back - &dense).amax() / dense.amax();
                assert!(err <= 1e-12, "n = {n}, T = {t}: {err:e}");
                // The same spectral radius of I + T D.
                let id = DMatrix::<f64>::identity(n, n);
                let rho_dense = spectral_radius(&(&id + &dense * t));
                let rho_form = spectral_radius(&(&id + form.at(t).unwrap() * t));
                assert!((rho_form - rho_dense).abs() <= 1e-12 * rho_dense, "T = {t}");
            }
        }
        let (a, a_cl) = random_loop(SCHUR_BASIS_STATES - 1, 7);
        let form = DeltaForm::new(&a, &a_cl);
        assert!(form.schur.is_none());
        assert_eq!(form.loop_matrix(), &a_cl);
        assert_eq!(form.at(0.01).unwrap(), phi1(&(&a * 0.01)).unwrap() * &a_cl);
    }

    #[test]
    fn overflow_is_an_error() {
        let (a, a_cl) = random_loop(40, 3);
        let form = DeltaForm::new(&(&a + DMatrix::identity(40, 40) * 5.0), &a_cl);
        assert!(form.schur.is_some());
        assert!(form.at(1e3).is_err());
    }
}
