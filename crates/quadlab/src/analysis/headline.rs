//! The headline figures of a completed flight: what a sweep's row records
//! of it (`studies::sweep::row`), without the rest of [`flight_metrics`].
//!
//! A sweep keeps, of each flight, the figures of z and ψ, whether the
//! flight succeeded, the longest settling time and the whole-flight
//! figures. [`flight_metrics`] computes far more — ISE and ITAE of every
//! channel, the peak times, the deviations of the quiet channels, copies
//! of every column for every figure — which a sweep of thousands of
//! flights throws away: on a 10 s flight logged at 1 kHz that was about
//! half the time of a whole sweep. [`headline`] takes each channel's column
//! once, computes only what the row and the success verdict read, and
//! calls the same `quadlab-signal` functions with the same arguments as
//! [`flight_metrics`], so every figure has its bits — including which
//! channels are unavailable (a figure that fails makes the whole channel
//! unavailable there, so each check that could fail is made here too; see
//! [`ChannelHeadline`]). The test below holds the two equal to the bit on
//! every kind of channel.

use super::flight::{
    ReferenceFit, Role, SETTLING_THRESHOLD, SuccessBands, longest_settling, peak_deviation,
    peak_tilt, peak_tilt_of, saturated_fraction,
};
use super::integral::{iae_about, iae_of, trapz};
use super::peaks::overshoot_peaks_of;
use super::step::{StepInfoOptions, regulation_info_of, step_info_of};
use super::{Record, TimeAxis};
use crate::model::state::idx;
use crate::model::{Demand, StateVec};
use crate::sim::columns::{ReferenceColumn, effort_integrand};
use crate::sim::reference::REFERENCE_CHANNELS;
use crate::sim::{ColumnLog, Setpoints, SimResult, Trajectory};

#[cfg(test)]
use super::flight::{ChannelMetrics, FlightMetrics};

/// The figures of one channel a row records; `None` where the figure does
/// not apply to the channel's role (or the channel is unavailable). Each
/// is the [`super::ChannelMetrics`] field named in its line.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChannelHeadline {
    /// `stepinfo` settling time (step), regulation settling time.
    pub settling: Option<f64>,
    /// Settling time into the band around the reference (step, hold);
    /// the regulation settling time (regulation).
    pub settling_to_ref: Option<f64>,
    /// 1 if it reached its reference band, else 0 (step, hold).
    pub reached: Option<f64>,
    /// `stepinfo` overshoot (step), regulation overshoot (%).
    pub overshoot: Option<f64>,
    /// Overshoot-peak count (step, regulation).
    pub peaks: Option<f64>,
    /// `stepinfo` peak (step), peak |deviation| (hold, quiet, regulation).
    pub peak: Option<f64>,
    /// Reference minus last sample (step, hold).
    pub sse: Option<f64>,
    /// IAE of `r − y` (step, hold, regulation).
    pub iae: Option<f64>,
}

#[cfg(test)]
impl ChannelHeadline {
    /// The headline of full channel metrics (the reference the lean path
    /// is tested against; a row used to be read this way).
    pub(crate) fn of(m: Option<&ChannelMetrics>) -> Self {
        let none = Self::default();
        let fit = m.and_then(ChannelMetrics::to_reference);
        let with_fit = Self {
            settling_to_ref: fit.and_then(|f| f.settling_time),
            reached: fit.map(|f| f64::from(u8::from(f.reached))),
            sse: fit.map(|f| f.steady_state_error),
            ..none
        };
        match m {
            Some(ChannelMetrics::Step {
                info,
                overshoot_peaks,
                integrals,
                ..
            }) => Self {
                settling: info.settling_time,
                overshoot: Some(info.overshoot),
                peaks: Some(*overshoot_peaks as f64),
                peak: Some(info.peak),
                iae: Some(integrals.iae),
                ..with_fit
            },
            Some(ChannelMetrics::Hold {
                peak_deviation,
                integrals,
                ..
            }) => Self {
                peak: Some(*peak_deviation),
                iae: Some(integrals.iae),
                ..with_fit
            },
            Some(ChannelMetrics::Regulation {
                info,
                overshoot_peaks,
                integrals,
                ..
            }) => Self {
                settling: info.settling_time,
                settling_to_ref: info.settling_time,
                overshoot: Some(info.overshoot),
                peaks: Some(*overshoot_peaks as f64),
                peak: Some(info.peak_deviation.abs()),
                iae: Some(integrals.iae),
                ..none
            },
            Some(ChannelMetrics::Quiet { peak_deviation, .. }) => Self {
                peak: Some(*peak_deviation),
                ..none
            },
            _ => none,
        }
    }
}

