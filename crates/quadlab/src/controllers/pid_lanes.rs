//! One PID loop ([`Pid`]) for `L` flights at once: the same design in
//! every lane, each lane its own integrator and filter state, updated with
//! [`Pid::update`]'s operations in the same order. Only loops without
//! anti-windup are lane-wise (the others branch on each lane's output;
//! [`super::lanes`] flies them with the scalar cascade).

use super::pid::{AntiWindup, DerivativeOn, Pid};
use crate::model::lanes::Lanes;

/// `L` copies of a [`Pid`] without anti-windup.
#[derive(Debug, Clone)]
pub struct PidLanes<const L: usize> {
    kp: f64,
    ki: f64,
    kd: f64,
    ts: f64,
    ci: f64,
    filter_gain: f64,
    min: f64,
    max: f64,
    on_measurement: bool,
    xi: Lanes<L>,
    xf: Lanes<L>,
    primed: bool,
}

impl<const L: usize> PidLanes<L> {
    /// `L` copies of `pid` in its initial state; `None` if it has
    /// anti-windup.
    pub fn new(pid: &Pid) -> Option<Self> {
        let c = pid.config();
        if c.anti_windup != AntiWindup::None {
            return None;
        }
        let (min, max) = c.limits();
        Some(Self {
            kp: c.kp,
            ki: c.ki,
            kd: c.kd,
            ts: pid.ts(),
            ci: pid.ci,
            filter_gain: pid.filter_gain,
            min,
            max,
            on_measurement: c.derivative_on == DerivativeOn::Measurement,
            xi: Lanes::splat(0.0),
            xf: Lanes::splat(0.0),
            primed: false,
        })
    }

    /// [`Pid::update`] of every lane (no anti-windup: `u = a`, `v = I·e`).
    #[inline(always)]
    pub fn update(&mut self, setpoint: Lanes<L>, measurement: Lanes<L>) -> Lanes<L> {
        let e = setpoint - measurement;
        let ed = if self.on_measurement { -measurement } else { e };
        if !self.primed {
            if self.on_measurement {
                self.xf = self.kd * ed;
            }
            self.primed = true;
        }
        let d = self.filter_gain * (self.kd * ed - self.xf);
        self.xf = self.xf + self.ts * d;
        let p = self.kp * e;
        let vi = self.ki * e;
        let base = p + self.xi + d;
        let a = base + self.ci * vi;
        self.xi = self.xi + self.ts * vi;
        a.clamp(self.min, self.max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::pid::{Discretization, PidConfig};

    #[test]
    fn each_lane_is_a_scalar_pid_to_the_bit() {
        for (method, on) in [
            (Discretization::ForwardEuler, DerivativeOn::Error),
            (Discretization::BackwardEuler, DerivativeOn::Measurement),
            (Discretization::Trapezoidal, DerivativeOn::Error),
        ] {
            let cfg = PidConfig {
                integrator_method: method,
                filter_method: method,
                derivative_on: on,
                ..PidConfig::new(2.0, 0.7, 0.3).with_output_limits(-1.5, 2.0)
            };
            let pid = Pid::new(cfg, 1e-3).unwrap();
            let mut lanes = PidLanes::<4>::new(&pid).unwrap();
            let mut scalar = [pid.clone(), pid.clone(), pid.clone(), pid];
            for k in 0..2000 {
                let sp = Lanes::from_fn(|l| (k as f64 * 0.01 + l as f64).sin());
                let y = Lanes::from_fn(|l| (k as f64 * 0.013 - l as f64).cos() * 0.5);
                let u = lanes.update(sp, y);
                for (l, pid) in scalar.iter_mut().enumerate() {
                    let want = pid.update(sp.0[l], y.0[l]);
                    assert_eq!(u.0[l].to_bits(), want.to_bits(), "{method:?} step {k}");
                }
            }
        }
        let windup = PidConfig {
            anti_windup: AntiWindup::Clamping,
            ..PidConfig::new(1.0, 1.0, 0.0)
        };
        assert!(PidLanes::<4>::new(&Pid::new(windup, 1e-3).unwrap()).is_none());
    }
}
