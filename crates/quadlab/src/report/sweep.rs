//! Sweep figures (SVG and PNG through [`crate::report::plot`]) and the
//! sweep's `report.md` / `report.html` (success table, interactive figures):
//! - `distributions[-level<l>]`: per metric, the empirical CDF of each
//!   controller drawn as a step line; the fraction is of *all* flights of
//!   the group, so a controller whose flights diverge or never settle tops
//!   out below 1;
//! - `trajectories[-level<l>]`: z over time of the kept samples, one panel
//!   per controller;
//! - `success-vs-level` (when the config has several levels): success rate
//!   (solid) and completed rate (dashed) against the uncertainty scale;
//!
//! every controller in its palette colour ([`controller_color`]), the same
//! as in the paper and robustness figures.

use std::path::Path;

use crate::analysis::read_signal;
use crate::report::atomic::write_atomic;
use crate::report::document::{Block, Document, render_html, render_markdown};
use crate::report::plot::{Figure, LineStyle, Panel, Series, render_png, render_svg};
use crate::studies::robustness::factors::wilson;
use crate::studies::sweep::output::{SweepMeta, TRAJECTORIES, io_err};
use crate::studies::sweep::row::{FlightRow, FlightStatus, metric_index};
use crate::studies::sweep::summary::Group;
use crate::studies::sweep::{Finished, SweepError};
use quadlab_render::palette::controller_color;

/// Pixel size of every figure.
pub const FIGURE_SIZE: (u32, u32) = (1200, 800);

/// Metrics shown in the distribution figure: (column, axis label). The
/// control effort is ∫‖U − U_hover‖² dt over the thrust (N) and the three
/// torques (N m), hence its mixed unit.
pub const DISTRIBUTION_METRICS: [(&str, &str); 6] = [
    ("z_settling_time_to_ref", "z settling time to reference [s]"),
    ("z_overshoot", "z overshoot [%]"),
    ("z_iae", "z IAE [m s]"),
    ("settling_time_max", "max settling time [s]"),
    ("control_effort", "control effort [N² s + N² m² s]"),
    ("peak_rotor_speed", "peak rotor speed [rad/s]"),
];

/// The empirical CDF of `values` as a step line, with `total` flights as
/// the denominator.
pub fn ecdf_series(values: &[f64], total: usize) -> (Vec<f64>, Vec<f64>) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let n = total.max(1) as f64;
    let mut x = Vec::with_capacity(2 * v.len());
    let mut y = Vec::with_capacity(2 * v.len());
    for (i, val) in v.iter().enumerate() {
        x.push(*val);
        y.push(i as f64 / n);
        x.push(*val);
        y.push((i + 1) as f64 / n);
    }
    (x, y)
}

fn level_suffix(meta: &SweepMeta, level: usize) -> String {
    if meta.levels.len() > 1 {
        format!("-level{level}")
    } else {
        String::new()
    }
}

fn level_title(meta: &SweepMeta, level: usize) -> String {
    if meta.levels.len() > 1 {
        format!(" (uncertainty scale {})", meta.levels[level])
    } else {
        String::new()
    }
}

