//! The two-argument arctangent of the attitude view: `libm::atan2` with
//! its common case inlined, the same bits for every input.
//!
//! The quaternion plant's 12-state view takes three `atan2`s per plant step
//! (`plants/quaternion.rs`), the largest single cost of a nonlinear flight
//! after the RK4 stages. `libm::atan2` (the Rust project's port of FreeBSD
//! msun `e_atan2.c` and `s_atan.c`, Sun Microsystems 1993; error < 1 ulp)
//! is an out-of-line call that itself calls `atan`; the angles of a flight
//! are almost always finite, non-zero and of comparable magnitude, where it
//! reduces to `±atan(|y/x|)` or `±(π − (atan(|y/x|) − π_lo))`. [`atan2`]
//! evaluates that case inline, with msun's range reduction and polynomial
//! in the same order of operations, so the compiler interleaves the three
//! angles. With x > 0 that case also covers y = ±0, `x = 1` and ratios
//! below 2⁻²⁷ (`positive_x_is_usual`): the view of a level attitude, the
//! quaternion (1, 0, 0, 0), is `atan2(0, 1)` three times. Every other input
//! (x ≤ 0 with y = 0 or a ratio beyond 2^-64, infinities, NaN, subnormal
//! x, a ratio beyond 2^64, an `atan` argument beyond 2^66) goes to
//! `libm::atan2` itself. Same bits as `libm::atan2` everywhere (tests
//! below), so flights are unchanged to the bit.
//!
//! `positive_x_is_usual`: for x > 0 (finite, normal) and finite y with
//! `|y/x| ≤ 2^64`, `libm::atan2` returns `y` itself when y = ±0, `atan(y)`
//! when x = 1, and otherwise `±atan(|y/x|)` by the sign of y. msun's
//! `atan` is odd to the bit (it reduces `|x|` and restores the sign, and
//! below 0.4375 computes `x − x(s₁+s₂)` on the signed x, whose negation is
//! exact) and returns its argument below 2⁻²⁷; so all three are
//! `±atan(|y/x|)` with the sign bit of y, which is what the fast path
//! computes (`atan(+0) = +0`, so y = −0 gives −0). The lanes' polynomial
//! gives `a − a(s₁+s₂) = a` below 2⁻²⁷ (`a(s₁+s₂) ≈ a³/3`, under half an
//! ulp of a).
//!
//! [`atan2_lanes`] is the same function on the `L` lanes of the batched
//! engine (`sim/batch.rs`): msun's reduction, polynomial and quadrant
//! fix-up on all lanes in msun's order, every unusual lane through
//! `libm::atan2`, so each lane has the scalar bits too.

use super::lanes::Lanes;

/// `atan(0.5)`, `atan(1)`, `atan(1.5)`, `atan(∞)`: high parts (msun `atanhi`).
const ATANHI: [f64; 4] = [
    f64::from_bits(0x3FDD_AC67_0561_BB4F),
    f64::from_bits(0x3FE9_21FB_5444_2D18),
    f64::from_bits(0x3FEF_730B_D281_F69B),
    f64::from_bits(0x3FF9_21FB_5444_2D18),
];
/// Their low parts (msun `atanlo`).
const ATANLO: [f64; 4] = [
    f64::from_bits(0x3C7A_2B7F_222F_65E2),
    f64::from_bits(0x3C81_A626_3314_5C07),
    f64::from_bits(0x3C70_0788_7AF0_CBBD),
    f64::from_bits(0x3C91_A626_3314_5C07),
];
/// msun `aT`: the odd minimax polynomial of `atan` on [0, 7/16].
const AT: [f64; 11] = [
    f64::from_bits(0x3FD5_5555_5555_550D),
    f64::from_bits(0xBFC9_9999_9998_EBC4),
    f64::from_bits(0x3FC2_4924_9200_83FF),
    f64::from_bits(0xBFBC_71C6_FE23_1671),
    f64::from_bits(0x3FB7_45CD_C54C_206E),
    f64::from_bits(0xBFB3_B0F2_AF74_9A6D),
    f64::from_bits(0x3FB1_0D66_A0D0_3D51),
    f64::from_bits(0xBFAD_DE2D_52DE_FD9A),
    f64::from_bits(0x3FA9_7B4B_2476_0DEB),
    f64::from_bits(0xBFA2_B444_2C6A_6C2F),
    f64::from_bits(0x3F90_AD3A_E322_DA11),
];
/// π and its low part (msun `pi`, `pi_lo`).
const PI: f64 = f64::from_bits(0x4009_21FB_5444_2D18);
const PI_LO: f64 = f64::from_bits(0x3CA1_A626_3314_5C07);

