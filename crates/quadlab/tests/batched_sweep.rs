//! The batched engine against the scalar one: the same sweep flown on every
//! engine (scalar, AVX2, AVX-512 where the CPU has them, the detected
//! one), on 1 and 2 threads and as shards, gives `flights.csv` and the kept
//! trajectories to the byte. The flights mix what a lane carries (drawn
//! mass, kf, km, motor time constant; rotor limits and motor lag, or ideal
//! rotors, which the engine commands lane-wise; Dryden
//! turbulence and a noisy, delayed sensor seeded per sample), lanes that
//! diverge at different times next to lanes that complete, the lane-wise
//! controllers (PID cascade, LQR, DLQR) and one that falls back to a
//! scalar controller per lane (a cascade with anti-windup), and a sample
//! count that leaves partial batches. The reference steps mid-flight and
//! the log takes every third step, so a lane that stops between two
//! logged samples logs its last state with the reference it last had.
//! The Euler-angle plant is batched as well, its pitch singularity
//! checked lane by lane.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use quadlab::flight::batch::Engine;
use quadlab::studies::Silent;
use quadlab::studies::sweep::row::FlightStatus;
use quadlab::studies::sweep::{RunOptions, Shard, SweepConfig, finish, run_flights_on};

const SCENARIO: &str = r#"
name = "batch-check"
plant = "nonlinear"
dt = 0.001
control_period = 0.002
duration = 1.5
log_every = 3
seed = 7
[params]
drag = [0.3, 0.3, 0.3]
[initial]
state = [0.0, 0.0, 0.0, 0.1, -0.1, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
[reference.z]
kind = "step"
value = 0.45
time = 0.4
ACTUATOR
[disturbance]
turbulence = { w20 = 7.7, altitude = 10.0 }
[sensor]
noise_std = [0.002, 0.002, 0.002, 0.001, 0.001, 0.001, 0.005, 0.005, 0.005, 0.002, 0.002, 0.002]
delay = 0.002
[bounds]
velocity = VELOCITY
[controller]
kind = "pid"
"#;

const SWEEP: &str = r#"
samples = 11
seed = 3
controllers = ["pid", "dlqr", "lqr", "pid-aw"]
keep_trajectories = 2
levels = [0.5, 1.0]
[base]
scenario = "scenario.toml"
plant = "PLANT"
[uncertainty]
mass = { dist = "uniform", percent = 30 }
kf = { dist = "normal", percent = 5 }
km = { dist = "uniform", percent = 10 }
motor_time_constant = { dist = "uniform", percent = 20 }
[variants.pid-aw]
kind = "pid"
[variants.pid-aw.z]
kp = 9.09
ki = 1.94
kd = 10.41
anti_windup = "clamping"
"#;

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadlab-batched-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Rotor limits and motor lag (the scalar actuator of every lane).
const REAL_ROTORS: &str = "[actuator]\nlimits = true\nmotor_time_constant = 0.03";

/// Rotor limits without motor lag: the engine commands them lane-wise
/// too, desaturating a command beyond the limits by the lane's scalar
/// mixer; no motor time constant is drawn.
const LIMITED_ROTORS: &str = "[actuator]\nlimits = true";

/// Ideal rotors: the engine commands them lane-wise
/// (`model::actuator_lanes`); no motor time constant is drawn.
const IDEAL_ROTORS: &str = "";

/// The config of `plant` with velocity bound `velocity` and the
/// `actuator` table, its files in `d`.
fn config(d: &Path, plant: &str, velocity: f64, actuator: &str) -> SweepConfig {
    let scenario = SCENARIO
        .replace("VELOCITY", &velocity.to_string())
        .replace("ACTUATOR", actuator);
    std::fs::write(d.join("scenario.toml"), scenario).unwrap();
    let mut text = SWEEP.replace("PLANT", plant);
    if actuator != REAL_ROTORS {
        // A spread of a nominal 0 is refused: the rotors stay ideal.
        text = text.replace(
            "motor_time_constant = { dist = \"uniform\", percent = 20 }\n",
            "",
        );
    }
    SweepConfig::from_toml(&text, "sweep.toml", d).unwrap()
}

/// `flights.csv` and every kept trajectory of a run into `out`.
fn run(
    cfg: &SweepConfig,
    out: &Path,
    engine: Engine,
    threads: usize,
    shard: Shard,
) -> Vec<(String, Vec<u8>)> {
    let opts = RunOptions { shard, threads };
    let (_, meta) = run_flights_on(cfg, out, opts, engine, &Silent).unwrap();
    finish(out, &meta).unwrap();
    let mut files = vec![(
        "flights.csv".to_string(),
        std::fs::read(out.join("flights.csv")).unwrap(),
    )];
    let traj = out.join("trajectories");
    let mut names: Vec<_> = std::fs::read_dir(&traj)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for n in names {
        let bytes = std::fs::read(traj.join(&n)).unwrap();
        files.push((n, bytes));
    }
    files
}

fn same_on_every_engine(plant: &str, velocity: f64, actuator: &str) {
    let d = dir(&format!("{plant}-{}", actuator.len()));
    let cfg = config(&d, plant, velocity, actuator);
    let reference = run(&cfg, &d.join("scalar"), Engine::Scalar, 1, Shard::ALL);
    let csv = String::from_utf8(reference[0].1.clone()).unwrap();
    // The sweep is a real test: flights diverge at several different times
    // and others complete, for the lane-wise and the per-lane controllers.
    let rows = quadlab::studies::sweep::output::read_rows(&d.join("scalar").join("flights.csv"))
        .unwrap()
        .0;
    let diverged: BTreeSet<u64> = rows
        .iter()
        .filter_map(|r| r.diverged_time.map(|t| (t * 1e6) as u64))
        .collect();
    let completed = rows
        .iter()
        .filter(|r| r.status == FlightStatus::Completed)
        .count();
    assert!(
        diverged.len() >= 3,
        "{plant}: divergence times {diverged:?}\n{csv}"
    );
    let reasons: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "{} {:?} {}",
                r.controller,
                r.diverged_time,
                r.reason.split(" is").next().unwrap_or("")
            )
        })
        .collect();
    assert!(
        completed >= 10,
        "{plant}: {completed} completed\n{reasons:#?}"
    );
    if actuator.contains("limits") {
        // The limits are met: some completed flights were clamped.
        let i = quadlab::studies::sweep::row::metric_index("saturated_fraction").unwrap();
        let clamped = rows
            .iter()
            .filter(|r| r.metrics[i].is_some_and(|f| f > 0.0))
            .count();
        assert!(clamped >= 3, "{plant}: {clamped} flights clamped");
    }
    assert!(
        reference.len() == 1 + 2 * 2 * 4,
        "{plant}: {} files",
        reference.len()
    );
    for (engine, threads) in [
        (Engine::Avx2, 1),
        (Engine::Avx512, 2),
        (Engine::detect(), 2),
    ] {
        let out = d.join(format!("{engine:?}-{threads}"));
        let got = run(&cfg, &out, engine, threads, Shard::ALL);
        assert_eq!(got.len(), reference.len());
        for ((name, a), (_, b)) in reference.iter().zip(&got) {
            assert!(
                a == b,
                "{plant}: {name} differs on {engine:?} with {threads} threads"
            );
        }
    }
    // A shard holds exactly its samples' rows of the whole sweep.
    let whole: BTreeSet<&str> = csv.lines().skip(1).collect();
    let shard = Shard { index: 1, count: 3 };
    let part = run(&cfg, &d.join("shard"), Engine::detect(), 2, shard);
    let part = String::from_utf8(part[0].1.clone()).unwrap();
    let lines: Vec<&str> = part.lines().skip(1).collect();
    assert_eq!(lines.len(), 4 * 2 * 4);
    assert!(
        lines.iter().all(|l| whole.contains(l)),
        "{plant}: shard rows differ"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn nonlinear_sweep_is_the_same_on_every_engine() {
    same_on_every_engine("nonlinear", 9.0, REAL_ROTORS);
}

#[test]
fn nonlinear_sweep_with_ideal_rotors_is_the_same_on_every_engine() {
    same_on_every_engine("nonlinear", 9.0, IDEAL_ROTORS);
}

#[test]
fn nonlinear_sweep_with_rotor_limits_alone_is_the_same_on_every_engine() {
    same_on_every_engine("nonlinear", 9.0, LIMITED_ROTORS);
}

#[test]
fn linear_sweep_is_the_same_on_every_engine() {
    same_on_every_engine("linear", 9.0, REAL_ROTORS);
}

#[test]
fn euler_sweep_is_the_same_on_every_engine() {
    same_on_every_engine("nonlinear-euler", 9.0, REAL_ROTORS);
}
