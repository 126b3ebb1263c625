//! Sessions, logs and reports.

use exercise::law::Line;
use exercise::log::{read_session, LogOptions, McapSink};
use exercise::report::session_metrics;
use exercise::rtde;
use exercise::session::{simulate, Collect};
use exercise::subject::SubjectParams;
use exercise::{ExerciseConfig, Mode, Phase};
use std::io::Cursor;

fn log_bytes(cfg: &ExerciseConfig, subject: &SubjectParams, seed: u64) -> Vec<u8> {
    let mut sink = McapSink::new(Cursor::new(Vec::new()), LogOptions::default()).unwrap();
    simulate(cfg, subject, seed, &mut sink).unwrap();
    sink.finish().unwrap().into_inner()
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let cfg = ExerciseConfig::default();
    let a = log_bytes(&cfg, &SubjectParams::patient(), 7);
    let b = log_bytes(&cfg, &SubjectParams::patient(), 7);
    let c = log_bytes(&cfg, &SubjectParams::patient(), 8);
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn phases_follow_the_published_sequence() {
    let cfg = ExerciseConfig {
        repetitions: 3,
        ..Default::default()
    };
    let mut c = Collect::default();
    let out = simulate(&cfg, &SubjectParams::control(), 1, &mut c).unwrap();
    assert_eq!(out.repetitions.len(), 3);
    assert!(
        out.repetitions
            .iter()
            .all(|r| r.completed && r.duration_s > 0.5 && r.duration_s < 30.0),
        "{out:?}"
    );
    let seq: Vec<(Phase, Phase, u32)> = c.events.iter().map(|e| (e.1, e.2, e.3)).collect();
    // Events are transitions only: the session starts in HOLD without one.
    let mut expected = Vec::new();
    for r in 1..=3 {
        expected.push((Phase::Hold, Phase::Guided, r));
        expected.push((Phase::Guided, Phase::Return, r));
        expected.push(if r < 3 {
            (Phase::Return, Phase::Hold, r + 1)
        } else {
            (Phase::Return, Phase::Done, 3)
        });
    }
    assert_eq!(seq, expected);
    // HOLD keeps the handle at P_i; the exercise starts only once |F_p| > F_t.
    let first_guided = c
        .samples
        .iter()
        .position(|s| s.phase == Phase::Guided)
        .unwrap();
    assert!(c.samples[..first_guided]
        .iter()
        .all(|s| (s.position - cfg.start()).norm() < 1e-12));
    assert!(c.samples[first_guided - 1].f_patient.norm() > SubjectParams::control().threshold_n);
    // The tip's geometry relative to r is logged in every phase (at P_i: on r, d = |P_f − P_i|).
    let length = (cfg.target() - cfg.start()).norm();
    assert!(c.samples[..first_guided]
        .iter()
        .all(|s| s.law.dist < 1e-12 && (s.law.d - length).abs() < 1e-12 && s.law.k == 0.0));
    // Every repetition ends within the arrival tolerance of P_f; the robot force never exceeds 50 N.
    assert!(c
        .samples
        .iter()
        .filter(|s| s.phase == Phase::Guided)
        .all(|s| s.f_robot.norm() <= 50.0 + 1e-9));
    assert_eq!(c.samples.last().unwrap().phase, Phase::Done);
}

/// The protocol's setup phase: the robot holds the handle at P_i for the relaxed seconds and
/// the push, the subject's largest force there is its strength (the cap, reached within the
/// push's first second), the arm rests in the relaxed part, and the repetitions follow.
#[test]
fn setup_phase_measures_the_maximum_push_before_the_first_repetition() {
    let cfg = ExerciseConfig {
        repetitions: 1,
        setup_relaxed_s: 5.0,
        setup_push_s: 3.0,
        ..Default::default()
    };
    let subject = SubjectParams::patient();
    let mut c = Collect::default();
    simulate(&cfg, &subject, 4, &mut c).unwrap();
    assert_eq!((c.events[0].1, c.events[0].2), (Phase::Setup, Phase::Hold));
    assert!((c.events[0].0 - 8.0).abs() < 1e-9, "{:?}", c.events[0]);
    let setup: Vec<_> = c
        .samples
        .iter()
        .filter(|s| s.phase == Phase::Setup)
        .collect();
    assert_eq!(setup.len(), 4000, "8 s at 500 Hz");
    assert!(setup
        .iter()
        .all(|s| (s.position - cfg.start()).norm() < 1e-12));
    let relaxed_max = setup[..2500]
        .iter()
        .map(|s| s.f_patient.norm())
        .fold(0.0, f64::max);
    let push_max = setup.iter().map(|s| s.f_patient.norm()).fold(0.0, f64::max);
    assert!(relaxed_max < 0.5 * subject.strength_n, "{relaxed_max}");
    assert!(
        push_max <= subject.strength_n + 1e-9 && push_max > 0.95 * subject.strength_n,
        "{push_max} vs {}",
        subject.strength_n
    );
    // The report reads it back from the log.
    let bytes = log_bytes(&cfg, &subject, 4);
    let m = session_metrics(&read_session(&bytes, "log").unwrap());
    assert!((m.setup_max_force_n.unwrap() - push_max).abs() < 1e-9);
    assert_eq!(m.repetitions.len(), 1);
    // Without a setup, the report says so.
    let none = session_metrics(
        &read_session(&log_bytes(&ExerciseConfig::default(), &subject, 4), "log").unwrap(),
    );
    assert_eq!(none.setup_max_force_n, None);
}

#[test]
fn report_from_the_log_equals_the_simulation_in_memory() {
    let cfg = ExerciseConfig {
        mode: Mode::Hard,
        ..Default::default()
    };
    let bytes = log_bytes(&cfg, &SubjectParams::patient(), 3);
    let log = read_session(&bytes, "mem.mcap").unwrap();
    assert_eq!(log.config, cfg);
    let m = session_metrics(&log);
    assert_eq!(m.mode, Mode::Hard);
    assert_eq!(m.repetitions.len(), 3);
    // The same numbers from the in-memory samples.
    let mut c = Collect::default();
    simulate(&cfg, &SubjectParams::patient(), 3, &mut c).unwrap();
    let line = Line::new(cfg.start(), cfg.target()).unwrap();
    let g: Vec<_> = c
        .samples
        .iter()
        .filter(|s| s.phase == Phase::Guided && s.repetition == 1)
        .collect();
    let mean_err = g.iter().map(|s| line.locate(&s.position).0).sum::<f64>() / g.len() as f64;
    let r1 = &m.repetitions[0];
    assert!(
        (r1.mean_error_m - mean_err).abs() < 1e-12,
        "{} vs {mean_err}",
        r1.mean_error_m
    );
    assert!((r1.duration_s - g.len() as f64 / cfg.rate_hz).abs() < 1e-9);
    let fmax = g
        .iter()
        .map(|s| s.f_patient.dot(&line.dir))
        .fold(f64::MIN, f64::max);
    assert!((r1.force_parallel_max_n - fmax).abs() < 1e-12);
}

#[test]
fn decimated_logs_give_the_same_durations() {
    let cfg = ExerciseConfig::default();
    let mut sink =
        McapSink::new(Cursor::new(Vec::new()), LogOptions::default().with_every(5)).unwrap();
    simulate(&cfg, &SubjectParams::control(), 2, &mut sink).unwrap();
    let bytes = sink.finish().unwrap().into_inner();
    let full = session_metrics(
        &read_session(&log_bytes(&cfg, &SubjectParams::control(), 2), "a").unwrap(),
    );
    let dec = session_metrics(&read_session(&bytes, "b").unwrap());
    for (a, b) in full.repetitions.iter().zip(&dec.repetitions) {
        assert!((a.duration_s - b.duration_s).abs() < 5.0 / 500.0 + 1e-9);
        assert!((a.mean_error_m - b.mean_error_m).abs() < 1e-3);
    }
}

#[test]
fn bad_logs_are_rejected_with_a_reason() {
    let cfg = ExerciseConfig::default();
    let bytes = log_bytes(&cfg, &SubjectParams::control(), 1);
    let e = read_session(&bytes[..bytes.len() / 2], "cut.mcap")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("cut.mcap:") && e.contains("truncated"), "{e}");
    let e = read_session(b"not an mcap file at all", "x.mcap")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("x.mcap:") && e.contains("MCAP"), "{e}");
    // A valid MCAP without the exercise channels.
    let mut w = mcap::Writer::new(Cursor::new(Vec::new())).unwrap();
    let ch = w
        .add_channel(0, "/other", "json", &Default::default())
        .unwrap();
    w.write_to_known_channel(
        &mcap::records::MessageHeader {
            channel_id: ch,
            sequence: 1,
            log_time: 0,
            publish_time: 0,
        },
        b"{}",
    )
    .unwrap();
    w.finish().unwrap();
    let other = w.into_inner().into_inner();
    let e = read_session(&other, "other.mcap").unwrap_err().to_string();
    assert!(e.contains("/exercise/config"), "{e}");
}

