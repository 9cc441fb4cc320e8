//! Running a scenario: build the plant, actuator and controller it names,
//! then fly it.

use thiserror::Error;

use crate::analysis::headline::{HeadlineLog, headline_from};
use crate::analysis::loops::{ControlLoop, LoopPath, spec_sampled_data_check};
use crate::analysis::stability::{SampledDataCheck, StabilityError};
use crate::analysis::{FlightMetrics, Headline, flight_metrics};
use crate::controllers::{ControlError, DesignContext};
use crate::disturbances::Environment;
use crate::model::{Actuator, Input, QuadParams, StateVec};
use crate::plants::{EulerPlant, LinearPlant, PlantKind, QuaternionPlant};
use crate::scenario::Scenario;
use crate::sensors::NoisySensor;
use crate::sim::Controller;
use crate::sim::sensor::{PerfectSensor, Sensor};
use crate::sim::{Plant, SimError, SimResult, Simulation};

/// A scenario that cannot be flown.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RunError {
    /// The controller cannot be built from its options.
    #[error("controller: {0}")]
    Control(#[from] ControlError),
    /// The timing is invalid.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// A seed for random stream `stream` of a scenario seeded `seed`
/// (SplitMix64 finalizer, Steele et al. 2014), so turbulence and sensor
/// noise are independent streams of one scenario seed.
pub fn derive_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Flies a scenario once: the controller is designed on
/// `design_params`, the plant flies `params`, under the scenario's
/// disturbances and sensor.
pub fn run(s: &Scenario) -> Result<SimResult, RunError> {
    run_with_design(s, &s.design_params)
}

/// Flies a scenario whose plant uses `s.params` (e.g. parameters drawn in a
/// robustness sweep) with the controller designed on `nominal`.
///
/// What the flight computer knows comes from `nominal`: the controller
/// design (gains, hover thrust) and the mixer that turns its wrench into
/// rotor-speed commands. The rotors then produce thrust and yaw moment with
/// the true `s.params.kf` and `s.params.km`. Because the mixer is linear in
/// ω², this is exactly a scaling of the commanded wrench by
/// `(kf/kf_nom, kf/kf_nom, kf/kf_nom, km/km_nom)` before the plant's own
/// actuator (arm length is not uncertain). When `nominal == s.params` this
/// is [`run`].
pub fn run_with_design(s: &Scenario, nominal: &QuadParams) -> Result<SimResult, RunError> {
    // a scenario changed after loading is checked again before memory is taken
    s.check_timing_and_sensor()
        .and_then(|()| s.check_memory(s.sim.log_every))
        .map_err(|e| RunError::Sim(e.into()))?;
    let ctx = DesignContext {
        params: *nominal,
        control_period: s.sim.control_period,
    };
    let mut controller = s.controller.build(&ctx)?;
    fly_designed(s, nominal, controller.as_mut())
}

/// The loop of a scenario's controller: designed on its `design_params`
/// at its control period, around its plant parameters, with its sensor
/// delay and motor time constant. `None` for a controller without
/// feedback.
///
/// # Errors
/// As [`ControlLoop::for_spec`].
pub fn control_loop(s: &Scenario) -> Result<Option<ControlLoop>, StabilityError> {
    ControlLoop::for_spec(&s.controller, &design_context(s), &s.params, loop_path(s))
}

/// What the scenario's controller is designed for: its `design_params` at
/// its control period.
fn design_context(s: &Scenario) -> DesignContext {
    DesignContext {
        params: s.design_params,
        control_period: s.sim.control_period,
    }
}

/// The scenario's sensor delay (in control periods) and motor lag.
fn loop_path(s: &Scenario) -> LoopPath {
    LoopPath {
        sensor_delay_steps: (s.sensor.delay / s.sim.control_period).round() as usize,
        motor_time_constant: s.actuator.motor_time_constant,
    }
}

/// The metrics of `result`, a flight of scenario `s`: judged against the
/// scenario's reference and success bands (the one call every study and
/// `quadlab run` share).
pub fn metrics(s: &Scenario, result: &SimResult) -> FlightMetrics {
    flight_metrics(
        result,
        &s.x0,
        &s.reference,
        &s.success,
        s.params.hover_thrust(),
    )
}

/// The headline figures of `result`, a completed flight of scenario `s`
/// whose samples are in `log` (its trajectory, or the columns it logged
/// instead): what a sweep's row records, those of [`metrics`] to the bit,
/// without the rest.
pub fn headline<G: HeadlineLog + ?Sized>(s: &Scenario, log: &G, result: &SimResult) -> Headline {
    headline_from(
        log,
        result,
        &s.x0,
        &s.reference,
        &s.success,
        s.params.hover_thrust(),
    )
}

/// Flies `controller` (built by the caller: any [`Controller`], not only
/// a registered kind) in scenario `s` — its plant, actuator, disturbances,
/// sensor, reference, initial state and timing; the scenario's
/// `[controller]` table is not used.
///
/// ```
/// use quadlab::prelude::*;
///
/// let s = quadlab::scenario::preset("paper-case1").unwrap();
/// let mut hover = HoverController::new(&s.params);
/// let r = quadlab::flight::run_controller(&s, &mut hover).unwrap();
/// // Open loop from rest at hover thrust: z never leaves 0 m.
/// assert!(r.trajectory.x.iter().all(|x| x[2].abs() < 1e-9));
/// ```
pub fn run_controller(
    s: &Scenario,
    controller: &mut dyn Controller,
) -> Result<SimResult, RunError> {
    fly_designed(s, &s.design_params, controller)
}

/// Flies `controller`, designed on `nominal`, in `s` (see
/// [`run_with_design`] for what the mismatch does).
fn fly_designed(
    s: &Scenario,
    nominal: &QuadParams,
    controller: &mut dyn Controller,
) -> Result<SimResult, RunError> {
    let kf = s.params.kf / nominal.kf;
    let km = s.params.km / nominal.km;
    let scale = [kf, kf, kf, km];
    let mut controller = EffectivenessMismatch {
        inner: controller,
        // Scaling by exactly one changes nothing: skip it.
        scale: (scale != [1.0; 4]).then_some(scale),
    };
    // Each plant is passed as its own type, not as a trait object, so the
    // engine is compiled once per plant and the derivative inlines into the
    // RK4 stages (the engine's hottest call, four times per step).
    match s.plant {
        PlantKind::Linear => fly(s, &LinearPlant::new(s.params, 0.0), &mut controller),
        PlantKind::Nonlinear => fly(s, &QuaternionPlant::new(s.params), &mut controller),
        PlantKind::NonlinearEuler => {
            let max_pitch = s.sim.bounds.max_pitch_deg.to_radians();
            fly(s, &EulerPlant::new(s.params, max_pitch), &mut controller)
        }
    }
}

/// Flies `s` on `plant` with `controller`, under the scenario's actuator,
/// disturbances and sensor (also passed as their own types: a perfect
/// sensor and calm air then cost nothing).
fn fly<const N: usize, P: Plant<N>>(
    s: &Scenario,
    plant: &P,
    controller: &mut EffectivenessMismatch<'_>,
) -> Result<SimResult, RunError> {
    if s.sensor.is_perfect() {
        fly_with(s, plant, controller, PerfectSensor)
    } else {
        let seed = derive_seed(s.seed, 1);
        let noisy = NoisySensor::new(&s.sensor, s.sim.control_period, seed);
        fly_with(s, plant, controller, noisy)
    }
}

/// [`fly`] with the sensor chosen.
fn fly_with<const N: usize, P: Plant<N>, S: Sensor>(
    s: &Scenario,
    plant: &P,
    controller: &mut EffectivenessMismatch<'_>,
    sensor: S,
) -> Result<SimResult, RunError> {
    let actuator = Actuator::new(&s.params, &s.actuator);
    let sim = Simulation::new(plant, controller, &s.reference, actuator)
        .from(s.x0)
        .config(s.sim)
        .sensor(sensor);
    // Calm air costs nothing (the engine is compiled with `Calm`) instead
    // of an `Environment` evaluated at every step, with the same bits.
    let result = if s.disturbance.flies_as_calm() {
        sim.run()
    } else {
        let env = Environment::new(&s.disturbance, s.sim.dt, derive_seed(s.seed, 0));
        sim.disturbance(env).run()
    };
    Ok(result?)
}

/// The wrench the true rotors produce for the controller's command when the
/// flight computer's mixer assumes nominal `kf`, `km` (see [`run_with_design`]).
struct EffectivenessMismatch<'a> {
    inner: &'a mut dyn Controller,
    /// `(kf/kf_nom, kf/kf_nom, kf/kf_nom, km/km_nom)`; `None` when all are 1.
    scale: Option<[f64; 4]>,
}

