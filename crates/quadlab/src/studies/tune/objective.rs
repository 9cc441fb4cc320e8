//! The cost of a candidate controller: its flights over the Monte Carlo
//! plant set, scored, with constraints.
//!
//! Per flight, on the logged trajectory, with `e_c = r_c − y_c` for the
//! channels c ∈ {x, y, z, ψ} (reference 0 where the scenario gives none):
//!
//! - `itae = Σ_c ∫ t·|e_c| dt` (trapezoidal);
//! - `settling`: the time after which every `|e_c|` stays within the
//!   settle band (0 if it never leaves it);
//! - `overshoot = Σ_c max_t o_c(t)`, with `o_c = s_c (y_c − r_c)`,
//!   `s_c = sign(r_c(end) − y_c(0))`, for a channel whose reference moves
//!   away from the start (overshoot past the reference), and `o_c = |e_c|`
//!   otherwise (peak deviation, e.g. under a gust);
//! - `effort = ∫‖U − U_hover‖² dt` with the plant's hover thrust.
//!
//! A flight **passes** when it completed, is a success in the sense of the
//! sweeps ([`crate::studies::sweep::flight::fly`]'s `success`), ends inside
//! the settle band (the last logged sample) and the actuator clamped at
//! most `max_saturated_fraction` of the control updates.
//!
//! Candidate cost, `N` flights in a fixed order (common random numbers:
//! every candidate flies the same plants and turbulence):
//!
//! - sampled loop unstable (ρ ≥ 1, [`crate::analysis::lagged`]) or options
//!   invalid: `PENALTY·(N + 1)`, no flight flown;
//! - a margin constraint violated (`min_disk_margin`, `min_phase_margin_deg`
//!   on some scenario's loop at the plant input, sampled with the motor lag,
//!   [`scenario_margins`]): `PENALTY·(N + 1)`, no flight flown;
//! - first failing flight j (0-based), which survived a fraction f of its
//!   duration: `PENALTY·(N − j − f/2)` — the rest are not flown (early
//!   stopping of hopeless candidates), and more passed flights or a longer
//!   survival rank better;
//! - all pass: the mean over flights of `Σ weight·term`.
//!
//! [`PENALTY`] exceeds any cost of a feasible candidate of the shipped specs
//! by orders of magnitude, so every feasible candidate ranks first.

use serde::Serialize;

use super::spec::{Constraints, ObjectiveWeights, TUNED, TuneSpec};
use crate::analysis::lagged::lagged_spectral_radius;
use crate::analysis::loop_robustness::{LoopRobustness, loop_robustness};
use crate::analysis::loops::LoopForm;
use crate::analysis::trapz;
use crate::controllers::{ControllerSpec, DesignContext};
use crate::sim::reference::REFERENCE_CHANNELS;
use crate::studies::sweep::SweepConfig;
use crate::studies::sweep::flight::{FlightKey, Flown, drawn_scenario, fly};

/// The cost unit of a violated constraint.
pub const PENALTY: f64 = 1e6;

/// The score of one flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlightScore {
    /// Whether it met every constraint.
    pub passed: bool,
    /// Fraction of the duration flown.
    pub survived: f64,
    /// ITAE summed over x, y, z, ψ.
    pub itae: f64,
    /// Settling time into the band (s); the duration if not settled.
    pub settling: f64,
    /// Overshoot / peak deviation summed over x, y, z, ψ.
    pub overshoot: f64,
    /// Control effort.
    pub effort: f64,
    /// Fraction of clamped control updates.
    pub saturated_fraction: f64,
}

impl FlightScore {
    /// `Σ weight·term`.
    pub fn weighted(&self, w: &ObjectiveWeights) -> f64 {
        w.itae * self.itae
            + w.settling * self.settling
            + w.overshoot * self.overshoot
            + w.effort * self.effort
    }
}

