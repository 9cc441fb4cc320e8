//! `quadlab._quadlab`: the compiled half of the Python package `quadlab`.
//!
//! The public, documented API is `python/quadlab/__init__.py`, which turns
//! its arguments into `float64` arrays and plain values and calls the
//! functions here. Conventions of every function:
//!
//! - bad input raises `ValueError` with the one-line message the command
//!   line prints for the same mistake (after `error: `, at exit code 2);
//!   where the command line names a `--system FILE`, the message here names
//!   the matrix the same way without the file prefix;
//! - anything unexpected (an I/O failure, a solver that does not converge, a
//!   Rust panic) raises `RuntimeError`: no panic unwinds into Python;
//! - long calls ([`simulate`], [`sweep`], [`paper`]) run on a worker thread
//!   with the GIL released, while the calling thread polls for signals:
//!   Ctrl-C raises `KeyboardInterrupt` (see `run_interruptible`).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use nalgebra::DMatrix;
use numpy::ndarray::{Array1, Array2};
use numpy::{Complex64, IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use quadlab::analysis::margins_json::to_json;
use quadlab::analysis::stability::{self, Eigenvalue};
use quadlab::analysis::{CrossingTime, StepInfoOptions, step_info as signal_step_info};
use quadlab::controllers::ControllerSpec;
use quadlab::controllers::lqr::{LqrOptions, QOrder};
use quadlab::flight::batch::Engine;
use quadlab::flight::summary::RunSummary;
use quadlab::flight::{self, trajectory_csv};
use quadlab::linalg::margins::{LoopSystem, MarginError, MarginOptions, loop_margins};
use quadlab::linalg::{LinalgError, solve_care, solve_dare};
use quadlab::model::state::{INPUT_NAMES, STATE_NAMES};
use quadlab::model::{QuadParams, hover_linearization};
use quadlab::plants::PlantKind;
use quadlab::scenario::Scenario;
use quadlab::studies::Progress;
use quadlab::studies::sweep::{RunOptions, Shard, SweepConfig, SweepError, run_flights};
use quadlab::validate::{FieldError, positive};
use quadlab::{report, studies};

/// A `ValueError` (bad input, the command line's exit code 2).
fn value_error(msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(msg.to_string())
}

/// A `RuntimeError` (an internal failure, the command line's exit code 1).
fn runtime_error(msg: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("internal error: {msg}"))
}

/// The text of a panic payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "a Rust panic".to_string())
}

/// Runs `f` on this thread, turning a panic into `RuntimeError`.
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f))
        .unwrap_or_else(|p| Err(runtime_error(format!("panic: {}", panic_text(&*p)))))
}

/// How often the calling thread checks for Ctrl-C while work runs.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a worker thread with the GIL released; the calling thread
/// wakes every [`SIGNAL_POLL`] to run Python's signal handlers.
///
/// When a handler raises (Ctrl-C → `KeyboardInterrupt`): with `cancel`, the
/// flag is set and the exception is raised once the worker has stopped (a
/// sweep checks the flag before each flight, so it stops within one flight
/// per thread and its folder can be resumed); without, the exception is
/// raised at once and the worker finishes in the background, its result
/// dropped (a flight cannot be stopped half-way). A panic on the worker
/// becomes `RuntimeError`.
fn run_interruptible<T: Send + 'static>(
    py: Python<'_>,
    cancel: Option<Arc<AtomicBool>>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (tx, mut rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("quadlab-worker".into())
        .spawn(move || {
            // The receiver may be gone after an interrupt: nothing to report.
            let _ = tx.send(catch_unwind(AssertUnwindSafe(work)));
        })
        .map_err(|e| runtime_error(format!("starting the worker thread: {e}")))?;
    let done = |r: std::thread::Result<T>| {
        r.map_err(|p| runtime_error(format!("panic: {}", panic_text(&*p))))
    };
    loop {
        // The receiver is not `Sync`: it moves into each wait and back.
        let (got, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
        rx = back;
        match got {
            Ok(r) => return done(r),
            Err(RecvTimeoutError::Disconnected) => {
                return Err(runtime_error("the worker thread stopped without a result"));
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    if let Some(flag) = &cancel {
                        flag.store(true, Ordering::SeqCst);
                        // The result (an `Interrupted` error) is replaced by
                        // the exception the handler raised.
                        let _ = py.detach(move || rx.recv());
                    }
                    return Err(interrupt);
                }
            }
        }
    }
}

