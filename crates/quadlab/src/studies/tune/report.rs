//! `report.md` and `report.html` of a tuning: the convergence plot, the
//! start and tuned controllers flown on each scenario's nominal plant, the
//! Monte Carlo metrics and the margins of both, and the tuned parameters.

use std::path::Path;

use super::objective::Evaluation;
use super::runner::{TuneError, TuningRecord};
use super::spec::TuneSpec;
use crate::controllers::ControllerSpec;
use crate::flight::run_with_design;
use crate::model::state::{STATE_NAMES, STATE_UNITS, idx};
use crate::sim::RunStatus;
use quadlab_render::atomic::write_atomic;
use quadlab_render::document::{Block, Document, render_html, render_markdown};
use quadlab_render::plot::{Figure, Panel, Series, render_svg};

const FIGURE_SIZE: (u32, u32) = (1500, 900);

fn err(what: &str, e: impl std::fmt::Display) -> TuneError {
    TuneError::Io(format!("{what}: {e}"))
}

fn convergence(record: &TuningRecord<'_>) -> Figure {
    let g: Vec<f64> = record.generations.iter().map(|g| g.index as f64).collect();
    let log = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    let best: Vec<f64> = record.generations.iter().map(|g| log(g.best)).collect();
    let median: Vec<f64> = record.generations.iter().map(|g| log(g.median)).collect();
    Figure {
        title: "CMA-ES convergence".into(),
        panels: vec![
            Panel::new("cost per generation", "generation [-]", "log10 cost [-]")
                .with_series(Series::new("best", g.clone(), best).with_color(0))
                .with_series(Series::new("median", g, median).with_color(1)),
        ],
        columns: 1,
    }
}

fn summary_row(name: &str, e: &Evaluation, n: u64) -> Vec<String> {
    let mean = |f: &dyn Fn(&super::objective::FlightScore) -> f64| {
        if e.flights.is_empty() {
            "–".to_string()
        } else {
            let v = e.flights.iter().map(f).sum::<f64>() / e.flights.len() as f64;
            format!("{v:.4}")
        }
    };
    vec![
        name.to_string(),
        if e.cost >= super::objective::PENALTY {
            format!("{:.3e} (infeasible)", e.cost)
        } else {
            format!("{:.4}", e.cost)
        },
        format!("{}/{n}", e.passed()),
        e.spectral_radius.map_or("–".into(), |r| format!("{r:.6}")),
        e.margins.map_or("–".into(), |m| match m.unstable_pole {
            Some(p) => format!("unstable (|z| = {:.4})", p[0].hypot(p[1])),
            None => format!("{:.3}", m.input_disk_margin),
        }),
        e.margins
            .and_then(|m| m.input_phase_margin_deg)
            .map_or("–".into(), |p| format!("{p:.1}")),
        mean(&|f| f.itae),
        mean(&|f| f.settling),
        mean(&|f| f.overshoot),
        mean(&|f| f.effort),
        mean(&|f| f.saturated_fraction),
    ]
}

