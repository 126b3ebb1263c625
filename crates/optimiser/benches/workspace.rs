//! A 5 cm Yoshikawa map of the Panda's reachable box (seed 001's flange orientation), with the
//! `seed` redundancy resolution, on every core.
//!
//! `cargo bench -p optimiser --bench workspace`. Target: under 2 s on 2 cores.

use criterion::{criterion_group, criterion_main, Criterion};
use kinematics::{preset, Matrix3, Rotation3};
use optimiser::workspace::{build_map, MapIndex, MapSpec, Redundancy};

fn bench(c: &mut Criterion) {
    let panda = preset::load("panda").unwrap();
    let spec = MapSpec {
        x: (-0.9, 0.9),
        y: (-0.9, 0.9),
        z: (-0.4, 1.2),
        step: 0.05,
        rotation: Rotation3::from_matrix_unchecked(Matrix3::new(
            0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0,
        )),
        index: MapIndex::Yoshikawa,
        redundancy: Redundancy::Seed,
    };
    let mut g = c.benchmark_group("workspace_map");
    g.sample_size(10);
    g.bench_function("panda_5cm_seed", |b| {
        b.iter(|| build_map(&panda, &spec).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
