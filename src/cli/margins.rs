//! `quadlab margins --system FILE.json [--skew SIGMA] [--json]`: classical
//! (gain, phase, delay) and disk margins of a loop transfer
//! `L = C (sI − A)⁻¹ B + D` given in state space, loop at a time for every
//! channel of a square MIMO loop, plus the multiloop disk margin (see
//! `quadlab::linalg::margins`). FILE.json is `{"A", "B", "C", "D"}` (arrays
//! of rows) with an optional `"dt"` (sample time in seconds: a discrete loop).
//! A margin that does not exist is `null` in the JSON, and so is an infinite
//! one (an infinite disk margin or upper disk gain margin, a disk-margin peak
//! at infinite frequency).
//!
//! `quadlab margins SCENARIO [--controller NAME] [--skew SIGMA] [--json]`:
//! the loops of a scenario's controller (`quadlab::analysis::loops`) on the
//! hover linearization of its plant — broken at the plant input (F, τφ, τθ,
//! τψ) and at the measured output (each state the controller uses), in the
//! continuous form (static state feedback without sensor delay only) and
//! the sampled form at the control period (zero-order hold, sensor delay,
//! motor lag). An unstable closed loop is stated as such, with its most
//! unstable pole, in place of that loop's margins, and the command still
//! exits 0: the statement is the answer. A form that does not exist
//! (continuous form of a dynamic controller) is stated as undefined. Exit 2
//! when no loop exists at all: a controller without feedback (`hover`) or
//! without a linear model (a multirate cascade).

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use clap::Args;
use serde::Serialize;

use super::CliError;
use super::sysfile::SystemFile;
use super::table::num;
use quadlab::analysis::loops::{BreakPoint, ControlLoop, LoopAnalysis, LoopForm};
use quadlab::analysis::margins_json::{DiskJson, MarginsJson, to_json};
use quadlab::analysis::stability::StabilityError;
use quadlab::controllers::ControllerSpec;
use quadlab::linalg::margins::{LoopSystem, MarginError, MarginOptions, loop_margins};
use quadlab::scenario::Scenario;

