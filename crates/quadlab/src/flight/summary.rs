//! `metrics.json` of a single run: the settings, the status, the final state
//! and the flight metrics of [`crate::analysis::flight`].

use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use crate::analysis::FlightMetrics;
use crate::analysis::stability::SampledDataCheck;
use crate::flight::{Sensitivity, sampled_data_check};
use crate::model::StateVec;
use crate::model::state::STATE_NAMES;
use crate::scenario::Scenario;
use crate::sim::{RunStatus, SimResult};

/// The machine-readable summary of a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// `linear` or `nonlinear`.
    pub plant: &'static str,
    /// Controller name.
    pub controller: &'static str,
    /// Plant step (s).
    pub dt: f64,
    /// Control period (s).
    pub control_period: f64,
    /// Requested duration (s).
    pub duration: f64,
    /// Completed or diverged.
    pub status: RunStatus,
    /// Simulated time reached (s).
    pub elapsed_time: f64,
    /// Final state by name.
    pub final_state: NamedState,
    /// Controller updates.
    pub control_updates: usize,
    /// The sampled-data check of the controller at the control period
    /// (absent for open-loop controllers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sampled_data: Option<SampledDataCheck>,
    /// Why the sampled-data check could not be made, if it could not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sampled_data_unavailable: Option<String>,
    /// Step, regulation and integral metrics.
    pub metrics: FlightMetrics,
    /// Logged samples.
    pub samples: usize,
    /// The flight against its twin from a rounding-level offset of the
    /// start (`quadlab run --twin`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<Sensitivity>,
}

impl RunSummary {
    /// Summarizes `result` of `scenario`.
    pub fn new(scenario: &Scenario, result: &SimResult) -> Self {
        Self::with_check(scenario, result, sampled_data_check(scenario))
    }

    /// [`RunSummary::new`] with the scenario's sampled-data check already
    /// made (it depends on the scenario only, so a caller can make it
    /// while the flight is flown: [`crate::flight::sampled_data_check`]).
    pub fn with_check(
        scenario: &Scenario,
        result: &SimResult,
        check: Option<Result<SampledDataCheck, String>>,
    ) -> Self {
        let (sampled_data, sampled_data_unavailable) = match check {
            None => (None, None),
            Some(Ok(c)) => (Some(c), None),
            Some(Err(e)) => (None, Some(e)),
        };
        Self {
            sampled_data,
            sampled_data_unavailable,
            scenario: scenario.name.clone(),
            plant: scenario.plant.name(),
            controller: scenario.controller.name(),
            dt: scenario.sim.dt,
            control_period: scenario.sim.control_period,
            duration: scenario.sim.duration,
            status: result.status.clone(),
            elapsed_time: result.final_time,
            final_state: NamedState(result.final_state),
            control_updates: result.control_updates,
            metrics: crate::flight::metrics(scenario, result),
            samples: result.trajectory.len(),
            sensitivity: None,
        }
    }
}

/// A state serialized as a JSON object keyed by state name, in eq. (13) order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NamedState(pub StateVec);

impl Serialize for NamedState {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(12))?;
        for (n, v) in STATE_NAMES.iter().zip(self.0.iter()) {
            m.serialize_entry(n, v)?;
        }
        m.end()
    }
}
