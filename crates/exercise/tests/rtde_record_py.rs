//! A recording in the layout of UR's `record.py` (the RTDE client's example recorder with its
//! default `record_configuration.xml`): space separated, CRLF line ends, 118 columns, the
//! force sensor with an offset, the joints and their velocities, currents and torques. The
//! generator below writes one from a simulated session; the import must remove the offset,
//! find the repetitions from the data and keep every robot channel.

use exercise::log::{read_session, LogOptions, McapSink};
use exercise::report::session_metrics;
use exercise::rtde::{self, Tare};
use exercise::session::{simulate, Collect};
use exercise::subject::SubjectParams;
use exercise::{ExerciseConfig, Phase, Vector3};
use kinematics::ik::ur::UrSolver;
use kinematics::nalgebra::Rotation3;
use std::io::Cursor;

/// The columns of `record.py`'s default configuration, each vector expanded `_0..`.
fn record_py_columns() -> Vec<String> {
    let vectors: [(&str, usize); 31] = [
        ("timestamp", 1),
        ("target_q", 6),
        ("target_qd", 6),
        ("target_qdd", 6),
        ("target_current", 6),
        ("target_moment", 6),
        ("actual_q", 6),
        ("actual_qd", 6),
        ("actual_current", 6),
        ("joint_control_output", 6),
        ("actual_TCP_pose", 6),
        ("actual_TCP_speed", 6),
        ("actual_TCP_force", 6),
        ("target_TCP_pose", 6),
        ("target_TCP_speed", 6),
        ("actual_digital_input_bits", 1),
        ("joint_temperatures", 6),
        ("actual_execution_time", 1),
        ("robot_mode", 1),
        ("joint_mode", 6),
        ("safety_mode", 1),
        ("actual_tool_accelerometer", 3),
        ("speed_scaling", 1),
        ("target_speed_fraction", 1),
        ("actual_momentum", 1),
        ("actual_main_voltage", 1),
        ("actual_robot_voltage", 1),
        ("actual_robot_current", 1),
        ("actual_joint_voltage", 6),
        ("actual_digital_output_bits", 1),
        ("runtime_state", 1),
    ];
    vectors
        .iter()
        .flat_map(|&(name, n)| {
            (0..n).map(move |k| {
                if n == 1 {
                    name.to_string()
                } else {
                    format!("{name}_{k}")
                }
            })
        })
        .collect()
}

