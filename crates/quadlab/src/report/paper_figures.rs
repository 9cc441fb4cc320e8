//! Figures matching the paper's Figs. 4–9: per case, the translational and
//! the rotational (for case 3, yaw) responses, every controller variant
//! overlaid in its palette colour, the linear plant solid and the nonlinear
//! plant dashed; and per case the control inputs and rotor speeds the paper
//! never shows, with the vehicle's ω_max drawn.
//!
//! Every figure goes through the rules of [`super::curate`]: constant
//! panels are left out (and named in the caption), a figure left without
//! panels or repeating an earlier one becomes a one-line note of its case,
//! plants whose curves differ in scale by more than ten times get a figure
//! each, and early responses get a zoom on the first seconds beside them.

use super::curate;
use crate::model::state::{INPUT_NAMES, INPUT_UNITS, STATE_NAMES, STATE_UNITS, idx};
use crate::plants::PlantKind;
use crate::report::plot::{Figure, Panel, Series};
use crate::sim::RunStatus;
use crate::studies::paper::runs::{PaperRun, VARIANTS, Variant};
use quadlab_render::palette;

/// A figure with its file stem, caption and case.
#[derive(Debug, Clone)]
pub struct PaperFigure {
    /// The case (1–3) it belongs to.
    pub case: usize,
    /// File stem, e.g. `case1-translational`.
    pub stem: String,
    /// Caption.
    pub caption: String,
    /// The figure.
    pub figure: Figure,
}

/// The figures of the reproduction, and per case one line for each figure
/// left out, saying why.
#[derive(Debug, Clone, Default)]
pub struct PaperFigures {
    /// The figures, case by case.
    pub figures: Vec<PaperFigure>,
    /// `(case, sentence)` for every figure not drawn.
    pub omitted: Vec<(usize, String)>,
}

fn short(v: Variant) -> &'static str {
    match v {
        Variant::Pid => "PID",
        Variant::Lqr => "LQR",
        Variant::LqrInjection => "LQR-inj",
    }
}

fn label(run: &PaperRun) -> String {
    let plant = match run.plant {
        PlantKind::Linear => "lin",
        PlantKind::Nonlinear => "nonlin",
        PlantKind::NonlinearEuler => "euler",
    };
    format!("{} {plant}", short(run.variant))
}

/// `y` of `run` against time, in the palette style of its controller and
/// plant, marked where the flight diverged.
fn styled(run: &PaperRun, y: Vec<f64>) -> Series {
    let s = Series::new(label(run), run.result.trajectory.t.clone(), y)
        .with_style(palette::style(run.variant.name(), run.plant.name()));
    match run.result.status {
        RunStatus::Diverged { time, .. } => s.with_marker_at(time, format!("diverged {time:.2} s")),
        RunStatus::Completed => s,
    }
}

/// The colours and strokes of the figures, in words taken from the palette.
fn styles_sentence() -> String {
    let colours: Vec<String> = VARIANTS
        .iter()
        .map(|v| {
            let c = palette::controller_color(v.name());
            format!(
                "{} {}",
                short(*v),
                palette::color_name(c).unwrap_or("in its own colour")
            )
        })
        .collect();
    format!(
        "{}; linear plant solid, nonlinear dashed (a dashed curve lying on a solid one of its colour means both plants fly alike); a ringed dot marks where a flight diverged, with the time in the legend",
        colours.join(", ")
    )
}

/// Draws a kind of figure's panels for a set of flights.
type PanelsOf = Box<dyn Fn(&[&PaperRun]) -> Vec<Panel>>;

/// One kind of figure of a case: what it shows and how to draw its panels
/// for a set of flights.
struct Kind {
    name: &'static str,
    title: String,
    paper: String,
    panels: PanelsOf,
}

fn state_panel(runs: &[&PaperRun], index: usize) -> Panel {
    let reference = runs
        .first()
        .and_then(|r| r.scenario.reference.profile(index))
        .map(|p| p.final_value());
    Panel {
        title: STATE_NAMES[index].to_string(),
        x_label: "time [s]".to_string(),
        y_label: format!("{} [{}]", STATE_NAMES[index], STATE_UNITS[index]),
        series: runs
            .iter()
            .map(|r| styled(r, r.result.trajectory.state(index)))
            .collect(),
        hlines: reference
            .map(|v| vec![(v, "reference".to_string())])
            .unwrap_or_default(),
        x_range: None,
        log_x: false,
    }
}