/// The figures of a sweep, with file stems.
pub fn figures(
    meta: &SweepMeta,
    rows: &[FlightRow],
    groups: &[Group],
    dir: &Path,
) -> Vec<(String, Figure)> {
    let mut out = Vec::new();
    let names = &meta.config.controllers;
    for level in 0..meta.levels.len() {
        let panels = DISTRIBUTION_METRICS
            .iter()
            .filter_map(|(metric, label)| {
                let m = metric_index(metric)?;
                let series = names
                    .iter()
                    .map(|name| {
                        let group: Vec<&FlightRow> = rows
                            .iter()
                            .filter(|r| r.level == level && r.controller == *name)
                            .collect();
                        let v: Vec<f64> = group
                            .iter()
                            .filter(|r| r.status == FlightStatus::Completed)
                            .filter_map(|r| r.metrics[m])
                            .collect();
                        let (x, y) = ecdf_series(&v, group.len());
                        Series::new(name.clone(), x, y).with_color(controller_color(name))
                    })
                    // A controller without a value has no curve (and no
                    // legend entry); the title names those never completing.
                    .filter(|s| !s.x.is_empty())
                    .collect();
                Some(Panel {
                    title: (*metric).to_string(),
                    x_label: (*label).to_string(),
                    y_label: "fraction of flights".to_string(),
                    series,
                    hlines: vec![(1.0, String::new())],
                    x_range: None,
                    log_x: false,
                })
            })
            // A metric no completed flight has (e.g. no flight settled)
            // would be an empty frame.
            .filter(Panel::has_data)
            .collect();
        let never: Vec<&str> = names
            .iter()
            .filter(|name| {
                !rows.iter().any(|r| {
                    r.level == level
                        && r.controller == **name
                        && r.status == FlightStatus::Completed
                })
            })
            .map(String::as_str)
            .collect();
        let never = if never.is_empty() {
            String::new()
        } else {
            format!("; no flight of {} completed", never.join(", "))
        };
        out.push((
            format!("distributions{}", level_suffix(meta, level)),
            Figure {
                title: format!(
                    "Metric distributions over {} samples{}{never}",
                    meta.config.samples,
                    level_title(meta, level)
                ),
                panels,
                columns: 3,
            },
        ));
        let kept = meta.config.keep_trajectories.min(meta.config.samples);
        if kept > 0 {
            let panels: Vec<Panel> = names
                .iter()
                .enumerate()
                .map(|(c, name)| {
                    let series = (0..kept)
                        .filter_map(|sample| {
                            let file =
                                meta.trajectory_name(crate::studies::sweep::flight::FlightKey {
                                    sample,
                                    level,
                                    controller: c,
                                });
                            let (t, z) =
                                read_signal(&dir.join(TRAJECTORIES).join(file), "t [s]", "z [m]")
                                    .ok()?;
                            Some(
                                Series::new(format!("{name} samples"), t, z)
                                    .with_color(controller_color(name)),
                            )
                        })
                        .collect();
                    Panel {
                        title: name.clone(),
                        x_label: "time [s]".to_string(),
                        y_label: "z [m]".to_string(),
                        series,
                        hlines: Vec::new(),
                        x_range: None,
                        log_x: false,
                    }
                })
                .filter(Panel::has_data)
                .collect();
            out.push((
                format!("trajectories{}", level_suffix(meta, level)),
                Figure {
                    title: format!(
                        "Altitude of the first {kept} samples{}",
                        level_title(meta, level)
                    ),
                    panels,
                    columns: names.len().min(3),
                },
            ));
        }
    }
    if meta.levels.len() > 1 {
        let mut series = Vec::new();
        for name in names {
            let g: Vec<&Group> = groups.iter().filter(|g| g.controller == *name).collect();
            let x: Vec<f64> = g.iter().map(|g| g.scale).collect();
            series.push(
                Series::new(
                    format!("{name} success"),
                    x.clone(),
                    g.iter().map(|g| g.success_rate).collect(),
                )
                .with_color(controller_color(name)),
            );
            series.push(
                Series::new(
                    format!("{name} completed"),
                    x,
                    g.iter().map(|g| g.completed_rate).collect(),
                )
                .with_color(controller_color(name))
                .with_dash(LineStyle::Dashed),
            );
        }
        out.push((
            "success-vs-level".to_string(),
            Figure {
                title: "Success rate against uncertainty".to_string(),
                panels: vec![Panel {
                    title: String::new(),
                    x_label: "uncertainty scale (x every configured %)".to_string(),
                    y_label: "fraction of flights".to_string(),
                    series,
                    hlines: vec![(1.0, String::new())],
                    x_range: None,
                    log_x: false,
                }],
                columns: 1,
            },
        ));
    }
    out
}

/// Finishes a sweep folder ([`crate::studies::sweep::finish`]: sorted
/// `flights.csv`, `summary.json`) and draws its figures and report; returns
/// the finished sweep and the figure stems written.
pub fn finish(out: &Path, meta: &SweepMeta) -> Result<(Finished, Vec<String>), SweepError> {
    let done = crate::studies::sweep::finish(out, meta)?;
    let figures = write_figures(meta, &done.rows, &done.groups, out)?;
    Ok((done, figures))
}

/// One rendered sweep figure.
#[derive(Debug, Clone)]
pub struct SweepFigure {
    /// File stem under `figures/`.
    pub stem: String,
    /// The figure model (embedded, interactive, in HTML reports).
    pub figure: Figure,
    /// Its SVG.
    pub svg: String,
}

/// The rendered figures of a sweep, and the stems of those left out
/// because they had nothing to show (no completed flight has any of the
/// metrics, no trajectory was kept).
#[derive(Debug, Clone, Default)]
pub struct SweepFigures {
    /// The figures drawn.
    pub figures: Vec<SweepFigure>,
    /// Stems of the figures without data, not written.
    pub omitted: Vec<String>,
}

/// Renders every figure that has data and writes it (SVG and PNG) to
/// `dir/figures/`.
pub fn render_figures(
    meta: &SweepMeta,
    rows: &[FlightRow],
    groups: &[Group],
    dir: &Path,
) -> Result<SweepFigures, SweepError> {
    let mut written = Vec::new();
    let mut omitted = Vec::new();
    for (stem, figure) in figures(meta, rows, groups, dir) {
        if figure.shown_panels().next().is_none() {
            omitted.push(stem);
            continue;
        }
        let svg =
            render_svg(&figure, FIGURE_SIZE).map_err(|e| io_err(format!("figure {stem}"), e))?;
        let png =
            render_png(&figure, FIGURE_SIZE).map_err(|e| io_err(format!("figure {stem}"), e))?;
        for (ext, bytes) in [("svg", svg.as_bytes()), ("png", png.as_slice())] {
            let path = dir.join("figures").join(format!("{stem}.{ext}"));
            write_atomic(&path, bytes).map_err(|e| io_err(path.display(), e))?;
        }
        written.push(SweepFigure { stem, figure, svg });
    }
    Ok(SweepFigures {
        figures: written,
        omitted,
    })
}

