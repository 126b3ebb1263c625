#![allow(missing_docs)] // criterion's macros generate the undocumented `main` and group functions
//! FK, Jacobian, closed-form IK (all branches) and numerical IK on `ur5e` and `panda`.
//!
//! `cargo bench -p kinematics`. Targets on a 2-core machine: FK ≤ 100 ns, Jacobian ≤ 250 ns,
//! all-branch closed-form IK ≤ 1.5 µs, numerical IK ≤ 25 µs median.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use kinematics::ik::{self, ur::UrSolver, IkOptions};
use kinematics::{preset, Matrix6xX};

fn bench(c: &mut Criterion) {
    let ur5e = preset::load("ur5e").unwrap();
    let panda = preset::load("panda").unwrap();
    let q_ur = [0.3, -1.2, 1.4, -0.9, 1.1, 0.4];
    let q_panda = [0.2, -0.4, 0.3, -2.0, 0.1, 1.8, 0.5];

    let mut g = c.benchmark_group("fk");
    g.bench_function("ur5e", |b| b.iter(|| ur5e.fk(black_box(&q_ur)).unwrap()));
    g.bench_function("panda", |b| {
        b.iter(|| panda.fk(black_box(&q_panda)).unwrap());
    });
    g.finish();

    let mut g = c.benchmark_group("jacobian");
    let mut j6 = Matrix6xX::zeros(6);
    let mut j7 = Matrix6xX::zeros(7);
    g.bench_function("ur5e", |b| {
        b.iter(|| ur5e.jacobian_into(black_box(&q_ur), &mut j6).unwrap());
    });
    g.bench_function("panda", |b| {
        b.iter(|| panda.jacobian_into(black_box(&q_panda), &mut j7).unwrap());
    });
    g.finish();

    let solver = UrSolver::new(&ur5e).unwrap();
    let target_ur = ur5e.fk(&q_ur).unwrap();
    c.bench_function("closed_form_ik_all_branches/ur5e", |b| {
        b.iter(|| solver.solve(black_box(&target_ur)));
    });

    // Numerical IK: the target of a known configuration, from a seed 0.3 rad away per joint.
    let opts = IkOptions::default().with_tolerances(1e-6, 1e-6);
    let seed_ur: Vec<f64> = q_ur.iter().map(|v| v + 0.3).collect();
    let target_panda = panda.fk(&q_panda).unwrap();
    let seed_panda: Vec<f64> = q_panda.iter().map(|v| v - 0.3).collect();
    let mut g = c.benchmark_group("numerical_ik");
    g.bench_function("ur5e", |b| {
        b.iter(|| ik::solve(&ur5e, black_box(&target_ur), &seed_ur, &opts).unwrap());
    });
    g.bench_function("panda", |b| {
        b.iter(|| ik::solve(&panda, black_box(&target_panda), &seed_panda, &opts).unwrap());
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
