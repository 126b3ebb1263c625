//! Outputs that must not be written (special files, folders, full disks) and runs that cannot succeed.

use super::{case, Case, GOOD_SCENARIO};

/// Output targets that must never be replaced, and --out folders that must be left alone.
pub(super) fn output_cases() -> Vec<Case> {
    let sim = |out: &str| -> Vec<String> {
        ["simulate", "--reps", "1", "--log-every", "50", "--out", out]
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    let import = |out: &str| -> Vec<String> {
        [
            "import-rtde",
            "r.csv",
            "--start",
            "0.4,-0.15,0.2",
            "--target",
            "0.4,0.15,0.2",
            "--out",
            out,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let mut cases = Vec::new();
    let rtde_ok = exercise::rtde::SAMPLE_SESSION.to_string();
    for (what, target, needle) in [
        ("a folder", "notes", "not a regular file"),
        ("a symbolic link", "link.mcap", "not a regular file"),
        ("a fifo", "fifo", "not a regular file"),
        ("a device", "/dev/null", "not a regular file"),
        ("in a missing folder", "absent/x.mcap", "does not exist"),
        ("an empty path", "", "--out"),
    ] {
        let a = sim(target);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        cases.push(case(&format!("simulate --out {what}"), &a, 2, needle));
        let a = import(target);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        cases.push(
            case(&format!("import-rtde --out {what}"), &a, 2, needle)
                .with("r.csv", rtde_ok.clone()),
        );
    }
    // --out folders: a file, a link, or a folder holding files the tool did not write.
    for (cmd, extra) in [
        ("optimise", vec!["s.toml"]),
        ("map", vec!["--step", "0.3"]),
        (
            "place",
            vec![
                "--arc",
                "0.6,0,90",
                "--slice",
                "z=0.4",
                "--search",
                "0,0.1,0,0.1,0.1,180",
            ],
        ),
        ("simulate", vec!["--cohort", "1", "--reps", "1"]),
    ] {
        for (what, target, needle) in [
            ("a file", "keep.csv", "not a folder"),
            ("a folder of the user's", "notes", "choose another folder"),
            ("a link to a folder", "linkdir", "not a folder"),
            ("a device", "/dev/null", "not a folder"),
        ] {
            let mut a: Vec<&str> = vec![cmd];
            a.extend(&extra);
            a.extend(["--out", target]);
            cases.push(
                case(&format!("{cmd} --out {what}"), &a, 2, needle).with("s.toml", GOOD_SCENARIO),
            );
        }
    }
    // `merge --out` onto a file: named as a file (the shard folder need not exist: the output
    // is refused first).
    cases.push(case(
        "merge --out a file",
        &["merge", "notes", "--out", "keep.csv"],
        2,
        "is not a folder (a file)",
    ));
    // Plane names that map to one file name.
    cases.push(
        case("optimise: plane names that collide as file names", &["optimise", "s.toml", "--out", "o"], 2, "both named")
            .with("s.toml", format!("{GOOD_SCENARIO}[refine]\nenabled = false\n[[plane]]\nname = \"a b\"\nz = 0\n[[plane]]\nname = \"a_b\"\nz = -0.2\n")),
    );
    cases
}

/// Commands run with no solution or nothing to do: exit 1, with the reason.
pub(super) fn failure_cases() -> Vec<Case> {
    vec![
        case(
            "ik: unreachable, numerical",
            &["ik", "--robot", "ur5e", "--position", "5,0,0"],
            1,
            "no solution",
        ),
        case(
            "ik: unreachable, closed form",
            &["ik", "--robot", "ur5e", "--position", "5,0,0", "--all"],
            1,
            "no solution",
        ),
        case(
            "ik --all on the Panda",
            &["ik", "--robot", "panda", "--position", "0.4,0,0.4", "--all"],
            2,
            "UR family",
        ),
        case(
            "ik: rotation not orthonormal",
            &[
                "ik",
                "--robot",
                "ur5e",
                "--position",
                "0.4,0,0.4",
                "--rotation",
                "1,1,0,0,1,0,0,0,1",
            ],
            2,
            "--rotation",
        ),
        case(
            "ik: rotation a reflection",
            &[
                "ik",
                "--robot",
                "ur5e",
                "--position",
                "0.4,0,0.4",
                "--rotation",
                "-1,0,0,0,1,0,0,0,1",
            ],
            2,
            "--rotation",
        ),
        case(
            "place: nothing reachable",
            &[
                "place",
                "--arc",
                "0.3,0,90",
                "--slice",
                "z=5",
                "--search",
                "0,0.1,0,0.1,0.1,180",
            ],
            1,
            "no feasible placement",
        ),
        case(
            "place: reversed search box",
            &[
                "place",
                "--arc",
                "0.6,0,90",
                "--slice",
                "z=0.4",
                "--search",
                "0.1,-0.1,0,0.1,0.05,15",
            ],
            2,
            "--search",
        ),
        case(
            "place: tiny beta step",
            &[
                "place",
                "--arc",
                "0.6,0,90",
                "--slice",
                "z=0.4",
                "--search",
                "0,0.1,0,0.1,0.05,1e-9",
            ],
            2,
            "--search",
        ),
        case(
            "place: beta step over 360",
            &[
                "place",
                "--arc",
                "0.6,0,90",
                "--slice",
                "z=0.4",
                "--search",
                "0,0.1,0,0.1,0.05,720",
            ],
            2,
            "--search",
        ),
        case(
            "place: arc of zero length",
            &["place", "--arc", "0.6,30,30"],
            2,
            "--arc",
        ),
        case(
            "place: negative radius",
            &["place", "--arc", "-0.6,0,90"],
            2,
            "--arc",
        ),
        case(
            "map: step wrapping the point count",
            &[
                "map",
                "--step",
                "9.5367431640625e-07",
                "--box",
                "0,3.99999904632568359375,0,3.99999904632568359375,0,3.99999904632568359375",
            ],
            2,
            "--",
        ),
        case(
            "map: reversed box",
            &["map", "--box", "0.5,0.3,-0.1,0.1,0.3,0.5"],
            2,
            "--box",
        ),
        case(
            "map: zero direction",
            &["map", "--index", "force-capacity", "--direction", "0,0,0"],
            2,
            "--direction",
        ),
        case(
            "index: base nan",
            &["index", "--base", "nan,1,0"],
            2,
            "--base",
        ),
        case(
            "index: base not 3 values",
            &["index", "--base", "1,0"],
            2,
            "--base",
        ),
        case(
            "index: unknown policy",
            &["index", "--base", "0,1,0", "--ik-policy", "fast"],
            2,
            "--ik-policy",
        ),
        case(
            "index: nearest needs a UR",
            &[
                "index",
                "--base",
                "0,1,0",
                "--robot",
                "panda",
                "--ik-policy",
                "nearest",
            ],
            2,
            "UR",
        ),
        case(
            "index: human-q missing",
            &["index", "--base", "0,1,0", "--human-q", "absent.csv"],
            2,
            "absent.csv",
        ),
        case(
            "fk: human posture outside the limits",
            &["fk", "--robot", "human", "--q", "0,0,0,170,0,0,0"],
            2,
            "joint limits",
        ),
        case(
            "fk: too many joints",
            &["fk", "--robot", "ur5e", "--q", "0,0,0,0,0,0,0"],
            2,
            "--q",
        ),
        case("unknown command", &["teleport"], 2, "teleport"),
        case("unknown flag", &["optimise", "--fast"], 2, "--fast"),
    ]
}
