//! Simulation: the contracts of the pieces a flight is made of ([`Plant`],
//! [`Controller`], [`Sensor`], [`Disturbance`], [`ReferenceSignal`]), the
//! fixed-step RK4 integrator, the engine (plant step vs control period,
//! zero-order hold), the trajectory log and the run status. The
//! implementations live one folder up: `plants/`, `controllers/`,
//! `sensors/`, `disturbances/`.

pub mod batch;
pub mod columns;
pub mod controller;
pub mod disturbance;
pub mod engine;
pub mod log;
pub mod plant;
pub mod reference;
pub mod rk4;
pub mod sensor;
pub mod status;

pub use columns::ColumnLog;
pub use controller::Controller;
pub use disturbance::{Calm, Disturbance};
pub use engine::{Bounds, PlantStep, SimConfig, SimError, SimResult, Simulation};
pub use log::{MemoryBudget, Trajectory};
pub use plant::Plant;
pub use reference::{ChannelProfile, ReferenceSignal, Setpoints};
pub use sensor::{PerfectSensor, Sensor};
pub use status::{Divergence, RunStatus};
