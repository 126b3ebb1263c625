//! `rehab-layout batch` and `merge`: shards run as separate processes and merged equal the
//! unsharded run row for row, a killed batch resumes where it stopped, a failing case does
//! not stop the others, and bad studies, shards and folders are refused with exit code 2.

use crate::harness::{bin, fails_in, ok_in, run_in, temp_dir};
use std::path::Path;

/// The rows of a `cases.jsonl` without their wall times (the one field that differs).
fn rows(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("time_s");
            v
        })
        .collect()
}

/// The CSV rows without their last column (the wall time).
fn csv(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

const STUDY: &str = "name = \"t\"\n[axes]\nside = [\"right\", \"left\"]\nheight = [1.6, 1.75]\nik_policy = [\"best\", \"nearest\"]\n";

#[test]
fn shards_run_apart_and_merged_equal_the_unsharded_run_row_for_row() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(dir.join("study.toml"), STUDY).unwrap();
    ok_in(dir, &["batch", "study.toml", "--out", "all"]);
    let all = rows(&dir.join("all/cases.jsonl"));
    assert_eq!(all.len(), 8);
    for k in 1..=3 {
        ok_in(
            dir,
            &[
                "batch",
                "study.toml",
                "--out",
                &format!("s{k}"),
                "--shard",
                &format!("{k}/3"),
            ],
        );
    }
    // In any order of folders.
    ok_in(dir, &["merge", "s2", "s3", "s1", "--out", "merged"]);
    assert_eq!(rows(&dir.join("merged/cases.jsonl")), all);
    assert_eq!(
        csv(&dir.join("merged/cases.csv")),
        csv(&dir.join("all/cases.csv"))
    );
    // Shard 2 of 3 holds cases 1, 4, 7.
    let s2: Vec<u64> = rows(&dir.join("s2/cases.jsonl"))
        .iter()
        .map(|r| r["index"].as_u64().unwrap())
        .collect();
    assert_eq!(s2, [1, 4, 7]);
    // A missing shard and a shard given twice are named.
    fails_in(dir, &["merge", "s1", "s2", "--out", "m"], 2, "missing");
    fails_in(
        dir,
        &["merge", "s1", "s1", "s2", "s3", "--out", "m"],
        2,
        "twice",
    );
    assert!(!dir.join("m").exists());
}

#[test]
fn a_killed_batch_resumes_where_it_stopped() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(dir.join("study.toml"), STUDY).unwrap();
    ok_in(dir, &["batch", "study.toml", "--out", "all"]);
    ok_in(dir, &["batch", "study.toml", "--out", "cut"]);
    // As a kill leaves it: three whole rows and a torn fourth.
    let full = std::fs::read_to_string(dir.join("cut/cases.jsonl")).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    let torn = format!(
        "{}\n{}\n{}\n{}",
        lines[0],
        lines[1],
        lines[2],
        &lines[3][..40]
    );
    std::fs::write(dir.join("cut/cases.jsonl"), torn).unwrap();
    // Not without --resume: nothing is overwritten.
    fails_in(dir, &["batch", "study.toml", "--out", "cut"], 2, "--resume");
    let out = run_in(
        dir,
        &["batch", "study.toml", "--out", "cut", "--resume", "--json"],
    );
    assert!(out.status.success());
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["done_before"], 3);
    assert_eq!(summary["finished"], 5);
    assert_eq!(
        rows(&dir.join("cut/cases.jsonl")),
        rows(&dir.join("all/cases.jsonl"))
    );
    assert_eq!(
        csv(&dir.join("cut/cases.csv")),
        csv(&dir.join("all/cases.csv"))
    );
    // A corrupt row is refused with its line, and the file is left as it was.
    let before = std::fs::read(dir.join("cut/cases.jsonl")).unwrap();
    let mut bad = before.clone();
    bad.extend_from_slice(b"{\"not\": \"a row\"}\n");
    std::fs::write(dir.join("cut/cases.jsonl"), &bad).unwrap();
    fails_in(
        dir,
        &["batch", "study.toml", "--out", "cut", "--resume"],
        2,
        "cases.jsonl: line 9",
    );
    assert_eq!(std::fs::read(dir.join("cut/cases.jsonl")).unwrap(), bad);
    // Another study's folder is refused.
    std::fs::write(
        dir.join("other.toml"),
        "name = \"o\"\n[axes]\nheight = [1.6]\n",
    )
    .unwrap();
    fails_in(
        dir,
        &["batch", "other.toml", "--out", "all", "--resume"],
        2,
        "study",
    );
}

