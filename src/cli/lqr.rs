//! `quadlab lqr [--preset paper | --system FILE.json] [--discrete PERIOD]
//! [--q-order paper_a|eq13] [--period T] [--json]`: LQR gains, the Riccati
//! solution, closed-loop eigenvalues, the residual and the sampled-data check.

use std::path::{Path, PathBuf};

use super::CliError;
use super::sysfile::SystemFile;
use super::table::num;
use anyhow::{Context, anyhow};
use clap::Args;
use nalgebra::DMatrix;
use quadlab::analysis::stability::{
    self, Eigenvalue, LoopMargins, PERIOD_SCAN_MAX, PERIOD_SCAN_MIN, StabilityError, StabilityLimit,
};
use quadlab::controllers::lqr::{LqrOptions, QOrder, paper_printed_gain};
use quadlab::linalg::{LinalgError, RiccatiSolution, solve_care, solve_dare, zoh_discretize};
use quadlab::model::state::{INPUT_NAMES, STATE_NAMES};
use quadlab::model::{QuadParams, hover_linearization};
use serde::Serialize;

/// Default period of the sampled-data check (s).
const DEFAULT_PERIOD: f64 = 1e-3;

/// Arguments of `quadlab lqr`.
#[derive(Debug, Args)]
pub struct LqrArgs {
    /// Built-in system: `paper` = hover linearization of the default
    /// parameters with the weights of eqs. (25)–(26) [default when no --system].
    #[arg(long, value_parser = ["paper"], conflicts_with = "system")]
    pub preset: Option<String>,
    /// A JSON file `{"A": [[..],..], "B": .., "Q": .., "R": .., "N": optional}`
    /// (arrays of rows, any size).
    #[arg(long, value_name = "FILE.json")]
    pub system: Option<PathBuf>,
    /// Design a discrete LQR (DARE) on the zero-order-hold model at this period (s).
    #[arg(long, value_name = "PERIOD")]
    pub discrete: Option<f64>,
    /// How the paper's printed Q diagonal maps to states (--preset paper only)
    /// [default: paper_a].
    #[arg(long, value_parser = ["paper_a", "eq13"], conflicts_with = "system")]
    pub q_order: Option<String>,
    /// Control period of the sampled-data check (s) [default: 0.001]; a
    /// discrete design is checked at its own period.
    #[arg(long, value_name = "T")]
    pub period: Option<f64>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Skip the optional loop-at-plant-input margins (one frequency sweep
    /// per input: the longest part of the analysis of a large system).
    #[arg(long)]
    pub no_margins: bool,
}

/// Longest period `--period` and `--discrete` accept (s): beyond it the
/// ZOH model `e^(A T)` of any system with a moving mode overflows, and no
/// controller runs that slowly.
pub const MAX_PERIOD: f64 = 1e3;

/// Systems with at least this many states report each stage of the
/// analysis on stderr as it starts (large systems take seconds to minutes).
pub const PROGRESS_STATES: usize = 50;

/// Stage messages on stderr for a long analysis.
struct Stages {
    on: bool,
    start: std::time::Instant,
}

impl Stages {
    fn stage(&self, what: &str) {
        if self.on {
            eprintln!("lqr: [{:7.2} s] {what}", self.start.elapsed().as_secs_f64());
        }
    }
}

/// The system to design for.
struct System {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    n: Option<DMatrix<f64>>,
}

/// The sampled-data part of the report.
#[derive(Debug, Serialize)]
struct SampledData {
    /// Period checked (s).
    period: f64,
    /// Spectral radius of `Ad − Bd K` at `period` (absent when the check
    /// could not be computed).
    #[serde(skip_serializing_if = "Option::is_none")]
    spectral_radius: Option<f64>,
    /// `spectral_radius < 1`.
    #[serde(skip_serializing_if = "Option::is_none")]
    stable: Option<bool>,
    /// Why the check could not be computed (e.g. `e^(A T)` overflows).
    #[serde(skip_serializing_if = "Option::is_none")]
    not_computable: Option<String>,
    /// Continuous designs: the longest stable ZOH period (first loss over the scan).
    #[serde(skip_serializing_if = "Option::is_none")]
    max_stable_period: Option<f64>,
    /// Continuous designs: the full scan result.
    #[serde(skip_serializing_if = "Option::is_none")]
    limit: Option<StabilityLimit>,
}

/// Everything `quadlab lqr` reports (the `--json` object).
#[derive(Debug, Serialize)]
struct LqrReport {
    /// `"paper"` or the path of the system file.
    system: String,
    /// The Q order (preset paper only).
    #[serde(skip_serializing_if = "Option::is_none")]
    q_order: Option<QOrder>,
    /// `"continuous"` (CARE) or `"discrete"` (DARE on the ZOH model).
    design: &'static str,
    /// Design period of a discrete design (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    design_period: Option<f64>,
    /// State names (columns of K).
    states: Vec<String>,
    /// Input names (rows of K).
    inputs: Vec<String>,
    /// The gain, `u = −K x`, as rows.
    #[serde(rename = "K")]
    k: Vec<Vec<f64>>,
    /// The stabilizing Riccati solution, as rows.
    #[serde(rename = "P")]
    p: Vec<Vec<f64>>,
    /// Relative residual of P (see `linalg`).
    residual: f64,
    /// Solver iterations.
    iterations: usize,
    /// Which closed-loop matrix `eigenvalues` belong to.
    closed_loop: &'static str,
    /// Its eigenvalues (fastest / smallest real part first), with magnitudes.
    eigenvalues: Vec<Eigenvalue>,
    /// The sampled-data check.
    sampled_data: SampledData,
    /// Continuous designs: loop-at-plant-input margins per input.
    #[serde(skip_serializing_if = "Option::is_none")]
    margins: Option<Vec<LoopMargins>>,
    /// Continuous designs: why there are no margins (`--no-margins`, or
    /// they could not be computed).
    #[serde(skip_serializing_if = "Option::is_none")]
    margins_skipped: Option<String>,
    /// Preset paper: the paper's printed gain, eq. (27), in eq. (13) state order.
    #[serde(skip_serializing_if = "Option::is_none")]
    paper_k: Option<Vec<Vec<f64>>>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn positive_period(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 && v <= MAX_PERIOD {
        Ok(v)
    } else {
        Err(CliError::input(format!(
            "{flag} = {v:e}: must be a period in (0, {MAX_PERIOD}] seconds"
        )))
    }
}

/// Reads and checks a `--system` file; every message names the matrix.
fn load_system(path: &Path) -> Result<System, CliError> {
    let file = SystemFile::read(
        path,
        &["A", "B", "Q", "R", "N"],
        "required: A, B, Q, R; optional: N",
    )?;
    let a = file.matrix("A")?;
    let b = file.matrix("B")?;
    let q = file.matrix("Q")?;
    let r = file.matrix("R")?;
    let n = file.optional_matrix("N")?;
    let ns = a.nrows();
    file.expect_shape(&a, "A", ns, ns, "A must be square")?;
    let m = b.ncols();
    file.expect_shape(&b, "B", ns, m, &format!("n×m with n = {ns} states from A"))?;
    file.expect_shape(&q, "Q", ns, ns, &format!("n×n with n = {ns} states from A"))?;
    file.expect_shape(&r, "R", m, m, &format!("m×m with m = {m} inputs from B"))?;
    if let Some(nm) = &n {
        file.expect_shape(nm, "N", ns, m, &format!("n×m like B, {ns}×{m}"))?;
    }
    Ok(System { a, b, q, r, n })
}

/// A solver error on user-provided matrices is bad input (it names the
/// matrix), except a failure to converge.
fn design_error(source: Option<&str>, context: &str, e: LinalgError) -> CliError {
    let from_user = source.is_some();
    let context = match source {
        Some(path) => format!("--system {path}: {context}"),
        None => context.to_string(),
    };
    match e {
        LinalgError::NoConvergence { .. } => CliError::Internal(anyhow!("{context}: {e}")),
        _ if from_user => CliError::input(format!("{context}: {e}")),
        _ => CliError::Internal(anyhow!("{context}: {e}")),
    }
}

fn stability_error(e: StabilityError) -> CliError {
    CliError::Internal(anyhow!("stability analysis: {e}"))
}

/// Runs the command.
pub fn run(args: &LqrArgs) -> Result<(), CliError> {
    let discrete = args
        .discrete
        .map(|t| positive_period("--discrete", t))
        .transpose()?;
    let period = args
        .period
        .map(|t| positive_period("--period", t))
        .transpose()?;
    if let (Some(td), Some(tp)) = (discrete, period)
        && td != tp
    {
        return Err(CliError::input(format!(
            "--period = {tp} differs from --discrete = {td}: a discrete design is checked at \
             the period it was designed for (drop --period)"
        )));
    }
    let check_period = discrete.or(period).unwrap_or(DEFAULT_PERIOD);

    let (sys, label, q_order, is_paper) = match &args.system {
        Some(path) => (load_system(path)?, path.display().to_string(), None, false),
        None => {
            let q_order = match args.q_order.as_deref() {
                Some("eq13") => QOrder::Eq13,
                _ => QOrder::PaperA,
            };
            let opts = LqrOptions {
                q_order,
                ..LqrOptions::default()
            };
            let lin = hover_linearization(&QuadParams::default(), 0.0);
            let sys = System {
                a: DMatrix::from_column_slice(12, 12, lin.a.as_slice()),
                b: DMatrix::from_column_slice(12, 4, lin.b.as_slice()),
                q: DMatrix::from_column_slice(12, 12, opts.q_matrix().as_slice()),
                r: DMatrix::from_column_slice(4, 4, opts.r_matrix().as_slice()),
                n: None,
            };
            (sys, "paper".to_string(), Some(q_order), true)
        }
    };
    let source = (!is_paper).then_some(label.as_str());
    let (nstates, ninputs) = (sys.a.nrows(), sys.b.ncols());
    let (states, inputs): (Vec<String>, Vec<String>) = if is_paper {
        (
            STATE_NAMES.iter().map(|s| s.to_string()).collect(),
            INPUT_NAMES.iter().map(|s| s.to_string()).collect(),
        )
    } else {
        (
            (1..=nstates).map(|i| format!("x{i}")).collect(),
            (1..=ninputs).map(|i| format!("u{i}")).collect(),
        )
    };

    let stages = Stages {
        on: nstates >= PROGRESS_STATES,
        start: std::time::Instant::now(),
    };
    let report = match discrete {
        None => {
            stages.stage(&format!(
                "solving the CARE ({nstates} states, {ninputs} inputs)"
            ));
            let sol: RiccatiSolution =
                solve_care(&sys.a, &sys.b, &sys.q, &sys.r, sys.n.as_ref())
                    .map_err(|e| design_error(source, "continuous LQR (CARE)", e))?;
            stages.stage("closed-loop eigenvalues");
            let poles =
                stability::closed_loop_poles(&sys.a, &sys.b, &sol.k).map_err(stability_error)?;
            // The two analyses of the design are independent: they run side
            // by side (and the margins' input loops among themselves).
            if args.no_margins {
                stages.stage("sampled-data check and stable-period scan");
            } else {
                stages.stage(&format!(
                    "sampled-data check and stable-period scan, and loop margins \
                     (one frequency sweep per input, {ninputs} inputs; --no-margins \
                     skips them), in parallel"
                ));
            }
            let (check, (margins, margins_skipped)) = rayon::join(
                || stability::sampled_data_check(&sys.a, &sys.b, &sol.k, check_period),
                || {
                    if args.no_margins {
                        return (None, Some("skipped (--no-margins)".to_string()));
                    }
                    match stability::input_loop_margins(&sys.a, &sys.b, &sol.k) {
                        Ok(m) => (Some(m), None),
                        Err(e) => (None, Some(format!("not computable: {e}"))),
                    }
                },
            );
            stages.stage("done");
            let sampled_data = match check {
                Ok(check) => SampledData {
                    period: check.period,
                    spectral_radius: Some(check.spectral_radius),
                    stable: Some(check.stable),
                    not_computable: None,
                    max_stable_period: check.limit.max_stable_period(),
                    limit: Some(check.limit),
                },
                Err(e) => SampledData {
                    period: check_period,
                    spectral_radius: None,
                    stable: None,
                    not_computable: Some(e.to_string()),
                    max_stable_period: None,
                    limit: None,
                },
            };
            LqrReport {
                system: label,
                q_order,
                design: "continuous",
                design_period: None,
                states,
                inputs,
                k: rows(&sol.k),
                p: rows(&sol.p),
                residual: sol.residual,
                iterations: sol.iterations,
                closed_loop: "A - B K",
                eigenvalues: poles.eigenvalues,
                sampled_data,
                margins,
                margins_skipped,
                paper_k: None,
            }
        }
        Some(t) => {
            let (ad, bd) = zoh_discretize(&sys.a, &sys.b, t)
                .map_err(|e| design_error(source, "ZOH discretization", e))?;
            let sol = solve_dare(&ad, &bd, &sys.q, &sys.r, sys.n.as_ref())
                .map_err(|e| design_error(source, "discrete LQR (DARE)", e))?;
            let eig =
                stability::discrete_closed_loop_poles(&ad, &bd, &sol.k).map_err(stability_error)?;
            let rho = eig.iter().map(|z| z.abs).fold(0.0, f64::max);
            LqrReport {
                system: label,
                q_order,
                design: "discrete",
                design_period: Some(t),
                states,
                inputs,
                k: rows(&sol.k),
                p: rows(&sol.p),
                residual: sol.residual,
                iterations: sol.iterations,
                closed_loop: "Ad - Bd K",
                eigenvalues: eig,
                sampled_data: SampledData {
                    period: t,
                    spectral_radius: Some(rho),
                    stable: Some(rho < 1.0),
                    not_computable: None,
                    max_stable_period: None,
                    limit: None,
                },
                margins: None,
                margins_skipped: None,
                paper_k: None,
            }
        }
    };
    let report = LqrReport {
        paper_k: is_paper.then(|| {
            let k = paper_printed_gain();
            rows(&DMatrix::from_column_slice(4, 12, k.as_slice()))
        }),
        ..report
    };

    if args.json {
        let text = serde_json::to_string_pretty(&report).context("formatting the JSON report")?;
        println!("{text}");
    } else {
        print_tables(&report);
    }
    Ok(())
}

fn print_matrix(title: &str, row_labels: &[String], col_labels: &[String], m: &[Vec<f64>]) {
    println!("{title}");
    let w = 11;
    print!("{:>8}", "");
    for c in col_labels {
        print!(" {c:>w$}");
    }
    println!();
    for (label, row) in row_labels.iter().zip(m) {
        print!("{label:>8}");
        for v in row {
            print!(" {:>w$}", num(*v));
        }
        println!();
    }
    println!();
}

fn print_tables(r: &LqrReport) {
    let design = match r.design_period {
        Some(t) => format!("discrete LQR (DARE on the ZOH model at T = {t} s)"),
        None => "continuous LQR (CARE)".to_string(),
    };
    println!("system     {}", r.system);
    if let Some(q) = r.q_order {
        let q = match q {
            QOrder::PaperA => "paper_a (Q diagonal in the paper's A-matrix order)",
            QOrder::Eq13 => "eq13 (Q diagonal in the eq. 13 state order)",
        };
        println!("Q order    {q}");
    }
    println!("design     {design}");
    println!(
        "residual   {:.3e} (relative), {} iterations",
        r.residual, r.iterations
    );
    println!();
    match &r.paper_k {
        Some(pk) => {
            let mut labels = Vec::new();
            let mut m = Vec::new();
            for (i, name) in r.inputs.iter().enumerate() {
                labels.push(name.clone());
                m.push(r.k[i].clone());
                labels.push(format!("{name} eq27"));
                m.push(pk[i].clone());
            }
            print_matrix(
                "gain K (u = -K x); rows 'eq27' = the paper's printed gain",
                &labels,
                &r.states,
                &m,
            );
        }
        None => print_matrix("gain K (u = -K x)", &r.inputs, &r.states, &r.k),
    }
    print_matrix("Riccati solution P", &r.states, &r.states, &r.p);
    println!("closed-loop eigenvalues of {}", r.closed_loop);
    println!("{:>14} {:>14} {:>14}", "re", "im", "|λ|");
    for e in &r.eigenvalues {
        println!(
            "{:>14} {:>14} {:>14}",
            num(e.re),
            num(e.im),
            format!("{:.9}", e.abs)
        );
    }
    println!();
    let s = &r.sampled_data;
    match (s.spectral_radius, s.stable, &s.not_computable) {
        (Some(rho), Some(stable), _) => {
            let verdict = if stable { "stable" } else { "UNSTABLE" };
            println!(
                "sampled-data check (ZOH) at T = {} s: spectral radius {rho:.9} -> {verdict}",
                s.period
            );
        }
        (_, _, reason) => println!(
            "sampled-data check (ZOH) at T = {} s: not computable: {}",
            s.period,
            reason.as_deref().unwrap_or("unknown reason")
        ),
    }
    match s.limit {
        Some(StabilityLimit::LosesStability {
            max_stable_period, ..
        }) => println!(
            "longest stable period {max_stable_period:.4e} s (first loss of stability scanning \
             {PERIOD_SCAN_MIN:e}..{PERIOD_SCAN_MAX} s)"
        ),
        Some(StabilityLimit::StableThroughout { up_to }) => {
            println!("stable at every period scanned up to {up_to} s")
        }
        Some(StabilityLimit::UnstableAtShortest { period }) => {
            println!("unstable already at the shortest period scanned, {period:e} s")
        }
        None => {}
    }
    if let Some(why) = &r.margins_skipped {
        println!();
        println!("loop-at-plant-input margins: {why}");
    }
    if let Some(margins) = &r.margins {
        println!();
        println!("loop-at-plant-input margins (one input broken, the others closed)");
        println!(
            "{:>8} {:>22} {:>10} {:>16}",
            "input", "gain margin [lo, hi]", "PM (deg)", "crossover rad/s"
        );
        let opt = |v: Option<f64>, none: &str| v.map_or(none.to_string(), num);
        for m in margins {
            println!(
                "{:>8} {:>22} {:>10} {:>16}",
                r.inputs[m.input],
                format!(
                    "[{}, {}]",
                    opt(m.gain_margin_lower, "0"),
                    opt(m.gain_margin_upper, "inf")
                ),
                m.phase_margin_deg
                    .map_or("none".into(), |p| format!("{p:.2}")),
                opt(m.crossover_frequency, "-")
            );
        }
    }
}
