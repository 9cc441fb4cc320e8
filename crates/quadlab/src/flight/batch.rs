//! Flying many scenarios at once: the batched engine ([`simulate_lanes`])
//! where it applies, chosen at run time for the instruction set the CPU
//! has, else the scalar engine flight by flight. Either way each flight's
//! result is the one [`run_with_design`] gives it, to the bit.
//!
//! A batch is one plant kind, timing and controller design (a sweep's
//! flights of one controller; the paper's flights of one controller on one
//! plant: its cases, their twins and their flights with rotor limits);
//! each lane brings its own reference, initial state, plant parameters,
//! rotors (limits, motor lag), sensor and disturbance realizations (seeded
//! from its scenario as [`run_with_design`] seeds them) and the
//! effectiveness mismatch of its drawn `kf`, `km`. A flight left alone in
//! the last batch of its kind flies on the scalar engine (a batch costs
//! nearly as much with one lane used as with all).
//! What falls back to the scalar engine: scenarios that differ in more
//! than that, a linear plant whose lanes have zeros in different places, and
//! every flight when the CPU has neither AVX2 nor AVX-512 (or is not
//! x86-64). Within a batch, controllers without a lane-wise implementation
//! fly as one scalar controller per lane (`controllers::lanes`).

use rayon::prelude::*;

use super::run::{RunError, derive_seed, run_with_design};
use crate::controllers::DesignContext;
use crate::controllers::lanes::{LaneControllers, lane_controller};
use crate::disturbances::Environment;
use crate::model::lanes::Lanes;
use crate::model::{Actuator, QuadParams, StateVec};
use crate::plants::{EulerLanes, LinearLanes, PlantKind, QuaternionLanes};
use crate::scenario::Scenario;
use crate::sensors::NoisySensor;
use crate::sim::Setpoints;
use crate::sim::batch::{Lane, LaneController, LaneLog, LaneReference, LaneRun, simulate_lanes};
use crate::sim::{ColumnLog, PerfectSensor, Sensor};

/// Which engine flies a batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// One flight at a time (`sim::engine`).
    Scalar,
    /// 4 lanes of AVX2.
    Avx2,
    /// 8 lanes of AVX-512.
    Avx512,
}

impl Engine {
    /// The engine `auto` picks: AVX2 where the CPU has it, else AVX-512,
    /// else scalar. AVX2 first because AVX-512 did not measure faster
    /// across the board on either AVX-512 machine we had
    /// (docs/PERFORMANCE.md): on an Intel Xeon 8 lanes did the same work
    /// per flight, at a lower clock; on AMD Zen 5 they are 5–12 % faster
    /// in nonlinear sweeps but slower on linear-plant batches and in
    /// `quadlab paper`. `--engine avx512` still runs it.
    pub fn detect() -> Self {
        [Self::Avx2, Self::Avx512]
            .into_iter()
            .find(|e| e.available())
            .unwrap_or(Self::Scalar)
    }