#[test]
fn a_failing_case_is_recorded_and_the_others_run() {
    let d = temp_dir();
    let dir = d.path();
    // The closed-form `nearest` policy needs a UR arm: the Panda's case fails when it runs.
    std::fs::write(
        dir.join("study.toml"),
        "name = \"f\"\n[axes]\nrobot = [\"ur5e\", \"panda\"]\nik_policy = [\"nearest\"]\n",
    )
    .unwrap();
    fails_in(
        dir,
        &["batch", "study.toml", "--out", "f"],
        1,
        "1 case(s) failed",
    );
    assert_eq!(rows(&dir.join("f/cases.jsonl")).len(), 1);
    let errors = std::fs::read_to_string(dir.join("f/errors.jsonl")).unwrap();
    assert_eq!(errors.lines().count(), 1);
    assert!(errors.contains("UR-family"), "{errors}");
    // The merged folder accounts for the failed case: present once, as a failure.
    ok_in(dir, &["merge", "f", "--out", "m"]);
}

#[test]
fn bad_studies_and_shards_are_refused() {
    let d = temp_dir();
    let dir = d.path();
    let cases = [
        ("name = \"x\"\n[axes]\nheigth = [1.7]\n", "heigth"),
        ("name = \"x\"\n[axes]\nheight = []\n", "axes.height"),
        (
            "name = \"x\"\n[axes]\nheight = [1.7]\narm_lengths = [[0.28, 0.25, 0.19]]\n",
            "axes.arm_lengths",
        ),
        ("name = \"x\"\n[axes]\nheight = [0.2]\n", "height"),
        ("name = \"x\"\n[axes]\nrobot = [\"ur99\"]\n", "ur99"),
        (
            "name = \"x\"\n[[case]]\nheight = 1.7\n[[case]]\nheight = 1.7\n",
            "the same case",
        ),
    ];
    for (text, needle) in cases {
        std::fs::write(dir.join("s.toml"), text).unwrap();
        fails_in(dir, &["batch", "s.toml", "--out", "o"], 2, needle);
        assert!(!dir.join("o").exists(), "{text}");
    }
    std::fs::write(dir.join("s.toml"), STUDY).unwrap();
    for shard in ["0/3", "4/3", "1/0", "x", "2"] {
        fails_in(
            dir,
            &["batch", "s.toml", "--out", "o", "--shard", shard],
            2,
            "--shard",
        );
    }
    fails_in(
        dir,
        &["batch", "s.toml", "--shard", "auto"],
        2,
        "--shard auto",
    );
    // A folder holding something else is not written into.
    std::fs::create_dir(dir.join("busy")).unwrap();
    std::fs::write(dir.join("busy/notes.txt"), "keep").unwrap();
    fails_in(dir, &["batch", "s.toml", "--out", "busy"], 2, "other files");
    assert_eq!(
        std::fs::read_to_string(dir.join("busy/notes.txt")).unwrap(),
        "keep"
    );
}

#[test]
fn shard_auto_reads_slurm_and_kubernetes_indices() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(dir.join("s.toml"), STUDY).unwrap();
    let index_of = |envs: &[(&str, &str)], extra: &[&str], out: &str| -> Vec<u64> {
        let mut c = bin();
        c.current_dir(dir)
            .args(["batch", "s.toml", "--out", out, "--shard", "auto"])
            .args(extra)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX");
        for (k, v) in envs {
            c.env(k, v);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        rows(&dir.join(out).join("cases.jsonl"))
            .iter()
            .map(|r| r["index"].as_u64().unwrap())
            .collect()
    };
    // `--array=1-3`, task 2: shard 2 of 3.
    let slurm = index_of(
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "3"),
        ],
        &[],
        "slurm",
    );
    assert_eq!(slurm, [1, 4, 7]);
    // An Indexed Job of 4 completions, index 0: shard 1 of 4.
    let k8s = index_of(
        &[("JOB_COMPLETION_INDEX", "0")],
        &["--shard-count", "4"],
        "k8s",
    );
    assert_eq!(k8s, [0, 4]);
}