/// The headline figures of a completed flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Headline {
    /// [`super::FlightMetrics::success`].
    pub success: bool,
    /// The figures of z.
    pub z: ChannelHeadline,
    /// The figures of ψ.
    pub psi: ChannelHeadline,
    /// [`super::FlightMetrics::settling_time_max`].
    pub settling_time_max: Option<f64>,
    /// `∫‖U − U_hover‖² dt`.
    pub control_effort: f64,
    /// Largest commanded rotor speed (rad/s).
    pub peak_rotor_speed: f64,
    /// Fraction of control updates clamped by the actuator.
    pub saturated_fraction: f64,
    /// Largest tilt (degrees).
    pub peak_tilt_deg: f64,
    /// What the controller asked of the rotors.
    pub demand: Demand,
}

#[cfg(test)]
impl Headline {
    /// The headline of full flight metrics (of a completed flight).
    pub(crate) fn of(m: &FlightMetrics) -> Self {
        let ch = |i: usize| ChannelHeadline::of(m.channels.get(i).map(|c| &c.metrics));
        Self {
            success: m.success,
            z: ch(idx::Z),
            psi: ch(idx::PSI),
            settling_time_max: m.settling_time_max(),
            control_effort: m.control_effort,
            peak_rotor_speed: m.peak_rotor_speed,
            saturated_fraction: m.saturated_fraction,
            peak_tilt_deg: m.peak_tilt_deg,
            demand: m.demand,
        }
    }
}

/// One channel's headline, whether it met what it was asked
/// ([`super::ChannelMetrics::met`]) and its settling time if it counts for
/// the longest one (step and regulation channels).
struct Judged {
    figures: ChannelHeadline,
    met: bool,
    settling: Option<Option<f64>>,
}

impl Judged {
    /// An unavailable channel.
    fn unavailable() -> Self {
        Self {
            figures: ChannelHeadline::default(),
            met: false,
            settling: None,
        }
    }
}

/// What the headline figures read of a flight's log: the time, a state's
/// column, a reference channel's reference column, the control effort and
/// the tilt angles. A [`Trajectory`] gathers its columns out of its rows
/// and integrates the effort from its wrench column; a [`ColumnLog`] lends
/// its columns as they are (a constant reference as its value) and its
/// effort as summed while it logged. Both hold the same values of a
/// flight, so the figures have the same bits from either.
pub trait HeadlineLog {
    /// Time of each sample.
    fn time(&self) -> &[f64];
    /// State `i` of each sample (gathered into `buf` if need be).
    fn state<'a>(&'a self, i: usize, buf: &'a mut Vec<f64>) -> &'a [f64];
    /// The reference of state `i`, one of
    /// [`REFERENCE_CHANNELS`] (gathered into `buf` if need be).
    fn reference<'a>(&'a self, i: usize, buf: &'a mut Vec<f64>) -> ReferenceColumn<'a>;
    /// `∫‖U − U_hover‖² dt` over the samples by `quadlab_signal::trapz`,
    /// 0 where `trapz` fails (`buf`: room for the integrand if need be).
    fn control_effort(&self, hover_thrust: f64, buf: &mut Vec<f64>) -> f64;
    /// [`peak_tilt`] of the logged states.
    fn peak_tilt(&self) -> f64;
}

