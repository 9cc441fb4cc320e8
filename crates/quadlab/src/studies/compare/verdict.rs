//! Success intervals and the verdicts of the fair comparison, computed from
//! the flights: never written by hand.
//!
//! Per sweep: an entrant whose Wilson 95 % interval lies entirely above
//! every other's is better; otherwise, if the success counts are equal, the
//! entrant with the lower median control effort *and* z settling time to
//! the reference is better; otherwise it is a tie. Per single flight (a
//! case): who succeeded, then the same effort-and-settling rule among
//! equal outcomes. Overall: the pooled sweep successes with their
//! intervals, and how many sweeps each entrant won.

use crate::studies::sweep::row::metric_index;
use crate::studies::sweep::summary::Group;

/// z of the two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of `k` successes in `n` trials at 95 %,
///
/// ```text
/// (p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n),   z = 1.96
/// ```
///
/// (E. B. Wilson, *J. Amer. Statist. Assoc.* 22 (1927) 209–212).
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let center = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    ((center - half).max(0.0), (center + half).min(1.0))
}

/// The median of metric `name` over a group's completed flights.
pub fn median(g: &Group, name: &str) -> Option<f64> {
    metric_index(name)
        .and_then(|i| g.metrics.0.get(i))
        .and_then(|m| m.median)
}

/// The entrant (index) among `among` with both a lower median control
/// effort and a lower median z settling time than every other there.
fn cheaper_and_faster(groups: &[Group], among: &[usize]) -> Option<usize> {
    among.iter().copied().find(|&i| {
        let better = |name: &str| {
            let mine = median(&groups[i], name);
            among.iter().all(|&j| {
                j == i || matches!((mine, median(&groups[j], name)), (Some(a), Some(b)) if a < b)
            })
        };
        better("control_effort") && better("z_settling_time_to_ref")
    })
}

/// What the effort-and-settling rule says about `among` (`None`: nothing).
fn effort_sentence(groups: &[Group], among: &[usize]) -> Option<String> {
    let i = cheaper_and_faster(groups, among)?;
    let g = &groups[i];
    let show = |name: &str| median(g, name).map_or("–".into(), |v| format!("{v:.3}"));
    Some(format!(
        "{} is better: lower median control effort ({}) and z settling time to the reference ({} s)",
        g.controller,
        show("control_effort"),
        show("z_settling_time_to_ref")
    ))
}

/// The verdict of one sweep, and the index of the better entrant if any.
pub fn sweep_verdict(groups: &[Group]) -> (String, Option<usize>) {
    let iv: Vec<(f64, f64)> = groups
        .iter()
        .map(|g| wilson(g.successes, g.flights))
        .collect();
    for (i, g) in groups.iter().enumerate() {
        if iv.iter().enumerate().all(|(j, o)| j == i || iv[i].0 > o.1) {
            return (
                format!(
                    "{} is better: its success interval [{:.1}, {:.1}] % lies above every other's",
                    g.controller,
                    100.0 * iv[i].0,
                    100.0 * iv[i].1
                ),
                Some(i),
            );
        }
    }
    let all: Vec<usize> = (0..groups.len()).collect();
    if groups.windows(2).all(|w| w[0].successes == w[1].successes) {
        if let Some(s) = effort_sentence(groups, &all) {
            return (
                format!("equal success; {s}"),
                cheaper_and_faster(groups, &all),
            );
        }
    }
    (
        "a tie: the success intervals overlap (or effort and settling disagree)".to_string(),
        None,
    )
}

/// The verdict of one single flight per entrant.
pub fn case_verdict(groups: &[Group]) -> String {
    let names = |ok: bool| {
        groups
            .iter()
            .filter(|g| (g.successes > 0) == ok)
            .map(|g| {
                if ok || g.diverged == 0 {
                    g.controller.clone()
                } else {
                    format!("{} (diverged)", g.controller)
                }
            })
            .collect::<Vec<_>>()
    };
    let (won, lost) = (names(true), names(false));
    let mut s = match (won.is_empty(), lost.is_empty()) {
        (true, _) => format!("no entrant succeeds ({})", lost.join(", ")),
        (false, true) => "every entrant succeeds".to_string(),
        (false, false) => format!(
            "{} {}; {} {}",
            won.join(", "),
            if won.len() == 1 {
                "succeeds"
            } else {
                "succeed"
            },
            lost.join(", "),
            if lost.len() == 1 { "fails" } else { "fail" }
        ),
    };
    let winners: Vec<usize> = (0..groups.len())
        .filter(|&i| groups[i].successes > 0)
        .collect();
    if winners.len() > 1 {
        if let Some(e) = effort_sentence(groups, &winners) {
            s.push_str("; among them ");
            s.push_str(&e);
        }
    }
    s
}

