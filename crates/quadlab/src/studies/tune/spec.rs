//! The tuning specification (TOML) and its validation.
//!
//! ```toml
//! seed = 1              # CMA-ES sampling and the Monte Carlo plant set
//! samples = 6           # plants drawn per scenario (common random numbers)
//! generations = 25      # CMA-ES generations
//! population = 8        # optional: λ (default 4 + ⌊3 ln n⌋)
//! sigma = 0.25          # optional: initial step in normalized units (default 0.25)
//!
//! [[scenarios]]         # one or more; the keys of a sweep's [base] table
//! scenario = "../scenarios/gust.toml"
//! duration = 8.0        # short flights are what makes tuning quick
//!
//! [uncertainty]         # the sweep syntax (docs/SWEEPS.md)
//! mass = { dist = "uniform", percent = 10 }
//!
//! [controller]          # the starting controller: any [controller] table
//! kind = "pid"
//!
//! [parameters.z_kp]     # free parameters: a name, the option paths it
//! paths = ["z.kp"]      # sets ("-y.kp" sets the negated value), bounds
//! min = 1.0             # and a scale ("log" needs min > 0)
//! max = 40.0
//! scale = "log"
//!
//! [objective]           # weights of the per-flight terms (objective.rs)
//! itae = 1.0
//! settling = 0.0
//! overshoot = 0.0
//! effort = 0.0
//!
//! [constraints]
//! settle_band = 0.1             # m / rad: every flight ends inside it
//! max_saturated_fraction = 0.2  # rotor saturation budget (fraction of updates)
//! sampled_data = true           # ρ < 1 on the (motor-lagged) hover model
//! min_disk_margin = 0.3         # optional: multiloop disk margin α at the plant input
//! min_phase_margin_deg = 30.0   # optional: every plant-input channel's |phase margin|
//! ```
//!
//! The margin constraints are checked on each scenario's loop broken at the
//! plant input, sampled at its control period with its motor lag and sensor
//! delay, about hover of its plant (the loop the robustness verdict reads,
//! [`crate::analysis::loop_robustness`]).
//!
//! A parameter's `paths` default to its name. A path is dot-separated
//! option keys with `[i]` indices (`q_int[2]`, `z.kp`, `r_diag[0]`), looked
//! up in the starting controller: one it does not have is an error naming
//! `parameters.NAME`, as are empty or inverted bounds, a log scale with
//! `min <= 0`, and a start value outside the bounds or paths of one
//! parameter that disagree at the start (an infeasible start).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::controllers::{ControllerSpec, DesignContext};
use crate::studies::sweep::config::{BaseConfig, SweepFile, fnv1a};
use crate::studies::sweep::dist::Uncertainty;
use crate::studies::sweep::{ConfigError, SweepConfig};
use crate::validate::{FieldError, non_negative, positive};

/// The name of the tuned controller inside the generated sweeps.
pub const TUNED: &str = "tuned";

fn default_sigma() -> f64 {
    0.25
}

fn default_true() -> bool {
    true
}

/// Linear or logarithmic parameter scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// `value = min + u (max − min)`.
    #[default]
    Linear,
    /// `value = min (max/min)^u`.
    Log,
}

/// One free parameter as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterFile {
    /// Option paths it sets (default: its name); `-` negates.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub paths: Vec<String>,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Scale of the search coordinate.
    #[serde(default)]
    pub scale: Scale,
}

/// Weights of the objective terms ([`super::objective`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObjectiveWeights {
    /// ∫ t·|e| dt summed over x, y, z, ψ (m·s², rad·s²).
    pub itae: f64,
    /// Time to enter and stay in the settle band (s).
    pub settling: f64,
    /// Overshoot past the reference / peak deviation (m, rad), summed.
    pub overshoot: f64,
    /// `∫‖U − U_hover‖² dt`.
    pub effort: f64,
}

impl Default for ObjectiveWeights {
    fn default() -> Self {
        Self {
            itae: 1.0,
            settling: 0.0,
            overshoot: 0.0,
            effort: 0.0,
        }
    }
}

