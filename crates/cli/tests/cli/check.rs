//! `rehab-layout check`: exit 0 when a station meets its bar, 1 with a JUnit failure per
//! criterion when it does not, 2 for a bad station file.

use crate::harness::{run_in, temp_dir};
use std::path::Path;

fn station(check: &str) -> String {
    format!(
        "name = \"c\"\n[robot]\npreset = \"ur5e\"\nhandle_length_m = 0.12\n[station]\nik_policy = \"best\"\n\
         [[obstacle]]\nname = \"desk\"\nkind = \"box\"\nsize = [1.4, 0.6, 0.04]\nxyz = [-0.22, 0.55, -0.32]\n\
         [check]\nbase = [-0.1087, 1.0298, -0.2437]\n{check}\n[[check.patient]]\nheight = 1.70\n\
         [[check.patient]]\nheight = 1.55\nside = \"left\"\n"
    )
}

/// (test cases, failures) of a JUnit file, read by an XML parser.
fn junit(path: &Path) -> (usize, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let cases: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("testcase"))
        .collect();
    let failures = cases
        .iter()
        .filter(|c| c.children().any(|n| n.has_tag_name("failure")))
        .count();
    let root = doc.root_element();
    assert_eq!(
        root.attribute("tests"),
        Some(cases.len().to_string().as_str())
    );
    assert_eq!(
        root.attribute("failures"),
        Some(failures.to_string().as_str())
    );
    (cases.len(), failures)
}

#[test]
fn a_station_that_meets_its_bar_passes_and_one_below_it_fails_the_job() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(
        dir.join("good.toml"),
        station("min_index = 0.7\nmin_closed_fraction = 0.9\nmin_clearance_m = 0.05"),
    )
    .unwrap();
    let out = run_in(
        dir,
        &["check", "good.toml", "--junit", "good.xml", "--json"],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pass"], true);
    // The report names how the patients and the robot were solved.
    assert_eq!(v["human_ik"], "thesis");
    assert_eq!(v["ik_policy"], "best");
    assert_eq!(junit(&dir.join("good.xml")), (8, 0));
    // With the 5 cm margin checked, the velocity index at this base is 0.737 (1.70 m) and
    // 0.731 (1.55 m), the force index 0.834 and 0.826: a bar of 0.75 fails exactly the two
    // velocity cases.
    std::fs::write(
        dir.join("bad.toml"),
        station("min_index = 0.75\nmin_clearance_m = 0.05"),
    )
    .unwrap();
    let out = run_in(dir, &["check", "bad.toml", "--junit", "bad.xml", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let failed: Vec<String> = v["verdicts"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|x| x["pass"] == false)
        .map(|x| {
            format!(
                "{} {}",
                x["patient"].as_str().unwrap(),
                x["criterion"].as_str().unwrap()
            )
        })
        .collect();
    assert_eq!(
        failed,
        ["1.70 m, right velocity I_av", "1.55 m, left velocity I_av"]
    );
    assert_eq!(junit(&dir.join("bad.xml")), (6, 2));
    // A 10 cm margin no branch keeps at every pose: the robot's upper arm meets the desk.
    std::fs::write(dir.join("tight.toml"), station("min_clearance_m = 0.1")).unwrap();
    let out = run_in(dir, &["check", "tight.toml", "--junit", "tight.xml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("desk"));
    assert_eq!(junit(&dir.join("tight.xml")), (2, 2));
}

#[test]
fn a_bad_station_file_exits_2() {
    let d = temp_dir();
    let dir = d.path();
    for (text, needle) in [
        ("name = \"x\"\n".to_string(), "no [check]"),
        (
            "[check]\nbase = [0, 1]\nmin_index = 0.5\n".to_string(),
            "list of 3",
        ),
        ("[check]\nbase = [0, 1, 0]\n".to_string(), "at least one"),
        (
            "[check]\nbase = [0, 1, 0]\nmin_index = 2\n".to_string(),
            "check.min_index",
        ),
        (
            "[check]\nbase = [0, 1, 0]\nmin_index = 0.5\n[[check.patient]]\nheight = 3.0\n"
                .to_string(),
            "check.patient[0]",
        ),
    ] {
        std::fs::write(dir.join("s.toml"), &text).unwrap();
        let out = run_in(dir, &["check", "s.toml", "--junit", "j.xml"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {err}");
        assert!(err.contains(needle), "{text}: {err}");
        assert!(!dir.join("j.xml").exists());
    }
}
