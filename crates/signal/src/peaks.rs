//! Counting overshoot peaks: "PID shows a second overshoot peak, LQR a single
//! one".
//!
//! # Definition
//!
//! Let `e(t) = y(t) - y_final` be the error with respect to the final value
//! and `b > 0` the band half-width (for a step: `b = 0.02 * |y_final - y_init|`,
//! for a regulation channel: `b = 0.02 * |y(0) - target|`, with the target as
//! `y_final`). The count starts at the first sample where the response
//! *reaches* the final value, i.e. where `e` is zero or has the opposite sign
//! of `e(t[0])` (if `e(t[0]) = 0`, at the first sample); the approach before
//! that is the rise, not an overshoot. From there on, every *excursion* —
//! a maximal run of consecutive samples with `|e| > b`, all on the same side
//! of `y_final` — counts as one peak, located at its sample of largest `|e|`
//! (the first one on a plateau). An excursion ends when the signal comes
//! back into the band (`|e| <= b`) or jumps straight to the other side. Hence
//! oscillations and noise inside the band never count, a flat plateau
//! outside it counts once, a response that dips back into the band and
//! leaves it again on the same side counts twice, and an underdamped
//! second-order response counts one peak per half period whose envelope
//! exceeds the band (above *and* below `y_final`). An excursion still open at
//! the end of the record is counted. A monotone (e.g. first-order) approach
//! has 0 peaks; a classic single overshoot has 1.
//!
//! [`overshoot_peaks_with_hysteresis`] ends an excursion only when
//! `|e| <= b - h` (a Schmitt trigger), so measurement noise of amplitude
//! below `h` near the band edge cannot split one excursion into several;
//! [`overshoot_peaks`] is `h = 0`.
//!
//! Noise: with additive noise of amplitude `a`, the count is that of the
//! clean response as long as `a < b / 2` for a monotone approach, and every
//! clean extremum exceeds the band by more than `a` and `h >= 2a` for an
//! oscillating one. Noise comparable to the band makes the signal wander in
//! and out of it at the end of the approach and inflates the count; filter
//! the signal (or widen the band) first.
//!
//! Peaks are read from the samples, so a sample rate that is coarse with
//! respect to the oscillation can miss an excursion that only just leaves
//! the band.

use serde::Serialize;

use super::{MetricsError, Record, check_finite_arg};

/// Result of [`overshoot_peaks`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeakCount {
    /// Number of excursions outside the band after the final value is first
    /// reached.
    pub count: usize,
    /// `(time, y)` of the largest-error sample of each excursion, in time
    /// order.
    pub peaks: Vec<(f64, f64)>,
}

/// Number of overshoot peaks of `(t, y)` around `y_final` outside the band
/// `|y - y_final| <= band`; see the [module documentation](self).
///
/// # Errors
/// The [`MetricsError`] preconditions of every metric, a non-finite
/// `y_final`, or `band` not positive and finite.
pub fn overshoot_peaks(
    t: &[f64],
    y: &[f64],
    y_final: f64,
    band: f64,
) -> Result<PeakCount, MetricsError> {
    overshoot_peaks_of(Record::new(t, y)?, y_final, band, 0.0)
}

/// [`overshoot_peaks`] with hysteresis: an excursion ends only once
/// `|y - y_final| <= band - hysteresis` (or on a jump to the other side).
///
/// # Errors
/// As [`overshoot_peaks`], and `hysteresis` outside `[0, band)`.
pub fn overshoot_peaks_with_hysteresis(
    t: &[f64],
    y: &[f64],
    y_final: f64,
    band: f64,
    hysteresis: f64,
) -> Result<PeakCount, MetricsError> {
    overshoot_peaks_of(Record::new(t, y)?, y_final, band, hysteresis)
}