/// Scores a flown sample of `cfg` (its trajectory kept).
pub fn score(cfg: &SweepConfig, key: FlightKey, flown: &Flown, c: &Constraints) -> FlightScore {
    let s = drawn_scenario(cfg, key);
    let duration = s.sim.duration;
    let Some(traj) = flown.trajectory.as_ref().filter(|t| !t.t.is_empty()) else {
        return FlightScore {
            passed: false,
            survived: 0.0,
            itae: f64::INFINITY,
            settling: duration,
            overshoot: f64::INFINITY,
            effort: f64::INFINITY,
            saturated_fraction: 1.0,
        };
    };
    let t = &traj.t;
    let last = t.len() - 1;
    let (mut itae, mut overshoot) = (0.0, 0.0);
    let mut outside_until: f64 = 0.0;
    let mut ends_inside = true;
    for (_, i) in REFERENCE_CHANNELS {
        let y = traj.state(i);
        let r = traj.reference_of(i);
        let e: Vec<f64> = r.iter().zip(&y).map(|(r, y)| r - y).collect();
        let te: Vec<f64> = t.iter().zip(&e).map(|(t, e)| t * e.abs()).collect();
        itae += trapz(t, &te).unwrap_or(f64::INFINITY);
        let step = r[last] - y[0];
        let dir = if step.abs() > 1e-9 {
            step.signum()
        } else {
            0.0
        };
        overshoot += y
            .iter()
            .zip(&r)
            .map(|(y, r)| {
                if dir == 0.0 {
                    (y - r).abs()
                } else {
                    dir * (y - r)
                }
            })
            .fold(0.0, f64::max);
        if let Some(k) = e.iter().rposition(|e| e.abs() > c.settle_band) {
            outside_until = outside_until.max(t[(k + 1).min(last)]);
            ends_inside &= k < last;
        }
    }
    let u_hover = s.params.hover_thrust();
    let effort: Vec<f64> = traj
        .u
        .iter()
        .map(|u| {
            let mut d = *u;
            d[0] -= u_hover;
            d.norm_squared()
        })
        .collect();
    let completed = matches!(
        flown.row.status,
        crate::studies::sweep::row::FlightStatus::Completed
    );
    let final_time = match flown.trajectory.as_ref() {
        Some(_) if completed => duration,
        _ => *t.last().unwrap_or(&0.0),
    };
    let saturated_fraction = flown
        .row
        .metrics
        .get(crate::studies::sweep::row::metric_index("saturated_fraction").unwrap_or(usize::MAX))
        .copied()
        .flatten()
        .unwrap_or(0.0);
    FlightScore {
        passed: completed
            && flown.row.success
            && ends_inside
            && saturated_fraction <= c.max_saturated_fraction,
        survived: (final_time / duration).clamp(0.0, 1.0),
        itae,
        settling: if ends_inside { outside_until } else { duration },
        overshoot,
        effort: trapz(t, &effort).unwrap_or(f64::INFINITY),
        saturated_fraction,
    }
}

/// What one candidate did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Its cost (module docs).
    pub cost: f64,
    /// Spectral radius of the sampled loop (worst over scenarios), if checked.
    pub spectral_radius: Option<f64>,
    /// Margins of the sampled, motor-lagged loop of the scenario where the
    /// multiloop disk margin at the plant input is smallest (computed when a
    /// margin constraint is set and for the report's evaluations).
    pub margins: Option<LoopRobustness>,
    /// The scores of the flights flown, in order.
    pub flights: Vec<FlightScore>,
    /// Why it is infeasible before flying, if it is.
    pub rejected: Option<String>,
}

impl Evaluation {
    /// Flights that passed.
    pub fn passed(&self) -> usize {
        self.flights.iter().filter(|f| f.passed).count()
    }
}