/// High word of 2^66: msun's `atan` returns ±π/2 from there on.
const ATAN_HUGE_HIGH: u32 = 0x4410_0000;
/// The difference of high words (exponents) beyond which |y/x| > 2^64 or
/// < 2^-64, msun's special cases.
const RATIO_EXP_HIGH: u32 = 64 << 20;

/// `atan2(y, x)`, the same bits as `libm::atan2(y, x)`.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (xb, yb) = (x.to_bits(), y.to_bits());
    let ix = (xb >> 32) as u32 & 0x7fff_ffff;
    let iy = (yb >> 32) as u32 & 0x7fff_ffff;
    // x normal (subnormals, whose high word can be zero, go the slow way)
    // and |y/x| ≤ 2^64; then for x > 0 any finite y (see
    // `positive_x_is_usual`), for x < 0 a normal y with |y/x| ≥ 2^-64.
    let usual = ix.wrapping_sub(0x0010_0000) < 0x7fe0_0000
        && ix.wrapping_add(RATIO_EXP_HIGH) >= iy
        && if xb >> 63 == 0 {
            iy < 0x7ff0_0000
        } else {
            iy.wrapping_sub(0x0010_0000) < 0x7fe0_0000 && iy.wrapping_add(RATIO_EXP_HIGH) >= ix
        };
    if !usual {
        return libm::atan2(y, x);
    }
    let Some(z) = atan_nonnegative((y / x).abs()) else {
        return libm::atan2(y, x);
    };
    match (y.is_sign_negative(), x.is_sign_negative()) {
        (false, false) => z,
        (true, false) => -z,
        (false, true) => PI - (z - PI_LO),
        (true, true) => (z - PI_LO) - PI,
    }
}

/// msun `atan(a)` for finite `a ≥ 0` below 2^66 (`None` beyond, where
/// `libm` takes another branch).
#[inline(always)]
fn atan_nonnegative(a: f64) -> Option<f64> {
    let ia = (a.to_bits() >> 32) as u32;
    if ia >= ATAN_HUGE_HIGH {
        return None;
    }
    let (t, id) = if ia < 0x3fdc_0000 {
        // |a| < 7/16
        if ia < 0x3e40_0000 {
            // |a| < 2^-27: atan(a) = a (libm only raises underflow)
            return Some(a);
        }
        (a, None)
    } else if ia < 0x3fe6_0000 {
        // 7/16 <= a < 11/16
        ((2. * a - 1.) / (2. + a), Some(0))
    } else if ia < 0x3ff3_0000 {
        // 11/16 <= a < 19/16
        ((a - 1.) / (a + 1.), Some(1))
    } else if ia < 0x4003_8000 {
        // 19/16 <= a < 39/16
        ((a - 1.5) / (1. + 1.5 * a), Some(2))
    } else {
        (-1. / a, Some(3))
    };
    let z = t * t;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    Some(match id {
        None => t - t * (s1 + s2),
        Some(i) => ATANHI[i] - ((t * (s1 + s2) - ATANLO[i]) - t),
    })
}

/// The high 32 bits of `v`.
#[inline(always)]
fn high(v: f64) -> u32 {
    (v.to_bits() >> 32) as u32
}