fn states(indices: &'static [usize]) -> PanelsOf {
    Box::new(move |runs| indices.iter().map(|i| state_panel(runs, *i)).collect())
}

/// The four commanded inputs and the fastest and slowest rotor (the flights
/// have no rotor limits, so these are what the controllers ask for),
/// against the vehicle's ω_max and ω_min.
fn input_panels(runs: &[&PaperRun]) -> Vec<Panel> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    let omega_max = first.scenario.params.omega_max();
    let omega_min = first.scenario.params.omega_min;
    let mut panels: Vec<Panel> = (0..4)
        .map(|k| Panel {
            title: INPUT_NAMES[k].to_string(),
            x_label: "time [s]".to_string(),
            y_label: format!("{} [{}]", INPUT_NAMES[k], INPUT_UNITS[k]),
            series: runs
                .iter()
                .map(|r| styled(r, r.result.trajectory.u.iter().map(|u| u[k]).collect()))
                .collect(),
            hlines: Vec::new(),
            x_range: None,
            log_x: false,
        })
        .collect();
    for (title, pick, level, name) in [
        (
            "fastest rotor",
            f64::max as fn(f64, f64) -> f64,
            omega_max,
            "ω_max",
        ),
        ("slowest rotor", f64::min, omega_min, "ω_min"),
    ] {
        panels.push(Panel {
            title: title.to_string(),
            x_label: "time [s]".to_string(),
            y_label: "rotor speed [rad/s]".to_string(),
            series: runs
                .iter()
                .map(|r| {
                    let w = r.result.trajectory.omega.iter();
                    styled(
                        r,
                        w.map(|w| w[1..].iter().copied().fold(w[0], pick)).collect(),
                    )
                })
                .collect(),
            hlines: vec![(level, name.to_string())],
            x_range: None,
            log_x: false,
        });
    }
    panels
}

fn kinds(case: usize, runs: &[&PaperRun]) -> Vec<Kind> {
    let (omega_max, omega_min, ratio) = runs.first().map_or((0.0, 0.0, 0.0), |r| {
        let p = &r.scenario.params;
        (p.omega_max(), p.omega_min, p.thrust_to_weight)
    });
    let translational = Kind {
        name: "translational",
        title: "translational response".to_string(),
        paper: format!(
            " (paper {})",
            match case {
                1 => "Figs. 4–5, left",
                2 => "Figs. 6–7 (a)",
                _ => "Figs. 8–9, altitude",
            }
        ),
        panels: states(&[idx::X, idx::Y, idx::Z, idx::VX, idx::VY, idx::VZ]),
    };
    let second = if case == 3 {
        Kind {
            name: "yaw",
            title: "yaw response".to_string(),
            paper: " (paper Figs. 8–9)".to_string(),
            panels: states(&[idx::PSI, idx::R]),
        }
    } else {
        Kind {
            name: "rotational",
            title: "rotational response".to_string(),
            paper: format!(
                " (paper {})",
                if case == 1 {
                    "Figs. 4–5, right"
                } else {
                    "Figs. 6–7 (b)"
                }
            ),
            panels: states(&[idx::PHI, idx::THETA, idx::PSI, idx::P, idx::Q, idx::R]),
        }
    };
    let inputs = Kind {
        name: "inputs",
        title: "inputs and rotor speeds".to_string(),
        paper: format!(
            ": total thrust u1 and torques u2–u4, and the fastest and slowest of the four rotor speeds the mixer needs for them (no rotor limits in these flights, as in the paper), against the vehicle's ω_max = {omega_max:.0} rad/s (thrust-to-weight ratio {ratio:.1}) and ω_min = {omega_min:.0} rad/s; a negative speed is a reversed rotor"
        ),
        panels: Box::new(input_panels),
    };
    vec![translational, second, inputs]
}

