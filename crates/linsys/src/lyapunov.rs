//! Continuous Lyapunov and discrete Lyapunov (Stein) equations by the
//! Bartels–Stewart algorithm.
//!
//! R. H. Bartels and G. W. Stewart, "Solution of the matrix equation
//! AX + XB = C", *Comm. ACM* 15(9), 1972: reduce `A` to real Schur form
//! `A = U T Uᵀ` (`T` upper quasi-triangular with 1×1 and 2×2 diagonal blocks),
//! transform the right-hand side, solve the quasi-triangular equation block by
//! block (each block a Sylvester system of order ≤ 4), and transform back. The
//! discrete variant follows the same back-substitution pattern (Barraud 1977).

use nalgebra::DMatrix;

use super::error::LinalgError;
use super::quasi_triangular::diagonal_blocks;
use super::schur;
use super::validate::{check_finite, check_shape, check_square};

/// Solves the continuous Lyapunov equation `A X + X Aᵀ = Q` (SciPy's
/// `solve_continuous_lyapunov` convention) by Bartels–Stewart.
///
/// `Q` need not be symmetric; if it is, so is `X`. Returns `X` and the relative
/// residual `‖A X + X Aᵀ − Q‖_F / (‖A X‖_F + ‖X Aᵀ‖_F + ‖Q‖_F)` (0 when the
/// denominator is 0).
///
/// # Errors
/// Shape mismatch, non-finite input, Schur failure, or a singular equation
/// (`λᵢ(A) + λⱼ(A) ≈ 0` for some pair of eigenvalues).
pub fn solve_continuous_lyapunov(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, f64), LinalgError> {
    let n = check_square(a, "A")?;
    check_shape(q, "Q", n, n)?;
    check_finite(a, "A")?;
    check_finite(q, "Q")?;
    let x = lyap_unchecked(a, q)?;
    let ax = a * &x;
    let xat = &x * a.transpose();
    let res = &ax + &xat - q;
    let den = ax.norm() + xat.norm() + q.norm();
    Ok((x, rel(res.norm(), den)))
}

/// Solves the discrete Lyapunov (Stein) equation `A X Aᵀ − X + Q = 0`
/// (SciPy's `solve_discrete_lyapunov` convention) by the Bartels–Stewart-type
/// algorithm on the real Schur form of `A`.
///
/// Returns `X` and the relative residual
/// `‖A X Aᵀ − X + Q‖_F / (‖A X Aᵀ‖_F + ‖X‖_F + ‖Q‖_F)`.
///
/// # Errors
/// Shape mismatch, non-finite input, Schur failure, or a singular equation
/// (`λᵢ(A) λⱼ(A) ≈ 1`).
pub fn solve_discrete_lyapunov(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, f64), LinalgError> {
    let n = check_square(a, "A")?;
    check_shape(q, "Q", n, n)?;
    check_finite(a, "A")?;
    check_finite(q, "Q")?;
    let x = stein_unchecked(a, q)?;
    let axa = a * &x * a.transpose();
    let res = &axa - &x + q;
    let den = axa.norm() + x.norm() + q.norm();
    Ok((x, rel(res.norm(), den)))
}

pub(crate) fn rel(num: f64, den: f64) -> f64 {
    if den > 0.0 { num / den } else { num }
}

/// Real Schur form `A = U T Uᵀ`, returned as `(U, T)`.
fn real_schur(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), LinalgError> {
    let n = a.nrows();
    schur::real_schur(a.clone(), f64::EPSILON, 100 * n.max(10)).ok_or(LinalgError::NoConvergence {
        method: "real Schur decomposition (Francis QR)",
        iterations: 100 * n.max(10),
        residual: f64::NAN,
    })
}

