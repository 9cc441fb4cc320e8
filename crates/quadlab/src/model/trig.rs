//! Sine and cosine for the equations of motion: `libm::sincos` with its
//! common cases inlined.
//!
//! `libm` (the Rust project's port of musl/FreeBSD msun, error < 1 ulp)
//! returns `(x, 1)` for |x| < 2⁻²⁷·√2, evaluates the fdlibm kernels
//! `__kernel_sin` and `__kernel_cos` (Sun Microsystems 1993; minimax
//! polynomials of degree 13 and 14) directly for |x| ≤ π/4, and reduces
//! larger arguments to [−π/4, π/4] first. Attitude angles almost always
//! fall in the first two cases. [`sincos`] handles those two inline, with
//! the kernels' operations in the same order, so the compiler interleaves
//! the three angles of a derivative evaluation instead of making three
//! calls (a nonlinear flight runs ≈ 7 % faster); every other argument goes
//! to `libm::sincos`. The result is the same to the bit as `libm::sincos`
//! for every input (tests below).
//!
//! Why `libm` and not the platform's `sin_cos`: it is pure Rust, so a
//! flight gives the same bits on every platform, and glibc's `sincos`
//! costs about twice as much here (it saves and restores the floating-point
//! environment on each call).

use super::lanes::{Lanes, Real};

// fdlibm `k_sin.c` and `k_cos.c` coefficients (the hex words there), as
// `libm` 0.2 spells them.
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// High word of |x| at π/4 and at 2⁻²⁷·√2: libm's branch points.
const PI_4_HIGH: u32 = 0x3fe9_21fb;
const TINY_HIGH: u32 = 0x3e46_a09e;

/// `(sin x, cos x)`, the same bits as `libm::sincos(x)`.
#[inline(always)]
pub fn sincos(x: f64) -> (f64, f64) {
    let ix = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    if ix < TINY_HIGH {
        (x, 1.0)
    } else if ix <= PI_4_HIGH {
        (kernel_sin(x), kernel_cos(x))
    } else {
        libm::sincos(x)
    }
}

/// `(sin x, cos x)` of each lane, the same bits as [`sincos`] (and so as
/// `libm::sincos`) lane by lane: the kernels are the same generic code, run
/// on all lanes at once, and a lane outside the kernels' range takes
/// [`sincos`]'s own branch.
///
/// The tiny lanes' `(x, 1)` is selected lane-wise (a level heading is
/// tiny at every step); only lanes beyond π/4 branch, to `libm::sincos`.
#[inline(always)]
pub fn sincos_lanes<const L: usize>(x: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    let high = |v: f64| (v.to_bits() >> 32) as u32 & 0x7fff_ffff;
    let tiny = x.test(|v| high(v) < TINY_HIGH);
    let far = x.test(|v| high(v) > PI_4_HIGH);
    let mut s = Lanes::select(tiny, x, kernel_sin(x));
    let mut c = Lanes::select(tiny, Lanes::splat(1.0), kernel_cos(x));
    if far.iter().any(|f| *f) {
        for l in (0..L).filter(|&l| far[l]) {
            (s.0[l], c.0[l]) = libm::sincos(x.0[l]);
        }
    }
    (s, c)
}

/// fdlibm `__kernel_sin(x, 0, 0)`.
#[inline(always)]
fn kernel_sin<T: Real>(x: T) -> T {
    let k = T::from;
    let z = x * x;
    let w = z * z;
    let r = k(S2) + z * (k(S3) + z * k(S4)) + z * w * (k(S5) + z * k(S6));
    let v = z * x;
    x + v * (k(S1) + z * r)
}

/// fdlibm `__kernel_cos(x, 0)`.
#[inline(always)]
fn kernel_cos<T: Real>(x: T) -> T {
    let k = T::from;
    let z = x * x;
    let w = z * z;
    let r = z * (k(C1) + z * (k(C2) + z * k(C3))) + w * w * (k(C4) + z * (k(C5) + z * k(C6)));
    let hz = k(0.5) * z;
    let w = k(1.0) - hz;
    w + (((k(1.0) - w) - hz) + z * r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same_bits(x: f64) {
        let (s, c) = sincos(x);
        let (ls, lc) = libm::sincos(x);
        assert!(
            s.to_bits() == ls.to_bits() && c.to_bits() == lc.to_bits(),
            "x = {x:e}: ({s:e}, {c:e}) vs libm ({ls:e}, {lc:e})"
        );
    }

    #[test]
    fn same_bits_as_libm_everywhere() {
        let edges = [
            0.0,
            5e-324,
            f64::MIN_POSITIVE,
            f64::from_bits(0x3e46_a09d_ffff_ffff),
            f64::from_bits(0x3e46_a09e_0000_0000),
            f64::from_bits(0x3fe9_21fb_0000_0000),
            f64::from_bits(0x3fe9_21fb_ffff_ffff),
            f64::from_bits(0x3fe9_21fc_0000_0000),
            std::f64::consts::FRAC_PI_4,
            1.0,
            1e300,
            f64::INFINITY,
            f64::NAN,
        ];
        for x in edges {
            same_bits(x);
            same_bits(-x);
        }
        // Log-uniform over [1e-10, 10], both signs: all three branches.
        let n = 1_000_000;
        for k in 0..n {
            let x = 10f64.powf(-10.0 + 11.0 * k as f64 / n as f64);
            same_bits(x);
            same_bits(-x);
        }
    }

    #[test]
    fn lanes_give_the_scalar_bits_in_every_branch() {
        let xs = [
            0.3,
            -1e-12,
            2.5,
            -std::f64::consts::FRAC_PI_4,
            f64::NAN,
            1e300,
            -3.0,
            0.785,
        ];
        let (s, c) = sincos_lanes(Lanes::<8>(xs));
        for (l, x) in xs.into_iter().enumerate() {
            let (ls, lc) = sincos(x);
            assert_eq!(
                (s.0[l].to_bits(), c.0[l].to_bits()),
                (ls.to_bits(), lc.to_bits())
            );
        }
        for k in 0..100_000 {
            let x = Lanes::<4>::from_fn(|l| -4.0 + 8.0 * ((k * 4 + l) as f64 / 400_000.0));
            let (s, c) = sincos_lanes(x);
            for l in 0..4 {
                let (ls, lc) = libm::sincos(x.0[l]);
                assert_eq!(
                    (s.0[l].to_bits(), c.0[l].to_bits()),
                    (ls.to_bits(), lc.to_bits())
                );
            }
        }
    }

    #[test]
    fn agrees_with_the_platform_within_two_ulp() {
        for k in 0..100_000 {
            let x = -1.5 + 3.0 * k as f64 / 100_000.0;
            let (s, c) = sincos(x);
            assert!((s - x.sin()).abs() <= f64::EPSILON * s.abs(), "sin {x}");
            assert!((c - x.cos()).abs() <= f64::EPSILON * c.abs(), "cos {x}");
        }
    }
}
