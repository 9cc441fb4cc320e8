//! The metrics of one flight, channel by channel, and whether it succeeded.
//!
//! A flight that diverged has no channel metrics: its figures say
//! "diverged at t (reason)" ([`FlightMetrics::diverged`]) and only the
//! actuator demand up to the stop is kept. For a completed flight every state
//! channel is classified by what the flight asks of it:
//! - **step**: a reference channel (x, y, z, ψ) whose final reference
//!   differs from the initial state. Two kinds of figures, kept apart:
//!   MATLAB `stepinfo` figures measured from the initial value against the
//!   channel's **own final value** (what a paper means by "settles at 0.34 in
//!   0.7 s": they describe the shape of the response, not whether it reached
//!   the target), and the figures **about the reference** ([`ReferenceFit`]):
//!   steady-state error, settling time into the band around the reference
//!   (2 % of the step, [`SuccessBands::step_fraction`]) and reached yes/no;
//!   plus the overshoot-peak count and IAE/ISE/ITAE of `r − y`;
//! - **hold**: a reference channel whose reference is constant at the initial
//!   value (a scenario's x, y, z, ψ default to holding their start): the
//!   peak deviation and the [`ReferenceFit`] against an absolute band
//!   ([`SuccessBands`], default 0.05 m for x, y, z and 2° for ψ);
//! - **regulation**: a non-reference channel that starts away from its
//!   target 0 — peak deviation, overshoot past the target, time to enter and
//!   stay within 2 % of the initial deviation, overshoot-peak count in that
//!   band, IAE/ISE/ITAE;
//! - **quiet**: a non-reference channel that starts at 0 — only the peak
//!   deviation.
//!
//! **Success** ([`FlightMetrics::success`]): the flight completed, every
//! step and hold channel reached its band and stayed in it to the end, and
//! every regulation channel settled.
//!
//! Whole-flight figures: control effort `∫‖U − U_hover‖² dt` (trapezoidal, N²s
//! and (N·m)²s summed as they come), peak rotor speed, the fraction of
//! control updates the actuator had to clamp, the peak tilt (angle between
//! body z and the vertical, `acos(cos φ cos θ)`) and the actuator demand
//! ([`Demand`]: peak commanded thrust, torques and rotor speeds and the share
//! of updates beyond what the rotors can give, limits on or not).

use serde::{Deserialize, Serialize};

use super::integral::{iae, ise, itae, trapz};
use super::peaks::overshoot_peaks;
use super::step::{
    RegulationInfo, StepInfo, StepInfoOptions, band_settling_time_of, regulation_info, step_info,
};
use super::{MetricsError, Record};
use crate::model::state::{STATE_NAMES, idx};
use crate::model::{Demand, StateVec};
use crate::sim::columns::effort_integrand;
use crate::sim::reference::REFERENCE_CHANNELS;
use crate::sim::{RunStatus, Setpoints, SimResult};
use crate::validate::{FieldError, positive};

/// Settling band as a fraction of the step (or initial deviation).
pub const SETTLING_THRESHOLD: f64 = 0.02;

/// The bands a flight's reference channels are judged by (scenario
/// `[success]` table, sweep `[base.success]`): a channel with a step by a
/// fraction of the step around its reference, a channel held constant by an
/// absolute band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SuccessBands {
    /// Band of a step channel, as a fraction of the step (default 0.02).
    pub step_fraction: f64,
    /// Band of a held x (m, default 0.05).
    pub x: f64,
    /// Band of a held y (m, default 0.05).
    pub y: f64,
    /// Band of a held z (m, default 0.05).
    pub z: f64,
    /// Band of a held ψ (degrees, default 2).
    pub psi_deg: f64,
}

impl Default for SuccessBands {
    fn default() -> Self {
        Self {
            step_fraction: SETTLING_THRESHOLD,
            x: 0.05,
            y: 0.05,
            z: 0.05,
            psi_deg: 2.0,
        }
    }
}

