//! Integral performance metrics with the trapezoidal rule.
//!
//! On samples `(t_k, e_k)`, `k = 0..n-1`, with `h_k = t_{k+1} - t_k`:
//!
//! * `trapz(t, y) = sum_k h_k (y_k + y_{k+1}) / 2`
//! * `IAE  = trapz(t, |e|)`
//! * `ISE  = trapz(t, e^2)`
//! * `ITAE = trapz(t, (t - t_0) |e|)`: time is measured from the first
//!   sample, i.e. from the step.
//!
//! These are exactly `numpy.trapezoid(abs(e), t)` etc. (MATLAB
//! `trapz(t, abs(e))`); the trapezoid of `|e|` over an interval in which `e`
//! changes sign overestimates the integral of the linear interpolant by at
//! most `h |e_k - e_{k+1}| / 4`, which vanishes with the step size.
//! Non-uniform grids are fine.

use super::{MetricsError, Record, validate_series};

/// Trapezoidal integral of `y` over `t`.
///
/// # Errors
/// The [`MetricsError`] preconditions of every metric (equal lengths, at
/// least two samples, finite values, strictly increasing `t`).
pub fn trapz(t: &[f64], y: &[f64]) -> Result<f64, MetricsError> {
    validate_series(t, y)?;
    Ok(trapz_unchecked(t, y.iter().copied()))
}

/// Integral of the absolute error `∫ |e| dt`.
///
/// # Errors
/// As [`trapz`].
pub fn iae(t: &[f64], e: &[f64]) -> Result<f64, MetricsError> {
    Ok(iae_of(Record::new(t, e)?))
}

/// [`iae`] of a checked record of the error.
pub fn iae_of(rec: Record<'_>) -> f64 {
    trapz_unchecked(rec.t(), rec.y().iter().map(|v| v.abs()))
}

/// [`iae`] of the error `target − y` of a checked record `(t, y)`: the
/// bits of `iae(t, e)` with `e = target − y`, and its error where a sample
/// of `e` is not finite, in one pass without forming `e`.
///
/// Every panel `h (|e₀| + |e₁|) / 2` is at least 0, and infinite or NaN
/// where a sample is (`h > 0`), so a finite sum means every sample was
/// finite; only a sum that is not is searched for the sample (it may also
/// have overflowed from finite samples, and is then the answer, as
/// [`iae`]'s).
///
/// # Errors
/// [`MetricsError::NonFinite`] (of the signal) at the first sample whose
/// error is not finite.
pub fn iae_about(rec: Record<'_>, target: f64) -> Result<f64, MetricsError> {
    let (t, y) = (rec.t(), rec.y());
    let sum = trapz_unchecked(t, y.iter().map(|v| (target - v).abs()));
    if sum.is_finite() {
        return Ok(sum);
    }
    match y.iter().position(|v| !(target - v).is_finite()) {
        Some(index) => Err(MetricsError::NonFinite {
            what: "signal",
            index,
            value: target - y[index],
        }),
        None => Ok(sum),
    }
}

/// Integral of the squared error `∫ e² dt`.
///
/// # Errors
/// As [`trapz`].
pub fn ise(t: &[f64], e: &[f64]) -> Result<f64, MetricsError> {
    validate_series(t, e)?;
    Ok(trapz_unchecked(t, e.iter().map(|v| v * v)))
}

/// Integral of the time-weighted absolute error `∫ (t - t₀) |e| dt`.
///
/// # Errors
/// As [`trapz`].
pub fn itae(t: &[f64], e: &[f64]) -> Result<f64, MetricsError> {
    validate_series(t, e)?;
    let t0 = t[0];
    Ok(trapz_unchecked(
        t,
        t.iter().zip(e).map(|(&tk, &ek)| (tk - t0) * ek.abs()),
    ))
}

fn trapz_unchecked(t: &[f64], f: impl Iterator<Item = f64>) -> f64 {
    // Each panel takes the previous sample of `f` as it goes (no copy of
    // `f` into memory first); the panels and their sum are the same.
    let mut f = f;
    let Some(mut previous) = f.next() else {
        return std::iter::empty::<f64>().sum();
    };
    t.windows(2)
        .zip(f)
        .map(|(tw, f1)| {
            let f0 = std::mem::replace(&mut previous, f1);
            panel(tw[0], tw[1], f0, f1)
        })
        .sum()
}

