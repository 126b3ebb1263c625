//! `simulate`, `report` and `import-rtde`: logs that read back, cohorts, recordings, bad input.

use crate::harness::{fails_with, json, run, temp_dir};

#[test]
fn simulate_then_report_reads_the_log_back() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let log = dir.join("s.mcap");
    let out = run(&[
        "simulate",
        "--subject",
        "patient",
        "--mode",
        "medium",
        "--reps",
        "2",
        "--seed",
        "4",
        "--start-time",
        "1765000000",
        "--out",
        log.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&["report", log.to_str().unwrap(), "--json"]);
    let s = &v["sessions"][0];
    assert_eq!(s["mode"], "medium");
    let reps = s["repetitions"].as_array().unwrap();
    assert_eq!(reps.len(), 2);
    for r in reps {
        for k in [
            "duration_s",
            "mean_error_m",
            "max_error_m",
            "force_parallel_mean_n",
            "force_parallel_min_n",
            "force_parallel_max_n",
            "robot_force_max_n",
        ] {
            assert!(r[k].as_f64().is_some(), "{k}");
        }
        assert!(r["robot_force_max_n"].as_f64().unwrap() <= 50.0 + 1e-9);
    }
    // Same seed and start, same bytes.
    let log2 = dir.join("s2.mcap");
    run(&[
        "simulate",
        "--subject",
        "patient",
        "--mode",
        "medium",
        "--reps",
        "2",
        "--seed",
        "4",
        "--start-time",
        "1765000000",
        "--out",
        log2.to_str().unwrap(),
    ]);
    assert_eq!(std::fs::read(&log).unwrap(), std::fs::read(&log2).unwrap());
}

#[test]
fn cohort_writes_one_log_per_subject_and_mode() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let v = json(&[
        "simulate",
        "--cohort",
        "4",
        "--subject",
        "control",
        "--reps",
        "1",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["subjects"], 4);
    assert_eq!(v["modes"].as_array().unwrap().len(), 3);
    let logs = std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "mcap")
        })
        .count();
    assert_eq!(logs, 12);
    let r = run(&[
        "report",
        dir.join("subject-0001-hard.mcap").to_str().unwrap(),
    ]);
    assert!(r.status.success());
}

/// `--cohort` without N runs the published group with its protocol (9 patients, 3
/// repetitions, the setup phase) and sets every Table 2–4 cell beside the published one;
/// `--reps` still overrides the protocol's repetitions.
#[test]
fn cohort_defaults_to_the_published_group_and_protocol() {
    let v = json(&["simulate", "--cohort", "--subject", "patient", "--json"]);
    assert_eq!(v["subjects"], 9);
    assert_eq!(v["repetitions"], 3);
    let cells = v["published"].as_array().unwrap();
    assert_eq!(cells.len(), 12, "Table 2 and Table 3, three modes");
    assert!(cells
        .iter()
        .all(|c| c["published"][1].as_f64().unwrap() > 0.0));
    assert!(v["modes"][0]["setup_force_n"][0].as_f64().unwrap() > 5.0);
    assert_eq!(
        v["modes"][0]["repetition_duration_s"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    let text = run(&["simulate", "--cohort", "--subject", "control"]);
    assert!(text.status.success());
    let out = String::from_utf8_lossy(&text.stdout);
    for needle in [
        "× 5 repetitions",
        "setup-phase maximum force",
        "published 50.2 ± 33 N",
        "EASY mean |F∥|",
        "controls: the mean force rises with difficulty",
    ] {
        assert!(out.contains(needle), "{needle} in {out}");
    }
    let v = json(&["simulate", "--cohort", "3", "--reps", "2", "--json"]);
    assert_eq!(
        (v["subjects"].as_u64(), v["repetitions"].as_u64()),
        (Some(3), Some(2))
    );
}

#[test]
fn import_rtde_gives_a_log_report_can_read() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let csv_path = dir.join("sample-session.csv");
    std::fs::write(&csv_path, exercise::rtde::SAMPLE_SESSION).unwrap();
    let csv = csv_path.to_str().unwrap();
    let out = dir.join("r.mcap");
    let r = run(&[
        "import-rtde",
        csv,
        "--start",
        "0.4,-0.15,0.2",
        "--target",
        "0.4,0.15,0.2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v = json(&["report", out.to_str().unwrap(), "--json"]);
    assert_eq!(v["sessions"][0]["repetitions"].as_array().unwrap().len(), 2);
}

#[test]
fn exercise_bad_input_is_a_clear_error() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let junk = dir.join("junk.mcap");
    std::fs::write(&junk, b"definitely not mcap").unwrap();
    fails_with(&["report", junk.to_str().unwrap()], "junk.mcap");
    let good = dir.join("g.mcap");
    run(&["simulate", "--reps", "1", "--out", good.to_str().unwrap()]);
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    fails_with(&["report", cut.to_str().unwrap()], "cut.mcap");
    fails_with(
        &[
            "simulate",
            "--start",
            "0.1,0.1,0.1",
            "--target",
            "0.1,0.1,0.1",
            "--out",
            dir.join("x.mcap").to_str().unwrap(),
        ],
        "target",
    );
    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, "damping_n_s_per_m = -3\n").unwrap();
    fails_with(
        &[
            "simulate",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            dir.join("y.mcap").to_str().unwrap(),
        ],
        "damping_n_s_per_m",
    );
    let csv = dir.join("bad.csv");
    std::fs::write(&csv, "timestamp,actual_TCP_pose_0\n0,1\n").unwrap();
    fails_with(
        &[
            "import-rtde",
            csv.to_str().unwrap(),
            "--start",
            "0,0,0",
            "--target",
            "0,0.3,0",
            "--out",
            dir.join("z.mcap").to_str().unwrap(),
        ],
        "missing column",
    );
    fails_with(&["simulate"], "--out");
    assert!(
        !dir.join("x.mcap").exists()
            && !dir.join("y.mcap").exists()
            && !dir.join("z.mcap").exists()
    );
}
