#![allow(missing_docs)] // criterion's macros generate the undocumented `main` and group functions
//! The collision check's cost (docs/collisions.md "Speed").
//!
//! `cargo bench -p optimiser --bench collision`:
//! * `capsule_capsule` — one exact capsule–capsule distance (target ≤ 100 ns);
//! * `clinic/off` and `clinic/check` — the whole clinic scenario (data/scenarios/clinic-h170.toml)
//!   with `collision = "off"` and `"check"`, on every core (target: check ≤ 2× off);
//! * `pose_check` — one pose's check (robot solids against the patient and the furniture).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use kinematics::geometry::{Point3, Shape, Solid};
use kinematics::{Pose, Vector3};
use optimiser::collision::Collider;
use optimiser::layout::optimise;
use optimiser::layout::scenario::{CheckMode, Scenario};

const CLINIC: &str = include_str!("../data/scenarios/clinic-h170.toml");

fn clinic(mode: CheckMode) -> Scenario {
    let mut s = Scenario::from_toml_str(CLINIC, "clinic-h170.toml").unwrap();
    s.station.collision = mode;
    s
}

fn bench(c: &mut Criterion) {
    let capsule = |a: [f64; 3], b: [f64; 3], r: f64| {
        Collider::new(
            &Solid::new(
                "c",
                Pose::identity(),
                Shape::Capsule {
                    a: Point3::from(a),
                    b: Point3::from(b),
                    radius: r,
                },
            )
            .unwrap(),
        )
        .unwrap()
        .placed(&Pose::identity())
    };
    let c1 = capsule([-0.3, 0.1, 0.0], [0.4, -0.2, 0.1], 0.06);
    let c2 = capsule([0.1, -0.5, 0.4], [0.0, 0.6, 0.3], 0.04);
    c.bench_function("capsule_capsule", |b| {
        b.iter(|| black_box(&c1).distance(black_box(&c2)));
    });

    let scenario = clinic(CheckMode::Check);
    let station = scenario.station().unwrap();
    let base = Vector3::new(-0.1, 1.03, -0.24);
    c.bench_function("station_evaluate_clinic_check", |b| {
        b.iter(|| station.scores(black_box(&base)).unwrap());
    });
    let off = clinic(CheckMode::Off).station().unwrap();
    c.bench_function("station_evaluate_clinic_off", |b| {
        b.iter(|| off.scores(black_box(&base)).unwrap());
    });

    let mut g = c.benchmark_group("clinic");
    g.sample_size(10);
    for (mode, name) in [(CheckMode::Off, "off"), (CheckMode::Check, "check")] {
        let s = clinic(mode);
        g.bench_function(name, |b| {
            b.iter(|| {
                let station = s.station().unwrap();
                optimise(&s.problem(&station)).unwrap()
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
