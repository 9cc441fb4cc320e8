//! Seeded random matrices for the unit tests: entries uniform in
//! `[−1, 1)` from a xorshift64 stream (Marsaglia 2003), the same matrices
//! on every machine and run; and the bitwise comparison of two matrices.

use nalgebra::DMatrix;

/// An `rows×cols` matrix from the xorshift64 stream started at `seed`
/// (nonzero), filled column by column.
pub(crate) fn xorshift_matrix(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
    let mut next = xorshift(seed);
    DMatrix::from_fn(rows, cols, |_, _| {
        (next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    })
}

/// The xorshift64 stream started at `seed` (nonzero): each call gives the
/// next state.
pub(crate) fn xorshift(mut s: u64) -> impl FnMut() -> u64 {
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    }
}

/// Whether `a` and `b` have the same shape and the same bits in every
/// entry (`0.0` and `−0.0` differ, as do NaN payloads).
pub(crate) fn same_bits(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    a.shape() == b.shape()
        && a.iter()
            .zip(b.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}
