//! The report of the paper reproduction ([`crate::studies::paper`]): CSVs,
//! `metrics.json`, figures (SVG and PNG), `report.md` and a self-contained
//! `report.html`, each written atomically.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use super::paper_figures::{PaperFigure, PaperFigures, paper_figures};
use super::verdicts;
use super::{ReportError, write_listed};
use crate::analysis::stability::SampledDataCheck;
use crate::analysis::{ChannelMetrics, FlightMetrics};
use crate::controllers::cascade::CascadeOptions;
use crate::controllers::lqr::{Gain, LqrOptions};
use crate::flight::Sensitivity;
use crate::flight::trajectory_csv;
use crate::flight::twin::{SENSITIVE_DEVIATION, TWIN_OFFSET};
use crate::model::state::{STATE_NAMES, idx};
use crate::scenario::presets::{PAPER_DT, PAPER_DURATION, PAPER_LOG_EVERY};
use crate::sim::RunStatus;
use crate::studies::paper::claims::{TIME_TOLERANCE, VALUE_TOLERANCE};
use crate::studies::paper::cost::{
    CASCADE_LOOPS, HEADING_ROTATION_OPS, KERNEL_COS_OPS, KERNEL_SIN_OPS, PID_OPS, THRUST_OPS,
    YAW_SETPOINT_OPS,
};
use crate::studies::paper::runs::{PaperRun, VARIANTS};
use crate::studies::paper::{OpsPerUpdate, PaperStudy};
use quadlab_render::atomic::write_atomic;
use quadlab_render::document::{Block, Document, render_html, render_markdown, slug};
use quadlab_render::plot::{render_png, render_svg};

/// The heading of the claims table, where a verdict without a section of
/// its own links.
const CLAIMS_HEADING: &str = "The paper's claims, checked";

/// Figure size in pixels.
const FIGURE_SIZE: (u32, u32) = (1500, 1000);

/// The gains side by side in `metrics.json`.
#[derive(Debug, Serialize)]
struct Gains {
    paper_printed: Vec<Vec<f64>>,
    computed_q_paper_a: Vec<Vec<f64>>,
    computed_q_eq13: Vec<Vec<f64>>,
    residual_q_paper_a: f64,
    residual_q_eq13: f64,
}

fn rows(k: &Gain) -> Vec<Vec<f64>> {
    (0..4)
        .map(|r| (0..12).map(|c| k[(r, c)]).collect())
        .collect()
}

/// One run in `metrics.json`.
#[derive(Debug, Serialize)]
struct RunRecord<'a> {
    case: usize,
    plant: &'static str,
    controller: &'static str,
    csv: String,
    status: &'a RunStatus,
    elapsed_time: f64,
    metrics: &'a FlightMetrics,
    sensitivity: &'a Sensitivity,
    with_rotor_limits: LimitedRecord<'a>,
}

/// A run's re-flight with rotor limits in `metrics.json`.
#[derive(Debug, Serialize)]
struct LimitedRecord<'a> {
    status: &'a RunStatus,
    metrics: &'a FlightMetrics,
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("–".to_string(), |x| format!("{x:.3}"))
}

fn status_text(s: &RunStatus) -> String {
    match s {
        RunStatus::Completed => "completed".to_string(),
        RunStatus::Diverged { time, reason } => format!("**diverged** at {time:.3} s: {reason}"),
    }
}

