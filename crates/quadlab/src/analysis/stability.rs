//! Stability of linear state-feedback loops: closed-loop eigenvalues, the
//! sampled-data check, loop-at-plant-input margins, and the discrete closed
//! loop of the paper's PID cascade.
//!
//! # Closed-loop eigenvalues
//!
//! For `ẋ = A x + B u`, `u = −K x`, the eigenvalues of `A − B K`
//! ([`closed_loop_poles`]), from the real Schur form
//! ([`crate::linalg::eigenvalues`]: nalgebra's below
//! [`crate::linalg::BLOCKED_EIGEN_ORDER`] states, faer's blocked solver from
//! there on), sorted by
//! real part (fastest first), then imaginary part.
//!
//! # Sampled-data check (`docs/CONVENTIONS.md`, ambiguity 4)
//!
//! A continuous design run by a digital controller with a zero-order hold at
//! period T is the discrete loop `x[k+1] = (Ad − Bd K) x[k]` with
//! `(Ad, Bd) = zoh_discretize(A, B, T)`. It is stable iff the spectral
//! radius `ρ(Ad − Bd K) < 1` ([`sampled_data_check`]).
//!
//! ρ is computed in *delta form*: with `Γ = ∫₀ᵀ e^{As} ds` (so `Ad = I + AΓ`,
//! `Bd = Γ B`), `Ad − Bd K = I + T·D`, `D = (Γ/T)(A − B K)`, and
//! `ρ = max |1 + T μ|` over the eigenvalues μ of D. This is the same number,
//! but it does not lose the slow poles (`ρ ≈ 1 − T·|Re λ|`) to the rounding
//! of `1 + small` at short periods.
//!
//! Eigenvalues come from the real Schur form
//! ([`crate::linalg::eigenvalues`]: LAPACK's
//! iteration budget, balancing and a relaxed tolerance where nalgebra's
//! Francis iteration stalls). Where even that stalls on the badly scaled
//! 20–60-state loops of a controller with motor-lag and delay states, ρ
//! comes from Gelfand's formula `ρ = lim ‖M^k‖^{1/k}` at
//! `k = 2^SQUARINGS` by repeated squaring with rescaling
//! ([`gelfand_spectral_radius`]), which needs no convergence. It
//! overstates ρ by at most a factor `(‖V‖‖V⁻¹‖)^{1/k}` (V the eigenvector
//! matrix), less than 1e-7 relative for any condition number below 1e30,
//! and resolves a slow pole `ρ = 1 − T·|Re λ|` down to `|Re λ| ≈ 1/(k T)`.
//!
//! [`max_stable_period`] scans T on a log grid ([`PERIOD_SCAN_MIN`] to
//! [`PERIOD_SCAN_MAX`], [`PERIOD_SCAN_PER_DECADE`] points a decade) for the
//! first period at which ρ ≥ 1, then bisects (in log T) between the last
//! stable and the first unstable grid point to [`PERIOD_REL_TOL`] relative.
//! Stability can in principle return at longer periods (ρ(T) need not be
//! monotone, e.g. near pathological sampling of oscillatory modes); what is
//! reported is the *first* loss of stability, which is the bound that
//! matters when choosing a control rate. Stability windows narrower than the
//! grid spacing below the first reported loss would be missed.
//!
//! For a continuous design the scan first tries a Lyapunov certificate at
//! each period ([`crate::linalg::StabilityCertificate`]: `X` from
//! `A_clᵀX + XA_cl = −I` once, then one Cholesky factorization of
//! `−(DᵀX + XD) − T DᵀXD` per period), which proves `ρ < 1` without
//! eigenvalues; only where it proves nothing is ρ computed. The
//! certificate is sufficient (with a margin for the rounding of `S`), so the
//! scan takes the decisions it takes with ρ, except possibly at a period
//! where the computed ρ is within rounding of 1. `Γ/T` is
//! `φ₁(AT)` ([`crate::linalg::phi1`], `n×n`, without `e^{AT}`). The scan
//! forms `D` by [`crate::linalg::DeltaForm`]: from
//! [`crate::linalg::SERIES_STATES`] states on as a weighted sum of terms
//! `(A/‖A‖₁)ᵏ A_cl` computed once (up to `‖A‖₁ T` =
//! [`crate::linalg::SERIES_REACH`]), and the certificate's `X D` as the
//! same sum of `X (A/‖A‖₁)ᵏ A_cl`; below it, and beyond the reach, by
//! `φ₁` and a product at each period.
//!
//! # Any controller's loop
//!
//! [`controller_closed_loop`] builds the discrete closed loop of a
//! controller's linear model ([`crate::controllers::linear`]: the
//! controller's own `update` probed about hover, or its exact gain for
//! LQR) around the ZOH-discretized hover linearization, as one linear
//! system `ζ[k+1] = M ζ[k]` with `ζ = [x (12), the controller's internal
//! state]` — for the PID cascade the `(x_i, x_f)` of its six PIDs
//! ([`crate::controllers::cascade::CASCADE_STATE_NAMES`]). It is the
//! small-signal model about hover at ψ = 0 with zero reference: output
//! limits, anti-windup and the tilt limit are inactive (not modelled), the
//! heading-frame rotation reduces to the identity, and a controller must
//! be time-invariant from update to update (a cascade with
//! `outer_every > 1` has no such model). The plant `(A, B)` may be any
//! state-space plant the controller measures in full: the loop of a
//! scenario, with its motor lag and sensor delay, is formed by
//! [`crate::analysis::loops::ControlLoop`], whose
//! [`crate::analysis::loops::spec_sampled_data_check`] runs the check for
//! any registered controller.
//!
//! # Loop-at-plant-input margins
//!
//! [`input_loop_margins`]: for each input channel i, the loop is broken at
//! the plant input with the other channels closed,
//! `L_i(s) = k_i (sI − A + Σ_{j≠i} b_j k_j)⁻¹ b_i` (negative-feedback
//! convention, `k_i` the i-th row of K, `b_i` the i-th column of B), i.e. the
//! state-space loop `(A − B K + b_i k_i, b_i, k_i, 0)`. Its margins come from
//! [`crate::linalg::margins`]: every phase crossing (critical gains) and gain
//! crossing located to machine precision on a pole-adapted frequency grid
//! (no fixed scan range), the closed loop `A − B K` required to be stable.
//! Every input loop closes to `A − B K`, so its eigenvalues are computed
//! once, on the loop of input 0, and shared by all m loops; from
//! [`crate::linalg::margins::SHARED_SCHUR_STATES`] states on, all m loops
//! are also evaluated from one real Schur form of `A − B K`
//! (Sherman–Morrison, [`crate::linalg::margins::state_feedback_margins`]).

