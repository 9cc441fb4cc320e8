//! A Lyapunov certificate of Schur stability for the sampled loops
//! `M(T) = I + T D(T)` of one continuous loop, checked without eigenvalues.
//!
//! For a Hurwitz `A_cl`, `X` solves `A_clᵀ X + X A_cl = −I` and is
//! positive definite. For any `T > 0` and `D`,
//!
//! ```text
//! X − Mᵀ X M = T S,   S = −(Dᵀ X + X D) − T Dᵀ X D,
//! ```
//!
//! so `X ≻ 0` and `S ≻ 0` prove `ρ(M) < 1` (Lyapunov's theorem for the
//! discrete equation `X − MᵀXM ≻ 0`; e.g. Horn & Johnson, *Topics in Matrix
//! Analysis*, 2.2). `S` is formed from `D` directly (the delta form), so
//! nothing cancels at short periods: `S → I` as `T → 0` with `D → A_cl`.
//! The test is one Cholesky factorization of `S − δ I`, with `δ` a bound on
//! the rounding error of the computed `S` (a generous multiple of
//! `n ε ‖D‖ ‖X‖ (2 + T ‖D‖)`), so a certificate that holds in floating
//! point holds for the exact `S` of the computed `D`. It is sufficient, not
//! necessary: where it fails the caller computes the spectral radius.
//!
//! The sampled-data scan of a continuous design evaluates this at every
//! period of its grid below the first loss of stability; one Cholesky factorization costs a fraction of
//! the eigenvalue computation it replaces there. Built for a
//! [`DeltaForm`] ([`StabilityCertificate::for_form`]), it also keeps
//! `X Gₖ` for the form's series terms `Gₖ`, so that wherever `D(T)` is
//! their weighted sum `X D` is the same weighted sum, without a product.

use nalgebra::DMatrix;

use faer::Par;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::matmul::triangular::{BlockStructure, matmul};

use super::delta_form::{Delta, DeltaForm};
use super::dense::{BLOCKED_ORDER, product};
use super::lyapunov::solve_continuous_lyapunov;

/// Safety factor on the first-order rounding bound of `S`.
const ROUNDING_FACTOR: f64 = 64.0;

/// `X ≻ 0` with `A_clᵀ X + X A_cl = −I` (see the module documentation).
#[derive(Debug, Clone)]
pub struct StabilityCertificate {
    x: DMatrix<f64>,
    x_norm: f64,
    /// `X Gₖ` for the series terms of the form it was built for.
    x_terms: Option<Vec<DMatrix<f64>>>,
}

impl StabilityCertificate {
    /// The certificate of the continuous loop matrix `a_cl`; `None` if the
    /// Lyapunov equation cannot be solved or its computed solution is not
    /// numerically positive definite (e.g. `a_cl` is not Hurwitz), in which
    /// case nothing can be certified this way.
    pub fn new(a_cl: &DMatrix<f64>) -> Option<Self> {
        let n = a_cl.nrows();
        if n == 0 || !a_cl.is_square() {
            return None;
        }
        let (mut x, _) =
            solve_continuous_lyapunov(&a_cl.transpose(), &-DMatrix::<f64>::identity(n, n)).ok()?;
        x = (&x + x.transpose()) * 0.5;
        let x_norm = x.norm();
        let delta = ROUNDING_FACTOR * n as f64 * f64::EPSILON * x_norm;
        positive_definite(x.clone(), delta).then_some(Self {
            x,
            x_norm,
            x_terms: None,
        })
    }

    /// The certificate of `form`'s loop matrix, with `X Gₖ` for the form's
    /// series terms (one product each, once): give it only that form's
    /// [`Delta`]s.
    pub fn for_form(form: &DeltaForm) -> Option<Self> {
        let mut certificate = Self::new(form.loop_matrix())?;
        certificate.x_terms = form
            .series_terms()
            .map(|terms| terms.iter().map(|g| product(&certificate.x, g)).collect());
        Some(certificate)
    }

