//! The rotors of every lane of a batch that has no motor lag — ideal
//! rotors, or rotors with speed limits — commanded lane-wise: what
//! [`Actuator`] does at a control update (the mixer inverse, the finite
//! check, the demand record and the peak rotor speed) as vector operations
//! on all lanes at once instead of one call per lane.
//!
//! - Ideal rotors: the unlimited mixer inverse (`s_i` from [`squares`],
//!   `ω_i = sign(s_i)·√|s_i|`); the command is the applied wrench.
//! - Rotors with limits `[ω_min, ω_max]`: when every `s_i` lies within
//!   `[ω_min², ω_max²]` (up to [`FIT_TOLERANCE`]), the usual case, the
//!   speeds are `√clamp(s_i)` and the applied wrench is theirs
//!   ([`Mixer::wrench`]), lane-wise; a command that does not fit is
//!   desaturated by its lane's scalar mixer ([`Mixer::allocate`], the
//!   documented priority order), the one call per lane, and counts as
//!   clamped.
//!
//! Each lane has the bits of its scalar [`Actuator`]: the same operations
//! in the same order ([`crate::model::lanes`]), with each lane's own mixer
//! coefficients, rotor range and limits. Without motor lag the command is
//! applied at once, so neither the applied wrench nor the rotor speeds
//! change until the next update (the engine holds them through the RK4
//! stages). A batch with motor lag on some lane keeps the scalar actuators
//! (`sim::batch`).

use super::actuator::{Actuator, Demand};
use super::lanes::{Lanes, array_of, lane_of, set_lane};
use super::mixer::{FIT_TOLERANCE, Mixer, squares, wrench_of};
use super::state::Input;

/// The rotors of `L` lanes without motor lag: their current command and
/// what their controllers asked of them so far.
#[derive(Debug, Clone)]
pub struct RotorsLanes<const L: usize> {
    /// Each lane's `1/Kf, 1/(l Kf), 1/(l Kf), 1/Km`.
    inv: [Lanes<L>; 4],
    /// Each lane's `Kf, l Kf, Km` (the wrench of limited speeds).
    fwd: [Lanes<L>; 3],
    /// Each lane's `[ω_min, ω_max]`.
    range: (Lanes<L>, Lanes<L>),
    /// Each lane's `[ω_min², ω_max²]` of its limits (of its range on a
    /// lane without limits, where they are not used).
    bounds: (Lanes<L>, Lanes<L>),
    /// The lanes with limits.
    limited: [bool; L],
    /// Each limited lane's mixer and limits, which desaturate a command
    /// that does not fit.
    desaturate: [Option<(Mixer, (f64, f64))>; L],
    /// Rotor speeds of the current command (rad/s).
    omega: [Lanes<L>; 4],
    /// The wrench applied (the command, on ideal rotors).
    applied: [Lanes<L>; 4],
    /// [`Demand`] fields, lane-wise.
    peak_thrust: Lanes<L>,
    min_thrust: Lanes<L>,
    peak_torque: [Lanes<L>; 3],
    demand_peak_rotor: Lanes<L>,
    beyond: [usize; L],
    updates: [usize; L],
    /// Largest rotor speed commanded (the engine's peak rotor speed).
    peak: Lanes<L>,
}

/// What a lane-wise command did on each lane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Commanded<const L: usize> {
    /// The lanes that took the command (live, and its allocation finite);
    /// a lane that did not keeps its previous command, and its scalar
    /// actuator names the culprit.
    pub took: [bool; L],
    /// The lanes whose command had to be desaturated to respect the limits
    /// ([`Actuator::try_command`]'s `Ok(true)`).
    pub clamped: [bool; L],
}

