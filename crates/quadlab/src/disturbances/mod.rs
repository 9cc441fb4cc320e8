//! Disturbances: constant wind, Dryden turbulence and force/torque kicks.
//!
//! The engine asks a [`crate::sim::Disturbance`] once per plant step for the
//! [`External`] influences (wind velocity felt through linear drag, an
//! inertial force, a body torque) and holds them over the RK4 stages of that
//! step, so turbulence is a discrete process at the plant step.
//!
//! **Dryden turbulence**, MIL-F-8785C low-altitude form (also MATLAB's
//! *Dryden Wind Turbulence Model*), with altitude h and the wind speed at
//! 20 ft W20, lengths in feet:
//! `L_w = h`, `L_u = L_v = h / (0.177 + 0.000823 h)^1.2`,
//! `σ_w = 0.1 W20`, `σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4`;
//! velocity spectra shaped by
//! `H_u(s) = σ_u √(2L_u/(πV)) / (1 + (L_u/V) s)`,
//! `H_{v,w}(s) = σ √(L/(πV)) (1 + √3 (L/V) s) / (1 + (L/V) s)²`,
//! driven by white noise of two-sided spectral density π, so each component
//! has variance σ². Each filter is discretized *exactly in distribution* at
//! the plant step: `x[k+1] = Ad x[k] + w[k]`, `w ~ N(0, Qd)` with
//! `(Ad, Qd)` from Van Loan's matrix exponential (Van Loan 1978), started
//! from the stationary covariance. u is along the mean wind (x if there is
//! none), v across it, w vertical. V is the airspeed (default: the mean wind
//! speed, at least 1 m/s, since a hovering vehicle has no airspeed of its
//! own).

use nalgebra::{DMatrix, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::linalg::{expm, solve_continuous_lyapunov};
use crate::model::External;
use crate::sim::Disturbance;
use crate::validate::{FieldError, finite, non_negative, positive};

/// Feet per metre.
const FT_PER_M: f64 = 1.0 / 0.3048;
/// Dryden turbulence options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrydenConfig {
    /// Wind speed at 20 ft (m/s); sets the intensity (light ≈ 7.7 m/s,
    /// moderate ≈ 15.4 m/s, severe ≈ 23.1 m/s in MIL-F-8785C).
    pub w20: f64,
    /// Altitude above ground (m), 3 to 300 (the low-altitude model).
    #[serde(default = "default_altitude")]
    pub altitude: f64,
    /// Airspeed V (m/s); default `max(|mean wind|, 1)`.
    #[serde(default)]
    pub airspeed: Option<f64>,
}

fn default_altitude() -> f64 {
    10.0
}

/// A force and torque applied over `[time, time + duration)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Kick {
    /// Start (s).
    pub time: f64,
    /// Duration (s).
    pub duration: f64,
    /// Inertial force (N).
    #[serde(default)]
    pub force: [f64; 3],
    /// Body torque (N·m).
    #[serde(default)]
    pub torque: [f64; 3],
}

/// The `[disturbance]` table of a scenario.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceConfig {
    /// Mean wind (m/s, inertial).
    pub wind: [f64; 3],
    /// Dryden turbulence on top of the mean wind.
    pub turbulence: Option<DrydenConfig>,
    /// Force/torque kicks.
    pub kick: Vec<Kick>,
}

impl DisturbanceConfig {
    /// Whether nothing is configured.
    pub fn is_calm(&self) -> bool {
        self.wind == [0.0; 3] && self.turbulence.is_none() && self.kick.is_empty()
    }

    /// Whether a flight in it is, to the bit, the flight in calm air with
    /// no disturbance at all ([`crate::sim::Calm`]): no wind (every
    /// component +0.0, the bits of calm air; a −0.0 would change the sign
    /// of a zero relative airspeed), turbulence or kick. The engines then
    /// fly it without evaluating an [`Environment`] at every step.
    pub fn flies_as_calm(&self) -> bool {
        self.wind.iter().all(|w| w.to_bits() == 0)
            && self.turbulence.is_none()
            && self.kick.is_empty()
    }

