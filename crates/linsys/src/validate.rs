//! Input validation shared by the solvers: shapes, finiteness, symmetry and
//! definiteness tests. Definiteness is tested with a Cholesky factorization
//! (cheap, `n³/6` flops) instead of an eigen-decomposition.

use std::borrow::Cow;

use nalgebra::DMatrix;

use super::error::LinalgError;
use super::norm::frobenius;

/// Relative tolerance for symmetry: `‖M − Mᵀ‖_F ≤ SYM_TOL · ‖M‖_F`.
pub(crate) const SYM_TOL: f64 = 1e-10;

/// Relative tolerance for semidefiniteness: `M` is accepted as positive
/// semidefinite when `M + PSD_TOL · max(‖M‖_F, 1e-300) · I` has a Cholesky
/// factorization, i.e. when `λ_min(M) ≳ −PSD_TOL · ‖M‖_F`.
pub(crate) const PSD_TOL: f64 = 1e-10;

pub(crate) fn check_shape(
    m: &DMatrix<f64>,
    name: &'static str,
    rows: usize,
    cols: usize,
) -> Result<(), LinalgError> {
    if m.shape() != (rows, cols) {
        return Err(LinalgError::ShapeMismatch {
            matrix: name,
            expected: (rows, cols),
            actual: m.shape(),
        });
    }
    Ok(())
}

pub(crate) fn check_finite(m: &DMatrix<f64>, name: &'static str) -> Result<(), LinalgError> {
    if m.as_slice().iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(LinalgError::NonFinite { matrix: name })
    }
}

pub(crate) fn check_square(m: &DMatrix<f64>, name: &'static str) -> Result<usize, LinalgError> {
    let n = m.nrows();
    check_shape(m, name, n, n)?;
    Ok(n)
}

/// Checks symmetry within [`SYM_TOL`] and returns the exactly symmetric part.
pub(crate) fn symmetric_part(
    m: &DMatrix<f64>,
    name: &'static str,
) -> Result<DMatrix<f64>, LinalgError> {
    let n = m.nrows();
    let s = m.as_slice();
    let mut asym = 0.0;
    for j in 1..n {
        for i in 0..j {
            let d = s[i + j * n] - s[j + i * n];
            asym += 2.0 * d * d;
        }
    }
    let norm = frobenius(m);
    let asym = asym.sqrt();
    if asym > SYM_TOL * norm {
        return Err(LinalgError::NotSymmetric {
            matrix: name,
            asymmetry: asym / norm,
        });
    }
    let mut s = m.clone();
    symmetrize(&mut s);
    Ok(s)
}

/// Replaces `m` by `(m + mᵀ)/2` in place.
pub(crate) fn symmetrize(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    let s = m.as_mut_slice();
    for j in 1..n {
        for i in 0..j {
            let v = 0.5 * (s[i + j * n] + s[j + i * n]);
            s[i + j * n] = v;
            s[j + i * n] = v;
        }
    }
}

