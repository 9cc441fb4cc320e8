//! Every number and conclusion the paper states, with what the simulation
//! gives on each plant and a verdict.
//!
//! Tolerances (stated in the report): a value claim holds within 10 % of the
//! paper's number, a time claim within 25 %, "no overshoot" means below the
//! 2 % settling band. A flight that diverged never supports a claim.
//!
//! Every claim is judged twice: on the flights as the paper flew them
//! (ideal rotors, no limits) and on the same flights with the rotor limits of
//! a real vehicle ("with limits"); and each names the flights it rests on
//! whose commands asked more of the rotors than they can give.

use std::cell::RefCell;

use serde::Serialize;

use super::cost::OpsPerUpdate;
use super::runs::{PaperRun, Variant};
use crate::analysis::{ChannelMetrics, FlightMetrics};
use crate::plants::PlantKind;
use crate::sim::SimResult;

/// Relative tolerance of value claims.
pub const VALUE_TOLERANCE: f64 = 0.10;
/// Relative tolerance of time claims.
pub const TIME_TOLERANCE: f64 = 0.25;

/// The outcome of checking a claim on both plants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Holds on both plants.
    Holds,
    /// Holds on the linear plant (the paper's), not on the nonlinear one.
    HoldsOnlyOnLinear,
    /// Holds on the nonlinear plant only.
    HoldsOnlyOnNonlinear,
    /// Holds on neither.
    DoesNotHold,
}

impl Verdict {
    fn from(linear: bool, nonlinear: bool) -> Self {
        match (linear, nonlinear) {
            (true, true) => Self::Holds,
            (true, false) => Self::HoldsOnlyOnLinear,
            (false, true) => Self::HoldsOnlyOnNonlinear,
            (false, false) => Self::DoesNotHold,
        }
    }

    /// Report wording.
    pub fn label(self) -> &'static str {
        match self {
            Self::Holds => "holds",
            Self::HoldsOnlyOnLinear => "holds only on the linear plant",
            Self::HoldsOnlyOnNonlinear => "holds only on the nonlinear plant",
            Self::DoesNotHold => "does not hold",
        }
    }
}

/// One checked claim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimCheck {
    /// Where the paper says it (e.g. `VI-A`).
    pub section: &'static str,
    /// The claim, in the paper's words.
    pub claim: &'static str,
    /// The paper's number(s).
    pub paper: String,
    /// What the linear plant gives.
    pub linear: String,
    /// What the nonlinear plant gives.
    pub nonlinear: String,
    /// The verdict.
    pub verdict: Verdict,
    /// What the flights with rotor limits give (linear; nonlinear).
    pub with_limits: String,
    /// The verdict on the flights with rotor limits.
    pub verdict_with_limits: Verdict,
    /// The flights the claim rests on whose commands the rotors cannot give
    /// (empty if none).
    pub beyond_rotors: String,
}

/// A measurement on one plant: its text and whether it supports the claim.
type Measured = (String, bool);

/// What a claim reads of a run of the matrix: which run it is and one of
/// its flights (as flown, or as flown with rotor limits), borrowed.
#[derive(Clone, Copy)]
struct Flown<'a> {
    case: usize,
    plant: PlantKind,
    variant: Variant,
    result: &'a SimResult,
    metrics: &'a FlightMetrics,
}

impl<'a> Flown<'a> {
    /// The run as flown.
    fn nominal(r: &'a PaperRun) -> Self {
        Self {
            case: r.case,
            plant: r.plant,
            variant: r.variant,
            result: &r.result,
            metrics: &r.metrics,
        }
    }

    /// The run as flown with rotor limits.
    fn limited(r: &'a PaperRun) -> Self {
        Self {
            result: &r.with_limits.result,
            metrics: &r.with_limits.metrics,
            ..Self::nominal(r)
        }
    }
}

/// The flights, with a record of which ones the claim being checked used.
struct Runs<'a> {
    all: Vec<Flown<'a>>,
    used: RefCell<Vec<usize>>,
}

impl<'a> Runs<'a> {
    fn new(all: Vec<Flown<'a>>) -> Self {
        Self {
            all,
            used: RefCell::new(Vec::new()),
        }
    }

    /// The flights used since the last call, without repeats, in order.
    fn take_used(&self) -> Vec<Flown<'a>> {
        let mut used = std::mem::take(&mut *self.used.borrow_mut());
        used.sort_unstable();
        used.dedup();
        used.into_iter().map(|i| self.all[i]).collect()
    }
}

fn find<'a>(runs: &Runs<'a>, case: usize, plant: PlantKind, v: Variant) -> Option<Flown<'a>> {
    let i = runs
        .all
        .iter()
        .position(|r| r.case == case && r.plant == plant && r.variant == v)?;
    runs.used.borrow_mut().push(i);
    Some(runs.all[i])
}