/// The constraints every flight must meet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Constraints {
    /// Band (m for x, y, z; rad for ψ) every flight must end inside.
    pub settle_band: f64,
    /// Largest fraction of control updates the actuator may clamp.
    pub max_saturated_fraction: f64,
    /// Require ρ < 1 of the sampled loop on the hover model with the
    /// scenario's nominal motor lag ([`crate::analysis::lagged`]).
    #[serde(default = "default_true")]
    pub sampled_data: bool,
    /// Smallest multiloop disk margin α at the plant input of every
    /// scenario's sampled, motor-lagged loop (`None`: not constrained).
    pub min_disk_margin: Option<f64>,
    /// Smallest `|phase margin|` (degrees) of every plant-input channel of
    /// that loop (`None`: not constrained).
    pub min_phase_margin_deg: Option<f64>,
}

impl Constraints {
    /// Whether a margin constraint is set.
    pub fn constrains_margins(&self) -> bool {
        self.min_disk_margin.is_some() || self.min_phase_margin_deg.is_some()
    }
}

impl Default for Constraints {
    fn default() -> Self {
        Self {
            settle_band: 0.1,
            max_saturated_fraction: 1.0,
            sampled_data: true,
            min_disk_margin: None,
            min_phase_margin_deg: None,
        }
    }
}

/// The file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneFile {
    /// Master seed.
    pub seed: u64,
    /// Plants per scenario.
    pub samples: u64,
    /// CMA-ES generations.
    pub generations: usize,
    /// Population λ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
    /// Initial CMA-ES step (normalized coordinates).
    #[serde(default = "default_sigma")]
    pub sigma: f64,
    /// The scenarios flown, with overrides.
    pub scenarios: Vec<BaseConfig>,
    /// The plant distributions.
    #[serde(default)]
    pub uncertainty: Uncertainty,
    /// The starting controller.
    pub controller: ControllerSpec,
    /// Free parameters by name.
    pub parameters: BTreeMap<String, ParameterFile>,
    /// Objective weights.
    #[serde(default)]
    pub objective: ObjectiveWeights,
    /// Constraints.
    #[serde(default)]
    pub constraints: Constraints,
}

/// One step of an option path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Step {
    Key(String),
    Index(usize),
}

/// A parsed option path, possibly negated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OptionPath {
    text: String,
    negate: bool,
    steps: Vec<Step>,
}

impl OptionPath {
    fn parse(text: &str) -> Option<Self> {
        let (negate, body) = match text.strip_prefix('-') {
            Some(rest) => (true, rest),
            None => (false, text),
        };
        let mut steps = Vec::new();
        for part in body.split('.') {
            let (key, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if key.is_empty() {
                return None;
            }
            steps.push(Step::Key(key.to_string()));
            while let Some(r) = rest.strip_prefix('[') {
                let end = r.find(']')?;
                steps.push(Step::Index(r[..end].parse().ok()?));
                rest = &r[end + 1..];
            }
            if !rest.is_empty() {
                return None;
            }
        }
        Some(Self {
            text: text.to_string(),
            negate,
            steps,
        })
    }

    fn slot<'a>(&self, v: &'a mut Value) -> Option<&'a mut Value> {
        let mut cur = v;
        for s in &self.steps {
            cur = match s {
                Step::Key(k) => cur.as_object_mut()?.get_mut(k)?,
                Step::Index(i) => cur.as_array_mut()?.get_mut(*i)?,
            };
        }
        Some(cur)
    }

    /// The value at this path (negated for `-`), if it is a number.
    fn get(&self, v: &Value) -> Option<f64> {
        let mut v = v.clone();
        let x = self.slot(&mut v)?.as_f64()?;
        Some(if self.negate { -x } else { x })
    }

    /// Sets the number at this path (negated for `-`).
    fn set(&self, v: &mut Value, x: f64) -> Option<()> {
        let slot = self.slot(v)?;
        slot.as_f64()?;
        *slot = Value::from(if self.negate { -x } else { x });
        Some(())
    }
}

/// A validated free parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeParam {
    /// Its name.
    pub name: String,
    /// The options it sets.
    pub paths: Vec<OptionPath>,
    /// Bounds.
    pub min: f64,
    /// Bounds.
    pub max: f64,
    /// Scale.
    pub scale: Scale,
}

impl FreeParam {
    /// The value at normalized coordinate `u ∈ [0, 1]`.
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp(),
        }
    }

    /// The normalized coordinate of `value`.
    pub fn coordinate(&self, value: f64) -> f64 {
        match self.scale {
            Scale::Linear => (value - self.min) / (self.max - self.min),
            Scale::Log => (value.ln() - self.min.ln()) / (self.max.ln() - self.min.ln()),
        }
    }
}