/// A numpy matrix as an nalgebra one.
fn matrix(a: &PyReadonlyArray2<'_, f64>) -> DMatrix<f64> {
    let v = a.as_array();
    DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)])
}

/// An nalgebra matrix as a new numpy array.
fn to_numpy<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyAny> {
    Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)])
        .into_pyarray(py)
        .into_any()
}

/// Requires `m` to be `r×c`, with the command line's wording
/// (`matrix B is 3×2 but must be 3×1 (n×m with n = 3 states from A)`).
fn expect_shape(m: &DMatrix<f64>, name: &str, r: usize, c: usize, what: &str) -> PyResult<()> {
    if m.shape() == (r, c) {
        Ok(())
    } else {
        Err(value_error(format!(
            "matrix {name} is {}×{} but must be {r}×{c} ({what})",
            m.nrows(),
            m.ncols()
        )))
    }
}

/// Requires every entry of `m` to be finite, naming the first bad one.
fn expect_finite(m: &DMatrix<f64>, name: &str) -> PyResult<()> {
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            let x = m[(i, j)];
            if !x.is_finite() {
                return Err(value_error(format!(
                    "matrix {name}: entry [{i}][{j}] = {x} is not a finite number"
                )));
            }
        }
    }
    Ok(())
}

/// `(K, P, E)` of a continuous (`discrete = false`, CARE) or discrete (DARE)
/// LQR design: gain, Riccati solution and closed-loop eigenvalues (of
/// `A − B K`), fastest / smallest first as `quadlab lqr` lists them.
#[pyfunction]
#[pyo3(signature = (a, b, q, r, n, discrete))]
fn riccati<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    q: PyReadonlyArray2<'py, f64>,
    r: PyReadonlyArray2<'py, f64>,
    n: Option<PyReadonlyArray2<'py, f64>>,
    discrete: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let (a, b, q, r) = (matrix(&a), matrix(&b), matrix(&q), matrix(&r));
    let n = n.as_ref().map(matrix);
    let (sol, eig) = guarded(|| {
        for (m, name) in [(&a, "A"), (&b, "B"), (&q, "Q"), (&r, "R")] {
            expect_finite(m, name)?;
        }
        let ns = a.nrows();
        expect_shape(&a, "A", ns, ns, "A must be square")?;
        let m = b.ncols();
        expect_shape(&b, "B", ns, m, &format!("n×m with n = {ns} states from A"))?;
        expect_shape(&q, "Q", ns, ns, &format!("n×n with n = {ns} states from A"))?;
        expect_shape(&r, "R", m, m, &format!("m×m with m = {m} inputs from B"))?;
        if let Some(nm) = &n {
            expect_finite(nm, "N")?;
            expect_shape(nm, "N", ns, m, &format!("n×m like B, {ns}×{m}"))?;
        }
        let (context, sol) = if discrete {
            (
                "discrete LQR (DARE)",
                solve_dare(&a, &b, &q, &r, n.as_ref()),
            )
        } else {
            (
                "continuous LQR (CARE)",
                solve_care(&a, &b, &q, &r, n.as_ref()),
            )
        };
        let sol = sol.map_err(|e| match e {
            LinalgError::NoConvergence { .. } => runtime_error(format!("{context}: {e}")),
            _ => value_error(format!("{context}: {e}")),
        })?;
        let eig: Vec<Eigenvalue> = if discrete {
            stability::discrete_closed_loop_poles(&a, &b, &sol.k)
        } else {
            stability::closed_loop_poles(&a, &b, &sol.k).map(|p| p.eigenvalues)
        }
        .map_err(|e| runtime_error(format!("stability analysis: {e}")))?;
        Ok((sol, eig))
    })?;
    let e: Array1<Complex64> = eig.iter().map(|z| Complex64::new(z.re, z.im)).collect();
    PyTuple::new(
        py,
        [
            to_numpy(py, &sol.k),
            to_numpy(py, &sol.p),
            e.into_pyarray(py).into_any(),
        ],
    )
}

