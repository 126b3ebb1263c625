//! Denavit–Hartenberg parameter tables, standard (distal) and modified (Craig, proximal).
//!
//! Standard, as in the Robotics Toolbox (`Link`/`Revolute`, thesis `UR5_definition`,
//! `upper_limb_7Dof`): `A_i = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)`.
//!
//! Modified (Craig; Franka's published Panda table, CAD&A 2023):
//! `A_i = Rx(α_{i-1}) · Tx(a_{i-1}) · Rz(θ_i) · Tz(d_i)`, where row `i` holds
//! `α_{i-1}` and `a_{i-1}` (the layout of Franka's table).
//!
//! For a revolute row `θ_i = q_i + offset_i` and `d_i` is fixed; for a prismatic row
//! `d_i = d + q_i + offset_i` and `θ_i = theta` is fixed.

use crate::{JointKind, Pose, Rotation3, Translation3, Vector3};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Which Denavit–Hartenberg convention a table uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum DhConvention {
    /// Standard (distal) DH: `Rz(θ) Tz(d) Tx(a) Rx(α)`.
    Standard,
    /// Modified (proximal, Craig) DH: `Rx(α) Tx(a) Rz(θ) Tz(d)`.
    Modified,
}

impl DhConvention {
    /// Lower-case name used in presets and command-line output.
    pub fn as_str(self) -> &'static str {
        self.into()
    }
}

/// One row of a DH table. Lengths in metres, angles in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct DhRow {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Link offset along z (the fixed part for a prismatic row).
    pub d: f64,
    /// Link length along x.
    pub a: f64,
    /// Link twist about x.
    pub alpha: f64,
    /// Fixed joint angle of a prismatic row (ignored for revolute rows).
    pub theta: f64,
    /// Constant added to the joint value.
    pub offset: f64,
}

impl DhRow {
    /// A revolute row `(d, a, α, offset)`, the thesis's column order.
    pub const fn revolute(d: f64, a: f64, alpha: f64, offset: f64) -> Self {
        Self {
            kind: JointKind::Revolute,
            d,
            a,
            alpha,
            theta: 0.0,
            offset,
        }
    }

    /// A prismatic row with fixed angle `theta` and fixed length `d`.
    pub const fn prismatic(theta: f64, d: f64, a: f64, alpha: f64, offset: f64) -> Self {
        Self {
            kind: JointKind::Prismatic,
            d,
            a,
            alpha,
            theta,
            offset,
        }
    }

    /// The row's homogeneous transform for joint value `q`, in the given convention.
    ///
    /// Used as the reference definition in tests; chains use the folded form.
    pub fn transform(&self, convention: DhConvention, q: f64) -> Pose {
        let (theta, d) = match self.kind {
            JointKind::Revolute => (q + self.offset, self.d),
            JointKind::Prismatic => (self.theta, self.d + q + self.offset),
        };
        let rz = rot_z(theta);
        let tz = trans(0.0, 0.0, d);
        let tx = trans(self.a, 0.0, 0.0);
        let rx = rot_x(self.alpha);
        match convention {
            DhConvention::Standard => rz * tz * tx * rx,
            DhConvention::Modified => rx * tx * rz * tz,
        }
    }
}

/// A complete DH description: convention, rows and a fixed flange transform after the last row.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct DhTable {
    /// The convention of every row.
    pub convention: DhConvention,
    /// One row per joint, base to tip.
    pub rows: Vec<DhRow>,
    /// Fixed transform applied after the last row (for example Franka's 0.107 m flange).
    pub flange: Pose,
}

pub(crate) fn rot_z(angle: f64) -> Pose {
    Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_axis_angle(&Vector3::z_axis(), angle),
    )
}

pub(crate) fn rot_x(angle: f64) -> Pose {
    Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_axis_angle(&Vector3::x_axis(), angle),
    )
}

pub(crate) fn trans(x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(Translation3::new(x, y, z), Rotation3::identity())
}
