//! Upper quasi-triangular matrices — the real Schur form `T` of a matrix:
//! zero below the subdiagonal, and the subdiagonal nonzero only inside the
//! 2×2 diagonal blocks of complex eigenvalue pairs. The Lyapunov solver
//! ([`super::lyapunov`]) and the input loops' shared Schur form
//! ([`super::margins`]) both substitute block by block.

use nalgebra::DMatrix;

/// The diagonal blocks `(start, size)` of the quasi-triangular `t`, top
/// to bottom: a 2×2 block wherever the subdiagonal entry `(i + 1, i)` is
/// nonzero, 1×1 elsewhere (entries below the subdiagonal are not read).
pub(crate) fn diagonal_blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && t[(i + 1, i)] != 0.0 {
            2
        } else {
            1
        };
        out.push((i, size));
        i += size;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_follow_the_nonzero_subdiagonal() {
        let t = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.0, 0.0, 9.0]);
        assert_eq!(diagonal_blocks(&t), vec![(0, 2), (2, 1)]);
        let u = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 0.0, 5.0, 6.0, 0.0, 7.0, 9.0]);
        assert_eq!(diagonal_blocks(&u), vec![(0, 1), (1, 2)]);
        assert!(diagonal_blocks(&DMatrix::zeros(0, 0)).is_empty());
    }
}