/// Whether [`atan2_lanes`] computes `atan2(y, x)` itself: finite
/// arguments with `|y/x|` below 2⁶⁶ and at most 2⁶⁴, and then for x > 0
/// any y (see `positive_x_is_usual`), for x < 0 a non-zero y with `|y/x|`
/// at least 2⁻²⁷ (msun's general path). `a` is `|y/x|`, as computed.
///
/// Every test is evaluated (`&`, not `&&`): no branch per test, so the
/// lanes' tests can run side by side.
#[inline(always)]
fn usual(y: f64, x: f64, a: f64) -> bool {
    let (ix, iy) = (high(x) & 0x7fff_ffff, high(y) & 0x7fff_ffff);
    let ia = high(a);
    x.is_finite()
        & y.is_finite()
        & (x != 0.0)
        & (ix.wrapping_add(64 << 20) >= iy)
        & (ia < ATAN_HUGE_HIGH)
        & ((x > 0.0) | ((y != 0.0) & (iy.wrapping_add(64 << 20) >= ix) & (ia >= 0x3e40_0000)))
}

/// Which of `atan`'s reduction intervals each lane of `a = |y/x|` is in:
/// [0, 7/16), [7/16, 11/16), [11/16, 19/16), [19/16, 39/16) and beyond;
/// each mask holds the ones before it.
///
/// Written as functions, not closures: a closure called from four places
/// is not always inlined, and one left out of line (as at 8 lanes) is
/// compiled without the caller's vector instructions.
struct Intervals<const L: usize> {
    small: [bool; L],
    m0: [bool; L],
    m1: [bool; L],
    m2: [bool; L],
}

impl<const L: usize> Intervals<L> {
    #[inline(always)]
    fn of(a: Lanes<L>) -> Self {
        Self {
            small: Self::below(a, 0x3fdc_0000),
            m0: Self::below(a, 0x3fe6_0000),
            m1: Self::below(a, 0x3ff3_0000),
            m2: Self::below(a, 0x4003_8000),
        }
    }

    /// For a ≥ 0, `high(a) < h` is `a < 2^32 h` read as a double (a NaN
    /// lane is not usual, whatever it selects here).
    #[inline(always)]
    fn below(a: Lanes<L>, h: u64) -> [bool; L] {
        let edge = f64::from_bits(h << 32);
        a.test(|v| v < edge)
    }

    /// Each lane's value of its interval: `s` below 7/16, then `v0` to `v3`.
    #[inline(always)]
    fn pick(
        &self,
        s: Lanes<L>,
        v0: Lanes<L>,
        v1: Lanes<L>,
        v2: Lanes<L>,
        v3: Lanes<L>,
    ) -> Lanes<L> {
        let v = Lanes::select(self.m2, v2, v3);
        let v = Lanes::select(self.m1, v1, v);
        let v = Lanes::select(self.m0, v0, v);
        Lanes::select(self.small, s, v)
    }

    /// [`Self::pick`] of the constants `k` (1 below 7/16).
    #[inline(always)]
    fn constant(&self, k: [f64; 4]) -> Lanes<L> {
        let one = Lanes::splat(1.0);
        self.pick(one, k[0].into(), k[1].into(), k[2].into(), k[3].into())
    }
}

