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
//! `L_1 = L`), its classical margins ([`classical`]: gain margins above and
//! below 1, phase margin, delay margin, all crossings) and disk margin
//! ([`disk`]); and the multiloop disk margin of all channels perturbed at
//! once. The closed loop must be stable — an unstable one is an error
//! ([`MarginError::UnstableClosedLoop`]), never a margin.
//!
//! Frequency responses use one Hessenberg reduction of A
//! ([`FrequencyResponse`], `O(n² m)` per frequency); crossings and peaks are
//! bracketed on a pole-adapted grid ([`grid`]) and refined to machine
//! precision (Brent root finding and maximization).

pub mod classical;
pub mod disk;
mod error;
mod freqresp;
pub mod grid;
mod scalar;
mod system;

pub use classical::{ClassicalMargins, Crossing};
pub use disk::DiskMargin;
pub use error::MarginError;
pub use freqresp::FrequencyResponse;
pub use system::{LoopSystem, robust_schur_eigenvalues};

use nalgebra::{Complex, DMatrix};

use disk::{balanced_sensitivity_gain, peak, siso_balanced};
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

/// `L_i = e_iᵀ (I + L P_i)⁻¹ L e_i`, `P_i = I − e_i e_iᵀ`: channel i of the
/// loop value `L` (one frequency, m×m) with the other channels closed by unit
/// negative feedback — the SISO loop whose margins [`loop_margins`] reports
/// for channel i (`L` itself for SISO). `None` where `I + L P_i` is singular
/// or the value is not finite, and for `i ≥ m` or a non-square `L`.
pub fn channel_response(l: &DMatrix<Complex<f64>>, i: usize) -> Option<Complex<f64>> {
    let m = l.nrows();
    if i >= m || l.ncols() != m {
        return None;
    }
    if m == 1 {
        return Some(l[(0, 0)]);
    }
    let mut ilp = DMatrix::<Complex<f64>>::identity(m, m);
    for r in 0..m {
        for c in (0..m).filter(|c| *c != i) {
            ilp[(r, c)] += l[(r, c)];
        }
    }
    let x = ilp.lu().solve(&l.column(i).into_owned())?;
    let v = x[i];
    (v.re.is_finite() && v.im.is_finite()).then_some(v)
}

/// State matrix of the loop broken at channel i, the others closed:
/// `A − B P M C` with `P = I − e_i e_iᵀ`, `M = (I + D P)⁻¹` (its poles
/// place grid points).
fn partial_loop_matrix(sys: &LoopSystem, i: usize) -> Result<DMatrix<f64>, MarginError> {
    let m = sys.channels();
    let mut p = DMatrix::<f64>::identity(m, m);
    p[(i, i)] = 0.0;
    let idp = DMatrix::<f64>::identity(m, m) + sys.d() * &p;
    let mc = idp
        .lu()
        .solve(sys.c())
        .ok_or_else(|| MarginError::IllPosed {
            what: format!("I + D P (loop broken at channel {i}, others closed)"),
        })?;
    Ok(sys.a() - sys.b() * p * mc)
}