impl SuccessBands {
    /// Checks every field (`prefix` is prepended to field names).
    pub fn validate(&self, prefix: &str) -> Result<(), FieldError> {
        let f = self.step_fraction;
        if !(f.is_finite() && f > 0.0 && f < 1.0) {
            return Err(FieldError::new(
                format!("{prefix}step_fraction"),
                f,
                "must be in (0, 1)",
            ));
        }
        positive(&format!("{prefix}x"), self.x)?;
        positive(&format!("{prefix}y"), self.y)?;
        positive(&format!("{prefix}z"), self.z)?;
        positive(&format!("{prefix}psi_deg"), self.psi_deg)?;
        Ok(())
    }

    /// The band of reference channel `index` (state units) for a step of
    /// `step` (0 for a held channel).
    pub fn band(&self, index: usize, step: f64) -> f64 {
        if step != 0.0 {
            return self.step_fraction * step.abs();
        }
        match index {
            idx::X => self.x,
            idx::Y => self.y,
            idx::PSI => self.psi_deg.to_radians(),
            _ => self.z,
        }
    }
}

/// How a reference channel ended against its reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReferenceFit {
    /// The band around the final reference (state units).
    pub band: f64,
    /// Final reference minus the last sample.
    pub steady_state_error: f64,
    /// When the channel entered the band for good (s); `None` if its last
    /// sample is outside.
    pub settling_time: Option<f64>,
    /// Whether it entered the band and stayed in it to the end.
    pub reached: bool,
}

impl ReferenceFit {
    pub(crate) fn new(t: &[f64], y: &[f64], reference: f64, band: f64) -> Result<Self, String> {
        let rec = Record::new(t, y).map_err(|e| e.to_string())?;
        Self::of(rec, reference, band).map_err(|e| e.to_string())
    }

    /// The fit of a checked record (which has at least two samples).
    pub(crate) fn of(rec: Record<'_>, reference: f64, band: f64) -> Result<Self, MetricsError> {
        let settling_time = band_settling_time_of(rec, reference, band)?;
        let last = rec.y()[rec.y().len() - 1];
        Ok(Self {
            band,
            steady_state_error: reference - last,
            settling_time,
            reached: settling_time.is_some(),
        })
    }
}

/// Integral error figures of a channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorIntegrals {
    /// ∫|e| dt.
    pub iae: f64,
    /// ∫e² dt.
    pub ise: f64,
    /// ∫t|e| dt.
    pub itae: f64,
}

/// The metrics of one state channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ChannelMetrics {
    /// The reference steps away from the initial value.
    Step {
        /// Final reference.
        reference: f64,
        /// MATLAB `stepinfo` figures about the channel's **own final value**
        /// (the shape of the response, not whether it reached the reference).
        #[serde(rename = "stepinfo_about_own_final_value")]
        info: StepInfo,
        /// The figures about the reference (band: 2 % of the step).
        to_reference: ReferenceFit,
        /// Overshoot peaks outside the 2 % band around the final value.
        overshoot_peaks: usize,
        /// Times of those peaks (s).
        peak_times: Vec<f64>,
        /// Integral errors of `r − y`.
        integrals: ErrorIntegrals,
    },
    /// A reference channel held at a constant value.
    Hold {
        /// The reference.
        reference: f64,
        /// Largest |y − reference|.
        peak_deviation: f64,
        /// When (s).
        peak_time: f64,
        /// The figures about the reference (an absolute band).
        to_reference: ReferenceFit,
        /// Integral errors of `r − y`.
        integrals: ErrorIntegrals,
    },
    /// A non-reference channel that starts away from its target and must
    /// return.
    Regulation {
        /// The target.
        target: f64,
        /// Regulation figures.
        info: RegulationInfo,
        /// Overshoot peaks outside the 2 % band of the initial deviation.
        overshoot_peaks: usize,
        /// Times of those peaks (s).
        peak_times: Vec<f64>,
        /// Integral errors of `target − y`.
        integrals: ErrorIntegrals,
    },
    /// A non-reference channel that starts at its target.
    Quiet {
        /// Largest |y − target|.
        peak_deviation: f64,
        /// When (s).
        peak_time: f64,
    },
    /// Not computable (e.g. a run that diverged at once).
    Unavailable {
        /// Why.
        reason: String,
    },
}

