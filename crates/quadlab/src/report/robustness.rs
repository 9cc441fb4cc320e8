//! The report of the robustness study ([`crate::studies::robustness`]):
//! figures, CSVs, `metrics.json`, the sweeps' figures and the Markdown/HTML
//! report.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use super::verdicts;
use super::{ReportError, write_listed};
use crate::analysis::ChannelMetrics;
use crate::flight::trajectory_csv;
use crate::model::state::{STATE_NAMES, STATE_UNITS, idx};
use crate::report::document::{Block, Document, render_html, render_markdown, slug};
use crate::report::plot::{Figure, Panel, Series, render_png, render_svg};
use crate::scenario::presets::ROBUSTNESS_PRESETS;
use crate::sim::RunStatus;
use crate::studies::robustness::factors::{FACTORS, Factor, FactorRun, wilson};
use crate::studies::robustness::{
    CONTROLLERS, RobustnessRun, RobustnessStudy, SWEEPS, pooled_rate,
};
use quadlab_render::palette;

/// The section of the Monte Carlo rates the robustness verdicts rest on.
const MONTE_CARLO_HEADING: &str = "Monte Carlo: the same scenarios under parameter uncertainty";

/// Figure size in pixels.
const FIGURE_SIZE: (u32, u32) = (1500, 1000);

#[derive(Debug, Serialize)]
struct Record<'a> {
    scenario: &'a str,
    controller: &'static str,
    csv: String,
    sampled_data: &'a Option<crate::analysis::stability::SampledDataCheck>,
    status: &'a RunStatus,
    elapsed_time: f64,
    metrics: &'a crate::analysis::FlightMetrics,
}

/// The flights are all on the nonlinear plant: its stroke in every figure.
const PLANT: &str = "nonlinear";

/// `y` of `r` against time in its controller's palette style, marked where
/// the flight diverged.
fn styled(r: &RobustnessRun, y: Vec<f64>) -> Series {
    let s = Series::new(
        r.controller.to_uppercase(),
        r.result.trajectory.t.clone(),
        y,
    )
    .with_style(palette::style(r.controller, PLANT));
    match r.result.status {
        RunStatus::Diverged { time, .. } => s.with_marker_at(time, format!("diverged {time:.2} s")),
        RunStatus::Completed => s,
    }
}

