//! The nonlinear rigid body with its attitude as a unit quaternion
//! (`plant = "nonlinear"`): the same forces and torques as the Euler-angle
//! equations of [`crate::model::dynamics`], without their singularity at
//! |θ| = 90°.
//!
//! State (13): `[x y z | q0 q1 q2 q3 | ẋ ẏ ż | p q r]`, positions and
//! velocities inertial, `q = q0 + q1 i + q2 j + q3 k` the rotation from body
//! to inertial axes, p, q, r body rates. With `R(q)` its rotation matrix:
//!
//! - `m v̇ = R e3 F − m g e3 − A_drag (v − w) + f_ext`, `R e3 = (2(q1 q3 +
//!   q0 q2), 2(q2 q3 − q0 q1), 1 − 2(q1² + q2²))`;
//! - `q̇ = ½ q ⊗ (0, p, q, r)`;
//! - `(ṗ, q̇, ṙ)` from Euler's equations with the rotor gyroscopic terms,
//!   exactly as the Euler-angle plant.
//!
//! After every RK4 step the quaternion is divided by its norm. The ZYX Euler
//! angles the controllers, the log and the metrics see are derived from
//! `R`: `φ = atan2(R32, R33)`, `θ = atan2(−R31, √(R11² + R21²))`,
//! `ψ = atan2(R21, R11)` (the `atan2` form of θ keeps full precision near
//! ±90°), so φ and ψ are principal values in (−π, π] — what an attitude
//! estimator on a real vehicle reports: a completed roll turn reads φ = 0
//! again, not 2π. At |θ| = 90° φ and ψ are not separately defined (gimbal
//! lock of the *description*); the flight goes on.

use nalgebra::SVector;

use crate::model::atan2::atan2;
use crate::model::state::idx;
use crate::model::{External, Input, QuadParams, RigidBody, StateVec};
use crate::sim::Plant;

/// The quaternion plant's state vector.
pub type QuatState = SVector<f64, 13>;

/// Named indices into [`QuatState`].
pub mod qidx {
    /// Position x, y, z (inertial, m): `POS..POS + 3`.
    pub const POS: usize = 0;
    /// Unit quaternion q0 (scalar), q1, q2, q3: `QUAT..QUAT + 4`.
    pub const QUAT: usize = 3;
    /// Inertial velocity (m/s): `VEL..VEL + 3`.
    pub const VEL: usize = 7;
    /// Body rates p, q, r (rad/s): `RATE..RATE + 3`.
    pub const RATE: usize = 10;
}

/// The unit quaternion of ZYX Euler angles: `q_z(ψ) ⊗ q_y(θ) ⊗ q_x(φ)`.
pub fn quaternion_from_euler(phi: f64, theta: f64, psi: f64) -> [f64; 4] {
    let (sf, cf) = libm::sincos(0.5 * phi);
    let (st, ct) = libm::sincos(0.5 * theta);
    let (sp, cp) = libm::sincos(0.5 * psi);
    [
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    ]
}

/// The rotation matrix (body to inertial) of a unit quaternion, row-major.
#[inline(always)]
pub fn rotation_matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
    let [w, x, y, z] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// ZYX Euler angles `(φ, θ, ψ)` of a unit quaternion, φ and ψ in
