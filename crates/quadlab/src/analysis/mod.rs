//! Analysis of flights: the metrics of one flight channel by channel
//! ([`flight`]) and the few of them a sweep's row records ([`headline`]), the stability of the linear closed loops ([`stability`]) and
//! the margins report of a loop ([`margins_json`]).
//! the margins of every controller's loops ([`loops`]) and their summary
//! in a few numbers ([`loop_robustness`]).
//! The signal metrics themselves (step, regulation, peaks, integrals) live in
//! the `quadlab-signal` crate and are re-exported here.

pub mod flight;
pub mod headline;
pub mod lagged;
pub mod loop_robustness;
pub mod loops;
pub mod margins_json;
pub mod stability;

pub use flight::{ChannelMetrics, FlightMetrics, ReferenceFit, SuccessBands, flight_metrics};
pub use headline::{ChannelHeadline, Headline, headline};
pub use quadlab_signal::{
    CrossingTime, MetricsError, PeakCount, Record, RegulationInfo, SignalCsvError, StepInfo,
    StepInfoOptions, TimeAxis, band_settling_time, iae, integral, ise, itae, overshoot_peaks,
    overshoot_peaks_with_hysteresis, peaks, read_signal, regulation_info, signal_csv, step,
    step_info, trapz,
};
