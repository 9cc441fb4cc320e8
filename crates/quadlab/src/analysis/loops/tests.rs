use super::*;
use crate::analysis::stability::{
    StabilityError, controller_closed_loop, controller_spectral_radius, input_loop_margins,
};
use crate::linalg::margins::MarginError;

fn paper_ctx(period: f64) -> DesignContext {
    DesignContext {
        params: QuadParams::default(),
        control_period: period,
    }
}

fn spec_loop(name: &str, period: f64, path: LoopPath) -> ControlLoop {
    let spec = ControllerSpec::by_name(name).unwrap();
    ControlLoop::for_spec(&spec, &paper_ctx(period), &QuadParams::default(), path)
        .unwrap()
        .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Scalar plant ẋ = u with u = −k x at period T.
fn integrator_loop(k: f64, t: f64, delay: usize) -> ControlLoop {
    ControlLoop::new(
        DMatrix::zeros(1, 1),
        DMatrix::from_element(1, 1, 1.0),
        LinearController::static_gain(DMatrix::from_element(1, 1, -k), t),
        LoopPath {
            sensor_delay_steps: delay,
            motor_time_constant: 0.0,
        },
    )
    .unwrap()
}

#[test]
fn continuous_lqr_input_loops_equal_the_stability_module() {
    let l = spec_loop("lqr", 2e-5, LoopPath::default());
    let r = l
        .analyse(
            LoopForm::Continuous,
            BreakPoint::PlantInput,
            &MarginOptions::default(),
        )
        .unwrap()
        .unwrap();
    let lin = hover_linearization(&QuadParams::default(), 0.0);
    let a = DMatrix::from_column_slice(12, 12, lin.a.as_slice());
    let b = DMatrix::from_column_slice(12, 4, lin.b.as_slice());
    let k = -&l.controller().d;
    let reference = input_loop_margins(&a, &b, &k).unwrap();
    assert_eq!(r.report.loops.len(), 4);
    let same = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (Some(x), Some(y)) => rel(x, y) < 1e-8,
        (None, None) => true,
        _ => false,
    };
    for (mine, theirs) in r.report.loops.iter().zip(&reference) {
        let c = &mine.classical;
        assert!(
            same(c.gain_margin_lower, theirs.gain_margin_lower),
            "{c:?} {theirs:?}"
        );
        assert!(same(c.gain_margin_upper, theirs.gain_margin_upper));
        assert!(same(c.phase_margin_deg, theirs.phase_margin_deg));
        assert!(same(c.phase_margin_frequency, theirs.crossover_frequency));
        assert!(same(
            c.gain_margin_lower_frequency,
            theirs.lower_crossing_frequency
        ));
    }
}

#[test]
fn continuous_paper_lqr_has_the_lqr_guarantee() {
    // Diagonal R: every input loop has GM ⊇ [1/2, ∞) and PM ≥ 60°.
    for name in ["lqr", "dlqr"] {
        let l = spec_loop(name, 2e-5, LoopPath::default());
        let r = l
            .analyse(
                LoopForm::Continuous,
                BreakPoint::PlantInput,
                &MarginOptions::default(),
            )
            .unwrap()
            .unwrap();
        for lm in &r.report.loops {
            let c = &lm.classical;
            if name == "lqr" {
                assert!(c.gain_margin_upper.is_none(), "{name} {c:?}");
                assert!(c.gain_margin_lower.is_none_or(|g| g <= 0.5), "{c:?}");
                assert!(c.phase_margin_deg.unwrap() >= 60.0, "{c:?}");
            }
            // The disk margin is never larger than the classical ones.
            let d = &lm.disk;
            assert!(d.phase_margin_deg <= c.phase_margin_deg.unwrap_or(180.0) + 1e-9);
        }
    }
}