/// The trapezoid `h (f₀ + f₁) / 2` between samples `(t0, f0)` and
/// `(t1, f1)`, as [`trapz`] and [`RunningTrapz`] both form it.
#[inline(always)]
fn panel(t0: f64, t1: f64, f0: f64, f1: f64) -> f64 {
    0.5 * (t1 - t0) * (f0 + f1)
}

/// [`trapz`] of samples that arrive one at a time, without keeping them:
/// the same panels summed in the same order from the same start (the sum
/// of nothing), so the same bits, and [`value`](Self::value) is `None`
/// exactly where [`trapz`] of the samples would be an error (fewer than
/// two samples, a time not finite or not above the one before, a sample
/// not finite). A log that records only the integral of a quantity (the
/// control effort of a sweep's flight) sums it with this.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunningTrapz {
    /// Samples taken.
    len: usize,
    /// The panels so far.
    sum: f64,
    /// The last sample.
    previous: (f64, f64),
    /// Whether every sample so far passes [`trapz`]'s checks.
    valid: bool,
}

impl RunningTrapz {
    /// Takes the sample `f` at time `t`.
    #[inline(always)]
    pub fn push(&mut self, t: f64, f: f64) {
        if self.len == 0 {
            self.sum = std::iter::empty::<f64>().sum();
            self.valid = t.is_finite() && f.is_finite();
        } else {
            let (t0, f0) = self.previous;
            self.sum += panel(t0, t, f0, f);
            self.valid &= t.is_finite() && t > t0 && f.is_finite();
        }
        self.previous = (t, f);
        self.len += 1;
    }

    /// [`trapz`] of the samples taken, or `None` where it is an error.
    pub fn value(&self) -> Option<f64> {
        (self.len >= 2 && self.valid).then_some(self.sum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `iae_about` is `iae` of the formed error to the bit, and its error
    /// where a sample of the error is not finite: the error overflowing
    /// (finite samples, a far target), a sum that overflows from finite
    /// errors (the answer, infinite), an infinite or NaN target.
    #[test]
    fn the_iae_about_a_target_is_the_iae_of_the_error() {
        let t: Vec<f64> = (0..101)
            .map(|k| 0.01 * k as f64 + 1e-7 * k as f64)
            .collect();
        let y: Vec<f64> = t.iter().map(|t| (5.0 * t).cos() - 0.3).collect();
        let check = |t: &[f64], y: &[f64], target: f64| {
            let e: Vec<f64> = y.iter().map(|v| target - v).collect();
            let want = iae(t, &e);
            let got = iae_about(Record::new(t, y).unwrap(), target);
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "target {target}");
            if let (Ok(g), Ok(w)) = (got, want) {
                assert_eq!(g.to_bits(), w.to_bits());
            }
        };
        for target in [0.0, -0.0, 0.45, -1e-300, 1e300, f64::INFINITY, f64::NAN] {
            check(&t, &y, target);
        }
        let mut far = y.clone();
        far[40] = -1.7e308;
        check(&t, &far, 1.7e308);
        // The check alone says the same: no error exactly where iae_about has none.
        for (y, target) in [
            (&y, 0.45),
            (&y, f64::INFINITY),
            (&y, f64::NAN),
            (&far, 1.7e308),
        ] {
            let rec = Record::new(&t, y).unwrap();
            assert_eq!(rec.error_finite(target), iae_about(rec, target).is_ok());
        }
        let huge: Vec<f64> = y.iter().map(|v| v * 1e308).collect();
        let wide: Vec<f64> = t.iter().map(|t| t * 1e300).collect();
        check(&wide, &huge, 0.0);
    }

    /// The running sum is `trapz` to the bit, and `None` exactly where
    /// `trapz` is an error: a sample or a time that is not finite, a time
    /// that stands still or goes back (at the start, the middle, the end),
    /// fewer than two samples.
    #[test]
    fn the_running_sum_is_trapz() {
        let t: Vec<f64> = (0..200)
            .map(|k| 1e-3 * k as f64 + 1e-9 * (k * k) as f64)
            .collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| (7.0 * t).sin() * (-t).exp() + 0.1)
            .collect();
        let running = |t: &[f64], y: &[f64]| {
            let mut r = RunningTrapz::default();
            for (t, y) in t.iter().zip(y) {
                r.push(*t, *y);
            }
            r.value()
        };
        let mut cases = vec![(t.clone(), y.clone())];
        for k in [0, 100, 199] {
            for bad in [f64::NAN, f64::INFINITY] {
                let mut yb = y.clone();
                yb[k] = bad;
                cases.push((t.clone(), yb));
                let mut tb = t.clone();
                tb[k] = bad;
                cases.push((tb, y.clone()));
            }
            let mut back = t.clone();
            back[k] = if k == 0 { t[1] } else { t[k - 1] };
            cases.push((back, y.clone()));
        }
        cases.push((t[..1].to_vec(), y[..1].to_vec()));
        cases.push((Vec::new(), Vec::new()));
        for (i, (t, y)) in cases.iter().enumerate() {
            let want = trapz(t, y).ok().map(f64::to_bits);
            assert_eq!(running(t, y).map(f64::to_bits), want, "case {i}");
            assert_eq!(want.is_some(), i == 0, "case {i}");
        }
    }

