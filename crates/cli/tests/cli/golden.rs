//! Golden outputs: a small session log and the default optimisation's summary, made by
//! `scripts/make-golden.sh`. A difference means an output changed: if that was meant, run the
//! script and say why in the commit.

use crate::harness::{bin, temp_dir};

const GOLDEN_LOG: &[u8] = include_bytes!("../golden/session-seed7.mcap");
const GOLDEN_SUMMARY: &str = include_str!("../golden/summary.json");
/// The same session as [`GOLDEN_LOG`], written by the version before the state channels were
/// CDR: its pose, forces and state are JSON (`foxglove.PoseInFrame`, `rehab.Vector3Stamped`,
/// `rehab.ExerciseState`). Kept to check that such logs still read.
const JSON_STATE_LOG: &[u8] = include_bytes!("../golden/session-seed7-json-state.mcap");

#[test]
fn a_session_log_is_byte_for_byte_the_golden_one() {
    let dir = temp_dir();
    let path = dir.path().join("s.mcap");
    let out = bin()
        .args([
            "simulate",
            "--reps",
            "1",
            "--seed",
            "7",
            "--log-every",
            "25",
            "--scene-every",
            "25",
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
    let bytes = std::fs::read(&path).unwrap();
    assert!(
        bytes == GOLDEN_LOG,
        "the log differs from crates/cli/tests/golden/session-seed7.mcap"
    );
    // And the golden log reads back as a session (the reader agrees with the writer).
    let log = exercise::log::read_session(GOLDEN_LOG, "golden").unwrap();
    assert_eq!(log.config.repetitions, 1);
}

/// A log of the earlier JSON state channels reads back as the same session as its CDR twin:
/// every sample, to the bit (JSON's shortest round-trip decimals and CDR's raw float64 hold
/// the same numbers), and the same configuration and start.
#[test]
fn a_log_with_json_state_channels_reads_back_like_its_cdr_twin() {
    let cdr = exercise::log::read_session(GOLDEN_LOG, "cdr").unwrap();
    let json = exercise::log::read_session(JSON_STATE_LOG, "json").unwrap();
    assert!(cdr.samples.len() > 100, "{} samples", cdr.samples.len());
    // The same samples, but the joint torque shares of the scene steps, which the earlier
    // version did not log.
    assert!(cdr.samples.iter().any(|s| s.effort_share.is_some()));
    assert!(json.samples.iter().all(|s| s.effort_share.is_none()));
    let without_torques = |samples: &[exercise::log::LoggedSample]| {
        samples
            .iter()
            .map(|s| exercise::log::LoggedSample {
                effort_share: None,
                ..*s
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(without_torques(&cdr.samples), json.samples);
    assert_eq!(cdr.config, json.config);
    // The same messages but the `/tf` placements of the exercise frame, which the earlier
    // version did not write.
    let tf = crate::harness::mcap::messages_of(GOLDEN_LOG)
        .iter()
        .filter(|m| m.topic == "/tf" && m.body["transforms"].as_array().unwrap().len() == 1)
        .count();
    assert!(tf > 0);
    assert_eq!(
        (cdr.start_ns, cdr.messages - tf),
        (json.start_ns, json.messages)
    );
    let encodings = |bytes: &[u8]| {
        let summary = mcap::Summary::read(bytes).unwrap().unwrap();
        summary
            .channels
            .values()
            .filter(|c| c.topic == "/handle/pose")
            .map(|c| c.message_encoding.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(encodings(GOLDEN_LOG), ["cdr"]);
    assert_eq!(encodings(JSON_STATE_LOG), ["json"]);
}

/// Every number of the summary but the elapsed time, to 1e-12 relative (the same pipeline,
/// whatever the thread count).
#[test]
fn the_default_optimisation_summary_matches_the_golden_one() {
    for threads in ["1", "2"] {
        let out = bin()
            .args(["optimise", "--json", "--threads", threads])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let mut want: serde_json::Value = serde_json::from_str(GOLDEN_SUMMARY).unwrap();
        got["elapsed_s"] = serde_json::Value::Null;
        want["elapsed_s"] = serde_json::Value::Null;
        let mut diffs = Vec::new();
        compare(&got, &want, "summary", &mut diffs);
        assert!(diffs.is_empty(), "{threads} thread(s): {diffs:#?}");
    }
}

fn compare(a: &serde_json::Value, b: &serde_json::Value, path: &str, diffs: &mut Vec<String>) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() > 1e-12 * x.abs().max(y.abs()).max(1.0) {
                diffs.push(format!("{path}: {x} != {y}"));
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                compare(p, q, &format!("{path}[{i}]"), diffs);
            }
        }
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => {
            for (k, p) in x {
                match y.get(k) {
                    Some(q) => compare(p, q, &format!("{path}.{k}"), diffs),
                    None => diffs.push(format!("{path}.{k}: missing in the golden file")),
                }
            }
        }
        _ if a == b => {}
        _ => diffs.push(format!("{path}: {a} != {b}")),
    }
}