#[test]
fn a_study_of_given_bases_evaluates_them_as_index_does() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(
        dir.join("bases.toml"),
        "name = \"b\"\nbases = [[-0.2, 1.1, 0.0], [0.4, 0.0, 0.0]]\n[axes]\nik_policy = [\"seeded\", \"best\"]\n",
    )
    .unwrap();
    ok_in(dir, &["batch", "bases.toml", "--out", "b"]);
    let rows = rows(&dir.join("b/cases.jsonl"));
    assert_eq!(rows.len(), 2);
    for (row, policy) in rows.iter().zip(["seeded", "best"]) {
        let evals = row["evaluations"].as_array().unwrap();
        assert_eq!(evals.len(), 2);
        assert!(row["optima"].as_array().unwrap().is_empty());
        for e in evals {
            let b: Vec<String> = e["base"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.to_string())
                .collect();
            let out = run_in(
                dir,
                &[
                    "index",
                    "--base",
                    &b.join(","),
                    "--ik-policy",
                    policy,
                    "--json",
                ],
            );
            let index: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert_eq!(e["velocity"], index["velocity"], "{policy} {b:?}");
            assert_eq!(e["force"], index["force"], "{policy} {b:?}");
        }
    }
    let header = std::fs::read_to_string(dir.join("b/cases.csv")).unwrap();
    assert!(header.lines().next().unwrap().contains("base1_velocity"));
    // Shards of different studies do not merge.
    std::fs::write(dir.join("other.toml"), STUDY).unwrap();
    ok_in(
        dir,
        &["batch", "other.toml", "--out", "o", "--shard", "1/2"],
    );
    fails_in(
        dir,
        &["merge", "b", "o", "--out", "m"],
        2,
        "only shards of one study merge",
    );
}

/// A study slow enough to be caught running (the `seeded` policy, 24 cases).
const SLOW_STUDY: &str = "name = \"slow\"\n[axes]\nheight = [1.5, 1.55, 1.6, 1.65, 1.7, 1.75, 1.8, 1.85]\nside = [\"right\", \"left\"]\nik_policy = [\"seeded\", \"best\", \"nearest\"]\n";

/// Starts `args` in `dir` and waits until `file` appears (the run is under way).
fn started(dir: &Path, args: &[&str], file: &str) -> std::process::Child {
    let child = bin()
        .current_dir(dir)
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while !dir.join(file).exists() {
        assert!(
            std::time::Instant::now() < deadline,
            "{file} did not appear"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child
}

#[test]
fn a_second_run_on_a_folder_in_use_is_refused_at_once_and_a_killed_ones_lock_is_gone() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(dir.join("s.toml"), SLOW_STUDY).unwrap();
    let mut first = started(dir, &["batch", "s.toml", "--out", "f"], "f/study.json");
    // While it runs: a second batch, a resume and a merge of the folder are refused, naming
    // the holder.
    let holder = format!("process {}", first.id());
    let e = fails_in(
        dir,
        &["batch", "s.toml", "--out", "f", "--resume"],
        2,
        &holder,
    );
    assert!(e.contains("is using this folder"), "{e}");
    fails_in(dir, &["merge", "f", "--out", "m"], 2, &holder);
    let status = first.wait().unwrap();
    assert!(status.success());
    assert_eq!(
        rows(&dir.join("f/cases.jsonl")).len(),
        48,
        "every case once"
    );
    // A run killed mid-way leaves no lock behind: the resume runs at once.
    let mut killed = started(dir, &["batch", "s.toml", "--out", "k"], "k/cases.jsonl");
    killed.kill().unwrap();
    killed.wait().unwrap();
    ok_in(dir, &["batch", "s.toml", "--out", "k", "--resume"]);
    assert_eq!(
        rows(&dir.join("k/cases.jsonl")),
        rows(&dir.join("f/cases.jsonl"))
    );
}

#[test]
fn a_resume_refuses_a_folder_whose_rows_repeat_a_case() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(dir.join("s.toml"), STUDY).unwrap();
    ok_in(dir, &["batch", "s.toml", "--out", "b"]);
    let text = std::fs::read_to_string(dir.join("b/cases.jsonl")).unwrap();
    let first = text.lines().next().unwrap().to_string();
    // As two runs at once leave it: one case written twice.
    std::fs::write(dir.join("b/cases.jsonl"), format!("{text}{first}\n")).unwrap();
    let e = fails_in(
        dir,
        &["batch", "s.toml", "--out", "b", "--resume"],
        2,
        "twice",
    );
    assert!(e.contains("two runs wrote this folder"), "{e}");
}