/// The margins of `controller`'s loop in each of the spec's scenarios
/// (designed on its design parameters, about hover of its plant, sampled at
/// its control period with its motor lag and sensor delay), the one with
/// the smallest multiloop disk margin at the plant input: an unstable loop
/// (margin 0) first. `Ok(None)` for a controller without feedback.
///
/// # Errors
/// The controller has no linear model, or a margin analysis fails.
pub fn scenario_margins(
    spec: &TuneSpec,
    controller: &ControllerSpec,
) -> Result<Option<LoopRobustness>, String> {
    let mut worst: Option<LoopRobustness> = None;
    for s in &spec.sweeps {
        let mut sc = s.scenario.clone();
        sc.controller = controller.clone();
        let Some(l) = crate::flight::control_loop(&sc).map_err(|e| e.to_string())? else {
            return Ok(None);
        };
        let Some(m) = loop_robustness(&l, LoopForm::Sampled).map_err(|e| e.to_string())? else {
            continue;
        };
        if worst.is_none_or(|w| m.input_disk_margin < w.input_disk_margin) {
            worst = Some(m);
        }
    }
    Ok(worst)
}

/// Why `m` violates the margin constraints of `c`, if it does.
pub fn margin_violation(c: &Constraints, m: &LoopRobustness) -> Option<String> {
    if let Some(p) = m.unstable_pole {
        return Some(format!(
            "sampled loop with the motor lag unstable (pole at |z| = {:.4})",
            p[0].hypot(p[1])
        ));
    }
    if let Some(min) = c.min_disk_margin
        && m.input_disk_margin < min
    {
        return Some(format!(
            "disk margin {:.4} at the plant input below min_disk_margin = {min}",
            m.input_disk_margin
        ));
    }
    if let Some(min) = c.min_phase_margin_deg
        && m.input_phase_margin_deg.is_some_and(|p| p < min)
    {
        return Some(format!(
            "phase margin {:.2}° at the plant input below min_phase_margin_deg = {min}",
            m.input_phase_margin_deg.unwrap_or(0.0)
        ));
    }
    None
}

