//! The feedback loops of any controller around the hover linearization,
//! broken at the plant input and at the measured output, continuous and
//! sampled-data, and their margins ([`crate::linalg::margins`]).
//!
//! Everything is built from the controller's linear model
//! ([`LinearController`]: `ξ[k+1] = A_c ξ + B_c y`, `u − u₀ = C_c ξ + D_c y`
//! at its control period T, `y` the measured state) and the plant
//! `ẋ = A x + B u`, measured `y = x`. Nothing of any controller's equations
//! is written again.
//!
//! # The plant in the loop
//!
//! With a motor time constant τ (`[actuator] motor_time_constant`), each
//! wrench channel reaches the rigid body through the lag `ẇ = (u − w)/τ`:
//!
//! ```text
//! A_p = [A  B; 0  −I/τ],   B_p = [0; I/τ],   C_p = [I  0].
//! ```
//!
//! (The model lags each rotor speed by τ. About hover the wrench is a fixed
//! invertible linear map of the four rotor-speed deviations — the mixer
//! times `2 k ω₀` — and identical first-order lags commute with it, so this
//! is exactly the lag on each rotor channel.) Without a lag `A_p = A`,
//! `B_p = B`, `C_p = I`.
//!
//! # Sampled-data form (discrete at T)
//!
//! The plant under a zero-order hold, `(Φ, Γ) = zoh(A_p, B_p, T)`, and a
//! measurement delay of d control periods (`[sensor] delay = d·T`) as the
//! delay chain `z₁[k+1] = C_p x[k]`, `z_{i+1}[k+1] = z_i[k]`, measured
//! `y = z_d` — together the discrete plant `(A_d, B_d, C_d)` of
//! `y = z^{−d} C_p (zI − Φ)⁻¹ Γ u`. With the controller `K(z) = C_c (zI −
//! A_c)⁻¹ B_c + D_c` and negative feedback (the convention of
//! [`crate::linalg::margins`]: the closed loop is `feedback(L, I)`):
//!
//! ```text
//! at the plant input (4 channels):     L_u = −K(z) P(z)
//!     [x_d; ξ]⁺ = [A_d 0; B_c C_d  A_c] [x_d; ξ] + [B_d; 0] v,
//!     out = [−D_c C_d  −C_c] [x_d; ξ]
//! at the measured output (12 channels, then the used ones, below):
//!                                      L_y = P(z) (−K(z))
//!     [ξ; x_d]⁺ = [A_c 0; −B_d C_c  A_d] [ξ; x_d] + [B_c; −B_d D_c] e,
//!     out = [0  C_d] [ξ; x_d]
//! ```
//!
//! Closing `v = −out` (resp. `e = −out`) gives back the closed loop of
//! the next section.
//!
//! # The sampled-data check
//!
//! The closed loop `ζ[k+1] = M ζ[k]` ([`ControlLoop::closed_loop`]) is the
//! one of [`super::stability::controller_closed_loop`] on the lagged plant
//! `(A_p, B_p)`, with the controller reading `C_p` through the delay line
//! ([`LinearController::measuring`], [`LinearController::delayed`]: the
//! delay moved from the plant's output to the controller's input, which
//! leaves the loop unchanged). Its spectral radius ρ < 1 is the
//! sampled-data check that `quadlab run`, sweeps and the studies report
//! ([`spec_sampled_data_check`]): every controller is judged on the loop it
//! flies, with the scenario's motor lag and sensor delay (without them it
//! is the 12-state check of [`super::stability`]). The period scan for the
//! first loss of stability re-runs the controller at each period T (design
//! fixed) with the motor lag kept in seconds and the sensor delay kept in
//! control periods (a delay of `d·T`; holding it in seconds would need
//! `delay/T` line slots at the scan's shortest periods).
//!
//! # Continuous form
//!
//! Only for static state feedback (`A_c` empty: `u − u₀ = D_c y`, `D_c =
//! −K` for an LQR) and no sensor delay: the classical loops
//! `L_u(s) = −D_c C_p (sI − A_p)⁻¹ B_p = K (sI − A)⁻¹ B` and
//! `L_y(s) = C_p (sI − A_p)⁻¹ B_p (−D_c)`, as if the gain acted
//! continuously. A dynamic controller (the PID cascade) exists only at its
//! period, so it has the sampled form only.
//!
//! # What is reported
//!
//! At the plant input every wrench channel ([`INPUT_CHANNEL_NAMES`]) loop at
//! a time (the others closed) and the multiloop disk margin of all four. At
//! the measured output the loop is broken at the measured channels the
//! controller uses (a nonzero column of `[B_c; D_c]`): `L_y` restricted to
//! those rows and columns, square, with their loop-at-a-time margins and
//! their multiloop disk margin. A channel the controller ignores closes no
//! loop (its `L_i = 0`), and keeping it in a full 12×12 `L_y` would only
//! make the unstructured multiloop bound meaningless (a perturbation
//! matrix may couple an unused channel into a used one). For full state
//! feedback (LQR) all twelve are used.