#[test]
fn sampled_loops_approach_the_continuous_ones_as_the_period_shrinks() {
    // The hold delays by T/2 to first order: PM_T ≈ PM − ω_c T/2 (in
    // degrees); the other margins converge at rate O(T).
    let cont = spec_loop("lqr", 1e-6, LoopPath::default());
    for at in BreakPoint::ALL {
        let c = cont
            .analyse(LoopForm::Continuous, at, &MarginOptions::default())
            .unwrap()
            .unwrap();
        let mut disk_err = Vec::new();
        for t in [1e-6, 1e-7] {
            let s = spec_loop("lqr", t, LoopPath::default())
                .analyse(LoopForm::Sampled, at, &MarginOptions::default())
                .unwrap()
                .unwrap();
            assert_eq!(c.channels, s.channels);
            let mut worst: f64 = 0.0;
            for (lc, ls) in c.report.loops.iter().zip(&s.report.loops) {
                let (cc, cs) = (&lc.classical, &ls.classical);
                let what = format!("{at:?} T {t} ch {}: {cc:?} vs {cs:?}", lc.channel);
                match (cc.phase_margin_deg, cs.phase_margin_deg) {
                    // Output loops of single integrators have phases of
                    // exactly ±90° at two crossings: which one is "the" PM
                    // is a tie, so only the input loops compare PMs.
                    (Some(pc), Some(ps)) if at == BreakPoint::PlantInput => {
                        let wc = cc.phase_margin_frequency.unwrap();
                        let predicted = pc - (wc * t / 2.0).to_degrees();
                        assert!(
                            (ps - predicted).abs() < 0.02 + 30.0 * (wc * t).powi(2),
                            "{what}"
                        );
                        assert!(t > 1e-6 || rel(ps, pc) < 0.01, "{what}");
                    }
                    (Some(_), Some(_)) | (None, None) => {}
                    _ => panic!("{what}"),
                }
                // The hold's T/2 comes off the delay margin.
                match (cc.delay_margin_s, cs.delay_margin_s) {
                    (Some(dc), Some(ds)) => assert!(
                        (ds - (dc - t / 2.0)).abs()
                            < 1e-3 * dc + 30.0 * t * (t * cc.delay_margin_frequency.unwrap()),
                        "{what}"
                    ),
                    (None, None) => {}
                    _ => panic!("{what}"),
                }
                if at == BreakPoint::PlantInput {
                    match (cc.gain_margin_lower, cs.gain_margin_lower) {
                        (Some(gc), Some(gs)) => assert!(rel(gs, gc) < 0.01, "{what}"),
                        (None, None) => {}
                        _ => panic!("{what}"),
                    }
                }
                worst = worst.max(rel(ls.disk.alpha, lc.disk.alpha));
            }
            worst = worst.max(rel(
                s.report.multiloop_disk.alpha,
                c.report.multiloop_disk.alpha,
            ));
            disk_err.push(worst);
        }
        assert!(disk_err[1] < 0.01, "{at:?} {disk_err:?}");
        assert!(
            disk_err[1] < 0.4 * disk_err[0] + 1e-6,
            "{at:?} {disk_err:?}"
        );
    }
}

