use super::*;
use crate::analysis::loops::{LoopPath, spec_sampled_data_check};
use crate::controllers::cascade::{CASCADE_STATE_NAMES, CascadeOptions, PidCascade};
use crate::controllers::lqr::{LqrOptions, design};
use crate::controllers::pid::Discretization;
use crate::controllers::{ControllerSpec, DesignContext};
use crate::model::QuadParams;
use crate::model::StateVec;
use crate::model::hover_linearization;
use crate::model::state::idx;
use crate::sim::Controller;
use nalgebra::DVector;

fn paper() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let p = QuadParams::default();
    let lin = hover_linearization(&p, 0.0);
    let k = design(&p, &LqrOptions::default(), 1e-3).unwrap().k;
    (to_dynamic(&lin.a), to_dynamic(&lin.b), to_dynamic(&k))
}

#[test]
fn eigenvalues_are_sorted_and_complex() {
    // [[0, 1], [-4, -2]]: λ = −1 ± j√3; plus −5.
    let m = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -4.0, -2.0, 0.0, 0.0, 0.0, -5.0]);
    let ev = eigenvalues(&m).unwrap();
    assert!((ev[0].re + 5.0).abs() < 1e-12 && ev[0].im == 0.0);
    assert!((ev[1].re + 1.0).abs() < 1e-12 && (ev[1].im + 3f64.sqrt()).abs() < 1e-12);
    assert!((ev[2].im - 3f64.sqrt()).abs() < 1e-12);
    assert!((spectral_radius(&m).unwrap() - 5.0).abs() < 1e-12);
    assert!(eigenvalues(&DMatrix::zeros(2, 3)).is_err());
}

#[test]
fn integrator_with_gain_k_is_stable_below_two_over_k() {
    // ẋ = u, u = −k x: Ad − Bd k = 1 − kT, unstable from T = 2/k.
    let a = DMatrix::from_element(1, 1, 0.0);
    let b = DMatrix::from_element(1, 1, 1.0);
    let k = DMatrix::from_element(1, 1, 50.0);
    let rho = sampled_spectral_radius(&a, &b, &k, 0.01).unwrap();
    assert!((rho - 0.5).abs() < 1e-14, "{rho}");
    let check = sampled_data_check(&a, &b, &k, 0.05).unwrap();
    assert!(!check.stable && (check.spectral_radius - 1.5).abs() < 1e-14);
    let t = check.limit.max_stable_period().unwrap();
    assert!(t < 0.04 && t > 0.04 * (1.0 - 2.0 * PERIOD_REL_TOL), "{t}");
    // An unstable continuous loop is unstable at the shortest period.
    let k = DMatrix::from_element(1, 1, -1.0);
    assert!(matches!(
        max_stable_period(&a, &b, &k).unwrap(),
        StabilityLimit::UnstableAtShortest { .. }
    ));
    // A stable open loop with no feedback is stable at every period.
    let a = DMatrix::from_element(1, 1, -1.0);
    let k = DMatrix::from_element(1, 1, 0.0);
    assert_eq!(
        max_stable_period(&a, &b, &k).unwrap(),
        StabilityLimit::StableThroughout {
            up_to: PERIOD_SCAN_MAX
        }
    );
    assert!(sampled_spectral_radius(&a, &b, &k, 0.0).is_err());
    assert!(closed_loop_poles(&a, &b, &DMatrix::zeros(2, 1)).is_err());
}

#[test]
fn delta_form_agrees_with_direct_spectral_radius() {
    let (a, b, k) = paper();
    for t in [1e-5, 7e-5, 1e-4, 1e-3] {
        let direct = spectral_radius(&sampled_closed_loop(&a, &b, &k, t).unwrap()).unwrap();
        let delta = sampled_spectral_radius(&a, &b, &k, t).unwrap();
        assert!(
            (direct - delta).abs() < 1e-9 * direct,
            "T={t}: {direct} vs {delta}"
        );
    }
}

#[test]
fn paper_lqr_is_fast_and_needs_a_fast_sampler() {
    let (a, b, k) = paper();
    let poles = closed_loop_poles(&a, &b, &k).unwrap();
    assert!(poles.is_stable());
    // ≈ −1/(R·Ixx)·… : the p, q loops with R = 1e-3 and Ixx = 0.0035.
    assert!(
        (poles.fastest_real + 2.857e4).abs() < 10.0,
        "{}",
        poles.fastest_real
    );
    assert!(poles.slowest_real < -0.5 && poles.slowest_real > -1.0);
    let ms = sampled_data_check(&a, &b, &k, 1e-3).unwrap();
    assert!(!ms.stable && ms.spectral_radius > 20.0);
    let us = sampled_data_check(&a, &b, &k, 2e-5).unwrap();
    assert!(us.stable && us.spectral_radius < 1.0);
    let t = ms.limit.max_stable_period().unwrap();
    // About 2/|λ_fast| = 7.0e-5 s (forward-Euler-like bound of the fast real pole).
    assert!(t > 6.5e-5 && t < 7.5e-5, "{t}");
    assert!(sampled_spectral_radius(&a, &b, &k, t).unwrap() < 1.0);
    assert!(sampled_spectral_radius(&a, &b, &k, t * (1.0 + 2.0 * PERIOD_REL_TOL)).unwrap() >= 1.0);
}