impl<const L: usize> RotorsLanes<L> {
    /// The rotors of `actuators` in their current state (at rest at hover
    /// speed for new ones), `None` if one of them has motor lag.
    pub fn new(actuators: [&Actuator; L]) -> Option<Self> {
        let mut setup = [None; L];
        for (m, a) in setup.iter_mut().zip(actuators) {
            *m = Some(a.lag_free()?);
        }
        let setup = setup.map(|m| m.unwrap_or_else(|| unreachable!("checked above")));
        let held = actuators.map(|a| a.held_output().map_or([0.0; 4], |(u, _)| u.into()));
        let speeds = actuators.map(|a| a.speeds_at(0.0));
        let demand = actuators.map(Actuator::demand_record);
        let limits = setup.map(|r| r.limits.unwrap_or(r.range));
        let lanes = |f: &dyn Fn(usize) -> f64| Lanes::from_fn(f);
        Some(Self {
            inv: std::array::from_fn(|i| lanes(&|l| setup[l].mixer.inverse_coefficients()[i])),
            fwd: std::array::from_fn(|i| lanes(&|l| setup[l].mixer.forward_coefficients()[i])),
            range: (lanes(&|l| setup[l].range.0), lanes(&|l| setup[l].range.1)),
            bounds: (
                lanes(&|l| limits[l].0 * limits[l].0),
                lanes(&|l| limits[l].1 * limits[l].1),
            ),
            limited: setup.map(|r| r.limits.is_some()),
            desaturate: setup.map(|r| r.limits.map(|lim| (*r.mixer, lim))),
            omega: std::array::from_fn(|i| lanes(&|l| speeds[l][i])),
            applied: std::array::from_fn(|i| lanes(&|l| held[l][i])),
            peak_thrust: lanes(&|l| demand[l].peak_thrust),
            min_thrust: lanes(&|l| demand[l].min_thrust),
            peak_torque: std::array::from_fn(|i| lanes(&|l| demand[l].peak_torque[i])),
            demand_peak_rotor: lanes(&|l| demand[l].peak_rotor_speed),
            beyond: demand.map(|d| d.beyond_updates),
            updates: demand.map(|d| d.updates),
            peak: Lanes::splat(0.0),
        })
    }

    /// Commands `u` on the lanes `live` (whose `u` is finite), as
    /// [`Actuator::try_command`] does. Lanes that took the command record
    /// it as [`Actuator::record_demand`] does and update their peak rotor
    /// speed.
    #[inline(always)]
    pub fn command(&mut self, u: &[Lanes<L>; 4], live: [bool; L]) -> Commanded<L> {
        let k = &self.inv;
        let s = squares(u[0] * k[0], u[1] * k[1], u[2] * k[2], u[3] * k[3]);
        // The unlimited speeds: the command of ideal rotors, and what the
        // demand record reads on every lane.
        let free: [Lanes<L>; 4] = array_of(|i| s[i].zip(s[i].abs().sqrt(), |v, r| r.copysign(v)));
        let (mut omega, mut applied) = (free, *u);
        let mut clamped = [false; L];
        if self.limited.iter().any(|l| *l) {
            self.limit(u, &s, live, &mut omega, &mut applied, &mut clamped);
        }
        let mut ok = live;
        for (l, o) in ok.iter_mut().enumerate() {
            let finite = applied
                .iter()
                .chain(&omega)
                .fold(true, |f, x| f & x.0[l].is_finite());
            *o &= finite;
        }
        for (c, n) in self.omega.iter_mut().zip(omega) {
            *c = Lanes::select(ok, n, *c);
        }
        for (c, n) in self.applied.iter_mut().zip(applied) {
            *c = Lanes::select(ok, n, *c);
        }
        self.record(u, &free, ok);
        Commanded { took: ok, clamped }
    }

    /// The speeds and applied wrench of the limited lanes for `u`, whose
    /// unlimited `s_i` are `s`: `√clamp(s_i)` and their wrench where every
    /// `s_i` fits the limits, else (on the `live` lanes) the scalar
    /// mixer's desaturation, flagged in `clamped`.
    #[inline(always)]
    fn limit(
        &self,
        u: &[Lanes<L>; 4],
        s: &[Lanes<L>; 4],
        live: [bool; L],
        omega: &mut [Lanes<L>; 4],
        applied: &mut [Lanes<L>; 4],
        clamped: &mut [bool; L],
    ) {
        let (lo, hi) = self.bounds;
        let (lo_fit, hi_fit) = (lo - FIT_TOLERANCE, hi + FIT_TOLERANCE);
        let mut fits = [true; L];
        for si in s {
            for (l, f) in fits.iter_mut().enumerate() {
                *f &= si.0[l] >= lo_fit.0[l] && si.0[l] <= hi_fit.0[l];
            }
        }
        let w: [Lanes<L>; 4] = array_of(|i| s[i].clamp_each(lo, hi).sqrt());
        let [kf, arm_kf, km] = self.fwd;
        let wrench = wrench_of(kf, arm_kf, km, array_of(|i| w[i] * w[i].abs()));
        for i in 0..4 {
            omega[i] = Lanes::select(self.limited, w[i], omega[i]);
            applied[i] = Lanes::select(self.limited, wrench[i], applied[i]);
        }
        for l in (0..L).filter(|&l| live[l] && !fits[l]) {
            if let Some((mixer, limits)) = &self.desaturate[l] {
                let a = mixer.allocate(&Input::from(lane_of(u, l)), Some(*limits));
                set_lane(omega, l, &a.omega);
                set_lane(applied, l, a.applied.as_slice());
                clamped[l] = a.clamped;
            }
        }
    }