#[test]
fn discrete_integrator_loop_has_its_analytic_margins() {
    // L(z) = kT/(z − 1): phase crossing at ω = π/T (L = −kT/2, GM = 2/(kT));
    // |L| = 1 at θ = 2 asin(kT/2), phase −90° − θ/2: PM = 90° − θ/2.
    let (k, t) = (10.0, 0.01);
    let l = integrator_loop(k, t, 0);
    let s = l
        .analyse(
            LoopForm::Sampled,
            BreakPoint::PlantInput,
            &MarginOptions::default(),
        )
        .unwrap()
        .unwrap();
    let c = &s.report.loops[0].classical;
    assert!(
        rel(c.gain_margin_upper.unwrap(), 2.0 / (k * t)) < 1e-9,
        "{c:?}"
    );
    assert!(
        rel(
            c.gain_margin_upper_frequency.unwrap(),
            std::f64::consts::PI / t
        ) < 1e-12
    );
    assert!(c.gain_margin_lower.is_none());
    let theta = 2.0 * (k * t / 2.0).asin();
    let pm = 90.0 - theta.to_degrees() / 2.0;
    assert!(
        (c.phase_margin_deg.unwrap() - pm).abs() < 1e-7,
        "{c:?} {pm}"
    );
    assert!(rel(c.phase_margin_frequency.unwrap(), theta / t) < 1e-9);
    let delay = pm.to_radians() / (theta / t);
    assert!(rel(c.delay_margin_s.unwrap(), delay) < 1e-8);
    // S = (z − 1)/(z − 1 + kT) peaks at ω = π/T: |S − 1/2| = |2/(2 − kT) − 1/2|.
    let peak = 2.0 / (2.0 - k * t) - 0.5;
    assert!(
        rel(s.report.loops[0].disk.peak, peak) < 1e-9,
        "{:?}",
        s.report.loops[0].disk
    );
    // Continuous: L = k/s, PM 90° at ω = k, infinite gain margins.
    let cont = l
        .analyse(
            LoopForm::Continuous,
            BreakPoint::PlantInput,
            &MarginOptions::default(),
        )
        .unwrap()
        .unwrap();
    let cc = &cont.report.loops[0].classical;
    assert!((cc.phase_margin_deg.unwrap() - 90.0).abs() < 1e-9 && cc.gain_margin_upper.is_none());
    assert!(rel(cc.phase_margin_frequency.unwrap(), k) < 1e-9);
}

fn unstable(r: Result<Option<LoopAnalysis>, StabilityError>) -> bool {
    matches!(
        r,
        Err(StabilityError::Margins(
            MarginError::UnstableClosedLoop { .. }
        ))
    )
}

#[test]
fn the_delay_margin_predicts_the_sensor_delay_that_destabilizes() {
    let (k, t) = (10.0, 0.01);
    let tau = integrator_loop(k, t, 0)
        .analyse(
            LoopForm::Sampled,
            BreakPoint::PlantInput,
            &MarginOptions::default(),
        )
        .unwrap()
        .unwrap()
        .report
        .loops[0]
        .classical
        .delay_margin_s
        .unwrap();
    let d = (tau / t).floor() as usize;
    assert!(d >= 2 && (tau / t).fract() > 0.05, "{tau}");
    let stable = integrator_loop(k, t, d).analyse(
        LoopForm::Sampled,
        BreakPoint::MeasuredOutput,
        &MarginOptions::default(),
    );
    assert!(stable.unwrap().is_some());
    let bad = integrator_loop(k, t, d + 1).analyse(
        LoopForm::Sampled,
        BreakPoint::PlantInput,
        &MarginOptions::default(),
    );
    assert!(unstable(bad));
    // A delayed loop has no continuous form.
    assert!(
        integrator_loop(k, t, 1)
            .analyse(
                LoopForm::Continuous,
                BreakPoint::PlantInput,
                &MarginOptions::default()
            )
            .unwrap()
            .is_none()
    );
}

#[test]
fn closing_the_broken_loops_gives_the_controller_closed_loop() {
    for name in ["pid", "lqr"] {
        let l = spec_loop(name, 1e-3, LoopPath::default());
        let lin = hover_linearization(&QuadParams::default(), 0.0);
        let a = DMatrix::from_column_slice(12, 12, lin.a.as_slice());
        let b = DMatrix::from_column_slice(12, 4, lin.b.as_slice());
        let m = controller_closed_loop(&a, &b, l.controller()).unwrap();
        let rho = |x: &DMatrix<f64>| crate::analysis::stability::spectral_radius(x).unwrap();
        for at in BreakPoint::ALL {
            let sys = l.loop_system(LoopForm::Sampled, at).unwrap().unwrap();
            let cl = sys.closed_loop_matrix().unwrap();
            assert!((rho(&cl) - rho(&m)).abs() < 1e-10, "{name} {at:?}");
        }
    }
}

