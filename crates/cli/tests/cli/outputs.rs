//! Outputs that never destroy anything: interrupted runs, replaced files' permissions, whole
//! `--out` folders, and standard output that is closed or full.

use crate::harness::{bin, temp_dir};
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Starts `args`, waits until a temporary file or staging folder appears in `dir` (the run is
/// writing), sends `signal`, and returns the exit code.
fn interrupt(dir: &Path, args: &[&str], signal: &str) -> Option<i32> {
    let mut child = bin()
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    while !names(dir).iter().any(|n| n.contains(".rehab-layout-")) {
        assert!(Instant::now() < deadline, "no temporary output appeared");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the signal"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    child.wait().unwrap().code()
}

#[test]
fn an_interrupted_session_leaves_the_previous_log_and_no_temporary_file() {
    let dir = temp_dir();
    std::fs::write(dir.path().join("keep.mcap"), b"previous").unwrap();
    // 40 repetitions logged at 500 Hz take seconds: long enough to be interrupted.
    let code = interrupt(
        dir.path(),
        &["simulate", "--reps", "40", "--out", "keep.mcap"],
        "-INT",
    );
    assert_eq!(code, Some(130));
    assert_eq!(
        std::fs::read(dir.path().join("keep.mcap")).unwrap(),
        b"previous"
    );
    assert_eq!(names(dir.path()), vec!["keep.mcap"]);
}

#[test]
fn a_terminated_cohort_leaves_no_staging_folder() {
    let dir = temp_dir();
    let code = interrupt(
        dir.path(),
        &[
            "simulate",
            "--cohort",
            "400",
            "--log-every",
            "1",
            "--out",
            "logs",
        ],
        "-TERM",
    );
    assert_eq!(code, Some(130));
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
}

#[test]
fn a_replaced_log_keeps_its_permissions_and_a_new_one_follows_the_umask() {
    let dir = temp_dir();
    let old = dir.path().join("old.mcap");
    std::fs::write(&old, b"x").unwrap();
    std::fs::set_permissions(&old, std::fs::Permissions::from_mode(0o640)).unwrap();
    for out in ["old.mcap", "new.mcap"] {
        let st = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "umask 022 && exec '{}' simulate --reps 1 --log-every 50 --out {out}",
                env!("CARGO_BIN_EXE_rehab-layout")
            ))
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
    }
    let mode = |n: &str| {
        std::fs::metadata(dir.path().join(n))
            .unwrap()
            .permissions()
            .mode()
            & 0o777
    };
    assert_eq!(mode("old.mcap"), 0o640);
    assert_eq!(mode("new.mcap"), 0o644);
}

#[test]
fn an_out_folder_is_replaced_whole_by_the_next_run() {
    let dir = temp_dir();
    let run = |cohort: &str| {
        let out = bin()
            .args([
                "simulate", "--cohort", cohort, "--reps", "1", "--mode", "easy", "--out", "logs",
            ])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run("3");
    assert_eq!(
        names(&dir.path().join("logs")),
        vec![
            ".rehab-layout-output",
            "subject-0001-easy.mcap",
            "subject-0002-easy.mcap",
            "subject-0003-easy.mcap"
        ]
    );
    // A smaller second run leaves no file of the first beside its own.
    run("1");
    assert_eq!(
        names(&dir.path().join("logs")),
        vec![".rehab-layout-output", "subject-0001-easy.mcap"]
    );
    assert_eq!(names(dir.path()), vec!["logs"]);
}

#[test]
fn a_full_disk_on_standard_output_is_an_error_naming_it() {
    let full = bin()
        .args(["robots"])
        .stdout(
            std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap(),
        )
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(1), "{err}");
    assert!(
        err.contains("standard output") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn a_broken_pipe_exits_141_without_a_panic() {
    // The reader closes before the map (about 0.1 s of work) is printed: the write hits EPIPE.
    let mut child = bin()
        .args(["map", "--robot", "panda", "--step", "0.1", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(141), "{err}");
    assert!(err.is_empty(), "quiet: {err}");
}

/// A full disk while writing a log or an `--out` folder: an error naming the file and the
/// cause, exit code 1, and nothing left behind. Needs a small tmpfs (root); where mounting is
/// not allowed the test says so and checks nothing.
#[test]
fn a_full_disk_names_the_file_and_leaves_nothing() {
    let dir = temp_dir();
    let mnt = dir.path().join("small");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&mnt)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: cannot mount a tmpfs here");
        return;
    }
    let cases: [&[&str]; 3] = [
        &["simulate", "--reps", "2", "--out", "s.mcap"],
        &["optimise", "--out", "o"],
        &["map", "--step", "0.05", "--out", "m"],
    ];
    let mut failures = Vec::new();
    for args in cases {
        let out = bin().args(args).current_dir(&mnt).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        if out.status.code() != Some(1)
            || !err.contains("No space left on device")
            || !names(&mnt).is_empty()
        {
            failures.push(format!(
                "{args:?}: {:?} {err} {:?}",
                out.status,
                names(&mnt)
            ));
        }
    }
    let _ = Command::new("umount").arg(&mnt).status();
    assert!(failures.is_empty(), "{failures:#?}");
}
