//! Monte Carlo robustness sweeps: controllers designed on nominal
//! parameters flown on plants drawn from parameter distributions.
//!
//! - [`config`]: the sweep file (TOML) and its validation;
//! - [`dist`]: distributions and the reproducible per-sample streams;
//! - [`flight`]: one flight (nominal design, drawn plant);
//! - [`row`]: the `flights.csv` row;
//! - [`runner`]: the parallel run with a streaming writer;
//! - [`output`]: the folder (`sweep.json`, partial and final files, resume,
//!   the determinism design);
//! - [`summary`], [`stats`]: `summary.json` (the figures are drawn by
//!   [`crate::report::sweep`]);
//! - [`merge`]: combining shard folders.

pub mod config;
pub mod dist;
pub mod flight;
pub mod merge;
pub mod output;
pub mod row;
pub mod runner;
pub mod stats;
pub mod summary;

use std::path::Path;

pub use config::{ConfigError, SweepConfig};
pub use output::{FolderLock, Shard, SweepMeta};
pub use runner::{
    MAX_THREADS, RunOptions, RunReport, run_flights, run_flights_locked, run_flights_locked_on,
    run_flights_on,
};

use output::{FLIGHTS, PARTIAL, io_err, read_rows, sort_rows, write_flights};
use row::FlightRow;
use summary::summarize;

use quadlab_render::atomic::write_atomic;

/// A sweep that cannot be run or merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// Bad input: a config, an argument or an output folder (exit code 2).
    #[error("{0}")]
    Input(String),
    /// A file could not be read or written (exit code 1).
    #[error("{0}")]
    Io(String),
    /// The progress observer cancelled the run ([`crate::studies::Progress::cancelled`]);
    /// the flights finished so far are kept, and running the sweep again
    /// into the same folder resumes it.
    #[error("the sweep was interrupted; run it again into the same folder to resume")]
    Interrupted,
}

/// What the finished folder holds.
#[derive(Debug, Clone)]
pub struct Finished {
    /// Sorted rows of `flights.csv`.
    pub rows: Vec<FlightRow>,
    /// Per controller and level.
    pub groups: Vec<summary::Group>,
}

/// Sorts the partial rows into `flights.csv` (atomically, then removes the
/// partial file) and writes `summary.json`.
pub fn finish(out: &Path, meta: &SweepMeta) -> Result<Finished, SweepError> {
    let partial = out.join(PARTIAL);
    let (rows, _) = read_rows(&partial)?;
    let rows = sort_rows(meta, rows)?;
    write_flights(out, &rows)?;
    std::fs::remove_file(&partial).map_err(|e| io_err(partial.display(), e))?;
    write_results(out, meta, rows)
}

/// Writes `summary.json` of sorted `rows` (already in
/// `out/flights.csv`).
pub fn write_results(
    out: &Path,
    meta: &SweepMeta,
    rows: Vec<FlightRow>,
) -> Result<Finished, SweepError> {
    let summary = summarize(meta, &rows);
    let mut json =
        serde_json::to_vec_pretty(&summary).map_err(|e| io_err("formatting summary.json", e))?;
    json.push(b'\n');
    let path = out.join("summary.json");
    write_atomic(&path, &json).map_err(|e| io_err(path.display(), e))?;
    Ok(Finished {
        rows,
        groups: summary.groups,
    })
}

/// Path of the final flights file of `dir`.
pub fn flights_path(dir: &Path) -> std::path::PathBuf {
    dir.join(FLIGHTS)
}