use nalgebra::{Complex, DMatrix, SMatrix};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::controllers::LinearController;
use crate::linalg::margins::{
    FrequencyResponse, LoopSystem, MarginError, MarginOptions, state_feedback_margins,
};
use crate::linalg::{
    DeltaForm, LinalgError, StabilityCertificate, eigenvalues as linalg_eigenvalues, phi1,
    zoh_discretize,
};

/// Shortest period of the [`max_stable_period`] scan (s).
pub const PERIOD_SCAN_MIN: f64 = 1e-6;
/// Longest period of the [`max_stable_period`] scan (s).
pub const PERIOD_SCAN_MAX: f64 = 1.0;
/// Grid points per decade of the period scan.
pub const PERIOD_SCAN_PER_DECADE: usize = 20;
/// Relative accuracy of the bisected longest stable period.
pub const PERIOD_REL_TOL: f64 = 1e-3;

/// Why a stability analysis could not be done.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StabilityError {
    /// Bad matrices or period, or a failed discretization.
    #[error(transparent)]
    Linalg(#[from] LinalgError),
    /// The Schur iteration did not converge.
    #[error("the eigenvalue (Schur) iteration did not converge for the {what}")]
    Eigenvalues {
        /// Which matrix.
        what: &'static str,
    },
    /// The margin analysis failed (e.g. `A − B K` is not stable).
    #[error(transparent)]
    Margins(#[from] MarginError),
    /// A configuration the linear model does not cover.
    #[error("{field}: {reason}")]
    Unsupported {
        /// The field at fault.
        field: String,
        /// Why.
        reason: String,
    },
}

/// One eigenvalue, serializable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Eigenvalue {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// Magnitude `|λ|` (for discrete loops, compare with 1).
    pub abs: f64,
}

impl From<Complex<f64>> for Eigenvalue {
    fn from(z: Complex<f64>) -> Self {
        Self {
            re: z.re,
            im: z.im,
            abs: z.norm(),
        }
    }
}

