//! Running a tuning: CMA-ES generations with a checkpoint after each, then
//! the outputs (`controller.toml`, `tuning.json`, `report.md`/`.html`).
//!
//! **Determinism:** the candidates of a generation are sampled before any
//! is flown ([`super::cmaes`]) and each candidate's cost depends only on its
//! parameters and the spec (the plant set is fixed by the spec's seed), so
//! the result is the same on any number of threads and after any number
//! of interruptions: every file it writes is the same bytes. (The time it
//! took is only printed, by the command line; no file holds it.)
//!
//! **Resume:** `DIR/checkpoint.json` holds the spec hash, the CMA-ES state
//! and the generations so far, written atomically after every generation;
//! re-running into DIR continues from it (refusing a checkpoint of another
//! spec). It stays in DIR after the run (rerunning then only rewrites the
//! outputs).

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::cmaes::{Cmaes, CmaesOptions, CmaesState, Generation};
use super::objective::{Evaluation, evaluate};
use super::report::write_report;
use super::spec::{TuneFile, TuneSpec};
use crate::controllers::ControllerSpec;
use crate::studies::progress::Progress;
use quadlab_render::atomic::write_atomic;

/// The checkpoint file name.
pub const CHECKPOINT: &str = "checkpoint.json";

/// A tuning that cannot run.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// Bad input (exit code 2).
    #[error("{0}")]
    Input(String),
    /// A file could not be read or written (exit code 1).
    #[error("{0}")]
    Io(String),
}

fn io(what: impl std::fmt::Display, e: impl std::fmt::Display) -> TuneError {
    TuneError::Io(format!("{what}: {e}"))
}

/// The checkpoint record.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Checkpoint {
    hash: String,
    state: CmaesState,
    generations: Vec<Generation>,
}

/// `tuning.json`.
#[derive(Debug, Clone, Serialize)]
pub struct TuningRecord<'a> {
    /// The spec as written.
    pub spec: &'a TuneFile,
    /// Its hash.
    pub spec_hash: &'a str,
    /// The master seed.
    pub seed: u64,
    /// Population size λ.
    pub population: usize,
    /// Every generation's best and median cost and step size.
    pub generations: &'a [Generation],
    /// Candidate evaluations (λ × generations).
    pub evaluations: u64,
    /// The starting parameters.
    pub start_parameters: BTreeMap<String, f64>,
    /// The tuned parameters.
    pub final_parameters: BTreeMap<String, f64>,
    /// The start's evaluation (every flight flown).
    pub start: &'a Evaluation,
    /// The tuned controller's evaluation (every flight flown).
    pub tuned: &'a Evaluation,
}

/// What a finished tuning produced.
#[derive(Debug, Clone)]
pub struct TuneOutcome {
    /// The tuned controller.
    pub controller: ControllerSpec,
    /// Its evaluation.
    pub tuned: Evaluation,
    /// The start's evaluation.
    pub start: Evaluation,
    /// Generations run in total.
    pub generations: usize,
    /// Of which resumed from the checkpoint.
    pub resumed: usize,
    /// Candidate evaluations.
    pub evaluations: u64,
    /// Wall time of this run's optimization (s), for the terminal: not
    /// reproducible, so no file holds it.
    pub wall_time_s: f64,
}

/// The `controller.toml` text: one `[controller]` table.
///
/// # Errors
/// The controller cannot be formatted as TOML.
pub fn controller_toml(spec_path: &str, c: &ControllerSpec) -> Result<String, TuneError> {
    #[derive(Serialize)]
    struct File<'a> {
        controller: &'a ControllerSpec,
    }
    let body = toml::to_string(&File { controller: c }).map_err(|e| io("controller.toml", e))?;
    Ok(format!(
        "# Tuned by `quadlab tune {spec_path}`. Paste into a scenario file as is,\n\
         # or rename [controller] to [variants.NAME] in a sweep file.\n{body}"
    ))
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), TuneError> {
    write_atomic(path, bytes).map_err(|e| io(path.display(), e))
}

