//! The table-driven bad-input suite: every command and every file kind fed what an
//! adversarial user would type. Each case runs the binary in a fresh folder holding a few
//! good files, with a deadline, and asserts
//!
//! * the exit code (2 for bad input, 1 for a run that cannot succeed),
//! * one line on stderr naming the input (clap's own usage errors keep their standard form),
//! * no panic, no death by signal, no hang (30 s),
//! * every file that was there before is still there, unchanged, and nothing else is left
//!   (no temporary file, no half-written output).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A case: the arguments (`{dir}` is the case's folder), the files to create first, the
/// expected exit code and a piece of text stderr must contain.
struct Case {
    name: String,
    args: Vec<String>,
    files: Vec<(String, Vec<u8>)>,
    code: i32,
    needle: String,
}

fn case(name: &str, args: &[&str], code: i32, needle: &str) -> Case {
    Case {
        name: name.to_string(),
        args: args.iter().map(|s| s.to_string()).collect(),
        files: Vec::new(),
        code,
        needle: needle.to_string(),
    }
}

impl Case {
    fn with(mut self, file: &str, content: impl Into<Vec<u8>>) -> Self {
        self.files.push((file.to_string(), content.into()));
        self
    }
}

/// The good files every case starts with (they must survive every case unchanged).
fn baseline(dir: &Path) {
    std::fs::write(dir.join("keep.mcap"), good_log()).unwrap();
    std::fs::write(dir.join("keep.csv"), "x,y\n1,2\n").unwrap();
    std::fs::create_dir(dir.join("notes")).unwrap();
    std::fs::write(dir.join("notes").join("mine.txt"), "my notes").unwrap();
}

fn good_log() -> Vec<u8> {
    static LOG: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    LOG.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("good.mcap");
        let out = Command::new(env!("CARGO_BIN_EXE_rehab-layout"))
            .args([
                "simulate",
                "--reps",
                "1",
                "--log-every",
                "50",
                "--start-time",
                "1765000000",
                "--out",
            ])
            .arg(&path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read(&path).unwrap()
    })
    .clone()
}

/// Every file under `dir` with its bytes and permissions (folders as entries too).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (Vec<u8>, u32)> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let p = e.path();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            let rel = p.strip_prefix(dir).unwrap().to_path_buf();
            #[cfg(unix)]
            let mode = {
                use std::os::unix::fs::PermissionsExt;
                meta.permissions().mode()
            };
            #[cfg(not(unix))]
            let mode = 0;
            if meta.is_dir() {
                out.insert(rel, (Vec::new(), mode));
                stack.push(p);
            } else if meta.is_file() {
                out.insert(rel, (std::fs::read(&p).unwrap(), mode));
            } else {
                out.insert(rel, (b"<special>".to_vec(), mode));
            }
        }
    }
    out
}

