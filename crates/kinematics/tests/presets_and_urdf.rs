//! Presets (TOML) and URDF import.
mod common;

use common::{pose_gap, random_q, rng};
use kinematics::{preset, urdf, Error};

const UR5E_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/ur5e.urdf");

#[test]
fn every_embedded_preset_parses_and_names_itself() {
    let all = preset::all().unwrap();
    assert_eq!(all.len(), preset::EMBEDDED.len());
    for (p, (key, _)) in all.iter().zip(preset::EMBEDDED) {
        assert_eq!(p.name, *key);
        assert_eq!(p.chain.name(), *key);
        assert!(!p.source.is_empty());
        assert!(
            p.chain.joints().iter().all(|j| j.max_effort.is_some()),
            "{}: torques",
            p.name
        );
    }
    assert_eq!(preset::load("panda").unwrap().dof(), 7);
}

#[test]
fn unknown_preset_lists_the_known_ones() {
    let e = preset::load("ur42").unwrap_err().to_string();
    assert!(
        e.contains("ur42") && e.contains("ur5e") && e.contains("panda"),
        "{e}"
    );
}

#[test]
fn misspelt_preset_field_is_named_with_its_line() {
    let text = preset::EMBEDDED[2]
        .1
        .replace("alpha_deg = 90", "alpah_deg = 90");
    let e = preset::Preset::from_toml_str(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("bad.toml:") && e.contains("alpah_deg") && e.contains("line"),
        "{e}"
    );
    assert!(!e.contains('\n'));
}

#[test]
fn preset_with_inverted_limits_is_rejected() {
    let text = preset::EMBEDDED[2]
        .1
        .replacen("lower_deg = -360.0", "lower_deg = 400.0", 1);
    let e = preset::Preset::from_toml_str(&text, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("lower_deg"), "{e}");
}

/// `data/robots/ur5e.urdf`, written from the published DH numbers, gives the same FK as the
/// `ur5e` preset to 1e-9 m over 1,000 random configurations.
#[test]
fn ur5e_urdf_matches_the_dh_preset() {
    let from_urdf = urdf::load_file(UR5E_URDF, "base_link", "tool0").unwrap();
    let from_dh = preset::load("ur5e").unwrap();
    assert_eq!(from_urdf.dof(), 6);
    let mut r = rng(51);
    for _ in 0..1000 {
        let q = random_q(&from_dh, &mut r);
        let (dp, dr) = pose_gap(&from_urdf.fk(&q).unwrap(), &from_dh.fk(&q).unwrap());
        assert!(dp < 1e-9 && dr < 1e-9, "{dp} {dr}");
    }
    let j = &from_urdf.joints()[0];
    assert_eq!(j.max_effort, Some(150.0));
    assert!((j.limits.unwrap().upper - std::f64::consts::TAU).abs() < 1e-12);
}

#[test]
fn malformed_urdf_names_file_line_and_column() {
    let xml = "<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n";
    let e = urdf::parse(xml, "broken.urdf", "a", "a")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("broken.urdf:") && e.contains("3:"), "{e}");
}

#[test]
fn urdf_with_missing_links_says_which() {
    let text = std::fs::read_to_string(UR5E_URDF).unwrap();
    let e = urdf::parse(&text, "ur5e.urdf", "base_link", "flange").unwrap_err();
    assert!(matches!(e, Error::Urdf { .. }));
    assert!(e.to_string().contains("'flange'"), "{e}");
    let e = urdf::parse(&text, "ur5e.urdf", "tool0", "base_link")
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not descend"), "{e}");
}

#[test]
fn urdf_file_that_does_not_exist_is_an_io_error() {
    let e = urdf::load_file("/nonexistent/robot.urdf", "a", "b").unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/robot.urdf"));
}

/// A link inertia that no rigid body has is refused, naming the link and the field. The
/// numbers are franka_description's `link4` (inertials.yaml): its principal moments
/// (0.00368, 0.00796, 0.01274 kg·m²) break the triangle inequality λ₃ ≤ λ₁ + λ₂ by 0.0011.
#[test]
fn urdf_with_an_impossible_inertia_names_the_link() {
    let xml = r#"<robot name="r">
      <link name="a"/>
      <link name="link4">
        <inertial>
          <origin xyz="0 0 0" rpy="0 0 0"/>
          <mass value="2.2037"/>
          <inertia ixx="0.00784585566" ixy="-0.00339591957" ixz="0.00158704074"
                   iyy="0.00649543136" iyz="-0.00181477884" izz="0.01003079917"/>
        </inertial>
      </link>
      <joint name="j" type="revolute">
        <parent link="a"/><child link="link4"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/>
      </joint>
    </robot>"#;
    let e = urdf::parse(xml, "fer.urdf", "a", "link4")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("fer.urdf:") && e.contains("link 'link4' inertial: inertia"),
        "{e}"
    );
    // The same link with a physical tensor loads and carries its mass.
    let fixed = xml
        .replace("izz=\"0.01003079917\"", "izz=\"0.0100\"")
        .replace(
            "ixy=\"-0.00339591957\" ixz=\"0.00158704074\"",
            "ixy=\"0\" ixz=\"0\"",
        );
    let fixed = fixed.replace("iyz=\"-0.00181477884\"", "iyz=\"0\"");
    let chain = urdf::parse(&fixed, "fer.urdf", "a", "link4").unwrap();
    assert_eq!(chain.inertials().unwrap()[0].mass, 2.2037);
}
