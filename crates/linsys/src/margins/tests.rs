//! Unit tests of the margin analysis on loops with known margins.

use nalgebra::{Complex, DMatrix};

use super::input_loops;
use super::*;

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

/// SISO `num/den` (den monic, degree n > deg num) in controllable canonical form.
fn tf(num: &[f64], den: &[f64], dt: Option<f64>) -> LoopSystem {
    let n = den.len() - 1;
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..n {
        a[(n - 1, j)] = -den[n - j] / den[0];
    }
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    let mut c = DMatrix::zeros(1, n);
    for (k, v) in num.iter().rev().enumerate() {
        c[(0, k)] = v / den[0];
    }
    LoopSystem::new(a, b, c, DMatrix::zeros(1, 1), dt).unwrap()
}

fn margins(sys: &LoopSystem) -> MarginReport {
    loop_margins(sys, &MarginOptions::default()).unwrap()
}

#[test]
fn hessenberg_response_matches_dense_solve() {
    let n = 9;
    let mut s = 7u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let a = DMatrix::from_fn(n, n, |_, _| rnd());
    let b = DMatrix::from_fn(n, 2, |_, _| rnd());
    let c = DMatrix::from_fn(2, n, |_, _| rnd());
    let d = DMatrix::from_fn(2, 2, |_, _| rnd());
    let sys = LoopSystem::new(a.clone(), b.clone(), c.clone(), d.clone(), None).unwrap();
    let fr = FrequencyResponse::new(&sys);
    let cx = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
    for w in [0.0, 0.3, 1.0, 7.5, 100.0] {
        let jw = DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, w) - cx(&a);
        let want = cx(&c) * jw.lu().solve(&cx(&b)).unwrap() + cx(&d);
        let got = fr.at(w).unwrap();
        assert!((got - &want).norm() <= 1e-12 * want.norm(), "ω = {w}");
    }
}

#[test]
fn supplied_closed_loop_poles_give_the_same_margins_and_are_checked() {
    // L = 2/((s + 1)(s + 2)(s + 3)): closed loop s³ + 6s² + 11s + 8, stable.
    let sys = tf(&[2.0], &[1.0, 6.0, 11.0, 6.0], None);
    let opts = MarginOptions::default();
    let poles = sys.check_closed_loop_stable().unwrap();
    assert_eq!(
        loop_margins_with_closed_loop(&sys, &opts, &poles).unwrap(),
        loop_margins(&sys, &opts).unwrap()
    );
    // An unstable pole among the supplied ones is refused as loop_margins would.
    let mut bad = poles.clone();
    bad[0] = Complex::new(0.5, 0.0);
    assert!(matches!(
        loop_margins_with_closed_loop(&sys, &opts, &bad),
        Err(MarginError::UnstableClosedLoop { .. })
    ));
}

#[test]
fn pole_on_the_axis_gives_none_not_nan() {
    // 1/s at s = 0.
    let sys = LoopSystem::new(
        m(1, 1, &[0.0]),
        m(1, 1, &[1.0]),
        m(1, 1, &[1.0]),
        m(1, 1, &[0.0]),
        None,
    )
    .unwrap();
    assert!(FrequencyResponse::new(&sys).at(0.0).is_none());
}

#[test]
fn integrator_loop_has_infinite_gain_margins_and_90_degrees() {
    // L = k/s: |L| = 1 at ω = k, phase −90°, no phase crossing; S − 1/2 is all-pass 1/2.
    let k = 3.0;
    let sys = LoopSystem::new(
        m(1, 1, &[0.0]),
        m(1, 1, &[1.0]),
        m(1, 1, &[k]),
        m(1, 1, &[0.0]),
        None,
    )
    .unwrap();
    let r = margins(&sys);
    let l = &r.loops[0];
    assert_eq!(l.classical.gain_margin_upper, None);
    assert_eq!(l.classical.gain_margin_lower, None);
    assert!((l.classical.phase_margin_deg.unwrap() - 90.0).abs() < 1e-12);
    assert!((l.classical.phase_margin_frequency.unwrap() - k).abs() < 1e-12 * k);
    let dm = std::f64::consts::FRAC_PI_2 / k;
    assert!((l.classical.delay_margin_s.unwrap() - dm).abs() < 1e-12);
    assert!((l.disk.alpha - 2.0).abs() < 1e-12);
    // α = 2 up to rounding: the upper disk gain margin is infinite or astronomically large.
    assert!(l.disk.gain_margin_upper.is_none_or(|u| u > 1e12));
    assert!((l.disk.phase_margin_deg - 90.0).abs() < 1e-10);
}

