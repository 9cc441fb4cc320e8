//! Built-in presets: the paper's three flight cases (Section VI), and the
//! robustness examples of `scenarios/` (embedded).
//!
//! - `paper-case1`: zero initial state, altitude step to 0.45 m at t = 0
//!   ("pure thrust input"; 0.45 is where the paper's PID settles);
//! - `paper-case2`: initial state `[1 1 0.2 1 1 0 1 1 1 1 1 1]` read in
//!   eq. (13) order (φ = θ = 1 rad), altitude reference 0.45 m, all others 0
//!   (x and y references given explicitly: a channel not named holds its
//!   start);
//! - `paper-case3`: zero initial state, altitude 0.45 m and yaw 0.5 rad.
//!
//! The paper ran Simulink in continuous time; its LQR's fastest pole is near
//! −2.9·10⁴ rad/s, so the presets fly at a plant step and control period of
//! 20 µs (50 kHz), where the sampled-data loop with the paper's gains is
//! stable, and log at 1 kHz. Each preset is also shipped as
//! `scenarios/<name>.toml`; a test holds the two identical.

use super::file::Scenario;
use crate::analysis::SuccessBands;
use crate::controllers::ControllerSpec;
use crate::disturbances::DisturbanceConfig;
use crate::model::{ActuatorConfig, QuadParams, StateVec};
use crate::plants::PlantKind;
use crate::sensors::SensorConfig;
use crate::sim::reference::RefChannel;
use crate::sim::{Bounds, ChannelProfile, MemoryBudget, Setpoints, SimConfig};

/// Names of the built-in presets.
pub const PRESET_NAMES: [&str; 7] = [
    "paper-case1",
    "paper-case2",
    "paper-case3",
    "gust",
    "mass-plus-30",
    "noisy-sensors",
    "saturating-step",
];

/// The robustness examples: the files of `scenarios/`, embedded so the
/// binary runs them from any folder.
pub const ROBUSTNESS_PRESETS: [(&str, &str); 4] = [
    ("gust", include_str!("../../../../scenarios/gust.toml")),
    (
        "mass-plus-30",
        include_str!("../../../../scenarios/mass-plus-30.toml"),
    ),
    (
        "noisy-sensors",
        include_str!("../../../../scenarios/noisy-sensors.toml"),
    ),
    (
        "saturating-step",
        include_str!("../../../../scenarios/saturating-step.toml"),
    ),
];

/// Plant step and control period of the paper presets (s).
pub const PAPER_DT: f64 = 2e-5;
/// Duration of the paper presets (s).
pub const PAPER_DURATION: f64 = 15.0;
/// Plant steps between logged samples of the paper presets (1 kHz).
pub const PAPER_LOG_EVERY: usize = 50;
/// Altitude reference of every paper case (m).
pub const PAPER_Z_REF: f64 = 0.45;
/// Yaw reference of case 3 (rad).
pub const PAPER_PSI_REF: f64 = 0.5;

/// The preset called `name`, if any.
pub fn preset(name: &str) -> Option<Scenario> {
    if let Some((_, text)) = ROBUSTNESS_PRESETS.iter().find(|(n, _)| *n == name) {
        // The embedded files are tested to parse (tests/paper_presets.rs).
        return Scenario::from_toml(text, name, name).ok();
    }
    let z_step = ChannelProfile::Step {
        value: PAPER_Z_REF,
        time: 0.0,
        initial: 0.0,
    };
    let (description, x0, reference) = match name {
        "paper-case1" => (
            "Paper case 1: pure thrust input, zero initial state, z reference 0.45 m",
            StateVec::zeros(),
            Setpoints::new().with(RefChannel::Z, z_step),
        ),
        "paper-case2" => (
            "Paper case 2: pure thrust input from [1 1 0.2 1 1 0 1 1 1 1 1 1] (eq. 13 order)",
            StateVec::from_column_slice(&[
                1.0, 1.0, 0.2, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0,
            ]),
            Setpoints::new()
                .with(RefChannel::Z, z_step)
                .with(RefChannel::X, ChannelProfile::Constant { value: 0.0 })
                .with(RefChannel::Y, ChannelProfile::Constant { value: 0.0 }),
        ),
        "paper-case3" => (
            "Paper case 3: thrust and yaw input, zero initial state, z 0.45 m, psi 0.5 rad",
            StateVec::zeros(),
            Setpoints::new().with(RefChannel::Z, z_step).with(
                RefChannel::Psi,
                ChannelProfile::Step {
                    value: PAPER_PSI_REF,
                    time: 0.0,
                    initial: 0.0,
                },
            ),
        ),
        _ => return None,
    };
    Some(Scenario {
        name: name.to_string(),
        description: description.to_string(),
        plant: PlantKind::Linear,
        params: QuadParams::default(),
        sim: SimConfig {
            dt: PAPER_DT,
            control_period: PAPER_DT,
            duration: PAPER_DURATION,
            log_every: PAPER_LOG_EVERY,
            bounds: Bounds::default(),
        },
        reference: reference.holding(&x0),
        x0,
        success: SuccessBands::default(),
        controller: ControllerSpec::Pid(Box::default()),
        actuator: ActuatorConfig::default(),
        design_params: QuadParams::default(),
        disturbance: DisturbanceConfig::default(),
        sensor: SensorConfig::default(),
        seed: 0,
        memory: MemoryBudget::default(),
    })
}
