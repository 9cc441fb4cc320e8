//! The paper's linear state-space model about hover as a plant.

use nalgebra::{SMatrix, SVector};

use crate::model::linearization::hover_linearization;
use crate::model::state::idx;
use crate::model::{External, Input, LinearModel, QuadParams, RigidBody, StateVec};
use crate::sim::Plant;

/// The nonzero entries of a fixed-size matrix, for a product `M v` that
/// skips the exact zeros.
///
/// Row i of the product sums `M[i, j] v_j` over its nonzero entries in
/// ascending `j`, starting from +0: the order of nalgebra's dense product
/// (which adds the columns `M[:, j] v_j` in ascending `j`). A skipped term
/// `0 · v_j` is ±0 for finite `v_j`, and adding ±0 never changes a partial
/// sum that starts at +0 (it is either nonzero or +0: round-to-nearest only
/// gives −0 from −0 + −0), so for finite `v` the result is the same to the
/// bit. The hover linearization has about one entry per row (ten in A's
/// 144, four in B's 48), so a derivative costs a dozen multiply-adds
/// instead of the 150-odd of its nonzero columns.
#[derive(Debug, Clone)]
struct Sparse<const R: usize, const C: usize> {
    /// `(i, j, M[i, j])` of every nonzero entry, by row, then column.
    entries: Vec<(usize, usize, f64)>,
}

impl<const R: usize, const C: usize> Sparse<R, C> {
    /// The nonzero entries of `m`.
    fn new(m: &SMatrix<f64, R, C>) -> Self {
        let entries = (0..R)
            .flat_map(|i| (0..C).map(move |j| (i, j, m[(i, j)])))
            .filter(|&(_, _, a)| a != 0.0)
            .collect();
        Self { entries }
    }

    /// `M v`.
    #[inline]
    fn mul(&self, v: &SVector<f64, C>) -> SVector<f64, R> {
        let mut out = SVector::<f64, R>::zeros();
        for &(i, j, a) in &self.entries {
            out[i] += a * v[j];
        }
        out
    }
}

/// The linear model `ẋ = A x + B (u − u_hover)` about hover: gravity is
/// balanced by construction, so a controller outputs the same total thrust
/// on both plants. External forces enter as `f/m`, torques as `τ/I`, wind
/// through the drag terms `A_drag·w/m`.
///
/// A and B are sparse (about one entry per row about hover), so the
/// products run over their nonzero entries only, found once when the plant
/// is built.
#[derive(Debug, Clone)]
pub struct LinearPlant {
    model: LinearModel,
    a: Sparse<12, 12>,
    b: Sparse<12, 4>,
    u_hover: Input,
    /// For the external terms.
    body: RigidBody,
}

impl LinearPlant {
    /// The hover linearization at heading `psi0`.
    pub fn new(params: QuadParams, psi0: f64) -> Self {
        let model = hover_linearization(&params, psi0);
        Self {
            a: Sparse::new(&model.a),
            b: Sparse::new(&model.b),
            model,
            u_hover: Input::new(params.hover_thrust(), 0.0, 0.0, 0.0),
            body: RigidBody::new(&params),
        }
    }

    /// The model behind the plant.
    pub fn model(&self) -> &LinearModel {
        &self.model
    }
}

impl Plant for LinearPlant {
    #[inline(always)]
    fn embed(&self, x: &StateVec) -> StateVec {
        *x
    }

    #[inline(always)]
    fn view(&self, s: &StateVec) -> StateVec {
        *s
    }

    #[inline(always)]
    fn derivative(&self, x: &StateVec, u: &Input, _omega_r: f64, ext: &External) -> StateVec {
        let mut d = self.a.mul(x) + self.b.mul(&(u - self.u_hover));
        let (accel, angular) = self.body.external_accelerations(ext);
        for (k, v) in [idx::VX, idx::VY, idx::VZ].into_iter().enumerate() {
            d[v] += accel[k];
        }
        for (k, w) in [idx::P, idx::Q, idx::R].into_iter().enumerate() {
            d[w] += angular[k];
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_products_match_the_dense_ones_to_the_bit() {
        let params = QuadParams::default();
        for psi0 in [0.0, 0.3, -2.0] {
            let plant = LinearPlant::new(params, psi0);
            let m = plant.model();
            let x = StateVec::from_fn(|i, _| (i as f64 * 0.37 - 1.3).sin() * 3.0);
            let u = Input::new(11.0, -0.02, 0.015, 0.004);
            let du = u - plant.u_hover;
            assert_eq!(plant.a.mul(&x), m.a * x);
            assert_eq!(plant.b.mul(&du), m.b * du);
            let dense = m.a * x + m.b * du;
            assert_eq!(plant.derivative(&x, &u, 0.0, &External::default()), dense);
        }
    }
}
