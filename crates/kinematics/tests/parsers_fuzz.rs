//! Arbitrary and mutated bytes fed to the URDF and preset parsers: an error or a chain, never a
//! panic, and a chain that comes out is usable (finite FK at zero).

use proptest::prelude::*;

const UR5E_URDF: &str = include_str!("../data/robots/ur5e.urdf");
const PANDA_PRESET: &str = include_str!("../data/robots/panda.toml");

/// `base` with byte edits: (position, byte, kind) = replace, insert or delete.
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

fn check_chain(r: kinematics::Result<kinematics::Chain>) {
    if let Ok(chain) = r {
        let q = vec![0.0; chain.dof()];
        let pose = chain.fk(&q).expect("a parsed chain has FK");
        assert!(pose.translation.vector.iter().all(|v| v.is_finite()));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn urdf_parser_survives_mutations(e in edits()) {
        check_chain(kinematics::urdf::parse(&mutate(UR5E_URDF, &e), "m.urdf", "base_link", "tool0"));
    }

    #[test]
    fn urdf_parser_survives_arbitrary_text(s in ".{0,400}") {
        check_chain(kinematics::urdf::parse(&s, "a.urdf", "base_link", "tool0"));
    }

    #[test]
    fn preset_parser_survives_mutations(e in edits()) {
        if let Ok(p) = kinematics::preset::Preset::from_toml_str(&mutate(PANDA_PRESET, &e), "m.toml") {
            check_chain(Ok(p.chain));
        }
    }
}
