//! Real-world URDF files (`tests/fixtures/urdf/`, with their licences) against the DH presets.
//!
//! ROS descriptions place `base_link` and the tool frame differently from the DH tables; each
//! test states the constant base and tool transforms `B`, `C` with
//! `FK_urdf(q) = B · FK_dh(q) · C` for every `q`.

use kinematics::{preset, urdf, Chain, Pose, Rotation3, Vector3};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;
use std::path::PathBuf;

fn upstream(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/urdf")
        .join(file)
}

fn random_q(chain: &Chain, r: &mut rand_chacha::ChaCha8Rng) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .map(|j| {
            let (lo, hi) = j
                .limits
                .map_or((-PI, PI), |l| (l.lower.max(-PI), l.upper.min(PI)));
            r.random_range(lo..=hi)
        })
        .collect()
}

fn assert_same_up_to(a: &Chain, b: &Chain, base: Pose, tool: Pose, tol: f64) {
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(61);
    for _ in 0..1000 {
        let q = random_q(b, &mut r);
        let ta = a.fk(&q).unwrap();
        let tb = base * b.fk(&q).unwrap() * tool;
        let dp = (ta.translation.vector - tb.translation.vector).norm();
        let dr = kinematics::rotation_vector(&(ta.rotation.inverse() * tb.rotation)).norm();
        assert!(
            dp < tol && dr < tol,
            "{}: {dp:e} m, {dr:e} rad at {q:?}",
            a.name()
        );
    }
}

/// franka_description's `panda_link0 → panda_link8` is Franka's modified-DH table with its
/// flange: B = C = identity. Tolerance 1e-12: both are exact to the printed digits.
#[test]
fn panda_urdf_equals_the_panda_preset() {
    let u = urdf::load_file(
        upstream("panda_description__urdf__panda.urdf"),
        "panda_link0",
        "panda_link8",
    )
    .unwrap();
    let dh = preset::load("panda").unwrap();
    assert_eq!(u.dof(), 7);
    assert_same_up_to(&u, &dh, Pose::identity(), Pose::identity(), 1e-12);
    // The URDF carries the same limits and torques as the preset (Franka's specification).
    for (a, b) in u.joints().iter().zip(dh.joints()) {
        let (la, lb) = (a.limits.unwrap(), b.limits.unwrap());
        assert!(
            (la.lower - lb.lower).abs() < 1e-9 && (la.upper - lb.upper).abs() < 1e-9,
            "{}",
            a.name
        );
        assert_eq!(a.max_effort, b.max_effort);
    }
}

/// The CB3 UR5's `base_link → tool0`: ROS's `base_link` is the DH base turned by 180° about z
/// (B = Rz(π)), and `tool0` is the DH flange frame (C = identity). Tolerance 1e-9: the file
/// prints π/2 as 1.57079632679 (error 5e-12 rad per joint).
#[test]
fn cb3_ur5_urdf_equals_the_ur5_preset_up_to_a_base_turn() {
    let u = urdf::load_file(
        upstream("ur_description__urdf__ur5_robot.urdf"),
        "base_link",
        "tool0",
    )
    .unwrap();
    let dh = preset::load("ur5").unwrap();
    let base = Pose::from_parts(
        Default::default(),
        Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
    );
    assert_same_up_to(&u, &dh, base, Pose::identity(), 1e-9);
}

#[test]
fn every_upstream_file_loads() {
    for (file, root, tip, dof) in [
        (
            "ur_description__urdf__ur3_robot.urdf",
            "base_link",
            "tool0",
            6,
        ),
        (
            "ur_description__urdf__ur5_robot.urdf",
            "base_link",
            "tool0",
            6,
        ),
        (
            "ur_description__urdf__ur10_robot.urdf",
            "base_link",
            "tool0",
            6,
        ),
        (
            "panda_description__urdf__panda.urdf",
            "panda_link0",
            "panda_hand_tcp",
            7,
        ),
    ] {
        let c = urdf::load_file(upstream(file), root, tip).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.dof(), dof, "{file}");
    }
}

