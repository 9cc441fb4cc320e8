//! Which lane-wise controller flies a batch of a controller kind
//! (`sim::batch`): the PID cascade without anti-windup
//! ([`CascadeLanes`](super::cascade_lanes::CascadeLanes)) and the LQR of
//! either design ([`LqrLanes`](super::lqr_lanes::LqrLanes)) are lane-wise;
//! every other controller (a cascade with anti-windup, LQI, hover, gain)
//! flies as one scalar controller per lane ([`PerLane`]), the same bits
//! either way.

use super::cascade_lanes::CascadeLanes;
use super::lqr_lanes::LqrLanes;
use super::{ControlError, ControllerSpec, DesignContext};
use crate::model::lanes::Lanes;
use crate::sim::batch::{LaneController, LaneReference, PerLane};

/// The controller of a batch: one of the lane-wise implementations, or a
/// scalar controller per lane.
///
/// Its own type rather than a `Box<dyn LaneController>`, so that the
/// update inlines into the engine and is compiled for the batch's
/// instruction set (the engine's `#[target_feature]` function); a trait
/// object's update is compiled once, for the baseline the binary targets
/// (SSE2), whatever the batch's lanes.
pub enum LaneControllers<const L: usize> {
    /// The PID cascade, lane-wise.
    Cascade(CascadeLanes<L>),
    /// The LQR of either design, lane-wise.
    Lqr(LqrLanes),
    /// Any other controller, one scalar instance per lane.
    PerLane(PerLane<L>),
}

impl<const L: usize> LaneController<L> for LaneControllers<L> {
    #[inline(always)]
    fn update(
        &mut self,
        t: f64,
        measured: &[Lanes<L>; 12],
        reference: &LaneReference<L>,
        active: [bool; L],
    ) -> [Lanes<L>; 4] {
        match self {
            Self::Cascade(c) => c.update(t, measured, reference, active),
            Self::Lqr(c) => c.update(t, measured, reference, active),
            Self::PerLane(c) => c.update(t, measured, reference, active),
        }
    }
}

/// `L` copies of `spec` designed for `ctx`, lane-wise where it can be.
///
/// # Errors
/// The design's own ([`ControllerSpec::build`]).
pub fn lane_controller<const L: usize>(
    spec: &ControllerSpec,
    ctx: &DesignContext,
) -> Result<LaneControllers<L>, ControlError> {
    match spec {
        ControllerSpec::Pid(o) => {
            if let Some(c) = CascadeLanes::<L>::new(o, ctx)? {
                return Ok(LaneControllers::Cascade(c));
            }
        }
        ControllerSpec::Lqr(o) => return Ok(LaneControllers::Lqr(LqrLanes::new(o, ctx)?)),
        _ => {}
    }
    let mut built = Vec::with_capacity(L);
    for _ in 0..L {
        built.push(spec.build(ctx)?);
    }
    let lanes = built.try_into().unwrap_or_else(|_| unreachable!());
    Ok(LaneControllers::PerLane(PerLane(lanes)))
}
