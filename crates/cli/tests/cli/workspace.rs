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
