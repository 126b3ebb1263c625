//! `optimise`: the documented JSON shape and `--out` files, the same numbers on any thread count, bad scenarios.

use crate::harness::{fails_with, json, temp_dir};

#[test]
fn optimise_json_has_the_documented_shape_and_out_writes_every_file() {
    let tmp = temp_dir();
    let dir = tmp.path().join("out");
    let v = json(&[
        "optimise",
        "--ik-policy",
        "nearest",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["scenario"]["name"], "thesis-h170");
    let planes = v["planes"].as_array().unwrap();
    assert_eq!(planes.len(), 2);
    assert_eq!(planes[0]["name"], "I");
    assert!((planes[1]["z"].as_f64().unwrap() + 0.161 * 1.70).abs() < 1e-12);
    for p in planes {
        for k in ["velocity", "force"] {
            assert_eq!(p["grid"][k]["base"].as_array().unwrap().len(), 3);
            assert!(p["grid"][k]["value"].as_f64().unwrap() > 0.5);
            assert!(p["refined"][k]["evaluations"].as_u64().unwrap() > 10);
            assert!(
                p["refined"][k]["value"].as_f64().unwrap()
                    >= p["grid"][k]["value"].as_f64().unwrap()
            );
        }
    }
    assert!(v["elapsed_s"].as_f64().unwrap() > 0.0);
    for f in [
        "summary.json",
        "plane-I.csv",
        "plane-II.csv",
        "plane-I-velocity.svg",
        "plane-I-force.svg",
        "plane-II-velocity.svg",
        "plane-II-force.svg",
    ] {
        let path = dir.join(f);
        assert!(path.is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("plane-I.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "x,y,z,velocity,force");
    assert_eq!(csv.lines().count(), 1 + 31 * 16);
    let svg = std::fs::read_to_string(dir.join("plane-II-force.svg")).unwrap();
    assert!(
        svg.starts_with("<svg")
            && svg.contains("exclusion zone")
            && svg.trim_end().ends_with("</svg>")
    );
    // No temporary files left behind.
    assert!(std::fs::read_dir(&dir).unwrap().all(|e| !e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .ends_with(".tmp")));
}

#[test]
fn optimise_gives_the_same_numbers_on_one_and_two_threads() {
    let strip = |mut v: serde_json::Value| {
        v["elapsed_s"] = serde_json::Value::Null;
        v
    };
    let a = strip(json(&[
        "optimise",
        "--ik-policy",
        "nearest",
        "--threads",
        "1",
        "--json",
    ]));
    let b = strip(json(&[
        "optimise",
        "--ik-policy",
        "nearest",
        "--threads",
        "2",
        "--json",
    ]));
    assert_eq!(a, b);
}

#[test]
fn optimise_bad_scenario_is_a_clear_error() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "[grid]\nstep = 0.1\nstpe = 2\n").unwrap();
    fails_with(&["optimise", path.to_str().unwrap()], "stpe");
    fails_with(
        &["optimise", "/nonexistent/scenario.toml"],
        "/nonexistent/scenario.toml",
    );
    fails_with(&["optimise", "--height", "3.0"], "height");
    fails_with(&["optimise", "--robot", "ur9"], "ur9");
    fails_with(&["optimise", "--threads", "0"], "--threads");
}

/// A UR arm given as a URDF (the embedded UR5e description, no DH table attached) is solved in
/// closed form, says so, and finds the preset's optima.
#[test]
fn a_urdf_ur_uses_the_closed_form_and_says_so() {
    let tmp = temp_dir();
    let (xml, root, tip) = kinematics::preset::urdf("ur5e").unwrap();
    let urdf = tmp.path().join("ur5e.urdf");
    std::fs::write(&urdf, xml).unwrap();
    let scenario = |robot: &str| {
        let path = tmp.path().join(format!("{}.toml", robot.len()));
        std::fs::write(
            &path,
            format!(
                "name = \"urdf\"\n[robot]\npreset = \"ur5e\"\n{robot}[station]\nik_policy = \"best\"\n"
            ),
        )
        .unwrap();
        path
    };
    let from_urdf = scenario(&format!(
        "urdf = {:?}\nroot_link = \"{root}\"\ntip_link = \"{tip}\"\n",
        urdf.to_str().unwrap()
    ));
    let preset = scenario("");
    let text = crate::harness::ok(&["optimise", from_urdf.to_str().unwrap()]);
    assert!(
        text.contains("closed-form IK (its joints match a UR-family DH table)"),
        "{text}"
    );
    let a = json(&["optimise", from_urdf.to_str().unwrap(), "--json"]);
    let b = json(&["optimise", preset.to_str().unwrap(), "--json"]);
    for (pa, pb) in a["planes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["planes"].as_array().unwrap())
    {
        for k in ["velocity", "force"] {
            let (va, vb) = (
                pa["refined"][k]["value"].as_f64().unwrap(),
                pb["refined"][k]["value"].as_f64().unwrap(),
            );
            // The same closed form on FK equal to 1e-12: the same optima to far below 1e-6.
            assert!((va - vb).abs() < 1e-6, "{k}: {va} vs {vb}");
        }
    }
}
