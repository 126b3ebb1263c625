//! Serial kinematic chains for cobot stations and the patient's arm.
//!
//! * [`Chain`] — plain data: joints in folded form, base, flange and tool; built from a
//!   [`DhTable`] (standard or modified DH, [`dh`]), from a URDF file ([`urdf`]) or from a
//!   [preset] shipped in `data/robots/`.
//! * Forward kinematics ([`Chain::fk`], [`Chain::link_frames`]) and the world-frame geometric
//!   Jacobian ([`Chain::jacobian`]), pure functions of `(&Chain, q)`.
//! * Inverse kinematics: bounded damped least squares for any chain ([`ik::solve`]) and the
//!   closed form of the Universal Robots family ([`ik::ur`]).
//! * The patient's 7-DOF arm scaled from height ([`human::HumanArm`], thesis `upper_limb_7Dof`).
//!
//! Features (all on by default): `serde` (Serialize/Deserialize on the public types),
//! `presets` (the embedded robot presets, [`preset`]; needs `serde`), `urdf` (URDF import,
//! [`urdf`]). With `default-features = false` the crate is chains, FK, Jacobians, IK and the
//! patient's arm on nalgebra alone.
//!
//! Units: SI and radians throughout. The nalgebra version used in the public API is
//! re-exported as [`nalgebra`], so dependants need not pin their own.
//!
//! ```
//! use kinematics::{preset, Vector3};
//! let ur5e = preset::load("ur5e").unwrap();
//! let q = [0.0, -1.57, 1.57, 0.0, 1.57, 0.0];
//! let pose = ur5e.fk(&q).unwrap();
//! let jac = ur5e.jacobian(&q).unwrap();
//! assert_eq!(jac.shape(), (6, 6));
//! assert!(pose.translation.vector.norm() < 1.0);
//! # let _ = Vector3::x();
//! ```
#![warn(missing_docs)]

pub use nalgebra;

mod chain;
pub mod dh;
pub mod dh_fit;
pub mod dynamics;
mod error;
pub mod geometry;
pub mod human;
pub mod ik;
pub mod inertial;
pub mod input;
mod joint;
pub mod limb_load;
#[cfg(feature = "presets")]
pub mod preset;
mod reach;
pub mod redundancy;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use chain::{Chain, MAX_DOF};
pub use dh::{DhConvention, DhRow, DhTable};
pub use error::{Error, Result};
pub use joint::{Joint, JointKind, JointLimits};

/// A rigid transform (rotation matrix + translation), `f64`.
///
/// A rotation *matrix* rather than a quaternion: composing matrices along a chain and
/// turning them about a joint's z axis is cheaper, and FK is the hot path.
pub type Pose = nalgebra::IsometryMatrix3<f64>;
/// 3-vector, `f64`.
pub type Vector3 = nalgebra::Vector3<f64>;
/// Unit 3-vector, `f64`.
pub type UnitVector3 = nalgebra::Unit<nalgebra::Vector3<f64>>;
/// 3 × 3 matrix, `f64`.
pub type Matrix3 = nalgebra::Matrix3<f64>;
/// Rotation matrix, `f64`.
pub type Rotation3 = nalgebra::Rotation3<f64>;
/// Unit quaternion, `f64`.
pub type UnitQuaternion = nalgebra::UnitQuaternion<f64>;
/// Translation, `f64`.
pub type Translation3 = nalgebra::Translation3<f64>;
/// A 6 × n matrix (Jacobians: linear rows first, then angular).
pub type Matrix6xX = nalgebra::Matrix6xX<f64>;

/// Wraps an angle into `(−π, π]`.
///
/// # Examples
/// ```
/// use kinematics::wrap_angle;
/// use std::f64::consts::PI;
/// assert_eq!(wrap_angle(-0.1), -0.1); // already in range: unchanged
/// assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
/// assert!((wrap_angle(-PI) - PI).abs() < 1e-12); // −π maps to π
/// ```
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // Within two turns (nearly every call: differences of joint angles), one or two exact
    // subtractions; an angle already in (−π, π] comes back unchanged, bit for bit.
    if a.abs() <= 2.0 * TAU {
        let mut w = a;
        while w > PI {
            w -= TAU;
        }
        while w <= -PI {
            w += TAU;
        }
        return w;
    }
    let mut w = a.rem_euclid(TAU);
    if w > PI {
        w -= TAU;
    }
    w
}