/// Loop-at-a-time classical and disk margins of every channel and the
/// multiloop disk margin of a stable loop (see the module docs).
///
/// # Errors
/// [`MarginError::UnstableClosedLoop`] when `feedback(L, I)` is not stable,
/// [`MarginError::IllPosed`], [`MarginError::NoConvergence`], and
/// [`MarginError::Input`] for a non-finite skew.
pub fn loop_margins(sys: &LoopSystem, opts: &MarginOptions) -> Result<MarginReport, MarginError> {
    if !opts.skew.is_finite() {
        return Err(crate::LinalgError::InvalidArgument {
            name: "skew",
            reason: "the disk-margin skew must be a finite number",
        }
        .into());
    }
    let closed_loop_poles = sys.check_closed_loop_stable()?;
    let m = sys.channels();
    let dt = sys.dt();
    let open_loop = eigenvalues(sys.a(), dt, "open-loop Schur iteration")?;
    // Poles of each channel's loop L_i (for SISO, of L itself).
    let channel_poles: Vec<Vec<Complex<f64>>> = if m == 1 {
        vec![open_loop.clone()]
    } else {
        (0..m)
            .map(|i| {
                eigenvalues(
                    &partial_loop_matrix(sys, i)?,
                    dt,
                    "partial-loop Schur iteration",
                )
            })
            .collect::<Result<_, _>>()?
    };
    let mut poles = closed_loop_poles.clone();
    poles.extend(open_loop.iter().copied());
    if m > 1 {
        poles.extend(channel_poles.iter().flatten().copied());
    }
    // Poles this close to s = 0 (z = 1) are integrators up to rounding: a
    // double or triple integrator is perturbed by ε^{1/2}, ε^{1/3}.
    let zero_tol = f64::EPSILON.cbrt() * sys.a().amax().max(1.0);
    let grid = grid::frequency_grid(&poles, dt, zero_tol);
    let fr = FrequencyResponse::new(sys);
    let full: Vec<Option<DMatrix<Complex<f64>>>> = grid.iter().map(|w| fr.at(*w)).collect();
    let c = (1.0 - opts.skew) / 2.0;
    // Endpoints: ω = 0 (just above it if L has a pole at 0) and, continuous, ω = ∞ (L = D).
    let w_small = grid[0] * 1e-6;
    let at_zero = fr.at(0.0).or_else(|| fr.at(w_small));
    let at_infinity = dt.is_none().then(|| sys.d().map(|v| Complex::new(v, 0.0)));
    let nyquist = dt.map(|t| std::f64::consts::PI / t);

    let loops = (0..m)
        .map(|i| {
            let eval = |w: f64| fr.at(w).and_then(|l| channel_response(&l, i));
            let vals: Vec<Option<Complex<f64>>> = full
                .iter()
                .map(|l| l.as_ref().and_then(|l| channel_response(l, i)))
                .collect();
            // ω = 0 is a phase crossing only if L_i is finite there: not when
            // it has a pole at s = 0 (z = 1) within rounding.
            let origin = if dt.is_some() { 1.0 } else { 0.0 };
            let integrator = channel_poles[i]
                .iter()
                .any(|p| (p - Complex::new(origin, 0.0)).norm() <= zero_tol);
            let endpoints_pc: Vec<f64> = (!integrator)
                .then_some(0.0)
                .into_iter()
                .chain(nyquist)
                .collect();
            let classical = classical::classical_margins(&grid, &vals, &endpoints_pc, &eval);
            let g = |w: f64| eval(w).and_then(|li| siso_balanced(li, c));
            let gvals: Vec<Option<f64>> = vals
                .iter()
                .map(|v| v.and_then(|li| siso_balanced(li, c)))
                .collect();
            let mut ends = Vec::new();
            if let Some(v) = at_zero
                .as_ref()
                .and_then(|l| channel_response(l, i))
                .and_then(|li| siso_balanced(li, c))
            {
                ends.push((0.0, v));
            }
            if let Some(v) = at_infinity
                .as_ref()
                .and_then(|l| channel_response(l, i))
                .and_then(|li| siso_balanced(li, c))
            {
                ends.push((f64::INFINITY, v));
            }
            let (pk, w) = peak(&grid, &gvals, &ends, &g).ok_or(NO_PEAK)?;
            Ok(LoopMargins {
                channel: i,
                classical,
                disk: DiskMargin::from_peak(pk, opts.skew, w),
            })
        })
        .collect::<Result<Vec<_>, MarginError>>()?;

    let multiloop_disk = if m == 1 {
        loops[0].disk
    } else {
        let g = |w: f64| fr.at(w).and_then(|l| balanced_sensitivity_gain(&l, c));
        let gvals: Vec<Option<f64>> = full
            .iter()
            .map(|l| l.as_ref().and_then(|l| balanced_sensitivity_gain(l, c)))
            .collect();
        let mut ends = Vec::new();
        if let Some(v) = at_zero
            .as_ref()
            .and_then(|l| balanced_sensitivity_gain(l, c))
        {
            ends.push((0.0, v));
        }
        if let Some(v) = at_infinity
            .as_ref()
            .and_then(|l| balanced_sensitivity_gain(l, c))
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

#[cfg(test)]
mod tests;
