//! `rehab-layout scene`: every message validates against Foxglove's published schemas, and the
//! frame tree composes to the poses `fk` computes for the configurations `index` reports.

use crate::harness::mcap::{messages, Iso, Tree};
use crate::harness::{json, run, temp_dir};

/// The pose of `frame` in `world` from one FrameTransforms message alone.
fn compose(tf: &serde_json::Value, frame: &str) -> Iso {
    let mut tree = Tree::default();
    tree.add(tf);
    tree.world(frame)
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
    let d = temp_dir();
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
    assert_eq!(msgs[0].log_time, 1_765_000_000_000_000_000);
    assert_eq!(msgs[35].log_time, 1_765_000_017_000_000_000);
    // Schemas (vendored from foxglove/schemas).
    let schema =
        |text: &str| jsonschema::validator_for(&serde_json::from_str(text).unwrap()).unwrap();
    let tf_schema = schema(viewer::schema::FRAME_TRANSFORMS.text);
    let scene_schema = schema(viewer::schema::SCENE_UPDATE.text);
    for msg in &msgs {
        let (topic, m) = (&msg.topic, &msg.body);
        let v = if topic == "/tf" {
            &tf_schema
        } else {
            &scene_schema
        };
        let errors: Vec<String> = v.iter_errors(m).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{topic}: {errors:?}");
    }
    // The validators do bite: a negative time and a text colour are refused.
    let mut broken = msgs[0].body.clone();
    broken["transforms"][0]["timestamp"]["sec"] = serde_json::json!(-1);
    assert!(!tf_schema.is_valid(&broken));
    let mut broken = msgs[1].body.clone();
    broken["entities"][0]["frame_id"] = serde_json::json!(3);
    assert!(!scene_schema.is_valid(&broken));
    // The tree against fk, at three poses, for the robot's tool and the patient's hand.
    let index = json(&["index", "--base", base, "--json"]);
    for k in [0usize, 7, 17] {
        let tf = &msgs[2 * k].body;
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
        let scene = &msgs[2 * k + 1].body;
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
    let d = temp_dir();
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
    let d = temp_dir();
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
    let d = temp_dir();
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
        let pose = msgs[1].body["entities"]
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

/// `optimise --out` puts each plane's I_av map into station.mcap as a `foxglove.Grid` whose
/// cells are the plane CSV's values (read back from the base64 bytes), placed at the plane's
/// height, and marks each optimum where summary.json puts it.
#[test]
fn the_optimisation_maps_are_grids_with_the_csv_values_and_the_optima_marked() {
    let d = temp_dir();
    let dir = d.path().join("out");
    let o = run(&["optimise", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let msgs = messages(&dir.join("station.mcap"));
    let grid_schema = jsonschema::validator_for(
        &serde_json::from_str::<serde_json::Value>(viewer::schema::GRID.text).unwrap(),
    )
    .unwrap();
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let mut grids = 0;
    for plane in summary["planes"].as_array().unwrap() {
        let name = plane["name"].as_str().unwrap();
        let z = plane["z"].as_f64().unwrap();
        let csv = std::fs::read_to_string(dir.join(format!("plane-{name}.csv"))).unwrap();
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        for (k, objective) in ["velocity", "force"].iter().enumerate() {
            let topic = format!("/map/{name}/{objective}");
            let g = &msgs.iter().find(|m| m.topic == topic).unwrap().body;
            let errors: Vec<String> = grid_schema.iter_errors(g).map(|e| e.to_string()).collect();
            assert!(errors.is_empty(), "{topic}: {errors:?}");
            let data = base64_decode(g["data"].as_str().unwrap());
            let cols = g["column_count"].as_u64().unwrap() as usize;
            let stride = g["cell_stride"].as_u64().unwrap() as usize;
            let (dx, dy) = (
                g["cell_size"]["x"].as_f64().unwrap(),
                g["cell_size"]["y"].as_f64().unwrap(),
            );
            let corner = &g["pose"]["position"];
            assert!((corner["z"].as_f64().unwrap() - z).abs() < 1e-12);
            assert_eq!(data.len(), rows.len() * stride);
            // Every CSV row is the cell at its (x, y).
            for r in &rows {
                let ix = ((r[0] - corner["x"].as_f64().unwrap()) / dx).floor() as usize;
                let iy = ((r[1] - corner["y"].as_f64().unwrap()) / dy).floor() as usize;
                let at = (iy * cols + ix) * stride;
                let v = f32::from_le_bytes(data[at..at + 4].try_into().unwrap());
                assert!(
                    (f64::from(v) - r[3 + k]).abs() < 1e-6,
                    "{topic} at {r:?}: {v}"
                );
            }
            grids += 1;
        }
    }
    assert_eq!(grids, 4);
    // The optima: one marker per plane and objective, at summary.json's refined bases.
    let optima = &msgs.iter().find(|m| m.topic == "/map/optima").unwrap().body;
    let balls = optima["entities"][0]["spheres"].as_array().unwrap();
    assert_eq!(balls.len(), 4);
    let first = &summary["planes"][0]["refined"]["velocity"]["base"];
    let p = &balls[0]["pose"]["position"];
    for (i, k) in ["x", "y", "z"].iter().enumerate() {
        assert!((p[k].as_f64().unwrap() - first[i].as_f64().unwrap()).abs() < 1e-12);
    }
}

/// Standard base64 (RFC 4648, with padding), written out here so the test does not share the
/// encoder it checks.
fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        }
    };
    let bytes = text.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            n |= value(c) << (18 - 6 * i);
        }
        let take = chunk.len() - 1;
        out.extend_from_slice(&n.to_be_bytes()[1..1 + take]);
    }
    out
}
