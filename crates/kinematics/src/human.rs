//! The patient's 7-DOF arm (thesis `upper_limb_7Dof`, `arm_dimension`; docs/models.md §2).
//!
//! Seven revolute joints in standard DH: shoulder flexion–extension (q1), abduction–adduction
//! (q2), internal–external rotation (q3); elbow flexion–extension (q4), pronation–supination (q5);
//! wrist flexion–extension (q6), radial–ulnar deviation (q7). The world frame is the patient
//! frame: origin at the centre of the shoulder, +y forward, +z up.

use crate::{
    Chain, DhConvention, DhRow, DhTable, Error, JointLimits, Matrix3, Pose, Result, Rotation3,
    Translation3,
};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Anthropometric ratios of segment length to body height (thesis Table 5, `arm_dimension`).
pub mod ratios {
    /// Upper arm (shoulder to elbow) / height.
    pub const ARM: f64 = 0.161;
    /// Forearm (elbow to wrist) / height.
    pub const FOREARM: f64 = 0.146;
    /// Hand (wrist to fingertip) / height.
    pub const HAND: f64 = 0.106;
    /// Hand centre of gravity (the grip point) / hand length.
    pub const GRIP: f64 = 0.506;
}

/// Admissible body heights (m) for [`SegmentLengths::from_height`].
pub const HEIGHT_RANGE: (f64, f64) = (1.0, 2.3);

/// The thesis's rest posture (Machines 2022, §2), degrees: `[50, 0, 0, 33, 90, 0, −6]`.
pub const REST_DEG: [f64; 7] = [50.0, 0.0, 0.0, 33.0, 90.0, 0.0, -6.0];

/// Joint limits (degrees, lower then upper) of the thesis's code (docs/models.md §2).
///
/// The thesis's Table 6 gives 180° for q5's upper limit; the code, which produced the
/// tables, used 90°, and so does this model.
pub const LIMITS_DEG: [(f64, f64); 7] = [
    (-90.0, 90.0),
    (-120.0, 90.0),
    (-90.0, 90.0),
    (0.0, 150.0),
    (0.0, 90.0),
    (-70.0, 70.0),
    (-25.0, 35.0),
];

/// Joint names, q1 to q7.
pub const JOINT_NAMES: [&str; 7] = [
    "shoulder_flexion",
    "shoulder_abduction",
    "shoulder_rotation",
    "elbow_flexion",
    "elbow_pronation",
    "wrist_flexion",
    "wrist_deviation",
];

/// Which arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum Side {
    /// The right arm, as modelled in the thesis.
    #[default]
    Right,
    /// The left arm: the right arm mirrored in the sagittal plane of its shoulder frame.
    Left,
}

impl Side {
    /// The side's name as files and reports write it: `right` or `left`.
    pub fn as_str(self) -> &'static str {
        self.into()
    }
}

/// Segment lengths of the arm (m), validated: built by [`SegmentLengths::from_height`] or
/// [`SegmentLengths::new`] (also when deserialised), so every length is in (0, 1.5] m.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "RawLengths"))]
pub struct SegmentLengths {
    arm: f64,
    forearm: f64,
    hand: f64,
    grip_ratio: f64,
}

/// The serialised form of [`SegmentLengths`], checked on the way in.
#[cfg(feature = "serde")]
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLengths {
    arm: f64,
    forearm: f64,
    hand: f64,
    grip_ratio: f64,
}

#[cfg(feature = "serde")]
impl TryFrom<RawLengths> for SegmentLengths {
    type Error = Error;
    fn try_from(r: RawLengths) -> Result<Self> {
        let mut l = SegmentLengths::new(r.arm, r.forearm, r.hand)?;
        if !(r.grip_ratio.is_finite() && (0.0..=1.0).contains(&r.grip_ratio)) {
            return Err(Error::InvalidValue {
                field: "grip_ratio".into(),
                reason: format!("{} is not in [0, 1]", r.grip_ratio),
            });
        }
        l.grip_ratio = r.grip_ratio;
        Ok(l)
    }
}

impl SegmentLengths {
    /// Lengths scaled from body height `h` (thesis Table 5): arm 0.161 h, forearm 0.146 h,
    /// hand 0.106 h, grip at 0.506 of the hand. h = 1.70 m gives 0.2737, 0.2482, 0.1802 m.
    ///
    /// # Returns
    /// [`Error::InvalidValue`] when `h` is not within [`HEIGHT_RANGE`].
    pub fn from_height(h: f64) -> Result<Self> {
        if !(h.is_finite() && (HEIGHT_RANGE.0..=HEIGHT_RANGE.1).contains(&h)) {
            return Err(Error::InvalidValue {
                field: "height".into(),
                reason: format!("{h} m is outside {}–{} m", HEIGHT_RANGE.0, HEIGHT_RANGE.1),
            });
        }
        Ok(Self {
            arm: ratios::ARM * h,
            forearm: ratios::FOREARM * h,
            hand: ratios::HAND * h,
            grip_ratio: ratios::GRIP,
        })
    }

