//! `rehab-layout scene`: every message validates against Foxglove's published schemas, and the
//! frame tree composes to the poses `fk` computes for the configurations `index` reports.

use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rehab-layout"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// (topic, log time, message) of every message of an MCAP file.
fn messages(path: &Path) -> Vec<(String, u64, serde_json::Value)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (
                m.channel.topic.clone(),
                m.log_time,
                serde_json::from_slice(&m.data).unwrap(),
            )
        })
        .collect()
}

type Iso = kinematics::nalgebra::Isometry3<f64>;

fn iso(t: &serde_json::Value) -> Iso {
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    let (tr, r) = (&t["translation"], &t["rotation"]);
    Iso::from_parts(
        kinematics::nalgebra::Translation3::new(f(tr, "x"), f(tr, "y"), f(tr, "z")),
        kinematics::nalgebra::UnitQuaternion::from_quaternion(
            kinematics::nalgebra::Quaternion::new(f(r, "w"), f(r, "x"), f(r, "y"), f(r, "z")),
        ),
    )
}

/// The pose of `frame` in `world` from one FrameTransforms message.
fn compose(tf: &serde_json::Value, frame: &str) -> Iso {
    let list = tf["transforms"].as_array().unwrap();
    let mut pose = Iso::identity();
    let mut at = frame.to_string();
    while at != "world" {
        let t = list
            .iter()
            .find(|t| t["child_frame_id"] == at.as_str())
            .unwrap_or_else(|| panic!("no transform to {at}"));
        pose = iso(t) * pose;
        at = t["parent_frame_id"].as_str().unwrap().to_string();
    }
    pose
}

fn close_to_fk(pose: &Iso, fk: &serde_json::Value, what: &str) {
    let p = fk["position"].as_array().unwrap();
    for (k, want) in p.iter().enumerate() {
        let d = (pose.translation.vector[k] - want.as_f64().unwrap()).abs();
        assert!(d < 1e-9, "{what}: position {k} off by {d}");
    }
    let r = pose.rotation.to_rotation_matrix();
    for i in 0..3 {
        for j in 0..3 {
            let want = fk["rotation"][i][j].as_f64().unwrap();
            assert!(
                (r[(i, j)] - want).abs() < 1e-9,
                "{what}: rotation ({i},{j})"
            );
        }
    }
}

