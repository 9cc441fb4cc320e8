//! The pivot test of the frequency-response substitutions
//! (`freqresp.rs`, `input_loops.rs`): a pivot counts as zero (a pole
//! within rounding of the point) when its modulus is at most a tolerance.

use nalgebra::Complex;

/// `|z| ≤ tiny`, decided exactly as `z.norm() <= tiny` (`hypot`) decides
/// it, mostly without the `hypot`: `|z| ≥ max(|re|, |im|)`, and a
/// faithfully rounded `hypot` cannot fall below the larger component (a
/// float itself), so a component beyond `tiny` settles it. The test runs
/// for every pivot at every frequency; `hypot` was 3–4 % of the samples
/// of a 96-state `lqr --system`.
#[inline]
pub(crate) fn negligible(z: Complex<f64>, tiny: f64) -> bool {
    if z.re.abs() > tiny || z.im.abs() > tiny {
        return false;
    }
    z.norm() <= tiny
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `negligible` decides as `norm() <= tiny` on components around the
    /// threshold, special values and random pairs of every magnitude.
    #[test]
    fn decides_as_the_norm_does() {
        let tiny = 1e-12f64;
        let edges = [
            0.0,
            -0.0,
            5e-324,
            tiny,
            -tiny,
            f64::from_bits(tiny.to_bits() - 1),
            f64::from_bits(tiny.to_bits() + 1),
            tiny / std::f64::consts::SQRT_2,
            0.7 * tiny,
            1.0,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let check = |re: f64, im: f64, t: f64| {
            let z = Complex::new(re, im);
            assert_eq!(negligible(z, t), z.norm() <= t, "{re:e} {im:e} {t:e}");
        };
        for re in edges {
            for im in edges {
                for t in [tiny, 0.0, 5e-324, f64::MAX, f64::NAN, f64::INFINITY] {
                    check(re, im, t);
                }
            }
        }
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        for _ in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let scale = 10f64.powi((state % 40) as i32 - 30);
            let re = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale;
            let im = ((state >> 20) as f64 / (1u64 << 44) as f64 - 0.5) * scale;
            check(re, im, tiny);
            // at the threshold: |z| itself and the float just below it
            let r = Complex::new(re, im).norm();
            if r > 0.0 {
                check(re, im, r);
                check(re, im, f64::from_bits(r.to_bits() - 1));
            }
        }
    }
}
