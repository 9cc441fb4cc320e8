//! Nonlinear rigid-body dynamics (paper eqs. 1–6 with the corrections of
//! `docs/MODEL.md` §2).
//!
//! Translation (inertial, z up):
//! `m v̇ = R e3 · F − m g e3 − A_drag ⊙ (v − w) + f_ext`, with
//! `R e3 = (cφ sθ cψ + sφ sψ, cφ sθ sψ − sφ cψ, cφ cθ)`.
//!
//! Rotation (body):
//! `ṗ = (Iyy − Izz)/Ixx · q r − Jr/Ixx · q Ω_r + (τφ + τx)/Ixx`,
//! `q̇ = (Izz − Ixx)/Iyy · p r + Jr/Iyy · p Ω_r + (τθ + τy)/Iyy`,
//! `ṙ = (Ixx − Iyy)/Izz · p q + (τψ + τz)/Izz`,
//! with `Ω_r = ω1 − ω2 + ω3 − ω4`. The paper prints a minus on both
//! gyroscopic terms; the physical sign differs between the axes.
//!
//! Euler kinematics (exact, ZYX):
//! `φ̇ = p + sφ tθ q + cφ tθ r`, `θ̇ = cφ q − sφ r`, `ψ̇ = (sφ q + cφ r)/cθ`.

use nalgebra::Vector3;

use super::lanes::Real;
use super::params::QuadParams;
use super::state::{Input, StateVec, idx, input};
use super::trig;

/// External influences on the airframe during one integration step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct External {
    /// External force in the inertial frame (N).
    pub force: Vector3<f64>,
    /// External torque in the body frame (N·m).
    pub torque: Vector3<f64>,
    /// Wind velocity in the inertial frame (m/s), felt through linear drag.
    pub wind: Vector3<f64>,
}

/// The airframe's equations of motion with their constant coefficients
/// worked out once from the parameters, so a derivative evaluation (four per
/// RK4 step) costs one division (by cos θ) instead of seven: the
/// coefficients are the ratios of the module equations, e.g. `(Iyy − Izz)/Ixx`
/// and `1/Ixx`, rounded once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    pub(super) g: f64,
    pub(super) inv_mass: f64,
    /// `A_drag,i / m`.
    pub(super) drag_per_mass: [f64; 3],
    /// `1/Ixx, 1/Iyy, 1/Izz`.
    pub(super) inv_inertia: [f64; 3],
    /// `(Iyy − Izz)/Ixx, (Izz − Ixx)/Iyy, (Ixx − Iyy)/Izz`.
    pub(super) coupling: [f64; 3],
    /// `Jr/Ixx, Jr/Iyy`.
    pub(super) gyro: [f64; 2],
}

impl RigidBody {
    /// The equations of motion of a parameter set.
    pub fn new(p: &QuadParams) -> Self {
        Self {
            g: p.g,
            inv_mass: 1.0 / p.mass,
            drag_per_mass: p.drag.map(|d| d / p.mass),
            inv_inertia: [1.0 / p.ixx, 1.0 / p.iyy, 1.0 / p.izz],
            coupling: [
                (p.iyy - p.izz) / p.ixx,
                (p.izz - p.ixx) / p.iyy,
                (p.ixx - p.iyy) / p.izz,
            ],
            gyro: [p.jr / p.ixx, p.jr / p.iyy],
        }
    }

    /// The accelerations `ext` alone gives the airframe: `f/m + A_drag w/m`
    /// (inertial, the wind felt through drag at zero velocity) and `τ/I`
    /// (body). These are the external terms of the hover linearization.
    #[inline(always)]
    pub fn external_accelerations(&self, ext: &External) -> ([f64; 3], [f64; 3]) {
        let (dm, ii) = (&self.drag_per_mass, &self.inv_inertia);
        (
            [0, 1, 2].map(|k| ext.force[k] * self.inv_mass + dm[k] * ext.wind[k]),
            [0, 1, 2].map(|k| ext.torque[k] * ii[k]),
        )
    }

