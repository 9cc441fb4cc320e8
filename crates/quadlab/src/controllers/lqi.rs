//! LQI: the LQR of [`super::lqr`] with integral action on the x, y, z and ψ
//! tracking errors, optionally designed for the motor lag and the sensor
//! delay of the vehicle that is actually flown.
//!
//! ```toml
//! [controller]
//! kind = "lqi"
//! q_diag = [500, 200, 1.71, 10, 10, 10, 500, 200, 3, 0.25, 10, 1]  # eq. (13) order
//! q_int = [100, 40, 20, 2]          # ∫e_x, ∫e_y, ∫e_z, ∫e_ψ
//! r_diag = [1, 1e-3, 1e-3, 1e-3]
//! design = "discrete"               # DARE at the control period (default) or "continuous"
//! motor_time_constant = 0.03        # design-model motor lag τ_m (s), 0 = none
//! sensor_delay = 0.0                # design-model measurement delay (s), discrete only
//! anti_windup = true
//! ```
//!
//! # Design model
//!
//! With `e = x − x_ref` (ψ error wrapped) and `E` the 4×12 selection of
//! x, y, z, ψ, the integrator states are `ξ = ∫E e`. The design state is
//! `z = [p; ξ; c]`:
//!
//! - `p` is the hover linearization `ẋ = A x + B w` (A, B of
//!   [`crate::model::hover_linearization`]) with, when `τ_m > 0`, the four
//!   applied-wrench states `ẇ = (u − w)/τ_m`. The motors lag in rotor
//!   speed ω (`model/actuator.rs`); about hover the rotor thrusts
//!   `Kf ω_i²` follow their commands with the same first-order lag, and the
//!   wrench is a fixed invertible linear map (the mixer) of the four rotor
//!   thrusts, so the four wrench states are the four rotor-thrust states in
//!   other coordinates.
//! - `ξ`: continuous design `ξ̇ = E e`; discrete design forward Euler,
//!   `ξ[k+1] = ξ[k] + T·E e[k]` (the controller implements exactly this sum).
//! - `c = [u[k−d], …, u[k−1]]`: with a measurement delay of `d` control
//!   periods the controller sees `y[k] = p[k−d]`, so the design state is the
//!   delayed plant state and the `d` commands issued since (discrete only):
//!   `p[k+1−d] = Φ p[k−d] + Γ u[k−d]`, `c` a shift register fed by `u[k]`.
//!
//! Discrete: `(Φ, Γ)` is the zero-order hold of the continuous `p` model at
//! the control period T; the augmented pair
//!
//! ```text
//!       ⎡ Φ    0   Γ 0 … 0 ⎤        ⎡0⎤
//!       ⎢ T·E  I   0 0 … 0 ⎥        ⎢0⎥
//! A_z = ⎢ 0    0   0 I … 0 ⎥  B_z = ⎢⋮⎥   (d = 0: A_z = [Φ 0; T·E I], B_z = [Γ; 0])
//!       ⎢ ⋮            ⋱ I ⎥        ⎢0⎥
//!       ⎣ 0    0   0 0 … 0 ⎦        ⎣I⎦
//! ```
//!
//! with `Q_z = diag(Q, 0_w, Q_ξ, 0_c)` and R gives `K = (R + B_zᵀPB_z)⁻¹B_zᵀPA_z`
//! from the DARE (python-control `dlqr` on the same matrices:
//! `tests/lqi_golden.rs`). Continuous: the CARE on `A_z = [A_p 0; E 0]`,
//! `B_z = [B_p; 0]`, `K = R⁻¹B_zᵀP`.
//!
//! # Control law
//!
//! `u[k] = U_hover − K z[k]`, where the controller knows `ξ` (its own sum),
//! `c` (its own past commands) and estimates `w` by running the known lag
//! model on its own past commands, `ŵ[k+1] = a ŵ[k] + (1 − a) ū[k−d]`,
//! `a = e^{−T/τ_m}` (the zero-order hold of `ẇ = (u − w)/τ_m`; it is the
//! `w` of the delayed plant state, so it is fed with the command `d`
//! periods old). `ū` is the command as the nominal mixer can allocate it
//! within the nominal rotor limits ([`Mixer::allocate`]), i.e. what the
//! rotors are actually asked for.
//!
//! **Anti-windup** (`anti_windup = true`): conditional integration — the
//! integrators hold while the nominal mixer has to clamp the command
//! (`Allocation::clamped` of the command against `[ω_min, ω_max]` of the
//! design parameters), so they do not wind up while the rotors cannot
//! deliver what is asked. The controller does not see the plant's
//! actuator; it assumes the nominal vehicle's rotor limits.
//!
//! **Bumpless start:** the integrators start at zero. The engine settles the
//! rotors at the first command ([`crate::sim::Simulation`]), so the lag
//! estimate and the command register start at that command too: the first
//! command solves `u₀ − U_hover = −(K_x e₀ + (K_w + Σ K_c,i)(u₀ − U_hover))`,
//! i.e. `u₀ − U_hover = −(I + K_w + Σ K_c,i)⁻¹ K_x e₀`, and no estimator
//! transient follows.

