#![allow(missing_docs)] // criterion's macros generate the undocumented `main` and group functions
//! FK, Jacobian, closed-form IK (all branches), numerical IK, and the dynamics (RNEA, gravity
//! torques, mass matrix) on `ur5e` and `panda`.
//!
//! `cargo bench -p kinematics`. Targets on a 2-core machine: FK ≤ 100 ns, Jacobian ≤ 250 ns,
//! all-branch closed-form IK ≤ 1.5 µs, numerical IK ≤ 25 µs median; RNEA and g(q) at ≤ 0.6×
//! Pinocchio's time measured in the same session (README, "Performance").

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use kinematics::dynamics::{Wrench, GRAVITY};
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

    // Dynamics at a state with every joint moving, into preallocated outputs.
    let qd_ur = [0.5, -0.4, 0.3, 0.8, -0.6, 0.2];
    let qdd_ur = [1.0, -0.7, 0.4, 0.9, 0.3, -0.5];
    let qd_panda = [0.5, -0.4, 0.3, 0.8, -0.6, 0.2, 0.7];
    let qdd_panda = [1.0, -0.7, 0.4, 0.9, 0.3, -0.5, 0.6];
    let (mut tau6, mut tau7) = ([0.0; 6], [0.0; 7]);
    let mut g = c.benchmark_group("rnea");
    g.bench_function("ur5e", |b| {
        b.iter(|| {
            ur5e.inverse_dynamics_into(
                black_box(&q_ur),
                &qd_ur,
                &qdd_ur,
                &GRAVITY,
                &Wrench::ZERO,
                &mut tau6,
            )
            .unwrap();
            tau6[0]
        });
    });
    g.bench_function("panda", |b| {
        b.iter(|| {
            panda
                .inverse_dynamics_into(
                    black_box(&q_panda),
                    &qd_panda,
                    &qdd_panda,
                    &GRAVITY,
                    &Wrench::ZERO,
                    &mut tau7,
                )
                .unwrap();
            tau7[0]
        });
    });
    g.finish();

    let mut g = c.benchmark_group("gravity");
    g.bench_function("ur5e", |b| {
        b.iter(|| {
            ur5e.gravity_torques_into(black_box(&q_ur), &GRAVITY, &mut tau6)
                .unwrap();
            tau6[0]
        });
    });
    g.bench_function("panda", |b| {
        b.iter(|| {
            panda
                .gravity_torques_into(black_box(&q_panda), &GRAVITY, &mut tau7)
                .unwrap();
            tau7[0]
        });
    });
    g.finish();

    let mut g = c.benchmark_group("mass_matrix");
    let (mut m6, mut m7) = (
        nalgebra::DMatrix::zeros(6, 6),
        nalgebra::DMatrix::zeros(7, 7),
    );
    g.bench_function("ur5e", |b| {
        b.iter(|| {
            ur5e.mass_matrix_into(black_box(&q_ur), &mut m6).unwrap();
            m6[(0, 0)]
        });
    });
    g.bench_function("panda", |b| {
        b.iter(|| {
            panda
                .mass_matrix_into(black_box(&q_panda), &mut m7)
                .unwrap();
            m7[(0, 0)]
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