impl ChannelMetrics {
    /// The overshoot-peak count, for step and regulation channels.
    pub fn overshoot_peaks(&self) -> Option<usize> {
        match self {
            Self::Step {
                overshoot_peaks, ..
            }
            | Self::Regulation {
                overshoot_peaks, ..
            } => Some(*overshoot_peaks),
            _ => None,
        }
    }

    /// The settling time (own final value for steps, target for regulation).
    pub fn settling_time(&self) -> Option<f64> {
        match self {
            Self::Step { info, .. } => info.settling_time,
            Self::Regulation { info, .. } => info.settling_time,
            _ => None,
        }
    }

    /// The figures about the reference, for step and hold channels.
    pub fn to_reference(&self) -> Option<&ReferenceFit> {
        match self {
            Self::Step { to_reference, .. } | Self::Hold { to_reference, .. } => Some(to_reference),
            _ => None,
        }
    }

    /// Whether the channel did what the flight asked of it: reached its
    /// reference band (step, hold), settled at its target (regulation);
    /// always for quiet channels, never for unavailable ones.
    pub fn met(&self) -> bool {
        match self {
            Self::Step { to_reference, .. } | Self::Hold { to_reference, .. } => {
                to_reference.reached
            }
            Self::Regulation { info, .. } => info.settling_time.is_some(),
            Self::Quiet { .. } => true,
            Self::Unavailable { .. } => false,
        }
    }
}

/// One named channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NamedChannel {
    /// State name.
    pub name: &'static str,
    /// Its metrics.
    #[serde(flatten)]
    pub metrics: ChannelMetrics,
}

/// All metrics of a flight.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlightMetrics {
    /// `diverged at t s (reason)` for a flight that stopped early (it then
    /// has no channel metrics), `None` for a completed one.
    pub diverged: Option<String>,
    /// Completed, and every channel met what it was asked
    /// ([`ChannelMetrics::met`]).
    pub success: bool,
    /// Per state, eq. (13) order; empty for a diverged flight.
    pub channels: Vec<NamedChannel>,
    /// `∫‖U − U_hover‖² dt`.
    pub control_effort: f64,
    /// Largest commanded rotor speed (rad/s).
    pub peak_rotor_speed: f64,
    /// Fraction of control updates clamped by the actuator.
    pub saturated_fraction: f64,
    /// Largest angle between body z and the vertical, `acos(cos φ cos θ)`
    /// (degrees).
    pub peak_tilt_deg: f64,
    /// What the controller asked of the rotors, limits or not.
    pub demand: Demand,
}

/// The angle between body z and the vertical (rad), `acos(cos φ cos θ)`:
/// the third entry of `R e3` is `cos φ cos θ` for ZYX Euler angles.
pub fn tilt(x: &StateVec) -> f64 {
    tilt_of(x[idx::PHI], x[idx::THETA])
}

/// [`tilt`] of roll `phi` and pitch `theta`.
fn tilt_of(phi: f64, theta: f64) -> f64 {
    (phi.cos() * theta.cos()).clamp(-1.0, 1.0).acos()
}

/// The largest [`tilt`] over the states `xs` (0 for none): exactly
/// `xs.iter().map(tilt).fold(0.0, f64::max)`, without a cosine for every
/// sample.
///
/// Where `|φ|, |θ| ≤ 1` both cosines lie in `[1 − x²/2, 1 − x²/2 + x⁴/24]`
/// (Taylor bounds, valid for every x) and are positive, so
/// `c = cos φ cos θ` is bracketed by the products of the bounds, widened by
/// `δ = 1e-12` (far beyond the few ulps of rounding in the bounds, the
/// cosines and their product; `x⁴/24` is formed as `x⁴ · (1/24)`, a
/// multiplication instead of a division at every sample, one rounding
/// more). A sample whose lower bound exceeds the
/// smallest upper bound `U` has a `c` larger by more than `2δ` minus
/// those ulps than the sample attaining `U`, hence a smaller `acos` (its
/// slope is at least 1 in magnitude, so the order survives `acos`'s own
/// rounding): it cannot be the largest and is skipped. So is a sample with
/// `φ = θ = 0` (tilt exactly `acos(1) = +0`, which never raises a maximum
/// that starts at `+0`). Every other sample, and every one with a larger
/// angle, is evaluated by [`tilt`] itself.
pub fn peak_tilt(xs: &[StateVec]) -> f64 {
    peak_tilt_of(xs.iter().map(|x| (x[idx::PHI], x[idx::THETA])))
}