use std::collections::VecDeque;

use nalgebra::{DMatrix, SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::cascade::wrap_angle;
use super::lqr::{LqrDesign, PAPER_Q_DIAG, PAPER_R_DIAG};
use super::linear::{LinearController, probe};
use super::registry::{ControlError, ControllerKind, DesignContext};
use crate::linalg::{LinalgError, RiccatiSolution, solve_care, solve_dare, zoh_discretize};
use crate::model::state::idx;
use crate::model::{Input, Mixer, QuadParams, StateVec, hover_linearization};
use crate::sim::Controller;
use crate::validate::{FieldError, non_negative, positive};

/// The tracked channels with an integrator, in `ξ` order.
pub const INTEGRATED: [usize; 4] = [idx::X, idx::Y, idx::Z, idx::PSI];

/// The default state weights: the paper's eq. (25) read in the order of
/// its A matrix (as [`super::lqr::QOrder::PaperA`]), written in eq. (13)
/// order.
pub const DEFAULT_Q_DIAG: [f64; 12] = [
    PAPER_Q_DIAG[0],
    PAPER_Q_DIAG[1],
    PAPER_Q_DIAG[2],
    PAPER_Q_DIAG[6],
    PAPER_Q_DIAG[7],
    PAPER_Q_DIAG[8],
    PAPER_Q_DIAG[3],
    PAPER_Q_DIAG[4],
    PAPER_Q_DIAG[5],
    PAPER_Q_DIAG[9],
    PAPER_Q_DIAG[10],
    PAPER_Q_DIAG[11],
];

/// The default integrator weights (∫e_x, ∫e_y, ∫e_z, ∫e_ψ).
pub const DEFAULT_Q_INT: [f64; 4] = [100.0, 40.0, 4.0, 4.0];

/// LQI options of a scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LqiOptions {
    /// State weights in eq. (13) order.
    pub q_diag: [f64; 12],
    /// Integrator weights on ∫e_x, ∫e_y, ∫e_z, ∫e_ψ.
    pub q_int: [f64; 4],
    /// Input weights (F, τφ, τθ, τψ).
    pub r_diag: [f64; 4],
    /// CARE or DARE at the control period (default discrete).
    pub design: LqrDesign,
    /// Motor time constant τ_m (s) of the design model; 0 leaves the lag out.
    pub motor_time_constant: f64,
    /// Measurement delay (s) of the design model, a whole number of control
    /// periods; discrete design only.
    pub sensor_delay: f64,
    /// Hold the integrators while the nominal mixer clamps the command.
    pub anti_windup: bool,
}

impl Default for LqiOptions {
    fn default() -> Self {
        Self {
            q_diag: DEFAULT_Q_DIAG,
            q_int: DEFAULT_Q_INT,
            r_diag: PAPER_R_DIAG,
            design: LqrDesign::Discrete,
            motor_time_constant: 0.0,
            sensor_delay: 0.0,
            anti_windup: true,
        }
    }
}

impl LqiOptions {
    /// The delay in control periods (rounded; validation checks it is whole).
    pub fn delay_steps(&self, period: f64) -> usize {
        if self.sensor_delay == 0.0 {
            0
        } else {
            (self.sensor_delay / period).round() as usize
        }
    }

