//! The delta form `D(T) = φ₁(A T) A_cl` of one continuous loop, for every
//! period of a sampled-data scan.
//!
//! A continuous loop `ẋ = A x + B u`, `u = −K x` run through a zero-order
//! hold at period `T` is `x[k+1] = (I + T D(T)) x[k]` with
//! `D(T) = φ₁(A T) A_cl`, `A_cl = A − B K` (see [`super::phi1`]). A scan
//! over periods needs `D(T)` at a hundred periods; alone, each is a dense
//! `φ₁` (a dozen `n×n` products at the longer periods) and one more
//! product.
//!
//! From [`SERIES_STATES`] states on, the form keeps the terms of the series
//! `D(T) = Σₖ cₖ θᵏ Gₖ`, `Gₖ = (A/ρ)ᵏ A_cl`, `ρ = ‖A‖₁`, `θ = ρ T`,
//! `cₖ = 1/(k+1)!`: the Taylor series of `φ₁(A T)` times `A_cl`, with the
//! powers of `A` taken once for all periods ([`SERIES_DEGREE`] products)
//! instead of once per period. Up to `θ = 2` ([`SERIES_REACH`]) `D(T)` is
//! the weighted sum of these `n×n` terms, without a product, truncated
//! where [`super::phi1`] truncates its series (the remainder below half a
//! unit roundoff); and any `L D(T)` is the same weighted sum of the terms
//! `L Gₖ` ([`Delta::combine`]), which the stability certificate uses for
//! its `X D`. `‖(A/ρ)ᵏ‖₁ ≤ 1`, and at `θ ≤ 2` no weight exceeds the first
//! (`2ᵏ/(k+1)! ≤ 1`; they sum to `(e² − 1)/2 ≈ 3.2`), so the sum loses no
//! more to cancellation than the two doublings `φ₁` would need there. On the scans' loops this
//! covers the whole scan (96 states: `ρ = 10.1`, the limit at 156 ms,
//! `θ = 1.58`). Beyond it, and below [`SERIES_STATES`] states, `D(T)` is
//! `φ₁(A T)` (scaled and squared) times `A_cl` — which leaves the scans of
//! the small loops quadlab reports (the 12-state quadrotor, its loops with
//! motor lag and delay) the same bits as before.

use nalgebra::DMatrix;

use super::dense::{one_norm, product};
use super::error::LinalgError;
use super::phi1::{coef, phi1, series_degree};

/// Systems with at least this many states keep the series terms (see the
/// module documentation). The same order as the other dense thresholds
/// (`phi1`'s `PATERSON_STOCKMEYER_ORDER`,
/// [`super::margins::SHARED_SCHUR_STATES`]).
pub const SERIES_STATES: usize = 32;

/// `D(T) = φ₁(A T) A_cl` of one loop at any period.
#[derive(Debug, Clone)]
pub struct DeltaForm {
    a: DMatrix<f64>,
    a_cl: DMatrix<f64>,
    /// The series terms, from [`SERIES_STATES`] states on.
    series: Option<Series>,
}

/// Largest `θ = ‖A‖₁ T` at which the form sums the series of `D(T)` (see
/// the module documentation).
pub const SERIES_REACH: f64 = 2.0;
/// The degree [`series_degree`] gives at `θ` = [`SERIES_REACH`]:
/// `2·2²³/24! ≈ 2.7e-17 ≤ 2⁻⁵⁴`.
const SERIES_DEGREE: usize = 22;

/// `Gₖ = (A/ρ)ᵏ A_cl` for `k = 0..=SERIES_DEGREE` (only `G₀` when `A = 0`),
/// with `ρ = ‖A‖₁` and their Frobenius norms.
#[derive(Debug, Clone)]
struct Series {
    rho: f64,
    terms: Vec<DMatrix<f64>>,
    norms: Vec<f64>,
}

impl Series {
    fn new(a: &DMatrix<f64>, a_cl: &DMatrix<f64>) -> Self {
        let rho = one_norm(a);
        let mut terms = vec![a_cl.clone()];
        if rho > 0.0 {
            let scaled = a / rho;
            for _ in 0..SERIES_DEGREE {
                let next = product(&scaled, terms.last().expect("G₀ is there"));
                terms.push(next);
            }
        }
        let norms = terms.iter().map(|g| g.norm()).collect();
        Self { rho, terms, norms }
    }

