//! Metrics of sampled signals: step metrics, regulation metrics, overshoot peaks,
//! integral metrics, and reading a recorded signal back from a CSV file.
//! Nothing here knows what produced the signal.
//!
//! ```
//! use quadlab_signal::{StepInfoOptions, step_info};
//!
//! // A first-order step response y = 1 − e^(−t): the 10–90 % rise time is
//! // ln 9 and the 2 % settling time ln 50 (exactly, by linear interpolation
//! // between samples up to the grid's curvature error).
//! let t: Vec<f64> = (0..=20_000).map(|k| k as f64 * 1e-3).collect();
//! let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
//! let info = step_info(&t, &y, &StepInfoOptions::default()).unwrap();
//! assert!((info.rise_time.unwrap() - 9f64.ln()).abs() < 1e-6);
//! assert!((info.settling_time.unwrap() - 50f64.ln()).abs() < 1e-6);
//! assert_eq!(info.overshoot, 0.0);
//! ```
//!
//! All metric functions take a time vector `t` and a signal `y` of the same
//! length, with `t` strictly increasing and every value finite; they return
//! [`MetricsError`] otherwise instead of producing a silently wrong number.
//! The step, regulation, band-settling, overshoot-peak and IAE metrics
//! also have `_of` forms that take a [`Record`], a record already checked,
//! so that several figures of one record (or of several signals on one
//! [`TimeAxis`]) check it once.
//!
//! * [`step::step_info`]: MATLAB `stepinfo` / python-control `step_info`
//!   step-response characteristics, measured relative to the initial value.
//! * [`step::regulation_info`]: the same kind of figures for a channel that
//!   has to return to a target it started away from (no step in the
//!   reference, so `step_info` is undefined there).
//! * [`peaks::overshoot_peaks`]: the number of overshoot peaks outside a
//!   tolerance band, the figure behind "PID shows a second overshoot peak,
//!   LQR a single one".
//! * [`integral`]: trapezoidal IAE, ISE, ITAE.
//! * [`signal_csv::read_signal`]: one time/signal column pair from a CSV with
//!   unit-annotated headers such as `z [m]`.

pub mod integral;
pub mod peaks;
pub mod signal_csv;
pub mod step;

pub use integral::{RunningTrapz, iae, iae_about, iae_of, ise, itae, trapz};
pub use peaks::{PeakCount, overshoot_peaks, overshoot_peaks_of, overshoot_peaks_with_hysteresis};
pub use signal_csv::{SignalCsvError, read_signal};
pub use step::{
    CrossingTime, RegulationInfo, StepInfo, StepInfoOptions, band_settling_time,
    band_settling_time_of, regulation_info, regulation_info_of, step_info, step_info_of,
};

/// Why a metric could not be computed from the given samples or options.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// `t` and `y` have different lengths.
    #[error("time and signal lengths differ: {t_len} time samples, {y_len} signal samples")]
    LengthMismatch { t_len: usize, y_len: usize },

    /// A metric needs at least two samples.
    #[error("need at least 2 samples, got {len}")]
    TooFewSamples { len: usize },

    /// `t[index] <= t[index - 1]`.
    #[error(
        "time must be strictly increasing: t[{index}] = {current} after t[{}] = {previous}",
        index - 1
    )]
    NonMonotonicTime {
        index: usize,
        previous: f64,
        current: f64,
    },

    /// A NaN or infinite sample.
    #[error("non-finite {what} sample at index {index}: {value}")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },

    /// An option or scalar argument out of its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidArgument {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },

    /// `y_final == y_init`: there is no step to measure.
    #[error(
        "step size is zero (y_init = {y_init}, y_final = {y_final}): the signal ends where it \
         started, so there is no step to measure"
    )]
    ZeroStep { y_init: f64, y_final: f64 },

    /// Regulation channel that starts on its target: there is no deviation
    /// to scale the settling band with.
    #[error(
        "initial deviation from the target is zero (y[0] = target = {target}): \
         the settling band (a fraction of the initial deviation) would be empty"
    )]
    ZeroInitialDeviation { target: f64 },
}

