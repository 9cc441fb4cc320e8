//! Hot-path benchmarks: one RK4 step of each plant (through the engine's
//! `PlantStep`, ideal rotors), one control update of the PID cascade and of
//! LQR, and a whole 10-second flight of paper case 2 at dt = 10 µs (10⁶
//! steps) with each controller on each plant, logged at 1 kHz.
//!
//! Added for issue 6: the LQR design the CLI runs (CARE on the paper's
//! model with Q in the paper's A-matrix order, plus K: what
//! `bench/compare.py` compares with SciPy); one RK4 step of the nonlinear
//! plant *including* the LQR update and mixer, alone and as one step of a
//! real flight (`Simulation::run`, so with the engine's own per-step work); and a
//! 10-second nonlinear LQR flight that does not diverge (case 2's initial
//! state scaled by 0.1; the full case 2 reaches the pitch singularity at
//! t = 0.264 s), and the formatting of that flight's `trajectory.csv`.
//!
//! Run with short times on small machines:
//! `cargo bench --bench sim -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use quadlab::controllers::ControllerSpec;
use quadlab::controllers::cascade::{CascadeOptions, PidCascade};
use quadlab::controllers::lqr::{Lqr, LqrDesign, LqrOptions, ReferenceLaw, design};
use quadlab::flight::run;
use quadlab::flight::trajectory_csv::to_csv;
use quadlab::model::Input;
use quadlab::model::state::idx;
use quadlab::model::{Actuator, ActuatorConfig, External, QuadParams, StateVec};
use quadlab::plants::{EulerPlant, LinearPlant, PlantKind, QuaternionPlant};
use quadlab::scenario::preset;
use quadlab::sim::Controller;
use quadlab::sim::rk4::rk4_step;
use quadlab::sim::{Plant, PlantStep, SimConfig, Simulation};

const DT: f64 = 1e-5;

fn case2_state() -> StateVec {
    preset("paper-case2").expect("preset exists").x0
}

fn plant_step(c: &mut Criterion) {
    let params = QuadParams::default();
    let mut actuator = Actuator::new(&params, &ActuatorConfig::default());
    let u = quadlab::model::Input::new(10.0, 0.01, -0.02, 0.003);
    actuator.command(0.0, &u);
    let x0 = case2_state();
    let euler = EulerPlant::new(params, 89f64.to_radians());
    let quaternion = QuaternionPlant::new(params);
    let linear = LinearPlant::new(params, 0.0);
    c.bench_function("rk4 step, nonlinear-euler plant", |b| {
        b.iter(|| {
            let mut f = PlantStep::new(&euler, &actuator, External::default());
            rk4_step(&mut f, black_box(0.0), black_box(&x0), DT)
        })
    });
    // The quaternion plant's whole step: RK4 on its 13-vector, the
    // renormalization and the 12-state (Euler) view the engine takes.
    let s0 = quaternion.embed(&x0);
    c.bench_function("rk4 step + view, nonlinear (quaternion) plant", |b| {
        b.iter(|| {
            let mut f = PlantStep::new(&quaternion, &actuator, External::default());
            let s = quaternion.finish_step(rk4_step(&mut f, black_box(0.0), black_box(&s0), DT));
            quaternion.view(&s)
        })
    });
    c.bench_function("rk4 step, linear plant", |b| {
        b.iter(|| {
            let mut f = PlantStep::new(&linear, &actuator, External::default());
            rk4_step(&mut f, black_box(0.0), black_box(&x0), DT)
        })
    });
}

fn control_update(c: &mut Criterion) {
    let params = QuadParams::default();
    let mut r = StateVec::zeros();
    r[idx::Z] = 0.45;
    let x = case2_state();
    let mut pid = PidCascade::new(&params, &CascadeOptions::default(), DT).expect("valid");
    c.bench_function("control update, PID cascade", |b| {
        b.iter(|| pid.update(0.0, black_box(&x), black_box(&r)))
    });
    let k = design(&params, &LqrOptions::default(), DT)
        .expect("design")
        .k;
    let mut lqr = Lqr::new(&params, k, ReferenceLaw::Tracking);
    c.bench_function("control update, LQR", |b| {
        b.iter(|| lqr.update(0.0, black_box(&x), black_box(&r)))
    });
}

/// The CLI's LQR design (`quadlab lqr --preset paper`): CARE by the sign
/// function + refinement, K and the residual, on the paper's model.
fn lqr_design(c: &mut Criterion) {
    let params = QuadParams::default();
    let opts = LqrOptions::default();
    let d = design(&params, &opts, DT).expect("design");
    println!(
        "paper LQR design: relative residual {:.2e}, {} iterations",
        d.solution.residual, d.solution.iterations
    );
    c.bench_function("lqr design, paper CARE (Q in A-matrix order)", |b| {
        b.iter(|| design(black_box(&params), black_box(&opts), DT).expect("design"))
    });
}

