//! The robustness study (`quadlab robustness`): the paper's controllers —
//! the PID cascade, the continuous LQR and a discrete LQR designed at the
//! control period — on the nonlinear plant with real actuators, in the four
//! example scenarios of `scenarios/` (gust, +30 % mass, noisy sensors,
//! saturating step), and their Monte Carlo sweeps. The report is written by
//! [`crate::report::robustness`].
//!
//! Each example is also flown one factor at a time from a baseline
//! ([`factors`]), so the report can say which factor breaks which
//! controller, and each controller's loops are analysed as flown, without
//! the motor lag and unsampled ([`margins`]), so it can say why. The paper
//! calls LQR "more robust" without testing it; here that claim is judged
//! from the sweeps' Monte Carlo success rates with their 95 % Wilson
//! intervals together with those disk margins ([`verdict`]).

pub mod factors;
pub mod margins;
pub mod verdict;

use std::path::Path;

use rayon::prelude::*;

use crate::analysis::FlightMetrics;
use crate::analysis::stability::SampledDataCheck;
use crate::controllers::ControllerSpec;
use crate::flight::sampled_data_check;
use crate::scenario::presets::ROBUSTNESS_PRESETS;
use crate::scenario::{Scenario, preset};
use crate::sim::SimResult;
use crate::studies::error::StudyError;
use crate::studies::progress::Progress;
use crate::studies::sweep::{
    Finished, MAX_THREADS, RunOptions, Shard, SweepConfig, SweepMeta, finish, run_flights,
};
use factors::{FactorRun, Rate, fly_factors, wilson};
use margins::{ControllerRobustness, all_robustness};
use verdict::{MarginEvidence, RobustnessClaim, judge};

/// The sweep config of each example (`sweeps/<name>.toml`), embedded.
pub const SWEEPS: [(&str, &str); 4] = [
    ("gust", include_str!("../../../../../sweeps/gust.toml")),
    (
        "mass-plus-30",
        include_str!("../../../../../sweeps/mass-plus-30.toml"),
    ),
    (
        "noisy-sensors",
        include_str!("../../../../../sweeps/noisy-sensors.toml"),
    ),
    (
        "saturating-step",
        include_str!("../../../../../sweeps/saturating-step.toml"),
    ),
];

/// One example sweep, flown and finished in its folder.
#[derive(Debug, Clone)]
pub struct RobustnessSweep {
    /// The example's name (`sweeps/<name>.toml`).
    pub name: &'static str,
    /// The folder's metadata.
    pub meta: SweepMeta,
    /// The sorted flights and their per-controller groups.
    pub finished: Finished,
}

/// Everything the robustness study found.
#[derive(Debug, Clone)]
pub struct RobustnessStudy {
    /// The nominal flights, scenario by scenario.
    pub runs: Vec<RobustnessRun>,
    /// The example sweeps.
    pub sweeps: Vec<RobustnessSweep>,
    /// Every example flown from its baseline with one factor at a time.
    pub factors: Vec<FactorRun>,
    /// Every controller's loops in every example scenario.
    pub margins: Vec<ControllerRobustness>,
}

impl RobustnessStudy {
    /// "`a` is more robust than `b`", judged from the pooled Monte Carlo
    /// rates and the margins ([`verdict`]).
    pub fn claim(&self, a: &str, b: &str) -> RobustnessClaim {
        judge(
            a,
            b,
            (pooled_rate(&self.sweeps, a), pooled_rate(&self.sweeps, b)),
            (
                MarginEvidence::of(&self.margins, a),
                MarginEvidence::of(&self.margins, b),
            ),
        )
    }
}

/// The pooled Monte Carlo success rate of `controller` over every example
/// sweep (every level).
pub fn pooled_rate(sweeps: &[RobustnessSweep], controller: &str) -> Rate {
    let (k, n) = sweeps
        .iter()
        .flat_map(|sw| sw.finished.groups.iter())
        .filter(|g| g.controller == controller)
        .fold((0, 0), |(k, n), g| (k + g.successes, n + g.flights));
    wilson(k, n)
}

/// Flies the nominal scenarios and the example sweeps (into
/// `dir/sweeps/<name>`; see [`run_sweeps`]).
pub fn run(dir: &Path, progress: &dyn Progress) -> Result<RobustnessStudy, StudyError> {
    let scenarios = ROBUSTNESS_PRESETS
        .iter()
        .map(|(name, _)| {
            preset(name).ok_or_else(|| {
                crate::validate::FieldError::new("scenario", *name, "is not an embedded preset")
                    .into()
            })
        })
        .collect::<Result<Vec<Scenario>, StudyError>>()?;
    Ok(RobustnessStudy {
        runs: fly_all()?,
        sweeps: run_sweeps(dir, progress)?,
        factors: fly_factors(&scenarios, &CONTROLLERS)?,
        margins: all_robustness(&scenarios, &CONTROLLERS)?,
    })
}

/// Runs the example sweeps into `dir/sweeps/<name>` (a previous result there
/// is replaced) and finishes them (`flights.csv`, `summary.json`).
pub fn run_sweeps(dir: &Path, progress: &dyn Progress) -> Result<Vec<RobustnessSweep>, StudyError> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(MAX_THREADS));
    let mut out = Vec::new();
    for (name, text) in SWEEPS {
        let cfg = SweepConfig::from_toml(text, &format!("sweeps/{name}.toml"), Path::new("."))?;
        let folder = dir.join("sweeps").join(name);
        if folder.exists() {
            std::fs::remove_dir_all(&folder).map_err(|source| StudyError::Io {
                path: folder.display().to_string(),
                source,
            })?;
        }
        let opts = RunOptions {
            shard: Shard::ALL,
            threads,
        };
        let (_, meta) = run_flights(&cfg, &folder, opts, progress)?;
        let finished = finish(&folder, &meta)?;
        out.push(RobustnessSweep {
            name,
            meta,
            finished,
        });
    }
    Ok(out)
}

/// The controllers compared, by registry name.
pub const CONTROLLERS: [&str; 3] = ["pid", "lqr", "dlqr"];

/// One flight of the study.
#[derive(Debug, Clone)]
pub struct RobustnessRun {
    /// The scenario flown (its controller replaced).
    pub scenario: Scenario,
    /// The controller's registry name.
    pub controller: &'static str,
    /// The sampled-data check of the controller at the control period.
    pub sampled_data: Option<SampledDataCheck>,
    /// The flight.
    pub result: SimResult,
    /// Its metrics (true state).
    pub metrics: FlightMetrics,
}

/// Flies every example scenario with every controller, in parallel.
pub fn fly_all() -> Result<Vec<RobustnessRun>, StudyError> {
    let jobs: Vec<(&str, &'static str)> = ROBUSTNESS_PRESETS
        .iter()
        .flat_map(|(name, _)| CONTROLLERS.iter().map(move |c| (*name, *c)))
        .collect();
    jobs.par_iter()
        .map(|&(name, controller)| {
            let mut scenario = preset(name).ok_or_else(|| {
                crate::validate::FieldError::new("scenario", name, "is not an embedded preset")
            })?;
            scenario.controller = ControllerSpec::by_name(controller)?;
            let sampled_data = sampled_data_check(&scenario).and_then(Result::ok);
            let result = crate::flight::run(&scenario)?;
            let metrics = crate::flight::metrics(&scenario, &result);
            Ok(RobustnessRun {
                scenario,
                controller,
                sampled_data,
                result,
                metrics,
            })
        })
        .collect()
}