    /// The weights `cₖ θᵏ` of the terms at period `t`, `θ = ρ t`, to the
    /// degree whose remainder is below half a unit roundoff; `None` beyond
    /// [`SERIES_REACH`], where `φ₁` is scaled and squared instead.
    fn weights(&self, t: f64) -> Option<Vec<f64>> {
        let theta = self.rho * t;
        if theta.is_nan() || theta > SERIES_REACH {
            return None;
        }
        let q = series_degree(theta, SERIES_DEGREE);
        let mut power = 1.0;
        let weights: Vec<f64> = (0..=q)
            .map(|k| {
                let w = coef(k) * power;
                power *= theta;
                w
            })
            .collect();
        (weights.len() <= self.terms.len()).then_some(weights)
    }
}

/// `D(T)` at one period, as [`DeltaForm::at`] formed it.
#[derive(Debug, Clone)]
pub struct Delta {
    matrix: DMatrix<f64>,
    /// The series weights, where `D(T)` is the weighted sum of the form's
    /// terms.
    weights: Option<Vec<f64>>,
    /// A bound on `‖D‖_F` and on the terms it was summed from,
    /// `max(‖D‖_F, Σₖ wₖ ‖Gₖ‖_F)`: the scale of its rounding errors.
    scale: f64,
}

impl Delta {
    /// `D(T)`.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    /// `D(T)`, by value.
    pub fn into_matrix(self) -> DMatrix<f64> {
        self.matrix
    }

    /// The scale of `D`'s rounding errors: `‖D‖_F`, or the larger sum of
    /// the norms of the terms it was summed from.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// `L D(T)` as the weighted sum of `terms[k] = L Gₖ`, the form's terms
    /// multiplied by any `L` (see [`DeltaForm::series_terms`]); `None` where
    /// `D(T)` is no such sum (beyond the series' reach, or below
    /// [`SERIES_STATES`] states) or `terms` is too short.
    pub fn combine(&self, terms: &[DMatrix<f64>]) -> Option<DMatrix<f64>> {
        let weights = self.weights.as_ref()?;
        (weights.len() <= terms.len()).then(|| weighted_sum(weights, terms))
    }
}

impl From<DMatrix<f64>> for Delta {
    /// A `D` formed elsewhere: no series, its own norm as its scale.
    fn from(matrix: DMatrix<f64>) -> Self {
        let scale = matrix.norm();
        Self {
            matrix,
            weights: None,
            scale,
        }
    }
}

impl DeltaForm {
    /// The delta form of the loop with open-loop matrix `a` and closed-loop
    /// matrix `a_cl` (both `n×n` and finite: the caller checks).
    pub fn new(a: &DMatrix<f64>, a_cl: &DMatrix<f64>) -> Self {
        Self {
            series: (a.nrows() >= SERIES_STATES).then(|| Series::new(a, a_cl)),
            a: a.clone(),
            a_cl: a_cl.clone(),
        }
    }

    /// `A_cl`, the loop matrix the stability certificate is built on.
    pub fn loop_matrix(&self) -> &DMatrix<f64> {
        &self.a_cl
    }

    /// The series terms `Gₖ` (see the module documentation), from
    /// [`SERIES_STATES`] states on; multiplied by any `L`,
    /// [`Delta::combine`] turns them into `L D(T)` wherever `D(T)` is their
    /// weighted sum.
    pub fn series_terms(&self) -> Option<&[DMatrix<f64>]> {
        self.series.as_ref().map(|s| s.terms.as_slice())
    }

    /// `D(T)` at period `t`.
    ///
    /// # Errors
    /// As [`phi1`] (a `φ₁(A T)` that overflows).
    pub fn at(&self, t: f64) -> Result<Delta, LinalgError> {
        if let Some(series) = &self.series
            && let Some(weights) = series.weights(t)
        {
            let matrix = weighted_sum(&weights, &series.terms);
            let bound: f64 = weights.iter().zip(&series.norms).map(|(w, g)| w * g).sum();
            let scale = matrix.norm().max(bound);
            return if matrix.iter().all(|v| v.is_finite()) {
                Ok(Delta {
                    matrix,
                    weights: Some(weights),
                    scale,
                })
            } else {
                Err(LinalgError::NonFinite {
                    matrix: "e^M or φ₁(M)",
                })
            };
        }
        Ok(Delta::from(phi1(&(&self.a * t))? * &self.a_cl))
    }
}

/// Entries summed per pass of [`weighted_sum`]: a slice of the result that
/// stays in the L1 cache while every term is added to it.
const SUM_CHUNK: usize = 512;