/// Metrics table of one case.
fn case_table(runs: &[&PaperRun], main: &str) -> Block {
    let headers = [
        "plant",
        "controller",
        "status",
        &format!("{main} reached"),
        "error to ref",
        "ts to ref s",
        &format!("{main} peak"),
        "overshoot %",
        "ts own final s",
        &format!("own final {main}"),
        "peaks",
        "all settled s",
        "ω needed rad/s",
        "beyond rotors %",
        "effort",
    ]
    .map(str::to_string)
    .to_vec();
    let rows = runs
        .iter()
        .map(|r| {
            let (peak, os, st, fin, pk) = match r.metrics.channel(main) {
                Some(m @ ChannelMetrics::Step { info, .. }) => (
                    format!("{:.4}", info.peak_value),
                    format!("{:.2}", info.overshoot),
                    fmt_opt(info.settling_time),
                    format!("{:.4}", info.steady_state),
                    m.overshoot_peaks().unwrap_or(0).to_string(),
                ),
                _ => Default::default(),
            };
            let (reached, err, ts_ref) =
                match r.metrics.channel(main).and_then(|m| m.to_reference()) {
                    Some(f) => (
                        if f.reached { "yes" } else { "**no**" }.to_string(),
                        format!("{:+.4}", f.steady_state_error),
                        fmt_opt(f.settling_time),
                    ),
                    None => Default::default(),
                };
            let d = &r.metrics.demand;
            vec![
                r.plant.name().to_string(),
                r.variant.label().to_string(),
                status_text(&r.result.status),
                reached,
                err,
                ts_ref,
                peak,
                os,
                st,
                fin,
                pk,
                fmt_opt(r.metrics.settling_time_max()),
                format!("{:.0} (max {:.0})", d.peak_rotor_speed, d.omega_max),
                format!("{:.1}", 100.0 * d.beyond_fraction()),
                format!("{:.3}", r.metrics.control_effort),
            ]
        })
        .collect();
    Block::Table {
        headers,
        rows,
        caption: Some(format!(
            "About the reference: whether {main} entered and stayed in the band of 2 % of the step around its reference, the reference minus the final value, and when it entered the band for good. About the run's own final value (MATLAB stepinfo definitions, from the initial value; settling band 2 %): peak, overshoot, settling time and the final value itself — these describe the shape of a response, not whether it reached the target. Then the overshoot-peak count, the longest stepinfo settling time over all regulated states, the largest rotor speed the commands need (mixer without limits) against the vehicle's ω_max, the share of control updates whose command no rotor within [ω_min, ω_max] can give, and the control effort ∫‖U − U_hover‖² dt (a mixed unit: N² s from the thrust u1 plus N² m² s from the torques u2–u4). A diverged flight has no figures."
        )),
    }
}

fn regulation_table(runs: &[&PaperRun]) -> Block {
    let chans = ["x", "y", "phi", "theta", "vx", "vy", "p", "q", "r"];
    let mut headers = vec!["plant".to_string(), "controller".to_string()];
    headers.extend(chans.iter().map(|c| c.to_string()));
    let rows = runs
        .iter()
        .map(|r| {
            let mut row = vec![r.plant.name().to_string(), r.variant.label().to_string()];
            for c in chans {
                row.push(match r.metrics.channel(c) {
                    Some(m @ ChannelMetrics::Regulation { info, target, .. }) => format!(
                        "{:.3} / {} / {}",
                        target + info.peak_deviation,
                        fmt_opt(info.settling_time),
                        m.overshoot_peaks().unwrap_or(0)
                    ),
                    Some(m @ ChannelMetrics::Step { to_reference, .. }) => {
                        let i = crate::model::state::state_index(c).unwrap_or(0);
                        let target = r.result.trajectory.reference.last().map_or(0.0, |x| x[i]);
                        let far =
                            r.result
                                .trajectory
                                .x
                                .iter()
                                .map(|x| x[i])
                                .fold(target, |b, y| {
                                    if (y - target).abs() > (b - target).abs() {
                                        y
                                    } else {
                                        b
                                    }
                                });
                        format!(
                            "{far:.3} / {} / {}",
                            fmt_opt(to_reference.settling_time),
                            m.overshoot_peaks().unwrap_or(0)
                        )
                    }
                    _ => "–".to_string(),
                });
            }
            row
        })
        .collect();
    Block::Table {
        headers,
        rows,
        caption: Some(
            "Case 2 channels that start away from their target (x and y start at 1 m with reference 0): value farthest from the target / time to enter and stay within 2 % of the initial deviation (s) / overshoot peaks; – for a diverged flight."
                .to_string(),
        ),
    }
}

