//! URDF, CSV and MCAP input files that are malformed or out of range.

use super::good_log;
use super::{case, Case, GOOD_SCENARIO};

/// The UR5e URDF shipped with the kinematics crate.
pub(super) fn ur5e_urdf() -> &'static str {
    kinematics::preset::urdf("ur5e").expect("shipped").0
}

/// URDF files.
pub(super) fn urdf_cases() -> Vec<Case> {
    let deep = format!(
        "<robot name=\"r\">{}{}</robot>",
        "<a>".repeat(12_000),
        "</a>".repeat(12_000)
    );
    let bad: Vec<(&str, String, &str)> = vec![
        ("nested 12,000 deep", deep, "nested"),
        ("empty", String::new(), "u.urdf"),
        ("not XML", "robot".into(), "u.urdf"),
        ("unclosed tag", "<robot name=\"r\"><link name=\"a\">".into(), "u.urdf"),
        ("no robot element", "<thing/>".into(), "u.urdf"),
        ("missing link", ur5e_urdf().replace("<link name=\"tool0\"/>", ""), "tool0"),
        ("joint axis zero", ur5e_urdf().replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>", 1), "u.urdf"),
        ("origin nan", ur5e_urdf().replacen("xyz=\"0 0 0.1625\"", "xyz=\"0 0 nan\"", 1), "u.urdf"),
        ("cycle", "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint><joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>".into(), "u.urdf"),
        ("floating joint", "<robot name=\"r\"><link name=\"base_link\"/><link name=\"tool0\"/><joint name=\"j\" type=\"floating\"><parent link=\"base_link\"/><child link=\"tool0\"/></joint></robot>".into(), "u.urdf"),
        ("limit reversed", ur5e_urdf().replacen("lower=\"-6.283185307179586\" upper=\"6.283185307179586\"", "lower=\"1\" upper=\"-1\"", 1), "u.urdf"),
    ];
    let mut cases = Vec::new();
    for (name, text, needle) in bad {
        cases.push(
            case(
                &format!("urdf: {name}"),
                &[
                    "fk",
                    "--urdf",
                    "u.urdf",
                    "--base-link",
                    "base_link",
                    "--tip-link",
                    "tool0",
                    "--q",
                    "0,0,0,0,0,0",
                ],
                2,
                needle,
            )
            .with("u.urdf", text),
        );
    }
    cases.push(case(
        "urdf: missing file",
        &[
            "fk",
            "--urdf",
            "absent.urdf",
            "--base-link",
            "a",
            "--tip-link",
            "b",
            "--q",
            "0",
        ],
        2,
        "absent.urdf",
    ));
    cases.push(case(
        "urdf: a folder",
        &[
            "map",
            "--urdf",
            "notes",
            "--base-link",
            "a",
            "--tip-link",
            "b",
        ],
        2,
        "notes",
    ));
    cases.push(
        case(
            "urdf: unknown tip",
            &[
                "ik",
                "--urdf",
                "u.urdf",
                "--base-link",
                "base_link",
                "--tip-link",
                "hand",
                "--position",
                "0.3,0,0.3",
            ],
            2,
            "hand",
        )
        .with("u.urdf", ur5e_urdf()),
    );
    cases.push(
        case(
            "urdf: without tip link",
            &[
                "fk",
                "--urdf",
                "u.urdf",
                "--base-link",
                "base_link",
                "--q",
                "0",
            ],
            2,
            "--tip-link",
        )
        .with("u.urdf", ur5e_urdf()),
    );
    cases
}

/// CSV inputs: waypoints, RTDE recordings, arm postures.
pub(super) fn csv_cases() -> Vec<Case> {
    let place = |csv: &str, name: &str, needle: &str| {
        case(
            &format!("waypoints: {name}"),
            &[
                "place",
                "--waypoints",
                "w.csv",
                "--slice",
                "z=0.4",
                "--search",
                "0,0.1,0,0.1,0.1,180",
            ],
            2,
            needle,
        )
        .with("w.csv", csv)
    };
    let rtde_header = "timestamp,actual_TCP_pose_0,actual_TCP_pose_1,actual_TCP_pose_2,actual_TCP_pose_3,actual_TCP_pose_4,actual_TCP_pose_5,actual_TCP_force_0,actual_TCP_force_1,actual_TCP_force_2,actual_TCP_force_3,actual_TCP_force_4,actual_TCP_force_5\n";
    let row = |t: &str| format!("{t},0.4,-0.15,0.2,0,0,0,1,0,0,0,0,0\n");
    let rtde = |body: String, name: &str, needle: &str| {
        case(
            &format!("rtde: {name}"),
            &[
                "import-rtde",
                "r.csv",
                "--start",
                "0.4,-0.15,0.2",
                "--target",
                "0.4,0.15,0.2",
                "--out",
                "keep.mcap",
            ],
            2,
            needle,
        )
        .with("r.csv", body)
    };
    let mut cases = vec![
        place("u,v\nnan,0.1\n0.2,0.3\n", "nan row", "w.csv:2"),
        place("u,v\ninf,0.1\n0.2,0.3\n", "inf row", "w.csv:2"),
        place("u,v\n0.1,abc\n0.2,0.3\n", "text cell", "w.csv:2"),
        place("u,v\n0.1\n0.2,0.3\n", "one column", "w.csv:2"),
        place("u,v\n0.1,0.2,0.3\n", "three columns", "w.csv:2"),
        place("u,v\n0.1,0.2\n", "one waypoint", "w.csv"),
        place(
            "u,v\n0.1,0.2\n0.1,0.2\n0.1,0.2\n",
            "every point the same (a trajectory of length 0)",
            "length 0",
        ),
        place("", "empty", "w.csv"),
        place("u,v\nhello,world\n", "a second header", "w.csv:2"),
        place("\u{feff}u,v\n0.1,0.2\nx,0.3\n", "BOM and text", "w.csv:3"),
        case(
            "waypoints: missing",
            &["place", "--waypoints", "absent.csv"],
            2,
            "absent.csv",
        ),
        case(
            "waypoints: a fifo",
            &["place", "--waypoints", "fifo"],
            2,
            "fifo",
        ),
        case(
            "waypoints: both arc and file",
            &["place", "--waypoints", "keep.csv", "--arc", "0.6,0,90"],
            2,
            "--arc",
        ),
        case("place: neither arc nor file", &["place"], 2, "--arc"),
        rtde(String::new(), "empty", "r.csv"),
        rtde(rtde_header.to_string(), "header only", "r.csv"),
        rtde(
            format!("{rtde_header}{}{}", row("1.0"), row("1.0")),
            "constant timestamps",
            "r.csv",
        ),
        rtde(
            format!("{rtde_header}{}{}", row("2.0"), row("1.0")),
            "decreasing timestamps",
            "r.csv",
        ),
        rtde(
            format!("{rtde_header}{}{}", row("nan"), row("1.0")),
            "nan timestamp",
            "r.csv",
        ),
        rtde(
            format!("{rtde_header}{}{}", row("0"), "1.0,0.4\n"),
            "short row",
            "r.csv",
        ),
        rtde(
            format!("{rtde_header}{}{}", row("0"), row("x")),
            "text timestamp",
            "r.csv",
        ),
        rtde(
            "a,b,c\n1,2,3\n".into(),
            "wrong columns",
            "actual_TCP_pose_0",
        ),
        rtde(
            format!("{rtde_header}{}{}", row("0"), row("1")).replace("0.4,", "inf,"),
            "infinite position",
            "r.csv",
        ),
        case(
            "rtde: missing",
            &[
                "import-rtde",
                "absent.csv",
                "--start",
                "0,0,0",
                "--target",
                "0,0.3,0",
                "--out",
                "x.mcap",
            ],
            2,
            "absent.csv",
        ),
        case(
            "rtde: start equals target",
            &[
                "import-rtde",
                "keep.csv",
                "--start",
                "0,0,0",
                "--target",
                "0,0,0",
                "--out",
                "x.mcap",
            ],
            2,
            "--start",
        ),
    ];
    // Arm postures (station.human_q): 18 rows A…I′ are needed.
    let postures = |csv: &str, name: &str, needle: &str| {
        case(
            &format!("postures: {name}"),
            &["optimise", "s.toml"],
            2,
            needle,
        )
        .with(
            "s.toml",
            format!("{GOOD_SCENARIO}[station]\nhuman_q = \"q.csv\"\n"),
        )
        .with("q.csv", csv)
    };
    cases.push(postures("", "empty", "q.csv"));
    cases.push(postures(
        "label,q1,q2,q3,q4,q5,q6,q7\nA,0,0,0,0,0,0\n",
        "short row",
        "q.csv",
    ));
    cases.push(postures(
        "label,q1,q2,q3,q4,q5,q6,q7\nA,nan,0,0,0,0,0,0\n",
        "nan",
        "q.csv",
    ));
    cases.push(postures(
        "label,q1,q2,q3,q4,q5,q6,q7\nA,0,0,0,0,0,0,0\n",
        "missing points",
        "q.csv",
    ));
    cases.push(postures(
        "label,q1,q2,q3,q4,q5,q6,q7\nZ,0,0,0,0,0,0,0\n",
        "unknown label",
        "q.csv",
    ));
    cases
}

/// MCAP logs for `report`.
pub(super) fn log_cases() -> Vec<Case> {
    let log = good_log();
    let mut cases = vec![
        case(
            "report: missing",
            &["report", "absent.mcap"],
            2,
            "absent.mcap",
        ),
        case("report: a folder", &["report", "notes"], 2, "notes"),
        case("report: a fifo", &["report", "fifo"], 2, "fifo"),
        case(
            "report: /dev/zero",
            &["report", "/dev/zero"],
            2,
            "/dev/zero",
        ),
        case("report: no file", &["report"], 2, "FILES"),
        case("report: text", &["report", "t.mcap"], 2, "t.mcap").with("t.mcap", "hello"),
        case("report: empty", &["report", "t.mcap"], 2, "t.mcap").with("t.mcap", ""),
        case("report: a CSV", &["report", "keep.csv"], 2, "keep.csv"),
    ];
    for cut in [8usize, 100, 1000, log.len() / 2, log.len() - 10] {
        cases.push(
            case(
                &format!("report: truncated at {cut}"),
                &["report", "t.mcap"],
                2,
                "t.mcap",
            )
            .with("t.mcap", log[..cut].to_vec()),
        );
    }
    // Corruption anywhere, the summary section at the end included (its CRC is checked).
    for at in [
        40usize,
        200,
        log.len() / 3,
        log.len() * 2 / 3,
        log.len() - 200,
    ] {
        let mut m = log.clone();
        for b in &mut m[at..at + 16] {
            *b ^= 0x5a;
        }
        cases.push(
            case(
                &format!("report: corrupted at {at}"),
                &["report", "t.mcap"],
                2,
                "t.mcap",
            )
            .with("t.mcap", m),
        );
    }
    cases
}
