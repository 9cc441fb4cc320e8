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
use crate::sim::batch::{LaneController, PerLane};

/// `L` copies of `spec` designed for `ctx`, lane-wise where it can be.
///
/// # Errors
/// The design's own ([`ControllerSpec::build`]).
pub fn lane_controller<const L: usize>(
    spec: &ControllerSpec,
    ctx: &DesignContext,
) -> Result<Box<dyn LaneController<L>>, ControlError> {
    match spec {
        ControllerSpec::Pid(o) => {
            if let Some(c) = CascadeLanes::<L>::new(o, ctx)? {
                return Ok(Box::new(c));
            }
        }
        ControllerSpec::Lqr(o) => return Ok(Box::new(LqrLanes::new(o, ctx)?)),
        _ => {}
    }
    let mut built = Vec::with_capacity(L);
    for _ in 0..L {
        built.push(spec.build(ctx)?);
    }
    let lanes = built.try_into().unwrap_or_else(|_| unreachable!());
    Ok(Box::new(PerLane(lanes)))
}
