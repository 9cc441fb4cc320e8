//! The trajectory CSV: one row per logged sample, units in the header
//! (`t [s]`, `x [m]`, …, `x_ref [m]`, …, `u1 [N]`, …, `omega1 [rad/s]`).

use rayon::prelude::*;

use crate::model::state::{INPUT_NAMES, INPUT_UNITS, STATE_NAMES, STATE_UNITS};
use crate::sim::Trajectory;
use crate::sim::reference::REFERENCE_CHANNELS;

/// The header row.
pub fn header() -> Vec<String> {
    let mut h = vec!["t [s]".to_string()];
    h.extend(
        STATE_NAMES
            .iter()
            .zip(STATE_UNITS)
            .map(|(n, u)| format!("{n} [{u}]")),
    );
    h.extend(
        REFERENCE_CHANNELS
            .iter()
            .map(|(n, i)| format!("{n}_ref [{}]", STATE_UNITS[*i])),
    );
    h.extend(
        INPUT_NAMES
            .iter()
            .zip(INPUT_UNITS)
            .map(|(n, u)| format!("{n} [{u}]")),
    );
    h.extend((1..=4).map(|i| format!("omega{i} [rad/s]")));
    h
}

/// A trajectory's CSV text in the blocks it was formatted in, in order,
/// the header at the start of the first. A long log is formatted in
/// parallel blocks; writing them one after the other ([`Self::parts`])
/// gives the file without first copying them into one buffer (a copy, and
/// the page faults of its fresh memory, were about as long as the write).
#[derive(Debug, Clone)]
pub struct CsvText {
    blocks: Vec<Vec<u8>>,
}

impl CsvText {
    /// The blocks, to be written in this order.
    pub fn parts(&self) -> Vec<&[u8]> {
        self.blocks.iter().map(Vec::as_slice).collect()
    }

    /// Length of the text in bytes.
    pub fn len(&self) -> usize {
        self.blocks.iter().map(Vec::len).sum()
    }

    /// Whether the text is empty (never: it holds at least the header).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The text in one buffer (a single block is returned as it is).
    pub fn into_bytes(mut self) -> Vec<u8> {
        if self.blocks.len() == 1 {
            return self.blocks.pop().unwrap_or_default();
        }
        let mut out = Vec::with_capacity(self.len());
        for b in &self.blocks {
            out.extend_from_slice(b);
        }
        out
    }
}

/// The CSV text of a trajectory (shortest round-trip float formatting).
///
/// The values are written exactly as `f64::to_string` writes them (see
/// [`push_f64`]); numbers never need CSV quoting, so rows bypass the CSV
/// writer.
pub fn to_csv(traj: &Trajectory) -> Result<CsvText, csv::Error> {
    to_csv_every(traj, 1)
}

/// [`to_csv`] keeping every `every`-th logged sample (and always the last
/// one, so the final state is in the file): a smaller file at a lower rate
/// for figures and spreadsheets; the metrics are computed from the full log
/// whatever the file keeps. `every = 0` is taken as 1.
pub fn to_csv_every(traj: &Trajectory, every: usize) -> Result<CsvText, csv::Error> {
    let every = every.max(1);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header())?;
    let head = w.into_inner().map_err(|e| e.into_error())?;
    let last = traj.len().saturating_sub(1);
    // Blocks of logged samples are formatted in parallel (rayon) and
    // written in order: the same bytes as one pass, in a fraction of the
    // wall time of a long log (formatting is most of writing a flight).
    let block = SAMPLES_PER_TASK * every;
    let blocks = traj.len().div_ceil(block).max(1);
    let blocks: Vec<Vec<u8>> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let (lo, hi) = (b * block, ((b + 1) * block).min(traj.len()));
            // Room for typical values, so the block is not reallocated
            // (capacity beyond what is written is never touched).
            let rows = (hi - lo).div_ceil(every) + 1;
            let mut text = Vec::with_capacity(rows * COLUMNS * BYTES_PER_VALUE + head.len());
            if b == 0 {
                text.extend_from_slice(&head);
            }
            let mut buf = zmij::Buffer::new();
            for k in (lo..hi).filter(|k| k % every == 0 || *k == last) {
                let [first, rest @ ..] = row(traj, k);
                push_f64(&mut text, first, &mut buf);
                for v in rest {
                    text.push(b',');
                    push_f64(&mut text, v, &mut buf);
                }
                text.push(b'\n');
            }
            text
        })
        .collect();
    Ok(CsvText { blocks })
}

/// Logged samples per formatting task of [`to_csv_every`] (about 2 MB of
/// text at every = 1).
const SAMPLES_PER_TASK: usize = 4096;

/// Values in a row: time, 12 states, 4 references, 4 inputs, 4 rotor speeds.
pub const COLUMNS: usize = 25;

/// Where [`row`] puts each group of values.
const STATES_AT: usize = 1;
const REFERENCES_AT: usize = STATES_AT + 12;
const INPUTS_AT: usize = REFERENCES_AT + REFERENCE_CHANNELS.len();
const SPEEDS_AT: usize = INPUTS_AT + 4;
const _: () = assert!(SPEEDS_AT + 4 == COLUMNS);