/// Case 2 on the quaternion body against the paper's Euler-angle equations.
fn euler_section(runs: &[PaperRun], euler: &[PaperRun]) -> Vec<Block> {
    let quat: Vec<&PaperRun> = runs
        .iter()
        .filter(|r| r.case == 2 && r.plant == crate::plants::PlantKind::Nonlinear)
        .collect();
    let outcome = |m: &crate::analysis::FlightMetrics| {
        let o = match (&m.diverged, m.success) {
            (Some(d), _) => d.clone(),
            (None, true) => "completed and reached every reference".to_string(),
            (None, false) => "completed but missed a reference".to_string(),
        };
        format!(
            "{} (peak tilt {:.1}°, rotor speed needed {:.0} rad/s against ω_max {:.0})",
            o, m.peak_tilt_deg, m.demand.peak_rotor_speed, m.demand.omega_max
        )
    };
    let rows = euler
        .iter()
        .map(|e| {
            let q = quat.iter().find(|q| q.variant == e.variant);
            vec![
                e.variant.label().to_string(),
                outcome(&e.metrics),
                q.map_or("–".to_string(), |q| outcome(&q.metrics)),
                outcome(&e.with_limits.metrics),
                q.map_or("–".to_string(), |q| outcome(&q.with_limits.metrics)),
            ]
        })
        .collect();
    let euler_all: Vec<&PaperRun> = euler.iter().collect();
    vec![
        Block::Heading {
            level: 3,
            text: "Case 2 on the paper's Euler-angle equations".to_string(),
        },
        Block::Paragraph(
            "The paper's equations integrate the Euler angles themselves; their kinematics divide by cos θ, so a flight on them must stop when |θ| reaches 89° (`nonlinear-euler`). That stop is a property of the equations, not of the airframe: the quaternion body above flies the same forces and torques through any attitude. The table sets the two side by side, without and with rotor limits.".to_string(),
        ),
        Block::Table {
            headers: [
                "controller",
                "Euler-angle equations",
                "quaternion body",
                "Euler, rotor limits",
                "quaternion, rotor limits",
            ]
            .map(str::to_string)
            .to_vec(),
            rows,
            caption: Some(
                "Case 2 outcome per controller on both nonlinear plants. Peak tilt is the angle between body z and the vertical.".to_string(),
            ),
        },
        case_table(&euler_all, "z"),
    ]
}

/// How the computation claim is judged.
fn computation_section(ops: &OpsPerUpdate) -> Vec<Block> {
    vec![
        Block::Heading {
            level: 2,
            text: "Computation per control update".to_string(),
        },
        Block::Paragraph(format!(
            "Counted, not timed, so the verdict is the same on every machine and every run (timings are for the benches, `docs/PERFORMANCE.md`). Rule: every floating-point addition, subtraction, multiplication and division of one update counts 1, as the code writes it; comparisons, clamps and branches are not counted; a sine–cosine pair is its two fdlibm kernels ({KERNEL_SIN_OPS} + {KERNEL_COS_OPS}). LQR with the tracking law: 12 subtractions for x − x_ref, 4 × 12 multiplications and 4 × 11 additions for K e, 4 subtractions from U_hover = **{}**; with the paper's injection **{}**. One PID (filtered derivative, forward-Euler integral) is {PID_OPS} operations; the cascade is {CASCADE_LOOPS} of them, the rotation of position and reference into the heading frame ({HEADING_ROTATION_OPS}) with its sine–cosine ({}), the hover thrust ({THRUST_OPS}) and the wrapped yaw setpoint ({YAW_SETPOINT_OPS}) = **{}**.",
            ops.lqr,
            ops.lqr_injection,
            KERNEL_SIN_OPS + KERNEL_COS_OPS,
            ops.pid
        )),
    ]
}