/// Arguments of `quadlab margins`.
#[derive(Debug, Args)]
pub struct MarginsArgs {
    /// A scenario file (TOML) or a preset name (paper-case1, ...): the
    /// margins of every loop of its controller.
    #[arg(conflicts_with = "system", required_unless_present = "system")]
    pub scenario: Option<String>,
    /// With SCENARIO: analyse this controller (default options) instead of the scenario's.
    #[arg(long, requires = "scenario")]
    pub controller: Option<String>,
    /// A JSON file `{"A": [[..],..], "B": .., "C": .., "D": .., "dt": optional}`
    /// holding the open loop L (negative feedback, square).
    #[arg(long, value_name = "FILE.json")]
    pub system: Option<PathBuf>,
    /// Skew σ of the disk margins (0: symmetric disk; > 0 favours gain
    /// increase, < 0 gain decrease) [default: 0].
    #[arg(long, value_name = "SIGMA", allow_hyphen_values = true)]
    pub skew: Option<f64>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Reads the loop; sizes are checked here so that messages name the matrix
/// and where its expected size comes from.
fn load_loop(path: &Path) -> Result<(SystemFile, LoopSystem), CliError> {
    let file = SystemFile::read(
        path,
        &["A", "B", "C", "D", "dt"],
        "required: A, B, C, D; optional: dt",
    )?;
    let a = file.matrix("A")?;
    let b = file.matrix("B")?;
    let c = file.matrix("C")?;
    let d = file.matrix("D")?;
    let dt = file.optional_number("dt")?;
    let n = a.nrows();
    file.expect_shape(&a, "A", n, n, "A must be square")?;
    let m = b.ncols();
    file.expect_shape(&b, "B", n, m, &format!("n×m with n = {n} states from A"))?;
    if c.nrows() != m {
        return Err(file.bad(format!(
            "the loop is not square: C has {} rows (outputs) but B has {m} columns (inputs); \
             margins need as many outputs as inputs",
            c.nrows()
        )));
    }
    file.expect_shape(&c, "C", m, n, &format!("m×n with n = {n} states from A"))?;
    file.expect_shape(&d, "D", m, m, &format!("m×m with m = {m} inputs from B"))?;
    if let Some(t) = dt
        && t <= 0.0
    {
        return Err(file.bad(format!(
            "dt = {t}: the sample time must be > 0 (seconds); omit dt for a continuous loop"
        )));
    }
    let sys = LoopSystem::new(a, b, c, d, dt).map_err(|e| file.bad(e))?;
    Ok((file, sys))
}

fn margin_error(file: &SystemFile, e: MarginError) -> CliError {
    match e {
        MarginError::NoConvergence { .. } => {
            CliError::Internal(anyhow!("--system {}: {e}", file.shown()))
        }
        _ => file.bad(e),
    }
}

/// Runs the command.
pub fn run(args: &MarginsArgs) -> Result<(), CliError> {
    let skew = args.skew.unwrap_or(0.0);
    if !skew.is_finite() {
        return Err(CliError::input(format!(
            "--skew = {skew}: must be a finite number"
        )));
    }
    let (Some(path), None) = (&args.system, &args.scenario) else {
        return run_scenario(args, skew);
    };
    let (file, sys) = load_loop(path)?;
    let report = loop_margins(&sys, &MarginOptions { skew }).map_err(|e| margin_error(&file, e))?;
    let out = to_json(file.shown().to_string(), sys.dt(), skew, &report, &[]);
    if args.json {
        let text = serde_json::to_string_pretty(&out).context("formatting the JSON report")?;
        println!("{text}");
    } else {
        println!("system     {}", out.system);
        match out.dt {
            Some(t) => println!("loop       discrete, T = {t} s (frequencies up to π/T)"),
            None => println!("loop       continuous"),
        }
        println!("closed loop feedback(L, I) is stable; frequencies in rad/s");
        println!();
        print_tables(&out);
    }
    Ok(())
}

/// One loop of a scenario's controller: its margins, the statement that
/// its closed loop is unstable, or that the form does not exist.
#[derive(Debug, Serialize)]
struct ScenarioLoopJson {
    form: LoopForm,
    at: BreakPoint,
    /// `"margins"`, `"unstable"` or `"undefined"`.
    status: &'static str,
    /// For `"unstable"`: the most unstable closed-loop pole `[re, im]`
    /// (s-plane, or z-plane for the sampled form).
    #[serde(skip_serializing_if = "Option::is_none")]
    unstable_pole: Option<[f64; 2]>,
    /// For `"unstable"` and `"undefined"`: why there is no margin.
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
    /// For `"margins"`: the margins, as `--system` reports them.
    #[serde(skip_serializing_if = "Option::is_none")]
    margins: Option<MarginsJson>,
}

/// The `--json` object of the scenario form.
#[derive(Debug, Serialize)]
struct ScenarioJson {
    scenario: String,
    controller: &'static str,
    control_period: f64,
    sensor_delay_steps: usize,
    motor_time_constant: f64,
    skew: f64,
    loops: Vec<ScenarioLoopJson>,
}

fn scenario_loop(
    l: &ControlLoop,
    form: LoopForm,
    at: BreakPoint,
    skew: f64,
) -> Result<ScenarioLoopJson, CliError> {
    let entry = |status, unstable_pole, reason, margins| ScenarioLoopJson {
        form,
        at,
        status,
        unstable_pole,
        reason,
        margins,
    };
    match l.analyse(form, at, &MarginOptions { skew }) {
        Ok(Some(LoopAnalysis {
            system,
            channels,
            report,
            ..
        })) => {
            let name = format!("{} loop at the {}", form.label(), at.label());
            let m = to_json(name, system.dt(), skew, &report, &channels);
            Ok(entry("margins", None, None, Some(m)))
        }
        Ok(None) => Ok(entry(
            "undefined",
            None,
            Some(
                "no continuous form: the controller has internal state or the sensor a delay, \
                 so it exists only at its control period"
                    .into(),
            ),
            None,
        )),
        Err(StabilityError::Margins(e @ MarginError::UnstableClosedLoop { re, im, .. })) => {
            Ok(entry("unstable", Some([re, im]), Some(e.to_string()), None))
        }
        Err(e) => Err(CliError::Internal(anyhow!(
            "{} loop at the {}: {e}",
            form.label(),
            at.label()
        ))),
    }
}

/// `quadlab margins SCENARIO`: every loop of the scenario's controller.
fn run_scenario(args: &MarginsArgs, skew: f64) -> Result<(), CliError> {
    let name = args.scenario.as_deref().unwrap_or_default();
    let mut sc = Scenario::resolve(name).map_err(CliError::input)?;
    if let Some(c) = &args.controller {
        sc.controller = ControllerSpec::by_name(c).map_err(CliError::input)?;
        sc.controller
            .validate("controller.", sc.sim.control_period)
            .map_err(CliError::input)?;
    }
    let controller = sc.controller.name();
    let l = quadlab::flight::control_loop(&sc)
        .map_err(|e| CliError::input(format!("controller {controller}: {e}")))?
        .ok_or_else(|| {
            CliError::input(format!(
                "controller {controller} has no feedback: there is no loop to break \
                 (choose one of: {})",
                ControllerSpec::names().join(", ")
            ))
        })?;
    let mut loops = Vec::new();
    for form in LoopForm::ALL {
        for at in BreakPoint::ALL {
            loops.push(scenario_loop(&l, form, at, skew)?);
        }
    }
    let out = ScenarioJson {
        scenario: sc.name.clone(),
        controller,
        control_period: sc.sim.control_period,
        sensor_delay_steps: l.path().sensor_delay_steps,
        motor_time_constant: l.path().motor_time_constant,
        skew,
        loops,
    };
    if args.json {
        let text = serde_json::to_string_pretty(&out).context("formatting the JSON report")?;
        println!("{text}");
        return Ok(());
    }
    println!("scenario   {} (controller {controller})", out.scenario);
    println!(
        "loop       hover linearization; control period {} s, sensor delay {} period(s), \
         motor lag {} s",
        out.control_period, out.sensor_delay_steps, out.motor_time_constant
    );
    println!("frequencies in rad/s; negative feedback L = (−controller) ∘ plant at the input");
    for e in &out.loops {
        println!();
        let title = format!("{} loop at the {}", e.form.label(), e.at.label());
        match (&e.margins, &e.reason) {
            (Some(m), _) => {
                match m.dt {
                    Some(t) => println!("== {title} (discrete, T = {t} s) =="),
                    None => println!("== {title} =="),
                }
                print_tables(m);
            }
            (None, Some(reason)) => {
                println!("== {title} ==");
                println!("{}: {reason}", e.status);
            }
            (None, None) => {}
        }
    }
    Ok(())
}

fn at(v: Option<f64>, w: Option<f64>, none: &str) -> String {
    match (v, w) {
        (Some(v), Some(w)) => format!("{} @ {}", num(v), num(w)),
        (Some(v), None) => num(v),
        _ => none.to_string(),
    }
}

fn disk_text(d: &DiskJson) -> (String, String, String) {
    let alpha = d.disk_margin.map_or("inf".into(), num);
    let hi = d.disk_gain_margin[1].map_or("inf".into(), num);
    let lo = d.disk_gain_margin[0].map_or("0".into(), num);
    let w = d.disk_frequency.map_or("inf".into(), num);
    (
        format!("{alpha} @ {w}"),
        format!("[{lo}, {hi}]"),
        format!("±{:.2}", d.disk_phase_margin_deg),
    )
}

/// The loop-at-a-time table and the multiloop line of one loop.
fn print_tables(r: &MarginsJson) {
    println!("loop-at-a-time margins (channel broken, the others closed)");
    println!(
        "{:>5} {:>22} {:>22} {:>22} {:>22} {:>20} {:>22} {:>9}",
        "ch",
        "GM lower @ w",
        "GM upper @ w",
        "PM deg @ w",
        "delay s @ w",
        "disk alpha @ w",
        "disk GM",
        "disk PM"
    );
    for l in &r.loops {
        let (alpha, dgm, dpm) = disk_text(&l.disk);
        println!(
            "{:>5} {:>22} {:>22} {:>22} {:>22} {:>20} {:>22} {:>9}",
            l.name.map_or(l.channel.to_string(), str::to_string),
            at(
                l.gain_margin_lower,
                l.gain_margin_lower_frequency,
                "none (0)"
            ),
            at(
                l.gain_margin_upper,
                l.gain_margin_upper_frequency,
                "none (inf)"
            ),
            at(l.phase_margin_deg, l.phase_margin_frequency, "none"),
            at(l.delay_margin_s, l.delay_margin_frequency, "none"),
            alpha,
            dgm,
            dpm
        );
    }
    let multi = DiskJson {
        disk_margin: r.multiloop_disk_margin,
        disk_gain_margin: r.multiloop_disk_gain_margin,
        disk_phase_margin_deg: r.multiloop_disk_phase_margin_deg,
        disk_frequency: r.multiloop_disk_frequency,
    };
    let (alpha, dgm, dpm) = disk_text(&multi);
    println!();
    println!(
        "multiloop disk margin (all channels at once, skew {}): alpha {alpha}, gain {dgm}, phase {dpm} deg",
        r.skew
    );
}
