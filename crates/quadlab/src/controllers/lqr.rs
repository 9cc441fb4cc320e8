//! Linear-quadratic regulator on the hover linearization.
//!
//! Design (python-control conventions, `u = −K x`):
//! - continuous: `K = R⁻¹ Bᵀ P` with P from the CARE
//!   `AᵀP + PA − PBR⁻¹BᵀP + Q = 0` (paper eqs. 22–23);
//! - discrete at the control period T: `K = (R + BdᵀPBd)⁻¹ BdᵀPAd` with P
//!   from the DARE on the zero-order-hold model `(Ad, Bd)`.
//!
//! Control law:
//! - `tracking` (default): `U = U_hover − K (x − x_ref)`, with the yaw error
//!   wrapped; it reaches any constant setpoint of x, y, z, ψ;
//! - `paper_injection` (`docs/CONVENTIONS.md`, ambiguity 3): `U = U_hover + r − K x`
//!   with `r = [z_ref, 0, 0, ψ_ref]` added straight to the inputs, as the
//!   paper's Simulink diagram (Fig. 3) suggests; z settles at
//!   `z_ref / K(u1, z)` (0.45/1.3077 ≈ 0.344 in case 1).
//!
//! The paper's weights are eqs. (25)–(26); Q's printed diagonal can be read
//! in the eq. (13) state order or in the order of the paper's A matrix
//! `[x y z ẋ ẏ ż φ θ ψ p q r]` (ambiguity 2). Only the latter reproduces the
//! printed K (e.g. `K(u1, z) = √1.71`).

use nalgebra::{DMatrix, SMatrix};
use serde::{Deserialize, Serialize};

use super::cascade::wrap_angle;
use super::linear::LinearController;
use super::registry::{ControlError, ControllerKind, DesignContext};
use crate::linalg::{LinalgError, RiccatiSolution, solve_care, solve_dare, zoh_discretize};
use crate::model::state::idx;
use crate::model::{Input, QuadParams, StateVec, hover_linearization};
use crate::sim::Controller;
use crate::validate::{FieldError, non_negative, positive};

/// The 4×12 gain matrix.
pub type Gain = SMatrix<f64, 4, 12>;

/// Paper eq. (25)'s printed diagonal.
pub const PAPER_Q_DIAG: [f64; 12] = [
    500.0, 200.0, 1.71, 500.0, 200.0, 3.0, 10.0, 10.0, 10.0, 0.25, 10.0, 1.0,
];
/// Paper eq. (26).
pub const PAPER_R_DIAG: [f64; 4] = [1.0, 1e-3, 1e-3, 1e-3];

/// How the printed Q diagonal maps to states (ambiguity 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QOrder {
    /// The order of the paper's A matrix, `[x y z ẋ ẏ ż φ θ ψ p q r]`: reproduces eq. (27).
    PaperA,
    /// The eq. (13) state order `[x y z φ θ ψ ẋ ẏ ż p q r]`.
    Eq13,
}

/// Continuous (CARE) or discrete (DARE at the control period) design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LqrDesign {
    /// CARE, as the paper.
    Continuous,
    /// DARE on the ZOH model at the control period (DLQR).
    Discrete,
}

/// How the reference enters (ambiguity 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceLaw {
    /// `U = U_hover − K (x − x_ref)`.
    Tracking,
    /// `U = U_hover + [z_ref, 0, 0, ψ_ref] − K x` (paper-faithful).
    PaperInjection,
}

/// LQR options of a scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LqrOptions {
    /// The Q diagonal as written (default: eq. 25).
    pub q_diag: [f64; 12],
    /// How `q_diag` maps to states.
    pub q_order: QOrder,
    /// The R diagonal (default: eq. 26).
    pub r_diag: [f64; 4],
    /// Continuous or discrete design.
    pub design: LqrDesign,
    /// Reference law.
    pub law: ReferenceLaw,
}