#[test]
fn unstable_admittance_is_rejected_before_the_first_sample() {
    // M = 0.05 kg at 500 Hz with the default damping: dt·b/M alone is 3.6, past the Jury bound.
    let light = ExerciseConfig {
        mass_kg: 0.05,
        ..Default::default()
    };
    let mut sink = Collect::default();
    let e = simulate(&light, &SubjectParams::control(), 5, &mut sink).unwrap_err();
    assert!(e.to_string().contains("mass_kg"), "{e}");
    assert!(sink.samples.is_empty(), "nothing simulated");
}

#[test]
fn stability_bound_matches_a_brute_force_simulation_of_the_linear_loop() {
    // Independent check of the Jury criterion used by `check_stability`: iterate the
    // semi-implicit Euler update of x'' = -(k x + b v)/M and see whether it decays.
    let decays = |k: f64, b: f64, m: f64, dt: f64| {
        let (mut x, mut v) = (1.0f64, 0.0f64);
        for _ in 0..200_000 {
            v += dt * (-(k * x) - b * v) / m;
            x += dt * v;
        }
        x.abs() < 1e-3
    };
    let dt = 1.0 / 500.0;
    for &(k, b, m) in &[
        (20_000.0, 60.0, 4.0),
        (20_000.0, 90.0, 0.2),
        (20_000.0, 90.0, 0.08),
        (1e6, 10.0, 1.0),
    ] {
        let criterion = dt * dt * k / m + 2.0 * dt * b / m;
        // Well inside the bound the loop decays; well outside it diverges.
        if criterion < 3.0 {
            assert!(decays(k, b, m, dt), "k {k} b {b} m {m}: {criterion}");
        }
        if criterion > 4.2 {
            assert!(!decays(k, b, m, dt), "k {k} b {b} m {m}: {criterion}");
        }
    }
}

