//! The seated patient as capsules, boxes and a ball (docs/models.md §10.2).
//!
//! Patient frame: origin at the exercising shoulder, +y forward, +z up, +x to the patient's
//! right. Lengths and widths are Drillis & Contini's fractions of body height `H` (Drillis &
//! Contini 1966, as reproduced in Winter, *Biomechanics and Motor Control of Human Movement*,
//! 4th ed., 2009, Fig. 4.1; `data/anthropometry.md`): shoulder 0.818 H, chin 0.870 H,
//! top of the head 1.000 H, hip joint 0.530 H, knee 0.285 H above the floor standing, shoulder
//! width 0.259 H, hip width 0.191 H. Girths are not in that table: the radii and depths below
//! are stated assumptions (a typical adult at H = 1.70 m: upper arm ≈ 30 cm round, forearm
//! ≈ 26 cm, neck ≈ 38 cm, chest ≈ 24 cm deep), generous rather than tight so that a margin
//! errs on the safe side. The exercising arm follows the arm's posture; the other arm rests,
//! upper arm hanging and forearm forward; the thighs are horizontal (seated).

use kinematics::geometry::{Point3, Shape, Solid};
use kinematics::human::{SegmentLengths, Side};
use kinematics::{Pose, Rotation3, Translation3, Vector3};

/// Body dimensions as fractions of height (Drillis & Contini, via Winter 2009 Fig. 4.1).
pub mod ratios {
    /// Shoulder height (standing) / H.
    pub const SHOULDER: f64 = 0.818;
    /// Chin height / H.
    pub const CHIN: f64 = 0.870;
    /// Hip-joint height / H.
    pub const HIP: f64 = 0.530;
    /// Knee height / H.
    pub const KNEE: f64 = 0.285;
    /// Shoulder width (between the shoulder points) / H.
    pub const SHOULDER_WIDTH: f64 = 0.259;
    /// Hip width / H.
    pub const HIP_WIDTH: f64 = 0.191;
    /// Head height (chin to crown, 1 − 0.870) / H.
    pub const HEAD: f64 = 1.0 - CHIN;
}

/// Assumed girths, as fractions of H (not from the table; see the module docs).
pub mod assumed {
    /// Upper-arm radius / H (0.048 m at 1.70 m: a 30 cm girth).
    pub const UPPER_ARM_RADIUS: f64 = 0.028;
    /// Forearm radius / H (0.041 m: 26 cm).
    pub const FOREARM_RADIUS: f64 = 0.024;
    /// Hand radius / H (0.034 m: over the hand's thickness and most of its width).
    pub const HAND_RADIUS: f64 = 0.020;
    /// Neck radius / H (0.060 m: 38 cm).
    pub const NECK_RADIUS: f64 = 0.035;
    /// Head radius / H (half the head height).
    pub const HEAD_RADIUS: f64 = super::ratios::HEAD / 2.0;
    /// Torso depth / H (0.24 m).
    pub const TORSO_DEPTH: f64 = 0.14;
    /// Radius of the capsule joining the shoulders / H.
    pub const SHOULDER_RADIUS: f64 = 0.03;
    /// Thigh radius / H (0.077 m).
    pub const THIGH_RADIUS: f64 = 0.045;
    /// Pelvis height / H.
    pub const PELVIS_HEIGHT: f64 = 0.10;
}

/// The names of the exercising arm's segments, in [`PatientBody::arm_solids`]'s order.
pub const ARM_SEGMENTS: [&str; 3] = ["upper_arm", "forearm", "hand"];

/// The seated patient: the solids that do not move (torso, head, the other arm, …) and the
/// radii of the exercising arm's three segments.
#[derive(Debug, Clone, PartialEq)]
pub struct PatientBody {
    /// Body height the dimensions are scaled from (m).
    pub height: f64,
    /// Solids fixed in the patient frame.
    pub fixed: Vec<Solid>,
    /// Radii of the exercising upper arm, forearm and hand (m).
    pub arm_radii: [f64; 3],
    hand_over_grip: f64,
}

