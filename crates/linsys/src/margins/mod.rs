//! Robustness margins of a feedback loop given by its loop transfer
//! `L = C (sI − A)⁻¹ B + D` in state space (SISO or square MIMO, continuous
//! or discrete with sample time `T`), in the conventions of MATLAB
//! `allmargin` / `diskmargin` and python-control `stability_margins` /
//! `disk_margins`: unit **negative** feedback `u = −y`, i.e. the closed loop
//! `feedback(L, I)`.
//!
//! [`loop_margins`] returns, for each channel i, the loop-at-a-time margins
//! (channel i broken, the other channels closed):
//! `L_i = e_iᵀ (I + L P_i)⁻¹ L e_i` with `P_i = I − e_i e_iᵀ` (for SISO,
//! `L_1 = L`), evaluated from its own state-space realization
//! ([`LoopSystem::channel_loop`]), its classical margins ([`classical`]: gain margins above and
//! below 1, phase margin, delay margin, all crossings) and disk margin
//! ([`disk`]); and the multiloop disk margin of all channels perturbed at
//! once. The closed loop must be stable — an unstable one is an error
//! ([`MarginError::UnstableClosedLoop`]), never a margin.
//!
//! Frequency responses use one Hessenberg reduction per channel loop `L_i`
//! (`O(n²)` per frequency) and one of the sensitivity `S = (I + L)⁻¹` for
//! the multiloop margin ([`LoopSystem::sensitivity`], `O(n² m)` per
//! frequency, [`FrequencyResponse`]); crossings and peaks are
//! bracketed on a pole-adapted grid ([`grid`]) and refined to machine
//! precision (Brent root finding and maximization).
//!
//! [`state_feedback_margins`] gives the loop-at-a-time margins of a state
//! feedback `u = −K x` broken at each plant input: from n =
//! [`SHARED_SCHUR_STATES`] states on, every input loop is evaluated from one
//! real Schur form of the closed loop `A − B K` (Sherman–Morrison, `O(n²)`
//! real work per point, no reduction per loop; see `margins/input_loops.rs`).

pub mod classical;
pub mod disk;
mod error;
mod freqresp;
pub mod grid;
mod input_loops;
mod pivot;
mod scalar;
mod system;

pub use classical::{ClassicalMargins, Crossing};
pub use disk::DiskMargin;
pub use error::MarginError;
pub use freqresp::FrequencyResponse;
pub use input_loops::{AMPLIFICATION_LIMIT, SHARED_SCHUR_STATES, state_feedback_margins};
pub use system::LoopSystem;

use nalgebra::{Complex, DMatrix};

use disk::{peak, shifted_sensitivity_gain, siso_balanced};
use system::eigenvalues;

/// Options of [`loop_margins`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginOptions {
    /// Skew σ of the disk margins (0: symmetric disk). Must be finite.
    pub skew: f64,
}

impl Default for MarginOptions {
    fn default() -> Self {
        Self { skew: 0.0 }
    }
}

/// Margins of one channel, loop broken there with the others closed.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopMargins {
    /// Channel index (0-based).
    pub channel: usize,
    /// Gain, phase and delay margins.
    pub classical: ClassicalMargins,
    /// Disk margin of this channel alone.
    pub disk: DiskMargin,
}

/// Everything [`loop_margins`] reports.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginReport {
    /// Loop-at-a-time margins, one per channel.
    pub loops: Vec<LoopMargins>,
    /// Disk margin for simultaneous independent perturbations of every
    /// channel (σ̄-based, see [`disk`]); equals `loops[0].disk` for SISO.
    pub multiloop_disk: DiskMargin,
    /// Poles of the (stable) closed loop `feedback(L, I)`.
    pub closed_loop_poles: Vec<Complex<f64>>,
}

/// The sensitivity could not be evaluated at any frequency (overflow).
const NO_PEAK: MarginError = MarginError::NoConvergence {
    what: "disk-margin peak search (no finite sensitivity value)",
};

