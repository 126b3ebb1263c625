//! Arbitrary and mutated bytes fed to the scenario, posture and waypoint parsers: an error or
//! a value that passes its own validation, never a panic.

use optimiser::placement::Trajectory;
use optimiser::scenario::{Scenario, DEFAULT_SCENARIO};
use proptest::prelude::*;

const TABLE12: &str = include_str!("../data/thesis/table12.csv");

fn mutate(base: &str, edits: &[(usize, u8, u8)]) -> String {
    let mut b = base.as_bytes().to_vec();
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
    String::from_utf8_lossy(&b).into_owned()
}

fn edits() -> impl Strategy<Value = Vec<(usize, u8, u8)>> {
    prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..12)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn scenario_parser_survives_mutations(e in edits()) {
        if let Ok(s) = Scenario::from_toml_str(&mutate(DEFAULT_SCENARIO, &e), "m.toml") {
            // What parses is bounded: its grid can be built and is not huge.
            let cells = s.grid().cells().expect("a parsed scenario has a valid grid");
            prop_assert!(cells <= optimiser::grid::MAX_CELLS_PER_PLANE);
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
        if let Ok(rows) = optimiser::station::postures::parse_csv(&mutate(TABLE12, &e), "m.csv", &arm) {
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
}