/// A simulated 2-repetition session of the typical control subject recorded as `record.py`
/// would at 125 Hz: 1 s still at P_i first, the sensor reading `offset` more than the force
/// (and 0.3 N·m of torque offset), the UR5e's joints by closed-form IK with the tool pointing
/// down, joint velocities by finite differences, currents and torques from them.
fn record_py_text(offset: Vector3) -> String {
    let cfg = ExerciseConfig {
        repetitions: 2,
        ..Default::default()
    };
    let mut c = Collect::default();
    simulate(&cfg, &SubjectParams::control(), 21, &mut c).unwrap();
    let robot = kinematics::preset::load("ur5e").unwrap();
    let ur = UrSolver::new(&robot).unwrap();
    let down = Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI);
    let rv = down.scaled_axis();
    let columns = record_py_columns();
    let col = |name: &str| columns.iter().position(|c| c == name).unwrap();
    let mut out = columns.join(" ");
    out.push_str("\r\n");
    let still: Vec<_> = (0..125)
        .map(|k| (k as f64 * 0.008, cfg.start(), Vector3::zeros()))
        .collect();
    let moving = c
        .samples
        .iter()
        .step_by(4)
        .map(|s| (1.0 + s.t, s.position, s.f_patient));
    let mut previous: Option<[f64; 6]> = None;
    for (t, p, f) in still.into_iter().chain(moving) {
        let target = kinematics::Pose::from_parts(p.into(), down);
        let q = ur
            .solve(&target)
            .solutions
            .into_iter()
            .map(|s| s.q)
            .min_by(|a, b| {
                let d = |q: &[f64; 6]| match previous {
                    Some(pq) => q.iter().zip(pq).map(|(x, y)| (x - y).powi(2)).sum::<f64>(),
                    None => q[1].abs() + (q[2] - 1.5).abs(),
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let qd = previous.map_or([0.0; 6], |pq| {
            std::array::from_fn(|j| (q[j] - pq[j]) / 0.008)
        });
        previous = Some(q);
        let mut row = vec![0.0f64; columns.len()];
        row[col("timestamp")] = 1_765_000_000.0 + t;
        for j in 0..6 {
            row[col(&format!("actual_q_{j}"))] = q[j];
            row[col(&format!("target_q_{j}"))] = q[j];
            row[col(&format!("actual_qd_{j}"))] = qd[j];
            row[col(&format!("target_moment_{j}"))] = 0.1 * (j as f64 + 1.0) + 0.01 * f.y;
            row[col(&format!("actual_current_{j}"))] = 0.05 * (j as f64 + 1.0) + 0.002 * f.y;
            row[col(&format!("joint_temperatures_{j}"))] = 31.5;
        }
        let sensed = f + offset;
        let pose = [p.x, p.y, p.z, rv.x, rv.y, rv.z];
        let wrench = [sensed.x, sensed.y, sensed.z, 0.3, 0.0, 0.0];
        for k in 0..6 {
            row[col(&format!("actual_TCP_pose_{k}"))] = pose[k];
            row[col(&format!("target_TCP_pose_{k}"))] = pose[k];
            row[col(&format!("actual_TCP_force_{k}"))] = wrench[k];
        }
        row[col("robot_mode")] = 7.0;
        row[col("safety_mode")] = 1.0;
        row[col("speed_scaling")] = 1.0;
        let cells: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
        out.push_str(&cells.join(" "));
        out.push_str("\r\n");
    }
    out
}

#[test]
fn a_record_py_recording_imports_tared_with_its_repetitions_and_robot_channels() {
    let offset = Vector3::new(3.0, -28.0, 11.0);
    let text = record_py_text(offset);
    assert_eq!(record_py_columns().len(), 118);
    assert!(text.contains("\r\n"));
    let rows = rtde::parse_csv(&text, "record.csv").unwrap();
    assert!(rows.iter().all(|r| r.robot.joints.is_some()
        && r.robot.joint_velocities.is_some()
        && r.robot.joint_currents.is_some()
        && r.robot.joint_torques.is_some()));
    let (tared, found) = rtde::remove_offset(&rows, Tare::Auto).unwrap();
    assert!((found.force - offset).norm() < 1e-9, "{found:?}");
    assert!((found.torque - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-9);
    // Untared, the 29.9 N offset reads as a push from the first row: the first repetition's
    // "approach" starts before the subject touches the handle.
    let cfg = ExerciseConfig::default();
    let first_guided = |rows: &[rtde::RtdeRow]| {
        let mut c = Collect::default();
        rtde::replay(rows, &cfg, 5.0, &mut c).unwrap();
        c.samples
            .iter()
            .position(|s| s.phase == Phase::Guided)
            .unwrap()
    };
    assert_eq!(first_guided(&rows), 0);
    assert!(
        first_guided(&tared) > 125,
        "tared, it starts after the still second"
    );
    let mut sink = McapSink::new(Cursor::new(Vec::new()), LogOptions::default()).unwrap();
    let completed = rtde::replay(&tared, &cfg, 5.0, &mut sink).unwrap();
    assert_eq!(completed, 2);
    let bytes = sink.finish().unwrap().into_inner();
    // On a writer thread, the same bytes (`/robot/state` is added between messages).
    let mut threaded =
        McapSink::on_writer_thread(Cursor::new(Vec::new()), LogOptions::default()).unwrap();
    rtde::replay(&tared, &cfg, 5.0, &mut threaded).unwrap();
    assert!(bytes == threaded.finish().unwrap().into_inner());
    let log = read_session(&bytes, "replay").unwrap();
    assert_eq!(
        log.config.repetitions, 2,
        "the logged count is the recording's"
    );
    let m = session_metrics(&log);
    assert_eq!(m.repetitions.len(), 2);
    assert!(m
        .repetitions
        .iter()
        .all(|r| r.end == exercise::report::RepetitionEnd::Completed));
    // The tared forces are the simulated ones: the replay's patient force equals the session's.
    assert!(log
        .samples
        .iter()
        .filter(|s| s.phase == Phase::Hold)
        .take(100)
        .all(|s| s.f_patient.norm() < 1e-9));
    // /robot/state carries every row's wrench and joint groups.
    let states: Vec<serde_json::Value> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter_map(|m| {
            let m = m.unwrap();
            (m.channel.topic == "/robot/state").then(|| serde_json::from_slice(&m.data).unwrap())
        })
        .collect();
    assert_eq!(states.len(), rows.len());
    let k = rows.len() / 2;
    for (key, want) in [
        ("joint_positions", rows[k].robot.joints.unwrap()),
        ("joint_velocities", rows[k].robot.joint_velocities.unwrap()),
        ("joint_currents", rows[k].robot.joint_currents.unwrap()),
        ("joint_torques", rows[k].robot.joint_torques.unwrap()),
    ] {
        let got: Vec<f64> = states[k][key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(got, want.to_vec(), "{key}");
    }
    assert!(
        (states[k]["torque"]["x"].as_f64().unwrap()).abs() < 1e-9,
        "tared torque"
    );
    assert!((states[k]["force"]["y"].as_f64().unwrap() - tared[k].robot.force.y).abs() < 1e-12);
}

/// Duplicate and decreasing timestamps are refused with the line and the reason.
#[test]
fn record_py_duplicate_and_out_of_order_rows_are_named() {
    let text = record_py_text(Vector3::zeros());
    let lines: Vec<&str> = text.split("\r\n").collect();
    let mut dup = lines.clone();
    dup.insert(5, lines[4]);
    let e = rtde::parse_csv(&dup.join("\r\n"), "dup.csv")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("dup.csv") && e.contains("line 6") && e.contains("duplicate"),
        "{e}"
    );
    let mut swapped = lines.clone();
    swapped.swap(4, 5);
    let e = rtde::parse_csv(&swapped.join("\r\n"), "swap.csv")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("line 6") && e.contains("before the previous row"),
        "{e}"
    );
}

/// An approach that stops 2 cm short of P_f and is taken back counts as a repetition that did
/// not finish (the arrival rule alone would have made the rest of the recording one approach).
#[test]
fn an_approach_that_turns_back_short_of_the_target_is_an_unfinished_repetition() {
    let cfg = ExerciseConfig::default();
    let (start, target) = (cfg.start(), cfg.target());
    let dir = (target - start).normalize();
    let length = (target - start).norm();
    let mut rows = Vec::new();
    let mut t = 0.0;
    let mut push = |rows: &mut Vec<rtde::RtdeRow>, p: Vector3, f: f64| {
        rows.push(rtde::RtdeRow {
            t,
            position: p,
            rotation: Vector3::zeros(),
            robot: exercise::session::RecordedRobot {
                force: dir * f,
                torque: Vector3::zeros(),
                joints: None,
                joint_velocities: None,
                joint_currents: None,
                joint_torques: None,
            },
        });
        t += 0.008;
    };
    for reach in [length - 0.02, length] {
        for _ in 0..20 {
            push(&mut rows, start, 0.0);
        }
        for k in 0..=200 {
            let s = reach * f64::from(k) / 200.0;
            push(&mut rows, start + dir * s, 8.0);
        }
        for k in 0..=100 {
            let s = reach * (1.0 - f64::from(k) / 100.0);
            push(&mut rows, start + dir * s, 0.0);
        }
    }
    let mut sink = McapSink::new(Cursor::new(Vec::new()), LogOptions::default()).unwrap();
    let completed = rtde::replay(&rows, &cfg, 5.0, &mut sink).unwrap();
    assert_eq!(completed, 1);
    let log = read_session(&sink.finish().unwrap().into_inner(), "r").unwrap();
    assert_eq!(log.config.repetitions, 2);
    let ends: Vec<_> = session_metrics(&log)
        .repetitions
        .iter()
        .map(|r| r.end)
        .collect();
    use exercise::report::RepetitionEnd;
    assert_eq!(ends, [RepetitionEnd::Aborted, RepetitionEnd::Completed]);
}
