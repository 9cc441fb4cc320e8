//! The simulation engine.
//!
//! The engine owns time. It integrates the plant with RK4 at the plant step
//! `dt`, calls the controller every `control_period` (a whole multiple of
//! `dt`) and holds its output in between (zero-order hold); the actuator
//! turns the held command into rotor speeds, evaluated at each RK4 stage.
//! The disturbance is asked once per plant step and held over its stages;
//! the controller sees the sensor's measurement, the log keeps the truth.
//! The engine integrates the plant's own state vector (the 12-state itself,
//! or e.g. a quaternion attitude) and everything else — controller, sensor,
//! log, bounds — sees its 12-state view.
//! After every step the state is checked: a non-finite value, the pitch
//! singularity of the Euler angles (`nonlinear-euler` plant) or a state beyond the
//! configured bounds stops the run with status `diverged` at that time; the
//! log then ends at the last valid state, so no file ever holds NaNs.

use nalgebra::SVector;
use std::marker::PhantomData;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::disturbance::{Calm, Disturbance};
use super::log::Trajectory;
use super::plant::Plant;
use super::reference::ReferenceSignal;
use super::rk4::{RightHandSide, rk4_step};
use super::sensor::{PerfectSensor, Sensor};
use super::status::{Divergence, RunStatus};
use crate::model::state::{INPUT_NAMES, STATE_NAMES, idx};
use crate::model::{Actuator, Demand, External, Input, StateVec};
use crate::sim::Controller;
use crate::validate::{FieldError, positive};

/// Bounds beyond which a run counts as diverged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Bounds {
    /// Largest |x|, |y|, |z| (m).
    pub position: f64,
    /// Largest |ẋ|, |ẏ|, |ż| (m/s).
    pub velocity: f64,
    /// Largest |p|, |q|, |r| (rad/s).
    pub angular_rate: f64,
    /// Largest |θ| (degrees) before the Euler singularity stops a
    /// `nonlinear-euler` run (the other plants have no such limit).
    pub max_pitch_deg: f64,
}

impl Default for Bounds {
    fn default() -> Self {
        Self {
            position: 1e4,
            velocity: 1e3,
            angular_rate: 1e4,
            max_pitch_deg: 89.0,
        }
    }
}

impl Bounds {
    /// Checks every field (`prefix` is prepended to field names).
    pub fn validate(&self, prefix: &str) -> Result<(), FieldError> {
        positive(&format!("{prefix}position"), self.position)?;
        positive(&format!("{prefix}velocity"), self.velocity)?;
        positive(&format!("{prefix}angular_rate"), self.angular_rate)?;
        let m = self.max_pitch_deg;
        if !(m.is_finite() && m > 0.0 && m < 90.0) {
            return Err(FieldError::new(
                format!("{prefix}max_pitch_deg"),
                m,
                "must be in (0, 90) degrees",
            ));
        }
        Ok(())
    }

    /// The largest allowed |x_i| of each state (`f64::MAX` for the angles,
    /// whose singularity is the plant's own check): a state is within
    /// bounds and finite exactly when `|x_i| <= limit_i` for every i, since
    /// the comparison is false for NaN and ±∞.
    pub(super) fn limits(&self) -> StateVec {
        let mut l = StateVec::repeat(f64::MAX);
        for (ids, bound) in self.groups() {
            for i in ids {
                l[i] = bound;
            }
        }
        l
    }

    /// The bounded states and their bound.
    fn groups(&self) -> [([usize; 3], f64); 3] {
        [
            ([idx::X, idx::Y, idx::Z], self.position),
            ([idx::VX, idx::VY, idx::VZ], self.velocity),
            ([idx::P, idx::Q, idx::R], self.angular_rate),
        ]
    }

    /// The first state beyond its bound, if any.
    fn first_violation(&self, x: &StateVec) -> Option<Divergence> {
        for (ids, bound) in self.groups() {
            for i in ids {
                if x[i].abs() > bound {
                    return Some(Divergence::OutOfBounds {
                        quantity: STATE_NAMES[i].to_string(),
                        value: x[i],
                        bound,
                    });
                }
            }
        }
        None
    }
}

/// Timing of a run; the default is 10 s at a 1 ms plant step and control
/// period, every step logged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Plant integration step (s).
    pub dt: f64,
    /// Controller update period (s), a whole multiple of `dt`.
    pub control_period: f64,
    /// Simulated duration (s).
    pub duration: f64,
    /// Log every this many plant steps (1 = every step).
    pub log_every: usize,
    /// Divergence bounds.
    pub bounds: Bounds,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            control_period: 1e-3,
            duration: 10.0,
            log_every: 1,
            bounds: Bounds::default(),
        }
    }
}