/// The check's closed loop (delay line at the controller's input) and the
/// broken loops closed again (delay chain at the plant's output) are the
/// same loop, with a motor lag and a sensor delay.
#[test]
fn the_checked_loop_is_the_broken_loops_closed_with_lag_and_delay() {
    let path = LoopPath {
        sensor_delay_steps: 2,
        motor_time_constant: 0.03,
    };
    for (name, period) in [("pid", 2e-3), ("dlqr", 2e-3)] {
        let l = spec_loop(name, period, path);
        let rho = l.spectral_radius().unwrap();
        let g = crate::analysis::stability::gelfand_spectral_radius;
        for at in BreakPoint::ALL {
            let sys = l.loop_system(LoopForm::Sampled, at).unwrap().unwrap();
            let cl = g(&sys.closed_loop_matrix().unwrap());
            assert!((cl - rho).abs() < 1e-8, "{name} {at:?}: {cl} vs {rho}");
        }
        // the lag and the delay change the loop
        let plain = spec_loop(name, period, LoopPath::default());
        assert!(
            (plain.spectral_radius().unwrap() - rho).abs() > 1e-6,
            "{name}"
        );
    }
}

/// `ẋ = u`, `u = −k x` measured one period late at period T: the discrete
/// loop `x[k+1] = x[k] − kT x[k−1]`, characteristic polynomial
/// `z² − z + kT`, whose roots for `kT > 1/4` are complex with `|z| = √(kT)`:
/// stable iff `kT < 1`.
#[test]
fn a_delayed_integrator_has_its_analytic_spectral_radius() {
    let t = 0.01;
    for kt in [0.5, 0.9, 1.2] {
        let rho = integrator_loop(kt / t, t, 1).spectral_radius().unwrap();
        assert!((rho - kt.sqrt()).abs() < 1e-12, "kT {kt}: {rho}");
        let check = integrator_loop(kt / t, t, 1)
            .sampled_data_check(|p| {
                Ok(LinearController::static_gain(
                    DMatrix::from_element(1, 1, -kt / t),
                    p,
                ))
            })
            .unwrap();
        assert_eq!(check.stable, kt < 1.0);
        // the delay is held in periods: stable while k T < 1
        let limit = check.limit.max_stable_period();
        if kt < 1.0 {
            let tmax = limit.unwrap();
            assert!((tmax * kt / t - 1.0).abs() < 2e-3, "{tmax}");
        }
    }
}

#[test]
fn pid_gain_margins_bound_the_stable_loop_gain() {
    // Scale wrench channel i by g (column i of B): stable just inside the
    // channel's gain margins, unstable just outside, by the spectral radius
    // of the controller's closed loop (an independent code path).
    let period = 2e-3;
    let l = spec_loop("pid", period, LoopPath::default());
    let s = l
        .analyse(
            LoopForm::Sampled,
            BreakPoint::PlantInput,
            &MarginOptions::default(),
        )
        .unwrap()
        .unwrap();
    let lin = hover_linearization(&QuadParams::default(), 0.0);
    let a = DMatrix::from_column_slice(12, 12, lin.a.as_slice());
    let b = DMatrix::from_column_slice(12, 4, lin.b.as_slice());
    let rho = |i: usize, g: f64| {
        let mut bg = b.clone();
        bg.column_mut(i).scale_mut(g);
        controller_spectral_radius(&a, &bg, l.controller()).unwrap()
    };
    let mut checked = 0;
    for lm in &s.report.loops {
        let c = &lm.classical;
        for g in [c.gain_margin_upper, c.gain_margin_lower]
            .into_iter()
            .flatten()
        {
            let (inside, outside) = if g > 1.0 {
                (g * 0.999, g * 1.001)
            } else {
                (g * 1.001, g * 0.999)
            };
            assert!(rho(lm.channel, inside) < 1.0, "{lm:?}");
            assert!(rho(lm.channel, outside) > 1.0, "{lm:?}");
            checked += 1;
        }
    }
    assert!(checked >= 4, "{checked}");
    // Every output channel the cascade uses is reported, none it ignores.
    let o = l
        .analyse(
            LoopForm::Sampled,
            BreakPoint::MeasuredOutput,
            &MarginOptions::default(),
        )
        .unwrap()
        .unwrap();
    assert_eq!(o.channels.len(), l.used_outputs().len());
    assert_eq!(l.used_outputs().len(), 6, "{:?}", l.used_outputs());
    // A dynamic controller has no continuous form.
    assert!(
        l.analyse(
            LoopForm::Continuous,
            BreakPoint::PlantInput,
            &MarginOptions::default()
        )
        .unwrap()
        .is_none()
    );
}

