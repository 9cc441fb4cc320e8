//! Frequency response of a state-space loop by one Hessenberg reduction.
//!
//! `A = Q H Qᵀ` with `H` upper Hessenberg and `Q` orthogonal (Householder,
//! nalgebra [`Hessenberg`], `10n³/3` flops once). Then for every point `s`
//!
//! ```text
//! L(s) = C (sI − A)⁻¹ B + D = (C Q) (sI − H)⁻¹ (Qᵀ B) + D,
//! ```
//!
//! and `(sI − H) X = Qᵀ B` is solved by Gaussian elimination with partial
//! pivoting restricted to adjacent rows (the only sub-diagonal entry of a
//! Hessenberg column), `O(n² m)` per point instead of the `O(n³)` of a dense
//! LU — the method of Laub, "Efficient multivariable frequency response
//! computations", IEEE TAC 26(2), 1981 (also MATLAB `freqresp`, SLICOT
//! `TB05AD`). Partial pivoting on a Hessenberg matrix is backward stable
//! like dense LU with partial pivoting.
//!
//! Continuous loops are evaluated at `s = jω`, discrete ones at
//! `z = e^{jωT}`.

use nalgebra::{Complex, DMatrix, Hessenberg};

use super::pivot::negligible;
use super::system::LoopSystem;

/// `L(jω)` (or `L(e^{jωT})`) evaluator built from one Hessenberg reduction.
#[derive(Debug, Clone)]
pub struct FrequencyResponse {
    n: usize,
    m: usize,
    /// `H`, row-major, full `n×n` storage (entries below the sub-diagonal are 0).
    h: Vec<f64>,
    /// `Qᵀ B`, row-major `n×m`.
    qb: Vec<f64>,
    /// `C Q`, row-major `m×n`.
    cq: Vec<f64>,
    /// `D`, row-major `m×m`.
    d: Vec<f64>,
    dt: Option<f64>,
    /// `n ε max|H_ij|`: pivots below `n ε max(|s|, max|H_ij|)` count as zero.
    tiny: f64,
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

impl FrequencyResponse {
    /// Reduces A of the loop to Hessenberg form once.
    pub fn new(sys: &LoopSystem) -> Self {
        let (q, h) = Hessenberg::new(sys.a().clone()).unpack();
        let n = sys.states();
        let hmax = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        Self {
            tiny: n as f64 * f64::EPSILON * hmax,
            n: sys.states(),
            m: sys.channels(),
            h: row_major(&h),
            qb: row_major(&(q.transpose() * sys.b())),
            cq: row_major(&(sys.c() * &q)),
            d: row_major(sys.d()),
            dt: sys.dt(),
        }
    }

    /// Number of loop channels m.
    pub fn channels(&self) -> usize {
        self.m
    }

    /// The Laplace / z-domain point of frequency `omega` (rad/s): `jω`, or
    /// `e^{jωT}` for a discrete loop.
    pub fn point(&self, omega: f64) -> Complex<f64> {
        match self.dt {
            None => Complex::new(0.0, omega),
            Some(t) => Complex::from_polar(1.0, omega * t),
        }
    }

    /// `L` at frequency `omega` (rad/s), `m×m`; `None` where `sI − A` is
    /// singular (a pole of L at that frequency) or the result overflows.
    /// `sI − A` counts as singular when a pivot of its elimination is at most
    /// `n ε max(|s|, max|H_ij|)`: a pole within rounding of the point (e.g. the
    /// eigenvalue `1 ± 10⁻¹⁶` that a ZOH gives a discrete integrator).
    pub fn at(&self, omega: f64) -> Option<DMatrix<Complex<f64>>> {
        self.at_point(self.point(omega))
    }

    /// `L(s)` at any complex point `s`; `None` where `sI − A` is singular or
    /// the result is not finite.
    pub fn at_point(&self, s: Complex<f64>) -> Option<DMatrix<Complex<f64>>> {
        let (n, m) = (self.n, self.m);
        let zero = Complex::new(0.0, 0.0);
        let tiny = self.tiny.max(n as f64 * f64::EPSILON * s.norm());
        // W = sI − H (row-major; only the Hessenberg band is filled) and X = QᵀB.
        let mut w = vec![zero; n * n];
        for i in 0..n {
            let j0 = i.saturating_sub(1);
            for j in j0..n {
                w[i * n + j] = Complex::new(-self.h[i * n + j], 0.0);
            }
            w[i * n + i] += s;
        }
        let mut x: Vec<Complex<f64>> = self.qb.iter().map(|v| Complex::new(*v, 0.0)).collect();
        // Elimination of the sub-diagonal with adjacent-row pivoting.
        for k in 0..n.saturating_sub(1) {
            let (p, q) = (k * n, (k + 1) * n);
            if w[q + k].norm_sqr() > w[p + k].norm_sqr() {
                for j in k..n {
                    w.swap(p + j, q + j);
                }
                for j in 0..m {
                    x.swap(k * m + j, (k + 1) * m + j);
                }
            }
            let piv = w[p + k];
            if negligible(piv, tiny) {
                return None;
            }
            let l = w[q + k] / piv;
            if l != zero {
                let (top, bottom) = w.split_at_mut(q);
                for (b, t) in bottom[k + 1..n].iter_mut().zip(&top[p + k + 1..p + n]) {
                    *b -= l * t;
                }
                for j in 0..m {
                    let v = x[k * m + j];
                    x[(k + 1) * m + j] -= l * v;
                }
            }
            w[q + k] = zero;
        }
        // Back substitution with the upper triangle.
        for i in (0..n).rev() {
            let piv = w[i * n + i];
            if negligible(piv, tiny) {
                return None;
            }
            let inv = piv.inv();
            for j in 0..m {
                let mut acc = x[i * m + j];
                for k in i + 1..n {
                    acc -= w[i * n + k] * x[k * m + j];
                }
                x[i * m + j] = acc * inv;
            }
        }
        // L = (C Q) X + D.
        let mut out = DMatrix::<Complex<f64>>::zeros(m, m);
        for r in 0..m {
            for c in 0..m {
                let mut acc = Complex::new(self.d[r * m + c], 0.0);
                for k in 0..n {
                    acc += x[k * m + c] * self.cq[r * n + k];
                }
                out[(r, c)] = acc;
            }
        }
        out.iter()
            .all(|v| v.re.is_finite() && v.im.is_finite())
            .then_some(out)
    }
}
