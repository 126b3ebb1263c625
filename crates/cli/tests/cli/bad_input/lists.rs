//! Numeric list flags fed bad numbers and wrong counts, and scalar flags out of range.

use super::{case, Case};

const BAD_NUMBERS: [(&str, &str); 6] = [
    ("nan", "nan"),
    ("inf", "inf"),
    ("negative-infinity", "-inf"),
    ("text", "abc"),
    ("empty", ""),
    ("overflow", "1e999"),
];

/// Numeric list flags: command prefix, flag, a good value (to know the count).
fn list_flags() -> Vec<(Vec<&'static str>, &'static str, &'static str)> {
    vec![
        (vec!["fk", "--robot", "ur5e"], "--q", "0,0,0,0,0,0"),
        (
            vec!["fk", "--robot", "ur5e", "--q", "0,0,0,0,0,0"],
            "--base",
            "0,0,0",
        ),
        (
            vec!["fk", "--robot", "human", "--q", "50,0,0,33,90,0,-6"],
            "--arm-lengths",
            "0.3,0.25,0.2",
        ),
        (vec!["ik", "--robot", "ur5e"], "--position", "0.4,0.2,0.3"),
        (vec!["dynamics", "--robot", "ur5e"], "--q", "0,0,0,0,0,0"),
        (
            vec!["dynamics", "--robot", "ur5e", "--q", "0,0,0,0,0,0"],
            "--qd",
            "0,0,0,0,0,0",
        ),
        (
            vec!["dynamics", "--robot", "ur5e", "--q", "0,0,0,0,0,0"],
            "--qdd",
            "0,0,0,0,0,0",
        ),
        (
            vec!["dynamics", "--robot", "ur5e", "--q", "0,0,0,0,0,0"],
            "--wrench",
            "0,0,-50",
        ),
        (
            vec!["dynamics", "--robot", "ur5e", "--q", "0,0,0,0,0,0"],
            "--payload",
            "2,0,0,0.05",
        ),
        (
            vec!["ik", "--robot", "ur5e", "--position", "0.4,0.2,0.3"],
            "--rotation",
            "1,0,0,0,-1,0,0,0,-1",
        ),
        (
            vec!["ik", "--robot", "ur5e", "--position", "0.4,0.2,0.3"],
            "--seed",
            "0,-90,0,0,-90,0",
        ),
        (vec!["index"], "--base", "0,1.1,0"),
        (
            vec!["index", "--base", "0,1.1,0"],
            "--arm-lengths",
            "0.3,0.25,0.2",
        ),
        (
            vec!["map", "--step", "0.2"],
            "--box",
            "0.3,0.5,-0.1,0.1,0.3,0.5",
        ),
        (
            vec!["map", "--step", "0.2"],
            "--rotation",
            "0,0,1,0,1,0,-1,0,0",
        ),
        (
            vec!["map", "--step", "0.2", "--index", "force-capacity"],
            "--direction",
            "0,0,-1",
        ),
        (vec!["place"], "--arc", "0.6,0,90"),
        (
            vec!["place", "--arc", "0.6,0,90", "--slice", "z=0.4"],
            "--search",
            "0,0.1,0,0.1,0.05,90",
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--start",
            "0.4,-0.15,0.2",
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--target",
            "0.4,0.15,0.2",
        ),
        (
            vec![
                "import-rtde",
                "keep.csv",
                "--target",
                "0.4,0.15,0.2",
                "--out",
                "new.mcap",
            ],
            "--start",
            "0.4,-0.15,0.2",
        ),
        (
            vec![
                "import-rtde",
                "keep.csv",
                "--start",
                "0.4,-0.15,0.2",
                "--out",
                "new.mcap",
            ],
            "--target",
            "0.4,0.15,0.2",
        ),
    ]
}

fn argv(prefix: &[&str], flag: &str, value: &str) -> Vec<String> {
    let mut v: Vec<String> = prefix.iter().map(|s| s.to_string()).collect();
    v.push(format!("{flag}={value}"));
    v
}

pub(super) fn generated_list_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    for (prefix, flag, good) in list_flags() {
        let n = good.split(',').count();
        let mut values: Vec<(String, String)> = Vec::new();
        for (what, bad) in BAD_NUMBERS {
            // The bad value in the middle of otherwise good values.
            let mut parts: Vec<&str> = good.split(',').collect();
            parts[n / 2] = bad;
            values.push((what.to_string(), parts.join(",")));
        }
        values.push((
            "too-few".into(),
            good.split(',').skip(1).collect::<Vec<_>>().join(","),
        ));
        values.push(("too-many".into(), format!("{good},1")));
        values.push(("double-comma".into(), good.replacen(',', ",,", 1)));
        for (what, value) in values {
            if n == 1 && what == "too-few" {
                continue;
            }
            let name = format!("{} {flag} {what}", prefix[0]);
            let args = argv(&prefix, flag, &value);
            let a: Vec<&str> = args.iter().map(String::as_str).collect();
            cases.push(case(&name, &a, 2, flag));
        }
    }
    cases
}