    /// Whether the design model has the motor lag states.
    pub fn has_lag(&self) -> bool {
        self.motor_time_constant > 0.0
    }
}

impl ControllerKind for LqiOptions {
    const KIND: &'static str = "lqi";

    fn validate(&self, prefix: &str, control_period: f64) -> Result<(), FieldError> {
        for (i, q) in self.q_diag.iter().enumerate() {
            non_negative(&format!("{prefix}q_diag[{i}]"), *q)?;
        }
        for (i, q) in self.q_int.iter().enumerate() {
            // An unweighted integrator is a pole at z = 1 the cost never
            // sees: (A, Q^½) is not detectable and the Riccati equation has
            // no stabilizing solution.
            if !(q.is_finite() && *q > 0.0) {
                return Err(FieldError::new(
                    format!("{prefix}q_int[{i}]"),
                    q,
                    "must be a finite number > 0 (an unweighted integrator is undetectable: \
                     the Riccati equation has no stabilizing solution; for no integral action \
                     use kind = \"lqr\")",
                ));
            }
        }
        for (i, r) in self.r_diag.iter().enumerate() {
            positive(&format!("{prefix}r_diag[{i}]"), *r)?;
        }
        non_negative(
            &format!("{prefix}motor_time_constant"),
            self.motor_time_constant,
        )?;
        let field = format!("{prefix}sensor_delay");
        non_negative(&field, self.sensor_delay)?;
        if self.sensor_delay > 0.0 {
            if self.design == LqrDesign::Continuous {
                return Err(FieldError::new(
                    field,
                    self.sensor_delay,
                    "delay states need the discrete design (design = \"discrete\")",
                ));
            }
            let n = self.sensor_delay / control_period;
            if (n - n.round()).abs() > 1e-9 * n.max(1.0) {
                return Err(FieldError::new(
                    field,
                    self.sensor_delay,
                    format!("must be a whole multiple of the control period {control_period} s"),
                ));
            }
        }
        Ok(())
    }

    fn build(&self, ctx: &DesignContext) -> Result<Box<dyn Controller>, ControlError> {
        self.validate("controller.", ctx.control_period)?;
        let d = design(&ctx.params, self, ctx.control_period)?;
        Ok(Box::new(Lqi::new(&ctx.params, self, &d, ctx.control_period)?))
    }

    /// The design fixed at `ctx.control_period`, the controller (integrator
    /// step, lag estimate) run at `period`, probed ([`probe`]).
    fn linear_model(
        &self,
        ctx: &DesignContext,
        period: f64,
    ) -> Result<Option<LinearController>, ControlError> {
        let d = design(&ctx.params, self, ctx.control_period)?;
        let mut c = Lqi::new(&ctx.params, self, &d, period)?;
        let model = probe(&mut c, period)
            .ok_or_else(|| ControlError::NotLinear("the LQI probe was not finite".into()))?;
        Ok(Some(model))
    }
}