impl HeadlineLog for Trajectory {
    fn time(&self) -> &[f64] {
        &self.t
    }

    fn state<'a>(&'a self, i: usize, buf: &'a mut Vec<f64>) -> &'a [f64] {
        buf.clear();
        buf.extend(self.x.iter().map(|x| x[i]));
        buf
    }

    fn reference<'a>(&'a self, i: usize, buf: &'a mut Vec<f64>) -> ReferenceColumn<'a> {
        buf.clear();
        buf.extend(self.reference.iter().map(|r| r[i]));
        ReferenceColumn::Samples(buf)
    }

    fn control_effort(&self, hover_thrust: f64, buf: &mut Vec<f64>) -> f64 {
        buf.clear();
        buf.extend(self.u.iter().map(|u| effort_integrand(u, hover_thrust)));
        trapz(&self.t, buf).unwrap_or(0.0)
    }

    fn peak_tilt(&self) -> f64 {
        peak_tilt(&self.x)
    }
}

impl HeadlineLog for ColumnLog {
    fn time(&self) -> &[f64] {
        ColumnLog::time(self)
    }

    /// A state [`headline_states`] did not keep has no samples (and so
    /// makes its figures unavailable): keep what it asks.
    fn state<'a>(&'a self, i: usize, _buf: &'a mut Vec<f64>) -> &'a [f64] {
        ColumnLog::state(self, i).unwrap_or_default()
    }

    fn reference<'a>(&'a self, i: usize, _buf: &'a mut Vec<f64>) -> ReferenceColumn<'a> {
        self.reference_of(i)
            .unwrap_or(ReferenceColumn::Samples(&[]))
    }

    /// The effort the log summed as it went, about the hover thrust it was
    /// given ([`ColumnLog::keep_states`]), which must be `hover_thrust`: a
    /// caller that gave it another one has a bug no later step could
    /// repair, so it stops here rather than report a wrong effort.
    fn control_effort(&self, hover_thrust: f64, _buf: &mut Vec<f64>) -> f64 {
        assert_eq!(
            hover_thrust.to_bits(),
            self.hover_thrust().to_bits(),
            "the column log summed the effort about another hover thrust"
        );
        ColumnLog::control_effort(self)
    }

    fn peak_tilt(&self) -> f64 {
        let phi = ColumnLog::state(self, idx::PHI).unwrap_or_default();
        let theta = ColumnLog::state(self, idx::THETA).unwrap_or_default();
        peak_tilt_of(phi.iter().zip(theta).map(|(a, b)| (*a, *b)))
    }
}

/// The states whose samples [`headline_from`] reads of a flight from `x0`
/// tracking `setpoints`, what a [`ColumnLog`] for it must keep
/// ([`ColumnLog::keep_states`]): the reference channels (whose role
/// depends on the logged reference), z and ψ (reported), φ and θ (the
/// tilt), and every other channel that is not quiet (it starts off its
/// target of zero, or has a profile), as [`judge`] decides.
pub fn headline_states(x0: &StateVec, setpoints: &Setpoints) -> [bool; 12] {
    std::array::from_fn(|i| {
        let is_reference = REFERENCE_CHANNELS.iter().any(|(_, j)| *j == i);
        let role = Role::of(0.0, x0[i], setpoints.profile(i).is_some());
        is_reference || [idx::Z, idx::PSI, idx::PHI, idx::THETA].contains(&i) || role != Role::Quiet
    })
}

/// Buffers reused from channel to channel: a state column and its
/// reference column when the log gathers them, and the error `r − y`.
#[derive(Default)]
struct Columns {
    y: Vec<f64>,
    r: Vec<f64>,
    e: Vec<f64>,
}

