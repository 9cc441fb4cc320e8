//! The log of a flight whose trajectory is not kept: only what its
//! headline figures read ([`crate::analysis::headline`]), each quantity a
//! column of its own, and of the wrench only the control effort,
//! integrated as the samples come.
//!
//! A sweep keeps the trajectory of a few flights at most; of the others it
//! records the headline figures, which read the time, the reference of the
//! reference channels (x, y, z, ψ), the control effort and the states the
//! figures judge ([`crate::analysis::headline::headline_states`]: the
//! reference channels, φ and θ for the tilt, and the channels that start
//! off their target), never the rotor speeds, the other channels'
//! reference or the quiet channels. [`Trajectory`](super::Trajectory)
//! keeps 33 numbers a sample, row by row; this keeps the time and the
//! states judged (7 for a flight from rest), column by column, so a figure
//! reads its channel as one contiguous slice instead of gathering it out
//! of the rows. Two things are not stored per sample:
//!
//! - a reference that holds one value (bit for bit) through the flight —
//!   every reference of a sweep from constant setpoints — is kept as that
//!   value ([`ReferenceColumn::Constant`]); the first sample that differs
//!   turns it into a column, filled with the value up to there;
//! - the wrench: its only figure, the control effort `∫‖U − U_hover‖² dt`,
//!   is summed as the samples are pushed by [`RunningTrapz`] over
//!   [`effort_integrand`]: `trapz`'s panels in its order, reported only
//!   where `trapz` would have accepted the record, so it has `trapz`'s
//!   bits.
//!
//! That is less than half the memory a sample wrote before (15 numbers),
//! which is most of what logging cost a sweep. Every value is the one the
//! full log holds at that sample, so the figures have the same bits from
//! either log (tested here and in `analysis::headline`).
//!
//! The columns are allocated once and reused from flight to flight (a
//! sample overwrites the previous flight's); the columns in use — the
//! time, the states kept, the references that vary — have one length.

use quadlab_signal::RunningTrapz;

use crate::model::{Input, StateVec};
use crate::sim::reference::REFERENCE_CHANNELS;

/// The control effort's integrand at one sample, `‖u − u_hover‖²` (thrust
/// about hover, the torques about zero): the one definition the column
/// log integrates as it goes and the full metrics integrate from the
/// trajectory (`analysis::flight`).
pub fn effort_integrand(u: &Input, hover_thrust: f64) -> f64 {
    let mut d = *u;
    d[0] -= hover_thrust;
    d.norm_squared()
}

/// The logged reference of a reference channel: its samples, or the one
/// value every sample had.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReferenceColumn<'a> {
    /// One value per sample.
    Samples(&'a [f64]),
    /// Every sample held this value (bit for bit).
    Constant(f64),
}

/// A reference channel's log: its value at the first sample, and its
/// column once a sample differed from that value.
#[derive(Debug, Clone, Default)]
struct ReferenceLog {
    /// The first sample's value.
    first: f64,
    /// Whether a later sample differed (bitwise): then `column` holds
    /// every sample.
    varies: bool,
    /// The samples, valid only when `varies`.
    column: Vec<f64>,
}

/// A flight's samples, as columns.
#[derive(Debug, Clone, Default)]
pub struct ColumnLog {
    /// Samples logged.
    len: usize,
    /// Time (s).
    t: Vec<f64>,
    /// Which states are kept.
    kept: [bool; 12],
    /// The column of each state (`state::idx` order; empty unless kept).
    x: [Vec<f64>; 12],
    /// Reference of each of [`REFERENCE_CHANNELS`], in that order.
    reference: [ReferenceLog; 4],
    /// Thrust at hover, the effort's zero.
    hover_thrust: f64,
    /// The control effort so far.
    effort: RunningTrapz,
}

impl ColumnLog {
    /// Keeps, from the next [`clear_for`](Self::clear_for) on, the states
    /// `i` with `states[i]` (and no others), and integrates the effort
    /// about `hover_thrust`.
    pub fn keep_states(&mut self, states: [bool; 12], hover_thrust: f64) {
        self.kept = states;
        self.hover_thrust = hover_thrust;
        self.len = 0;
        self.effort = RunningTrapz::default();
    }

    /// Empties the log for a run of at most `n` samples, keeping its memory
    /// (and making room for `n` if it has less), as
    /// [`Trajectory::clear_for`](super::Trajectory::clear_for) does.
    pub fn clear_for(&mut self, n: usize) {
        self.len = 0;
        self.effort = RunningTrapz::default();
        for r in &mut self.reference {
            r.varies = false;
        }
        self.grow(n);
    }

    /// Makes every column in use (the time, the states kept, the
    /// references that vary) at least `n` long, and at least as long as
    /// the time's, so a sample the time has room for fits every column.
    fn grow(&mut self, n: usize) {
        let n = n.max(self.t.len());
        let kept = self.kept;
        let states = self.x.iter_mut().enumerate();
        let varying = self.reference.iter_mut().filter(|r| r.varies);
        let columns = std::iter::once(&mut self.t)
            .chain(states.filter(|(i, _)| kept[*i]).map(|(_, c)| c))
            .chain(varying.map(|r| &mut r.column));
        for c in columns {
            if c.len() < n {
                c.resize(n, 0.0);
            }
        }
    }