/// Every flight against its twin from a rounding-level offset of the start
/// ([`crate::scenario::sensitivity`]).
fn sensitivity_section(runs: &[PaperRun]) -> Vec<Block> {
    let label = |r: &PaperRun| {
        format!(
            "case {}, {} plant, {}",
            r.case,
            r.plant.name(),
            r.variant.label()
        )
    };
    let sensitive: Vec<String> = runs
        .iter()
        .filter(|r| r.sensitivity.sensitive)
        .map(label)
        .collect();
    let verdict = if sensitive.is_empty() {
        "No flight here is sensitive.".to_string()
    } else {
        format!(
            "Sensitive here: {}. Their settling times, overshoots and peak counts mean about one digit, and only of that flight.",
            sensitive.join("; ")
        )
    };
    vec![
        Block::Heading {
            level: 2,
            text: "How far each flight can be trusted".to_string(),
        },
        Block::Paragraph(format!(
            "Each flight is flown again from an initial x {TWIN_OFFSET:e} m further, about the size of the change a different rounding makes (another sin/cos, x·(1/m) instead of x/m). The table gives the largest deviation between the two logs (absolute for states of order one, relative for larger ones), in which state and when. Above {SENSITIVE_DEVIATION:e}, or if only one of the two diverges, a flight is **sensitive**: its printed metrics would change under a change of the code that only rounds differently. {verdict}"
        )),
        Block::Table {
            headers: [
                "case",
                "plant",
                "controller",
                "largest deviation",
                "state",
                "at (s)",
                "verdict",
            ]
            .map(str::to_string)
            .to_vec(),
            rows: runs
                .iter()
                .map(|r| {
                    let s = &r.sensitivity;
                    vec![
                        r.case.to_string(),
                        r.plant.name().to_string(),
                        r.variant.label().to_string(),
                        format!("{:.1e}", s.max_deviation),
                        s.state.to_string(),
                        format!("{:.3}", s.time),
                        if s.sensitive {
                            format!("**{}**", s.verdict())
                        } else {
                            s.verdict().to_string()
                        },
                    ]
                })
                .collect(),
            caption: Some(format!(
                "Each flight against its twin from x0 + {TWIN_OFFSET:e} m."
            )),
        },
    ]
}

fn gain_table(paper: &Gain, a: &Gain, b: &Gain) -> Block {
    let mut rows = Vec::new();
    for r in 0..4 {
        for c in 0..12 {
            if paper[(r, c)].abs() > 1e-9 || a[(r, c)].abs() > 1e-3 || b[(r, c)].abs() > 1e-3 {
                rows.push(vec![
                    format!("K(u{}, {})", r + 1, STATE_NAMES[c]),
                    format!("{:.2}", paper[(r, c)]),
                    format!("{:.4}", a[(r, c)]),
                    format!("{:.4}", b[(r, c)]),
                ]);
            }
        }
    }
    Block::Table {
        headers: vec![
            "entry".to_string(),
            "paper eq. (27)".to_string(),
            "computed, Q in A-matrix order".to_string(),
            "computed, Q in eq. (13) order".to_string(),
        ],
        rows,
        caption: Some(
            "The paper's printed K (mapped to eq. (13) state order) beside the CARE solution for both readings of Q's diagonal. Entries that are zero in all three are omitted."
                .to_string(),
        ),
    }
}

/// The rate of the trajectory CSVs by default (Hz): what the figures need
/// (a 15 s flight over 1500 px), a tenth of the 1 kHz log the metrics use.
pub const CSV_RATE_HZ: f64 = 100.0;

/// How densely the trajectory CSVs are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CsvRate {
    /// At [`CSV_RATE_HZ`] (the whole report stays within about 20 MB).
    #[default]
    Figures,
    /// Every logged sample (1 kHz; about ten times larger).
    Full,
}

/// The paper presets' log period (s).
const LOG_PERIOD: f64 = PAPER_DT * PAPER_LOG_EVERY as f64;