/// What a sweep figure shows, from its stem.
fn caption(stem: &str, meta: &SweepMeta) -> String {
    let level = |s: &str| {
        s.rsplit_once("-level")
            .and_then(|(_, l)| l.parse::<usize>().ok())
            .and_then(|l| meta.levels.get(l))
            .map_or(String::new(), |v| format!(", uncertainty scale {v}"))
    };
    let colours = "each controller in its palette colour, as in every report";
    if stem.starts_with("distributions") {
        format!(
            "Empirical distribution of each metric over the completed flights{}: the fraction is of all flights of the controller, so one whose flights diverge or never settle tops out below 1 (dashed line); {colours}. Control effort is ∫‖U − U_hover‖² dt over thrust and torques, so its unit mixes N² s and N² m² s. A metric no flight has is not drawn.",
            level(stem)
        )
    } else if stem.starts_with("trajectories") {
        format!(
            "Altitude z of the first kept samples{}, one panel per controller; {colours}.",
            level(stem)
        )
    } else {
        format!(
            "Success rate (solid) and completed rate (dashed) against the uncertainty scale; {colours}."
        )
    }
}

/// The figures as interactive report blocks; `prefix` is the folder of
/// the figure files relative to the report (`""` for the sweep's own).
pub fn figure_blocks(figures: &SweepFigures, meta: &SweepMeta, prefix: &str) -> Vec<Block> {
    let mut blocks: Vec<Block> = figures
        .figures
        .iter()
        .map(|f| {
            Block::figure(
                &f.figure,
                f.svg.clone(),
                format!("{prefix}figures/{}.svg", f.stem),
                caption(&f.stem, meta),
            )
        })
        .collect();
    if !figures.omitted.is_empty() {
        blocks.push(Block::Paragraph(format!(
            "Not drawn, for want of data (no completed flight has any of its metrics, or no trajectory was kept): {}.",
            figures
                .omitted
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    blocks
}

/// The success table of a sweep, one row per controller and level.
pub fn groups_table(groups: &[Group]) -> Block {
    Block::Table {
        headers: [
            "controller",
            "uncertainty scale",
            "flights",
            "success (95 % Wilson interval)",
            "completed %",
            "diverged",
        ]
        .map(str::to_string)
        .to_vec(),
        rows: groups
            .iter()
            .map(|g| {
                vec![
                    g.controller.clone(),
                    format!("{}", g.scale),
                    g.flights.to_string(),
                    wilson(g.successes, g.flights).to_string(),
                    format!("{:.0}", 100.0 * g.completed_rate),
                    g.diverged.to_string(),
                ]
            })
            .collect(),
        caption: Some(
            "A flight succeeds when it completes and every referenced channel enters and stays in its band around the reference.".to_string(),
        ),
    }
}

/// Renders and writes every figure to `dir/figures/` and the sweep's
/// `report.md` and `report.html` (the success table and the figures,
/// interactive in HTML). Returns the figure stems.
pub fn write_figures(
    meta: &SweepMeta,
    rows: &[FlightRow],
    groups: &[Group],
    dir: &Path,
) -> Result<Vec<String>, SweepError> {
    let figures = render_figures(meta, rows, groups, dir)?;
    let mut blocks = vec![
        Block::Paragraph(format!(
            "{} samples × {} controllers ({}) × {} uncertainty levels on the {} plant, {} s per flight (config hash `{}`). Every row of `flights.csv` is one flight; `summary.json` has the statistics of every metric.",
            meta.config.samples,
            meta.config.controllers.len(),
            meta.config.controllers.join(", "),
            meta.levels.len(),
            meta.plant,
            meta.duration,
            meta.config_hash
        )),
        groups_table(groups),
    ];
    blocks.extend(figure_blocks(&figures, meta, ""));
    let doc = Document {
        title: "quadlab sweep".to_string(),
        blocks,
    };
    for (name, text) in [
        ("report.md", render_markdown(&doc)),
        ("report.html", render_html(&doc)),
    ] {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes()).map_err(|e| io_err(path.display(), e))?;
    }
    Ok(figures.figures.into_iter().map(|f| f.stem).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecdf_steps_to_the_completed_fraction() {
        let (x, y) = ecdf_series(&[3.0, 1.0, f64::NAN], 4);
        assert_eq!(x, vec![1.0, 1.0, 3.0, 3.0]);
        assert_eq!(y, vec![0.0, 0.25, 0.25, 0.5]);
    }
}