impl Controller for EffectivenessMismatch<'_> {
    #[inline]
    fn update(&mut self, t: f64, measured: &StateVec, reference: &StateVec) -> Input {
        let mut u = self.inner.update(t, measured, reference);
        if let Some(scale) = self.scale {
            for (ui, s) in u.iter_mut().zip(scale) {
                *ui *= s;
            }
        }
        u
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn internal_state(&self) -> Option<Vec<f64>> {
        self.inner.internal_state()
    }

    fn set_internal_state(&mut self, state: &[f64]) {
        self.inner.set_internal_state(state);
    }
}

/// The sampled-data check of the scenario's controller on the loop it
/// flies ([`control_loop`]: the hover linearization of its plant, its motor
/// lag and sensor delay, at its control period): `None` for a controller
/// without feedback, `Some(Err(reason))` when the check cannot be made
/// (e.g. a multirate cascade).
pub fn sampled_data_check(s: &Scenario) -> Option<Result<SampledDataCheck, String>> {
    spec_sampled_data_check(&s.controller, &design_context(s), &s.params, loop_path(s))
        .map_err(|e| e.to_string())
        .transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::ControllerSpec;

    #[test]
    fn nominal_design_on_a_drawn_plant() {
        let mut s = crate::scenario::preset("paper-case1").unwrap_or_else(|| unreachable!());
        s.sim.dt = 1e-3;
        s.sim.control_period = 1e-3;
        s.sim.duration = 0.01;
        s.sim.log_every = 1;
        s.controller = ControllerSpec::Hover(Default::default());
        let nominal = s.params;
        s.params.kf *= 1.1;
        s.params.km *= 0.8;
        // the open-loop hover controller commands the nominal m g; the true
        // rotors, spun at the speeds the nominal mixer asks, give 10 % more
        let r = run_with_design(&s, &nominal).unwrap();
        let u = r.trajectory.u[0];
        assert!((u[0] - 1.1 * nominal.hover_thrust()).abs() < 1e-9, "{u}");
        // on matching parameters it is `run`
        s.params = nominal;
        let a = run(&s).unwrap();
        let b = run_with_design(&s, &nominal).unwrap();
        assert_eq!(a.trajectory, b.trajectory);
    }

    /// The check is made on the loop flown: with a 30 ms motor lag the LQI
    /// designed for it is stable and the one designed without it is not;
    /// without a lag it is the 12-state check of the paper's LQR.
    #[test]
    fn the_sampled_data_check_flies_the_scenarios_motor_lag() {
        use crate::analysis::stability::sampled_data_check_12;
        use crate::controllers::lqi::LqiOptions;
        use crate::controllers::lqr::{LqrOptions, design};
        let mut s = crate::scenario::preset("paper-case1").unwrap_or_else(|| unreachable!());
        s.sim.control_period = 2e-3;
        s.sim.dt = 5e-4;
        let lin = crate::model::hover_linearization(&s.params, 0.0);
        let k = design(&s.params, &LqrOptions::default(), 2e-3).unwrap().k;
        let plain = sampled_data_check_12(&lin.a, &lin.b, &k, 2e-3).unwrap();
        s.controller = ControllerSpec::Lqr(LqrOptions::default());
        let check = sampled_data_check(&s).unwrap().unwrap();
        assert_eq!(check, plain);

        s.actuator.motor_time_constant = 0.03;
        let lqi = |tau: f64| {
            ControllerSpec::Lqi(Box::new(LqiOptions {
                motor_time_constant: tau,
                ..LqiOptions::default()
            }))
        };
        s.controller = lqi(0.03);
        let aware = sampled_data_check(&s).unwrap().unwrap();
        s.controller = lqi(0.0);
        let unaware = sampled_data_check(&s).unwrap().unwrap();
        assert!(aware.stable && !unaware.stable, "{aware:?} {unaware:?}");
    }
}
