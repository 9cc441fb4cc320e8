//! The quaternion rigid body ([`QuaternionPlant`]) for `L` airframes at
//! once, for the batched engine: the same derivative and renormalization,
//! operation for operation, on lanes.

use super::quaternion::{QuaternionPlant, qidx};
use crate::model::atan2::atan2_lanes;
use crate::model::dynamics_lanes::{ExternalLanes, RigidBodyLanes};
use crate::model::lanes::Lanes;
use crate::model::state::idx;
use crate::model::{QuadParams, RigidBody, StateVec};
use crate::sim::batch::LanePlant;

/// `L` quaternion plants, lane `l` with its own parameters.
#[derive(Debug, Clone)]
pub struct QuaternionLanes<const L: usize> {
    plants: [QuaternionPlant; L],
    body: RigidBodyLanes<L>,
}

impl<const L: usize> QuaternionLanes<L> {
    /// Lane `l` flies `params[l]`.
    pub fn new(params: &[QuadParams; L]) -> Self {
        Self {
            plants: params.map(QuaternionPlant::new),
            body: RigidBodyLanes::new(&params.map(|p| RigidBody::new(&p))),
        }
    }
}

impl<const L: usize> LanePlant<13, L> for QuaternionLanes<L> {
    type Lane = QuaternionPlant;

    fn lane(&self, l: usize) -> &QuaternionPlant {
        &self.plants[l]
    }

    /// [`QuaternionPlant`]'s `derivative`, lane-wise.
    #[inline(always)]
    fn derivative(
        &self,
        s: &[Lanes<L>; 13],
        u: &[Lanes<L>; 4],
        omega_r: Lanes<L>,
        ext: &ExternalLanes<L>,
    ) -> [Lanes<L>; 13] {
        let (w, x, y, z) = (s[3], s[4], s[5], s[6]);
        let (p, q, r) = (s[10], s[11], s[12]);
        let v = [s[7], s[8], s[9]];
        let re3 = [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ];
        let a = self.body.linear_acceleration(re3, v, u[0], ext);
        let dw = self.body.angular_acceleration([p, q, r], u, omega_r, ext);
        [
            v[0],
            v[1],
            v[2],
            -0.5 * (x * p + y * q + z * r),
            0.5 * (w * p + y * r - z * q),
            0.5 * (w * q + z * p - x * r),
            0.5 * (w * r + x * q - y * p),
            a[0],
            a[1],
            a[2],
            dw[0],
            dw[1],
            dw[2],
        ]
    }

    /// The quaternion divided by its norm, `1/√(q0² + q1² + q2² + q3²)`
    /// summed in that order.
    #[inline(always)]
    fn finish_step(&self, mut s: [Lanes<L>; 13]) -> [Lanes<L>; 13] {
        let q = |k: usize| s[qidx::QUAT + k];
        let n = q(0) * q(0) + q(1) * q(1) + q(2) * q(2) + q(3) * q(3);
        let inv = 1.0 / n.sqrt();
        for k in 0..4 {
            s[qidx::QUAT + k] = s[qidx::QUAT + k] * inv;
        }
        s
    }

    /// [`QuaternionPlant`]'s view lane-wise: `R(q)`'s entries as
    /// [`super::quaternion::rotation_matrix`] forms them, the angles by
    /// [`atan2_lanes`] (the bits of `libm::atan2`).
    #[inline(always)]
    fn view(&self, s: &[Lanes<L>; 13]) -> [Lanes<L>; 12] {
        let (w, x, y, z) = (s[3], s[4], s[5], s[6]);
        let r00 = 1.0 - 2.0 * (y * y + z * z);
        let r10 = 2.0 * (x * y + w * z);
        let r20 = 2.0 * (x * z - w * y);
        let r21 = 2.0 * (y * z + w * x);
        let r22 = 1.0 - 2.0 * (x * x + y * y);
        [
            s[qidx::POS],
            s[qidx::POS + 1],
            s[qidx::POS + 2],
            atan2_lanes(r21, r22),
            atan2_lanes(-r20, (r00 * r00 + r10 * r10).sqrt()),
            atan2_lanes(r10, r00),
            s[qidx::VEL],
            s[qidx::VEL + 1],
            s[qidx::VEL + 2],
            s[qidx::RATE],
            s[qidx::RATE + 1],
            s[qidx::RATE + 2],
        ]
    }

