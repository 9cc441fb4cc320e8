//! The rotor mixer (paper eqs. 7–10 with the arm length restored) and its
//! saturation-aware inverse.
//!
//! Forward map, with `s_i = ω_i|ω_i|` (= ω_i² for forward-spinning rotors):
//! `u1 = Kf Σ s_i`, `τφ = l Kf (s4 − s2)`, `τθ = l Kf (s1 − s3)`,
//! `τψ = Km (s1 − s2 + s3 − s4)`.
//!
//! Inverse, with `S = u1/Kf`, `a = τφ/(l Kf)`, `b = τθ/(l Kf)`, `c = τψ/Km`:
//! `s1 = (S + c)/4 + b/2`, `s3 = (S + c)/4 − b/2`,
//! `s2 = (S − c)/4 − a/2`, `s4 = (S − c)/4 + a/2`.
//!
//! **Saturation priority** (when limits are on): if some `s_i` falls outside
//! `[ω_min², ω_max²]`, the collective thrust is first clamped into the range
//! four rotors can give, then the yaw torque is scaled down (largest factor
//! in [0, 1] that fits), then the roll and pitch torques together, and
//! finally each rotor is clamped. Thrust and attitude come before yaw, like PX4's allocator; unlike
//! PX4's airmode, thrust is kept over roll/pitch authority.

use std::ops::{Add, Div, Mul};

use super::lanes::Real;
use super::params::QuadParams;
use super::state::Input;

/// Result of allocating a wrench to the rotors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation {
    /// Rotor speeds ω1..ω4 (rad/s); negative only when limits are off and
    /// the wrench needs reversed thrust.
    pub omega: [f64; 4],
    /// The wrench these speeds produce (equals the request unless clamped).
    pub applied: Input,
    /// Whether the request had to be modified to respect the limits.
    pub clamped: bool,
}

/// Maps between the wrench `U` and the rotor speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer {
    kf: f64,
    km: f64,
    arm: f64,
    /// `1/Kf, 1/(l Kf), 1/(l Kf), 1/Km`: the inverse map multiplies (four
    /// divisions per control update saved).
    inv: [f64; 4],
}

/// How far (in rad²/s²) an `s_i` of the unlimited inverse may lie outside
/// `[ω_min², ω_max²]` and still count as within the limits (the command is
/// then only clamped to them, not desaturated).
pub(crate) const FIT_TOLERANCE: f64 = 1e-12;

/// Coefficients of `s_i` in (S, a, b, c): `s_i = S/4 + ca·a + cb·b + cc·c`.
const COEF: [[f64; 3]; 4] = [
    [0.0, 0.5, 0.25],   // s1: +b/2 + c/4
    [-0.5, 0.0, -0.25], // s2: −a/2 − c/4
    [0.0, -0.5, 0.25],  // s3: −b/2 + c/4
    [0.5, 0.0, -0.25],  // s4: +a/2 − c/4
];

impl Mixer {
    /// The mixer of a parameter set.
    pub fn new(p: &QuadParams) -> Self {
        Self {
            kf: p.kf,
            km: p.km,
            arm: p.arm_length,
            inv: [
                1.0 / p.kf,
                1.0 / (p.arm_length * p.kf),
                1.0 / (p.arm_length * p.kf),
                1.0 / p.km,
            ],
        }
    }

    /// `s_i = ω_i|ω_i|` needed for a wrench (no limits).
    pub fn speeds_squared(&self, u: &Input) -> [f64; 4] {
        let (s, a, b, c) = self.normalized(u);
        squares(s, a, b, c)
    }

    /// The wrench produced by rotor speeds `omega`.
    pub fn wrench(&self, omega: &[f64; 4]) -> Input {
        let [kf, arm_kf, km] = self.forward_coefficients();
        Input::from(wrench_of(kf, arm_kf, km, omega.map(|w| w * w.abs())))
    }

    /// Allocates `u` to the rotors. With `limits = Some((ω_min, ω_max))` the
    /// request is desaturated in the documented priority order.
    ///
    /// Without limits this is four square roots, inlined into the control
    /// update (a flight at a 10 µs control period calls it every step); the
    /// desaturation is a call of its own.
    #[inline]
    pub fn allocate(&self, u: &Input, limits: Option<(f64, f64)>) -> Allocation {
        match limits {
            None => {
                let (s, a, b, c) = self.normalized(u);
                let [s1, s2, s3, s4] = squares(s, a, b, c);
                let root = |v: f64| v.abs().sqrt().copysign(v);
                Allocation {
                    omega: [root(s1), root(s2), root(s3), root(s4)],
                    applied: *u,
                    clamped: false,
                }
            }
            Some(limits) => self.allocate_limited(u, limits),
        }
    }

    /// [`Mixer::allocate`] with rotor-speed limits `(ω_min, ω_max)`.
    #[inline(never)]
    fn allocate_limited(&self, u: &Input, (wmin, wmax): (f64, f64)) -> Allocation {
        let (s, mut a, mut b, mut c) = self.normalized(u);
        let (lo, hi) = (wmin * wmin, wmax * wmax);
        let sq = squares;
        let fits = |v: &[f64; 4]| {
            v.iter()
                .all(|x| *x >= lo - FIT_TOLERANCE && *x <= hi + FIT_TOLERANCE)
        };
        let mut clamped = false;
        let mut s_used = s;
        if !fits(&sq(s, a, b, c)) {
            clamped = true;
            // Collective thrust first: keep S/4 inside [lo, hi].
            s_used = s.clamp(4.0 * lo, 4.0 * hi);
            // Yaw: largest scale in [0, 1] that fits given roll/pitch.
            let base = sq(s_used, a, b, 0.0);
            let k = largest_scale(&base, &COEF.map(|k| k[2] * c), lo, hi);
            c *= k;
            if !fits(&sq(s_used, a, b, c)) {
                // Roll and pitch together, with yaw already at zero if needed.
                let base = sq(s_used, 0.0, 0.0, c);
                let dir = COEF.map(|k| k[0] * a + k[1] * b);
                let k = largest_scale(&base, &dir, lo, hi);
                a *= k;
                b *= k;
            }
        }
        let omega = sq(s_used, a, b, c).map(|v| v.clamp(lo, hi).sqrt());
        Allocation {
            omega,
            applied: self.wrench(&omega),
            clamped,
        }
    }

