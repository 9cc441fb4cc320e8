//! Actuators: rotor-speed limits and first-order motor lag.
//!
//! The controller commands a wrench `U`; the [`Mixer`] turns it into rotor
//! speed commands (desaturated when limits are on). Without lag the rotors
//! reach their command at once. With a motor time constant `τ_m > 0` each
//! rotor follows `ω̇ = (ω_cmd − ω)/τ_m`. The command is held constant between
//! control updates (zero-order hold), so the solution is exact:
//! `ω(t) = ω_cmd + (ω(t0) − ω_cmd)·e^{−(t − t0)/τ_m}`, and every RK4 stage
//! evaluates the rotor speeds at its own time without extra states.

use serde::{Deserialize, Serialize};

use super::mixer::{Allocation, Mixer};
use super::params::QuadParams;
use super::state::{INPUT_NAMES, Input, input};
use crate::validate::{FieldError, non_negative};

/// Actuator options.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorConfig {
    /// Enforce rotor speeds in `[omega_min, ω_max]` (ω_max from the
    /// thrust-to-weight ratio). Off by default, as in the paper's Simulink model.
    pub limits: bool,
    /// First-order motor time constant τ_m (s); 0 means ideal rotors.
    pub motor_time_constant: f64,
}

impl ActuatorConfig {
    /// Checks every field (`prefix` is prepended to field names).
    pub fn validate(&self, prefix: &str) -> Result<(), FieldError> {
        non_negative(
            &format!("{prefix}motor_time_constant"),
            self.motor_time_constant,
        )?;
        Ok(())
    }
}

/// What a flight's controller asked of the rotors, recorded at every control
/// update whether or not limits are on: the commanded wrench before any
/// clamping and the rotor speeds it needs (the mixer without limits, a
/// reversed rotor as a negative speed), against what the vehicle can give,
/// `[ω_min, ω_max]` with ω_max from the thrust-to-weight ratio.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Demand {
    /// Largest commanded total thrust (N).
    pub peak_thrust: f64,
    /// Smallest commanded total thrust (N).
    pub min_thrust: f64,
    /// Largest commanded |τφ|, |τθ|, |τψ| (N·m).
    pub peak_torque: [f64; 3],
    /// Largest |rotor speed| the commands need (rad/s).
    pub peak_rotor_speed: f64,
    /// The fastest the rotors can spin (rad/s).
    pub omega_max: f64,
    /// The slowest the rotors can spin (rad/s).
    pub omega_min: f64,
    /// Control updates whose command needs a rotor outside
    /// `[omega_min, omega_max]`.
    pub beyond_updates: usize,
    /// Control updates recorded.
    pub updates: usize,
}

impl Demand {
    /// The share of control updates whose command the rotors cannot give.
    pub fn beyond_fraction(&self) -> f64 {
        if self.updates == 0 {
            0.0
        } else {
            self.beyond_updates as f64 / self.updates as f64
        }
    }

    /// Whether some command asked for more than the rotors can give.
    pub fn exceeded(&self) -> bool {
        self.beyond_updates > 0
    }
}

/// The mixer, rotor range and limits of rotors without motor lag
/// ([`Actuator::lag_free`]).
#[derive(Debug, Clone, Copy)]
pub struct LagFree<'a> {
    /// The mixer.
    pub mixer: &'a Mixer,
    /// `[ω_min, ω_max]` of the vehicle.
    pub range: (f64, f64),
    /// The limits enforced, if any (the range, when on).
    pub limits: Option<(f64, f64)>,
}

/// The four rotors: current speeds, commands and the clamping record.
#[derive(Debug, Clone)]
pub struct Actuator {
    mixer: Mixer,
    /// `[ω_min, ω_max]` of the vehicle, enforced or not.
    range: (f64, f64),
    limits: Option<(f64, f64)>,
    tau: f64,
    t0: f64,
    omega0: [f64; 4],
    command: Allocation,
}

impl Actuator {
    /// Ideal rotors (no limits, no lag) at rest at hover speed.
    pub fn ideal(params: &QuadParams) -> Self {
        Self::new(params, &ActuatorConfig::default())
    }