#[test]
fn log_options_reject_a_zero_decimation() {
    assert!(LogOptions::default().with_every(0).validate().is_err());
    assert!(LogOptions::default().with_zstd_level(0).validate().is_err());
    assert!(McapSink::new(Cursor::new(Vec::new()), LogOptions::default().with_every(0)).is_err());
    assert_eq!(LogOptions::default().with_every(3).every, 3);
}

#[test]
fn mcap_sink_refuses_a_non_finite_sample() {
    let mut sink = McapSink::new(Cursor::new(Vec::new()), LogOptions::default()).unwrap();
    let mut c = Collect::default();
    simulate(
        &ExerciseConfig {
            repetitions: 1,
            ..Default::default()
        },
        &SubjectParams::control(),
        1,
        &mut c,
    )
    .unwrap();
    let mut s = c.samples[10];
    s.position.x = f64::NAN;
    use exercise::session::SampleSink;
    sink.begin(&ExerciseConfig::default(), &SubjectParams::control(), 1)
        .unwrap();
    let e = sink.sample(&s).unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
}

#[test]
fn config_errors_name_the_field() {
    let e = ExerciseConfig::from_toml_str("gain = -0.5\n", "c.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("c.toml") && e.contains("gain"), "{e}");
    let e = ExerciseConfig::from_toml_str(
        "start = [0.1, 0.1, 0.1]\ntarget = [0.1, 0.1, 0.1]\n",
        "c.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("target"), "{e}");
    let e = ExerciseConfig::from_toml_str("gian = 0.5\n", "c.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("gian") && e.contains("line 1"), "{e}");
}

#[test]
fn rtde_recording_replays_into_the_same_report_shape() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/rtde/sample-session.csv"
    ))
    .unwrap();
    let rows = rtde::parse_csv(&text, "sample-session.csv").unwrap();
    let cfg = ExerciseConfig::default();
    let mut sink = McapSink::new(Cursor::new(Vec::new()), LogOptions::default()).unwrap();
    let done = rtde::replay(&rows, &cfg, 5.0, &mut sink).unwrap();
    assert_eq!(done, 2);
    let bytes = sink.finish().unwrap().into_inner();
    let m = session_metrics(&read_session(&bytes, "rtde").unwrap());
    assert_eq!(m.repetitions.len(), 2);
    assert!(m
        .repetitions
        .iter()
        .all(|r| r.duration_s > 0.5 && r.mean_error_m < 0.05));
    let e = rtde::parse_csv(
        &text.replacen("actual_TCP_force_2", "actual_TCP_force_X", 1),
        "s.csv",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("missing column 'actual_TCP_force_2'"), "{e}");
}

