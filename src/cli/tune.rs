//! `quadlab tune SPEC.toml --out DIR [--threads T]`.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::progress::Bar;
use quadlab::studies::tune::{SpecError, TuneError, TuneSpec, tune};

/// Arguments of `quadlab tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The tuning spec (TOML).
    pub spec: PathBuf,
    /// Output folder (re-running into it resumes from its checkpoint).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads [default: available cores]; the result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Runs the command.
pub fn run(args: &TuneArgs) -> Result<(), CliError> {
    let threads = match args.threads {
        Some(0) => return Err(CliError::input("--threads 0: allowed: an integer >= 1")),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let spec = TuneSpec::load(&args.spec).map_err(|e| match e {
        SpecError::Invalid { .. } => CliError::input(e),
        SpecError::Io { .. } => CliError::Internal(anyhow::anyhow!(e)),
    })?;
    let bar = Bar::new("generations");
    let shown = args.spec.display().to_string();
    let o = tune(&spec, &shown, &args.out, threads, &bar).map_err(|e| match e {
        TuneError::Input(m) => CliError::input(m),
        TuneError::Io(m) => CliError::Internal(anyhow::anyhow!(m)),
    })?;
    let n = spec.flights();
    println!(
        "tuned      {} generations ({} resumed), {} evaluations; this run {:.1} s on {threads} threads",
        o.generations, o.resumed, o.evaluations, o.wall_time_s
    );
    println!(
        "start      cost {:.6e}, {}/{n} flights passed",
        o.start.cost,
        o.start.passed()
    );
    println!(
        "tuned      cost {:.6e}, {}/{n} flights passed",
        o.tuned.cost,
        o.tuned.passed()
    );
    println!(
        "wrote      {}/controller.toml, tuning.json, report.md, report.html",
        args.out.display()
    );
    Ok(())
}
