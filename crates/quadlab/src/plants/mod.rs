//! The plants a scenario can fly, behind [`crate::sim::Plant`]: the
//! paper's linear model about hover ([`LinearPlant`]), the nonlinear rigid
//! body with a quaternion attitude ([`QuaternionPlant`], `nonlinear`) and
//! the paper's Euler-angle equations of it ([`EulerPlant`],
//! `nonlinear-euler`, singular at |θ| = 90°). A new plant is one file here,
//! one [`PlantKind`] variant and one arm where scenarios build their plant
//! (`flight::fly`).

mod euler;
mod euler_lanes;
#[cfg(test)]
mod lane_cases;
mod linear;
mod linear_lanes;
pub mod quaternion;
mod quaternion_lanes;

pub use euler::EulerPlant;
pub use euler_lanes::EulerLanes;
pub use linear::LinearPlant;
pub use linear_lanes::LinearLanes;
pub use quaternion::QuaternionPlant;
pub use quaternion_lanes::QuaternionLanes;

use serde::{Deserialize, Serialize};

/// Which plant a scenario flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantKind {
    /// The linear model about hover (what the paper most likely simulated).
    Linear,
    /// The nonlinear rigid body, attitude as a unit quaternion.
    Nonlinear,
    /// The nonlinear rigid body in the paper's Euler angles; stops at the
    /// pitch singularity.
    NonlinearEuler,
}

impl PlantKind {
    /// The name used in files and on the CLI.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Nonlinear => "nonlinear",
            Self::NonlinearEuler => "nonlinear-euler",
        }
    }

    /// The plant called `name` in files and on the CLI.
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Linear, Self::Nonlinear, Self::NonlinearEuler]
            .into_iter()
            .find(|k| k.name() == name)
    }
}
