//! `map` and `place`: JSON and files, slices, orientation scans, tool offsets and joint paths.

use crate::harness::{fails_with, json, temp_dir};

#[test]
fn map_json_and_out_files() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let v = json(&[
        "map",
        "--robot",
        "ur5e",
        "--box",
        "-0.6,0.6,-0.6,0.6,0.2,0.3",
        "--step",
        "0.1",
        "--rotation",
        "1,0,0,0,-1,0,0,0,-1",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["points"], 13 * 13 * 2);
    assert!(v["reachable"].as_u64().unwrap() > 50);
    assert!(v["best"]["index"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
    let (meta, table): (Vec<&str>, Vec<&str>) = csv.lines().partition(|l| l.starts_with('#'));
    assert!(meta[0].starts_with("# rehab-layout map of ur5e (6 joints): index yoshikawa"));
    assert!(meta.contains(&"# flange rotation rows: 1,0,0; 0,-1,0; 0,0,-1"));
    assert!(meta
        .iter()
        .any(|l| l.starts_with("# lattice: multiples of 0.1 m, x -0.6..0.6 (13)")));
    assert_eq!(table[0], "x,y,z,index,reachable,q1,q2,q3,q4,q5,q6");
    assert_eq!(table.len(), 1 + 13 * 13 * 2);
    assert!(dir.join("best-slice.svg").is_file());
}

#[test]
fn place_reports_m_opt_and_a_worse_contrast() {
    let v = json(&[
        "place",
        "--robot",
        "panda",
        "--arc",
        "0.3,0,90",
        "--slice",
        "z=0.3",
        "--search",
        "-0.6,0.6,-0.6,0.6,0.1,45",
        "--json",
    ]);
    let (best, worst) = (&v["best"], &v["worst"]);
    assert!(v["m_opt"].as_f64().unwrap() > 0.0);
    assert!(best["m_min"].as_f64().unwrap() >= worst["m_min"].as_f64().unwrap());
    assert!(best["force_capacity_n"].as_f64().unwrap() > 0.0);
    fails_with(&["place", "--robot", "panda", "--arc", "0,0,90"], "--arc");
    fails_with(
        &[
            "place", "--robot", "panda", "--arc", "0.3,0,90", "--slice", "w=3",
        ],
        "--slice",
    );
    fails_with(&["map", "--robot", "panda", "--step", "0"], "--step");
    fails_with(
        &[
            "place",
            "--robot",
            "panda",
            "--arc",
            "0.3,0,90",
            "--slice",
            "z=0.3",
            "--search",
            "0.6,-0.6,-0.6,0.6,0.1,45",
        ],
        "--search a: range [0.6, -0.6] must be finite with min <= max",
    );
}

#[test]
fn map_best_slice_along_any_axis_above_a_height() {
    for (axis, min_z) in [("z", "0.25"), ("x", "0.25"), ("y", "-1")] {
        let v = json(&[
            "map",
            "--robot",
            "ur5e",
            "--box",
            "-0.6,0.6,-0.6,0.6,0.2,0.3",
            "--step",
            "0.1",
            "--slice-axis",
            axis,
            "--min-z",
            min_z,
            "--json",
        ]);
        assert_eq!(v["best_slice"]["axis"], axis);
        if axis == "z" {
            assert!(
                (v["best_slice"]["value"].as_f64().unwrap() - 0.3).abs() < 1e-12,
                "{v}"
            );
        }
    }
}

/// `--scan-tilt` maps 7 orientations and keeps the one of the largest mean index; mapping the
/// kept rotation on its own gives the same map figures.
#[test]
fn map_orientation_scan_keeps_the_best_map() {
    let common = [
        "map",
        "--robot",
        "ur5e",
        "--box",
        "0.2,0.6,-0.4,0.4,0.1,0.3",
        "--step",
        "0.1",
        "--json",
    ];
    let mut scan_args = common.to_vec();
    scan_args.extend(["--scan-tilt", "30"]);
    let v = json(&scan_args);
    let scan = v["scan"].as_array().unwrap();
    assert_eq!(scan.len(), 7);
    let best = scan
        .iter()
        .map(|c| c["mean_index"].as_f64().unwrap())
        .fold(f64::MIN, f64::max);
    let kept = scan
        .iter()
        .find(|c| c["mean_index"].as_f64().unwrap() == best)
        .unwrap();
    let rows: Vec<String> = v["rotation"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.to_string()))
        .collect();
    let rotation = rows.join(",");
    let mut alone_args = common.to_vec();
    alone_args.extend(["--rotation", &rotation]);
    let alone = json(&alone_args);
    assert_eq!(alone["reachable"], kept["reachable"]);
    assert_eq!(alone["reachable"], v["reachable"]);
    // The rotation goes through JSON and is orthonormalised again: the same to rounding.
    assert_eq!(alone["best"]["position"], v["best"]["position"]);
    let index = |m: &serde_json::Value| m["best"]["index"].as_f64().unwrap();
    assert!((index(&alone) - index(&v)).abs() < 1e-12);
}

/// `--tool` moves the tool point along the flange axis: with the Panda's flange pointing down,
/// 0.1 m of tool is 0.1 m lower.
#[test]
fn tool_offset_moves_the_tool_point() {
    let q = [
        "fk",
        "--robot",
        "panda",
        "--q",
        "0,0,0,-90,0,90,45",
        "--json",
    ];
    let bare = json(&q);
    let mut with_tool = q.to_vec();
    with_tool.extend(["--tool", "0,0,0.1"]);
    let tooled = json(&with_tool);
    let z = |v: &serde_json::Value| v["position"][2].as_f64().unwrap();
    assert!(
        (z(&bare) - z(&tooled) - 0.1).abs() < 1e-12,
        "{bare} {tooled}"
    );
    fails_with(
        &[
            "fk",
            "--robot",
            "panda",
            "--q",
            "0,0,0,-90,0,90,45",
            "--tool",
            "0,0",
        ],
        "--tool: 2 values",
    );
}

/// `place --out` writes the best placement's joint path: one row per sample, its position on
/// the placed arc, the index equal to the reported m_opt at its smallest.
#[test]
fn place_out_writes_the_best_joint_path() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let v = json(&[
        "place",
        "--robot",
        "panda",
        "--arc",
        "0.3,0,90",
        "--samples",
        "7",
        "--slice",
        "z=0.3",
        "--search",
        "-0.6,0.6,-0.6,0.6,0.1,45",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    let csv = std::fs::read_to_string(dir.join("best-path.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "sample,x,y,z,index,q1,q2,q3,q4,q5,q6,q7"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 7);
    let smallest = rows.iter().map(|r| r[4]).fold(f64::INFINITY, f64::min);
    assert!((smallest - v["m_opt"].as_f64().unwrap()).abs() < 1e-12);
    assert!(rows.iter().all(|r| (r[3] - 0.3).abs() < 1e-12));
    let slice = std::fs::read_to_string(dir.join("slice.svg")).unwrap();
    assert!(slice.contains("index in the slice") && slice.contains("best trajectory"));
}

/// `place --force`: torques along the trajectory. Every feasible placement under the force was
/// feasible without it; the torques written are the best and the worst placement's, each
/// sample's worst sense, within the limits, and they equal `dynamics` at that sample's joints
/// with the force along the arc's tangent.
#[test]
fn place_under_a_force_keeps_the_torques_within_the_limits() {
    let run = |force: Option<&str>, dir: &std::path::Path| {
        let mut args = vec![
            "place",
            "--robot",
            "panda",
            "--arc",
            "0.3,0,90",
            "--samples",
            "7",
            "--slice",
            "z=0.3",
            "--search",
            "-0.6,0.6,-0.6,0.6,0.1,45",
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ];
        if let Some(f) = force {
            args.extend(["--force", f]);
        }
        json(&args)
    };
    let (free_dir, loaded_dir) = (temp_dir(), temp_dir());
    let free = run(None, free_dir.path());
    let loaded = run(Some("60"), loaded_dir.path());
    let count = |v: &serde_json::Value| v["feasible"].as_u64().unwrap();
    assert!(count(&loaded) <= count(&free) && count(&loaded) > 0);
    assert!(!free_dir.path().join("torques.csv").exists());
    let csv = std::fs::read_to_string(loaded_dir.path().join("torques.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "placement,sample,tau1_nm,tau2_nm,tau3_nm,tau4_nm,tau5_nm,tau6_nm,tau7_nm,margin,sense"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 14);
    let limits = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];
    for r in &rows {
        let tau: Vec<f64> = r[2..9].iter().map(|c| c.parse().unwrap()).collect();
        let margin: f64 = r[9].parse().unwrap();
        let expected = tau
            .iter()
            .zip(limits)
            .map(|(t, l)| 1.0 - t.abs() / l)
            .fold(f64::INFINITY, f64::min);
        assert!((margin - expected).abs() < 1e-12 && margin >= 0.0, "{r:?}");
    }
    let best_margin = loaded["best"]["min_torque_margin"].as_f64().unwrap();
    let smallest = rows
        .iter()
        .filter(|r| r[0] == "best")
        .map(|r| r[9].parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best_margin, smallest);
    // The first sample of the best placement through `dynamics`: its joints from
    // best-path.csv, the force along the tangent from the arc's first two samples' positions.
    let path = std::fs::read_to_string(loaded_dir.path().join("best-path.csv")).unwrap();
    let samples: Vec<Vec<f64>> = path
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    let q: Vec<String> = samples[0][5..12].iter().map(|v| v.to_string()).collect();
    // The arc's tangent at its start is perpendicular to the radius: the chord to the next
    // sample, corrected by half the step's turn (15° between 7 samples over 90°).
    let (p0, p1) = (&samples[0][1..4], &samples[1][1..4]);
    let chord = kinematics::Vector3::new(p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]);
    let half = kinematics::Rotation3::from_axis_angle(
        &kinematics::Vector3::z_axis(),
        -7.5f64.to_radians(),
    );
    let sense: f64 = rows[0][10].parse().unwrap();
    let candidates = [half * chord, half.inverse() * chord];
    let tau_csv: Vec<f64> = rows[0][2..9].iter().map(|c| c.parse().unwrap()).collect();
    let matched = candidates.iter().any(|t| {
        let f = t.normalize() * 60.0 * sense;
        let w = format!("{},{},{}", f.x, f.y, f.z);
        let d = json(&[
            "dynamics",
            "--robot",
            "panda",
            "--q",
            &q.join(","),
            "--wrench",
            &w,
            "--json",
        ]);
        d["tau_nm"]
            .as_array()
            .unwrap()
            .iter()
            .zip(&tau_csv)
            .all(|(a, b)| (a.as_f64().unwrap() - b).abs() < 1e-6)
    });
    assert!(matched, "no tangent sense reproduces {tau_csv:?}");
    fails_with(
        &[
            "place", "--robot", "panda", "--arc", "0.3,0,90", "--force", "-1",
        ],
        "--force",
    );
    fails_with(
        &[
            "place",
            "--robot",
            "ur5e-thesis",
            "--arc",
            "0.3,0,90",
            "--force",
            "20",
        ],
        "no link inertials",
    );
}
