//! A mutation fuzzer on stable Rust over the shipped scenarios and sweep
//! configs (`scenarios/*.toml`, `sweeps/*.toml`).
//!
//! Each case takes one shipped file and applies one to four seeded
//! mutations (ChaCha8, seed = case number ^ `QUADLAB_FUZZ_SEED`): a value
//! swapped for an extreme (NaN, ±inf, ±1e308, 5e-324, 0, -1, 1e30, huge
//! integers), a wrong type (string, bool, array, table), a control-character
//! string, a value scaled by a power of ten, a deleted or duplicated line,
//! a deleted or duplicated table, or a line copied from another file. The
//! text then goes through parse → validate → a short flight in-process
//! (duration capped to 400 plant steps and 0.2 s; a sweep config flies one
//! drawn flight), under `catch_unwind`. Invariants:
//!
//! - no panic (and no abort: an abort ends the test process);
//! - every error is one line; a field error names its field;
//! - no NaN or infinity in any output: the trajectory CSV, metrics.json
//!   (checked on a TOML rendering, which, unlike JSON, spells NaN and inf
//!   instead of writing `null`), a sweep row's numbers.
//!
//! The test suite runs `QUADLAB_FUZZ_CASES` cases (default 3,000, a few
//! seconds in release); any number runs with e.g.
//! `QUADLAB_FUZZ_CASES=1000000 cargo test --release -p quadlab --test fuzz -- --nocapture`
//! (docs/RELIABILITY.md records the largest run).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use quadlab::flight::{RunSummary, run, trajectory_csv};
use quadlab::scenario::{Scenario, ScenarioError};
use quadlab::studies::sweep::flight::{FlightKey, fly};
use quadlab::studies::sweep::{ConfigError, SweepConfig};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Longest flight a case flies (plant steps).
const MAX_STEPS: f64 = 400.0;
/// Longest simulated time a case flies (s).
const MAX_DURATION: f64 = 0.2;

const EXTREMES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "+inf",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "5e-324",
    "-5e-324",
    "0",
    "0.0",
    "-0.0",
    "-1",
    "1",
    "1e30",
    "1e-300",
    "1e7",
    "1e-9",
    "0.0015",
    "100000000",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "\"\"",
    "\"..\"",
    "\"/etc/passwd\"",
    "\"\\u001b]0;title\\u0007\\u001b[2J\"",
    "\"nan\"",
    "\"pid\"",
    "\"lqr\"",
    "\"dlqr\"",
    "\"hover\"",
    "\"linear\"",
    "true",
    "false",
    "[]",
    "[nan, inf]",
    "[1e308, 1e308, 1e308]",
    "[0,0,0,0,0,0,0,0,0,0,0,0]",
    "[inf,0,0,0,0,0,0,0,0,0,0,0]",
    "{}",
    "{ dist = \"uniform\", percent = 1e308 }",
    "{ dist = \"normal\", percent = nan }",
];

/// The corpus: (file name, text, is a sweep config).
fn corpus() -> Vec<(String, String, bool)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    for (dir, sweep) in [("scenarios", false), ("sweeps", true)] {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        for p in paths {
            let text = std::fs::read_to_string(&p).unwrap();
            files.push((p.display().to_string(), text, sweep));
        }
    }
    assert!(files.len() >= 10, "the shipped files are found");
    files
}

/// Where the value of `key = value` starts, if `line` is one.
fn value_start(line: &str) -> Option<usize> {
    let t = line.trim_start();
    if t.starts_with('#') || t.starts_with('[') {
        return None;
    }
    line.find('=').map(|i| i + 1)
}

/// The lines of the table starting at header line `i` (to the next header).
fn table_end(lines: &[String], i: usize) -> usize {
    (i + 1..lines.len())
        .find(|&j| lines[j].trim_start().starts_with('['))
        .unwrap_or(lines.len())
}

