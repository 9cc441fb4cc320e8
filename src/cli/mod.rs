//! Command-line parsing and dispatch. Exit codes: 0 success, 2 bad input
//! (the message names the field, the value and what is allowed), 1 internal
//! failure.

mod compare;
mod lqr;
mod margins;
mod paper;
mod progress;
mod robustness;
mod run;
mod stepinfo;
mod sweep;
mod sysfile;
mod table;
mod tune;

use std::path::Path;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use quadlab::report::atomic::remove_stale_temps;
use quadlab::validate::escape_controls;

/// An error with the exit code it maps to.
#[derive(Debug)]
pub enum CliError {
    /// Bad user input: exit code 2.
    Input(String),
    /// Anything else: exit code 1.
    Internal(anyhow::Error),
}

impl CliError {
    /// Bad input, with a message naming what is wrong.
    pub fn input(msg: impl std::fmt::Display) -> Self {
        Self::Input(msg.to_string())
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        Self::Internal(e)
    }
}

/// Makes `dir` (given as `flag`) a usable output folder before any work is
/// done: creates it, proves it writable with a probe file, and removes the
/// temporary files that killed runs left in it. A path that is a file, not
/// creatable (e.g. under `/proc`) or read-only is bad input (exit 2), named.
pub fn prepare_out(flag: &str, dir: &Path) -> Result<(), CliError> {
    let shown = dir.display();
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::input(format!(
            "{flag} {shown}: is a file; allowed: a folder (existing or to be created)"
        )));
    }
    let unusable = |what: &str, e: std::io::Error| {
        CliError::input(format!(
            "{flag} {shown}: {what} ({e}); allowed: a folder this user can create and write"
        ))
    };
    std::fs::create_dir_all(dir).map_err(|e| unusable("cannot create the folder", e))?;
    // named like a temporary file, so a probe left by a killed run is cleaned
    let probe = dir.join(format!(".quadlab-probe.tmp-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&probe)
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| unusable("cannot write into the folder", e))?;
    remove_stale_temps(dir).map_err(|e| unusable("cannot clean stale temporary files", e))?;
    Ok(())
}

/// Design, simulate and compare quadrotor flight controllers.
#[derive(Debug, Parser)]
#[command(name = "quadlab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Fly one scenario (a TOML file) and write its trajectory CSV and metrics.json.
    Run(run::RunArgs),
    /// The whole paper reproduction: every case, controller and plant, figures and report.
    Paper(paper::PaperArgs),
    /// PID vs LQR vs DLQR on the nonlinear plant with real actuators: gust, +30 % mass, noisy sensors, saturating step.
    Robustness(robustness::RobustnessArgs),
    /// Step metrics (MATLAB stepinfo definitions) of a signal in any CSV file.
    Stepinfo(stepinfo::StepinfoArgs),
    /// Design an LQR (continuous or discrete) and check the sampled-data closed loop.
    Lqr(lqr::LqrArgs),
    /// Gain, phase, delay and disk margins of a loop transfer given in state space.
    Margins(margins::MarginsArgs),
    /// Monte Carlo robustness sweep (or `sweep merge` of shard folders).
    Sweep(sweep::SweepArgs),
    /// Fly several controllers on the same sweeps, side by side, with a verdict.
    Compare(compare::CompareArgs),
    /// Tune a controller's parameters to a specification (CMA-ES over a Monte Carlo plant set).
    Tune(tune::TuneArgs),
}

/// A reader that closes our stdout early (`quadlab lqr | head`) makes
/// `println!` panic with "Broken pipe"; that is not a failure of ours, so
/// the process ends quietly with status 0 instead of printing a backtrace.
/// Every other panic keeps the default report.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if payload.contains("failed printing to stdout") && payload.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

/// Parses the command line, runs the command and maps errors to exit codes.
pub fn main() -> ExitCode {
    quiet_on_broken_pipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::run(&args),
        Command::Paper(args) => paper::run(&args),
        Command::Robustness(args) => robustness::run(&args),
        Command::Stepinfo(args) => stepinfo::run(&args),
        Command::Lqr(args) => lqr::run(&args),
        Command::Margins(args) => margins::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Tune(args) => tune::run(&args),
        Command::Compare(args) => compare::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Input(msg)) => {
            eprintln!("error: {}", escape_controls(&msg));
            ExitCode::from(2)
        }
        Err(CliError::Internal(e)) => {
            eprintln!("internal error: {}", escape_controls(&format!("{e:#}")));
            ExitCode::from(1)
        }
    }
}
