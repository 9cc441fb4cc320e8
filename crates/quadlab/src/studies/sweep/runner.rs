//! Running a sweep: samples × levels × controllers in parallel on a local
//! rayon pool, rows streamed to one writer thread, then sorted and
//! summarized (see [`super::output`] for the determinism and resume design).

use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::SweepError;
use super::config::SweepConfig;
use super::dist::values;
use super::flight::{FlightKey, fly_keys};
use super::output::{
    ControllerDesign, FolderLock, PARTIAL, Shard, SweepMeta, TRAJECTORIES, check_folder, io_err,
    prepare_partial, write_meta,
};
use crate::controllers::DesignContext;
use crate::flight::batch::Engine;
use crate::flight::sampled_data_check;
use crate::flight::trajectory_csv;
use crate::studies::progress::Progress;
use quadlab_render::atomic::write_atomic;

/// How to run.
#[derive(Debug, Clone, Copy)]
pub struct RunOptions {
    /// Which samples.
    pub shard: Shard,
    /// Worker threads.
    pub threads: usize,
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunReport {
    /// Flights flown now.
    pub flown: u64,
    /// Flights found done and skipped.
    pub resumed: u64,
    /// Plant steps integrated by the flights flown now.
    pub steps: u64,
}

/// Designs every controller on the nominal parameters (refusing one that
/// cannot be designed) and records its sampled-data check.
pub fn designs(cfg: &SweepConfig) -> Result<Vec<ControllerDesign>, SweepError> {
    let mut out = Vec::new();
    for (c, (spec, name)) in cfg
        .controllers
        .iter()
        .zip(&cfg.file.controllers)
        .enumerate()
    {
        let s = cfg.scenario_for(c);
        let ctx = DesignContext {
            params: s.params,
            control_period: s.sim.control_period,
        };
        spec.build(&ctx).map_err(|e| {
            SweepError::Input(format!(
                "controllers[{c}] = {name}: cannot be designed on the nominal parameters: {e}"
            ))
        })?;
        let (sampled_data, sampled_data_unavailable) = match sampled_data_check(&s) {
            None => (None, None),
            Some(Ok(c)) => (Some(c), None),
            Some(Err(e)) => (None, Some(e)),
        };
        out.push(ControllerDesign {
            name: name.clone(),
            sampled_data,
            sampled_data_unavailable,
        });
    }
    Ok(out)
}

/// The `sweep.json` of `cfg` run as `shard` (`None`: whole or merged).
pub fn meta(cfg: &SweepConfig, shard: Option<Shard>) -> Result<SweepMeta, SweepError> {
    Ok(SweepMeta {
        config_hash: cfg.hash.clone(),
        shard,
        quadlab_version: env!("CARGO_PKG_VERSION").to_string(),
        config: cfg.file.clone(),
        levels: cfg.levels.clone(),
        nominal: values(&cfg.scenario),
        plant: cfg.scenario.plant.name().to_string(),
        dt: cfg.scenario.sim.dt,
        control_period: cfg.scenario.sim.control_period,
        duration: cfg.scenario.sim.duration,
        controllers: designs(cfg)?,
    })
}

/// Largest `--threads`: more workers than this only add stacks and
/// scheduling (a sweep is CPU-bound), so it is refused as bad input.
pub const MAX_THREADS: usize = 1024;

/// Every flight of `shard`, in key order, generated as it is consumed (a
/// sweep of `samples = 1e8` never holds its keys).
pub fn shard_keys(cfg: &SweepConfig, shard: Shard) -> impl Iterator<Item = FlightKey> + Send {
    let (levels, controllers) = (cfg.levels.len(), cfg.controllers.len());
    (shard.index..cfg.file.samples)
        .step_by(usize::try_from(shard.count).unwrap_or(usize::MAX))
        .flat_map(move |sample| {
            (0..levels).flat_map(move |level| {
                (0..controllers).map(move |controller| FlightKey {
                    sample,
                    level,
                    controller,
                })
            })
        })
}

/// How many flights `shard` has.
pub fn shard_flights(cfg: &SweepConfig, shard: Shard) -> u64 {
    let samples = cfg
        .file
        .samples
        .saturating_sub(shard.index)
        .div_ceil(shard.count);
    samples * (cfg.levels.len() * cfg.controllers.len()) as u64
}

/// Checks a thread count: 1 to [`MAX_THREADS`].
pub fn check_threads(threads: usize) -> Result<(), SweepError> {
    if (1..=MAX_THREADS).contains(&threads) {
        Ok(())
    } else {
        Err(SweepError::Input(format!(
            "--threads {threads}: allowed: an integer in 1..={MAX_THREADS}"
        )))
    }
}

/// Runs (or resumes) the flights of `opts.shard` into `out` with the
/// widest engine the CPU has ([`Engine::detect`]), leaving
/// `out/.flights.partial.csv` holding every flight of the shard (see
/// [`super::finish`]). Holds the folder's [`FolderLock`] while it runs
/// (a caller that finishes the folder afterwards takes the lock itself and
/// calls [`run_flights_locked`]). Reports one unit of `progress` per
/// flight. Returns what was flown and the folder's metadata.
pub fn run_flights(
    cfg: &SweepConfig,
    out: &Path,
    opts: RunOptions,
    progress: &dyn Progress,
) -> Result<(RunReport, SweepMeta), SweepError> {
    run_flights_on(cfg, out, opts, Engine::detect(), progress)
}

/// [`run_flights`] on a chosen `engine` (e.g. [`Engine::Scalar`] to check
/// the batched engines against it; an engine the CPU lacks flies scalar).
/// `flights.csv` is the same to the byte on every engine.
pub fn run_flights_on(
    cfg: &SweepConfig,
    out: &Path,
    opts: RunOptions,
    engine: Engine,
    progress: &dyn Progress,
) -> Result<(RunReport, SweepMeta), SweepError> {
    check_threads(opts.threads)?;
    std::fs::create_dir_all(out).map_err(|e| io_err(out.display(), e))?;
    let lock = FolderLock::acquire(out)?;
    run_flights_locked_on(cfg, out, &lock, opts, engine, progress)
}

/// [`run_flights`] into `out` whose lock the caller holds.
pub fn run_flights_locked(
    cfg: &SweepConfig,
    out: &Path,
    lock: &FolderLock,
    opts: RunOptions,
    progress: &dyn Progress,
) -> Result<(RunReport, SweepMeta), SweepError> {
    run_flights_locked_on(cfg, out, lock, opts, Engine::detect(), progress)
}

/// [`run_flights_locked`] on `engine` (see [`run_flights_on`]).
pub fn run_flights_locked_on(
    cfg: &SweepConfig,
    out: &Path,
    _lock: &FolderLock,
    opts: RunOptions,
    engine: Engine,
    progress: &dyn Progress,
) -> Result<(RunReport, SweepMeta), SweepError> {
    check_threads(opts.threads)?;
    let shard = (opts.shard != Shard::ALL).then_some(opts.shard);
    let meta = meta(cfg, shard)?;
    check_folder(out, &meta)?;
    let done = prepare_partial(out, &meta)?;
    write_meta(out, &meta)?;
    let resumed = done
        .iter()
        .filter(|k| opts.shard.contains(k.sample))
        .count() as u64;
    let todo_count = shard_flights(cfg, opts.shard) - resumed;
    let todo = shard_keys(cfg, opts.shard).filter(|k| !done.contains(k));
    let kept = cfg.file.keep_trajectories;
    if kept > 0 {
        let d = out.join(TRAJECTORIES);
        std::fs::create_dir_all(&d).map_err(|e| io_err(d.display(), e))?;
    }

    progress.start(todo_count);
    let partial_path = out.join(PARTIAL);
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&partial_path)
        .map_err(|e| io_err(partial_path.display(), e))?;
    let (tx, rx) = mpsc::sync_channel::<Vec<u8>>(4096);
    let writer = std::thread::spawn(move || -> std::io::Result<()> {
        let mut w = BufWriter::with_capacity(1 << 16, file);
        let mut since = 0usize;
        let mut last = Instant::now();
        for line in rx {
            w.write_all(&line)?;
            since += 1;
            if since >= 256 || last.elapsed() > Duration::from_secs(1) {
                w.flush()?;
                since = 0;
                last = Instant::now();
            }
        }
        w.flush()?;
        w.get_ref().sync_all()
    });

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| io_err("starting the thread pool", e))?;
    let steps = AtomicU64::new(0);
    let traj_dir = out.join(TRAJECTORIES);
    // Batches of whole samples (every level and controller of each), so
    // each controller's flights fill the engine's lanes.
    let per_sample = (cfg.levels.len() * cfg.controllers.len()).max(1);
    let batch = engine.lanes() * per_sample;
    let mut todo = todo;
    let batches = std::iter::from_fn(move || {
        let keys: Vec<FlightKey> = todo.by_ref().take(batch).collect();
        (!keys.is_empty()).then_some(keys)
    });
    let result = pool.install(|| {
        batches.par_bridge().try_for_each_init(
            || (tx.clone(), Vec::new()),
            |(tx, logs), keys| -> Result<(), SweepError> {
                if progress.cancelled() {
                    return Err(SweepError::Interrupted);
                }
                for (key, flown) in keys.iter().zip(fly_keys(cfg, &keys, kept, engine, logs)) {
                    // Stop between flights: the batch's flights not yet
                    // written are flown again on resume (the same rows).
                    if progress.cancelled() {
                        return Err(SweepError::Interrupted);
                    }
                    if let Some(traj) = &flown.trajectory {
                        let bytes = trajectory_csv::to_csv(traj)
                            .map_err(|e| io_err("formatting a trajectory", e))?
                            .into_bytes();
                        let path = traj_dir.join(meta.trajectory_name(*key));
                        write_atomic(&path, &bytes).map_err(|e| io_err(path.display(), e))?;
                    }
                    let line = flown
                        .row
                        .to_line()
                        .map_err(|e| io_err("formatting a row", e))?;
                    tx.send(line).map_err(|_| {
                        SweepError::Io(format!("the writer of {} stopped", partial_path.display()))
                    })?;
                    steps.fetch_add(flown.steps, Ordering::Relaxed);
                    progress.advance(1);
                }
                Ok(())
            },
        )
    });
    drop(tx);
    progress.finish();
    let written = writer
        .join()
        .map_err(|_| SweepError::Io("the flights writer panicked".to_string()))?;
    written.map_err(|e| io_err(out.join(PARTIAL).display(), e))?;
    result?;
    Ok((
        RunReport {
            flown: todo_count,
            resumed,
            steps: steps.load(Ordering::Relaxed),
        },
        meta,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU64;

    /// Asks the sweep to stop once `after` flights are done.
    struct StopAfter {
        after: u64,
        done: AtomicU64,
    }

    impl Progress for StopAfter {
        fn advance(&self, n: u64) {
            self.done.fetch_add(n, Ordering::SeqCst);
        }
        fn cancelled(&self) -> bool {
            self.done.load(Ordering::SeqCst) >= self.after
        }
    }

    #[test]
    fn a_cancelled_sweep_stops_between_flights_and_resumes() {
        let text = r#"
samples = 6
seed = 3
controllers = ["pid", "lqr"]
[base]
scenario = "paper-case1"
duration = 0.5
[uncertainty]
mass = { dist = "uniform", percent = 10 }
"#;
        let cfg = SweepConfig::from_toml(text, "t.toml", Path::new(".")).unwrap();
        let out = std::env::temp_dir().join(format!("quadlab-cancel-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let opts = RunOptions {
            shard: Shard::ALL,
            threads: 1,
        };
        let stop = StopAfter {
            after: 3,
            done: AtomicU64::new(0),
        };
        let e = run_flights(&cfg, &out, opts, &stop).unwrap_err();
        assert_eq!(e, SweepError::Interrupted);
        assert!(e.to_string().contains("run it again into the same folder"));
        // One thread: exactly the flights before the request were flown.
        let (again, _) = run_flights(&cfg, &out, opts, &crate::studies::Silent).unwrap();
        assert_eq!((again.resumed, again.flown), (3, 12 - 3));
        std::fs::remove_dir_all(&out).unwrap();
    }
}