/// Steps the real PidCascade on the ZOH-discretized linear plant and the
/// linear model M side by side.
fn compare_cascade(opts: &CascadeOptions, ts: f64, x0: &StateVec, steps: usize) -> f64 {
    let p = QuadParams::default();
    let lin = hover_linearization(&p, 0.0);
    let (ad, bd) = zoh_discretize(&to_dynamic(&lin.a), &to_dynamic(&lin.b), ts).unwrap();
    let spec = ControllerSpec::Pid(Box::new(opts.clone()));
    let ctx = DesignContext {
        params: p,
        control_period: ts,
    };
    let model = spec.linear_model(&ctx, ts).unwrap().unwrap();
    assert_eq!(model.states(), CASCADE_STATE_NAMES.len());
    let m = controller_closed_loop(&to_dynamic(&lin.a), &to_dynamic(&lin.b), &model).unwrap();
    let mut cascade = PidCascade::new(&p, opts, ts).unwrap();
    let u_hover = DVector::from_column_slice(&[p.hover_thrust(), 0.0, 0.0, 0.0]);
    let mut x = DVector::from_column_slice(x0.as_slice());
    let mut xi = DVector::<f64>::zeros(12 + CASCADE_STATE_NAMES.len());
    xi.rows_mut(0, 12).copy_from(&x);
    let scale = x0.amax();
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        let xs = StateVec::from_column_slice(x.as_slice());
        let u = cascade.update(k as f64 * ts, &xs, &StateVec::zeros());
        let du = DVector::from_column_slice(u.as_slice()) - &u_hover;
        x = &ad * &x + &bd * du;
        xi = &m * &xi;
        let err = (&x - xi.rows(0, 12)).amax();
        worst = worst.max(err / scale);
    }
    worst
}

#[test]
fn cascade_model_matches_stepping_the_real_controller() {
    let opts = CascadeOptions::default();
    // ψ0 = 0 with everything else disturbed (ψ stays 0, so the heading
    // rotation is exactly the identity), then ψ alone (x, y stay 0).
    // Small enough that the derivative kick kd·N·e of the outer loops stays
    // well inside the 30° tilt limit (which the linear model does not have).
    let mut x0 = StateVec::from_column_slice(&[
        1e-4, -2e-4, 1.5e-4, 1e-4, -8e-5, 0.0, 2e-4, 1e-4, -1e-4, 5e-4, -3e-4, 0.0,
    ]);
    let err = compare_cascade(&opts, 1e-3, &x0, 3000);
    assert!(err < 1e-10, "relative deviation {err}");
    x0 = StateVec::zeros();
    x0[idx::PSI] = 0.02;
    x0[idx::R] = -0.01;
    let err = compare_cascade(&opts, 1e-3, &x0, 3000);
    assert!(err < 1e-10, "relative deviation {err}");
    // Direct-feedthrough discretizations are modelled too.
    let mut o = CascadeOptions::default();
    for cfg in [&mut o.z, &mut o.roll, &mut o.pitch, &mut o.x, &mut o.y] {
        cfg.integrator_method = Discretization::Trapezoidal;
        cfg.filter_method = Discretization::BackwardEuler;
    }
    x0 = StateVec::zeros();
    x0[idx::VX] = 2e-4;
    x0[idx::VZ] = -0.01;
    x0[idx::P] = 0.05;
    let err = compare_cascade(&o, 2e-3, &x0, 2000);
    assert!(err < 1e-10, "relative deviation {err}");
}

#[test]
fn cascade_sampled_data_numbers() {
    let p = QuadParams::default();
    let opts = CascadeOptions::default();
    let check = |opts: &CascadeOptions, period: f64| {
        let ctx = DesignContext {
            params: p,
            control_period: period,
        };
        spec_sampled_data_check(
            &ControllerSpec::Pid(Box::new(opts.clone())),
            &ctx,
            &p,
            LoopPath::default(),
        )
    };
    let ms = check(&opts, 1e-3).unwrap().unwrap();
    let us = check(&opts, 2e-5).unwrap().unwrap();
    assert!(ms.stable && us.stable, "{ms:?} {us:?}");
    assert!(ms.spectral_radius < us.spectral_radius.max(1.0));
    let t = ms.limit.max_stable_period().unwrap();
    // Forward-Euler filter pole 1 − N·T leaves the unit circle at T = 2/N = 0.02 s.
    assert!(t > 1e-3 && t <= 0.02, "{t}");
    // The printed Table II signs (negative x gains) are unstable at any rate.
    let bad = CascadeOptions::paper_printed_signs();
    assert!(check(&bad, 1e-3).unwrap().unwrap().spectral_radius > 1.0);
    let multirate = CascadeOptions {
        outer_every: 2,
        ..Default::default()
    };
    assert!(matches!(
        check(&multirate, 1e-3),
        Err(StabilityError::Unsupported { .. })
    ));
}

