//! Flying one sample of a sweep.

use super::config::SweepConfig;
use super::dist::{STREAMS_PER_SAMPLE, perturbed, values};
use super::row::{FlightRow, FlightStatus, N_METRICS, metric_values};
use crate::analysis::headline::headline_states;
use crate::flight::batch::{Engine, fly_batch};
use crate::flight::{RunError, derive_seed, run_with_design};
use crate::scenario::Scenario;
use crate::sim::batch::{LaneLog, LaneRun};
use crate::sim::log::{SAMPLE_BYTES, log_samples};
use crate::sim::{ColumnLog, RunStatus, Trajectory};

/// Most samples the log of a flight whose trajectory is not kept holds
/// (about 53 MB): its metrics need no more than that.
pub const METRICS_LOG_SAMPLES: u64 = 200_000;

/// The log decimation of a flight whose trajectory is not kept: the
/// scenario's `log_every` when its log holds at most
/// [`METRICS_LOG_SAMPLES`] samples (and fits the memory budget), else the
/// smallest multiple of it that fits, so the samples used are a subset of
/// the full log's and the metrics' time resolution becomes
/// `log_every · dt`. Every shipped sweep (5 to 10 s at 1 ms) is below the
/// cap: only flights longer than 200 s at 1 ms with `log_every = 1` are
/// decimated.
pub fn metrics_log_every(s: &Scenario) -> usize {
    let steps = (s.sim.duration / s.sim.dt).round().max(1.0) as u64;
    let fit = s.memory.max_log_bytes / SAMPLE_BYTES;
    let cap = METRICS_LOG_SAMPLES.min(fit).max(3);
    let every = s.sim.log_every.max(1) as u64;
    if log_samples(steps, every) <= cap {
        return s.sim.log_every;
    }
    let needed = steps.div_ceil(cap - 2);
    usize::try_from(needed.div_ceil(every) * every).unwrap_or(usize::MAX)
}

/// Which flight: a sample, a level and a controller (indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FlightKey {
    /// Sample index.
    pub sample: u64,
    /// Level index.
    pub level: usize,
    /// Controller index (config order).
    pub controller: usize,
}

/// The plant of sample `sample` at level `level` (the nominal scenario of
/// controller `controller` with the drawn parameters).
///
/// Each sample also gets its own realization of the base scenario's
/// turbulence and sensor noise: its seed is derived from (master seed, base
/// scenario seed, sample index), the same for every controller and level, so
/// comparisons stay paired.
pub fn drawn_scenario(cfg: &SweepConfig, key: FlightKey) -> Scenario {
    let nominal = cfg.scenario_for(key.controller);
    let factors = cfg
        .file
        .uncertainty
        .factors(cfg.file.seed, key.sample, cfg.levels[key.level]);
    let mut s = perturbed(&nominal, &factors);
    s.seed = derive_seed(cfg.file.seed ^ nominal.seed, key.sample);
    s
}

/// The outcome of one flight: its row, the plant steps it took, and its
/// trajectory when `keep` was asked.
pub struct Flown {
    /// The CSV row.
    pub row: FlightRow,
    /// Plant steps integrated.
    pub steps: u64,
    /// The log, if kept.
    pub trajectory: Option<Trajectory>,
}

/// Flies `key`: the controller designed on the base scenario's
/// `design_params` (its nominal parameters), the
/// plant on the drawn ones. Metrics use the true (drawn) hover thrust.
pub fn fly(cfg: &SweepConfig, key: FlightKey, keep: bool) -> Flown {
    let (s, row) = prepare(cfg, key, keep);
    let result = run_with_design(&s, &cfg.scenario.design_params).map(|result| LaneRun {
        result,
        columns: None,
    });
    flown(&s, row, result, keep).0
}