/// A time axis that passed the checks of every metric: at least two
/// samples, all finite, strictly increasing.
///
/// A caller that computes figures of several signals sampled on one axis
/// (the channels of a flight) checks the axis once and then each signal's
/// length and finiteness alone ([`TimeAxis::record`]): the
/// increasing-time test is the larger half of [`Record::new`]'s checks, and it
/// would otherwise run once per figure.
#[derive(Debug, Clone, Copy)]
pub struct TimeAxis<'a>(&'a [f64]);

impl<'a> TimeAxis<'a> {
    /// `t`, checked: the errors [`Record::new`] gives for `t` against a
    /// clean signal of its length.
    pub fn new(t: &'a [f64]) -> Result<Self, MetricsError> {
        if t.len() < 2 {
            return Err(MetricsError::TooFewSamples { len: t.len() });
        }
        if t[0].is_finite() && t[t.len() - 1].is_finite() && rises(t) {
            return Ok(Self(t));
        }
        check_finite_slice("time", t)?;
        check_rising(t)?;
        Ok(Self(t))
    }

    /// The samples.
    pub fn samples(&self) -> &'a [f64] {
        self.0
    }

    /// `y` sampled on this axis, checked: the error [`Record::new`]
    /// gives for `(t, y)`, which with a checked `t` can only be about `y`
    /// (its length, then its first non-finite sample).
    pub fn record(&self, y: &'a [f64]) -> Result<Record<'a>, MetricsError> {
        if y.len() != self.0.len() {
            return Err(MetricsError::LengthMismatch {
                t_len: self.0.len(),
                y_len: y.len(),
            });
        }
        if !all_finite(y) {
            check_finite_slice("signal", y)?;
        }
        Ok(Record { t: self.0, y })
    }
}

/// A record `(t, y)` that passed the checks of every metric
/// ([`Record::new`]). The metrics' `_of` forms take it, so several
/// figures of one record check it once; the slice forms build it first.
#[derive(Debug, Clone, Copy)]
pub struct Record<'a> {
    t: &'a [f64],
    y: &'a [f64],
}

impl<'a> Record<'a> {
    /// `(t, y)`, checked: equal lengths, at least two samples, every value
    /// finite, `t` strictly increasing; the error names the first flaw.
    pub fn new(t: &'a [f64], y: &'a [f64]) -> Result<Self, MetricsError> {
        validate_series(t, y)?;
        Ok(Self { t, y })
    }

    /// The time samples.
    pub fn t(&self) -> &'a [f64] {
        self.t
    }

    /// The signal samples.
    pub fn y(&self) -> &'a [f64] {
        self.y
    }

    /// The time axis, checked with the record (for other signals on it).
    pub fn axis(&self) -> TimeAxis<'a> {
        TimeAxis(self.t)
    }

    /// Whether the error `target − y` is finite at every sample: where
    /// [`iae_about`] is not an error. One pass without an early exit
    /// (the finiteness check of [`Record::new`]).
    pub fn error_finite(&self, target: f64) -> bool {
        all_finite_as(self.y, |v| target - v)
    }
}

/// Checks the common preconditions of every metric: equal lengths, at least
/// two samples, finite values, strictly increasing time.
///
/// Every metric of a record calls this, so the usual case, a clean record,
/// is decided in two passes without an early exit that the compiler
/// vectorizes ([`rises`] over `t`, [`all_finite`] over `y`); only a record
/// that fails is searched for its first flaw, and the error is the same
/// either way.
pub(crate) fn validate_series(t: &[f64], y: &[f64]) -> Result<(), MetricsError> {
    if t.len() != y.len() {
        return Err(MetricsError::LengthMismatch {
            t_len: t.len(),
            y_len: y.len(),
        });
    }
    if t.len() < 2 {
        return Err(MetricsError::TooFewSamples { len: t.len() });
    }
    if t[0].is_finite() && t[t.len() - 1].is_finite() && rises(t) && all_finite(y) {
        return Ok(());
    }
    check_finite_slice("time", t)?;
    check_finite_slice("signal", y)?;
    check_rising(t)
}

/// The first sample of `t` that does not exceed its predecessor.
fn check_rising(t: &[f64]) -> Result<(), MetricsError> {
    for (index, pair) in t.windows(2).enumerate() {
        if pair[1] <= pair[0] {
            return Err(MetricsError::NonMonotonicTime {
                index: index + 1,
                previous: pair[0],
                current: pair[1],
            });
        }
    }
    Ok(())
}

