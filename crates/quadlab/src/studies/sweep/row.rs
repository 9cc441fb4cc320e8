//! One flight of a sweep as a `flights.csv` row.
//!
//! Columns, in order: `sample`, `level` (index into `levels`), `scale` (the
//! level's value), `seed` (master seed), `stream` (first ChaCha stream of
//! the sample; parameter `j` uses `stream + j`), the drawn `mass`, `ixx`,
//! `iyy`, `izz`, `kf`, `km`, `motor_time_constant`, `controller`, `status`
//! (`completed`, `diverged` or `error`), `diverged_time` (s, empty unless
//! diverged), `reason` (why it diverged or failed), `success` (1 when the
//! flight completed and every reference channel entered and stayed in its
//! band around the reference — 2 % of the step for a step, the scenario's
//! `[success]` band for a held channel — and every regulation channel
//! settled at its target, else 0; see
//! [`crate::analysis::FlightMetrics::success`]),
//! then the metrics of [`METRICS`] (the figures of
//! [`crate::analysis::headline`]). Metric cells are empty when the metric
//! is undefined (e.g. a settling time never reached, overshoot of a channel
//! that had nothing to do) and for flights that did not complete.
//!
//! Numbers use Rust's shortest round-trip formatting, so a value read back
//! is bit-identical to the one written.

use serde::Serialize;

use crate::analysis::Headline;

/// Metric columns: name and what it is. `stepinfo` figures are about the
/// channel's own final value; `_to_ref`, `_steady_state_error` and
/// `_reached` are about the reference.
pub const METRICS: [(&str, &str); 21] = [
    (
        "z_settling_time",
        "z stepinfo settling time to its own final value (2 %, s)",
    ),
    (
        "z_settling_time_to_ref",
        "z settling time into its band around the reference (s)",
    ),
    (
        "z_reached",
        "1 if z entered its band around the reference and stayed, else 0",
    ),
    ("z_overshoot", "z stepinfo overshoot (% of the step)"),
    (
        "z_overshoot_peaks",
        "z overshoot peaks outside the 2 % band",
    ),
    (
        "z_peak",
        "z peak excursion (|y - y0| for a step, peak |deviation| otherwise)",
    ),
    ("z_steady_state_error", "z reference minus final value (m)"),
    ("psi_settling_time", "psi stepinfo settling time (s)"),
    (
        "psi_settling_time_to_ref",
        "psi settling time into its band around the reference (s)",
    ),
    (
        "psi_reached",
        "1 if psi entered its band around the reference and stayed, else 0",
    ),
    ("psi_overshoot", "psi stepinfo overshoot (%)"),
    ("psi_overshoot_peaks", "psi overshoot peaks"),
    ("psi_peak", "psi peak excursion (rad)"),
    (
        "settling_time_max",
        "longest stepinfo settling time over step/regulation channels (s)",
    ),
    ("z_iae", "integral of |z_ref - z| (m s)"),
    ("control_effort", "integral of |U - U_hover|^2"),
    ("peak_rotor_speed", "largest commanded rotor speed (rad/s)"),
    (
        "saturated_fraction",
        "fraction of control updates the actuator clamped",
    ),
    (
        "peak_tilt_deg",
        "largest angle between body z and the vertical (deg)",
    ),
    (
        "demand_peak_rotor_speed",
        "largest rotor speed the commands need, unclamped (rad/s)",
    ),
    (
        "demand_beyond_fraction",
        "fraction of control updates needing a rotor outside [omega_min, omega_max]",
    ),
];

/// Number of metric columns.
pub const N_METRICS: usize = METRICS.len();

/// Index of a metric column by name.
pub fn metric_index(name: &str) -> Option<usize> {
    METRICS.iter().position(|(n, _)| *n == name)
}

/// How a flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightStatus {
    /// Reached the end time.
    Completed,
    /// Stopped early (non-finite state, pitch singularity, out of bounds).
    Diverged,
    /// Could not be flown.
    Error,
}

impl FlightStatus {
    fn as_str(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Diverged => "diverged",
            Self::Error => "error",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        match s {
            "completed" => Some(Self::Completed),
            "diverged" => Some(Self::Diverged),
            "error" => Some(Self::Error),
            _ => None,
        }
    }
}

/// One flight.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightRow {
    /// Sample index.
    pub sample: u64,
    /// Level index.
    pub level: usize,
    /// Level value (scale of every percentage).
    pub scale: f64,
    /// Master seed.
    pub seed: u64,
    /// First stream of the sample.
    pub stream: u64,
    /// Drawn parameters, [`super::dist::UNCERTAIN_PARAMS`] order.
    pub params: [f64; 7],
    /// Controller name.
    pub controller: String,
    /// Outcome.
    pub status: FlightStatus,
    /// When it diverged (s).
    pub diverged_time: Option<f64>,
    /// Why it diverged or failed.
    pub reason: String,
    /// Completed and settled.
    pub success: bool,
    /// [`METRICS`] values.
    pub metrics: [Option<f64>; N_METRICS],
}