/// The human model: the right arm from the clavicle to the hand has 7 revolute joints
/// (shoulder Z/X/Y, elbow Z/Y, wrist Z/X), with limits; from the pelvis the chain adds the
/// spine and the clavicle.
#[test]
fn human_urdf_right_arm_loads() {
    let path = upstream("human_description__robots__human.urdf");
    let arm =
        urdf::load_file(&path, "right_clavicle", "right_hand").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(arm.dof(), 7);
    assert_eq!(arm.joints()[0].name, "right_shoulder_Z");
    assert!(arm.joints().iter().all(|j| j.limits.is_some()));
    let body = urdf::load_file(&path, "middle_pelvis", "right_hand").unwrap();
    assert!(body.dof() > 7);
}

/// The largest difference between two chains' gravity torques and mass matrices over random
/// configurations, relative to the largest entry.
fn dynamics_gap(a: &Chain, b: &Chain) -> f64 {
    use kinematics::dynamics::GRAVITY;
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(62);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let q = random_q(b, &mut r);
        let (ga, gb) = (
            a.gravity_torques(&q, &GRAVITY).unwrap(),
            b.gravity_torques(&q, &GRAVITY).unwrap(),
        );
        let scale = gb.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
        worst = worst.max(
            ga.iter()
                .zip(&gb)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
                / scale,
        );
        let (ma, mb) = (a.mass_matrix(&q).unwrap(), b.mass_matrix(&q).unwrap());
        worst = worst.max((ma - &mb).amax() / mb.amax());
    }
    worst
}

/// franka_description's links carry Gaz et al.'s bodies, as the `panda` preset does; the hand
/// and fingers beyond `panda_link8` are not part of that chain. Tolerance 1e-12: the same
/// printed numbers in frames that agree exactly.
#[test]
fn the_panda_preset_carries_the_upstream_bodies_and_nothing_beyond_the_tip() {
    let file = upstream("panda_description__urdf__panda.urdf");
    let to_flange = urdf::load_file(&file, "panda_link0", "panda_link8").unwrap();
    let preset = preset::load("panda").unwrap();
    let gap = dynamics_gap(&to_flange, &preset);
    assert!(gap < 1e-12, "{gap:e}");
    // To the hand, the hand's body (fixed to the flange) is merged into link 7: the same as
    // the flange chain carrying it as a payload in the hand's frame.
    let to_hand = urdf::load_file(&file, "panda_link0", "panda_hand").unwrap();
    let hand = kinematics::inertial::Inertial::new(
        0.73,
        Vector3::new(-0.01, 0.0, 0.03),
        kinematics::Matrix3::from_diagonal(&Vector3::new(0.001, 0.0025, 0.0017)),
    )
    .unwrap()
    .transformed(&Pose::from_parts(
        Default::default(),
        Rotation3::from_axis_angle(&Vector3::z_axis(), -PI / 4.0),
    ));
    let mut carrying = to_flange.clone();
    carrying.set_payload(hand);
    let gap = dynamics_gap(&to_hand, &carrying);
    assert!(gap < 1e-12, "{gap:e}");
    assert!(dynamics_gap(&to_hand, &to_flange) > 1e-3);
}

/// The `ur5` preset's bodies are the upstream URDF's moved into the DH frames (rounded to
/// 1e-9 m there): gravity torques and mass matrices agree to 1e-8 relative. The base turn
/// Rz(π) between the two changes neither (gravity is along z).
#[test]
fn the_ur5_preset_carries_its_urdfs_bodies() {
    let u = urdf::load_file(
        upstream("ur_description__urdf__ur5_robot.urdf"),
        "base_link",
        "tool0",
    )
    .unwrap();
    let gap = dynamics_gap(&u, &preset::load("ur5").unwrap());
    assert!(gap < 1e-8, "{gap:e}");
}