/// `Σₖ wₖ termsₖ`, each entry summed from the highest `k` down (the
/// smallest terms first); `weights` no longer than `terms`.
fn weighted_sum(weights: &[f64], terms: &[DMatrix<f64>]) -> DMatrix<f64> {
    let (rows, cols) = terms[0].shape();
    let mut sum = DMatrix::<f64>::zeros(rows, cols);
    for (c, chunk) in sum.as_mut_slice().chunks_mut(SUM_CHUNK).enumerate() {
        let start = c * SUM_CHUNK;
        for (w, term) in weights.iter().zip(terms).rev() {
            let part = &term.as_slice()[start..start + chunk.len()];
            for (s, v) in chunk.iter_mut().zip(part) {
                *s += w * v;
            }
        }
    }
    sum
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

    /// From [`SERIES_STATES`] states on, `D(T)` is the dense
    /// `φ₁(A T) A_cl` to rounding, at short and long periods (the series
    /// summed up to its reach, then many doublings), with the same
    /// spectral radius of `I + T D`; below it, the dense product to the bit.
    #[test]
    fn series_is_the_dense_delta_form() {
        for n in [SERIES_STATES, 61] {
            let (a, a_cl) = random_loop(n, n as u64);
            let form = DeltaForm::new(&a, &a_cl);
            // Summed (θ = ρT ≤ 2: the first five), and scaled and squared.
            let rho = form.series.as_ref().unwrap().rho;
            for t in [1e-6, 1e-3, 0.1, 1.5 / rho, 1.99 / rho, 2.0] {
                let dense = phi1(&(&a * t)).unwrap() * &a_cl;
                let delta = form.at(t).unwrap();
                assert_eq!(delta.weights.is_some(), t * rho <= SERIES_REACH);
                let err = (delta.matrix() - &dense).amax() / dense.amax();
                assert!(err <= 1e-12, "n = {n}, T = {t}: {err:e}");
                let id = DMatrix::<f64>::identity(n, n);
                let rho_dense = spectral_radius(&(&id + &dense * t));
                let rho_form = spectral_radius(&(&id + delta.into_matrix() * t));
                assert!((rho_form - rho_dense).abs() <= 1e-12 * rho_dense, "T = {t}");
            }
        }
        let (a, a_cl) = random_loop(SERIES_STATES - 1, 7);
        let form = DeltaForm::new(&a, &a_cl);
        assert!(form.series.is_none());
        assert_eq!(form.loop_matrix(), &a_cl);
        assert_eq!(
            form.at(0.01).unwrap().into_matrix(),
            phi1(&(&a * 0.01)).unwrap() * &a_cl
        );
    }

    /// At short periods `D(T)` is the weighted sum of the series terms (and
    /// is the dense product to rounding, above); `combine` turns the terms
    /// multiplied by any `L` into `L D(T)`. Beyond the series' reach `φ₁`
    /// is scaled and squared and there is no sum to combine.
    #[test]
    fn series_terms_combine_into_any_left_multiple() {
        let n = 40;
        let (a, a_cl) = random_loop(n, 11);
        let form = DeltaForm::new(&a, &a_cl);
        let rho = form.series.as_ref().unwrap().rho;
        let l = xorshift_matrix(n, n, 5);
        let l_terms: Vec<_> = form
            .series_terms()
            .unwrap()
            .iter()
            .map(|g| &l * g)
            .collect();
        for t in [1e-6, 1e-3, 0.2 / rho, 1.9 / rho] {
            let delta = form.at(t).unwrap();
            assert!(delta.weights.is_some(), "T = {t}");
            let want = &l * delta.matrix();
            let got = delta.combine(&l_terms).unwrap();
            assert!((&got - &want).amax() <= 1e-13 * want.amax(), "T = {t}");
            assert!(delta.scale() >= delta.matrix().norm());
            assert!(
                delta
                    .combine(&l_terms[..delta.weights.as_ref().unwrap().len() - 1])
                    .is_none()
            );
        }
        let beyond = form.at(2.1 / rho).unwrap();
        assert!(beyond.weights.is_none() && beyond.combine(&l_terms).is_none());
        assert_eq!(beyond.scale(), beyond.matrix().norm());
    }

    /// The series' degree at its reach is the one the terms are kept to.
    #[test]
    fn series_degree_at_the_reach() {
        assert_eq!(series_degree(SERIES_REACH, 100), SERIES_DEGREE);
    }

    #[test]
    fn overflow_is_an_error() {
        let (a, a_cl) = random_loop(40, 3);
        let form = DeltaForm::new(&(&a + DMatrix::identity(40, 40) * 5.0), &a_cl);
        assert!(form.series.is_some());
        assert!(form.at(1e3).is_err());
    }
}
