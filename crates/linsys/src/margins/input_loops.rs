//! The m loops of a state feedback `u = −K x` on `ẋ = A x + B u`, each
//! broken at one plant input with the other inputs closed, evaluated from
//! ONE real Schur form of the closed loop instead of a Hessenberg reduction
//! per loop.
//!
//! Loop i is `L_i(s) = k_i (sI − A_i)⁻¹ b_i` with `A_i = A − B K + b_i k_i`
//! (`k_i` row i of K, `b_i` column i of B; the negative-feedback convention
//! of [`super`]). `A_i` is a rank-one update of the closed loop
//! `A_cl = A − B K`, so with `R(s) = (sI − A_cl)⁻¹` and the input's
//! complementary sensitivity `T_i(s) = k_i R(s) b_i`, Sherman–Morrison,
//! `(sI − A_cl − b_i k_i)⁻¹ = R + R b_i k_i R / (1 − k_i R b_i)`, gives
//!
//! ```text
//! L_i = T_i + T_i² / (1 − T_i) = T_i / (1 − T_i)
//! ```
//!
//! (closing L_i by unit negative feedback returns `L_i/(1 + L_i) = T_i`, the
//! closed loop seen from input i). With the real Schur form
//! `A_cl = U S Uᵀ` (U orthogonal, S upper quasi-triangular, nalgebra
//! [`Schur`], once), `T_i(s) = (k_i U) (sI − S)⁻¹ (Uᵀ b_i)`: one
//! quasi-triangular back substitution per point, `n²/2` complex-by-real
//! multiply-adds, for every loop, instead of a Hessenberg reduction per
//! loop and an `O(n²)` elimination plus substitution in complex arithmetic
//! per point (Laub 1981, [`super::FrequencyResponse`]). The substitution is
//! backward stable (U is orthogonal), as the Hessenberg solve is.
//!
//! **Accuracy.** The formula loses what `1 − T_i` loses to cancellation:
//! a relative error δ in `T_i` gives `δ |1 + L_i|` in `L_i` (to first order,
//! `dL/L = dT / (T (1 − T))` and `1/(1 − T) = 1 + L`). Where
//! `|1 + L_i| > `[`AMPLIFICATION_LIMIT`] — large loop gain, e.g. near an
//! integrator of `L_i` — or the substitution meets a pivot within rounding
//! of zero, the point is evaluated instead from `L_i`'s own realization by
//! the Hessenberg method (built on first need), exactly as the per-loop
//! path does. Elsewhere `L_i` agrees with that path to about
//! `|1 + L_i| · δ` with δ the rounding of the substitution (backward
//! stable, so δ is of the order of ε times the condition of `sI − A_cl`).
//! The margins, refined to machine precision from these values, agree with
//! the per-loop path to 10⁻⁹ relative on random 40–72-state feedbacks
//! (tested), and to 7·10⁻¹² on the seeded 48×4, 96×4 and 300×30 systems of
//! `bench/compare.py --dense` (docs/PERFORMANCE.md, target 4).
//!
//! Below [`SHARED_SCHUR_STATES`] states the per-loop path is kept: it is
//! as fast there, and it leaves every margin of the small loops quadlab
//! reports (the 12-state quadrotor and its loops with motor lag and
//! delay) the same bits as before.
//!
//! On either path the m loops are analysed in parallel (rayon): each
//! depends only on the shared, read-only closed loop, so the margins are
//! the same bits on any number of threads.

use std::cell::OnceCell;

use nalgebra::{Complex, DMatrix};
use rayon::prelude::*;

use super::error::MarginError;
use super::freqresp::FrequencyResponse;
use super::pivot::negligible;
use super::system::{LoopSystem, eigenvalues};
use super::{LoopMargins, MarginOptions, channel_margins, grid, integrator_tolerance};
use crate::LinalgError;
use crate::quasi_triangular::diagonal_blocks;
#[cfg(doc)]
use crate::schur::schur_eigenvalues;
use crate::schur::{quasi_triangular_eigenvalues, real_schur};
use crate::validate::{check_finite, check_shape, check_square};

/// Systems with at least this many states evaluate their input loops from
/// the shared Schur form (see the module docs).
pub const SHARED_SCHUR_STATES: usize = 32;

/// Largest `|1 + L_i| = 1/|1 − T_i|` at which `L_i = T_i/(1 − T_i)` is
/// used; beyond it the point is evaluated from `L_i`'s own realization.
pub const AMPLIFICATION_LIMIT: f64 = 1e4;