    /// Appends one sample: what [`Trajectory::push`](super::Trajectory::push)
    /// of the same arguments would keep of it, less the rotor speeds, the
    /// reference of the channels without one and the states not kept, and
    /// with the wrench's effort summed instead of kept.
    #[inline(always)]
    pub fn push(&mut self, t: f64, x: &StateVec, r: &StateVec, u: &Input) {
        self.push_with(t, |i| x[i], r, u);
    }

    /// [`push`](Self::push) with state `i` given by `x(i)`, asked only of
    /// the states kept (the batched engine reads them out of its lanes).
    #[inline(always)]
    pub fn push_with(&mut self, t: f64, x: impl Fn(usize) -> f64, r: &StateVec, u: &Input) {
        let k = self.len;
        if k == self.t.len() {
            self.clear_more(k);
        }
        self.t[k] = t;
        for (i, c) in self.x.iter_mut().enumerate() {
            if self.kept[i] {
                c[k] = x(i);
            }
        }
        for (c, (_, i)) in self.reference.iter_mut().zip(REFERENCE_CHANNELS) {
            let v = r[i];
            if c.varies {
                c.column[k] = v;
            } else if k == 0 {
                c.first = v;
            } else if v.to_bits() != c.first.to_bits() {
                c.starts_varying(k, v, self.t.len());
            }
        }
        self.effort.push(t, effort_integrand(u, self.hover_thrust));
        self.len = k + 1;
    }

    /// Room for more samples than announced (doubling), keeping those
    /// logged.
    #[cold]
    fn clear_more(&mut self, len: usize) {
        self.grow((2 * len).max(1024));
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing was logged.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Time of each sample.
    pub fn time(&self) -> &[f64] {
        &self.t[..self.len]
    }

    /// State `i` of each sample, if it is kept.
    pub fn state(&self, i: usize) -> Option<&[f64]> {
        self.kept[i].then(|| &self.x[i][..self.len])
    }

    /// The reference of state `i` at each sample, if it is one of
    /// [`REFERENCE_CHANNELS`] and a sample was logged.
    pub fn reference_of(&self, i: usize) -> Option<ReferenceColumn<'_>> {
        let k = REFERENCE_CHANNELS.iter().position(|(_, j)| *j == i)?;
        let r = &self.reference[k];
        match (self.len, r.varies) {
            (0, _) => None,
            (_, true) => Some(ReferenceColumn::Samples(&r.column[..self.len])),
            (_, false) => Some(ReferenceColumn::Constant(r.first)),
        }
    }

    /// `quadlab_signal::trapz` of [`effort_integrand`] over the samples
    /// (to the bit), or 0 where `trapz` fails (fewer than two samples, a
    /// time not finite or not increasing, an integrand not finite), as
    /// the flight's metrics take it.
    pub fn control_effort(&self) -> f64 {
        self.effort.value().unwrap_or(0.0)
    }

    /// The thrust at hover the effort is taken about.
    pub fn hover_thrust(&self) -> f64 {
        self.hover_thrust
    }
}

