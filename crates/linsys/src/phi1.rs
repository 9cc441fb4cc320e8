//! The exponential and its first φ-function together, `e^M` and
//! `φ₁(M) = Σₖ Mᵏ/(k+1)! = ∫₀¹ e^{M s} ds` (`= M⁻¹(e^M − I)` when `M` is
//! invertible), for an `n×n` matrix.
//!
//! `φ₁(A T) = Γ/T` with `Γ = ∫₀ᵀ e^{A s} ds` is the input matrix of a
//! zero-order hold, `B_d = Γ B`. The block exponential of
//! [`super::zoh_discretize`] gives it too, but on a `2n×2n` matrix when `B`
//! has `n` columns (eight times the flops); here it costs about as much as
//! one `n×n` exponential and needs no linear solve.
//!
//! Method (scaling and squaring for φ-functions: B. Skaflestad and
//! W. M. Wright, "The scaling and squaring method for matrix functions
//! related to the exponential", *Appl. Numer. Math.* 59(3), 2009):
//! `X = 2⁻ˢ M` with `‖X‖₁ ≤ 1/2`; `φ₁(X)` by its Taylor series, truncated at
//! the first degree `q` whose remainder bound `2‖X‖₁^{q+1}/(q+2)!` is below
//! half a unit roundoff, evaluated by Horner's rule; `e^X = I + X φ₁(X)`;
//! then `s` doublings `φ₁(2X) = φ₁(X) (e^X + I)/2`, `e^{2X} = (e^X)²`.

use nalgebra::DMatrix;

use super::dense::{one_norm, product};
use super::error::LinalgError;
use super::validate::{check_finite, check_square};

/// Largest `‖X‖₁` of the scaled matrix whose series is summed directly.
const SERIES_NORM: f64 = 0.5;
/// Taylor degree that suffices at `‖X‖₁ = 1/2`: `2·2⁻¹⁵/16! ≈ 2.9e-18 < 2⁻⁵⁴`.
const MAX_DEGREE: usize = 14;

/// `(e^M, φ₁(M))` for a square matrix `M` (see the module documentation).
///
/// # Errors
/// [`LinalgError::ShapeMismatch`] for a non-square matrix,
/// [`LinalgError::NonFinite`] for non-finite entries or a result that
/// overflows.
pub fn expm_phi1(m: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), LinalgError> {
    phi_functions(m, Want::Both)
}

/// `φ₁(M)` alone, the same matrix to the bit as [`expm_phi1`]'s second
/// result, with the same errors, for less work: two of its matrix products
/// only serve `e^M` — `e^X = I + X φ₁(X)` when no doubling follows
/// (`‖M‖₁ ≤ 1/2`), and the last squaring `e^{2X} = (e^X)²` otherwise. The
/// squaring is still done where it could overflow (`n · max|e^X|² ≥`
/// `f64::MAX/2`), so that an `e^M` that [`expm_phi1`] refuses as overflowing
/// is refused here too. The sampled-data scan evaluates `φ₁(A T)` at every
/// period and needs no `e^{A T}` (`Ad = I + T A φ₁(A T)`), so this saves a
/// product per period (of 3 to 6 at the short periods where `‖A T‖₁ ≤ 1/2`).
///
/// # Errors
/// As [`expm_phi1`].
pub fn phi1(m: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    phi_functions(m, Want::Phi1).map(|(_, f)| f)
}

/// Which results [`phi_functions`] must deliver.
#[derive(Clone, Copy, PartialEq)]
enum Want {
    Both,
    /// φ₁ only: the returned `e^M` is an empty matrix.
    Phi1,
}