use nalgebra::{Complex, DMatrix};
use serde::Serialize;

use crate::controllers::{ControllerSpec, DesignContext, LinearController};
use crate::linalg::margins::{
    FrequencyResponse, LoopSystem, MarginOptions, MarginReport, loop_margins,
};
use crate::linalg::{LinalgError, zoh_discretize};
use crate::model::state::STATE_NAMES;
use crate::model::{QuadParams, hover_linearization};

use super::stability::{
    SampledDataCheck, StabilityError, controller_closed_loop, controller_sampled_data_check,
    controller_spectral_radius,
};

/// Names of the four wrench channels at the plant input: thrust and the
/// roll, pitch and yaw torques.
pub const INPUT_CHANNEL_NAMES: [&str; 4] = ["F", "τφ", "τθ", "τψ"];

/// Where the loop is broken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BreakPoint {
    /// At the plant input (the wrench), `L_u = −K P`.
    PlantInput,
    /// At the measured output (the 12 states), `L_y = P (−K)`.
    MeasuredOutput,
}

impl BreakPoint {
    /// Both break points, input first.
    pub const ALL: [BreakPoint; 2] = [BreakPoint::PlantInput, BreakPoint::MeasuredOutput];

    /// `"plant input"` / `"measured output"`.
    pub fn label(self) -> &'static str {
        match self {
            Self::PlantInput => "plant input",
            Self::MeasuredOutput => "measured output",
        }
    }
}

/// Continuous or sampled-data form of a loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LoopForm {
    /// The static gain acting continuously (`s`-domain).
    Continuous,
    /// The discrete loop at the control period (`z`-domain, ZOH).
    Sampled,
}

impl LoopForm {
    /// Both forms, continuous first.
    pub const ALL: [LoopForm; 2] = [LoopForm::Continuous, LoopForm::Sampled];

    /// `"continuous"` / `"sampled"`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Continuous => "continuous",
            Self::Sampled => "sampled",
        }
    }
}

/// What lies between the controller and the rigid body besides the hold.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct LoopPath {
    /// Measurement delay in control periods (`z^{−d}` on every measured channel).
    pub sensor_delay_steps: usize,
    /// First-order lag τ on each rotor (hence wrench) channel (s); 0: none.
    pub motor_time_constant: f64,
}

/// A plant `ẋ = A x + B u` (measured `y = x`) with a controller's linear
/// model and the path between them: every loop of the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlLoop {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    controller: LinearController,
    path: LoopPath,
}

/// The margins of one loop (form × break point).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopAnalysis {
    /// Continuous or sampled.
    pub form: LoopForm,
    /// Where the loop is broken.
    pub at: BreakPoint,
    /// The loop transfer L (square: 4 channels at the input, the used
    /// measured channels at the output).
    pub system: LoopSystem,
    /// L's channels (indices) and their names.
    pub channels: Vec<(usize, &'static str)>,
    /// Margins of L, one loop per channel.
    pub report: MarginReport,
}