    fn grid(t_end: f64, dt: f64) -> Vec<f64> {
        let n = (t_end / dt).round() as usize;
        (0..=n).map(|k| k as f64 * dt).collect()
    }

    #[test]
    fn exact_for_piecewise_linear_on_a_non_uniform_grid() {
        let t = [0.0, 0.1, 0.5, 1.7, 2.0];
        let y: Vec<f64> = t.iter().map(|&t| 3.0 * t - 1.0).collect();
        // ∫0^2 (3t - 1) dt = 6 - 2 = 4
        assert!((trapz(&t, &y).unwrap() - 4.0).abs() < 1e-12);
        assert_eq!(trapz(&[1.0, 3.0], &[2.0, 2.0]).unwrap(), 4.0);
    }

    #[test]
    fn exponential_error_integrals() {
        // e = exp(-t) on [0, T]: IAE -> 1, ISE -> 1/2, ITAE -> 1. The
        // composite trapezoid error is h^2/12 (f'(T) - f'(0)) + O(h^4), i.e.
        // +h^2/12, +h^2/6 and -h^2/12 here, plus the truncated tails exp(-T),
        // exp(-2T)/2 and (T + 1) exp(-T).
        let horizon = 40.0;
        for dt in [1e-2, 1e-3] {
            let t = grid(horizon, dt);
            let e: Vec<f64> = t.iter().map(|&t| (-t).exp()).collect();
            let h2 = dt * dt;
            let tail = (horizon + 1.0) * (-horizon).exp();
            let cases = [
                (iae(&t, &e).unwrap(), 1.0, h2 / 12.0),
                (ise(&t, &e).unwrap(), 0.5, h2 / 6.0),
                (itae(&t, &e).unwrap(), 1.0, -h2 / 12.0),
            ];
            for (value, exact, leading) in cases {
                let err = value - exact;
                // The leading-order term predicts the error to 1 %.
                assert!(
                    (err - leading).abs() <= 0.01 * leading.abs() + tail,
                    "dt {dt}: {value} vs {exact}, error {err:e}, predicted {leading:e}"
                );
            }
        }
    }

    #[test]
    fn absolute_value_and_time_origin() {
        // Negative error counts like positive; ITAE measures time from t[0].
        let t = grid(40.0, 1e-3);
        let e: Vec<f64> = t.iter().map(|&t| -(-t).exp()).collect();
        let shifted: Vec<f64> = t.iter().map(|&t| t + 100.0).collect();
        let a = itae(&t, &e).unwrap();
        let b = itae(&shifted, &e).unwrap();
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        assert!((iae(&t, &e).unwrap() - 1.0).abs() < 1e-6);
        assert!(trapz(&t, &e).unwrap() < 0.0);
    }

    #[test]
    fn rejects_invalid_series() {
        assert!(matches!(
            iae(&[0.0, 1.0], &[0.0]),
            Err(MetricsError::LengthMismatch { .. })
        ));
        assert!(matches!(
            ise(&[1.0, 0.0], &[0.0, 0.0]),
            Err(MetricsError::NonMonotonicTime { .. })
        ));
        assert!(matches!(
            itae(&[0.0, 1.0], &[f64::NAN, 0.0]),
            Err(MetricsError::NonFinite { .. })
        ));
        assert!(matches!(
            trapz(&[], &[]),
            Err(MetricsError::TooFewSamples { len: 0 })
        ));
    }
}
