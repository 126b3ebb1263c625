//! docs/cluster.md's recipes, run as written: the page's blocks (the study, `heights.sh`,
//! `merge.sh`, the submission, the GNU parallel lines) are taken from the page itself and run —
//! on a real single-node Slurm cluster (Debian's slurm-wlm and munge, started on localhost by
//! `scripts/slurm-local.sh`), and with GNU parallel — and the merged folder is compared with the
//! unsharded run, row for row. Where the cluster's programs are missing (or the test does not
//! run as root, which the daemons need) the test says so and passes: CI installs them
//! (`.ci/run`).

use crate::harness::{ok_in, temp_dir};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The page's blocks: `<!-- file: NAME -->` and `<!-- run: NAME -->` each before a fenced block.
fn blocks(kind: &str) -> Vec<(String, String)> {
    let page = std::fs::read_to_string(root().join("docs/cluster.md")).expect("docs/cluster.md");
    let marker = format!("<!-- {kind}: ");
    let mut out = Vec::new();
    let mut rest = page.as_str();
    while let Some(at) = rest.find(&marker) {
        let from = &rest[at + marker.len()..];
        let end = from.find(" -->").unwrap();
        let name = from[..end].to_string();
        let fence = from.find("```").unwrap();
        let body_start = fence + from[fence..].find('\n').unwrap() + 1;
        let body_end = body_start + from[body_start..].find("```").unwrap();
        out.push((name, from[body_start..body_end].to_string()));
        rest = &from[body_end..];
    }
    out
}

/// Whether the repository is here: a crate unpacked from its package has neither
/// docs/cluster.md nor scripts/slurm-local.sh, and its tests then have nothing to run.
fn repository_here() -> bool {
    let here =
        root().join("docs/cluster.md").exists() && root().join("scripts/slurm-local.sh").exists();
    if !here {
        eprintln!("skipped: no docs/cluster.md or scripts/ here (a packaged crate)");
    }
    here
}

fn on_path(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// A folder with the page's files, and a `bin/` whose `rehab-layout` is the binary under test.
fn workspace() -> (tempfile::TempDir, String) {
    let tmp = temp_dir();
    let dir = tmp.path();
    for (name, body) in blocks("file") {
        let path = dir.join(&name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, body).unwrap();
    }
    std::fs::create_dir(dir.join("bin")).unwrap();
    std::os::unix::fs::symlink(
        env!("CARGO_BIN_EXE_rehab-layout"),
        dir.join("bin/rehab-layout"),
    )
    .unwrap();
    let path = format!(
        "{}:{}",
        dir.join("bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    (tmp, path)
}

/// The rows of a `cases.jsonl` without their wall times.
fn rows(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("time_s");
            v
        })
        .collect()
}

/// The unsharded run of the page's study.
fn unsharded(dir: &Path) -> Vec<serde_json::Value> {
    ok_in(dir, &["batch", "studies/heights.toml", "--out", "whole"]);
    rows(&dir.join("whole/cases.jsonl"))
}

fn shell(dir: &Path, path: &str, script: &str, env: &[(&str, &str)]) -> String {
    let mut c = Command::new("bash");
    c.args(["-euo", "pipefail", "-c", script])
        .current_dir(dir)
        .env("PATH", path);
    for (k, v) in env {
        c.env(k, v);
    }
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{script}\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Stops the test cluster when dropped.
struct Cluster {
    dir: PathBuf,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(root().join("scripts/slurm-local.sh"))
            .arg("stop")
            .arg(&self.dir)
            .status();
    }
}

#[test]
fn the_slurm_recipe_runs_as_written_and_its_merge_equals_the_unsharded_run() {
    if !repository_here() {
        return;
    }
    let missing: Vec<&str> = ["sbatch", "slurmctld", "slurmd", "munged"]
        .into_iter()
        .filter(|p| !on_path(p) && !Path::new("/usr/sbin").join(p).exists())
        .collect();
    if !missing.is_empty() || !is_root() {
        eprintln!(
            "skipped: no single-node Slurm here (missing {missing:?}, root: {}); `apt-get install slurm-wlm munge` and run as root",
            is_root()
        );
        return;
    }
    let (tmp, path) = workspace();
    let dir = tmp.path();
    // The cluster, in a folder of its own.
    let cluster = temp_dir();
    let started = Command::new("bash")
        .arg(root().join("scripts/slurm-local.sh"))
        .arg("start")
        .arg(cluster.path())
        .output()
        .unwrap();
    assert!(
        started.status.success(),
        "the cluster did not start: {}",
        String::from_utf8_lossy(&started.stderr)
    );
    let _stop = Cluster {
        dir: cluster.path().to_path_buf(),
    };
    let conf = cluster.path().join("slurm.conf");
    let conf = conf.to_str().unwrap();
    let submit = blocks("run")
        .into_iter()
        .find(|(n, _)| n == "slurm")
        .expect("the page's submission block")
        .1;
    let ids: Vec<String> = shell(dir, &path, &submit, &[("SLURM_CONF", conf)])
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(
        ids.len(),
        1,
        "the merge job's id (the array's is kept in $array): {ids:?}"
    );
    // Wait for the merge job to leave the queue.
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        let q = shell(dir, &path, "squeue -h -o %i", &[("SLURM_CONF", conf)]);
        if q.trim().is_empty() {
            break;
        }
        assert!(Instant::now() < deadline, "the jobs did not finish: {q}");
        std::thread::sleep(Duration::from_millis(500));
    }
    for k in 1..=4 {
        let log = dir.join(format!("logs/heights-{k}.out"));
        assert!(log.exists(), "task {k} wrote no log (it did not start)");
    }
    let merged = dir.join("results/heights/cases.jsonl");
    assert!(
        merged.exists(),
        "no merge: {}",
        std::fs::read_to_string(dir.join("logs/heights-merge.out")).unwrap_or_default()
    );
    let whole = unsharded(dir);
    assert_eq!(whole.len(), 8);
    assert_eq!(rows(&merged), whole);
    // Task 3 resubmitted alone continues its shard: after it, the merge is unchanged.
    std::fs::write(dir.join("results/shard-3/cases.jsonl"), "").unwrap();
    let again = shell(
        dir,
        &path,
        "sbatch --parsable --wait --array=3 heights.sh",
        &[("SLURM_CONF", conf)],
    );
    assert!(!again.trim().is_empty());
    ok_in(
        dir,
        &[
            "merge",
            "results/shard-1",
            "results/shard-2",
            "results/shard-3",
            "results/shard-4",
            "--out",
            "results/again",
        ],
    );
    assert_eq!(rows(&dir.join("results/again/cases.jsonl")), whole);
}

#[test]
fn the_gnu_parallel_recipe_runs_as_written_and_its_merge_equals_the_unsharded_run() {
    if !repository_here() {
        return;
    }
    if !on_path("parallel") {
        eprintln!("skipped: no GNU parallel here (`apt-get install parallel`)");
        return;
    }
    let (tmp, path) = workspace();
    let dir = tmp.path();
    let recipe = blocks("run")
        .into_iter()
        .find(|(n, _)| n == "parallel")
        .expect("the page's parallel block")
        .1;
    shell(dir, &path, &recipe, &[]);
    assert_eq!(rows(&dir.join("heights/cases.jsonl")), unsharded(dir));
}
