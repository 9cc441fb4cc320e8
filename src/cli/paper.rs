//! `quadlab paper [--out DIR] [--full-rate] [--engine E]`: the whole
//! reproduction.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use quadlab::flight::batch::Engine;
use quadlab::{report, studies};

/// Arguments of `quadlab paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output folder.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
    /// Write the trajectory CSVs at the full 1 kHz log rate instead of the
    /// 100 Hz the figures need (about ten times the disk space).
    #[arg(long)]
    pub full_rate: bool,
    /// Flight engine: auto (AVX2 if the CPU has it, else AVX-512, else
    /// scalar), scalar, avx2 (a controller's flights on one plant 4 to a
    /// batch), avx512 (8); every engine gives the same files.
    #[arg(long, value_name = "E", default_value = "auto")]
    pub engine: String,
}

/// Runs the command.
pub fn run(args: &PaperArgs) -> Result<(), CliError> {
    let engine = Engine::from_name(&args.engine).map_err(CliError::input)?;
    super::prepare_out("--out", &args.out)?;
    let study = studies::paper::run(engine).map_err(|e| CliError::Internal(e.into()))?;
    let rate = if args.full_rate {
        report::paper::CsvRate::Full
    } else {
        report::paper::CsvRate::Figures
    };
    let files =
        report::paper::write(&args.out, &study, rate).map_err(|e| CliError::Internal(e.into()))?;
    println!(
        "{:<6} {:<16} {:<22} {:<10} {:>9} {:>14} {:>8} {:>10}",
        "case",
        "plant",
        "controller",
        "status",
        "z final",
        "ts own final s",
        "z peaks",
        "z reached"
    );
    for r in &study.runs {
        let (fin, st, pk) = match r.metrics.channel("z") {
            Some(m @ quadlab::analysis::ChannelMetrics::Step { info, .. }) => (
                format!("{:.4}", info.steady_state),
                info.settling_time.map_or("-".into(), |s| format!("{s:.3}")),
                m.overshoot_peaks().unwrap_or(0).to_string(),
            ),
            _ => ("-".into(), "-".into(), "-".into()),
        };
        let status = match &r.metrics.diverged {
            None => "completed".to_string(),
            Some(_) => "diverged".to_string(),
        };
        let reached = r
            .metrics
            .channel("z")
            .and_then(|m| m.to_reference())
            .map_or("-", |f| if f.reached { "yes" } else { "no" });
        println!(
            "{:<6} {:<16} {:<22} {:<10} {:>9} {:>14} {:>8} {:>10}",
            r.case,
            r.plant.name(),
            r.variant.label(),
            status,
            fin,
            st,
            pk,
            reached
        );
    }
    println!();
    for c in &study.claims {
        println!("[{}] {}: {}", c.verdict.label(), c.section, c.claim);
    }
    println!(
        "\nwrote {} files; open {}",
        files.len(),
        args.out.join("report.html").display()
    );
    Ok(())
}