/// Writes the report of a finished tuning.
///
/// # Errors
/// A figure cannot be drawn or a file written.
pub fn write_report(
    spec: &TuneSpec,
    spec_path: &str,
    out: &Path,
    record: &TuningRecord<'_>,
    start: &ControllerSpec,
    tuned: &ControllerSpec,
) -> Result<(), TuneError> {
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| err("figures", e))?;
    let mut blocks = vec![Block::Paragraph(format!(
        "`quadlab tune {spec_path}`: the {} controller, {} free parameters, {} plants per \
         scenario ({} flights per candidate, common random numbers), seed {}, \
         population {}, {} generations, {} evaluations.",
        start.name(),
        spec.params.len(),
        spec.file.samples,
        spec.flights(),
        spec.file.seed,
        record.population,
        record.generations.len(),
        record.evaluations,
    ))];

    let fig = convergence(record);
    let svg = render_svg(&fig, FIGURE_SIZE).map_err(|e| err("convergence figure", e))?;
    write_atomic(&figures.join("convergence.svg"), svg.as_bytes())
        .map_err(|e| err("convergence.svg", e))?;
    blocks.push(Block::Heading {
        level: 2,
        text: "Convergence".into(),
    });
    blocks.push(Block::figure(
        &fig,
        svg,
        "figures/convergence.svg",
        "Best and median cost of each generation (log scale; costs ≥ 1e6 are constraint \
         violations, see studies/tune/objective.rs).",
    ));

    blocks.push(Block::Heading {
        level: 2,
        text: "Metrics over the Monte Carlo plant set".into(),
    });
    let n = spec.flights();
    blocks.push(Block::Table {
        headers: [
            "controller",
            "cost",
            "flights passed",
            "spectral radius",
            "disk margin α",
            "min PM [°]",
            "ITAE",
            "settling [s]",
            "overshoot / peak dev.",
            "effort",
            "saturated fraction",
        ]
        .map(String::from)
        .to_vec(),
        rows: vec![
            summary_row("start", record.start, n),
            summary_row("tuned", record.tuned, n),
        ],
        caption: Some(
            "Means over the flights flown (every flight of the set). A flight passes when it \
             completed, is a sweep success, ends inside the settle band and respects the \
             saturation budget. Disk margin α: multiloop disk margin at the plant input of the \
             loop sampled at the control period with the motor lag and sensor delay (the \
             scenario where it is smallest); min PM: smallest |phase margin| of its four \
             plant-input channels — the loops the min_disk_margin and min_phase_margin_deg \
             constraints read."
                .into(),
        ),
    });
    blocks.push(Block::Heading {
        level: 2,
        text: "Tuned parameters".into(),
    });
    blocks.push(Block::Table {
        headers: ["parameter", "start", "tuned", "bounds", "scale"]
            .map(String::from)
            .to_vec(),
        rows: spec
            .params
            .iter()
            .map(|p| {
                vec![
                    p.name.clone(),
                    format!("{:.6}", record.start_parameters[&p.name]),
                    format!("{:.6}", record.final_parameters[&p.name]),
                    format!("[{}, {}]", p.min, p.max),
                    format!("{:?}", p.scale).to_lowercase(),
                ]
            })
            .collect(),
        caption: None,
    });

    blocks.push(Block::Heading {
        level: 2,
        text: "Before and after, nominal plant".into(),
    });
    for (i, sweep) in spec.sweeps.iter().enumerate() {
        let fly = |c: &ControllerSpec| {
            let mut s = sweep.scenario.clone();
            s.controller = c.clone();
            run_with_design(&s, &sweep.scenario.design_params)
        };
        let (a, b) = rayon::join(|| fly(start), || fly(tuned));
        let mut panels = Vec::new();
        for ch in [idx::X, idx::Y, idx::Z, idx::PSI] {
            let mut p = Panel::new(
                STATE_NAMES[ch],
                "time [s]",
                format!("{} [{}]", STATE_NAMES[ch], STATE_UNITS[ch]),
            );
            for (label, r, color) in [("start", &a, 0), ("tuned", &b, 1)] {
                if let Ok(r) = r {
                    let label = match r.status {
                        RunStatus::Diverged { time, .. } => format!("{label} (div. {time:.2} s)"),
                        RunStatus::Completed => label.to_string(),
                    };
                    p = p.with_series(
                        Series::new(label, r.trajectory.t.clone(), r.trajectory.state(ch))
                            .with_color(color),
                    );
                }
            }
            panels.push(p);
        }
        let fig = Figure {
            title: format!("{}: start vs tuned", sweep.scenario.name),
            panels,
            columns: 2,
        };
        let file = format!("flights-{i}.svg");
        let svg = render_svg(&fig, FIGURE_SIZE).map_err(|e| err(&file, e))?;
        write_atomic(&figures.join(&file), svg.as_bytes()).map_err(|e| err(&file, e))?;
        blocks.push(Block::figure(
            &fig,
            svg,
            format!("figures/{file}"),
            format!(
                "Scenario {} ({} s flights as tuned), nominal plant: start and tuned controller.",
                sweep.scenario.name, sweep.scenario.sim.duration
            ),
        ));
    }
    blocks.push(Block::Heading {
        level: 2,
        text: "Tuned controller".into(),
    });
    blocks.push(Block::Code(super::runner::controller_toml(
        spec_path, tuned,
    )?));
    let doc = Document {
        title: format!("Tuning: {spec_path}"),
        blocks,
    };
    write_atomic(&out.join("report.md"), render_markdown(&doc).as_bytes())
        .map_err(|e| err("report.md", e))?;
    write_atomic(&out.join("report.html"), render_html(&doc).as_bytes())
        .map_err(|e| err("report.html", e))?;
    Ok(())
}
