//! `quadlab run SCENARIO [--controller NAME] [--out DIR]`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;

use super::CliError;
use quadlab::analysis::ChannelMetrics;
use quadlab::controllers::ControllerSpec;
use quadlab::flight::summary::RunSummary;
use quadlab::flight::trajectory_csv;
use quadlab::flight::{self, twin};
use quadlab::model::state::STATE_NAMES;
use quadlab::plants::PlantKind;
use quadlab::report::atomic::write_atomic_set;
use quadlab::scenario::Scenario;

/// Arguments of `quadlab run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// A scenario file (TOML) or a preset name (paper-case1, paper-case2, paper-case3).
    pub scenario: String,
    /// Fly this controller (with its default options) instead of the scenario's.
    #[arg(long)]
    pub controller: Option<String>,
    /// Fly this plant instead of the scenario's.
    #[arg(long, value_parser = ["linear", "nonlinear", "nonlinear-euler"])]
    pub plant: Option<String>,
    /// Output folder [default: results/<scenario name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also fly the scenario from an initial x 1e-12 m further (in
    /// parallel) and report how far the two flights drift apart: whether
    /// the metrics survive a rounding-level change.
    #[arg(long)]
    pub twin: bool,
}

/// Runs the command.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let mut sc = Scenario::resolve(&args.scenario).map_err(CliError::input)?;
    if let Some(p) = args.plant.as_deref().and_then(PlantKind::from_name) {
        sc.plant = p;
    }
    if let Some(name) = &args.controller {
        sc.controller = ControllerSpec::by_name(name).map_err(CliError::input)?;
        sc.controller
            .validate("controller.", sc.sim.control_period)
            .map_err(CliError::input)?;
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(&sc.name));
    super::prepare_out("--out", &out)?;
    // The sampled-data check needs only the scenario: it is made while the
    // flight is flown, and the metrics while the CSV is formatted.
    let (flown, check) = rayon::join(
        || {
            if args.twin {
                twin::run_with_twin(&sc).map(|(r, s)| (r, Some(s)))
            } else {
                flight::run(&sc).map(|r| (r, None))
            }
        },
        || flight::sampled_data_check(&sc),
    );
    let (result, sensitivity) = flown.map_err(CliError::input)?;
    let (summary, csv) = rayon::join(
        || RunSummary {
            sensitivity,
            ..RunSummary::with_check(&sc, &result, check)
        },
        || trajectory_csv::to_csv(&result.trajectory),
    );
    if let Some(c) = summary.sampled_data.as_ref().filter(|c| !c.stable) {
        let limit = c
            .limit
            .max_stable_period()
            .map_or("none found".to_string(), |p| format!("{p:.3e} s"));
        eprintln!(
            "warning: the sampled-data closed loop is unstable at control period {} s \
             (spectral radius {:.4}); longest stable period {limit}",
            c.period, c.spectral_radius
        );
    }
    let csv = csv.context("formatting the trajectory CSV")?;
    let json = serde_json::to_vec_pretty(&summary).context("formatting metrics.json")?;
    let csv_path = out.join("trajectory.csv");
    let json_path = out.join("metrics.json");
    // the two files are one result: both are replaced, or neither
    write_atomic_set(&[(&csv_path, &csv.parts()), (&json_path, &[&json])])
        .with_context(|| format!("writing {} and {}", csv_path.display(), json_path.display()))?;

    println!(
        "scenario   {} ({} plant, controller {})",
        sc.name, summary.plant, summary.controller
    );
    println!("status     {}", result.status);
    println!(
        "time       {:.4} s of {:.4} s",
        result.final_time, sc.sim.duration
    );
    let fs = &result.final_state;
    let row: Vec<String> = STATE_NAMES
        .iter()
        .zip(fs.iter())
        .take(6)
        .map(|(n, v)| format!("{n}={v:.4}"))
        .collect();
    println!("final      {}", row.join(" "));
    let m = &summary.metrics;
    if let Some(d) = &m.diverged {
        println!("metrics    none: {d}");
    }
    for c in &m.channels {
        let fit = |f: &quadlab::analysis::ReferenceFit| {
            format!(
                "to reference: error {:+.4}, settling {} s (band {:.4}), reached {}",
                f.steady_state_error,
                fmt_opt(f.settling_time),
                f.band,
                if f.reached { "yes" } else { "no" }
            )
        };
        match &c.metrics {
            ChannelMetrics::Step {
                info,
                to_reference,
                reference,
                ..
            } => println!(
                "{:<10} step to {reference:.4}: {}; stepinfo (own final {:.4}): rise {} s, settling {} s, overshoot {:.2} %, peaks {}",
                c.name,
                fit(to_reference),
                info.steady_state,
                fmt_opt(info.rise_time),
                fmt_opt(info.settling_time),
                info.overshoot,
                c.metrics.overshoot_peaks().unwrap_or(0)
            ),
            ChannelMetrics::Hold {
                reference,
                peak_deviation,
                to_reference,
                ..
            } => println!(
                "{:<10} hold {reference:.4}: peak deviation {peak_deviation:.4}, {}",
                c.name,
                fit(to_reference)
            ),
            ChannelMetrics::Regulation { info, .. } => println!(
                "{:<10} regulation: peak deviation {:+.4}, settling {} s, peaks {}",
                c.name,
                info.peak_deviation,
                fmt_opt(info.settling_time),
                c.metrics.overshoot_peaks().unwrap_or(0)
            ),
            _ => {}
        }
    }
    let d = &m.demand;
    println!(
        "demand     peak thrust {:.2} N, peak torques {:.3}/{:.3}/{:.3} N m, rotor speed needed {:.0} rad/s (vehicle max {:.0}), beyond the rotors {:.1} % of updates",
        d.peak_thrust,
        d.peak_torque[0],
        d.peak_torque[1],
        d.peak_torque[2],
        d.peak_rotor_speed,
        d.omega_max,
        100.0 * d.beyond_fraction()
    );
    println!(
        "verdict    {} (peak tilt {:.1} deg)",
        if m.success {
            "success: every referenced channel reached its band"
        } else {
            "not a success"
        },
        m.peak_tilt_deg
    );
    if let Some(t) = &summary.sensitivity {
        println!(
            "twin       from x0 + {:e} m: largest deviation {:.1e} in {} at {:.3} s: {}{}",
            t.offset,
            t.max_deviation,
            t.state,
            t.time,
            t.verdict(),
            if t.sensitive {
                " (the metrics are not reproducible beyond about one digit)"
            } else {
                ""
            }
        );
    }
    println!(
        "wrote      {} and {}",
        csv_path.display(),
        json_path.display()
    );
    Ok(())
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.3}"))
}
