//! The pivot test of the frequency-response substitutions
//! (`freqresp.rs`, `input_loops.rs`): a pivot counts as zero (a pole
//! within rounding of the point) when its modulus is at most a tolerance.

use nalgebra::Complex;

/// `|z| ≤ tiny`, decided exactly as `z.norm() <= tiny` (`hypot`) decides
/// it, mostly without the `hypot`: a component beyond `tiny` settles it,
/// because `hypot(x, y) ≥ max(|x|, |y|)`. That holds for the exact value,
/// for any faithfully rounded `hypot` (the larger component is a float
/// below or at the exact value), and for glibc's algorithm (≥ 2.35, error
/// below one ulp): it returns `|x| + |y|` when the smaller is below
/// 2⁻⁵⁴ of the larger, and otherwise starts from the square root of a
/// rounded `x² + y²`, which is at least the rounded `max²`, whose root is
/// the larger component. The test below checks it on components of every
/// ratio. The pivot test runs for every pivot at every frequency; `hypot`
/// was 3–4 % of the samples of a 96-state `lqr --system`.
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
        // Random pairs whose components differ by every ratio from 1 to
        // 2^-130, where hypot is closest to the larger component; half of
        // them around `tiny`, half at every magnitude down to subnormals.
        let mut next = crate::test_matrices::xorshift(0x2545_F491_4F6C_DD1D);
        for _ in 0..100_000 {
            let (a, b, c) = (next(), next(), next());
            let unit = |v: u64| (v >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let scale = if c & (1 << 21) == 0 {
                10f64.powi((c % 40) as i32 - 30)
            } else {
                2f64.powi(30 - (c % 1100) as i32)
            };
            let re = unit(a) * scale;
            let im = unit(b) * scale * 2f64.powi(-(((c >> 8) % 131) as i32));
            let (re, im) = if c & (1 << 20) == 0 {
                (re, im)
            } else {
                (im, re)
            };
            check(re, im, tiny);
            // at the threshold: |z| itself, the larger component and the
            // floats just below them
            let r = Complex::new(re, im).norm();
            let m = re.abs().max(im.abs());
            for t in [r, m] {
                if t > 0.0 {
                    check(re, im, t);
                    check(re, im, f64::from_bits(t.to_bits() - 1));
                }
            }
        }
    }
}
