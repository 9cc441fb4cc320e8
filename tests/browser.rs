//! The HTML reports in a real browser: headless Chromium loads
//! `report.html` from disk — a small report built with the render crate,
//! and those of `quadlab paper` and `quadlab robustness` — and checks that
//!
//! * the page logs nothing to the console (no script errors),
//! * the figure script ran and drew every figure, each panel with at least
//!   one non-empty line (`data-qf-status`, written by the page),
//! * clicking a legend entry hides that series, zooming one panel zooms
//!   the panels linked to it, and hovering reads out values (the page's
//!   `#selftest` hook records the results in `<pre id="qf-selftest">`),
//! * every line of the verdict summary links to an id of the page, and the
//!   links to docs/ERRATA.md resolve from the default output folder,
//! * a 1280 px wide screenshot is not blank.
//!
//! Chromium is found as `$QUADLAB_CHROMIUM`, else `chromium`,
//! `chromium-browser` or `google-chrome` on `PATH`. Without one the tests
//! fail with instructions, unless `QUADLAB_SKIP_BROWSER=1` is set (CI
//! installs Chromium, see `.ci/run`).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{ok, quadlab, temp_dir};
use quadlab_render::document::{Block, Document, Verdict, VerdictStatus, render_html, slug};
use quadlab_render::palette;
use quadlab_render::plot::{Figure, Panel, Series, render_svg};

/// The browser, or `None` when missing and skipping is allowed.
fn browser() -> Option<PathBuf> {
    let from_env = std::env::var_os("QUADLAB_CHROMIUM").map(PathBuf::from);
    let on_path = || {
        let path = std::env::var_os("PATH")?;
        ["chromium", "chromium-browser", "google-chrome"]
            .iter()
            .flat_map(|name| std::env::split_paths(&path).map(move |d| d.join(name)))
            .find(|p| p.is_file())
    };
    if let Some(b) = from_env.filter(|p| p.is_file()).or_else(on_path) {
        return Some(b);
    }
    if std::env::var("QUADLAB_SKIP_BROWSER").as_deref() == Ok("1") {
        eprintln!("SKIPPED: no headless Chromium found and QUADLAB_SKIP_BROWSER=1");
        return None;
    }
    panic!(
        "the browser test needs headless Chromium, and none was found \
         (looked for $QUADLAB_CHROMIUM, then chromium, chromium-browser, google-chrome on PATH). \
         Install it with `apt-get update && apt-get install -y chromium`, point \
         QUADLAB_CHROMIUM at the binary, or set QUADLAB_SKIP_BROWSER=1 to skip these tests."
    );
}

/// Runs Chromium headless on `url` with `extra` flags, in a fresh profile,
/// killing it after two minutes.
fn chromium(browser: &Path, profile: &Path, extra: &[String], url: &str) -> Output {
    let _ = std::fs::remove_dir_all(profile);
    std::fs::create_dir_all(profile).unwrap();
    let mut cmd = Command::new(browser);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=0",
    ])
    .arg(format!("--user-data-dir={}", profile.display()))
    .args(extra)
    .arg(url)
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("Chromium starts");
    // Read both pipes on threads so a chatty browser cannot block.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut v).map(|_| v)
    });
    let t_err = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut v).map(|_| v)
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("Chromium did not finish within 120 s on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    Output {
        status,
        stdout: t_out.join().unwrap().unwrap(),
        stderr: t_err.join().unwrap().unwrap(),
    }
}

/// The value of `attr="…"` on the first element that has it.
fn attribute<'a>(dom: &'a str, attr: &str) -> Option<&'a str> {
    let key = format!("{attr}=\"");
    let start = dom.find(&key)? + key.len();
    Some(&dom[start..start + dom[start..].find('"')?])
}

/// The `href`s of the verdict summary's links in `dom`: in-page anchors
/// (without `#`) and other targets.
fn verdict_links(dom: &str) -> (Vec<String>, Vec<String>) {
    let Some(start) = dom.find("class=\"verdicts\"") else {
        return (Vec::new(), Vec::new());
    };
    let section = &dom[start..start + dom[start..].find("</section>").unwrap()];
    let mut anchors = Vec::new();
    let mut others = Vec::new();
    for part in section.split("href=\"").skip(1) {
        let href = &part[..part.find('"').unwrap()];
        match href.strip_prefix('#') {
            Some(a) => anchors.push(a.to_string()),
            None => others.push(href.to_string()),
        }
    }
    (anchors, others)
}