/// Eigenvalues of a continuous closed loop `A − B K`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClosedLoopPoles {
    /// All eigenvalues, fastest (most negative real part) first.
    pub eigenvalues: Vec<Eigenvalue>,
    /// The largest real part (the slowest mode; ≥ 0 means not asymptotically stable).
    pub slowest_real: f64,
    /// The smallest real part (the fastest mode).
    pub fastest_real: f64,
}

impl ClosedLoopPoles {
    /// Whether every eigenvalue has a negative real part.
    pub fn is_stable(&self) -> bool {
        self.slowest_real < 0.0
    }
}

/// The first loss of sampled-data stability over the period scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum StabilityLimit {
    /// ρ < 1 at every scanned period up to `up_to`.
    StableThroughout {
        /// Longest period scanned (s).
        up_to: f64,
    },
    /// ρ < 1 for every scanned period below `max_stable_period`, ρ ≥ 1 just above it.
    LosesStability {
        /// Longest stable period (bisected to [`PERIOD_REL_TOL`]), s.
        max_stable_period: f64,
        /// A period just above it at which the loop is unstable, s.
        first_unstable_period: f64,
    },
    /// ρ ≥ 1 already at the shortest scanned period (the continuous loop is
    /// not asymptotically stable, or is only at absurdly short periods).
    UnstableAtShortest {
        /// Shortest period scanned (s).
        period: f64,
    },
}

impl StabilityLimit {
    /// The longest stable period if the scan found one with a loss above it.
    pub fn max_stable_period(&self) -> Option<f64> {
        match self {
            Self::LosesStability {
                max_stable_period, ..
            } => Some(*max_stable_period),
            _ => None,
        }
    }
}

/// The sampled-data check at one period, plus the first loss over the scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampledDataCheck {
    /// The control period checked (s).
    pub period: f64,
    /// Spectral radius of the discrete closed loop at `period`.
    pub spectral_radius: f64,
    /// `spectral_radius < 1`.
    pub stable: bool,
    /// Where the scan over periods first loses stability.
    pub limit: StabilityLimit,
}

/// Gain and phase margins of one input channel (loop broken at the plant input).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopMargins {
    /// Input index (0-based).
    pub input: usize,
    /// Largest loop-gain factor below 1 at which the loop is marginal
    /// (`None`: the gain can be reduced towards 0 without a crossing).
    pub gain_margin_lower: Option<f64>,
    /// Smallest loop-gain factor above 1 at which the loop is marginal
    /// (`None`: no upper limit, infinite gain margin).
    pub gain_margin_upper: Option<f64>,
    /// Frequency of the crossing that sets `gain_margin_lower` (rad/s).
    pub lower_crossing_frequency: Option<f64>,
    /// Frequency of the crossing that sets `gain_margin_upper` (rad/s).
    pub upper_crossing_frequency: Option<f64>,
    /// Phase margin of smallest magnitude over the gain crossovers, degrees
    /// (python-control / MATLAB convention; `None`: |L| never crosses 1).
    pub phase_margin_deg: Option<f64>,
    /// Gain-crossover frequency of `phase_margin_deg` (rad/s).
    pub crossover_frequency: Option<f64>,
}

// ---------------------------------------------------------------- helpers

fn check_feedback(a: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>) -> Result<(), LinalgError> {
    let n = a.nrows();
    let shape = |m: &DMatrix<f64>, name: &'static str, r: usize, c: usize| {
        if m.shape() == (r, c) {
            Ok(())
        } else {
            Err(LinalgError::ShapeMismatch {
                matrix: name,
                expected: (r, c),
                actual: m.shape(),
            })
        }
    };
    shape(a, "A", n, n)?;
    shape(b, "B", n, b.ncols())?;
    shape(k, "K", b.ncols(), n)?;
    for (m, name) in [(a, "A"), (b, "B"), (k, "K")] {
        if !m.iter().all(|v| v.is_finite()) {
            return Err(LinalgError::NonFinite { matrix: name });
        }
    }
    Ok(())
}

fn check_period(period: f64) -> Result<(), LinalgError> {
    if period.is_finite() && period > 0.0 {
        Ok(())
    } else {
        Err(LinalgError::InvalidArgument {
            name: "period",
            reason: "the sampling period must be finite and positive",
        })
    }
}

