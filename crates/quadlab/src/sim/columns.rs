//! The log of a flight whose trajectory is not kept: only what its
//! headline figures read ([`crate::analysis::headline`]), each quantity a
//! column of its own.
//!
//! A sweep keeps the trajectory of a few flights at most; of the others it
//! records the headline figures, which read the time, the reference of the
//! reference channels (x, y, z, ψ), the applied wrench and the states the
//! figures judge ([`crate::analysis::headline::headline_states`]: the
//! reference channels, φ and θ for the tilt, and the channels that start
//! off their target), never the rotor speeds, the other channels'
//! reference or the quiet channels. [`Trajectory`](super::Trajectory)
//! keeps 33 numbers a sample, row by row; this keeps those (15 for a
//! flight from rest), column by column, so a figure reads its channel as
//! one contiguous slice instead of gathering it out of the rows, and the
//! log of a batch of flights is half the memory. Every value is the one
//! the full log holds at that sample, so the figures have the same bits
//! from either log (tested in `analysis::headline`).
//!
//! The columns are allocated once and reused from flight to flight (a
//! sample overwrites the previous flight's), all with one length.

use crate::model::{Input, StateVec};
use crate::sim::reference::REFERENCE_CHANNELS;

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
    reference: [Vec<f64>; 4],
    /// Applied wrench `[F τφ τθ τψ]`.
    u: Vec<Input>,
}

impl ColumnLog {
    /// Keeps, from the next [`clear_for`](Self::clear_for) on, the states
    /// `i` with `states[i]` (and no others).
    pub fn keep_states(&mut self, states: [bool; 12]) {
        self.kept = states;
        self.len = 0;
    }

    /// Empties the log for a run of at most `n` samples, keeping its memory
    /// (and making room for `n` if it has less), as
    /// [`Trajectory::clear_for`](super::Trajectory::clear_for) does.
    pub fn clear_for(&mut self, n: usize) {
        self.len = 0;
        // Every column at least as long as the time's, so a sample the
        // time has room for fits every column.
        let n = n.max(self.t.len());
        let kept = self.kept;
        let states = self.x.iter_mut().enumerate();
        let columns = std::iter::once(&mut self.t)
            .chain(states.filter(|(i, _)| kept[*i]).map(|(_, c)| c))
            .chain(self.reference.iter_mut());
        for c in columns {
            if c.len() < n {
                c.resize(n, 0.0);
            }
        }
        if self.u.len() < n {
            self.u.resize(n, Input::zeros());
        }
    }

    /// Appends one sample: what [`Trajectory::push`](super::Trajectory::push)
    /// of the same arguments would keep of it, less the rotor speeds, the
    /// reference of the channels without one and the states not kept.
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
            c[k] = r[i];
        }
        self.u[k] = *u;
        self.len = k + 1;
    }

    /// Room for more samples than announced (doubling), keeping those
    /// logged.
    #[cold]
    fn clear_more(&mut self, len: usize) {
        self.clear_for((2 * len).max(1024));
        self.len = len;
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
    /// [`REFERENCE_CHANNELS`].
    pub fn reference_of(&self, i: usize) -> Option<&[f64]> {
        REFERENCE_CHANNELS
            .iter()
            .position(|(_, j)| *j == i)
            .map(|k| &self.reference[k][..self.len])
    }

    /// The applied wrench of each sample.
    pub fn wrench(&self) -> &[Input] {
        &self.u[..self.len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Trajectory;

    fn fill(cols: &mut ColumnLog, n: usize, shift: f64) -> Trajectory {
        let mut full = Trajectory::default();
        for k in 0..n {
            let f = k as f64 + shift;
            let x = StateVec::from_fn(|i, _| f * 10.0 + i as f64);
            let r = StateVec::from_fn(|i, _| -f - 0.5 * i as f64);
            let u = Input::new(f, -f, 2.0 * f, 0.25);
            full.push(0.01 * f, &x, &r, &u, [f; 4]);
            cols.push(0.01 * f, &x, &r, &u);
        }
        full
    }

    fn same(cols: &ColumnLog, full: &Trajectory, kept: [bool; 12]) {
        assert_eq!(cols.len(), full.len());
        assert_eq!(cols.time(), full.t.as_slice());
        assert_eq!(cols.wrench(), full.u.as_slice());
        for (i, &keep) in kept.iter().enumerate() {
            match cols.state(i) {
                Some(x) => assert_eq!(x, full.state(i).as_slice()),
                None => assert!(!keep, "{i}"),
            }
            let is_ref = REFERENCE_CHANNELS.iter().any(|(_, j)| *j == i);
            match cols.reference_of(i) {
                Some(r) => assert_eq!(r, full.reference_of(i).as_slice()),
                None => assert!(!is_ref, "{i}"),
            }
        }
    }

    /// Each column is the full log's, through reuse with other states kept
    /// and beyond the announced samples.
    #[test]
    fn each_column_is_the_full_logs_column() {
        let mut cols = ColumnLog::default();
        let mut kept = [true; 12];
        cols.keep_states(kept);
        cols.clear_for(50);
        let full = fill(&mut cols, 50, 0.0);
        same(&cols, &full, kept);
        kept = [false; 12];
        kept[3] = true;
        kept[7] = true;
        cols.keep_states(kept);
        cols.clear_for(20);
        assert!(cols.is_empty());
        let full = fill(&mut cols, 20, 0.5);
        same(&cols, &full, kept);
        assert!(cols.state(0).is_none());
        cols.clear_for(10);
        let full = fill(&mut cols, 3000, 1.0);
        same(&cols, &full, kept);
    }
}
