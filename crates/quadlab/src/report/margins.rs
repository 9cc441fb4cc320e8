//! The margins sections of the reports: tables of gain, phase, delay and
//! disk margins and the frequency-response figures of the loops broken at
//! the plant input ([`crate::analysis::loops`]), built with the render
//! crate's generic `Figure`/`Panel`/`Series`.
//!
//! Figures (loop at a time at the plant input, one panel per wrench channel):
//!
//! * **Bode**: `20 log₁₀ |L_i(jω)|` (dB) and the unwrapped phase `∠L_i`
//!   (degrees) against ω (log axis), with the 0 dB and −180° lines; each
//!   curve's marker sits at its gain crossover (its phase margin);
//! * **Nyquist**: `L_i(jω)` for ω > 0 (clipped to `|L| ≤ 4`), the unit
//!   circle and, per loop, the exclusion disk of its disk margin: the
//!   perturbed loop `f L` stays stable for every `f` of the symmetric disk
//!   of radius α iff `L` avoids `{−1/f}`, the disk on the real-axis segment
//!   `[−1/γ_min, −1/γ_max]` (`γ_min, γ_max` the disk gain margins);
//! * **sensitivity**: `|S_i| = |1/(1 + L_i)|` and `|T_i| = |L_i/(1 + L_i)|`
//!   (dB) against ω; the peak of `|S_i − 1/2|` sets the disk margin
//!   `α = 1/max |S_i − 1/2|`.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::Complex;
use rayon::prelude::*;

use super::{ReportError, write_listed};
use crate::analysis::loops::{BreakPoint, INPUT_CHANNEL_NAMES, LoopAnalysis, LoopForm, LoopPath};
use crate::controllers::DesignContext;
use crate::model::QuadParams;
use crate::studies::paper::margins::{
    ChannelSummary, ControllerMargins, DiskSummary, LoopSummary, PaperMargins, named_margins,
};
use quadlab_render::document::Block;
use quadlab_render::palette::{REFERENCE, controller_color};
use quadlab_render::plot::{Figure, LineStyle, Panel, Series, render_png, render_svg};

/// Points of the plotted frequency grid.
const PLOT_POINTS: usize = 600;
/// Lowest plotted frequency (rad/s).
const PLOT_W_MIN: f64 = 1e-2;
/// Highest plotted frequency of a continuous loop (rad/s); a sampled loop
/// stops at π/T.
const PLOT_W_MAX: f64 = 1e6;
/// Nyquist curves are drawn where `|L| ≤` this.
const NYQUIST_CLIP: f64 = 4.0;
/// Size of the Bode figure (px); the others are [`FIGURE_SIZE`].
const BODE_SIZE: (u32, u32) = (1500, 1800);
/// Size of the Nyquist and sensitivity figures (px).
const FIGURE_SIZE: (u32, u32) = (1500, 1100);