#[test]
fn third_order_loop_gain_margin_is_exact() {
    // L = k/(s+1)³: phase −180° at ω = √3, |L| = k/8 there, so GM = 8/k.
    let k = 2.0;
    let sys = tf(&[k], &[1.0, 3.0, 3.0, 1.0], None);
    let c = &margins(&sys).loops[0].classical;
    assert!((c.gain_margin_upper.unwrap() - 8.0 / k).abs() < 1e-13);
    assert!((c.gain_margin_upper_frequency.unwrap() - 3f64.sqrt()).abs() < 1e-13);
    assert_eq!(c.gain_margin_lower, None);
    // |L(jω)| = 1 at ω = √(k^{2/3} − 1).
    let wc = (k.powf(2.0 / 3.0) - 1.0).sqrt();
    assert!((c.phase_margin_frequency.unwrap() - wc).abs() < 1e-12);
    let pm = 180.0 - 3.0 * wc.atan().to_degrees();
    assert!((c.phase_margin_deg.unwrap() - pm).abs() < 1e-10);
}

#[test]
fn unstable_closed_loop_is_an_error_not_a_margin() {
    // L = 10/(s+1)³: GM = 0.8 < 1, the closed loop is unstable.
    let sys = tf(&[10.0], &[1.0, 3.0, 3.0, 1.0], None);
    let e = loop_margins(&sys, &MarginOptions::default()).unwrap_err();
    assert!(matches!(e, MarginError::UnstableClosedLoop { .. }), "{e}");
    // Discrete: L = 2.5/(z − 0.5), closed-loop pole at −2.
    let sys = LoopSystem::new(
        m(1, 1, &[0.5]),
        m(1, 1, &[1.0]),
        m(1, 1, &[2.5]),
        m(1, 1, &[0.0]),
        Some(0.1),
    )
    .unwrap();
    let e = loop_margins(&sys, &MarginOptions::default()).unwrap_err();
    assert!(e.to_string().contains("unit circle"), "{e}");
}

#[test]
fn bad_inputs_are_errors() {
    let one = m(1, 1, &[1.0]);
    let nan = m(1, 1, &[f64::NAN]);
    assert!(matches!(
        LoopSystem::new(
            one.clone(),
            m(1, 2, &[1.0, 1.0]),
            one.clone(),
            m(1, 2, &[0.0, 0.0]),
            None
        ),
        Err(MarginError::NotSquare {
            outputs: 1,
            inputs: 2
        })
    ));
    let e = LoopSystem::new(one.clone(), one.clone(), nan, one.clone(), None).unwrap_err();
    assert!(e.to_string().contains("matrix C"), "{e}");
    let e = LoopSystem::new(
        one.clone(),
        m(2, 1, &[1.0, 1.0]),
        one.clone(),
        one.clone(),
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("matrix B"), "{e}");
    let e = LoopSystem::new(
        one.clone(),
        one.clone(),
        one.clone(),
        one.clone(),
        Some(0.0),
    )
    .unwrap_err();
    assert!(e.to_string().contains("dt"), "{e}");
    // I + D singular: D = −1.
    let sys = LoopSystem::new(
        one.clone(),
        one.clone(),
        one.clone(),
        m(1, 1, &[-1.0]),
        None,
    )
    .unwrap();
    assert!(matches!(
        loop_margins(&sys, &MarginOptions::default()),
        Err(MarginError::IllPosed { .. })
    ));
    let stable = LoopSystem::new(
        m(1, 1, &[-1.0]),
        one.clone(),
        one.clone(),
        m(1, 1, &[0.0]),
        None,
    )
    .unwrap();
    assert!(loop_margins(&stable, &MarginOptions { skew: f64::NAN }).is_err());
}