/// One seeded mutation of `lines` (`donor` lends lines from another file).
fn mutate(rng: &mut ChaCha8Rng, lines: &mut Vec<String>, donor: &[String]) {
    if lines.is_empty() {
        lines.push("x = 1".to_string());
        return;
    }
    let values: Vec<usize> = (0..lines.len())
        .filter(|&i| value_start(&lines[i]).is_some())
        .collect();
    let headers: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].trim_start().starts_with('['))
        .collect();
    let pick = |rng: &mut ChaCha8Rng, v: &[usize]| v[rng.random_range(0..v.len())];
    match rng.random_range(0..10u32) {
        0..=3 if !values.is_empty() => {
            let i = pick(rng, &values);
            let at = value_start(&lines[i]).unwrap_or(0);
            let extreme = EXTREMES[rng.random_range(0..EXTREMES.len())];
            lines[i] = format!("{} {extreme}", &lines[i][..at]);
        }
        4 if !values.is_empty() => {
            // scale a number by a power of ten
            let i = pick(rng, &values);
            let at = value_start(&lines[i]).unwrap_or(0);
            let v = lines[i][at..].trim().to_string();
            if let Ok(x) = v.parse::<f64>() {
                let e = rng.random_range(-320i32..=320);
                lines[i] = format!("{} {:e}", &lines[i][..at], x * 10f64.powi(e));
            }
        }
        5 => {
            let i = rng.random_range(0..lines.len());
            lines.remove(i);
        }
        6 => {
            let i = rng.random_range(0..lines.len());
            let l = lines[i].clone();
            lines.insert(rng.random_range(0..=lines.len()), l);
        }
        7 if !headers.is_empty() => {
            let i = pick(rng, &headers);
            lines.drain(i..table_end(lines, i));
        }
        8 if !headers.is_empty() => {
            let i = pick(rng, &headers);
            let table: Vec<String> = lines[i..table_end(lines, i)].to_vec();
            let at = rng.random_range(0..=lines.len());
            lines.splice(at..at, table);
        }
        _ if !donor.is_empty() => {
            let l = donor[rng.random_range(0..donor.len())].clone();
            lines.insert(rng.random_range(0..=lines.len()), l);
        }
        _ => {}
    }
}

/// What a case did.
#[derive(Debug, Default)]
struct Tally {
    refused: u64,
    flown: u64,
    flight_errors: u64,
}

/// Checks an error message: one non-empty line.
fn check_message(case: u64, msg: &str) {
    assert!(
        !msg.trim().is_empty() && !msg.contains('\n'),
        "case {case}: an error is not one line: {msg:?}"
    );
}

/// `text` without its quoted strings (messages such as "… is NaN or
/// infinity" are text, not values).
fn unquoted(text: &str) -> String {
    let (mut out, mut quoted, mut escaped) = (String::with_capacity(text.len()), false, false);
    for c in text.chars() {
        match (quoted, escaped, c) {
            (true, true, _) => escaped = false,
            (true, false, '\\') => escaped = true,
            (_, _, '"') => quoted = !quoted,
            (false, _, c) => out.push(c),
            (true, false, _) => {}
        }
    }
    out
}

/// Asserts that no value in `text` is NaN or infinite.
fn no_nonfinite(case: u64, what: &str, text: &str) {
    let text = unquoted(text);
    for token in text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-')) {
        let t = token.trim_start_matches('-').to_ascii_lowercase();
        assert!(
            t != "nan" && t != "inf" && t != "infinity",
            "case {case}: {what} holds {token}"
        );
    }
}

/// Caps the flight to [`MAX_STEPS`] plant steps and [`MAX_DURATION`].
fn shorten(s: &mut Scenario) {
    let dt = s.sim.dt;
    let cap = (MAX_STEPS * dt).min(MAX_DURATION).max(dt);
    s.sim.duration = s.sim.duration.min(cap);
}

fn fly_scenario(case: u64, text: &str, tally: &mut Tally) {
    let mut s = match Scenario::from_toml(text, "fuzz.toml", "fuzz") {
        Ok(s) => s,
        Err(e) => {
            if let ScenarioError::Field { source, .. } = &e {
                assert!(!source.field.is_empty(), "case {case}: {e}");
            }
            check_message(case, &e.to_string());
            tally.refused += 1;
            return;
        }
    };
    shorten(&mut s);
    match run(&s) {
        Err(e) => {
            check_message(case, &e.to_string());
            tally.flight_errors += 1;
        }
        Ok(result) => {
            let csv = trajectory_csv::to_csv(&result.trajectory)
                .unwrap()
                .into_bytes();
            no_nonfinite(case, "trajectory.csv", &String::from_utf8_lossy(&csv));
            let summary = RunSummary::new(&s, &result);
            // JSON writes NaN as null; TOML spells it, so check a TOML rendering
            let toml = toml::to_string(&summary).unwrap_or_else(|e| panic!("case {case}: {e}"));
            no_nonfinite(case, "metrics.json", &toml);
            serde_json::to_vec_pretty(&summary).unwrap();
            tally.flown += 1;
        }
    }
}