/// `(A, B, Q, R)` of the paper's design, as `quadlab lqr --preset paper
/// [--q-order ORDER]` builds them: the hover linearization of the default
/// (Table I) parameters and the weights of eqs. (25)–(26).
#[pyfunction]
#[pyo3(signature = (q_order))]
fn paper_system<'py>(py: Python<'py>, q_order: &str) -> PyResult<Bound<'py, PyTuple>> {
    let q_order = match q_order {
        "paper_a" => QOrder::PaperA,
        "eq13" => QOrder::Eq13,
        other => {
            return Err(value_error(format!(
                "q_order = {other:?}: allowed: paper_a, eq13"
            )));
        }
    };
    let opts = LqrOptions {
        q_order,
        ..LqrOptions::default()
    };
    let lin = hover_linearization(&QuadParams::default(), 0.0);
    let dynamic = |m: &[f64], r, c| DMatrix::from_column_slice(r, c, m);
    PyTuple::new(
        py,
        [
            to_numpy(py, &dynamic(lin.a.as_slice(), 12, 12)),
            to_numpy(py, &dynamic(lin.b.as_slice(), 12, 4)),
            to_numpy(py, &dynamic(opts.q_matrix().as_slice(), 12, 12)),
            to_numpy(py, &dynamic(opts.r_matrix().as_slice(), 4, 4)),
        ],
    )
}

/// Step-response figures of `(t, y)` under python-control's key names (see
/// `quadlab.step_info`); an undefined figure is `nan`.
#[pyfunction]
#[pyo3(signature = (t, y, final_value, settling_threshold, rise_lo, rise_hi, interpolate))]
#[allow(clippy::too_many_arguments)]
fn step_info<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    final_value: Option<f64>,
    settling_threshold: f64,
    rise_lo: f64,
    rise_hi: f64,
    interpolate: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let t = t.as_array().to_vec();
    let y = y.as_array().to_vec();
    let opts = StepInfoOptions {
        settling_threshold,
        rise_limits: (rise_lo, rise_hi),
        y_final: final_value,
        crossing: if interpolate {
            CrossingTime::Interpolated
        } else {
            CrossingTime::Sample
        },
        ..StepInfoOptions::default()
    };
    let info = guarded(|| signal_step_info(&t, &y, &opts).map_err(value_error))?;
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let d = PyDict::new(py);
    d.set_item("RiseTime", nan(info.rise_time))?;
    d.set_item("SettlingTime", nan(info.settling_time))?;
    d.set_item("SettlingMin", nan(info.settling_min))?;
    d.set_item("SettlingMax", nan(info.settling_max))?;
    d.set_item("Overshoot", info.overshoot)?;
    d.set_item("Undershoot", info.undershoot)?;
    d.set_item("Peak", info.peak_value.abs())?;
    d.set_item("PeakTime", info.peak_time)?;
    d.set_item("SteadyStateValue", info.steady_state)?;
    Ok(d)
}

/// The `quadlab margins --json` object of the loop `(A, B, C, D, dt)`, as
/// JSON text.
#[pyfunction]
#[pyo3(signature = (a, b, c, d, dt, skew))]
#[allow(clippy::too_many_arguments)]
fn margins<'py>(
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    dt: Option<f64>,
    skew: f64,
) -> PyResult<String> {
    let (a, b, c, d) = (matrix(&a), matrix(&b), matrix(&c), matrix(&d));
    guarded(|| {
        if !skew.is_finite() {
            return Err(value_error(format!(
                "skew = {skew}: must be a finite number"
            )));
        }
        for (m, name) in [(&a, "A"), (&b, "B"), (&c, "C"), (&d, "D")] {
            expect_finite(m, name)?;
        }
        let n = a.nrows();
        expect_shape(&a, "A", n, n, "A must be square")?;
        let m = b.ncols();
        expect_shape(&b, "B", n, m, &format!("n×m with n = {n} states from A"))?;
        if c.nrows() != m {
            return Err(value_error(format!(
                "the loop is not square: C has {} rows (outputs) but B has {m} columns (inputs); \
                 margins need as many outputs as inputs",
                c.nrows()
            )));
        }
        expect_shape(&c, "C", m, n, &format!("m×n with n = {n} states from A"))?;
        expect_shape(&d, "D", m, m, &format!("m×m with m = {m} inputs from B"))?;
        if let Some(t) = dt
            && !(t.is_finite() && t > 0.0)
        {
            return Err(value_error(format!(
                "dt = {t}: the sample time must be > 0 (seconds); omit dt for a continuous loop"
            )));
        }
        let sys = LoopSystem::new(a, b, c, d, dt).map_err(value_error)?;
        let report = loop_margins(&sys, &MarginOptions { skew }).map_err(|e| match e {
            MarginError::NoConvergence { .. } => runtime_error(&e),
            _ => value_error(&e),
        })?;
        serde_json::to_string(&to_json("arrays".into(), sys.dt(), skew, &report, &[]))
            .map_err(runtime_error)
    })
}