/// The header row.
pub fn header() -> Vec<String> {
    let mut h: Vec<String> = ["sample", "level", "scale", "seed", "stream"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend(super::dist::UNCERTAIN_PARAMS.iter().map(|s| s.to_string()));
    h.extend(
        ["controller", "status", "diverged_time", "reason", "success"]
            .iter()
            .map(|s| s.to_string()),
    );
    h.extend(METRICS.iter().map(|(n, _)| n.to_string()));
    h
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// The metric cells of a completed flight, from its headline figures.
pub fn metric_values(h: &Headline) -> [Option<f64>; N_METRICS] {
    let (z, psi) = (&h.z, &h.psi);
    [
        z.settling,
        z.settling_to_ref,
        z.reached,
        z.overshoot,
        z.peaks,
        z.peak,
        z.sse,
        psi.settling,
        psi.settling_to_ref,
        psi.reached,
        psi.overshoot,
        psi.peaks,
        psi.peak,
        h.settling_time_max,
        z.iae,
        Some(h.control_effort),
        Some(h.peak_rotor_speed),
        Some(h.saturated_fraction),
        Some(h.peak_tilt_deg),
        Some(h.demand.peak_rotor_speed),
        Some(h.demand.beyond_fraction()),
    ]
}

impl FlightRow {
    /// The CSV cells.
    pub fn cells(&self) -> Vec<String> {
        let mut c = vec![
            self.sample.to_string(),
            self.level.to_string(),
            self.scale.to_string(),
            self.seed.to_string(),
            self.stream.to_string(),
        ];
        c.extend(self.params.iter().map(|v| v.to_string()));
        c.push(self.controller.clone());
        c.push(self.status.as_str().to_string());
        c.push(opt(self.diverged_time));
        c.push(self.reason.replace(['\n', '\r'], " "));
        c.push(if self.success { "1" } else { "0" }.to_string());
        c.extend(self.metrics.iter().map(|v| opt(*v)));
        c
    }

    /// One CSV line (with its newline).
    pub fn to_line(&self) -> Result<Vec<u8>, csv::Error> {
        let mut w = csv::Writer::from_writer(Vec::with_capacity(400));
        w.write_record(self.cells())?;
        w.into_inner().map_err(|e| e.into_error().into())
    }

    /// Parses the cells of a record; `Err` names the bad column.
    pub fn parse(rec: &csv::StringRecord) -> Result<Self, String> {
        let n = header().len();
        if rec.len() != n {
            return Err(format!("has {} columns, expected {n}", rec.len()));
        }
        let h = header();
        let get = |i: usize| rec.get(i).unwrap_or("");
        let num = |i: usize| -> Result<f64, String> {
            get(i)
                .parse::<f64>()
                .map_err(|_| format!("column {} = {:?} is not a number", h[i], get(i)))
        };
        let int = |i: usize| -> Result<u64, String> {
            get(i)
                .parse::<u64>()
                .map_err(|_| format!("column {} = {:?} is not an integer", h[i], get(i)))
        };
        let optnum = |i: usize| -> Result<Option<f64>, String> {
            if get(i).is_empty() {
                Ok(None)
            } else {
                num(i).map(Some)
            }
        };
        let mut params = [0.0; 7];
        for (j, p) in params.iter_mut().enumerate() {
            *p = num(5 + j)?;
        }
        let status = FlightStatus::parse(get(13))
            .ok_or_else(|| format!("column status = {:?} is not a status", get(13)))?;
        let mut metrics = [None; N_METRICS];
        for (j, m) in metrics.iter_mut().enumerate() {
            *m = optnum(17 + j)?;
        }
        Ok(Self {
            sample: int(0)?,
            level: int(1)? as usize,
            scale: num(2)?,
            seed: int(3)?,
            stream: int(4)?,
            params,
            controller: get(12).to_string(),
            status,
            diverged_time: optnum(14)?,
            reason: get(15).to_string(),
            success: get(16) == "1",
            metrics,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_exactly() {
        let row = FlightRow {
            sample: 3,
            level: 1,
            scale: 0.1,
            seed: 42,
            stream: 48,
            params: [1.1, 0.0035, 0.0035, 0.005, 9.8e-6, 1.6e-7, 0.03],
            controller: "dlqr".into(),
            status: FlightStatus::Diverged,
            diverged_time: Some(0.123),
            reason: "|z| = 1e4, exceeds\nbound".into(),
            success: false,
            metrics: [None; N_METRICS],
        };
        let line = row.to_line().unwrap();
        assert_eq!(line.iter().filter(|b| **b == b'\n').count(), 1);
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(line.as_slice());
        let rec = r.records().next().unwrap().unwrap();
        assert_eq!(rec.len(), header().len());
        let back = FlightRow::parse(&rec).unwrap();
        assert_eq!(back.params, row.params);
        assert_eq!(back.reason, "|z| = 1e4, exceeds bound");
        assert_eq!(back.diverged_time, Some(0.123));
        assert_eq!(back.to_line().unwrap(), line);
    }
}
