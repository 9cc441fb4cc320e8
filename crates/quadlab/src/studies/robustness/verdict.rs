//! The verdict on the paper's "LQR is more robust than PID" (Sections I and
//! VII), from two independent kinds of evidence that must agree.
//!
//! **Flights.** The pooled Monte Carlo success rate of each controller over
//! every example sweep, `k/n` with its 95 % Wilson interval
//! ([`super::pooled_rate`]). Controller A's rate is *higher* than B's when
//! A's interval lies wholly above B's (`A.low > B.high`), *lower* when it
//! lies wholly below (`A.high < B.low`), and the sweeps cannot tell when
//! the intervals overlap.
//!
//! **Margins.** For each controller two disk margins of the loop it flies
//! ([`super::margins`]: sampled at the control period, with the scenario's
//! motor lag and sensor delay, about hover of the scenario's plant): the
//! multiloop disk margin α at the plant input (all four wrench channels
//! perturbed at once) and the smallest loop-at-a-time disk margin α at the
//! measured output, each the **smallest over the example scenarios** (an
//! unstable loop counts as 0). Disk margins, not classical gain and phase
//! margins, because they bound simultaneous gain *and* phase variations: a
//! loop with infinite classical margins can still pass close to −1 between
//! the gain and phase crossings (see the tests). A's margins are *larger*
//! when both of A's margins are at least B's and one exceeds it by more than
//! [`MARGIN_RESOLUTION`] (relative), *smaller* in the mirror case, *equal*
//! when both are within it, *mixed* otherwise.
//!
//! **Verdict** "A is more robust than B":
//! * **holds** when A's rate is higher *and* A's margins are larger;
//! * **does not hold** when A's rate is lower and its margins are not
//!   larger, or its margins are smaller and its rate is not higher;
//! * **the evidence disagrees** when one says higher/larger and the other
//!   lower/smaller (the linear margins about hover miss what decides the
//!   flights — saturation, large excursions — or the reverse);
//! * **undecided** otherwise (overlapping intervals without smaller
//!   margins, or a higher rate with equal or mixed margins).

use serde::Serialize;

use super::factors::Rate;
use super::margins::ControllerRobustness;

/// Disk margins within this relative difference count as equal: α is
/// computed from one linearization about hover, so the verdict does not
/// rest on differences of a few percent.
pub const MARGIN_RESOLUTION: f64 = 0.05;

/// How two controllers' Monte Carlo rates compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RateComparison {
    /// A's interval lies wholly above B's.
    Higher,
    /// A's interval lies wholly below B's.
    Lower,
    /// The intervals overlap.
    Overlap,
}

/// How two controllers' margins compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MarginComparison {
    /// Both of A's margins at least B's, one clearly larger.
    Larger,
    /// Both of A's margins at most B's, one clearly smaller.
    Smaller,
    /// Both within [`MARGIN_RESOLUTION`].
    Equal,
    /// One larger, the other smaller.
    Mixed,
}

/// The verdict (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RobustnessVerdict {
    /// Higher rate and larger margins.
    Holds,
    /// Lower rate or smaller margins, the other not contradicting.
    DoesNotHold,
    /// One kind of evidence says more robust, the other less.
    EvidenceDisagrees,
    /// Neither decides.
    Undecided,
}

impl RobustnessVerdict {
    /// Report wording.
    pub fn label(self) -> &'static str {
        match self {
            Self::Holds => "holds",
            Self::DoesNotHold => "does not hold",
            Self::EvidenceDisagrees => "the margins and the flights disagree",
            Self::Undecided => "undecided",
        }
    }
}

/// A controller's margin evidence: the smallest over the scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MarginEvidence {
    /// Smallest multiloop disk margin at the plant input.
    pub input_disk_margin: f64,
    /// Smallest loop-at-a-time disk margin at the measured output.
    pub output_disk_margin: f64,
    /// Scenarios whose flown loop is unstable.
    pub unstable_in: usize,
    /// Scenarios looked at.
    pub scenarios: usize,
}

impl MarginEvidence {
    /// The evidence of `controller` from the study's margins (every
    /// scenario it was analysed in).
    pub fn of(margins: &[ControllerRobustness], controller: &str) -> Self {
        let mine: Vec<&ControllerRobustness> = margins
            .iter()
            .filter(|m| m.controller == controller)
            .collect();
        let min = |f: fn(&ControllerRobustness) -> f64| {
            mine.iter().map(|m| f(m)).fold(f64::INFINITY, f64::min)
        };
        Self {
            input_disk_margin: if mine.is_empty() {
                0.0
            } else {
                min(|m| m.flown.input_disk_margin)
            },
            output_disk_margin: if mine.is_empty() {
                0.0
            } else {
                min(|m| m.flown.output_disk_margin)
            },
            unstable_in: mine.iter().filter(|m| !m.flown.stable()).count(),
            scenarios: mine.len(),
        }
    }
}

