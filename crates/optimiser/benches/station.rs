#![allow(missing_docs)] // criterion's macros generate the undocumented `main` and group functions
//! One base evaluation (18 poses, both indices) per IK policy.
//!
//! `cargo bench -p optimiser --bench station`. Targets on a 2-core machine: ≤ 25 µs with the
//! closed-form policies, ≤ 250 µs with `seeded`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use kinematics::human::{HumanArm, Side};
use kinematics::{preset, Vector3};
use optimiser::station::{HumanIkMethod, IkPolicy, Station, StationOptions};

fn bench(c: &mut Criterion) {
    let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
    let robot = preset::load("ur5e-thesis").unwrap();
    let base = Vector3::new(-0.2, 1.1, 0.0);
    let mut g = c.benchmark_group("station_scores");
    for policy in [
        IkPolicy::Seeded,
        IkPolicy::Nearest,
        IkPolicy::Best,
        IkPolicy::Limits,
    ] {
        let st = Station::new(
            &arm,
            robot.clone(),
            StationOptions::default().with_policy(policy),
        )
        .unwrap();
        g.bench_function(policy.as_str(), |b| {
            b.iter(|| st.scores(black_box(&base)).unwrap());
        });
    }
    g.finish();
    // The patient's IK for the 18 poses, by method (a station with the `best` policy, so the
    // robot side costs nothing).
    for method in [HumanIkMethod::Reach, HumanIkMethod::Thesis] {
        c.bench_function(&format!("human_ik_cloud_h170_{}", method.as_str()), |b| {
            b.iter(|| {
                Station::new(
                    &arm,
                    robot.clone(),
                    StationOptions {
                        human_ik: method,
                        ..StationOptions::default().with_policy(IkPolicy::Best)
                    },
                )
                .unwrap()
            });
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