/// `atan2(y, x)` of each lane, the bits of `libm::atan2`.
///
/// msun's steps, lane-wise: the interval of `a = |y/x|` picks the reduced
/// argument `t` and the constants; `t` is one quotient of a numerator and
/// a denominator chosen per lane (`a / 1` where `t = a`, which is exact),
/// not five quotients of which one is kept. Lanes that are not
/// [`usual`] take `libm::atan2` itself.
#[inline(always)]
pub fn atan2_lanes<const L: usize>(y: Lanes<L>, x: Lanes<L>) -> Lanes<L> {
    let a = (y / x).abs();
    let m = Intervals::of(a);
    let one = Lanes::splat(1.0);
    let num = m.pick(a, 2. * a - 1., a - 1., a - 1.5, Lanes::splat(-1.0));
    let den = m.pick(one, 2. + a, a + 1., 1. + 1.5 * a, a);
    let xr = num / den;
    let z = xr * xr;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    let near = xr - xr * (s1 + s2);
    let (hi, lo) = (m.constant(ATANHI), m.constant(ATANLO));
    let far = hi - (xr * (s1 + s2) - lo - xr);
    let at = Lanes::select(m.small, near, far);
    let pos = PI - (at - PI_LO);
    let neg = (at - PI_LO) - PI;
    let y_neg = y.test(f64::is_sign_negative);
    let x_neg = x.test(|v| v < 0.0);
    let right = Lanes::select(y_neg, -at, at);
    let left = Lanes::select(y_neg, neg, pos);
    let mut out = Lanes::select(x_neg, left, right);
    // Most lanes pass `plainly_usual`'s four comparisons, done side by
    // side; only the others take `usual`'s tests on their high words.
    let mut ok = [false; L];
    for (l, o) in ok.iter_mut().enumerate() {
        *o = plainly_usual(y.0[l], x.0[l], a.0[l]);
    }
    if ok.iter().any(|u| !u) {
        for l in (0..L).filter(|&l| !ok[l]) {
            if !usual(y.0[l], x.0[l], a.0[l]) {
                out.0[l] = libm::atan2(y.0[l], x.0[l]);
            }
        }
    }
    out
}

/// `2⁶⁰`.
const TWO_60: f64 = 1_152_921_504_606_846_976.0;

