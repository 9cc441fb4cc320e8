//! A 1,000-flight Monte Carlo sweep (issue 6 §1): paper case 1 on the
//! nonlinear plant, mass drawn uniformly within ±10 %, the PID cascade,
//! 2-second flights at dt = control period = 1 ms (2,000 plant steps each),
//! on all available cores, into a fresh temporary folder per iteration.
//!
//! Figures: `run_flights` alone (the flights and the streamed
//! `flights.csv` rows) and `run_flights` + `finish` (sorting, `summary.json`
//! and the SVG + PNG figures); then, side by side in the same run, the
//! scalar engine against the batched ones (issue 15, target 2): the whole
//! `run_flights` on each engine, and the flights alone (`fly_batch` of 64
//! drawn scenarios, no metrics, one thread). Criterion reports flights/s as
//! its throughput; a first run prints plant steps/s.
//!
//! `cargo bench -p quadlab --bench sweep -- --warm-up-time 1 --measurement-time 10`

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quadlab::flight::batch::{Engine, fly_batch};
use quadlab::report::sweep::finish;
use quadlab::sim::Trajectory;
use quadlab::sim::batch::LaneLog;
use quadlab::studies::Silent;
use quadlab::studies::sweep::flight::{FlightKey, drawn_scenario};
use quadlab::studies::sweep::row::FlightStatus;
use quadlab::studies::sweep::{RunOptions, Shard, SweepConfig, run_flights, run_flights_on};

const FLIGHTS: u64 = 1000;

const CONFIG: &str = r#"
samples = 1000
seed = 6
controllers = ["pid"]
keep_trajectories = 3

[base]
scenario = "paper-case1"
plant = "nonlinear"
dt = 0.001
control_period = 0.001
duration = 2.0
log_every = 1

[uncertainty]
mass = { dist = "uniform", percent = 10 }
"#;

fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// A fresh, empty folder under the system temp dir.
fn fresh_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadlab-bench-sweep-{}-{tag}", std::process::id()));
    if d.exists() {
        std::fs::remove_dir_all(&d).expect("remove the previous bench folder");
    }
    d
}

fn opts() -> RunOptions {
    RunOptions {
        shard: Shard::ALL,
        threads: threads(),
    }
}

/// One sweep into `dir` (emptied first); returns the time of the timed part.
fn one(cfg: &SweepConfig, dir: &Path, with_finish: bool) -> Duration {
    if dir.exists() {
        std::fs::remove_dir_all(dir).expect("empty the bench folder");
    }
    let start = Instant::now();
    let (report, meta) = run_flights(cfg, dir, opts(), &Silent).expect("sweep runs");
    assert_eq!(report.flown, FLIGHTS);
    if with_finish {
        finish(dir, &meta).expect("sweep finishes");
    }
    start.elapsed()
}

fn sweep(c: &mut Criterion) {
    let cfg = SweepConfig::from_toml(CONFIG, "benches/sweep.rs", Path::new(".")).expect("config");
    let dir = fresh_dir("main");
    let start = Instant::now();
    let (report, meta) = run_flights(&cfg, &dir, opts(), &Silent).expect("sweep runs");
    let wall = start.elapsed().as_secs_f64();
    let (fin, _) = finish(&dir, &meta).expect("sweep finishes");
    let completed = fin
        .rows
        .iter()
        .filter(|r| r.status == FlightStatus::Completed)
        .count();
    println!(
        "1000-flight sweep on {} threads: {} plant steps in {:.3} s of flights \
         ({:.0} flights/s, {:.3e} plant steps/s); {completed} of {} completed",
        threads(),
        report.steps,
        wall,
        report.flown as f64 / wall,
        report.steps as f64 / wall,
        fin.rows.len(),
    );

    let mut g = c.benchmark_group("sweep 1000 flights, case 1 nonlinear, pid, 2 s at 1 kHz");
    g.sample_size(10);
    g.throughput(Throughput::Elements(FLIGHTS));
    g.bench_function("run_flights", |b| {
        b.iter_custom(|n| (0..n).map(|_| one(&cfg, &dir, false)).sum())
    });
    g.bench_function("run_flights + finish", |b| {
        b.iter_custom(|n| (0..n).map(|_| one(&cfg, &dir, true)).sum())
    });
    g.finish();

    let engines: Vec<Engine> = [Engine::Scalar, Engine::Avx2, Engine::Avx512]
        .into_iter()
        .filter(|e| e.available())
        .collect();
    let mut g = c.benchmark_group("sweep 1000 flights by engine");
    g.sample_size(10);
    g.throughput(Throughput::Elements(FLIGHTS));
    for &engine in &engines {
        g.bench_function(engine.name(), |b| {
            b.iter_custom(|n| {
                (0..n)
                    .map(|_| {
                        std::fs::remove_dir_all(&dir).ok();
                        let start = Instant::now();
                        run_flights_on(&cfg, &dir, opts(), engine, &Silent).expect("sweep runs");
                        start.elapsed()
                    })
                    .sum()
            })
        });
    }
    g.finish();

    // The flights alone: 64 drawn plants, one thread, logs reused.
    let scenarios: Vec<_> = (0..64)
        .map(|sample| {
            let key = FlightKey {
                sample,
                level: 0,
                controller: 0,
            };
            drawn_scenario(&cfg, key)
        })
        .collect();
    let nominal = cfg.scenario.design_params;
    let mut g = c.benchmark_group("64 flights of 2 s at 1 kHz by engine (no metrics)");
    g.sample_size(10);
    g.throughput(Throughput::Elements(64));
    for &engine in &engines {
        let mut logs: Vec<Trajectory> = Vec::new();
        g.bench_function(engine.name(), |b| {
            b.iter(|| {
                let mut log_for = |_| LaneLog::Trajectory(logs.pop().unwrap_or_default());
                let flown = fly_batch(&scenarios, &nominal, engine, &mut log_for);
                logs.extend(
                    flown
                        .into_iter()
                        .map(|r| r.expect("flies").result.trajectory),
                );
            })
        });
    }
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = sweep
}
criterion_main!(benches);