/// [`peak_tilt`] of the samples' `(φ, θ)` pairs (a log kept as columns
/// gives them without the rest of the state).
pub fn peak_tilt_of(angles: impl Iterator<Item = (f64, f64)> + Clone) -> f64 {
    const DELTA: f64 = 1e-12;
    let bounds = |(a, b): (f64, f64)| {
        if a.abs() > 1.0 || b.abs() > 1.0 {
            return None;
        }
        let lo = |v: f64| 1.0 - 0.5 * v * v;
        let hi = |v: f64| lo(v) + v * v * v * v * (1.0 / 24.0);
        Some((lo(a) * lo(b) - DELTA, hi(a) * hi(b) + DELTA))
    };
    // The smallest upper bound, taken four samples at a time into four
    // running minima so that each comparison need not wait for the last:
    // the same number as one running minimum, since every upper bound is
    // at least 1/4 (no zero whose sign the order could pick) and
    // `f64::min` passes over a NaN in any order.
    let mut minima = [f64::INFINITY; 4];
    let mut uppers = angles
        .clone()
        .map(|x| bounds(x).map_or(f64::INFINITY, |(_, u)| u));
    'samples: loop {
        for m in &mut minima {
            let Some(u) = uppers.next() else {
                break 'samples;
            };
            *m = m.min(u);
        }
    }
    let upper = minima.into_iter().fold(f64::INFINITY, f64::min);
    angles
        .filter(|&(a, b)| !(a == 0.0 && b == 0.0))
        .filter(|&x| bounds(x).is_none_or(|(l, _)| l <= upper))
        .map(|(a, b)| tilt_of(a, b))
        .fold(0.0, f64::max)
}

impl FlightMetrics {
    /// The metrics of state `name`.
    pub fn channel(&self, name: &str) -> Option<&ChannelMetrics> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| &c.metrics)
    }

    /// The longest `stepinfo` settling time (own final value) over step
    /// and regulation channels, `None` if one of them never settles or the
    /// flight diverged.
    pub fn settling_time_max(&self) -> Option<f64> {
        if self.diverged.is_some() {
            return None;
        }
        longest_settling(self.channels.iter().filter_map(|c| match &c.metrics {
            ChannelMetrics::Step { .. } | ChannelMetrics::Regulation { .. } => {
                Some(c.metrics.settling_time())
            }
            _ => None,
        }))
    }
}

/// The longest of the settling times of the channels that count (step and
/// regulation channels, in channel order), `None` when one of them never
/// settles, 0 when none counts: the one rule of
/// [`FlightMetrics::settling_time_max`] and [`super::headline`].
pub(crate) fn longest_settling(times: impl IntoIterator<Item = Option<f64>>) -> Option<f64> {
    times
        .into_iter()
        .try_fold(0.0, |worst: f64, s| s.map(|s| worst.max(s)))
}

fn integrals(t: &[f64], target: &[f64], y: &[f64]) -> Result<ErrorIntegrals, String> {
    let e: Vec<f64> = target.iter().zip(y).map(|(r, v)| r - v).collect();
    Ok(ErrorIntegrals {
        iae: iae(t, &e).map_err(|e| e.to_string())?,
        ise: ise(t, &e).map_err(|e| e.to_string())?,
        itae: itae(t, &e).map_err(|e| e.to_string())?,
    })
}

/// What a flight asks of a channel (the classes of the module
/// documentation), from its final target, its initial value and whether it
/// has a reference profile: the one classification of [`flight_metrics`]
/// and [`super::headline`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    /// A reference channel whose final reference differs from `x0`.
    Step,
    /// A reference channel held at `x0`.
    Hold,
    /// A non-reference channel that starts away from its target.
    Regulation,
    /// A non-reference channel that starts at its target.
    Quiet,
}