    /// Inertial acceleration `(R e3) F/m − g e3 − A_drag (v − w)/m + f/m` of
    /// an airframe whose body z axis is `re3` (inertial), moving at
    /// inertial velocity `v` under total thrust `thrust`.
    #[inline(always)]
    pub fn linear_acceleration(
        &self,
        re3: [f64; 3],
        v: [f64; 3],
        thrust: f64,
        ext: &External,
    ) -> [f64; 3] {
        let f_m = thrust * self.inv_mass;
        let (dm, im) = (&self.drag_per_mass, self.inv_mass);
        [
            re3[0] * f_m - dm[0] * (v[0] - ext.wind.x) + ext.force.x * im,
            re3[1] * f_m - dm[1] * (v[1] - ext.wind.y) + ext.force.y * im,
            -self.g + re3[2] * f_m - dm[2] * (v[2] - ext.wind.z) + ext.force.z * im,
        ]
    }

    /// Body angular acceleration `(ṗ, q̇, ṙ)` (Euler's equations with the
    /// rotor gyroscopic terms) at body rates `w = (p, q, r)`.
    #[inline(always)]
    pub fn angular_acceleration(
        &self,
        w: [f64; 3],
        u: &Input,
        omega_r: f64,
        ext: &External,
    ) -> [f64; 3] {
        let (c, j, ii) = (&self.coupling, &self.gyro, &self.inv_inertia);
        let [pr, qr, rr] = w;
        [
            c[0] * qr * rr - j[0] * qr * omega_r + (u[input::TAU_PHI] + ext.torque.x) * ii[0],
            c[1] * pr * rr + j[1] * pr * omega_r + (u[input::TAU_THETA] + ext.torque.y) * ii[1],
            c[2] * pr * qr + (u[input::TAU_PSI] + ext.torque.z) * ii[2],
        ]
    }

    /// Time derivative of the state under input `u` (thrust and body
    /// torques), rotor-speed sum `omega_r = ω1 − ω2 + ω3 − ω4` and external
    /// influences.
    ///
    /// Each sine and cosine is computed once, by [`trig::sincos`] (libm's,
    /// the same bits on every platform).
    #[inline(always)]
    pub fn derivative(&self, x: &StateVec, u: &Input, omega_r: f64, ext: &External) -> StateVec {
        let (sphi, cphi) = trig::sincos(x[idx::PHI]);
        let (sth, cth) = trig::sincos(x[idx::THETA]);
        let (spsi, cpsi) = trig::sincos(x[idx::PSI]);
        let (pr, qr, rr) = (x[idx::P], x[idx::Q], x[idx::R]);
        let (re3, angle_rates) =
            euler_kinematics([sphi, sth, spsi], [cphi, cth, cpsi], [pr, qr, rr]);
        let a = self.linear_acceleration(
            re3,
            [x[idx::VX], x[idx::VY], x[idx::VZ]],
            u[input::THRUST],
            ext,
        );
        let w = self.angular_acceleration([pr, qr, rr], u, omega_r, ext);

        StateVec::from([
            x[idx::VX],
            x[idx::VY],
            x[idx::VZ],
            angle_rates[0],
            angle_rates[1],
            angle_rates[2],
            a[0],
            a[1],
            a[2],
            w[0],
            w[1],
            w[2],
        ])
    }
}

