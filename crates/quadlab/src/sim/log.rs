//! The trajectory log: time, true state, reference, applied wrench and rotor
//! speeds, recorded every `log_every` plant steps (plus the last sample).

use crate::model::{Input, StateVec};

/// Samples a growing log makes room for at first.
const INITIAL_SAMPLES: usize = 1024;

/// A recorded flight.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Time (s).
    pub t: Vec<f64>,
    /// True state.
    pub x: Vec<StateVec>,
    /// Reference state.
    pub reference: Vec<StateVec>,
    /// Applied wrench `[F τφ τθ τψ]`.
    pub u: Vec<Input>,
    /// Rotor speeds ω1..ω4 (rad/s).
    pub omega: Vec<[f64; 4]>,
    /// Most samples the log will hold, if known (see [`Trajectory::growing`]).
    limit: Option<usize>,
}

/// Two logs are equal when they hold the same samples.
impl PartialEq for Trajectory {
    fn eq(&self, other: &Self) -> bool {
        self.t == other.t
            && self.x == other.x
            && self.reference == other.reference
            && self.u == other.u
            && self.omega == other.omega
    }
}

impl Trajectory {
    /// An empty log with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            reference: Vec::with_capacity(n),
            u: Vec::with_capacity(n),
            omega: Vec::with_capacity(n),
            limit: None,
        }
    }

    /// An empty log that will hold at most `n` samples: it starts small and
    /// grows (doubling, but never reserving beyond `n`) as samples arrive,
    /// so memory follows what has been logged, not what might be.
    pub fn growing(n: usize) -> Self {
        let mut log = Self::with_capacity(n.min(INITIAL_SAMPLES));
        log.limit = Some(n);
        log
    }

    /// Empties the log for a run of at most `n` samples, keeping its memory
    /// (and reserving room for `n` if it has less), so a log reused from
    /// flight to flight neither grows nor faults in new pages.
    pub fn clear_for(&mut self, n: usize) {
        self.t.clear();
        self.x.clear();
        self.reference.clear();
        self.u.clear();
        self.omega.clear();
        self.t.reserve_exact(n);
        self.x.reserve_exact(n);
        self.reference.reserve_exact(n);
        self.u.reserve_exact(n);
        self.omega.reserve_exact(n);
        self.limit = Some(n);
    }

    /// Appends one sample.
    #[inline]
    pub fn push(&mut self, t: f64, x: &StateVec, r: &StateVec, u: &Input, omega: [f64; 4]) {
        if self.t.len() == self.t.capacity() {
            self.grow();
        }
        self.t.push(t);
        self.x.push(*x);
        self.reference.push(*r);
        self.u.push(*u);
        self.omega.push(omega);
    }

    /// Doubles the room, capped at the announced number of samples.
    #[cold]
    fn grow(&mut self) {
        let len = self.t.len();
        let room = self.limit.map_or(usize::MAX, |n| n.saturating_sub(len));
        let extra = len.max(INITIAL_SAMPLES).min(room).max(1);
        self.t.reserve_exact(extra);
        self.x.reserve_exact(extra);
        self.reference.reserve_exact(extra);
        self.u.reserve_exact(extra);
        self.omega.reserve_exact(extra);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was logged.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The time series of state `index`.
    pub fn state(&self, index: usize) -> Vec<f64> {
        self.x.iter().map(|x| x[index]).collect()
    }

    /// The time series of reference `index`.
    pub fn reference_of(&self, index: usize) -> Vec<f64> {
        self.reference.iter().map(|r| r[index]).collect()
    }
}

/// Bytes of one log sample: time, state, reference, wrench, rotor speeds.
pub const SAMPLE_BYTES: u64 = 8 * (1 + 12 + 12 + 4 + 4);

/// Default [`MemoryBudget`] of one flight: 2 GiB.
pub const DEFAULT_MAX_LOG_BYTES: u64 = 2 << 30;

/// Bytes the sensor delay line holds per control period of delay (one
/// measured state).
pub const DELAY_SLOT_BYTES: u64 = 8 * 12;

/// Samples a run of `steps` plant steps logged every `log_every` steps
/// holds (one per `log_every` steps, plus the first and the last).
pub fn log_samples(steps: u64, log_every: u64) -> u64 {
    steps / log_every.max(1) + 2
}

/// The memory a flight may hold in its log and sensor delay line,
/// refused up front when exceeded (`max_log_bytes` in a scenario, the
/// default [`DEFAULT_MAX_LOG_BYTES`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryBudget {
    /// Bytes allowed.
    pub max_log_bytes: u64,
}

impl Default for MemoryBudget {
    fn default() -> Self {
        Self {
            max_log_bytes: DEFAULT_MAX_LOG_BYTES,
        }
    }
}

impl MemoryBudget {
    /// Checks that `steps` plant steps logged every `log_every` steps, with a
    /// sensor delay of `delay_updates` control periods, fit the budget; the
    /// error names `duration` (with `log_every` in the message) or
    /// `sensor.delay` and what fits.
    pub fn check(
        &self,
        duration: f64,
        steps: u64,
        log_every: u64,
        delay: f64,
        delay_updates: u64,
    ) -> Result<(), crate::validate::FieldError> {
        let max = self.max_log_bytes;
        let samples = log_samples(steps, log_every);
        let log = samples.saturating_mul(SAMPLE_BYTES);
        let gib = |b: u64| b as f64 / f64::from(1u32 << 30);
        if log > max {
            return Err(crate::validate::FieldError::new(
                "duration",
                duration,
                format!(
                    "the log would hold {samples} samples ({steps} steps / log_every = \
                     {log_every}) x {SAMPLE_BYTES} B = {:.3} GiB, over the memory budget \
                     max_log_bytes = {max} ({:.3} GiB); raise log_every, shorten duration or \
                     raise max_log_bytes",
                    gib(log),
                    gib(max)
                ),
            ));
        }
        let line = delay_updates.saturating_mul(DELAY_SLOT_BYTES);
        if line > max - log {
            return Err(crate::validate::FieldError::new(
                "sensor.delay",
                delay,
                format!(
                    "the delay line of {delay_updates} control periods takes {:.3} GiB; with \
                     the log it is over the memory budget max_log_bytes = {max}",
                    gib(line)
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_growing_log_never_reserves_beyond_its_samples() {
        let mut log = Trajectory::growing(3000);
        assert!(log.t.capacity() <= 1024);
        let z = StateVec::zeros();
        for k in 0..3000 {
            log.push(k as f64, &z, &z, &Input::zeros(), [0.0; 4]);
        }
        assert_eq!(log.len(), 3000);
        assert!(log.x.capacity() <= 3000, "{}", log.x.capacity());
    }

    #[test]
    fn the_budget_names_duration_and_log_every() {
        let b = MemoryBudget::default();
        // dt = 1 ms for 1e7 s: 1e10 samples of 264 B
        let e = b.check(1e7, 10_000_000_000, 1, 0.0, 0).unwrap_err();
        assert_eq!(e.field, "duration");
        assert!(e.allowed.contains("log_every = 1"), "{e}");
        assert!(b.check(1e7, 10_000_000_000, 10_000, 0.0, 0).is_ok());
        let e = b.check(1.0, 1000, 1, 1e9, 1_000_000_000_000).unwrap_err();
        assert_eq!(e.field, "sensor.delay");
    }
}
