//! The loop transfer `L = C (sI − A)⁻¹ B + D` (or `C (zI − A)⁻¹ B + D` with
//! `z = e^{sT}` for a discrete loop of sample time `T`), validated once, and
//! the stability of its unit negative feedback `feedback(L, I)`.
//!
//! With `u = −y` the closed loop is `ẋ = A_cl x`,
//! `A_cl = A − B (I + D)⁻¹ C` (MATLAB `feedback(L, eye(m))`, python-control
//! `feedback(L, 1)`); it must be Hurwitz (continuous) or Schur (discrete) for
//! any margin to be defined.

use nalgebra::{Complex, DMatrix, Schur};

use super::error::MarginError;
use crate::LinalgError;
use crate::validate::{check_finite, check_shape, check_square};

/// A square loop transfer in state space, continuous or discrete.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSystem {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    dt: Option<f64>,
}

impl LoopSystem {
    /// Validates `(A, B, C, D)` and the sample time: A is `n×n` with `n ≥ 1`,
    /// B `n×m`, C `m×n`, D `m×m`, every entry finite, and `dt` (seconds, a
    /// discrete loop) finite and positive when given.
    ///
    /// # Errors
    /// [`MarginError::Input`] naming the matrix (shape, non-finite entry) or
    /// `dt`, [`MarginError::NotSquare`], [`MarginError::NoStates`].
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        dt: Option<f64>,
    ) -> Result<Self, MarginError> {
        let n = check_square(&a, "A")?;
        if n == 0 {
            return Err(MarginError::NoStates);
        }
        let m = b.ncols();
        check_shape(&b, "B", n, m)?;
        let p = c.nrows();
        check_shape(&c, "C", p, n)?;
        if p != m {
            return Err(MarginError::NotSquare {
                outputs: p,
                inputs: m,
            });
        }
        if m == 0 {
            return Err(LinalgError::InvalidArgument {
                name: "B",
                reason: "the loop needs at least one input (B has no column)",
            }
            .into());
        }
        check_shape(&d, "D", m, m)?;
        for (mat, name) in [(&a, "A"), (&b, "B"), (&c, "C"), (&d, "D")] {
            check_finite(mat, name)?;
        }
        if let Some(t) = dt
            && !(t.is_finite() && t > 0.0)
        {
            return Err(LinalgError::InvalidArgument {
                name: "dt",
                reason: "the sample time must be finite and positive (seconds)",
            }
            .into());
        }
        Ok(Self { a, b, c, d, dt })
    }

    /// State matrix A.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Input matrix B.
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Output matrix C.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Feedthrough D.
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// Sample time (s) of a discrete loop; `None` for a continuous one.
    pub fn dt(&self) -> Option<f64> {
        self.dt
    }
    /// Number of states n.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of loop channels m (inputs = outputs).
    pub fn channels(&self) -> usize {
        self.b.ncols()
    }

    /// The closed-loop state matrix `A − B (I + D)⁻¹ C` of `feedback(L, I)`.
    ///
    /// # Errors
    /// [`MarginError::IllPosed`] when `I + D` is singular.
    pub fn closed_loop_matrix(&self) -> Result<DMatrix<f64>, MarginError> {
        let m = self.channels();
        let ipd = DMatrix::<f64>::identity(m, m) + &self.d;
        let x = ipd
            .lu()
            .solve(&self.c)
            .ok_or_else(|| MarginError::IllPosed {
                what: "I + D".into(),
            })?;
        let acl = &self.a - &self.b * x;
        if acl.iter().all(|v| v.is_finite()) {
            Ok(acl)
        } else {
            Err(MarginError::IllPosed {
                what: "I + D".into(),
            })
        }
    }

    /// Checks that `feedback(L, I)` is stable: every eigenvalue of
    /// [`Self::closed_loop_matrix`] has a negative real part (continuous) or
    /// modulus below 1 (discrete). Returns those eigenvalues.
    ///
    /// # Errors
    /// [`MarginError::UnstableClosedLoop`] with the most unstable pole,
    /// [`MarginError::IllPosed`], [`MarginError::NoConvergence`].
    pub fn check_closed_loop_stable(&self) -> Result<Vec<Complex<f64>>, MarginError> {
        let ev = eigenvalues(
            &self.closed_loop_matrix()?,
            self.dt,
            "closed-loop Schur iteration",
        )?;
        let discrete = self.dt.is_some();
        let badness = |z: &Complex<f64>| if discrete { z.norm() - 1.0 } else { z.re };
        if let Some(worst) = ev
            .iter()
            .copied()
            .max_by(|x, y| badness(x).total_cmp(&badness(y)))
            && badness(&worst) >= 0.0
        {
            return Err(MarginError::UnstableClosedLoop {
                re: worst.re,
                im: worst.im,
                where_: if discrete {
                    "is on or outside the unit circle"
                } else {
                    "has a non-negative real part"
                },
            });
        }
        Ok(ev)
    }
}