#[test]
fn lightly_damped_resonance_peak_is_found() {
    // L = 0.5 ω0² / (s² + 2ζω0 s + ω0²), ζ = 1e-3: |1 + L| is smallest near ω0.
    let (w0, z) = (10.0, 1e-3);
    let sys = tf(&[0.5 * w0 * w0], &[1.0, 2.0 * z * w0, w0 * w0], None);
    let r = margins(&sys);
    // Dense reference of max |S − 1/2| near the resonance.
    let l =
        |w: f64| Complex::new(0.5 * w0 * w0, 0.0) / Complex::new(w0 * w0 - w * w, 2.0 * z * w0 * w);
    let one = Complex::new(1.0, 0.0);
    let mut best = 0.0f64;
    for k in 0..200_001 {
        let w = w0 * (0.9 + 0.4 * k as f64 / 200_000.0);
        best = best.max((one / (one + l(w)) - 0.5).norm());
    }
    let d = &r.loops[0].disk;
    assert!(d.peak >= best * (1.0 - 1e-12), "{} vs grid {best}", d.peak);
    assert!(d.peak <= best * (1.0 + 1e-6), "{} vs grid {best}", d.peak);
}

#[test]
fn mimo_diagonal_loop_channels_are_independent() {
    // L = diag(2/(s+1), 3/s): channels do not interact.
    let sys = LoopSystem::new(
        m(2, 2, &[-1.0, 0.0, 0.0, 0.0]),
        m(2, 2, &[1.0, 0.0, 0.0, 1.0]),
        m(2, 2, &[2.0, 0.0, 0.0, 3.0]),
        m(2, 2, &[0.0; 4]),
        None,
    )
    .unwrap();
    let r = margins(&sys);
    let c0 = &r.loops[0].classical;
    // 2/(s+1): |L| = 1 at ω = √3, phase −60°, PM = 120°.
    assert!((c0.phase_margin_deg.unwrap() - 120.0).abs() < 1e-10);
    assert!((c0.phase_margin_frequency.unwrap() - 3f64.sqrt()).abs() < 1e-12);
    let c1 = &r.loops[1].classical;
    assert!((c1.phase_margin_deg.unwrap() - 90.0).abs() < 1e-10);
    assert!((c1.phase_margin_frequency.unwrap() - 3.0).abs() < 1e-12);
    // Multiloop disk margin of a diagonal loop = the worst channel.
    let worst = r
        .loops
        .iter()
        .map(|l| l.disk.alpha)
        .fold(f64::INFINITY, f64::min);
    assert!((r.multiloop_disk.alpha - worst).abs() < 1e-12 * worst);
}