impl Role {
    /// The role of a channel starting at `x0` with final target `target`,
    /// `reference` when it has a reference profile.
    pub(crate) fn of(target: f64, x0: f64, reference: bool) -> Self {
        match reference {
            true if (target - x0).abs() > 1e-12 => Self::Step,
            true => Self::Hold,
            false if (x0 - target).abs() > 1e-9 => Self::Regulation,
            false => Self::Quiet,
        }
    }
}

fn channel(
    t: &[f64],
    y: &[f64],
    r: &[f64],
    x0: f64,
    reference_band: Option<&dyn Fn(f64) -> f64>,
) -> Result<ChannelMetrics, String> {
    let target = *r.last().ok_or("no samples")?;
    let role = Role::of(target, x0, reference_band.is_some());
    if let Some(band) = reference_band {
        if role == Role::Step {
            let opts = StepInfoOptions {
                y_init: Some(x0),
                reference: Some(target),
                ..StepInfoOptions::default()
            };
            let info = step_info(t, y, &opts).map_err(|e| e.to_string())?;
            let own_band = SETTLING_THRESHOLD * (info.steady_state - x0).abs();
            let peaks =
                overshoot_peaks(t, y, info.steady_state, own_band).map_err(|e| e.to_string())?;
            return Ok(ChannelMetrics::Step {
                reference: target,
                to_reference: ReferenceFit::new(t, y, target, band(target - x0))?,
                overshoot_peaks: peaks.count,
                peak_times: peaks.peaks.iter().map(|p| p.0).collect(),
                integrals: integrals(t, r, y)?,
                info,
            });
        }
        let (k, dev) = peak_deviation(y, target);
        return Ok(ChannelMetrics::Hold {
            reference: target,
            peak_deviation: dev,
            peak_time: t[k],
            to_reference: ReferenceFit::new(t, y, target, band(0.0))?,
            integrals: integrals(t, r, y)?,
        });
    }
    if role == Role::Regulation {
        let info = regulation_info(t, y, target, SETTLING_THRESHOLD).map_err(|e| e.to_string())?;
        let band = SETTLING_THRESHOLD * (x0 - target).abs();
        let peaks = overshoot_peaks(t, y, target, band).map_err(|e| e.to_string())?;
        return Ok(ChannelMetrics::Regulation {
            target,
            overshoot_peaks: peaks.count,
            peak_times: peaks.peaks.iter().map(|p| p.0).collect(),
            integrals: integrals(t, r, y)?,
            info,
        });
    }
    let (k, dev) = peak_deviation(y, target);
    Ok(ChannelMetrics::Quiet {
        peak_deviation: dev,
        peak_time: t[k],
    })
}

/// The fraction of the flight's control updates the rotors saturated (0
/// for a flight without updates).
pub(crate) fn saturated_fraction(result: &SimResult) -> f64 {
    if result.control_updates == 0 {
        0.0
    } else {
        result.saturated_updates as f64 / result.control_updates as f64
    }
}

/// Index and size of the largest |y − target|.
pub(crate) fn peak_deviation(y: &[f64], target: f64) -> (usize, f64) {
    y.iter()
        .map(|v| (v - target).abs())
        .enumerate()
        .fold(
            (0, 0.0),
            |(bk, bd), (k, d)| if d > bd { (k, d) } else { (bk, bd) },
        )
}

