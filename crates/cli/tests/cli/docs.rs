//! The figures the documentation quotes from the tool are the tool's: every block of a doc page
//! that follows a marker
//!
//! ```text
//! <!-- rehab-layout: ARGS [| head N] [| tail N] [| grep TEXT] -->
//! ```
//!
//! (a fenced block right after it) is the output of `rehab-layout ARGS`, run in the repository's
//! root, through the filters; and everything between
//!
//! ```text
//! <!-- command: SCRIPT ARGS --> … <!-- end -->
//! ```
//!
//! is the output of a script of the repository that runs the tool (a table, for instance; the
//! script finds the binary in `$REHAB_LAYOUT`). Elapsed times (`1.23 s`) are not compared. A page that no longer
//! matches fails here; `REHAB_LAYOUT_UPDATE_DOCS=1 cargo test --release -p rehab-layout --test cli
//! docs` (scripts/update-docs.sh) rewrites the blocks from the current tool.
//!
//! The pages are the repository's (README.md, docs/*.md): a crate unpacked from its package has
//! none, and the check says so and passes there.

use crate::harness::bin;
use std::path::{Path, PathBuf};

const MARKER: &str = "<!-- rehab-layout: ";
const SCRIPT: &str = "<!-- command: ";
const END: &str = "<!-- end -->";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The pages that may hold markers.
fn pages(root: &Path) -> Vec<PathBuf> {
    let mut out = vec![root.join("README.md")];
    if let Ok(dir) = std::fs::read_dir(root.join("docs")) {
        let mut docs: Vec<PathBuf> = dir
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "md"))
            .collect();
        docs.sort();
        out.extend(docs);
    }
    out.retain(|p| p.exists());
    out
}

/// Elapsed times vary between runs: `12.3 s` and `0.45 s` become `<t> s`.
fn without_times(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let starts_number =
            chars[i].is_ascii_digit() && (i == 0 || !chars[i - 1].is_alphanumeric());
        if starts_number {
            let mut j = i;
            while j < chars.len() && (chars[j].is_ascii_digit() || chars[j] == '.') {
                j += 1;
            }
            let unit: String = chars[j..chars.len().min(j + 3)].iter().collect();
            let is_time =
                unit.starts_with(" s") && !unit[2..].starts_with(|c: char| c.is_alphanumeric());
            if is_time && chars[i..j].contains(&'.') {
                out.push_str("<t>");
                i = j;
                continue;
            }
        }
        out.push(chars[i]);
        i += 1;
    }
    out
}