    /// Checks every field (`prefix` names them).
    pub fn validate(&self, prefix: &str) -> Result<(), FieldError> {
        for (i, w) in self.wind.iter().enumerate() {
            finite(&format!("{prefix}wind[{i}]"), *w)?;
        }
        if let Some(d) = &self.turbulence {
            non_negative(&format!("{prefix}turbulence.w20"), d.w20)?;
            let h = d.altitude;
            if !(h.is_finite() && (3.0..=300.0).contains(&h)) {
                return Err(FieldError::new(
                    format!("{prefix}turbulence.altitude"),
                    h,
                    "must be in [3, 300] m (MIL-F-8785C low-altitude model)",
                ));
            }
            if let Some(v) = d.airspeed {
                positive(&format!("{prefix}turbulence.airspeed"), v)?;
            }
        }
        for (k, kick) in self.kick.iter().enumerate() {
            let f = |n: &str| format!("{prefix}kick[{k}].{n}");
            non_negative(&f("time"), kick.time)?;
            positive(&f("duration"), kick.duration)?;
            for i in 0..3 {
                finite(&f(&format!("force[{i}]")), kick.force[i])?;
                finite(&f(&format!("torque[{i}]")), kick.torque[i])?;
            }
        }
        Ok(())
    }
}

/// One Dryden component: a stationary Gauss–Markov filter (1 or 2 states).
#[derive(Debug, Clone)]
struct Shaping {
    ad: [[f64; 2]; 2],
    /// Lower Cholesky factor of the step noise covariance Qd.
    ld: [[f64; 2]; 2],
    c: [f64; 2],
    x: [f64; 2],
    order: usize,
}

impl Shaping {
    /// `H(s) = K (1 + c1 s) / (1 + T s)^order`, order 1 or 2, exact at `dt`.
    fn new(k: f64, c1: f64, t: f64, order: usize, dt: f64, rng: &mut ChaCha8Rng) -> Self {
        // Controllable canonical realization, noise density S = π.
        let (a, b, c) = if order == 1 {
            (
                DMatrix::from_row_slice(1, 1, &[-1.0 / t]),
                DMatrix::from_row_slice(1, 1, &[1.0]),
                [k / t, 0.0],
            )
        } else {
            let p = 1.0 / t;
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -p * p, -2.0 * p]),
                DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
                [k * p * p, k * c1 * p * p],
            )
        };
        let n = order;
        let w = &b * b.transpose() * std::f64::consts::PI;
        // Van Loan: exp([[-A, W], [0, Aᵀ]] dt) = [[·, E12], [0, E22]],
        // Ad = E22ᵀ, Qd = Ad · E12.
        let mut m = DMatrix::zeros(2 * n, 2 * n);
        m.view_mut((0, 0), (n, n)).copy_from(&(-&a * dt));
        m.view_mut((0, n), (n, n)).copy_from(&(&w * dt));
        m.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * dt));
        let e = expm(&m);
        let ad = e.view((n, n), (n, n)).transpose();
        let qd = &ad * e.view((0, n), (n, n));
        let qd = (&qd + qd.transpose()) * 0.5;
        // Stationary covariance: A P + P Aᵀ + W = 0.
        let p_inf = solve_continuous_lyapunov(&a, &(-&w))
            .map(|(p, _)| p)
            .unwrap_or_else(|_| DMatrix::zeros(n, n));
        let chol = |q: &DMatrix<f64>| {
            let mut l = [[0.0; 2]; 2];
            l[0][0] = q[(0, 0)].max(0.0).sqrt();
            if n == 2 {
                l[1][0] = if l[0][0] > 0.0 {
                    q[(1, 0)] / l[0][0]
                } else {
                    0.0
                };
                l[1][1] = (q[(1, 1)] - l[1][0] * l[1][0]).max(0.0).sqrt();
            }
            l
        };
        let mut s = Self {
            ad: [[0.0; 2]; 2],
            ld: chol(&qd),
            c,
            x: [0.0; 2],
            order,
        };
        for i in 0..n {
            for j in 0..n {
                s.ad[i][j] = ad[(i, j)];
            }
        }
        let l0 = chol(&p_inf);
        let z = [normal(rng), normal(rng)];
        s.x = [l0[0][0] * z[0], l0[1][0] * z[0] + l0[1][1] * z[1]];
        s
    }

    #[inline]
    fn output(&self) -> f64 {
        self.c[0] * self.x[0] + self.c[1] * self.x[1]
    }

    #[inline]
    fn step(&mut self, rng: &mut ChaCha8Rng) {
        let z = [normal(rng), if self.order == 2 { normal(rng) } else { 0.0 }];
        let x = self.x;
        let a = &self.ad;
        let l = &self.ld;
        self.x = [
            a[0][0] * x[0] + a[0][1] * x[1] + l[0][0] * z[0],
            a[1][0] * x[0] + a[1][1] * x[1] + l[1][0] * z[0] + l[1][1] * z[1],
        ];
    }
}