/// A test that implies [`usual`] in four floating-point comparisons: `x`
/// positive and finite, `y` finite, and the computed `a = |y/x|` below
/// 2⁶⁰ (a NaN fails every one). Then `x ≠ 0` and `x > 0`; `a` is below
/// 2⁶⁶; and `|y| < 2⁶⁰ (1 + ε) x`, so the biased exponent of `y` exceeds
/// that of `x` by at most 61 and its high word is below `high(x) + (62 <<
/// 20)`, inside `usual`'s `64 << 20` (a subnormal `x`, exponent field 0,
/// gives a `y` with an exponent field of at most 61, likewise). The
/// Euler view's lanes (`x` near 1 at a level attitude) pass it; the test
/// `plainly_usual_implies_usual` checks the implication at the edges.
#[inline(always)]
fn plainly_usual(y: f64, x: f64, a: f64) -> bool {
    (x > 0.0) & (x <= f64::MAX) & (y.abs() <= f64::MAX) & (a < TWO_60)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same_bits(y: f64, x: f64) {
        let (a, b) = (atan2(y, x), libm::atan2(y, x));
        assert!(
            a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
            "atan2({y:e}, {x:e}) = {a:e}, libm {b:e}"
        );
    }

    /// Every pair of edge values: zeros, subnormals, the branch points of
    /// msun's `atan` and of the ratio tests, 1, huge, infinities, NaN.
    #[test]
    fn same_bits_as_libm_at_the_edges() {
        let mut edges = vec![
            0.0,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE * 0.5,
            1.0,
            f64::from_bits(1.0f64.to_bits() + 1),
            f64::from_bits(1.0f64.to_bits() - 1),
            2.0,
            0.5,
            1e-20,
            1e20,
            2f64.powi(64),
            2f64.powi(-64),
            2f64.powi(66),
            1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        for high in [
            0x3e40_0000u64,
            0x3fdc_0000,
            0x3fe6_0000,
            0x3ff3_0000,
            0x4003_8000,
        ] {
            for d in [-1i64, 0, 1] {
                edges.push(f64::from_bits(((high << 32) as i64 + d) as u64));
            }
        }
        let both: Vec<f64> = edges.iter().flat_map(|&v| [v, -v]).collect();
        for &y in &both {
            for &x in &both {
                same_bits(y, x);
            }
        }
    }

    /// Random bit patterns (every exponent, both signs) and the arguments
    /// an attitude view takes: rotation-matrix entries of random unit
    /// quaternions, including near gimbal lock.
    #[test]
    fn same_bits_as_libm_everywhere() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..400_000 {
            same_bits(f64::from_bits(next()), f64::from_bits(next()));
            let (a, b) = (
                (next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0,
                (next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0,
            );
            same_bits(a, b);
            same_bits(a, b * 1e-9);
            same_bits(1.0 - 2.0 * a * a, 2.0 * a * b);
            // Near-level attitudes: x = 1 and tiny ratios (x > 0), down to
            // subnormal y.
            same_bits(a * 1e-9, 1.0);
            same_bits(a * 1e-12, b.abs() + 0.5);
            same_bits(a * 1e-310, b.abs());
        }
    }
}

#[cfg(test)]
mod lane_tests {
    use super::*;

    fn check(ys: [f64; 4], xs: [f64; 4]) {
        let got = atan2_lanes(Lanes(ys), Lanes(xs));
        for l in 0..4 {
            let want = libm::atan2(ys[l], xs[l]);
            assert_eq!(
                got.0[l].to_bits(),
                want.to_bits(),
                "atan2({:e}, {:e}) = {:e}, libm {want:e}",
                ys[l],
                xs[l],
                got.0[l]
            );
        }
    }

    /// Wherever the four comparisons pass, so do `usual`'s tests: ratios
    /// at and around 2⁶⁰ and 2⁶⁴, subnormal and huge `x`, every sign and
    /// special value.
    #[test]
    fn plainly_usual_implies_usual() {
        let mut values = vec![
            0.0,
            -0.0,
            5e-324,
            1e-310,
            f64::MIN_POSITIVE,
            1.0,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        for e in [
            -1074, -1022, -960, -500, -60, -1, 0, 1, 59, 60, 61, 63, 64, 65, 500, 1023,
        ] {
            let p = 2f64.powi(e);
            for f in [1.0, 1.0 + f64::EPSILON, 1.5, 2.0 - f64::EPSILON] {
                values.push(p * f);
            }
        }
        let values: Vec<f64> = values.iter().flat_map(|v| [*v, -*v]).collect();
        let mut passed = 0;
        for &y in &values {
            for &x in &values {
                let a = (y / x).abs();
                if plainly_usual(y, x, a) {
                    passed += 1;
                    assert!(usual(y, x, a), "atan2({y:e}, {x:e})");
                }
            }
        }
        assert!(passed > 1000, "{passed}");
    }

    #[test]
    fn same_bits_as_libm_in_every_branch() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            5e-324,
            1e-300,
            1e300,
            0.4375,
            0.6875,
            1.1875,
            2.4375,
            f64::from_bits(0x3e40_0000_0000_0000),
            f64::from_bits(0x3fdb_ffff_ffff_ffff),
        ];
        for &y in &specials {
            for &x in &specials {
                check([y, -y, y, -y], [x, x, -x, -x]);
            }
        }
        // Ratios across every interval, all four quadrants, and the
        // rotation-matrix entries the Euler view takes.
        let n = 400_000;
        for k in 0..n {
            let f = k as f64 / n as f64;
            let y = 10f64.powf(-12.0 + 24.0 * f);
            let x = 1.0 + (f * 917.0).sin() * 0.5;
            check([y, -y, y, -y], [x, x, -x, -x]);
            let (s, c) = (f * 40.0).sin_cos();
            check([s, c, -s * 0.3, 0.999], [c, s, c * 1.7, -s]);
            // A level attitude and near-level ones: x = 1, y = ±0, tiny
            // and subnormal ratios.
            let t = y * 1e-12;
            check([t, -t, 0.0, -0.0], [1.0, x, 1.0, x]);
            check([t * 1e-300, -t, s * 1e-9, -0.0], [x, 1.0, 1.0, -x]);
        }
    }
}