#[test]
fn the_frame_tree_composes_to_fk_and_every_message_follows_foxglove_schemas() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("station.mcap");
    let base = "-0.2,1.1,0";
    let o = run(&[
        "scene",
        "--base",
        base,
        "--start-time",
        "1765000000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let msgs = messages(&out);
    assert_eq!(msgs.len(), 36);
    // Log time: one pose per second from the given start.
    assert_eq!(msgs[0].1, 1_765_000_000_000_000_000);
    assert_eq!(msgs[35].1, 1_765_000_017_000_000_000);
    // Schemas (vendored from foxglove/schemas).
    let schema =
        |text: &str| jsonschema::validator_for(&serde_json::from_str(text).unwrap()).unwrap();
    let tf_schema = schema(exercise::foxglove::FRAME_TRANSFORMS);
    let scene_schema = schema(exercise::foxglove::SCENE_UPDATE);
    for (topic, _, m) in &msgs {
        let v = if topic == "/tf" {
            &tf_schema
        } else {
            &scene_schema
        };
        let errors: Vec<String> = v.iter_errors(m).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{topic}: {errors:?}");
    }
    // The validators do bite: a negative time and a text colour are refused.
    let mut broken = msgs[0].2.clone();
    broken["transforms"][0]["timestamp"]["sec"] = serde_json::json!(-1);
    assert!(!tf_schema.is_valid(&broken));
    let mut broken = msgs[1].2.clone();
    broken["entities"][0]["frame_id"] = serde_json::json!(3);
    assert!(!scene_schema.is_valid(&broken));
    // The tree against fk, at three poses, for the robot's tool and the patient's hand.
    let index = json(&["index", "--base", base, "--json"]);
    for k in [0usize, 7, 17] {
        let tf = &msgs[2 * k].2;
        let pose = &index["poses"][k];
        let q = |key: &str| -> String {
            pose[key]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap().to_string())
                .collect::<Vec<_>>()
                .join(",")
        };
        let robot = json(&[
            "fk",
            "--robot",
            "ur5e-thesis",
            "--q",
            &q("robot_q_deg"),
            "--base",
            base,
            "--json",
        ]);
        close_to_fk(
            &compose(tf, "robot_tool"),
            &robot,
            &format!("robot pose {k}"),
        );
        let arm = json(&[
            "fk",
            "--robot",
            "human",
            "--height",
            "1.70",
            "--q",
            &q("human_q_deg"),
            "--json",
        ]);
        close_to_fk(&compose(tf, "arm_hand"), &arm, &format!("arm pose {k}"));
        // The scene draws the robot's solids in its link frames and the patient in the world.
        let scene = &msgs[2 * k + 1].2;
        let frames: Vec<&str> = scene["entities"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["frame_id"].as_str().unwrap())
            .collect();
        assert!(frames.contains(&"robot_link_3") && frames.contains(&"world"));
        let pose_entity = scene["entities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["id"] == "pose")
            .unwrap();
        // 18 targets and the two ellipsoids of a closed pose.
        assert_eq!(pose_entity["spheres"].as_array().unwrap().len(), 20);
    }
}

#[test]
fn a_scene_of_a_bad_base_or_output_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let o = run(&[
        "scene",
        "--base",
        "0,1",
        "--out",
        d.path().join("s.mcap").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::create_dir(d.path().join("dir.mcap")).unwrap();
    let o = run(&[
        "scene",
        "--base",
        "0,1,0",
        "--out",
        d.path().join("dir.mcap").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_station_drawing_is_svg_with_both_views_and_every_solid() {
    let d = tempfile::tempdir().unwrap();
    let svg = d.path().join("station.svg");
    let o = run(&[
        "scene",
        "--base",
        "-0.2,1.1,0",
        "--svg",
        svg.to_str().unwrap(),
        "--pose",
        "E",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed SVG");
    let texts: String = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join("|");
    assert!(
        texts.contains("top view") && texts.contains("side view"),
        "{texts}"
    );
    assert!(texts.contains("pose E"), "{texts}");
    // Each solid is a filled polygon in each view: the UR5e (thesis) has 9 solids, the patient
    // 13 (10 fixed and the 3 arm segments), the default scenario no furniture.
    let polygons = doc
        .descendants()
        .filter(|n| n.has_tag_name("polygon"))
        .count();
    assert_eq!(polygons, 2 * (9 + 13), "{polygons}");
    // A pose that is not in the cloud is refused.
    let o = run(&[
        "scene",
        "--base",
        "-0.2,1.1,0",
        "--svg",
        svg.to_str().unwrap(),
        "--pose",
        "Z",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_scene_shows_force_ellipsoids_when_asked() {
    let d = tempfile::tempdir().unwrap();
    let size_of = |kind: &str| -> serde_json::Value {
        let out = d.path().join(format!("{kind}.mcap"));
        let o = run(&[
            "scene",
            "--base",
            "-0.2,1.1,0",
            "--ellipsoid",
            kind,
            "--start-time",
            "0",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let msgs = messages(&out);
        let pose = msgs[1].2["entities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["id"] == "pose")
            .unwrap()
            .clone();
        // The last sphere is the robot's ellipsoid.
        pose["spheres"].as_array().unwrap().last().unwrap()["size"].clone()
    };
    // Under the thesis's names the force ellipsoid's semi-axes are the square roots of the
    // eigenvalues, the velocity one's their inverses: normalised, the shapes differ.
    assert_ne!(size_of("velocity"), size_of("force"));
}
