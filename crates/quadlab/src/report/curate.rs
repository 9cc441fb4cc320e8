//! What makes a figure worth drawing: the rules every report applies to
//! its panels before rendering, so no figure shows a flat line, repeats
//! another, hides its first seconds, or lets one curve swamp the others.
//!
//! * A panel whose every series stays constant ([`FLAT`]) carries no
//!   information: [`informative`] drops it and returns its title, so the
//!   caption can say in one line what was left out and why.
//! * Two sets of curves of the same quantity whose y spans differ by more
//!   than [`SWAMP_RATIO`] cannot share axes: the smaller would be a flat
//!   line at the bottom of the larger ([`swamped`]); the report draws them
//!   in separate figures instead.
//! * A panel whose largest excursion from its start happens in the first
//!   [`ZOOM_WINDOW`] seconds of a flight at least four times as long gets a
//!   companion zoomed on that window ([`with_zoom`]), drawn beside it.
//! * A series drawn exactly over an earlier one of another colour hides it;
//!   [`hidden`] names such pairs so the caption can say so (a dashed curve
//!   on a solid one of its own colour is the two plants agreeing, which
//!   the style sentence explains once).
//! * A figure whose panels repeat an earlier figure's data within
//!   [`REPEAT_TOLERANCE`] of each panel's range ([`repeats`]) is replaced by
//!   a sentence pointing to the earlier one.

use crate::report::plot::{Figure, Panel};

/// A series varying less than this (in its own unit) is a constant.
pub const FLAT: f64 = 1e-9;
/// Ratio of y spans above which two groups of curves get separate axes.
pub const SWAMP_RATIO: f64 = 10.0;
/// The zoomed window at the start of a flight (s).
pub const ZOOM_WINDOW: f64 = 2.0;
/// Largest difference, relative to the panel's y span, under which two
/// panels show the same curves.
pub const REPEAT_TOLERANCE: f64 = 1e-6;

/// `(min, max)` of the finite samples of `panel`'s series inside its x
/// window; `None` without any.
pub fn y_extent(panel: &Panel) -> Option<(f64, f64)> {
    let window = panel.x_range;
    let mut ext: Option<(f64, f64)> = None;
    for s in &panel.series {
        for (x, y) in s.x.iter().zip(&s.y) {
            let inside = window.is_none_or(|(lo, hi)| *x >= lo && *x <= hi);
            if x.is_finite() && y.is_finite() && inside {
                ext = Some(ext.map_or((*y, *y), |(lo, hi)| (lo.min(*y), hi.max(*y))));
            }
        }
    }
    ext
}

/// Whether some series of `panel` varies by more than [`FLAT`].
pub fn varies(panel: &Panel) -> bool {
    panel.series.iter().any(|s| {
        let mut finite = s.y.iter().filter(|y| y.is_finite());
        let Some(first) = finite.next() else {
            return false;
        };
        finite.any(|y| (y - first).abs() > FLAT)
    })
}

/// The panels that vary, and the titles of those that do not.
pub fn informative(panels: Vec<Panel>) -> (Vec<Panel>, Vec<String>) {
    let (kept, flat): (Vec<Panel>, Vec<Panel>) = panels.into_iter().partition(varies);
    (kept, flat.into_iter().map(|p| p.title).collect())
}

/// How many times the y span of `big` exceeds that of `small`, when it
/// exceeds [`SWAMP_RATIO`]. A flat `small` is swamped by any `big` that
/// varies.
pub fn swamped(big: &Panel, small: &Panel) -> Option<f64> {
    let span = |p: &Panel| y_extent(p).map_or(0.0, |(lo, hi)| hi - lo);
    let (b, s) = (span(big), span(small));
    let ratio = if s > FLAT { b / s } else { f64::INFINITY };
    (b > FLAT && ratio > SWAMP_RATIO).then_some(ratio)
}

/// Whether `panel`'s response happens in the first [`ZOOM_WINDOW`]
/// seconds: the flight lasts at least four times as long, and after the
/// window all its curves together span less than half of what they span
/// over the whole flight (a response still moving, or chaotic, gets none).
fn acts_early(panel: &Panel) -> bool {
    let end = panel
        .series
        .iter()
        .flat_map(|s| s.x.iter().copied().filter(|x| x.is_finite()))
        .fold(f64::NEG_INFINITY, f64::max);
    let span = |p: &Panel| y_extent(p).map_or(0.0, |(lo, hi)| hi - lo);
    let whole = span(panel);
    let after = span(&panel.clone().with_x_range(ZOOM_WINDOW, end));
    end >= 4.0 * ZOOM_WINDOW && whole > FLAT && after < 0.5 * whole
}

/// Each panel followed by its zoom on the first [`ZOOM_WINDOW`] seconds
/// when it acts early; the flag says whether any companion was added.
pub fn with_zoom(panels: Vec<Panel>) -> (Vec<Panel>, bool) {
    let mut out = Vec::with_capacity(2 * panels.len());
    let mut any = false;
    for p in panels {
        let zoom = acts_early(&p).then(|| {
            // `{}` of 2.0 prints "2".
            p.zoomed(0.0, ZOOM_WINDOW, &format!("first {ZOOM_WINDOW} s"))
        });
        out.push(p);
        if let Some(z) = zoom {
            out.push(z);
            any = true;
        }
    }
    (out, any)
}

