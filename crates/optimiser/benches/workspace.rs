#![allow(missing_docs)] // criterion's macros generate the undocumented `main` and group functions
//! A 5 cm Yoshikawa map of the Panda's reachable box (CAD&A 2023's flange orientation), with the
//! `seed` redundancy resolution, on every core.
//!
//! `cargo bench -p optimiser --bench workspace`. Target: under 2 s on 2 cores.

use criterion::{criterion_group, criterion_main, Criterion};
use kinematics::preset;
use optimiser::workspace::{build_map, MapSpec};

fn bench(c: &mut Criterion) {
    let panda = preset::load("panda").unwrap();
    let spec = MapSpec::panda_5cm();
    let mut g = c.benchmark_group("workspace_map");
    g.sample_size(10);
    g.bench_function("panda_5cm_seed", |b| {
        b.iter(|| build_map(&panda, &spec).unwrap());
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