#[test]
fn rounded_double_integrator_has_no_spurious_crossings() {
    // L = (kp + kd s)/s² in a similarity-transformed realization, so the
    // double pole at 0 is only zero up to rounding (eigenvalues ~1e-8).
    let (kp, kd) = (1.0, 2.0);
    let t = m(2, 2, &[1.3, -0.7, 0.4, 2.1]);
    let ti = t.clone().try_inverse().unwrap();
    let a = &t * m(2, 2, &[0.0, 1.0, 0.0, 0.0]) * &ti;
    let b = &t * m(2, 1, &[0.0, 1.0]);
    let c = m(1, 2, &[kp, kd]) * &ti;
    let sys = LoopSystem::new(a, b, c, m(1, 1, &[0.0]), None).unwrap();
    let cl = &margins(&sys).loops[0].classical;
    assert!(cl.phase_crossings.is_empty(), "{:?}", cl.phase_crossings);
    assert_eq!((cl.gain_margin_lower, cl.gain_margin_upper), (None, None));
    // |L(jω)| = 1 ⇔ ω⁴ = kp² + kd² ω², phase −180° + atan(kd ω / kp).
    let w2 = (kd * kd + (kd.powi(4) + 4.0 * kp * kp).sqrt()) / 2.0;
    let w = w2.sqrt();
    assert_eq!(cl.gain_crossings.len(), 1);
    assert!((cl.phase_margin_frequency.unwrap() - w).abs() < 1e-12 * w);
    let pm = (kd * w / kp).atan().to_degrees();
    assert!((cl.phase_margin_deg.unwrap() - pm).abs() < 1e-10);
}

fn all_finite_or_none(r: &MarginReport) -> bool {
    let opt = |v: Option<f64>| v.is_none_or(|x| !x.is_nan());
    r.loops.iter().all(|l| {
        let c = &l.classical;
        [
            c.gain_margin_upper,
            c.gain_margin_lower,
            c.phase_margin_deg,
            c.delay_margin_s,
            c.gain_margin_upper_frequency,
            c.phase_margin_frequency,
        ]
        .into_iter()
        .all(opt)
            && !l.disk.alpha.is_nan()
            && !l.disk.phase_margin_deg.is_nan()
            && !l.disk.gain_margin_lower.is_nan()
    }) && !r.multiloop_disk.alpha.is_nan()
}

#[test]
fn extreme_inputs_give_a_result_or_an_error_never_a_panic_or_nan() {
    let mut s = 99u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for scale in [1e-300, 1e-150, 1e-8, 1.0, 1e8, 1e150, 1e300] {
        for (n, ch, dt) in [
            (1, 1, None),
            (3, 1, Some(0.01)),
            (5, 2, None),
            (4, 3, Some(1.0)),
        ] {
            let a = DMatrix::from_fn(n, n, |_, _| rnd() * scale) - DMatrix::identity(n, n);
            let b = DMatrix::from_fn(n, ch, |_, _| rnd());
            let c = DMatrix::from_fn(ch, n, |_, _| rnd() * scale);
            let d = DMatrix::from_fn(ch, ch, |_, _| rnd() * 0.1);
            let sys = LoopSystem::new(a, b, c, d, dt).unwrap();
            match loop_margins(&sys, &MarginOptions::default()) {
                Ok(r) => assert!(all_finite_or_none(&r), "scale {scale} n {n}: {r:?}"),
                Err(e) => assert!(!e.to_string().is_empty()),
            }
        }
    }
}

/// A seeded dense random plant `A = randn/√n − I/2`, `B = randn` (the
/// systems of `bench/compare.py --dense`, with uniform instead of normal
/// entries) and its LQR gain for `Q = I`, `R = I`.
fn random_state_feedback(
    n: usize,
    m: usize,
    seed: u64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let mut s = seed;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 12f64.sqrt()
    };
    let scale = 1.0 / (n as f64).sqrt();
    let a = DMatrix::from_fn(n, n, |i, j| rnd() * scale - if i == j { 0.5 } else { 0.0 });
    let b = DMatrix::from_fn(n, m, |_, _| rnd());
    let k = crate::solve_care(
        &a,
        &b,
        &DMatrix::identity(n, n),
        &DMatrix::identity(m, m),
        None,
    )
    .unwrap()
    .k;
    (a, b, k)
}

fn input_loop(a: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>, i: usize) -> LoopSystem {
    let n = a.nrows();
    let (bi, ki) = (b.column(i).into_owned(), k.row(i).into_owned());
    LoopSystem::new(
        a - b * k + &bi * &ki,
        DMatrix::from_column_slice(n, 1, bi.as_slice()),
        DMatrix::from_row_slice(1, n, ki.transpose().as_slice()),
        DMatrix::zeros(1, 1),
        None,
    )
    .unwrap()
}