/// Loads `html` in Chromium and checks it; `figures` is the number of
/// interactive figures the page must draw, `verdicts` the least number of
/// lines its verdict summary must have (each linking to an id of the page).
fn check_page(browser: &Path, html: &Path, figures: usize, verdicts: usize, tag: &str) {
    let work = temp_dir(&format!("chromium-{tag}"));
    let url = format!("file://{}", html.canonicalize().unwrap().display());

    // 1. DOM after the scripts ran, with the self-test.
    let o = chromium(
        browser,
        &work.join("profile-dom"),
        &["--dump-dom".to_string()],
        &format!("{url}#selftest"),
    );
    assert!(o.status.success(), "chromium --dump-dom failed: {o:?}");
    let dom = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let console: Vec<&str> = stderr.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(
        console.is_empty(),
        "{tag}: the page wrote to the console:\n{}",
        console.join("\n")
    );
    let status = attribute(&dom, "data-qf-status").unwrap_or_else(|| {
        panic!("{tag}: the figure script did not run (no data-qf-status on <html>)")
    });
    let fields: Vec<(&str, usize)> = status
        .strip_prefix("ok ")
        .unwrap_or_else(|| panic!("{tag}: figure script status {status:?}"))
        .split(' ')
        .map(|kv| {
            let (k, v) = kv.split_once('=').unwrap();
            (k, v.parse().unwrap())
        })
        .collect();
    let get = |k: &str| fields.iter().find(|(n, _)| *n == k).map(|(_, v)| *v);
    assert_eq!(get("figures"), Some(figures), "{tag}: {status}");
    assert!(get("panels").unwrap() >= figures, "{tag}: {status}");
    assert_eq!(
        get("empty"),
        Some(0),
        "{tag}: panels without a line: {status}"
    );
    let polylines = dom.matches("class=\"qf-line\"").count();
    assert!(polylines >= figures, "{tag}: {polylines} live lines");
    assert!(
        !dom.contains("points=\"\""),
        "{tag}: an empty line was drawn"
    );

    let start = dom.find("id=\"qf-selftest\">").expect("self-test output") + 17;
    let report = &dom[start..start + dom[start..].find("</pre>").unwrap()];
    let report = report.replace("&quot;", "\"").replace("&amp;", "&");
    let v: serde_json::Value = serde_json::from_str(&report)
        .unwrap_or_else(|e| panic!("{tag}: self-test output {report:?}: {e}"));
    assert_eq!(v["figures"], figures, "{tag}: {v}");
    for r in v["results"].as_array().unwrap() {
        assert!(
            r["before"].as_u64() > Some(0) && r["after"] == 0,
            "{tag}: legend toggle did not hide the series: {r}"
        );
        assert_eq!(r["pressed"], "false", "{tag}: {r}");
        assert_eq!(r["restored"], r["before"], "{tag}: {r}");
        assert_eq!(r["zoomLinked"], true, "{tag}: linked zoom: {r}");
        assert!(
            r["readout"].as_str().is_some_and(|s| s.contains(':')),
            "{tag}: read-out {r}"
        );
    }
    assert_eq!(v["ok"], true, "{tag}: {v}");

    // The verdict summary: every line links to a section that exists.
    let (anchors, others) = verdict_links(&dom);
    assert!(
        anchors.len() >= verdicts,
        "{tag}: {} verdict links, expected at least {verdicts}",
        anchors.len()
    );
    for a in &anchors {
        assert!(
            dom.contains(&format!("id=\"{a}\"")),
            "{tag}: the verdict summary links to #{a}, which is no id of the page"
        );
    }
    for o in &others {
        assert!(!o.trim().is_empty(), "{tag}: empty verdict link");
    }

    // 2. A screenshot 1280 px wide is not blank.
    let png = work.join("screenshot.png");
    let o = chromium(
        browser,
        &work.join("profile-shot"),
        &[
            format!("--screenshot={}", png.display()),
            "--window-size=1280,2000".to_string(),
        ],
        &url,
    );
    assert!(o.status.success(), "chromium --screenshot failed: {o:?}");
    let img = image::open(&png)
        .unwrap_or_else(|e| panic!("{tag}: screenshot {}: {e}", png.display()))
        .to_rgb8();
    assert_eq!(img.width(), 1280, "{tag}: screenshot width");
    let first = *img.get_pixel(0, 0);
    let differing = img.pixels().filter(|p| **p != first).count();
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        differing * 100 > img.pixels().len() && colours.len() > 16,
        "{tag}: the screenshot {} looks blank ({differing} pixels differ from the corner, {} colours)",
        png.display(),
        colours.len()
    );
}

/// The report's links to the errata resolve, lexically, to `docs/ERRATA.md`
/// of this repository from the command's default output folder `default_out`.
fn errata_link_resolves(html: &Path, default_out: &str) {
    let page = std::fs::read_to_string(html).unwrap();
    let (_, others) = verdict_links(&page);
    assert!(!others.is_empty(), "{default_out}: no link to the errata");
    for link in others {
        let mut at = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(default_out);
        for part in link.split('/') {
            match part {
                ".." => assert!(at.pop(), "{link} climbs out of the repository"),
                "." | "" => {}
                p => at.push(p),
            }
        }
        assert!(
            at.is_file(),
            "{default_out}/report.html links to {link}, but {} does not exist",
            at.display()
        );
    }
}