/// The augmented design model `(A_z, B_z, Q_z, R)` of the module docs:
/// continuous for [`LqrDesign::Continuous`], discrete at `period` otherwise.
///
/// # Errors
/// The discretization failed (non-finite parameters).
pub fn augmented_model(
    params: &QuadParams,
    opts: &LqiOptions,
    period: f64,
) -> Result<AugmentedModel, LinalgError> {
    let lin = hover_linearization(params, 0.0);
    let lag = opts.has_lag();
    let np = if lag { 16 } else { 12 };
    let mut ap = DMatrix::zeros(np, np);
    let mut bp = DMatrix::zeros(np, 4);
    ap.view_mut((0, 0), (12, 12))
        .copy_from(&DMatrix::from_column_slice(12, 12, lin.a.as_slice()));
    let b = DMatrix::from_column_slice(12, 4, lin.b.as_slice());
    if lag {
        let tau = opts.motor_time_constant;
        ap.view_mut((0, 12), (12, 4)).copy_from(&b);
        for i in 0..4 {
            ap[(12 + i, 12 + i)] = -1.0 / tau;
            bp[(12 + i, i)] = 1.0 / tau;
        }
    } else {
        bp.copy_from(&b);
    }
    let mut e = DMatrix::zeros(4, np);
    for (row, col) in INTEGRATED.iter().enumerate() {
        e[(row, *col)] = 1.0;
    }
    let continuous = opts.design == LqrDesign::Continuous;
    let d = if continuous {
        0
    } else {
        opts.delay_steps(period)
    };
    let n = np + 4 + 4 * d;
    let mut a = DMatrix::zeros(n, n);
    let mut bz = DMatrix::zeros(n, 4);
    if continuous {
        a.view_mut((0, 0), (np, np)).copy_from(&ap);
        a.view_mut((np, 0), (4, np)).copy_from(&e);
        bz.view_mut((0, 0), (np, 4)).copy_from(&bp);
    } else {
        let (phi, gamma) = zoh_discretize(&ap, &bp, period)?;
        a.view_mut((0, 0), (np, np)).copy_from(&phi);
        a.view_mut((np, 0), (4, np)).copy_from(&(e * period));
        for i in 0..4 {
            a[(np + i, np + i)] = 1.0;
        }
        if d == 0 {
            bz.view_mut((0, 0), (np, 4)).copy_from(&gamma);
        } else {
            let c0 = np + 4;
            a.view_mut((0, c0), (np, 4)).copy_from(&gamma);
            for j in 0..d - 1 {
                for i in 0..4 {
                    a[(c0 + 4 * j + i, c0 + 4 * (j + 1) + i)] = 1.0;
                }
            }
            for i in 0..4 {
                bz[(c0 + 4 * (d - 1) + i, i)] = 1.0;
            }
        }
    }
    let mut q = DMatrix::zeros(n, n);
    for (i, w) in opts.q_diag.iter().enumerate() {
        q[(i, i)] = *w;
    }
    for (i, w) in opts.q_int.iter().enumerate() {
        q[(np + i, np + i)] = *w;
    }
    let r = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&opts.r_diag));
    Ok(AugmentedModel {
        a,
        b: bz,
        q,
        r,
        lag,
        delay: d,
    })
}

/// The augmented design model (module docs), state order `[x; w; ξ; c]`.
#[derive(Debug, Clone, PartialEq)]
pub struct AugmentedModel {
    /// `A_z`.
    pub a: DMatrix<f64>,
    /// `B_z`.
    pub b: DMatrix<f64>,
    /// `Q_z`.
    pub q: DMatrix<f64>,
    /// `R`.
    pub r: DMatrix<f64>,
    /// Whether the four wrench (rotor-thrust) lag states are included.
    pub lag: bool,
    /// Delay in control periods (number of 4-blocks of `c`).
    pub delay: usize,
}

/// The designed LQI gain, split by state block.
#[derive(Debug, Clone)]
pub struct LqiDesign {
    /// The whole gain `K` (4 × n, state order `[x; w; ξ; c]`).
    pub k: DMatrix<f64>,
    /// The Riccati solution.
    pub solution: RiccatiSolution,
    /// The model it was designed on.
    pub model: AugmentedModel,
}

/// Designs the LQI for nominal `params` about hover; `period` is the
/// control period of the discrete design.
///
/// # Errors
/// The Riccati equation has no stabilizing solution, or the discretization failed.
pub fn design(
    params: &QuadParams,
    opts: &LqiOptions,
    period: f64,
) -> Result<LqiDesign, LinalgError> {
    let model = augmented_model(params, opts, period)?;
    let solution = match opts.design {
        LqrDesign::Continuous => solve_care(&model.a, &model.b, &model.q, &model.r, None)?,
        LqrDesign::Discrete => solve_dare(&model.a, &model.b, &model.q, &model.r, None)?,
    };
    Ok(LqiDesign {
        k: solution.k.clone(),
        solution,
        model,
    })
}

type M4 = SMatrix<f64, 4, 4>;