/// Flies `controller` over the spec's plant set; `all` flies every flight
/// even after a failure (for reports), otherwise hopeless candidates stop
/// at their first failing flight.
pub fn evaluate(spec: &TuneSpec, controller: &ControllerSpec, all: bool) -> Evaluation {
    let n = spec.flights() as f64;
    let c = &spec.file.constraints;
    let mut worst_rho: Option<f64> = None;
    if c.sampled_data {
        for s in &spec.sweeps {
            let ctx = DesignContext {
                params: s.scenario.design_params,
                control_period: s.scenario.sim.control_period,
            };
            match lagged_spectral_radius(controller, &ctx, s.scenario.actuator.motor_time_constant)
            {
                Ok(Some(rho)) => worst_rho = Some(worst_rho.map_or(rho, |w: f64| w.max(rho))),
                Ok(None) => {}
                Err(e) => {
                    return Evaluation {
                        cost: PENALTY * (n + 1.0),
                        spectral_radius: None,
                        margins: None,
                        flights: Vec::new(),
                        rejected: Some(format!("no sampled-data check: {e}")),
                    };
                }
            }
        }
        if let Some(rho) = worst_rho.filter(|r| *r >= 1.0 || !r.is_finite()) {
            return Evaluation {
                cost: PENALTY * (n + 1.0),
                spectral_radius: Some(rho),
                margins: None,
                flights: Vec::new(),
                rejected: Some(format!("sampled loop unstable (spectral radius {rho:.4})")),
            };
        }
    }
    let mut margins = None;
    if c.constrains_margins() || all {
        let reject = |why: String, margins| Evaluation {
            cost: PENALTY * (n + 1.0),
            spectral_radius: worst_rho,
            margins,
            flights: Vec::new(),
            rejected: Some(why),
        };
        match scenario_margins(spec, controller) {
            Ok(m) => margins = m,
            Err(e) if c.constrains_margins() => return reject(format!("no margins: {e}"), None),
            Err(_) => {}
        }
        if c.constrains_margins()
            && let Some(why) = margins.as_ref().and_then(|m| margin_violation(c, m))
        {
            return reject(why, margins);
        }
    }
    let mut flights = Vec::new();
    let mut failed: Option<(usize, f64)> = None;
    for s in &spec.sweeps {
        let mut cfg = s.clone();
        cfg.controllers = vec![controller.clone()];
        debug_assert_eq!(cfg.file.controllers, [TUNED]);
        for sample in 0..spec.file.samples {
            if failed.is_some() && !all {
                break;
            }
            let key = FlightKey {
                sample,
                level: 0,
                controller: 0,
            };
            let flown = fly(&cfg, key, true);
            let sc = score(&cfg, key, &flown, c);
            if !sc.passed && failed.is_none() {
                failed = Some((flights.len(), sc.survived));
            }
            flights.push(sc);
        }
    }
    let w = &spec.file.objective;
    let cost = match failed {
        Some((j, f)) => PENALTY * (n - j as f64 - 0.5 * f),
        None => flights.iter().map(|f| f.weighted(w)).sum::<f64>() / n,
    };
    Evaluation {
        cost,
        spectral_radius: worst_rho,
        margins,
        flights,
        rejected: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A PID spec on paper case 1 (ideal rotors, 50 kHz: a stable sampled
    /// loop) with `constraints` appended.
    fn spec(constraints: &str) -> TuneSpec {
        let text = format!(
            r#"
seed = 3
samples = 1
generations = 1
[[scenarios]]
scenario = "paper-case1"
duration = 0.5
[uncertainty]
mass = {{ dist = "uniform", percent = 5 }}
[controller]
kind = "pid"
[parameters.z_kp]
paths = ["z.kp"]
min = 0.5
max = 50.0
scale = "log"
[constraints]
settle_band = 10.0
{constraints}
"#
        );
        TuneSpec::from_toml(&text, "spec.toml", Path::new(".")).unwrap()
    }

    #[test]
    fn a_margin_constraint_rejects_a_candidate_below_it() {
        let free = spec("");
        let start = free.file.controller.clone();
        let m = scenario_margins(&free, &start).unwrap().unwrap();
        assert!(m.stable() && m.input_disk_margin > 0.0, "{m:?}");
        let pm = m.input_phase_margin_deg.unwrap();
        // Unconstrained: no rejection, the flights are flown.
        let e = evaluate(&free, &start, false);
        assert!(e.rejected.is_none() && !e.flights.is_empty(), "{e:?}");
        // Just below the candidate's margins: still accepted.
        let lax = spec(&format!(
            "min_disk_margin = {}\nmin_phase_margin_deg = {}",
            0.9 * m.input_disk_margin,
            0.9 * pm
        ));
        let e = evaluate(&lax, &start, false);
        assert!(e.rejected.is_none(), "{e:?}");
        assert_eq!(e.margins, Some(m));
        // Above them: rejected before flying, at the constraint cost.
        for strict in [
            format!("min_disk_margin = {}", 1.1 * m.input_disk_margin),
            format!("min_phase_margin_deg = {}", (1.1 * pm).min(179.0)),
        ] {
            let s = spec(&strict);
            let e = evaluate(&s, &start, false);
            let why = e.rejected.as_deref().unwrap_or_default();
            assert!(why.contains("below min_"), "{strict}: {e:?}");
            assert!(e.flights.is_empty());
            assert_eq!(e.cost, PENALTY * (s.flights() as f64 + 1.0));
        }
    }

    #[test]
    fn an_unstable_loop_violates_any_margin_constraint() {
        let m = LoopRobustness {
            unstable_pole: Some([1.02, 0.1]),
            input_disk_margin: 0.0,
            output_disk_margin: 0.0,
            weakest_input: None,
            input_phase_margin_deg: None,
        };
        let c = Constraints {
            min_phase_margin_deg: Some(10.0),
            ..Constraints::default()
        };
        assert!(margin_violation(&c, &m).unwrap().contains("unstable"));
    }
}
