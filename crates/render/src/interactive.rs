//! Interactive figures for HTML reports: the embedded data and the script.
//!
//! # Why a script of our own over embedded data
//!
//! The report must stay one self-contained file that opens from disk with
//! no network, is byte-reproducible, and stays small. Charting libraries
//! that could be inlined (uPlot, Plotly, Chart.js) are 50 KB–3.5 MB of
//! minified third-party code we would have to vendor, update and audit,
//! and none of them reuses the figure model, palette and tick rules the
//! static figures already have. The interactions needed are few: zoom and
//! pan of the time axis, show/hide a series, read values under the cursor,
//! linked time axes. So each [`crate::plot::Figure`] is embedded twice:
//!
//! * the static SVG from [`crate::plot::render_svg`] (what prints, and what
//!   a reader without JavaScript sees), and
//! * its data as JSON in a `<script type="application/json"
//!   class="qf-data">` element, produced by [`figure_json`].
//!
//! [`SCRIPT`] (about 500 lines of plain JavaScript, no dependencies,
//! inlined once per page) reads the JSON and draws each figure as live
//! SVG panels with one shared legend, replacing the static SVG. It writes
//! its status to `data-qf-status` on `<html>` (`"ok N"` after drawing N
//! figures, `"error: …"` otherwise); with the URL hash `#selftest` it also
//! toggles the first legend entry of every figure and records in
//! `<pre id="qf-selftest">` whether the series disappeared, for the browser
//! test.
//!
//! # Decimation and encoding
//!
//! Raw trajectories hold up to 100 000 samples per series; embedding them
//! would make the paper report hundreds of megabytes. Each finite segment
//! of a series is reduced to the minimum and the maximum sample (in their
//! original order, plus the segment's first and last sample) per bucket of
//! 1/[`BUCKETS`] of the panel's x span: every spike and the envelope
//! survive, and the curve is pixel-exact up to a zoom of about 3× on a
//! full-width figure (beyond that, lines between extremes are straight).
//! Segments with non-monotonic x are thinned to points that move at least
//! 1/[`BUCKETS`] of either span. Coordinates are then quantised to integers
//! on a grid of 2^14 steps of the panel's x and y spans (about twenty x
//! steps per bucket, so zooming in never merges distinct samples) and
//! delta-encoded, so most numbers take one to three characters. Read-outs
//! under the cursor are therefore exact to about 1/16 000 of the panel's y
//! range, beyond the four significant digits they show. Output is a pure function of the figure: no ids beyond
//! figure and panel numbers, no timestamps.

use std::fmt::Write as _;

use crate::plot::{Figure, LineStyle, Panel, marker_point};

/// Buckets per panel width used to decimate the embedded data.
pub const BUCKETS: usize = 800;

const X_STEPS: f64 = 16_384.0;
const Y_STEPS: f64 = 16_384.0;

/// The page script that turns embedded figure data into interactive SVG.
pub const SCRIPT: &str = include_str!("../assets/interactive.js");

/// CSS for the interactive figures (included in the report stylesheet).
pub const CSS: &str = include_str!("../assets/interactive.css");

/// The JSON for `fig` (see the module docs for the format's rationale):
///
/// ```text
/// {"title": str, "cols": n,
///  "legend": [{"l": label, "c": "#RRGGBB", "d": "solid"|"dashed"|"dotted"|"ref", "m": bool}],
///  "panels": [{"t": title, "xl": x label, "yl": y label, "win": [lo, hi] | null,
///              "q": [x0, dx, y0, dy], "hl": [y, …], "hn": [label, …],
///              "s": [{"i": legend index | -1, "c": colour, "d": dash,
///                     "m": [x, y] | null, "g": [[xi, yi, Δxi, Δyi, …], …]}]}]}
/// ```
///
/// A point is `(x0 + xi·dx, y0 + yi·dy)`; within a segment, pairs after the
/// first are differences from the previous pair. The output contains no
/// `<`, so it can sit inside a `<script>` element.
pub fn figure_json(fig: &Figure) -> String {
    let legend = fig.legend();
    let index = fig.legend_index();
    let mut out = String::new();
    let _ = write!(
        out,
        "{{\"title\":{},\"cols\":{},\"legend\":[",
        json_str(fig.title.trim()),
        fig.columns
    );
    for (i, e) in legend.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(
            out,
            "{{\"l\":{},\"c\":\"{}\",\"d\":\"{}\",\"m\":{}}}",
            json_str(&e.label),
            e.color.hex(),
            e.dash.map_or("ref", dash_name),
            e.marker
        );
    }
    out.push_str("],\"panels\":[");
    for (pi, (p, idx)) in fig.shown_panels().zip(&index).enumerate() {
        if pi > 0 {
            out.push(',');
        }
        panel_json(&mut out, p, idx);
    }
    out.push_str("]}");
    out
}