/// Each input loop's margins by the per-loop path
/// (`loop_margins_with_closed_loop` on the loop's own realization, the
/// closed-loop poles computed once), channel numbered as the input.
fn per_loop_margins(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    opts: &MarginOptions,
) -> Vec<LoopMargins> {
    let poles = input_loop(a, b, k, 0).check_closed_loop_stable().unwrap();
    (0..b.ncols())
        .map(|i| {
            let mut l = loop_margins_with_closed_loop(&input_loop(a, b, k, i), opts, &poles)
                .unwrap()
                .loops
                .remove(0);
            l.channel = i;
            l
        })
        .collect()
}

/// `T_i/(1 − T_i)` from the shared Schur form against `L_i` from a dense
/// complex LU of `sI − A_i` (an independent formulation): within
/// `10⁻¹³ |1 + L_i|` relative, the rounding of `T_i` amplified by the
/// cancellation in `1 − T_i` (module docs of `input_loops`), and the points
/// it declines are exactly those beyond the amplification limit.
#[test]
fn shared_schur_loops_match_a_dense_solve_of_each_loop() {
    for (n, m, seed) in [(40, 3, 11), (64, 5, 12)] {
        let (a, b, k) = random_state_feedback(n, m, seed);
        let shared = input_loops::SharedSchur::new(&(&a - &b * &k), &b, &k).unwrap();
        let cx = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
        for i in 0..m {
            let li = input_loop(&a, &b, &k, i);
            for w in [0.0, 1e-3, 0.05, 0.4, 1.0, 2.7, 13.0, 150.0, 1e4] {
                let jw =
                    DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, w) - cx(li.a());
                let want = (cx(li.c()) * jw.lu().solve(&cx(li.b())).unwrap())[(0, 0)];
                let amp = (Complex::new(1.0, 0.0) + want).norm();
                match shared.loop_value(i, w) {
                    Some(got) => {
                        let err = (got - want).norm() / want.norm();
                        assert!(err <= 1e-13 * amp.max(1.0), "n {n} loop {i} ω {w}: {err:e}");
                    }
                    None => assert!(amp > 0.9 * AMPLIFICATION_LIMIT, "n {n} loop {i} ω {w}"),
                }
            }
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { (a - b).abs() / b.abs() }
}

fn close_opt(a: Option<f64>, b: Option<f64>, tol: f64) -> bool {
    match (a, b) {
        (Some(x), Some(y)) => rel(x, y) <= tol,
        (None, None) => true,
        _ => false,
    }
}

/// The margins from the shared Schur form against the per-loop path
/// (`loop_margins_with_closed_loop` on each loop's own realization): the same
/// crossings, every margin and frequency within 10⁻⁹ relative.
#[test]
fn shared_schur_margins_match_the_per_loop_path() {
    for (n, m, seed) in [(40, 3, 21), (48, 4, 22), (72, 6, 23)] {
        assert!(n >= SHARED_SCHUR_STATES);
        let (a, b, k) = random_state_feedback(n, m, seed);
        let opts = MarginOptions::default();
        let got = state_feedback_margins(&a, &b, &k, &opts).unwrap();
        for (i, (g, want)) in got
            .iter()
            .zip(per_loop_margins(&a, &b, &k, &opts))
            .enumerate()
        {
            let (gc, wc) = (&g.classical, &want.classical);
            let tol = 1e-9;
            let what = format!("n {n} loop {i}: {gc:?} vs {wc:?}");
            assert_eq!(g.channel, i);
            assert_eq!(gc.phase_crossings.len(), wc.phase_crossings.len(), "{what}");
            assert_eq!(gc.gain_crossings.len(), wc.gain_crossings.len(), "{what}");
            for (x, y) in gc
                .phase_crossings
                .iter()
                .chain(&gc.gain_crossings)
                .zip(wc.phase_crossings.iter().chain(&wc.gain_crossings))
            {
                assert!(
                    rel(x.frequency, y.frequency) <= tol
                        || (x.frequency - y.frequency).abs() <= 1e-12,
                    "{what}"
                );
                assert!(rel(x.margin, y.margin) <= tol, "{what}");
            }
            for (x, y) in [
                (gc.gain_margin_lower, wc.gain_margin_lower),
                (gc.gain_margin_upper, wc.gain_margin_upper),
                (gc.phase_margin_deg, wc.phase_margin_deg),
                (gc.phase_margin_frequency, wc.phase_margin_frequency),
                (gc.delay_margin_s, wc.delay_margin_s),
            ] {
                assert!(close_opt(x, y, tol), "{what}");
            }
            assert!(rel(g.disk.peak, want.disk.peak) <= tol, "{what}");
        }
    }
}

/// The input loops run in parallel: on one thread and on four, both
/// paths (below and above `SHARED_SCHUR_STATES` states) give the same
/// margins to the last digit, in input order.
#[test]
fn state_feedback_margins_do_not_depend_on_the_threads() {
    for (n, m, seed) in [(12, 4, 31), (48, 4, 22)] {
        let (a, b, k) = random_state_feedback(n, m, seed);
        let opts = MarginOptions::default();
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool.install(|| state_feedback_margins(&a, &b, &k, &opts).unwrap());
            format!("{got:?}")
        };
        let one = on(1);
        assert!(one.contains("channel: 3"), "{one}");
        assert_eq!(one, on(4), "n {n}");
    }
}