/// Whether every element of `v` is finite: `x · 0` is ±0 for a finite
/// `x` and NaN for an infinite or NaN one, and a sum with a NaN in it
/// stays NaN.
fn all_finite(v: &[f64]) -> bool {
    all_finite_as(v, |x| x)
}

/// Whether `f(x)` is finite for every element `x` of `v`, by
/// [`all_finite`]'s sums.
#[inline(always)]
fn all_finite_as(v: &[f64], f: impl Fn(f64) -> f64) -> bool {
    let chunks = v.chunks_exact(4);
    let mut acc = [0.0_f64; 4];
    for x in chunks.remainder() {
        acc[0] += f(*x) * 0.0;
    }
    for c in chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += f(*x) * 0.0;
        }
    }
    acc.iter().all(|a| *a == 0.0)
}

/// Whether every difference of neighbours in `t` is positive, a NaN one
/// failing. With finite ends this is a finite, strictly increasing `t`:
/// a NaN sample makes its differences NaN, an infinite one inside makes
/// the next difference NaN or negative, and two distinct finite doubles
/// never differ by zero (gradual underflow), so `b − a > 0` is `b > a`.
fn rises(t: &[f64]) -> bool {
    let (earlier, later) = (&t[..t.len() - 1], &t[1..]);
    let (e4, l4) = (earlier.chunks_exact(4), later.chunks_exact(4));
    let mut up = [true; 4];
    for (a, b) in e4.remainder().iter().zip(l4.remainder()) {
        up[0] &= b - a > 0.0;
    }
    for (ea, lb) in e4.zip(l4) {
        for ((u, a), b) in up.iter_mut().zip(ea).zip(lb) {
            *u &= b - a > 0.0;
        }
    }
    up.iter().all(|u| *u)
}