/// The command's output through the marker's filters.
fn output_of(spec: &str, root: &Path) -> Result<String, String> {
    let mut parts = spec.split(" | ");
    let args: Vec<&str> = parts.next().unwrap_or("").split_whitespace().collect();
    let out = bin()
        .current_dir(root)
        .args(&args)
        .output()
        .map_err(|e| format!("{spec}: {e}"))?;
    if !out.status.success() && out.status.code() != Some(1) {
        return Err(format!(
            "{spec}: exit {:?}: {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let mut lines: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    for filter in parts {
        let (name, value) = filter.trim().split_once(' ').unwrap_or((filter.trim(), ""));
        match name {
            "head" => lines.truncate(value.parse().map_err(|_| format!("{spec}: head N"))?),
            "tail" => {
                let n: usize = value.parse().map_err(|_| format!("{spec}: tail N"))?;
                lines = lines.split_off(lines.len().saturating_sub(n));
            }
            "grep" => lines.retain(|l| l.contains(value)),
            other => return Err(format!("{spec}: unknown filter '{other}'")),
        }
    }
    Ok(lines.join("\n") + "\n")
}

/// A script's output, run in the repository's root with the binary in `$REHAB_LAYOUT`.
fn script_output(spec: &str, root: &Path) -> Result<String, String> {
    let words: Vec<&str> = spec.split_whitespace().collect();
    let (program, args) = words.split_first().ok_or("an empty command")?;
    let out = std::process::Command::new(program)
        .args(args)
        .current_dir(root)
        .env("REHAB_LAYOUT", env!("CARGO_BIN_EXE_rehab-layout"))
        .output()
        .map_err(|e| format!("{spec}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{spec}: exit {:?}: {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Checks (or, with `update`, rewrites) every `command:` section of `text`.
fn check_scripts(text: &str, root: &Path, name: &str, update: bool) -> (String, Vec<String>) {
    let mut out = String::new();
    let mut problems = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find(SCRIPT) {
        let (before, from) = rest.split_at(at);
        out.push_str(before);
        let end = from.find("-->").expect("a marker ends with -->");
        let spec = from[SCRIPT.len()..end].trim().to_string();
        let body_start = end + 3 + from[end + 3..].find('\n').map_or(0, |i| i + 1);
        let close = from
            .find(END)
            .expect("a command: section ends with <!-- end -->");
        let old = &from[body_start..close];
        out.push_str(&from[..body_start]);
        match script_output(&spec, root) {
            Ok(new) => {
                if without_times(&new) != without_times(old) {
                    problems.push(format!(
                        "{name}: `{spec}` prints\n{new}but the page says\n{old}"
                    ));
                }
                out.push_str(if update { &new } else { old });
            }
            Err(e) => {
                problems.push(format!("{name}: {e}"));
                out.push_str(old);
            }
        }
        rest = &from[close..];
    }
    out.push_str(rest);
    (out, problems)
}

/// Checks (or, with `update`, rewrites) every marked block of `text`; returns the new text and
/// the blocks that differ.
fn check_page(text: &str, root: &Path, name: &str, update: bool) -> (String, Vec<String>) {
    let mut out = String::new();
    let mut problems = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find(MARKER) {
        let (before, from) = rest.split_at(at);
        out.push_str(before);
        let end = from.find("-->").expect("a marker ends with -->");
        let spec = from[MARKER.len()..end].trim().to_string();
        let after_marker = &from[end + 3..];
        // The fenced block right after the marker.
        let open = after_marker
            .find("```")
            .expect("a fenced block after the marker");
        let body_start = open + after_marker[open..].find('\n').expect("a fence line") + 1;
        let close = body_start
            + after_marker[body_start..]
                .find("```")
                .expect("a closing fence");
        let old = &after_marker[body_start..close];
        out.push_str(&from[..end + 3]);
        out.push_str(&after_marker[..body_start]);
        match output_of(&spec, root) {
            Ok(new) => {
                if without_times(&new) != without_times(old) {
                    problems.push(format!(
                        "{name}: `rehab-layout {spec}` prints\n{new}but the page says\n{old}"
                    ));
                }
                out.push_str(if update { &new } else { old });
            }
            Err(e) => {
                problems.push(format!("{name}: {e}"));
                out.push_str(old);
            }
        }
        rest = &after_marker[close..];
    }
    out.push_str(rest);
    (out, problems)
}

#[test]
fn every_figure_a_page_quotes_from_the_tool_is_what_the_tool_prints() {
    let root = root();
    let pages = pages(&root);
    if !root.join("docs").exists() {
        eprintln!("no docs/ here (a packaged crate): nothing to check");
        return;
    }
    let update = std::env::var_os("REHAB_LAYOUT_UPDATE_DOCS").is_some();
    let mut blocks = 0;
    let mut problems = Vec::new();
    for page in &pages {
        let text = std::fs::read_to_string(page).unwrap();
        blocks += text.matches(MARKER).count() + text.matches(SCRIPT).count();
        let name = page
            .strip_prefix(&root)
            .unwrap_or(page)
            .display()
            .to_string();
        let (new, mut found) = check_page(&text, &root, &name, update);
        let (new, mut from_scripts) = check_scripts(&new, &root, &name, update);
        found.append(&mut from_scripts);
        if update && new != text {
            std::fs::write(page, new).unwrap();
        }
        problems.append(&mut found);
    }
    assert!(blocks >= 3, "only {blocks} marked blocks in the pages");
    if !update {
        assert!(
            problems.is_empty(),
            "{} block(s) no longer match (scripts/update-docs.sh rewrites them):\n{}",
            problems.len(),
            problems.join("\n")
        );
    }
}

/// The README's pictures: the command that draws each (`{dir}` a fresh folder), the file it
/// writes there, and where the picture is kept.
const PICTURES: [(&str, &str, &str); 2] = [
    (
        "optimise data/scenarios/clinic-h170.toml --out {dir}/o",
        "o/plane-I-force.svg",
        "docs/images/clinic-plane-I-force.svg",
    ),
    (
        "scene data/scenarios/clinic-h170.toml --base -0.1418,1.1403,0.0032 --pose A --svg {dir}/station.svg",
        "station.svg",
        "docs/images/clinic-station.svg",
    ),
];

#[test]
fn the_readmes_pictures_are_what_the_tool_draws_today() {
    let root = root();
    if !root.join("docs").exists() {
        eprintln!("no docs/ here (a packaged crate): nothing to check");
        return;
    }
    let update = std::env::var_os("REHAB_LAYOUT_UPDATE_DOCS").is_some();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let mut stale = Vec::new();
    for (command, made, kept) in PICTURES {
        assert!(readme.contains(kept), "README.md shows {kept}");
        let tmp = crate::harness::temp_dir();
        let d = tmp.path().display().to_string();
        let args: Vec<String> = command
            .split_whitespace()
            .map(|a| a.replace("{dir}", &d))
            .collect();
        let out = bin().current_dir(&root).args(&args).output().unwrap();
        assert!(
            out.status.success(),
            "{command}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let new = std::fs::read(tmp.path().join(made)).unwrap();
        let path = root.join(kept);
        if std::fs::read(&path).ok().as_deref() != Some(&new[..]) {
            if update {
                std::fs::write(&path, &new).unwrap();
            } else {
                stale.push(format!("{kept} (from `rehab-layout {command}`)"));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "pictures no longer what the tool draws (scripts/update-docs.sh redraws them): {}",
        stale.join(", ")
    );
}

#[test]
fn elapsed_times_are_masked_and_nothing_else() {
    assert_eq!(without_times("took 1.25 s on 2"), "took <t> s on 2");
    assert_eq!(without_times("(0.05 s)"), "(<t> s)");
    assert_eq!(without_times("0.8638 at 3 s"), "0.8638 at 3 s");
    assert_eq!(without_times("v2.5 s"), "v2.5 s");
    assert_eq!(without_times("1.5 step"), "1.5 step");
}