/// The loop margins of every plant input of the state feedback
/// `u = −K x` (loop broken at input i, the other inputs closed), in input
/// order; each is what [`super::loop_margins`] gives for the SISO loop
/// `(A − B K + b_i k_i, b_i, k_i, 0)`. The closed loop `A − B K` must be
/// stable; its eigenvalues are computed once (from the shared Schur form
/// of `A − B K`, or on the loop of input 0 below [`SHARED_SCHUR_STATES`]).
///
/// # Errors
/// [`MarginError::Input`] for shapes (A n×n, B n×m, K m×n) or non-finite
/// entries, [`MarginError::UnstableClosedLoop`],
/// [`MarginError::NoConvergence`].
pub fn state_feedback_margins(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    opts: &MarginOptions,
) -> Result<Vec<LoopMargins>, MarginError> {
    let n = check_square(a, "A")?;
    let m = b.ncols();
    check_shape(b, "B", n, m)?;
    check_shape(k, "K", m, n)?;
    for (mat, name) in [(a, "A"), (b, "B"), (k, "K")] {
        check_finite(mat, name)?;
    }
    if m == 0 {
        return Err(LinalgError::InvalidArgument {
            name: "B",
            reason: "the loop needs at least one input (B has no column)",
        }
        .into());
    }
    let acl = a - b * k;
    let loop_of = |i: usize| {
        let bi = b.column(i).into_owned();
        let ki = k.row(i).into_owned();
        LoopSystem::new(
            &acl + &bi * &ki,
            DMatrix::from_column_slice(n, 1, bi.as_slice()),
            DMatrix::from_row_slice(1, n, ki.transpose().as_slice()),
            DMatrix::zeros(1, 1),
            None,
        )
    };
    super::check_skew(opts)?;
    let first = loop_of(0)?;
    let shared = (n >= SHARED_SCHUR_STATES)
        .then(|| SharedSchur::new(&acl, b, k))
        .flatten();
    // The shared Schur form has the closed loop's eigenvalues on its
    // diagonal; without it they are computed on the loop of input 0.
    let closed_loop_poles = match shared.as_ref().map(SharedSchur::eigenvalues) {
        Some(ev) if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) => {
            first.check_stable_poles(&ev)?;
            ev
        }
        _ => first.check_closed_loop_stable()?,
    };
    let Some(shared) = shared else {
        return in_input_order(m, |i| {
            let li = if i == 0 { first.clone() } else { loop_of(i)? };
            let report = super::loop_margins_with_closed_loop(&li, opts, &closed_loop_poles)?;
            let mut lm = report.loops.into_iter().next().expect("one channel");
            lm.channel = i;
            Ok(lm)
        });
    };
    in_input_order(m, |i| {
        let li = if i == 0 { first.clone() } else { loop_of(i)? };
        li.check_stable_poles(&closed_loop_poles)?;
        let li_poles = eigenvalues(li.a(), None, "open-loop Schur iteration")?;
        let mut poles = closed_loop_poles.clone();
        poles.extend(li_poles.iter().copied());
        let zero_tol = integrator_tolerance(&li);
        let grid = grid::frequency_grid(&poles, None, zero_tol);
        let direct: OnceCell<FrequencyResponse> = OnceCell::new();
        let eval = |w: f64| {
            shared.loop_value(i, w).or_else(|| {
                direct
                    .get_or_init(|| FrequencyResponse::new(&li))
                    .at(w)
                    .map(|l| l[(0, 0)])
            })
        };
        channel_margins(i, &li, &li_poles, &grid, zero_tol, opts, &eval)
    })
}

/// `margins(i)` of inputs `0..m`, computed in parallel (rayon; each
/// input's loop is independent of the others', so the figures do not
/// depend on the threads) and returned in input order; the error of the
/// first input that fails, as a loop over the inputs would return it.
fn in_input_order(
    m: usize,
    margins: impl Fn(usize) -> Result<LoopMargins, MarginError> + Sync,
) -> Result<Vec<LoopMargins>, MarginError> {
    let each: Vec<Result<LoopMargins, MarginError>> =
        (0..m).into_par_iter().map(&margins).collect();
    each.into_iter().collect()
}

/// `A − B K = U S Uᵀ` with `K U` and `Uᵀ B`, for `T_i(jω)` of every input.
#[derive(Debug, Clone)]
pub(crate) struct SharedSchur {
    n: usize,
    /// S, column-major `n×n` (quasi-upper-triangular).
    s: Vec<f64>,
    /// Diagonal blocks of S, top to bottom: (first row, 1 or 2).
    blocks: Vec<(usize, usize)>,
    /// `Uᵀ B`, column-major `n×m` (column i is `Uᵀ b_i`).
    ub: Vec<f64>,
    /// `(K U)ᵀ`, column-major `n×m` (column i is `(k_i U)ᵀ`).
    ku: Vec<f64>,
    /// `n ε max|S_ij|`: pivots below `n ε max(|s|, max|S_ij|)` count as zero.
    tiny: f64,
}