fn check_finite_slice(what: &'static str, v: &[f64]) -> Result<(), MetricsError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(MetricsError::NonFinite {
            what,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

/// Rejects a NaN or infinite scalar argument.
pub(crate) fn check_finite_arg(name: &'static str, value: f64) -> Result<(), MetricsError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(MetricsError::InvalidArgument {
            name,
            value,
            reason: "must be finite",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first precondition that fails, at its first sample: what the
    /// whole-slice tests of [`validate_series`] must still report.
    fn first_flaw(t: &[f64], y: &[f64]) -> Result<(), MetricsError> {
        for (what, v) in [("time", t), ("signal", y)] {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                let value = v[index];
                return Err(MetricsError::NonFinite { what, index, value });
            }
        }
        match (1..t.len()).find(|&k| t[k] <= t[k - 1]) {
            Some(index) => Err(MetricsError::NonMonotonicTime {
                index,
                previous: t[index - 1],
                current: t[index],
            }),
            None => Ok(()),
        }
    }

    #[test]
    fn validation_finds_the_first_flaw_anywhere_in_a_long_record() {
        let n = 37;
        let clean_t: Vec<f64> = (0..n).map(|k| k as f64 * 0.25).collect();
        let clean_y: Vec<f64> = (0..n).map(|k| (k as f64).sin()).collect();
        let same = |t: &[f64], y: &[f64]| {
            let (got, want) = (validate_series(t, y), first_flaw(t, y));
            // NaN payloads compare unequal: compare the reports.
            assert_eq!(format!("{got:?}"), format!("{want:?}"));
        };
        same(&clean_t, &clean_y);
        // Differences that overflow, and neighbours one ulp apart (a
        // subnormal difference is still positive).
        let tiny = f64::from_bits(1);
        for t in [
            [-1.7e308, 1.7e308, f64::MAX],
            [1.7e308, -1.7e308, 0.0],
            [0.0, tiny, 2.0 * tiny],
            [0.0, tiny, tiny],
            [-tiny, -0.0, 0.0],
        ] {
            same(&t, &[0.0; 3]);
        }
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for k in 0..n {
                for j in [k, (k + 5) % n] {
                    let (mut t, mut y) = (clean_t.clone(), clean_y.clone());
                    t[k] = bad;
                    y[j] = bad;
                    same(&t, &y);
                    same(&clean_t, &y);
                    // A time flaw after a repeated sample, and before one.
                    let mut t = clean_t.clone();
                    t[j] = t[j.saturating_sub(1)];
                    same(&t, &clean_y);
                    t[k] = bad;
                    same(&t, &clean_y);
                }
            }
        }
    }

    /// What a checked time axis says of `t`, and of `y` on it, in
    /// [`validate_series`]'s form.
    fn on_axis(t: &[f64], y: &[f64]) -> (Result<(), MetricsError>, Result<(), MetricsError>) {
        match TimeAxis::new(t) {
            Ok(axis) => (Ok(()), axis.record(y).map(|_| ())),
            Err(e) => (Err(e), Ok(())),
        }
    }

    #[test]
    fn a_checked_axis_reports_what_validation_reports() {
        let n = 37;
        let clean_t: Vec<f64> = (0..n).map(|k| k as f64 * 0.25).collect();
        let clean_y: Vec<f64> = (0..n).map(|k| (k as f64).cos()).collect();
        let debug = |r: Result<(), MetricsError>| format!("{r:?}");
        // A flaw in t alone: the axis fails as the record does.
        let time_flaw = |t: &[f64]| {
            let y = &clean_y[..t.len()];
            let (axis, _) = on_axis(t, y);
            assert_eq!(debug(axis), debug(validate_series(t, y)));
        };
        // A flaw in y alone: the axis passes and y on it fails as the record does.
        let signal_flaw = |y: &[f64]| {
            let (axis, rec) = on_axis(&clean_t, y);
            assert_eq!(axis, Ok(()));
            assert_eq!(debug(rec), debug(validate_series(&clean_t, y)));
        };
        time_flaw(&clean_t);
        signal_flaw(&clean_y);
        time_flaw(&[]);
        time_flaw(&[0.0]);
        signal_flaw(&clean_y[1..]);
        signal_flaw(&[]);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for k in 0..n {
                let mut t = clean_t.clone();
                t[k] = bad;
                time_flaw(&t);
                let mut y = clean_y.clone();
                y[k] = bad;
                signal_flaw(&y);
                let mut t = clean_t.clone();
                t[k] = t[k.saturating_sub(1)];
                time_flaw(&t);
            }
        }
        let rec = TimeAxis::new(&clean_t).unwrap().record(&clean_y).unwrap();
        assert_eq!((rec.t(), rec.y()), (&clean_t[..], &clean_y[..]));
        assert_eq!(rec.axis().samples(), &clean_t[..]);
    }

    #[test]
    fn validation_reports_each_precondition() {
        assert_eq!(
            validate_series(&[0.0, 1.0], &[0.0]),
            Err(MetricsError::LengthMismatch { t_len: 2, y_len: 1 })
        );
        assert_eq!(
            validate_series(&[0.0], &[0.0]),
            Err(MetricsError::TooFewSamples { len: 1 })
        );
        assert_eq!(
            validate_series(&[0.0, 1.0, 1.0], &[0.0, 0.0, 0.0]),
            Err(MetricsError::NonMonotonicTime {
                index: 2,
                previous: 1.0,
                current: 1.0
            })
        );
        let err = validate_series(&[0.0, 1.0], &[0.0, f64::NAN]).unwrap_err();
        assert!(matches!(
            err,
            MetricsError::NonFinite {
                what: "signal",
                index: 1,
                ..
            }
        ));
        let err = validate_series(&[0.0, f64::INFINITY], &[0.0, 0.0]).unwrap_err();
        assert!(matches!(
            err,
            MetricsError::NonFinite {
                what: "time",
                index: 1,
                ..
            }
        ));
        assert_eq!(validate_series(&[0.0, 1.0], &[3.0, 4.0]), Ok(()));
    }

    #[test]
    fn error_messages_name_the_problem() {
        let msg = MetricsError::NonMonotonicTime {
            index: 5,
            previous: 2.0,
            current: 1.5,
        }
        .to_string();
        assert!(
            msg.contains("t[5] = 1.5") && msg.contains("t[4] = 2"),
            "{msg}"
        );
        let msg = MetricsError::ZeroStep {
            y_init: 1.0,
            y_final: 1.0,
        }
        .to_string();
        assert!(
            msg.contains("y_init = 1") && msg.contains("no step"),
            "{msg}"
        );
    }
}