/// Per entrant, the smallest plant-input disk margin over `loops` (one
/// slice per case or sweep, entrants in order, named by `names`) and how
/// many of those loops are unstable.
pub fn margins_sentence(names: &[String], loops: &[(&str, &[super::EntrantLoop])]) -> String {
    let parts: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let unstable = loops
                .iter()
                .filter(|(_, l)| l[c].spectral_radius.is_none_or(|r| r >= 1.0))
                .count();
            let smallest = loops
                .iter()
                .filter_map(|(at, l)| {
                    l[c].margins
                        .as_ref()
                        .and_then(|m| m.disk_margin)
                        .map(|a| (a, *at))
                })
                .min_by(|x, y| x.0.total_cmp(&y.0));
            let s = smallest.map_or("no stable loop".into(), |(a, at)| {
                format!("α = {a:.3} ({at})")
            });
            format!("{name} {s}, unstable in {unstable} of {}", loops.len())
        })
        .collect();
    format!(
        "Smallest plant-input disk margin over the loops flown: {}.",
        parts.join("; ")
    )
}

/// The pooled success of one entrant over every sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Pooled {
    /// Entrant name.
    pub controller: String,
    /// Successful flights over all sweeps.
    pub successes: usize,
    /// Flights over all sweeps.
    pub flights: usize,
    /// Wilson 95 % interval of the pooled rate.
    pub interval: (f64, f64),
    /// Sweeps the entrant was judged better on.
    pub sweeps_won: usize,
    /// Single flights (cases) it succeeded on.
    pub cases_succeeded: usize,
}

/// The overall verdict sentence from the pooled figures.
pub fn overall_verdict(pooled: &[Pooled], sweeps: usize, cases: usize) -> String {
    let pct = |p: &Pooled| {
        format!(
            "{} {}/{} [{:.1}, {:.1}] %",
            p.controller,
            p.successes,
            p.flights,
            100.0 * p.interval.0,
            100.0 * p.interval.1
        )
    };
    let pooled_text = pooled.iter().map(pct).collect::<Vec<_>>().join(", ");
    let wins = pooled
        .iter()
        .map(|p| format!("{} {} of {sweeps}", p.controller, p.sweeps_won))
        .collect::<Vec<_>>()
        .join(", ");
    let cases_text = pooled
        .iter()
        .map(|p| format!("{} {} of {cases}", p.controller, p.cases_succeeded))
        .collect::<Vec<_>>()
        .join(", ");
    let above = |p: &Pooled, o: &Pooled| p.interval.0 > o.interval.1;
    let best = pooled.iter().position(|p| {
        pooled
            .iter()
            .all(|o| o.controller == p.controller || above(p, o))
    });
    // every pair whose pooled intervals are separated
    let mut separated = Vec::new();
    for p in pooled {
        let below: Vec<&str> = pooled
            .iter()
            .filter(|o| above(p, o))
            .map(|o| o.controller.as_str())
            .collect();
        if !below.is_empty() {
            separated.push(format!("{} above {}", p.controller, below.join(" and ")));
        }
    }
    let head = match (sweeps, best) {
        (0, _) => "no sweeps flown".to_string(),
        (_, Some(i)) => format!(
            "{} is better overall: its pooled success interval lies above every other's",
            pooled[i].controller
        ),
        (_, None) if separated.is_empty() => {
            "no entrant is better overall: the pooled success intervals overlap".to_string()
        }
        (_, None) => format!(
            "no entrant is better than every other overall; separated pooled success \
             intervals: {}",
            separated.join("; ")
        ),
    };
    format!(
        "{head}. Pooled sweep success: {pooled_text}. Sweeps won: {wins}. Single flights succeeded: {cases_text}."
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known values: 0/100 → [0, 3.70 %], 100/100 → [96.30 %, 1], 50/100 → [40.4, 59.6] %.
    #[test]
    fn wilson_intervals() {
        let (lo, hi) = wilson(0, 100);
        assert!(
            lo.abs() < 1e-12 && (hi - 0.036_994).abs() < 1e-5,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson(100, 100);
        assert!(
            (lo - 0.963_006).abs() < 1e-5 && (hi - 1.0).abs() < 1e-12,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson(50, 100);
        assert!((lo - 0.403_831).abs() < 1e-5 && (hi - 0.596_169).abs() < 1e-5);
    }

    fn pooled(name: &str, k: usize, n: usize) -> Pooled {
        Pooled {
            controller: name.into(),
            successes: k,
            flights: n,
            interval: wilson(k, n),
            sweeps_won: 0,
            cases_succeeded: 0,
        }
    }

    /// Separated intervals name the better entrant; overlapping ones do not.
    #[test]
    fn the_overall_verdict_follows_the_intervals() {
        let v = overall_verdict(&[pooled("a", 95, 100), pooled("b", 10, 100)], 1, 0);
        assert!(v.starts_with("a is better overall"), "{v}");
        let v = overall_verdict(&[pooled("a", 50, 100), pooled("b", 55, 100)], 1, 0);
        assert!(
            v.starts_with("no entrant is better overall: the pooled"),
            "{v}"
        );
        assert!(v.contains("b 55/100 [45.2, 64.4] %"), "{v}");
        let three = [
            pooled("a", 95, 100),
            pooled("b", 96, 100),
            pooled("c", 10, 100),
        ];
        let v = overall_verdict(&three, 1, 0);
        assert!(v.contains("a above c; b above c"), "{v}");
    }
}
