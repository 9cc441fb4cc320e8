//! The Euler-angle rigid body ([`EulerPlant`]) for `L` airframes at once,
//! for the batched engine: [`RigidBody::derivative`] operation for
//! operation on lanes (the sines and cosines by [`sincos_lanes`], the bits
//! of `libm::sincos`; the kinematics by the scalar plant's own
//! [`euler_kinematics`]), and the plant's pitch singularity check folded
//! into [`LanePlant::within`].

use super::euler::EulerPlant;
use crate::model::dynamics::euler_kinematics;
use crate::model::dynamics_lanes::{ExternalLanes, RigidBodyLanes};
use crate::model::lanes::Lanes;
use crate::model::state::idx;
use crate::model::trig::sincos_lanes;
use crate::model::{QuadParams, RigidBody, StateVec};
use crate::sim::batch::LanePlant;

/// `L` Euler-angle plants, lane `l` with its own parameters, all stopping
/// at the same pitch.
#[derive(Debug, Clone)]
pub struct EulerLanes<const L: usize> {
    plants: [EulerPlant; L],
    body: RigidBodyLanes<L>,
    max_pitch: f64,
}

impl<const L: usize> EulerLanes<L> {
    /// Lane `l` flies `params[l]`; a lane stops when `|θ| ≥ max_pitch`
    /// (rad, < π/2), as [`EulerPlant::new`].
    pub fn new(params: &[QuadParams; L], max_pitch: f64) -> Self {
        Self {
            plants: params.map(|p| EulerPlant::new(p, max_pitch)),
            body: RigidBodyLanes::new(&params.map(|p| RigidBody::new(&p))),
            max_pitch,
        }
    }
}

impl<const L: usize> LanePlant<12, L> for EulerLanes<L> {
    type Lane = EulerPlant;

    fn lane(&self, l: usize) -> &EulerPlant {
        &self.plants[l]
    }

    /// [`RigidBody::derivative`], lane-wise.
    #[inline(always)]
    fn derivative(
        &self,
        s: &[Lanes<L>; 12],
        u: &[Lanes<L>; 4],
        omega_r: Lanes<L>,
        ext: &ExternalLanes<L>,
    ) -> [Lanes<L>; 12] {
        let (sphi, cphi) = sincos_lanes(s[idx::PHI]);
        let (sth, cth) = sincos_lanes(s[idx::THETA]);
        let (spsi, cpsi) = sincos_lanes(s[idx::PSI]);
        let rates = [s[idx::P], s[idx::Q], s[idx::R]];
        let (re3, angle_rates) = euler_kinematics([sphi, sth, spsi], [cphi, cth, cpsi], rates);
        let v = [s[idx::VX], s[idx::VY], s[idx::VZ]];
        let a = self.body.linear_acceleration(re3, v, u[0], ext);
        let w = self.body.angular_acceleration(rates, u, omega_r, ext);
        [
            v[0],
            v[1],
            v[2],
            angle_rates[0],
            angle_rates[1],
            angle_rates[2],
            a[0],
            a[1],
            a[2],
            w[0],
            w[1],
            w[2],
        ]
    }

    /// The state is the 12-state itself.
    #[inline(always)]
    fn view(&self, s: &[Lanes<L>; 12]) -> [Lanes<L>; 12] {
        *s
    }

    /// Every entry within its limit (and so finite) and `|θ|` below the
    /// singularity: a lane that is not is then asked why by the engine
    /// (`sim::engine::divergence`: a non-finite value, then the plant's
    /// singularity, then the first bound), which is the order the scalar
    /// engine finds them in.
    #[inline(always)]
    fn within(&self, s: &[Lanes<L>; 12], limits: &StateVec) -> [bool; L] {
        let mut ok = [true; L];
        for (si, limit) in s.iter().zip(limits.iter()) {
            for (o, v) in ok.iter_mut().zip(si.0) {
                *o &= v.abs() <= *limit;
            }
        }
        for (o, th) in ok.iter_mut().zip(s[idx::THETA].0) {
            *o &= th.abs() < self.max_pitch;
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Input;
    use crate::model::lanes::{lane_of, set_lane};
    use crate::plants::lane_cases::{four_airframes, varied_input, varied_state};
    use crate::sim::Plant;

    /// Each lane's derivative is its scalar plant's to the bit, over states
    /// whose angles reach beyond ±π/4 (libm's own `sincos`) and below the
    /// tiny branch.
    #[test]
    fn each_lane_is_its_scalar_plant_to_the_bit() {
        let (params, ext) = four_airframes();
        let lanes = EulerLanes::new(&params, 89f64.to_radians());
        let el = ExternalLanes::new(&ext);
        for k in 0..200 {
            let mut s = [Lanes::splat(0.0); 12];
            let mut u = [Lanes::splat(0.0); 4];
            let mut om = Lanes::splat(0.0);
            for l in 0..4 {
                let x = varied_state(k, l);
                // Every fifth state tiny (sincos's first branch).
                let x = if (k + l) % 5 == 0 { x * 1e-9 } else { x };
                set_lane(&mut s, l, x.as_slice());
                let (ul, o) = varied_input(k, l);
                set_lane(&mut u, l, ul.as_slice());
                om.0[l] = o;
            }
            let d = lanes.derivative(&s, &u, om, &el);
            for (l, e) in ext.iter().enumerate() {
                let sl = lane_of(&s, l).into();
                let ul = Input::from(lane_of(&u, l));
                let dl = lanes.lane(l).derivative(&sl, &ul, om.0[l], e);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&lane_of(&d, l)), bits(dl.as_slice()), "{k} {l}");
            }
        }
    }

    /// A lane at the singularity, one beyond a bound and one not finite are
    /// not within; the scalar plant's check agrees on the first.
    #[test]
    fn the_singularity_and_the_bounds_stop_a_lane() {
        let max = 89f64.to_radians();
        let lanes = EulerLanes::<4>::new(&[QuadParams::default(); 4], max);
        let mut s = [Lanes::splat(0.0); 12];
        s[idx::THETA].0[1] = -max;
        s[idx::VX].0[2] = 2e3;
        s[idx::R].0[3] = f64::NAN;
        let b = crate::sim::Bounds::default();
        let limits = StateVec::from_fn(|i, _| match i {
            0..=2 => b.position,
            6..=8 => b.velocity,
            9..=11 => b.angular_rate,
            _ => f64::MAX,
        });
        assert_eq!(lanes.within(&s, &limits), [true, false, false, false]);
        assert!(lanes.lane(1).check(&lane_of(&s, 1).into()).is_some());
        assert!(lanes.lane(0).check(&lane_of(&s, 0).into()).is_none());
    }
}