/// Solves the `k×k` system `M x = b` (`k ≤ 4`, row-major `M`) by Gaussian
/// elimination with partial pivoting. Returns `false` if `M` is numerically
/// singular relative to `scale`.
fn small_solve(m: &mut [f64; 16], b: &mut [f64; 4], k: usize, scale: f64) -> bool {
    let tiny = f64::EPSILON * scale.max(f64::MIN_POSITIVE) * 1e-2;
    for c in 0..k {
        let mut p = c;
        for r in c + 1..k {
            if m[r * 4 + c].abs() > m[p * 4 + c].abs() {
                p = r;
            }
        }
        if m[p * 4 + c].is_nan() || m[p * 4 + c].abs() <= tiny {
            return false;
        }
        if p != c {
            for j in 0..k {
                m.swap(c * 4 + j, p * 4 + j);
            }
            b.swap(c, p);
        }
        for r in c + 1..k {
            let f = m[r * 4 + c] / m[c * 4 + c];
            for j in c..k {
                m[r * 4 + j] -= f * m[c * 4 + j];
            }
            b[r] -= f * b[c];
        }
    }
    for c in (0..k).rev() {
        let mut s = b[c];
        for j in c + 1..k {
            s -= m[c * 4 + j] * b[j];
        }
        b[c] = s / m[c * 4 + c];
    }
    true
}