/// A spec that cannot be used (exit code 2) or read (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// Bad content, naming the field.
    #[error("{origin}: {message}")]
    Invalid {
        /// The file.
        origin: String,
        /// What is wrong, starting with the field.
        message: String,
    },
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
}

/// A validated spec.
#[derive(Debug, Clone)]
pub struct TuneSpec {
    /// The file as written.
    pub file: TuneFile,
    /// One sweep per scenario, flying [`TUNED`] on the drawn plants.
    pub sweeps: Vec<SweepConfig>,
    /// The free parameters, in name order.
    pub params: Vec<FreeParam>,
    /// The start in normalized coordinates.
    pub start: Vec<f64>,
    /// Hash of the spec and its scenarios (16 hex digits): a checkpoint of
    /// another spec is not resumed.
    pub hash: String,
}

impl TuneSpec {
    /// Reads and validates a spec file.
    ///
    /// # Errors
    /// [`SpecError`] naming the field.
    pub fn load(path: &Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_toml(&text, &path.display().to_string(), &dir)
    }

    /// Parses and validates TOML text (`dir` resolves scenario paths).
    ///
    /// # Errors
    /// [`SpecError`] naming the field.
    pub fn from_toml(text: &str, origin: &str, dir: &Path) -> Result<Self, SpecError> {
        let invalid = |message: String| SpecError::Invalid {
            origin: origin.to_string(),
            message,
        };
        let field = |e: FieldError| invalid(e.to_string());
        let file: TuneFile =
            toml::from_str(text).map_err(|e| invalid(e.to_string().trim().replace('\n', " ")))?;
        positive("samples", file.samples as f64).map_err(field)?;
        positive("generations", file.generations as f64).map_err(field)?;
        if let Some(p) = file.population
            && p < 2
        {
            return Err(field(FieldError::new(
                "population",
                p,
                "must be at least 2",
            )));
        }
        positive("sigma", file.sigma).map_err(field)?;
        positive("constraints.settle_band", file.constraints.settle_band).map_err(field)?;
        non_negative(
            "constraints.max_saturated_fraction",
            file.constraints.max_saturated_fraction,
        )
        .map_err(field)?;
        if let Some(a) = file.constraints.min_disk_margin {
            positive("constraints.min_disk_margin", a).map_err(field)?;
        }
        if let Some(p) = file.constraints.min_phase_margin_deg
            && !(p.is_finite() && p > 0.0 && p < 180.0)
        {
            return Err(field(FieldError::new(
                "constraints.min_phase_margin_deg",
                p,
                "must be a number of degrees in (0, 180)",
            )));
        }
        let w = &file.objective;
        for (name, v) in [
            ("itae", w.itae),
            ("settling", w.settling),
            ("overshoot", w.overshoot),
            ("effort", w.effort),
        ] {
            non_negative(&format!("objective.{name}"), v).map_err(field)?;
        }
        if file.scenarios.is_empty() {
            return Err(field(FieldError::new(
                "scenarios",
                "[]",
                "must name at least one scenario",
            )));
        }
        if file.parameters.is_empty() {
            return Err(field(FieldError::new(
                "parameters",
                "{}",
                "must free at least one parameter",
            )));
        }
        let mut sweeps = Vec::new();
        for (i, base) in file.scenarios.iter().enumerate() {
            let sweep = SweepFile {
                samples: file.samples,
                seed: file.seed,
                controllers: vec![TUNED.to_string()],
                keep_trajectories: 0,
                levels: None,
                base: base.clone(),
                uncertainty: file.uncertainty,
                variants: BTreeMap::from([(TUNED.to_string(), file.controller.clone())]),
            };
            let text =
                toml::to_string(&sweep).map_err(|e| invalid(format!("scenarios[{i}]: {e}")))?;
            let cfg = SweepConfig::from_toml(&text, origin, dir).map_err(|e| {
                let msg = match e {
                    ConfigError::Field { source, .. } => {
                        let f = source.field.replace("base.", &format!("scenarios[{i}]."));
                        let f = f.replace(&format!("variants.{TUNED}."), "controller.");
                        FieldError { field: f, ..source }.to_string()
                    }
                    ConfigError::Scenario { source, .. } => {
                        format!("scenarios[{i}].scenario: {source}")
                    }
                    other => format!("scenarios[{i}]: {other}"),
                };
                invalid(msg)
            })?;
            sweeps.push(cfg);
        }
        let start_value = serde_json::to_value(&file.controller)
            .map_err(|e| invalid(format!("controller: {e}")))?;
        let mut params = Vec::new();
        let mut start = Vec::new();
        for (name, p) in &file.parameters {
            let f = format!("parameters.{name}");
            let texts = if p.paths.is_empty() {
                vec![name.clone()]
            } else {
                p.paths.clone()
            };
            let mut paths = Vec::new();
            for t in &texts {
                let path = OptionPath::parse(t).ok_or_else(|| {
                    field(FieldError::new(
                        format!("{f}.paths"),
                        t,
                        "is not an option path like z.kp or q_int[2]",
                    ))
                })?;
                if path.get(&start_value).is_none() {
                    return Err(field(FieldError::new(
                        f.clone(),
                        t,
                        format!(
                            "is not a numeric option of the {} controller",
                            file.controller.name()
                        ),
                    )));
                }
                paths.push(path);
            }
            if !(p.min.is_finite() && p.max.is_finite() && p.min < p.max) {
                return Err(field(FieldError::new(
                    format!("{f}.max"),
                    format!("[{}, {}]", p.min, p.max),
                    "bounds must be finite with min < max",
                )));
            }
            if p.scale == Scale::Log && p.min <= 0.0 {
                return Err(field(FieldError::new(
                    format!("{f}.min"),
                    p.min,
                    "a log scale needs min > 0",
                )));
            }
            let v0 = paths[0].get(&start_value).unwrap_or(f64::NAN);
            if let Some(other) = paths.iter().find(|q| q.get(&start_value) != Some(v0)) {
                return Err(field(FieldError::new(
                    f.clone(),
                    &other.text,
                    format!("disagrees with {} at the start ({v0})", paths[0].text),
                )));
            }
            if !(p.min..=p.max).contains(&v0) {
                return Err(field(FieldError::new(
                    f.clone(),
                    v0,
                    format!(
                        "the start value is outside [{}, {}] (an infeasible start)",
                        p.min, p.max
                    ),
                )));
            }
            let fp = FreeParam {
                name: name.clone(),
                paths,
                min: p.min,
                max: p.max,
                scale: p.scale,
            };
            start.push(fp.coordinate(v0));
            params.push(fp);
        }
        let mut identity = serde_json::to_vec(&file).map_err(|e| invalid(e.to_string()))?;
        for s in &sweeps {
            identity.extend_from_slice(s.hash.as_bytes());
        }
        let spec = Self {
            hash: format!("{:016x}", fnv1a(&identity)),
            file,
            sweeps,
            params,
            start,
        };
        let start_spec = spec
            .controller_at(&spec.start)
            .map_err(|e| invalid(format!("controller: the start cannot be built: {e}")))?;
        for s in &spec.sweeps {
            let ctx = DesignContext {
                params: s.scenario.design_params,
                control_period: s.scenario.sim.control_period,
            };
            start_spec
                .build(&ctx)
                .map_err(|e| invalid(format!("controller: the start cannot be designed: {e}")))?;
        }
        Ok(spec)
    }