    /// Rotors at rest at hover speed.
    pub fn new(params: &QuadParams, cfg: &ActuatorConfig) -> Self {
        let mixer = Mixer::new(params);
        let range = (params.omega_min, params.omega_max());
        let limits = cfg.limits.then_some(range);
        let hover = mixer.allocate(&Input::new(params.hover_thrust(), 0.0, 0.0, 0.0), limits);
        Self {
            mixer,
            range,
            limits,
            tau: cfg.motor_time_constant,
            t0: 0.0,
            omega0: hover.omega,
            command: hover,
        }
    }

    /// New command at time `t`; returns whether it had to be clamped.
    pub fn command(&mut self, t: f64, u: &Input) -> bool {
        self.omega0 = self.speeds_at(t);
        self.t0 = t;
        self.command = self.mixer.allocate(u, self.limits);
        self.command.clamped
    }

    /// [`Actuator::command`] (with `settle`, at the start of a flight: the
    /// rotors start at the speeds that produce `u`, in steady state) that
    /// refuses a command whose rotor speeds or applied wrench are not
    /// finite (extreme but finite options can overflow in the mixer): the
    /// actuator then keeps its previous command and the name of the first
    /// non-finite quantity is returned, so nothing non-finite is ever
    /// applied or logged.
    #[inline(always)]
    pub fn try_command(&mut self, t: f64, u: &Input, settle: bool) -> Result<bool, String> {
        let next = self.mixer.allocate(u, self.limits);
        // One branch-free pass for the usual case, then name the culprit.
        let mut finite = true;
        for i in 0..4 {
            finite &= next.applied[i].is_finite() & next.omega[i].is_finite();
        }
        if !finite {
            return Err(nonfinite_allocation(&next));
        }
        self.omega0 = if settle {
            next.omega
        } else {
            self.speeds_at(t)
        };
        self.t0 = t;
        self.command = next;
        Ok(next.clamped)
    }

    /// What `model::actuator_lanes` needs to do the work of rotors without
    /// motor lag lane-wise (their command is applied at once and held until
    /// the next). `None` with motor lag.
    pub fn lag_free(&self) -> Option<LagFree<'_>> {
        (self.tau == 0.0).then_some(LagFree {
            mixer: &self.mixer,
            range: self.range,
            limits: self.limits,
        })
    }

    /// An empty demand record against this vehicle's rotor range.
    pub fn demand_record(&self) -> Demand {
        Demand {
            min_thrust: f64::INFINITY,
            omega_min: self.range.0,
            omega_max: self.range.1,
            ..Demand::default()
        }
    }

    /// Adds the last command `u` (given to [`Actuator::command`]) to `d`.
    /// Without limits the command's speeds are already the unclamped ones;
    /// with limits they are allocated again without them.
    #[inline(always)]
    pub fn record_demand(&self, u: &Input, d: &mut Demand) {
        let omega = if self.limits.is_some() {
            self.mixer.allocate(u, None).omega
        } else {
            self.command.omega
        };
        d.updates += 1;
        d.peak_thrust = d.peak_thrust.max(u[input::THRUST]);
        d.min_thrust = d.min_thrust.min(u[input::THRUST]);
        for (k, i) in [input::TAU_PHI, input::TAU_THETA, input::TAU_PSI]
            .into_iter()
            .enumerate()
        {
            d.peak_torque[k] = d.peak_torque[k].max(u[i].abs());
        }
        let (lo, hi) = self.range;
        let mut beyond = false;
        for w in omega {
            d.peak_rotor_speed = d.peak_rotor_speed.max(w.abs());
            beyond |= !(lo..=hi).contains(&w);
        }
        d.beyond_updates += usize::from(beyond);
    }

    /// Rotor speeds at time `t ≥` the last command time.
    #[inline]
    pub fn speeds_at(&self, t: f64) -> [f64; 4] {
        if self.tau == 0.0 {
            return self.command.omega;
        }
        let decay = (-(t - self.t0) / self.tau).exp();
        let mut w = self.command.omega;
        for (wi, w0) in w.iter_mut().zip(self.omega0) {
            *wi += (w0 - *wi) * decay;
        }
        w
    }

    /// Applied wrench and gyroscopic speed sum `Ω_r = ω1 − ω2 + ω3 − ω4` at `t`.
    #[inline]
    pub fn output_at(&self, t: f64) -> (Input, f64) {
        if let Some(held) = self.held_output() {
            return held;
        }
        let w = self.speeds_at(t);
        (self.mixer.wrench(&w), w[0] - w[1] + w[2] - w[3])
    }

    /// With ideal rotors (no motor lag) the output of [`Actuator::output_at`]
    /// is the same at every time until the next command: that output, so a
    /// caller can evaluate it once per plant step instead of once per RK4
    /// stage. `None` with motor lag.
    #[inline]
    pub fn held_output(&self) -> Option<(Input, f64)> {
        (self.tau == 0.0).then(|| {
            let w = self.command.omega;
            (self.command.applied, w[0] - w[1] + w[2] - w[3])
        })
    }
}