/// `names` as "a, b and c".
fn list(names: &[String]) -> String {
    match names {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// A sentence naming the curves drawn exactly under another of a
/// different label, and in which panels; empty if none.
fn hidden_note(figure: &Figure) -> String {
    let mut pairs: Vec<((String, String), Vec<String>)> = Vec::new();
    for p in figure.panels.iter().filter(|p| p.x_range.is_none()) {
        for pair in curate::hidden(p) {
            match pairs.iter_mut().find(|(q, _)| *q == pair) {
                Some((_, panels)) => panels.push(p.title.clone()),
                None => pairs.push((pair, vec![p.title.clone()])),
            }
        }
    }
    let parts: Vec<String> = pairs
        .iter()
        .map(|((under, top), panels)| format!("{under} lies under {top} in {}", list(panels)))
        .collect();
    if parts.is_empty() {
        String::new()
    } else {
        format!(" Hidden curves: {}.", parts.join("; "))
    }
}

/// The figures of the reproduction, with a note for each one left out.
pub fn paper_figures(runs: &[PaperRun]) -> PaperFigures {
    let mut out = PaperFigures::default();
    let styles = styles_sentence();
    for case in 1..=3 {
        let rs: Vec<&PaperRun> = runs.iter().filter(|r| r.case == case).collect();
        if rs.is_empty() {
            continue;
        }
        for kind in kinds(case, &rs) {
            // One figure for both plants, unless one plant's curves swamp
            // the other's in some panel.
            let lin: Vec<&PaperRun> = rs
                .iter()
                .copied()
                .filter(|r| r.plant == PlantKind::Linear)
                .collect();
            let non: Vec<&PaperRun> = rs
                .iter()
                .copied()
                .filter(|r| r.plant != PlantKind::Linear)
                .collect();
            let (pl, pn) = ((kind.panels)(&lin), (kind.panels)(&non));
            let worst = pl
                .iter()
                .zip(&pn)
                .filter_map(|(a, b)| {
                    curate::swamped(b, a)
                        .or_else(|| curate::swamped(a, b))
                        .map(|r| (r, a.title.clone()))
                })
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let groups: Vec<(String, String, Vec<&PaperRun>)> = match &worst {
                Some(_) if !lin.is_empty() && !non.is_empty() => vec![
                    ("-linear".into(), " (linear plant)".into(), lin),
                    ("-nonlinear".into(), " (nonlinear plant)".into(), non),
                ],
                _ => vec![(String::new(), String::new(), rs.clone())],
            };
            let split_note = match (&worst, groups.len()) {
                (Some((ratio, quantity)), 2) => format!(
                    " The two plants' curves differ in scale by up to {} times ({quantity}), so each plant has its own figure.",
                    if ratio.is_finite() {
                        format!("{ratio:.0}")
                    } else {
                        "infinitely many".to_string()
                    }
                ),
                _ => String::new(),
            };
            for (suffix, plant_title, group) in groups {
                let stem = format!("case{case}-{}{suffix}", kind.name);
                let (kept, flat) = curate::informative((kind.panels)(&group));
                if kept.is_empty() {
                    out.omitted.push((
                        case,
                        format!(
                            "Case {case} has no {}{plant_title} figure: {} stay constant in every flight of the case.",
                            kind.title,
                            list(&flat)
                        ),
                    ));
                    continue;
                }
                let (panels, zoomed) = curate::with_zoom(kept);
                let figure = Figure {
                    title: format!("Case {case}: {}{plant_title}", kind.title),
                    columns: curate::columns(panels.len(), zoomed),
                    panels,
                };
                if let Some(earlier) = out
                    .figures
                    .iter()
                    .find(|f| curate::repeats(&f.figure, &figure).is_some())
                {
                    out.omitted.push((
                        case,
                        format!(
                            "Case {case}'s {}{plant_title} is the same as case {}'s (`{}`: the curves agree to within {:e} of their range), so it is not drawn again.",
                            kind.title,
                            earlier.case,
                            earlier.stem,
                            curate::REPEAT_TOLERANCE
                        ),
                    ));
                    continue;
                }
                let mut caption = format!(
                    "Case {case}, {}{plant_title}{}. {styles}.",
                    kind.title, kind.paper
                );
                if zoomed {
                    caption.push_str(&format!(
                        " Panels marked \"first {} s\" zoom on the start, where the response happens.",
                        curate::ZOOM_WINDOW
                    ));
                }
                if !flat.is_empty() {
                    caption.push_str(&format!(
                        " Not drawn: {} (constant in every flight).",
                        list(&flat)
                    ));
                }
                caption.push_str(&hidden_note(&figure));
                caption.push_str(&split_note);
                out.figures.push(PaperFigure {
                    case,
                    stem,
                    caption,
                    figure,
                });
            }
        }
    }
    out
}