/// The metrics of a flight from `x0` tracking `setpoints`, judged by
/// `bands`, with hover thrust `hover_thrust`.
pub fn flight_metrics(
    result: &SimResult,
    x0: &StateVec,
    setpoints: &Setpoints,
    bands: &SuccessBands,
    hover_thrust: f64,
) -> FlightMetrics {
    let traj = &result.trajectory;
    let t = &traj.t;
    let diverged = match &result.status {
        RunStatus::Completed => None,
        RunStatus::Diverged { time, reason } => Some(format!("diverged at {time:.4} s ({reason})")),
    };
    let channels: Vec<NamedChannel> = if diverged.is_some() {
        Vec::new()
    } else {
        (0..12)
            .map(|i| {
                let y = traj.state(i);
                let band = |step: f64| bands.band(i, step);
                let reference_band = setpoints
                    .profile(i)
                    .is_some()
                    .then_some(&band as &dyn Fn(f64) -> f64);
                let r = if REFERENCE_CHANNELS.iter().any(|(_, j)| *j == i) {
                    traj.reference_of(i)
                } else {
                    vec![0.0; y.len()]
                };
                let metrics = channel(t, &y, &r, x0[i], reference_band)
                    .unwrap_or_else(|reason| ChannelMetrics::Unavailable { reason });
                NamedChannel {
                    name: STATE_NAMES[i],
                    metrics,
                }
            })
            .collect()
    };
    let success = diverged.is_none() && channels.iter().all(|c| c.metrics.met());
    let effort: Vec<f64> = traj
        .u
        .iter()
        .map(|u| effort_integrand(u, hover_thrust))
        .collect();
    FlightMetrics {
        diverged,
        success,
        channels,
        control_effort: trapz(t, &effort).unwrap_or(0.0),
        peak_rotor_speed: result.peak_rotor_speed,
        saturated_fraction: saturated_fraction(result),
        peak_tilt_deg: peak_tilt(&traj.x).to_degrees(),
        demand: result.demand,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Input;
    use crate::sim::reference::RefChannel;
    use crate::sim::{ChannelProfile, Divergence, Trajectory};

    /// A flight whose z follows `z(t)` for 10 s (1 kHz), everything else at 0.
    fn flight(z: impl Fn(f64) -> f64, status: RunStatus) -> SimResult {
        let mut traj = Trajectory::default();
        let mut x = StateVec::zeros();
        for k in 0..=10_000 {
            let t = k as f64 * 1e-3;
            x[idx::Z] = z(t);
            traj.push(t, &x, &StateVec::zeros(), &Input::zeros(), [0.0; 4]);
        }
        SimResult {
            status,
            trajectory: traj,
            final_state: x,
            final_time: 10.0,
            control_updates: 0,
            saturated_updates: 0,
            peak_rotor_speed: 0.0,
            demand: Demand::default(),
        }
    }

    fn metrics(z: impl Fn(f64) -> f64, z_ref: ChannelProfile, status: RunStatus) -> FlightMetrics {
        let mut r = flight(z, status);
        let x0 = r.trajectory.x[0];
        let sp = Setpoints::new().with(RefChannel::Z, z_ref).holding(&x0);
        for (t, rv) in r.trajectory.t.iter().zip(r.trajectory.reference.iter_mut()) {
            *rv = crate::sim::ReferenceSignal::at(&sp, *t);
        }
        flight_metrics(&r, &x0, &sp, &SuccessBands::default(), 9.81)
    }

    #[test]
    fn a_hold_that_sinks_is_a_failure_and_a_hold_that_holds_a_success() {
        let hold = ChannelProfile::Constant { value: 1.0 };
        let sink = metrics(|t| 1.0 - 0.1 * t, hold, RunStatus::Completed);
        let fit = sink.channel("z").unwrap().to_reference().unwrap();
        assert!(!fit.reached && !sink.success);
        assert!((fit.steady_state_error - 1.0).abs() < 1e-12);
        assert!(matches!(
            sink.channel("z"),
            Some(ChannelMetrics::Hold { .. })
        ));
        let still = metrics(|_| 1.0, hold, RunStatus::Completed);
        assert!(still.success);
        // Within the 0.05 m band after a 0.04 m sag that recovers.
        let sag = metrics(|t| 1.0 - 0.04 * (-t).exp() * t, hold, RunStatus::Completed);
        assert!(sag.success);
    }

    #[test]
    fn a_step_that_settles_short_of_its_reference_is_a_failure() {
        let step = ChannelProfile::Step {
            value: 1.0,
            time: 0.0,
            initial: 0.0,
        };
        // First-order response to 0.8: stepinfo settles (own final value,
        // 4 time constants ≈ 3.9 s), the reference is missed by 0.2.
        let m = metrics(|t| 0.8 * (1.0 - (-t).exp()), step, RunStatus::Completed);
        let c = m.channel("z").unwrap();
        let ChannelMetrics::Step { info, .. } = c else {
            panic!("{c:?}")
        };
        let ts = info.settling_time.unwrap();
        assert!((ts - 0.02f64.recip().ln()).abs() < 0.05, "{ts}");
        let fit = c.to_reference().unwrap();
        assert!(!fit.reached && fit.settling_time.is_none() && !m.success);
        assert!((fit.steady_state_error - 0.2).abs() < 1e-3);
        assert!((fit.band - 0.02).abs() < 1e-15);
        let full = metrics(|t| 1.0 - (-t).exp(), step, RunStatus::Completed);
        assert!(full.success);
    }

    #[test]
    fn a_diverged_flight_has_no_channel_metrics() {
        let status = RunStatus::Diverged {
            time: 0.264,
            reason: Divergence::NonFinite {
                quantity: "z".into(),
            },
        };
        let m = metrics(|_| 0.0, ChannelProfile::Constant { value: 0.0 }, status);
        assert!(m.channels.is_empty() && !m.success);
        assert_eq!(
            m.diverged.as_deref(),
            Some("diverged at 0.2640 s (z is not finite)")
        );
        assert_eq!(m.settling_time_max(), None);
    }

    /// Against every sample's tilt, to the bit: small oscillating angles
    /// (the bounds skip most samples), ties, zeros, angles beyond 1 rad, a
    /// tilt that rises for long then falls, NaN and infinite angles, one
    /// sample, none.
    #[test]
    fn peak_tilt_is_the_largest_tilt_to_the_bit() {
        let naive = |xs: &[StateVec]| xs.iter().map(tilt).fold(0.0, f64::max);
        let at = |phi: f64, theta: f64| {
            let mut x = StateVec::zeros();
            x[idx::PHI] = phi;
            x[idx::THETA] = theta;
            x
        };
        let wobble: Vec<StateVec> = (0..5000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                at(
                    0.3 * (-t).exp() * (7.0 * t).sin(),
                    -0.2 * (-0.5 * t).exp() * (3.0 * t).cos(),
                )
            })
            .collect();
        let tiny: Vec<StateVec> = (0..3000)
            .map(|k| at(1e-9 * (k as f64).sin(), 1e-12 * (k as f64 * 0.7).cos()))
            .collect();
        let ties = vec![at(0.1, -0.2), at(-0.1, 0.2), at(0.2, 0.1), at(0.0, 0.0)];
        let large = vec![at(0.1, 0.0), at(2.5, 0.3), at(-0.4, 1.2), at(-3.1, -3.0)];
        let zeros = vec![at(0.0, 0.0), at(-0.0, 0.0), at(0.0, -0.0)];
        // Rising for 2000 samples, then falling back; a NaN and an
        // infinite sample.
        let rise_fall: Vec<StateVec> = (0..4000)
            .map(|k| {
                let s = (k as f64 * 1e-3 * std::f64::consts::PI / 4.0).sin();
                at(0.3 * s, -0.25 * s * s)
            })
            .collect();
        let mut odd = rise_fall.clone();
        odd[100] = at(f64::NAN, 0.1);
        odd[3000] = at(0.2, f64::INFINITY);
        for xs in [
            &wobble,
            &tiny,
            &ties,
            &large,
            &zeros,
            &rise_fall,
            &odd,
            &wobble[..1].to_vec(),
            &Vec::new(),
        ] {
            assert_eq!(peak_tilt(xs).to_bits(), naive(xs).to_bits());
        }
    }

    #[test]
    fn tilt_is_the_angle_of_body_z_from_the_vertical() {
        let mut x = StateVec::zeros();
        x[idx::PHI] = 0.3;
        assert!((tilt(&x) - 0.3).abs() < 1e-15);
        x[idx::THETA] = 0.4;
        let expect = (0.3f64.cos() * 0.4f64.cos()).acos();
        assert!((tilt(&x) - expect).abs() < 1e-15);
        // An unwrapped roll of 10 turns plus 0.1 rad is 0.1 rad of tilt.
        x[idx::PHI] = 20.0 * std::f64::consts::PI + 0.1;
        x[idx::THETA] = 0.0;
        assert!((tilt(&x) - 0.1).abs() < 1e-12);
    }
}
