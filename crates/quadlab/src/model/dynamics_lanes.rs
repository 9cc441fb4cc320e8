//! The rigid body's accelerations for `L` airframes at once (one per lane,
//! each with its own parameters): [`RigidBody::linear_acceleration`] and
//! [`RigidBody::angular_acceleration`] with the same operations in the
//! same order, so each lane gives that airframe's scalar bits.

use super::dynamics::{External, RigidBody};
use super::lanes::{Lanes, array_of};

/// External influences of `L` flights during one plant step, lane-wise
/// ([`External`] per lane).
#[derive(Debug, Clone, Copy)]
pub struct ExternalLanes<const L: usize> {
    /// External force, inertial (N).
    pub force: [Lanes<L>; 3],
    /// External torque, body (N·m).
    pub torque: [Lanes<L>; 3],
    /// Wind velocity, inertial (m/s).
    pub wind: [Lanes<L>; 3],
}

impl<const L: usize> ExternalLanes<L> {
    /// Sets lane `l` to `e`, entry by entry (eight-byte stores: a wide load
    /// of a just-returned [`External`] would stall on store forwarding).
    #[inline(always)]
    pub fn set(&mut self, l: usize, e: &External) {
        for k in 0..3 {
            self.force[k].0[l] = e.force[k];
            self.torque[k].0[l] = e.torque[k];
            self.wind[k].0[l] = e.wind[k];
        }
    }

    /// Lane `l` is `ext[l]`.
    pub fn new(ext: &[External; L]) -> Self {
        let pick = |f: fn(&External) -> [f64; 3]| {
            let v: [[f64; 3]; L] = std::array::from_fn(|l| f(&ext[l]));
            std::array::from_fn(|k| Lanes::from_fn(|l| v[l][k]))
        };
        Self {
            force: pick(|e| e.force.into()),
            torque: pick(|e| e.torque.into()),
            wind: pick(|e| e.wind.into()),
        }
    }
}

/// `L` airframes' coefficients ([`RigidBody`]) lane-wise.
#[derive(Debug, Clone, Copy)]
pub struct RigidBodyLanes<const L: usize> {
    g: Lanes<L>,
    inv_mass: Lanes<L>,
    drag_per_mass: [Lanes<L>; 3],
    inv_inertia: [Lanes<L>; 3],
    coupling: [Lanes<L>; 3],
    gyro: [Lanes<L>; 2],
}

impl<const L: usize> RigidBodyLanes<L> {
    /// Lane `l` is `bodies[l]`.
    pub fn new(bodies: &[RigidBody; L]) -> Self {
        let one = |f: fn(&RigidBody) -> f64| Lanes::from_fn(|l| f(&bodies[l]));
        Self {
            g: one(|b| b.g),
            inv_mass: one(|b| b.inv_mass),
            drag_per_mass: std::array::from_fn(|k| Lanes::from_fn(|l| bodies[l].drag_per_mass[k])),
            inv_inertia: std::array::from_fn(|k| Lanes::from_fn(|l| bodies[l].inv_inertia[k])),
            coupling: std::array::from_fn(|k| Lanes::from_fn(|l| bodies[l].coupling[k])),
            gyro: std::array::from_fn(|k| Lanes::from_fn(|l| bodies[l].gyro[k])),
        }
    }

    /// [`RigidBody::external_accelerations`] lane-wise.
    #[inline(always)]
    pub fn external_accelerations(&self, ext: &ExternalLanes<L>) -> ([Lanes<L>; 3], [Lanes<L>; 3]) {
        let (dm, ii) = (&self.drag_per_mass, &self.inv_inertia);
        (
            array_of(|k| ext.force[k] * self.inv_mass + dm[k] * ext.wind[k]),
            array_of(|k| ext.torque[k] * ii[k]),
        )
    }