    /// Whether this CPU can run it.
    pub fn available(self) -> bool {
        match self {
            Self::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The name `--engine` takes (`auto` is [`Engine::detect`]).
    pub fn name(self) -> &'static str {
        match self {
            Self::Scalar => "scalar",
            Self::Avx2 => "avx2",
            Self::Avx512 => "avx512",
        }
    }

    /// The engine called `name` (`auto`, `scalar`, `avx2`, `avx512`),
    /// refused (the message names what is allowed) when this CPU cannot
    /// run it.
    pub fn from_name(name: &str) -> Result<Self, String> {
        let all = [Self::Scalar, Self::Avx2, Self::Avx512];
        let allowed = || {
            let names: Vec<&str> = all
                .iter()
                .filter(|e| e.available())
                .map(|e| e.name())
                .collect();
            format!("allowed on this CPU: auto, {}", names.join(", "))
        };
        if name == "auto" {
            return Ok(Self::detect());
        }
        match all.into_iter().find(|e| e.name() == name) {
            Some(e) if e.available() => Ok(e),
            Some(_) => Err(format!(
                "--engine {name}: this CPU lacks that instruction set; {}",
                allowed()
            )),
            None => Err(format!("--engine {name}: {}", allowed())),
        }
    }

    /// Flights per batch.
    pub fn lanes(self) -> usize {
        match self {
            Self::Scalar => 1,
            Self::Avx2 => 4,
            Self::Avx512 => 8,
        }
    }
}

/// Whether `a` and `b` can share a batch: everything but what a lane
/// carries is the same.
fn same_batch(a: &Scenario, b: &Scenario) -> bool {
    a.plant == b.plant
        && a.sim == b.sim
        && a.controller == b.controller
        && a.sensor.is_perfect() == b.sensor.is_perfect()
}

/// A perfect or a noisy sensor, per lane.
enum LaneSensor {
    Perfect(PerfectSensor),
    Noisy(Box<NoisySensor>),
}

impl Sensor for LaneSensor {
    #[inline]
    fn measure(&mut self, t: f64, truth: &StateVec) -> StateVec {
        match self {
            Self::Perfect(s) => s.measure(t, truth),
            Self::Noisy(s) => s.measure(t, truth),
        }
    }

    fn is_perfect(&self) -> bool {
        matches!(self, Self::Perfect(_))
    }
}

/// Scales each lane's command by its rotors' true over nominal
/// effectiveness `(kf, kf, kf, km)` ratios (`flight::run`'s mismatch; a
/// factor of exactly one changes no bit).
struct Mismatch<'a, const L: usize> {
    inner: &'a mut LaneControllers<L>,
    scale: [Lanes<L>; 4],
}

impl<const L: usize> LaneController<L> for Mismatch<'_, L> {
    #[inline(always)]
    fn update(
        &mut self,
        t: f64,
        measured: &[Lanes<L>; 12],
        reference: &LaneReference<L>,
        active: [bool; L],
    ) -> [Lanes<L>; 4] {
        let mut u = self.inner.update(t, measured, reference, active);
        for (ui, s) in u.iter_mut().zip(&self.scale) {
            *ui = *ui * *s;
        }
        u
    }
}

/// Flies each of `scenarios` with its controller designed on `nominal`,
/// batched by `engine` where it applies; results in the order of
/// `scenarios`, each as [`run_with_design`] returns it. A batched flight
/// fills the log `log_for(i)` gives for scenario `i` (a full trajectory,
/// or only the headline's columns; pass one with memory to reuse); a
/// flight the scalar engine flies logs its full trajectory. The batches
/// and the flights flown alone are parallel rayon tasks (each result is
/// the same whatever the scheduling).
pub fn fly_batch(
    scenarios: &[Scenario],
    nominal: &QuadParams,
    engine: Engine,
    log_for: &mut dyn FnMut(usize) -> LaneLog,
) -> Vec<Result<LaneRun, RunError>> {
    let lanes = engine.lanes();
    // The flights flown alone, and the classes of scenarios that can share
    // a batch, in order of appearance.
    let mut alone: Vec<usize> = Vec::new();
    let mut classes: Vec<Vec<usize>> = Vec::new();
    for (i, s) in scenarios.iter().enumerate() {
        let checked = s
            .check_timing_and_sensor()
            .and_then(|()| s.check_memory(s.sim.log_every));
        let batchable = engine.available() && lanes > 1 && checked.is_ok();
        if !batchable {
            alone.push(i);
            continue;
        }
        match classes.iter_mut().find(|c| same_batch(&scenarios[c[0]], s)) {
            Some(c) => c.push(i),
            None => classes.push(vec![i]),
        }
    }
    let mut units: Vec<Unit> = Vec::new();
    for chunk in classes.iter().flat_map(|c| c.chunks(lanes)) {
        match chunk {
            [i] => alone.push(*i),
            _ => units.push(Unit::Batch(
                chunk.to_vec(),
                chunk.iter().map(|&i| log_for(i)).collect(),
            )),
        }
    }
    units.extend(alone.into_iter().map(Unit::Alone));
    let flown: Vec<Vec<(usize, Result<LaneRun, RunError>)>> = units
        .into_par_iter()
        .map(|unit| fly_unit(scenarios, nominal, engine, unit))
        .collect();
    let mut out: Vec<Option<Result<LaneRun, RunError>>> = std::iter::repeat_with(|| None)
        .take(scenarios.len())
        .collect();
    for (i, r) in flown.into_iter().flatten() {
        out[i] = Some(r);
    }
    out.into_iter()
        .map(|r| r.unwrap_or_else(|| unreachable!("every flight is flown")))
        .collect()
}