/// The LQI controller (module docs).
#[derive(Debug, Clone)]
pub struct Lqi {
    kx: SMatrix<f64, 4, 12>,
    kw: M4,
    ki: M4,
    /// Gains on the command register, oldest command first.
    kc: Vec<M4>,
    /// `(I + K_w + Σ K_c,i)⁻¹`, for the bumpless first command.
    start: M4,
    u_hover: Input,
    period: f64,
    /// `e^{−T/τ_m}`, `None` without the lag states.
    lag: Option<f64>,
    mixer: Mixer,
    limits: (f64, f64),
    anti_windup: bool,
    xi: SVector<f64, 4>,
    w_hat: Input,
    /// `u[k−d] … u[k−1]` as deviations from hover, oldest first.
    register: VecDeque<Input>,
    started: bool,
}

impl Lqi {
    /// The controller of design `d` (made from `opts`) for `params` at `period`.
    ///
    /// # Errors
    /// `I + K_w + Σ K_c,i` is singular (no consistent first command).
    pub fn new(
        params: &QuadParams,
        opts: &LqiOptions,
        d: &LqiDesign,
        period: f64,
    ) -> Result<Self, ControlError> {
        let k = &d.k;
        let np = if d.model.lag { 16 } else { 12 };
        let block = |c0: usize| M4::from_fn(|i, j| k[(i, c0 + j)]);
        let kx = SMatrix::<f64, 4, 12>::from_fn(|i, j| k[(i, j)]);
        let kw = if d.model.lag { block(12) } else { M4::zeros() };
        let ki = block(np);
        let kc: Vec<M4> = (0..d.model.delay).map(|j| block(np + 4 + 4 * j)).collect();
        let loop_sum = M4::identity() + kw + kc.iter().fold(M4::zeros(), |s, m| s + m);
        let start = loop_sum
            .try_inverse()
            .ok_or(ControlError::Design(LinalgError::Singular {
                equation: "LQI start",
                reason: "I + K_w + sum K_c has no inverse",
            }))?;
        let u_hover = Input::new(params.hover_thrust(), 0.0, 0.0, 0.0);
        Ok(Self {
            kx,
            kw,
            ki,
            register: VecDeque::from(vec![Input::zeros(); kc.len()]),
            kc,
            start,
            u_hover,
            period,
            lag: d
                .model
                .lag
                .then(|| (-period / opts.motor_time_constant).exp()),
            mixer: Mixer::new(params),
            limits: (params.omega_min, params.omega_max()),
            anti_windup: opts.anti_windup,
            xi: SVector::zeros(),
            w_hat: Input::zeros(),
            started: false,
        })
    }
}

impl Controller for Lqi {
    fn update(&mut self, _t: f64, x: &StateVec, r: &StateVec) -> Input {
        let mut e = x - r;
        e[idx::PSI] = wrap_angle(e[idx::PSI]);
        let feedback = self.kx * e + self.ki * self.xi;
        if !self.started {
            let du0 = -(self.start * feedback);
            self.w_hat = du0;
            self.register.iter_mut().for_each(|c| *c = du0);
            self.started = true;
        }
        let mut du = -(feedback + self.kw * self.w_hat);
        for (k, c) in self.kc.iter().zip(&self.register) {
            du -= k * c;
        }
        let u = self.u_hover + du;
        let alloc = self.mixer.allocate(&u, Some(self.limits));
        let applied = alloc.applied - self.u_hover;
        if !(self.anti_windup && alloc.clamped) {
            for (i, s) in INTEGRATED.iter().enumerate() {
                self.xi[i] += self.period * e[*s];
            }
        }
        let oldest = match self.register.pop_front() {
            Some(c) => {
                self.register.push_back(applied);
                c
            }
            None => applied,
        };
        if let Some(a) = self.lag {
            self.w_hat = self.w_hat * a + oldest * (1.0 - a);
        }
        u
    }

    fn reset(&mut self) {
        self.xi = SVector::zeros();
        self.w_hat = Input::zeros();
        self.register.iter_mut().for_each(|c| *c = Input::zeros());
        self.started = false;
    }

    /// `[ξ (4); ŵ − 0 (4, with the lag states); c (4d)]`, deviations from hover.
    fn internal_state(&self) -> Option<Vec<f64>> {
        let mut s: Vec<f64> = self.xi.iter().copied().collect();
        if self.lag.is_some() {
            s.extend(self.w_hat.iter());
        }
        for c in &self.register {
            s.extend(c.iter());
        }
        Some(s)
    }