/// [`overshoot_peaks_with_hysteresis`] of a checked record
/// (`hysteresis` 0: [`overshoot_peaks`]).
///
/// # Errors
/// As [`overshoot_peaks_with_hysteresis`], but for the record's own checks.
pub fn overshoot_peaks_of(
    rec: Record<'_>,
    y_final: f64,
    band: f64,
    hysteresis: f64,
) -> Result<PeakCount, MetricsError> {
    let (t, y) = (rec.t(), rec.y());
    check_finite_arg("y_final", y_final)?;
    check_finite_arg("band", band)?;
    check_finite_arg("hysteresis", hysteresis)?;
    if band <= 0.0 {
        return Err(MetricsError::InvalidArgument {
            name: "band",
            value: band,
            reason: "must be positive",
        });
    }
    if !(0.0..band).contains(&hysteresis) {
        return Err(MetricsError::InvalidArgument {
            name: "hysteresis",
            value: hysteresis,
            reason: "must be in [0, band)",
        });
    }
    let e: Vec<f64> = y.iter().map(|&v| v - y_final).collect();
    let side0 = e[0].signum();
    let reached = e
        .iter()
        .position(|&v| v == 0.0 || e[0] == 0.0 || v.signum() != side0);
    let mut peaks = Vec::new();
    let Some(start) = reached else {
        return Ok(PeakCount { count: 0, peaks });
    };
    let release = band - hysteresis;
    // The open excursion: its side and the index of its largest |e| so far.
    let mut open: Option<(f64, usize)> = None;
    for (k, &ek) in e.iter().enumerate().skip(start) {
        if let Some((side, best)) = open {
            if ek.signum() != side || ek.abs() <= release {
                peaks.push((t[best], y[best]));
                open = None;
            } else if ek.abs() > e[best].abs() {
                open = Some((side, k));
            }
        }
        if open.is_none() && ek.abs() > band {
            open = Some((ek.signum(), k));
        }
    }
    if let Some((_, best)) = open {
        peaks.push((t[best], y[best]));
    }
    Ok(PeakCount {
        count: peaks.len(),
        peaks,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use std::f64::consts::PI;

    fn grid(t_end: f64, dt: f64) -> Vec<f64> {
        let n = (t_end / dt).round() as usize;
        (0..=n).map(|k| k as f64 * dt).collect()
    }

    fn second_order(t: &[f64], zeta: f64, wn: f64) -> Vec<f64> {
        let s = (1.0 - zeta * zeta).sqrt();
        let (wd, phi) = (wn * s, s.atan2(zeta));
        t.iter()
            .map(|&t| 1.0 - (-zeta * wn * t).exp() / s * (wd * t + phi).sin())
            .collect()
    }

    /// Extrema of the unit step response of the standard second-order
    /// system are at `t_k = k pi / wd` with `|e_k| = exp(-k zeta pi / sqrt(1 -
    /// zeta^2))`; the count is the number of `k >= 1` with `|e_k| > band`.
    fn analytic_count(zeta: f64, band: f64) -> usize {
        let decrement = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
        (1..).take_while(|&k| decrement.powi(k) > band).count()
    }

    #[test]
    fn first_order_has_no_peak() {
        let t = grid(20.0, 1e-3);
        let y: Vec<f64> = t.iter().map(|&t| 1.0 - (-t).exp()).collect();
        let p = overshoot_peaks(&t, &y, 1.0, 0.02).unwrap();
        assert_eq!(p.count, 0);
        assert!(p.peaks.is_empty());
    }

    #[test]
    fn underdamped_second_order_counts_match_the_envelope() {
        let band = 0.02;
        let wn = 2.0;
        for (zeta, expected) in [(0.5, 2), (0.2, 6)] {
            assert_eq!(analytic_count(zeta, band), expected);
            let t = grid(40.0, 1e-3);
            let y = second_order(&t, zeta, wn);
            let p = overshoot_peaks(&t, &y, 1.0, band).unwrap();
            assert_eq!(p.count, expected, "zeta = {zeta}: {:?}", p.peaks);
            let wd = wn * (1.0 - zeta * zeta).sqrt();
            let decrement = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
            for (k, &(tp, yp)) in p.peaks.iter().enumerate() {
                let k = (k + 1) as i32;
                assert!((tp - k as f64 * PI / wd).abs() <= 1e-3, "peak {k} at {tp}");
                // Alternating sides: above y_final for odd k.
                let e = -(-decrement).powi(k);
                assert!(
                    (yp - (1.0 + e)).abs() < 1e-6,
                    "peak {k}: {yp} vs {}",
                    1.0 + e
                );
            }
        }
    }

    #[test]
    fn sum_of_sines_with_same_side_double_peaks() {
        // e = sin t + a sin 3t = sin t (1 + 3a - 4a sin^2 t) with a = 0.99 has
        // no zero in (0, pi), a local minimum e(pi/2) = 1 - a = 0.01 inside
        // the band 0.02, and maxima where cos^2 t = (9a - 1) / (12a); the
        // negative half period mirrors it: 4 peaks in [0, 2 pi].
        let a = 0.99;
        let t = grid(2.0 * PI, 1e-4);
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 3.0 + t.sin() + a * (3.0 * t).sin())
            .collect();
        let p = overshoot_peaks(&t, &y, 3.0, 0.02).unwrap();
        assert_eq!(p.count, 4, "{:?}", p.peaks);
        let t1 = ((9.0 * a - 1.0) / (12.0 * a)).sqrt().acos();
        let s1 = t1.sin();
        let e1 = s1 * (1.0 + 3.0 * a - 4.0 * a * s1 * s1);
        let expected = [
            (t1, 3.0 + e1),
            (PI - t1, 3.0 + e1),
            (PI + t1, 3.0 - e1),
            (2.0 * PI - t1, 3.0 - e1),
        ];
        for (&(tp, yp), &(te, ye)) in p.peaks.iter().zip(expected.iter()) {
            assert!((tp - te).abs() <= 1e-4, "{tp} vs {te}");
            assert!((yp - ye).abs() < 1e-6, "{yp} vs {ye}");
        }
        // The humps stay separate for any band above the dip (0.01) and
        // merge into one excursion per side for a band below it.
        assert_eq!(overshoot_peaks(&t, &y, 3.0, 0.5).unwrap().count, 4);
        let merged = overshoot_peaks(&t, &y, 3.0, 0.005).unwrap();
        assert_eq!(merged.count, 2, "{:?}", merged.peaks);
    }

    #[test]
    fn plateau_counts_once_at_its_first_sample() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let y = [0.0, 0.5, 1.0, 1.1, 1.1, 1.1, 1.0, 1.0, 1.0, 1.0];
        let p = overshoot_peaks(&t, &y, 1.0, 0.02).unwrap();
        assert_eq!(p.count, 1);
        assert_eq!(p.peaks, vec![(3.0, 1.1)]);
    }

    #[test]
    fn jump_across_the_band_starts_a_new_excursion_and_open_end_counts() {
        let t: Vec<f64> = (0..6).map(f64::from).collect();
        let y = [0.0, 1.3, 0.8, 1.0, 1.0, 1.2];
        let p = overshoot_peaks(&t, &y, 1.0, 0.02).unwrap();
        assert_eq!(p.peaks, vec![(1.0, 1.3), (2.0, 0.8), (5.0, 1.2)]);
    }

    #[test]
    fn noise_inside_the_band_does_not_count() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let t = grid(20.0, 1e-3);
        // A settled channel with noise of up to 95 % of the band.
        let y: Vec<f64> = t
            .iter()
            .map(|_| 2.0 + rng.random_range(-0.019..0.019))
            .collect();
        assert_eq!(overshoot_peaks(&t, &y, 2.0, 0.02).unwrap().count, 0);

        // A first-order approach with noise of amplitude a < band / 2: the
        // noisy signal first reaches 1 when the clean error is >= -a, after
        // which the observed error stays >= -2a > -band, so no excursion.
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 - (-t).exp() + rng.random_range(-0.0095..0.0095))
            .collect();
        let p = overshoot_peaks(&t, &y, 1.0, 0.02).unwrap();
        assert_eq!(p.count, 0, "{:?}", p.peaks);

        // The documented limitation: noise comparable to the band at the end
        // of the approach produces spurious excursions; filter first.
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 - (-t).exp() + rng.random_range(-0.015..0.015))
            .collect();
        assert!(overshoot_peaks(&t, &y, 1.0, 0.02).unwrap().count > 0);
    }

    #[test]
    fn hysteresis_keeps_noise_at_the_band_edge_from_splitting_a_peak() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let t = grid(20.0, 1e-3);
        // zeta = 0.5: second extremum |e_2| = 0.0266, just outside the band.
        let y: Vec<f64> = second_order(&t, 0.5, 2.0)
            .iter()
            .map(|&v| v + rng.random_range(-0.003..0.003))
            .collect();
        let plain = overshoot_peaks(&t, &y, 1.0, 0.02).unwrap();
        assert!(plain.count > 2, "noise should split: {:?}", plain.count);
        let robust = overshoot_peaks_with_hysteresis(&t, &y, 1.0, 0.02, 0.0065).unwrap();
        assert_eq!(robust.count, 2, "{:?}", robust.peaks);
    }

    #[test]
    fn regulation_channel() {
        // x from 1 back to 0, zeta = 0.2: the same count as the step.
        let t = grid(40.0, 1e-3);
        let x: Vec<f64> = second_order(&t, 0.2, 2.0).iter().map(|v| 1.0 - v).collect();
        let p = overshoot_peaks(&t, &x, 0.0, 0.02 * 1.0).unwrap();
        assert_eq!(p.count, analytic_count(0.2, 0.02));
    }

    #[test]
    fn rejects_bad_arguments() {
        let t = [0.0, 1.0];
        let y = [0.0, 1.0];
        for (band, h) in [
            (0.0, 0.0),
            (-1.0, 0.0),
            (f64::NAN, 0.0),
            (0.1, 0.1),
            (0.1, -0.01),
        ] {
            assert!(matches!(
                overshoot_peaks_with_hysteresis(&t, &y, 1.0, band, h),
                Err(MetricsError::InvalidArgument { .. })
            ));
        }
        assert!(matches!(
            overshoot_peaks(&t, &[0.0], 1.0, 0.1),
            Err(MetricsError::LengthMismatch { .. })
        ));
    }
}
