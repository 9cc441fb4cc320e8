//! Flying a scenario: the plant, actuator, controller, sensor and
//! disturbances it names composed into one flight ([`run`]), the twin flight
//! that measures how far a flight survives a rounding-level change
//! ([`twin`]), and the two files of a flight: the trajectory CSV
//! ([`trajectory_csv`]) and `metrics.json` ([`summary`]).

pub mod batch;
pub mod run;
pub mod summary;
pub mod trajectory_csv;
pub mod twin;

pub use run::{
    RunError, control_loop, derive_seed, headline, metrics, run, run_controller, run_with_design,
    sampled_data_check,
};
pub use summary::RunSummary;
pub use twin::Sensitivity;