/// Bytes a typical value takes with its separator: a sign, 17 significant
/// digits and the point, `0.` and up to five zeros after it (`Display`
/// writes plain decimals: `-0.0000012345678901234567` is 25 bytes), and
/// the comma. Smaller values take more (their zeros); a block that holds
/// many of them grows as a `Vec` does.
const BYTES_PER_VALUE: usize = 26;

/// The values of logged sample `k`, in [`header`] order: what row `k` of
/// the CSV holds (the Python `quadlab.simulate` builds its arrays from it).
/// An array indexed directly: the formatting loop takes 250,000 of them
/// for a 10 s flight logged at 1 kHz, and a chain of iterators cost more
/// per value than the bookkeeping around the digits.
///
/// # Panics
/// If `k >= traj.len()`.
pub fn row(traj: &Trajectory, k: usize) -> [f64; COLUMNS] {
    let (x, r, u, w) = (&traj.x[k], &traj.reference[k], &traj.u[k], &traj.omega[k]);
    let mut v = [0.0; COLUMNS];
    v[0] = traj.t[k];
    v[STATES_AT..REFERENCES_AT].copy_from_slice(x.as_slice());
    for (j, (_, i)) in REFERENCE_CHANNELS.iter().enumerate() {
        v[REFERENCES_AT + j] = r[*i];
    }
    v[INPUTS_AT..SPEEDS_AT].copy_from_slice(u.as_slice());
    v[SPEEDS_AT..].copy_from_slice(w);
    v
}

/// Appends `v` exactly as `v.to_string()` does (Rust's `Display`: the
/// shortest digits that round-trip, in plain decimal notation, never an
/// exponent; `-0` for negative zero), several times faster: the digits come
/// from `zmij` (Schubfach: also shortest round-trip, and the closest of
/// them; about twice as fast as `ryu`) and are only re-laid out here.
///
/// The two pick different digits only when two shortest candidates are
/// equally close to `v`, which needs an exact decimal expansion of at most
/// 18 significant digits; such values (see [`may_tie`]) go through
/// `to_string`.
pub fn push_f64(out: &mut Vec<u8>, v: f64, buf: &mut zmij::Buffer) {
    if !v.is_finite() || may_tie(v) {
        out.extend_from_slice(v.to_string().as_bytes());
        return;
    }
    // zmij writes `[-]d+[.d+][e(+|-)d+]`; an exponent (at most `e-324`)
    // is within the last five bytes, so only those are searched.
    let s = buf.format_finite(v).as_bytes();
    if !s[s.len().saturating_sub(5)..].contains(&b'e') {
        // Plain notation (zmij's for exponents -5 to 15) is Display's, but
        // for the `.0` zmij gives an integer: most of a trajectory's values.
        out.extend_from_slice(s.strip_suffix(b".0").unwrap_or(s));
        return;
    }
    let (neg, s) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, s),
    };
    let (mantissa, exp) = match s.iter().position(|&c| c == b'e') {
        Some(i) => (&s[..i], parse_exp(&s[i + 1..])),
        None => (s, 0),
    };
    let (int, frac) = match mantissa.iter().position(|&c| c == b'.') {
        Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
        None => (mantissa, &[][..]),
    };
    // The value is 0.DIGITS × 10^point.
    let mut digits = [0u8; 40];
    let n = int.len() + frac.len();
    digits[..int.len()].copy_from_slice(int);
    digits[int.len()..n].copy_from_slice(frac);
    let mut point = int.len() as i64 + exp;
    let lead = digits[..n].iter().take_while(|&&c| c == b'0').count();
    point -= lead as i64;
    let digits = &digits[lead..n];
    let digits = &digits[..digits.len() - digits.iter().rev().take_while(|&&c| c == b'0').count()];
    if neg {
        out.push(b'-');
    }
    if digits.is_empty() {
        out.push(b'0');
    } else if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + (-point) as usize, b'0');
        out.extend_from_slice(digits);
    } else if point as usize >= digits.len() {
        out.extend_from_slice(digits);
        out.resize(out.len() + point as usize - digits.len(), b'0');
    } else {
        let (a, b) = digits.split_at(point as usize);
        out.extend_from_slice(a);
        out.push(b'.');
        out.extend_from_slice(b);
    }
}

/// Whether the exact decimal expansion of `v` may be short enough (≤ 18
/// significant digits) for a tie between two shortest representations.
///
/// With `v = m·2^e`, `m` odd: for `e ≥ 0` and `|v| < 2^53`, `v` is an
/// integer below the precision limit, printed in full; for `e < 0` the
/// expansion is the digits of `m·5^−e`, at least 19 of them once
/// `−e ≥ 26` (5^26 > 10^18).
fn may_tie(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    let frac = bits & ((1u64 << 52) - 1);
    if biased == 0 && frac == 0 {
        return false;
    }
    let (m, e) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), biased - 1075)
    };
    let e = e + i64::from(m.trailing_zeros());
    (-26 < e && e < 0) || v.abs() >= 9_007_199_254_740_992.0
}

