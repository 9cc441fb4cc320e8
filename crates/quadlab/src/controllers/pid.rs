//! Discrete-time parallel PID controller (Simulink "PID Controller" block).
//!
//! This is the single-loop building block of the six-loop cascade: one
//! [`Pid`] per loop, stepped once per sample by [`Pid::update`].
//!
//! # Control law
//!
//! The continuous-time law is Simulink's *parallel* form with a first-order
//! filter on the derivative:
//!
//! ```text
//! C(s) = P + I/s + D·N·s/(s + N)
//! ```
//!
//! with `P = kp`, `I = ki`, `D = kd` and filter coefficient `N` (rad/s; the
//! derivative acts only below ≈ N, Simulink default 100). The three terms are
//! summed into the *unsaturated* output `u`, which is then clamped to
//! `[output_min, output_max]`; the clamped value is what [`Pid::update`]
//! returns.
//!
//! # Discretization
//!
//! As in Simulink, the controller is discretized at the sample period `Ts` by
//! replacing each `1/s` by a discrete integrator `F(z)` (selectable
//! independently for the integral term and for the derivative filter, see
//! [`Discretization`]):
//!
//! | method                               | `F(z)`                |
//! |--------------------------------------|-----------------------|
//! | [`ForwardEuler`](Discretization::ForwardEuler) (Simulink default) | `Ts/(z−1)`            |
//! | [`BackwardEuler`](Discretization::BackwardEuler)                  | `Ts·z/(z−1)`          |
//! | [`Trapezoidal`](Discretization::Trapezoidal)                      | `Ts/2·(z+1)/(z−1)`    |
//!
//! giving
//!
//! ```text
//! C(z) = P + I·F_i(z) + D·N / (1 + N·F_d(z))
//! ```
//!
//! All three `F(z)` share one state-space realization, which is what the code
//! implements: for an integrator input `v[k]`,
//!
//! ```text
//! output[k] = x[k] + c·v[k]        c = 0 (forward), Ts (backward), Ts/2 (trapezoidal)
//! x[k+1]    = x[k] + Ts·v[k]
//! ```
//!
//! The derivative filter is the loop `d = N·(D·e_d − F_d(z)·d)`, i.e. with the
//! filter-integrator state `x_f`:
//!
//! ```text
//! d[k]      = N·(D·e_d[k] − x_f[k]) / (1 + N·c_d)
//! x_f[k+1]  = x_f[k] + Ts·d[k]
//! ```
//!
//! Its discrete pole is `1 − N·Ts/(1 + N·c_d)`: `1 − N·Ts` for forward Euler
//! (stable only for `N·Ts < 2`, oscillating for `N·Ts > 1`),
//! `1/(1 + N·Ts)` for backward Euler and `(1 − N·Ts/2)/(1 + N·Ts/2)` for
//! trapezoidal (both stable for every `N·Ts > 0`). [`PidConfig::validate`]
//! rejects the unstable forward-Euler case.
//!
//! # Anti-windup
//!
//! See [`AntiWindup`]. With a direct-feedthrough integrator (backward Euler or
//! trapezoidal) back-calculation forms an algebraic loop
//! `u = a + c·kb·(sat(u) − u)`; it is piecewise linear and is solved exactly
//! (see [`Pid::update`]), so every method behaves as its z-domain formula says.
//!
//! # Cost
//!
//! [`Pid`] is a plain struct of a dozen `f64`s; `update` is
//! branch-light arithmetic with no allocation, so it can run six times per
//! sample of a multi-kHz loop.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Default derivative filter coefficient `N` (rad/s), as in Simulink.
pub const DEFAULT_FILTER_COEFFICIENT: f64 = 100.0;