/// Runs one case; returns a description of what went wrong, if anything.
fn check(c: &Case) -> Option<String> {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    baseline(dir);
    for (name, content) in &c.files {
        let p = dir.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(p, content).unwrap();
    }
    special_files(dir);
    let before = snapshot(dir);
    let d = dir.display().to_string();
    let args: Vec<String> = c.args.iter().map(|a| a.replace("{dir}", &d)).collect();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rehab-layout"))
        .args(&args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Some(format!("{}: hangs (> 30 s)", c.name));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    let Some(code) = out.status.code() else {
        return Some(format!("{}: killed by a signal; stderr {err}", c.name));
    };
    if err.contains("panicked") {
        return Some(format!("{}: panic: {err}", c.name));
    }
    if code != c.code {
        return Some(format!(
            "{}: exit code {code}, expected {}; stderr: {err}",
            c.name, c.code
        ));
    }
    let usage = err.contains("Usage:") || err.contains("For more information, try '--help'");
    if !usage && err.trim_end().lines().count() != 1 {
        return Some(format!("{}: not one line: {err}", c.name));
    }
    if !err.starts_with("error") {
        return Some(format!(
            "{}: stderr does not start with 'error': {err}",
            c.name
        ));
    }
    if !err.to_lowercase().contains(&c.needle.to_lowercase()) {
        return Some(format!(
            "{}: stderr does not name '{}': {err}",
            c.name, c.needle
        ));
    }
    let after = snapshot(dir);
    if after != before {
        let changed: Vec<String> = before
            .keys()
            .chain(after.keys())
            .filter(|k| before.get(*k) != after.get(*k))
            .map(|k| k.display().to_string())
            .collect();
        return Some(format!("{}: files changed: {changed:?}", c.name));
    }
    None
}

/// A device node, a FIFO and symbolic links under output names (where the OS allows).
fn special_files(dir: &Path) {
    #[cfg(unix)]
    {
        let _ = std::os::unix::fs::symlink("keep.mcap", dir.join("link.mcap"));
        let _ = std::os::unix::fs::symlink("notes", dir.join("linkdir"));
        let _ = Command::new("mkfifo").arg(dir.join("fifo")).status();
    }
}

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

fn generated_list_cases() -> Vec<Case> {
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
fn scalar_cases() -> Vec<Case> {
    let mut cases = Vec::new();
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

const GOOD_SCENARIO: &str = "name = \"t\"\n[grid]\nx = [-0.2, 0.2]\ny = [1.0, 1.1]\nstep = 0.1\n";

/// Scenario files: each line replaces or adds to a small good scenario.
fn scenario_cases() -> Vec<Case> {
    let bad: Vec<(&str, &str, &str)> = vec![
        (
            "grid x too long",
            "[grid]\nx = [-1.5, 0, 1.5]\ny = [0, 1]\nstep = 0.1\n",
            "list of 2",
        ),
        (
            "grid y too short",
            "[grid]\nx = [-1.5, 1.5]\ny = [0]\nstep = 0.1\n",
            "list of 2",
        ),
        ("grid step zero", "[grid]\nstep = 0\n", "grid.step"),
        ("grid step negative", "[grid]\nstep = -0.1\n", "grid.step"),
        ("grid step nan", "[grid]\nstep = nan\n", "grid.step"),
        ("grid step inf", "[grid]\nstep = inf\n", "grid.step"),
        ("grid step tiny", "[grid]\nstep = 1e-300\n", "grid"),
        (
            "grid step huge grid",
            "[grid]\nx = [-100, 100]\ny = [-100, 100]\nstep = 0.01\n",
            "grid",
        ),
        ("grid reversed", "[grid]\nx = [1.5, -1.5]\n", "grid.x"),
        ("grid x nan", "[grid]\nx = [nan, 1.5]\n", "grid.x"),
        ("grid x text", "[grid]\nx = [\"a\", 1.5]\n", "line"),
        ("unknown field", "colour = \"red\"\n", "colour"),
        ("unknown section", "[robots]\npreset = \"ur5e\"\n", "robots"),
        ("height too small", "[patient]\nheight = 0.3\n", "height"),
        ("height nan", "[patient]\nheight = nan\n", "height"),
        ("height text", "[patient]\nheight = \"tall\"\n", "line"),
        (
            "arm lengths too long",
            "[patient]\narm_lengths = [0.3, 0.25, 0.2, 0.1]\n",
            "list of 3",
        ),
        (
            "arm lengths negative",
            "[patient]\narm_lengths = [-0.3, 0.25, 0.2]\n",
            "arm length",
        ),
        (
            "arm lengths zero",
            "[patient]\narm_lengths = [0.3, 0, 0.2]\n",
            "forearm",
        ),
        (
            "arm lengths huge",
            "[patient]\narm_lengths = [3, 0.25, 0.2]\n",
            "arm length",
        ),
        ("side unknown", "[patient]\nside = \"both\"\n", "both"),
        ("robot unknown", "[robot]\npreset = \"ur99\"\n", "ur99"),
        (
            "policy unknown",
            "[station]\nik_policy = \"fast\"\n",
            "fast",
        ),
        (
            "convention unknown",
            "[station]\nconvention = \"mine\"\n",
            "mine",
        ),
        (
            "closure tolerance zero",
            "[station]\nclosure_tolerance_m = 0\n",
            "closure_tolerance_m",
        ),
        (
            "closure tolerance huge",
            "[station]\nclosure_tolerance_m = 1e300\n",
            "closure_tolerance_m",
        ),
        (
            "closure tolerance nan",
            "[station]\nclosure_tolerance_m = nan\n",
            "closure_tolerance_m",
        ),
        (
            "human_q missing",
            "[station]\nhuman_q = \"absent.csv\"\n",
            "absent.csv",
        ),
        (
            "human_q is a folder",
            "[station]\nhuman_q = \"notes\"\n",
            "notes",
        ),
        (
            "human_q is a fifo",
            "[station]\nhuman_q = \"fifo\"\n",
            "fifo",
        ),
        (
            "plane without height",
            "[[plane]]\nname = \"I\"\n",
            "plane[0]",
        ),
        (
            "plane both heights",
            "[[plane]]\nname = \"I\"\nz = 0\nz_arm_lengths = -1\n",
            "plane[0]",
        ),
        (
            "plane nan",
            "[[plane]]\nname = \"I\"\nz = nan\n",
            "plane[0]",
        ),
        (
            "plane names twice",
            "[[plane]]\nname = \"I\"\nz = 0\n[[plane]]\nname = \"I\"\nz = -0.2\n",
            "twice",
        ),
        ("planes empty", "plane = []\n", "plane"),
        (
            "exclusion reversed",
            "[[exclusion]]\nx = [1, -1]\n",
            "exclusion[0].x",
        ),
        (
            "exclusion nan",
            "[[exclusion]]\ny = [nan, 1]\n",
            "exclusion[0].y",
        ),
        (
            "exclusion too long",
            "[[exclusion]]\nz = [0, 1, 2]\n",
            "list of 2",
        ),
        (
            "objective unknown",
            "[[objectives]]\nkind = \"speed\"\n",
            "objectives[0].kind",
        ),
        (
            "objective weight missing",
            "[[objectives]]\nkind = \"weighted\"\n",
            "weight",
        ),
        (
            "objective weight out of range",
            "[[objectives]]\nkind = \"weighted\"\nweight = 2\n",
            "weight",
        ),
        (
            "objective weight on velocity",
            "[[objectives]]\nkind = \"velocity\"\nweight = 0.5\n",
            "weight",
        ),
        ("objectives empty", "objectives = []\n", "objectives"),
        (
            "refine starts zero",
            "[refine]\nstarts = 0\n",
            "refine.starts",
        ),
        (
            "refine starts huge",
            "[refine]\nstarts = 1000000000\n",
            "refine.starts",
        ),
        ("refine starts negative", "[refine]\nstarts = -1\n", "line"),
        (
            "refine tolerance inf",
            "[refine]\nx_tolerance = inf\n",
            "refine.x_tolerance",
        ),
        (
            "refine tolerance zero",
            "[refine]\nf_tolerance = 0\n",
            "refine.f_tolerance",
        ),
        (
            "refine iterations zero",
            "[refine]\nmax_iterations = 0\n",
            "refine.max_iterations",
        ),
        (
            "refine evaluations huge",
            "[refine]\nmax_evaluations = 100000000000\n",
            "refine.max_evaluations",
        ),
        (
            "refine bounds nan",
            "[refine]\nbounds = { x = [nan, 1] }\n",
            "refine.bounds.x",
        ),
        (
            "refine bounds reversed",
            "[refine]\nbounds = { y = [1, -1] }\n",
            "refine.bounds.y",
        ),
        (
            "obstacle negative size",
            "[[obstacle]]\nname = \"desk\"\nkind = \"box\"\nsize = [1.0, -0.5, 0.04]\n",
            "obstacle[0] ('desk').size",
        ),
        (
            "obstacle zero-size box",
            "[[obstacle]]\nname = \"desk\"\nkind = \"box\"\nsize = [1.0, 0.0, 0.04]\n",
            "obstacle[0] ('desk').size",
        ),
        (
            "obstacle nan radius",
            "[[obstacle]]\nname = \"post\"\nkind = \"sphere\"\nradius = nan\n",
            "obstacle[0] ('post').radius",
        ),
        (
            "obstacle unknown kind",
            "[[obstacle]]\nname = \"cone\"\nkind = \"cone\"\nradius = 0.1\n",
            "obstacle[0] ('cone').kind",
        ),
        (
            "obstacle missing length",
            "[[obstacle]]\nname = \"leg\"\nkind = \"cylinder\"\nradius = 0.1\n",
            "obstacle[0] ('leg').length",
        ),
        (
            "obstacle foreign field",
            "[[obstacle]]\nname = \"b\"\nkind = \"sphere\"\nradius = 0.1\nsize = [1, 1, 1]\n",
            "obstacle[0] ('b').size",
        ),
        (
            "obstacle misspelt field",
            "[[obstacle]]\nname = \"b\"\nkind = \"sphere\"\nradus = 0.1\n",
            "radus",
        ),
        (
            "obstacle bad frame",
            "[[obstacle]]\nname = \"b\"\nkind = \"sphere\"\nradius = 0.1\nframe = \"robot\"\n",
            "obstacle[0] ('b').frame",
        ),
        (
            "clearance negative",
            "[station]\ncollision = \"check\"\nclearance_m = -0.01\n",
            "station.clearance_m",
        ),
        (
            "collision mode unknown",
            "[station]\ncollision = \"maybe\"\n",
            "line 7, column 13: unknown variant `maybe`, expected `off` or `check`",
        ),
        (
            "handle too long",
            "[robot]\nhandle_length_m = 2.0\n",
            "robot.handle_length_m",
        ),
        (
            "urdf without its links",
            "[robot]\nurdf = \"r.urdf\"\n",
            "root_link",
        ),
        (
            "urdf missing",
            "[robot]\nurdf = \"gone.urdf\"\nroot_link = \"a\"\ntip_link = \"b\"\n",
            "gone.urdf",
        ),
        ("not toml", "this is not toml\n", "line 6"),
        ("unclosed list", "[grid]\nx = [\n", "line"),
        ("binary", "\u{0}\u{1}\u{2}garbage", "line"),
    ];
    let mut cases = Vec::new();
    for (name, text, needle) in bad {
        let body = if text.starts_with("[grid]") || text.starts_with("name") {
            text.to_string()
        } else {
            format!("{GOOD_SCENARIO}{text}")
        };
        cases.push(
            case(
                &format!("scenario: {name}"),
                &["optimise", "s.toml"],
                2,
                needle,
            )
            .with("s.toml", body),
        );
    }
    // Obstacle files of `map` and `place`.
    for (name, text, needle) in [
        (
            "negative box",
            "[[obstacle]]\nname = \"wall\"\nkind = \"box\"\nsize = [0.1, -1, 1]\n",
            "o.toml: obstacle[0] ('wall').size",
        ),
        (
            "frame given",
            "[[obstacle]]\nname = \"wall\"\nkind = \"sphere\"\nradius = 0.1\nframe = \"patient\"\n",
            "o.toml: obstacle[0] ('wall').frame",
        ),
        ("unknown field", "clearance = 0.1\n", "o.toml: line 1"),
        ("margin nan", "clearance_m = nan\n", "clearance_m"),
    ] {
        cases.push(
            case(
                &format!("obstacles file: {name}"),
                &["map", "--step", "0.3", "--obstacles", "o.toml"],
                2,
                needle,
            )
            .with("o.toml", text),
        );
    }
    // A URDF robot whose collision mesh is missing: the URDF file, the link and the mesh named.
    let mesh_urdf = ur5e_urdf().replacen(
        "<link name=\"base_link\"/>",
        "<link name=\"base_link\"><collision><geometry><mesh filename=\"meshes/base.stl\"/></geometry></collision></link>",
        1,
    );
    cases.push(
        case(
            "scenario: urdf mesh missing",
            &["optimise", "s.toml"],
            2,
            "r.urdf: link 'base_link' collision 0: mesh 'meshes/base.stl'",
        )
        .with(
            "s.toml",
            format!("{GOOD_SCENARIO}[robot]\nurdf = \"r.urdf\"\nroot_link = \"base_link\"\ntip_link = \"tool0\"\n[station]\ncollision = \"check\"\n"),
        )
        .with("r.urdf", mesh_urdf),
    );
    cases.push(
        case("scenario: not UTF-8", &["optimise", "s.toml"], 2, "UTF-8")
            .with("s.toml", vec![0xff, 0xfe, 0x00, 0x41]),
    );
    cases.push(case(
        "scenario: missing",
        &["optimise", "absent.toml"],
        2,
        "absent.toml",
    ));
    cases.push(case(
        "scenario: a folder",
        &["optimise", "notes"],
        2,
        "notes",
    ));
    cases.push(case("scenario: a fifo", &["optimise", "fifo"], 2, "fifo"));
    cases.push(case(
        "scenario: a device",
        &["optimise", "/dev/zero"],
        2,
        "/dev/zero",
    ));
    cases
}

/// Exercise configurations.
fn config_cases() -> Vec<Case> {
    let bad: Vec<(&str, &str, &str)> = vec![
        ("mass too light (unstable)", "mass_kg = 0.05\n", "mass_kg"),
        ("mass zero", "mass_kg = 0\n", "mass_kg"),
        ("mass negative", "mass_kg = -1\n", "mass_kg"),
        (
            "damping nan",
            "damping_n_s_per_m = nan\n",
            "damping_n_s_per_m",
        ),
        (
            "stiffness unstable",
            "k_max_n_per_m = 1e9\n",
            "k_max_n_per_m",
        ),
        ("rate huge", "rate_hz = 1e9\n", "rate_hz"),
        ("rate tiny", "rate_hz = 1\n", "rate_hz"),
        ("rate inf", "rate_hz = inf\n", "rate_hz"),
        (
            "return duration huge",
            "return_duration_s = 1e300\n",
            "return_duration_s",
        ),
        ("guided time huge", "max_guided_s = 1e9\n", "max_guided_s"),
        (
            "repetitions huge",
            "repetitions = 1000000000\n",
            "repetitions",
        ),
        ("repetitions zero", "repetitions = 0\n", "repetitions"),
        ("repetitions negative", "repetitions = -3\n", "line"),
        (
            "repetitions × time too long",
            "repetitions = 1000\nmax_guided_s = 3600\nrate_hz = 10000\n",
            "repetitions",
        ),
        (
            "start too long",
            "start = [0.4, -0.15, 0.2, 9]\n",
            "list of 3",
        ),
        ("target too short", "target = [0.4, 0.15]\n", "list of 3"),
        ("start nan", "start = [nan, 0, 0]\n", "start"),
        (
            "target equals start",
            "start = [0, 0, 0]\ntarget = [0, 0, 0]\n",
            "target",
        ),
        (
            "arrival tolerance beyond the line",
            "arrival_tolerance_m = 0.5\n",
            "arrival_tolerance_m",
        ),
        ("gain negative", "gain = -0.5\n", "gain"),
        (
            "setup negative",
            "setup_relaxed_s = -5\n",
            "setup_relaxed_s",
        ),
        ("setup push nan", "setup_push_s = nan\n", "setup_push_s"),
        ("setup too long", "setup_push_s = 1e6\n", "setup_push_s"),
        ("sigma zero", "sigma = 0\n", "sigma"),
        ("saturation inf", "saturation_n = inf\n", "saturation_n"),
        ("mode unknown", "mode = \"extreme\"\n", "extreme"),
        ("unknown field", "colour = 1\n", "colour"),
        ("not toml", "= = =\n", "line"),
    ];
    let mut cases = Vec::new();
    for (name, text, needle) in bad {
        cases.push(
            case(
                &format!("config: {name}"),
                &[
                    "simulate",
                    "--config",
                    "c.toml",
                    "--reps",
                    "1",
                    "--out",
                    "keep.mcap",
                ],
                2,
                needle,
            )
            .with("c.toml", text),
        );
    }
    // The same configurations also fail a cohort before anything is written.
    for (name, text, needle) in [
        ("mass too light (unstable)", "mass_kg = 0.05\n", "mass_kg"),
        ("rate huge", "rate_hz = 1e9\n", "rate_hz"),
    ] {
        cases.push(
            case(
                &format!("cohort config: {name}"),
                &[
                    "simulate", "--cohort", "2", "--reps", "1", "--config", "c.toml", "--out",
                    "cohort",
                ],
                2,
                needle,
            )
            .with("c.toml", text),
        );
    }
    cases.push(case(
        "config: missing",
        &["simulate", "--config", "absent.toml", "--out", "x.mcap"],
        2,
        "absent.toml",
    ));
    cases
}

/// The UR5e URDF shipped with the kinematics crate.
fn ur5e_urdf() -> &'static str {
    kinematics::preset::urdf("ur5e").expect("shipped").0
}

/// URDF files.
fn urdf_cases() -> Vec<Case> {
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
fn csv_cases() -> Vec<Case> {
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
fn log_cases() -> Vec<Case> {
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

/// Output targets that must never be replaced, and --out folders that must be left alone.
fn output_cases() -> Vec<Case> {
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
    // Plane names that map to one file name.
    cases.push(
        case("optimise: plane names that collide as file names", &["optimise", "s.toml", "--out", "o"], 2, "both named")
            .with("s.toml", format!("{GOOD_SCENARIO}[refine]\nenabled = false\n[[plane]]\nname = \"a b\"\nz = 0\n[[plane]]\nname = \"a_b\"\nz = -0.2\n")),
    );
    cases
}

/// Commands run with no solution or nothing to do: exit 1, with the reason.
fn failure_cases() -> Vec<Case> {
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

#[test]
fn bad_input_suite() {
    let mut cases = Vec::new();
    cases.extend(generated_list_cases());
    cases.extend(scalar_cases());
    cases.extend(scenario_cases());
    cases.extend(config_cases());
    cases.extend(urdf_cases());
    cases.extend(csv_cases());
    cases.extend(log_cases());
    cases.extend(output_cases());
    cases.extend(failure_cases());
    assert!(cases.len() >= 300, "{} cases", cases.len());
    eprintln!("{} bad-input cases", cases.len());
    let failures: Vec<String> = std::thread::scope(|s| {
        let chunks: Vec<&[Case]> = cases.chunks(cases.len().div_ceil(4)).collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| s.spawn(move || chunk.iter().filter_map(check).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