    /// Position, velocity and body rates are the view's own entries; the
    /// Euler angles (bound `f64::MAX`, i.e. finite) are finite exactly when
    /// the unit quaternion is: every angle's `atan2` takes an entry of
    /// `R(q)` in which each component appears (a NaN component makes φ
    /// NaN), and a finite unit quaternion gives finite entries.
    #[inline(always)]
    fn within(&self, s: &[Lanes<L>; 13], limits: &StateVec) -> [bool; L] {
        // Each bounded entry of the state and its entry of the view.
        const PAIRS: [(usize, usize); 9] = [
            (qidx::POS, idx::X),
            (qidx::POS + 1, idx::Y),
            (qidx::POS + 2, idx::Z),
            (qidx::VEL, idx::VX),
            (qidx::VEL + 1, idx::VY),
            (qidx::VEL + 2, idx::VZ),
            (qidx::RATE, idx::P),
            (qidx::RATE + 1, idx::Q),
            (qidx::RATE + 2, idx::R),
        ];
        let mut ok = [true; L];
        for (i, j) in PAIRS {
            let limit = limits[j];
            for (o, v) in ok.iter_mut().zip(s[i].0) {
                *o &= v.abs() <= limit;
            }
        }
        let angles_unbounded = [idx::PHI, idx::THETA, idx::PSI]
            .iter()
            .all(|&j| limits[j] == f64::MAX);
        for k in 0..4 {
            for (o, v) in ok.iter_mut().zip(s[qidx::QUAT + k].0) {
                *o &= v.is_finite();
            }
        }
        if !angles_unbounded {
            for (l, o) in ok.iter_mut().enumerate() {
                let x = crate::sim::Plant::view(
                    &self.plants[l],
                    &crate::model::lanes::lane_of(s, l).into(),
                );
                *o &= x.iter().zip(limits.iter()).all(|(v, lim)| v.abs() <= *lim);
            }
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

    #[test]
    fn each_lane_is_its_scalar_plant_to_the_bit() {
        let (params, ext) = four_airframes();
        let lanes = QuaternionLanes::new(&params);
        let el = ExternalLanes::new(&ext);
        for k in 0..200 {
            let mut s = [Lanes::splat(0.0); 13];
            let mut u = [Lanes::splat(0.0); 4];
            let mut om = Lanes::splat(0.0);
            for l in 0..4 {
                let x = varied_state(k, l);
                set_lane(&mut s, l, lanes.lane(l).embed(&x).as_slice());
                let (ul, o) = varied_input(k, l);
                set_lane(&mut u, l, ul.as_slice());
                om.0[l] = o;
            }
            let d = lanes.derivative(&s, &u, om, &el);
            let f = lanes.finish_step(std::array::from_fn(|i| s[i] + d[i] * 0.3));
            for (l, e) in ext.iter().enumerate() {
                let sl = lane_of(&s, l).into();
                let ul = Input::from(lane_of(&u, l));
                let dl = lanes.lane(l).derivative(&sl, &ul, om.0[l], e);
                let fl = lanes.lane(l).finish_step(sl + dl * 0.3);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&lane_of(&d, l)), bits(dl.as_slice()));
                let view = lanes.lane(l).view(&fl);
                assert_eq!(bits(&lane_of(&lanes.view(&f), l)), bits(view.as_slice()));
                assert_eq!(bits(&lane_of(&f, l)), bits(fl.as_slice()));
            }
        }
    }

    #[test]
    fn a_lane_with_a_non_finite_or_out_of_bounds_state_is_not_within() {
        let lanes = QuaternionLanes::<4>::new(&[QuadParams::default(); 4]);
        let mut s = [Lanes::splat(0.0); 13];
        for l in 0..4 {
            set_lane(
                &mut s,
                l,
                lanes.lane(l).embed(&StateVec::zeros()).as_slice(),
            );
        }
        s[qidx::QUAT + 2].0[1] = f64::NAN;
        s[qidx::VEL].0[2] = 2e3;
        let limits = crate::sim::Bounds::default();
        let lim = StateVec::from_fn(|i, _| match i {
            0..=2 => limits.position,
            6..=8 => limits.velocity,
            9..=11 => limits.angular_rate,
            _ => f64::MAX,
        });
        assert_eq!(lanes.within(&s, &lim), [true, false, false, true]);
        // The scalar view agrees: lane 1's φ is not finite.
        let v = lanes.lane(1).view(&lane_of(&s, 1).into());
        assert!(v[idx::PHI].is_nan());
    }
}
