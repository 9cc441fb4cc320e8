//! `quadlab sweep CONFIG.toml --out DIR [--shard k/N] [--threads T]
//! [--engine E]` and
//! `quadlab sweep merge DIR... --out DIR`.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, Subcommand};

use super::CliError;
use super::progress::Bar;
use quadlab::flight::batch::Engine;
use quadlab::report;
use quadlab::studies::sweep::merge::merge;
use quadlab::studies::sweep::row::metric_index;
use quadlab::studies::sweep::summary::Group;
use quadlab::studies::sweep::{
    FolderLock, MAX_THREADS, RunOptions, Shard, SweepConfig, SweepError, run_flights_locked_on,
};

/// Arguments of `quadlab sweep`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep config (TOML).
    #[arg(required = true)]
    pub config: Option<PathBuf>,
    /// Output folder (re-running into it resumes).
    #[arg(long, required = true)]
    pub out: Option<PathBuf>,
    /// Run only samples i with i % N == k.
    #[arg(long, value_name = "k/N")]
    pub shard: Option<String>,
    /// Worker threads, at most 1024 [default: available cores, at most 1024].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Flight engine: auto (AVX2 if the CPU has it, else AVX-512, else
    /// scalar), scalar, avx2 (4 flights per batch), avx512 (8); every
    /// engine gives the same files.
    #[arg(long, value_name = "E", default_value = "auto")]
    pub engine: String,
}

/// Sub-commands of `quadlab sweep`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Combine shard folders of one config; recompute the summary and figures.
    Merge(MergeArgs),
}

/// Arguments of `quadlab sweep merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard output folders.
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// Merged output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// A sweep error as the command line reports it (input: exit 2).
pub(super) fn cli_err(e: SweepError) -> CliError {
    match e {
        SweepError::Input(m) => CliError::input(m),
        SweepError::Io(m) => CliError::Internal(anyhow::anyhow!(m)),
        e @ SweepError::Interrupted => CliError::Internal(e.into()),
    }
}

/// Runs the command.
pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    if let Some(SweepCommand::Merge(m)) = &args.command {
        super::prepare_out("--out", &m.out)?;
        let _lock = FolderLock::acquire(&m.out).map_err(cli_err)?;
        let report = merge(&m.dirs, &m.out).map_err(cli_err)?;
        report::sweep::write_figures(
            &report.meta,
            &report.finished.rows,
            &report.finished.groups,
            &m.out,
        )
        .map_err(cli_err)?;
        println!(
            "merged {} folders: {} flights into {}",
            m.dirs.len(),
            report.finished.rows.len(),
            m.out.display()
        );
        if report.missing_samples > 0 {
            eprintln!(
                "warning: {} samples of the config are in none of the folders (a shard is missing?)",
                report.missing_samples
            );
        }
        print_groups(&report.finished.groups);
        return Ok(());
    }
    let (Some(config), Some(out)) = (&args.config, &args.out) else {
        return Err(CliError::input("sweep: give CONFIG.toml and --out DIR"));
    };
    let cfg = SweepConfig::load(config).map_err(CliError::input)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(CliError::input)?,
        None => Shard::ALL,
    };
    let threads = match args.threads {
        Some(t) if !(1..=MAX_THREADS).contains(&t) => {
            return Err(CliError::input(format!(
                "--threads {t}: allowed: an integer in 1..={MAX_THREADS}"
            )));
        }
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get().min(MAX_THREADS)),
    };
    let engine = Engine::from_name(&args.engine).map_err(CliError::input)?;
    let opts = RunOptions { shard, threads };
    super::prepare_out("--out", out)?;
    // held until the folder is finished, so no other run interleaves
    let lock = FolderLock::acquire(out).map_err(cli_err)?;
    let start = Instant::now();
    let (flown, meta) = run_flights_locked_on(&cfg, out, &lock, opts, engine, &Bar::new("flights"))
        .map_err(cli_err)?;
    let wall = start.elapsed().as_secs_f64();
    for d in &meta.controllers {
        if let Some(c) = d.sampled_data.as_ref().filter(|c| !c.stable) {
            eprintln!(
                "warning: {}: the sampled-data closed loop of the nominal design is unstable at \
                 control period {} s (spectral radius {:.4}); its flights diverge once anything \
                 excites the unstable mode",
                d.name, c.period, c.spectral_radius
            );
        }
    }
    let (finished, figures) = report::sweep::finish(out, &meta).map_err(cli_err)?;
    let rate = |n: f64| {
        if wall > 0.0 { n / wall } else { 0.0 }
    };
    println!(
        "sweep {} (config hash {}), shard {shard}: {} flights flown, {} resumed, in {:.2} s \
         on {threads} threads, {} engine ({:.1} flights/s, {:.3e} plant steps/s)",
        config.display(),
        cfg.hash,
        flown.flown,
        flown.resumed,
        wall,
        engine.name(),
        rate(flown.flown as f64),
        rate(flown.steps as f64),
    );
    print_groups(&finished.groups);
    println!(
        "wrote {}/flights.csv, summary.json, sweep.json, report.md, report.html and {} figures",
        out.display(),
        figures.len()
    );
    Ok(())
}

fn print_groups(groups: &[Group]) {
    let z = metric_index("z_settling_time_to_ref");
    println!(
        "{:<8} {:>6} {:>8} {:>9} {:>9}  median z settling to ref [s]",
        "ctrl", "scale", "flights", "success", "diverged"
    );
    for g in groups {
        let med = z
            .and_then(|i| g.metrics.0.get(i))
            .and_then(|s| s.median)
            .map_or("-".to_string(), |v| format!("{v:.3}"));
        println!(
            "{:<8} {:>6} {:>8} {:>8.1}% {:>9}  {med}",
            g.controller,
            g.scale,
            g.flights,
            100.0 * g.success_rate,
            g.diverged
        );
    }
}