/// Below `SHARED_SCHUR_STATES` states `state_feedback_margins` is the
/// per-loop path itself: the same bits.
#[test]
fn small_state_feedback_margins_are_the_per_loop_path() {
    let (a, b, k) = random_state_feedback(12, 4, 31);
    let opts = MarginOptions::default();
    let got = state_feedback_margins(&a, &b, &k, &opts).unwrap();
    assert_eq!(got, per_loop_margins(&a, &b, &k, &opts));
}

#[test]
fn state_feedback_margins_name_bad_input() {
    let (a, b, k) = random_state_feedback(4, 2, 41);
    let opts = MarginOptions::default();
    let err = state_feedback_margins(&a, &b, &k.transpose(), &opts).unwrap_err();
    assert!(err.to_string().contains('K'), "{err}");
    let mut bad = a.clone();
    bad[(1, 2)] = f64::NAN;
    let err = state_feedback_margins(&bad, &b, &k, &opts).unwrap_err();
    assert!(err.to_string().contains('A'), "{err}");
    let err = state_feedback_margins(&a, &b, &(-&k), &opts).unwrap_err();
    assert!(
        matches!(err, MarginError::UnstableClosedLoop { .. }),
        "{err}"
    );
}

/// From the shared-Schur size on, the closed-loop poles come from the
/// shared Schur form: the bits of `eigenvalues(A − B K)`, and an unstable
/// closed loop is refused as on the per-loop path.
#[test]
fn shared_schur_closed_loop_poles_and_instability() {
    let (a, b, k) = random_state_feedback(input_loops::SHARED_SCHUR_STATES + 8, 3, 42);
    let acl = &a - &b * &k;
    let shared = input_loops::SharedSchur::new(&acl, &b, &k).unwrap();
    let key = |z: &Complex<f64>| (z.re.to_bits(), z.im.to_bits());
    let mut got: Vec<_> = shared.eigenvalues().iter().map(key).collect();
    let mut want: Vec<_> = crate::eigenvalues(acl).unwrap().iter().map(key).collect();
    got.sort_unstable();
    want.sort_unstable();
    assert_eq!(got, want);
    let err = state_feedback_margins(&a, &b, &(-&k), &MarginOptions::default()).unwrap_err();
    assert!(
        matches!(err, MarginError::UnstableClosedLoop { .. }),
        "{err}"
    );
}
