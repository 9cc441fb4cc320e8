//! The summary of verdicts at the top of a report: one colour-coded,
//! labelled line per claim ([`Block::Verdicts`]), linking to the section
//! that shows the evidence and to the errata.
//!
//! Claims are rendered from whatever the study returns: a verdict's status
//! comes from its label ("holds", "does not hold", anything else is a
//! partial verdict shown with its own words), and its section is found
//! among the document's headings, so a new claim or a new verdict wording
//! needs no change here.

use crate::report::document::{Block, Verdict, VerdictStatus, slug};

/// The errata, relative to a report in the default output folders
/// (`results/paper`, `results/robustness`) of a clone.
pub const ERRATA_LINK: &str = "../../docs/ERRATA.md";

/// The status a verdict label states.
pub fn status(label: &str) -> VerdictStatus {
    match label.trim() {
        "holds" => VerdictStatus::Holds,
        "does not hold" => VerdictStatus::DoesNotHold,
        other => VerdictStatus::Partly(other.to_string()),
    }
}

/// The words of `s`, lower case, letters and digits only.
fn words(s: &str) -> Vec<String> {
    s.split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect()
}

/// The id of the heading in `blocks` that shows the evidence for `claim`:
/// the first heading the claim starts with (e.g. "Case 2"), else the first
/// heading sharing one of the claim's long words (six letters or more,
/// e.g. "robust", "computation"), else `fallback`.
pub fn evidence_anchor(claim: &str, blocks: &[Block], fallback: &str) -> String {
    let headings: Vec<&str> = blocks
        .iter()
        .filter_map(|b| match b {
            Block::Heading { text, .. } => Some(text.as_str()),
            _ => None,
        })
        .collect();
    let claim_words = words(claim);
    let starts = headings.iter().find(|h| {
        let hw = words(h);
        !hw.is_empty() && claim_words.starts_with(&hw)
    });
    let shares = || {
        headings.iter().find(|h| {
            words(h)
                .iter()
                .any(|w| w.chars().count() >= 6 && claim_words.contains(w))
        })
    };
    starts
        .or_else(shares)
        .map_or(fallback.to_string(), |h| slug(h))
}

/// One summary line: `claim` with its `verdict` label, linked to its
/// evidence in `blocks` (or `fallback`) and to the errata.
pub fn line(claim: String, verdict: &str, blocks: &[Block], fallback: &str) -> Verdict {
    Verdict {
        link_anchor: evidence_anchor(&claim, blocks, fallback),
        claim,
        status: status(verdict),
        docs: Some(ERRATA_LINK.to_string()),
    }
}

/// The sentence under a summary that names the errata for readers of a
/// copied report, where the relative link cannot resolve.
pub fn errata_sentence(default_out: &str) -> Block {
    Block::Paragraph(format!(
        "Each verdict links to the section with its evidence and to `docs/ERRATA.md` (the paper's errata and ambiguities, and how each claim was read); that link works for a report in `{default_out}` of a quadlab clone, the default output folder — for a copy elsewhere, open `docs/ERRATA.md` in the repository."
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn heading(text: &str) -> Block {
        Block::Heading {
            level: 2,
            text: text.to_string(),
        }
    }

    #[test]
    fn labels_map_to_statuses() {
        assert_eq!(status("holds"), VerdictStatus::Holds);
        assert_eq!(status(" does not hold"), VerdictStatus::DoesNotHold);
        assert_eq!(
            status("holds only on the linear plant"),
            VerdictStatus::Partly("holds only on the linear plant".to_string())
        );
    }

    #[test]
    fn claims_link_to_their_section() {
        let blocks = [
            heading("The paper's claims, checked"),
            heading("Case 1"),
            heading("Case 2"),
            heading("Computation per control update"),
            heading("\"LQR is more robust than PID\""),
        ];
        let a = |c: &str| evidence_anchor(c, &blocks, "fallback");
        assert_eq!(a("Case 2, PID: first overshoot is 1.2"), "case-2");
        assert_eq!(a("Case 1: z settles"), "case-1");
        assert_eq!(
            a("PID's six loops make the computation heavier"),
            "computation-per-control-update"
        );
        assert_eq!(
            a("LQR is more robust than PID"),
            "lqr-is-more-robust-than-pid"
        );
        assert_eq!(a("The two controllers settle alike"), "fallback");
        // "Case 12" is not "Case 1".
        assert_eq!(a("Case 12 flies"), "fallback");
    }
}