fn phi_functions(
    m: &DMatrix<f64>,
    want: Want,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LinalgError> {
    let n = check_square(m, "M")?;
    check_finite(m, "M")?;
    let id = DMatrix::<f64>::identity(n, n);
    if n == 0 {
        return Ok((id.clone(), id));
    }
    let norm1 = one_norm(m);
    let s = if norm1 > SERIES_NORM {
        (norm1 / SERIES_NORM).log2().ceil() as i32
    } else {
        0
    };
    let x = m * 2f64.powi(-s);
    let theta = norm1 * 2f64.powi(-s);
    let q = series_degree(theta, MAX_DEGREE);
    let mut f = if n >= PATERSON_STOCKMEYER_ORDER {
        series_paterson_stockmeyer(&x, q)
    } else {
        series_horner(&x, q)
    };
    let overflow = || LinalgError::NonFinite {
        matrix: "e^M or φ₁(M)",
    };
    if want == Want::Phi1 && s == 0 {
        return if f.iter().all(|v| v.is_finite()) {
            Ok((DMatrix::zeros(0, 0), f))
        } else {
            Err(overflow())
        };
    }
    let mut e = product(&x, &f);
    for i in 0..n {
        e[(i, i)] += 1.0;
    }
    for step in 0..s {
        let mut ep = e.clone();
        for i in 0..n {
            ep[(i, i)] += 1.0;
        }
        f = product(&f, &ep) * 0.5;
        let last = step + 1 == s;
        if want == Want::Phi1 && last {
            // Σₖ |eᵢₖ eₖⱼ| ≤ n max|e|²: below f64::MAX/2 (room for the
            // rounding of the sum) no entry of e² overflows.
            let emax = e.amax();
            if (n as f64) * emax * emax < 0.5 * f64::MAX && e.iter().all(|v| v.is_finite()) {
                e = DMatrix::zeros(0, 0);
                break;
            }
        }
        e = product(&e, &e);
    }
    if e.iter().chain(f.iter()).all(|v| v.is_finite()) {
        Ok((
            if want == Want::Both {
                e
            } else {
                DMatrix::zeros(0, 0)
            },
            f,
        ))
    } else {
        Err(overflow())
    }
}

/// States from which the series is summed by Paterson–Stockmeyer
/// ([`series_paterson_stockmeyer`], `≈ 2√q` matrix products) instead of
/// Horner's rule (`q` products). Below it Horner's rule is kept: there the
/// products are cheap, and it leaves the sampled-data checks of the small
/// loops quadlab reports (the 12-state quadrotor, its loops with motor lag
/// and delay) the same bits as before. The margins switch at the same order
/// ([`crate::margins::SHARED_SCHUR_STATES`]).
pub const PATERSON_STOCKMEYER_ORDER: usize = 32;

/// The Taylor coefficient `c_k = 1/(k+1)!` of `φ₁`.
pub(crate) fn coef(k: usize) -> f64 {
    1.0 / factorial(k + 1)
}

/// `Σ_{k=0}^{q} c_k Xᵏ` by Horner's rule,
/// `c₀ I + X (c₁ I + X (c₂ I + …))`: `q` matrix products.
fn series_horner(x: &DMatrix<f64>, q: usize) -> DMatrix<f64> {
    let n = x.nrows();
    let mut f = DMatrix::<f64>::identity(n, n) * coef(q);
    for k in (0..q).rev() {
        f = product(x, &f);
        for i in 0..n {
            f[(i, i)] += coef(k);
        }
    }
    f
}

/// `Σ_{k=0}^{q} c_k Xᵏ` by Paterson–Stockmeyer (M. S. Paterson and
/// L. J. Stockmeyer, "On the number of nonscalar multiplications necessary
/// to evaluate polynomials", *SIAM J. Comput.* 2(1), 1973; Higham,
/// *Functions of Matrices*, 2008, §4.2): with `r = ⌈√(q+1)⌉` and the powers
/// `X², …, X^r` (`r − 1` products), the polynomial is
/// `Σ_j B_j (X^r)^j` with `B_j = Σ_{i<r} c_{jr+i} Xⁱ` (sums only), evaluated
/// by Horner's rule in `X^r` (`⌊q/r⌋` products): 6 products instead of 14 at
/// the largest degree. The same polynomial as [`series_horner`], summed in
/// another order (agreement to rounding, tested); `‖X‖₁ ≤ 1/2` keeps every
/// term below the first, so neither order amplifies rounding.
fn series_paterson_stockmeyer(x: &DMatrix<f64>, q: usize) -> DMatrix<f64> {
    let n = x.nrows();
    let r = ((q + 1) as f64).sqrt().ceil().max(1.0) as usize;
    // powers[i] = Xⁱ, i = 0..=r.
    let mut powers = vec![DMatrix::<f64>::identity(n, n), x.clone()];
    while powers.len() <= r {
        let next = product(x, powers.last().expect("X¹ is there"));
        powers.push(next);
    }
    let block = |j: usize| {
        let mut b = DMatrix::<f64>::zeros(n, n);
        for (i, p) in powers.iter().enumerate().take(r) {
            let k = j * r + i;
            if k > q {
                break;
            }
            let c = coef(k);
            for (bi, pi) in b.as_mut_slice().iter_mut().zip(p.as_slice()) {
                *bi += pi * c;
            }
        }
        b
    };
    let top = q / r;
    let mut f = block(top);
    for j in (0..top).rev() {
        f = product(&f, &powers[r]) + block(j);
    }
    f
}

/// The smallest degree `q` with `2 θ^{q+1}/(q+2)! ≤ 2⁻⁵⁴`, at most
/// `max_degree`: the series remainder `Σ_{k>q} θᵏ/(k+1)!` is below
/// `θ^{q+1}/(q+2)! · 1/(1 − θ/(q+3))`, so this bounds it wherever
/// `θ ≤ (q+3)/2` — for [`phi1`]'s `θ ≤ 1/2` (at most [`MAX_DEGREE`]) and for
/// the delta form's `θ ≤ 2` alike.
pub(crate) fn series_degree(theta: f64, max_degree: usize) -> usize {
    let target = f64::EPSILON / 4.0;
    let mut bound = 2.0 * theta / 2.0; // q = 0: 2 θ / 2!
    for q in 0..max_degree {
        if bound <= target {
            return q;
        }
        bound *= theta / (q + 3) as f64;
    }
    max_degree
}

fn factorial(k: usize) -> f64 {
    (1..=k).fold(1.0, |p, i| p * i as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_matrices;
    use crate::zoh_discretize;

    fn xorshift_matrix(n: usize, seed: u64) -> DMatrix<f64> {
        test_matrices::xorshift_matrix(n, n, seed)
    }

    #[test]
    fn scalar_matches_closed_form() {
        for z in [-30.0f64, -1.0, -1e-9, 0.0, 1e-9, 0.3, 2.0, 10.0] {
            let (e, f) = expm_phi1(&DMatrix::from_element(1, 1, z)).unwrap();
            let exact = if z == 0.0 { 1.0 } else { z.exp_m1() / z };
            assert!((e[(0, 0)] - z.exp()).abs() <= 4e-15 * z.exp(), "e^{z}");
            assert!((f[(0, 0)] - exact).abs() <= 4e-15 * exact, "φ₁({z})");
        }
    }

    #[test]
    fn nilpotent_is_exact() {
        // M = [[0, 1], [0, 0]]: e^M = I + M, φ₁(M) = I + M/2.
        let m = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let (e, f) = expm_phi1(&m).unwrap();
        assert_eq!(e, DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]));
        assert_eq!(f, DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]));
    }

    /// `expm_phi1(A T)` against Γ/T from exp([[A T, T I], [0, 0]]) (Padé
    /// 13, another algorithm) at periods from 1 µs to 4 s.
    fn assert_agrees_with_the_block_exponential(a: &DMatrix<f64>) {
        let n = a.nrows();
        for t in [1e-6, 1e-3, 0.1, 1.0, 4.0] {
            let (ad, gamma) = zoh_discretize(a, &DMatrix::identity(n, n), t).unwrap();
            let (e, f) = expm_phi1(&(a * t)).unwrap();
            let scale = gamma.amax() / t;
            assert!((&e - &ad).amax() <= 1e-13 * ad.amax(), "e^(AT), T = {t}");
            assert!((&f - gamma / t).amax() <= 1e-13 * scale, "φ₁(AT), T = {t}");
        }
    }

    #[test]
    fn agrees_with_the_block_exponential() {
        assert_agrees_with_the_block_exponential(&xorshift_matrix(9, 7));
    }

    #[test]
    fn paterson_stockmeyer_sums_the_horner_polynomial() {
        // Every degree the scaled series uses, at ‖X‖₁ up to 1/2.
        let n = 12;
        let a = xorshift_matrix(n, 5);
        let norm1 = one_norm(&a);
        for theta in [1e-9, 1e-4, 0.05, 0.2, 0.5] {
            let x = &a * (theta / norm1);
            for q in 0..=MAX_DEGREE {
                let want = series_horner(&x, q);
                let got = series_paterson_stockmeyer(&x, q);
                assert!(
                    (&got - &want).amax() <= 4.0 * f64::EPSILON,
                    "θ {theta} q {q}"
                );
            }
        }
    }

    #[test]
    fn large_matrices_agree_with_the_block_exponential() {
        // From PATERSON_STOCKMEYER_ORDER states on (the other series order).
        let n = PATERSON_STOCKMEYER_ORDER + 4;
        let a = xorshift_matrix(n, 9) * (3.0 / (n as f64).sqrt());
        assert_agrees_with_the_block_exponential(&a);
    }

    #[test]
    fn phi1_alone_is_the_same_matrix_and_the_same_errors() {
        // Short and long periods (no doubling, several), and overflow of e^M.
        let n = 7;
        let mut s = 3u64;
        let a = DMatrix::from_fn(n, n, |_, _| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        });
        for t in [0.0, 1e-6, 1e-2, 0.3, 2.0, 50.0, 1e3] {
            let m = &a * t;
            match (expm_phi1(&m), phi1(&m)) {
                (Ok((_, want)), Ok(got)) => assert_eq!(got, want, "T = {t}"),
                (Err(want), Err(got)) => assert_eq!(got, want, "T = {t}"),
                (want, got) => panic!("T = {t}: {want:?} vs {got:?}"),
            }
        }
        // e^M overflows (and is refused) while φ₁(M) would still be finite.
        let big = DMatrix::from_element(1, 1, 709.0);
        assert!(expm_phi1(&big).is_ok());
        let over = DMatrix::from_element(1, 1, 712.0);
        assert!(expm_phi1(&over).is_err());
        assert!(phi1(&over).is_err());
        assert!(phi1(&DMatrix::zeros(2, 3)).is_err());
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(expm_phi1(&DMatrix::zeros(2, 3)).is_err());
        assert!(expm_phi1(&DMatrix::from_element(2, 2, f64::NAN)).is_err());
        assert!(expm_phi1(&DMatrix::from_element(2, 2, 1e300)).is_err());
        let (e, f) = expm_phi1(&DMatrix::zeros(0, 0)).unwrap();
        assert_eq!((e.shape(), f.shape()), ((0, 0), (0, 0)));
    }
}