/// IAE of `r − y` (`r` a constant zero for a channel without a reference,
/// as [`flight_metrics`] takes it) of the channel's checked record `rec`
/// when `wanted`, else only whether it exists (`e` finite, [`super::iae`]'s
/// own check on top of the time checks every figure makes); `Err` when it
/// does not. A constant reference's error is not formed ([`iae_about`]).
fn channel_iae(
    e: &mut Vec<f64>,
    rec: Record<'_>,
    r: ReferenceColumn<'_>,
    wanted: bool,
) -> Result<Option<f64>, ()> {
    let y = rec.y();
    // The cases written out, so each is one plain loop over slices.
    if !wanted {
        let finite = match r {
            ReferenceColumn::Samples(r) => r.iter().zip(y).all(|(r, v)| (r - v).is_finite()),
            ReferenceColumn::Constant(r) => rec.error_finite(r),
        };
        return if finite { Ok(None) } else { Err(()) };
    }
    match r {
        ReferenceColumn::Samples(r) => {
            e.clear();
            e.extend(r.iter().zip(y).map(|(r, v)| r - v));
            let err = rec.axis().record(e).map_err(|_| ())?;
            Ok(Some(iae_of(err)))
        }
        ReferenceColumn::Constant(r) => iae_about(rec, r).map(Some).map_err(|_| ()),
    }
}

/// Channel `i` of a flight from `x0` logged in `log` (`reported`: its
/// figures go into the row, so they are all computed; otherwise only what
/// success and the longest settling time need, and the checks that can
/// make it unavailable).
fn judge<G: HeadlineLog + ?Sized>(
    cols: &mut Columns,
    Checked { log, axis }: Checked<'_, G>,
    i: usize,
    x0: f64,
    setpoints: &Setpoints,
    bands: &SuccessBands,
    reported: bool,
) -> Judged {
    let t = log.time();
    let is_reference = REFERENCE_CHANNELS.iter().any(|(_, j)| *j == i);
    if t.is_empty() {
        return Judged::unavailable();
    }
    let r = if is_reference {
        log.reference(i, &mut cols.r)
    } else {
        ReferenceColumn::Constant(0.0)
    };
    let target = match r {
        ReferenceColumn::Samples(r) => match r.last() {
            Some(v) => *v,
            None => return Judged::unavailable(),
        },
        ReferenceColumn::Constant(v) => v,
    };
    let role = Role::of(target, x0, setpoints.profile(i).is_some());
    if role == Role::Quiet && !reported {
        return Judged {
            figures: ChannelHeadline::default(),
            met: true,
            settling: None,
        };
    }
    let y = log.state(i, &mut cols.y);
    let band = bands.band(i, if role == Role::Step { target - x0 } else { 0.0 });
    let series = Series { axis, y, r };
    let judged = figures(&mut cols.e, series, role, target, x0, band, reported);
    judged.unwrap_or(Judged::unavailable())
}

/// A flight's log and its time axis, checked once for every channel
/// (`None` when it fails the checks every figure makes).
struct Checked<'a, G: ?Sized> {
    log: &'a G,
    axis: Option<TimeAxis<'a>>,
}

/// One channel's samples: the flight's time axis (`None` when it fails
/// the checks every figure makes), state and reference.
#[derive(Clone, Copy)]
struct Series<'a> {
    axis: Option<TimeAxis<'a>>,
    y: &'a [f64],
    r: ReferenceColumn<'a>,
}