#[inline]
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// The Dryden turbulence process (three components).
#[derive(Debug, Clone)]
pub struct Dryden {
    u: Shaping,
    v: Shaping,
    w: Shaping,
    /// Along-wind and cross-wind unit vectors in the horizontal plane.
    along: [f64; 2],
    rng: ChaCha8Rng,
}

impl Dryden {
    /// σ_u (= σ_v) and σ_w (m/s) for `cfg`.
    pub fn intensities(cfg: &DrydenConfig) -> (f64, f64) {
        let h = cfg.altitude * FT_PER_M;
        let sw = 0.1 * cfg.w20;
        (sw / (0.177 + 0.000823 * h).powf(0.4), sw)
    }

    /// Turbulence at plant step `dt` around mean wind `mean`, seeded.
    pub fn new(cfg: &DrydenConfig, mean: [f64; 3], dt: f64, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let h_ft = cfg.altitude * FT_PER_M;
        let l_w = cfg.altitude;
        let l_uv = h_ft / (0.177 + 0.000823 * h_ft).powf(1.2) / FT_PER_M;
        let (s_uv, s_w) = Self::intensities(cfg);
        let horizontal = (mean[0] * mean[0] + mean[1] * mean[1]).sqrt();
        let speed = (horizontal * horizontal + mean[2] * mean[2]).sqrt();
        let v = cfg.airspeed.unwrap_or(speed.max(1.0));
        let along = if horizontal > 0.0 {
            [mean[0] / horizontal, mean[1] / horizontal]
        } else {
            [1.0, 0.0]
        };
        let pi = std::f64::consts::PI;
        let sq3 = 3f64.sqrt();
        let u = Shaping::new(
            s_uv * (2.0 * l_uv / (pi * v)).sqrt(),
            0.0,
            l_uv / v,
            1,
            dt,
            &mut rng,
        );
        let vv = Shaping::new(
            s_uv * (l_uv / (pi * v)).sqrt(),
            sq3 * l_uv / v,
            l_uv / v,
            2,
            dt,
            &mut rng,
        );
        let w = Shaping::new(
            s_w * (l_w / (pi * v)).sqrt(),
            sq3 * l_w / v,
            l_w / v,
            2,
            dt,
            &mut rng,
        );
        Self {
            u,
            v: vv,
            w,
            along,
            rng,
        }
    }

    /// The current gust velocity (inertial), then one step forward.
    pub fn next_gust(&mut self) -> Vector3<f64> {
        let (gu, gv, gw) = (self.u.output(), self.v.output(), self.w.output());
        self.u.step(&mut self.rng);
        self.v.step(&mut self.rng);
        self.w.step(&mut self.rng);
        let [ax, ay] = self.along;
        Vector3::new(ax * gu - ay * gv, ay * gu + ax * gv, gw)
    }
}

/// The disturbances of a scenario: mean wind + turbulence + kicks.
#[derive(Debug, Clone)]
pub struct Environment {
    wind: Vector3<f64>,
    turbulence: Option<Dryden>,
    kicks: Vec<Kick>,
}

impl Environment {
    /// Builds the configured disturbances for plant step `dt` and `seed`.
    pub fn new(cfg: &DisturbanceConfig, dt: f64, seed: u64) -> Self {
        Self {
            wind: Vector3::from(cfg.wind),
            turbulence: cfg
                .turbulence
                .as_ref()
                .map(|d| Dryden::new(d, cfg.wind, dt, seed)),
            kicks: cfg.kick.clone(),
        }
    }
}