/// Writes the reproduction `study` under `dir`: the figures (SVG and PNG),
/// one trajectory CSV per flight at `rate`, `metrics.json`, `report.md`
/// and `report.html`. Returns the files written.
pub fn write(dir: &Path, study: &PaperStudy, rate: CsvRate) -> Result<Vec<PathBuf>, ReportError> {
    let csv_every = match rate {
        CsvRate::Figures => ((1.0 / CSV_RATE_HZ) / LOG_PERIOD).round().max(1.0) as usize,
        CsvRate::Full => 1,
    };
    let PaperStudy {
        runs,
        euler_case2,
        margins,
        ..
    } = study;
    // Two rayon tasks side by side: the figures (built, then rendered in
    // parallel), the margins section with its figures and the document
    // made of them; and the trajectories (formatted and written in
    // parallel) with `metrics.json`. Each file's bytes depend only on the
    // study, and `files` lists them in the same order whatever the
    // scheduling: flight figures, CSVs, `metrics.json`, margin figures,
    // `report.md`, `report.html`.
    let csv_rel = |r: &PaperRun| format!("case{}/{}.csv", r.case, r.stem());
    let (document, data) = rayon::join(
        || -> Result<_, ReportError> {
            let mut margin_files = Vec::new();
            let (figures, margins_section) = rayon::join(
                || figure_files(dir, runs),
                || super::margins::paper_section(dir, margins, &mut margin_files),
            );
            let figures = figures?;
            let doc = build_document(study, &figures.rendered, &figures.omitted, margins_section?);
            let (md, html) = rayon::join(|| render_markdown(&doc), || render_html(&doc));
            Ok((figures.files, margin_files, md, html))
        },
        || -> Result<_, ReportError> {
            let mut files = trajectory_files(dir, runs, euler_case2, csv_every, &csv_rel)?;
            let metrics = metrics_json(study, csv_every, &csv_rel);
            write_listed(
                &dir.join("metrics.json"),
                &serde_json::to_vec_pretty(&metrics)?,
                &mut files,
            )?;
            Ok(files)
        },
    );
    let (mut files, margin_files, md, html) = document?;
    files.extend(data?);
    files.extend(margin_files);
    for (name, text) in [("report.md", md), ("report.html", html)] {
        write_listed(&dir.join(name), text.as_bytes(), &mut files)?;
    }
    Ok(files)
}

/// `metrics.json`: the settings, every run's record (its CSV under
/// `csv_rel`), the claims, gains, sampled-data check and margins.
fn metrics_json(
    study: &PaperStudy,
    csv_every: usize,
    csv_rel: &dyn Fn(&PaperRun) -> String,
) -> serde_json::Value {
    let PaperStudy {
        params,
        runs,
        claims,
        gains,
        sampled,
        ops_per_update,
        euler_case2,
        margins,
    } = study;
    let mut records = Vec::new();
    for r in runs.iter().chain(euler_case2) {
        records.push(RunRecord {
            case: r.case,
            plant: r.plant.name(),
            controller: r.variant.name(),
            csv: csv_rel(r),
            status: &r.result.status,
            elapsed_time: r.result.final_time,
            metrics: &r.metrics,
            sensitivity: &r.sensitivity,
            with_rotor_limits: LimitedRecord {
                status: &r.with_limits.result.status,
                metrics: &r.with_limits.metrics,
            },
        });
    }
    serde_json::json!({
        "generator": format!("quadlab {}", env!("CARGO_PKG_VERSION")),
        "settings": {
            "dt": PAPER_DT,
            "control_period": PAPER_DT,
            "duration": PAPER_DURATION,
            "log_period": LOG_PERIOD,
            "csv_period": LOG_PERIOD * csv_every as f64,
            "params": params,
            "pid": CascadeOptions::default(),
            "lqr": LqrOptions::default(),
            "value_tolerance": VALUE_TOLERANCE,
            "time_tolerance": TIME_TOLERANCE,
        },
        "runs": records,
        "claims": claims,
        "gains": Gains {
            paper_printed: rows(&gains.paper_printed),
            computed_q_paper_a: rows(&gains.q_paper_a),
            computed_q_eq13: rows(&gains.q_eq13),
            residual_q_paper_a: gains.residual_q_paper_a,
            residual_q_eq13: gains.residual_q_eq13,
        },
        "ops_per_update": ops_per_update,
        "sampled_data": sampled,
        "margins": margins,
    })
}