impl Default for LqrOptions {
    fn default() -> Self {
        Self {
            q_diag: PAPER_Q_DIAG,
            q_order: QOrder::PaperA,
            r_diag: PAPER_R_DIAG,
            design: LqrDesign::Continuous,
            law: ReferenceLaw::Tracking,
        }
    }
}

/// State indices (eq. 13) of the paper's A-matrix order `[x y z ẋ ẏ ż φ θ ψ p q r]`.
const PAPER_A_ORDER: [usize; 12] = [
    idx::X,
    idx::Y,
    idx::Z,
    idx::VX,
    idx::VY,
    idx::VZ,
    idx::PHI,
    idx::THETA,
    idx::PSI,
    idx::P,
    idx::Q,
    idx::R,
];

impl LqrOptions {
    /// Checks the weights (`prefix` names the fields).
    pub fn validate(&self, prefix: &str) -> Result<(), FieldError> {
        for (i, q) in self.q_diag.iter().enumerate() {
            non_negative(&format!("{prefix}q_diag[{i}]"), *q)?;
        }
        for (i, r) in self.r_diag.iter().enumerate() {
            positive(&format!("{prefix}r_diag[{i}]"), *r)?;
        }
        Ok(())
    }

    /// Q in the eq. (13) state order.
    pub fn q_matrix(&self) -> SMatrix<f64, 12, 12> {
        let mut q = SMatrix::<f64, 12, 12>::zeros();
        for (k, w) in self.q_diag.iter().enumerate() {
            let i = match self.q_order {
                QOrder::PaperA => PAPER_A_ORDER[k],
                QOrder::Eq13 => k,
            };
            q[(i, i)] = *w;
        }
        q
    }

    /// R.
    pub fn r_matrix(&self) -> SMatrix<f64, 4, 4> {
        SMatrix::<f64, 4, 4>::from_diagonal(&self.r_diag.into())
    }
}

impl ControllerKind for LqrOptions {
    const KIND: &'static str = "lqr";

    fn aliases() -> Vec<(&'static str, Self)> {
        vec![(
            "dlqr",
            Self {
                design: LqrDesign::Discrete,
                ..Self::default()
            },
        )]
    }

    fn name(&self) -> &'static str {
        match self.design {
            LqrDesign::Continuous => "lqr",
            LqrDesign::Discrete => "dlqr",
        }
    }

    fn validate(&self, prefix: &str, _control_period: f64) -> Result<(), FieldError> {
        LqrOptions::validate(self, prefix)
    }

    fn build(&self, ctx: &DesignContext) -> Result<Box<dyn Controller>, ControlError> {
        let d = design(&ctx.params, self, ctx.control_period)?;
        Ok(Box::new(Lqr::new(&ctx.params, d.k, self.law)))
    }

    /// `u − u₀ = −K y` exactly (both reference laws), with K designed for
    /// `ctx` whatever `period` it runs at.
    fn linear_model(
        &self,
        ctx: &DesignContext,
        period: f64,
    ) -> Result<Option<LinearController>, ControlError> {
        let d = design(&ctx.params, self, ctx.control_period)?;
        let k = DMatrix::from_column_slice(4, 12, d.k.as_slice());
        Ok(Some(LinearController::static_gain(-k, period)))
    }
}

/// A designed gain with its Riccati solution.
#[derive(Debug, Clone)]
pub struct LqrDesignResult {
    /// The gain.
    pub k: Gain,
    /// The Riccati solution and residual.
    pub solution: RiccatiSolution,
}

/// Designs K for nominal `params` about hover (ψ0 = 0); `period` is used by
/// the discrete design.
pub fn design(
    params: &QuadParams,
    opts: &LqrOptions,
    period: f64,
) -> Result<LqrDesignResult, LinalgError> {
    let lin = hover_linearization(params, 0.0);
    let a = DMatrix::from_column_slice(12, 12, lin.a.as_slice());
    let b = DMatrix::from_column_slice(12, 4, lin.b.as_slice());
    let q = DMatrix::from_column_slice(12, 12, opts.q_matrix().as_slice());
    let r = DMatrix::from_column_slice(4, 4, opts.r_matrix().as_slice());
    let solution = match opts.design {
        LqrDesign::Continuous => solve_care(&a, &b, &q, &r, None)?,
        LqrDesign::Discrete => {
            let (ad, bd) = zoh_discretize(&a, &b, period)?;
            solve_dare(&ad, &bd, &q, &r, None)?
        }
    };
    let k = Gain::from_column_slice(solution.k.as_slice());
    Ok(LqrDesignResult { k, solution })
}

