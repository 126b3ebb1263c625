//! Arbitrary and mutated bytes fed to every parser of the workspace — URDF, robot presets,
//! scenarios, arm postures, waypoints, exercise configurations, RTDE recordings and MCAP logs:
//! an error or a value that passes its own validation, never a panic, a hang or an exhausted
//! memory. Bounded: a fixed number of cases per parser (about a second in all).

use exercise::log::{read_session, LogOptions, McapSink};
use exercise::subject::SubjectParams;
use exercise::{rtde, ExerciseConfig};
use optimiser::layout::scenario::{Scenario, DEFAULT_SCENARIO};
use optimiser::workspace::placement::Trajectory;
use proptest::prelude::*;
use std::io::Cursor;

/// `base` with byte edits `(position, byte, kind)`: replace, insert or delete.
fn mutate(base: &[u8], edits: &[(usize, u8, u8)]) -> Vec<u8> {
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

/// `mutate` of a text, read back lossily as text.
fn mutate_text(base: &str, edits: &[(usize, u8, u8)]) -> String {
    String::from_utf8_lossy(&mutate(base.as_bytes(), edits)).into_owned()
}

fn edits() -> impl Strategy<Value = Vec<(usize, u8, u8)>> {
    prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..12)
}

fn ur5e_urdf() -> &'static str {
    kinematics::preset::urdf("ur5e").expect("shipped").0
}

fn panda_preset() -> &'static str {
    kinematics::preset::EMBEDDED
        .iter()
        .find(|(n, _)| *n == "panda")
        .expect("shipped")
        .1
}
const CONFIG: &str = "mode = \"hard\"\nrepetitions = 2\nstart = [0.4, -0.15, 0.2]\ntarget = [0.4, 0.15, 0.2]\nmass_kg = 4.0\nrate_hz = 500.0\n";

fn check_chain(r: kinematics::Result<kinematics::Chain>) {
    if let Ok(chain) = r {
        let q = vec![0.0; chain.dof()];
        let pose = chain.fk(&q).expect("a parsed chain has FK");
        assert!(pose.translation.vector.iter().all(|v| v.is_finite()));
    }
}

fn small_log() -> Vec<u8> {
    static LOG: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    LOG.get_or_init(|| {
        let cfg = ExerciseConfig {
            repetitions: 1,
            ..Default::default()
        };
        let opts = LogOptions::default().with_every(25);
        let mut sink = McapSink::new(Cursor::new(Vec::new()), opts).unwrap();
        exercise::session::simulate(&cfg, &SubjectParams::control(), 3, &mut sink).unwrap();
        sink.finish().unwrap().into_inner()
    })
    .clone()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn urdf_parser_survives_mutations(e in edits()) {
        check_chain(kinematics::urdf::parse(&mutate_text(ur5e_urdf(), &e), "m.urdf", "base_link", "tool0"));
    }

    #[test]
    fn urdf_parser_survives_arbitrary_text(s in ".{0,400}") {
        check_chain(kinematics::urdf::parse(&s, "a.urdf", "base_link", "tool0"));
    }

    #[test]
    fn preset_parser_survives_mutations(e in edits()) {
        if let Ok(p) = kinematics::preset::Preset::from_toml_str(&mutate_text(panda_preset(), &e), "m.toml") {
            check_chain(Ok(p.chain));
        }
    }


    #[test]
    fn scenario_parser_survives_mutations(e in edits()) {
        if let Ok(s) = Scenario::from_toml_str(&mutate_text(DEFAULT_SCENARIO, &e), "m.toml") {
            // What parses is bounded: its grid can be built and is not huge.
            let cells = s.grid().cells().expect("a parsed scenario has a valid grid");
            prop_assert!(cells <= optimiser::layout::grid::MAX_CELLS_PER_PLANE);
            prop_assert!(s.planes().iter().all(|p| p.z.is_finite()));
        }
    }

    #[test]
    fn scenario_parser_survives_arbitrary_text(t in ".{0,300}") {
        let _ = Scenario::from_toml_str(&t, "a.toml");
    }

    #[test]
    fn posture_parser_survives_mutations(e in edits()) {
        let arm = kinematics::human::HumanArm::from_height(1.7, kinematics::human::Side::Right)
            .unwrap()
            .chain()
            .unwrap();
        if let Ok(rows) = optimiser::station::postures::parse_csv(&mutate_text(optimiser::station::postures::THESIS_TABLE_12, &e), "m.csv", &arm) {
            prop_assert!(rows.iter().all(|(_, q)| q.len() == 7 && q.iter().all(|v| v.is_finite())));
        }
    }

    #[test]
    fn waypoint_parser_survives_arbitrary_text(t in "[-0-9.,eE\\nuvnaif#\u{feff} ]{0,200}") {
        if let Ok(tr) = Trajectory::from_csv(&t, "w.csv") {
            prop_assert!(tr.points.len() >= 2);
            prop_assert!(tr.points.iter().flatten().all(|v| v.is_finite()));
        }
    }


    #[test]
    fn config_parser_survives_mutations(e in edits()) {
        let text = mutate_text(CONFIG, &e);
        if let Ok(c) = ExerciseConfig::from_toml_str(&text, "m.toml") {
            prop_assert!(c.validate().is_ok());
            prop_assert!(c.worst_case_steps() <= exercise::config::MAX_SESSION_STEPS as f64);
        }
    }

    #[test]
    fn rtde_parser_survives_mutations(e in edits()) {
        let text = mutate_text(rtde::SAMPLE_SESSION, &e);
        if let Ok(rows) = rtde::parse_csv(&text, "m.csv") {
            prop_assert!(rows.len() >= 2);
            prop_assert!(rows.windows(2).all(|w| w[1].t > w[0].t));
        }
    }

    #[test]
    fn mcap_reader_survives_mutations(e in edits()) {
        let _ = read_session(&mutate(&small_log(), &e), "m.mcap");
    }

    #[test]
    fn mcap_reader_survives_arbitrary_bytes(b in prop::collection::vec(any::<u8>(), 0..600)) {
        let mut bytes = b"\x89MCAP0\r\n".to_vec();
        bytes.extend(b);
        let _ = read_session(&bytes, "a.mcap");
    }
}
