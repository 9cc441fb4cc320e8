//! `L` values side by side, one per flight of a batch flown in lockstep
//! (structure of arrays): the number type of the lane-wise plants,
//! controllers and engine (`sim::batch`).
//!
//! Every operation is the scalar IEEE operation applied to each lane in
//! turn (`+ − × ÷`, `sqrt`, `abs`, comparisons), written as a loop over a
//! fixed-size array that the compiler turns into vector instructions of
//! whatever width the calling function is compiled for (AVX2, AVX-512 or
//! SSE2). No operation is fused (Rust never contracts `a·b + c` into an
//! FMA unless asked) or reordered, so each lane gives the same bits as the
//! scalar code written with the same operations in the same order,
//! whatever the instruction set.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// `[f(0), …, f(N − 1)]` (`N ≥ 1`), always inlined: `std::array::from_fn`
/// and `[T; N]::map` are not always (at 8 lanes they were left out of
/// line), and an out-of-line call is compiled without the caller's vector
/// instructions.
#[inline(always)]
pub fn array_of<T: Copy, const N: usize>(mut f: impl FnMut(usize) -> T) -> [T; N] {
    const { assert!(N > 0) };
    let mut out = [f(0); N];
    for (i, o) in out.iter_mut().enumerate().skip(1) {
        *o = f(i);
    }
    out
}

/// `L` f64 lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const L: usize>(pub [f64; L]);

/// The `N·L` values of `v` as one slice, state by state and lane by lane
/// within a state: the form for a loop over every element of a state
/// (an RK4 stage's argument, the step's combination).
///
/// A loop over the states with the lanes inside is, at 8 lanes, vectorized
/// by LLVM across the states, as a gather and a scatter per lane (an
/// AVX-512 target makes them legal; on AMD Zen they cost tens of cycles
/// each, and made the 8-lane engine slower than the 4-lane one). A loop
/// over this slice is vectorized as contiguous loads and stores. Each
/// element gets the same operations either way, so the bits do not change.
#[inline(always)]
pub fn flat<const N: usize, const L: usize>(v: &[Lanes<L>; N]) -> &[f64] {
    // SAFETY: `Lanes<L>` is `repr(transparent)` over `[f64; L]`, so
    // `[Lanes<L>; N]` is `N·L` contiguous, initialized f64s, borrowed for
    // the slice's lifetime.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<f64>(), N * L) }
}

/// [`flat`], mutable.
#[inline(always)]
pub fn flat_mut<const N: usize, const L: usize>(v: &mut [Lanes<L>; N]) -> &mut [f64] {
    // SAFETY: as in `flat`, borrowed mutably and exclusively.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast::<f64>(), N * L) }
}

impl<const L: usize> Lanes<L> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; L])
    }

    /// Lane `l` is `f(l)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        // A loop, not `std::array::from_fn`: that one is not always
        // inlined, and an out-of-line call is compiled without the
        // caller's vector instructions.
        let mut a = [0.0; L];
        for (l, v) in a.iter_mut().enumerate() {
            *v = f(l);
        }
        Self(a)
    }

    /// `f` applied to each lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut a = self.0;
        for v in &mut a {
            *v = f(*v);
        }
        Self(a)
    }

    /// `f` applied lane by lane to `self` and `other`.
    #[inline(always)]
    pub fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = self.0;
        for (o, b) in out.iter_mut().zip(other.0) {
            *o = f(*o, b);
        }
        Self(out)
    }

    /// The correctly rounded square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    /// `|x|` of each lane.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// `f64::clamp` of each lane (`lo ≤ hi`, neither NaN).
    #[inline(always)]
    pub fn clamp(self, lo: f64, hi: f64) -> Self {
        self.map(|v| v.clamp(lo, hi))
    }

    /// `f64::clamp` of each lane to its own `[lo, hi]` (`lo ≤ hi`, neither
    /// NaN): the same two comparisons, without `clamp`'s check of the
    /// bounds, which would leave a panic branch in the vector loop.
    #[inline(always)]
    pub fn clamp_each(self, lo: Self, hi: Self) -> Self {
        Self::from_fn(|l| {
            let v = if self.0[l] < lo.0[l] {
                lo.0[l]
            } else {
                self.0[l]
            };
            if v > hi.0[l] { hi.0[l] } else { v }
        })
    }

    /// Whether each lane is finite (neither infinite nor NaN).
    #[inline(always)]
    pub fn is_finite(self) -> [bool; L] {
        let mut m = [false; L];
        for (o, v) in m.iter_mut().zip(self.0) {
            *o = v.is_finite();
        }
        m
    }

    /// Whether `f` holds of each lane (a loop the caller's vector width
    /// compiles, as [`Self::from_fn`] is).
    #[inline(always)]
    pub fn test(self, f: impl Fn(f64) -> bool) -> [bool; L] {
        let mut m = [false; L];
        for (o, v) in m.iter_mut().zip(self.0) {
            *o = f(v);
        }
        m
    }

    /// Lane `l` is `a[l]` where `mask[l]`, else `b[l]`.
    #[inline(always)]
    pub fn select(mask: [bool; L], a: Self, b: Self) -> Self {
        Self::from_fn(|l| if mask[l] { a.0[l] } else { b.0[l] })
    }
}

