#![allow(missing_docs)] // criterion's macros generate the undocumented `main` and group functions
//! Ellipsoid pair from a 6 × 6 Jacobian and the alignment index.
//!
//! `cargo bench -p manipulability`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use manipulability::{alignment_index, Convention, EllipsoidPair, Matrix6xX};

fn bench(c: &mut Criterion) {
    let j = Matrix6xX::from_fn(6, |r, k| ((r * 7 + k * 3) as f64 * 0.37).sin());
    c.bench_function("ellipsoid_pair_6x6", |b| {
        b.iter(|| EllipsoidPair::from_jacobian(black_box(&j), Convention::Thesis));
    });
    let p = EllipsoidPair::from_jacobian(&j, Convention::Thesis);
    let (v, f) = (p.velocity.normalised(), p.force.normalised());
    c.bench_function("alignment_index", |b| {
        b.iter(|| alignment_index(black_box(&v), black_box(&f)));
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