/// A timing configuration the engine cannot run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A field is out of range.
    #[error(transparent)]
    Field(#[from] FieldError),
}

impl SimConfig {
    /// Checks the timing and returns `(plant steps, steps per control update)`.
    pub fn steps(&self) -> Result<(usize, usize), SimError> {
        positive("dt", self.dt)?;
        positive("control_period", self.control_period)?;
        positive("duration", self.duration)?;
        self.bounds.validate("bounds.")?;
        let ratio = self.control_period / self.dt;
        let whole = ratio.round();
        if whole < 1.0 || (ratio - whole).abs() > 1e-9 * whole.max(1.0) {
            return Err(FieldError::new(
                "control_period",
                self.control_period,
                format!(
                    "must be a whole multiple of dt = {} (ratio is {ratio})",
                    self.dt
                ),
            )
            .into());
        }
        if self.log_every == 0 {
            return Err(FieldError::new("log_every", 0, "must be an integer >= 1").into());
        }
        let steps = (self.duration / self.dt).round();
        if steps > 1e10 {
            return Err(FieldError::new(
                "duration",
                self.duration,
                format!("needs {steps:.3e} steps of dt; at most 1e10 are allowed"),
            )
            .into());
        }
        Ok((steps.max(1.0) as usize, whole as usize))
    }
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct SimResult {
    /// Completed, or diverged at some time.
    pub status: RunStatus,
    /// The log.
    pub trajectory: Trajectory,
    /// The last valid state.
    pub final_state: StateVec,
    /// The time of the last valid state (s).
    pub final_time: f64,
    /// How many control updates ran.
    pub control_updates: usize,
    /// How many of them the actuator had to clamp.
    pub saturated_updates: usize,
    /// Largest commanded rotor speed (rad/s); an upper bound on the actual
    /// speed with motor lag.
    pub peak_rotor_speed: f64,
    /// What the controller asked of the rotors, limits or not.
    pub demand: Demand,
}

/// One flight for the engine: the plant, the controller, what it is asked
/// to track and the actuator, with calm air, a perfect sensor, a start at
/// the origin and [`SimConfig::default`] unless set otherwise — the one
/// place where a flight is composed from its parts (a scenario file does
/// the same through `flight::run`).
///
/// ```
/// use quadlab::prelude::*;
///
/// let params = QuadParams::default();
/// let plant = QuaternionPlant::new(params);
/// let mut hover = HoverController::new(&params);
/// let result = Simulation::new(&plant, &mut hover, &Setpoints::new(), Actuator::ideal(&params))
///     .config(SimConfig { duration: 1.0, ..SimConfig::default() })
///     .run()
///     .unwrap();
/// // Hover thrust from rest: the vehicle stays where it is.
/// assert!(result.status.completed());
/// assert!(result.final_state.amax() < 1e-12);
/// ```
pub struct Simulation<
    'a,
    const N: usize,
    P: ?Sized,
    C: ?Sized,
    R: ?Sized,
    D = Calm,
    S = PerfectSensor,
> {
    /// The plant integrates an `N`-vector of its own ([`Plant`]).
    state: PhantomData<[f64; N]>,
    plant: &'a P,
    controller: &'a mut C,
    reference: &'a R,
    actuator: Actuator,
    disturbance: D,
    sensor: S,
    x0: StateVec,
    config: SimConfig,
}

impl<'a, const N: usize, P, C, R> Simulation<'a, N, P, C, R>
where
    P: Plant<N> + ?Sized,
    C: Controller + ?Sized,
    R: ReferenceSignal + ?Sized,
{
    /// `controller` flying `plant` through `actuator`, tracking `reference`.
    pub fn new(plant: &'a P, controller: &'a mut C, reference: &'a R, actuator: Actuator) -> Self {
        Self {
            state: PhantomData,
            plant,
            controller,
            reference,
            actuator,
            disturbance: Calm,
            sensor: PerfectSensor,
            x0: StateVec::zeros(),
            config: SimConfig::default(),
        }
    }
}

impl<'a, const N: usize, P, C, R, D, S> Simulation<'a, N, P, C, R, D, S>
where
    P: Plant<N> + ?Sized,
    C: Controller + ?Sized,
    R: ReferenceSignal + ?Sized,
    D: Disturbance,
    S: Sensor,
{
    /// Starts from `x0` (eq. 13 order) instead of the origin.
    pub fn from(mut self, x0: StateVec) -> Self {
        self.x0 = x0;
        self
    }

    /// Uses this timing and these divergence bounds.
    pub fn config(mut self, config: SimConfig) -> Self {
        self.config = config;
        self
    }

    /// Flies under `disturbance` instead of calm air.
    pub fn disturbance<D2: Disturbance>(
        self,
        disturbance: D2,
    ) -> Simulation<'a, N, P, C, R, D2, S> {
        Simulation {
            state: PhantomData,
            plant: self.plant,
            controller: self.controller,
            reference: self.reference,
            actuator: self.actuator,
            disturbance,
            sensor: self.sensor,
            x0: self.x0,
            config: self.config,
        }
    }