    /// Whether `ρ(I + T D) < 1` is proved by this certificate (`false`
    /// means "not proved", not "unstable"). `D` must be `n×n`, `t > 0`.
    pub fn proves_stable(&self, delta: &Delta, t: f64) -> bool {
        let n = self.x.nrows();
        let d = delta.matrix();
        if d.shape() != (n, n) || t.is_nan() || t <= 0.0 {
            return false;
        }
        let xd = self
            .x_terms
            .as_ref()
            .and_then(|terms| delta.combine(terms))
            .unwrap_or_else(|| product(&self.x, d));
        let s = if n >= BLOCKED_ORDER {
            lower_half_of_s(d, &xd, t)
        } else {
            let s = -(&xd + xd.transpose()) - product(&d.transpose(), &xd) * t;
            (&s + s.transpose()) * 0.5
        };
        // `delta.scale()` bounds `‖D‖` and, for a weighted sum, the terms
        // `X D` was summed from, whose rounding it carries.
        let d_norm = delta.scale();
        let shift =
            ROUNDING_FACTOR * n as f64 * f64::EPSILON * d_norm * self.x_norm * (2.0 + t * d_norm);
        shift.is_finite() && positive_definite(s, shift)
    }
}

/// The lower triangle of `S = −(W + Wᵀ) − T Dᵀ W`, `W = X D` (zeros above
/// the diagonal: the Cholesky factorization reads no more): `Dᵀ W = Dᵀ X D`
/// is symmetric, so faer's triangular product computes its lower half
/// alone, half the flops of the full product. Used from [`BLOCKED_ORDER`]
/// states on; below it `S` is the symmetrized full product, as before.
fn lower_half_of_s(d: &DMatrix<f64>, w: &DMatrix<f64>, t: f64) -> DMatrix<f64> {
    let n = d.nrows();
    let mut s = DMatrix::<f64>::zeros(n, n);
    matmul(
        faer::MatMut::from_column_major_slice_mut(s.as_mut_slice(), n, n),
        BlockStructure::TriangularLower,
        faer::Accum::Replace,
        faer::MatRef::from_column_major_slice(d.as_slice(), n, n).transpose(),
        BlockStructure::Rectangular,
        faer::MatRef::from_column_major_slice(w.as_slice(), n, n),
        BlockStructure::Rectangular,
        -t,
        faer::Par::Seq,
    );
    for j in 0..n {
        for i in j..n {
            s[(i, j)] -= w[(i, j)] + w[(j, i)];
        }
    }
    s
}