/// The arithmetic code written once for one flight and for a batch needs:
/// `f64` itself, or [`Lanes`] of it (the same IEEE operation lane by lane),
/// e.g. libm's sine and cosine kernels (`model::trig`) and the Euler-angle
/// kinematics (`model::dynamics`).
pub(crate) trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + From<f64>
{
}
impl Real for f64 {}
impl<const L: usize> Real for Lanes<L> {}

impl<const L: usize> From<f64> for Lanes<L> {
    #[inline(always)]
    fn from(v: f64) -> Self {
        Self::splat(v)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: Self) -> Self {
                self.zip(b, |x, y| x $op y)
            }
        }
        impl<const L: usize> $tr<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: f64) -> Self {
                self.map(|x| x $op b)
            }
        }
        impl<const L: usize> $tr<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $f(self, b: Lanes<L>) -> Lanes<L> {
                b.map(|y| self $op y)
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

/// Lane `l` of an array of lanes: one flight's vector.
#[inline(always)]
pub fn lane_of<const N: usize, const L: usize>(v: &[Lanes<L>; N], l: usize) -> [f64; N] {
    let mut x = [0.0; N];
    for (xi, vi) in x.iter_mut().zip(v) {
        *xi = vi.0[l];
    }
    x
}

/// Sets lane `l` of an array of lanes to one flight's vector.
#[inline(always)]
pub fn set_lane<const N: usize, const L: usize>(v: &mut [Lanes<L>; N], l: usize, x: &[f64]) {
    for (vi, xi) in v.iter_mut().zip(x) {
        vi.0[l] = *xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_lane_is_the_scalar_operation() {
        let a = Lanes::<4>([1.5, -0.0, 3.0, f64::NAN]);
        let b = Lanes::<4>([0.1, 0.0, -7.0, 2.0]);
        for l in 0..4 {
            let (x, y) = (a.0[l], b.0[l]);
            for (got, want) in [
                ((a + b).0[l], x + y),
                ((a - b).0[l], x - y),
                ((a * b).0[l], x * y),
                ((a / b).0[l], x / y),
                ((2.0 - a).0[l], 2.0 - x),
                ((a / 3.0).0[l], x / 3.0),
                ((-a).0[l], -x),
                (a.abs().sqrt().0[l], x.abs().sqrt()),
            ] {
                // A NaN's sign is not specified (constant folding and the
                // CPU differ); any NaN stops a flight the same way.
                let same = got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan());
                assert!(same, "lane {l}: {got:e} vs {want:e}");
            }
        }
        assert_eq!(a.is_finite(), [true, true, true, false]);
        let m = Lanes::select([true, false, true, false], a, b);
        assert_eq!(m.0[1], 0.0);
        assert_eq!(m.0[2], 3.0);
        let mut v = [Lanes::<4>::splat(0.0); 3];
        set_lane(&mut v, 2, &[1.0, 2.0, 3.0]);
        assert_eq!(lane_of(&v, 2), [1.0, 2.0, 3.0]);
        assert_eq!(lane_of(&v, 1), [0.0; 3]);
    }
}