fn parse_exp(s: &[u8]) -> i64 {
    let (neg, s) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        Some((b'+', rest)) => (false, rest),
        _ => (false, s),
    };
    let e = s
        .iter()
        .fold(0i64, |e, &c| e * 10 + i64::from(c.wrapping_sub(b'0')));
    if neg { -e } else { e }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Input, StateVec};

    #[test]
    fn an_empty_log_is_the_header_alone() {
        let csv = to_csv(&Trajectory::default()).unwrap();
        assert_eq!(csv.parts().len(), 1);
        let text = String::from_utf8(csv.into_bytes()).unwrap();
        assert_eq!(text, header().join(",") + "\n");
    }

    #[test]
    fn header_and_rows_line_up() {
        let mut t = Trajectory::default();
        t.push(
            0.0,
            &StateVec::zeros(),
            &StateVec::zeros(),
            &Input::zeros(),
            [1.0; 4],
        );
        let text = String::from_utf8(to_csv(&t).unwrap().into_bytes()).unwrap();
        let lines: Vec<_> = text.lines().collect();
        assert_eq!(lines.len(), 2);
        assert!(lines[0].starts_with("t [s],x [m],y [m],z [m],phi [rad]"));
        assert_eq!(lines[0].split(',').count(), lines[1].split(',').count());
        assert_eq!(header().len(), COLUMNS);
    }

    fn formatted(v: f64) -> String {
        let mut out = Vec::new();
        push_f64(&mut out, v, &mut zmij::Buffer::new());
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn floats_are_written_exactly_as_display_writes_them() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.45,
            1e-7,
            123456789.0,
            1e15,
            1e16,
            1e17,
            1e21,
            1e22,
            1.5e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -2.5e-310,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            std::f64::consts::PI,
        ];
        for v in special {
            assert_eq!(formatted(v), v.to_string(), "{v:e}");
        }
        // Random bit patterns (every exponent) and random decimals.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let v = f64::from_bits(state);
            assert_eq!(formatted(v), v.to_string(), "{v:e}");
            let d = (state >> 11) as f64 / (1u64 << 53) as f64 * 2000.0 - 1000.0;
            assert_eq!(formatted(d), d.to_string(), "{d:e}");
            // Near 2^50..2^53, where short exact expansions (ties) live.
            let big = d.abs() * 9.0e12 + (state & 3) as f64 * 0.25;
            assert_eq!(formatted(big), big.to_string(), "{big:e}");
            let tiny = d * 1e-9;
            assert_eq!(formatted(tiny), tiny.to_string(), "{tiny:e}");
            // Across the change between zmij's plain and exponent notation
            // (1e-5 and 1e16) and integers of every length.
            let scaled = d * 10f64.powi((state % 26) as i32 - 9);
            assert_eq!(formatted(scaled), scaled.to_string(), "{scaled:e}");
            let whole = scaled.trunc();
            assert_eq!(formatted(whole), whole.to_string(), "{whole:e}");
        }
    }

    #[test]
    fn every_nth_sample_and_the_last() {
        let mut t = Trajectory::default();
        for k in 0..10 {
            let x = StateVec::repeat(k as f64);
            t.push(k as f64, &x, &StateVec::zeros(), &Input::zeros(), [0.0; 4]);
        }
        let text = String::from_utf8(to_csv_every(&t, 4).unwrap().into_bytes()).unwrap();
        let times: Vec<&str> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(times, ["0", "4", "8", "9"]);
        assert_eq!(
            to_csv_every(&t, 1).unwrap().into_bytes(),
            to_csv(&t).unwrap().into_bytes()
        );
    }

    /// A log of several formatting blocks, kept at a rate that does not
    /// divide the block: the rows are those of a plain loop over the kept
    /// samples, in order, with the last sample once.
    #[test]
    fn blocks_join_into_the_rows_in_order() {
        let mut t = Trajectory::default();
        let n = 3 * SAMPLES_PER_TASK + 17;
        for k in 0..n {
            let f = k as f64;
            let x =
                StateVec::from_fn(|i, _| (f * 0.37 + i as f64).sin() * 10f64.powi(i as i32 - 6));
            t.push(f * 1e-3, &x, &StateVec::zeros(), &Input::repeat(f), [f; 4]);
        }
        for every in [1, 3, 7] {
            let csv = to_csv_every(&t, every).unwrap();
            assert_eq!(csv.parts().len(), n.div_ceil(SAMPLES_PER_TASK * every));
            assert_eq!(csv.parts().concat().len(), csv.len());
            let text = String::from_utf8(csv.into_bytes()).unwrap();
            let mut expect = header().join(",") + "\n";
            let kept = (0..n).filter(|k| k % every == 0 || *k == n - 1);
            for k in kept {
                let cells: Vec<String> = row(&t, k).iter().map(|v| v.to_string()).collect();
                expect += &(cells.join(",") + "\n");
            }
            assert_eq!(text, expect, "every = {every}");
        }
    }
}