    /// The controller at normalized coordinates `u`, validated for every
    /// scenario's control period.
    ///
    /// # Errors
    /// The options are out of range (the message names the field).
    pub fn controller_at(&self, u: &[f64]) -> Result<ControllerSpec, String> {
        let mut v = serde_json::to_value(&self.file.controller).map_err(|e| e.to_string())?;
        for (p, ui) in self.params.iter().zip(u) {
            let x = p.value(*ui);
            for path in &p.paths {
                path.set(&mut v, x)
                    .ok_or_else(|| format!("parameters.{}: cannot set {}", p.name, path.text))?;
            }
        }
        let spec: ControllerSpec = serde_json::from_value(v).map_err(|e| e.to_string())?;
        for s in &self.sweeps {
            spec.validate("controller.", s.scenario.sim.control_period)
                .map_err(|e| e.to_string())?;
        }
        Ok(spec)
    }

    /// The parameter values at normalized coordinates `u`, by name.
    pub fn values(&self, u: &[f64]) -> BTreeMap<String, f64> {
        self.params
            .iter()
            .zip(u)
            .map(|(p, ui)| (p.name.clone(), p.value(*ui)))
            .collect()
    }

    /// Flights per candidate (samples × scenarios).
    pub fn flights(&self) -> u64 {
        self.file.samples * self.sweeps.len() as u64
    }
}

#[cfg(test)]
mod tests;
