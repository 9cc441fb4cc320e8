//! The robustness report's explanation of failures by margins: each
//! controller's loop in each example scenario as flown (sampled, motor
//! lag), without the motor lag, and unsampled
//! ([`crate::studies::robustness::margins`]), and one sentence per failed
//! nominal flight that reads its cause off those numbers and off the
//! one-factor-at-a-time flights — computed, so it says only what the
//! numbers support.

use crate::analysis::loop_robustness::LoopRobustness;
use crate::report::document::Block;
use crate::studies::robustness::factors::{FACTORS, Factor, FactorRun};
use crate::studies::robustness::margins::ControllerRobustness;
use crate::studies::robustness::{RobustnessRun, RobustnessStudy};

/// `|z|` of a sampled pole or `Re s` of a continuous one.
fn pole_text(pole: [f64; 2], sampled: bool) -> String {
    if sampled {
        format!("pole at |z| = {:.4}", pole[0].hypot(pole[1]))
    } else {
        format!("pole at Re s = {:+.3}", pole[0])
    }
}

/// One table cell: the disk margins and the weakest input channel, or the
/// instability.
fn cell(l: &LoopRobustness, sampled: bool) -> String {
    if let Some(p) = l.unstable_pole {
        return format!("**unstable** ({})", pole_text(p, sampled));
    }
    let weakest = l.weakest_input.map_or(String::new(), |w| {
        let pm = w
            .phase_margin_deg
            .map_or("no crossing".to_string(), |p| format!("PM {p:.1}°"));
        let dm = w
            .delay_margin_s
            .map_or(String::new(), |d| format!(", DM {:.1} ms", 1e3 * d));
        format!("; {} {pm}{dm}", w.channel)
    });
    format!(
        "α in {:.3}, out {:.3}{weakest}",
        l.input_disk_margin, l.output_disk_margin
    )
}

/// Whether the flight of `controller` in `scenario` with only `factor` added
/// to the baseline failed (`None`: not flown).
fn factor_failed(
    factors: &[FactorRun],
    scenario: &str,
    controller: &str,
    factor: Factor,
) -> Option<bool> {
    factors
        .iter()
        .find(|f| f.scenario == scenario && f.controller == controller && f.factor == factor)
        .map(|f| !f.success)
}

/// The sentence explaining the failed nominal flight `run` from its loop's
/// margins `m` and the one-factor flights.
pub fn explain(run: &RobustnessRun, m: &ControllerRobustness, factors: &[FactorRun]) -> String {
    let c = run.controller.to_uppercase();
    let sc = &run.scenario.name;
    let outcome = run
        .metrics
        .diverged
        .clone()
        .unwrap_or_else(|| "missed its reference".to_string());
    let lag_ms = 1e3 * m.motor_time_constant;
    let hz = 1.0 / m.period;
    let lag_alone = factor_failed(factors, sc, run.controller, Factor::MotorLag);
    let mut s = format!("**{c} in {sc}** ({outcome}): ");
    match (m.flown.unstable_pole, m.without_lag.unstable_pole) {
        (Some(p), None) => {
            s += &format!(
                "its loop sampled at {hz:.0} Hz with the {lag_ms:.0} ms motor lag is unstable ({}), while with ideal rotors it is stable ({}) — the motor lag alone destabilizes the linear loop",
                pole_text(p, true),
                cell(&m.without_lag, true)
            );
            if lag_alone == Some(true) {
                s += ", and the flight with only the motor lag added fails too";
            }
        }
        (Some(p), Some(_)) => {
            s += &format!(
                "its loop sampled at {hz:.0} Hz is unstable with and without the motor lag ({} with the lag)",
                pole_text(p, true)
            );
            match &m.continuous {
                Some(cont) if cont.stable() => {
                    s += &format!(
                        "; the same gain acting continuously is stable ({}): sampling at the control period is what breaks it",
                        cell(cont, false)
                    );
                }
                Some(_) => s += "; even the continuous loop is unstable",
                None => {}
            }
        }
        (None, _) => {
            let w = &m.flown;
            s += &format!(
                "its flown loop is stable ({}{}), so the linear loop about hover does not explain the failure",
                cell(w, true),
                if m.without_lag.stable() {
                    format!(
                        "; α in {:.3} without the lag",
                        m.without_lag.input_disk_margin
                    )
                } else {
                    String::new()
                }
            );
            let breaking: Vec<&str> = FACTORS
                .iter()
                .filter(|f| **f != Factor::Baseline)
                .filter(|f| factor_failed(factors, sc, run.controller, **f) == Some(true))
                .map(|f| f.label())
                .collect();
            if breaking.is_empty() {
                s += "; no single factor breaks it alone — their combination does";
            } else {
                s += &format!(
                    "; alone, {} break{} it",
                    breaking.join(", "),
                    if breaking.len() == 1 { "s" } else { "" }
                );
            }
        }
    }
    s.push('.');
    s
}

/// The section: the table of every loop variant and the sentences.
pub fn section(study: &RobustnessStudy) -> Vec<Block> {
    let rows: Vec<Vec<String>> = study
        .margins
        .iter()
        .map(|m| {
            vec![
                m.scenario.clone(),
                m.controller.to_uppercase(),
                cell(&m.flown, true),
                cell(&m.without_lag, true),
                m.continuous
                    .as_ref()
                    .map_or("– (internal state or sensor delay)".to_string(), |c| {
                        cell(c, false)
                    }),
            ]
        })
        .collect();
    let sentences: Vec<String> = study
        .runs
        .iter()
        .filter(|r| !r.metrics.success)
        .filter_map(|r| {
            let m = study
                .margins
                .iter()
                .find(|m| m.scenario == r.scenario.name && m.controller == r.controller)?;
            Some(explain(r, m, &study.factors))
        })
        .collect();
    let mut blocks = vec![
        Block::Heading {
            level: 2,
            text: "Why the nominal flights fail: each loop as flown".to_string(),
        },
        Block::Paragraph(
            "Each controller's loop in each scenario, built as the scenario flies it (designed on its design parameters, about hover of its plant, at its control period, with its sensor delay): as flown (sampled, with the motor lag as a first-order lag on each rotor channel), with ideal rotors (the cost of the lag), and as the static gain acting continuously with the lag (the cost of sampling; LQR only). α in: multiloop disk margin at the plant input (all four wrench channels at once); α out: smallest loop-at-a-time disk margin at the measured output; then the plant-input channel with the smallest disk margin, its phase margin (PM) and delay margin (DM). These flown-loop disk margins are the margins of the verdict below.".to_string(),
        ),
        Block::Table {
            headers: [
                "scenario",
                "controller",
                "flown (sampled, motor lag)",
                "ideal rotors (sampled)",
                "continuous, motor lag",
            ]
            .map(str::to_string)
            .to_vec(),
            rows,
            caption: Some(
                "Disk margins of every controller's loop in every example scenario; an unstable loop has no margin (its most unstable pole is shown)."
                    .to_string(),
            ),
        },
    ];
    if sentences.is_empty() {
        blocks.push(Block::Paragraph(
            "Every nominal flight reached its references.".to_string(),
        ));
    } else {
        blocks.push(Block::Bullets(sentences));
    }
    blocks
}