impl PatientBody {
    /// The seated body of a patient of height `height` (m) with arm `lengths`, exercising the
    /// `side` arm.
    ///
    /// # Examples
    /// ```
    /// use kinematics::human::{SegmentLengths, Side};
    /// let body = optimiser::collision::PatientBody::seated(
    ///     1.70, &SegmentLengths::from_height(1.70).unwrap(), Side::Right);
    /// assert!(body.fixed.iter().any(|s| s.name == "head"));
    /// ```
    pub fn seated(height: f64, lengths: &SegmentLengths, side: Side) -> Self {
        let h = height;
        // The body lies towards −x of a right shoulder, +x of a left one.
        let toward_body = match side {
            Side::Right => -1.0,
            Side::Left => 1.0,
        };
        let width = ratios::SHOULDER_WIDTH * h;
        let mid = toward_body * width / 2.0;
        let other = toward_body * width;
        let hip_z = -(ratios::SHOULDER - ratios::HIP) * h;
        let capsule = |name: &str, a: [f64; 3], b: [f64; 3], r: f64| Solid {
            name: name.into(),
            pose: Pose::identity(),
            shape: Shape::Capsule {
                a: Point3::from(a),
                b: Point3::from(b),
                radius: r,
            },
        };
        let at = |x: f64, y: f64, z: f64| {
            Pose::from_parts(Translation3::new(x, y, z), Rotation3::identity())
        };
        let shoulder_r = assumed::SHOULDER_RADIUS * h;
        let torso_top = -shoulder_r;
        let hip_w = ratios::HIP_WIDTH * h;
        let thigh = (ratios::HIP - ratios::KNEE) * h;
        let (arm, forearm, hand) = (lengths.arm(), lengths.forearm(), lengths.hand());
        let radii = [
            assumed::UPPER_ARM_RADIUS * h,
            assumed::FOREARM_RADIUS * h,
            assumed::HAND_RADIUS * h,
        ];
        let fixed = vec![
            Solid {
                name: "torso".into(),
                pose: at(mid, 0.0, (torso_top + hip_z) / 2.0),
                shape: Shape::Cuboid {
                    size: Vector3::new(hip_w, assumed::TORSO_DEPTH * h, torso_top - hip_z),
                },
            },
            Solid {
                name: "pelvis".into(),
                pose: at(mid, 0.0, hip_z),
                shape: Shape::Cuboid {
                    size: Vector3::new(hip_w, assumed::TORSO_DEPTH * h, assumed::PELVIS_HEIGHT * h),
                },
            },
            capsule("shoulders", [0.0; 3], [other, 0.0, 0.0], shoulder_r),
            capsule(
                "neck",
                [mid, 0.0, 0.0],
                [mid, 0.0, (ratios::CHIN - ratios::SHOULDER) * h],
                assumed::NECK_RADIUS * h,
            ),
            Solid {
                name: "head".into(),
                pose: at(
                    mid,
                    0.0,
                    (ratios::CHIN - ratios::SHOULDER + ratios::HEAD / 2.0) * h,
                ),
                shape: Shape::Sphere {
                    radius: assumed::HEAD_RADIUS * h,
                },
            },
            capsule(
                "thigh_left",
                [mid - hip_w / 4.0, 0.0, hip_z],
                [mid - hip_w / 4.0, thigh, hip_z],
                assumed::THIGH_RADIUS * h,
            ),
            capsule(
                "thigh_right",
                [mid + hip_w / 4.0, 0.0, hip_z],
                [mid + hip_w / 4.0, thigh, hip_z],
                assumed::THIGH_RADIUS * h,
            ),
            capsule(
                "resting_upper_arm",
                [other, 0.0, 0.0],
                [other, 0.0, -arm],
                radii[0],
            ),
            capsule(
                "resting_forearm",
                [other, 0.0, -arm],
                [other, forearm, -arm],
                radii[1],
            ),
            capsule(
                "resting_hand",
                [other, forearm, -arm],
                [other, forearm + hand, -arm],
                radii[2],
            ),
        ];
        Self {
            height,
            fixed,
            arm_radii: radii,
            hand_over_grip: 1.0 / lengths.grip_ratio().max(1e-9),
        }
    }

