//! The patient's arm model (docs/models.md §2).
mod common;

use common::{pose_gap, random_q, rng};
use kinematics::human::{HumanArm, SegmentLengths, Side, REST_DEG};
use kinematics::Vector3;

fn deg(q: &[f64]) -> Vec<f64> {
    q.iter().map(|v| v.to_radians()).collect()
}

#[test]
fn segment_lengths_match_thesis_table_7() {
    let l = SegmentLengths::from_height(1.70).unwrap();
    assert!((l.arm() - 0.2737).abs() < 5e-5);
    assert!((l.forearm() - 0.2482).abs() < 5e-5);
    assert!((l.hand() - 0.1802).abs() < 5e-5);
    assert!((l.grip_offset() - 0.0912).abs() < 5e-5);
}

#[test]
fn heights_outside_the_admissible_range_are_rejected() {
    assert!(SegmentLengths::from_height(0.9).is_err());
    assert!(SegmentLengths::from_height(2.4).is_err());
    assert!(SegmentLengths::from_height(f64::NAN).is_err());
    assert!(SegmentLengths::new(0.28, -0.1, 0.19).is_err());
}

/// Hand derivation at q = 0. The base and the rotation of rows 1 and 2 at their 90° offsets,
/// Rz(90°)·Rx(90°), are the same cyclic permutation P = [[0,0,1],[1,0,0],[0,1,0]], and P³ = I:
/// after row 2 the frame is aligned with the world, so row 3's `d = −a` (along z after its
/// Rz) puts the elbow at (0, 0, −a). Rows 3–4 turn the frame so that row 5's `d = −f` again
/// points down (wrist at (0, 0, −a − f)), and row 7's `a = −g` along x7 = −z gives the grip at
/// (0, 0, −a − f − g): the arm hangs straight down.
/// (Frame `i` of `link_frames` is joint `i`'s frame, whose origin is on joint `i`'s axis:
/// frame 4 is the elbow, frame 6 the wrist.)
#[test]
fn zero_configuration_hangs_straight_down() {
    let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
    let l = arm.lengths;
    let chain = arm.chain().unwrap();
    let frames = chain.link_frames(&[0.0; 7]).unwrap();
    let elbow = frames[4].translation.vector;
    let wrist = frames[6].translation.vector;
    let hand = chain.fk(&[0.0; 7]).unwrap().translation.vector;
    assert!(
        (elbow - Vector3::new(0.0, 0.0, -l.arm())).norm() < 1e-12,
        "elbow {elbow}"
    );
    assert!(
        (wrist - Vector3::new(0.0, 0.0, -l.arm() - l.forearm())).norm() < 1e-12,
        "wrist {wrist}"
    );
    assert!(
        (hand - Vector3::new(0.0, 0.0, -l.arm() - l.forearm() - l.grip_offset())).norm() < 1e-12,
        "hand {hand}"
    );
}

/// q1 = 90° (shoulder flexion) with the rest at zero raises the arm straight forward:
/// the elbow is at (0, a, 0).
#[test]
fn shoulder_flexion_of_90_degrees_points_the_arm_forward() {
    let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
    let chain = arm.chain().unwrap();
    let q = deg(&[90.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let elbow = chain.link_frames(&q).unwrap()[4].translation.vector;
    assert!(
        (elbow - Vector3::new(0.0, arm.lengths.arm(), 0.0)).norm() < 1e-12,
        "elbow {elbow}"
    );
}

/// q4 = 90° (elbow flexion) from the hanging arm brings the forearm forward, horizontal:
/// wrist at (0, f, −a).
#[test]
fn elbow_flexion_of_90_degrees_brings_the_forearm_forward() {
    let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
    let chain = arm.chain().unwrap();
    let q = deg(&[0.0, 0.0, 0.0, 90.0, 0.0, 0.0, 0.0]);
    let wrist = chain.link_frames(&q).unwrap()[6].translation.vector;
    let l = arm.lengths;
    assert!(
        (wrist - Vector3::new(0.0, l.forearm(), -l.arm())).norm() < 1e-12,
        "wrist {wrist}"
    );
}

#[test]
fn rest_posture_is_in_front_of_and_below_the_shoulder() {
    let chain = HumanArm::from_height(1.70, Side::Right)
        .unwrap()
        .chain()
        .unwrap();
    let q = deg(&REST_DEG);
    assert!(chain.within_limits(&q, 1e-12));
    let p = chain.fk(&q).unwrap().translation.vector;
    assert!(p.y > 0.1, "in front: {p}");
    assert!(p.z < -0.1, "below: {p}");
}

#[test]
fn left_arm_is_the_mirror_image_of_the_right_arm() {
    let right = HumanArm::from_height(1.62, Side::Right)
        .unwrap()
        .chain()
        .unwrap();
    let left = HumanArm::from_height(1.62, Side::Left)
        .unwrap()
        .chain()
        .unwrap();
    let s = kinematics::Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
    let mut r = rng(21);
    for _ in 0..200 {
        let q = random_q(&right, &mut r);
        let (tr, tl) = (right.fk(&q).unwrap(), left.fk(&q).unwrap());
        let mirrored_p = s * tr.translation.vector;
        let mirrored_r = s * tr.rotation.into_inner() * s;
        assert!((tl.translation.vector - mirrored_p).norm() < 1e-12);
        assert!((tl.rotation.into_inner() - mirrored_r).amax() < 1e-12);
        // the left hand is on the other side of the sagittal plane
        assert!((tl.translation.x + tr.translation.x).abs() < 1e-12);
        let _ = pose_gap(&tl, &tr);
    }
}
