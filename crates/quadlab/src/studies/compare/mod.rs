//! The fair comparison: several controllers (e.g. the PID cascade and the
//! LQI, each tuned by `quadlab tune` with one spec and one budget) flown on
//! the same single flights and robustness sweeps, side by side, with
//! margins and a verdict computed from the flights.
//!
//! A comparison ([`spec`]) names the entrants, the single flights (cases:
//! a scenario with overrides, e.g. the paper's three cases on the real
//! vehicle) and the sweep files. Every case and sweep is flown by the sweep
//! runner with its controllers replaced by the entrants (as `[variants]`):
//! same plants, turbulence and seeds for every entrant (paired samples); a
//! case is a sweep of one sample without uncertainty. Per case and sweep
//! the report gives each entrant's success (with the Wilson 95 % interval
//! for the sweeps), the medians of the z settling time to the reference,
//! the control effort `∫‖U − U_hover‖² dt` and the saturated fraction, and
//! the sampled-data check and plant-input margins of its loop at the
//! scenario's nominal plant ([`loops`]). The verdicts are in [`verdict`].
//!
//! Folders: `out/cases/<n>-<scenario>/` and `out/sweeps/<file stem>/`
//! (each a sweep folder: `flights.csv`, `sweep.json`, `summary.json`),
//! `out/comparison.json`, `out/report.md`, `out/report.html`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::scenario::Scenario;
use crate::studies::progress::Progress;
use crate::studies::sweep::config::{BaseConfig, SweepFile};
use crate::studies::sweep::summary::Group;
use crate::studies::sweep::{RunOptions, Shard, SweepConfig, SweepError, finish, run_flights};
use quadlab_render::atomic::write_atomic;
use quadlab_render::document::{render_html, render_markdown};

mod loops;
mod report;
pub mod spec;
pub mod verdict;

pub use loops::{EntrantLoop, InputMargins};
pub use spec::{CompareSpec, load_controller};
pub use verdict::{Pooled, wilson};

/// A single flight per entrant, or a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OutcomeKind {
    /// One flight of a scenario per entrant.
    Case,
    /// A Monte Carlo sweep.
    Sweep,
}

/// The outcome of one case or sweep.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// Case or sweep.
    pub kind: OutcomeKind,
    /// What was flown: the scenario and how it was flown (a case), or the
    /// sweep file.
    pub name: String,
    /// Its folder, relative to the output folder.
    pub folder: String,
    /// Per entrant, in entrant order.
    pub groups: Vec<Group>,
    /// Each entrant's loop at the scenario's nominal plant.
    pub loops: Vec<EntrantLoop>,
    /// The verdict sentence.
    pub verdict: String,
    /// The entrant judged better (a sweep), if any.
    #[serde(skip)]
    pub better: Option<usize>,
}

/// Everything `comparison.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Entrant names and their controller kinds.
    pub entrants: Vec<(String, String)>,
    /// Single flights.
    pub cases: Vec<Outcome>,
    /// Sweeps.
    pub sweeps: Vec<Outcome>,
    /// Pooled sweep success per entrant.
    pub pooled: Vec<Pooled>,
    /// The overall verdict sentence.
    pub verdict: String,
}

/// How a scenario is flown, for a case's name.
fn describe(s: &Scenario) -> String {
    let mut parts = vec![
        s.plant.name().to_string(),
        format!("{:.0} Hz control", 1.0 / s.sim.control_period),
    ];
    if s.actuator.limits {
        parts.push("rotor limits".into());
    }
    if s.actuator.motor_time_constant > 0.0 {
        parts.push(format!(
            "motor lag {:.0} ms",
            1e3 * s.actuator.motor_time_constant
        ));
    }
    if s.sensor.delay > 0.0 {
        parts.push(format!("sensor delay {:.0} ms", 1e3 * s.sensor.delay));
    }
    format!("{} ({})", s.name, parts.join(", "))
}

/// What flying one sweep file gave.
struct Flown {
    scenario: Scenario,
    groups: Vec<Group>,
    loops: Vec<EntrantLoop>,
}

/// Flies `file` with its controllers replaced by the entrants into `sub`.
fn fly(
    spec: &CompareSpec,
    mut file: SweepFile,
    origin: &str,
    dir: &Path,
    sub: &Path,
    threads: usize,
    progress: &dyn Progress,
) -> Result<Flown, SweepError> {
    file.controllers = spec.entrants.iter().map(|(n, _)| n.clone()).collect();
    file.variants = spec.entrants.iter().cloned().collect::<BTreeMap<_, _>>();
    file.levels = None;
    let text = toml::to_string(&file).map_err(|e| SweepError::Io(format!("{origin}: {e}")))?;
    let cfg =
        SweepConfig::from_toml(&text, origin, dir).map_err(|e| SweepError::Input(e.to_string()))?;
    let opts = RunOptions {
        shard: Shard::ALL,
        threads,
    };
    let (_, meta) = run_flights(&cfg, sub, opts, progress)?;
    let groups = finish(sub, &meta)?.groups;
    let loops = spec
        .entrants
        .iter()
        .enumerate()
        .map(|(c, (name, _))| loops::entrant_loop(name, &cfg.scenario_for(c)))
        .collect();
    Ok(Flown {
        scenario: cfg.scenario,
        groups,
        loops,
    })
}

