//! Sessions in 3-D (`simulate`, `import-rtde`): every message validates against the schema its
//! channel embeds (Foxglove's own, vendored, or the project's `rehab.*` with their required
//! fields; a CDR message is read field by field from its `ros2msg` schema, to its last byte),
//! the frame tree puts the robot's tool on the logged handle pose and matches `fk` of
//! the logged joints, the patient's hand follows the handle, phase changes are logged, and a
//! recording's own joints drive the robot.

use crate::harness::mcap::{messages, quat, vec3, Msg, Tree};
use crate::harness::{ok, temp_dir};
use kinematics::nalgebra::{UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::path::Path;

/// Validates every JSON message against the schema of its channel (the CDR ones were read
/// from theirs); the Foxglove ones must be the vendored files, the state channels ROS 2's
/// standard messages.
fn validate_all(msgs: &[Msg]) {
    let mut validators = BTreeMap::new();
    for m in msgs.iter().filter(|m| m.schema_encoding == "jsonschema") {
        let v = validators.entry(m.schema.clone()).or_insert_with(|| {
            jsonschema::validator_for(&serde_json::from_str(&m.schema).unwrap()).unwrap()
        });
        let errors: Vec<String> = v.iter_errors(&m.body).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{}: {errors:?}", m.topic);
    }
    let vendored = [
        ("/tf", viewer::schema::FRAME_TRANSFORMS.text),
        ("/scene", viewer::schema::SCENE_UPDATE.text),
        ("/log", viewer::schema::LOG.text),
    ];
    for (topic, text) in vendored {
        let m = msgs.iter().find(|m| m.topic == topic).unwrap();
        assert_eq!(m.schema, text, "{topic} embeds the vendored schema");
    }
    for (topic, name) in [
        ("/handle/pose", "geometry_msgs/msg/PoseStamped"),
        ("/patient/force", "geometry_msgs/msg/Vector3Stamped"),
        ("/robot/force", "geometry_msgs/msg/Vector3Stamped"),
        ("/exercise/state", "rehab_msgs/msg/ExerciseState"),
    ] {
        let m = msgs.iter().find(|m| m.topic == topic).unwrap();
        assert_eq!(
            (m.schema_name.as_str(), m.schema_encoding.as_str()),
            (name, "ros2msg")
        );
        let stamp = &m.body["header"]["stamp"];
        let stamp = if stamp.is_null() {
            &m.body["stamp"]
        } else {
            stamp
        };
        let ns =
            stamp["sec"].as_u64().unwrap() * 1_000_000_000 + stamp["nanosec"].as_u64().unwrap();
        assert_eq!(ns, m.log_time, "{topic}: the stamp is the log time");
    }
    for m in msgs.iter().filter(|m| m.topic == "/exercise/state") {
        let phase = m.body["phase"].as_str().unwrap();
        assert!(
            ["setup", "hold", "guided", "return", "done"].contains(&phase),
            "{phase}"
        );
        assert!(["easy", "medium", "hard"].contains(&m.body["mode"].as_str().unwrap()));
        assert!(m.body["repetition"].as_u64().unwrap() >= 1);
    }
}

/// Every frame a message names — a CDR message's `header.frame_id`, a scene entity's
/// `frame_id`, both ends of every transform — is one the log's `/tf` connects to `world`, as
/// Foxglove's 3-D panel needs to place it; returns how many frames were named.
fn every_named_frame_is_in_the_tree(msgs: &[Msg]) -> usize {
    let mut tree = Tree::default();
    for m in msgs.iter().filter(|m| m.topic == "/tf") {
        tree.add(&m.body);
    }
    let mut named = std::collections::BTreeSet::new();
    for m in msgs {
        if let Some(f) = m.body["header"]["frame_id"].as_str() {
            named.insert(f.to_string());
        }
        for e in m.body["entities"].as_array().into_iter().flatten() {
            named.insert(e["frame_id"].as_str().unwrap().to_string());
        }
        for t in m.body["transforms"].as_array().into_iter().flatten() {
            named.insert(t["parent_frame_id"].as_str().unwrap().to_string());
            named.insert(t["child_frame_id"].as_str().unwrap().to_string());
        }
    }
    for f in &named {
        assert!(
            tree.try_world(f).is_some(),
            "frame {f} is not connected to world"
        );
    }
    named.len()
}

/// A CDR message's position in `world`, through the tree (its `header.frame_id`).
fn in_world(tree: &Tree, m: &Msg, position: Vector3<f64>) -> Vector3<f64> {
    let frame = m.body["header"]["frame_id"].as_str().unwrap();
    (tree.world(frame) * kinematics::nalgebra::Point3::from(position)).coords
}

/// The ids of a SceneUpdate's entities.
fn entity_ids(m: &Msg) -> Vec<&str> {
    m.body["entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect()
}

fn simulate(dir: &Path, name: &str, extra: &[&str]) -> (Vec<Msg>, String) {
    let out = dir.join(name);
    let mut args = vec![
        "simulate",
        "--reps",
        "2",
        "--start-time",
        "1765000000",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let text = ok(&args);
    (messages(&out), text)
}

#[test]
fn a_simulated_session_moves_the_robot_onto_the_handle_and_every_message_follows_its_schema() {
    let d = temp_dir();
    let (msgs, _) = simulate(d.path(), "s.mcap", &[]);
    validate_all(&msgs);
    assert!(every_named_frame_is_in_the_tree(&msgs) > 8);
    // The log starts at the given clock time.
    let t0 = 1_765_000_000_000_000_000u64;
    assert_eq!(msgs.iter().map(|m| m.log_time).min(), Some(t0));
    // The handle pose by time, and the tree along the session.
    let handle: BTreeMap<u64, Vector3<f64>> = msgs
        .iter()
        .filter(|m| m.topic == "/handle/pose")
        .map(|m| (m.log_time, vec3(&m.body["pose"]["position"])))
        .collect();
    let mut tree = Tree::default();
    let mut checked = 0;
    let mut joints_seen = Vec::new();
    for m in &msgs {
        match m.topic.as_str() {
            "/tf" => tree.add(&m.body),
            "/robot/joints" => {
                assert_eq!(m.body["source"], "ik");
                assert_eq!(m.body["reached"], true);
                let tool = tree.world("robot_tool");
                let want = handle[&m.log_time];
                let off = (tool.translation.vector - want).norm();
                assert!(off < 1e-9, "tool {off} m from the handle at {}", m.log_time);
                // Flange down: the tool's z axis points along −z.
                let z = tool.rotation * Vector3::z();
                assert!((z + Vector3::z()).norm() < 1e-9, "{z:?}");
                checked += 1;
                joints_seen.push((m.log_time, m.body["positions"].clone(), tool));
            }
            _ => {}
        }
    }
    // 2 repetitions at 50 Hz: a few hundred scene steps.
    assert!(checked > 200, "{checked} scene steps");
    // The joint path is continuous (the nearest branch every step): no joint jumps more than
    // 0.2 rad between scene steps 20 ms apart.
    for w in joints_seen.windows(2) {
        let (a, b) = (w[0].1.as_array().unwrap(), w[1].1.as_array().unwrap());
        for (x, y) in a.iter().zip(b) {
            let jump = (x.as_f64().unwrap() - y.as_f64().unwrap()).abs();
            assert!(jump < 0.2, "joint jump {jump} rad at {}", w[1].0);
        }
    }
    // Independently: fk of three logged configurations gives the composed tool pose.
    for k in [0, checked / 2, checked - 1] {
        let (_, q, tool) = &joints_seen[k];
        let deg: Vec<String> = q
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap().to_degrees().to_string())
            .collect();
        let fk: serde_json::Value = serde_json::from_str(&ok(&[
            "fk",
            "--robot",
            "ur5e",
            "--q",
            &deg.join(","),
            "--json",
        ]))
        .unwrap();
        for i in 0..3 {
            let want = fk["position"][i].as_f64().unwrap();
            assert!((tool.translation.vector[i] - want).abs() < 1e-9);
        }
    }
    // Each phase change is a foxglove.Log line, the same count as /exercise/events.
    let events = msgs
        .iter()
        .filter(|m| m.topic == "/exercise/events")
        .count();
    let logs: Vec<&Msg> = msgs.iter().filter(|m| m.topic == "/log").collect();
    assert_eq!(logs.len(), events);
    assert!(logs[0].body["message"]
        .as_str()
        .unwrap()
        .contains("hold → guided"));
    // The exercise is drawn once: line, cone, the robot's solids in its link frames.
    let first_scene = msgs.iter().find(|m| m.topic == "/scene").unwrap();
    let ids = entity_ids(first_scene);
    assert!(ids.contains(&"exercise/line") && ids.contains(&"robot/robot_link_3"));
    let line = first_scene.body["entities"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["id"] == "exercise/line")
        .unwrap();
    // The cone: length |P_f − P_i| = 0.3 m, base diameter 2σ·0.3 = 0.2 m, apex at P_f.
    let cone = &line["cylinders"][0];
    assert!((cone["size"]["z"].as_f64().unwrap() - 0.3).abs() < 1e-12);
    assert!((cone["size"]["x"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    assert_eq!(cone["top_scale"], 0.0);
    // Forces as arrows at the handle: during guidance, the patient's arrow's length is
    // 0.01 m/N times the logged patient force.
    let forces: BTreeMap<u64, Vector3<f64>> = msgs
        .iter()
        .filter(|m| m.topic == "/patient/force")
        .map(|m| (m.log_time, vec3(&m.body["vector"])))
        .collect();
    let mut arrows = 0;
    for m in msgs.iter().filter(|m| m.topic == "/scene").skip(1) {
        let e = &m.body["entities"][0];
        assert_eq!(e["id"], "exercise/forces");
        if let Some(a) = e["arrows"].as_array().unwrap().first() {
            let f = forces[&m.log_time];
            let len = a["shaft_length"].as_f64().unwrap() + a["head_length"].as_f64().unwrap();
            assert!((len - 0.01 * f.norm()).abs() < 1e-9);
            let dir = quat(&a["pose"]["orientation"]) * Vector3::x();
            assert!((dir - f.normalize()).norm() < 1e-9);
            arrows += 1;
        }
    }
    assert!(arrows > 100);
    // Without the scene, none of its channels; `/tf` still places the exercise frame.
    let (plain, _) = simulate(d.path(), "plain.mcap", &["--no-scene"]);
    assert!(plain
        .iter()
        .all(|m| !["/scene", "/log", "/robot/joints"].contains(&m.topic.as_str())));
    assert_eq!(every_named_frame_is_in_the_tree(&plain), 2); // world, exercise
                                                             // The same seed and start give the same file.
    let (again, _) = simulate(d.path(), "again.mcap", &[]);
    assert_eq!(
        std::fs::read(d.path().join("s.mcap")).unwrap(),
        std::fs::read(d.path().join("again.mcap")).unwrap()
    );
    assert_eq!(again.len(), msgs.len());
}

#[test]
fn in_a_station_the_patients_hand_follows_the_handle() {
    let d = temp_dir();
    // The thesis station; a lateral reach in front of the patient (robot frame).
    let (msgs, _) = simulate(
        d.path(),
        "station.mcap",
        &[
            "--base",
            "-0.2,1.1,0",
            "--start",
            "-0.05,-0.65,0",
            "--target",
            "0.4,-0.65,0",
        ],
    );
    validate_all(&msgs);
    every_named_frame_is_in_the_tree(&msgs);
    // The handle where its own frame says it is: the tree places `exercise` at the base, so a
    // viewer sees the handle in the robot's tool (the thesis's robot is mounted turned: its
    // base frame is not the exercise's).
    let mut tree = Tree::default();
    for m in msgs.iter().filter(|m| m.topic == "/tf") {
        tree.add(&m.body);
    }
    let base = tree.world("exercise").translation.vector;
    assert!((base - Vector3::new(-0.2, 1.1, 0.0)).norm() < 1e-12);
    let robot_base = tree.world("robot_base");
    assert!(
        (robot_base.rotation.angle()) > 0.1,
        "the thesis's UR5e is mounted turned"
    );
    let handle: BTreeMap<u64, Vector3<f64>> = msgs
        .iter()
        .filter(|m| m.topic == "/handle/pose")
        .map(|m| {
            (
                m.log_time,
                in_world(&tree, m, vec3(&m.body["pose"]["position"])),
            )
        })
        .collect();
    let mut tree = Tree::default();
    let mut worst: f64 = 0.0;
    let mut steps = 0;
    for m in &msgs {
        match m.topic.as_str() {
            "/tf" => tree.add(&m.body),
            "/robot/joints" => {
                let want = handle[&m.log_time];
                let tool = tree.world("robot_tool").translation.vector;
                assert!((tool - want).norm() < 1e-9);
                let hand = tree.world("arm_hand").translation.vector;
                worst = worst.max((hand - want).norm());
                steps += 1;
            }
            _ => {}
        }
    }
    assert!(steps > 200);
    // Position-only IK of the arm within its joint limits: the hand on the handle (1 mm).
    assert!(worst < 1e-3, "hand up to {worst} m from the handle");
    let first_scene = msgs.iter().find(|m| m.topic == "/scene").unwrap();
    let ids = entity_ids(first_scene);
    assert!(ids.contains(&"patient") && ids.contains(&"furniture"));
    let arm = msgs.iter().filter(|m| m.topic == "/scene").nth(5).unwrap();
    assert_eq!(arm.body["entities"][1]["id"], "patient/arm");
}

#[test]
fn a_recordings_own_joints_drive_the_robot() {
    let d = temp_dir();
    // A recording whose TCP poses are fk of its joints: a slow sweep of the UR5e.
    let robot = kinematics::preset::load("ur5e").unwrap();
    let mut csv = String::from("timestamp actual_q_0 actual_q_1 actual_q_2 actual_q_3 actual_q_4 actual_q_5 actual_TCP_pose_0 actual_TCP_pose_1 actual_TCP_pose_2 actual_TCP_pose_3 actual_TCP_pose_4 actual_TCP_pose_5 actual_TCP_force_0 actual_TCP_force_1 actual_TCP_force_2 actual_TCP_force_3 actual_TCP_force_4 actual_TCP_force_5\n");
    for k in 0..500 {
        let s = k as f64 / 499.0;
        let q = [-0.3 + 0.6 * s, -1.9, 1.9, -1.57, -1.57, 0.2];
        let p = robot.fk(&q).unwrap();
        let rv = UnitQuaternion::from_rotation_matrix(&p.rotation).scaled_axis();
        let f = if k > 50 { 8.0 } else { 0.0 };
        csv += &format!(
            "{} {} {} {} {} {} {} {} {} {} {} {} {} 0 {f} 0 0 0 0\n",
            k as f64 * 0.008,
            q[0],
            q[1],
            q[2],
            q[3],
            q[4],
            q[5],
            p.translation.x,
            p.translation.y,
            p.translation.z,
            rv.x,
            rv.y,
            rv.z
        );
    }
    let file = d.path().join("rec.csv");
    std::fs::write(&file, csv).unwrap();
    let out = d.path().join("rec.mcap");
    ok(&[
        "import-rtde",
        file.to_str().unwrap(),
        "--start",
        "0.4,-0.15,0.2",
        "--target",
        "0.4,0.15,0.2",
        "--tare",
        "none",
        "--start-time",
        "1765000000",
        "--out",
        out.to_str().unwrap(),
    ]);
    let msgs = messages(&out);
    validate_all(&msgs);
    every_named_frame_is_in_the_tree(&msgs);
    let mut tree = Tree::default();
    let poses: BTreeMap<u64, (Vector3<f64>, UnitQuaternion<f64>)> = msgs
        .iter()
        .filter(|m| m.topic == "/handle/pose")
        .map(|m| {
            (
                m.log_time,
                (
                    vec3(&m.body["pose"]["position"]),
                    quat(&m.body["pose"]["orientation"]),
                ),
            )
        })
        .collect();
    let mut steps = 0;
    for m in &msgs {
        match m.topic.as_str() {
            "/tf" => tree.add(&m.body),
            "/robot/joints" => {
                assert_eq!(m.body["source"], "recorded");
                let tool = tree.world("robot_tool");
                let (p, r) = poses[&m.log_time];
                assert!((tool.translation.vector - p).norm() < 1e-9);
                assert!(tool.rotation.angle_to(&r) < 1e-6);
                steps += 1;
            }
            _ => {}
        }
    }
    // 4 s at 125 Hz, every 10th row: 50 scene steps (and the last row).
    assert!((50..=51).contains(&steps), "{steps}");
    // Replayed on another robot, the recorded joints miss the recorded TCP: said in the
    // output, on /robot/joints and once on /log.
    let other = d.path().join("other.mcap");
    let text = ok(&[
        "import-rtde",
        file.to_str().unwrap(),
        "--start",
        "0.4,-0.15,0.2",
        "--target",
        "0.4,0.15,0.2",
        "--tare",
        "none",
        "--robot",
        "ur10e",
        "--start-time",
        "1765000000",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(
        text.contains("the recorded joints put the robot's tool"),
        "{text}"
    );
    let msgs = messages(&other);
    assert!(msgs
        .iter()
        .filter(|m| m.topic == "/robot/joints")
        .all(|m| m.body["reached"] == false && m.body["residual_m"].as_f64().unwrap() > 0.01));
    let warnings: Vec<&Msg> = msgs
        .iter()
        .filter(|m| m.topic == "/log" && m.body["level"] == 3)
        .collect();
    assert_eq!(warnings.len(), 1);
}

#[test]
fn an_import_without_joints_solves_them_and_its_clock_starts_before_the_file_was_written() {
    let d = temp_dir();
    let file = d.path().join("sample.csv");
    std::fs::write(&file, exercise::rtde::SAMPLE_SESSION).unwrap();
    let out = d.path().join("sample.mcap");
    ok(&[
        "import-rtde",
        file.to_str().unwrap(),
        "--start",
        "0.4,-0.15,0.2",
        "--target",
        "0.4,0.15,0.2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let msgs = messages(&out);
    validate_all(&msgs);
    every_named_frame_is_in_the_tree(&msgs);
    let modified = std::fs::metadata(&file)
        .unwrap()
        .modified()
        .unwrap()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs();
    let start = msgs.iter().map(|m| m.log_time).min().unwrap() / 1_000_000_000;
    let end = msgs.iter().map(|m| m.log_time).max().unwrap() / 1_000_000_000;
    assert!(
        start < modified && end <= modified + 1,
        "{start} {end} {modified}"
    );
    let joints: Vec<&Msg> = msgs.iter().filter(|m| m.topic == "/robot/joints").collect();
    assert!(joints.iter().all(|m| m.body["source"] == "ik"));
    assert!(joints.iter().all(|m| m.body["reached"] == true));
}

/// A session's joint torques (docs/loads.md): every `/robot/joints` message's `efforts_nm` is
/// the Newton–Euler torques recomputed here from the logged joints (rates and accelerations by
/// differences of the logged times), gravity and the logged robot force; `effort_share` their
/// largest share of the datasheet limits; `report` gives each repetition's peak of it.
#[test]
fn a_session_logs_the_robots_joint_torques() {
    use kinematics::dynamics::{Wrench, GRAVITY};
    let tmp = temp_dir();
    let log = tmp.path().join("s.mcap");
    ok(&[
        "simulate",
        "--reps",
        "1",
        "--robot",
        "ur5e",
        "--base",
        "0.2,0.9,-0.1",
        "--out",
        log.to_str().unwrap(),
    ]);
    let msgs = messages(&log);
    validate_all(&msgs);
    let force: BTreeMap<u64, Vector3<f64>> = msgs
        .iter()
        .filter(|m| m.topic == "/robot/force")
        .map(|m| (m.log_time, vec3(&m.body["vector"])))
        .collect();
    let joints: Vec<(u64, Vec<f64>, Vec<f64>, f64)> = msgs
        .iter()
        .filter(|m| m.topic == "/robot/joints")
        .map(|m| {
            let v = |k: &str| -> Vec<f64> {
                m.body[k]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            };
            (
                m.log_time,
                v("positions"),
                v("efforts_nm"),
                m.body["effort_share"].as_f64().unwrap(),
            )
        })
        .collect();
    let ur5e = kinematics::preset::load("ur5e").unwrap();
    let limits = ur5e.torque_limits().unwrap();
    let rate = |a: &(u64, Vec<f64>, Vec<f64>, f64), b: &(u64, Vec<f64>, Vec<f64>, f64)| {
        let dt = (b.0 - a.0) as f64 * 1e-9;
        let qd: Vec<f64> = b.1.iter().zip(&a.1).map(|(x, y)| (x - y) / dt).collect();
        (qd, dt)
    };
    let mut peak = 0.0f64;
    for k in 2..joints.len() {
        let (qd_prev, _) = rate(&joints[k - 2], &joints[k - 1]);
        let (qd, dt) = rate(&joints[k - 1], &joints[k]);
        let qdd: Vec<f64> = qd.iter().zip(&qd_prev).map(|(a, b)| (a - b) / dt).collect();
        let (t, q, logged, share) = &joints[k];
        let w = Wrench::force(force[t]);
        let tau = ur5e.inverse_dynamics(q, &qd, &qdd, &GRAVITY, &w).unwrap();
        let scale = tau.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (a, b) in tau.iter().zip(logged) {
            assert!(
                (a - b).abs() < 1e-6 * scale,
                "at {t} ns: {tau:?} vs {logged:?}"
            );
        }
        let want = logged
            .iter()
            .zip(&limits)
            .map(|(t, l)| t.abs() / l)
            .fold(0.0f64, f64::max);
        assert!((share - want).abs() < 1e-12);
        peak = peak.max(*share);
    }
    assert!(joints.len() > 50 && peak > 0.0);
    let report = crate::harness::json(&["report", log.to_str().unwrap(), "--json"]);
    let reported = report["sessions"][0]["repetitions"][0]["peak_torque_share"]
        .as_f64()
        .unwrap();
    assert!(
        reported > 0.0 && reported <= peak + 1e-12,
        "{reported} {peak}"
    );
}