impl Disturbance for Environment {
    /// A kick acts on the plant steps whose midpoint lies in its window, so
    /// its impulse is `force · duration` to within round-off of the times.
    #[inline(always)]
    fn at(&mut self, t: f64, dt: f64) -> External {
        let mut e = External {
            wind: self.wind,
            ..External::default()
        };
        if let Some(d) = &mut self.turbulence {
            e.wind += d.next_gust();
        }
        let mid = t + 0.5 * dt;
        for k in &self.kicks {
            if mid >= k.time && mid < k.time + k.duration {
                e.force += Vector3::from(k.force);
                e.torque += Vector3::from(k.torque);
            }
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What `flies_as_calm` promises: the environment it describes gives
    /// exactly `Calm`'s influences (every bit, at every step), so flying
    /// it with `Calm` changes nothing; a −0.0 wind component does not.
    #[test]
    fn calm_air_is_calm_to_the_bit() {
        let bits = |e: &External| {
            let mut v: Vec<u64> = e.force.iter().map(|x| x.to_bits()).collect();
            v.extend(e.torque.iter().chain(e.wind.iter()).map(|x| x.to_bits()));
            v
        };
        let calm = DisturbanceConfig::default();
        assert!(calm.flies_as_calm());
        let mut env = Environment::new(&calm, 1e-3, 7);
        for k in 0..10_000 {
            assert_eq!(
                bits(&env.at(k as f64 * 1e-3, 1e-3)),
                bits(&External::default())
            );
        }
        let signed_zero = DisturbanceConfig {
            wind: [0.0, -0.0, 0.0],
            ..DisturbanceConfig::default()
        };
        assert!(signed_zero.is_calm() && !signed_zero.flies_as_calm());
        assert_ne!(
            bits(&Environment::new(&signed_zero, 1e-3, 7).at(0.0, 1e-3)),
            bits(&External::default())
        );
        let kicked = DisturbanceConfig {
            kick: vec![Kick {
                time: 1.0,
                duration: 0.1,
                force: [0.0; 3],
                torque: [0.0; 3],
            }],
            ..DisturbanceConfig::default()
        };
        assert!(!kicked.flies_as_calm());
    }

    fn stats(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        (m, xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n)
    }

    #[test]
    fn dryden_components_have_the_mil_spec_variance() {
        let cfg = DrydenConfig {
            w20: 15.0,
            altitude: 10.0,
            airspeed: Some(5.0),
        };
        let (s_uv, s_w) = Dryden::intensities(&cfg);
        assert!((s_w - 1.5).abs() < 1e-12);
        // Long run at 10 ms: many correlation times (L/V ≈ 2–40 s).
        let mut d = Dryden::new(&cfg, [5.0, 0.0, 0.0], 0.01, 7);
        let n = 400_000;
        let (mut u, mut v, mut w) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..n {
            let g = d.next_gust();
            u.push(g.x);
            v.push(g.y);
            w.push(g.z);
        }
        for (name, xs, s) in [("u", &u, s_uv), ("v", &v, s_uv), ("w", &w, s_w)] {
            let (m, var) = stats(xs);
            let rel = (var.sqrt() - s).abs() / s;
            assert!(rel < 0.15, "{name}: std {} vs sigma {s}", var.sqrt());
            assert!(m.abs() < 0.3 * s, "{name}: mean {m}");
        }
    }

    #[test]
    fn same_seed_same_gusts_other_seed_other_gusts() {
        let cfg = DrydenConfig {
            w20: 10.0,
            altitude: 20.0,
            airspeed: None,
        };
        let mut a = Dryden::new(&cfg, [0.0; 3], 1e-3, 1);
        let mut b = Dryden::new(&cfg, [0.0; 3], 1e-3, 1);
        let mut c = Dryden::new(&cfg, [0.0; 3], 1e-3, 2);
        let (ga, gb, gc) = (a.next_gust(), b.next_gust(), c.next_gust());
        assert_eq!(ga, gb);
        assert_ne!(ga, gc);
    }

    #[test]
    fn kicks_act_only_in_their_window() {
        let cfg = DisturbanceConfig {
            wind: [1.0, 0.0, 0.0],
            turbulence: None,
            kick: vec![Kick {
                time: 1.0,
                duration: 0.1,
                force: [0.0, 2.0, 0.0],
                torque: [0.0, 0.0, 0.01],
            }],
        };
        let mut e = Environment::new(&cfg, 1e-3, 0);
        assert_eq!(e.at(0.5, 1e-3).force, Vector3::zeros());
        let k = e.at(1.05, 1e-3);
        assert_eq!(k.force.y, 2.0);
        assert_eq!(k.torque.z, 0.01);
        assert_eq!(k.wind.x, 1.0);
        assert_eq!(e.at(1.1, 1e-3).force, Vector3::zeros());
    }

    #[test]
    fn validation_names_fields() {
        let mut cfg = DisturbanceConfig {
            turbulence: Some(DrydenConfig {
                w20: 5.0,
                altitude: 1000.0,
                airspeed: None,
            }),
            ..Default::default()
        };
        assert_eq!(
            cfg.validate("disturbance.").unwrap_err().field,
            "disturbance.turbulence.altitude"
        );
        cfg.turbulence = None;
        cfg.kick.push(Kick {
            time: 1.0,
            duration: 0.0,
            force: [0.0; 3],
            torque: [0.0; 3],
        });
        assert_eq!(cfg.validate("").unwrap_err().field, "kick[0].duration");
    }
}