/// Three decimals, or three significant digits below 0.01 and above 10⁴.
fn num(v: f64) -> String {
    if v != 0.0 && !(0.01..1e4).contains(&v.abs()) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

fn gm(lower: Option<f64>, upper: Option<f64>) -> (String, String) {
    (
        lower.map_or("0 (none)".into(), num),
        upper.map_or("∞".into(), num),
    )
}

fn disk_text(d: &DiskSummary) -> (String, String, String) {
    (
        d.alpha.map_or("∞".into(), num),
        format!(
            "[{}, {}]",
            num(d.gain_lower),
            d.gain_upper.map_or("∞".into(), num)
        ),
        format!("±{:.1}°", d.phase_deg),
    )
}

fn design(controller: &str) -> &str {
    match controller {
        "pid" => "PID",
        "lqr" => "LQR",
        "dlqr" => "DLQR",
        other => other,
    }
}

fn label(controller: &str, form: LoopForm) -> String {
    let name = design(controller);
    match form {
        LoopForm::Continuous => format!("{name} (continuous)"),
        LoopForm::Sampled => format!("{name} (sampled)"),
    }
}

fn delay_text(s: Option<f64>) -> String {
    s.map_or("–".into(), |s| {
        if s < 1e-3 {
            format!("{:.1} µs", s * 1e6)
        } else {
            format!("{:.2} ms", s * 1e3)
        }
    })
}

/// Table rows of one loop at the plant input: one per channel, then the
/// multiloop disk margin; an unstable loop is one row saying so.
fn input_rows(name: &str, period: f64, l: &LoopSummary) -> Vec<Vec<String>> {
    let form = match l.form {
        LoopForm::Continuous => "continuous".to_string(),
        LoopForm::Sampled if period >= 1e-3 => format!("T = {} ms", period * 1e3),
        LoopForm::Sampled => format!("T = {} µs", period * 1e6),
    };
    if let Some([re, im]) = l.unstable_pole {
        let mut row = vec![
            name.to_string(),
            form,
            "all".into(),
            format!(
                "**unstable** (pole {re:.4}{im:+.4}i{}): no margin",
                if l.form == LoopForm::Sampled {
                    format!(", |z| = {:.4}", re.hypot(im))
                } else {
                    String::new()
                }
            ),
        ];
        row.resize(10, String::new());
        return vec![row];
    }
    let mut rows: Vec<Vec<String>> = l
        .channels
        .iter()
        .map(|c: &ChannelSummary| {
            let (lo, hi) = gm(c.gain_margin_lower, c.gain_margin_upper);
            let (a, dg, dp) = disk_text(&c.disk);
            vec![
                name.to_string(),
                form.clone(),
                c.channel.to_string(),
                lo,
                hi,
                match (c.phase_margin_deg, c.phase_margin_frequency) {
                    (Some(p), Some(w)) => format!("{p:.1}° @ {} rad/s", num(w)),
                    _ => "–".into(),
                },
                delay_text(c.delay_margin_s),
                a,
                dg,
                dp,
            ]
        })
        .collect();
    if let Some(d) = &l.multiloop_disk {
        let (a, dg, dp) = disk_text(d);
        rows.push(vec![
            name.to_string(),
            form,
            "**all 4 at once**".into(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            format!("**{a}**"),
            dg,
            dp,
        ]);
    }
    rows
}

/// The margins table of the loops at the plant input of `controllers`.
pub fn input_table(controllers: &[ControllerMargins], caption: String) -> Block {
    let rows = controllers
        .iter()
        .flat_map(|c| {
            c.loops
                .iter()
                .filter(|l| l.at == BreakPoint::PlantInput)
                .flat_map(|l| input_rows(design(c.controller), c.period, l))
                .collect::<Vec<_>>()
        })
        .collect();
    Block::Table {
        headers: [
            "design",
            "loop",
            "channel",
            "GM low",
            "GM high",
            "PM",
            "delay margin",
            "disk α",
            "disk GM",
            "disk PM",
        ]
        .map(str::to_string)
        .to_vec(),
        rows,
        caption: Some(caption),
    }
}

/// The plotted frequencies of a loop: log-spaced from [`PLOT_W_MIN`] to
/// [`PLOT_W_MAX`], or to π/T for a sampled loop.
fn plot_grid(a: &LoopAnalysis) -> Vec<f64> {
    let hi = a.system.dt().map_or(PLOT_W_MAX, |t| PI / t);
    let (l0, l1) = (PLOT_W_MIN.log10(), hi.log10());
    (0..PLOT_POINTS)
        .map(|i| 10f64.powf(l0 + (l1 - l0) * i as f64 / (PLOT_POINTS - 1) as f64))
        .collect()
}

/// Phase in degrees, unwrapped along the curve (NaN gaps restart it).
fn unwrapped_phase_deg(l: &[Complex<f64>]) -> Vec<f64> {
    let mut out = Vec::with_capacity(l.len());
    let mut prev: Option<f64> = None;
    for v in l {
        let p = v.arg().to_degrees();
        let p = match prev {
            Some(q) if p.is_finite() => p - 360.0 * ((p - q) / 360.0).round(),
            _ => p,
        };
        prev = p.is_finite().then_some(p);
        out.push(p);
    }
    // Start the curve in (−360°, 0°]: the −180° line is then the critical one.
    if let Some(first) = out.iter().copied().find(|p| p.is_finite()) {
        let shift = 360.0 * ((first + 180.0) / 360.0).round();
        for p in &mut out {
            *p -= shift;
        }
    }
    out
}

fn db(v: f64) -> f64 {
    20.0 * v.log10()
}

/// One plotted loop: its label, colour, dash and the analysis.
struct Curve<'a> {
    label: String,
    controller: &'static str,
    dash: LineStyle,
    analysis: &'a LoopAnalysis,
}

fn curves(controllers: &[ControllerMargins]) -> Vec<Curve<'_>> {
    controllers
        .iter()
        .flat_map(|c| {
            c.analyses
                .iter()
                .filter(|a| a.at == BreakPoint::PlantInput)
                .map(move |a| Curve {
                    label: label(c.controller, a.form),
                    controller: c.controller,
                    dash: match a.form {
                        LoopForm::Continuous => LineStyle::Dashed,
                        LoopForm::Sampled => LineStyle::Solid,
                    },
                    analysis: a,
                })
        })
        .collect()
}