/// Runs (or resumes) the tuning of `spec` into `out` on `threads` worker
/// threads; `spec_path` is echoed in the outputs.
///
/// # Errors
/// [`TuneError::Input`] for a checkpoint of another spec, [`TuneError::Io`]
/// for files.
pub fn tune(
    spec: &TuneSpec,
    spec_path: &str,
    out: &Path,
    threads: usize,
    progress: &dyn Progress,
) -> Result<TuneOutcome, TuneError> {
    std::fs::create_dir_all(out).map_err(|e| io(out.display(), e))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| io("thread pool", e))?;
    let bounds = vec![(0.0, 1.0); spec.params.len()];
    let opts = CmaesOptions {
        seed: spec.file.seed,
        sigma0: spec.file.sigma,
        lambda: spec.file.population,
        max_generations: spec.file.generations,
        tol_x: 1e-6,
    };
    let ck_path = out.join(CHECKPOINT);
    let (mut es, mut generations) = match std::fs::read(&ck_path) {
        Ok(bytes) => {
            let ck: Checkpoint = serde_json::from_slice(&bytes)
                .map_err(|e| TuneError::Input(format!("{}: {e}", ck_path.display())))?;
            if ck.hash != spec.hash {
                return Err(TuneError::Input(format!(
                    "{} is a checkpoint of another spec (hash {}, this spec {}): use another --out",
                    ck_path.display(),
                    ck.hash,
                    spec.hash
                )));
            }
            (Cmaes::resume(&bounds, opts, ck.state), ck.generations)
        }
        Err(_) => (Cmaes::new(&spec.start, &bounds, opts), Vec::new()),
    };
    let resumed = generations.len();
    progress.start(spec.file.generations as u64);
    progress.advance(resumed as u64);
    let started = Instant::now();
    let cost = |u: &[f64]| match spec.controller_at(u) {
        Ok(c) => evaluate(spec, &c, false).cost,
        Err(_) => f64::INFINITY,
    };
    pool.install(|| -> Result<(), TuneError> {
        while !es.done() {
            let g = es.step(cost);
            generations.push(g);
            if let Some((_, best)) = &es.state().best {
                progress.message(&format!("best cost {best:.4e}"));
            }
            let ck = Checkpoint {
                hash: spec.hash.clone(),
                state: es.state().clone(),
                generations: generations.clone(),
            };
            let json = serde_json::to_vec(&ck).map_err(|e| io("checkpoint", e))?;
            write(&ck_path, &json)?;
            progress.advance(1);
        }
        Ok(())
    })?;
    let wall = started.elapsed().as_secs_f64();
    progress.finish();

    let best_u = es
        .state()
        .best
        .as_ref()
        .map_or_else(|| spec.start.clone(), |(u, _)| u.clone());
    let controller = spec
        .controller_at(&best_u)
        .map_err(|e| TuneError::Input(format!("the tuned controller is invalid: {e}")))?;
    let start_spec = spec
        .controller_at(&spec.start)
        .map_err(|e| TuneError::Input(format!("controller: {e}")))?;
    let (start, tuned) = pool.install(|| {
        rayon::join(
            || evaluate(spec, &start_spec, true),
            || evaluate(spec, &controller, true),
        )
    });
    write(
        &out.join("controller.toml"),
        controller_toml(spec_path, &controller)?.as_bytes(),
    )?;
    let record = TuningRecord {
        spec: &spec.file,
        spec_hash: &spec.hash,
        seed: spec.file.seed,
        population: es.lambda(),
        generations: &generations,
        evaluations: es.state().evaluations,
        start_parameters: spec.values(&spec.start),
        final_parameters: spec.values(&best_u),
        start: &start,
        tuned: &tuned,
    };
    let mut json = serde_json::to_vec_pretty(&record).map_err(|e| io("tuning.json", e))?;
    json.push(b'\n');
    write(&out.join("tuning.json"), &json)?;
    pool.install(|| write_report(spec, spec_path, out, &record, &start_spec, &controller))?;
    Ok(TuneOutcome {
        controller,
        evaluations: es.state().evaluations,
        generations: generations.len(),
        resumed,
        start,
        tuned,
        wall_time_s: wall,
    })
}