/// How integrator wind-up is prevented while the output is saturated.
///
/// Serde shape (externally tagged, snake_case), e.g. in TOML:
///
/// ```toml
/// anti_windup = "none"                                # default
/// anti_windup = "clamping"
/// anti_windup = { back_calculation = { kb = 2.0 } }
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum AntiWindup {
    /// No protection: the integrator keeps integrating `I·e` while the output
    /// is saturated (a textbook windup overshoot after long saturation).
    #[default]
    None,
    /// Conditional integration (Simulink "clamping"): the integrator input
    /// is set to zero for the sample whenever the unsaturated output lies
    /// beyond a limit *and* the integrator input `I·e` has the sign that
    /// drives it further beyond that limit. Integration resumes as soon as
    /// the error reverses. No tuning parameter.
    ///
    /// With a direct-feedthrough integrator (backward Euler, trapezoidal)
    /// the current sample's integration `c_i·I·e` itself can cross the
    /// limit; then the integral term (output and state) is held at the
    /// value that puts the output exactly on the limit.
    ///
    /// Where the continuous loop would slide along the limit (P·e falling
    /// while the integral would still rise), forward Euler (Simulink's
    /// scheme, reproduced as is) toggles integration on and off, a ripple
    /// of at most `Ts·I·|e|` below the limit; backward Euler stays exactly
    /// on the limit; trapezoidal alternates hold and integrate with a ripple
    /// below `Ts/2·I·|e|`.
    Clamping,
    /// Back-calculation (tracking): the integrator input becomes
    /// `I·e + kb·(u_sat − u_unsat)`, which bleeds the integrator towards the
    /// value that just saturates the output with time constant ≈ `1/kb`.
    /// `kb = 0` is equivalent to [`AntiWindup::None`]; a common choice is
    /// `kb ≈ I/P` (i.e. `1/Ti`) or `sqrt(I/D)`.
    BackCalculation {
        /// Back-calculation gain `kb ≥ 0` (1/s).
        kb: f64,
    },
}

/// Which signal the derivative term differentiates.
///
/// Serde: `"error"` (default) or `"measurement"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DerivativeOn {
    /// `e_d = setpoint − measurement` (the paper's controller and the
    /// Simulink default). A setpoint step produces a derivative "kick" of
    /// height `D·N/(1 + N·c_d)` that decays like `e^{−N t}`.
    #[default]
    Error,
    /// `e_d = −measurement`: identical disturbance rejection, but setpoint
    /// steps do not pass through the derivative (no kick). On the first
    /// sample after construction or [`Pid::reset`] the filter is primed to
    /// the current measurement, so the initial value of the measurement is
    /// not mistaken for a step either.
    Measurement,
}

/// Discrete integrator `F(z)` substituted for `1/s` (Simulink's
/// "Integrator method" / "Filter method").
///
/// Serde: `"forward_euler"` (default), `"backward_euler"`, `"trapezoidal"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Discretization {
    /// Forward Euler, `F(z) = Ts/(z−1)` (Simulink default): no direct
    /// feedthrough. For the derivative filter it is stable only when
    /// `N·Ts < 2`.
    #[default]
    ForwardEuler,
    /// Backward Euler, `F(z) = Ts·z/(z−1)`: direct feedthrough, the filter
    /// is stable for every `N·Ts`.
    BackwardEuler,
    /// Trapezoidal (Tustin / bilinear), `F(z) = Ts/2·(z+1)/(z−1)`: second
    /// order accurate, stable filter for every `N·Ts`.
    Trapezoidal,
}

impl Discretization {
    /// Feedthrough coefficient `c` of the realization
    /// `out[k] = x[k] + c·v[k]`, `x[k+1] = x[k] + Ts·v[k]`.
    fn feedthrough(self, ts: f64) -> f64 {
        match self {
            Discretization::ForwardEuler => 0.0,
            Discretization::BackwardEuler => ts,
            Discretization::Trapezoidal => 0.5 * ts,
        }
    }
}

/// Configuration of one PID loop.
///
/// Every field has a serde default, so a scenario file needs only the gains
/// it uses (missing gains are 0); unknown keys are rejected:
///
/// ```toml
/// kp = 9.09
/// ki = 1.94
/// kd = 10.41
/// # optional, shown with their defaults:
/// n = 100.0
/// # output_min = -1.0          # absent = unbounded (TOML `-inf` also works)
/// # output_max = 1.0           # absent = unbounded
/// anti_windup = "none"         # "clamping" | { back_calculation = { kb = 2.0 } }
/// derivative_on = "error"      # "measurement"
/// integrator_method = "forward_euler"   # "backward_euler" | "trapezoidal"
/// filter_method = "forward_euler"
/// ```
///
/// The limits are `Option`s (rather than `±inf`) so that a default
/// configuration also round-trips through JSON, which has no infinities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PidConfig {
    /// Proportional gain `P`.
    pub kp: f64,
    /// Integral gain `I` (1/s).
    pub ki: f64,
    /// Derivative gain `D` (s).
    pub kd: f64,
    /// Derivative filter coefficient `N` (rad/s), `> 0`.
    pub n: f64,
    /// Lower output limit; `None` = unbounded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub output_min: Option<f64>,
    /// Upper output limit; `None` = unbounded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub output_max: Option<f64>,
    /// Anti-windup scheme, effective only with finite limits.
    pub anti_windup: AntiWindup,
    /// Signal fed to the derivative term.
    pub derivative_on: DerivativeOn,
    /// Discretization of the integral term's `1/s`.
    pub integrator_method: Discretization,
    /// Discretization of the derivative filter's `1/s`.
    pub filter_method: Discretization,
}