/// Turns the JSON text of a Python dict into TOML text, so that it goes
/// through the same parser (and messages) as a file. `what` names it in
/// messages.
fn dict_to_toml(json: &str, what: &str) -> PyResult<String> {
    let v: serde_json::Value = serde_json::from_str(json).map_err(runtime_error)?;
    if let Some(path) = find_null(&v, String::new()) {
        return Err(value_error(format!(
            "{what}: {path} is None; TOML has no null value: leave the key out for its default"
        )));
    }
    let table = toml::Table::try_from(&v).map_err(|e| value_error(format!("{what}: {e}")))?;
    toml::to_string(&table).map_err(|e| value_error(format!("{what}: {e}")))
}

/// The dotted path of the first JSON null in `v`.
fn find_null(v: &serde_json::Value, at: String) -> Option<String> {
    let join = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    match v {
        serde_json::Value::Null => Some(if at.is_empty() { "the dict".into() } else { at }),
        serde_json::Value::Object(m) => m.iter().find_map(|(k, x)| find_null(x, join(k))),
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| find_null(x, format!("{at}[{i}]"))),
        _ => None,
    }
}

/// Origin of a scenario given as a dict, in messages.
const SCENARIO_DICT: &str = "scenario dict";
/// Origin of a sweep config given as a dict, in messages.
const SWEEP_DICT: &str = "sweep config dict";

/// Resolves the scenario argument: a preset, a TOML path, or (`is_dict`)
/// the JSON text of a dict.
fn load_scenario(arg: &str, is_dict: bool) -> PyResult<Scenario> {
    if is_dict {
        let text = dict_to_toml(arg, SCENARIO_DICT)?;
        Scenario::from_toml(&text, SCENARIO_DICT, "scenario").map_err(value_error)
    } else {
        Scenario::resolve(arg).map_err(value_error)
    }
}

/// The overrides `quadlab.simulate` accepts, as the sweep's `[base]` table
/// applies them.
const OVERRIDES: &str = "dt, control_period, duration, log_every, motor_time_constant, \
                         actuator_limits, seed";

/// Applies `**overrides` to `sc` and validates the timing, with messages
/// naming the keyword (`duration = -1: must be a finite number > 0`).
fn apply_overrides(sc: &mut Scenario, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    let Some(overrides) = overrides else {
        return Ok(());
    };
    let field = |e: FieldError| value_error(e);
    let number = |name: &str, v: &Bound<'_, PyAny>| -> PyResult<f64> {
        v.extract::<f64>()
            .map_err(|_| field(FieldError::new(name, v, "must be a number")))
    };
    let count = |name: &str, v: &Bound<'_, PyAny>, allowed: &str| -> PyResult<u64> {
        if v.is_instance_of::<pyo3::types::PyBool>() {
            return Err(field(FieldError::new(name, v, allowed)));
        }
        v.extract::<u64>()
            .map_err(|_| field(FieldError::new(name, v, allowed)))
    };
    let mut dt_set = false;
    let mut period_set = false;
    let mut pending_period = None;
    for (k, v) in overrides.iter() {
        let name: String = k.extract()?;
        match name.as_str() {
            "dt" => {
                sc.sim.dt = positive("dt", number("dt", &v)?).map_err(field)?;
                dt_set = true;
            }
            "control_period" => {
                pending_period =
                    Some(positive("control_period", number("control_period", &v)?).map_err(field)?);
                period_set = true;
            }
            "duration" => {
                sc.sim.duration = positive("duration", number("duration", &v)?).map_err(field)?;
            }
            "log_every" => {
                let n = count(&name, &v, "must be an integer >= 1")?;
                if n == 0 {
                    return Err(field(FieldError::new(
                        "log_every",
                        0,
                        "must be an integer >= 1",
                    )));
                }
                sc.sim.log_every = usize::try_from(n).map_err(runtime_error)?;
            }
            "motor_time_constant" => {
                let v = number(&name, &v)?;
                sc.actuator.motor_time_constant =
                    quadlab::validate::non_negative("motor_time_constant", v).map_err(field)?;
            }
            "actuator_limits" => {
                sc.actuator.limits = v
                    .extract::<bool>()
                    .map_err(|_| field(FieldError::new(&name, &v, "must be True or False")))?;
            }
            "seed" => sc.seed = count(&name, &v, "must be an integer >= 0")?,
            _ => {
                return Err(value_error(format!(
                    "unknown override {name:?} (allowed: {OVERRIDES})"
                )));
            }
        }
    }
    // As in a sweep's [base]: a new dt is also the control period unless
    // one is given.
    if let Some(p) = pending_period {
        sc.sim.control_period = p;
    } else if dt_set && !period_set {
        sc.sim.control_period = sc.sim.dt;
    }
    sc.sim
        .steps()
        .map_err(|quadlab::sim::SimError::Field(e)| value_error(e))?;
    Ok(())
}

