//! The loop each entrant flies in a case or at a sweep's nominal plant —
//! its sampled-data check and its margins at the plant input, sampled at
//! the control period, with the scenario's motor lag and sensor delay
//! ([`crate::analysis::loops`]; the check is the one `quadlab run` and the
//! sweeps report).

use serde::Serialize;

use crate::analysis::loops::{BreakPoint, LoopForm};
use crate::flight::{control_loop, sampled_data_check};
use crate::linalg::margins::MarginOptions;
use crate::scenario::Scenario;

/// Margins of the loop broken at the plant input (all four wrench channels).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputMargins {
    /// Multiloop disk margin α (simultaneous independent perturbations of
    /// the four channels; `None`: infinite).
    pub disk_margin: Option<f64>,
    /// The gain range `[low, high]` of that disk (`high` `None`: infinite).
    pub disk_gain_margin: [Option<f64>; 2],
    /// The phase (± degrees) of that disk.
    pub disk_phase_margin_deg: f64,
    /// The smallest loop-at-a-time phase margin (degrees) and its channel.
    pub min_phase_margin_deg: Option<(f64, &'static str)>,
    /// The smallest loop-at-a-time upper gain margin and its channel.
    pub min_gain_margin_upper: Option<(f64, &'static str)>,
}

/// One entrant's loop in one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EntrantLoop {
    /// Entrant name.
    pub controller: String,
    /// Spectral radius of the sampled loop (`None`: no check possible).
    pub spectral_radius: Option<f64>,
    /// Its margins (`None` when the loop is unstable or has no model).
    pub margins: Option<InputMargins>,
    /// Why there are no margins, if there are none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_margins: Option<String>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The loop figures of `name`'s controller flown in `s`.
pub fn entrant_loop(name: &str, s: &Scenario) -> EntrantLoop {
    let spectral_radius = sampled_data_check(s)
        .and_then(Result::ok)
        .map(|c| c.spectral_radius);
    let analysis = control_loop(s).and_then(|l| {
        l.map(|l| {
            l.analyse(
                LoopForm::Sampled,
                BreakPoint::PlantInput,
                &MarginOptions::default(),
            )
        })
        .transpose()
        .map(Option::flatten)
    });
    let (margins, no_margins) = match analysis {
        Ok(Some(a)) => {
            let name_of = |ch: usize| {
                a.channels
                    .iter()
                    .find(|(i, _)| *i == ch)
                    .map_or("u", |(_, n)| *n)
            };
            let min_of = |f: &dyn Fn(&crate::linalg::margins::LoopMargins) -> Option<f64>| {
                a.report
                    .loops
                    .iter()
                    .filter_map(|l| f(l).map(|v| (v, name_of(l.channel))))
                    .min_by(|x, y| x.0.total_cmp(&y.0))
            };
            let d = &a.report.multiloop_disk;
            (
                Some(InputMargins {
                    disk_margin: finite(d.alpha),
                    disk_gain_margin: [Some(d.gain_margin_lower), d.gain_margin_upper],
                    disk_phase_margin_deg: d.phase_margin_deg,
                    min_phase_margin_deg: min_of(&|l| l.classical.phase_margin_deg),
                    min_gain_margin_upper: min_of(&|l| l.classical.gain_margin_upper),
                }),
                None,
            )
        }
        Ok(None) => (None, Some("no feedback".to_string())),
        Err(_) if spectral_radius.is_some_and(|r| r >= 1.0) => {
            (None, Some("the loop is unstable".to_string()))
        }
        Err(e) => (None, Some(e.to_string())),
    };
    EntrantLoop {
        controller: name.to_string(),
        spectral_radius,
        margins,
        no_margins,
    }
}
