//! The loop transfer `L = C (sI − A)⁻¹ B + D` (or `C (zI − A)⁻¹ B + D` with
//! `z = e^{sT}` for a discrete loop of sample time `T`), validated once, and
//! the stability of its unit negative feedback `feedback(L, I)`.
//!
//! With `u = −y` the closed loop is `ẋ = A_cl x`,
//! `A_cl = A − B (I + D)⁻¹ C` (MATLAB `feedback(L, eye(m))`, python-control
//! `feedback(L, 1)`); it must be Hurwitz (continuous) or Schur (discrete) for
//! any margin to be defined.

use nalgebra::{Complex, DMatrix};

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

    /// The SISO loop `L_i` of channel `i` broken with the other channels
    /// closed by unit negative feedback, in state space. With
    /// `P = I − e_i e_iᵀ` and `M = (I + D P)⁻¹`, the input `v` enters at
    /// channel i (`u = e_i v − P y`), so `y = M (C x + D e_i v)` and
    ///
    /// ```text
    /// A_i = A − B P M C,   B_i = B (I − P M D) e_i,
    /// C_i = e_iᵀ M C,      D_i = e_iᵀ M D e_i,
    /// ```
    ///
    /// the transfer `e_iᵀ (I + L P)⁻¹ L e_i`. Evaluating this realization,
    /// rather than forming that expression from the m×m values of `L`,
    /// keeps `L_i` accurate where it is small and `L` is large: a loop whose
    /// other channels hold integrators (`|L| ~ ω⁻²`) while `L_i` has a zero
    /// at `ω = 0` loses every digit of `L_i` to cancellation at low
    /// frequency, and the rounding noise of its phase produces spurious
    /// phase crossings. For m = 1 this is the loop itself.
    ///
    /// # Errors
    /// [`MarginError::IllPosed`] when `I + D P` is singular, and
    /// [`MarginError::Input`] for `i ≥ m`.
    pub fn channel_loop(&self, i: usize) -> Result<LoopSystem, MarginError> {
        let m = self.channels();
        if i >= m {
            return Err(LinalgError::InvalidArgument {
                name: "channel",
                reason: "the channel index must be below the number of loop channels",
            }
            .into());
        }
        if m == 1 {
            return Ok(self.clone());
        }
        let mut p = DMatrix::<f64>::identity(m, m);
        p[(i, i)] = 0.0;
        let ill = || MarginError::IllPosed {
            what: format!("I + D P (loop broken at channel {i}, others closed)"),
        };
        let idp_lu = (DMatrix::<f64>::identity(m, m) + &self.d * &p).lu();
        let mc = idp_lu.solve(&self.c).ok_or_else(ill)?;
        let md = idp_lu.solve(&self.d).ok_or_else(ill)?;
        let a = &self.a - &self.b * &p * &mc;
        let b = (&self.b * (DMatrix::<f64>::identity(m, m) - &p * &md))
            .columns(i, 1)
            .into_owned();
        let c = mc.rows(i, 1).into_owned();
        let d = DMatrix::from_element(1, 1, md[(i, i)]);
        if !(a.iter().chain(b.iter()).chain(c.iter()).chain(d.iter())).all(|v| v.is_finite()) {
            return Err(ill());
        }
        Ok(LoopSystem {
            a,
            b,
            c,
            d,
            dt: self.dt,
        })
    }

    /// The sensitivity `S = (I + L)⁻¹` in state space: with
    /// `M = (I + D)⁻¹`, `A_S = A − B M C` (the closed loop), `B_S = B M`,
    /// `C_S = −M C`, `D_S = M` (from `e = r − y`, `y = C x + D e`).
    /// Evaluating this stable realization keeps `S` accurate where `L` is
    /// large: inverting `I + L(jω)` formed from L's values loses `S` to
    /// rounding there (`|L| ~ ω⁻⁴` for a position loop at low frequency).
    ///
    /// # Errors
    /// [`MarginError::IllPosed`] when `I + D` is singular.
    pub fn sensitivity(&self) -> Result<LoopSystem, MarginError> {
        let m = self.channels();
        let ill = || MarginError::IllPosed {
            what: "I + D".into(),
        };
        let inv = (DMatrix::<f64>::identity(m, m) + &self.d)
            .try_inverse()
            .ok_or_else(ill)?;
        let mc = &inv * &self.c;
        let a = &self.a - &self.b * &mc;
        let b = &self.b * &inv;
        if !(a.iter().chain(b.iter()).chain(inv.iter())).all(|v| v.is_finite()) {
            return Err(ill());
        }
        Ok(LoopSystem {
            a,
            b,
            c: -mc,
            d: inv,
            dt: self.dt,
        })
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
        self.check_stable_poles(&ev)?;
        Ok(ev)
    }

    /// Checks that the closed-loop poles `ev` (the eigenvalues of
    /// [`Self::closed_loop_matrix`], however obtained) all lie in the open
    /// left half plane (continuous) or inside the unit circle (discrete).
    ///
    /// # Errors
    /// [`MarginError::UnstableClosedLoop`] with the most unstable pole.
    pub(crate) fn check_stable_poles(&self, ev: &[Complex<f64>]) -> Result<(), MarginError> {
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
        Ok(())
    }
}

/// Eigenvalues of a real square matrix (Schur form); all finite.
///
/// For the state matrix of a discrete loop (`dt = Some(T)`) whose Schur
/// iteration does not converge — a fast-sampled loop has every eigenvalue
/// clustered near `z = 1`, where nalgebra's shifted QR can stall — they are
/// computed in delta form instead: the eigenvalues μ of `(M − I)/T` give
/// `z = 1 + T μ` (the same spectrum, spread out by `1/T`). When that (or,
/// continuous, the plain iteration) still stalls — many repeated
/// eigenvalues at exactly 0 or 1, e.g. a PID cascade's integrators and a
/// sampled plant's (15 at z = 1 in one 24-state loop), can leave nalgebra's
/// Francis iteration cycling — it is run once more on `QᵀMQ` with a fixed
/// pseudo-random orthogonal `Q` (the QR factor of a seeded xorshift
/// matrix): the same spectrum, to the same backward-stable accuracy, from a
/// starting matrix without the structure that stalls the shifts.
pub(crate) fn eigenvalues(
    m: &DMatrix<f64>,
    dt: Option<f64>,
    what: &'static str,
) -> Result<Vec<Complex<f64>>, MarginError> {
    let n = m.nrows();
    let first = match (schur_eigenvalues(m.clone(), what), dt) {
        (Err(MarginError::NoConvergence { .. }), Some(t)) => {
            let delta = (m - DMatrix::<f64>::identity(n, n)) / t;
            schur_eigenvalues(delta, what).map(|ev| {
                ev.into_iter()
                    .map(|mu| Complex::new(1.0, 0.0) + mu * t)
                    .collect()
            })
        }
        (r, _) => r,
    };
    match first {
        Err(MarginError::NoConvergence { .. }) => {
            let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
            let r = DMatrix::<f64>::from_fn(n, n, |_, _| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            });
            let q = r.qr().q();
            schur_eigenvalues(q.transpose() * m * &q, what)
        }
        r => r,
    }
}

fn schur_eigenvalues(
    m: DMatrix<f64>,
    what: &'static str,
) -> Result<Vec<Complex<f64>>, MarginError> {
    // `None` also for overflow inside the iteration (entries near f64::MAX).
    crate::eigen::eigenvalues(m).ok_or(MarginError::NoConvergence { what })
}