/// `(A, B, C)` of a strictly proper plant.
type StateSpace = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

fn block(rows: &[&[&DMatrix<f64>]]) -> DMatrix<f64> {
    let h: usize = rows.iter().map(|r| r[0].nrows()).sum();
    let w: usize = rows[0].iter().map(|m| m.ncols()).sum();
    let mut out = DMatrix::zeros(h, w);
    let mut r0 = 0;
    for row in rows {
        let mut c0 = 0;
        for m in *row {
            out.view_mut((r0, c0), m.shape()).copy_from(*m);
            c0 += m.ncols();
        }
        r0 += row[0].nrows();
    }
    out
}

fn shape(m: &DMatrix<f64>, name: &'static str, r: usize, c: usize) -> Result<(), LinalgError> {
    if m.shape() == (r, c) {
        Ok(())
    } else {
        Err(LinalgError::ShapeMismatch {
            matrix: name,
            expected: (r, c),
            actual: m.shape(),
        })
    }
}

impl ControlLoop {
    /// The plant `(A, B)` (n states measured, m inputs) with `controller`
    /// (`B_c` n_c×n, `C_c` m×n_c, `D_c` m×n) and `path`.
    ///
    /// # Errors
    /// Mismatched shapes, non-finite entries, a bad period or motor time
    /// constant.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        controller: LinearController,
        path: LoopPath,
    ) -> Result<Self, StabilityError> {
        let n = a.nrows();
        let m = b.ncols();
        let nc = controller.states();
        shape(&a, "A", n, n)?;
        shape(&b, "B", n, m)?;
        shape(&controller.a, "controller A", nc, nc)?;
        shape(&controller.b, "controller B", nc, n)?;
        shape(&controller.c, "controller C", m, nc)?;
        shape(&controller.d, "controller D", m, n)?;
        for (mat, name) in [
            (&a, "A"),
            (&b, "B"),
            (&controller.a, "controller A"),
            (&controller.b, "controller B"),
            (&controller.c, "controller C"),
            (&controller.d, "controller D"),
        ] {
            if !mat.iter().all(|v| v.is_finite()) {
                return Err(LinalgError::NonFinite { matrix: name }.into());
            }
        }
        let t = controller.period;
        if !(t.is_finite() && t > 0.0) {
            return Err(LinalgError::InvalidArgument {
                name: "period",
                reason: "the control period must be finite and positive",
            }
            .into());
        }
        let tau = path.motor_time_constant;
        if !(tau.is_finite() && tau >= 0.0) {
            return Err(LinalgError::InvalidArgument {
                name: "motor_time_constant",
                reason: "the motor time constant must be finite and non-negative",
            }
            .into());
        }
        Ok(Self {
            a,
            b,
            controller,
            path,
        })
    }

    /// The loop of the controller `spec` designed for `ctx` and run at
    /// `ctx.control_period`, on the hover linearization of `plant`
    /// (`plant = ctx.params` unless the flight's plant differs from the
    /// design). The wrench reaches the plant scaled by `(kf/kf_nom ×3,
    /// km/km_nom)`: the rotors' true coefficients behind the nominal mixer
    /// (as [`crate::flight::run_with_design`] flies it). `None` for a
    /// controller without feedback.
    ///
    /// # Errors
    /// The controller has no linear model (e.g. a multirate cascade), or as
    /// [`Self::new`].
    pub fn for_spec(
        spec: &ControllerSpec,
        ctx: &DesignContext,
        plant: &QuadParams,
        path: LoopPath,
    ) -> Result<Option<Self>, StabilityError> {
        let Some(model) = spec_model(spec, ctx, ctx.control_period)? else {
            return Ok(None);
        };
        let lin = hover_linearization(plant, 0.0);
        let a = DMatrix::from_column_slice(12, 12, lin.a.as_slice());
        let mut b = DMatrix::from_column_slice(12, 4, lin.b.as_slice());
        let scale = [
            plant.kf / ctx.params.kf,
            plant.kf / ctx.params.kf,
            plant.kf / ctx.params.kf,
            plant.km / ctx.params.km,
        ];
        for (j, s) in scale.into_iter().enumerate() {
            b.column_mut(j).scale_mut(s);
        }
        Self::new(a, b, model, path).map(Some)
    }

    /// The controller's model.
    pub fn controller(&self) -> &LinearController {
        &self.controller
    }

    /// The path between controller and plant.
    pub fn path(&self) -> LoopPath {
        self.path
    }

    /// Whether the continuous form exists: static state feedback and no
    /// sensor delay.
    pub fn has_continuous_form(&self) -> bool {
        self.controller.states() == 0 && self.path.sensor_delay_steps == 0
    }

    /// The measured channels the controller uses: nonzero columns of
    /// `[B_c; D_c]`.
    pub fn used_outputs(&self) -> Vec<usize> {
        let c = &self.controller;
        (0..c.d.ncols())
            .filter(|&j| {
                c.d.column(j)
                    .iter()
                    .chain(c.b.column(j).iter())
                    .any(|v| *v != 0.0)
            })
            .collect()
    }

    /// `(A_p, B_p, C_p)`: the plant with the motor lag (module docs).
    fn lagged_plant(&self) -> StateSpace {
        let (n, m) = (self.a.nrows(), self.b.ncols());
        let tau = self.path.motor_time_constant;
        if tau == 0.0 {
            return (self.a.clone(), self.b.clone(), DMatrix::identity(n, n));
        }
        let lag = DMatrix::<f64>::identity(m, m) / tau;
        let a = block(&[&[&self.a, &self.b], &[&DMatrix::zeros(m, n), &-&lag]]);
        let b = block(&[&[&DMatrix::zeros(n, m)], &[&lag]]);
        let c = block(&[&[&DMatrix::identity(n, n), &DMatrix::zeros(n, m)]]);
        (a, b, c)
    }

    /// `model` as it acts on the lagged plant `(A_p, B_p)` of this loop:
    /// reading `C_p`, through the sensor's delay line.
    fn acting(&self, model: &LinearController, cp: &DMatrix<f64>) -> LinearController {
        model.measuring(cp).delayed(self.path.sensor_delay_steps)
    }

    /// The discrete closed loop `M` of the flown loop, `ζ[k+1] = M ζ[k]`
    /// over `ζ = [x, w, z, ξ]`: rigid body, motor lag states (if any), the
    /// sensor's delay line (if any) and the controller's state (module
    /// docs, "The sampled-data check").
    ///
    /// # Errors
    /// A failed discretization.
    pub fn closed_loop(&self) -> Result<DMatrix<f64>, StabilityError> {
        let (ap, bp, cp) = self.lagged_plant();
        controller_closed_loop(&ap, &bp, &self.acting(&self.controller, &cp))
    }

    /// The spectral radius of [`Self::closed_loop`] (in delta form).
    ///
    /// # Errors
    /// As [`Self::closed_loop`], or an eigenvalue iteration that does not
    /// converge.
    pub fn spectral_radius(&self) -> Result<f64, StabilityError> {
        let (ap, bp, cp) = self.lagged_plant();
        controller_spectral_radius(&ap, &bp, &self.acting(&self.controller, &cp))
    }

    /// The sampled-data check of this loop: ρ at the control period and
    /// the first loss of stability over the period scan, with `model_at(T)`
    /// the controller's model when run at T (its design fixed); the motor
    /// lag is kept in seconds, the sensor delay in control periods (module
    /// docs).
    ///
    /// # Errors
    /// Whatever `model_at` returns, or as [`Self::spectral_radius`].
    pub fn sampled_data_check<F>(&self, mut model_at: F) -> Result<SampledDataCheck, StabilityError>
    where
        F: FnMut(f64) -> Result<LinearController, StabilityError>,
    {
        let (ap, bp, cp) = self.lagged_plant();
        controller_sampled_data_check(&ap, &bp, self.controller.period, |t| {
            Ok(self.acting(&model_at(t)?, &cp))
        })
    }

    /// `(A_d, B_d, C_d)`: the plant under the hold at T with the sensor
    /// delay chain (module docs).
    fn sampled_plant(&self) -> Result<StateSpace, StabilityError> {
        let (ap, bp, cp) = self.lagged_plant();
        let (phi, gamma) = zoh_discretize(&ap, &bp, self.controller.period)?;
        let d = self.path.sensor_delay_steps;
        if d == 0 {
            return Ok((phi, gamma, cp));
        }
        let (np, ny, m) = (phi.nrows(), cp.nrows(), gamma.ncols());
        let n = np + d * ny;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (np, np)).copy_from(&phi);
        a.view_mut((np, 0), (ny, np)).copy_from(&cp);
        for i in 1..d {
            let r = np + i * ny;
            a.view_mut((r, r - ny), (ny, ny))
                .copy_from(&DMatrix::identity(ny, ny));
        }
        let mut b = DMatrix::zeros(n, m);
        b.view_mut((0, 0), (np, m)).copy_from(&gamma);
        let mut c = DMatrix::zeros(ny, n);
        c.view_mut((0, n - ny), (ny, ny))
            .copy_from(&DMatrix::identity(ny, ny));
        Ok((a, b, c))
    }

    /// The loop transfer of `form` broken `at` (module docs); `None` for the
    /// continuous form of a loop that has none ([`Self::has_continuous_form`]).
    ///
    /// # Errors
    /// A failed discretization, or an invalid loop.
    pub fn loop_system(
        &self,
        form: LoopForm,
        at: BreakPoint,
    ) -> Result<Option<LoopSystem>, StabilityError> {
        let k = &self.controller;
        let (a, b, c, dt) = match form {
            LoopForm::Continuous => {
                if !self.has_continuous_form() {
                    return Ok(None);
                }
                let (ap, bp, cp) = self.lagged_plant();
                match at {
                    BreakPoint::PlantInput => (ap, bp, -&k.d * cp, None),
                    BreakPoint::MeasuredOutput => (ap, -bp * &k.d, cp, None),
                }
            }
            LoopForm::Sampled => {
                let (ad, bd, cd) = self.sampled_plant()?;
                let (nd, nc) = (ad.nrows(), k.states());
                let (m, ny) = (bd.ncols(), cd.nrows());
                match at {
                    BreakPoint::PlantInput => (
                        block(&[&[&ad, &DMatrix::zeros(nd, nc)], &[&(&k.b * &cd), &k.a]]),
                        block(&[&[&bd], &[&DMatrix::zeros(nc, m)]]),
                        block(&[&[&(-&k.d * &cd), &-&k.c]]),
                        Some(k.period),
                    ),
                    BreakPoint::MeasuredOutput => (
                        block(&[&[&k.a, &DMatrix::zeros(nc, nd)], &[&(-&bd * &k.c), &ad]]),
                        block(&[&[&k.b], &[&(-&bd * &k.d)]]),
                        block(&[&[&DMatrix::zeros(ny, nc), &cd]]),
                        Some(k.period),
                    ),
                }
            }
        };
        let (b, c) = match at {
            BreakPoint::PlantInput => (b, c),
            BreakPoint::MeasuredOutput => {
                let used = self.used_outputs();
                (b.select_columns(&used), c.select_rows(&used))
            }
        };
        let m = c.nrows();
        Ok(Some(LoopSystem::new(a, b, c, DMatrix::zeros(m, m), dt)?))
    }

    /// The margins (disk margins with `opts`) of the loop of `form` broken
    /// `at`: `None` where the form does not exist.
    ///
    /// # Errors
    /// [`StabilityError::Margins`] with
    /// [`crate::linalg::margins::MarginError::UnstableClosedLoop`] when the
    /// closed loop is unstable (no margin is defined), or as
    /// [`Self::loop_system`].
    pub fn analyse(
        &self,
        form: LoopForm,
        at: BreakPoint,
        opts: &MarginOptions,
    ) -> Result<Option<LoopAnalysis>, StabilityError> {
        let Some(system) = self.loop_system(form, at)? else {
            return Ok(None);
        };
        let report = loop_margins(&system, opts)?;
        let channels: Vec<(usize, &'static str)> = match at {
            BreakPoint::PlantInput => (0..system.channels())
                .map(|i| (i, INPUT_CHANNEL_NAMES.get(i).copied().unwrap_or("u")))
                .collect(),
            BreakPoint::MeasuredOutput => self
                .used_outputs()
                .into_iter()
                .enumerate()
                .map(|(k, i)| (k, STATE_NAMES.get(i).copied().unwrap_or("y")))
                .collect(),
        };
        Ok(Some(LoopAnalysis {
            form,
            at,
            system,
            channels,
            report,
        }))
    }
}