fn to_dynamic<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

/// Eigenvalues of a square matrix, sorted by real part, then imaginary part.
///
/// # Errors
/// Non-square or non-finite input, or a Schur iteration that does not converge.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, StabilityError> {
    eigenvalues_of(m, "matrix")
}

fn eigenvalues_of(
    m: &DMatrix<f64>,
    what: &'static str,
) -> Result<Vec<Complex<f64>>, StabilityError> {
    if !m.is_square() {
        return Err(LinalgError::ShapeMismatch {
            matrix: "M",
            expected: (m.nrows(), m.nrows()),
            actual: m.shape(),
        }
        .into());
    }
    if !m.iter().all(|v| v.is_finite()) {
        return Err(LinalgError::NonFinite { matrix: "M" }.into());
    }
    if m.is_empty() {
        return Ok(Vec::new());
    }
    let mut ev = linalg_eigenvalues(m.clone()).ok_or(StabilityError::Eigenvalues { what })?;
    ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    Ok(ev)
}

/// Spectral radius `max |λ|` of a square matrix.
///
/// # Errors
/// As [`eigenvalues`].
pub fn spectral_radius(m: &DMatrix<f64>) -> Result<f64, StabilityError> {
    Ok(eigenvalues(m)?.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

/// `max |1 + T μ|` over the eigenvalues μ of `d`: the spectral radius of
/// `I + T d` without the rounding of `1 + small`; where the Schur
/// iteration does not converge, Gelfand's formula on `I + T d` (module
/// docs).
fn delta_spectral_radius(d: &DMatrix<f64>, t: f64) -> Result<f64, StabilityError> {
    match eigenvalues_of(d, "discrete closed loop") {
        Ok(ev) => Ok(ev
            .iter()
            .map(|mu| (Complex::new(1.0, 0.0) + mu * t).norm())
            .fold(0.0, f64::max)),
        Err(StabilityError::Eigenvalues { .. }) => {
            let n = d.nrows();
            Ok(gelfand_spectral_radius(&(DMatrix::identity(n, n) + d * t)))
        }
        Err(e) => Err(e),
    }
}

/// Squarings of [`gelfand_spectral_radius`]: `k = 2^40 ≈ 1.1e12`.
pub const SQUARINGS: u32 = 40;

/// `‖M^k‖^{1/k}` (Frobenius norm) at `k = 2^SQUARINGS` by repeated
/// squaring with rescaling (module docs); infinite for a non-finite M.
pub fn gelfand_spectral_radius(m: &DMatrix<f64>) -> f64 {
    let mut p = m.clone();
    // ln ‖M^(2^j)‖ = log_scale + ln ‖p‖ with ‖p‖ = 1 after each step.
    let mut log_scale = 0.0;
    for _ in 0..SQUARINGS {
        let s = p.norm();
        if !s.is_finite() {
            return f64::INFINITY;
        }
        if s == 0.0 {
            return 0.0;
        }
        p /= s;
        log_scale = 2.0 * (log_scale + s.ln());
        p = &p * &p;
    }
    let s = p.norm();
    if s == 0.0 {
        return 0.0;
    }
    ((log_scale + s.ln()) / 2f64.powi(SQUARINGS as i32)).exp()
}

// ------------------------------------------------- continuous state feedback

/// Eigenvalues of `A − B K`, fastest first, with the slowest and fastest real parts.
///
/// # Errors
/// Shape mismatch (`A` n×n, `B` n×m, `K` m×n), non-finite entries, or no
/// Schur convergence.
pub fn closed_loop_poles(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<ClosedLoopPoles, StabilityError> {
    check_feedback(a, b, k)?;
    let ev = eigenvalues_of(&(a - b * k), "closed loop A − BK")?;
    Ok(poles_from(ev))
}

fn poles_from(ev: Vec<Complex<f64>>) -> ClosedLoopPoles {
    let slowest_real = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let fastest_real = ev.iter().map(|z| z.re).fold(f64::INFINITY, f64::min);
    ClosedLoopPoles {
        eigenvalues: ev.into_iter().map(Eigenvalue::from).collect(),
        slowest_real,
        fastest_real,
    }
}

/// [`closed_loop_poles`] for the 12-state quadrotor model and a 4×12 gain.
///
/// # Errors
/// As [`closed_loop_poles`].
pub fn closed_loop_poles_12(
    a: &SMatrix<f64, 12, 12>,
    b: &SMatrix<f64, 12, 4>,
    k: &SMatrix<f64, 4, 12>,
) -> Result<ClosedLoopPoles, StabilityError> {
    closed_loop_poles(&to_dynamic(a), &to_dynamic(b), &to_dynamic(k))
}

/// Eigenvalues of a discrete closed loop `Ad − Bd K` (sorted as
/// [`eigenvalues`]; compare `abs` with 1).
///
/// # Errors
/// As [`closed_loop_poles`].
pub fn discrete_closed_loop_poles(
    ad: &DMatrix<f64>,
    bd: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<Vec<Eigenvalue>, StabilityError> {
    check_feedback(ad, bd, k)?;
    let ev = eigenvalues_of(&(ad - bd * k), "discrete closed loop Ad − BdK")?;
    Ok(ev.into_iter().map(Eigenvalue::from).collect())
}

// ------------------------------------------------------ sampled-data check

/// `(Ad − Bd K)` for the ZOH discretization of `(A, B)` at `period`.
///
/// # Errors
/// Bad shapes, non-finite entries or a bad period.
pub fn sampled_closed_loop(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    period: f64,
) -> Result<DMatrix<f64>, StabilityError> {
    check_feedback(a, b, k)?;
    let (ad, bd) = zoh_discretize(a, b, period)?;
    Ok(ad - bd * k)
}

/// `Γ/T = φ₁(A T)` with `Γ = ∫₀ᵀ e^{As} ds` (an `n×n` computation, not the
/// `2n×2n` block exponential of `zoh_discretize(A, I, T)`).
fn gamma_over_t(a: &DMatrix<f64>, period: f64) -> Result<DMatrix<f64>, StabilityError> {
    Ok(phi1(&(a * period))?)
}

/// Spectral radius of `Ad − Bd K` at `period` (computed in delta form, see
/// the module docs).
///
/// # Errors
/// As [`sampled_closed_loop`].
pub fn sampled_spectral_radius(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    period: f64,
) -> Result<f64, StabilityError> {
    check_feedback(a, b, k)?;
    check_period(period)?;
    let d = gamma_over_t(a, period)? * (a - b * k);
    delta_spectral_radius(&d, period)
}

/// Scans `stable(T)` (`ρ(T) < 1`) over the period grid for the first loss
/// of stability and bisects it; see the module docs.
///
/// # Errors
/// Whatever `stable` returns.
pub fn first_loss_of_stability<F>(mut stable: F) -> Result<StabilityLimit, StabilityError>
where
    F: FnMut(f64) -> Result<bool, StabilityError>,
{
    let decades = (PERIOD_SCAN_MAX / PERIOD_SCAN_MIN).log10();
    let steps = (decades * PERIOD_SCAN_PER_DECADE as f64).round() as usize;
    let at = |i: usize| PERIOD_SCAN_MIN * 10f64.powf(i as f64 / PERIOD_SCAN_PER_DECADE as f64);
    let mut last_stable = None;
    for i in 0..=steps {
        let t = at(i).min(PERIOD_SCAN_MAX);
        if stable(t)? {
            last_stable = Some(t);
            continue;
        }
        let Some(mut lo) = last_stable else {
            return Ok(StabilityLimit::UnstableAtShortest { period: t });
        };
        let mut hi = t;
        while hi / lo > 1.0 + PERIOD_REL_TOL {
            let mid = (lo * hi).sqrt();
            if stable(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        return Ok(StabilityLimit::LosesStability {
            max_stable_period: lo,
            first_unstable_period: hi,
        });
    }
    Ok(StabilityLimit::StableThroughout {
        up_to: PERIOD_SCAN_MAX,
    })
}

/// The longest ZOH period keeping `ρ(Ad − Bd K) < 1` (first loss over the scan).
///
/// # Errors
/// As [`sampled_spectral_radius`].
pub fn max_stable_period(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<StabilityLimit, StabilityError> {
    check_feedback(a, b, k)?;
    let form = DeltaForm::new(a, &(a - b * k));
    // Periods the Lyapunov certificate proves stable need no eigenvalues;
    // it proves nothing unstable, so the scan decides exactly as with ρ.
    // Built for the form, it sums X D from the form's series terms.
    let certificate = StabilityCertificate::for_form(&form);
    first_loss_of_stability(|t| {
        let d = form.at(t)?;
        if certificate.as_ref().is_some_and(|c| c.proves_stable(&d, t)) {
            return Ok(true);
        }
        Ok(delta_spectral_radius(d.matrix(), t)? < 1.0)
    })
}

/// ρ at `period`, whether that is stable, and the first loss over the scan.
///
/// # Errors
/// As [`sampled_spectral_radius`].
pub fn sampled_data_check(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    period: f64,
) -> Result<SampledDataCheck, StabilityError> {
    let spectral_radius = sampled_spectral_radius(a, b, k, period)?;
    Ok(SampledDataCheck {
        period,
        spectral_radius,
        stable: spectral_radius < 1.0,
        limit: max_stable_period(a, b, k)?,
    })
}

/// [`sampled_data_check`] for the 12-state model and a 4×12 gain.
///
/// # Errors
/// As [`sampled_data_check`].
pub fn sampled_data_check_12(
    a: &SMatrix<f64, 12, 12>,
    b: &SMatrix<f64, 12, 4>,
    k: &SMatrix<f64, 4, 12>,
    period: f64,
) -> Result<SampledDataCheck, StabilityError> {
    sampled_data_check(&to_dynamic(a), &to_dynamic(b), &to_dynamic(k), period)
}

// ------------------------------------------------- any controller's loop

/// The delta form `Δ` (`M = I + T·Δ`) of the sampled-data loop of the
/// hover linearization `(A, B)` with a controller's linear `model` at its
/// period T, over `ζ = [x (12), ξ (model states)]`:
///
/// ```text
/// Δ = [ Γ̃ (A + B D)   Γ̃ B C     ]      Γ̃ = Γ/T,  Γ = ∫₀ᵀ e^{As} ds
///     [ B_c / T       (A_c − I)/T ]
/// ```
///
/// (the plant under a zero-order hold, `x[k+1] = x + T Γ̃ (A x + B u)`,
/// and the controller's own update). For a static controller this is
/// `Γ̃ (A − B K)`, the LQR case of the module docs.
fn controller_loop_delta(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    model: &LinearController,
) -> Result<DMatrix<f64>, StabilityError> {
    let t = model.period;
    check_period(t)?;
    check_feedback(a, b, &model.d)?;
    let (nx, nc) = (a.nrows(), model.states());
    let g = gamma_over_t(a, t)?;
    let mut d = DMatrix::zeros(nx + nc, nx + nc);
    d.view_mut((0, 0), (nx, nx))
        .copy_from(&(&g * (a + b * &model.d)));
    if nc > 0 {
        d.view_mut((0, nx), (nx, nc))
            .copy_from(&(&g * (b * &model.c)));
        d.view_mut((nx, 0), (nc, nx)).copy_from(&(&model.b / t));
        d.view_mut((nx, nx), (nc, nc))
            .copy_from(&((&model.a - DMatrix::identity(nc, nc)) / t));
    }
    Ok(d)
}

/// The discrete closed loop `M = I + T·Δ` of the hover linearization
/// `(A, B)` with a controller's linear `model` (see
/// [`controller_loop_delta`]): `ζ[k+1] = M ζ[k]`, `ζ = [x, ξ]`, plant state
/// the deviation from hover. See the module docs for what is and is not
/// modelled.
///
/// # Errors
/// Bad shapes, non-finite entries or a bad period.
pub fn controller_closed_loop(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    model: &LinearController,
) -> Result<DMatrix<f64>, StabilityError> {
    let d = controller_loop_delta(a, b, model)?;
    let n = d.nrows();
    Ok(DMatrix::identity(n, n) + d * model.period)
}

/// Spectral radius of [`controller_closed_loop`] (computed in delta form).
///
/// # Errors
/// As [`controller_closed_loop`].
pub fn controller_spectral_radius(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    model: &LinearController,
) -> Result<f64, StabilityError> {
    delta_spectral_radius(&controller_loop_delta(a, b, model)?, model.period)
}

/// The sampled-data check of a controller on `(A, B)`: ρ at `period` and
/// the first loss of stability over the period scan, with `model_at(T)` the
/// controller's linear model when run at T (its design fixed). A
/// controller that refuses to run at a scanned period
/// ([`StabilityError::Unsupported`], e.g. a forward-Euler PID filter with
/// `N·T ≥ 2`, whose pole `1 − N T` is then outside the unit circle) counts
/// as unstable there.
///
/// # Errors
/// Whatever `model_at` returns at `period` (and any other error at another
/// period), or as [`controller_closed_loop`].
pub fn controller_sampled_data_check<F>(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    period: f64,
    mut model_at: F,
) -> Result<SampledDataCheck, StabilityError>
where
    F: FnMut(f64) -> Result<LinearController, StabilityError>,
{
    let spectral_radius = controller_spectral_radius(a, b, &model_at(period)?)?;
    Ok(SampledDataCheck {
        period,
        spectral_radius,
        stable: spectral_radius < 1.0,
        // A controller that cannot run at a scanned period (e.g. a
        // forward-Euler filter with N·T ≥ 2) is unstable there.
        limit: first_loss_of_stability(|t| match model_at(t) {
            Ok(m) => Ok(controller_spectral_radius(a, b, &m)? < 1.0),
            Err(StabilityError::Unsupported { .. }) => Ok(false),
            Err(e) => Err(e),
        })?,
    })
}

// --------------------------------------------------------------- margins

/// The loop broken at plant input `i` with the other inputs closed, as the
/// SISO state-space loop `(A − B K + b_i k_i, b_i, k_i, 0)`.
fn input_loop(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    input: usize,
) -> Result<LoopSystem, StabilityError> {
    check_feedback(a, b, k)?;
    if input >= b.ncols() {
        return Err(StabilityError::Unsupported {
            field: "input".into(),
            reason: format!(
                "{input} is out of range (the system has {} inputs)",
                b.ncols()
            ),
        });
    }
    let bi = b.column(input).into_owned();
    let ki = k.row(input).into_owned();
    let ai = a - b * k + &bi * &ki;
    Ok(LoopSystem::new(
        ai,
        DMatrix::from_column_slice(bi.nrows(), 1, bi.as_slice()),
        DMatrix::from_row_slice(1, ki.ncols(), ki.transpose().as_slice()),
        DMatrix::zeros(1, 1),
        None,
    )?)
}

/// The loop transfer `L_i(jω)` broken at plant input `i` with the others closed.
/// NaN where `L_i` has a pole at `jω`.
///
/// # Errors
/// Bad shapes, non-finite entries or an input index out of range.
pub fn input_loop_response(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    input: usize,
    omega: f64,
) -> Result<Complex<f64>, StabilityError> {
    let sys = input_loop(a, b, k, input)?;
    Ok(FrequencyResponse::new(&sys)
        .at(omega)
        .map_or(Complex::new(f64::NAN, f64::NAN), |l| l[(0, 0)]))
}

/// Gain and phase margins of every input channel, loop broken at the plant
/// input with the other channels closed (see the module docs).
///
/// # Errors
/// Bad shapes or non-finite entries, or a closed loop `A − B K` that is not
/// stable ([`StabilityError::Margins`]).
pub fn input_loop_margins(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<Vec<LoopMargins>, StabilityError> {
    check_feedback(a, b, k)?;
    let margins = state_feedback_margins(a, b, k, &MarginOptions::default())?;
    Ok(margins
        .into_iter()
        .map(|lm| {
            let c = &lm.classical;
            LoopMargins {
                input: lm.channel,
                gain_margin_lower: c.gain_margin_lower,
                gain_margin_upper: c.gain_margin_upper,
                lower_crossing_frequency: c.gain_margin_lower_frequency,
                upper_crossing_frequency: c.gain_margin_upper_frequency,
                phase_margin_deg: c.phase_margin_deg,
                crossover_frequency: c.phase_margin_frequency,
            }
        })
        .collect())
}

/// [`input_loop_margins`] for the 12-state model and a 4×12 gain.
///
/// # Errors
/// As [`input_loop_margins`].
pub fn input_loop_margins_12(
    a: &SMatrix<f64, 12, 12>,
    b: &SMatrix<f64, 12, 4>,
    k: &SMatrix<f64, 4, 12>,
) -> Result<Vec<LoopMargins>, StabilityError> {
    input_loop_margins(&to_dynamic(a), &to_dynamic(b), &to_dynamic(k))
}

#[cfg(test)]
mod tests;
