//! Step-response characteristics (MATLAB `stepinfo`, python-control
//! `step_info`) and the regulation counterpart for channels without a step.
//!
//! # Definitions implemented by [`step_info`]
//!
//! Let `y_init` be the initial value (option `y_init`, default: the first
//! sample `y[0]`), `y_final` the steady-state value (option `y_final`,
//! default: the last sample), `step = y_final - y_init`, and
//! `d(t) = sign(step) * (y(t) - y_init)` the progress towards the final value
//! (so `d` rises from 0 to `|step|` for positive and negative steps alike).
//!
//! * **Rise time**: `t_hi - t_lo`, where `t_lo` / `t_hi` is the first time
//!   `d(t)` reaches `lo * |step|` / `hi * |step|` (rise limits, default
//!   10 % and 90 %). With [`CrossingTime::Interpolated`] (default) the
//!   crossing time is linearly interpolated between the last sample below
//!   and the first sample at or above the level; with
//!   [`CrossingTime::Sample`] it is the time of that first sample.
//! * **Settling time**: the first time after which
//!   `|y(t) - y_final| <= threshold * |step|` holds for the rest of the record
//!   (default threshold 2 %). Found from the last sample `j` outside the
//!   band: interpolated between `t[j]` and `t[j+1]` where `|y - y_final|`
//!   crosses the band edge, or `t[j+1]` with [`CrossingTime::Sample`]. If no
//!   sample is outside, it is `t[0]`; if the last sample is outside, the
//!   response has not settled and the field is `None`. Note that with the
//!   default `y_final` (= last sample) the last sample is always inside the
//!   band, so a response that never settles can only be detected by passing
//!   `y_final` (e.g. the reference).
//! * **Settling min / max**: minimum / maximum of `y` over the samples from
//!   the first one at or above the upper rise limit to the end ("once the
//!   response has risen"); `None` if the response never reaches it.
//! * **Overshoot**: `100 * max(0, max d - |step|) / |step|` (percent of the
//!   step).
//! * **Undershoot**: `100 * max(0, -min d) / |step|`: how far, in percent of
//!   the step, the response first goes the wrong way (non-minimum-phase dip).
//! * **Peak**: `max |y(t) - y_init|`, **peak time** the first time it
//!   occurs; `peak_value` is the signal value `y` there. With `y_init = 0`
//!   this is exactly MATLAB's and python-control's "peak absolute value of
//!   y(t)".
//! * **Steady-state error**: `reference - y_final`, if a reference is given.
//!
//! # Where MATLAB and python-control differ, and what is implemented here
//!
//! * *Interpolation.* python-control 0.10.2 (`control/timeresp.py`) uses
//!   sample times: first sample with `sign(yf) * (y - 0.1 yf) >= 0`, and the
//!   sample after the last one with `|y/yf - 1| >= 2 %`. MATLAB's reported
//!   figures are linearly interpolated: its documentation example
//!   `tf([1 5 5],[1 1.65 5 6.5 2])` (RiseTime 3.8456, SettlingTime 27.9762,
//!   SettlingMin 2.0689, SettlingMax 2.6873, Overshoot 7.4915, Peak 2.6873 at
//!   8.0530) is reproduced to all printed digits by
//!   [`CrossingTime::Interpolated`] on a uniform grid with
//!   `dt = 8.053 / 92 s` (the grid MATLAB's `step` evidently chose; Peak and
//!   PeakTime are a sample of it), see `tests/stepinfo_golden.rs`. The
//!   default here is `Interpolated`, which also makes the times nearly
//!   independent of the sample rate; `Sample` reproduces python-control
//!   sample for sample.
//! * *Initial value.* MATLAB (R2021b+) measures everything relative to
//!   `yinit` (default 0); python-control always measures from 0 and scales
//!   the settling band with `|yf|`. Here `y_init` defaults to the first
//!   sample so that a step from hover at a non-zero altitude works without
//!   options; for responses that start at 0 (strictly proper systems) all
//!   three coincide.
//! * *Peak.* Both document "peak absolute value of y(t)". Here it is the
//!   peak of `|y - y_init|`, identical when `y_init = 0`; otherwise the
//!   absolute level would make e.g. a downward step from 1 to 0.5 report its
//!   peak at `t = 0`.
//! * *Settling min/max.* python-control clamps them with the final value
//!   (`min(.., yf)`, `max(.., yf)`), MATLAB does not; identical when
//!   `y_final` is the last sample. Not clamped here.
//! * *Band edge.* python-control counts `|e| = band` as outside; here it is
//!   inside (`<=`). This only matters for a sample exactly on the edge.
//! * *Undefined figures.* python-control raises `IndexError` when the
//!   response never reaches a rise limit; here rise time / settling min / max
//!   are `None`.

