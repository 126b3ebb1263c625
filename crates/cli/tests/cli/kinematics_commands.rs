//! `robots`, `fk` and `ik`: presets listed, poses and Jacobians, the closed form's eight branches, and bad input.

use crate::harness::{fails_with, json, temp_dir};

#[test]
fn robots_json_lists_every_preset() {
    let v = json(&["robots", "--json"]);
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    for n in [
        "ur5e-thesis",
        "ur3e",
        "ur5e",
        "ur10e",
        "ur5",
        "panda",
        "human",
    ] {
        assert!(names.contains(&n), "{n}");
    }
    let panda = v
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == "panda")
        .unwrap();
    assert_eq!(panda["dof"], 7);
    assert_eq!(panda["dh"], "modified");
}

#[test]
fn fk_json_with_negative_values_and_jacobian() {
    let v = json(&[
        "fk",
        "--robot",
        "ur5e-thesis",
        "--q",
        "0,-90,0,0,-90,0",
        "--base",
        "-0.2,1.1,0",
        "--jacobian",
        "--json",
    ]);
    let p = v["position"].as_array().unwrap();
    assert_eq!(p.len(), 3);
    // The base's x offset moves the tool by the same amount.
    let v0 = json(&[
        "fk",
        "--robot",
        "ur5e-thesis",
        "--q",
        "0,-90,0,0,-90,0",
        "--json",
    ]);
    let dx = p[0].as_f64().unwrap() - v0["position"][0].as_f64().unwrap();
    assert!((dx + 0.2).abs() < 1e-12, "{dx}");
    assert_eq!(v["rotation"].as_array().unwrap().len(), 3);
    assert_eq!(v["jacobian"].as_array().unwrap().len(), 6);
    assert_eq!(v["jacobian"][0].as_array().unwrap().len(), 6);
    assert_eq!(v["within_limits"], true);
    assert!(v0.get("jacobian").is_none());
}

#[test]
fn fk_human_arm_at_rest_is_in_front_and_below() {
    let v = json(&[
        "fk",
        "--robot",
        "human",
        "--height",
        "1.70",
        "--q",
        "50,0,0,33,90,0,-6",
        "--json",
    ]);
    assert!(v["position"][1].as_f64().unwrap() > 0.1);
    assert!(v["position"][2].as_f64().unwrap() < -0.1);
    let left = json(&[
        "fk",
        "--robot",
        "human",
        "--side",
        "left",
        "--q",
        "50,0,0,33,90,0,-6",
        "--json",
    ]);
    let (xr, xl) = (
        v["position"][0].as_f64().unwrap(),
        left["position"][0].as_f64().unwrap(),
    );
    assert!((xr + xl).abs() < 1e-12);
}

#[test]
fn fk_reports_limits_violations() {
    // A robot posture outside the limits is reported; an arm posture is refused (exit 2).
    let v = json(&["fk", "--robot", "ur5e", "--q", "0,0,400,0,0,0", "--json"]);
    assert_eq!(v["within_limits"], false);
    fails_with(
        &["fk", "--robot", "human", "--q", "0,0,0,170,0,0,0"],
        "joint limits",
    );
}

#[test]
fn ik_all_returns_eight_labelled_branches_that_reach_the_target() {
    let v = json(&[
        "ik",
        "--robot",
        "ur5e",
        "--position",
        "0.4,0.2,0.3",
        "--rotation",
        "1,0,0,0,-1,0,0,0,-1",
        "--all",
        "--json",
    ]);
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 8);
    for s in sols {
        assert!(s["position_error_m"].as_f64().unwrap() < 1e-9);
        assert!(s["branch"].as_str().unwrap().contains('/'));
        assert_eq!(s["q_deg"].as_array().unwrap().len(), 6);
    }
}

#[test]
fn ik_numerical_from_seed_converges_and_is_labelled_on_ur_arms() {
    let v = json(&[
        "ik",
        "--robot",
        "ur5e",
        "--position",
        "0.4,0.2,0.3",
        "--rotation",
        "1,0,0,0,-1,0,0,0,-1",
        "--seed",
        "40,-90,-120,-60,90,-45",
        "--json",
    ]);
    let s = &v["solutions"][0];
    assert_eq!(s["converged"], true);
    assert_eq!(s["branch"], "right/up/noflip");
}

#[test]
fn ik_all_on_a_non_ur_robot_is_a_clear_error() {
    fails_with(
        &["ik", "--robot", "panda", "--position", "0.4,0,0.4", "--all"],
        "UR family",
    );
}

