//! The LQR ([`Lqr`], continuous or discrete design) for `L` flights at
//! once: one gain, `U = U_hover − K (x − x_ref)` (or the paper's injection
//! law) per lane, with `K e` summed column by column as nalgebra's
//! matrix-vector product sums it (so each lane has [`Lqr`]'s bits).

use super::cascade::wrap_angle;
use super::lqr::{Gain, LqrOptions, ReferenceLaw, design};
use super::registry::{ControlError, DesignContext};
use crate::model::lanes::Lanes;
use crate::model::state::idx;
use crate::sim::batch::{LaneController, LaneReference};

/// `L` copies of an [`Lqr`](super::lqr::Lqr).
#[derive(Debug, Clone)]
pub struct LqrLanes {
    k: Gain,
    hover_thrust: f64,
    law: ReferenceLaw,
}

impl LqrLanes {
    /// The LQR of `opts` designed for `ctx`, as its `build` designs it.
    pub fn new(opts: &LqrOptions, ctx: &DesignContext) -> Result<Self, ControlError> {
        let d = design(&ctx.params, opts, ctx.control_period)?;
        Ok(Self {
            k: d.k,
            hover_thrust: ctx.params.hover_thrust(),
            law: opts.law,
        })
    }

    /// `K e`: the first column times `e_0`, then `K[:, j] e_j + y` for
    /// j = 1..12 (nalgebra's gemv order).
    #[inline(always)]
    fn k_times<const L: usize>(&self, e: &[Lanes<L>; 12]) -> [Lanes<L>; 4] {
        let mut y = [Lanes::splat(0.0); 4];
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = self.k[(i, 0)] * e[0];
        }
        for (j, ej) in e.iter().enumerate().skip(1) {
            for (i, yi) in y.iter_mut().enumerate() {
                *yi = self.k[(i, j)] * *ej + *yi;
            }
        }
        y
    }
}

impl<const L: usize> LaneController<L> for LqrLanes {
    #[inline(always)]
    fn update(
        &mut self,
        _t: f64,
        x: &[Lanes<L>; 12],
        r: &LaneReference<L>,
        _active: [bool; L],
    ) -> [Lanes<L>; 4] {
        let h = [self.hover_thrust, 0.0, 0.0, 0.0];
        match self.law {
            ReferenceLaw::Tracking => {
                let mut e = *x;
                for (i, ei) in e.iter_mut().enumerate() {
                    *ei = *ei - r.get(i);
                }
                e[idx::PSI] = e[idx::PSI].map(wrap_angle);
                let mut u = self.k_times(&e);
                for (ui, hi) in u.iter_mut().zip(h) {
                    *ui = hi - *ui;
                }
                u
            }
            ReferenceLaw::PaperInjection => {
                let zero = Lanes::splat(0.0);
                let inj = [r.get(idx::Z), zero, zero, r.get(idx::PSI)];
                let mut u = self.k_times(x);
                for (i, ui) in u.iter_mut().enumerate() {
                    *ui = (h[i] + inj[i]) - *ui;
                }
                u
            }
        }
    }
}