/// The figures of the samples of a channel of `role` (`band`: its
/// reference band; `e`: a buffer), `Err` where [`flight_metrics`] finds it
/// unavailable.
fn figures(
    e: &mut Vec<f64>,
    Series { axis, y, r }: Series<'_>,
    role: Role,
    target: f64,
    x0: f64,
    band: f64,
    reported: bool,
) -> Result<Judged, ()> {
    // The channel's record, checked once for all of its figures.
    let record = || axis.ok_or(())?.record(y).map_err(|_| ());
    match role {
        Role::Step => {
            let opts = StepInfoOptions {
                y_init: Some(x0),
                reference: Some(target),
                ..StepInfoOptions::default()
            };
            let rec = record()?;
            let info = step_info_of(rec, &opts).map_err(|_| ())?;
            let own_band = SETTLING_THRESHOLD * (info.steady_state - x0).abs();
            let peaks =
                overshoot_peaks_of(rec, info.steady_state, own_band, 0.0).map_err(|_| ())?;
            let fit = ReferenceFit::of(rec, target, band).map_err(|_| ())?;
            let iae = channel_iae(e, rec, r, reported)?;
            Ok(Judged {
                figures: ChannelHeadline {
                    settling: info.settling_time,
                    settling_to_ref: fit.settling_time,
                    reached: Some(f64::from(u8::from(fit.reached))),
                    overshoot: Some(info.overshoot),
                    peaks: Some(peaks.count as f64),
                    peak: Some(info.peak),
                    sse: Some(fit.steady_state_error),
                    iae,
                },
                met: fit.reached,
                settling: Some(info.settling_time),
            })
        }
        Role::Hold => {
            let rec = record()?;
            let peak = reported.then(|| peak_deviation(y, target).1);
            let fit = ReferenceFit::of(rec, target, band).map_err(|_| ())?;
            let iae = channel_iae(e, rec, r, reported)?;
            Ok(Judged {
                figures: ChannelHeadline {
                    settling_to_ref: fit.settling_time,
                    reached: Some(f64::from(u8::from(fit.reached))),
                    peak,
                    sse: Some(fit.steady_state_error),
                    iae,
                    ..ChannelHeadline::default()
                },
                met: fit.reached,
                settling: None,
            })
        }
        Role::Regulation => {
            let rec = record()?;
            let info = regulation_info_of(rec, target, SETTLING_THRESHOLD).map_err(|_| ())?;
            let band = SETTLING_THRESHOLD * (x0 - target).abs();
            let peaks = overshoot_peaks_of(rec, target, band, 0.0).map_err(|_| ())?;
            let iae = channel_iae(e, rec, r, reported)?;
            Ok(Judged {
                figures: ChannelHeadline {
                    settling: info.settling_time,
                    settling_to_ref: info.settling_time,
                    overshoot: Some(info.overshoot),
                    peaks: Some(peaks.count as f64),
                    peak: Some(info.peak_deviation.abs()),
                    iae,
                    ..ChannelHeadline::default()
                },
                met: info.settling_time.is_some(),
                settling: Some(info.settling_time),
            })
        }
        Role::Quiet => Ok(Judged {
            figures: ChannelHeadline {
                peak: Some(peak_deviation(y, target).1),
                ..ChannelHeadline::default()
            },
            met: true,
            settling: None,
        }),
    }
}

/// The headline figures of `result`, a **completed** flight from `x0`
/// tracking `setpoints`, judged by `bands`, with hover thrust
/// `hover_thrust`: the same bits as the corresponding figures of
/// [`flight_metrics`] with the same arguments.
pub fn headline(
    result: &SimResult,
    x0: &StateVec,
    setpoints: &Setpoints,
    bands: &SuccessBands,
    hover_thrust: f64,
) -> Headline {
    headline_from(
        &result.trajectory,
        result,
        x0,
        setpoints,
        bands,
        hover_thrust,
    )
}

