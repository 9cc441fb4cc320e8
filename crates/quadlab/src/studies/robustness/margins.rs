//! The margins the robustness verdict ([`super::verdict`]) and the
//! failure explanations of the report rest on: for each controller in each
//! example scenario, the loops of [`crate::analysis::loops`] built as the
//! scenario flies them ([`crate::flight::control_loop`]: designed on its
//! design parameters, around its plant, at its control period, with its
//! sensor delay and motor lag), in three variants —
//!
//! * **flown**: sampled at the control period with the motor lag (and the
//!   sensor delay): the loop of the flight;
//! * **without the lag**: the same sampled loop with ideal rotors, so the
//!   difference is what the motor lag costs;
//! * **continuous**: the static gain acting continuously, with the lag (LQR
//!   only, and only without sensor delay), so the difference to *flown* is
//!   what sampling at the control period costs.
//!
//! Each variant is summarized by two disk margins (Seiler et al. 2020):
//! the multiloop disk margin at the plant input (all four wrench channels
//! perturbed at once) and the smallest loop-at-a-time disk margin at the
//! measured output, plus the plant-input channel with the smallest disk
//! margin with its phase and delay margins. A loop whose closed loop is
//! unstable has no margin: it is summarized by its most unstable pole and
//! counts as margin 0.

use serde::Serialize;

use crate::analysis::loops::{BreakPoint, ControlLoop, LoopAnalysis, LoopForm};
use crate::analysis::stability::StabilityError;
use crate::controllers::ControllerSpec;
use crate::linalg::margins::{MarginError, MarginOptions};
use crate::scenario::Scenario;
use crate::studies::error::StudyError;

/// The plant-input channel with the smallest loop-at-a-time disk margin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WeakestChannel {
    /// F, τφ, τθ or τψ.
    pub channel: &'static str,
    /// Its disk margin α.
    pub disk_margin: f64,
    /// Its phase margin (degrees; `None`: no gain crossing).
    pub phase_margin_deg: Option<f64>,
    /// Its delay margin (s; `None`: no gain crossing).
    pub delay_margin_s: Option<f64>,
}

/// One loop variant, summarized.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoopRobustness {
    /// The most unstable closed-loop pole `[re, im]` (z-plane for a sampled
    /// loop) when the closed loop is unstable; `None` when it is stable.
    pub unstable_pole: Option<[f64; 2]>,
    /// Multiloop disk margin α at the plant input (0 when unstable; finite
    /// values only: an infinite α is capped at `f64::MAX`).
    pub input_disk_margin: f64,
    /// Smallest loop-at-a-time disk margin α at the measured output (0 when
    /// unstable).
    pub output_disk_margin: f64,
    /// The plant-input channel with the smallest disk margin (`None` when
    /// unstable).
    pub weakest_input: Option<WeakestChannel>,
}

impl LoopRobustness {
    /// Whether the closed loop is stable.
    pub fn stable(&self) -> bool {
        self.unstable_pole.is_none()
    }

    fn unstable(re: f64, im: f64) -> Self {
        Self {
            unstable_pole: Some([re, im]),
            input_disk_margin: 0.0,
            output_disk_margin: 0.0,
            weakest_input: None,
        }
    }
}

/// One controller in one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerRobustness {
    /// The scenario's name.
    pub scenario: String,
    /// The controller's registry name.
    pub controller: &'static str,
    /// Control period (s).
    pub period: f64,
    /// Motor time constant (s).
    pub motor_time_constant: f64,
    /// Sampled, with the motor lag: the loop flown.
    pub flown: LoopRobustness,
    /// Sampled, ideal rotors.
    pub without_lag: LoopRobustness,
    /// Continuous static gain with the motor lag (`None`: the controller
    /// has internal state or the scenario a sensor delay).
    pub continuous: Option<LoopRobustness>,
}

fn finite(alpha: f64) -> f64 {
    alpha.min(f64::MAX)
}

/// The summary of `l`'s loops of `form`; `None` when the form does not exist.
///
/// # Errors
/// A margin analysis fails for another reason than instability.
pub fn loop_robustness(
    l: &ControlLoop,
    form: LoopForm,
) -> Result<Option<LoopRobustness>, StabilityError> {
    let analyse = |at| l.analyse(form, at, &MarginOptions::default());
    let (input, output) = match (
        analyse(BreakPoint::PlantInput),
        analyse(BreakPoint::MeasuredOutput),
    ) {
        (Ok(Some(i)), Ok(Some(o))) => (i, o),
        (Ok(None), _) | (_, Ok(None)) => return Ok(None),
        (Err(StabilityError::Margins(MarginError::UnstableClosedLoop { re, im, .. })), _)
        | (_, Err(StabilityError::Margins(MarginError::UnstableClosedLoop { re, im, .. }))) => {
            return Ok(Some(LoopRobustness::unstable(re, im)));
        }
        (Err(e), _) | (_, Err(e)) => return Err(e),
    };
    Ok(Some(summarize(&input, &output)))
}