use serde::Serialize;

use super::{MetricsError, Record, check_finite_arg};

/// How the time at which a level is crossed is read from the samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum CrossingTime {
    /// Linear interpolation between the two samples around the crossing
    /// (MATLAB `stepinfo`).
    #[default]
    Interpolated,
    /// The time of the first sample past the crossing (python-control
    /// `step_info`).
    Sample,
}

/// Options of [`step_info`]; `Default` gives the MATLAB / python-control
/// defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInfoOptions {
    /// Settling band as a fraction of `|y_final - y_init|` (default 0.02).
    pub settling_threshold: f64,
    /// Lower and upper rise-time limits as fractions of the step
    /// (default 0.1, 0.9).
    pub rise_limits: (f64, f64),
    /// Steady-state value; default: the last sample.
    pub y_final: Option<f64>,
    /// Value before the step (MATLAB `yinit`); default: the first sample.
    pub y_init: Option<f64>,
    /// Commanded value, for `steady_state_error = reference - y_final`.
    pub reference: Option<f64>,
    /// Interpolated (MATLAB, default) or sample (python-control) crossing
    /// times for rise and settling time.
    pub crossing: CrossingTime,
}

impl Default for StepInfoOptions {
    fn default() -> Self {
        Self {
            settling_threshold: 0.02,
            rise_limits: (0.1, 0.9),
            y_final: None,
            y_init: None,
            reference: None,
            crossing: CrossingTime::Interpolated,
        }
    }
}

/// Step-response characteristics; see the [module documentation](self) for
/// the exact definitions. `None` marks a figure that is undefined for the
/// given record (serialised as JSON `null`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepInfo {
    /// Time from the lower to the upper rise limit \[s\].
    pub rise_time: Option<f64>,
    /// Time after which the response stays inside the settling band \[s\].
    pub settling_time: Option<f64>,
    /// Minimum of `y` once the response has risen.
    pub settling_min: Option<f64>,
    /// Maximum of `y` once the response has risen.
    pub settling_max: Option<f64>,
    /// Overshoot beyond `y_final`, percent of the step.
    pub overshoot: f64,
    /// Initial excursion in the wrong direction, percent of the step.
    pub undershoot: f64,
    /// `max |y - y_init|`.
    pub peak: f64,
    /// First time at which `peak` is attained \[s\].
    pub peak_time: f64,
    /// The signal value `y(peak_time)`.
    pub peak_value: f64,
    /// `y_final` used for the figures.
    pub steady_state: f64,
    /// `y_init` used for the figures.
    pub initial: f64,
    /// `reference - steady_state`, if a reference was given.
    pub steady_state_error: Option<f64>,
}

/// Step-response characteristics of the record `(t, y)`; the definitions are
/// in the [module documentation](self).
///
/// # Errors
/// [`MetricsError`] for mismatched lengths, fewer than two samples,
/// non-increasing time, non-finite samples or options, options out of range
/// (`settling_threshold` must be in (0, 1), rise limits `0 <= lo < hi <= 1`),
/// and [`MetricsError::ZeroStep`] when `y_final == y_init`.
pub fn step_info(t: &[f64], y: &[f64], opts: &StepInfoOptions) -> Result<StepInfo, MetricsError> {
    step_info_of(Record::new(t, y)?, opts)
}

