//! Flying many scenarios at once: the batched engine ([`simulate_lanes`])
//! where it applies, chosen at run time for the instruction set the CPU
//! has, else the scalar engine flight by flight. Either way each flight's
//! result is the one [`run_with_design`] gives it, to the bit.
//!
//! A batch is one plant kind, timing, reference, initial state and
//! controller design (a sweep's flights of one controller); each lane
//! brings its own plant parameters, rotors (limits, motor lag), sensor and
//! disturbance realizations (seeded from its scenario as [`run_with_design`]
//! seeds them) and the effectiveness mismatch of its drawn `kf`, `km`.
//! What falls back to the scalar engine: the `nonlinear-euler` plant (its
//! singularity check is per step), scenarios that differ in more than
//! that, a linear plant whose lanes have zeros in different places, and
//! every flight when the CPU has neither AVX2 nor AVX-512 (or is not
//! x86-64). Within a batch, controllers without a lane-wise implementation
//! fly as one scalar controller per lane (`controllers::lanes`).

use super::run::{RunError, derive_seed, run_with_design};
use crate::controllers::DesignContext;
use crate::controllers::lanes::{LaneControllers, lane_controller};
use crate::disturbances::Environment;
use crate::model::lanes::Lanes;
use crate::model::{Actuator, QuadParams, StateVec};
use crate::plants::{LinearLanes, PlantKind, QuaternionLanes};
use crate::scenario::Scenario;
use crate::sensors::NoisySensor;
use crate::sim::batch::{Lane, LaneController, LaneLog, LaneRun, simulate_lanes};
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
    /// else scalar. AVX2 first because it measured faster than AVX-512 on
    /// the one AVX-512 machine we had (docs/PERFORMANCE.md, target 2: 8
    /// lanes did the same work per flight, at a lower clock); `--engine
    /// avx512` still runs it.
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
        && a.reference == b.reference
        && a.x0 == b.x0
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
        reference: &StateVec,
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
/// flight the scalar engine flies logs its full trajectory.
pub fn fly_batch(
    scenarios: &[Scenario],
    nominal: &QuadParams,
    engine: Engine,
    log_for: &mut dyn FnMut(usize) -> LaneLog,
) -> Vec<Result<LaneRun, RunError>> {
    let scalar = |s: &Scenario| {
        run_with_design(s, nominal).map(|result| LaneRun {
            result,
            columns: None,
        })
    };
    let mut out: Vec<Option<Result<LaneRun, RunError>>> = std::iter::repeat_with(|| None)
        .take(scenarios.len())
        .collect();
    let lanes = engine.lanes();
    // Classes of scenarios that can share a batch, in order of appearance.
    let mut classes: Vec<Vec<usize>> = Vec::new();
    for (i, s) in scenarios.iter().enumerate() {
        let checked = s
            .check_timing_and_sensor()
            .and_then(|()| s.check_memory(s.sim.log_every));
        let batchable = engine.available()
            && lanes > 1
            && checked.is_ok()
            && matches!(s.plant, PlantKind::Nonlinear | PlantKind::Linear);
        if !batchable {
            out[i] = Some(scalar(s));
            continue;
        }
        match classes.iter_mut().find(|c| same_batch(&scenarios[c[0]], s)) {
            Some(c) => c.push(i),
            None => classes.push(vec![i]),
        }
    }
    for chunk in classes.iter().flat_map(|c| c.chunks(lanes)) {
        let group: Vec<&Scenario> = chunk.iter().map(|&i| &scenarios[i]).collect();
        let logs: Vec<LaneLog> = chunk.iter().map(|&i| log_for(i)).collect();
        match fly_lanes(engine, &group, nominal, logs) {
            Some(Ok(results)) => {
                for (&i, r) in chunk.iter().zip(results) {
                    out[i] = Some(Ok(r));
                }
            }
            Some(Err(e)) => {
                for &i in chunk {
                    out[i] = Some(Err(e.clone()));
                }
            }
            None => {
                for &i in chunk {
                    out[i] = Some(scalar(&scenarios[i]));
                }
            }
        }
    }
    out.into_iter()
        .map(|r| r.unwrap_or_else(|| unreachable!("every flight is flown")))
        .collect()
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
    let flown = match first.plant {
        PlantKind::Nonlinear => simulate_lanes(
            &QuaternionLanes::new(&params),
            &mut controller,
            &first.reference,
            lanes,
            &first.sim,
        ),
        PlantKind::Linear => match LinearLanes::new(&params) {
            Some(plant) => {
                simulate_lanes(&plant, &mut controller, &first.reference, lanes, &first.sim)
            }
            None => return None,
        },
        PlantKind::NonlinearEuler => return None,
    };
    Some(
        flown
            .map(|r| r.into_iter().take(n).collect())
            .map_err(RunError::from),
    )
}
