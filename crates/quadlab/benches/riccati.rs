//! Benchmarks of the Riccati and Lyapunov solvers.
//!
//! `cargo bench -p quadlab --bench riccati -- --warm-up-time 1 --measurement-time 3`
//! (`-- dense_random` for the large dense systems alone)

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use quadlab::analysis::stability::sampled_data_check;
use quadlab::controllers::lqr::LqrOptions;
use quadlab::linalg::{solve_care, solve_continuous_lyapunov, solve_dare, zoh_discretize};
use quadlab::model::{QuadParams, hover_linearization};

/// The paper's 12-state hover model with the weights `quadlab lqr --preset
/// paper` uses (eqs. 25–26, Q in the paper's A-matrix order), built by the
/// library itself.
fn paper_model() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let lin = hover_linearization(&QuadParams::default(), 0.0);
    let opts = LqrOptions::default();
    (
        DMatrix::from_column_slice(12, 12, lin.a.as_slice()),
        DMatrix::from_column_slice(12, 4, lin.b.as_slice()),
        DMatrix::from_column_slice(12, 12, opts.q_matrix().as_slice()),
        DMatrix::from_column_slice(4, 4, opts.r_matrix().as_slice()),
    )
}

/// Deterministic pseudo-random matrix with entries in [-1, 1).
fn random(seed: u64, r: usize, c: usize) -> DMatrix<f64> {
    let mut s = seed;
    DMatrix::from_fn(r, c, |_, _| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    })
}

fn benches(c: &mut Criterion) {
    let (a, b, q, r) = paper_model();
    let sol = solve_care(&a, &b, &q, &r, None).expect("paper CARE");
    println!(
        "paper CARE: relative residual {:.2e}, {} iterations, {} blocks",
        sol.residual, sol.iterations, sol.blocks
    );
    c.bench_function("care_paper_12", |bn| {
        bn.iter(|| solve_care(black_box(&a), black_box(&b), &q, &r, None).expect("care"))
    });

    // A coupled system of the paper model's size: dense random 12 states,
    // 4 inputs (no structural decomposition possible).
    let a12 = random(5, 12, 12) * 2.0;
    let b12 = random(6, 12, 4);
    let c12 = random(7, 12, 12);
    let q12 = &c12 * c12.transpose();
    let r12 = DMatrix::identity(4, 4);
    let sol = solve_care(&a12, &b12, &q12, &r12, None).expect("dense CARE");
    println!(
        "dense random CARE n=12, m=4: relative residual {:.2e}, {} iterations, {} blocks",
        sol.residual, sol.iterations, sol.blocks
    );
    c.bench_function("care_dense_random_12", |bn| {
        bn.iter(|| solve_care(black_box(&a12), black_box(&b12), &q12, &r12, None).expect("care"))
    });

    let (ad, bd) = zoh_discretize(&a, &b, 1e-3).expect("zoh");
    let sol = solve_dare(&ad, &bd, &q, &r, None).expect("paper DARE");
    println!(
        "paper DARE (ZOH 1 ms): relative residual {:.2e}, {} iterations, {} blocks",
        sol.residual, sol.iterations, sol.blocks
    );
    c.bench_function("dare_paper_12_zoh_1ms", |bn| {
        bn.iter(|| solve_dare(black_box(&ad), black_box(&bd), &q, &r, None).expect("dare"))
    });

    let n = 20;
    let a20 = random(1, n, n) * 2.0;
    let b20 = random(2, n, 3);
    let c20 = random(3, n, n);
    let q20 = &c20 * c20.transpose();
    let r20 = DMatrix::identity(3, 3);
    let sol = solve_care(&a20, &b20, &q20, &r20, None).expect("random CARE");
    println!(
        "random CARE n=20: relative residual {:.2e}, {} iterations",
        sol.residual, sol.iterations
    );
    c.bench_function("care_random_20", |bn| {
        bn.iter(|| solve_care(black_box(&a20), black_box(&b20), &q20, &r20, None).expect("care"))
    });

    // The same random system sampled with a zero-order hold at 50 ms.
    let (a20d, b20d) = zoh_discretize(&a20, &b20, 0.05).expect("zoh");
    let sol = solve_dare(&a20d, &b20d, &q20, &r20, None).expect("random DARE");
    println!(
        "random DARE n=20 (ZOH 50 ms): relative residual {:.2e}, {} iterations",
        sol.residual, sol.iterations
    );
    c.bench_function("dare_random_20_zoh_50ms", |bn| {
        bn.iter(|| solve_dare(black_box(&a20d), black_box(&b20d), &q20, &r20, None).expect("dare"))
    });

    // Lyapunov with the paper's closed-loop matrix (12 states).
    let sol = solve_care(&a, &b, &q, &r, None).expect("paper CARE");
    let acl = &a - &b * &sol.k;
    c.bench_function("lyapunov_paper_closed_loop_12", |bn| {
        bn.iter(|| solve_continuous_lyapunov(black_box(&acl), black_box(&q)).expect("lyap"))
    });
    let s20 = random(4, n, n) - DMatrix::identity(n, n) * (n as f64);
    c.bench_function("lyapunov_random_20", |bn| {
        bn.iter(|| solve_continuous_lyapunov(black_box(&s20), black_box(&q20)).expect("lyap"))
    });
}

/// Dense random systems of issue 15's target 4, built like those of
/// `bench/compare.py --dense` (`A` random scaled by `√(3/n)` — unit
/// variance per row sum, eigenvalues over the unit disk — minus `I/2`,
/// `Q = I`, `R = I`; another generator, so other numbers): the CARE at 96
/// states with 4 inputs and at 300 states with 30, and the sampled-data
/// check (ZOH spectral radius at 1 ms and the stable-period scan) of the
/// 96-state design.
fn large(c: &mut Criterion) {
    let system = |n: usize, m: usize| {
        let scale = (3.0 / n as f64).sqrt();
        (
            random(1, n, n) * scale - DMatrix::identity(n, n) * 0.5,
            random(2, n, m),
            DMatrix::identity(n, n),
            DMatrix::identity(m, m),
        )
    };
    for (n, m) in [(96, 4), (300, 30)] {
        let (a, b, q, r) = system(n, m);
        let sol = solve_care(&a, &b, &q, &r, None).expect("dense CARE");
        println!(
            "dense random CARE n={n}, m={m}: relative residual {:.2e}, {} iterations",
            sol.residual, sol.iterations
        );
        c.bench_function(&format!("care_dense_random_{n}_{m}"), |bn| {
            bn.iter(|| solve_care(black_box(&a), black_box(&b), &q, &r, None).expect("care"))
        });
        if n == 96 {
            c.bench_function("sampled_data_check_dense_random_96_4", |bn| {
                bn.iter(|| {
                    sampled_data_check(black_box(&a), black_box(&b), &sol.k, 1e-3).expect("check")
                })
            });
        }
    }
}

criterion_group! {
    name = riccati;
    config = Criterion::default().without_plots();
    targets = benches
}
criterion_group! {
    name = large_systems;
    config = Criterion::default().without_plots().sample_size(10);
    targets = large
}
criterion_main!(riccati, large_systems);
