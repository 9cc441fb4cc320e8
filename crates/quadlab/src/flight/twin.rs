//! How much of a flight survives a rounding-level change: the flight flown
//! again from an initial x offset by [`TWIN_OFFSET`] (1e-12 m, a few
//! thousand ulps of a metre-sized state), and the largest difference
//! between the two logs.
//!
//! A change of the code that only rounds differently (another sin/cos,
//! `x·(1/m)` for `x/m`) perturbs a flight by about 1e-16 per step. Most
//! closed loops damp such perturbations; a flight that tumbles through
//! large angles can amplify them exponentially (paper case 2 with the PID
//! on the nonlinear plant: `docs/ERRATA.md` §6). If the twin's 1e-12 start
//! offset grows beyond [`SENSITIVE_DEVIATION`] somewhere, the flight's
//! printed metrics (three to four digits) are not reproducible across
//! floating-point implementations, and the flight is flagged `sensitive`.
//!
//! The deviation of state i at a logged time is
//! `|x_twin,i − x_i| / max(1, |x_i|)`: absolute for states of order one or
//! less, relative for large ones (a diverging flight's rates).

use serde::Serialize;

use super::run::{RunError, run};
use crate::model::state::{STATE_NAMES, idx};
use crate::scenario::Scenario;
use crate::sim::SimResult;

/// The twin's initial x offset (m).
pub const TWIN_OFFSET: f64 = 1e-12;
/// Deviation above which a flight counts as sensitive.
pub const SENSITIVE_DEVIATION: f64 = 1e-3;

/// A flight against its twin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivity {
    /// The twin's initial x offset (m).
    pub offset: f64,
    /// Largest deviation over the common logged samples and all 12 states.
    pub max_deviation: f64,
    /// The state where it occurs.
    pub state: &'static str,
    /// When it occurs (s).
    pub time: f64,
    /// `max_deviation / offset`.
    pub amplification: f64,
    /// Whether both flights ended the same way (both completed, or both
    /// diverged).
    pub same_outcome: bool,
    /// `max_deviation > SENSITIVE_DEVIATION`, or different outcomes.
    pub sensitive: bool,
}

impl Sensitivity {
    /// `sensitive` or `reproducible`.
    pub fn verdict(&self) -> &'static str {
        if self.sensitive {
            "sensitive"
        } else {
            "reproducible"
        }
    }
}

/// Flies `s` and, in parallel (two rayon tasks), its [`twin`]: the flight
/// and its [`Sensitivity`].
///
/// # Errors
/// Those of [`run`].
pub fn run_with_twin(s: &Scenario) -> Result<(SimResult, Sensitivity), RunError> {
    let (a, b) = rayon::join(|| run(s), || run(&twin(s)));
    let a = a?;
    let sensitivity = sensitivity(&a, &b?);
    Ok((a, sensitivity))
}

/// `s` with its initial x offset by [`TWIN_OFFSET`]: the scenario of its
/// twin flight.
pub fn twin(s: &Scenario) -> Scenario {
    let mut twin = s.clone();
    twin.x0[idx::X] += TWIN_OFFSET;
    twin
}

/// The [`Sensitivity`] of the flight `a` against `b`, the flight of its
/// [`twin`].
pub fn sensitivity(a: &SimResult, b: &SimResult) -> Sensitivity {
    let (mut max_deviation, mut state, mut time) = (0.0, STATE_NAMES[0], 0.0);
    let (ta, tb) = (&a.trajectory, &b.trajectory);
    for ((t, xa), xb) in ta.t.iter().zip(&ta.x).zip(&tb.x) {
        for i in 0..12 {
            let d = (xb[i] - xa[i]).abs() / xa[i].abs().max(1.0);
            if d > max_deviation {
                (max_deviation, state, time) = (d, STATE_NAMES[i], *t);
            }
        }
    }
    let same_outcome = a.status.completed() == b.status.completed();
    Sensitivity {
        offset: TWIN_OFFSET,
        max_deviation,
        state,
        time,
        amplification: max_deviation / TWIN_OFFSET,
        same_outcome,
        sensitive: max_deviation > SENSITIVE_DEVIATION || !same_outcome,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::ControllerSpec;
    use crate::scenario::preset;

    /// Open loop at hover the offset is carried unchanged, and seen.
    #[test]
    fn open_loop_hover_keeps_the_offset() {
        let mut s = preset("paper-case1").unwrap_or_else(|| unreachable!());
        s.sim.dt = 1e-3;
        s.sim.control_period = 1e-3;
        s.sim.duration = 2.0;
        s.controller = ControllerSpec::Hover(Default::default());
        let (flight, sens) = run_with_twin(&s).unwrap();
        assert_eq!(sens, sensitivity(&flight, &run(&twin(&s)).unwrap()));
        // open loop at hover: x keeps the offset exactly (up to rounding)
        assert!((sens.max_deviation - TWIN_OFFSET).abs() < 1e-15, "{sens:?}");
        assert_eq!(sens.state, "x");
        assert!(sens.same_outcome && !sens.sensitive);
    }

    /// A damped flight (a DLQR at its design period) keeps the twins
    /// together: the deviation never exceeds a few times the offset.
    #[test]
    fn an_lqr_damps_the_offset() {
        let mut s = preset("paper-case1").unwrap_or_else(|| unreachable!());
        s.sim.dt = 1e-3;
        s.sim.control_period = 1e-3;
        s.sim.duration = 2.0;
        s.controller = ControllerSpec::by_name("dlqr").unwrap();
        let (flight, sens) = run_with_twin(&s).unwrap();
        assert!(flight.status.completed());
        assert!(sens.max_deviation < 10.0 * TWIN_OFFSET, "{sens:?}");
        assert!(sens.same_outcome && !sens.sensitive, "{sens:?}");
    }
}