    fn set_internal_state(&mut self, state: &[f64]) {
        let mut it = state.iter().copied();
        let mut next4 = || Input::from_fn(|_, _| it.next().unwrap_or(0.0));
        self.xi = next4();
        if self.lag.is_some() {
            self.w_hat = next4();
        }
        for c in self.register.iter_mut() {
            *c = next4();
        }
        self.started = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::loops::{LoopPath, spec_sampled_data_check};
    use crate::controllers::ControllerSpec;
    use crate::controllers::lqr::{LqrOptions, design as lqr_design};
    use crate::scenario::preset;
    use crate::sim::reference::ReferenceSignal;

    fn ctx(params: QuadParams, period: f64) -> DesignContext {
        DesignContext {
            params,
            control_period: period,
        }
    }

    /// Paper case 1 (linear plant, z step to 0.45 m) with a plant 30 % heavier
    /// than the design: a constant force disturbance of ΔF = 0.3·m·g. The LQR
    /// settles at the analytic sag `e_z = −ΔF/K(F, z)`; the LQI removes it.
    #[test]
    fn integral_action_removes_a_constant_disturbance_exactly() {
        let mut s = preset("paper-case1").unwrap_or_else(|| unreachable!());
        s.design_params = s.params;
        s.params.mass *= 1.3;
        s.sim.duration = 40.0;
        // 1 kHz plant steps, 500 Hz discrete designs: quick and exact enough.
        s.sim.dt = 1e-3;
        s.sim.control_period = 2e-3;
        let delta_f = 0.3 * s.design_params.mass * s.design_params.g;
        let z_ref = s.reference.at(s.sim.duration)[idx::Z];

        let dlqr = LqrOptions {
            design: LqrDesign::Discrete,
            ..LqrOptions::default()
        };
        s.controller = ControllerSpec::Lqr(dlqr.clone());
        let lqr = crate::flight::run(&s).unwrap();
        let kz = lqr_design(&s.design_params, &dlqr, s.sim.control_period)
            .unwrap()
            .k[(0, idx::Z)];
        let sag = lqr.trajectory.x.last().unwrap()[idx::Z] - z_ref;
        let want = -delta_f / kz;
        assert!(
            (sag - want).abs() < 1e-3 * want.abs(),
            "LQR sag {sag}, analytic {want}"
        );

        s.controller = ControllerSpec::Lqi(Box::default());
        let lqi = crate::flight::run(&s).unwrap();
        let err = lqi.trajectory.x.last().unwrap()[idx::Z] - z_ref;
        assert!(err.abs() < 1e-6, "LQI steady-state error {err}");
    }

    /// The probed small-signal model has one state per integrator, lag state
    /// and delayed command, and the sampled-data check of the loop each
    /// design expects (its motor lag and sensor delay) sees a stable loop at
    /// 500 Hz.
    #[test]
    fn internal_state_gives_the_sampled_data_check() {
        let params = QuadParams {
            drag: [0.3; 3],
            ..QuadParams::default()
        };
        for (tau, delay, states) in [(0.0, 0.0, 4), (0.03, 0.0, 8), (0.03, 0.004, 16)] {
            let spec = ControllerSpec::Lqi(Box::new(LqiOptions {
                motor_time_constant: tau,
                sensor_delay: delay,
                ..LqiOptions::default()
            }));
            let c = ctx(params, 0.002);
            let model = spec.linear_model(&c, 0.002).unwrap().unwrap();
            assert_eq!(model.states(), states);
            let path = LoopPath {
                sensor_delay_steps: (delay / 0.002_f64).round() as usize,
                motor_time_constant: tau,
            };
            let check = spec_sampled_data_check(&spec, &c, &params, path)
                .unwrap()
                .unwrap();
            assert!(check.stable, "tau {tau}, delay {delay}: {check:?}");
        }
    }

    /// A zero integrator weight is refused by name before the design fails.
    #[test]
    fn an_unweighted_integrator_is_refused_naming_the_field() {
        let o = LqiOptions {
            q_int: [100.0, 100.0, 0.0, 4.0],
            ..LqiOptions::default()
        };
        let e = o.validate("controller.", 0.002).unwrap_err();
        assert_eq!(e.field, "controller.q_int[2]");
        assert!(e.allowed.contains("> 0"), "{e}");
    }

    /// The probed model is the design: with no lag and no delay,
    /// `u − u₀ = −K_x y − K_ξ ξ` and `ξ[k+1] = ξ[k] + T E y`.
    #[test]
    fn the_probed_model_is_the_designed_gain() {
        let p = QuadParams::default();
        let o = LqiOptions::default();
        let d = design(&p, &o, 0.002).unwrap();
        let spec = ControllerSpec::Lqi(Box::new(o));
        let m = spec.linear_model(&ctx(p, 0.002), 0.002).unwrap().unwrap();
        let scale = d.k.amax();
        for (i, channel) in INTEGRATED.iter().enumerate() {
            for j in 0..12 {
                assert!((m.d[(i, j)] + d.k[(i, j)]).abs() < 1e-9 * scale);
            }
            for j in 0..4 {
                assert!((m.c[(i, j)] + d.k[(i, 12 + j)]).abs() < 1e-9 * scale);
                assert!((m.a[(i, j)] - f64::from(u8::from(i == j))).abs() < 1e-12);
            }
            assert!((m.b[(i, *channel)] - 0.002).abs() < 1e-12);
        }
    }

    /// Conditional integration: while the nominal mixer clamps the command the
    /// integrators hold; without anti-windup they integrate.
    #[test]
    fn integrators_hold_while_the_mixer_saturates() {
        let p = QuadParams::default();
        let mut r = StateVec::zeros();
        r[idx::Z] = 50.0;
        for (anti_windup, moved) in [(true, false), (false, true)] {
            let o = LqiOptions {
                anti_windup,
                ..LqiOptions::default()
            };
            let d = design(&p, &o, 0.002).unwrap();
            let mut c = Lqi::new(&p, &o, &d, 0.002).unwrap();
            let u = c.update(0.0, &StateVec::zeros(), &r);
            assert!(Mixer::new(&p).allocate(&u, Some((p.omega_min, p.omega_max()))).clamped);
            let xi = c.internal_state().unwrap();
            assert_eq!(xi[2] != 0.0, moved, "anti_windup {anti_windup}: {xi:?}");
        }
    }

    /// Bumpless start: the first command is the fixed point of the lag
    /// estimate and the command register, so both start at it.
    #[test]
    fn the_first_command_seeds_the_estimates() {
        let p = QuadParams::default();
        let o = LqiOptions {
            motor_time_constant: 0.03,
            sensor_delay: 0.004,
            anti_windup: false,
            ..LqiOptions::default()
        };
        let d = design(&p, &o, 0.002).unwrap();
        let mut c = Lqi::new(&p, &o, &d, 0.002).unwrap();
        let mut x = StateVec::zeros();
        x[idx::Z] = -0.1;
        let du = c.update(0.0, &x, &StateVec::zeros()) - Input::new(p.hover_thrust(), 0.0, 0.0, 0.0);
        let s = c.internal_state().unwrap();
        // ŵ after one lag step from du towards du is still du; the register holds du twice.
        for i in 0..4 {
            for block in 1..4 {
                assert!((s[4 * block + i] - du[i]).abs() < 1e-12, "{s:?} vs {du:?}");
            }
        }
        assert!(du[0] > 0.0);
    }

    #[test]
    fn a_delay_needs_the_discrete_design_and_whole_periods() {
        let o = LqiOptions {
            sensor_delay: 0.003,
            ..LqiOptions::default()
        };
        let e = ControllerKind::validate(&o, "controller.", 0.002).unwrap_err();
        assert_eq!(e.field, "controller.sensor_delay");
        let o = LqiOptions {
            sensor_delay: 0.004,
            design: LqrDesign::Continuous,
            ..LqiOptions::default()
        };
        let e = ControllerKind::validate(&o, "controller.", 0.002).unwrap_err();
        assert_eq!(e.field, "controller.sensor_delay");
    }
}
