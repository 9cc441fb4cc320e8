//! Classical (gain, phase, delay) margins of a SISO loop, as MATLAB
//! `allmargin` and python-control `stability_margins(..., returnall=True)`
//! define them for the negative feedback `feedback(L, 1)`.
//!
//! * **Phase crossings** `ω_pc`: `L(jω)` real and negative (phase −180°
//!   mod 360°), including `ω = 0` and, for a discrete loop, `ω = π/T` when
//!   `L` is finite and negative there (`ω = 0` is skipped when L has a pole
//!   or a zero there within rounding, see [`super::loop_margins`]). Each gives a gain margin
//!   `g = 1/|L(jω_pc)|`: the loop gain factor that puts `−1` on the Nyquist
//!   curve. `gain_margin_upper = min{g > 1}`, `gain_margin_lower =
//!   max{g < 1}` (`None` when there is no such crossing: the gain can be
//!   raised to ∞, resp. lowered to 0, without a crossing).
//! * **Gain crossings** `ω_gc`: `|L(jω)| = 1`. Each gives a phase margin
//!   `PM = ((∠L in degrees) mod 360) − 180 ∈ [−180, 180)` (python-control's
//!   convention); `phase_margin_deg` is the one of smallest `|PM|`.
//! * **Delay margin**: the extra loop delay `τ` that rotates `L(jω_gc)` onto
//!   `−1`, `τ = (PM mod 360)·π/180 / ω_gc`, minimized over the gain
//!   crossings; in seconds for discrete loops too (MATLAB reports it in
//!   sample periods: divide by T).
//!
//! Crossings are bracketed on the grid of [`super::grid`] as sign changes of
//! `sin ∠L = Im L / |L|` and of `(|L| − 1)/(|L| + 1)` (bounded, so poles and
//! zeros of L cause no overflow), plus pairs of crossings between two grid
//! points detected at local minima of `|f|` by maximizing `−f` between the
//! neighbours. Each bracket is refined with Brent's method in `ln ω` to
//! machine precision; a sign change across a pole on the axis (where `f`
//! jumps rather than passes through 0) is rejected by checking `|f| < 10⁻⁶`
//! at the refined root.

use nalgebra::Complex;

use super::scalar::{brent_max, brent_root};

/// One crossing: its frequency and the margin it gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Frequency (rad/s).
    pub frequency: f64,
    /// Gain margin (phase crossings) or phase margin in degrees (gain crossings).
    pub margin: f64,
}

/// Gain, phase and delay margins of one SISO loop, with all crossings.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ClassicalMargins {
    /// Smallest gain margin above 1 (`None`: the gain can grow without bound).
    pub gain_margin_upper: Option<f64>,
    /// Phase-crossing frequency of `gain_margin_upper` (rad/s).
    pub gain_margin_upper_frequency: Option<f64>,
    /// Largest gain margin below 1 (`None`: the gain can drop to 0).
    pub gain_margin_lower: Option<f64>,
    /// Phase-crossing frequency of `gain_margin_lower` (rad/s).
    pub gain_margin_lower_frequency: Option<f64>,
    /// Phase margin of smallest magnitude, degrees (`None`: `|L| ≠ 1` everywhere).
    pub phase_margin_deg: Option<f64>,
    /// Gain-crossing frequency of `phase_margin_deg` (rad/s).
    pub phase_margin_frequency: Option<f64>,
    /// Smallest destabilizing extra loop delay (s).
    pub delay_margin_s: Option<f64>,
    /// Gain-crossing frequency of `delay_margin_s` (rad/s).
    pub delay_margin_frequency: Option<f64>,
    /// Every phase crossing (frequency, gain margin), by frequency.
    pub phase_crossings: Vec<Crossing>,
    /// Every gain crossing (frequency, phase margin in degrees), by frequency.
    pub gain_crossings: Vec<Crossing>,
}

/// Largest `|f|` accepted at a refined root (rejects jumps across poles).
const ROOT_RESIDUAL: f64 = 1e-6;
/// A sign change between two grid values both below this is rounding noise,
/// not a crossing (e.g. a double integrator, whose `L(jω) ≈ −c/ω²` lies on
/// the negative real axis, so `Im L` is only rounding).
const NOISE: f64 = 1e-9;

fn phase_fn(l: Complex<f64>) -> f64 {
    let r = l.norm();
    if r > 0.0 { l.im / r } else { 0.0 }
}

fn gain_fn(l: Complex<f64>) -> f64 {
    let r = l.norm();
    if r.is_infinite() {
        1.0
    } else {
        (r - 1.0) / (r + 1.0)
    }
}

