//! `atan2` of `L` lanes at once, the same bits as `libm::atan2` (the Rust
//! port of FreeBSD msun's `e_atan2.c` and `s_atan.c`, Sun Microsystems
//! 1993) lane by lane: for the usual arguments (finite, nonzero, `x ≠ 1`,
//! `2⁻²⁷ ≤ |y/x| < 2⁶⁴`) the reduction of `|y/x|` to one of msun's five
//! intervals, the polynomial and the quadrant fix-up run on all lanes with
//! msun's operations in msun's order; a lane with any other argument takes
//! `libm::atan2` itself. The quaternion plant's Euler-angle view uses it.

use super::lanes::Lanes;

// msun `s_atan.c` and `e_atan2.c` constants, as the hex words there.
const ATANHI: [f64; 4] = [
    f64::from_bits(0x3FDD_AC67_0561_BB4F),
    f64::from_bits(0x3FE9_21FB_5444_2D18),
    f64::from_bits(0x3FEF_730B_D281_F69B),
    f64::from_bits(0x3FF9_21FB_5444_2D18),
];
const ATANLO: [f64; 4] = [
    f64::from_bits(0x3C7A_2B7F_222F_65E2),
    f64::from_bits(0x3C81_A626_3314_5C07),
    f64::from_bits(0x3C70_0788_7AF0_CBBD),
    f64::from_bits(0x3C91_A626_3314_5C07),
];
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
const PI: f64 = f64::from_bits(0x4009_21FB_5444_2D18);
const PI_LO: f64 = f64::from_bits(0x3CA1_A626_3314_5C07);

/// The high 32 bits of `v`.
#[inline(always)]
fn high(v: f64) -> u32 {
    (v.to_bits() >> 32) as u32
}

/// Whether `atan2(y, x)` takes msun's general path with `|y/x|` at least
/// 2⁻²⁷ (and below 2⁶⁶): the arguments [`atan2_lanes`] computes itself.
#[inline(always)]
fn usual(y: f64, x: f64) -> bool {
    let (ix, iy) = (high(x) & 0x7fff_ffff, high(y) & 0x7fff_ffff);
    let ia = high((y / x).abs());
    x.is_finite()
        && y.is_finite()
        && x != 0.0
        && y != 0.0
        && x.to_bits() != 1f64.to_bits()
        && ix.wrapping_add(64 << 20) >= iy
        && !(x < 0.0 && iy.wrapping_add(64 << 20) < ix)
        && (0x3e40_0000..0x4410_0000).contains(&ia)
}

/// `atan2(y, x)` of each lane, the bits of `libm::atan2`.
#[inline(always)]
pub fn atan2_lanes<const L: usize>(y: Lanes<L>, x: Lanes<L>) -> Lanes<L> {
    let a = (y / x).abs();
    // msun's `atan` of a ≥ 0: the interval of a and its reduced argument.
    let id: [usize; L] = std::array::from_fn(|l| {
        let ia = high(a.0[l]);
        if ia < 0x3fdc_0000 {
            4
        } else if ia < 0x3fe6_0000 {
            0
        } else if ia < 0x3ff3_0000 {
            1
        } else if ia < 0x4003_8000 {
            2
        } else {
            3
        }
    });
    let r = [
        (2. * a - 1.) / (2. + a),
        (a - 1.) / (a + 1.),
        (a - 1.5) / (1. + 1.5 * a),
        -1. / a,
        a,
    ];
    let xr = Lanes::from_fn(|l| r[id[l]].0[l]);
    let z = xr * xr;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    let small = xr - xr * (s1 + s2);
    let hi = Lanes::from_fn(|l| ATANHI[id[l] % 4]);
    let lo = Lanes::from_fn(|l| ATANLO[id[l] % 4]);
    let big = hi - (xr * (s1 + s2) - lo - xr);
    let at = Lanes::select(id.map(|i| i == 4), small, big);
    let pos = PI - (at - PI_LO);
    let neg = (at - PI_LO) - PI;
    Lanes::from_fn(|l| {
        let (yl, xl) = (y.0[l], x.0[l]);
        if !usual(yl, xl) {
            return libm::atan2(yl, xl);
        }
        match (yl < 0.0, xl < 0.0) {
            (false, false) => at.0[l],
            (true, false) => -at.0[l],
            (false, true) => pos.0[l],
            (true, true) => neg.0[l],
        }
    })
}

#[cfg(test)]
mod tests {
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
        }
    }
}