fn dash_name(d: LineStyle) -> &'static str {
    match d {
        LineStyle::Solid => "solid",
        LineStyle::Dashed => "dashed",
        LineStyle::Dotted => "dotted",
    }
}

fn panel_json(out: &mut String, p: &Panel, legend_index: &[Option<usize>]) {
    // A logarithmic axis is drawn as a linear axis of log₁₀ x.
    let logged;
    let p = if p.log_x {
        logged = Panel {
            x_label: format!("log₁₀ {}", p.x_label.trim()),
            ..p.log10_x()
        };
        &logged
    } else {
        p
    };
    let window = p
        .x_range
        .filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && hi > lo);
    let inside = |x: f64| window.is_none_or(|(lo, hi)| x >= lo && x <= hi);
    // Finite segments inside the window.
    let segs: Vec<Vec<Vec<(f64, f64)>>> = p
        .series
        .iter()
        .map(|s| {
            let mut all = Vec::new();
            let mut cur = Vec::new();
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if x.is_finite() && y.is_finite() && inside(x) {
                    cur.push((x, y));
                } else if !cur.is_empty() {
                    all.push(std::mem::take(&mut cur));
                }
            }
            if !cur.is_empty() {
                all.push(cur);
            }
            all
        })
        .collect();
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in segs.iter().flatten().flatten() {
        x_lo = x_lo.min(x);
        x_hi = x_hi.max(x);
        y_lo = y_lo.min(y);
        y_hi = y_hi.max(y);
    }
    let hlines: Vec<f64> = p
        .hlines
        .iter()
        .map(|(v, _)| *v)
        .filter(|v| v.is_finite())
        .collect();
    for v in &hlines {
        y_lo = y_lo.min(*v);
        y_hi = y_hi.max(*v);
    }
    let span = |lo: f64, hi: f64| if hi > lo { hi - lo } else { 1.0 };
    let dx = span(x_lo, x_hi) / X_STEPS;
    let dy = span(y_lo, y_hi) / Y_STEPS;
    let _ = write!(
        out,
        "{{\"t\":{},\"xl\":{},\"yl\":{},\"win\":{},\"q\":[{},{},{},{}],\"hl\":[",
        json_str(p.title.trim()),
        json_str(p.x_label.trim()),
        json_str(p.y_label.trim()),
        window.map_or("null".to_string(), |(lo, hi)| format!(
            "[{},{}]",
            num(lo),
            num(hi)
        )),
        num(x_lo),
        num(dx),
        num(y_lo),
        num(dy)
    );
    let list: Vec<String> = hlines.iter().map(|v| num(*v)).collect();
    out.push_str(&list.join(","));
    out.push_str("],\"hn\":[");
    let names: Vec<String> = p
        .hlines
        .iter()
        .filter(|(v, _)| v.is_finite())
        .map(|(_, l)| json_str(l.trim()))
        .collect();
    out.push_str(&names.join(","));
    out.push_str("],\"s\":[");
    let qx = |x: f64| ((x - x_lo) / dx).round() as i64;
    let qy = |y: f64| ((y - y_lo) / dy).round() as i64;
    for (si, (s, ss)) in p.series.iter().zip(&segs).enumerate() {
        if si > 0 {
            out.push(',');
        }
        let marker = marker_point(s, window);
        let _ = write!(
            out,
            "{{\"i\":{},\"c\":\"{}\",\"d\":\"{}\",\"m\":{},\"g\":[",
            legend_index
                .get(si)
                .copied()
                .flatten()
                .map_or(-1, |i| i as i64),
            s.color.hex(),
            dash_name(s.dash),
            marker.map_or("null".to_string(), |(x, y)| format!(
                "[{},{}]",
                num(x),
                num(y)
            ))
        );
        for (gi, seg) in ss.iter().enumerate() {
            if gi > 0 {
                out.push(',');
            }
            out.push('[');
            let (mut px, mut py) = (0i64, 0i64);
            for (k, &(x, y)) in reduce(seg, (x_lo, x_hi), (y_lo, y_hi)).iter().enumerate() {
                let (ix, iy) = (qx(x), qy(y));
                if k > 0 {
                    out.push(',');
                }
                let _ = write!(out, "{},{}", ix - px, iy - py);
                (px, py) = (ix, iy);
            }
            out.push(']');
        }
        out.push_str("]}");
    }
    out.push_str("]}");
}