    /// The controller sees `sensor`'s measurement instead of the truth.
    pub fn sensor<S2: Sensor>(self, sensor: S2) -> Simulation<'a, N, P, C, R, D, S2> {
        Simulation {
            state: PhantomData,
            plant: self.plant,
            controller: self.controller,
            reference: self.reference,
            actuator: self.actuator,
            disturbance: self.disturbance,
            sensor,
            x0: self.x0,
            config: self.config,
        }
    }

    /// Flies it.
    ///
    /// # Errors
    /// A timing the engine cannot run ([`SimConfig::steps`]). A flight that
    /// diverges is a result ([`RunStatus::Diverged`]), not an error.
    pub fn run(mut self) -> Result<SimResult, SimError> {
        simulate_with(
            self.plant,
            &mut self.actuator,
            self.controller,
            self.reference,
            &self.x0,
            &self.config,
            &mut self.disturbance,
            &mut self.sensor,
        )
    }
}

/// Flies `controller` on `plant` from `x0` under `disturbance` (asked once
/// per plant step, held over the RK4 stages), the controller seeing
/// `sensor`'s measurement of the true state at each update.
#[allow(clippy::too_many_arguments)]
fn simulate_with<const N: usize, P, C, R, D, S>(
    plant: &P,
    actuator: &mut Actuator,
    controller: &mut C,
    reference: &R,
    x0: &StateVec,
    cfg: &SimConfig,
    disturbance: &mut D,
    sensor: &mut S,
) -> Result<SimResult, SimError>
where
    P: Plant<N> + ?Sized,
    C: Controller + ?Sized,
    R: ReferenceSignal + ?Sized,
    D: Disturbance + ?Sized,
    S: Sensor + ?Sized,
{
    let (steps, ratio) = cfg.steps()?;
    let dt = cfg.dt;
    // The log grows as it goes (never more than the samples it will hold),
    // so a long run only takes the memory of what it has logged so far.
    let mut traj = Trajectory::growing(steps / cfg.log_every + 2);
    let mut x = *x0;
    // The plant's own state; `x` is its 12-state view.
    let mut s = plant.embed(x0);
    let mut r = reference.at(0.0);
    let mut status = RunStatus::Completed;
    let (mut updates, mut saturated, mut peak) = (0usize, 0usize, 0.0f64);
    let mut demand = actuator.demand_record();
    let mut last_t = 0.0;
    let mut k = 0usize;
    let nonfinite = (0..12).find(|&i| !x0[i].is_finite());
    if let Some(i) = nonfinite {
        status = RunStatus::Diverged {
            time: 0.0,
            reason: Divergence::NonFinite {
                quantity: STATE_NAMES[i].to_string(),
            },
        };
    }
    // Steps left until the next control update and the next log sample
    // (counters rather than `k % n`: two integer divisions per step cost
    // more than the rest of the bookkeeping).
    let (mut to_update, mut to_log) = (0usize, 0usize);
    let limits = cfg.bounds.limits();
    // Ideal rotors' output (`Actuator::held_output`), taken once per
    // control update rather than read back from the actuator every step.
    let mut held = actuator.held_output();
    while status.completed() && k < steps {
        let t = k as f64 * dt;
        if to_update == 0 {
            to_update = ratio;
            r = reference.at(t);
            let measured = sensor.measure(t, &x);
            let u = controller.update(t, &measured, &r);
            if let Some(i) = (0..4).find(|&i| !u[i].is_finite()) {
                status = RunStatus::Diverged {
                    time: t,
                    reason: Divergence::NonFinite {
                        quantity: format!("controller output {}", INPUT_NAMES[i]),
                    },
                };
                break;
            }
            match actuator.try_command(t, &u, k == 0) {
                Ok(clamped) => {
                    saturated += usize::from(clamped);
                    held = actuator.held_output();
                }
                Err(quantity) => {
                    status = RunStatus::Diverged {
                        time: t,
                        reason: Divergence::NonFinite { quantity },
                    };
                    break;
                }
            }
            actuator.record_demand(&u, &mut demand);
            updates += 1;
            peak = peak.max(
                actuator
                    .speeds_at(t)
                    .iter()
                    .fold(0.0, |m, w| m.max(w.abs())),
            );
        }
        to_update -= 1;
        if to_log == 0 {
            to_log = cfg.log_every;
            let (ua, _) = actuator.output_at(t);
            let omega = actuator.speeds_at(t);
            if let Some(quantity) = nonfinite_output(&ua, &omega) {
                status = RunStatus::Diverged {
                    time: t,
                    reason: Divergence::NonFinite { quantity },
                };
                break;
            }
            traj.push(t, &x, &r, &ua, omega);
        }
        to_log -= 1;
        let mut f = PlantStep {
            plant,
            actuator,
            held,
            ext: disturbance.at(t, dt),
        };
        let next_s = plant.finish_step(rk4_step(&mut f, t, &s, dt));
        let next = plant.view(&next_s);
        let t_next = (k + 1) as f64 * dt;
        // One branch-free pass for the usual case: finite and within bounds.
        let within = next
            .iter()
            .zip(limits.iter())
            .fold(true, |ok, (v, l)| ok & (v.abs() <= *l));
        let reason = if within {
            plant.check(&next)
        } else {
            divergence(plant, &cfg.bounds, &next)
        };
        if let Some(reason) = reason {
            status = RunStatus::Diverged {
                time: t_next,
                reason,
            };
            last_t = t;
            break;
        }
        x = next;
        s = next_s;
        last_t = t_next;
        k += 1;
    }
    if traj.t.last().is_none_or(|&tl| tl < last_t) {
        let (ua, _) = actuator.output_at(last_t);
        let omega = actuator.speeds_at(last_t);
        if nonfinite_output(&ua, &omega).is_none() {
            traj.push(last_t, &x, &r, &ua, omega);
        }
    }
    Ok(SimResult {
        status,
        trajectory: traj,
        final_state: x,
        final_time: last_t,
        control_updates: updates,
        saturated_updates: saturated,
        peak_rotor_speed: peak,
        demand,
    })
}