impl SharedSchur {
    /// The real Schur form of `acl` (`None` when its iteration does not
    /// converge within LAPACK's budget of 30 sweeps per eigenvalue).
    pub(crate) fn new(acl: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>) -> Option<Self> {
        let n = acl.nrows();
        let (u, s) = real_schur(acl.clone(), f64::EPSILON, 30 * n.max(10))?;
        let blocks = diagonal_blocks(&s);
        let smax = s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        Some(Self {
            n,
            tiny: n as f64 * f64::EPSILON * smax,
            blocks,
            ub: (u.transpose() * b).as_slice().to_vec(),
            ku: (k * &u).transpose().as_slice().to_vec(),
            s: s.as_slice().to_vec(),
        })
    }

    /// The eigenvalues of `A − B K`, read off `S` as [`schur_eigenvalues`]
    /// reads them (the same bits as [`crate::eigenvalues`] of `A − B K`
    /// below [`crate::BLOCKED_EIGEN_ORDER`] states).
    pub(crate) fn eigenvalues(&self) -> Vec<Complex<f64>> {
        quasi_triangular_eigenvalues(&DMatrix::from_column_slice(self.n, self.n, &self.s))
    }

    /// `T_i(s) = k_i (sI − A_cl)⁻¹ b_i` at the point `s`; `None` where a
    /// pivot of the substitution is within rounding of zero (a closed-loop
    /// pole at `s`) or the value is not finite.
    pub(crate) fn complementary(&self, i: usize, s: Complex<f64>) -> Option<Complex<f64>> {
        let n = self.n;
        let tiny = self.tiny.max(n as f64 * f64::EPSILON * s.norm());
        // (sI − S) x = Uᵀ b_i from the bottom block up; x split into real
        // and imaginary parts so the column updates are real axpys.
        let mut xr = self.ub[i * n..(i + 1) * n].to_vec();
        let mut xi = vec![0.0; n];
        let col = |j: usize| &self.s[j * n..(j + 1) * n];
        for &(j, size) in self.blocks.iter().rev() {
            if size == 1 {
                let d = Complex::new(s.re - col(j)[j], s.im);
                if negligible(d, tiny) {
                    return None;
                }
                let x = Complex::new(xr[j], xi[j]) / d;
                xr[j] = x.re;
                xi[j] = x.im;
                axpy(&mut xr[..j], &mut xi[..j], &col(j)[..j], x);
            } else {
                // [[s − s00, −s01], [−s10, s − s11]] [x0; x1] = [c0; c1]
                // by Gaussian elimination with partial pivoting.
                let (c0, c1) = (col(j), col(j + 1));
                let mut m = [
                    [s - c0[j], Complex::new(-c1[j], 0.0)],
                    [Complex::new(-c0[j + 1], 0.0), s - c1[j + 1]],
                ];
                let mut r = [
                    Complex::new(xr[j], xi[j]),
                    Complex::new(xr[j + 1], xi[j + 1]),
                ];
                if m[1][0].norm_sqr() > m[0][0].norm_sqr() {
                    m.swap(0, 1);
                    r.swap(0, 1);
                }
                if negligible(m[0][0], tiny) {
                    return None;
                }
                let l = m[1][0] / m[0][0];
                let p = m[1][1] - l * m[0][1];
                if negligible(p, tiny) {
                    return None;
                }
                let x1 = (r[1] - l * r[0]) / p;
                let x0 = (r[0] - m[0][1] * x1) / m[0][0];
                xr[j] = x0.re;
                xi[j] = x0.im;
                xr[j + 1] = x1.re;
                xi[j + 1] = x1.im;
                axpy(&mut xr[..j], &mut xi[..j], &c0[..j], x0);
                axpy(&mut xr[..j], &mut xi[..j], &c1[..j], x1);
            }
        }
        let ku = &self.ku[i * n..(i + 1) * n];
        let re: f64 = ku.iter().zip(&xr).map(|(k, x)| k * x).sum();
        let im: f64 = ku.iter().zip(&xi).map(|(k, x)| k * x).sum();
        (re.is_finite() && im.is_finite()).then_some(Complex::new(re, im))
    }

    /// `L_i(jω) = T_i/(1 − T_i)`; `None` where that formula is not used (a
    /// pivot within rounding of zero, or `|1 + L_i|` above
    /// [`AMPLIFICATION_LIMIT`]: see the module docs).
    pub(crate) fn loop_value(&self, i: usize, omega: f64) -> Option<Complex<f64>> {
        let t = self.complementary(i, Complex::new(0.0, omega))?;
        let sens = Complex::new(1.0, 0.0) - t;
        (sens.norm() * AMPLIFICATION_LIMIT >= 1.0).then(|| t / sens)
    }
}

/// `(xr, xi) += col · x` for a real column and a complex scalar `x`
/// (the rows above a solved block, `rhs_j += S_jk x_k`).
fn axpy(xr: &mut [f64], xi: &mut [f64], col: &[f64], x: Complex<f64>) {
    for ((r, i), c) in xr.iter_mut().zip(xi.iter_mut()).zip(col) {
        *r += c * x.re;
        *i += c * x.im;
    }
}
