//! The plant: parameters, state layout, nonlinear rigid-body dynamics, the
//! rotor mixer, actuators (rotor-speed limits, motor lag) and the hover
//! linearization. Conventions are those of `docs/CONVENTIONS.md` (z up, ZYX Euler
//! angles, state in the paper's eq. (13) order).

pub mod actuator;
pub mod actuator_lanes;
pub mod atan2;
pub mod dynamics;
pub mod dynamics_lanes;
pub mod lanes;
pub mod linearization;
pub mod mixer;
pub mod params;
pub mod state;
pub mod trig;

pub use actuator::{Actuator, ActuatorConfig, Demand, LagFree};
pub use dynamics::{External, RigidBody};
pub use linearization::{LinearModel, finite_difference_jacobian, hover_linearization};
pub use mixer::{Allocation, Mixer};
pub use params::QuadParams;
pub use state::{Input, StateVec};