/// The right-hand side of one plant step: the plant under the actuator's
/// output at each stage time and the step's external influences. With ideal
/// rotors the actuator output is the same at every stage, so it is
/// evaluated once per step.
pub struct PlantStep<'a, P: ?Sized> {
    plant: &'a P,
    actuator: &'a Actuator,
    held: Option<(Input, f64)>,
    ext: External,
}

impl<'a, P: ?Sized> PlantStep<'a, P> {
    /// `plant` driven by `actuator` under `ext` for one step.
    #[inline(always)]
    pub fn new(plant: &'a P, actuator: &'a Actuator, ext: External) -> Self {
        Self {
            plant,
            actuator,
            held: actuator.held_output(),
            ext,
        }
    }
}

impl<const N: usize, P: Plant<N> + ?Sized> RightHandSide<N> for PlantStep<'_, P> {
    #[inline(always)]
    fn eval(&mut self, tau: f64, s: &SVector<f64, N>) -> SVector<f64, N> {
        let (u, omega_r) = self.held.unwrap_or_else(|| self.actuator.output_at(tau));
        self.plant.derivative(s, &u, omega_r, &self.ext)
    }
}

/// The first non-finite quantity of an applied wrench and rotor speeds
/// (finite commands can still overflow with motor lag in the mixer).
#[cold]
#[inline(never)]
fn nonfinite_slow(u: &Input, omega: &[f64; 4]) -> Option<String> {
    if let Some(i) = (0..4).find(|&i| !u[i].is_finite()) {
        return Some(format!("applied wrench {}", INPUT_NAMES[i]));
    }
    (0..4)
        .find(|&i| !omega[i].is_finite())
        .map(|i| format!("rotor speed omega{}", i + 1))
}

/// [`nonfinite_slow`] behind a branch-free check for the usual case.
#[inline(always)]
pub(super) fn nonfinite_output(u: &Input, omega: &[f64; 4]) -> Option<String> {
    let mut finite = true;
    for i in 0..4 {
        finite &= u[i].is_finite() & omega[i].is_finite();
    }
    if finite {
        None
    } else {
        nonfinite_slow(u, omega)
    }
}

/// Why a state that failed the fast check stops the run: a non-finite
/// value first, then the plant's own reason, then the first state beyond
/// its bound.
#[cold]
pub(super) fn divergence<const N: usize, P: Plant<N> + ?Sized>(
    plant: &P,
    bounds: &Bounds,
    x: &StateVec,
) -> Option<Divergence> {
    match (0..12).find(|&i| !x[i].is_finite()) {
        Some(i) => Some(Divergence::NonFinite {
            quantity: STATE_NAMES[i].to_string(),
        }),
        None => plant.check(x).or_else(|| bounds.first_violation(x)),
    }
}
