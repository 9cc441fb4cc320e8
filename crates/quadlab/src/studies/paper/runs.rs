//! The run matrix: the three paper cases × the two plants × the controller
//! variants (the PID cascade, LQR with the tracking law, LQR with the
//! paper-faithful reference injection), flown in parallel, each with its
//! twin from a rounding-level offset of the start
//! ([`crate::flight::twin`]) and once more with the rotor limits
//! of a real vehicle (rotor speeds in `[ω_min, ω_max]`, ω_max from the
//! thrust-to-weight ratio); and case 2 on the paper's Euler-angle rigid
//! body. The flights of one controller on one plant share their plant,
//! controller and timing, so they fill the lanes of the batched engine
//! ([`crate::flight::batch`]) where it applies, with the scalar engine's
//! bits.

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::FlightMetrics;
use crate::controllers::ControllerSpec;
use crate::controllers::lqr::{LqrOptions, ReferenceLaw};
use crate::flight::batch::{Engine, fly_batch};
use crate::flight::twin::{sensitivity, twin};
use crate::flight::{RunError, Sensitivity};
use crate::model::QuadParams;
use crate::plants::PlantKind;
use crate::scenario::{Scenario, preset};
use crate::sim::batch::LaneLog;
use crate::sim::{SimResult, Trajectory};

/// A controller variant of the comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// The six-loop cascade with Table II's gains (signs corrected).
    Pid,
    /// LQR, eqs. (25)–(26), tracking law `U = U_hover − K (x − x_ref)`.
    Lqr,
    /// LQR with the paper-faithful injection `U = U_hover + r − K x`.
    LqrInjection,
}

/// Every variant, in report order.
pub const VARIANTS: [Variant; 3] = [Variant::Pid, Variant::Lqr, Variant::LqrInjection];
/// Both plants, in report order.
pub const PLANTS: [PlantKind; 2] = [PlantKind::Linear, PlantKind::Nonlinear];
/// The case presets, in order.
pub const CASES: [&str; 3] = ["paper-case1", "paper-case2", "paper-case3"];

impl Variant {
    /// File-name part, e.g. `lqr-injection`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pid => "pid",
            Self::Lqr => "lqr",
            Self::LqrInjection => "lqr-injection",
        }
    }

    /// Human label.
    pub fn label(self) -> &'static str {
        match self {
            Self::Pid => "PID",
            Self::Lqr => "LQR (tracking)",
            Self::LqrInjection => "LQR (paper injection)",
        }
    }

    /// The controller it flies.
    pub fn spec(self) -> ControllerSpec {
        match self {
            Self::Pid => ControllerSpec::Pid(Box::default()),
            Self::Lqr => ControllerSpec::Lqr(LqrOptions::default()),
            Self::LqrInjection => ControllerSpec::Lqr(LqrOptions {
                law: ReferenceLaw::PaperInjection,
                ..LqrOptions::default()
            }),
        }
    }
}

/// A flight and its metrics.
#[derive(Debug, Clone)]
pub struct Flight {
    /// The result.
    pub result: SimResult,
    /// Its metrics.
    pub metrics: FlightMetrics,
}

fn metrics(sc: &Scenario, result: &SimResult) -> FlightMetrics {
    crate::flight::metrics(sc, result)
}

/// One flight of the matrix.
#[derive(Debug, Clone)]
pub struct PaperRun {
    /// Case number 1..=3.
    pub case: usize,
    /// The plant.
    pub plant: PlantKind,
    /// The controller variant.
    pub variant: Variant,
    /// The scenario flown.
    pub scenario: Scenario,
    /// The result.
    pub result: SimResult,
    /// Its metrics.
    pub metrics: FlightMetrics,
    /// How much of it survives a rounding-level change of the start.
    pub sensitivity: Sensitivity,
    /// The same flight with rotor limits on.
    pub with_limits: Flight,
}