/// A task of [`fly_batch`]: flights of `scenarios` by index.
enum Unit {
    /// One flight on the scalar engine.
    Alone(usize),
    /// A batch of compatible flights, each with the log it fills.
    Batch(Vec<usize>, Vec<LaneLog>),
}

/// The flights of `unit`, each with its index: a batch on `engine` (the
/// scalar engine after all if the batch does not apply), or the one flight
/// alone on the scalar engine.
fn fly_unit(
    scenarios: &[Scenario],
    nominal: &QuadParams,
    engine: Engine,
    unit: Unit,
) -> Vec<(usize, Result<LaneRun, RunError>)> {
    let scalar = |i: usize| {
        let run = run_with_design(&scenarios[i], nominal).map(|result| LaneRun {
            result,
            columns: None,
        });
        (i, run)
    };
    let (chunk, logs) = match unit {
        Unit::Alone(i) => return vec![scalar(i)],
        Unit::Batch(chunk, logs) => (chunk, logs),
    };
    let group: Vec<&Scenario> = chunk.iter().map(|&i| &scenarios[i]).collect();
    match fly_lanes(engine, &group, nominal, logs) {
        Some(Ok(results)) => chunk.into_iter().zip(results.into_iter().map(Ok)).collect(),
        Some(Err(e)) => chunk.iter().map(|&i| (i, Err(e.clone()))).collect(),
        None => chunk.iter().map(|&i| scalar(i)).collect(),
    }
}

/// One batch of at most `engine.lanes()` compatible scenarios on `engine`,
/// each filling its log of `logs` (unused lanes hold a copy of the last
/// flight, stopped before the first step, and are dropped); `None`
/// when the batched engine does not apply after all (a linear plant whose
/// lanes' zeros differ).
fn fly_lanes(
    engine: Engine,
    group: &[&Scenario],
    nominal: &QuadParams,
    logs: Vec<LaneLog>,
) -> Option<Result<Vec<LaneRun>, RunError>> {
    match engine {
        // SAFETY: `fly_batch` batches only when `engine.available()`,
        // i.e. the CPU has the instruction set these functions are
        // compiled for.
        #[cfg(target_arch = "x86_64")]
        Engine::Avx512 => unsafe { fly_avx512(group, nominal, logs) },
        #[cfg(target_arch = "x86_64")]
        Engine::Avx2 => unsafe { fly_avx2(group, nominal, logs) },
        _ => None,
    }
}

/// [`fly_group`] with 8 lanes, compiled for AVX-512.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn fly_avx512(
    group: &[&Scenario],
    nominal: &QuadParams,
    logs: Vec<LaneLog>,
) -> Option<Result<Vec<LaneRun>, RunError>> {
    fly_group::<8>(group, nominal, logs)
}

/// [`fly_group`] with 4 lanes, compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn fly_avx2(
    group: &[&Scenario],
    nominal: &QuadParams,
    logs: Vec<LaneLog>,
) -> Option<Result<Vec<LaneRun>, RunError>> {
    fly_group::<4>(group, nominal, logs)
}