/// All roots of `f(L(ω))` in the grid's range, refined (frequencies, sorted).
fn roots<E, F>(grid: &[f64], vals: &[Option<Complex<f64>>], eval: &E, f: F) -> Vec<f64>
where
    E: Fn(f64) -> Option<Complex<f64>>,
    F: Fn(Complex<f64>) -> f64 + Copy,
{
    let ft = |t: f64| eval(t.exp()).map_or(f64::NAN, f);
    let fv: Vec<Option<f64>> = vals.iter().map(|v| v.map(f)).collect();
    let t: Vec<f64> = grid.iter().map(|w| w.ln()).collect();
    let mut found = Vec::new();
    let refine = |a: f64, b: f64, fa: f64, fb: f64, found: &mut Vec<f64>| {
        let r = brent_root(ft, a, b, fa, fb);
        if ft(r).abs() < ROOT_RESIDUAL {
            found.push(r.exp());
        }
    };
    for i in 0..grid.len() {
        let Some(fi) = fv[i] else { continue };
        if fi == 0.0 {
            // Exactly on a crossing (not at noise level: the neighbours are not tiny).
            let big = |j: Option<usize>| {
                j.and_then(|j| fv.get(j).copied().flatten())
                    .is_some_and(|f| f.abs() >= NOISE)
            };
            if big(i.checked_sub(1)) || big(Some(i + 1)) {
                found.push(grid[i]);
            }
            continue;
        }
        if let Some(Some(fj)) = fv.get(i + 1)
            && *fj != 0.0
            && (fi > 0.0) != (*fj > 0.0)
            && fi.abs().max(fj.abs()) >= NOISE
        {
            refine(t[i], t[i + 1], fi, *fj, &mut found);
        }
        // Two crossings between neighbours: a local minimum of |f| with no sign change.
        if i > 0
            && let (Some(Some(fl)), Some(Some(fr))) = (fv.get(i - 1), fv.get(i + 1))
            && (fi > 0.0) == (*fl > 0.0)
            && (fi > 0.0) == (*fr > 0.0)
            && fi.abs() < fl.abs()
            && fi.abs() < fr.abs()
            && fi.abs() >= NOISE
        {
            let sign = fi.signum();
            let (tm, vm) = brent_max(|x| -sign * ft(x), t[i - 1], t[i + 1]);
            if vm > 0.0 {
                let fm = -sign * vm;
                refine(t[i - 1], tm, *fl, fm, &mut found);
                refine(tm, t[i + 1], fm, *fr, &mut found);
            }
        }
    }
    found.sort_by(f64::total_cmp);
    found.dedup_by(|a, b| (*a - *b).abs() <= 1e-10 * b.abs());
    found
}

/// Classical margins of the SISO loop `eval(ω) = L(jω)` (`None` at a pole),
/// given its values `vals` on `grid` and the endpoints where a phase
/// crossing is checked directly (`0`, and `π/T` for a discrete loop).
pub(crate) fn classical_margins<E>(
    grid: &[f64],
    vals: &[Option<Complex<f64>>],
    endpoints: &[f64],
    eval: &E,
) -> ClassicalMargins
where
    E: Fn(f64) -> Option<Complex<f64>>,
{
    let mut pc_freqs = roots(grid, vals, eval, phase_fn);
    for &w in endpoints {
        if let Some(l) = eval(w)
            && l.re < 0.0
            && l.im.abs() <= 1e-9 * l.norm()
        {
            pc_freqs.push(w);
        }
    }
    pc_freqs.sort_by(f64::total_cmp);
    pc_freqs.dedup_by(|a, b| (*a - *b).abs() <= 1e-10 * b.abs());
    let phase_crossings: Vec<Crossing> = pc_freqs
        .into_iter()
        .filter_map(|w| {
            let l = eval(w)?;
            (l.re < 0.0 && l.norm() > 0.0).then(|| Crossing {
                frequency: w,
                margin: 1.0 / l.norm(),
            })
        })
        .collect();
    let gain_crossings: Vec<Crossing> = roots(grid, vals, eval, gain_fn)
        .into_iter()
        .filter_map(|w| {
            let l = eval(w)?;
            let pm = l.arg().to_degrees().rem_euclid(360.0) - 180.0;
            Some(Crossing {
                frequency: w,
                margin: pm,
            })
        })
        .collect();

    let upper = phase_crossings
        .iter()
        .filter(|c| c.margin > 1.0)
        .min_by(|a, b| a.margin.total_cmp(&b.margin));
    let lower = phase_crossings
        .iter()
        .filter(|c| c.margin < 1.0)
        .max_by(|a, b| a.margin.total_cmp(&b.margin));
    let pm = gain_crossings
        .iter()
        .min_by(|a, b| a.margin.abs().total_cmp(&b.margin.abs()));
    let delay = gain_crossings
        .iter()
        .filter(|c| c.frequency > 0.0)
        .map(|c| {
            (
                c.margin.rem_euclid(360.0).to_radians() / c.frequency,
                c.frequency,
            )
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    ClassicalMargins {
        gain_margin_upper: upper.map(|c| c.margin),
        gain_margin_upper_frequency: upper.map(|c| c.frequency),
        gain_margin_lower: lower.map(|c| c.margin),
        gain_margin_lower_frequency: lower.map(|c| c.frequency),
        phase_margin_deg: pm.map(|c| c.margin),
        phase_margin_frequency: pm.map(|c| c.frequency),
        delay_margin_s: delay.map(|d| d.0),
        delay_margin_frequency: delay.map(|d| d.1),
        phase_crossings,
        gain_crossings,
    }
}