/// Flies one scenario (a preset name or TOML path, or with `is_dict` the
/// JSON text of a dict) as `quadlab run` does and returns
/// `(columns, status, metrics_json)`: the trajectory as one array per CSV
/// column (names without units), the status line and `metrics.json`.
#[pyfunction]
#[pyo3(signature = (scenario, is_dict, controller, plant, overrides))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: String,
    is_dict: bool,
    controller: Option<String>,
    plant: Option<String>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let sc = guarded(|| {
        let mut sc = load_scenario(&scenario, is_dict)?;
        apply_overrides(&mut sc, overrides)?;
        match plant.as_deref() {
            None => {}
            Some("linear") => sc.plant = PlantKind::Linear,
            Some("nonlinear") => sc.plant = PlantKind::Nonlinear,
            Some(other) => {
                return Err(value_error(format!(
                    "plant = {other:?}: allowed: linear, nonlinear"
                )));
            }
        }
        if let Some(name) = &controller {
            sc.controller = ControllerSpec::by_name(name).map_err(value_error)?;
            sc.controller
                .validate("controller.", sc.sim.control_period)
                .map_err(value_error)?;
        }
        Ok(sc)
    })?;
    let (result, summary) = run_interruptible(py, None, move || {
        flight::run(&sc).map(|r| {
            let s = RunSummary::new(&sc, &r);
            (r, s)
        })
    })?
    .map_err(value_error)?;
    let traj = &result.trajectory;
    let names: Vec<String> = trajectory_csv::header()
        .iter()
        .map(|h| h.split(" [").next().unwrap_or(h).to_string())
        .collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(traj.len()); names.len()];
    for k in 0..traj.len() {
        for (col, v) in cols.iter_mut().zip(trajectory_csv::row(traj, k)) {
            col.push(v);
        }
    }
    let data = PyDict::new(py);
    for (name, col) in names.iter().zip(cols) {
        data.set_item(name, col.into_pyarray(py))?;
    }
    let metrics = serde_json::to_string(&summary).map_err(runtime_error)?;
    PyTuple::new(
        py,
        [
            data.into_any(),
            result.status.to_string().into_pyobject(py)?.into_any(),
            metrics.into_pyobject(py)?.into_any(),
        ],
    )
}

/// A [`Progress`] whose only job is to pass Ctrl-C on to the sweep.
struct CancelFlag(Arc<AtomicBool>);

