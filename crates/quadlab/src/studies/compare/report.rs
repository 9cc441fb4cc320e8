//! The comparison's document (`report.md`, `report.html`): the verdicts,
//! then each case and sweep side by side, then the loops' margins.

use quadlab_render::document::{Block, Document};

use super::verdict::{median, wilson};
use super::{Comparison, Outcome, OutcomeKind};

fn fmt(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.3}"))
}

fn outcome_cell(o: &Outcome, c: usize) -> String {
    let g = &o.groups[c];
    match o.kind {
        OutcomeKind::Case if g.successes > 0 => "success".into(),
        OutcomeKind::Case if g.diverged > 0 => "**diverged**".into(),
        OutcomeKind::Case if g.errors > 0 => "**error**".into(),
        OutcomeKind::Case => "completed, missed a band".into(),
        OutcomeKind::Sweep => {
            let (lo, hi) = wilson(g.successes, g.flights);
            format!(
                "{}/{} = {:.1} % [{:.1}, {:.1}]",
                g.successes,
                g.flights,
                100.0 * g.success_rate,
                100.0 * lo,
                100.0 * hi
            )
        }
    }
}

fn rho_cell(o: &Outcome, c: usize) -> String {
    match o.loops[c].spectral_radius {
        Some(r) if r < 1.0 => format!("{r:.5}"),
        Some(r) => format!("**{r:.5}**"),
        None => "–".into(),
    }
}

fn side_by_side(o: &Outcome) -> Block {
    let metrics: &[(&str, &str)] = match o.kind {
        OutcomeKind::Case => &[
            ("settling_time_max", "settling, slowest channel [s]"),
            ("z_settling_time_to_ref", "z settling to ref [s]"),
            ("z_overshoot", "z overshoot [%]"),
            ("z_iae", "z IAE [m s]"),
            ("control_effort", "control effort"),
            ("saturated_fraction", "saturated fraction"),
            ("peak_tilt_deg", "peak tilt [°]"),
        ],
        OutcomeKind::Sweep => &[
            ("z_settling_time_to_ref", "median z settling to ref [s]"),
            ("control_effort", "median control effort"),
            ("saturated_fraction", "median saturated fraction"),
            ("peak_tilt_deg", "median peak tilt [°]"),
        ],
    };
    let first = match o.kind {
        OutcomeKind::Case => "outcome",
        OutcomeKind::Sweep => "success [95 % interval]",
    };
    let mut headers = vec!["controller".to_string(), first.to_string()];
    headers.extend(metrics.iter().map(|(_, h)| (*h).to_string()));
    headers.push("sampled-data ρ".into());
    let rows = (0..o.groups.len())
        .map(|c| {
            let mut row = vec![o.groups[c].controller.clone(), outcome_cell(o, c)];
            row.extend(metrics.iter().map(|(m, _)| fmt(median(&o.groups[c], m))));
            row.push(rho_cell(o, c));
            row
        })
        .collect();
    Block::Table {
        headers,
        rows,
        caption: Some(format!("{} — {}", o.name, o.verdict)),
    }
}

fn margins_table(all: &[&Outcome]) -> Block {
    let headers = [
        "flown in",
        "controller",
        "ρ",
        "disk margin α (4 inputs)",
        "disk gain range",
        "disk phase [±°]",
        "smallest phase margin [°]",
        "smallest upper gain margin",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for o in all {
        for (c, l) in o.loops.iter().enumerate() {
            let mut row = vec![o.name.clone(), l.controller.clone(), rho_cell(o, c)];
            match &l.margins {
                Some(m) => {
                    let at = |v: Option<(f64, &str)>| {
                        v.map_or("–".into(), |(x, ch)| format!("{x:.3} ({ch})"))
                    };
                    row.extend([
                        fmt(m.disk_margin),
                        format!(
                            "[{}, {}]",
                            fmt(m.disk_gain_margin[0]),
                            m.disk_gain_margin[1].map_or("∞".into(), |v| format!("{v:.3}"))
                        ),
                        format!("{:.2}", m.disk_phase_margin_deg),
                        at(m.min_phase_margin_deg),
                        at(m.min_gain_margin_upper),
                    ]);
                }
                None => {
                    let why = l.no_margins.clone().unwrap_or_default();
                    row.push(format!("none: {why}"));
                }
            }
            rows.push(row);
        }
    }
    Block::Table {
        headers,
        rows,
        caption: Some(
            "Each controller's loop broken at the plant input (the four wrench channels), \
             sampled at the control period with the scenario's motor lag and sensor delay, \
             about hover of the nominal plant. α: multiloop disk margin (simultaneous \
             independent perturbations of all four channels); phase and gain margins: one \
             channel at a time, the others closed. An unstable loop (ρ ≥ 1) has no margins."
                .into(),
        ),
    }
}

/// The comparison as a document.
pub fn document(c: &Comparison) -> Document {
    let names = c
        .entrants
        .iter()
        .map(|(n, k)| format!("`{n}` ({k})"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut blocks = vec![
        Block::Paragraph(format!(
            "Entrants: {names}. Every entrant flies the same plants, turbulence and seeds of \
             each case and sweep (paired samples). A flight is a success when it completes \
             and every referenced channel ends in its band (the scenario's `[success]` \
             table); sweep rates carry 95 % Wilson score intervals. Control effort is \
             ∫‖U − U_hover‖² dt; the saturated fraction is the share of control updates the \
             mixer had to clamp. ρ is the spectral radius of the sampled loop with the \
             scenario's motor lag and sensor delay (bold: unstable)."
        )),
        Block::Heading {
            level: 2,
            text: "Verdict".into(),
        },
        Block::Paragraph(c.verdict.clone()),
        Block::Bullets(
            c.cases
                .iter()
                .chain(&c.sweeps)
                .map(|o| format!("{}: {}", o.name, o.verdict))
                .collect(),
        ),
    ];
    if !c.cases.is_empty() {
        blocks.push(Block::Heading {
            level: 2,
            text: "Single flights".into(),
        });
        blocks.extend(c.cases.iter().map(side_by_side));
    }
    if !c.sweeps.is_empty() {
        blocks.push(Block::Heading {
            level: 2,
            text: "Sweeps".into(),
        });
        blocks.extend(c.sweeps.iter().map(side_by_side));
    }
    blocks.push(Block::Heading {
        level: 2,
        text: "Margins".into(),
    });
    let all: Vec<&Outcome> = c.cases.iter().chain(&c.sweeps).collect();
    blocks.push(margins_table(&all));
    blocks.push(Block::Paragraph(
        "Each case and sweep folder (`cases/`, `sweeps/`) is a sweep folder: \
         `flights.csv`, `sweep.json` (with each controller's sampled-data check) and \
         `summary.json`; the cases keep their trajectories."
            .into(),
    ));
    Document {
        title: "Fair comparison: both controllers tuned to one specification".into(),
        blocks,
    }
}