/// Whether the SISO loop `li` has a zero at `s = 0` (`z = 1`) up to
/// rounding: its DC gain `L(0) = C M⁻¹ B + D` (`M = −A`, or `I − A`
/// discrete) is within `√ε` of the largest value its factors allow,
/// `‖C‖ ‖M⁻¹‖ ‖B‖ + |D|` (Frobenius norms). Then `L(0)` is the rounding
/// noise of a cancellation, of either sign, and `ω = 0` is no phase
/// crossing: its "gain margin" `1/|L(0)|` would be the inverse of that noise
/// (python-control reports such values, e.g. 7·10¹⁴, as crossings). On the
/// LQR's measured-output loops of quadlab the ratio is 10⁻¹³ or less where
/// the loop has a zero at the origin, and of order 1 on a loop with a
/// genuine negative DC gain. `false` when `M` is singular: a pole there.
fn zero_at_origin(li: &LoopSystem) -> bool {
    let n = li.states();
    let m = match li.dt() {
        None => -li.a(),
        Some(_) => DMatrix::<f64>::identity(n, n) - li.a(),
    };
    let Some(inv) = crate::dense::inverse(m) else {
        return false;
    };
    let d = li.d()[(0, 0)];
    let bound = li.c().norm() * inv.norm() * li.b().norm() + d.abs();
    let dc = (li.c() * inv * li.b())[(0, 0)] + d;
    bound.is_finite() && dc.abs() <= f64::EPSILON.sqrt() * bound
}

/// Loop-at-a-time classical and disk margins of every channel and the
/// multiloop disk margin of a stable loop (see the module docs).
///
/// # Errors
/// [`MarginError::UnstableClosedLoop`] when `feedback(L, I)` is not stable,
/// [`MarginError::IllPosed`], [`MarginError::NoConvergence`], and
/// [`MarginError::Input`] for a non-finite skew.
pub fn loop_margins(sys: &LoopSystem, opts: &MarginOptions) -> Result<MarginReport, MarginError> {
    check_skew(opts)?;
    let closed_loop_poles = sys.check_closed_loop_stable()?;
    margins_of_stable_loop(sys, opts, closed_loop_poles)
}

/// [`loop_margins`] with the closed-loop poles supplied: `closed_loop_poles`
/// must be the eigenvalues of `sys`'s closed loop `feedback(L, I)`
/// ([`LoopSystem::closed_loop_matrix`]), e.g. from
/// [`LoopSystem::check_closed_loop_stable`] on another loop with the same
/// closed loop. That is the case of a state feedback `u = −K x` broken at
/// each of its m inputs in turn: every such loop closes to `A − B K`, and
/// one eigenvalue computation of order n serves all m loops instead of one
/// per loop. The poles are checked for stability as in [`loop_margins`];
/// that they belong to `sys` is the caller's responsibility.
///
/// # Errors
/// As [`loop_margins`].
pub fn loop_margins_with_closed_loop(
    sys: &LoopSystem,
    opts: &MarginOptions,
    closed_loop_poles: &[Complex<f64>],
) -> Result<MarginReport, MarginError> {
    check_skew(opts)?;
    sys.check_stable_poles(closed_loop_poles)?;
    margins_of_stable_loop(sys, opts, closed_loop_poles.to_vec())
}

pub(crate) fn check_skew(opts: &MarginOptions) -> Result<(), MarginError> {
    if opts.skew.is_finite() {
        Ok(())
    } else {
        Err(crate::LinalgError::InvalidArgument {
            name: "skew",
            reason: "the disk-margin skew must be a finite number",
        }
        .into())
    }
}

/// The margins of `sys`, whose closed loop has the stable poles
/// `closed_loop_poles`.
fn margins_of_stable_loop(
    sys: &LoopSystem,
    opts: &MarginOptions,
    closed_loop_poles: Vec<Complex<f64>>,
) -> Result<MarginReport, MarginError> {
    let m = sys.channels();
    let dt = sys.dt();
    let open_loop = eigenvalues(sys.a(), dt, "open-loop Schur iteration")?;
    // Each channel's loop L_i in its own realization (for SISO, L itself),
    // and its poles.
    let channel_loops: Vec<LoopSystem> = (0..m)
        .map(|i| sys.channel_loop(i))
        .collect::<Result<_, _>>()?;
    let channel_poles: Vec<Vec<Complex<f64>>> = if m == 1 {
        vec![open_loop.clone()]
    } else {
        channel_loops
            .iter()
            .map(|li| eigenvalues(li.a(), dt, "partial-loop Schur iteration"))
            .collect::<Result<_, _>>()?
    };
    let mut poles = closed_loop_poles.clone();
    poles.extend(open_loop.iter().copied());
    if m > 1 {
        poles.extend(channel_poles.iter().flatten().copied());
    }
    let zero_tol = integrator_tolerance(sys);
    let grid = grid::frequency_grid(&poles, dt, zero_tol);
    let c = (1.0 - opts.skew) / 2.0;

    let loops = (0..m)
        .map(|i| {
            // L_i from its own realization (see [`LoopSystem::channel_loop`]).
            let fri = FrequencyResponse::new(&channel_loops[i]);
            let eval = |w: f64| fri.at(w).map(|l| l[(0, 0)]);
            channel_margins(
                i,
                &channel_loops[i],
                &channel_poles[i],
                &grid,
                zero_tol,
                opts,
                &eval,
            )
        })
        .collect::<Result<Vec<_>, MarginError>>()?;

    let multiloop_disk = if m == 1 {
        loops[0].disk
    } else {
        // S from its own (stable) realization, not by inverting I + L(jω).
        let sens = sys.sensitivity()?;
        let fr = FrequencyResponse::new(&sens);
        let g = |w: f64| fr.at(w).and_then(|s| shifted_sensitivity_gain(s, c));
        let gvals: Vec<Option<f64>> = grid.iter().map(|w| g(*w)).collect();
        let mut ends = vec![];
        if let Some(v) = g(0.0) {
            ends.push((0.0, v));
        }
        if dt.is_none()
            && let Some(v) = shifted_sensitivity_gain(sens.d().map(|v| Complex::new(v, 0.0)), c)
        {
            ends.push((f64::INFINITY, v));
        }
        let (pk, w) = peak(&grid, &gvals, &ends, &g).ok_or(NO_PEAK)?;
        DiskMargin::from_peak(pk, opts.skew, w)
    };
    Ok(MarginReport {
        loops,
        multiloop_disk,
        closed_loop_poles,
    })
}