/// The flights of `used` whose commands needed a rotor outside the
/// vehicle's range, with the largest speed they asked for.
fn beyond_rotors(used: &[Flown<'_>]) -> String {
    used.iter()
        .filter(|r| r.metrics.demand.exceeded())
        .map(|r| {
            let d = &r.metrics.demand;
            format!(
                "{} case {} {}: {:.0} rad/s (max {:.0}), {:.0} % of updates",
                r.variant.label(),
                r.case,
                r.plant.name(),
                d.peak_rotor_speed,
                d.omega_max,
                100.0 * d.beyond_fraction()
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn close(measured: f64, paper: f64, tol: f64) -> bool {
    (measured - paper).abs() <= tol * paper.abs()
}

fn fmt(v: Option<f64>, unit: &str) -> String {
    v.map_or("never settles".to_string(), |x| format!("{x:.3}{unit}"))
}

fn diverged_note(r: Flown<'_>) -> Option<String> {
    r.metrics.diverged.clone()
}

/// Evaluates `f` on both plants (a missing or diverged run fails the
/// claim). When `f` finds no figure, the text names the flights it used on
/// that plant that diverged ("diverged at t (reason)").
fn on_plants(
    runs: &Runs<'_>,
    f: impl Fn(&Runs<'_>, PlantKind) -> Option<Measured>,
) -> (Measured, Measured) {
    let one = |p| {
        let start = runs.used.borrow().len();
        f(runs, p).unwrap_or_else(|| {
            let used = runs.used.borrow();
            let mut notes: Vec<String> = Vec::new();
            for &i in &used[start..] {
                let r = &runs.all[i];
                if let Some(d) = &r.metrics.diverged {
                    let note = format!("{} {d}", r.variant.label());
                    if !notes.contains(&note) {
                        notes.push(note);
                    }
                }
            }
            let text = if notes.is_empty() {
                "no data".to_string()
            } else {
                notes.join("; ")
            };
            (text, false)
        })
    };
    (one(PlantKind::Linear), one(PlantKind::Nonlinear))
}

fn step(r: Flown<'_>, ch: &str) -> Option<(crate::analysis::StepInfo, Option<usize>)> {
    match r.metrics.channel(ch)? {
        m @ ChannelMetrics::Step { info, .. } => Some((info.clone(), m.overshoot_peaks())),
        _ => None,
    }
}

/// The value of channel `ch` farthest from its final reference (the
/// regulation peak of a channel that starts away from it), for a completed
/// flight.
fn regulation_peak_value(r: Flown<'_>, ch: &str) -> Option<f64> {
    r.metrics.diverged.is_none().then_some(())?;
    let i = crate::model::state::state_index(ch)?;
    let traj = &r.result.trajectory;
    let target = traj.reference.last()?[i];
    traj.x
        .iter()
        .map(|x| x[i])
        .fold(None, |best: Option<f64>, y| match best {
            Some(b) if (b - target).abs() >= (y - target).abs() => Some(b),
            _ => Some(y),
        })
}

fn peak_abs(r: Flown<'_>, index: usize) -> f64 {
    r.result
        .trajectory
        .x
        .iter()
        .fold(0.0, |m, x| m.max(x[index].abs()))
}

/// A value claim about one channel of one run.
fn value_claim(
    runs: &Runs<'_>,
    case: usize,
    v: Variant,
    paper: f64,
    tol: f64,
    unit: &str,
    get: impl Fn(Flown<'_>) -> Option<f64>,
) -> (Measured, Measured) {
    on_plants(runs, |rs, p| {
        let r = find(rs, case, p, v)?;
        let m = get(r);
        let text = match diverged_note(r) {
            Some(d) => d,
            None => fmt(m, unit),
        };
        let ok = r.result.status.completed() && m.is_some_and(|x| close(x, paper, tol));
        Some((text, ok))
    })
}

fn check(
    section: &'static str,
    claim: &'static str,
    paper: impl Into<String>,
    ((lt, lo), (nt, no)): (Measured, Measured),
) -> ClaimCheck {
    ClaimCheck {
        section,
        claim,
        paper: paper.into(),
        linear: lt,
        nonlinear: nt,
        verdict: Verdict::from(lo, no),
        with_limits: String::new(),
        verdict_with_limits: Verdict::DoesNotHold,
        beyond_rotors: String::new(),
    }
}

/// Checks every claim of Sections VI and VII on `runs` as flown and on
/// their re-flights with rotor limits; `ops` are the operations per update
/// for the computation claim.
pub fn check_claims(runs: &[PaperRun], ops: &OpsPerUpdate) -> Vec<ClaimCheck> {
    let nominal = Runs::new(runs.iter().map(Flown::nominal).collect());
    let mut out = claims(&nominal, ops, true);
    let limited = claims(
        &Runs::new(runs.iter().map(Flown::limited).collect()),
        ops,
        false,
    );
    for (c, l) in out.iter_mut().zip(limited) {
        c.with_limits = format!("linear: {}; nonlinear: {}", l.linear, l.nonlinear);
        c.verdict_with_limits = l.verdict;
    }
    out
}

/// The claims on `runs`; with `flag`, each names the flights it used whose
/// commands the rotors cannot give.
fn claims(runs: &Runs<'_>, ops: &OpsPerUpdate, flag: bool) -> Vec<ClaimCheck> {
    use Variant::*;
    let mut out: Vec<ClaimCheck> = Vec::new();
    let mut push = |mut c: ClaimCheck| {
        let used = runs.take_used();
        if flag {
            c.beyond_rotors = beyond_rotors(&used);
        }
        out.push(c);
    };
    let z_step = |f: fn(&crate::analysis::StepInfo) -> Option<f64>| {
        move |r: Flown<'_>| step(r, "z").and_then(|(i, _)| f(&i))
    };
    push(check(
        "VI-A",
        "Case 1, PID: z overshoots to 0.5",
        "0.5",
        value_claim(
            runs,
            1,
            Pid,
            0.5,
            VALUE_TOLERANCE,
            " m",
            z_step(|i| Some(i.peak_value)),
        ),
    ));
    push(check(
        "VI-A",
        "Case 1, PID: z settles at 0.45",
        "0.45",
        value_claim(
            runs,
            1,
            Pid,
            0.45,
            VALUE_TOLERANCE,
            " m",
            z_step(|i| Some(i.steady_state)),
        ),
    ));
    push(check(
        "VI-A",
        "Case 1, PID: settling time 0.8 s",
        "0.8 s",
        value_claim(
            runs,
            1,
            Pid,
            0.8,
            TIME_TOLERANCE,
            " s",
            z_step(|i| i.settling_time),
        ),
    ));
    push(check(
        "VI-A",
        "Case 1, LQR: no overshoot in z",
        "0 %",
        on_plants(runs, |rs, p| {
            let inj = find(rs, 1, p, LqrInjection)?;
            let trk = find(rs, 1, p, Lqr)?;
            let (a, b) = (step(inj, "z")?.0.overshoot, step(trk, "z")?.0.overshoot);
            let ok = inj.result.status.completed() && a < 2.0;
            Some((format!("injection {a:.2} %, tracking {b:.2} %"), ok))
        }),
    ));
    push(check(
        "VI-A",
        "Case 1, LQR: z settles at 0.34",
        "0.34",
        on_plants(runs, |rs, p| {
            let inj = find(rs, 1, p, LqrInjection)?;
            let trk = find(rs, 1, p, Lqr)?;
            let (a, b) = (
                step(inj, "z")?.0.steady_state,
                step(trk, "z")?.0.steady_state,
            );
            let ok = inj.result.status.completed() && close(a, 0.34, VALUE_TOLERANCE);
            Some((format!("injection {a:.4} m, tracking {b:.4} m"), ok))
        }),
    ));
    push(check(
        "VI-A",
        "Case 1, LQR: settling time 0.7 s",
        "0.7 s",
        value_claim(
            runs,
            1,
            LqrInjection,
            0.7,
            TIME_TOLERANCE,
            " s (injection)",
            z_step(|i| i.settling_time),
        ),
    ));
    push(check(
        "VI-B",
        "Case 2: both controllers settle every state in about 7 s",
        "7 s",
        on_plants(runs, |rs, p| {
            let a = find(rs, 2, p, Pid)?;
            let b = find(rs, 2, p, Lqr)?;
            let (sa, sb) = (a.metrics.settling_time_max(), b.metrics.settling_time_max());
            // "Settle" about the reference too: a flight that settles
            // away from its references does not support it.
            let ok = [a, b].iter().all(|r| r.metrics.success)
                && [sa, sb]
                    .iter()
                    .all(|s| s.is_some_and(|x| close(x, 7.0, TIME_TOLERANCE)));
            let mut text = format!("PID {}, LQR {}", fmt(sa, " s"), fmt(sb, " s"));
            for r in [a, b] {
                if let Some(d) = diverged_note(r) {
                    text = format!("{text}; {} {d}", r.variant.label());
                }
            }
            Some((text, ok))
        }),
    ));
    for (v, paper, claim) in [
        (Pid, 1.2, "Case 2, PID: first overshoot of x and y is 1.2"),
        (Lqr, 1.6, "Case 2, LQR: first overshoot of x and y is 1.6"),
    ] {
        push(check(
            "VI-B",
            claim,
            format!("{paper}"),
            on_plants(runs, |rs, p| {
                let r = find(rs, 2, p, v)?;
                let (x, y) = (
                    regulation_peak_value(r, "x")?,
                    regulation_peak_value(r, "y")?,
                );
                let ok = r.result.status.completed()
                    && close(x, paper, VALUE_TOLERANCE)
                    && close(y, paper, VALUE_TOLERANCE);
                let mut text = format!("x {x:.3} m, y {y:.3} m");
                if let Some(d) = diverged_note(r) {
                    text = format!("{text}, {d}");
                }
                Some((text, ok))
            }),
        ));
    }
    push(check(
        "VI-B",
        "Case 2: PID gives a 2nd overshoot peak in most states, LQR a single one",
        "PID ≥ 2 peaks in most states, LQR 1",
        on_plants(runs, |rs, p| {
            let count = |r: Flown<'_>| {
                let cs: Vec<usize> = r
                    .metrics
                    .channels
                    .iter()
                    .filter_map(|c| c.metrics.overshoot_peaks())
                    .collect();
                (cs.iter().filter(|c| **c >= 2).count(), cs.len())
            };
            let a = find(rs, 2, p, Pid)?;
            let b = find(rs, 2, p, Lqr)?;
            let ((pa, n), (pb, _)) = (count(a), count(b));
            let ok = a.result.status.completed()
                && b.result.status.completed()
                && 2 * pa > n
                && 2 * pb < n;
            Some((
                format!("states with ≥ 2 peaks: PID {pa}/{n}, LQR {pb}/{n}"),
                ok,
            ))
        }),
    ));
    let psi_settle = |r: Flown<'_>| step(r, "psi").and_then(|(i, _)| i.settling_time);
    push(check(
        "VI-C",
        "Case 3, PID: yaw settling time 0.9 s",
        "0.9 s",
        value_claim(runs, 3, Pid, 0.9, TIME_TOLERANCE, " s", psi_settle),
    ));
    push(check(
        "VI-C",
        "Case 3, LQR: yaw settling time 1.8 s",
        "1.8 s",
        value_claim(runs, 3, Lqr, 1.8, TIME_TOLERANCE, " s", psi_settle),
    ));
    push(check(
        "VI-C",
        "Case 3: PID shows a spike in the (yaw) velocity, LQR a gradual curve",
        "PID spike",
        on_plants(runs, |rs, p| {
            let a = find(rs, 3, p, Pid)?;
            let b = find(rs, 3, p, Lqr)?;
            let r_idx = crate::model::state::idx::R;
            let (ra, rb) = (peak_abs(a, r_idx), peak_abs(b, r_idx));
            Some((
                format!("peak |r|: PID {ra:.3} rad/s, LQR {rb:.3} rad/s"),
                ra > 1.2 * rb,
            ))
        }),
    ));
    push(check(
        "VII",
        "The two controllers show similar settling times",
        "similar",
        on_plants(runs, |rs, p| {
            let mut parts = Vec::new();
            let mut ok = true;
            for case in 1..=3 {
                let a = find(rs, case, p, Pid)?;
                let b = find(rs, case, p, Lqr)?;
                let (sa, sb) = (a.metrics.settling_time_max(), b.metrics.settling_time_max());
                let similar = a.result.status.completed()
                    && b.result.status.completed()
                    && matches!((sa, sb), (Some(x), Some(y)) if x.max(y) <= 1.5 * x.min(y));
                ok &= similar;
                parts.push(format!(
                    "case {case}: PID {} / LQR {}",
                    fmt(sa, " s"),
                    fmt(sb, " s")
                ));
            }
            Some((parts.join("; "), ok))
        }),
    ));
    push(check(
        "VII",
        "In all cases PID shows 2 overshoot peaks, LQR a single one",
        "PID 2, LQR 1",
        on_plants(runs, |rs, p| {
            let mut parts = Vec::new();
            let mut ok = true;
            for (case, ch) in [(1, "z"), (2, "z"), (3, "psi")] {
                let a = find(rs, case, p, Pid)?;
                let b = find(rs, case, p, Lqr)?;
                let ca = a.metrics.channel(ch)?.overshoot_peaks()?;
                let cb = b.metrics.channel(ch)?.overshoot_peaks()?;
                ok &= a.result.status.completed()
                    && b.result.status.completed()
                    && ca >= 2
                    && cb <= 1;
                parts.push(format!("case {case} {ch}: PID {ca} / LQR {cb}"));
            }
            Some((parts.join("; "), ok))
        }),
    ));
    let cost = (
        format!(
            "operations per update (counting rule in the report): PID cascade {}, LQR {} (tracking) / {} (injection)",
            ops.pid, ops.lqr, ops.lqr_injection
        ),
        ops.pid > ops.lqr && ops.pid > ops.lqr_injection,
    );
    push(check(
        "VII",
        "PID's six loops make the computation heavier than LQR's single loop",
        "PID heavier",
        (cost.clone(), cost),
    ));
    out
}