#[test]
fn first_order_loop_has_ninety_degrees() {
    // ẋ = u, u = −x: L(s) = 1/s, crossover at 1 rad/s, PM 90°, GM infinite both ways.
    let a = DMatrix::from_element(1, 1, 0.0);
    let b = DMatrix::from_element(1, 1, 1.0);
    let k = DMatrix::from_element(1, 1, 1.0);
    let m = &input_loop_margins(&a, &b, &k).unwrap()[0];
    assert!((m.phase_margin_deg.unwrap() - 90.0).abs() < 1e-6);
    assert!((m.crossover_frequency.unwrap() - 1.0).abs() < 1e-9);
    assert_eq!((m.gain_margin_lower, m.gain_margin_upper), (None, None));
    // A third-order lag 8/(s+1)³ has its phase crossover at √3 rad/s with
    // |L| = 1, i.e. an upper gain margin of exactly 1 (marginal): use 4/(s+1)³ → GM 2.
    let a = DMatrix::from_row_slice(3, 3, &[-1.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0]);
    let b = DMatrix::from_column_slice(3, 1, &[0.0, 0.0, 1.0]);
    let k = DMatrix::from_row_slice(1, 3, &[4.0, 0.0, 0.0]);
    let m = &input_loop_margins(&a, &b, &k).unwrap()[0];
    assert!((m.gain_margin_upper.unwrap() - 2.0).abs() < 1e-9, "{m:?}");
    assert!((m.upper_crossing_frequency.unwrap() - 3f64.sqrt()).abs() < 1e-9);
    assert_eq!(m.gain_margin_lower, None);
}

#[test]
fn paper_lqr_keeps_the_lqr_margin_guarantee() {
    let (a, b, k) = paper();
    let margins = input_loop_margins(&a, &b, &k).unwrap();
    assert_eq!(margins.len(), 4);
    for m in &margins {
        assert!(m.gain_margin_lower.is_none_or(|g| g <= 0.5), "{m:?}");
        assert!(m.gain_margin_upper.is_none(), "{m:?}");
        assert!(m.phase_margin_deg.unwrap() >= 60.0, "{m:?}");
        // Cross-check with eigenvalues: the loop gain scaled by ½ and by 1000
        // on this channel keeps A − BK stable.
        for alpha in [0.5, 1000.0] {
            let mut ks = k.clone();
            let row = ks.row(m.input) * alpha;
            ks.set_row(m.input, &row);
            assert!(closed_loop_poles(&a, &b, &ks).unwrap().is_stable());
        }
    }
}

#[test]
fn result_structs_serialize() {
    let (a, b, k) = paper();
    let check = sampled_data_check(&a, &b, &k, 1e-3).unwrap();
    let v = serde_json::to_value(check).unwrap();
    assert_eq!(v["stable"], false);
    assert_eq!(v["limit"]["kind"], "loses_stability");
    assert!(v["limit"]["max_stable_period"].as_f64().unwrap() > 0.0);
    let poles = closed_loop_poles(&a, &b, &k).unwrap();
    let v = serde_json::to_value(&poles).unwrap();
    assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 12);
}

/// Gelfand's formula on non-normal matrices with known eigenvalues.
#[test]
fn gelfand_radius_of_a_triangular_matrix() {
    let m = DMatrix::from_row_slice(3, 3, &[0.999, 1e4, 0.0, 0.0, 0.5, 1e6, 0.0, 0.0, -0.9]);
    assert!((gelfand_spectral_radius(&m) - 0.999).abs() < 1e-9);
    let m = DMatrix::from_row_slice(2, 2, &[1.0001, 1.0, 0.0, 0.2]);
    assert!((gelfand_spectral_radius(&m) - 1.0001).abs() < 1e-9);
}

/// Where the Schur iteration converges, Gelfand's formula on the lagged
/// LQI loop agrees with the eigenvalues.
#[test]
fn gelfand_agrees_with_the_eigenvalues_on_a_lagged_loop() {
    use crate::analysis::loops::ControlLoop;
    use crate::controllers::lqi::LqiOptions;
    let ctx = DesignContext {
        params: QuadParams::default(),
        control_period: 0.002,
    };
    let lqi = ControllerSpec::Lqi(Box::new(LqiOptions {
        motor_time_constant: 0.03,
        ..LqiOptions::default()
    }));
    let path = LoopPath {
        sensor_delay_steps: 0,
        motor_time_constant: 0.03,
    };
    let m = ControlLoop::for_spec(&lqi, &ctx, &ctx.params, path)
        .unwrap()
        .unwrap()
        .closed_loop()
        .unwrap();
    let schur = spectral_radius(&m).unwrap();
    let gelfand = gelfand_spectral_radius(&m);
    assert!(
        schur < 1.0 && (schur - gelfand).abs() < 1e-9,
        "{schur} {gelfand}"
    );
}
