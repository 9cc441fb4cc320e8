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
    ReferenceFit, Role, SETTLING_THRESHOLD, SuccessBands, effort_integrand, longest_settling,
    peak_deviation, peak_tilt, saturated_fraction,
};
use super::integral::{iae, trapz};
use super::peaks::overshoot_peaks;
use super::step::{StepInfoOptions, regulation_info, step_info};
use crate::model::Demand;
use crate::model::StateVec;
use crate::model::state::idx;
use crate::sim::reference::REFERENCE_CHANNELS;
use crate::sim::{Setpoints, SimResult};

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

/// Buffers reused from channel to channel: a state column, its reference
/// column and the error `r − y`.
#[derive(Default)]
struct Columns {
    y: Vec<f64>,
    r: Vec<f64>,
    e: Vec<f64>,
}

impl Columns {
    /// Fills `y` with state `i` of `traj` and `r` with its reference (zeros
    /// for a channel without one, as [`flight_metrics`] takes them).
    fn load(&mut self, traj: &crate::sim::Trajectory, i: usize, reference: bool) {
        self.y.clear();
        self.y.extend(traj.x.iter().map(|x| x[i]));
        self.r.clear();
        if reference {
            self.r.extend(traj.reference.iter().map(|r| r[i]));
        } else {
            self.r.resize(traj.len(), 0.0);
        }
    }

    /// IAE of `r − y` when `wanted`, else only whether it exists (`e`
    /// finite, [`iae`]'s own check on top of the time checks every figure
    /// makes); `Err` when it does not.
    fn iae_of(&mut self, t: &[f64], y: &[f64], wanted: bool) -> Result<Option<f64>, ()> {
        if !wanted {
            let finite = self.r.iter().zip(y).all(|(r, v)| (r - v).is_finite());
            return if finite { Ok(None) } else { Err(()) };
        }
        self.e.clear();
        self.e.extend(self.r.iter().zip(y).map(|(r, v)| r - v));
        iae(t, &self.e).map(Some).map_err(|_| ())
    }
}

/// Channel `i` of a flight from `x0` (`reported`: its figures go into the
/// row, so they are all computed; otherwise only what success and the
/// longest settling time need, and the checks that can make it
/// unavailable).
fn judge(
    cols: &mut Columns,
    result: &SimResult,
    i: usize,
    x0: f64,
    setpoints: &Setpoints,
    bands: &SuccessBands,
    reported: bool,
) -> Judged {
    let traj = &result.trajectory;
    let is_reference = REFERENCE_CHANNELS.iter().any(|(_, j)| *j == i);
    let target = match (is_reference, traj.reference.last()) {
        (_, None) => return Judged::unavailable(),
        (true, Some(r)) => r[i],
        (false, Some(_)) => 0.0,
    };
    let role = Role::of(target, x0, setpoints.profile(i).is_some());
    if role == Role::Quiet && !reported {
        return Judged {
            figures: ChannelHeadline::default(),
            met: true,
            settling: None,
        };
    }
    cols.load(traj, i, is_reference);
    let band = bands.band(i, if role == Role::Step { target - x0 } else { 0.0 });
    let y = std::mem::take(&mut cols.y);
    let judged = figures(cols, &traj.t, &y, role, target, x0, band, reported);
    cols.y = y;
    judged.unwrap_or(Judged::unavailable())
}

/// The figures of the samples `y` of a channel of `role` (its reference
/// column in `cols`; `band`: its reference band), `Err` where
/// [`flight_metrics`] finds it unavailable.
#[allow(clippy::too_many_arguments)]
fn figures(
    cols: &mut Columns,
    t: &[f64],
    y: &[f64],
    role: Role,
    target: f64,
    x0: f64,
    band: f64,
    reported: bool,
) -> Result<Judged, ()> {
    match role {
        Role::Step => {
            let opts = StepInfoOptions {
                y_init: Some(x0),
                reference: Some(target),
                ..StepInfoOptions::default()
            };
            let info = step_info(t, y, &opts).map_err(|_| ())?;
            let own_band = SETTLING_THRESHOLD * (info.steady_state - x0).abs();
            let peaks = overshoot_peaks(t, y, info.steady_state, own_band).map_err(|_| ())?;
            let fit = ReferenceFit::new(t, y, target, band).map_err(|_| ())?;
            let iae = cols.iae_of(t, y, reported)?;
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
            let peak = reported.then(|| peak_deviation(y, target).1);
            let fit = ReferenceFit::new(t, y, target, band).map_err(|_| ())?;
            let iae = cols.iae_of(t, y, reported)?;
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
            let info = regulation_info(t, y, target, SETTLING_THRESHOLD).map_err(|_| ())?;
            let band = SETTLING_THRESHOLD * (x0 - target).abs();
            let peaks = overshoot_peaks(t, y, target, band).map_err(|_| ())?;
            let iae = cols.iae_of(t, y, reported)?;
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
    let traj = &result.trajectory;
    let t = &traj.t;
    let mut cols = Columns::default();
    let mut success = true;
    let mut settlings = Vec::with_capacity(12);
    let (mut z, mut psi) = (ChannelHeadline::default(), ChannelHeadline::default());
    for i in 0..12 {
        let reported = i == idx::Z || i == idx::PSI;
        let j = judge(&mut cols, result, i, x0[i], setpoints, bands, reported);
        success &= j.met;
        settlings.extend(j.settling);
        match i {
            idx::Z => z = j.figures,
            idx::PSI => psi = j.figures,
            _ => {}
        }
    }
    cols.e.clear();
    cols.e
        .extend(traj.u.iter().map(|u| effort_integrand(u, hover_thrust)));
    Headline {
        success,
        z,
        psi,
        settling_time_max: longest_settling(settlings),
        control_effort: trapz(t, &cols.e).unwrap_or(0.0),
        peak_rotor_speed: result.peak_rotor_speed,
        saturated_fraction: saturated_fraction(result),
        peak_tilt_deg: peak_tilt(&traj.x).to_degrees(),
        demand: result.demand,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::flight_metrics;
    use crate::model::Input;
    use crate::sim::reference::RefChannel;
    use crate::sim::{ChannelProfile, RunStatus, Trajectory};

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

    fn check(f: impl Fn(usize, f64) -> f64, sp: &Setpoints, x0: &StateVec, bands: &SuccessBands) {
        let r = flight(f, sp);
        let full = Headline::of(&flight_metrics(&r, x0, sp, bands, 9.81));
        let lean = headline(&r, x0, sp, bands, 9.81);
        assert_eq!(bits(&lean), bits(&full), "{lean:?}\n{full:?}");
    }

    /// Every role: z steps (underdamped: peaks), ψ steps and never settles,
    /// x holds, y holds and drifts out of its band, φ and θ regulate (one
    /// settles, one does not), the rest quiet or wobbling inside their
    /// targets; then ψ held instead, z without a profile, a channel that
    /// is unavailable (its step ends on its start), and a log of one
    /// sample.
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
        let full = Headline::of(&flight_metrics(&one, &x0, &sp, &bands, 9.81));
        assert_eq!(bits(&headline(&one, &x0, &sp, &bands, 9.81)), bits(&full));
    }
}