/// The report's reading of how each repetition ended agrees with the simulation's own record
/// (an independent path: the session knows, the report infers it from the logged positions and
/// the logged configuration): a 1 s cap times the reaches out, the default lets them complete.
#[test]
fn report_says_how_each_repetition_ended() {
    use exercise::report::RepetitionEnd;
    for (max_guided_s, expected) in [
        (1.0, RepetitionEnd::Timeout),
        (60.0, RepetitionEnd::Completed),
    ] {
        let cfg = ExerciseConfig {
            repetitions: 2,
            max_guided_s,
            ..Default::default()
        };
        let mut collect = Collect::default();
        let outcome = simulate(&cfg, &SubjectParams::control(), 4, &mut collect).unwrap();
        let bytes = log_bytes(&cfg, &SubjectParams::control(), 4);
        let m = session_metrics(&read_session(&bytes, "s.mcap").unwrap());
        assert_eq!(m.repetitions.len(), 2);
        for (r, o) in m.repetitions.iter().zip(&outcome.repetitions) {
            assert_eq!(r.end, expected, "cap {max_guided_s}");
            assert_eq!(r.end == RepetitionEnd::Completed, o.completed);
        }
    }
}

/// A still recording with a 28 N sensor offset: tared automatically it holds no repetition
/// (before, it read as one guided repetition pushing 28 N); untared, the offset is the force.
#[test]
fn rtde_tare_removes_the_sensor_offset() {
    let rows: Vec<rtde::RtdeRow> = (0..2600)
        .map(|k| rtde::RtdeRow {
            t: k as f64 * 0.008,
            position: exercise::Vector3::new(0.4, -0.15, 0.2),
            rotation: exercise::Vector3::zeros(),
            robot: exercise::session::RecordedRobot {
                force: exercise::Vector3::new(0.0, 28.0 + 0.1 * ((k as f64) * 0.7).sin(), 0.0),
                torque: exercise::Vector3::new(0.5, 0.0, 0.0),
                joints: None,
                joint_velocities: None,
                joint_currents: None,
                joint_torques: None,
            },
        })
        .collect();
    let (tared, offset) = rtde::remove_offset(&rows, rtde::Tare::Auto).unwrap();
    assert!((offset.force.y - 28.0).abs() < 0.1, "{offset:?}");
    assert!((offset.torque.x - 0.5).abs() < 1e-12, "{offset:?}");
    assert!(tared
        .iter()
        .all(|r| r.robot.force.norm() < 0.3 && r.robot.torque.norm() < 1e-12));
    let cfg = ExerciseConfig::default();
    let count = |rows: &[rtde::RtdeRow]| {
        let mut c = Collect::default();
        rtde::replay(rows, &cfg, 5.0, &mut c).unwrap();
        c.samples
            .iter()
            .filter(|s| s.phase == Phase::Guided)
            .count()
    };
    assert_eq!(count(&tared), 0);
    assert!(count(&rows) > 0);
    // A window must hold rows; the automatic tare needs a still start.
    assert!(rtde::sensor_offset(&rows, rtde::Tare::Window(100.0, 101.0)).is_err());
    let mut moving = rows.clone();
    moving[1].position.x += 0.01;
    assert!(rtde::sensor_offset(&moving, rtde::Tare::Auto).is_err());
}