/// [`step_info`] of a checked record.
///
/// # Errors
/// As [`step_info`], but for the record's own checks.
pub fn step_info_of(rec: Record<'_>, opts: &StepInfoOptions) -> Result<StepInfo, MetricsError> {
    let (t, y) = (rec.t(), rec.y());
    check_threshold(opts.settling_threshold)?;
    let (lo, hi) = opts.rise_limits;
    check_finite_arg("rise_limits.0", lo)?;
    check_finite_arg("rise_limits.1", hi)?;
    if !(0.0..=1.0).contains(&lo) {
        return Err(MetricsError::InvalidArgument {
            name: "rise_limits.0",
            value: lo,
            reason: "must be in [0, 1]",
        });
    }
    if !(hi > lo && hi <= 1.0) {
        return Err(MetricsError::InvalidArgument {
            name: "rise_limits.1",
            value: hi,
            reason: "must be in (lower limit, 1]",
        });
    }
    let n = y.len();
    let y_init = match opts.y_init {
        Some(v) => {
            check_finite_arg("y_init", v)?;
            v
        }
        None => y[0],
    };
    let y_final = match opts.y_final {
        Some(v) => {
            check_finite_arg("y_final", v)?;
            v
        }
        None => y[n - 1],
    };
    if let Some(r) = opts.reference {
        check_finite_arg("reference", r)?;
    }

    let step = y_final - y_init;
    let scale = y_init.abs().max(y_final.abs());
    if step == 0.0 || step.abs() <= 8.0 * f64::EPSILON * scale {
        return Err(MetricsError::ZeroStep { y_init, y_final });
    }
    let magnitude = step.abs();
    let sign = step.signum();
    // Progress towards the final value, in units of y; 0 at y_init, |step|
    // at y_final, for positive and negative steps alike.
    let d: Vec<f64> = y.iter().map(|&v| sign * (v - y_init)).collect();

    let lower = first_crossing(t, &d, lo * magnitude, opts.crossing);
    let upper = first_crossing(t, &d, hi * magnitude, opts.crossing);
    let rise_time = match (lower, upper) {
        (Some((t_lo, _)), Some((t_hi, _))) => Some(t_hi - t_lo),
        _ => None,
    };
    let (settling_min, settling_max) = match upper {
        Some((_, k)) => {
            let tail = &y[k..];
            (
                Some(tail.iter().copied().fold(f64::INFINITY, f64::min)),
                Some(tail.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
            )
        }
        None => (None, None),
    };

    let settling_time = settling_time(
        t,
        y,
        y_final,
        opts.settling_threshold * magnitude,
        opts.crossing,
    );

    let d_max = d.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let d_min = d.iter().copied().fold(f64::INFINITY, f64::min);
    let overshoot = 100.0 * (d_max - magnitude).max(0.0) / magnitude;
    let undershoot = 100.0 * (-d_min).max(0.0) / magnitude;

    let (k_peak, peak) = first_argmax_abs(y.iter().map(|&v| v - y_init));

    Ok(StepInfo {
        rise_time,
        settling_time,
        settling_min,
        settling_max,
        overshoot,
        undershoot,
        peak,
        peak_time: t[k_peak],
        peak_value: y[k_peak],
        steady_state: y_final,
        initial: y_init,
        steady_state_error: opts.reference.map(|r| r - y_final),
    })
}

/// Figures of a regulation channel: one that starts away from its target and
/// has to return to it (e.g. `x` from 1 m back to 0 while `z` steps), where
/// there is no step in the reference and [`step_info`] does not apply.
///
/// With `e(t) = y(t) - target` and `e0 = e(t[0])`:
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegulationInfo {
    /// `e0 = y[0] - target` (signed).
    pub initial_deviation: f64,
    /// The deviation `e(t)` of largest magnitude (signed); usually `e0`,
    /// larger if the channel first moves away from the target.
    pub peak_deviation: f64,
    /// First time at which `peak_deviation` is attained \[s\].
    pub peak_time: f64,
    /// Largest excursion past the target, on the side opposite to `e0`, in
    /// percent of `|e0|` (0 if the target is never crossed).
    pub overshoot: f64,
    /// First time after which `|e(t)| <= threshold * |e0|` holds for the rest
    /// of the record, linearly interpolated at the band edge as in
    /// [`step_info`]; `None` if the last sample is outside the band.
    pub settling_time: Option<f64>,
    /// Last sample of `y`.
    pub final_value: f64,
}

/// Regulation figures of `(t, y)` returning to `target`, with the settling
/// band `threshold * |y[0] - target|` (e.g. 0.02).
///
/// # Errors
/// The [`MetricsError`] preconditions of every metric, a non-finite `target`,
/// `threshold` outside (0, 1), and [`MetricsError::ZeroInitialDeviation`]
/// when the record starts exactly on the target.
pub fn regulation_info(
    t: &[f64],
    y: &[f64],
    target: f64,
    threshold: f64,
) -> Result<RegulationInfo, MetricsError> {
    regulation_info_of(Record::new(t, y)?, target, threshold)
}

/// [`regulation_info`] of a checked record.
///
/// # Errors
/// As [`regulation_info`], but for the record's own checks.
pub fn regulation_info_of(
    rec: Record<'_>,
    target: f64,
    threshold: f64,
) -> Result<RegulationInfo, MetricsError> {
    let (t, y) = (rec.t(), rec.y());
    check_finite_arg("target", target)?;
    check_threshold(threshold)?;
    let e0 = y[0] - target;
    if e0 == 0.0 {
        return Err(MetricsError::ZeroInitialDeviation { target });
    }
    let magnitude = e0.abs();
    let (k_peak, _) = first_argmax_abs(y.iter().map(|&v| v - target));
    // Excursion past the target: positive where e has the opposite sign of e0.
    let past = y
        .iter()
        .map(|&v| -e0.signum() * (v - target))
        .fold(0.0_f64, f64::max);
    Ok(RegulationInfo {
        initial_deviation: e0,
        peak_deviation: y[k_peak] - target,
        peak_time: t[k_peak],
        overshoot: 100.0 * past / magnitude,
        settling_time: settling_time(
            t,
            y,
            target,
            threshold * magnitude,
            CrossingTime::Interpolated,
        ),
        final_value: y[y.len() - 1],
    })
}

fn check_threshold(threshold: f64) -> Result<(), MetricsError> {
    check_finite_arg("settling threshold", threshold)?;
    if threshold > 0.0 && threshold < 1.0 {
        Ok(())
    } else {
        Err(MetricsError::InvalidArgument {
            name: "settling threshold",
            value: threshold,
            reason: "must be in (0, 1)",
        })
    }
}

/// First time `d` reaches `level` and the index of the first sample with
/// `d >= level`; `None` if it never does.
fn first_crossing(t: &[f64], d: &[f64], level: f64, mode: CrossingTime) -> Option<(f64, usize)> {
    let k = d.iter().position(|&v| v >= level)?;
    if k == 0 || mode == CrossingTime::Sample {
        return Some((t[k], k));
    }
    // d[k-1] < level <= d[k], so the denominator is positive.
    let frac = (level - d[k - 1]) / (d[k] - d[k - 1]);
    Some((t[k - 1] + frac * (t[k] - t[k - 1]), k))
}

/// First time after which `|y - target| <= band` for the rest of the record.
fn settling_time(t: &[f64], y: &[f64], target: f64, band: f64, mode: CrossingTime) -> Option<f64> {
    let err = |k: usize| (y[k] - target).abs();
    let Some(j) = last_outside(y, target, band) else {
        return Some(t[0]);
    };
    if j + 1 == y.len() {
        return None;
    }
    match mode {
        CrossingTime::Sample => Some(t[j + 1]),
        CrossingTime::Interpolated => {
            // err(j) > band >= err(j+1): the denominator is positive.
            let frac = (err(j) - band) / (err(j) - err(j + 1));
            Some(t[j] + frac * (t[j + 1] - t[j]))
        }
    }
}

/// The last index `k` with `|y[k] - target| > band` (a NaN is not
/// outside). From the end, a chunk of [`SCAN_CHUNK`] samples at a time is
/// tested in one loop that vectorizes, and only the chunk that has such a
/// sample is searched, from its end: the index a backward search sample by
/// sample finds, with a fraction of its instructions on a record that
/// settles early (the settling time scans everything after it).
fn last_outside(y: &[f64], target: f64, band: f64) -> Option<usize> {
    let outside = |v: f64| (v - target).abs() > band;
    let chunks = y.chunks_exact(SCAN_CHUNK);
    let tail = y.len() - chunks.remainder().len();
    if let Some(k) = chunks.remainder().iter().rposition(|v| outside(*v)) {
        return Some(tail + k);
    }
    for (c, chunk) in chunks.enumerate().rev() {
        if chunk.iter().fold(false, |any, v| any | outside(*v))
            && let Some(k) = chunk.iter().rposition(|v| outside(*v))
        {
            return Some(c * SCAN_CHUNK + k);
        }
    }
    None
}

/// The samples [`last_outside`] tests at once: four SSE2 vectors in the
/// baseline x86-64 build this crate is compiled for.
const SCAN_CHUNK: usize = 8;

/// First time after which `|y(t) - target| <= band` holds for the rest of
/// the record (an absolute band), linearly interpolated at the band edge as
/// the settling time of [`step_info`]; `t[0]` if no sample is outside the
/// band, `None` if the last sample is.
///
/// # Errors
/// The [`MetricsError`] preconditions of every metric, and a non-finite or
/// negative `target` / `band`.
pub fn band_settling_time(
    t: &[f64],
    y: &[f64],
    target: f64,
    band: f64,
) -> Result<Option<f64>, MetricsError> {
    band_settling_time_of(Record::new(t, y)?, target, band)
}

/// [`band_settling_time`] of a checked record.
///
/// # Errors
/// As [`band_settling_time`], but for the record's own checks.
pub fn band_settling_time_of(
    rec: Record<'_>,
    target: f64,
    band: f64,
) -> Result<Option<f64>, MetricsError> {
    let (t, y) = (rec.t(), rec.y());
    check_finite_arg("target", target)?;
    check_finite_arg("band", band)?;
    if band < 0.0 {
        return Err(MetricsError::InvalidArgument {
            name: "band",
            value: band,
            reason: "must be >= 0",
        });
    }
    Ok(settling_time(
        t,
        y,
        target,
        band,
        CrossingTime::Interpolated,
    ))
}

/// Index and value of the first maximum of `|v|`.
fn first_argmax_abs(values: impl Iterator<Item = f64>) -> (usize, f64) {
    let mut best = (0, f64::NEG_INFINITY);
    for (k, v) in values.enumerate() {
        if v.abs() > best.1 {
            best = (k, v.abs());
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunked backward search finds the index a search sample by
    /// sample finds: records of every length around the chunk size and
    /// beyond, outside samples anywhere (first, last, in a remainder, none),
    /// NaN samples, and a band that nothing or everything is outside of.
    #[test]
    fn last_outside_is_the_backward_search() {
        let naive = |y: &[f64], target: f64, band: f64| {
            (0..y.len()).rev().find(|&k| (y[k] - target).abs() > band)
        };
        // A deterministic scramble of sample k (no random crate needed).
        let noise = |k: usize, seed: u64| {
            let h = (k as u64 ^ seed).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            (h >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in (0..40).chain([100, 1001, 4096]) {
            for seed in 0..12_u64 {
                let mut y: Vec<f64> = (0..n).map(|k| 0.5 + 0.01 * noise(k, seed)).collect();
                // A few samples outside the band 0.5 ± 0.1, at places the
                // seed picks (or none), one NaN.
                for m in 0..(seed % 4) as usize {
                    if n > 0 {
                        let k = (noise(m, seed + 99) * n as f64) as usize % n;
                        y[k] = if m % 2 == 0 { 0.9 } else { 0.1 };
                    }
                }
                if seed % 3 == 0 && n > 2 {
                    y[n / 2] = f64::NAN;
                }
                for band in [0.1, 0.0, 1.0] {
                    assert_eq!(
                        last_outside(&y, 0.5, band),
                        naive(&y, 0.5, band),
                        "{n} {seed} {band}"
                    );
                }
            }
        }
    }

    fn grid(t_end: f64, dt: f64) -> Vec<f64> {
        let n = (t_end / dt).round() as usize;
        (0..=n).map(|k| k as f64 * dt).collect()
    }

    /// Unit step response of `wn^2 / (s^2 + 2 zeta wn s + wn^2)`.
    fn second_order(t: &[f64], zeta: f64, wn: f64) -> Vec<f64> {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let phi = (1.0 - zeta * zeta).sqrt().atan2(zeta);
        t.iter()
            .map(|&t| {
                1.0 - (-zeta * wn * t).exp() / (1.0 - zeta * zeta).sqrt() * (wd * t + phi).sin()
            })
            .collect()
    }

    #[test]
    fn band_settling_time_is_the_last_exit_from_an_absolute_band() {
        let t = [0.0, 1.0, 2.0, 3.0];
        // |y - 1| = 1, 0.5, 0.1, 0.05 against band 0.2: last outside at t = 1,
        // crossing 0.2 at 1 + (0.5 - 0.2) / (0.5 - 0.1) = 1.75.
        let y = [0.0, 1.5, 0.9, 1.05];
        assert_eq!(band_settling_time(&t, &y, 1.0, 0.2).unwrap(), Some(1.75));
        assert_eq!(band_settling_time(&t, &y, 1.0, 2.0).unwrap(), Some(0.0));
        assert_eq!(band_settling_time(&t, &y, 1.0, 0.01).unwrap(), None);
        assert!(band_settling_time(&t, &y, 1.0, -1.0).is_err());
    }

    #[test]
    fn first_order_matches_closed_form() {
        // y = 1 - exp(-t): 10 % at ln(10/9), 90 % at ln 10, 2 % band at ln 50.
        let dt = 1e-3;
        let t = grid(30.0, dt);
        let y: Vec<f64> = t.iter().map(|&t| 1.0 - (-t).exp()).collect();
        let s = step_info(&t, &y, &StepInfoOptions::default()).unwrap();
        let rise = s.rise_time.unwrap();
        assert!((rise - 9.0_f64.ln()).abs() < 1e-6, "rise {rise}");
        let ts = s.settling_time.unwrap();
        assert!((ts - 50.0_f64.ln()).abs() < 1e-5, "settling {ts}");
        assert_eq!(s.overshoot, 0.0);
        assert_eq!(s.undershoot, 0.0);
        assert_eq!(s.initial, 0.0);
        assert_eq!(s.peak_time, 30.0);

        // Sample mode is late by less than one sample.
        let opts = StepInfoOptions {
            crossing: CrossingTime::Sample,
            ..Default::default()
        };
        let s2 = step_info(&t, &y, &opts).unwrap();
        let ts2 = s2.settling_time.unwrap();
        assert!(ts2 >= ts && ts2 - ts < dt, "{ts2} vs {ts}");
        assert!((s2.rise_time.unwrap() - rise).abs() < dt);
    }

    #[test]
    fn second_order_overshoot_and_peak_time() {
        let (zeta, wn) = (0.3, 2.0);
        let t = grid(20.0, 1e-3);
        let y = second_order(&t, zeta, wn);
        let s = step_info(
            &t,
            &y,
            &StepInfoOptions {
                y_final: Some(1.0),
                reference: Some(1.0),
                ..Default::default()
            },
        )
        .unwrap();
        let os = 100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        let tp = std::f64::consts::PI / (wn * (1.0 - zeta * zeta).sqrt());
        assert!((s.overshoot - os).abs() < 1e-4, "{} vs {os}", s.overshoot);
        assert!((s.peak_time - tp).abs() <= 1e-3);
        assert!((s.peak - (1.0 + os / 100.0)).abs() < 1e-6);
        assert!((s.settling_max.unwrap() - (1.0 + os / 100.0)).abs() < 1e-6);
        assert!(s.settling_min.unwrap() < 1.0);
        assert_eq!(s.steady_state_error, Some(0.0));
    }

    #[test]
    fn offset_and_negative_steps_give_the_same_relative_figures() {
        let t = grid(20.0, 1e-3);
        let base = second_order(&t, 0.4, 1.5);
        let reference = step_info(&t, &base, &StepInfoOptions::default()).unwrap();
        // Step from hover at 5 m up by 2 m, and down by 2 m.
        for (offset, gain) in [(5.0, 2.0), (5.0, -2.0), (0.0, -1.0)] {
            let y: Vec<f64> = base.iter().map(|&v| offset + gain * v).collect();
            let s = step_info(&t, &y, &StepInfoOptions::default()).unwrap();
            assert!((s.initial - (offset + gain * base[0])).abs() < 1e-12);
            assert!((s.steady_state - (offset + gain * base[base.len() - 1])).abs() < 1e-12);
            let close = |a: Option<f64>, b: Option<f64>| (a.unwrap() - b.unwrap()).abs() < 1e-9;
            assert!(close(s.rise_time, reference.rise_time));
            assert!(close(s.settling_time, reference.settling_time));
            assert!((s.overshoot - reference.overshoot).abs() < 1e-9);
            assert!((s.peak - gain.abs() * reference.peak).abs() < 1e-9);
            assert_eq!(s.peak_time, reference.peak_time);
            assert!((s.peak_value - (offset + gain * reference.peak_value)).abs() < 1e-9);
            let (lo, hi) = if gain > 0.0 {
                (reference.settling_min, reference.settling_max)
            } else {
                (reference.settling_max, reference.settling_min)
            };
            assert!((s.settling_min.unwrap() - (offset + gain * lo.unwrap())).abs() < 1e-9);
            assert!((s.settling_max.unwrap() - (offset + gain * hi.unwrap())).abs() < 1e-9);
        }
    }

    #[test]
    fn explicit_y_init_overrides_the_first_sample() {
        // Direct feedthrough: y jumps to 0.5 at t = 0, then y = 1 - 0.5 e^-t.
        // Measured from y_init = 0 (MATLAB's default) the 10 % level is
        // already passed at t = 0 and the 90 % level is at ln 5.
        let t = grid(20.0, 1e-3);
        let y: Vec<f64> = t.iter().map(|&t| 1.0 - 0.5 * (-t).exp()).collect();
        let from_zero = step_info(
            &t,
            &y,
            &StepInfoOptions {
                y_init: Some(0.0),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(from_zero.initial, 0.0);
        assert!((from_zero.rise_time.unwrap() - 5.0_f64.ln()).abs() < 1e-5);
        assert!((from_zero.peak - y[y.len() - 1]).abs() < 1e-12);
        // Measured from the first sample the step is 0.5: 10 % .. 90 % of it.
        let from_first = step_info(&t, &y, &StepInfoOptions::default()).unwrap();
        assert_eq!(from_first.initial, 0.5);
        assert!((from_first.rise_time.unwrap() - 9.0_f64.ln()).abs() < 1e-5);
    }

    #[test]
    fn undershoot_of_a_non_minimum_phase_shape() {
        // Starts with slope -1 (goes the wrong way first), then rises to 1.
        let t = grid(10.0, 1e-2);
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 - (-t).exp() - 2.0 * t * (-2.0 * t).exp())
            .collect();
        let s = step_info(&t, &y, &StepInfoOptions::default()).unwrap();
        let min = y.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(min < 0.0);
        let expected = -100.0 * min / y[y.len() - 1];
        assert!((s.undershoot - expected).abs() < 1e-12);
    }

    #[test]
    fn never_settling_and_never_rising_are_none() {
        let t = grid(10.0, 1e-2);
        // Sustained oscillation around 1 measured against the reference 1.
        let y: Vec<f64> = t.iter().map(|&t| 1.0 - (3.0 * t).cos()).collect();
        let s = step_info(
            &t,
            &y,
            &StepInfoOptions {
                y_final: Some(1.0),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(s.settling_time, None);
        // Creeps to 50 % of a commanded final value of 1: no 90 % crossing.
        let y: Vec<f64> = t.iter().map(|&t| 0.5 * (1.0 - (-t).exp())).collect();
        let s = step_info(
            &t,
            &y,
            &StepInfoOptions {
                y_final: Some(1.0),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(s.rise_time, None);
        assert_eq!(s.settling_min, None);
        assert_eq!(s.settling_time, None);
        let json = serde_json::to_string(&s).unwrap();
        assert!(json.contains("\"rise_time\":null"), "{json}");
    }

    #[test]
    fn rejects_bad_input() {
        let t = [0.0, 1.0, 2.0];
        let opts = StepInfoOptions::default();
        assert!(matches!(
            step_info(&t, &[1.0, 2.0, 1.0], &opts),
            Err(MetricsError::ZeroStep { .. })
        ));
        assert!(matches!(
            step_info(&t, &[0.0, 1.0], &opts),
            Err(MetricsError::LengthMismatch { .. })
        ));
        assert!(matches!(
            step_info(&[0.0], &[0.0], &opts),
            Err(MetricsError::TooFewSamples { len: 1 })
        ));
        assert!(matches!(
            step_info(&[0.0, 2.0, 1.0], &[0.0, 1.0, 1.0], &opts),
            Err(MetricsError::NonMonotonicTime { index: 2, .. })
        ));
        assert!(matches!(
            step_info(&t, &[0.0, f64::NAN, 1.0], &opts),
            Err(MetricsError::NonFinite { index: 1, .. })
        ));
        for bad in [
            StepInfoOptions {
                settling_threshold: 0.0,
                ..Default::default()
            },
            StepInfoOptions {
                rise_limits: (0.9, 0.1),
                ..Default::default()
            },
            StepInfoOptions {
                y_final: Some(f64::NAN),
                ..Default::default()
            },
        ] {
            assert!(matches!(
                step_info(&t, &[0.0, 1.0, 1.0], &bad),
                Err(MetricsError::InvalidArgument { .. })
            ));
        }
    }

    #[test]
    fn regulation_of_a_second_order_initial_condition() {
        // x(0) = 1, x'(0) = 0 returning to 0: x = 1 - step response, so its
        // overshoot past 0 equals the step overshoot, at the same time.
        let (zeta, wn) = (0.3, 2.0);
        let t = grid(20.0, 1e-3);
        let x: Vec<f64> = second_order(&t, zeta, wn).iter().map(|v| 1.0 - v).collect();
        let r = regulation_info(&t, &x, 0.0, 0.02).unwrap();
        let os = 100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        assert!((r.initial_deviation - 1.0).abs() < 1e-12);
        assert_eq!(r.peak_deviation, r.initial_deviation);
        assert_eq!(r.peak_time, 0.0);
        assert!((r.overshoot - os).abs() < 1e-4, "{} vs {os}", r.overshoot);
        let step = step_info(
            &t,
            &second_order(&t, zeta, wn),
            &StepInfoOptions {
                y_final: Some(1.0),
                ..Default::default()
            },
        )
        .unwrap();
        assert!((r.settling_time.unwrap() - step.settling_time.unwrap()).abs() < 1e-9);
        assert_eq!(r.final_value, x[x.len() - 1]);
    }

    #[test]
    fn regulation_first_order_settling_and_errors() {
        let t = grid(10.0, 1e-3);
        let x: Vec<f64> = t.iter().map(|&t| -2.0 * (-t).exp()).collect();
        let r = regulation_info(&t, &x, 0.0, 0.02).unwrap();
        assert!((r.settling_time.unwrap() - 50.0_f64.ln()).abs() < 1e-5);
        assert_eq!(r.overshoot, 0.0);
        assert_eq!(r.initial_deviation, -2.0);
        assert!(matches!(
            regulation_info(&t, &x, -2.0, 0.02),
            Err(MetricsError::ZeroInitialDeviation { .. })
        ));
        assert!(matches!(
            regulation_info(&t, &x, 0.0, 1.5),
            Err(MetricsError::InvalidArgument { .. })
        ));
        // A channel that first moves away: peak deviation beyond e0.
        let y: Vec<f64> = t.iter().map(|&t| (1.0 + 2.0 * t) * (-t).exp()).collect();
        let r = regulation_info(&t, &y, 0.0, 0.02).unwrap();
        assert!((r.peak_time - 0.5).abs() <= 1e-3);
        assert!((r.peak_deviation - 2.0 * (-0.5_f64).exp()).abs() < 1e-6);
    }
}