/// [`headline`] of `result` with its samples read from `log` (its
/// trajectory, or the [`ColumnLog`] it was logged into instead).
pub fn headline_from<G: HeadlineLog + ?Sized>(
    log: &G,
    result: &SimResult,
    x0: &StateVec,
    setpoints: &Setpoints,
    bands: &SuccessBands,
    hover_thrust: f64,
) -> Headline {
    let mut cols = Columns::default();
    // The time axis is the same for every channel: checked once.
    let axis = TimeAxis::new(log.time()).ok();
    let mut success = true;
    let mut settlings = Vec::with_capacity(12);
    let (mut z, mut psi) = (ChannelHeadline::default(), ChannelHeadline::default());
    for i in 0..12 {
        let reported = i == idx::Z || i == idx::PSI;
        let flight = Checked { log, axis };
        let j = judge(&mut cols, flight, i, x0[i], setpoints, bands, reported);
        success &= j.met;
        settlings.extend(j.settling);
        match i {
            idx::Z => z = j.figures,
            idx::PSI => psi = j.figures,
            _ => {}
        }
    }
    Headline {
        success,
        z,
        psi,
        settling_time_max: longest_settling(settlings),
        control_effort: log.control_effort(hover_thrust, &mut cols.e),
        peak_rotor_speed: result.peak_rotor_speed,
        saturated_fraction: saturated_fraction(result),
        peak_tilt_deg: log.peak_tilt().to_degrees(),
        demand: result.demand,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::flight_metrics;
    use crate::model::Input;
    use crate::sim::reference::RefChannel;
    use crate::sim::{ChannelProfile, RunStatus};

    /// Bits of every figure, so that `-0.0` against `0.0` and NaN count.
    fn bits(h: &Headline) -> Vec<Option<u64>> {
        let ch = |c: &ChannelHeadline| {
            [
                c.settling,
                c.settling_to_ref,
                c.reached,
                c.overshoot,
                c.peaks,
                c.peak,
                c.sse,
                c.iae,
            ]
        };
        let mut v: Vec<Option<f64>> = ch(&h.z).into_iter().chain(ch(&h.psi)).collect();
        v.extend([
            h.settling_time_max,
            Some(h.control_effort),
            Some(h.peak_rotor_speed),
            Some(h.saturated_fraction),
            Some(h.peak_tilt_deg),
            Some(f64::from(u8::from(h.success))),
        ]);
        v.into_iter().map(|x| x.map(f64::to_bits)).collect()
    }

    /// A 4 s flight at 1 kHz whose channel `i` follows `f(i, t)`, tracking
    /// `sp` (its reference logged as the engine logs it).
    fn flight(f: impl Fn(usize, f64) -> f64, sp: &Setpoints) -> SimResult {
        let mut traj = Trajectory::default();
        let mut x = StateVec::zeros();
        for k in 0..=4000 {
            let t = k as f64 * 1e-3;
            for i in 0..12 {
                x[i] = f(i, t);
            }
            let r = crate::sim::ReferenceSignal::at(sp, t);
            let u = Input::new(9.81 + (3.0 * t).sin(), 0.01 * t, -0.02, 0.0);
            traj.push(t, &x, &r, &u, [400.0; 4]);
        }
        SimResult {
            status: RunStatus::Completed,
            trajectory: traj,
            final_state: x,
            final_time: 4.0,
            control_updates: 4000,
            saturated_updates: 17,
            peak_rotor_speed: 412.5,
            demand: Demand::default(),
        }
    }

    /// The columns a batched lane logs of `traj`'s samples, for a flight
    /// from `x0` tracking `sp`.
    fn columns(traj: &Trajectory, x0: &StateVec, sp: &Setpoints) -> ColumnLog {
        let mut log = ColumnLog::default();
        log.keep_states(headline_states(x0, sp), 9.81);
        log.clear_for(traj.len());
        for k in 0..traj.len() {
            log.push(traj.t[k], &traj.x[k], &traj.reference[k], &traj.u[k]);
        }
        log
    }

    /// The headline of `r`'s trajectory and of its columns have the bits
    /// of the full metrics.
    fn same_bits(r: &SimResult, x0: &StateVec, sp: &Setpoints, bands: &SuccessBands) {
        let full = Headline::of(&flight_metrics(r, x0, sp, bands, 9.81));
        let lean = headline(r, x0, sp, bands, 9.81);
        assert_eq!(bits(&lean), bits(&full), "{lean:?}\n{full:?}");
        let cols = headline_from(&columns(&r.trajectory, x0, sp), r, x0, sp, bands, 9.81);
        assert_eq!(bits(&cols), bits(&full), "{cols:?}\n{full:?}");
    }

    fn check(f: impl Fn(usize, f64) -> f64, sp: &Setpoints, x0: &StateVec, bands: &SuccessBands) {
        same_bits(&flight(f, sp), x0, sp, bands);
    }

    /// Every role: z steps (underdamped: peaks), ψ steps and never settles,
    /// x holds, y holds and drifts out of its band, φ and θ regulate (one
    /// settles, one does not), the rest quiet or wobbling inside their
    /// targets; then ψ held instead, z without a profile, z's reference
    /// stepping during the flight, a channel that
    /// is unavailable (its step ends on its start), time standing still,
    /// an infinite sample, and logs of one sample and of none.
    #[test]
    fn the_headline_has_the_bits_of_the_full_metrics() {
        let step = |v: f64| ChannelProfile::Step {
            value: v,
            time: 0.0,
            initial: 0.0,
        };
        let mut x0 = StateVec::zeros();
        x0[idx::PHI] = 0.2;
        x0[idx::THETA] = -0.1;
        x0[idx::P] = 1e-10;
        let sp = Setpoints::new()
            .with(RefChannel::Z, step(0.45))
            .with(RefChannel::Psi, step(0.3))
            .holding(&x0);
        let shape = |i: usize, t: f64| match i {
            idx::Z => 0.45 * (1.0 - (-2.0 * t).exp() * (6.0 * t).cos()),
            idx::PSI => 0.3 * t / 4.0,
            idx::Y => 0.02 * t,
            idx::PHI => 0.2 * (-3.0 * t).exp() * (5.0 * t).cos(),
            idx::THETA => -0.1 + 0.02 * t,
            idx::P => 1e-10 * (9.0 * t).sin(),
            _ => 0.0,
        };
        let bands = SuccessBands::default();
        check(shape, &sp, &x0, &bands);
        let held = Setpoints::new()
            .with(RefChannel::Z, step(0.45))
            .holding(&x0);
        check(shape, &held, &x0, &bands);
        let tight = SuccessBands {
            x: 1e-6,
            y: 1.0,
            ..bands
        };
        check(shape, &held, &x0, &tight);
        let no_z = Setpoints::new().with(RefChannel::Psi, step(0.3));
        check(shape, &no_z, &x0, &bands);
        // A reference that changes during the flight (z's step at 1 s) is
        // logged as a column, not as one value.
        let late = ChannelProfile::Step {
            value: 0.45,
            time: 1.0,
            initial: 0.1,
        };
        let late = Setpoints::new().with(RefChannel::Z, late).holding(&x0);
        check(shape, &late, &x0, &bands);
        let log = columns(&flight(shape, &late).trajectory, &x0, &late);
        assert!(matches!(
            log.reference_of(idx::Z),
            Some(ReferenceColumn::Samples(_))
        ));
        // z returns exactly to its start: its step info is unavailable.
        let back = |i: usize, t: f64| {
            if i == idx::Z {
                0.1 * (t * 7.0).sin() * t * (4.0 - t)
            } else {
                shape(i, t)
            }
        };
        check(back, &sp, &x0, &bands);
        let mut one = flight(shape, &sp);
        let log = &mut one.trajectory;
        log.t.truncate(1);
        log.x.truncate(1);
        log.reference.truncate(1);
        log.u.truncate(1);
        log.omega.truncate(1);
        same_bits(&one, &x0, &sp, &bands);
        // Time standing still at one sample: every checked figure fails,
        // the quiet channels' peaks stay.
        let mut still = flight(shape, &sp);
        still.trajectory.t[5] = still.trajectory.t[4];
        same_bits(&still, &x0, &sp, &bands);
        // An infinite sample in one channel (x, then z): that channel only.
        for i in [idx::X, idx::Z] {
            let mut inf = flight(shape, &sp);
            inf.trajectory.x[7][i] = f64::INFINITY;
            same_bits(&inf, &x0, &sp, &bands);
        }
        // No sample at all: every channel unavailable, from either log.
        let mut none = flight(shape, &sp);
        none.trajectory = Trajectory::default();
        same_bits(&none, &x0, &sp, &bands);
    }
}