    /// [`Actuator::record_demand`] of `u`, whose unlimited speeds are
    /// `free`, and the engine's peak rotor speed (of the command now
    /// held), on the lanes `took`.
    #[inline(always)]
    fn record(&mut self, u: &[Lanes<L>; 4], free: &[Lanes<L>; 4], took: [bool; L]) {
        let max = |a: Lanes<L>, b: Lanes<L>| a.zip(b, f64::max);
        let keep = |new: Lanes<L>, old: Lanes<L>| Lanes::select(took, new, old);
        self.peak_thrust = keep(max(self.peak_thrust, u[0]), self.peak_thrust);
        self.min_thrust = keep(self.min_thrust.zip(u[0], f64::min), self.min_thrust);
        for (p, ui) in self.peak_torque.iter_mut().zip(&u[1..]) {
            *p = keep(max(*p, ui.abs()), *p);
        }
        let (lo, hi) = self.range;
        let (mut peak, mut step_peak) = (self.demand_peak_rotor, Lanes::splat(0.0));
        let mut beyond = [false; L];
        for (w, held) in free.iter().zip(&self.omega) {
            peak = max(peak, w.abs());
            step_peak = max(step_peak, held.abs());
            for (l, b) in beyond.iter_mut().enumerate() {
                *b |= !(lo.0[l]..=hi.0[l]).contains(&w.0[l]);
            }
        }
        self.demand_peak_rotor = keep(peak, self.demand_peak_rotor);
        self.peak = keep(max(self.peak, step_peak), self.peak);
        for l in (0..L).filter(|&l| took[l]) {
            self.updates[l] += 1;
            self.beyond[l] += usize::from(beyond[l]);
        }
    }

    /// The applied wrench and gyroscopic speed sum `ω1 − ω2 + ω3 − ω4` of
    /// every lane (those of [`Actuator::held_output`]).
    #[inline(always)]
    pub fn held(&self) -> ([Lanes<L>; 4], Lanes<L>) {
        let w = &self.omega;
        (self.applied, w[0] - w[1] + w[2] - w[3])
    }

    /// Lane `l`'s applied wrench and rotor speeds (those of
    /// [`Actuator::output_at`] and [`Actuator::speeds_at`]).
    #[inline(always)]
    pub fn output(&self, l: usize) -> ([f64; 4], [f64; 4]) {
        (lane_of(&self.applied, l), lane_of(&self.omega, l))
    }

    /// Lane `l`'s demand record.
    pub fn demand(&self, l: usize) -> Demand {
        let d = |v: Lanes<L>| v.0[l];
        Demand {
            peak_thrust: d(self.peak_thrust),
            min_thrust: d(self.min_thrust),
            peak_torque: self.peak_torque.map(d),
            peak_rotor_speed: d(self.demand_peak_rotor),
            omega_min: d(self.range.0),
            omega_max: d(self.range.1),
            beyond_updates: self.beyond[l],
            updates: self.updates[l],
        }
    }

    /// Lane `l`'s largest commanded rotor speed.
    pub fn peak_rotor_speed(&self, l: usize) -> f64 {
        self.peak.0[l]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ActuatorConfig, Input, QuadParams};