/// A case as a sweep of one sample without uncertainty, keeping its
/// trajectories.
fn case_file(base: &BaseConfig) -> SweepFile {
    SweepFile {
        samples: 1,
        seed: 0,
        controllers: Vec::new(),
        keep_trajectories: 1,
        levels: None,
        base: base.clone(),
        uncertainty: Default::default(),
        variants: BTreeMap::new(),
    }
}

/// Flies every entrant on every case and sweep of `spec` into `out` and
/// writes `out/comparison.json`, `report.md` and `report.html` (module
/// docs).
///
/// # Errors
/// A bad case, sweep file or entrant name (`SweepError::Input`), or I/O.
pub fn compare(
    spec: &CompareSpec,
    out: &Path,
    threads: usize,
    progress: &dyn Progress,
) -> Result<Comparison, SweepError> {
    let mut cases = Vec::new();
    for (i, base) in spec.cases.iter().enumerate() {
        let stem = Path::new(&base.scenario)
            .file_stem()
            .map_or("case".into(), |s| s.to_string_lossy().into_owned());
        let folder = format!("cases/{}-{stem}", i + 1);
        let origin = format!("cases[{i}]");
        let f = fly(
            spec,
            case_file(base),
            &origin,
            &spec.dir,
            &out.join(&folder),
            threads,
            progress,
        )?;
        cases.push(Outcome {
            kind: OutcomeKind::Case,
            name: describe(&f.scenario),
            folder,
            verdict: verdict::case_verdict(&f.groups),
            groups: f.groups,
            loops: f.loops,
            better: None,
        });
    }
    let mut sweeps = Vec::new();
    for path in &spec.sweeps {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SweepError::Input(format!("{origin}: {e}")))?;
        let mut file: SweepFile =
            toml::from_str(&text).map_err(|e| SweepError::Input(format!("{origin}: {e}")))?;
        file.keep_trajectories = 0;
        let stem = path
            .file_stem()
            .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
        let folder = format!("sweeps/{stem}");
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let f = fly(
            spec,
            file,
            &origin,
            &dir,
            &out.join(&folder),
            threads,
            progress,
        )?;
        let (verdict, better) = verdict::sweep_verdict(&f.groups);
        sweeps.push(Outcome {
            kind: OutcomeKind::Sweep,
            name: origin,
            folder,
            groups: f.groups,
            loops: f.loops,
            verdict,
            better,
        });
    }
    let pooled: Vec<Pooled> = spec
        .entrants
        .iter()
        .enumerate()
        .map(|(c, (name, _))| {
            let successes = sweeps.iter().map(|o| o.groups[c].successes).sum();
            let flights = sweeps.iter().map(|o| o.groups[c].flights).sum();
            Pooled {
                controller: name.clone(),
                successes,
                flights,
                interval: wilson(successes, flights),
                sweeps_won: sweeps.iter().filter(|o| o.better == Some(c)).count(),
                cases_succeeded: cases.iter().filter(|o| o.groups[c].successes > 0).count(),
            }
        })
        .collect();
    let comparison = Comparison {
        entrants: spec
            .entrants
            .iter()
            .map(|(n, s)| (n.clone(), s.name().to_string()))
            .collect(),
        verdict: {
            let names: Vec<String> = spec.entrants.iter().map(|(n, _)| n.clone()).collect();
            let loops: Vec<(&str, &[EntrantLoop])> = cases
                .iter()
                .chain(&sweeps)
                .map(|o| (o.name.as_str(), o.loops.as_slice()))
                .collect();
            format!(
                "{} {}",
                verdict::overall_verdict(&pooled, sweeps.len(), cases.len()),
                verdict::margins_sentence(&names, &loops)
            )
        },
        cases,
        sweeps,
        pooled,
    };
    write_outputs(out, &comparison)?;
    Ok(comparison)
}

/// `comparison.json`, `report.md` and `report.html`.
fn write_outputs(out: &Path, c: &Comparison) -> Result<(), SweepError> {
    let io = |what: &str, e: String| SweepError::Io(format!("{}: {e}", out.join(what).display()));
    let mut json =
        serde_json::to_vec_pretty(c).map_err(|e| io("comparison.json", e.to_string()))?;
    json.push(b'\n');
    write_atomic(&out.join("comparison.json"), &json)
        .map_err(|e| io("comparison.json", e.to_string()))?;
    let doc = report::document(c);
    write_atomic(&out.join("report.md"), render_markdown(&doc).as_bytes())
        .map_err(|e| io("report.md", e.to_string()))?;
    write_atomic(&out.join("report.html"), render_html(&doc).as_bytes())
        .map_err(|e| io("report.html", e.to_string()))?;
    Ok(())
}
