//! Seeded random matrices for the unit tests: entries uniform in
//! `[−1, 1)` from a xorshift64 stream (Marsaglia 2003), the same matrices
//! on every machine and run.

use nalgebra::DMatrix;

/// An `rows×cols` matrix from the xorshift64 stream started at `seed`
/// (nonzero), filled column by column.
pub(crate) fn xorshift_matrix(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed;
    DMatrix::from_fn(rows, cols, |_, _| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    })
}