/// A flight figure with its SVG text and PNG bytes.
type RenderedFigure = (PaperFigure, String, Vec<u8>);

/// The flight figures, rendered and written.
struct FigureFiles {
    /// Each figure with its SVG text and PNG bytes.
    rendered: Vec<RenderedFigure>,
    /// The notes on the figures left out (`PaperFigures::omitted`).
    omitted: Vec<(usize, String)>,
    /// The files written: each figure's SVG and PNG.
    files: Vec<PathBuf>,
}

/// The flight figures of `runs` (built, then rendered to SVG and PNG in
/// parallel), written under `dir`.
fn figure_files(dir: &Path, runs: &[PaperRun]) -> Result<FigureFiles, ReportError> {
    let PaperFigures { figures, omitted } = paper_figures(runs);
    let rendered: Vec<RenderedFigure> = figures
        .into_par_iter()
        .map(|f| {
            let svg = render_svg(&f.figure, FIGURE_SIZE)?;
            let png = render_png(&f.figure, FIGURE_SIZE)?;
            Ok((f, svg, png))
        })
        .collect::<Result<_, quadlab_render::plot::PlotError>>()?;
    let mut files = Vec::new();
    for (f, svg, png) in &rendered {
        for (ext, bytes) in [("svg", svg.as_bytes()), ("png", png.as_slice())] {
            let p = dir.join("figures").join(format!("{}.{ext}", f.stem));
            write_listed(&p, bytes, &mut files)?;
        }
    }
    Ok(FigureFiles {
        rendered,
        omitted,
        files,
    })
}

/// One trajectory CSV per flight of `runs` and `euler_case2` at every
/// `csv_every`-th logged sample (formatted and written in parallel), under
/// `dir`: the files written, in the runs' order.
fn trajectory_files(
    dir: &Path,
    runs: &[PaperRun],
    euler_case2: &[PaperRun],
    csv_every: usize,
    csv_rel: &(dyn Fn(&PaperRun) -> String + Sync),
) -> Result<Vec<PathBuf>, ReportError> {
    let all: Vec<&PaperRun> = runs.iter().chain(euler_case2).collect();
    all.par_iter()
        .map(|r| {
            let p = dir.join(csv_rel(r));
            let csv = trajectory_csv::to_csv_every(&r.result.trajectory, csv_every)?;
            write_atomic(&p, &csv.into_bytes()).map_err(|source| ReportError::Io {
                path: p.display().to_string(),
                source,
            })?;
            Ok(p)
        })
        .collect()
}