/// The claim "`a` is more robust than `b`", judged, with the numbers it
/// rests on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustnessClaim {
    /// The controller claimed more robust.
    pub a: String,
    /// The one it is compared with.
    pub b: String,
    /// A's pooled Monte Carlo rate.
    pub rate_a: Rate,
    /// B's pooled Monte Carlo rate.
    pub rate_b: Rate,
    /// A's margins.
    pub margins_a: MarginEvidence,
    /// B's margins.
    pub margins_b: MarginEvidence,
    /// The rates compared.
    pub rates: RateComparison,
    /// The margins compared.
    pub margins: MarginComparison,
    /// The verdict.
    pub verdict: RobustnessVerdict,
}

/// Compares two Wilson intervals (module docs).
pub fn compare_rates(a: &Rate, b: &Rate) -> RateComparison {
    if a.low > b.high {
        RateComparison::Higher
    } else if a.high < b.low {
        RateComparison::Lower
    } else {
        RateComparison::Overlap
    }
}

/// `1`, `−1` or `0`: `x` clearly above, below or within
/// [`MARGIN_RESOLUTION`] of `y`.
fn order(x: f64, y: f64) -> i8 {
    let scale = x.abs().max(y.abs());
    if (x - y).abs() <= MARGIN_RESOLUTION * scale {
        0
    } else if x > y {
        1
    } else {
        -1
    }
}

/// Compares two controllers' margins (module docs).
pub fn compare_margins(a: &MarginEvidence, b: &MarginEvidence) -> MarginComparison {
    let o = [
        order(a.input_disk_margin, b.input_disk_margin),
        order(a.output_disk_margin, b.output_disk_margin),
    ];
    match (o.contains(&1), o.contains(&-1)) {
        (true, false) => MarginComparison::Larger,
        (false, true) => MarginComparison::Smaller,
        (false, false) => MarginComparison::Equal,
        (true, true) => MarginComparison::Mixed,
    }
}

/// The verdict from the two comparisons (module docs).
pub fn verdict(rates: RateComparison, margins: MarginComparison) -> RobustnessVerdict {
    use MarginComparison as M;
    use RateComparison as R;
    match (rates, margins) {
        (R::Higher, M::Larger) => RobustnessVerdict::Holds,
        (R::Higher, M::Smaller) | (R::Lower, M::Larger) => RobustnessVerdict::EvidenceDisagrees,
        (R::Lower, _) | (_, M::Smaller) => RobustnessVerdict::DoesNotHold,
        _ => RobustnessVerdict::Undecided,
    }
}

/// Judges "`a` is more robust than `b`".
pub fn judge(
    a: &str,
    b: &str,
    (rate_a, rate_b): (Rate, Rate),
    (margins_a, margins_b): (MarginEvidence, MarginEvidence),
) -> RobustnessClaim {
    let rates = compare_rates(&rate_a, &rate_b);
    let margins = compare_margins(&margins_a, &margins_b);
    RobustnessClaim {
        a: a.to_string(),
        b: b.to_string(),
        rate_a,
        rate_b,
        margins_a,
        margins_b,
        rates,
        margins,
        verdict: verdict(rates, margins),
    }
}