/// Min/max per bucket (monotonic x) or distance thinning (see module docs).
fn reduce(
    pts: &[(f64, f64)],
    (x_lo, x_hi): (f64, f64),
    (y_lo, y_hi): (f64, f64),
) -> Vec<(f64, f64)> {
    if pts.len() <= 2 * BUCKETS {
        return pts.to_vec();
    }
    let b = BUCKETS as f64;
    let sx = b / (x_hi - x_lo).max(f64::MIN_POSITIVE);
    let sy = b / (y_hi - y_lo).max(f64::MIN_POSITIVE);
    let mut out = Vec::with_capacity(2 * BUCKETS + 2);
    if pts.windows(2).all(|w| w[0].0 <= w[1].0) {
        let col = |x: f64| ((x - x_lo) * sx).floor() as i64;
        out.push(pts[0]);
        let mut i = 0;
        while i < pts.len() {
            let c = col(pts[i].0);
            let (mut imin, mut imax) = (i, i);
            let mut j = i + 1;
            while j < pts.len() && col(pts[j].0) == c {
                if pts[j].1 < pts[imin].1 {
                    imin = j;
                }
                if pts[j].1 > pts[imax].1 {
                    imax = j;
                }
                j += 1;
            }
            for k in [imin.min(imax), imin.max(imax)] {
                if out.last() != Some(&pts[k]) {
                    out.push(pts[k]);
                }
            }
            i = j;
        }
    } else {
        let mut last = pts[0];
        out.push(last);
        for &p in &pts[1..] {
            if ((p.0 - last.0) * sx).abs() >= 1.0 || ((p.1 - last.1) * sy).abs() >= 1.0 {
                out.push(p);
                last = p;
            }
        }
    }
    let end = pts[pts.len() - 1];
    if out.last() != Some(&end) {
        out.push(end);
    }
    out
}

/// Shortest round-trip decimal of a finite number (`0` otherwise).
fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        "0".to_string()
    }
}

/// A JSON string literal; `<`, `>` and `&` are escaped so the text can
/// never close the enclosing `<script>` element.
fn json_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::Series;

    fn decode(seg: &[i64], q: (f64, f64, f64, f64)) -> Vec<(f64, f64)> {
        let (mut x, mut y) = (0i64, 0i64);
        seg.chunks(2)
            .map(|p| {
                x += p[0];
                y += p[1];
                (q.0 + x as f64 * q.1, q.2 + y as f64 * q.3)
            })
            .collect()
    }

    #[test]
    fn reduction_keeps_extremes_and_ends() {
        let n = 50_000;
        let mut pts: Vec<(f64, f64)> = (0..n).map(|i| (i as f64 * 1e-3, 0.0)).collect();
        pts[12_345].1 = 7.0;
        pts[40_000].1 = -3.0;
        let out = reduce(&pts, (0.0, 50.0), (-3.0, 7.0));
        assert!(out.len() <= 2 * BUCKETS + 2, "{}", out.len());
        assert!(out.contains(&pts[12_345]) && out.contains(&pts[40_000]));
        assert_eq!(out.first(), pts.first());
        assert_eq!(out.last(), pts.last());
    }

    #[test]
    fn json_round_trips_within_the_quantum() {
        let x: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = x.iter().map(|t| (t * 0.7).sin()).collect();
        let fig = Figure {
            title: "a </script> & b".to_string(),
            panels: vec![
                Panel::new("z", "time [s]", "z [m]")
                    .with_series(
                        Series::new("PID", x.clone(), y.clone()).with_marker_at(5.0, "div"),
                    )
                    .with_hline(0.5, "reference"),
                Panel::new("empty", "time [s]", "z [m]"),
            ],
            columns: 2,
        };
        let json = figure_json(&fig);
        assert!(!json.contains('<'), "{json}");
        assert!(json.contains("\"l\":\"PID \u{2014} div\""));
        assert!(json.contains("\"l\":\"reference\",\"c\":\"#666666\",\"d\":\"ref\""));
        assert_eq!(json.matches("\"t\":").count(), 1, "empty panel dropped");
        assert!(json.contains("\"m\":[5,"));
        // Decode the one segment and compare.
        let g = &json[json.find("\"g\":[[").unwrap() + 6..];
        let seg: Vec<i64> = g[..g.find(']').unwrap()]
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        let q = (0.0, 9.9 / X_STEPS, -1.0, 0.0);
        let q_str = &json[json.find("\"q\":[").unwrap() + 5..];
        let qv: Vec<f64> = q_str[..q_str.find(']').unwrap()]
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(qv[0], q.0);
        let pts = decode(&seg, (qv[0], qv[1], qv[2], qv[3]));
        assert_eq!(pts.len(), 100);
        for ((px, py), (x, y)) in pts.iter().zip(x.iter().zip(&y)) {
            assert!(
                (px - x).abs() <= qv[1] && (py - y).abs() <= qv[3],
                "{px} {py}"
            );
        }
        assert_eq!(figure_json(&fig), json, "deterministic");
    }
}
