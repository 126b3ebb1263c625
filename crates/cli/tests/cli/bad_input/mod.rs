//! The table-driven bad-input suite: every command and every file kind fed what an
//! adversarial user would type. Each case runs the binary in a fresh folder holding a few
//! good files, with a deadline, and asserts
//!
//! * the exit code (2 for bad input, 1 for a run that cannot succeed),
//! * one line on stderr naming the input (clap's own usage errors keep their standard form),
//! * no panic, no death by signal, no hang (30 s),
//! * every file that was there before is still there, unchanged, and nothing else is left
//!   (no temporary file, no half-written output).

mod files;
mod lists;
mod outputs;
mod scenarios;

use crate::harness::bin;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A small scenario that every scenario case starts from.
pub(crate) const GOOD_SCENARIO: &str =
    "name = \"t\"\n[grid]\nx = [-0.2, 0.2]\ny = [1.0, 1.1]\nstep = 0.1\n";

/// A case: the arguments (`{dir}` is the case's folder), the files to create first, the
/// expected exit code and a piece of text stderr must contain.
pub(crate) struct Case {
    name: String,
    args: Vec<String>,
    files: Vec<(String, Vec<u8>)>,
    code: i32,
    needle: String,
}

pub(crate) fn case(name: &str, args: &[&str], code: i32, needle: &str) -> Case {
    Case {
        name: name.to_string(),
        args: args.iter().map(|s| s.to_string()).collect(),
        files: Vec::new(),
        code,
        needle: needle.to_string(),
    }
}

impl Case {
    pub(crate) fn with(mut self, file: &str, content: impl Into<Vec<u8>>) -> Self {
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

pub(crate) fn good_log() -> Vec<u8> {
    static LOG: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    LOG.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("good.mcap");
        let out = bin()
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
    let mut child = bin()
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
    // Messages are for people: no Rust debug output (`Some(…)`, `Shard { k: 2, n: 4 }`,
    // `Aggregate::Min`).
    if let Some(tell) = ["Some(", "{ ", "::"].iter().find(|t| err.contains(*t)) {
        return Some(format!("{}: debug formatting ({tell}) in: {err}", c.name));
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

#[test]
fn bad_input_suite() {
    let mut cases = Vec::new();
    cases.extend(lists::generated_list_cases());
    cases.extend(lists::scalar_cases());
    cases.extend(scenarios::scenario_cases());
    cases.extend(scenarios::config_cases());
    cases.extend(files::urdf_cases());
    cases.extend(files::csv_cases());
    cases.extend(files::log_cases());
    cases.extend(outputs::output_cases());
    cases.extend(outputs::failure_cases());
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