impl Progress for CancelFlag {
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// A sweep error as the command line maps it: bad input is `ValueError`.
fn sweep_error(e: SweepError) -> PyErr {
    match e {
        SweepError::Input(m) => value_error(m),
        e => runtime_error(e),
    }
}

/// `threads` checked and capped as the command line does (default: the
/// available cores).
fn worker_threads(threads: Option<usize>) -> PyResult<usize> {
    match threads {
        Some(t) if !(1..=quadlab::studies::sweep::MAX_THREADS).contains(&t) => {
            Err(value_error(format!(
                "--threads {t}: allowed: an integer in 1..={}",
                quadlab::studies::sweep::MAX_THREADS
            )))
        }
        Some(t) => Ok(t),
        None => Ok(std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(quadlab::studies::sweep::MAX_THREADS)),
    }
}

/// Origin of a tuning spec given as a dict, in messages.
const TUNE_DICT: &str = "tuning spec dict";

/// Runs (or resumes) a tuning (a spec TOML path, or with `is_dict` the JSON
/// text of a dict) into `out` as `quadlab tune SPEC --out OUT [--threads
/// T]` does; returns `(tuning_json, controller_json)`: `tuning.json`'s text
/// and the tuned `[controller]` table as JSON.
#[pyfunction]
#[pyo3(signature = (spec, is_dict, out, threads))]
fn tune(
    py: Python<'_>,
    spec: String,
    is_dict: bool,
    out: PathBuf,
    threads: Option<usize>,
) -> PyResult<(String, String)> {
    use quadlab::studies::tune::{SpecError, TuneError, TuneSpec};
    let (spec, shown) = guarded(|| {
        let loaded = if is_dict {
            let text = dict_to_toml(&spec, TUNE_DICT)?;
            let here = std::env::current_dir().map_err(runtime_error)?;
            TuneSpec::from_toml(&text, TUNE_DICT, &here)
        } else {
            TuneSpec::load(Path::new(&spec))
        };
        let shown = if is_dict {
            TUNE_DICT.to_string()
        } else {
            spec.clone()
        };
        match loaded {
            Ok(s) => Ok((s, shown)),
            Err(e @ SpecError::Invalid { .. }) => Err(value_error(e)),
            Err(e) => Err(runtime_error(e)),
        }
    })?;
    let threads = worker_threads(threads)?;
    let dir = out.clone();
    let outcome = run_interruptible(py, None, move || {
        studies::tune::tune(&spec, &shown, &dir, threads, &studies::Silent)
    })?
    .map_err(|e| match e {
        TuneError::Input(m) => value_error(m),
        e => runtime_error(e),
    })?;
    let path = out.join("tuning.json");
    let record = std::fs::read_to_string(&path)
        .map_err(|e| runtime_error(format!("{}: {e}", path.display())))?;
    let controller = serde_json::to_string(&outcome.controller).map_err(runtime_error)?;
    Ok((record, controller))
}

/// Runs (or resumes) a sweep (a TOML path, or with `is_dict` the JSON text
/// of a dict) into `out` as `quadlab sweep CONFIG --out OUT
/// [--threads T]` does, figures included; returns `summary.json`'s text.
#[pyfunction]
#[pyo3(signature = (config, is_dict, out, threads))]
fn sweep(
    py: Python<'_>,
    config: String,
    is_dict: bool,
    out: PathBuf,
    threads: Option<usize>,
) -> PyResult<String> {
    let cfg = guarded(|| {
        if is_dict {
            let text = dict_to_toml(&config, SWEEP_DICT)?;
            let here = std::env::current_dir().map_err(runtime_error)?;
            SweepConfig::from_toml(&text, SWEEP_DICT, &here).map_err(value_error)
        } else {
            SweepConfig::load(Path::new(&config)).map_err(value_error)
        }
    })?;
    let threads = worker_threads(threads)?;
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = CancelFlag(cancel.clone());
    let dir = out.clone();
    let opts = RunOptions {
        shard: Shard::ALL,
        threads,
    };
    run_interruptible(py, Some(cancel), move || {
        let (_, meta) = run_flights(&cfg, &dir, opts, &flag)?;
        report::sweep::finish(&dir, &meta)?;
        Ok(())
    })?
    .map_err(sweep_error)?;
    let path = out.join("summary.json");
    std::fs::read_to_string(&path).map_err(|e| runtime_error(format!("{}: {e}", path.display())))
}

/// The paper reproduction as `quadlab paper --out OUT` writes it; returns
/// `(metrics_json, files)`: the report's `metrics.json` text and every file
/// written.
#[pyfunction]
fn paper(py: Python<'_>, out: PathBuf) -> PyResult<(String, Vec<String>)> {
    // The study only computes; on Ctrl-C it is left to finish in the
    // background and dropped, and nothing is written.
    let study = run_interruptible(py, None, || studies::paper::run(Engine::detect()))?
        .map_err(runtime_error)?;
    let dir = out.clone();
    // Writing is not interrupted half-way: Ctrl-C waits for the files.
    let files = run_interruptible(py, Some(Arc::new(AtomicBool::new(false))), move || {
        report::paper::write(&dir, &study, report::paper::CsvRate::Figures)
    })?
    .map_err(runtime_error)?;
    let path = out.join("metrics.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| runtime_error(format!("{}: {e}", path.display())))?;
    Ok((
        text,
        files.iter().map(|p| p.display().to_string()).collect(),
    ))
}

/// The extension module.
#[pymodule]
fn _quadlab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("STATES", PyTuple::new(m.py(), STATE_NAMES)?)?;
    m.add("INPUTS", PyTuple::new(m.py(), INPUT_NAMES)?)?;
    m.add_function(wrap_pyfunction!(riccati, m)?)?;
    m.add_function(wrap_pyfunction!(paper_system, m)?)?;
    m.add_function(wrap_pyfunction!(step_info, m)?)?;
    m.add_function(wrap_pyfunction!(margins, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(tune, m)?)?;
    m.add_function(wrap_pyfunction!(paper, m)?)?;
    Ok(())
}