/// Flies `keys` (those with a sample below `kept` keep their trajectory)
/// by `engine`, batched where it applies: each the [`Flown`] that [`fly`]
/// gives it, in the order of `keys`. A batched flight whose trajectory is
/// not kept logs only the columns of its headline figures ([`ColumnLog`]:
/// the same figures, a smaller log read without gathers); those logs go
/// back to `logs` for the next call, up to one batch of them (so the
/// pool's memory is that of one batch, whatever the number of flights).
pub fn fly_keys(
    cfg: &SweepConfig,
    keys: &[FlightKey],
    kept: u64,
    engine: Engine,
    logs: &mut Vec<ColumnLog>,
) -> Vec<Flown> {
    let (scenarios, rows): (Vec<Scenario>, Vec<FlightRow>) = keys
        .iter()
        .map(|k| prepare(cfg, *k, k.sample < kept))
        .unzip();
    let mut log_for = |i: usize| {
        if keys[i].sample < kept {
            LaneLog::Trajectory(Trajectory::default())
        } else {
            let s = &scenarios[i];
            let mut log = logs.pop().unwrap_or_default();
            log.keep_states(
                headline_states(&s.x0, &s.reference),
                s.params.hover_thrust(),
            );
            LaneLog::Columns(log)
        }
    };
    let results = fly_batch(
        &scenarios,
        &cfg.scenario.design_params,
        engine,
        &mut log_for,
    );
    let mut out = Vec::with_capacity(keys.len());
    for (((s, row), result), key) in scenarios.iter().zip(rows).zip(results).zip(keys) {
        let (f, spare) = flown(s, row, result, key.sample < kept);
        // At most one batch of logs is kept for reuse.
        if logs.len() < engine.lanes().min(keys.len()) {
            logs.extend(spare);
        }
        out.push(f);
    }
    out
}

/// The drawn scenario of `key` (logged at the metrics' rate unless
/// `keep`) and its row before the flight.
fn prepare(cfg: &SweepConfig, key: FlightKey, keep: bool) -> (Scenario, FlightRow) {
    let mut s = drawn_scenario(cfg, key);
    if !keep {
        s.sim.log_every = metrics_log_every(&s);
    }
    let row = FlightRow {
        sample: key.sample,
        level: key.level,
        scale: cfg.levels[key.level],
        seed: cfg.file.seed,
        stream: key.sample * STREAMS_PER_SAMPLE,
        params: values(&s),
        controller: cfg.file.controllers[key.controller].clone(),
        status: FlightStatus::Error,
        diverged_time: None,
        reason: String::new(),
        success: false,
        metrics: [None; N_METRICS],
    };
    (s, row)
}

/// The row of a flight of `s` from its run, and its log: the trajectory in
/// the [`Flown`] when `keep`; the columns, if it logged them, returned for
/// reuse.
fn flown(
    s: &Scenario,
    mut row: FlightRow,
    run: Result<LaneRun, RunError>,
    keep: bool,
) -> (Flown, Option<ColumnLog>) {
    match run {
        Err(e) => {
            row.reason = e.to_string();
            let f = Flown {
                row,
                steps: 0,
                trajectory: None,
            };
            (f, None)
        }
        Ok(LaneRun { result, columns }) => {
            let steps = (result.final_time / s.sim.dt).round() as u64;
            match &result.status {
                RunStatus::Completed => {
                    let h = match &columns {
                        Some(log) => crate::flight::headline(s, log, &result),
                        None => crate::flight::headline(s, &result.trajectory, &result),
                    };
                    row.status = FlightStatus::Completed;
                    row.metrics = metric_values(&h);
                    row.success = h.success;
                }
                RunStatus::Diverged { time, reason } => {
                    row.status = FlightStatus::Diverged;
                    row.diverged_time = Some(*time);
                    row.reason = reason.to_string();
                }
            }
            let f = Flown {
                row,
                steps,
                trajectory: keep.then_some(result.trajectory),
            };
            (f, columns)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_flights_not_kept_log_at_most_the_cap() {
        let mut s = crate::scenario::preset("paper-case1").unwrap_or_else(|| unreachable!());
        s.sim.dt = 1e-3;
        s.sim.log_every = 1;
        s.sim.duration = 5.0;
        assert_eq!(metrics_log_every(&s), 1);
        s.sim.duration = 1e7;
        s.sim.log_every = 7;
        let every = metrics_log_every(&s);
        assert_eq!(every % 7, 0);
        assert!(log_samples(1e10 as u64, every as u64) <= METRICS_LOG_SAMPLES);
        assert!(log_samples(1e10 as u64, (every - 7) as u64) > METRICS_LOG_SAMPLES);
    }
}