    /// Where the exercising shoulder of a seated patient of height `h` (m) sits in a chair frame
    /// (m): origin on the seat's midline where the seat's surface (the pelvis's underside,
    /// [`assumed::PELVIS_HEIGHT`]`/2 · h` below the hips) meets the chair's back, +x right, +y
    /// forward, +z up; the patient's back rests on the chair's back, so the shoulders are half
    /// a torso depth ([`assumed::TORSO_DEPTH`]) in front of it.
    /// The difference of two patients' positions is how far apart their patient frames are on
    /// the same chair.
    ///
    /// # Examples
    /// ```
    /// use kinematics::human::Side;
    /// use optimiser::collision::PatientBody;
    /// let tall = PatientBody::shoulder_over_seat(1.85, Side::Right);
    /// let short = PatientBody::shoulder_over_seat(1.55, Side::Right);
    /// assert!(tall.z > short.z && tall.x > short.x);
    /// ```
    pub fn shoulder_over_seat(h: f64, side: Side) -> Vector3 {
        let sign = match side {
            Side::Right => 1.0,
            Side::Left => -1.0,
        };
        Vector3::new(
            sign * ratios::SHOULDER_WIDTH / 2.0 * h,
            assumed::TORSO_DEPTH / 2.0 * h,
            (ratios::SHOULDER - ratios::HIP + assumed::PELVIS_HEIGHT / 2.0) * h,
        )
    }

    /// The exercising arm's upper arm, forearm and hand at a posture, from the arm chain's
    /// [`link_frames`](kinematics::Chain::link_frames) (shoulder = frame 0, elbow = frame 4,
    /// wrist = frame 6, grip point = the tool frame 8; the hand runs from the wrist through the
    /// grip point to the fingertip).
    pub fn arm_solids(&self, frames: &[Pose]) -> [Solid; 3] {
        let p = |i: usize| Point3::from(frames[i].translation.vector);
        let (shoulder, elbow, wrist, grip) = (p(0), p(4), p(6), p(frames.len() - 1));
        let tip = wrist + (grip - wrist) * self.hand_over_grip;
        let seg = |name: &str, a: Point3, b: Point3, r: f64| Solid {
            name: name.into(),
            pose: Pose::identity(),
            shape: Shape::Capsule { a, b, radius: r },
        };
        [
            seg(ARM_SEGMENTS[0], shoulder, elbow, self.arm_radii[0]),
            seg(ARM_SEGMENTS[1], elbow, wrist, self.arm_radii[1]),
            seg(ARM_SEGMENTS[2], wrist, tip, self.arm_radii[2]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::human::HumanArm;

    #[test]
    fn arm_segments_have_the_arms_lengths_at_any_posture() {
        let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
        let chain = arm.chain().unwrap();
        let body = PatientBody::seated(1.70, &arm.lengths, Side::Right);
        for q in [
            [0.0; 7],
            [0.9, -0.3, 0.4, 1.2, 0.7, 0.2, -0.1],
            [-0.5, -1.5, 1.0, 0.3, 1.4, -0.6, 0.3],
        ] {
            let frames = chain.link_frames(&q).unwrap();
            let [u, f, h] = body.arm_solids(&frames);
            let len = |s: &Solid| match &s.shape {
                Shape::Capsule { a, b, .. } => (b - a).norm(),
                _ => unreachable!(),
            };
            assert!((len(&u) - arm.lengths.arm()).abs() < 1e-12);
            assert!((len(&f) - arm.lengths.forearm()).abs() < 1e-12);
            assert!((len(&h) - arm.lengths.hand()).abs() < 1e-12);
        }
    }

    #[test]
    fn the_body_lies_on_the_far_side_of_the_exercising_shoulder() {
        let l = SegmentLengths::from_height(1.70).unwrap();
        let right = PatientBody::seated(1.70, &l, Side::Right);
        let left = PatientBody::seated(1.70, &l, Side::Left);
        let head_x = |b: &PatientBody| {
            b.fixed
                .iter()
                .find(|s| s.name == "head")
                .unwrap()
                .pose
                .translation
                .x
        };
        assert!(head_x(&right) < -0.2 && (head_x(&right) + head_x(&left)).abs() < 1e-12);
    }
}
