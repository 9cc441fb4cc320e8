//! Ideal rotors (no limits, no motor lag) of every lane of a batch,
//! commanded lane-wise: what [`Actuator`] does at a control update — the
//! unlimited mixer inverse (`s_i` from [`squares`], `ω_i = sign(s_i)·√|s_i|`),
//! the finite check, the demand record and the peak rotor speed — as
//! vector operations on all lanes at once instead of one call per lane.
//!
//! Each lane has the bits of its scalar [`Actuator`]: the same operations
//! in the same order ([`crate::model::lanes`]), with each lane's own mixer
//! coefficients and rotor range. With ideal rotors the command is applied
//! at once, so the applied wrench is the command, the rotor speeds are the
//! allocation's and neither changes until the next update (the engine
//! holds them through the RK4 stages). A batch with a lane that has limits
//! or motor lag keeps the scalar actuators (`sim::batch`).

use super::actuator::{Actuator, Demand};
use super::lanes::{Lanes, array_of, lane_of};
use super::mixer::squares;

/// The ideal rotors of `L` lanes: their current command and what their
/// controllers asked of them so far.
#[derive(Debug, Clone)]
pub struct IdealRotorsLanes<const L: usize> {
    /// Each lane's `1/Kf, 1/(l Kf), 1/(l Kf), 1/Km`.
    inv: [Lanes<L>; 4],
    /// Each lane's `[ω_min, ω_max]`.
    range: (Lanes<L>, Lanes<L>),
    /// Rotor speeds of the current command (rad/s).
    omega: [Lanes<L>; 4],
    /// The wrench applied (the command).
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

impl<const L: usize> IdealRotorsLanes<L> {
    /// The rotors of `actuators` in their current state (at rest at hover
    /// speed for new ones), `None` if one of them has limits or motor lag.
    pub fn new(actuators: [&Actuator; L]) -> Option<Self> {
        let mut ideal = [None; L];
        for (m, a) in ideal.iter_mut().zip(actuators) {
            *m = Some(a.ideal_mixer()?);
        }
        let ideal = ideal.map(|m| m.unwrap_or_else(|| unreachable!("checked above")));
        let held = actuators.map(|a| a.held_output().map_or([0.0; 4], |(u, _)| u.into()));
        let speeds = actuators.map(|a| a.speeds_at(0.0));
        let demand = actuators.map(Actuator::demand_record);
        let lanes = |f: &dyn Fn(usize) -> f64| Lanes::from_fn(f);
        Some(Self {
            inv: std::array::from_fn(|i| lanes(&|l| ideal[l].0.inverse_coefficients()[i])),
            range: (lanes(&|l| ideal[l].1.0), lanes(&|l| ideal[l].1.1)),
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
    /// [`Actuator::try_command`] does: returns per lane whether the
    /// allocation is finite; a lane whose allocation is not keeps its
    /// previous command (its scalar actuator names the culprit). Lanes that
    /// took the command record it as [`Actuator::record_demand`] does and
    /// update their peak rotor speed.
    #[inline(always)]
    pub fn command(&mut self, u: &[Lanes<L>; 4], live: [bool; L]) -> [bool; L] {
        let k = &self.inv;
        let s = squares(u[0] * k[0], u[1] * k[1], u[2] * k[2], u[3] * k[3]);
        let omega: [Lanes<L>; 4] = array_of(|i| s[i].zip(s[i].abs().sqrt(), |v, r| r.copysign(v)));
        let mut ok = live;
        for (l, o) in ok.iter_mut().enumerate() {
            let finite = u
                .iter()
                .chain(&omega)
                .fold(true, |f, x| f & x.0[l].is_finite());
            *o &= finite;
        }
        for (c, n) in self.omega.iter_mut().zip(omega) {
            *c = Lanes::select(ok, n, *c);
        }
        for (c, n) in self.applied.iter_mut().zip(u) {
            *c = Lanes::select(ok, *n, *c);
        }
        self.record(u, ok);
        ok
    }

    /// [`Actuator::record_demand`] of `u` (whose speeds are the current
    /// command's) and the engine's peak rotor speed, on the lanes `took`.
    #[inline(always)]
    fn record(&mut self, u: &[Lanes<L>; 4], took: [bool; L]) {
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
        for w in &self.omega {
            peak = max(peak, w.abs());
            step_peak = max(step_peak, w.abs());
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

    /// Four lanes of different vehicles, commanded through hover, a
    /// reversed-thrust command, one beyond ω_max and a non-finite one,
    /// against their scalar actuators to the bit.
    #[test]
    fn every_lane_has_the_bits_of_its_scalar_actuator() {
        let p = QuadParams::default();
        let params: [QuadParams; 4] = std::array::from_fn(|l| QuadParams {
            mass: p.mass * (0.9 + 0.07 * l as f64),
            kf: p.kf * (1.0 + 0.013 * l as f64),
            km: p.km * (1.0 - 0.011 * l as f64),
            ..p
        });
        let mut scalar = params.map(|q| Actuator::new(&q, &ActuatorConfig::default()));
        let mut d = scalar.each_ref().map(|a| a.demand_record());
        let mut peak = [0.0f64; 4];
        let mut lanes = IdealRotorsLanes::<4>::new(scalar.each_ref()).unwrap();
        let big = 4.0 * p.hover_thrust();
        let commands = [
            [p.hover_thrust(), 0.0, 0.0, 0.0],
            [9.3, 0.013, -0.02, 0.004],
            [-1.0, 0.2, 0.1, -0.05],
            [big, -0.3, 0.0, 0.01],
            [f64::MAX, f64::MAX, 0.0, 0.0],
            [7.0, -1e-3, 3e-3, 0.0],
        ];
        for (step, c) in commands.iter().enumerate() {
            // Each lane its own variation of the command.
            let u: [Lanes<4>; 4] =
                std::array::from_fn(|i| Lanes::from_fn(|l| c[i] * (1.0 + 0.1 * l as f64)));
            let ok = lanes.command(&u, [true, true, true, step != 1]);
            for l in 0..4 {
                let ul = Input::from(u.map(|v| v.0[l]));
                if step == 1 && l == 3 {
                    continue;
                }
                let a = &mut scalar[l];
                match a.try_command(0.0, &ul, false) {
                    Ok(clamped) => {
                        assert!(ok[l] && !clamped);
                        a.record_demand(&ul, &mut d[l]);
                        let w = a
                            .speeds_at(0.0)
                            .iter()
                            .fold(0.0, |m: f64, w| m.max(w.abs()));
                        peak[l] = peak[l].max(w);
                    }
                    Err(_) => assert!(!ok[l], "step {step} lane {l}"),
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
        assert_eq!(d.map(|d| d.updates), [5, 5, 5, 4]);
        assert!(d.iter().all(|d| d.beyond_updates > 0));
    }

    #[test]
    fn rotors_with_limits_or_lag_are_not_ideal() {
        let p = QuadParams::default();
        let ideal = Actuator::new(&p, &ActuatorConfig::default());
        for cfg in [
            ActuatorConfig {
                limits: true,
                motor_time_constant: 0.0,
            },
            ActuatorConfig {
                limits: false,
                motor_time_constant: 0.02,
            },
        ] {
            let other = Actuator::new(&p, &cfg);
            assert!(IdealRotorsLanes::<2>::new([&ideal, &other]).is_none());
        }
        assert!(IdealRotorsLanes::<2>::new([&ideal, &ideal]).is_some());
    }
}