/// `A X + X Aᵀ = Q` without input checks (`A` square and finite: the
/// caller checks).
pub(crate) fn lyap_unchecked(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LinalgError> {
    if a.nrows() == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let (u, t) = real_schur(a)?;
    lyap_in_schur_form(&u, &t, q)
}

/// `A X + X Aᵀ = Q` with `A = U T Uᵀ`.
fn lyap_in_schur_form(
    u: &DMatrix<f64>,
    t: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LinalgError> {
    let n = t.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let c = u.transpose() * q * u;
    let bl = diagonal_blocks(t);
    let scale = t.norm();
    let mut y = DMatrix::<f64>::zeros(n, n);
    // T Y + Y Tᵀ = C, solved for block columns j from the last, and within a
    // block column for block rows i from the last:
    // T_ii Y_ij + Y_ij T_jjᵀ = C_ij − Σ_{l>i} T_il Y_lj − Σ_{k>j} Y_ik T_jkᵀ.
    for &(j0, q_sz) in bl.iter().rev() {
        for &(i0, p_sz) in bl.iter().rev() {
            let mut rhs = [0.0; 4];
            for b in 0..q_sz {
                for a_ in 0..p_sz {
                    let (i, j) = (i0 + a_, j0 + b);
                    let mut s = c[(i, j)];
                    for l in i0 + p_sz..n {
                        s -= t[(i, l)] * y[(l, j)];
                    }
                    for k in j0 + q_sz..n {
                        s -= y[(i, k)] * t[(j, k)];
                    }
                    rhs[a_ + p_sz * b] = s;
                }
            }
            // Kronecker form: (I_q ⊗ T_ii + T_jj ⊗ I_p) vec(Y_ij).
            let k = p_sz * q_sz;
            let mut m = [0.0; 16];
            for b in 0..q_sz {
                for a_ in 0..p_sz {
                    let r = a_ + p_sz * b;
                    for b2 in 0..q_sz {
                        for a2 in 0..p_sz {
                            let cidx = a2 + p_sz * b2;
                            let mut v = 0.0;
                            if b == b2 {
                                v += t[(i0 + a_, i0 + a2)];
                            }
                            if a_ == a2 {
                                v += t[(j0 + b, j0 + b2)];
                            }
                            m[r * 4 + cidx] = v;
                        }
                    }
                }
            }
            if !small_solve(&mut m, &mut rhs, k, scale) {
                return Err(LinalgError::Singular {
                    equation: "continuous Lyapunov equation",
                    reason: "A has eigenvalues with λᵢ + λⱼ ≈ 0",
                });
            }
            for b in 0..q_sz {
                for a_ in 0..p_sz {
                    y[(i0 + a_, j0 + b)] = rhs[a_ + p_sz * b];
                }
            }
        }
    }
    back_transform(u, &y, "continuous Lyapunov equation")
}

/// `A X Aᵀ − X + Q = 0` without input checks.
pub(crate) fn stein_unchecked(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LinalgError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let (u, t) = real_schur(a)?;
    let c = u.transpose() * q * &u;
    let bl = diagonal_blocks(&t);
    let scale = 1.0 + t.norm() * t.norm();
    let mut y = DMatrix::<f64>::zeros(n, n);
    let mut w = DMatrix::<f64>::zeros(n, 2);
    // T Y Tᵀ − Y = −C. For block column j let W = Σ_{k>j} Y_{:,k} T_jkᵀ; then
    // T_ii Y_ij T_jjᵀ − Y_ij = −C_ij − Σ_{l>i} T_il Y_lj T_jjᵀ − Σ_{l≥i} T_il W_l.
    for &(j0, q_sz) in bl.iter().rev() {
        for b in 0..q_sz {
            let j = j0 + b;
            for r in 0..n {
                let mut s = 0.0;
                for k in j0 + q_sz..n {
                    s += y[(r, k)] * t[(j, k)];
                }
                w[(r, b)] = s;
            }
        }
        for &(i0, p_sz) in bl.iter().rev() {
            // E = Σ_{l>i} T_il Y_lj (p×q).
            let mut e = [[0.0; 2]; 2];
            for (a_, erow) in e.iter_mut().enumerate().take(p_sz) {
                for (b, ev) in erow.iter_mut().enumerate().take(q_sz) {
                    let mut s = 0.0;
                    for l in i0 + p_sz..n {
                        s += t[(i0 + a_, l)] * y[(l, j0 + b)];
                    }
                    *ev = s;
                }
            }
            let mut rhs = [0.0; 4];
            for b in 0..q_sz {
                for a_ in 0..p_sz {
                    let i = i0 + a_;
                    let mut s = -c[(i, j0 + b)];
                    // (E T_jjᵀ)_{a b} = Σ_b2 E_{a b2} T_jj[b, b2].
                    for (b2, ev) in e[a_].iter().enumerate().take(q_sz) {
                        s -= ev * t[(j0 + b, j0 + b2)];
                    }
                    for l in i0..n {
                        s -= t[(i, l)] * w[(l, b)];
                    }
                    rhs[a_ + p_sz * b] = s;
                }
            }
            // Kronecker form: (T_jj ⊗ T_ii − I) vec(Y_ij).
            let k = p_sz * q_sz;
            let mut m = [0.0; 16];
            for b in 0..q_sz {
                for a_ in 0..p_sz {
                    let r = a_ + p_sz * b;
                    for b2 in 0..q_sz {
                        for a2 in 0..p_sz {
                            let cidx = a2 + p_sz * b2;
                            let mut v = t[(j0 + b, j0 + b2)] * t[(i0 + a_, i0 + a2)];
                            if r == cidx {
                                v -= 1.0;
                            }
                            m[r * 4 + cidx] = v;
                        }
                    }
                }
            }
            if !small_solve(&mut m, &mut rhs, k, scale) {
                return Err(LinalgError::Singular {
                    equation: "discrete Lyapunov (Stein) equation",
                    reason: "A has eigenvalues with λᵢ λⱼ ≈ 1",
                });
            }
            for b in 0..q_sz {
                for a_ in 0..p_sz {
                    y[(i0 + a_, j0 + b)] = rhs[a_ + p_sz * b];
                }
            }
        }
    }
    back_transform(&u, &y, "discrete Lyapunov (Stein) equation")
}

/// `X = U Y Uᵀ` from the Schur-basis solution `Y`, or an error naming
/// `equation` if it overflowed.
fn back_transform(
    u: &DMatrix<f64>,
    y: &DMatrix<f64>,
    equation: &'static str,
) -> Result<DMatrix<f64>, LinalgError> {
    let x = u * y * u.transpose();
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(LinalgError::Singular {
            equation,
            reason: "the solution overflowed",
        })
    }
}
