#![allow(missing_docs)] // criterion's macros generate the undocumented `main` and group functions
//! The whole default scenario (human IK, both planes, both indices, refinement), on one thread
//! and on every core, with the `seeded`, `best` and `nearest` policies.
//!
//! `cargo bench -p optimiser --bench layout`. Targets on a 2-core machine: `seeded` ≤ 100 ms,
//! `best` ≤ 20 ms, `nearest` ≤ 15 ms (2 threads), ≥ 1.7× faster on 2 threads than on 1.

use criterion::{criterion_group, criterion_main, Criterion};
use optimiser::layout::optimise;
use optimiser::layout::scenario::Scenario;
use optimiser::station::IkPolicy;

fn whole_scenario(policy: IkPolicy) {
    let mut sc = Scenario::thesis();
    sc.station.ik_policy = policy;
    let station = sc.station().unwrap();
    let problem = sc.problem(&station);
    optimise(&problem).unwrap();
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("default_scenario");
    g.sample_size(10);
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    for (policy, name) in [
        (IkPolicy::Seeded, "seeded"),
        (IkPolicy::Best, "best"),
        (IkPolicy::Nearest, "nearest"),
    ] {
        for threads in [1, cores] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            g.bench_function(format!("{name}/{threads}_threads"), |b| {
                b.iter(|| pool.install(|| whole_scenario(policy)));
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