/// The Euler-angle kinematics of [`RigidBody::derivative`]: the body z
/// axis in inertial axes `R e3` and the angle rates `(φ̇, θ̇, ψ̇)` from the
/// sines and cosines of `(φ, θ, ψ)` and the body rates `(p, q, r)` (the
/// module's equations, `1/cθ` taken once). Written once for one airframe
/// (`f64`) and for every lane of a batch (`Lanes`, the same operations lane
/// by lane: `plants::EulerLanes`).
#[inline(always)]
pub(crate) fn euler_kinematics<T: Real>(
    [sphi, sth, spsi]: [T; 3],
    [cphi, cth, cpsi]: [T; 3],
    [pr, qr, rr]: [T; 3],
) -> ([T; 3], [T; 3]) {
    let sec_th = T::from(1.0) / cth;
    let tth = sth * sec_th;
    let re3 = [
        cphi * sth * cpsi + sphi * spsi,
        cphi * sth * spsi - sphi * cpsi,
        cphi * cth,
    ];
    let rates = [
        pr + sphi * tth * qr + cphi * tth * rr,
        cphi * qr - sphi * rr,
        (sphi * qr + cphi * rr) * sec_th,
    ];
    (re3, rates)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The module equations written out term by term with the parameters
    /// as given (divisions, std sin/cos), in the eq. (13) index order.
    fn reference(p: &QuadParams, x: &StateVec, u: &Input, om: f64, e: &External) -> StateVec {
        let (ph, th, ps) = (x[idx::PHI], x[idx::THETA], x[idx::PSI]);
        let (pr, qr, rr) = (x[idx::P], x[idx::Q], x[idx::R]);
        let v = [x[idx::VX], x[idx::VY], x[idx::VZ]];
        let re3 = [
            ph.cos() * th.sin() * ps.cos() + ph.sin() * ps.sin(),
            ph.cos() * th.sin() * ps.sin() - ph.sin() * ps.cos(),
            ph.cos() * th.cos(),
        ];
        let f = [e.force.x, e.force.y, e.force.z];
        let w = [e.wind.x, e.wind.y, e.wind.z];
        let acc = |i: usize| {
            let grav = if i == 2 { p.g } else { 0.0 };
            (re3[i] * u[0] - p.drag[i] * (v[i] - w[i]) + f[i]) / p.mass - grav
        };
        StateVec::from([
            v[0],
            v[1],
            v[2],
            pr + ph.sin() * th.tan() * qr + ph.cos() * th.tan() * rr,
            ph.cos() * qr - ph.sin() * rr,
            (ph.sin() * qr + ph.cos() * rr) / th.cos(),
            acc(0),
            acc(1),
            acc(2),
            ((p.iyy - p.izz) * qr * rr - p.jr * qr * om + u[1] + e.torque.x) / p.ixx,
            ((p.izz - p.ixx) * pr * rr + p.jr * pr * om + u[2] + e.torque.y) / p.iyy,
            ((p.ixx - p.iyy) * pr * qr + u[3] + e.torque.z) / p.izz,
        ])
    }

    #[test]
    fn matches_the_equations_written_out() {
        let p = QuadParams {
            drag: [0.3, 0.2, 0.1],
            ..Default::default()
        };
        let body = RigidBody::new(&p);
        let e = External {
            force: Vector3::new(0.3, -0.2, 0.5),
            torque: Vector3::new(1e-3, -2e-3, 5e-4),
            wind: Vector3::new(2.0, -1.0, 0.5),
        };
        for k in 0..200 {
            let x = StateVec::from_fn(|i, _| ((k * 12 + i) as f64 * 0.618).sin() * 1.4);
            let u = Input::new(9.0 + (k as f64).cos(), 0.01, -0.02, 0.003);
            let om = 50.0 * (k as f64 * 0.3).sin();
            let (d, r) = (
                body.derivative(&x, &u, om, &e),
                reference(&p, &x, &u, om, &e),
            );
            for i in 0..12 {
                let tol = 1e-14 * r[i].abs().max(1.0) / x[idx::THETA].cos().powi(2);
                assert!(
                    (d[i] - r[i]).abs() <= tol,
                    "entry {i}: {} vs {}",
                    d[i],
                    r[i]
                );
            }
        }
    }

    #[test]
    fn hover_is_an_equilibrium() {
        let p = QuadParams::default();
        let u = Input::new(p.hover_thrust(), 0.0, 0.0, 0.0);
        let d = RigidBody::new(&p).derivative(&StateVec::zeros(), &u, 0.0, &External::default());
        assert!(d.norm() < 1e-15);
    }

    #[test]
    fn gyroscopic_signs_differ_between_axes() {
        let p = QuadParams::default();
        let mut x = StateVec::zeros();
        x[idx::P] = 1.0;
        x[idx::Q] = 1.0;
        let u = Input::new(p.hover_thrust(), 0.0, 0.0, 0.0);
        let d = RigidBody::new(&p).derivative(&x, &u, 10.0, &External::default());
        assert!((d[idx::P] + p.jr * 10.0 / p.ixx).abs() < 1e-12);
        assert!((d[idx::Q] - p.jr * 10.0 / p.iyy).abs() < 1e-12);
    }

    #[test]
    fn drag_opposes_relative_velocity() {
        let p = QuadParams {
            drag: [0.5, 0.5, 0.5],
            ..Default::default()
        };
        let u = Input::new(p.hover_thrust(), 0.0, 0.0, 0.0);
        let ext = External {
            wind: Vector3::new(2.0, 0.0, 0.0),
            ..Default::default()
        };
        let d = RigidBody::new(&p).derivative(&StateVec::zeros(), &u, 0.0, &ext);
        assert!((d[idx::VX] - 1.0).abs() < 1e-12);
    }
}
