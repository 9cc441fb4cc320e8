//! Eigenvalues of a real square matrix, by the implementation that is faster
//! at its size.
//!
//! Both compute the real Schur form by Hessenberg reduction and shifted QR
//! iterations. nalgebra's algorithm (unblocked Householder and double-shift
//! Francis steps, run by [`super::schur::schur_eigenvalues`] without the Schur
//! vectors, nalgebra's eigenvalues to the bit) is the faster below
//! [`BLOCKED_EIGEN_ORDER`] states; from there on faer's (blocked Hessenberg
//! reduction, multishift QR with aggressive early deflation, as LAPACK
//! `dgeev`/`dhseqr`) is. The crossover was measured side by side on random
//! dense matrices against nalgebra's own `Schur`, which also accumulated the
//! vectors (2-core Xeon, docs/PERFORMANCE.md, target 4): faer/nalgebra time
//! 1.8 at n = 32, 1.2 at 96, 0.48 at 128, 0.36 at 300.

use nalgebra::{Complex, DMatrix};

use super::schur::schur_eigenvalues;

/// Order from which [`eigenvalues`] uses faer's blocked eigensolver.
pub const BLOCKED_EIGEN_ORDER: usize = 112;

/// The eigenvalues of the square matrix `m`, in no particular order; `None`
/// if the QR iteration does not converge or an eigenvalue is not finite
/// (overflow inside the iteration). The caller checks that `m` is square
/// and finite.
pub fn eigenvalues(m: DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = m.nrows();
    let ev: Vec<Complex<f64>> = if n >= BLOCKED_EIGEN_ORDER {
        blocked_eigenvalues(&m)?
    } else {
        // Where nalgebra's iteration stalls even after balancing, faer's
        // (aggressive early deflation) is the second opinion.
        small_eigenvalues(&m).or_else(|| blocked_eigenvalues(&m))?
    };
    ev.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(ev)
}

/// Eigenvalues by nalgebra's Francis QR with the iteration budget of
/// LAPACK's `dhseqr` (30·max(10, n) sweeps in all). Where the iteration
/// stalls — it does on some badly scaled 20–60-state loops with motor-lag
/// and delay states — it is run again after Parlett–Reinsch balancing (an
/// exact diagonal similarity by powers of 2, what LAPACK's `dgeev` does by
/// default), then with the deflation tolerance relaxed from ε to 64 ε
/// (balanced, then not). `None` when all stall. Balancing is skipped for a
/// matrix with entries beyond 1e150 (or not finite): its power-of-2 scaling
/// would overflow and never settle. The small budget matters: a stalling
/// matrix costs 30·n sweeps, not 100,000, before the balanced retry.
fn small_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let budget = 30 * m.nrows().max(10);
    let schur = |a: &DMatrix<f64>, eps: f64| schur_eigenvalues(a.clone(), eps, budget);
    if let Some(ev) = schur(m, f64::EPSILON) {
        return Some(ev);
    }
    if m.iter().all(|v| v.abs() < 1e150) {
        let mut balanced = m.clone();
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
        if let Some(ev) =
            schur(&balanced, f64::EPSILON).or_else(|| schur(&balanced, 64.0 * f64::EPSILON))
        {
            return Some(ev);
        }
    }
    schur(m, 64.0 * f64::EPSILON)
}

/// Eigenvalues by faer's blocked Hessenberg reduction and multishift QR
/// with aggressive early deflation (LAPACK `dhseqr`'s algorithm).
fn blocked_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = m.nrows();
    Some(
        faer::MatRef::from_column_major_slice(m.as_slice(), n, n)
            .eigenvalues()
            .ok()?
            .into_iter()
            .map(|z| Complex::new(z.re, z.im))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block-diagonal matrix with known eigenvalues `−k ± k i/2` and `−k`
    /// (2×2 rotation-scaling blocks and 1×1 blocks), hidden by an orthogonal
    /// similarity (a product of Householder reflections).
    fn known_spectrum(n: usize) -> (DMatrix<f64>, Vec<Complex<f64>>) {
        let mut d = DMatrix::<f64>::zeros(n, n);
        let mut ev = Vec::new();
        let mut i = 0;
        while i < n {
            let k = (i + 1) as f64;
            if i + 1 < n && i % 3 == 0 {
                d[(i, i)] = -k;
                d[(i + 1, i + 1)] = -k;
                d[(i, i + 1)] = k / 2.0;
                d[(i + 1, i)] = -k / 2.0;
                ev.push(Complex::new(-k, k / 2.0));
                ev.push(Complex::new(-k, -k / 2.0));
                i += 2;
            } else {
                d[(i, i)] = -k;
                ev.push(Complex::new(-k, 0.0));
                i += 1;
            }
        }
        let mut q = DMatrix::<f64>::identity(n, n);
        for r in 0..3 {
            let v = DMatrix::from_fn(n, 1, |j, _| ((j * 7 + r * 5) % 11) as f64 - 5.0);
            let h = DMatrix::identity(n, n) - &v * v.transpose() * (2.0 / v.norm_squared());
            q = h * q;
        }
        (&q * d * q.transpose(), ev)
    }

    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        v
    }

    #[test]
    fn both_implementations_find_a_known_spectrum() {
        // Below, at and above the crossover.
        for n in [5, BLOCKED_EIGEN_ORDER - 1, BLOCKED_EIGEN_ORDER, 150] {
            let (m, ev) = known_spectrum(n);
            let got = sorted(eigenvalues(m).unwrap());
            let want = sorted(ev);
            assert_eq!(got.len(), n);
            let err = got
                .iter()
                .zip(&want)
                .map(|(g, w)| (g - w).norm())
                .fold(0.0, f64::max);
            assert!(err < 1e-9 * n as f64, "n = {n}: error {err:e}");
        }
    }

    #[test]
    fn overflow_in_the_iteration_is_none() {
        // nalgebra's unscaled QR overflows on entries near f64::MAX (faer's
        // scales the matrix first and finds the eigenvalues).
        let m = DMatrix::from_fn(3, 3, |i, j| if i <= j + 1 { 1e308 } else { 0.0 });
        assert!(eigenvalues(m).is_none());
    }
}