/// The recorded TCP orientation (UR's rotation vector) is the logged handle orientation: the
/// sample recording holds the tool pointing down, a half turn about y.
#[test]
fn rtde_replay_keeps_the_tcp_orientation() {
    let rows = rtde::parse_csv(rtde::SAMPLE_SESSION, "sample").unwrap();
    // The file prints the half turn to six decimals.
    assert!(
        (rows[0].rotation - exercise::Vector3::new(0.0, std::f64::consts::PI, 0.0)).norm() < 1e-6
    );
    let mut c = Collect::default();
    rtde::replay(&rows, &ExerciseConfig::default(), 5.0, &mut c).unwrap();
    let o = c.samples[0].orientation;
    assert!((o.angle() - std::f64::consts::PI).abs() < 1e-5);
    let down = o * exercise::Vector3::z();
    assert!((down + exercise::Vector3::z()).norm() < 1e-5, "{down:?}");
    // And it reaches the MCAP message.
    let mut sink = McapSink::new(Cursor::new(Vec::new()), LogOptions::default()).unwrap();
    rtde::replay(&rows, &ExerciseConfig::default(), 5.0, &mut sink).unwrap();
    let bytes = sink.finish().unwrap().into_inner();
    assert!(read_session(&bytes, "replay").is_ok());
}

/// An uncompressed log holds the same samples as the default zstd one (and is larger).
#[test]
fn uncompressed_logs_read_back_like_compressed_ones() {
    use exercise::log::LogCompression;
    let cfg = ExerciseConfig::default();
    let write = |compression| {
        let options = LogOptions::default().with_compression(compression);
        let mut sink = McapSink::new(Cursor::new(Vec::new()), options).unwrap();
        simulate(&cfg, &SubjectParams::control(), 6, &mut sink).unwrap();
        sink.finish().unwrap().into_inner()
    };
    let (z, n) = (write(LogCompression::Zstd), write(LogCompression::None));
    // 2.7× measured (the CDR state channels compress less than JSON did, 4.4×).
    assert!(n.len() > 2 * z.len(), "{} vs {} bytes", n.len(), z.len());
    let (a, b) = (
        read_session(&z, "z").unwrap(),
        read_session(&n, "n").unwrap(),
    );
    assert_eq!(a.samples, b.samples);
    assert_eq!(session_metrics(&a), session_metrics(&b));
}

/// A log written on a writer thread is the direct writer's, byte for byte: a simulated session
/// with the 3-D scene (its channels added after the session channels). The RTDE replay, whose
/// `/robot/state` channel is added between messages, is compared in `rtde_record_py.rs`.
#[test]
fn a_log_written_on_a_writer_thread_is_byte_for_byte_the_direct_one() {
    use exercise::scene::{SceneSink, SessionScene};
    let cfg = ExerciseConfig {
        repetitions: 2,
        ..ExerciseConfig::default()
    };
    let robot = kinematics::preset::load("ur5e").unwrap();
    let scene_log = |threaded: bool| {
        let w = Cursor::new(Vec::new());
        let sink = if threaded {
            McapSink::on_writer_thread(w, LogOptions::default())
        } else {
            McapSink::new(w, LogOptions::default())
        }
        .unwrap();
        let mut sink = SceneSink::new(sink, SessionScene::new(robot.clone())).unwrap();
        simulate(&cfg, &SubjectParams::patient(), 3, &mut sink).unwrap();
        sink.finish().unwrap().into_inner()
    };
    let direct = scene_log(false);
    assert!(direct.len() > 200_000, "{} bytes", direct.len());
    assert!(direct == scene_log(true), "the scene logs differ");
}

/// A writer that fails on the writer thread (a full disk after 100 kB) is an error of the
/// session or of `finish`, never a hang or a panic.
#[test]
fn a_writer_thread_failure_comes_back_as_an_error() {
    struct FullAfter(Cursor<Vec<u8>>);
    impl std::io::Write for FullAfter {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if self.0.get_ref().len() + b.len() > 100_000 {
                return Err(std::io::Error::other("no space left"));
            }
            self.0.write(b)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    impl std::io::Seek for FullAfter {
        fn seek(&mut self, p: std::io::SeekFrom) -> std::io::Result<u64> {
            self.0.seek(p)
        }
    }
    let cfg = ExerciseConfig {
        repetitions: 3,
        ..ExerciseConfig::default()
    };
    let mut sink =
        McapSink::on_writer_thread(FullAfter(Cursor::new(Vec::new())), LogOptions::default())
            .unwrap();
    let simulated = simulate(&cfg, &SubjectParams::patient(), 1, &mut sink);
    let e = match simulated {
        Err(e) => e,
        Ok(_) => sink
            .finish()
            .err()
            .expect("the full writer was not reported"),
    };
    let mut chain = e.to_string();
    let mut source = std::error::Error::source(&e);
    while let Some(s) = source {
        chain += &format!(": {s}");
        source = s.source();
    }
    assert!(chain.contains("no space left"), "{chain}");
}
