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
//! Each variant is summarized by [`crate::analysis::loop_robustness`].

use serde::Serialize;

use crate::analysis::loop_robustness::{LoopRobustness, loop_robustness};
use crate::analysis::loops::{ControlLoop, LoopForm};
use crate::analysis::stability::StabilityError;
use crate::controllers::ControllerSpec;
use crate::scenario::Scenario;
use crate::studies::error::StudyError;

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