/// The first non-finite quantity of an allocation that has one.
#[cold]
#[inline(never)]
fn nonfinite_allocation(a: &Allocation) -> String {
    match (0..4).find(|&i| !a.applied[i].is_finite()) {
        Some(i) => format!("applied wrench {}", INPUT_NAMES[i]),
        None => {
            let i = (0..4).find(|&i| !a.omega[i].is_finite()).unwrap_or(0);
            format!("rotor speed omega{}", i + 1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_rotors_apply_the_command_at_once() {
        let p = QuadParams::default();
        let mut a = Actuator::new(&p, &ActuatorConfig::default());
        let u = Input::new(12.0, 0.01, 0.0, 0.0);
        assert!(!a.command(0.0, &u));
        assert!((a.output_at(0.0).0 - u).norm() < 1e-12);
    }

    #[test]
    fn motor_lag_is_first_order() {
        let p = QuadParams::default();
        let cfg = ActuatorConfig {
            limits: true,
            motor_time_constant: 0.03,
        };
        let mut a = Actuator::new(&p, &cfg);
        let w_h = p.hover_rotor_speed();
        let u = Input::new(1.5 * p.hover_thrust(), 0.0, 0.0, 0.0);
        a.command(0.0, &u);
        let w_cmd = (1.5f64).sqrt() * w_h;
        let w = a.speeds_at(0.03)[0];
        let expect = w_cmd + (w_h - w_cmd) * (-1.0f64).exp();
        assert!((w - expect).abs() < 1e-9);
    }

    /// A command at 4x hover thrust needs every rotor at twice hover speed
    /// (thrust ~ ω²), beyond ω_max = √2 ω_hover at thrust-to-weight 2: the
    /// record sees the unclamped speed with limits on or off.
    #[test]
    fn demand_is_recorded_unclamped() {
        let p = QuadParams::default();
        for limits in [false, true] {
            let cfg = ActuatorConfig {
                limits,
                motor_time_constant: 0.0,
            };
            let mut a = Actuator::new(&p, &cfg);
            let mut d = a.demand_record();
            let hover = Input::new(p.hover_thrust(), 0.0, 0.0, 0.0);
            a.command(0.0, &hover);
            a.record_demand(&hover, &mut d);
            let big = Input::new(4.0 * p.hover_thrust(), 0.0, 0.0, -0.01);
            a.command(0.001, &big);
            a.record_demand(&big, &mut d);
            assert_eq!((d.updates, d.beyond_updates), (2, 1));
            assert!((d.beyond_fraction() - 0.5).abs() < 1e-15);
            assert!((d.peak_thrust - 4.0 * p.hover_thrust()).abs() < 1e-12);
            assert!((d.peak_torque[2] - 0.01).abs() < 1e-15);
            let w_hover = p.hover_rotor_speed();
            assert!(d.peak_rotor_speed > 1.9 * w_hover && d.peak_rotor_speed < 2.1 * w_hover);
            assert!((d.omega_max - 2f64.sqrt() * w_hover).abs() < 1e-9);
        }
    }

    #[test]
    fn a_command_that_overflows_is_refused_and_the_last_one_kept() {
        let p = QuadParams::default();
        let mut a = Actuator::new(&p, &ActuatorConfig::default());
        let before = a.output_at(0.0);
        let e = a
            .try_command(0.0, &Input::new(1.0e308, 1.0e308, 0.0, 0.0), false)
            .unwrap_err();
        assert!(
            e.starts_with("applied wrench") || e.starts_with("rotor speed"),
            "{e}"
        );
        assert_eq!(a.output_at(0.0), before);
        assert_eq!(
            a.try_command(0.0, &Input::new(12.0, 0.0, 0.0, 0.0), false),
            Ok(false)
        );
    }
}
