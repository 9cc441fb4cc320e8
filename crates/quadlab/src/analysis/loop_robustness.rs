//! A loop's robustness in a few numbers, as the robustness verdict, the
//! robustness report and the tuning constraints use them: two disk margins
//! (Seiler, Packard & Gahinet 2020) — the multiloop disk margin at the plant
//! input (all four wrench channels perturbed at once) and the smallest
//! loop-at-a-time disk margin at the measured output — plus the smallest
//! phase margin over the plant-input channels and the plant-input channel
//! with the smallest disk margin, with its phase and delay margins. A loop
//! whose closed loop is unstable has no margin: it is summarized by its most
//! unstable pole and counts as margin 0.

use serde::Serialize;

use super::loops::{BreakPoint, ControlLoop, LoopAnalysis, LoopForm};
use super::stability::StabilityError;
use crate::linalg::margins::{MarginError, MarginOptions};

/// The plant-input channel with the smallest loop-at-a-time disk margin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WeakestChannel {
    /// F, τφ, τθ or τψ.
    pub channel: &'static str,
    /// Its disk margin α.
    pub disk_margin: f64,
    /// Its phase margin (degrees; `None`: no gain crossing).
    pub phase_margin_deg: Option<f64>,
    /// Its delay margin (s; `None`: no gain crossing).
    pub delay_margin_s: Option<f64>,
}

/// One loop variant, summarized.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoopRobustness {
    /// The most unstable closed-loop pole `[re, im]` (z-plane for a sampled
    /// loop) when the closed loop is unstable; `None` when it is stable.
    pub unstable_pole: Option<[f64; 2]>,
    /// Multiloop disk margin α at the plant input (0 when unstable; finite
    /// values only: an infinite α is capped at `f64::MAX`).
    pub input_disk_margin: f64,
    /// Smallest loop-at-a-time disk margin α at the measured output (0 when
    /// unstable).
    pub output_disk_margin: f64,
    /// The plant-input channel with the smallest disk margin (`None` when
    /// unstable).
    pub weakest_input: Option<WeakestChannel>,
    /// Smallest `|phase margin|` over the plant-input channels (degrees;
    /// `None` when unstable or no channel has a gain crossing).
    pub input_phase_margin_deg: Option<f64>,
}

impl LoopRobustness {
    /// Whether the closed loop is stable.
    pub fn stable(&self) -> bool {
        self.unstable_pole.is_none()
    }

    fn unstable(re: f64, im: f64) -> Self {
        Self {
            unstable_pole: Some([re, im]),
            input_disk_margin: 0.0,
            output_disk_margin: 0.0,
            weakest_input: None,
            input_phase_margin_deg: None,
        }
    }
}

fn finite(alpha: f64) -> f64 {
    alpha.min(f64::MAX)
}

/// The summary of `l`'s loops of `form`; `None` when the form does not exist.
///
/// # Errors
/// A margin analysis fails for another reason than instability.
pub fn loop_robustness(
    l: &ControlLoop,
    form: LoopForm,
) -> Result<Option<LoopRobustness>, StabilityError> {
    let analyse = |at| l.analyse(form, at, &MarginOptions::default());
    let (input, output) = match (
        analyse(BreakPoint::PlantInput),
        analyse(BreakPoint::MeasuredOutput),
    ) {
        (Ok(Some(i)), Ok(Some(o))) => (i, o),
        (Ok(None), _) | (_, Ok(None)) => return Ok(None),
        (Err(StabilityError::Margins(MarginError::UnstableClosedLoop { re, im, .. })), _)
        | (_, Err(StabilityError::Margins(MarginError::UnstableClosedLoop { re, im, .. }))) => {
            return Ok(Some(LoopRobustness::unstable(re, im)));
        }
        (Err(e), _) | (_, Err(e)) => return Err(e),
    };
    Ok(Some(summarize(&input, &output)))
}

/// The summary of a stable loop's analyses at the plant input and at the
/// measured output.
pub fn summarize(input: &LoopAnalysis, output: &LoopAnalysis) -> LoopRobustness {
    let weakest_input = input
        .report
        .loops
        .iter()
        .min_by(|a, b| a.disk.alpha.total_cmp(&b.disk.alpha))
        .map(|l| WeakestChannel {
            channel: input
                .channels
                .iter()
                .find(|(i, _)| *i == l.channel)
                .map_or("?", |(_, n)| n),
            disk_margin: finite(l.disk.alpha),
            phase_margin_deg: l.classical.phase_margin_deg,
            delay_margin_s: l.classical.delay_margin_s,
        });
    let output_disk_margin = output
        .report
        .loops
        .iter()
        .map(|l| l.disk.alpha)
        .fold(f64::INFINITY, f64::min);
    let input_phase_margin_deg = input
        .report
        .loops
        .iter()
        .filter_map(|l| l.classical.phase_margin_deg.map(f64::abs))
        .min_by(f64::total_cmp);
    LoopRobustness {
        unstable_pole: None,
        input_disk_margin: finite(input.report.multiloop_disk.alpha),
        output_disk_margin: finite(output_disk_margin),
        weakest_input,
        input_phase_margin_deg,
    }
}
