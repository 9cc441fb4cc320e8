//! The controllers behind [`crate::sim::Controller`], one file per kind,
//! and the registry that builds one from a scenario's `[controller]` table
//! ([`ControllerSpec`]).
//!
//! Adding a controller is one new file here — its options type with
//! [`ControllerKind`] (name, validation, `build`, optionally its linear
//! model) and the controller with [`crate::sim::Controller`] — plus one
//! line in the `registry!` call below. `gain.rs` is the smallest complete
//! example.

mod cascade_lanes;
pub mod lanes;
pub mod linear;
mod lqr_lanes;
pub mod pid;
mod pid_lanes;
#[macro_use]
pub mod registry;

registry! {
    /// Constant hover thrust (open loop).
    hover => Hover(hover::HoverOptions),
    /// The paper's six-loop PID cascade.
    cascade => Pid(Box<cascade::CascadeOptions>),
    /// LQR (continuous or discrete design).
    lqr => Lqr(lqr::LqrOptions),
    /// LQR with integral action (LQI), optionally motor-lag and delay aware.
    lqi => Lqi(Box<lqi::LqiOptions>),
    /// A fixed state-feedback gain from the scenario file.
    gain => Gain(Box<gain::GainOptions>),
}

pub use hover::HoverController;
pub use linear::LinearController;
pub use registry::{ControlError, ControllerKind, DesignContext};