impl Default for PidConfig {
    /// All gains zero, `N = 100`, unbounded output, no anti-windup,
    /// derivative on error, forward Euler everywhere (Simulink defaults).
    fn default() -> Self {
        PidConfig {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            n: DEFAULT_FILTER_COEFFICIENT,
            output_min: None,
            output_max: None,
            anti_windup: AntiWindup::None,
            derivative_on: DerivativeOn::Error,
            integrator_method: Discretization::ForwardEuler,
            filter_method: Discretization::ForwardEuler,
        }
    }
}

/// Why a [`PidConfig`] (with its sample period) cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PidError {
    /// A scalar field is outside its allowed set.
    #[error("PID field `{field}` = {value} is invalid: must be {allowed}")]
    InvalidField {
        /// Field name as spelled in the configuration (`"ts"` for the sample period).
        field: &'static str,
        /// The offending value.
        value: f64,
        /// Human-readable allowed range.
        allowed: &'static str,
    },
    /// `output_min` is not strictly below `output_max`.
    #[error(
        "PID fields `output_min` = {min} and `output_max` = {max} are invalid: \
         output_min must be strictly less than output_max"
    )]
    InvalidLimits {
        /// Lower limit (`-inf` when unset).
        min: f64,
        /// Upper limit (`inf` when unset).
        max: f64,
    },
    /// A forward-Euler loop would be unstable at this sample period.
    #[error(
        "PID field `{field}` = {value} is invalid with forward-Euler {what} at ts = {ts}: \
         {field}·ts = {product} must be < 2 for a stable discrete pole \
         (reduce ts or {field}, or use \"backward_euler\" / \"trapezoidal\")"
    )]
    ForwardEulerUnstable {
        /// `"n"` (derivative filter) or `"anti_windup.kb"` (tracking loop).
        field: &'static str,
        /// The offending value of `field`.
        value: f64,
        /// Sample period.
        ts: f64,
        /// `value·ts`.
        product: f64,
        /// Which part uses forward Euler (`filter_method` or `integrator_method`).
        what: &'static str,
    },
}

impl PidError {
    /// Name of the configuration field at fault (`"ts"` for the sample
    /// period, `"output_min"` for an inconsistent pair of limits).
    pub fn field(&self) -> &'static str {
        match self {
            PidError::InvalidField { field, .. } => field,
            PidError::InvalidLimits { .. } => "output_min",
            PidError::ForwardEulerUnstable { field, .. } => field,
        }
    }
}

fn require(
    ok: bool,
    field: &'static str,
    value: f64,
    allowed: &'static str,
) -> Result<(), PidError> {
    if ok {
        Ok(())
    } else {
        Err(PidError::InvalidField {
            field,
            value,
            allowed,
        })
    }
}

impl PidConfig {
    /// A PID with the given gains and all other fields at their defaults.
    pub fn new(kp: f64, ki: f64, kd: f64) -> Self {
        PidConfig {
            kp,
            ki,
            kd,
            ..PidConfig::default()
        }
    }

    /// Same configuration with output limits `[min, max]`.
    pub fn with_output_limits(mut self, min: f64, max: f64) -> Self {
        self.output_min = Some(min);
        self.output_max = Some(max);
        self
    }

    /// Effective limits, `±inf` where unset.
    pub fn limits(&self) -> (f64, f64) {
        (
            self.output_min.unwrap_or(f64::NEG_INFINITY),
            self.output_max.unwrap_or(f64::INFINITY),
        )
    }

