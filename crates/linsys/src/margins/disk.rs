//! Disk margins (Seiler, Packard & Gahinet, "An introduction to disk
//! margins", IEEE Control Systems Magazine 40(5), 2020; MATLAB
//! `diskmargin`).
//!
//! The loop is perturbed multiplicatively, `L → L f`, by every factor in the
//! disk `D(α, σ) = { (1 + δ α (1−σ)/2) / (1 − δ α (1+σ)/2) : |δ| ≤ 1 }`
//! (skew σ; σ = 0 is the symmetric disk, balanced between gain increase and
//! decrease). The closed loop stays stable for all of them iff
//! `α < α_max = 1 / ‖S + (σ−1)/2 · I‖∞` with `S = (I + L)⁻¹`. For σ = 0 this
//! is `1/‖S − I/2‖∞ = 1/‖(I − L)(I + L)⁻¹/2‖∞`.
//!
//! From α: the disk meets the real axis at
//! `γ_min = (2 − α(1−σ)) / (2 + α(1+σ))` and
//! `γ_max = (2 + α(1−σ)) / (2 − α(1+σ))` (∞ once `α(1+σ) ≥ 2`), the disk
//! gain margin `[max(γ_min, 0), γ_max]`; a pure phase change `e^{jφ}` is in
//! the disk iff `cos φ ≥ (4 − α²(1+σ²)) / (4 + α²(1−σ²))`, giving the disk
//! phase margin (for σ = 0: `[(2−α)/(2+α), (2+α)/(2−α)]` and `2·atan(α/2)`).
//!
//! For an m×m loop the same formula with the largest singular value σ̄ is
//! the *unstructured* multiloop margin: stability is guaranteed for
//! simultaneous independent factors `f_i ∈ D(α, σ)` in all channels. MATLAB
//! computes instead a μ upper bound over diagonal perturbations, which is
//! larger (less conservative) for m ≥ 2; for m = 1 they coincide.
//!
//! **Exactness.** `‖·‖∞` is the supremum over `ω ∈ [0, ∞]` (`[0, π/T]`
//! discrete) of σ̄. It is bracketed on the grid of [`super::grid`] (plus
//! `ω = 0` and `ω = ∞`) and every local maximum above half the grid maximum
//! is refined by Brent's method in `ln ω`; the peak value is then exact to a
//! few ulps relative (the error is quadratic in the `√ε` abscissa
//! tolerance), the peak frequency to about `10⁻⁸` relative. A peak narrower
//! than the local grid spacing and not near a lightly damped pole can be
//! missed.

use nalgebra::{Complex, DMatrix, SVD};

use super::scalar::brent_max;

/// The disk margin of a loop (or of all loops at once).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskMargin {
    /// `α_max = 1/‖S + (σ−1)/2 I‖∞` (∞ when that norm is 0).
    pub alpha: f64,
    /// The skew σ it was computed with.
    pub skew: f64,
    /// `‖S + (σ−1)/2 I‖∞`.
    pub peak: f64,
    /// Frequency of the peak (rad/s); `f64::INFINITY` when the supremum is
    /// approached as `ω → ∞`.
    pub frequency: f64,
    /// Lower end of the disk gain margin, `max(γ_min, 0)`.
    pub gain_margin_lower: f64,
    /// Upper end of the disk gain margin (`None`: infinite).
    pub gain_margin_upper: Option<f64>,
    /// Disk phase margin (degrees): the loop tolerates phase changes of ± this.
    pub phase_margin_deg: f64,
}

impl DiskMargin {
    /// The margins implied by the peak `‖S + (σ−1)/2 I‖∞ = peak` at `frequency`.
    pub fn from_peak(peak: f64, skew: f64, frequency: f64) -> Self {
        let alpha = if peak > 0.0 {
            1.0 / peak
        } else {
            f64::INFINITY
        };
        let (lower, upper, pm) = if alpha.is_infinite() {
            (0.0, None, 180.0)
        } else {
            let den_lo = 2.0 + alpha * (1.0 + skew);
            let lower = if den_lo > 0.0 {
                ((2.0 - alpha * (1.0 - skew)) / den_lo).max(0.0)
            } else {
                0.0
            };
            let den_hi = 2.0 - alpha * (1.0 + skew);
            let upper = (den_hi > 0.0).then(|| (2.0 + alpha * (1.0 - skew)) / den_hi);
            let a2 = alpha * alpha;
            let num = 4.0 - a2 * (1.0 + skew * skew);
            let den = 4.0 + a2 * (1.0 - skew * skew);
            let pm = if den <= 0.0 {
                180.0
            } else {
                (num / den).clamp(-1.0, 1.0).acos().to_degrees()
            };
            (lower, upper, pm)
        };
        Self {
            alpha,
            skew,
            peak,
            frequency,
            gain_margin_lower: lower,
            gain_margin_upper: upper,
            phase_margin_deg: pm,
        }
    }
}