/// `(hidden, on top)` labels of the series of `panel` that a series of
/// another colour drawn later covers: the same samples, within
/// [`REPEAT_TOLERANCE`] of the panel's y span (a flat series is never
/// "hidden", its panel would be left out).
pub fn hidden(panel: &Panel) -> Vec<(String, String)> {
    let span = y_extent(panel).map_or(0.0, |(lo, hi)| hi - lo);
    if span <= FLAT {
        return Vec::new();
    }
    let mut out = Vec::new();
    for (i, a) in panel.series.iter().enumerate() {
        let top = panel.series[i + 1..].iter().rev().find(|b| {
            b.label != a.label
                && b.color != a.color
                && b.x == a.x
                && a.y.iter().zip(&b.y).all(|(u, v)| {
                    (!u.is_finite() && !v.is_finite()) || (u - v).abs() <= REPEAT_TOLERANCE * span
                })
        });
        if let Some(b) = top {
            out.push((a.label.clone(), b.label.clone()));
        }
    }
    out
}

/// Grid columns for `n` panels: pairs of a panel and its zoom side by
/// side (two pairs per row above six panels), otherwise three per row.
pub fn columns(n: usize, zoomed: bool) -> usize {
    match (zoomed, n) {
        (true, n) if n > 6 => 4,
        (true, _) => 2,
        (false, n) => n.clamp(1, 3),
    }
}

/// The largest difference between `a` and `b` relative to each panel's y
/// span, when both have the same panels (titles), series (labels, sample
/// times) and that difference is below [`REPEAT_TOLERANCE`].
pub fn repeats(a: &Figure, b: &Figure) -> Option<f64> {
    if a.panels.len() != b.panels.len() {
        return None;
    }
    let mut worst: f64 = 0.0;
    for (p, q) in a.panels.iter().zip(&b.panels) {
        if p.title != q.title || p.series.len() != q.series.len() || p.x_range != q.x_range {
            return None;
        }
        let span = y_extent(p).map_or(1.0, |(lo, hi)| (hi - lo).max(FLAT));
        for (s, r) in p.series.iter().zip(&q.series) {
            if s.label != r.label || s.x != r.x {
                return None;
            }
            for (u, v) in s.y.iter().zip(&r.y) {
                if u.is_finite() != v.is_finite() {
                    return None;
                }
                if u.is_finite() {
                    worst = worst.max((u - v).abs() / span);
                }
            }
        }
    }
    (worst <= REPEAT_TOLERANCE).then_some(worst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::plot::Series;
    use quadlab_render::palette;

    fn panel(title: &str, y: impl Fn(f64) -> f64) -> Panel {
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
        let v = t.iter().map(|t| y(*t)).collect();
        Panel::new(title, "time [s]", "y [m]").with_series(Series::new("a", t, v))
    }

    #[test]
    fn flat_panels_are_dropped_by_title() {
        let (kept, dropped) = informative(vec![
            panel("zero", |_| 0.0),
            panel("step", |t| 1.0 - (-t).exp()),
            panel("const", |_| 3.0),
        ]);
        assert_eq!(kept.len(), 1);
        assert_eq!(kept[0].title, "step");
        assert_eq!(dropped, ["zero", "const"]);
    }

    #[test]
    fn spans_differing_tenfold_swamp() {
        let small = panel("s", |t| t.sin());
        let big = panel("b", |t| 30.0 * t.sin());
        assert!(swamped(&big, &small).is_some_and(|r| (r - 30.0).abs() < 1e-9));
        assert!(swamped(&small, &big).is_none());
        assert!(swamped(&panel("b", |t| 5.0 * t.sin()), &small).is_none());
        assert!(swamped(&small, &panel("z", |_| 0.0)).is_some());
    }

    #[test]
    fn early_action_gets_a_zoom_beside_it() {
        let (out, any) = with_zoom(vec![
            panel("fast", |t| t * (-5.0 * t).exp()),
            panel("slow", |t| 1.0 - (-0.3 * t).exp()),
            panel("chaotic", |t| (40.0 * t).sin()),
        ]);
        assert!(any);
        let titles: Vec<&str> = out.iter().map(|p| p.title.as_str()).collect();
        assert_eq!(titles, ["fast", "fast (first 2 s)", "slow", "chaotic"]);
        assert_eq!(out[1].x_range, Some((0.0, ZOOM_WINDOW)));
        assert_eq!(columns(3, true), 2);
        assert_eq!(columns(8, true), 4);
        assert_eq!(columns(2, false), 2);
    }

    #[test]
    fn covered_series_are_named() {
        let t: Vec<f64> = (0..100).map(f64::from).collect();
        let y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let p = Panel::new("x", "time [s]", "x [m]")
            .with_series(Series::new("a", t.clone(), y.clone()).with_color(palette::Color(1, 2, 3)))
            .with_series(Series::new(
                "b",
                t.clone(),
                y.iter().map(|v| 2.0 * v).collect(),
            ))
            .with_series(Series::new("c", t.clone(), y.clone()).with_color(palette::Color(4, 5, 6)))
            // The same colour on top (the other plant) is not "hidden".
            .with_series(Series::new("d", t.clone(), y).with_color(palette::Color(4, 5, 6)));
        assert_eq!(hidden(&p), [("a".to_string(), "d".to_string())]);
    }

    #[test]
    fn repeated_figures_are_recognised() {
        let fig = |k: f64| Figure {
            title: String::new(),
            panels: vec![panel("z", move |t| k * (1.0 - (-t).exp()))],
            columns: 1,
        };
        assert_eq!(repeats(&fig(1.0), &fig(1.0)), Some(0.0));
        assert!(repeats(&fig(1.0), &fig(1.0 + 1e-9)).is_some());
        assert!(repeats(&fig(1.0), &fig(1.01)).is_none());
    }
}