    /// [`RigidBody::linear_acceleration`] lane-wise.
    #[inline(always)]
    pub fn linear_acceleration(
        &self,
        re3: [Lanes<L>; 3],
        v: [Lanes<L>; 3],
        thrust: Lanes<L>,
        ext: &ExternalLanes<L>,
    ) -> [Lanes<L>; 3] {
        let f_m = thrust * self.inv_mass;
        let (dm, im, w, f) = (&self.drag_per_mass, self.inv_mass, &ext.wind, &ext.force);
        [
            re3[0] * f_m - dm[0] * (v[0] - w[0]) + f[0] * im,
            re3[1] * f_m - dm[1] * (v[1] - w[1]) + f[1] * im,
            -self.g + re3[2] * f_m - dm[2] * (v[2] - w[2]) + f[2] * im,
        ]
    }

    /// [`RigidBody::angular_acceleration`] lane-wise (`u` the applied
    /// wrench `[F τφ τθ τψ]`).
    #[inline(always)]
    pub fn angular_acceleration(
        &self,
        w: [Lanes<L>; 3],
        u: &[Lanes<L>; 4],
        omega_r: Lanes<L>,
        ext: &ExternalLanes<L>,
    ) -> [Lanes<L>; 3] {
        let (c, j, ii, t) = (&self.coupling, &self.gyro, &self.inv_inertia, &ext.torque);
        let [pr, qr, rr] = w;
        [
            c[0] * qr * rr - j[0] * qr * omega_r + (u[1] + t[0]) * ii[0],
            c[1] * pr * rr + j[1] * pr * omega_r + (u[2] + t[1]) * ii[1],
            c[2] * pr * qr + (u[3] + t[2]) * ii[2],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Input, QuadParams};
    use nalgebra::Vector3;

    #[test]
    fn each_lane_is_its_airframe_to_the_bit() {
        let params: [QuadParams; 4] = std::array::from_fn(|l| QuadParams {
            mass: 0.5 + 0.1 * l as f64,
            drag: [0.1 * l as f64, 0.2, 0.05],
            ..Default::default()
        });
        let bodies = params.map(|p| RigidBody::new(&p));
        let lanes = RigidBodyLanes::new(&bodies);
        let ext: [External; 4] = std::array::from_fn(|l| External {
            force: Vector3::new(0.1 * l as f64, -0.2, 0.3),
            torque: Vector3::new(1e-3, -2e-3 * l as f64, 3e-4),
            wind: Vector3::new(1.0, 0.5 * l as f64, -0.2),
        });
        let el = ExternalLanes::new(&ext);
        let re3 = [0.1, -0.2, 0.97].map(|v| Lanes::from_fn(|l| v + 0.01 * l as f64));
        let v = [1.0, -2.0, 0.5].map(|v| Lanes::from_fn(|l| v * (l as f64 + 0.5)));
        let w = [0.3, -0.1, 0.05].map(|v| Lanes::from_fn(|l| v - 0.02 * l as f64));
        let u = [9.0, 0.01, -0.02, 0.003].map(|v| Lanes::from_fn(|l| v * (1.0 + 0.1 * l as f64)));
        let om = Lanes::from_fn(|l| 30.0 + l as f64);
        let a = lanes.linear_acceleration(re3, v, u[0], &el);
        let dw = lanes.angular_acceleration(w, &u, om, &el);
        let (ea, ew) = lanes.external_accelerations(&el);
        for l in 0..4 {
            let g = |x: &[Lanes<4>; 3]| x.map(|v| v.0[l]);
            let ui = Input::new(u[0].0[l], u[1].0[l], u[2].0[l], u[3].0[l]);
            let b = &bodies[l];
            let bits = |x: [f64; 3]| x.map(f64::to_bits);
            let lin = b.linear_acceleration(g(&re3), g(&v), ui[0], &ext[l]);
            assert_eq!(bits(g(&a)), bits(lin));
            let ang = b.angular_acceleration(g(&w), &ui, om.0[l], &ext[l]);
            assert_eq!(bits(g(&dw)), bits(ang));
            let (xa, xw) = b.external_accelerations(&ext[l]);
            assert_eq!((bits(g(&ea)), bits(g(&ew))), (bits(xa), bits(xw)));
        }
    }
}