#[test]
fn bad_input_gives_one_line_and_exit_code_2() {
    fails_with(
        &["fk", "--robot", "ur9", "--q", "0"],
        "known robots: ur5e-thesis",
    );
    fails_with(
        &["fk", "--robot", "ur5e", "--q", "0,0,0"],
        "6 joints, got 3",
    );
    fails_with(
        &["fk", "--robot", "ur5e", "--q", "0,0,NaN,0,0,0"],
        "not a finite number",
    );
    fails_with(
        &["fk", "--robot", "ur5e", "--q", "0,x,0,0,0,0"],
        "value 2 ('x') is not a number",
    );
    fails_with(
        &[
            "fk",
            "--robot",
            "human",
            "--height",
            "2.5",
            "--q",
            "0,0,0,0,0,0,0",
        ],
        "--height",
    );
    fails_with(
        &[
            "fk",
            "--robot",
            "ur5e",
            "--q",
            "0,0,0,0,0,0",
            "--base",
            "0,nan,0",
        ],
        "--base",
    );
    fails_with(
        &[
            "ik",
            "--robot",
            "ur5e",
            "--position",
            "0.4,0.2,0.3",
            "--rotation",
            "1,0,0,0,1,0,0,0,2",
        ],
        "rotation",
    );
    fails_with(
        &[
            "fk",
            "--urdf",
            "/nonexistent.urdf",
            "--base-link",
            "a",
            "--tip-link",
            "b",
            "--q",
            "0",
        ],
        "/nonexistent.urdf",
    );
}

#[test]
fn malformed_urdf_file_names_the_file_and_line() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let path = dir.join("broken.urdf");
    std::fs::write(&path, "<robot name=\"x\">\n<link name=\"a\">\n</robot>\n").unwrap();
    let p = path.to_str().unwrap();
    fails_with(
        &[
            "fk",
            "--urdf",
            p,
            "--base-link",
            "a",
            "--tip-link",
            "a",
            "--q",
            "0",
        ],
        "broken.urdf",
    );
}

/// `dynamics` against an independent computation: at rest and without a wrench τ is g(q); a
/// wrench adds Jᵀw, with J from `fk --jacobian`; the margins follow from the datasheet limits.
#[test]
fn dynamics_torques_are_gravity_plus_the_wrench_through_the_jacobian() {
    let q = "20,-70,80,-100,-90,30";
    let base = json(&["dynamics", "--robot", "ur5e", "--q", q, "--json"]);
    let pushed = json(&[
        "dynamics",
        "--robot",
        "ur5e",
        "--q",
        q,
        "--wrench",
        "10,-20,-50",
        "--json",
    ]);
    let jac = json(&["fk", "--robot", "ur5e", "--q", q, "--jacobian", "--json"]);
    let rows = |v: &serde_json::Value| -> Vec<Vec<f64>> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect()
    };
    let vec = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let j = rows(&jac["jacobian"]);
    let (tau0, g0, tau1) = (
        vec(&base["tau_nm"]),
        vec(&base["gravity_nm"]),
        vec(&pushed["tau_nm"]),
    );
    let limits = vec(&base["tau_max_nm"]);
    assert_eq!(limits, [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    let f = [10.0, -20.0, -50.0];
    for i in 0..6 {
        assert!((tau0[i] - g0[i]).abs() < 1e-9);
        let jt_f: f64 = (0..3).map(|r| j[r][i] * f[r]).sum();
        assert!((tau1[i] - tau0[i] - jt_f).abs() < 1e-9, "joint {i}");
    }
    let worst = vec(&pushed["margin"])
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert_eq!(pushed["min_margin"].as_f64().unwrap(), worst);
    let m = rows(&base["mass_matrix"]);
    assert!((0..6).all(|a| (0..6).all(|b| m[a][b] == m[b][a])));
}

#[test]
fn dynamics_bad_input_names_the_robot_or_the_flag() {
    fails_with(
        &["dynamics", "--robot", "ur5e-thesis", "--q", "0,0,0,0,0,0"],
        "robot 'ur5e-thesis' has no link inertials",
    );
    fails_with(
        &[
            "dynamics",
            "--robot",
            "ur5e",
            "--q",
            "0,0,0,0,0,0",
            "--payload",
            "5.5",
        ],
        "--payload: 5.5 kg is beyond the robot's rated payload of 5 kg",
    );
    fails_with(
        &[
            "dynamics",
            "--robot",
            "ur5e",
            "--q",
            "0,0,0,0,0,0",
            "--payload",
            "-1",
        ],
        "--payload: mass -1 kg is negative",
    );
    fails_with(
        &[
            "dynamics",
            "--robot",
            "ur5e",
            "--q",
            "0,0,0,0,0,0",
            "--wrench",
            "1,2",
        ],
        "--wrench: 2 values",
    );
    let dir = temp_dir();
    let urdf = dir.path().join("bare.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    fails_with(
        &[
            "dynamics",
            "--urdf",
            urdf.to_str().unwrap(),
            "--base-link",
            "a",
            "--tip-link",
            "b",
            "--q",
            "0",
        ],
        "bare.urdf' has no link inertials",
    );
}
