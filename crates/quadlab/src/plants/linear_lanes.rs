//! The linear model about hover ([`LinearPlant`]) for `L` airframes at
//! once, for the batched engine: the same products over the nonzero
//! entries of A and B, summed in the same order, and the same external
//! terms.

use nalgebra::SMatrix;

use super::linear::LinearPlant;
use crate::model::dynamics_lanes::{ExternalLanes, RigidBodyLanes};
use crate::model::lanes::Lanes;
use crate::model::state::idx;
use crate::model::{QuadParams, RigidBody, StateVec};
use crate::sim::batch::LanePlant;

/// The nonzero entries `(i, j, M[i, j])` of `L` matrices lane-wise, by
/// row, then column: the order of [`LinearPlant`]'s sparse product.
type Entries<const L: usize> = Vec<(usize, usize, Lanes<L>)>;

/// `L` linear plants about hover (heading 0), lane `l` with its own
/// parameters.
#[derive(Debug, Clone)]
pub struct LinearLanes<const L: usize> {
    plants: [LinearPlant; L],
    a: Entries<L>,
    b: Entries<L>,
    u_hover: [Lanes<L>; 4],
    body: RigidBodyLanes<L>,
}

/// The nonzero entries of the `L` matrices `m` (12 rows, `C` columns), or
/// `None` when the lanes' zeros are in different places (the scalar
/// product skips an entry only where it is zero).
fn entries<const C: usize, const L: usize>(m: [&SMatrix<f64, 12, C>; L]) -> Option<Entries<L>> {
    let mut out = Vec::new();
    for i in 0..12 {
        for j in 0..C {
            let nonzero: [bool; L] = std::array::from_fn(|l| m[l][(i, j)] != 0.0);
            if nonzero.iter().any(|n| *n != nonzero[0]) {
                return None;
            }
            if nonzero[0] {
                out.push((i, j, Lanes::from_fn(|l| m[l][(i, j)])));
            }
        }
    }
    Some(out)
}

impl<const L: usize> LinearLanes<L> {
    /// Lane `l` flies `params[l]`; `None` when the lanes' models have
    /// zeros in different places (never for parameters drawn as positive
    /// multiples of the same nominal ones).
    pub fn new(params: &[QuadParams; L]) -> Option<Self> {
        let plants = params.map(|p| LinearPlant::new(p, 0.0));
        let a = entries(std::array::from_fn(|l| &plants[l].model().a))?;
        let b = entries(std::array::from_fn(|l| &plants[l].model().b))?;
        let thrust = Lanes::from_fn(|l| params[l].hover_thrust());
        Some(Self {
            a,
            b,
            u_hover: [
                thrust,
                Lanes::splat(0.0),
                Lanes::splat(0.0),
                Lanes::splat(0.0),
            ],
            body: RigidBodyLanes::new(&params.map(|p| RigidBody::new(&p))),
            plants,
        })
    }
}

/// `M v` over the nonzero entries: row i sums `M[i, j] v_j` in ascending
/// `j` from +0, as [`LinearPlant`]'s sparse product does (a dozen
/// multiply-adds per derivative about hover instead of the 150-odd of the
/// nonzero columns).
#[inline(always)]
fn mul<const L: usize>(m: &Entries<L>, v: &[Lanes<L>]) -> [Lanes<L>; 12] {
    let mut out = [Lanes::splat(0.0); 12];
    for (i, j, a) in m {
        out[*i] = out[*i] + *a * v[*j];
    }
    out
}

impl<const L: usize> LanePlant<12, L> for LinearLanes<L> {
    type Lane = LinearPlant;

    fn lane(&self, l: usize) -> &LinearPlant {
        &self.plants[l]
    }

    /// [`LinearPlant`]'s `derivative`, lane-wise.
    #[inline(always)]
    fn derivative(
        &self,
        s: &[Lanes<L>; 12],
        u: &[Lanes<L>; 4],
        _omega_r: Lanes<L>,
        ext: &ExternalLanes<L>,
    ) -> [Lanes<L>; 12] {
        let mut du = *u;
        for (d, h) in du.iter_mut().zip(&self.u_hover) {
            *d = *d - *h;
        }
        let (mut d, bu) = (mul(&self.a, s), mul(&self.b, &du));
        for (di, b) in d.iter_mut().zip(bu) {
            *di = *di + b;
        }
        let (accel, angular) = self.body.external_accelerations(ext);
        for (k, v) in [idx::VX, idx::VY, idx::VZ].into_iter().enumerate() {
            d[v] = d[v] + accel[k];
        }
        for (k, w) in [idx::P, idx::Q, idx::R].into_iter().enumerate() {
            d[w] = d[w] + angular[k];
        }
        d
    }

    /// The state is its own view.
    #[inline(always)]
    fn view(&self, s: &[Lanes<L>; 12]) -> [Lanes<L>; 12] {
        *s
    }

    /// The state is its own view.
    #[inline(always)]
    fn within(&self, s: &[Lanes<L>; 12], limits: &StateVec) -> [bool; L] {
        let mut ok = [true; L];
        for (si, lim) in s.iter().zip(limits.iter()) {
            for (o, v) in ok.iter_mut().zip(si.0) {
                *o &= v.abs() <= *lim;
            }
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::lanes::{lane_of, set_lane};
    use crate::model::{External, Input};
    use crate::sim::Plant;
    use nalgebra::Vector3;

    #[test]
    fn each_lane_is_its_scalar_plant_to_the_bit() {
        let params: [QuadParams; 8] = std::array::from_fn(|l| QuadParams {
            mass: 0.45 + 0.05 * l as f64,
            ixx: 4.8e-3 * (1.0 + 0.01 * l as f64),
            drag: [0.2, 0.1, 0.3],
            ..Default::default()
        });
        let lanes = LinearLanes::new(&params).unwrap();
        let ext: [External; 8] = std::array::from_fn(|l| External {
            force: Vector3::new(0.1, 0.2 * l as f64, -0.1),
            torque: Vector3::new(1e-3 * l as f64, 0.0, -1e-4),
            wind: Vector3::new(2.0, -1.0, 0.1 * l as f64),
        });
        let el = ExternalLanes::new(&ext);
        for k in 0..100 {
            let mut s = [Lanes::splat(0.0); 12];
            let mut u = [Lanes::splat(0.0); 4];
            for l in 0..8 {
                let x = StateVec::from_fn(|i, _| (((k * 8 + l) * 12 + i) as f64 * 0.618).sin());
                set_lane(&mut s, l, x.as_slice());
                set_lane(
                    &mut u,
                    l,
                    Input::new(9.0 + l as f64, 0.01, -0.02, 3e-3).as_slice(),
                );
            }
            let d = lanes.derivative(&s, &u, Lanes::splat(0.0), &el);
            for (l, e) in ext.iter().enumerate() {
                let dl = lanes.lane(l).derivative(
                    &lane_of(&s, l).into(),
                    &Input::from(lane_of(&u, l)),
                    0.0,
                    e,
                );
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&lane_of(&d, l)), bits(dl.as_slice()));
            }
        }
    }
}