/// The linear model of `spec` designed for `ctx` and run at `period`.
fn spec_model(
    spec: &ControllerSpec,
    ctx: &DesignContext,
    period: f64,
) -> Result<Option<LinearController>, StabilityError> {
    spec.linear_model(ctx, period)
        .map_err(|e| StabilityError::Unsupported {
            field: "controller".into(),
            reason: e.to_string(),
        })
}

/// The spectral radius of the sampled loop of the controller `spec`
/// designed for `ctx` and run at `ctx.control_period`, on `plant` with
/// `path` ([`ControlLoop::for_spec`], [`ControlLoop::spectral_radius`]):
/// `None` for a controller without feedback.
///
/// # Errors
/// As [`ControlLoop::for_spec`] and [`ControlLoop::spectral_radius`].
pub fn spec_spectral_radius(
    spec: &ControllerSpec,
    ctx: &DesignContext,
    plant: &QuadParams,
    path: LoopPath,
) -> Result<Option<f64>, StabilityError> {
    ControlLoop::for_spec(spec, ctx, plant, path)?
        .map(|l| l.spectral_radius())
        .transpose()
}

/// The sampled-data check of the controller `spec` designed for `ctx`, on
/// `plant` with `path`, at `ctx.control_period` and over the period scan
/// ([`ControlLoop::sampled_data_check`]): `None` for a controller without
/// feedback.
///
/// # Errors
/// As [`spec_spectral_radius`].
pub fn spec_sampled_data_check(
    spec: &ControllerSpec,
    ctx: &DesignContext,
    plant: &QuadParams,
    path: LoopPath,
) -> Result<Option<SampledDataCheck>, StabilityError> {
    let Some(l) = ControlLoop::for_spec(spec, ctx, plant, path)? else {
        return Ok(None);
    };
    l.sampled_data_check(|t| {
        spec_model(spec, ctx, t)?.ok_or_else(|| StabilityError::Unsupported {
            field: "controller".into(),
            reason: format!("{} has no feedback at period {t} s", spec.name()),
        })
    })
    .map(Some)
}

impl LoopAnalysis {
    /// The loop-at-a-time transfer `L_i(jω)` (or `L_i(e^{jωT})`) of L's
    /// channel `channel` at each of `omegas` (rad/s), from the same
    /// realization the margins use ([`LoopSystem::channel_loop`]): NaN where
    /// L_i has a pole, and everywhere for a channel L does not have.
    pub fn response(&self, channel: usize, omegas: &[f64]) -> Vec<Complex<f64>> {
        let nan = Complex::new(f64::NAN, f64::NAN);
        let Ok(li) = self.system.channel_loop(channel) else {
            return vec![nan; omegas.len()];
        };
        let fr = FrequencyResponse::new(&li);
        omegas
            .iter()
            .map(|w| fr.at(*w).map_or(nan, |l| l[(0, 0)]))
            .collect()
    }
}

#[cfg(test)]
mod tests;