fn build_document(
    study: &PaperStudy,
    figures: &[RenderedFigure],
    omitted: &[(usize, String)],
    margins_section: Vec<Block>,
) -> Document {
    let PaperStudy {
        runs,
        euler_case2,
        ops_per_update: ops,
        claims,
        gains,
        sampled,
        ..
    } = study;
    let (paper_k, k_a, k_b) = (&gains.paper_printed, &gains.q_paper_a, &gains.q_eq13);
    let mut b = vec![
        Block::Paragraph(format!(
            "This report reproduces \"A Comparative Study Between a Classical and Optimal Controller for a Quadrotor\" (Saraf, Gupta, Parimi): the six-loop PID cascade of Table II and the LQR of eqs. (25)–(26) on the Table I quadrotor, in the paper's three cases. Every case is flown on the **linear** state-space model about hover (what the paper most likely simulated) and on the **nonlinear** rigid body (the forces and torques of eqs. 1–6, attitude integrated as a unit quaternion, so no attitude is singular; the controllers see ZYX Euler angles derived from it), by the PID cascade, by LQR with the tracking law `U = U_hover − K(x − x_ref)`, and by LQR with the paper-faithful reference injection `U = U_hover + r − Kx`. Plant step and control period {} µs (the paper ran Simulink continuously; see the sampled-data section), {} s per flight, logged at 1 kHz. Like the paper, the flights have no rotor limits; each is flown a second time with the limits of a real vehicle (rotor speeds within [ω_min, ω_max], ω_max from the thrust-to-weight ratio) and every verdict is given for both. Case 2 is also flown on the paper's own Euler-angle equations (`nonlinear-euler`).",
            PAPER_DT * 1e6,
            PAPER_DURATION
        )),
        Block::Heading {
            level: 2,
            text: CLAIMS_HEADING.to_string(),
        },
        Block::Paragraph(format!(
            "A value claim holds within {:.0} % of the paper's number, a time claim within {:.0} %; \"no overshoot\" means below the 2 % settling band. A flight that diverged never supports a claim. Settling times and final values quoted for the paper's claims are the MATLAB stepinfo figures, about the run's own final value (what the paper reports); whether a flight reached its reference is in the case tables. \"With rotor limits\" is the verdict on the same flights with the rotors limited to what the vehicle can give; \"beyond the rotors\" names the flights the claim rests on whose commands no rotor within [ω_min, ω_max] can give. Where the paper's LQR numbers are those of the reference injection (case 1: z settles at 0.34), the injection variant is the one checked; elsewhere \"LQR\" is the tracking law.",
            VALUE_TOLERANCE * 100.0,
            TIME_TOLERANCE * 100.0
        )),
        Block::Table {
            headers: [
                "section",
                "claim",
                "paper",
                "linear plant",
                "nonlinear plant",
                "verdict",
                "with rotor limits",
                "verdict with rotor limits",
                "beyond the rotors",
            ]
            .map(str::to_string)
            .to_vec(),
            rows: claims
                .iter()
                .map(|c| {
                    vec![
                        c.section.to_string(),
                        c.claim.to_string(),
                        c.paper.clone(),
                        c.linear.clone(),
                        c.nonlinear.clone(),
                        format!("**{}**", c.verdict.label()),
                        c.with_limits.clone(),
                        format!("**{}**", c.verdict_with_limits.label()),
                        if c.beyond_rotors.is_empty() {
                            "within the rotors".to_string()
                        } else {
                            format!("⚠ {}", c.beyond_rotors)
                        },
                    ]
                })
                .collect(),
            caption: Some(
                "Every number and conclusion the paper states, against the simulation.".to_string(),
            ),
        },
    ];
    for case in 1..=3 {
        let rs: Vec<&PaperRun> = runs.iter().filter(|r| r.case == case).collect();
        b.push(Block::Heading {
            level: 2,
            text: format!("Case {case}"),
        });
        if let Some(first) = rs.first() {
            b.push(Block::Paragraph(first.scenario.description.clone()));
        }
        b.push(case_table(&rs, "z"));
        if case == 2 {
            b.push(regulation_table(&rs));
            b.extend(euler_section(runs, euler_case2));
        }
        if case == 3 {
            b.push(case_table(&rs, "psi"));
        }
        let notes: Vec<String> = omitted
            .iter()
            .filter(|(c, _)| *c == case)
            .map(|(_, n)| n.clone())
            .collect();
        if !notes.is_empty() {
            b.push(Block::Paragraph(notes.join(" ")));
        }
        for (f, svg, _) in figures.iter().filter(|(f, _, _)| f.case == case) {
            b.push(Block::figure(
                &f.figure,
                svg.clone(),
                format!("figures/{}.svg", f.stem),
                f.caption.clone(),
            ));
        }
    }
    b.extend(sensitivity_section(runs));
    b.extend(computation_section(ops));
    b.push(Block::Heading {
        level: 2,
        text: "\"LQR is more robust than PID\"".to_string(),
    });
    b.push(Block::Paragraph(
        "The paper asserts it without testing it, and three nominal flights cannot decide it. It is judged in the robustness report (`quadlab robustness`) from Monte Carlo success rates, with 95 % Wilson intervals, on the example scenarios.".to_string(),
    ));
    b.push(Block::Heading {
        level: 2,
        text: "Both tuned to one specification".to_string(),
    });
    b.push(Block::Paragraph(
        "The paper compares a hand-tuned PID with an LQR of chosen weights. The fair question — which structure is better for a real vehicle when each is designed as well as it can be — is answered by the comparison report: the paper's PID, and a PID cascade and an LQI (LQR with integral action, designed for the 30 ms motor lag) each tuned by `quadlab tune` with the same specification and budget (`tuning/fair-pid.toml`, `tuning/fair-lqi.toml`), flown on this report's three cases on the nonlinear plant with rotor limits, the motor lag and 500 Hz control, and on the robustness sweeps, with success rates, metrics, margins, effort and its verdict. Run `quadlab compare tuning/fair-compare.toml --out results/compare`; the report is `results/compare/report.html`: [the comparison report](../compare/report.html) from this report's default folder `results/paper`. Its numbers are not repeated here: they come from that run.".to_string(),
    ));
    b.push(Block::Heading {
        level: 2,
        text: "LQR gains: paper vs computed".to_string(),
    });
    b.push(Block::Paragraph(format!(
        "Reading Q's printed diagonal in the order of the paper's A matrix `[x y z ẋ ẏ ż φ θ ψ p q r]` reproduces the magnitudes of the printed diagonal-type gains: K(u1, z) = {:.4} (paper 1.3), K(u4, ψ) = {:.2} (paper 100), K(u3, x) = {:.2} (paper 707), K(u2, y) = {:.2} (paper −447). Its cross terms (velocity and angle gains) do not reproduce. In eq. (13) order K(u1, z) is the same but the angle and velocity weights swap.",
        k_a[(0, idx::Z)],
        k_a[(3, idx::PSI)],
        k_a[(2, idx::X)],
        k_a[(1, idx::Y)]
    )));
    b.push(gain_table(paper_k, k_a, k_b));
    b.push(Block::Heading {
        level: 2,
        text: "Sampled-data stability of the paper's gains".to_string(),
    });
    let lim = |c: &SampledDataCheck| {
        c.limit
            .max_stable_period()
            .map_or("none found up to 1 s".to_string(), |p| {
                format!("{:.3} ms ({:.0} Hz)", p * 1e3, 1.0 / p)
            })
    };
    b.push(Block::Paragraph(format!(
        "The paper simulated in continuous time. Implemented digitally with a zero-order hold, the same gains are stable only up to a control period: for the LQR (R = diag(1, 1e-3, 1e-3, 1e-3) puts its fastest closed-loop pole near −2.9·10⁴ rad/s) the longest stable period is **{}**, for the PID cascade (exact discrete model: plant, six PIDs with forward-Euler integrators and derivative filters) **{}**. At 1 kHz the LQR loop has spectral radius {:.3} (unstable), the PID loop {:.6}. At this report's {} µs: LQR {:.6}, PID {:.8}. A discrete LQR designed at the control period (`quadlab lqr --discrete T`, controller `dlqr`) is stable at the period it is designed for.",
        lim(&sampled.lqr),
        lim(&sampled.pid),
        sampled.lqr_rho_at_1khz,
        sampled.pid_rho_at_1khz,
        PAPER_DT * 1e6,
        sampled.lqr.spectral_radius,
        sampled.pid.spectral_radius,
    )));
    b.extend(margins_section);
    b.push(Block::Paragraph(format!(
        "Controllers compared: {}. Trajectories: `case<N>/<plant>-<controller>.csv`; every number of this report is in `metrics.json`.",
        VARIANTS.map(|v| v.label()).join(", ")
    )));
    let claims_anchor = slug(CLAIMS_HEADING);
    let summary = claims
        .iter()
        .map(|c| {
            verdicts::line(
                format!(
                    "{} ({}; with rotor limits: {})",
                    c.claim,
                    c.section,
                    c.verdict_with_limits.label()
                ),
                c.verdict.label(),
                &b,
                &claims_anchor,
            )
        })
        .collect();
    b.splice(
        0..0,
        [
            Block::Verdicts(summary),
            verdicts::errata_sentence("results/paper"),
        ],
    );
    Document {
        title: "quadlab: reproduction of the PID vs LQR quadrotor study".to_string(),
        blocks: b,
    }
}