/// Bode, Nyquist and sensitivity figures of the loops at the plant input.
pub fn input_figures(
    controllers: &[ControllerMargins],
    title: &str,
) -> [(Figure, &'static str); 3] {
    let cs = curves(controllers);
    let mut bode = Vec::new();
    let mut nyquist = Vec::new();
    let mut sens = Vec::new();
    for (ch, name) in INPUT_CHANNEL_NAMES.iter().enumerate() {
        let mut mag = Panel::new(format!("{name}: |L|"), "ω [rad/s]", "|L| [dB]")
            .with_log_x()
            .with_hline(0.0, "");
        let mut phase = Panel::new(format!("{name}: phase of L"), "ω [rad/s]", "∠L [deg]")
            .with_log_x()
            .with_hline(-180.0, "")
            .with_hline(180.0, "");
        let mut ny = Panel::new(format!("{name}: Nyquist"), "Re L", "Im L");
        let mut st = Panel::new(
            format!("{name}: |S| (solid), |T| (dotted)"),
            "ω [rad/s]",
            "[dB]",
        )
        .with_log_x()
        .with_hline(0.0, "");
        let circle: Vec<f64> = (0..=360).map(|k| f64::from(k).to_radians()).collect();
        ny = ny.with_series(
            Series::new(
                "unit circle",
                circle.iter().map(|t| t.cos()).collect(),
                circle.iter().map(|t| t.sin()).collect(),
            )
            .with_color(REFERENCE)
            .with_dash(LineStyle::Dotted),
        );
        for c in &cs {
            let Some(pos) = c.analysis.report.loops.iter().position(|l| l.channel == ch) else {
                continue;
            };
            let lm = &c.analysis.report.loops[pos];
            let w = plot_grid(c.analysis);
            let l = c.analysis.response(ch, &w);
            let color = controller_color(c.controller);
            let series = |label: String, y: Vec<f64>| {
                Series::new(label, w.clone(), y)
                    .with_color(color)
                    .with_dash(c.dash)
            };
            let mut m = series(c.label.clone(), l.iter().map(|v| db(v.norm())).collect());
            let mut p = series(c.label.clone(), unwrapped_phase_deg(&l));
            // Markers at the gain crossover of the phase margin (its value
            // is in the table; unlabelled, so one legend entry per loop).
            if let Some(wc) = lm.classical.phase_margin_frequency {
                m = m.with_marker_at(wc, "");
                p = p.with_marker_at(wc, "");
            }
            mag = mag.with_series(m);
            phase = phase.with_series(p);
            let clip = |v: &Complex<f64>| v.norm() <= NYQUIST_CLIP;
            ny = ny.with_series(
                Series::new(
                    c.label.clone(),
                    l.iter()
                        .map(|v| if clip(v) { v.re } else { f64::NAN })
                        .collect(),
                    l.iter()
                        .map(|v| if clip(v) { v.im } else { f64::NAN })
                        .collect(),
                )
                .with_color(color)
                .with_dash(c.dash),
            );
            let d = &lm.disk;
            if d.gain_margin_lower > 0.0 {
                let a = -1.0 / d.gain_margin_lower;
                let b = d.gain_margin_upper.map_or(0.0, |g| -1.0 / g);
                let (cx, r) = ((a + b) / 2.0, (b - a).abs() / 2.0);
                let disk: Vec<Complex<f64>> = circle
                    .iter()
                    .map(|t| Complex::new(cx + r * t.cos(), r * t.sin()))
                    .map(|z| {
                        if clip(&z) {
                            z
                        } else {
                            Complex::new(f64::NAN, 0.0)
                        }
                    })
                    .collect();
                ny = ny.with_series(
                    Series::new(
                        format!("{} disk", c.label),
                        disk.iter().map(|z| z.re).collect(),
                        disk.iter().map(|z| z.im).collect(),
                    )
                    .with_color(color)
                    .with_dash(LineStyle::Dotted),
                );
            }
            let one = Complex::new(1.0, 0.0);
            st = st
                .with_series(series(
                    c.label.clone(),
                    l.iter().map(|v| db((one / (one + v)).norm())).collect(),
                ))
                .with_series(
                    // Unlabelled: the panel title says dotted is |T|.
                    series(
                        String::new(),
                        l.iter().map(|v| db((v / (one + v)).norm())).collect(),
                    )
                    .with_dash(LineStyle::Dotted),
                );
        }
        bode.push(mag);
        bode.push(phase);
        nyquist.push(ny);
        sens.push(st);
    }
    [
        (
            Figure {
                title: format!("{title}: Bode of the loops at the plant input"),
                panels: bode,
                columns: 2,
            },
            "bode",
        ),
        (
            Figure {
                title: format!("{title}: Nyquist, unit circle and disk-margin disks"),
                panels: nyquist,
                columns: 2,
            },
            "nyquist",
        ),
        (
            Figure {
                title: format!("{title}: sensitivity S and complementary sensitivity T"),
                panels: sens,
                columns: 2,
            },
            "sensitivity",
        ),
    ]
}

/// Renders the three figures as `figures/<stem>-{bode,nyquist,sensitivity}.{svg,png}`
/// under `dir` and returns their figure blocks.
fn figure_blocks(
    dir: &Path,
    stem: &str,
    controllers: &[ControllerMargins],
    title: &str,
    files: &mut Vec<PathBuf>,
) -> Result<Vec<Block>, ReportError> {
    // Rendered in parallel (each figure's bytes depend only on the
    // figure), written in order.
    let rendered = input_figures(controllers, title)
        .into_par_iter()
        .map(|(fig, kind)| {
            let size = if kind == "bode" {
                BODE_SIZE
            } else {
                FIGURE_SIZE
            };
            let svg = render_svg(&fig, size)?;
            let png = render_png(&fig, size)?;
            Ok((fig, kind, svg, png))
        })
        .collect::<Result<Vec<_>, quadlab_render::plot::PlotError>>()?;
    let mut blocks = Vec::new();
    for (fig, kind, svg, png) in rendered {
        let file = format!("figures/{stem}-{kind}.svg");
        write_listed(&dir.join(&file), svg.as_bytes(), files)?;
        write_listed(&dir.join(format!("figures/{stem}-{kind}.png")), &png, files)?;
        let caption = match kind {
            "bode" => {
                "Loop at a time at the plant input (the other channels closed): |L| and phase; dashed: continuous loop, solid: sampled at the control period. Markers at the gain crossovers (phase margins)."
            }
            "nyquist" => {
                "Nyquist curves (ω > 0, |L| ≤ 4) with the unit circle and, per loop, the disk its disk margin keeps clear of: the curve touches its disk at the peak of |S − 1/2|."
            }
            _ => "|S| = |1/(1 + L)| (solid) and |T| = |L/(1 + L)| (dotted) of each input loop.",
        };
        blocks.push(Block::figure(&fig, svg, file, caption));
    }
    Ok(blocks)
}

/// The paper report's margins section: the table of the loops at the plant
/// input of the PID cascade and both LQRs (continuous and sampled), the
/// multiloop disk margins, and the Bode, Nyquist and sensitivity figures,
/// written under `dir` (listed in `files`).
///
/// # Errors
/// A figure cannot be rendered or written.
pub fn paper_section(
    dir: &Path,
    m: &PaperMargins,
    files: &mut Vec<PathBuf>,
) -> Result<Vec<Block>, ReportError> {
    let period = m.controllers.first().map_or(0.0, |c| c.period);
    let weakest = |name: &str| {
        m.controllers
            .iter()
            .find(|c| c.controller == name)
            .and_then(|c| {
                c.loops
                    .iter()
                    .find(|l| l.at == BreakPoint::PlantInput && l.form == LoopForm::Sampled)
            })
            .and_then(|l| l.multiloop_disk.as_ref())
            .map_or("–".to_string(), |d| {
                format!(
                    "α = {} (gain {}, phase {})",
                    disk_text(d).0,
                    disk_text(d).1,
                    disk_text(d).2
                )
            })
    };
    let mut b = vec![
        Block::Heading {
            level: 2,
            text: "Robustness margins of the three designs".to_string(),
        },
        Block::Paragraph(format!(
            "The paper calls the LQR \"more robust\" without measuring it. Here each design's loop is broken at the plant input, one wrench channel at a time with the other three closed (MATLAB `allmargin`/`diskmargin` conventions, negative feedback L = −controller ∘ plant): gain margins below and above 1, phase margin, delay margin, and the symmetric disk margin α (gain and phase variations tolerated simultaneously); the last row of each loop is the disk margin for independent perturbations of all four channels at once. Continuous: the static gain acting continuously (the classical LQR loop K(sI − A)⁻¹B); sampled: the discrete loop at this report's control period {} µs with a zero-order hold — the only form the PID cascade, which has internal state, has. Every loop comes from the controller's own linear model (`quadlab margins paper-case1 --controller pid` prints them all, with the loops at the measured output). Simultaneous disk margin at the sampled plant input: PID {}, LQR {}, DLQR {}.",
            period * 1e6,
            weakest("pid"),
            weakest("lqr"),
            weakest("dlqr"),
        )),
        input_table(
            &m.controllers,
            "Margins at the plant input (F, τφ, τθ, τψ). The continuous LQR has the guaranteed [1/2, ∞) gain and 60° phase margins; the PID cascade's attitude loops have the smallest.".to_string(),
        ),
    ];
    b.extend(figure_blocks(
        dir,
        "margins",
        &m.controllers,
        "Margins",
        files,
    )?);
    Ok(b)
}

/// Control period of the robustness scenarios (s).
pub const ROBUSTNESS_PERIOD: f64 = 2e-3;
/// Motor time constant of the robustness scenarios (s).
pub const ROBUSTNESS_MOTOR_LAG: f64 = 0.03;

/// The robustness report's margins section: the loops at the plant input
/// of the PID cascade, the LQR and the DLQR at the scenarios' 500 Hz
/// control period, without and with the 30 ms motor lag in the loop (a
/// first-order lag on each rotor channel), so a failure in flight can be
/// read off a margin: the lag eats the phase margin of the fast attitude
/// loops, or destabilizes them outright.
///
/// # Errors
/// A margin analysis fails for another reason than instability.
pub fn robustness_section(params: &QuadParams) -> Result<Vec<Block>, ReportError> {
    let ctx = DesignContext {
        params: *params,
        control_period: ROBUSTNESS_PERIOD,
    };
    let mut plain = Vec::new();
    let mut lagged = Vec::new();
    for name in ["pid", "lqr", "dlqr"] {
        plain.push(named_margins(name, &ctx, LoopPath::default())?);
        lagged.push(named_margins(
            name,
            &ctx,
            LoopPath {
                sensor_delay_steps: 0,
                motor_time_constant: ROBUSTNESS_MOTOR_LAG,
            },
        )?);
    }
    Ok(vec![
        Block::Heading {
            level: 2,
            text: "Why flights fail: margins at 500 Hz with the motor lag".to_string(),
        },
        Block::Paragraph(format!(
            "The loops at the plant input about hover, sampled at the scenarios' {} Hz control rate, first with ideal rotors, then with the {} ms motor lag as a first-order lag on each rotor channel (`quadlab margins scenarios/gust.toml --controller pid` prints every loop). A design whose sampled loop is unstable here cannot hover at all; a small phase or delay margin on τφ/τθ is the attitude loop the lag pushes over the edge. The continuous rows are the LQR's textbook margins, which the sampled loop does not keep.",
            1.0 / ROBUSTNESS_PERIOD,
            ROBUSTNESS_MOTOR_LAG * 1e3
        )),
        input_table(
            &plain,
            format!("Ideal rotors, {} Hz.", 1.0 / ROBUSTNESS_PERIOD),
        ),
        input_table(
            &lagged,
            format!(
                "With the {} ms motor lag, {} Hz.",
                ROBUSTNESS_MOTOR_LAG * 1e3,
                1.0 / ROBUSTNESS_PERIOD
            ),
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::paper::margins::paper_margins;

    fn table_rows(b: &Block) -> &[Vec<String>] {
        match b {
            Block::Table { rows, .. } => rows,
            _ => panic!("not a table"),
        }
    }

    #[test]
    fn the_motor_lag_destabilizes_the_pid_cascade_at_500_hz() {
        let b = robustness_section(&QuadParams::default()).unwrap();
        assert_eq!(b.len(), 4);
        let lagged = table_rows(&b[3]);
        let pid: Vec<&Vec<String>> = lagged.iter().filter(|r| r[0] == "PID").collect();
        assert_eq!(pid.len(), 1, "{lagged:?}");
        assert!(pid[0][3].contains("**unstable**"), "{:?}", pid[0]);
        // Without the lag the cascade is stable with margins on every channel.
        let plain = table_rows(&b[2]);
        let pid: Vec<&Vec<String>> = plain.iter().filter(|r| r[0] == "PID").collect();
        assert_eq!(pid.len(), 5, "{plain:?}");
        // The continuous LQR sampled at 500 Hz is unstable even with ideal rotors.
        assert!(
            plain
                .iter()
                .any(|r| r[0] == "LQR" && r[1].starts_with("T =") && r[3].contains("unstable"))
        );
    }

    #[test]
    fn figures_have_every_input_channel_on_log_frequency_axes() {
        let m = paper_margins(&QuadParams::default(), 2e-5).unwrap();
        let [(bode, _), (nyquist, _), (sens, _)] = input_figures(&m.controllers, "t");
        assert_eq!(bode.panels.len(), 8);
        assert!(bode.panels.iter().all(|p| p.log_x && p.has_data()));
        assert!(sens.panels.iter().all(|p| p.log_x && p.has_data()));
        for p in &nyquist.panels {
            assert!(!p.log_x && p.series[0].label == "unit circle");
            // Every drawn Nyquist point is within the clip radius.
            for s in &p.series[1..] {
                for (x, y) in s.x.iter().zip(&s.y) {
                    assert!(x.is_nan() || x.hypot(*y) <= NYQUIST_CLIP + 1e-12);
                }
            }
        }
        // Unwrapping keeps consecutive phases within 180° of each other.
        let l: Vec<Complex<f64>> = (0..50)
            .map(|k| Complex::from_polar(1.0, -0.3 * f64::from(k)))
            .collect();
        let p = unwrapped_phase_deg(&l);
        assert!(
            p.windows(2)
                .all(|w| (w[1] - w[0] + 0.3f64.to_degrees()).abs() < 1e-9)
        );
    }
}