/// Largest singular value of a complex matrix (`None` if the SVD fails).
pub(crate) fn max_singular_value(m: DMatrix<Complex<f64>>) -> Option<f64> {
    if m.nrows() == 1 && m.ncols() == 1 {
        return Some(m[(0, 0)].norm());
    }
    let svd = SVD::try_new_unordered(m, false, false, f64::EPSILON, 10_000)?;
    Some(svd.singular_values.iter().copied().fold(0.0, f64::max))
}

/// `σ̄(S(jω) − c I)` for a value `s` of the sensitivity `S = (I + L)⁻¹`
/// (from its own realization, [`super::LoopSystem::sensitivity`]),
/// `c = (1 − σ)/2`.
pub(crate) fn shifted_sensitivity_gain(s: DMatrix<Complex<f64>>, c: f64) -> Option<f64> {
    let m = s.nrows();
    let shifted = s - DMatrix::<Complex<f64>>::identity(m, m) * Complex::new(c, 0.0);
    max_singular_value(shifted).filter(|v| v.is_finite())
}

/// `|1/(1 + L) − c|` for a SISO value `L`.
pub(crate) fn siso_balanced(l: Complex<f64>, c: f64) -> Option<f64> {
    let one = Complex::new(1.0, 0.0);
    let v = (one / (one + l) - c).norm();
    v.is_finite().then_some(v)
}

/// Supremum of `g(ω)` over the grid (values `vals`) and the `endpoints`
/// `(ω, g)` (e.g. `ω = 0`, `ω = ∞`), each local maximum refined. Returns
/// `(peak, frequency)`, or `None` when `g` has no finite value at all.
pub(crate) fn peak<G>(
    grid: &[f64],
    vals: &[Option<f64>],
    endpoints: &[(f64, f64)],
    g: &G,
) -> Option<(f64, f64)>
where
    G: Fn(f64) -> Option<f64>,
{
    let mut best = (f64::NEG_INFINITY, f64::NAN);
    let consider = |v: f64, w: f64, best: &mut (f64, f64)| {
        if v.is_finite() && v > best.0 {
            *best = (v, w);
        }
    };
    for &(w, v) in endpoints {
        consider(v, w, &mut best);
    }
    let grid_max = vals.iter().flatten().copied().fold(0.0, f64::max);
    let mut candidates: Vec<usize> = (0..vals.len())
        .filter(|&i| {
            let Some(v) = vals[i] else { return false };
            consider(v, grid[i], &mut best);
            let left = i.checked_sub(1).and_then(|j| vals[j]);
            let right = vals.get(i + 1).copied().flatten();
            v >= 0.5 * grid_max && left.is_some_and(|l| v >= l) && right.is_some_and(|r| v >= r)
        })
        .collect();
    candidates.sort_by(|&a, &b| vals[b].unwrap_or(0.0).total_cmp(&vals[a].unwrap_or(0.0)));
    candidates.truncate(16);
    for i in candidates {
        let (t, v) = brent_max(
            |t| g(t.exp()).unwrap_or(f64::NAN),
            grid[i - 1].ln(),
            grid[i + 1].ln(),
        );
        consider(v, t.exp(), &mut best);
    }
    best.0.is_finite().then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_disk_formulas() {
        for alpha in [0.1, 0.5, 1.0, 1.9, 3.0] {
            let d = DiskMargin::from_peak(1.0 / alpha, 0.0, 1.0);
            assert!((d.alpha - alpha).abs() < 1e-15);
            assert!((d.gain_margin_lower - ((2.0 - alpha) / (2.0 + alpha)).max(0.0)).abs() < 1e-15);
            match d.gain_margin_upper {
                Some(u) => assert!((u - (2.0 + alpha) / (2.0 - alpha)).abs() < 1e-12),
                None => assert!(alpha >= 2.0),
            }
            let pm = 2.0 * (alpha / 2.0).atan().to_degrees();
            assert!((d.phase_margin_deg - pm).abs() < 1e-12, "{alpha}");
        }
    }

    #[test]
    fn skewed_disk_meets_unit_circle_where_the_formula_says() {
        // The point e^{jφ} at the disk phase margin maps back to |δ| = 1.
        for (alpha, skew) in [(0.7, 0.5), (1.2, -0.4), (0.3, 1.0)] {
            let d = DiskMargin::from_peak(1.0 / alpha, skew, 1.0);
            let f = Complex::from_polar(1.0, d.phase_margin_deg.to_radians());
            let delta = (f - 1.0) / (alpha * ((1.0 - skew) / 2.0 + f * (1.0 + skew) / 2.0));
            assert!((delta.norm() - 1.0).abs() < 1e-12, "{alpha} {skew}");
            let g = d.gain_margin_lower;
            let delta = (g - 1.0) / (alpha * ((1.0 - skew) / 2.0 + g * (1.0 + skew) / 2.0));
            assert!((delta.abs() - 1.0).abs() < 1e-12);
        }
    }
}
