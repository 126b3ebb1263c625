//! One joint of a serial chain: its fixed origin, axis, kind, offset and limits.

use crate::{Pose, Rotation3, UnitVector3, Vector3};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum JointKind {
    /// Rotation about the joint axis; the joint value is an angle in radians.
    Revolute,
    /// Translation along the joint axis; the joint value is a length in metres.
    Prismatic,
}

/// Closed interval of admissible joint values (radians or metres).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct JointLimits {
    /// Smallest admissible value.
    pub lower: f64,
    /// Largest admissible value.
    pub upper: f64,
}

impl JointLimits {
    /// Builds a limit interval.
    ///
    /// # Returns
    /// `None` when `lower > upper` or either bound is not finite.
    pub fn new(lower: f64, upper: f64) -> Option<Self> {
        (lower.is_finite() && upper.is_finite() && lower <= upper).then_some(Self { lower, upper })
    }

    /// Whether `value` lies inside the interval, with a tolerance `tol` on both sides.
    pub fn contains(&self, value: f64, tol: f64) -> bool {
        value >= self.lower - tol && value <= self.upper + tol
    }

    /// The value clamped into the interval.
    pub fn clamp(&self, value: f64) -> f64 {
        value.clamp(self.lower, self.upper)
    }
}

/// A single actuated joint.
///
/// The joint's moving frame is `origin · motion(q + offset)`, expressed in the
/// moving frame of the previous joint (or of the chain base for the first joint),
/// where `motion` is a rotation about `axis` (revolute) or a translation along it
/// (prismatic). Fixed transforms between joints are folded into `origin`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Joint {
    /// Joint name (from the preset or URDF file).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Fixed transform from the previous moving frame to this joint's frame at zero motion.
    pub origin: Pose,
    /// Motion axis, in the joint frame.
    pub axis: UnitVector3,
    /// Constant added to the joint value before the motion is applied
    /// (the Robotics Toolbox's `offset`).
    pub offset: f64,
    /// Position limits, if the joint has any.
    pub limits: Option<JointLimits>,
    /// Largest torque (N·m, revolute) or force (N, prismatic) the joint can exert, where published.
    pub max_effort: Option<f64>,
}

impl Joint {
    /// The joint's motion for value `q` (the offset is added here).
    ///
    /// # Performance
    /// One `sin_cos` for a revolute joint; no allocation.
    #[inline]
    pub fn motion(&self, q: f64) -> Pose {
        let v = q + self.offset;
        match self.kind {
            JointKind::Revolute => Pose::from_parts(
                Vector3::zeros().into(),
                Rotation3::from_axis_angle(&self.axis, v),
            ),
            JointKind::Prismatic => {
                Pose::from_parts((self.axis.into_inner() * v).into(), Rotation3::identity())
            }
        }
    }

    /// Whether `q` is inside the joint's limits (always true for an unlimited joint).
    pub fn within_limits(&self, q: f64, tol: f64) -> bool {
        self.limits.is_none_or(|l| l.contains(q, tol))
    }
}
