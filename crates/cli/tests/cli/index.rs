//! `index`: the documented JSON shape, clearances with collisions checked, the thesis's Table 12 postures, and bad input.

use crate::harness::{fails_with, json, temp_dir};

/// The thesis's Table 12 (embedded in the optimiser crate) as a file for `--human-q` in `dir`.
fn table12_file(dir: &std::path::Path) -> String {
    let path = dir.join("table12.csv");
    std::fs::write(&path, optimiser::station::postures::THESIS_TABLE_12).unwrap();
    path.display().to_string()
}

#[test]
fn index_json_has_the_documented_shape() {
    let v = json(&[
        "index",
        "--base",
        "-0.2,1.1,0",
        "--ik-policy",
        "best",
        "--json",
    ]);
    assert_eq!(v["convention"], "thesis");
    assert_eq!(v["ik_policy"], "best");
    let poses = v["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 18);
    assert_eq!(poses[9]["label"], "A'");
    for p in poses {
        assert_eq!(p["human_q_deg"].as_array().unwrap().len(), 7);
        assert_eq!(p["robot_q_deg"].as_array().unwrap().len(), 6);
        assert!(p["branch"].as_str().is_some());
    }
    let mean_v: f64 = poses
        .iter()
        .map(|p| p["velocity"].as_f64().unwrap())
        .sum::<f64>()
        / 18.0;
    assert!((mean_v - v["velocity"].as_f64().unwrap()).abs() < 1e-12);
}

#[test]
fn index_json_states_each_poses_clearance_when_collisions_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let obstacles = dir.path().join("o.toml");
    std::fs::write(
        &obstacles,
        "[[obstacle]]\nname = \"desk\"\nkind = \"box\"\nsize = [1.4, 0.6, 0.04]\nxyz = [-0.22, 0.55, -0.32]\n",
    )
    .unwrap();
    let v = json(&[
        "index",
        "--base",
        "-0.1087,1.0298,-0.2437",
        "--robot",
        "ur5e",
        "--ik-policy",
        "best",
        "--handle",
        "0.12",
        "--collision",
        "check",
        "--obstacles",
        obstacles.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["collision"], "check");
    assert_eq!(v["clearance_margin_m"], 0.05);
    let poses = v["poses"].as_array().unwrap();
    let mut smallest = f64::INFINITY;
    for p in poses.iter().filter(|p| p["closed"] == true) {
        let c = p["clearance_m"].as_f64().unwrap();
        assert_eq!(p["feasible"], c >= 0.05, "{p}");
        assert_eq!(p["nearest"].as_array().unwrap().len(), 2);
        smallest = smallest.min(c);
    }
    assert_eq!(v["min_clearance_m"].as_f64().unwrap(), smallest);
    // The nearest pair at this base (the clinic's elbow-plane force optimum) is the robot's
    // upper arm over the desk: at F′ its elbow end, where the upper-arm and elbow-housing
    // capsules meet (the two are equally near to 10⁻¹⁰ m, so either may be named).
    assert!(poses.iter().any(|p| {
        let robot = &p["nearest"][0];
        (robot == "upper_arm" || robot == "elbow_housing") && p["nearest"][1] == "desk"
    }));
    // Without the check no clearance and no verdict is claimed: `feasible` is null, and the
    // table says `-`.
    let off = json(&["index", "--base", "-0.2,1.1,0", "--json"]);
    assert_eq!(off["collision"], "off");
    for p in off["poses"].as_array().unwrap() {
        assert!(p.get("clearance_m").is_none());
        assert!(p["feasible"].is_null(), "{p}");
    }
    // With it, a pose the robot cannot reach was not checked either.
    let far = json(&[
        "index",
        "--base",
        "0.3,1.6,0",
        "--robot",
        "ur5e",
        "--handle",
        "0.12",
        "--collision",
        "check",
        "--json",
    ]);
    let open: Vec<&serde_json::Value> = far["poses"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["closed"] == false)
        .collect();
    assert!(!open.is_empty());
    assert!(open.iter().all(|p| p["feasible"].is_null()), "{open:?}");
    let table = crate::harness::ok(&["index", "--base", "-0.2,1.1,0", "--collision", "check"]);
    assert!(table.lines().any(|l| l.starts_with("A ")));
}

#[test]
fn index_with_table_12_postures_reproduces_the_plane_i_maximum() {
    let tmp = temp_dir();
    let v = json(&[
        "index",
        "--base",
        "-0.2,1.1,0",
        "--human-q",
        &table12_file(tmp.path()),
        "--json",
    ]);
    assert!((v["velocity"].as_f64().unwrap() - 0.7367).abs() < 0.01);
    assert!((v["force"].as_f64().unwrap() - 0.8342).abs() < 0.01);
}

#[test]
fn index_bad_input_is_a_clear_error() {
    fails_with(&["index", "--base", "0,nan,0"], "--base");
    fails_with(
        &[
            "index",
            "--base",
            "0,1,0",
            "--robot",
            "panda",
            "--ik-policy",
            "nearest",
        ],
        "UR-family",
    );
    fails_with(
        &[
            "index",
            "--base",
            "0,1,0",
            "--robot",
            "panda",
            "--robot-seed",
            "0,0,0",
        ],
        "--robot-seed: 3 values for 'panda', which has 7 joints",
    );
    fails_with(
        &["index", "--base", "0,1,0", "--human-q", "/nonexistent.csv"],
        "/nonexistent.csv",
    );
    fails_with(&["index", "--base", "0,1,0", "--height", "0.5"], "--height");
    let tmp = temp_dir();
    let dir = tmp.path();
    let path = dir.join("bad.csv");
    let text = optimiser::station::postures::THESIS_TABLE_12
        .replace("C,51,0,0,33,90,0,-6", "C,51,0,0,33,95,0,-6");
    std::fs::write(&path, text).unwrap();
    fails_with(
        &[
            "index",
            "--base",
            "0,1,0",
            "--human-q",
            path.to_str().unwrap(),
        ],
        "q5 (elbow_pronation) = 95",
    );
}

/// A checked station whose every closed pose is lost to the patient's hand says what to
/// change (the handle's length), in the table and the JSON; with a handle it says nothing.
#[test]
fn a_station_lost_to_the_hand_says_to_give_the_handle_its_length() {
    let without = json(&[
        "index",
        "--base",
        "-0.2,1.1,0",
        "--collision",
        "check",
        "--json",
    ]);
    assert_eq!(without["feasible_poses"], 0);
    assert!(without["note"]
        .as_str()
        .unwrap()
        .contains("handle_length_m"));
    let table = crate::harness::ok(&["index", "--base", "-0.2,1.1,0", "--collision", "check"]);
    assert!(table.contains("note: every closed pose collides with the patient's hand"));
    let with = json(&[
        "index",
        "--base",
        "-0.2,1.1,0",
        "--collision",
        "check",
        "--handle",
        "0.12",
        "--json",
    ]);
    assert!(with.get("note").is_none());
}