/// Builds and flies one batch of `L` lanes (inlined, so it is compiled for
/// the caller's instruction set).
#[inline(always)]
fn fly_group<const L: usize>(
    group: &[&Scenario],
    nominal: &QuadParams,
    logs: Vec<LaneLog>,
) -> Option<Result<Vec<LaneRun>, RunError>> {
    let n = group.len();
    let lane_of = |l: usize| group[l.min(n - 1)];
    let first = group[0];
    let ctx = DesignContext {
        params: *nominal,
        control_period: first.sim.control_period,
    };
    let mut inner = match lane_controller::<L>(&first.controller, &ctx) {
        Ok(c) => c,
        Err(e) => return Some(Err(e.into())),
    };
    let scale = |k: usize| {
        Lanes::from_fn(|l| {
            let p = &lane_of(l).params;
            if k < 3 {
                p.kf / nominal.kf
            } else {
                p.km / nominal.km
            }
        })
    };
    let mut controller = Mismatch {
        inner: &mut inner,
        scale: std::array::from_fn(scale),
    };
    let mut logs = logs.into_iter();
    let lanes: [Lane<LaneSensor, Environment>; L] = std::array::from_fn(|l| {
        let s = lane_of(l);
        let sensor = if s.sensor.is_perfect() {
            LaneSensor::Perfect(PerfectSensor)
        } else {
            let seed = derive_seed(s.seed, 1);
            LaneSensor::Noisy(Box::new(NoisySensor::new(
                &s.sensor,
                s.sim.control_period,
                seed,
            )))
        };
        Lane {
            actuator: Actuator::new(&s.params, &s.actuator),
            sensor,
            disturbance: (!s.disturbance.flies_as_calm())
                .then(|| Environment::new(&s.disturbance, s.sim.dt, derive_seed(s.seed, 0))),
            x0: s.x0,
            log: logs
                .next()
                .unwrap_or_else(|| LaneLog::Columns(ColumnLog::default())),
            used: l < n,
        }
    });
    let params: [QuadParams; L] = std::array::from_fn(|l| lane_of(l).params);
    // Lanes with the first lane's reference pass that one object, so the
    // engine evaluates it once for all of them.
    let references: [&Setpoints; L] = std::array::from_fn(|l| {
        let r = &lane_of(l).reference;
        if *r == first.reference {
            &first.reference
        } else {
            r
        }
    });
    let flown = match first.plant {
        PlantKind::Nonlinear => simulate_lanes(
            &QuaternionLanes::new(&params),
            &mut controller,
            references,
            lanes,
            &first.sim,
        ),
        PlantKind::Linear => match LinearLanes::new(&params) {
            Some(plant) => simulate_lanes(&plant, &mut controller, references, lanes, &first.sim),
            None => return None,
        },
        PlantKind::NonlinearEuler => {
            let max_pitch = first.sim.bounds.max_pitch_deg.to_radians();
            simulate_lanes(
                &EulerLanes::new(&params, max_pitch),
                &mut controller,
                references,
                lanes,
                &first.sim,
            )
        }
    };
    Some(
        flown
            .map(|r| r.into_iter().take(n).collect())
            .map_err(RunError::from),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::ControllerSpec;
    use crate::flight::run;
    use crate::flight::twin::twin;
    use crate::scenario::preset;
    use crate::sim::Trajectory;

    /// Flies `flights` in batches on every engine this CPU has and asserts
    /// that each gives its result alone to the bit (`what` names them in a
    /// failure); returns the results alone, as `Debug` text.
    fn batched_is_alone(flights: &[Scenario], what: &str) -> Vec<String> {
        let alone: Vec<String> = flights
            .iter()
            .map(|f| format!("{:?}", run(f).unwrap()))
            .collect();
        let nominal = flights[0].design_params;
        for engine in [Engine::Avx2, Engine::Avx512]
            .into_iter()
            .filter(|e| e.available())
        {
            let mut log_for = |_| LaneLog::Trajectory(Trajectory::default());
            let batch = fly_batch(flights, &nominal, engine, &mut log_for);
            for (i, (b, a)) in batch.into_iter().zip(&alone).enumerate() {
                let b = b.unwrap();
                assert!(b.columns.is_none());
                assert!(
                    format!("{:?}", b.result) == *a,
                    "{what} flight {i} on {engine:?}"
                );
            }
        }
        alone
    }

    /// The paper's flights of one controller on one plant in batches: its
    /// three cases (each its own reference and start), each with its twin
    /// from an offset start and its flight with rotor limits (the limited
    /// lanes desaturating many of their commands). Each gives the scalar
    /// engine's result to the bit, on every engine this CPU has, with the
    /// lanes of a batch from different cases; on the Euler-angle plant
    /// too, where case 2's LQR flights stop at the pitch singularity.
    #[test]
    fn a_batch_of_different_cases_starts_and_rotor_limits_is_each_flight_alone() {
        let (mut clamped, mut singular) = (0, 0);
        for plant in [
            PlantKind::Nonlinear,
            PlantKind::Linear,
            PlantKind::NonlinearEuler,
        ] {
            for controller in ["pid", "lqr"] {
                let mut flights = Vec::new();
                for case in ["paper-case1", "paper-case2", "paper-case3"] {
                    let mut s = preset(case).unwrap_or_else(|| unreachable!());
                    s.plant = plant;
                    s.controller = ControllerSpec::by_name(controller).unwrap();
                    // The paper's 20 µs step, the first 0.4 s.
                    s.sim.duration = 0.4;
                    s.sim.log_every = 7;
                    let mut limited = s.clone();
                    limited.actuator.limits = true;
                    flights.extend([s.clone(), twin(&s), limited]);
                }
                let alone = batched_is_alone(&flights, &format!("{plant:?} {controller}"));
                for f in flights.iter().skip(2).step_by(3) {
                    clamped += run(f).unwrap().saturated_updates;
                }
                singular += alone
                    .iter()
                    .filter(|a| a.contains("PitchSingularity"))
                    .count();
            }
        }
        assert!(clamped > 100, "{clamped} clamped updates");
        assert!(
            singular >= 2,
            "{singular} flights stopped at the singularity"
        );
    }

    /// Lanes that stop mid-flight at a control update (the reference steps
    /// to 1e308 m: the PID's output is not finite, the LQR's rotor speeds
    /// are not), each at its own time, beside lanes
    /// that fly on: each stopped lane keeps the state it stopped in, its
    /// time and its reason, and the others are unchanged, as each flight
    /// alone gives them (a stopped lane flies on from rest, its results
    /// discarded).
    #[test]
    fn a_lane_stopped_at_its_update_keeps_its_state_beside_lanes_that_fly_on() {
        use crate::sim::reference::{ChannelProfile, RefChannel};
        let mut stopped = 0;
        for controller in ["pid", "lqr"] {
            let mut flights = Vec::new();
            for (i, case) in ["paper-case1", "paper-case2", "paper-case3"]
                .iter()
                .enumerate()
            {
                let mut s = preset(case).unwrap_or_else(|| unreachable!());
                s.controller = ControllerSpec::by_name(controller).unwrap();
                s.sim.duration = 0.2;
                s.sim.log_every = 7;
                let mut far = s.clone();
                far.reference = far.reference.with(
                    RefChannel::Z,
                    ChannelProfile::Step {
                        value: 1e308,
                        time: 0.01 * (i + 1) as f64 + 1e-3,
                        initial: 0.45,
                    },
                );
                flights.extend([s, far]);
            }
            let alone = batched_is_alone(&flights, controller);
            stopped += alone.iter().filter(|a| a.contains("NonFinite")).count();
        }
        assert_eq!(stopped, 6, "flights stopped at a control update");
    }
}
