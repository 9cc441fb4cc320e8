//! The Frobenius norm with the bits of nalgebra's, on the slice.
//!
//! `DMatrix::norm` (nalgebra 0.35, `norm_squared` through `dotc`) sums
//! each column's squares in eight running sums (entries `8i + l` into sum
//! `l`), adds them pairwise into the column's total (`(s₀ + s₄)`,
//! `(s₁ + s₅)`, `(s₂ + s₆)`, `(s₃ + s₇)`), then the column's last
//! `nrows mod 8` squares one by one, and the columns' totals in order,
//! reading each entry through the generic storage. The same sums on the
//! contiguous columns take fewer instructions and give the same bits
//! (tested against nalgebra below); the CARE's residuals and its Lyapunov
//! iteration take about thirty norms a solve.

use nalgebra::DMatrix;

/// `‖m‖_F`, with the bits of `m.norm()`.
pub(crate) fn frobenius(m: &DMatrix<f64>) -> f64 {
    let rows = m.nrows();
    if rows == 0 {
        return 0.0;
    }
    let mut total = 0.0;
    for column in m.as_slice().chunks_exact(rows) {
        let blocks = column.chunks_exact(8);
        let tail = blocks.remainder();
        let mut s = [0.0; 8];
        for block in blocks {
            for (s, x) in s.iter_mut().zip(block) {
                *s += x * x;
            }
        }
        let mut sum = 0.0;
        sum += s[0] + s[4];
        sum += s[1] + s[5];
        sum += s[2] + s[6];
        sum += s[3] + s[7];
        for x in tail {
            sum += x * x;
        }
        total += sum;
    }
    total.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_matrices::xorshift_matrix;

    #[test]
    fn has_the_bits_of_nalgebras_norm() {
        for (rows, cols) in [
            (0, 0),
            (0, 3),
            (3, 0),
            (1, 1),
            (7, 2),
            (8, 8),
            (9, 4),
            (12, 12),
            (16, 3),
            (23, 5),
            (24, 24),
            (96, 96),
        ] {
            for seed in 0..4 {
                let mut m = xorshift_matrix(rows, cols, seed + 3) * 10f64.powi(seed as i32 * 3);
                if seed == 3 && rows * cols > 1 {
                    // a spread of magnitudes within each column
                    m.iter_mut()
                        .enumerate()
                        .for_each(|(k, x)| *x *= 2f64.powi((k % 23) as i32 * 7 - 70));
                }
                assert_eq!(
                    frobenius(&m).to_bits(),
                    m.norm().to_bits(),
                    "{rows}×{cols}, seed {seed}"
                );
            }
        }
    }
}