/// `s − δ I ≻ 0`, by a Cholesky factorization (faer's blocked `LLᵀ`) of
/// the lower triangle, in place: `s` is consumed.
fn positive_definite(mut s: DMatrix<f64>, delta: f64) -> bool {
    let n = s.nrows();
    for j in 0..n {
        s[(j, j)] -= delta;
        if !s.column(j).rows_range(j..).iter().all(|v| v.is_finite()) {
            return false;
        }
    }
    let mut scratch = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    cholesky_in_place(
        faer::MatMut::from_column_major_slice_mut(s.as_mut_slice(), n, n),
        Default::default(),
        Par::Seq,
        MemStack::new(&mut scratch),
        Default::default(),
    )
    .is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `d` as a [`Delta`] formed outside any [`DeltaForm`].
    fn plain(d: &DMatrix<f64>) -> Delta {
        Delta::from(d.clone())
    }

    /// `ẋ = −x` sampled exactly: `M = e^{−T}`, `D = (e^{−T} − 1)/T`;
    /// stable for every T, and the certificate proves it for every T
    /// (`X = 1/2`, `S = −D − T D²/2 = (1 − e^{−2T})/(2T) > 0`).
    #[test]
    fn scalar_stable_loop_is_certified_at_every_period() {
        let cert = StabilityCertificate::new(&DMatrix::from_element(1, 1, -1.0)).unwrap();
        for t in [1e-9f64, 1e-3, 1.0, 30.0] {
            let d = DMatrix::from_element(1, 1, (-t).exp_m1() / t);
            assert!(cert.proves_stable(&plain(&d), t), "T = {t}");
        }
    }

    /// Forward-Euler sampling `M = I + T A_cl` of a stable loop loses
    /// stability at `T = 2/|λ|`: the certificate never claims an unstable
    /// `M` stable.
    #[test]
    fn never_certifies_an_unstable_sampled_loop() {
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 5.0, 0.0, -10.0]);
        let cert = StabilityCertificate::new(&a).unwrap();
        let mut certified_any = false;
        for i in 0..200 {
            let t = 1e-4 * 1.05f64.powi(i);
            let m = DMatrix::identity(2, 2) + &a * t;
            let rho = m
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            if cert.proves_stable(&plain(&a), t) {
                certified_any = true;
                assert!(rho < 1.0, "T = {t}: certified, yet ρ = {rho}");
            }
        }
        assert!(certified_any);
        // Short periods are always certified (S → I).
        assert!(cert.proves_stable(&plain(&a), 1e-6));
    }

    /// From `BLOCKED_ORDER` states on, `S`'s lower half alone (faer's
    /// triangular product) is the symmetrized full `S` to rounding, and the
    /// certificate still proves the short periods and refuses unstable
    /// forward-Euler samplings.
    #[test]
    fn lower_half_is_the_symmetrized_s() {
        let n = BLOCKED_ORDER + 3;
        let a = crate::test_matrices::xorshift_matrix(n, n, 17) / (n as f64).sqrt()
            - DMatrix::identity(n, n) * 2.0;
        let cert = StabilityCertificate::new(&a).unwrap();
        for t in [1e-3, 0.1, 0.5] {
            let w = product(&cert.x, &a);
            let full = -(&w + w.transpose()) - product(&a.transpose(), &w) * t;
            let full = (&full + full.transpose()) * 0.5;
            let lower = lower_half_of_s(&a, &w, t);
            for j in 0..n {
                for i in 0..n {
                    let want = if i >= j { full[(i, j)] } else { 0.0 };
                    assert!(
                        (lower[(i, j)] - want).abs() <= 1e-13 * full.amax(),
                        "T = {t}"
                    );
                }
            }
        }
        assert!(cert.proves_stable(&plain(&a), 1e-6) && cert.proves_stable(&plain(&a), 0.2));
        let rho = |t: f64| {
            (DMatrix::identity(n, n) + &a * t)
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max)
        };
        for t in [0.2, 0.5, 1.0, 2.0] {
            if cert.proves_stable(&plain(&a), t) {
                assert!(rho(t) < 1.0, "T = {t}");
            }
        }
        assert!(rho(2.0) > 1.0);
    }

    /// Built for a delta form, the certificate takes `X D` from the
    /// series terms where it can, and decides as the certificate that
    /// multiplies `X D` out, at every period of a scan-like grid, proving
    /// nothing unstable.
    #[test]
    fn for_form_decides_as_the_product() {
        let n = 48;
        let a = crate::test_matrices::xorshift_matrix(n, n, 21) * (3.0 / (n as f64).sqrt());
        let a_cl = crate::test_matrices::xorshift_matrix(n, n, 22) / (n as f64).sqrt()
            - DMatrix::identity(n, n) * 2.0;
        let form = DeltaForm::new(&a, &a_cl);
        assert!(form.series_terms().is_some());
        let with_terms = StabilityCertificate::for_form(&form).unwrap();
        let multiplied = StabilityCertificate::new(form.loop_matrix()).unwrap();
        let (mut proved, mut refused) = (0, 0);
        for i in 0..=100 {
            let t = 1e-4 * 10f64.powf(i as f64 / 20.0);
            let delta = form.at(t).unwrap();
            let plain_delta = plain(delta.matrix());
            let decision = with_terms.proves_stable(&delta, t);
            assert_eq!(
                decision,
                multiplied.proves_stable(&plain_delta, t),
                "T = {t}"
            );
            let m = DMatrix::identity(n, n) + delta.matrix() * t;
            let rho = m
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            if decision {
                proved += 1;
                assert!(rho < 1.0, "T = {t}: certified, yet ρ = {rho}");
            } else {
                refused += 1;
            }
        }
        assert!(
            proved > 20 && refused > 0,
            "{proved} proved, {refused} refused"
        );
    }

    #[test]
    fn unstable_or_malformed_loops_give_no_certificate() {
        assert!(StabilityCertificate::new(&DMatrix::from_element(1, 1, 0.5)).is_none());
        assert!(StabilityCertificate::new(&DMatrix::zeros(0, 0)).is_none());
        let cert = StabilityCertificate::new(&DMatrix::from_element(1, 1, -1.0)).unwrap();
        assert!(!cert.proves_stable(&plain(&DMatrix::zeros(2, 2)), 1.0));
        assert!(!cert.proves_stable(&plain(&DMatrix::from_element(1, 1, -1.0)), 0.0));
        assert!(!cert.proves_stable(&plain(&DMatrix::from_element(1, 1, f64::NAN)), 1.0));
    }
}
