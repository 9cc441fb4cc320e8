//! The small-signal model of a controller about hover, taken from the code
//! that flies it.
//!
//! About hover (state and reference zero, ψ = 0) with no output limit, tilt
//! limit or anti-windup active, a controller is affine: at its control
//! period T it is the discrete state-space system
//!
//! ```text
//! ξ[k+1] = A ξ[k] + B y[k],      u[k] − u₀ = C ξ[k] + D y[k]
//! ```
//!
//! with `y` the measured state (eq. 13 order), `ξ` the internal state of
//! [`Controller::internal_state`] and `u₀` the hover wrench. [`probe`]
//! finds `A, B, C, D` by calling [`Controller::update`] itself with each
//! state and measurement moved by ±[`PROBE_STEP`] (central differences):
//! for an affine map that is exact up to rounding, about `ε·|u|/h ≈ 1e-12`,
//! and nothing of the controller's equations is written twice. The step is
//! small enough that no limit of the shipped controllers engages (their
//! smallest is the PID cascade's 30° tilt limit, reached only by position
//! errors of metres).

use nalgebra::DMatrix;

use crate::model::{Input, StateVec};
use crate::sim::Controller;

/// The probe's step on each state and measurement (SI units of each).
pub const PROBE_STEP: f64 = 1e-3;

/// A controller's discrete small-signal model at its control period.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearController {
    /// The control period T (s).
    pub period: f64,
    /// State transition (n × n).
    pub a: DMatrix<f64>,
    /// Measurement to state (n × 12).
    pub b: DMatrix<f64>,
    /// State to wrench (4 × n).
    pub c: DMatrix<f64>,
    /// Measurement to wrench (4 × 12); `−K` for state feedback `u = u₀ − K x`.
    pub d: DMatrix<f64>,
}

impl LinearController {
    /// A static controller `u − u₀ = D y` (no internal state).
    pub fn static_gain(d: DMatrix<f64>, period: f64) -> Self {
        Self {
            period,
            a: DMatrix::zeros(0, 0),
            b: DMatrix::zeros(0, d.ncols()),
            c: DMatrix::zeros(d.nrows(), 0),
            d,
        }
    }

    /// Number of internal states.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// Whether the model feeds anything back (a nonzero `D` or `C`).
    pub fn has_feedback(&self) -> bool {
        self.d.iter().chain(self.c.iter()).any(|v| *v != 0.0)
    }

    /// The controller on a plant whose state `x` it sees through `y = C x`
    /// (`B → B C`, `D → D C`): e.g. the 12 rigid-body states of a plant
    /// that also carries motor-lag states.
    pub fn measuring(&self, c: &DMatrix<f64>) -> Self {
        Self {
            b: &self.b * c,
            d: &self.d * c,
            ..self.clone()
        }
    }

    /// The controller whose measurement arrives `steps` updates late: the
    /// delay line `z₁[k+1] = y[k]`, `z_{i+1}[k+1] = z_i[k]` comes first in
    /// its state and the controller reads `z_steps`,
    ///
    /// ```text
    /// A' = [S 0; B E A],  B' = [I; 0; …; 0],  C' = [D E  C],  D' = 0,
    /// ```
    ///
    /// `S` the shift of the line, `E` the selection of its last slot.
    /// `steps = 0` is the controller itself.
    pub fn delayed(&self, steps: usize) -> Self {
        if steps == 0 {
            return self.clone();
        }
        let (n, ny, nu) = (self.states(), self.b.ncols(), self.d.nrows());
        let line = steps * ny;
        let last = line - ny;
        let mut a = DMatrix::zeros(line + n, line + n);
        for i in 1..steps {
            a.view_mut((i * ny, (i - 1) * ny), (ny, ny))
                .fill_with_identity();
        }
        a.view_mut((line, last), (n, ny)).copy_from(&self.b);
        a.view_mut((line, line), (n, n)).copy_from(&self.a);
        let mut b = DMatrix::zeros(line + n, ny);
        b.view_mut((0, 0), (ny, ny)).fill_with_identity();
        let mut c = DMatrix::zeros(nu, line + n);
        c.view_mut((0, last), (nu, ny)).copy_from(&self.d);
        c.view_mut((0, line), (nu, n)).copy_from(&self.c);
        Self {
            period: self.period,
            a,
            b,
            c,
            d: DMatrix::zeros(nu, ny),
        }
    }
}

/// One update from internal state `xi` and measurement `y`, reference zero:
/// the wrench and the next internal state.
fn step(c: &mut dyn Controller, xi: &[f64], y: &StateVec) -> (Input, Vec<f64>) {
    c.set_internal_state(xi);
    let u = c.update(0.0, y, &StateVec::zeros());
    let next = c.internal_state().unwrap_or_default();
    (u, next)
}

/// The model of `controller` at its control period `period` about hover,
/// by central differences on its own `update` (see the module docs). The
/// controller is reset afterwards. `None` when it has no time-invariant
/// model ([`Controller::internal_state`] is `None`) or the probe produced a
/// non-finite number.
pub fn probe(controller: &mut dyn Controller, period: f64) -> Option<LinearController> {
    let n = controller.internal_state()?.len();
    let h = PROBE_STEP;
    let zero_xi = vec![0.0; n];
    let y0 = StateVec::zeros();
    let mut a = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(4, n);
    for j in 0..n {
        let mut plus = zero_xi.clone();
        plus[j] = h;
        let mut minus = zero_xi.clone();
        minus[j] = -h;
        let (up, np) = step(controller, &plus, &y0);
        let (um, nm) = step(controller, &minus, &y0);
        for i in 0..4 {
            c[(i, j)] = (up[i] - um[i]) / (2.0 * h);
        }
        for i in 0..n {
            a[(i, j)] = (np[i] - nm[i]) / (2.0 * h);
        }
    }
    let mut b = DMatrix::zeros(n, 12);
    let mut d = DMatrix::zeros(4, 12);
    for j in 0..12 {
        let mut yp = y0;
        yp[j] = h;
        let mut ym = y0;
        ym[j] = -h;
        let (up, np) = step(controller, &zero_xi, &yp);
        let (um, nm) = step(controller, &zero_xi, &ym);
        for i in 0..4 {
            d[(i, j)] = (up[i] - um[i]) / (2.0 * h);
        }
        for i in 0..n {
            b[(i, j)] = (np[i] - nm[i]) / (2.0 * h);
        }
    }
    controller.reset();
    let finite = [&a, &b, &c, &d]
        .iter()
        .all(|m| m.iter().all(|v| v.is_finite()));
    finite.then_some(LinearController { period, a, b, c, d })
}