    /// Four lanes of different vehicles, with rotor limits on the lanes
    /// `limited`, commanded through hover, small and large wrenches, a
    /// reversed-thrust command, commands beyond ω_max in thrust and in yaw
    /// and a non-finite one, against their scalar actuators to the bit
    /// (speeds, applied wrench, clamping, demand record, peak speed).
    /// Returns how many of the limited lanes' commands were clamped and
    /// how many were not.
    fn lanes_match_scalar(limited: [bool; 4]) -> (usize, usize) {
        let p = QuadParams::default();
        let params: [QuadParams; 4] = std::array::from_fn(|l| QuadParams {
            mass: p.mass * (0.9 + 0.07 * l as f64),
            kf: p.kf * (1.0 + 0.013 * l as f64),
            km: p.km * (1.0 - 0.011 * l as f64),
            ..p
        });
        let mut scalar: [Actuator; 4] = std::array::from_fn(|l| {
            let cfg = ActuatorConfig {
                limits: limited[l],
                motor_time_constant: 0.0,
            };
            Actuator::new(&params[l], &cfg)
        });
        let mut d = scalar.each_ref().map(|a| a.demand_record());
        let mut peak = [0.0f64; 4];
        let mut lanes = RotorsLanes::<4>::new(scalar.each_ref()).unwrap();
        let big = 4.0 * p.hover_thrust();
        let commands = [
            [p.hover_thrust(), 0.0, 0.0, 0.0],
            [9.3, 0.013, -0.02, 0.004],
            [-1.0, 0.2, 0.1, -0.05],
            [big, -0.3, 0.0, 0.01],
            [p.hover_thrust(), 0.05, 0.0, 0.5],
            [f64::MAX, f64::MAX, 0.0, 0.0],
            [7.0, -1e-3, 3e-3, 0.0],
            [1.6 * p.hover_thrust(), 0.0, 0.0, 0.0],
        ];
        let (mut clamped, mut fitted) = (0, 0);
        for (step, c) in commands.iter().enumerate() {
            // Each lane its own variation of the command.
            let u: [Lanes<4>; 4] =
                std::array::from_fn(|i| Lanes::from_fn(|l| c[i] * (1.0 + 0.1 * l as f64)));
            let done = lanes.command(&u, [true, true, true, step != 1]);
            for l in 0..4 {
                let ul = Input::from(u.map(|v| v.0[l]));
                if step == 1 && l == 3 {
                    continue;
                }
                let a = &mut scalar[l];
                match a.try_command(0.0, &ul, false) {
                    Ok(was_clamped) => {
                        assert!(done.took[l], "step {step} lane {l}");
                        assert_eq!(done.clamped[l], was_clamped, "step {step} lane {l}");
                        if limited[l] {
                            *(if was_clamped {
                                &mut clamped
                            } else {
                                &mut fitted
                            }) += 1;
                        }
                        a.record_demand(&ul, &mut d[l]);
                        let w = a
                            .speeds_at(0.0)
                            .iter()
                            .fold(0.0, |m: f64, w| m.max(w.abs()));
                        peak[l] = peak[l].max(w);
                    }
                    Err(_) => assert!(!done.took[l], "step {step} lane {l}"),
                }
                let (ua, om) = a.held_output().unwrap();
                let (la, lw) = lanes.output(l);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(ua.as_slice()), bits(&la), "step {step} lane {l}");
                assert_eq!(bits(&a.speeds_at(0.0)), bits(&lw));
                assert_eq!(om.to_bits(), lanes.held().1.0[l].to_bits());
                assert_eq!(lanes.demand(l), d[l]);
                assert_eq!(lanes.peak_rotor_speed(l).to_bits(), peak[l].to_bits());
            }
        }
        assert!(d.iter().all(|d| d.beyond_updates > 0));
        (clamped, fitted)
    }

    #[test]
    fn ideal_lanes_have_the_bits_of_their_scalar_actuators() {
        assert_eq!(lanes_match_scalar([false; 4]), (0, 0));
    }

    /// Limited lanes beside ideal ones, and all lanes limited: both the
    /// lane-wise path (commands that fit) and the scalar desaturation
    /// (commands that do not) are taken.
    #[test]
    fn limited_lanes_have_the_bits_of_their_scalar_actuators() {
        for limited in [[false, true, false, true], [true; 4]] {
            let (clamped, fitted) = lanes_match_scalar(limited);
            assert!(
                clamped >= 4 && fitted >= 4,
                "{limited:?}: {clamped} {fitted}"
            );
        }
    }

    #[test]
    fn rotors_with_motor_lag_are_not_lane_wise() {
        let p = QuadParams::default();
        let ideal = Actuator::new(&p, &ActuatorConfig::default());
        let limited = Actuator::new(
            &p,
            &ActuatorConfig {
                limits: true,
                motor_time_constant: 0.0,
            },
        );
        let lag = Actuator::new(
            &p,
            &ActuatorConfig {
                limits: false,
                motor_time_constant: 0.02,
            },
        );
        assert!(RotorsLanes::<2>::new([&ideal, &lag]).is_none());
        assert!(RotorsLanes::<2>::new([&ideal, &limited]).is_some());
        assert!(RotorsLanes::<2>::new([&ideal, &ideal]).is_some());
    }
}