    /// Explicit (measured) lengths, grip at 0.506 of the hand (Machines 2022 Table 2 gives
    /// 0.280, 0.256, 0.189 m for a 1.75 m subject).
    ///
    /// # Returns
    /// [`Error::InvalidValue`] unless every length is in (0, 1.5] m.
    pub fn new(arm: f64, forearm: f64, hand: f64) -> Result<Self> {
        for (name, v) in [
            ("arm length", arm),
            ("forearm length", forearm),
            ("hand length", hand),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.5) {
                return Err(Error::InvalidValue {
                    field: name.into(),
                    reason: format!("{v} m is not in (0, 1.5] m"),
                });
            }
        }
        Ok(Self {
            arm,
            forearm,
            hand,
            grip_ratio: ratios::GRIP,
        })
    }

    /// Shoulder to elbow (m).
    pub fn arm(&self) -> f64 {
        self.arm
    }

    /// Elbow to wrist (m).
    pub fn forearm(&self) -> f64 {
        self.forearm
    }

    /// Wrist to fingertip, the full hand (m).
    pub fn hand(&self) -> f64 {
        self.hand
    }

    /// Grip point (the hand's centre of gravity) as a fraction of the hand (0.506).
    pub fn grip_ratio(&self) -> f64 {
        self.grip_ratio
    }

    /// Distance from the wrist to the grip point, `grip_ratio · hand` (0.0912 m at h = 1.70).
    pub fn grip_offset(&self) -> f64 {
        self.grip_ratio * self.hand
    }

    /// Full limb length, arm + forearm + hand (the thesis's `limb`, used for the point cloud).
    pub fn limb(&self) -> f64 {
        self.arm + self.forearm + self.hand
    }
}

/// The patient's arm model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct HumanArm {
    /// Segment lengths.
    pub lengths: SegmentLengths,
    /// Right or left arm.
    pub side: Side,
}

impl HumanArm {
    /// The arm of a patient of height `h` (m).
    pub fn from_height(h: f64, side: Side) -> Result<Self> {
        Ok(Self {
            lengths: SegmentLengths::from_height(h)?,
            side,
        })
    }

    /// The DH table of the right arm (thesis `upper_limb_7Dof`), rows `(d, a, α, offset)`.
    pub fn dh_table(&self) -> DhTable {
        use std::f64::consts::FRAC_PI_2 as H;
        let l = &self.lengths;
        DhTable {
            convention: DhConvention::Standard,
            rows: vec![
                DhRow::revolute(0.0, 0.0, H, H),
                DhRow::revolute(0.0, 0.0, H, H),
                DhRow::revolute(-l.arm, 0.0, H, H),
                DhRow::revolute(0.0, 0.0, -H, 0.0),
                DhRow::revolute(-l.forearm, 0.0, H, 0.0),
                DhRow::revolute(0.0, 0.0, H, H),
                DhRow::revolute(0.0, -l.grip_offset(), -H, 0.0),
            ],
            flange: Pose::identity(),
        }
    }

    /// The arm as a [`Chain`] in the patient frame, with joint names and limits.
    ///
    /// # Behavior
    /// base = `[[0,0,1],[1,0,0],[0,1,0]]`, tool = `diag(−1, −1, 1)` (docs/models.md §2). The left arm is
    /// [`Chain::mirrored`]: the same joint values give the mirror-image posture about the
    /// shoulder's sagittal plane, in a frame with its origin at the left shoulder.
    ///
    /// # Returns
    /// An error only when a segment length is not finite.
    pub fn chain(&self) -> Result<Chain> {
        let mut chain = Chain::from_dh(format!("human-{}", self.side_name()), self.dh_table())?;
        for (i, ((lo, hi), name)) in LIMITS_DEG.iter().zip(JOINT_NAMES).enumerate() {
            chain.set_limits(i, JointLimits::new(lo.to_radians(), hi.to_radians()));
            chain.set_joint_name(i, name);
        }
        let base = Matrix3::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        chain.set_base(Pose::from_parts(
            Translation3::identity(),
            Rotation3::from_matrix_unchecked(base),
        ));
        let tool = Matrix3::from_diagonal(&crate::Vector3::new(-1.0, -1.0, 1.0));
        chain.set_tool(Pose::from_parts(
            Translation3::identity(),
            Rotation3::from_matrix_unchecked(tool),
        ));
        Ok(match self.side {
            Side::Right => chain,
            Side::Left => chain.mirrored(),
        })
    }

    fn side_name(&self) -> &'static str {
        self.side.as_str()
    }
}