/// (−π, π], θ in [−π/2, π/2]. The `atan2`s are `libm`'s, inlined
/// ([`crate::model::atan2`]); the square root is IEEE's, correctly rounded
/// (the same bits as `libm::sqrt`).
#[inline(always)]
pub fn euler_from_quaternion(q: [f64; 4]) -> (f64, f64, f64) {
    let r = rotation_matrix(q);
    (
        atan2(r[2][1], r[2][2]),
        atan2(-r[2][0], (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt()),
        atan2(r[1][0], r[0][0]),
    )
}

/// The quaternion of a state, `[q0 q1 q2 q3]`, indexed one by one rather
/// than by `array::map`: once, a change elsewhere in the crate made the
/// inliner leave those `map`s in the derivative as calls (14 per step, the
/// flight 1.45× as many instructions).
#[inline(always)]
fn quaternion(s: &QuatState) -> [f64; 4] {
    [
        s[qidx::QUAT],
        s[qidx::QUAT + 1],
        s[qidx::QUAT + 2],
        s[qidx::QUAT + 3],
    ]
}

/// The quaternion rigid body.
#[derive(Debug, Clone)]
pub struct QuaternionPlant {
    body: RigidBody,
}

impl QuaternionPlant {
    /// The rigid body of `params`.
    pub fn new(params: QuadParams) -> Self {
        Self {
            body: RigidBody::new(&params),
        }
    }
}

impl Plant<13> for QuaternionPlant {
    fn embed(&self, x: &StateVec) -> QuatState {
        let q = quaternion_from_euler(x[idx::PHI], x[idx::THETA], x[idx::PSI]);
        let mut s = QuatState::zeros();
        for k in 0..3 {
            s[qidx::POS + k] = x[idx::X + k];
            s[qidx::VEL + k] = x[idx::VX + k];
            s[qidx::RATE + k] = x[idx::P + k];
        }
        for (k, v) in q.into_iter().enumerate() {
            s[qidx::QUAT + k] = v;
        }
        s
    }

    #[inline(always)]
    fn view(&self, s: &QuatState) -> StateVec {
        let (phi, theta, psi) = euler_from_quaternion(quaternion(s));
        StateVec::from([
            s[qidx::POS],
            s[qidx::POS + 1],
            s[qidx::POS + 2],
            phi,
            theta,
            psi,
            s[qidx::VEL],
            s[qidx::VEL + 1],
            s[qidx::VEL + 2],
            s[qidx::RATE],
            s[qidx::RATE + 1],
            s[qidx::RATE + 2],
        ])
    }

    #[inline(always)]
    fn derivative(&self, s: &QuatState, u: &Input, omega_r: f64, ext: &External) -> QuatState {
        let [w, x, y, z] = quaternion(s);
        let (p, q, r) = (s[qidx::RATE], s[qidx::RATE + 1], s[qidx::RATE + 2]);
        let v = [s[qidx::VEL], s[qidx::VEL + 1], s[qidx::VEL + 2]];
        let re3 = [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ];
        let a = self
            .body
            .linear_acceleration(re3, v, u[crate::model::state::input::THRUST], ext);
        let dw = self.body.angular_acceleration([p, q, r], u, omega_r, ext);
        QuatState::from([
            v[0],
            v[1],
            v[2],
            -0.5 * (x * p + y * q + z * r),
            0.5 * (w * p + y * r - z * q),
            0.5 * (w * q + z * p - x * r),
            0.5 * (w * r + x * q - y * p),
            a[0],
            a[1],
            a[2],
            dw[0],
            dw[1],
            dw[2],
        ])
    }

    #[inline(always)]
    fn finish_step(&self, mut s: QuatState) -> QuatState {
        let [w, x, y, z] = quaternion(&s);
        let n = w * w + x * x + y * y + z * z;
        let inv = 1.0 / n.sqrt();
        for k in 0..4 {
            s[qidx::QUAT + k] *= inv;
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_angles_round_trip_through_the_quaternion() {
        for k in 0..500 {
            let f = k as f64;
            let (phi, theta, psi) = (
                3.0 * (0.37 * f).sin(),
                1.5 * (0.61 * f).sin(),
                3.0 * (0.23 * f + 1.0).sin(),
            );
            let q = quaternion_from_euler(phi, theta, psi);
            let (a, b, c) = euler_from_quaternion(q);
            assert!(
                (a - phi).abs() < 1e-12 && (b - theta).abs() < 1e-12 && (c - psi).abs() < 1e-12,
                "{phi} {theta} {psi} -> {a} {b} {c}"
            );
        }
    }

    /// `R(q)` against the product `Rz(ψ) Ry(θ) Rx(φ)` written out, whose
    /// third column is the `R e3` of `docs/CONVENTIONS.md`.
    #[test]
    fn rotation_matrix_is_the_zyx_product() {
        let (phi, theta, psi) = (0.4f64, -0.7f64, 2.1f64);
        let r = rotation_matrix(quaternion_from_euler(phi, theta, psi));
        let (sf, cf, st, ct, sp, cp) = (
            phi.sin(),
            phi.cos(),
            theta.sin(),
            theta.cos(),
            psi.sin(),
            psi.cos(),
        );
        let expect = [
            [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
            [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!((r[i][j] - expect[i][j]).abs() < 1e-15, "{i}{j}");
            }
        }
    }

    /// At hover attitude the derivative equals the Euler-angle plant's.
    #[test]
    fn derivative_matches_the_euler_equations_away_from_the_singularity() {
        let p = QuadParams {
            drag: [0.3, 0.2, 0.1],
            ..Default::default()
        };
        let plant = QuaternionPlant::new(p);
        let body = RigidBody::new(&p);
        let ext = External::default();
        for k in 0..100 {
            let x = StateVec::from_fn(|i, _| ((k * 12 + i) as f64 * 0.618).sin() * 0.9);
            let u = Input::new(9.0, 0.01, -0.02, 0.003);
            let d_euler = body.derivative(&x, &u, 30.0, &ext);
            let s = plant.embed(&x);
            let d = plant.derivative(&s, &u, 30.0, &ext);
            for (i, k2) in [
                (idx::VX, 7),
                (idx::VY, 8),
                (idx::VZ, 9),
                (idx::P, 10),
                (idx::Q, 11),
                (idx::R, 12),
            ] {
                assert!((d[k2] - d_euler[i]).abs() < 1e-12, "{i}");
            }
            // The Euler rates of the quaternion rate, by a central difference.
            let h = 1e-6;
            let fwd = plant.view(&plant.finish_step(s + d * h));
            let back = plant.view(&plant.finish_step(s - d * h));
            for i in [idx::PHI, idx::THETA, idx::PSI] {
                let rate = (fwd[i] - back[i]) / (2.0 * h);
                assert!(
                    (rate - d_euler[i]).abs() < 1e-6 * d_euler[i].abs().max(1.0),
                    "{i}"
                );
            }
        }
    }
}