/// Eigenvalues of a real square matrix (Schur form); all finite.
///
/// For the state matrix of a discrete loop (`dt = Some(T)`) whose Schur
/// iteration does not converge — a fast-sampled loop has every eigenvalue
/// clustered near `z = 1`, where nalgebra's shifted QR can stall — they are
/// computed in delta form instead: the eigenvalues μ of `(M − I)/T` give
/// `z = 1 + T μ` (the same spectrum, spread out by `1/T`).
pub(crate) fn eigenvalues(
    m: &DMatrix<f64>,
    dt: Option<f64>,
    what: &'static str,
) -> Result<Vec<Complex<f64>>, MarginError> {
    match (schur_eigenvalues(m.clone(), what), dt) {
        (Err(MarginError::NoConvergence { .. }), Some(t)) => {
            let n = m.nrows();
            let delta = (m - DMatrix::<f64>::identity(n, n)) / t;
            Ok(schur_eigenvalues(delta, what)?
                .into_iter()
                .map(|mu| Complex::new(1.0, 0.0) + mu * t)
                .collect())
        }
        (r, _) => r,
    }
}

fn schur_eigenvalues(
    m: DMatrix<f64>,
    what: &'static str,
) -> Result<Vec<Complex<f64>>, MarginError> {
    let ev = robust_schur_eigenvalues(m).ok_or(MarginError::NoConvergence { what })?;
    // Overflow inside the iteration (entries near f64::MAX) is a failure too.
    if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Ok(ev)
    } else {
        Err(MarginError::NoConvergence { what })
    }
}

/// Eigenvalues from the real Schur form (nalgebra's Francis QR) with the
/// iteration budget of LAPACK's `dhseqr` (30·max(10, n) sweeps in all).
/// Where the iteration stalls — it does on some badly scaled 20–60-state
/// loops with motor-lag and delay states — it is run again after
/// Parlett–Reinsch balancing (an exact diagonal similarity by powers of 2,
/// what LAPACK's `dgeev` does by default), then with the deflation
/// tolerance relaxed from ε to 64 ε (balanced, then not). `None` when all
/// stall. Balancing is skipped for a matrix with entries beyond 1e150 (or
/// not finite): its power-of-2 scaling would overflow and never settle.
pub fn robust_schur_eigenvalues(m: DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let budget = 30 * m.nrows().max(10);
    let schur = |a: &DMatrix<f64>, eps: f64| {
        Schur::try_new(a.clone(), eps, budget)
            .map(|s| s.complex_eigenvalues().iter().copied().collect())
    };
    if let Some(ev) = schur(&m, f64::EPSILON) {
        return Some(ev);
    }
    if m.iter().all(|v| v.abs() < 1e150) {
        let mut balanced = m.clone();
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
        if let Some(ev) =
            schur(&balanced, f64::EPSILON).or_else(|| schur(&balanced, 64.0 * f64::EPSILON))
        {
            return Some(ev);
        }
    }
    schur(&m, 64.0 * f64::EPSILON)
}