/// The summary of a stable loop's analyses at the plant input and at the
/// measured output.
pub fn summarize(input: &LoopAnalysis, output: &LoopAnalysis) -> LoopRobustness {
    let weakest_input = input
        .report
        .loops
        .iter()
        .min_by(|a, b| a.disk.alpha.total_cmp(&b.disk.alpha))
        .map(|l| WeakestChannel {
            channel: input
                .channels
                .iter()
                .find(|(i, _)| *i == l.channel)
                .map_or("?", |(_, n)| n),
            disk_margin: finite(l.disk.alpha),
            phase_margin_deg: l.classical.phase_margin_deg,
            delay_margin_s: l.classical.delay_margin_s,
        });
    let output_disk_margin = output
        .report
        .loops
        .iter()
        .map(|l| l.disk.alpha)
        .fold(f64::INFINITY, f64::min);
    LoopRobustness {
        unstable_pole: None,
        input_disk_margin: finite(input.report.multiloop_disk.alpha),
        output_disk_margin: finite(output_disk_margin),
        weakest_input,
    }
}

/// The three variants of `controller`'s loop in scenario `s` (module docs).
///
/// # Errors
/// An unknown controller, one without feedback or linear model, or a
/// failed analysis.
pub fn controller_robustness(
    s: &Scenario,
    controller: &'static str,
) -> Result<ControllerRobustness, StudyError> {
    let mut flown = s.clone();
    flown.controller = ControllerSpec::by_name(controller)?;
    let mut ideal = flown.clone();
    ideal.actuator.motor_time_constant = 0.0;
    let no_feedback = || StabilityError::Unsupported {
        field: "controller".into(),
        reason: format!("{controller} has no feedback"),
    };
    let l = crate::flight::control_loop(&flown)?.ok_or_else(no_feedback)?;
    let l0 = crate::flight::control_loop(&ideal)?.ok_or_else(no_feedback)?;
    let sampled = |l: &ControlLoop| {
        loop_robustness(l, LoopForm::Sampled)?.ok_or(StabilityError::Unsupported {
            field: "controller".into(),
            reason: "has no sampled loop".into(),
        })
    };
    Ok(ControllerRobustness {
        scenario: s.name.clone(),
        controller,
        period: s.sim.control_period,
        motor_time_constant: s.actuator.motor_time_constant,
        flown: sampled(&l)?,
        without_lag: sampled(&l0)?,
        continuous: loop_robustness(&l, LoopForm::Continuous)?,
    })
}

/// [`controller_robustness`] of every controller in every scenario.
///
/// # Errors
/// As [`controller_robustness`].
pub fn all_robustness(
    scenarios: &[Scenario],
    controllers: &[&'static str],
) -> Result<Vec<ControllerRobustness>, StudyError> {
    scenarios
        .iter()
        .flat_map(|s| controllers.iter().map(move |c| controller_robustness(s, c)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::preset;

    #[test]
    fn the_motor_lag_costs_the_pid_cascade_its_stability_in_the_gust_scenario() {
        let s = preset("gust").unwrap();
        let pid = controller_robustness(&s, "pid").unwrap();
        // Ideal rotors: stable, with a margin on every channel.
        assert!(pid.without_lag.stable(), "{pid:?}");
        assert!(pid.without_lag.input_disk_margin > 0.0);
        assert!(pid.without_lag.weakest_input.is_some());
        // The 30 ms lag destabilizes the cascade's loop (as the report's
        // margins table shows): no margin, the pole outside the unit circle.
        let [re, im] = pid.flown.unstable_pole.expect("unstable with the lag");
        assert!(re.hypot(im) >= 1.0);
        assert_eq!(pid.flown.input_disk_margin, 0.0);
        assert!(pid.continuous.is_none(), "the cascade has internal state");
        // The DLQR, designed at the period without the lag, has a stable
        // sampled loop with ideal rotors and a continuous form (static gain).
        let dlqr = controller_robustness(&s, "dlqr").unwrap();
        assert!(dlqr.without_lag.stable(), "{dlqr:?}");
        assert!(dlqr.without_lag.input_disk_margin > 0.0);
        assert!(dlqr.continuous.is_some());
        // Every summarized margin is a finite number (JSON has no infinity).
        let text = serde_json::to_string(&[&pid, &dlqr]).unwrap();
        assert!(!text.contains("inf") && !text.contains("NaN"), "{text}");
    }
}