/// A small report: verdicts, a table with verdict cells, two figures.
fn small_report() -> Document {
    let t: Vec<f64> = (0..=3000).map(|i| i as f64 * 0.005).collect();
    let panel = |name: &str, gain: f64| {
        let mut p =
            Panel::new(name, "time [s]", format!("{name} [m]")).with_hline(gain, "reference");
        for (k, c) in ["pid", "lqr", "dlqr"].iter().enumerate() {
            let y: Vec<f64> = t
                .iter()
                .map(|t| gain * (1.0 - (-(1.0 + k as f64) * t).exp() * (3.0 * t).cos()))
                .collect();
            let mut s = Series::new(c.to_uppercase(), t.clone(), y)
                .with_style(palette::style(c, "nonlinear"));
            if *c == "dlqr" {
                s = s.with_marker_at(9.5, "diverged 9.50 s");
            }
            p = p.with_series(s);
        }
        p
    };
    let fig = Figure {
        title: "Step responses".to_string(),
        panels: vec![
            panel("x", 1.0),
            panel("z", 0.5),
            panel("z", 0.5).zoomed(0.0, 2.0, "first 2 s"),
        ],
        columns: 3,
    };
    let svg = render_svg(&fig, (1200, 500)).unwrap();
    let second = Figure {
        title: String::new(),
        panels: vec![panel("y", -0.3)],
        columns: 1,
    };
    let svg2 = render_svg(&second, (1200, 500)).unwrap();
    Document {
        title: "Browser test report".to_string(),
        blocks: vec![
            Block::Verdicts(vec![
                Verdict {
                    claim: "PID settles in 2 s".to_string(),
                    status: VerdictStatus::Holds,
                    link_anchor: slug("Responses"),
                    docs: Some("https://example.invalid/ERRATA.md".to_string()),
                },
                Verdict {
                    claim: "DLQR never diverges".to_string(),
                    status: VerdictStatus::DoesNotHold,
                    link_anchor: slug("Responses"),
                    docs: None,
                },
            ]),
            Block::Heading {
                level: 2,
                text: "Responses".to_string(),
            },
            Block::Table {
                headers: vec!["claim".to_string(), "verdict".to_string()],
                rows: vec![
                    vec!["settles".to_string(), "holds".to_string()],
                    vec!["robust".to_string(), "holds on one plant".to_string()],
                ],
                caption: Some("Claims".to_string()),
            },
            Block::figure(&fig, svg, "figures/a.svg", "Three panels, one legend."),
            Block::figure(&second, svg2, "figures/b.svg", "One panel."),
        ],
    }
}

#[test]
fn small_report_works_in_chromium() {
    let Some(b) = browser() else { return };
    let dir = temp_dir("browser-small-report");
    let html = dir.join("report.html");
    std::fs::write(&html, render_html(&small_report())).unwrap();
    check_page(&b, &html, 2, 2, "small");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn paper_report_works_in_chromium() {
    let Some(b) = browser() else { return };
    let dir = temp_dir("browser-paper");
    ok(&quadlab(&["paper", "--out", dir.to_str().unwrap()]));
    let html = dir.join("report.html");
    let size = std::fs::metadata(&html).unwrap().len();
    assert!(size < 5_000_000, "paper report.html is {size} bytes");
    let figures = std::fs::read_to_string(&html)
        .unwrap()
        .matches("class=\"qf-data\"")
        .count();
    // Per case: translational, rotational, inputs and rotor speeds; and
    // the three margin figures.
    assert!(figures >= 12, "{figures} interactive figures");
    let claims = std::fs::read_to_string(dir.join("metrics.json"))
        .map(|j| serde_json::from_str::<serde_json::Value>(&j).unwrap())
        .unwrap()["claims"]
        .as_array()
        .unwrap()
        .len();
    assert!(claims > 0);
    check_page(&b, &html, figures, claims, "paper");
    errata_link_resolves(&html, "results/paper");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn robustness_report_works_in_chromium() {
    let Some(b) = browser() else { return };
    let dir = temp_dir("browser-robustness");
    ok(&quadlab(&["robustness", "--out", dir.to_str().unwrap()]));
    let html = dir.join("report.html");
    let size = std::fs::metadata(&html).unwrap().len();
    assert!(size < 5_000_000, "robustness report.html is {size} bytes");
    let figures = std::fs::read_to_string(&html)
        .unwrap()
        .matches("class=\"qf-data\"")
        .count();
    assert!(figures >= 4, "{figures} interactive figures");
    check_page(&b, &html, figures, 2, "robustness");
    errata_link_resolves(&html, "results/robustness");
    let _ = std::fs::remove_dir_all(&dir);
}