/// One engine step with control at every step: LQR update, mixer
/// (actuator command), then one RK4 step of the nonlinear plant with the
/// held wrench, as the engine does for ideal rotors. The plant is its
/// own type and the controller a trait object, as `scenario::run` passes
/// them to the engine.
fn step_with_lqr(c: &mut Criterion) {
    let params = QuadParams::default();
    let plant = EulerPlant::new(params, 89f64.to_radians());
    let mut actuator = Actuator::new(&params, &ActuatorConfig::default());
    let k = design(&params, &LqrOptions::default(), DT)
        .expect("design")
        .k;
    let mut lqr: Box<dyn Controller> = Box::new(Lqr::new(&params, k, ReferenceLaw::Tracking));
    let mut r = StateVec::zeros();
    r[idx::Z] = 0.45;
    let x0 = case2_state() * 0.1;
    c.bench_function("rk4 step + LQR update + mixer, nonlinear plant", |b| {
        b.iter(|| {
            let x = black_box(&x0);
            let u: Input = lqr.update(0.0, x, black_box(&r));
            actuator.command(0.0, &u);
            let mut f = PlantStep::new(&plant, &actuator, External::default());
            rk4_step(&mut f, 0.0, x, DT)
        })
    });

    // The same work measured inside a real flight: each criterion iteration
    // is one plant step of `simulate` (0.1 × case 2, LQR at every step, log
    // at 1 kHz), so the figure also holds the engine's own per-step work:
    // reference, sensor, disturbance, the state check and the log.
    let mut s = preset("paper-case2").expect("preset exists");
    s.sim.dt = DT;
    s.sim.control_period = DT;
    s.sim.log_every = 100;
    let x0 = s.x0 * 0.1;
    c.bench_function(
        "engine step in a flight: LQR + mixer + RK4, nonlinear",
        |b| {
            b.iter_custom(|iters| {
                let cfg = SimConfig {
                    duration: iters as f64 * DT,
                    ..s.sim
                };
                let actuator = Actuator::new(&params, &ActuatorConfig::default());
                let mut lqr: Box<dyn Controller> =
                    Box::new(Lqr::new(&params, k, ReferenceLaw::Tracking));
                let start = Instant::now();
                let res = Simulation::new(&plant, lqr.as_mut(), &s.reference, actuator)
                    .from(x0)
                    .config(cfg)
                    .run();
                let elapsed = start.elapsed();
                assert!(res.expect("flies").status.completed());
                elapsed
            })
        },
    );
}

/// A 10 s nonlinear LQR flight that completes: case 2's initial state
/// scaled by 0.1 (the flight `bench/compare.py` flies, for 10 s instead of 2).
fn flight_lqr_nonlinear_small(c: &mut Criterion) {
    let mut g = c.benchmark_group("10 s flight, 0.1 x case 2, dt 10 us");
    g.sample_size(10);
    let mut s = preset("paper-case2").expect("preset exists");
    s.x0 *= 0.1;
    s.sim.dt = DT;
    s.sim.control_period = DT;
    s.sim.duration = 10.0;
    s.sim.log_every = 100;
    s.plant = PlantKind::Nonlinear;
    s.controller = ControllerSpec::Lqr(LqrOptions::default());
    let res = run(&s).expect("flies");
    assert!(res.status.completed(), "{}", res.status);
    g.bench_function("nonlinear/lqr", |b| {
        b.iter(|| run(black_box(&s)).expect("flies"))
    });
    // Its `trajectory.csv` (10,001 rows of 25 values), formatted as
    // `quadlab run` formats it (in parallel blocks, on every core).
    g.bench_function("nonlinear/lqr: trajectory.csv", |b| {
        b.iter(|| to_csv(black_box(&res.trajectory)).expect("formats").len())
    });
    g.finish();
}

fn flight(c: &mut Criterion) {
    let mut g = c.benchmark_group("10 s flight, case 2, dt 10 us");
    g.sample_size(10);
    for plant in [PlantKind::Nonlinear, PlantKind::Linear] {
        for (name, spec) in [
            ("pid", ControllerSpec::Pid(Box::default())),
            ("lqr", ControllerSpec::Lqr(LqrOptions::default())),
            (
                "dlqr",
                ControllerSpec::Lqr(LqrOptions {
                    design: LqrDesign::Discrete,
                    ..Default::default()
                }),
            ),
        ] {
            let mut s = preset("paper-case2").expect("preset exists");
            s.sim.dt = DT;
            s.sim.control_period = DT;
            s.sim.duration = 10.0;
            s.sim.log_every = 100;
            s.plant = plant;
            s.controller = spec;
            g.bench_function(format!("{}/{name}", plant.name()), |b| {
                b.iter(|| run(black_box(&s)).expect("flies"))
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No plots: the plotters backend needs system fonts.
    config = Criterion::default().without_plots();
    targets = plant_step, control_update, lqr_design, step_with_lqr, flight, flight_lqr_nonlinear_small
}
criterion_main!(benches);