    /// Checks the configuration for use at sample period `ts` (seconds).
    ///
    /// Requirements: `ts` finite and `> 0`; `kp`, `ki`, `kd` finite; `n`
    /// finite and `> 0`; limits not NaN (they may be infinite) with
    /// `output_min < output_max`; back-calculation `kb` finite and `≥ 0`.
    /// Forward Euler is additionally required to give stable discrete poles:
    /// `n·ts < 2` for the derivative filter (checked only when `kd ≠ 0`,
    /// since otherwise the filter carries no signal) and `kb·ts < 2` for the
    /// back-calculation tracking loop (pole `1 − kb·Ts` while saturated).
    pub fn validate(&self, ts: f64) -> Result<(), PidError> {
        const FINITE: &str = "a finite number";
        require(
            ts.is_finite() && ts > 0.0,
            "ts",
            ts,
            "a finite sample period > 0 s",
        )?;
        require(self.kp.is_finite(), "kp", self.kp, FINITE)?;
        require(self.ki.is_finite(), "ki", self.ki, FINITE)?;
        require(self.kd.is_finite(), "kd", self.kd, FINITE)?;
        require(
            self.n.is_finite() && self.n > 0.0,
            "n",
            self.n,
            "a finite filter coefficient > 0 rad/s",
        )?;
        const LIMIT: &str = "a number (±inf allowed), not NaN";
        let (min, max) = self.limits();
        require(!min.is_nan(), "output_min", min, LIMIT)?;
        require(!max.is_nan(), "output_max", max, LIMIT)?;
        // NaN was excluded above, so this is exactly `!(min < max)`.
        if min >= max {
            return Err(PidError::InvalidLimits { min, max });
        }
        if let AntiWindup::BackCalculation { kb } = self.anti_windup {
            require(
                kb.is_finite() && kb >= 0.0,
                "anti_windup.kb",
                kb,
                "a finite back-calculation gain >= 0",
            )?;
            if self.integrator_method == Discretization::ForwardEuler && kb * ts >= 2.0 {
                return Err(PidError::ForwardEulerUnstable {
                    field: "anti_windup.kb",
                    value: kb,
                    ts,
                    product: kb * ts,
                    what: "integrator_method",
                });
            }
        }
        if self.filter_method == Discretization::ForwardEuler
            && self.kd != 0.0
            && self.n * ts >= 2.0
        {
            return Err(PidError::ForwardEulerUnstable {
                field: "n",
                value: self.n,
                ts,
                product: self.n * ts,
                what: "filter_method",
            });
        }
        Ok(())
    }
}

/// Contributions of the three terms to the last unsaturated output.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidTerms {
    /// `P·e[k]`.
    pub proportional: f64,
    /// Integral term output `x_i[k] + c_i·v[k]` (after anti-windup).
    pub integral: f64,
    /// Filtered derivative `d[k]`.
    pub derivative: f64,
}

/// A discrete parallel PID controller; see the [module docs](self) for the
/// equations.
#[derive(Debug, Clone)]
pub struct Pid {
    config: PidConfig,
    ts: f64,
    // Precomputed constants.
    min: f64,
    max: f64,
    /// Integral-term feedthrough `c_i`.
    pub(super) ci: f64,
    /// `N / (1 + N·c_d)`.
    pub(super) filter_gain: f64,
    /// Back-calculation gain (0 unless back-calculation).
    kb: f64,
    // State.
    /// Integral-term state `x_i` (units of output).
    xi: f64,
    /// Derivative-filter integrator state `x_f`.
    xf: f64,
    /// False until the first `update` after construction / reset.
    primed: bool,
    // Last-sample outputs, for logging.
    terms: PidTerms,
    unsaturated: f64,
    output: f64,
}

impl Pid {
    /// Validates `config` for sample period `ts` (seconds) and builds a
    /// controller in its initial (zero) state.
    pub fn new(config: PidConfig, ts: f64) -> Result<Pid, PidError> {
        config.validate(ts)?;
        let (min, max) = config.limits();
        let cd = config.filter_method.feedthrough(ts);
        let kb = match config.anti_windup {
            AntiWindup::BackCalculation { kb } => kb,
            AntiWindup::None | AntiWindup::Clamping => 0.0,
        };
        Ok(Pid {
            ci: config.integrator_method.feedthrough(ts),
            filter_gain: config.n / (1.0 + config.n * cd),
            kb,
            min,
            max,
            ts,
            config,
            xi: 0.0,
            xf: 0.0,
            primed: false,
            terms: PidTerms::default(),
            unsaturated: 0.0,
            output: 0.0,
        })
    }