impl PaperRun {
    /// `<plant>-<variant>`, the CSV file stem.
    pub fn stem(&self) -> String {
        format!("{}-{}", self.plant.name(), self.variant.name())
    }
}

/// The scenario `sc` with the vehicle's rotor limits on.
fn limited(sc: &Scenario) -> Scenario {
    let mut s = sc.clone();
    s.actuator.limits = true;
    s
}

/// The scenario of case `case` (1..=3) for `plant` and `variant`.
pub fn scenario(case: usize, plant: PlantKind, variant: Variant) -> Option<Scenario> {
    let mut s = preset(CASES.get(case.checked_sub(1)?)?)?;
    s.plant = plant;
    s.controller = variant.spec();
    Some(s)
}

/// Flies the runs `jobs` on `engine`, in their order: each run's flight,
/// its twin and its flight with rotor limits, all of them in one call of
/// [`fly_batch`] (so the flights of one controller on one plant fill the
/// engine's lanes whatever their case, and the batches run in parallel),
/// each logging its full trajectory.
fn fly_runs(
    jobs: &[(usize, PlantKind, Variant)],
    engine: Engine,
) -> Result<Vec<PaperRun>, RunError> {
    let runs: Vec<Scenario> = jobs
        .iter()
        .map(|&(case, plant, variant)| {
            scenario(case, plant, variant).expect("the paper presets exist")
        })
        .collect();
    let flights: Vec<Scenario> = runs
        .iter()
        .flat_map(|sc| [sc.clone(), twin(sc), limited(sc)])
        .collect();
    // Every paper preset's controller is designed on Table I.
    let nominal = QuadParams::default();
    debug_assert!(flights.iter().all(|f| f.design_params == nominal));
    let mut log_for = |_| LaneLog::Trajectory(Trajectory::default());
    let mut flown = fly_batch(&flights, &nominal, engine, &mut log_for)
        .into_iter()
        .map(|r| r.map(|run| run.result));
    let mut next = || {
        flown
            .next()
            .unwrap_or_else(|| unreachable!("three flights a run"))
    };
    let flown: Vec<_> = jobs
        .iter()
        .zip(runs)
        .zip(flights.chunks(3))
        .map(|((job, sc), three)| (*job, sc, &three[2], [next(), next(), next()]))
        .collect();
    // The runs' metrics and sensitivities are rayon tasks too; the first
    // error in the runs' order is the one returned.
    let built: Vec<Result<PaperRun, RunError>> = flown
        .into_par_iter()
        .map(
            |((case, plant, variant), sc, limited_sc, [result, twin, with_limits])| {
                let (result, twin, with_limits) = (result?, twin?, with_limits?);
                Ok(PaperRun {
                    case,
                    plant,
                    variant,
                    metrics: metrics(&sc, &result),
                    sensitivity: sensitivity(&result, &twin),
                    with_limits: Flight {
                        metrics: metrics(limited_sc, &with_limits),
                        result: with_limits,
                    },
                    scenario: sc,
                    result,
                })
            },
        )
        .collect();
    built.into_iter().collect()
}

/// Flies the whole matrix, in report order, and case 2 on the Euler-angle
/// rigid body (`nonlinear-euler`) for every variant, on `engine`: all of
/// their flights are the tasks of one [`fly_batch`] call.
pub fn fly_all(engine: Engine) -> Result<(Vec<PaperRun>, Vec<PaperRun>), RunError> {
    let matrix = (1..=CASES.len()).flat_map(|c| {
        PLANTS
            .iter()
            .flat_map(move |p| VARIANTS.iter().map(move |v| (c, *p, *v)))
    });
    let euler = VARIANTS.map(|v| (2, PlantKind::NonlinearEuler, v));
    let jobs: Vec<(usize, PlantKind, Variant)> = matrix.chain(euler).collect();
    let mut runs = fly_runs(&jobs, engine)?;
    let euler_case2 = runs.split_off(runs.len() - euler.len());
    Ok((runs, euler_case2))
}