/// Builds a pose from a position and a rotation matrix given row by row.
///
/// The rotation is re-orthonormalised (nearest rotation) so that rounded user input is
/// accepted.
///
/// # Errors
/// [`Error::InvalidValue`] naming `position` or `rotation`: a non-finite value, rows that are
/// not orthonormal (‖RᵀR − I‖ > 1e-3), or a reflection (determinant ≤ 0).
///
/// # Examples
/// ```
/// let p = kinematics::pose_from_rows([0.1, 0.2, 0.3], [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
/// assert!((p.translation.vector.z - 0.3).abs() < 1e-15);
/// assert!(kinematics::pose_from_rows([0.0; 3], [[1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).is_err());
/// ```
pub fn pose_from_rows(position: [f64; 3], rows: [[f64; 3]; 3]) -> Result<Pose> {
    let bad = |field: &str, reason: &str| {
        Err(Error::InvalidValue {
            field: field.into(),
            reason: reason.into(),
        })
    };
    let m = Matrix3::from_fn(|r, c| rows[r][c]);
    if !position.iter().all(|v| v.is_finite()) {
        return bad("position", "not three finite numbers");
    }
    if !m.iter().all(|v| v.is_finite()) {
        return bad("rotation", "not nine finite numbers");
    }
    if (m.transpose() * m - Matrix3::identity()).norm() > 1e-3 {
        return bad(
            "rotation",
            "not a rotation matrix: the rows are not orthonormal",
        );
    }
    if m.determinant() <= 0.0 {
        return bad(
            "rotation",
            "not a rotation matrix: the determinant is not +1 (a reflection)",
        );
    }
    let rot = Rotation3::from_matrix(&m);
    Ok(Pose::from_parts(
        Translation3::new(position[0], position[1], position[2]),
        rot,
    ))
}

/// Rotation `Rz(yaw)·Ry(pitch)·Rx(roll)` (URDF's fixed-axis roll-pitch-yaw).
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rotation3 {
    Rotation3::from_euler_angles(roll, pitch, yaw)
}

/// The rotation vector (axis × angle, radians) of a rotation: the logarithm map.
///
/// # Behavior
/// Computed from the unit quaternion `(w, v)` as `2·atan2(|v|, w)·v/|v|`, which keeps full
/// relative precision for tiny angles (the trace-based `acos` loses half the digits near 0,
/// which matters for IK tolerances of 1e-9 rad and for finite differences). For `|v| → 0`
/// it tends to `2v`.
pub fn rotation_vector(r: &Rotation3) -> Vector3 {
    let q = UnitQuaternion::from_rotation_matrix(r);
    let (w, v) = (q.w, q.imag());
    let (w, v) = if w < 0.0 { (-w, -v) } else { (w, v) };
    let n = v.norm();
    if n < 1e-300 {
        return v * 2.0;
    }
    v * (2.0 * n.atan2(w) / n)
}

#[cfg(test)]
mod tests {
    use super::wrap_angle;
    use std::f64::consts::PI;

    /// Against `atan2(sin a, cos a)` (an independent wrap), on both paths (within two turns and
    /// beyond), and angles already in range come back bit for bit.
    #[test]
    fn wrap_angle_agrees_with_atan2_and_keeps_angles_in_range() {
        for k in -4000..=4000 {
            let a = k as f64 * 0.01 + 0.003;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            let want = a.sin().atan2(a.cos());
            let d = (w - want).abs();
            assert!(
                d < 1e-12 || (d - 2.0 * PI).abs() < 1e-12,
                "{a}: {w} vs {want}"
            );
            if a > -PI && a <= PI {
                assert_eq!(w.to_bits(), a.to_bits());
            }
        }
        for a in [1e6, -1e6, 123.456, -987.654] {
            let w = wrap_angle(a);
            assert!((w - a.sin().atan2(a.cos())).abs() < 1e-9, "{a}");
        }
    }
}
