//! Arbitrary and mutated bytes fed to the configuration, RTDE and MCAP parsers: an error or a
//! value that passes its own validation, never a panic.

use exercise::log::{read_session, LogOptions, McapSink};
use exercise::subject::SubjectParams;
use exercise::{rtde, ExerciseConfig};
use proptest::prelude::*;
use std::io::Cursor;

const RTDE_SAMPLE: &str = include_str!("../data/rtde/sample-session.csv");

fn mutate_bytes(base: &[u8], edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut b = base.to_vec();
    for &(pos, byte, kind) in edits {
        if b.is_empty() {
            b.push(byte);
            continue;
        }
        let i = pos % b.len();
        match kind % 3 {
            0 => b[i] = byte,
            1 => b.insert(i, byte),
            _ => {
                b.remove(i);
            }
        }
    }
    b
}

fn edits() -> impl Strategy<Value = Vec<(usize, u8, u8)>> {
    prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..12)
}

fn small_log() -> Vec<u8> {
    static LOG: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    LOG.get_or_init(|| {
        let cfg = ExerciseConfig {
            repetitions: 1,
            ..Default::default()
        };
        let opts = LogOptions::default().every(25).unwrap();
        let mut sink = McapSink::new(Cursor::new(Vec::new()), opts).unwrap();
        exercise::session::simulate(&cfg, &SubjectParams::control(), 3, &mut sink).unwrap();
        sink.finish().unwrap().into_inner()
    })
    .clone()
}

const CONFIG: &str = "mode = \"hard\"\nrepetitions = 2\nstart = [0.4, -0.15, 0.2]\ntarget = [0.4, 0.15, 0.2]\nmass_kg = 4.0\nrate_hz = 500.0\n";

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn config_parser_survives_mutations(e in edits()) {
        let text = String::from_utf8_lossy(&mutate_bytes(CONFIG.as_bytes(), &e)).into_owned();
        if let Ok(c) = ExerciseConfig::from_toml_str(&text, "m.toml") {
            prop_assert!(c.validate().is_ok());
            prop_assert!(c.worst_case_steps() <= exercise::config::MAX_SESSION_STEPS as f64);
        }
    }

    #[test]
    fn rtde_parser_survives_mutations(e in edits()) {
        let text = String::from_utf8_lossy(&mutate_bytes(RTDE_SAMPLE.as_bytes(), &e)).into_owned();
        if let Ok(rows) = rtde::parse_csv(&text, "m.csv") {
            prop_assert!(rows.len() >= 2);
            prop_assert!(rows.windows(2).all(|w| w[1].t > w[0].t));
        }
    }

    #[test]
    fn mcap_reader_survives_mutations(e in edits()) {
        let _ = read_session(&mutate_bytes(&small_log(), &e), "m.mcap");
    }

    #[test]
    fn mcap_reader_survives_arbitrary_bytes(b in prop::collection::vec(any::<u8>(), 0..600)) {
        let mut bytes = b"\x89MCAP0\r\n".to_vec();
        bytes.extend(b);
        let _ = read_session(&bytes, "a.mcap");
    }
}