impl RobustnessClaim {
    /// One sentence with the verdict and every number it rests on.
    pub fn sentence(&self) -> String {
        let (a, b) = (self.a.to_uppercase(), self.b.to_uppercase());
        let m = |e: &MarginEvidence| {
            format!(
                "disk margin {:.3} at the plant input, {:.3} at the measured output{}",
                e.input_disk_margin,
                e.output_disk_margin,
                if e.unstable_in > 0 {
                    format!(
                        " (flown loop unstable in {} of {} scenarios)",
                        e.unstable_in, e.scenarios
                    )
                } else {
                    String::new()
                }
            )
        };
        let rates = match self.rates {
            RateComparison::Higher => "higher than",
            RateComparison::Lower => "lower than",
            RateComparison::Overlap => "not distinguishable from",
        };
        let margins = match self.margins {
            MarginComparison::Larger => "larger than",
            MarginComparison::Smaller => "smaller than",
            MarginComparison::Equal => "equal to",
            MarginComparison::Mixed => "neither larger nor smaller than",
        };
        format!(
            "\"{a} is more robust than {b}\": **{}**. Monte Carlo success {a} {} is {rates} {b} {}; {a}'s margins ({}) are {margins} {b}'s ({}).",
            self.verdict.label(),
            self.rate_a,
            self.rate_b,
            m(&self.margins_a),
            m(&self.margins_b),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::margins::{LoopSystem, MarginOptions, loop_margins};
    use crate::studies::robustness::factors::wilson;
    use nalgebra::DMatrix;

    fn evidence(input: f64, output: f64) -> MarginEvidence {
        MarginEvidence {
            input_disk_margin: input,
            output_disk_margin: output,
            unstable_in: 0,
            scenarios: 4,
        }
    }

    #[test]
    fn both_kinds_of_evidence_must_agree() {
        let (hi, lo) = (wilson(90, 100), wilson(20, 100));
        let (big, small) = (evidence(0.8, 0.9), evidence(0.3, 0.4));
        let v = |r, m| judge("lqr", "pid", r, m).verdict;
        assert_eq!(v((hi, lo), (big, small)), RobustnessVerdict::Holds);
        assert_eq!(v((lo, hi), (small, big)), RobustnessVerdict::DoesNotHold);
        // Margins say robust, the Monte Carlo says otherwise.
        assert_eq!(
            v((lo, hi), (big, small)),
            RobustnessVerdict::EvidenceDisagrees
        );
        assert_eq!(
            v((hi, lo), (small, big)),
            RobustnessVerdict::EvidenceDisagrees
        );
        // Overlapping intervals decide nothing, unless the margins are smaller.
        let (a, b) = (wilson(5, 10), wilson(6, 10));
        assert_eq!(compare_rates(&a, &b), RateComparison::Overlap);
        assert_eq!(v((a, b), (big, small)), RobustnessVerdict::Undecided);
        assert_eq!(v((a, b), (small, big)), RobustnessVerdict::DoesNotHold);
        // A higher rate with mixed margins is not enough.
        let mixed = evidence(0.9, 0.2);
        assert_eq!(compare_margins(&mixed, &small), MarginComparison::Mixed);
        assert_eq!(v((hi, lo), (mixed, small)), RobustnessVerdict::Undecided);
        // Differences within the resolution are equal.
        let near = evidence(0.8 * (1.0 + MARGIN_RESOLUTION / 2.0), 0.9);
        assert_eq!(compare_margins(&near, &big), MarginComparison::Equal);
        // An unstable flown loop counts as margin 0, hence smaller.
        assert_eq!(
            compare_margins(&evidence(0.0, 0.0), &small),
            MarginComparison::Smaller
        );
    }

    #[test]
    fn the_sentence_states_the_numbers_it_rests_on() {
        let c = judge(
            "lqr",
            "pid",
            (wilson(20, 100), wilson(90, 100)),
            (evidence(0.812, 0.9), evidence(0.3, 0.4)),
        );
        let s = c.sentence();
        assert!(s.contains("the margins and the flights disagree"), "{s}");
        assert!(s.contains("20/100") && s.contains("90/100"), "{s}");
        assert!(s.contains("0.812") && s.contains("0.300"), "{s}");
    }

    /// A 2×2 loop with infinite loop-at-a-time gain and phase margins but a
    /// multiloop disk margin of 0.1 (MATLAB's spinning-satellite example of
    /// `diskmargin`), against a decoupled pair of `2/(s(s+2))` loops with
    /// finite classical margins.
    #[test]
    fn the_verdict_reads_disk_margins_not_classical_ones() {
        let satellite = LoopSystem::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 10.0, -10.0, 0.0]),
            DMatrix::from_row_slice(2, 2, &[1.0, -2.0, 0.0, 1.0]),
            DMatrix::from_row_slice(2, 2, &[1.0, 10.0, -10.0, 1.0]),
            DMatrix::zeros(2, 2),
            None,
        )
        .unwrap();
        let mut a = DMatrix::zeros(4, 4);
        let mut b = DMatrix::zeros(4, 2);
        let mut c = DMatrix::zeros(2, 4);
        for k in 0..2 {
            // x1' = x2, x2' = −2 x2 + u, y = 2 x1: L = 2/(s(s + 2)).
            a[(2 * k, 2 * k + 1)] = 1.0;
            a[(2 * k + 1, 2 * k + 1)] = -2.0;
            b[(2 * k + 1, k)] = 1.0;
            c[(k, 2 * k)] = 2.0;
        }
        let plain = LoopSystem::new(a, b, c, DMatrix::zeros(2, 2), None).unwrap();
        let opts = MarginOptions::default();
        let (rs, rp) = (
            loop_margins(&satellite, &opts).unwrap(),
            loop_margins(&plain, &opts).unwrap(),
        );
        // Classically the satellite looks better: no phase crossing limits
        // its gain either way and its phase margins are 90° or more (none on
        // the first channel), while the plain loops have 65.5°.
        for l in &rs.loops {
            let c = &l.classical;
            assert_eq!((c.gain_margin_upper, c.gain_margin_lower), (None, None));
            assert!(
                c.phase_margin_deg.is_none_or(|p| p.abs() >= 90.0 - 1e-9),
                "{c:?}"
            );
        }
        let pm = rp.loops[0].classical.phase_margin_deg.unwrap();
        assert!((pm - 65.53).abs() < 0.01, "{pm}");
        let ev = |r: &crate::linalg::margins::MarginReport| {
            evidence(
                r.multiloop_disk.alpha,
                r.loops
                    .iter()
                    .map(|l| l.disk.alpha)
                    .fold(f64::INFINITY, f64::min),
            )
        };
        let (es, ep) = (ev(&rs), ev(&rp));
        assert!(es.input_disk_margin < 0.11, "{es:?}");
        // The verdict sees the satellite's small simultaneous disk margin.
        assert_ne!(compare_margins(&es, &ep), MarginComparison::Larger);
        let c = judge("sat", "plain", (wilson(9, 10), wilson(1, 10)), (es, ep));
        assert_ne!(c.verdict, RobustnessVerdict::Holds, "{}", c.sentence());
    }
}