/// Scalar flags with values out of range (typed by clap or checked by the command).
pub(super) fn scalar_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    // A direction the index has no use for is refused, not ignored.
    cases.push(case(
        "map --direction without force-capacity",
        &["map", "--step", "0.2", "--direction", "0,0,-1"],
        2,
        "--direction: only with --index force-capacity or torque-capacity",
    ));
    let scalars: Vec<(Vec<&str>, &str, Vec<&str>)> = vec![
        (
            vec!["index", "--base", "0,1.1,0"],
            "--height",
            vec!["0.5", "2.5", "nan", "inf", "-1.7", "abc"],
        ),
        (
            vec!["optimise"],
            "--height",
            vec!["0.5", "3", "nan", "-inf"],
        ),
        (
            vec!["optimise"],
            "--threads",
            vec!["0", "10000", "-1", "abc"],
        ),
        (
            vec!["optimise"],
            "--robot",
            vec!["ur99", "", "../../etc/passwd"],
        ),
        (vec!["optimise"], "--ik-policy", vec!["fast", ""]),
        (
            vec!["map", "--step", "0.2"],
            "--threads",
            vec!["0", "100000"],
        ),
        (
            vec!["map", "--box", "0.3,0.5,-0.1,0.1,0.3,0.5"],
            "--step",
            vec!["0", "-0.1", "nan", "inf", "1e-9", "1e-300", "abc"],
        ),
        (vec!["map"], "--robot", vec!["nope"]),
        (
            vec!["place", "--arc", "0.6,0,90"],
            "--samples",
            vec!["0", "1", "100000000", "-3"],
        ),
        (
            vec!["place", "--arc", "0.6,0,90"],
            "--slice",
            vec!["q=0.4", "z=", "z=nan", "z=abc", "zz", "z=0.4,0.5"],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--reps",
            vec!["0", "1000000000", "-1", "abc", "99999999999"],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--log-every",
            vec!["0", "-2", "abc"],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--mode",
            vec!["easiest"],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--subject",
            vec!["robot"],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--seed",
            vec!["-1", "abc"],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--scene-every",
            vec!["0", "-1", "abc"],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--robot",
            vec!["ur99", ""],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--base",
            vec!["0,1", "a,b,c", "nan,0,0", "0,0,0,0"],
        ),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--start-time",
            vec![
                "-1",
                "abc",
                "99999999999999999999",
                "18446744073709551",
                "2147483648",
            ],
        ),
        (vec!["simulate"], "--cohort", vec!["0", "1000000000", "-5"]),
        (
            vec!["simulate", "--out", "new.mcap"],
            "--log-compression",
            vec!["lz4", "", "ZSTD"],
        ),
        (
            vec!["simulate", "--cohort", "2"],
            "--threads",
            vec!["0", "100000"],
        ),
        (
            vec![
                "import-rtde",
                "keep.csv",
                "--start",
                "0.4,-0.15,0.2",
                "--target",
                "0.4,0.15,0.2",
                "--out",
                "new.mcap",
            ],
            "--threshold",
            vec!["0", "-5", "nan", "inf"],
        ),
        (
            vec!["fk", "--q", "0,0,0,0,0,0"],
            "--robot",
            vec!["nope", "HUMAN"],
        ),
        (
            vec![
                "import-rtde",
                "keep.csv",
                "--start",
                "0.4,-0.15,0.2",
                "--target",
                "0.4,0.15,0.2",
                "--out",
                "new.mcap",
            ],
            "--tare",
            vec!["1", "abc", "5,1", "nan,1", "0,1,2"],
        ),
        (
            vec!["fk", "--robot", "human", "--q", "50,0,0,33,90,0,-6"],
            "--side",
            vec!["middle"],
        ),
    ];
    for (prefix, flag, values) in scalars {
        for v in values {
            let name = format!("{} {flag} {v:?}", prefix[0]);
            let args = argv(&prefix, flag, v);
            let a: Vec<&str> = args.iter().map(String::as_str).collect();
            let needle = if flag == "--robot" && v == "../../etc/passwd" {
                "unknown robot"
            } else {
                flag
            };
            cases.push(case(&name, &a, 2, needle));
        }
    }
    cases
}
