//! `quadlab compare SPEC.toml --out DIR [--threads T]`, or
//! `quadlab compare --controller NAME=FILE ... --sweep FILE ... --out DIR`.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::progress::Bar;
use quadlab::studies::compare::{CompareSpec, compare, load_controller, wilson};

/// Arguments of `quadlab compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// A comparison spec (entrants, single flights, sweeps), e.g.
    /// tuning/fair-compare.toml; or give --controller and --sweep instead.
    #[arg(conflicts_with_all = ["controllers", "sweeps"], required_unless_present = "controllers")]
    pub spec: Option<PathBuf>,
    /// An entrant: NAME=FILE, FILE holding one [controller] table (e.g. a
    /// tuning's controller.toml). Two or more.
    #[arg(
        long = "controller",
        value_name = "NAME=FILE",
        requires = "sweeps",
        num_args = 1
    )]
    pub controllers: Vec<String>,
    /// A sweep file whose plants, seeds and uncertainty every entrant flies
    /// (its own `controllers` are replaced).
    #[arg(
        long = "sweep",
        value_name = "FILE",
        requires = "controllers",
        num_args = 1
    )]
    pub sweeps: Vec<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads [default: available cores].
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Runs the command.
pub fn run(args: &CompareArgs) -> Result<(), CliError> {
    let threads = match args.threads {
        Some(0) => return Err(CliError::input("--threads 0: allowed: an integer >= 1")),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let spec = match &args.spec {
        Some(path) => CompareSpec::load(path).map_err(CliError::input)?,
        None => {
            let mut entrants = Vec::new();
            for c in &args.controllers {
                let (name, file) = c.split_once('=').ok_or_else(|| {
                    CliError::input(format!("--controller {c}: allowed: NAME=FILE"))
                })?;
                let spec = load_controller(std::path::Path::new(file))
                    .map_err(|e| CliError::input(format!("--controller {name}: {e}")))?;
                entrants.push((name.to_string(), spec));
            }
            CompareSpec::new(entrants, args.sweeps.clone())
                .map_err(|e| CliError::input(format!("--controller: {e}")))?
        }
    };
    let bar = Bar::new("flights");
    let comparison = compare(&spec, &args.out, threads, &bar).map_err(super::sweep::cli_err)?;
    for o in comparison.cases.iter().chain(&comparison.sweeps) {
        println!("{}", o.name);
        for g in &o.groups {
            let (lo, hi) = wilson(g.successes, g.flights);
            println!(
                "  {:<14} {:>4}/{:<4} success {:5.1} % [{:.1}, {:.1}]",
                g.controller,
                g.successes,
                g.flights,
                100.0 * g.success_rate,
                100.0 * lo,
                100.0 * hi
            );
        }
        println!("  verdict: {}", o.verdict);
    }
    println!("verdict: {}", comparison.verdict);
    println!(
        "wrote {}/report.md, report.html, comparison.json",
        args.out.display()
    );
    Ok(())
}
