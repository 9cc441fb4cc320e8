//! The sensor contract: what the controller sees. The engine calls the
//! sensor at every control update with the true state; the controller gets
//! the measurement, the log and the metrics keep the true state. The
//! perfect sensor is here (the engine's default); the others live in
//! [`crate::sensors`].

use crate::model::StateVec;

/// A sensor model.
pub trait Sensor: Send {
    /// The measurement handed to the controller at time `t`.
    fn measure(&mut self, t: f64, truth: &StateVec) -> StateVec;

    /// Whether [`measure`](Self::measure) returns `truth` unchanged and
    /// keeps no state, so that an engine may hand the controller the
    /// state without asking (the batched engine does, lane-wise).
    fn is_perfect(&self) -> bool {
        false
    }
}

/// Perfect, instantaneous measurement of the full state.
#[derive(Debug, Clone, Copy, Default)]
pub struct PerfectSensor;

impl Sensor for PerfectSensor {
    #[inline]
    fn measure(&mut self, _t: f64, truth: &StateVec) -> StateVec {
        *truth
    }

    fn is_perfect(&self) -> bool {
        true
    }
}