/// Lower Cholesky factor `L` (`M = L Lᵀ`) of a symmetric matrix, reading only
/// the lower triangle, in its place (each `lᵢⱼ` overwrites `mᵢⱼ` once that
/// has been read; the upper triangle is zeroed). Returns `None` when a
/// pivot is not positive or is below `min_pivot`.
pub(crate) fn cholesky_lower(mut l: DMatrix<f64>, min_pivot: f64) -> Option<DMatrix<f64>> {
    let n = l.nrows();
    for j in 0..n {
        let mut d = l[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if d.is_nan() || d <= min_pivot {
            return None;
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in j + 1..n {
            let mut s = l[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
        l.view_mut((0, j), (j, 1)).fill(0.0);
    }
    Some(l)
}

/// Cholesky factor of a symmetric positive definite matrix, or
/// [`LinalgError::NotPositiveDefinite`]. Pivots must exceed
/// `n·ε·max|m_ii|`, which rejects numerically singular matrices.
pub(crate) fn cholesky_spd(
    m: &DMatrix<f64>,
    name: &'static str,
) -> Result<DMatrix<f64>, LinalgError> {
    let n = m.nrows();
    let dmax = (0..n).map(|i| m[(i, i)].abs()).fold(0.0, f64::max);
    let min_pivot = (n.max(1) as f64) * f64::EPSILON * dmax;
    cholesky_lower(m.clone(), min_pivot).ok_or(LinalgError::NotPositiveDefinite { matrix: name })
}

/// Positive-semidefiniteness test with tolerance [`PSD_TOL`].
pub(crate) fn check_psd(m: &DMatrix<f64>, name: &'static str) -> Result<(), LinalgError> {
    let n = m.nrows();
    let shift = PSD_TOL * frobenius(m).max(1e-300);
    let mut s = m.clone();
    for i in 0..n {
        s[(i, i)] += shift;
    }
    match cholesky_lower(s, 0.0) {
        Some(_) => Ok(()),
        None => Err(LinalgError::NotPositiveSemidefinite { matrix: name }),
    }
}

/// Solves `L Y = C` in place (`L` lower triangular, `C` overwritten by `Y`).
/// Column-oriented (axpy with the contiguous columns of `L`), step `k` of
/// every column of `C` before step `k + 1` of any: each column's divisions
/// depend on one another, the columns' do not, so interleaving them keeps
/// the divider busy instead of waiting on each quotient (each column gets
/// the same operations in the same order, hence the same bits).
pub(crate) fn solve_lower_in_place(l: &DMatrix<f64>, c: &mut DMatrix<f64>) {
    let n = l.nrows();
    if n == 0 {
        return;
    }
    let ls = l.as_slice();
    for k in 0..n {
        let lk = &ls[k * n..(k + 1) * n];
        for ccol in c.as_mut_slice().chunks_exact_mut(n) {
            let y = ccol[k] / lk[k];
            ccol[k] = y;
            if y != 0.0 {
                for (x, lv) in ccol[k + 1..].iter_mut().zip(&lk[k + 1..]) {
                    *x -= y * lv;
                }
            }
        }
    }
}

/// Solves `Lᵀ Y = C` in place (`L` lower triangular). Dot products with the
/// contiguous columns of `L`, row `i` of every column of `C` before row
/// `i − 1` of any (as [`solve_lower_in_place`]: the same bits, the
/// columns' divisions overlapped).
pub(crate) fn solve_lower_tr_in_place(l: &DMatrix<f64>, c: &mut DMatrix<f64>) {
    let n = l.nrows();
    if n == 0 {
        return;
    }
    let ls = l.as_slice();
    for i in (0..n).rev() {
        let li = &ls[i * n..(i + 1) * n];
        for ccol in c.as_mut_slice().chunks_exact_mut(n) {
            let mut s = ccol[i];
            for (x, lv) in ccol[i + 1..].iter().zip(&li[i + 1..]) {
                s -= x * lv;
            }
            ccol[i] = s / li[i];
        }
    }
}

/// Validated inputs of a Riccati equation: symmetric parts of `Q` and `R`, the
/// Cholesky factor of `R`, and the dimensions.
pub(crate) struct RiccatiInputs {
    pub n: usize,
    pub m: usize,
    pub q: DMatrix<f64>,
    pub r: DMatrix<f64>,
    pub r_chol: DMatrix<f64>,
}

/// Shape, finiteness, symmetry and definiteness checks common to CARE and DARE.
pub(crate) fn riccati_inputs(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n_cross: Option<&DMatrix<f64>>,
) -> Result<RiccatiInputs, LinalgError> {
    let n = check_square(a, "A")?;
    let m = b.ncols();
    check_shape(b, "B", n, m)?;
    check_shape(q, "Q", n, n)?;
    check_shape(r, "R", m, m)?;
    if let Some(nc) = n_cross {
        check_shape(nc, "N", n, m)?;
    }
    check_finite(a, "A")?;
    check_finite(b, "B")?;
    check_finite(q, "Q")?;
    check_finite(r, "R")?;
    if let Some(nc) = n_cross {
        check_finite(nc, "N")?;
    }
    let q = symmetric_part(q, "Q")?;
    let r = symmetric_part(r, "R")?;
    let r_chol = cholesky_spd(&r, "R")?;
    match n_cross {
        None => check_psd(&q, "Q")?,
        Some(nc) => {
            let mut big = DMatrix::<f64>::zeros(n + m, n + m);
            big.view_mut((0, 0), (n, n)).copy_from(&q);
            big.view_mut((0, n), (n, m)).copy_from(nc);
            big.view_mut((n, 0), (m, n)).copy_from(&nc.transpose());
            big.view_mut((n, n), (m, m)).copy_from(&r);
            check_psd(&big, "[[Q N];[Nᵀ R]]")?;
        }
    }
    Ok(RiccatiInputs { n, m, q, r, r_chol })
}

/// Eliminates the cross term: returns `(A − B R⁻¹ Nᵀ, Q − N R⁻¹ Nᵀ, F)` where
/// `F = B L⁻ᵀ` (`R = L Lᵀ`) so that `B R⁻¹ Bᵀ = F Fᵀ`; without a cross
/// term, `A` and `Q` themselves (borrowed, not copied).
pub(crate) fn eliminate_cross_term<'a>(
    a: &'a DMatrix<f64>,
    b: &DMatrix<f64>,
    inp: &'a RiccatiInputs,
    n_cross: Option<&DMatrix<f64>>,
) -> (Cow<'a, DMatrix<f64>>, Cow<'a, DMatrix<f64>>, DMatrix<f64>) {
    // F = B L⁻ᵀ  ⇔  L Fᵀ = Bᵀ.
    let mut ft = b.transpose();
    solve_lower_in_place(&inp.r_chol, &mut ft);
    let f = ft.transpose();
    match n_cross {
        None => (Cow::Borrowed(a), Cow::Borrowed(&inp.q), f),
        Some(nc) => {
            // E = L⁻¹ Nᵀ, so N R⁻¹ Nᵀ = Eᵀ E and B R⁻¹ Nᵀ = F E.
            let mut e = nc.transpose();
            solve_lower_in_place(&inp.r_chol, &mut e);
            let a_t = a - &f * &e;
            let mut q_t = &inp.q - e.transpose() * &e;
            symmetrize(&mut q_t);
            (Cow::Owned(a_t), Cow::Owned(q_t), f)
        }
    }
}