/// Poles this close to s = 0 (z = 1) are integrators up to rounding: a
/// double or triple integrator is perturbed by ε^{1/2}, ε^{1/3}.
fn integrator_tolerance(sys: &LoopSystem) -> f64 {
    f64::EPSILON.cbrt() * sys.a().amax().max(1.0)
}

/// The classical and disk margins of the SISO loop `li` (channel `channel`
/// of a loop, broken there with the others closed), whose poles are
/// `li_poles`, from its values `eval(ω)` (`None` at a pole), on `grid`
/// (integrator tolerance `zero_tol`, both from [`grid::frequency_grid`]).
/// `eval` is `L_i` by whichever evaluator serves the caller: its own
/// Hessenberg form ([`FrequencyResponse`]) or the shared Schur form of the
/// state feedback's closed loop ([`input_loops`]).
pub(crate) fn channel_margins<E>(
    channel: usize,
    li: &LoopSystem,
    li_poles: &[Complex<f64>],
    grid: &[f64],
    zero_tol: f64,
    opts: &MarginOptions,
    eval: &E,
) -> Result<LoopMargins, MarginError>
where
    E: Fn(f64) -> Option<Complex<f64>>,
{
    let dt = li.dt();
    let c = (1.0 - opts.skew) / 2.0;
    // Endpoints: ω = 0 (just above it if L has a pole at 0) and, continuous, ω = ∞ (L = D).
    let w_small = grid[0] * 1e-6;
    let nyquist = dt.map(|t| std::f64::consts::PI / t);
    let vals: Vec<Option<Complex<f64>>> = grid.iter().map(|w| eval(*w)).collect();
    // ω = 0 is a phase crossing only if L_i is finite there: not when
    // it has a pole at s = 0 (z = 1) within rounding.
    let origin = if dt.is_some() { 1.0 } else { 0.0 };
    let integrator = li_poles
        .iter()
        .any(|p| (p - Complex::new(origin, 0.0)).norm() <= zero_tol);
    let endpoints_pc: Vec<f64> = (!integrator && !zero_at_origin(li))
        .then_some(0.0)
        .into_iter()
        .chain(nyquist)
        .collect();
    let classical = classical::classical_margins(grid, &vals, &endpoints_pc, eval);
    let g = |w: f64| eval(w).and_then(|l| siso_balanced(l, c));
    let gvals: Vec<Option<f64>> = vals
        .iter()
        .map(|v| v.and_then(|l| siso_balanced(l, c)))
        .collect();
    let mut ends = Vec::new();
    if let Some(v) = eval(0.0)
        .or_else(|| eval(w_small))
        .and_then(|l| siso_balanced(l, c))
    {
        ends.push((0.0, v));
    }
    if dt.is_none()
        && let Some(v) = siso_balanced(Complex::new(li.d()[(0, 0)], 0.0), c)
    {
        ends.push((f64::INFINITY, v));
    }
    let (pk, w) = peak(grid, &gvals, &ends, &g).ok_or(NO_PEAK)?;
    Ok(LoopMargins {
        channel,
        classical,
        disk: DiskMargin::from_peak(pk, opts.skew, w),
    })
}

#[cfg(test)]
mod tests;