    /// Advances the controller by one sample and returns the saturated
    /// output `u_sat[k] = clamp(u[k], output_min, output_max)`.
    ///
    /// With `e = setpoint − measurement` and `e_d` per [`DerivativeOn`]:
    ///
    /// ```text
    /// d    = N·(D·e_d − x_f)/(1 + N·c_d);   x_f += Ts·d
    /// a    = P·e + x_i + c_i·I·e + d        (output if integrating I·e)
    /// none:      u = a,                             v = I·e
    /// clamping:  u = a,                             v = I·e   unless a is beyond
    ///            the limit `lim` that I·e pushes towards, then
    ///            u = P·e + x_i + d,  v = 0               if that is beyond lim too,
    ///            u = lim, integral output = next x_i = lim − P·e − d   otherwise
    /// back-calc: u = a                              if within the limits, else
    ///            u = (a + c_i·kb·lim)/(1 + c_i·kb)  (lim = the limit crossed),
    ///            v = I·e + kb·(u_sat − u)
    /// then       x_i += Ts·v   (except the clamping hold above)
    /// ```
    ///
    /// The back-calculation line is the exact solution of the algebraic
    /// loop `u = a + c_i·kb·(sat(u) − u)` (it reduces to `u = a` for forward
    /// Euler, where `c_i = 0`). Non-finite inputs propagate into the state;
    /// [`Pid::reset`] recovers.
    #[inline]
    pub fn update(&mut self, setpoint: f64, measurement: f64) -> f64 {
        let c = &self.config;
        let e = setpoint - measurement;
        let ed = match c.derivative_on {
            DerivativeOn::Error => e,
            DerivativeOn::Measurement => -measurement,
        };
        if !self.primed {
            if c.derivative_on == DerivativeOn::Measurement {
                // Steady state of the filter for the current measurement.
                self.xf = c.kd * ed;
            }
            self.primed = true;
        }

        let d = self.filter_gain * (c.kd * ed - self.xf);
        self.xf += self.ts * d;

        let p = c.kp * e;
        let vi = c.ki * e;
        let base = p + self.xi + d;
        let a = base + self.ci * vi;
        // (unsaturated output, integral-term output, next integrator state)
        let integrate = |v: f64| (self.xi + self.ci * v, self.xi + self.ts * v);
        let (u, (integral, xi_next)) = match c.anti_windup {
            AntiWindup::None => (a, integrate(vi)),
            AntiWindup::Clamping => {
                // Which limit, if any, the integration pushes `a` beyond.
                let limit = if a > self.max && vi > 0.0 {
                    Some(self.max)
                } else if a < self.min && vi < 0.0 {
                    Some(self.min)
                } else {
                    None
                };
                match limit {
                    None => (a, integrate(vi)),
                    // The other terms alone are beyond it: freeze.
                    Some(lim) if (base - lim) * vi >= 0.0 => (base, integrate(0.0)),
                    // Only the feedthrough c_i·I·e crosses it (never for
                    // forward Euler): hold the integral where u = lim.
                    Some(lim) => {
                        let held = self.xi + (lim - base);
                        (lim, (held, held))
                    }
                }
            }
            AntiWindup::BackCalculation { .. } => {
                let g = self.ci * self.kb;
                let u = if a > self.max {
                    (a + g * self.max) / (1.0 + g)
                } else if a < self.min {
                    (a + g * self.min) / (1.0 + g)
                } else {
                    a
                };
                (
                    u,
                    integrate(vi + self.kb * (u.clamp(self.min, self.max) - u)),
                )
            }
        };
        self.xi = xi_next;

        let out = u.clamp(self.min, self.max);
        self.terms = PidTerms {
            proportional: p,
            integral,
            derivative: d,
        };
        self.unsaturated = u;
        self.output = out;
        out
    }

    /// Returns the controller to its state right after [`Pid::new`]
    /// (integrator and filter states zero, derivative-on-measurement
    /// re-primed on the next sample).
    pub fn reset(&mut self) {
        self.xi = 0.0;
        self.xf = 0.0;
        self.primed = false;
        self.terms = PidTerms::default();
        self.unsaturated = 0.0;
        self.output = 0.0;
    }

    /// The configuration this controller was built from.
    pub fn config(&self) -> &PidConfig {
        &self.config
    }

    /// Sample period `Ts` (s).
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Integral-term state `x_i` (output units): for forward Euler exactly
    /// the integral contribution the next sample will use.
    pub fn integrator(&self) -> f64 {
        self.xi
    }

    /// Derivative-filter integrator state `x_f` (in steady state `D·e_d`).
    pub fn filter_state(&self) -> f64 {
        self.xf
    }

    /// The state `[x_i, x_f]` (integral term, derivative filter).
    pub fn state(&self) -> [f64; 2] {
        [self.xi, self.xf]
    }

    /// Sets the state `[x_i, x_f]` as if the controller had run up to it
    /// (a derivative-on-measurement filter is not re-primed).
    pub fn set_state(&mut self, [xi, xf]: [f64; 2]) {
        self.xi = xi;
        self.xf = xf;
        self.primed = true;
    }

    /// Per-term contributions of the last sample.
    pub fn terms(&self) -> PidTerms {
        self.terms
    }

    /// Last unsaturated output `u[k]` (0 before the first update).
    pub fn unsaturated_output(&self) -> f64 {
        self.unsaturated
    }

    /// Last saturated output `u_sat[k]`, as returned by `update`.
    pub fn output(&self) -> f64 {
        self.output
    }

    /// Whether the last unsaturated output lay strictly outside the limits.
    pub fn is_saturated(&self) -> bool {
        self.unsaturated > self.max || self.unsaturated < self.min
    }
}

#[cfg(test)]
mod tests;