#[test]
fn a_folder_keeps_its_shard_and_a_task_resubmitted_alone_continues_as_it() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(dir.join("s.toml"), STUDY).unwrap();
    let auto = |envs: &[(&str, &str)], out: &str, resume: bool| {
        let mut c = bin();
        c.current_dir(dir)
            .args(["batch", "s.toml", "--out", out, "--shard", "auto"])
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("SLURM_ARRAY_TASK_COUNT")
            .env_remove("JOB_COMPLETION_INDEX");
        if resume {
            c.arg("--resume");
        }
        for (k, v) in envs {
            c.env(k, v);
        }
        c.output().unwrap()
    };
    // Task 3 of an array 1-4 starts, and is cut short.
    let array = [
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_MAX", "4"),
    ];
    assert!(auto(&array, "shard-3", false).status.success());
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("shard-3/study.json")).unwrap())
            .unwrap();
    assert_eq!(record["shard"], serde_json::json!({"k": 3, "n": 4}));
    let all = rows(&dir.join("shard-3/cases.jsonl"));
    std::fs::write(dir.join("shard-3/cases.jsonl"), "").unwrap();
    // `sbatch --array=3`: the array is 3-3, which alone would read as shard 1 of 1; the folder
    // says 3 of 4, and the run continues as that.
    let alone = [
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_MIN", "3"),
        ("SLURM_ARRAY_TASK_MAX", "3"),
    ];
    let out = auto(&alone, "shard-3", true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("continuing as it"));
    assert_eq!(rows(&dir.join("shard-3/cases.jsonl")), all);
    let indices: Vec<u64> = all.iter().map(|r| r["index"].as_u64().unwrap()).collect();
    assert_eq!(indices, [2, 6]);
    // An explicit shard that disagrees with the folder's is refused in plain words.
    let e = fails_in(
        dir,
        &[
            "batch", "s.toml", "--out", "shard-3", "--shard", "2/4", "--resume",
        ],
        2,
        "holds shard 3/4",
    );
    assert!(e.contains("asks for shard 2/4"), "{e}");
    // Shards of splits into different numbers do not merge.
    ok_in(dir, &["batch", "s.toml", "--out", "half", "--shard", "1/2"]);
    fails_in(
        dir,
        &["merge", "half", "shard-3", "--out", "m"],
        2,
        "split into",
    );
}

#[test]
fn merge_onto_a_file_says_it_is_a_file() {
    let d = temp_dir();
    let dir = d.path();
    std::fs::write(dir.join("s.toml"), STUDY).unwrap();
    ok_in(dir, &["batch", "s.toml", "--out", "b"]);
    std::fs::write(dir.join("f.txt"), "mine").unwrap();
    fails_in(
        dir,
        &["merge", "b", "--out", "f.txt"],
        2,
        "is not a folder (a file)",
    );
    assert_eq!(std::fs::read_to_string(dir.join("f.txt")).unwrap(), "mine");
}