impl ReferenceLog {
    /// Sample `k` (of a log with room for `room` samples) is `v`, the
    /// first that differs from the first sample's: from here on the
    /// samples are kept, those before it all the first's value.
    #[cold]
    fn starts_varying(&mut self, k: usize, v: f64, room: usize) {
        if self.column.len() < room {
            self.column.resize(room, 0.0);
        }
        self.column[..k].fill(self.first);
        self.column[k] = v;
        self.varies = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Trajectory;

    const HOVER: f64 = 9.81;

    /// `n` samples from `shift` on, into `cols` and a full log: the
    /// reference of x differs at samples 7 and 8 and then returns to its
    /// first value, z's changes at the second sample, y's is −0 throughout,
    /// ψ's a NaN up to sample 2000 and 1.5 from there (past the announced
    /// length of a log that grows); `u(k)` is sample `k`'s wrench and
    /// `time(k)` its time.
    fn fill_with(
        cols: &mut ColumnLog,
        n: usize,
        shift: f64,
        u: impl Fn(f64) -> Input,
        time: impl Fn(f64) -> f64,
    ) -> Trajectory {
        let mut full = Trajectory::default();
        for k in 0..n {
            let f = k as f64 + shift;
            let x = StateVec::from_fn(|i, _| f * 10.0 + i as f64);
            let mut r = StateVec::from_fn(|i, _| -0.5 * i as f64);
            r[0] = if (7..9).contains(&k) { -f } else { 0.25 };
            r[1] = -0.0;
            r[2] = if k == 0 { 1.0 } else { 0.45 };
            r[5] = if k < 2000 { f64::NAN } else { 1.5 };
            let u = u(f);
            full.push(time(f), &x, &r, &u, [f; 4]);
            cols.push(time(f), &x, &r, &u);
        }
        full
    }

    fn fill(cols: &mut ColumnLog, n: usize, shift: f64) -> Trajectory {
        let u = |f: f64| Input::new(f, -f, 2.0 * f, 0.25);
        fill_with(cols, n, shift, u, |f| 0.01 * f)
    }

    /// `trapz` of the full log's effort integrand, 0 where it fails.
    fn effort_of(full: &Trajectory) -> f64 {
        let e: Vec<f64> = full.u.iter().map(|u| effort_integrand(u, HOVER)).collect();
        quadlab_signal::trapz(&full.t, &e).unwrap_or(0.0)
    }

    fn same(cols: &ColumnLog, full: &Trajectory, kept: [bool; 12]) {
        assert_eq!(cols.len(), full.len());
        assert_eq!(cols.time(), full.t.as_slice());
        assert_eq!(cols.control_effort().to_bits(), effort_of(full).to_bits());
        for (i, &keep) in kept.iter().enumerate() {
            match cols.state(i) {
                Some(x) => assert_eq!(x, full.state(i).as_slice()),
                None => assert!(!keep, "{i}"),
            }
            let is_ref = REFERENCE_CHANNELS.iter().any(|(_, j)| *j == i);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let want = bits(&full.reference_of(i));
            match cols.reference_of(i) {
                Some(ReferenceColumn::Samples(r)) => assert_eq!(bits(r), want, "{i}"),
                Some(ReferenceColumn::Constant(v)) => {
                    assert_eq!(vec![v.to_bits(); full.len()], want, "{i}");
                }
                None => assert!(!is_ref || full.is_empty(), "{i}"),
            }
        }
    }

    /// Each column is the full log's, through reuse with other states kept
    /// and beyond the announced samples; a reference varies from the
    /// sample that first differs, and a constant one (−0 and NaN too) is
    /// kept as its value.
    #[test]
    fn each_column_is_the_full_logs_column() {
        let mut cols = ColumnLog::default();
        let mut kept = [true; 12];
        cols.keep_states(kept, HOVER);
        cols.clear_for(50);
        let full = fill(&mut cols, 50, 0.0);
        same(&cols, &full, kept);
        let constant = |i| matches!(cols.reference_of(i), Some(ReferenceColumn::Constant(_)));
        assert!(!constant(0) && constant(1) && !constant(2) && constant(5));
        kept = [false; 12];
        kept[3] = true;
        kept[7] = true;
        cols.keep_states(kept, HOVER);
        cols.clear_for(20);
        assert!(cols.is_empty());
        let full = fill(&mut cols, 20, 0.5);
        same(&cols, &full, kept);
        assert!(cols.state(0).is_none());
        cols.clear_for(10);
        let full = fill(&mut cols, 3000, 1.0);
        same(&cols, &full, kept);
        assert!(matches!(
            cols.reference_of(5),
            Some(ReferenceColumn::Samples(_))
        ));
        // Fewer samples than a reference needs to vary, then none.
        for n in [5, 1, 0] {
            cols.clear_for(n);
            let full = fill(&mut cols, n, 2.0);
            same(&cols, &full, kept);
        }
    }

    /// The effort summed as the samples come is `trapz`'s to the bit, and
    /// 0 wherever `trapz` rejects the record: an integrand that is not
    /// finite, a time that stands still, goes back or is not finite, one
    /// sample.
    #[test]
    fn the_effort_is_trapz_of_the_integrand() {
        let mut cols = ColumnLog::default();
        cols.keep_states([false; 12], HOVER);
        let smooth = |f: f64| Input::new(HOVER + (0.1 * f).sin(), 1e-3 * f, -2e-3, 0.0);
        // Sample 40's wrench entries all `bad`, or its time `bad`.
        let wrench_at = |bad: f64| {
            move |f: f64| {
                if f == 40.0 {
                    Input::repeat(bad)
                } else {
                    smooth(f)
                }
            }
        };
        let time_at = |bad: f64| move |f: f64| if f == 40.0 { bad } else { 1e-3 * f };
        type Case = (Box<dyn Fn(f64) -> Input>, Box<dyn Fn(f64) -> f64>);
        let cases: Vec<Case> = vec![
            (Box::new(smooth), Box::new(|f| 1e-3 * f)),
            (Box::new(smooth), Box::new(|f| (1e-3 * f).powi(2))),
            (Box::new(wrench_at(f64::NAN)), Box::new(|f| 1e-3 * f)),
            (Box::new(wrench_at(1e200)), Box::new(|f| 1e-3 * f)),
            (Box::new(smooth), Box::new(time_at(0.039))),
            (Box::new(smooth), Box::new(time_at(0.0))),
            (Box::new(smooth), Box::new(time_at(f64::INFINITY))),
            (Box::new(smooth), Box::new(time_at(f64::NAN))),
        ];
        for (k, (u, time)) in cases.iter().enumerate() {
            for n in [100, 2, 1] {
                cols.clear_for(n);
                let full = fill_with(&mut cols, n, 0.0, u, time);
                let want = effort_of(&full);
                assert_eq!(
                    cols.control_effort().to_bits(),
                    want.to_bits(),
                    "case {k}, {n}"
                );
                if n == 100 {
                    assert_eq!(want != 0.0, k < 2, "case {k}: {want}");
                }
            }
        }
    }
}
