#![allow(missing_docs)] // criterion's macros generate the undocumented `main` and group functions
//! Simulation steps per second (without logging and with MCAP logging into memory) and report
//! throughput (messages read per second).
//!
//! `cargo bench -p exercise`. Targets: ≥ 5 M steps/s without logging, ≥ 500 k logged steps/s,
//! ≥ 200 k logged steps/s with the 3-D scene, ≥ 1 M messages/s read, on one core.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use exercise::log::{read_session, LogOptions, McapSink};
use exercise::report::session_metrics;
use exercise::scene::{SceneSink, SessionScene};
use exercise::session::{simulate, NullSink};
use exercise::subject::SubjectParams;
use exercise::ExerciseConfig;
use std::io::Cursor;

fn bench(c: &mut Criterion) {
    let cfg = ExerciseConfig::default();
    let subject = SubjectParams::patient();
    let steps = simulate(&cfg, &subject, 1, &mut NullSink).unwrap().steps;
    let mut g = c.benchmark_group("session");
    g.throughput(Throughput::Elements(steps));
    g.bench_function("simulate_no_logging_steps", |b| {
        b.iter(|| simulate(&cfg, &subject, 1, &mut NullSink).unwrap());
    });
    g.bench_function("simulate_mcap_logged_steps", |b| {
        b.iter(|| {
            let mut sink = McapSink::new(
                Cursor::new(Vec::with_capacity(4 << 20)),
                LogOptions::default(),
            )
            .unwrap();
            simulate(&cfg, &subject, 1, &mut sink).unwrap();
            sink.finish().unwrap()
        });
    });
    g.bench_function("simulate_mcap_logged_on_writer_thread_steps", |b| {
        b.iter(|| {
            let mut sink = McapSink::on_writer_thread(
                Cursor::new(Vec::with_capacity(4 << 20)),
                LogOptions::default(),
            )
            .unwrap();
            simulate(&cfg, &subject, 1, &mut sink).unwrap();
            sink.finish().unwrap()
        });
    });
    g.bench_function("simulate_mcap_uncompressed_logged_steps", |b| {
        b.iter(|| {
            let mut sink = McapSink::new(
                Cursor::new(Vec::with_capacity(4 << 20)),
                LogOptions::default().with_compression(exercise::log::LogCompression::None),
            )
            .unwrap();
            simulate(&cfg, &subject, 1, &mut sink).unwrap();
            sink.finish().unwrap()
        });
    });
    // With the 3-D scene (UR5e joints by closed-form IK at 50 Hz on /tf, /scene, /robot/joints).
    let robot = kinematics::preset::load("ur5e").unwrap();
    g.bench_function("simulate_mcap_logged_with_scene_steps", |b| {
        b.iter(|| {
            let sink = McapSink::new(
                Cursor::new(Vec::with_capacity(4 << 20)),
                LogOptions::default(),
            )
            .unwrap();
            let mut sink = SceneSink::new(sink, SessionScene::new(robot.clone())).unwrap();
            simulate(&cfg, &subject, 1, &mut sink).unwrap();
            sink.finish().unwrap()
        });
    });
    g.finish();
    let mut sink = McapSink::new(Cursor::new(Vec::new()), LogOptions::default()).unwrap();
    simulate(&cfg, &subject, 1, &mut sink).unwrap();
    let bytes = sink.finish().unwrap().into_inner();
    let messages = read_session(&bytes, "bench").unwrap().messages as u64;
    let mut g = c.benchmark_group("report");
    g.throughput(Throughput::Elements(messages));
    g.bench_function("read_and_measure_messages", |b| {
        b.iter(|| session_metrics(&read_session(&bytes, "bench").unwrap()));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