fn fly_sweep(case: u64, rng: &mut ChaCha8Rng, text: &str, dir: &Path, tally: &mut Tally) {
    let mut cfg = match SweepConfig::from_toml(text, "fuzz.toml", dir) {
        Ok(c) => c,
        Err(e) => {
            if let ConfigError::Field { source, .. } = &e {
                assert!(!source.field.is_empty(), "case {case}: {e}");
            }
            check_message(case, &e.to_string());
            tally.refused += 1;
            return;
        }
    };
    shorten(&mut cfg.scenario);
    let key = FlightKey {
        sample: rng.random_range(0..cfg.file.samples),
        level: rng.random_range(0..cfg.levels.len()),
        controller: rng.random_range(0..cfg.controllers.len()),
    };
    let flown = fly(&cfg, key, rng.random_bool(0.2));
    let row = &flown.row;
    let numbers = row
        .params
        .iter()
        .chain(row.metrics.iter().flatten())
        .chain(row.diverged_time.iter())
        .chain([&row.scale]);
    for v in numbers {
        assert!(v.is_finite(), "case {case}: a flights.csv number is {v}");
    }
    assert!(!row.reason.contains('\n'), "case {case}: {:?}", row.reason);
    if let Some(t) = &flown.trajectory {
        let csv = trajectory_csv::to_csv(t).unwrap().into_bytes();
        no_nonfinite(case, "a kept trajectory", &String::from_utf8_lossy(&csv));
    }
    row.to_line().unwrap();
    tally.flown += 1;
}

#[test]
fn the_checker_sees_values_not_messages() {
    assert_eq!(unquoted(r#"a = "x is NaN \" inf" b = 1"#), "a =  b = 1");
    no_nonfinite(
        0,
        "t",
        "reason = \"NaN or infinity\"\nx = 1.5e3\nname = \"inf\"",
    );
    let caught = catch_unwind(|| no_nonfinite(0, "t", "x = nan"));
    assert!(caught.is_err());
    let caught = catch_unwind(|| no_nonfinite(0, "t", "0.1,-inf,2"));
    assert!(caught.is_err());
}

#[test]
fn mutated_inputs_never_panic_nor_write_nan() {
    let cases: u64 = std::env::var("QUADLAB_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000);
    let seed: u64 = std::env::var("QUADLAB_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let files = corpus();
    let sweeps_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps");
    let mut tally = Tally::default();
    let start = std::time::Instant::now();
    for case in 0..cases {
        let mut rng = ChaCha8Rng::seed_from_u64(case ^ seed);
        let (_, text, sweep) = &files[rng.random_range(0..files.len())];
        let (_, donor, _) = &files[rng.random_range(0..files.len())];
        let donor: Vec<String> = donor.lines().map(str::to_string).collect();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        for _ in 0..rng.random_range(1..=4) {
            mutate(&mut rng, &mut lines, &donor);
        }
        let mutated = lines.join("\n") + "\n";
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            if *sweep {
                fly_sweep(case, &mut rng, &mutated, &sweeps_dir, &mut tally);
            } else {
                fly_scenario(case, &mutated, &mut tally);
            }
        }));
        if let Err(panic) = outcome {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("case {case} (seed {seed}) panicked: {msg}\n--- input ---\n{mutated}");
        }
    }
    println!(
        "fuzz: {cases} cases (seed {seed}) in {:.1} s: {} refused with a one-line error, \
         {} flown, {} refused at flight time; no panic, no NaN",
        start.elapsed().as_secs_f64(),
        tally.refused,
        tally.flown,
        tally.flight_errors
    );
}
