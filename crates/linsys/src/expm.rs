//! Matrix exponential by scaling and squaring with Padé approximants.
//!
//! N. J. Higham, "The scaling and squaring method for the matrix exponential
//! revisited", *SIAM J. Matrix Anal. Appl.* 26(4), 2005 (Algorithm 2.3):
//! the Padé degree m ∈ {3, 5, 7, 9, 13} is the smallest with `‖A‖₁ ≤ θₘ`;
//! otherwise `A` is scaled by `2⁻ˢ` so that `‖2⁻ˢA‖₁ ≤ θ₁₃`, `r₁₃` is
//! evaluated with 6 matrix products and the result is squared `s` times.

use nalgebra::DMatrix;

use super::dense::one_norm;
use super::error::LinalgError;

const THETA: [(usize, f64); 4] = [
    (3, 1.495585217958292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
];
const THETA13: f64 = 5.371920351148152e0;

const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const B9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// Matrix exponential `e^M` (scaling and squaring, Higham 2005).
///
/// A non-square or non-finite `M` yields a matrix of NaN of the same shape;
/// use [`try_expm`] to get an error instead.
pub fn expm(m: &DMatrix<f64>) -> DMatrix<f64> {
    try_expm(m).unwrap_or_else(|_| DMatrix::from_element(m.nrows(), m.ncols(), f64::NAN))
}

/// Matrix exponential with input checks.
///
/// # Errors
/// [`LinalgError::ShapeMismatch`] for a non-square matrix,
/// [`LinalgError::NonFinite`] for NaN/infinite entries.
pub fn try_expm(m: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    let n = super::validate::check_square(m, "M")?;
    super::validate::check_finite(m, "M")?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let norm1 = one_norm(m);
    let id = DMatrix::<f64>::identity(n, n);
    for &(deg, theta) in &THETA {
        if norm1 <= theta {
            return pade_low(m, deg, &id);
        }
    }
    let s = if norm1 > THETA13 {
        (norm1 / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let a = m * 2f64.powi(-s);
    let mut r = pade13(&a, &id)?;
    for _ in 0..s {
        r = &r * &r;
    }
    if r.iter().all(|v| v.is_finite()) {
        Ok(r)
    } else {
        Err(LinalgError::NonFinite { matrix: "e^M" })
    }
}

/// Solves `(V − U) R = V + U`.
fn pade_solve(u: DMatrix<f64>, v: DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    let p = &v + &u;
    let q = v - u;
    q.lu().solve(&p).ok_or(LinalgError::Singular {
        equation: "Padé denominator of expm",
        reason: "V − U is singular",
    })
}

fn pade_low(a: &DMatrix<f64>, deg: usize, id: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    let b: &[f64] = match deg {
        3 => &B3,
        5 => &B5,
        7 => &B7,
        _ => &B9,
    };
    let a2 = a * a;
    // Powers A², A⁴, ..., A^(deg−1).
    let mut pows = vec![id.clone(), a2.clone()];
    while pows.len() < deg.div_ceil(2) {
        let next = pows.last().unwrap_or(id) * &a2;
        pows.push(next);
    }
    let mut u = DMatrix::<f64>::zeros(a.nrows(), a.ncols());
    let mut v = DMatrix::<f64>::zeros(a.nrows(), a.ncols());
    for (k, pk) in pows.iter().enumerate() {
        u += pk * b[2 * k + 1];
        v += pk * b[2 * k];
    }
    let u = a * u;
    pade_solve(u, v)
}

fn pade13(a: &DMatrix<f64>, id: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    let b = &B13;
    let a2 = a * a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let u_inner = &a6 * (&a6 * b[13] + &a4 * b[11] + &a2 * b[9])
        + &a6 * b[7]
        + &a4 * b[5]
        + &a2 * b[3]
        + id * b[1];
    let u = a * u_inner;
    let v = &a6 * (&a6 * b[12] + &a4 * b[10] + &a2 * b[8])
        + &a6 * b[6]
        + &a4 * b[4]
        + &a2 * b[2]
        + id * b[0];
    pade_solve(u, v)
}