/// "PID blue, LQR vermillion, …" from the palette.
fn colours() -> String {
    CONTROLLERS
        .iter()
        .map(|c| {
            format!(
                "{} {}",
                c.to_uppercase(),
                palette::color_name(palette::controller_color(c)).unwrap_or("in its own colour")
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn state_panel(runs: &[&RobustnessRun], index: usize) -> Panel {
    let reference = runs
        .first()
        .and_then(|r| r.scenario.reference.profile(index))
        .map(|p| vec![(p.final_value(), "reference".to_string())])
        .unwrap_or_default();
    Panel {
        title: STATE_NAMES[index].to_string(),
        x_label: "time [s]".to_string(),
        y_label: format!("{} [{}]", STATE_NAMES[index], STATE_UNITS[index]),
        series: runs
            .iter()
            .map(|r| styled(r, r.result.trajectory.state(index)))
            .collect(),
        hlines: reference,
        x_range: None,
        log_x: false,
    }
}

fn rotor_panel(runs: &[&RobustnessRun]) -> Panel {
    Panel {
        title: "rotor 1 speed".to_string(),
        x_label: "time [s]".to_string(),
        y_label: "omega1 [rad/s]".to_string(),
        series: runs
            .iter()
            .map(|r| styled(r, r.result.trajectory.omega.iter().map(|o| o[0]).collect()))
            .collect(),
        hlines: runs
            .first()
            .filter(|r| r.scenario.actuator.limits)
            .map(|r| vec![(r.scenario.params.omega_max(), "omega_max".to_string())])
            .unwrap_or_default(),
        x_range: None,
        log_x: false,
    }
}

fn figure(name: &str, runs: &[&RobustnessRun]) -> Figure {
    let mut panels: Vec<Panel> = [idx::X, idx::Y, idx::Z, idx::PHI, idx::THETA]
        .iter()
        .map(|i| state_panel(runs, *i))
        .collect();
    panels.push(rotor_panel(runs));
    Figure {
        title: format!("{name}: PID vs LQR vs DLQR, nonlinear plant"),
        panels,
        columns: 3,
    }
}

fn headline(m: Option<&ChannelMetrics>) -> String {
    let f = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.2}"));
    let reached = |m: &ChannelMetrics| match m.to_reference() {
        Some(r) if r.reached => format!("reached (error {:+.3})", r.steady_state_error),
        Some(r) => format!("**missed** (error {:+.3})", r.steady_state_error),
        None => String::new(),
    };
    match m {
        Some(c @ ChannelMetrics::Step { info, .. }) => format!(
            "{}; stepinfo: os {:.1} %, ts {} s, own final {:.3}",
            reached(c),
            info.overshoot,
            f(info.settling_time),
            info.steady_state
        ),
        Some(c @ ChannelMetrics::Hold { peak_deviation, .. }) => {
            format!("{}; peak dev. {peak_deviation:.3}", reached(c))
        }
        Some(ChannelMetrics::Regulation { info, .. }) => {
            format!(
                "peak {:+.3}, ts {} s",
                info.peak_deviation,
                f(info.settling_time)
            )
        }
        Some(ChannelMetrics::Quiet { peak_deviation, .. }) => {
            format!("peak dev. {peak_deviation:.3}")
        }
        _ => "–".to_string(),
    }
}

fn table(runs: &[&RobustnessRun]) -> Block {
    let rows = runs
        .iter()
        .map(|r| {
            let sd = r.sampled_data.as_ref().map_or("–".to_string(), |c| {
                format!(
                    "{:.6} ({})",
                    c.spectral_radius,
                    if c.stable { "stable" } else { "**unstable**" }
                )
            });
            let status = match (&r.metrics.diverged, r.metrics.success) {
                (Some(d), _) => format!("**{d}**"),
                (None, true) => "completed, success".to_string(),
                (None, false) => "completed, **missed its reference**".to_string(),
            };
            vec![
                r.controller.to_uppercase(),
                sd,
                status,
                headline(r.metrics.channel("x")),
                headline(r.metrics.channel("y")),
                headline(r.metrics.channel("z")),
                format!("{:.1}", r.metrics.peak_tilt_deg),
                format!("{:.1}", 100.0 * r.metrics.saturated_fraction),
                format!("{:.0}", r.metrics.peak_rotor_speed),
                format!("{:.3}", r.metrics.control_effort),
            ]
        })
        .collect();
    Block::Table {
        headers: [
            "controller",
            "sampled-data ρ",
            "status",
            "x",
            "y",
            "z",
            "peak tilt °",
            "saturated %",
            "peak ω rad/s",
            "effort",
        ]
        .map(str::to_string)
        .to_vec(),
        rows,
        caption: Some(
            "Per controller: spectral radius of the zero-order-hold loop at the control period (design model), outcome, x/y/z figures: reached or missed the band around the reference (2 % of a step; 0.05 m for a held position) with the steady-state error, then the stepinfo figures about the channel's own final value (os = overshoot, ts = 2 % settling time); a diverged flight has no figures, peak tilt (angle between body z and the vertical, acos(cos φ cos θ)), share of control updates the mixer had to clamp, peak commanded rotor speed, control effort ∫‖U − U_hover‖² dt (a mixed unit: N² s from the thrust plus N² m² s from the torques). Metrics use the true state."
                .to_string(),
        ),
    }
}

/// The one-factor-at-a-time table of scenario `name` and a sentence naming
/// which factor breaks which controller.
fn factor_blocks(name: &str, runs: &[FactorRun]) -> Vec<Block> {
    let rs: Vec<&FactorRun> = runs.iter().filter(|r| r.scenario == name).collect();
    let factors: Vec<Factor> = FACTORS
        .iter()
        .copied()
        .filter(|f| rs.iter().any(|r| r.factor == *f))
        .collect();
    let cell = |r: &FactorRun| match (&r.diverged, r.success) {
        (Some(d), _) => format!("✗ {d}"),
        (None, true) => "✓".to_string(),
        (None, false) => "✗ missed its reference".to_string(),
    };
    let mut headers = vec!["controller".to_string()];
    headers.extend(factors.iter().map(|f| f.label().to_string()));
    let find = |c: &str, f: Factor| rs.iter().find(|r| r.controller == c && r.factor == f);
    let rows = CONTROLLERS
        .iter()
        .map(|c| {
            let mut row = vec![c.to_uppercase()];
            row.extend(
                factors
                    .iter()
                    .map(|f| find(c, *f).map_or("–".to_string(), |r| cell(r))),
            );
            row
        })
        .collect();
    let breaks: Vec<String> = CONTROLLERS
        .iter()
        .map(|c| {
            let base_ok = find(c, Factor::Baseline).is_some_and(|r| r.success);
            let broken: Vec<&str> = factors
                .iter()
                .filter(|f| **f != Factor::Baseline)
                .filter(|f| find(c, **f).is_some_and(|r| !r.success))
                .map(|f| f.label())
                .collect();
            match (base_ok, broken.is_empty()) {
                (false, _) => format!("{} fails already at the baseline", c.to_uppercase()),
                (true, true) => format!("{} survives every factor alone", c.to_uppercase()),
                (true, false) => format!("{} is broken by {}", c.to_uppercase(), broken.join(", ")),
            }
        })
        .collect();
    vec![
        Block::Table {
            headers,
            rows,
            caption: Some(format!(
                "{name}, one factor at a time: the baseline is the nominal plant (the design parameters) with ideal rotors, a perfect sensor and calm air; each other column adds one of the scenario's departures alone (✓ = completed and reached every reference)."
            )),
        },
        Block::Paragraph(format!("{}.", breaks.join("; "))),
    ]
}

/// Writes the robustness `study` under `dir` (its sweeps are already in
/// `dir/sweeps/<name>`; their figures are drawn here). Returns the files
/// written.
pub fn write(dir: &Path, study: &RobustnessStudy) -> Result<Vec<PathBuf>, ReportError> {
    let runs = &study.runs;
    let mut sweep_figures = Vec::new();
    for sw in &study.sweeps {
        let folder = dir.join("sweeps").join(sw.name);
        let figs = super::sweep::render_figures(
            &sw.meta,
            &sw.finished.rows,
            &sw.finished.groups,
            &folder,
        )?;
        sweep_figures.push((sw, figs));
    }
    let mut files = Vec::new();
    let names: Vec<&str> = ROBUSTNESS_PRESETS.iter().map(|(n, _)| *n).collect();
    let rendered = names
        .par_iter()
        .map(|name| {
            let rs: Vec<&RobustnessRun> =
                runs.iter().filter(|r| r.scenario.name == *name).collect();
            let fig = figure(name, &rs);
            Ok((
                *name,
                render_svg(&fig, FIGURE_SIZE)?,
                render_png(&fig, FIGURE_SIZE)?,
                fig,
            ))
        })
        .collect::<Result<Vec<_>, ReportError>>()?;
    for (name, svg, png, _) in &rendered {
        write_listed(
            &dir.join(format!("figures/{name}.svg")),
            svg.as_bytes(),
            &mut files,
        )?;
        write_listed(&dir.join(format!("figures/{name}.png")), png, &mut files)?;
    }
    let mut records = Vec::new();
    for r in runs {
        let rel = format!("{}/{}.csv", r.scenario.name, r.controller);
        write_listed(
            &dir.join(&rel),
            &trajectory_csv::to_csv(&r.result.trajectory)?.into_bytes(),
            &mut files,
        )?;
        records.push(Record {
            scenario: &r.scenario.name,
            controller: r.controller,
            csv: rel,
            sampled_data: &r.sampled_data,
            status: &r.result.status,
            elapsed_time: r.result.final_time,
            metrics: &r.metrics,
        });
    }
    let rates: Vec<_> = CONTROLLERS
        .iter()
        .map(|c| serde_json::json!({ "controller": c, "pooled_success": pooled_rate(&study.sweeps, c) }))
        .collect();
    let claims = ["lqr", "dlqr"].map(|c| study.claim(c, "pid"));
    let json = serde_json::json!({
        "generator": format!("quadlab {}", env!("CARGO_PKG_VERSION")),
        "runs": records,
        "factors": study.factors,
        "monte_carlo": rates,
        "margins": study.margins,
        "claims": claims,
    });
    write_listed(
        &dir.join("metrics.json"),
        &serde_json::to_vec_pretty(&json)?,
        &mut files,
    )?;

    let mut blocks = vec![Block::Paragraph(
        "The paper calls LQR \"more robust\" than PID but flies one nominal linear model. Here the same controllers — the PID cascade with Table II's gains, the continuous LQR of eqs. (25)–(26), and a discrete LQR (DLQR) designed by DARE at the control period — fly the **nonlinear** plant with rotor-speed limits and a 30 ms motor lag, at a realistic 500 Hz control rate, in four scenarios. Controllers are designed on the nominal Table I parameters; the plant may differ. The Monte Carlo counterpart is `quadlab sweep` (see `docs/SWEEPS.md`)."
            .to_string(),
    )];
    for (name, svg, _, fig) in &rendered {
        let rs: Vec<&RobustnessRun> = runs.iter().filter(|r| r.scenario.name == *name).collect();
        blocks.push(Block::Heading {
            level: 2,
            text: name.to_string(),
        });
        if let Some(r) = rs.first() {
            blocks.push(Block::Paragraph(format!(
                "{} (`scenarios/{name}.toml`).",
                r.scenario.description
            )));
        }
        blocks.push(table(&rs));
        blocks.extend(factor_blocks(name, &study.factors));
        blocks.push(Block::figure(
            fig,
            svg.clone(),
            format!("figures/{name}.svg"),
            format!(
                "{name}: {} on the nonlinear plant (dashed, its stroke in every figure); a ringed dot marks where a flight diverged, with the time in the legend.",
                colours()
            ),
        ));
    }
    blocks.push(Block::Heading {
        level: 2,
        text: MONTE_CARLO_HEADING.to_string(),
    });
    blocks.push(Block::Paragraph(format!(
        "Each example is also swept (`sweeps/<name>.toml`, {} configs): every sample draws a plant around the scenario's parameters and, where the scenario has turbulence or sensor noise, its own realization of them; every controller flies the same samples. A flight succeeds when it completes and every referenced channel enters and stays in its band around the reference (2 % of a step; for a held channel the scenario's `[success]` band, default 0.05 m and 2°). Rates carry their 95 % Wilson score interval. Full results: `sweeps/<name>/flights.csv`, `summary.json` and figures.",
        SWEEPS.len()
    )));
    blocks.push(Block::Table {
        headers: [
            "scenario",
            "controller",
            "success (95 % Wilson interval)",
            "completed %",
            "diverged",
        ]
        .map(str::to_string)
        .to_vec(),
        rows: study
            .sweeps
            .iter()
            .flat_map(|sw| {
                sw.finished.groups.iter().map(move |g| {
                    vec![
                        sw.name.to_string(),
                        g.controller.to_uppercase(),
                        wilson(g.successes, g.flights).to_string(),
                        format!("{:.0}", 100.0 * g.completed_rate),
                        g.diverged.to_string(),
                    ]
                })
            })
            .collect(),
        caption: Some("Success rates of the example sweeps.".to_string()),
    });
    for (sw, figs) in &sweep_figures {
        blocks.push(Block::Heading {
            level: 3,
            text: format!("Sweep {}", sw.name),
        });
        blocks.extend(super::sweep::figure_blocks(
            figs,
            &sw.meta,
            &format!("sweeps/{}/", sw.name),
        ));
    }
    blocks.extend(super::margins::robustness_section(
        &crate::model::QuadParams::default(),
    )?);
    blocks.extend(super::robustness_margins::section(study));
    let succeeded = |c: &str| {
        runs.iter()
            .filter(|r| r.controller == c && r.metrics.success)
            .count()
    };
    blocks.push(Block::Heading {
        level: 2,
        text: "Summary".to_string(),
    });
    let mut bullets: Vec<String> = CONTROLLERS
        .iter()
        .map(|c| {
            format!(
                "**{}**: {} of {} nominal scenarios reached every reference; all example sweeps pooled: {}.",
                c.to_uppercase(),
                succeeded(c),
                ROBUSTNESS_PRESETS.len(),
                pooled_rate(&study.sweeps, c)
            )
        })
        .collect();
    // The paper's claim (I, VII), judged from the Monte Carlo rates and the
    // flown loops' disk margins (`studies::robustness::verdict`).
    let mut claims = Vec::new();
    for lqr in ["lqr", "dlqr"] {
        let claim = study.claim(lqr, "pid");
        bullets.push(format!("Paper I, VII: {}", claim.sentence()));
        claims.push((
            format!(
                "\"LQR is more robust than PID\" (paper I, VII), {} against PID: pooled success {} vs {}",
                lqr.to_uppercase(),
                claim.rate_a,
                claim.rate_b
            ),
            claim.verdict.label(),
        ));
    }
    bullets.push(format!(
        "Verdict rule: holds when the pooled success interval lies wholly above PID's and both smallest-over-scenarios disk margins of the flown loop (multiloop at the plant input, loop-at-a-time at the measured output) are larger (by more than {:.0} %); does not hold when the rate is wholly below and the margins are not larger, or the margins are smaller and the rate is not higher; the margins and the flights disagree when one says more robust and the other less; undecided otherwise.",
        100.0 * crate::studies::robustness::verdict::MARGIN_RESOLUTION
    ));
    blocks.push(Block::Bullets(bullets));
    let fallback = slug(MONTE_CARLO_HEADING);
    let summary = claims
        .into_iter()
        .map(|(claim, verdict)| verdicts::line(claim, verdict, &blocks, &fallback))
        .collect();
    blocks.splice(
        0..0,
        [
            Block::Verdicts(summary),
            verdicts::errata_sentence("results/robustness"),
        ],
    );
    let doc = Document {
        title: "quadlab: robustness of the paper's controllers".to_string(),
        blocks,
    };
    write_listed(
        &dir.join("report.md"),
        render_markdown(&doc).as_bytes(),
        &mut files,
    )?;
    write_listed(
        &dir.join("report.html"),
        render_html(&doc).as_bytes(),
        &mut files,
    )?;
    Ok(files)
}