    /// `Kf, l Kf, Km`: what [`Mixer::wrench`] multiplies the sums and
    /// differences of `s_i = ω_i|ω_i|` by ([`wrench_of`]).
    pub(crate) fn forward_coefficients(&self) -> [f64; 3] {
        [self.kf, self.arm * self.kf, self.km]
    }

    /// `1/Kf, 1/(l Kf), 1/(l Kf), 1/Km`: what the inverse map multiplies
    /// the wrench by, component by component, before [`squares`].
    pub(crate) fn inverse_coefficients(&self) -> [f64; 4] {
        self.inv
    }

    #[inline(always)]
    fn normalized(&self, u: &Input) -> (f64, f64, f64, f64) {
        let k = &self.inv;
        (u[0] * k[0], u[1] * k[1], u[2] * k[2], u[3] * k[3])
    }
}

/// `s_i = S/4 + ca·a + cb·b + cc·c` for the four rotors, of one flight
/// (`f64`) or of every lane of a batch (`Lanes`, the same operations lane
/// by lane: `model::actuator_lanes`).
#[inline(always)]
pub(crate) fn squares<T>(s: T, a: T, b: T, c: T) -> [T; 4]
where
    T: Copy + Add<Output = T> + Div<f64, Output = T>,
    f64: Mul<T, Output = T>,
{
    let si = |k: [f64; 3]| s / 4.0 + k[0] * a + k[1] * b + k[2] * c;
    // Written out rather than `COEF.map(si)`: the flight's hot path holds
    // no `array::map`, which the inliner once left as calls (see
    // `plants::quaternion`).
    [si(COEF[0]), si(COEF[1]), si(COEF[2]), si(COEF[3])]
}

/// The forward map from `s_i = ω_i|ω_i|` with coefficients `Kf`, `l Kf`,
/// `Km` ([`Mixer::forward_coefficients`]), of one flight (`f64`) or of
/// every lane of a batch (`Lanes`, the same operations lane by lane:
/// `model::actuator_lanes`).
#[inline(always)]
pub(crate) fn wrench_of<T: Real>(kf: T, arm_kf: T, km: T, s: [T; 4]) -> [T; 4] {
    [
        kf * (s[0] + s[1] + s[2] + s[3]),
        arm_kf * (s[3] - s[1]),
        arm_kf * (s[0] - s[2]),
        km * (s[0] - s[1] + s[2] - s[3]),
    ]
}

/// Largest `k ∈ [0, 1]` with `lo ≤ base_i + k·dir_i ≤ hi` for all i, given a
/// feasible `base` (0 if even `base` is infeasible).
fn largest_scale(base: &[f64; 4], dir: &[f64; 4], lo: f64, hi: f64) -> f64 {
    let mut k: f64 = 1.0;
    for (b0, d) in base.iter().zip(dir) {
        if *d > 0.0 {
            k = k.min((hi - b0) / d);
        } else if *d < 0.0 {
            k = k.min((lo - b0) / d);
        }
    }
    k.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mixer() -> (QuadParams, Mixer) {
        let p = QuadParams::default();
        (p, Mixer::new(&p))
    }

    #[test]
    fn inverse_then_forward_is_identity() {
        let (_, m) = mixer();
        let u = Input::new(9.81, 0.01, -0.02, 0.003);
        let al = m.allocate(&u, None);
        assert!((m.wrench(&al.omega) - u).norm() < 1e-12);
        assert!(!al.clamped);
    }

    #[test]
    fn hover_speed_is_500_rad_s() {
        let (p, m) = mixer();
        let al = m.allocate(&Input::new(p.hover_thrust(), 0.0, 0.0, 0.0), None);
        for w in al.omega {
            assert!((w - p.hover_rotor_speed()).abs() < 1e-9);
        }
    }

    #[test]
    fn saturation_drops_yaw_before_roll_pitch() {
        let (p, m) = mixer();
        let lim = Some((0.0, p.omega_max()));
        // A yaw demand that cannot be met beside a moderate roll demand.
        let u = Input::new(p.hover_thrust(), 0.05, 0.0, 0.5);
        let al = m.allocate(&u, lim);
        assert!(al.clamped);
        assert!((al.applied[0] - u[0]).abs() < 1e-9, "thrust kept");
        assert!((al.applied[1] - u[1]).abs() < 1e-9, "roll kept");
        assert!(al.applied[3] < u[3] && al.applied[3] > 0.0, "yaw reduced");
        for w in al.omega {
            assert!((0.0..=p.omega_max() + 1e-9).contains(&w));
        }
    }

    #[test]
    fn impossible_thrust_is_clamped_and_reported() {
        let (p, m) = mixer();
        let al = m.allocate(
            &Input::new(100.0, 0.0, 0.0, 0.0),
            Some((0.0, p.omega_max())),
        );
        assert!(al.clamped);
        assert!((al.applied[0] - 2.0 * p.hover_thrust()).abs() < 1e-9);
        let al = m.allocate(&Input::new(-5.0, 0.0, 0.0, 0.0), Some((0.0, p.omega_max())));
        assert!(al.clamped && al.applied[0].abs() < 1e-12);
    }
}
