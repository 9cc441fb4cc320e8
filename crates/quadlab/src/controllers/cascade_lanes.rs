//! The six-loop PID cascade ([`PidCascade`]) for `L` flights at once: one
//! design, each lane its own loop states, updated with
//! [`PidCascade`]'s operations in the same order (the heading-frame
//! rotation's sine and cosine by [`trig::sincos_lanes`], the same bits as
//! the scalar [`trig::sincos`]).

use super::cascade::{CascadeOptions, PidCascade, wrap_angle};
use super::pid::Pid;
use super::pid_lanes::PidLanes;
use super::registry::{ControlError, DesignContext};
use crate::model::lanes::Lanes;
use crate::model::state::idx;
use crate::model::trig;
use crate::sim::batch::{LaneController, LaneReference};

/// `L` copies of a [`PidCascade`] whose loops have no anti-windup.
#[derive(Debug, Clone)]
pub struct CascadeLanes<const L: usize> {
    z: PidLanes<L>,
    x: PidLanes<L>,
    y: PidLanes<L>,
    roll: PidLanes<L>,
    pitch: PidLanes<L>,
    yaw: PidLanes<L>,
    hover_thrust: f64,
    tilt_limit: f64,
    outer_every: usize,
    to_outer: usize,
    phi_des: Lanes<L>,
    theta_des: Lanes<L>,
}

impl<const L: usize> CascadeLanes<L> {
    /// The cascade of `opts` designed for `ctx`, as [`PidCascade::new`]
    /// builds it (and refuses it); `Ok(None)` when a loop has anti-windup.
    pub fn new(opts: &CascadeOptions, ctx: &DesignContext) -> Result<Option<Self>, ControlError> {
        let ts = ctx.control_period;
        PidCascade::new(&ctx.params, opts, ts)?;
        let outer_ts = ts * opts.outer_every as f64;
        let lanes = |cfg: &super::pid::PidConfig, period: f64| {
            Pid::new(cfg.clone(), period)
                .ok()
                .and_then(|p| PidLanes::new(&p))
        };
        let loops = (
            lanes(&opts.z, ts),
            lanes(&opts.x, outer_ts),
            lanes(&opts.y, outer_ts),
            lanes(&opts.roll, ts),
            lanes(&opts.pitch, ts),
            lanes(&opts.yaw, ts),
        );
        let (Some(z), Some(x), Some(y), Some(roll), Some(pitch), Some(yaw)) = loops else {
            return Ok(None);
        };
        Ok(Some(Self {
            z,
            x,
            y,
            roll,
            pitch,
            yaw,
            hover_thrust: ctx.params.hover_thrust(),
            tilt_limit: opts.tilt_limit_deg.to_radians(),
            outer_every: opts.outer_every,
            to_outer: 0,
            phi_des: Lanes::splat(0.0),
            theta_des: Lanes::splat(0.0),
        }))
    }
}

impl<const L: usize> LaneController<L> for CascadeLanes<L> {
    #[inline(always)]
    fn update(
        &mut self,
        _t: f64,
        x: &[Lanes<L>; 12],
        r: &LaneReference<L>,
        _active: [bool; L],
    ) -> [Lanes<L>; 4] {
        let psi = x[idx::PSI];
        if self.to_outer == 0 {
            self.to_outer = self.outer_every;
            let (s, c) = trig::sincos_lanes(psi);
            let xb = c * x[idx::X] + s * x[idx::Y];
            let yb = -s * x[idx::X] + c * x[idx::Y];
            let xb_ref = c * r.get(idx::X) + s * r.get(idx::Y);
            let yb_ref = -s * r.get(idx::X) + c * r.get(idx::Y);
            let lim = self.tilt_limit;
            self.theta_des = self.x.update(xb_ref, xb).clamp(-lim, lim);
            self.phi_des = self.y.update(yb_ref, yb).clamp(-lim, lim);
        }
        self.to_outer -= 1;
        let thrust = self.hover_thrust + self.z.update(r.get(idx::Z), x[idx::Z]);
        let tau_phi = self.roll.update(self.phi_des, x[idx::PHI]);
        let tau_theta = self.pitch.update(self.theta_des, x[idx::THETA]);
        let psi_sp = psi + (r.get(idx::PSI) - psi).map(wrap_angle);
        let tau_psi = self.yaw.update(psi_sp, psi);
        [thrust, tau_phi, tau_theta, tau_psi]
    }
}