/// The paper's printed gain, eq. (27), mapped from its A-matrix order to
/// eq. (13) order (entries ×10 as printed). For the side-by-side table.
pub fn paper_printed_gain() -> Gain {
    // Rows u1..u4; columns in the paper's order [x y z ẋ ẏ ż φ θ ψ p q r].
    let printed: [[f64; 12]; 4] = [
        [0.0, 0.0, 0.13, 0.0, 0.0, 0.29, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [
            0.0, -44.7, 0.0, 0.0, -84.8, 0.0, 12.6, 0.0, 0.0, 1.6, 0.0, 0.0,
        ],
        [
            70.7, 0.0, 0.0, 151.6, 0.0, 0.0, 0.0, 27.5, 0.0, 0.0, 10.0, 0.0,
        ],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 3.2],
    ];
    let mut k = Gain::zeros();
    for (row, vals) in printed.iter().enumerate() {
        for (col, v) in vals.iter().enumerate() {
            k[(row, PAPER_A_ORDER[col])] = 10.0 * v;
        }
    }
    k
}

/// The LQR controller.
#[derive(Debug, Clone)]
pub struct Lqr {
    k: Gain,
    u_hover: Input,
    law: ReferenceLaw,
}

impl Lqr {
    /// A controller with gain `k` and reference law `law`.
    pub fn new(params: &QuadParams, k: Gain, law: ReferenceLaw) -> Self {
        Self {
            k,
            u_hover: Input::new(params.hover_thrust(), 0.0, 0.0, 0.0),
            law,
        }
    }

    /// The gain.
    pub fn gain(&self) -> &Gain {
        &self.k
    }
}

impl Controller for Lqr {
    #[inline]
    fn update(&mut self, _t: f64, x: &StateVec, r: &StateVec) -> Input {
        match self.law {
            ReferenceLaw::Tracking => {
                let mut e = x - r;
                e[idx::PSI] = wrap_angle(e[idx::PSI]);
                self.u_hover - self.k * e
            }
            ReferenceLaw::PaperInjection => {
                let inj = Input::new(r[idx::Z], 0.0, 0.0, r[idx::PSI]);
                self.u_hover + inj - self.k * x
            }
        }
    }

    fn reset(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn q_orders_place_weights_differently() {
        let a = LqrOptions::default();
        let q = a.q_matrix();
        assert_eq!(q[(idx::VZ, idx::VZ)], 3.0);
        assert_eq!(q[(idx::PSI, idx::PSI)], 10.0);
        let b = LqrOptions {
            q_order: QOrder::Eq13,
            ..Default::default()
        };
        let q = b.q_matrix();
        assert_eq!(q[(idx::PSI, idx::PSI)], 3.0);
        assert_eq!(q[(idx::VX, idx::VX)], 10.0);
    }

    #[test]
    fn printed_gain_mapping() {
        let k = paper_printed_gain();
        assert!((k[(0, idx::Z)] - 1.3).abs() < 1e-12);
        assert!((k[(0, idx::VZ)] - 2.9).abs() < 1e-12);
        assert!((k[(3, idx::PSI)] - 100.0).abs() < 1e-12);
        assert!((k[(2, idx::VX)] - 1516.0).abs() < 1e-9);
    }

    #[test]
    fn validation_names_the_weight() {
        let mut o = LqrOptions::default();
        o.r_diag[2] = 0.0;
        assert_eq!(
            o.validate("controller.").unwrap_err().field,
            "controller.r_diag[2]"
        );
    }
}