#[test]
fn a_motor_lag_eats_phase_margin() {
    let plain = spec_loop("pid", 2e-3, LoopPath::default());
    let lagged = spec_loop(
        "pid",
        2e-3,
        LoopPath {
            sensor_delay_steps: 0,
            motor_time_constant: 0.03,
        },
    );
    let pm = |l: &ControlLoop, ch: usize| {
        l.analyse(
            LoopForm::Sampled,
            BreakPoint::PlantInput,
            &MarginOptions::default(),
        )
        .map(|r| {
            r.unwrap().report.loops[ch]
                .classical
                .phase_margin_deg
                .unwrap()
        })
    };
    let p0 = pm(&plain, 1).unwrap();
    match pm(&lagged, 1) {
        Ok(p1) => assert!(p1 < p0 - 5.0, "{p1} {p0}"),
        Err(e) => assert!(
            matches!(
                e,
                StabilityError::Margins(MarginError::UnstableClosedLoop { .. })
            ),
            "{e}"
        ),
    }
}

#[test]
fn the_response_is_the_loop_at_a_time_transfer() {
    // SISO: L_1 = L itself.
    let l = integrator_loop(10.0, 0.01, 0);
    let c = l
        .analyse(
            LoopForm::Continuous,
            BreakPoint::PlantInput,
            &MarginOptions::default(),
        )
        .unwrap()
        .unwrap();
    let v = c.response(0, &[2.0, 5.0]);
    assert!((v[0] - Complex::new(0.0, -5.0)).norm() < 1e-12);
    assert!((v[1] - Complex::new(0.0, -2.0)).norm() < 1e-12);
}

#[test]
fn continuous_lqr_attitude_output_loops_have_no_low_frequency_phase_crossing() {
    // With x, y (and the rest) closed, L_φ and L_θ have a double zero at
    // s = 0: L ≈ −c ω² lies just above the negative real axis as ω → 0 and
    // never crosses it there. Formed from the 12×12 values of L (|L| ~ ω⁻⁴)
    // they were rounding noise whose phase crossed −180° near 10⁻³ rad/s,
    // giving gain margins like 4.4·10⁴ (the golden case
    // `lateral-lqr-output` of quadlab-linsys checks the same structure
    // against python-control).
    let l = spec_loop("lqr", 2e-5, LoopPath::default());
    let a = l
        .analyse(
            LoopForm::Continuous,
            BreakPoint::MeasuredOutput,
            &MarginOptions::default(),
        )
        .unwrap()
        .unwrap();
    let slowest = a
        .report
        .closed_loop_poles
        .iter()
        .map(|p| p.norm())
        .fold(f64::INFINITY, f64::min);
    for name in ["phi", "theta"] {
        let (k, _) = *a.channels.iter().find(|(_, n)| *n == name).unwrap();
        let c = &a.report.loops[k].classical;
        assert!(!c.phase_crossings.is_empty(), "{name}");
        for pc in &c.phase_crossings {
            assert!(pc.frequency > slowest, "{name}: {pc:?} below {slowest}");
            let v = a.response(k, &[pc.frequency])[0];
            assert!(v.re < 0.0 && v.im.abs() < 1e-9 * v.norm(), "{name}: {v}");
            assert!(rel(pc.margin, 1.0 / v.norm()) < 1e-12, "{name}");
        }
        // The attitude loop tolerates any gain increase.
        assert_eq!(c.gain_margin_upper, None, "{name}: {c:?}");
        // Far below the slowest pole, L is tiny and its phase near −180°
        // from above (Im L > 0): no crossing.
        let low = a.response(k, &[slowest * 1e-3, slowest * 1e-2]);
        for v in low {
            assert!(v.re < 0.0 && v.im > 0.0 && v.norm() < 1e-3, "{name}: {v}");
        }
    }
}
