//! The comparison spec (TOML): who is compared, on which single flights
//! and on which sweeps.
//!
//! ```toml
//! sweeps = ["../sweeps/gust.toml"]   # sweep files, relative to this file
//!
//! [[entrants]]                       # two or more, in display order
//! name = "fair-pid"
//! file = "tuned/fair-pid.toml"       # one [controller] table (a tuning's
//!                                    # controller.toml, or a scenario file)
//!
//! [[cases]]                          # single flights: a sweep's [base] table
//! scenario = "paper-case1"           # (preset or file) with its overrides
//! plant = "nonlinear"
//! control_period = 0.002
//! motor_time_constant = 0.03
//! actuator_limits = true
//! ```
//!
//! A case is flown as a sweep of one sample with no uncertainty (the same
//! runner, metrics and success rule as the sweeps); a sweep file is flown
//! with its `controllers` replaced by the entrants. Unknown keys are errors
//! naming the key.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::controllers::ControllerSpec;
use crate::studies::sweep::config::BaseConfig;
use crate::validate::FieldError;

/// One entrant: a name and the file holding its `[controller]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntrantFile {
    /// Its name in tables and folder names (a sweep variant name).
    pub name: String,
    /// A file with one `[controller]` table, relative to the spec file.
    pub file: PathBuf,
}

/// The spec file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    /// Sweep files, relative to the spec file.
    #[serde(default)]
    pub sweeps: Vec<PathBuf>,
    /// The entrants, in display order.
    pub entrants: Vec<EntrantFile>,
    /// Single flights.
    #[serde(default)]
    pub cases: Vec<BaseConfig>,
}

/// A validated comparison, ready to fly.
#[derive(Debug, Clone)]
pub struct CompareSpec {
    /// The entrants, by name, in display order.
    pub entrants: Vec<(String, ControllerSpec)>,
    /// Single flights (each a one-sample sweep base), with the folder that
    /// resolves a relative `scenario`.
    pub cases: Vec<BaseConfig>,
    /// Folder of the spec file (resolves the cases' scenario paths).
    pub dir: PathBuf,
    /// Sweep files (resolved paths).
    pub sweeps: Vec<PathBuf>,
}

/// Reads a file holding exactly one `[controller]` table (a tuning's
/// `controller.toml`, or a scenario file: only its controller is used).
///
/// # Errors
/// The file cannot be read or has no valid `[controller]` table.
pub fn load_controller(path: &Path) -> Result<ControllerSpec, String> {
    #[derive(serde::Deserialize)]
    struct File {
        controller: ControllerSpec,
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let value: toml::Table =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let table = value
        .get("controller")
        .ok_or_else(|| format!("{}: no [controller] table", path.display()))?;
    let f: File = toml::Table::from_iter([("controller".to_string(), table.clone())])
        .try_into()
        .map_err(|e: toml::de::Error| format!("{}: controller: {e}", path.display()))?;
    Ok(f.controller)
}

/// `path` with every `name/..` pair removed (no file-system access), so a
/// sweep named `../sweeps/gust.toml` in `tuning/` shows as `sweeps/gust.toml`.
fn lexical(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match (c, out.last()) {
            (Component::CurDir, _) => {}
            (Component::ParentDir, Some(Component::Normal(_))) => {
                out.pop();
            }
            _ => out.push(c),
        }
    }
    out.iter().collect()
}

impl CompareSpec {
    /// A comparison of `entrants` on `sweeps` only (the flag form of
    /// `quadlab compare`).
    ///
    /// # Errors
    /// Fewer than two entrants, or a name listed twice.
    pub fn new(
        entrants: Vec<(String, ControllerSpec)>,
        sweeps: Vec<PathBuf>,
    ) -> Result<Self, FieldError> {
        let spec = Self {
            entrants,
            cases: Vec::new(),
            dir: PathBuf::new(),
            sweeps,
        };
        spec.validate()?;
        Ok(spec)
    }

    /// Reads and validates a spec file.
    ///
    /// # Errors
    /// One line naming the file, the field, the value and what is allowed.
    pub fn load(path: &Path) -> Result<Self, String> {
        let origin = path.display();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{origin}: {e}"))?;
        let file: SpecFile = toml::from_str(&text)
            .map_err(|e| format!("{origin}: {}", e.to_string().trim().replace('\n', " ")))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut entrants = Vec::new();
        for (i, e) in file.entrants.iter().enumerate() {
            let spec = load_controller(&dir.join(&e.file))
                .map_err(|m| format!("{origin}: entrants[{i}].file: {m}"))?;
            entrants.push((e.name.clone(), spec));
        }
        let spec = Self {
            entrants,
            cases: file.cases,
            sweeps: file.sweeps.iter().map(|s| lexical(&dir.join(s))).collect(),
            dir,
        };
        spec.validate().map_err(|e| format!("{origin}: {e}"))?;
        Ok(spec)
    }

    fn validate(&self) -> Result<(), FieldError> {
        if self.entrants.len() < 2 {
            return Err(FieldError::new(
                "entrants",
                self.entrants.len(),
                "must list at least two entrants",
            ));
        }
        for (i, (name, _)) in self.entrants.iter().enumerate() {
            if self.entrants[..i].iter().any(|(n, _)| n == name) {
                return Err(FieldError::new(
                    format!("entrants[{i}].name"),
                    name,
                    "is listed twice; give each entrant its own name",
                ));
            }
        }
        if self.cases.is_empty() && self.sweeps.is_empty() {
            return Err(FieldError::new(
                "sweeps",
                "[]",
                "give at least one sweep or one case to fly",
            ));
        }
        Ok(())
    }
}
