//! Scalar manipulability measures.

use crate::{Matrix6xX, Vector3};
use nalgebra::{Dyn, Matrix, RawStorage, U3};

/// Yoshikawa's index of the full Jacobian, `m = sqrt(det(J Jᵀ))` (CAD&A 2023 eq. 1).
///
/// Mixes linear (m/rad) and angular (rad/rad) rows, as the paper does. 0 for fewer than six
/// joints or at a singularity (negative round-off is clamped).
pub fn yoshikawa(j: &Matrix6xX) -> f64 {
    if j.ncols() < 6 {
        return 0.0;
    }
    let m = j * j.transpose();
    m.determinant().max(0.0).sqrt()
}

/// Yoshikawa's index of the translational block, `sqrt(det(Jp Jpᵀ))` (m³ per rad³).
pub fn yoshikawa_translational<S: RawStorage<f64, U3, Dyn>>(jp: &Matrix<f64, U3, Dyn, S>) -> f64 {
    crate::ellipsoid::gram(jp).determinant().max(0.0).sqrt()
}

/// Inverse condition number of `J`, `σ_min/σ_max` ∈ [0, 1] (1 = isotropic, 0 = singular).
///
/// Computed from the eigenvalues of `J Jᵀ` (6 × 6): `sqrt(λ_min/λ_max)`; 0 for fewer than
/// six joints. The condition number itself is the reciprocal (infinite at a singularity,
/// which is why this crate returns the inverse).
pub fn inverse_condition_number(j: &Matrix6xX) -> f64 {
    if j.ncols() < 6 {
        return 0.0;
    }
    let eig = (j * j.transpose()).symmetric_eigenvalues();
    let max = eig.max();
    let min = eig.min().max(0.0);
    if max > 0.0 && max.is_finite() {
        (min / max).sqrt()
    } else {
        0.0
    }
}

/// Why a force capacity cannot be computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum MeasureError {
    /// The force direction is zero or not finite.
    InvalidDirection,
    /// One torque limit per joint (or one direction entry per task row) is needed.
    LengthMismatch {
        /// What the Jacobian needs.
        expected: usize,
        /// What was given.
        got: usize,
    },
}

impl std::fmt::Display for MeasureError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeasureError::InvalidDirection => {
                f.write_str("the force direction must be a non-zero finite vector")
            }
            MeasureError::LengthMismatch { expected, got } => {
                write!(f, "expected {expected} values, got {got}")
            }
        }
    }
}

impl std::error::Error for MeasureError {}

/// Static force capacity along a unit direction `d`: the largest force along `d` the arm can
/// resist before a joint reaches its torque limit, `min_i τ_max,i / |(Jpᵀ d)_i|` (no gravity).
///
/// # Arguments
/// * `j` — 6 × n geometric Jacobian; its translational rows are used.
/// * `d` — direction (normalised here).
/// * `tau_max` — one positive torque limit per joint (N·m).
///
/// # Returns
/// Newtons; `f64::INFINITY` when no joint feels a force along `d` (a singular direction in
/// which the structure alone holds the load).
///
/// # Errors
/// [`MeasureError::InvalidDirection`] for a zero or non-finite `d`,
/// [`MeasureError::LengthMismatch`] unless `tau_max` has one entry per joint.
pub fn force_capacity(j: &Matrix6xX, d: &Vector3, tau_max: &[f64]) -> Result<f64, MeasureError> {
    let n = d.norm();
    if !(n.is_finite() && n > 0.0) {
        return Err(MeasureError::InvalidDirection);
    }
    if tau_max.len() != j.ncols() {
        return Err(MeasureError::LengthMismatch {
            expected: j.ncols(),
            got: tau_max.len(),
        });
    }
    let d = d / n;
    let mut best = f64::INFINITY;
    for (i, &t) in tau_max.iter().enumerate() {
        let load = (j[(0, i)] * d.x + j[(1, i)] * d.y + j[(2, i)] * d.z).abs();
        if load > 0.0 {
            best = best.min(t / load);
        }
    }
    Ok(best)
}

/// Static force capacity after gravity: the largest force along unit direction `d` the tool can
/// exert while every joint stays within its limit, given the torques `tau_held` the joints
/// already spend (gravity, payload): `max F ≥ 0` with `|tau_held,i + F (Jpᵀ d)_i| ≤ τ_max,i`
/// for every `i`, i.e. `min_i (τ_max,i − s_i tau_held,i) / |(Jpᵀ d)_i|` with `s_i` the sign of
/// `(Jpᵀ d)_i` (CAD&A 2023's question: the force bound "strictly related to the joint
/// configuration", with the robot's own weight counted).
///
/// # Returns
/// Newtons; 0 when a joint is at or beyond its limit already in the direction `d` loads it;
/// `f64::INFINITY` when no joint feels a force along `d`.
///
/// # Errors
/// As [`force_capacity`]; [`MeasureError::LengthMismatch`] unless `tau_held` has one entry per
/// joint.
///
/// # Examples
/// ```
/// use manipulability::torque_capacity;
/// use nalgebra::Matrix6xX;
/// // One joint, 0.5 m lever along x pushing along y: 10 N m spent holding, 30 N m limit.
/// let mut j = Matrix6xX::zeros(1);
/// j[(1, 0)] = 0.5;
/// let up = nalgebra::Vector3::y();
/// assert_eq!(torque_capacity(&j, &up, &[10.0], &[30.0]).unwrap(), 40.0); // (30 − 10) / 0.5
/// assert_eq!(torque_capacity(&j, &-up, &[10.0], &[30.0]).unwrap(), 80.0); // (30 + 10) / 0.5
/// ```
pub fn torque_capacity(
    j: &Matrix6xX,
    d: &Vector3,
    tau_held: &[f64],
    tau_max: &[f64],
) -> Result<f64, MeasureError> {
    let n = d.norm();
    if !(n.is_finite() && n > 0.0) {
        return Err(MeasureError::InvalidDirection);
    }
    for got in [tau_max.len(), tau_held.len()] {
        if got != j.ncols() {
            return Err(MeasureError::LengthMismatch {
                expected: j.ncols(),
                got,
            });
        }
    }
    let d = d / n;
    let mut best = f64::INFINITY;
    for i in 0..j.ncols() {
        let load = j[(0, i)] * d.x + j[(1, i)] * d.y + j[(2, i)] * d.z;
        if load != 0.0 {
            let room = tau_max[i] - load.signum() * tau_held[i];
            best = best.min((room / load.abs()).max(0.0));
        }
    }
    Ok(best)
}

/// The smallest of [`torque_capacity`] over every direction: the largest force the tool can
/// exert whatever its direction, `min_i (τ_max,i − |tau_held,i|) / ‖Jp,i‖` (each joint's worst
/// direction loads it along its own column `Jp,i`, with the sign that adds to what it holds);
/// 0 when a joint is at or beyond its limit already.
///
/// # Errors
/// [`MeasureError::LengthMismatch`] unless both vectors have one entry per joint.
///
/// # Examples
/// ```
/// use manipulability::torque_capacity_any_direction;
/// use nalgebra::Matrix6xX;
/// let mut j = Matrix6xX::zeros(1);
/// j[(1, 0)] = 0.5;
/// assert_eq!(torque_capacity_any_direction(&j, &[10.0], &[30.0]).unwrap(), 40.0);
/// ```
pub fn torque_capacity_any_direction(
    j: &Matrix6xX,
    tau_held: &[f64],
    tau_max: &[f64],
) -> Result<f64, MeasureError> {
    for got in [tau_max.len(), tau_held.len()] {
        if got != j.ncols() {
            return Err(MeasureError::LengthMismatch {
                expected: j.ncols(),
                got,
            });
        }
    }
    let mut best = f64::INFINITY;
    for i in 0..j.ncols() {
        let lever = j.fixed_view::<3, 1>(0, i).norm();
        if lever > 0.0 {
            best = best.min(((tau_max[i] - tau_held[i].abs()) / lever).max(0.0));
        }
    }
    Ok(best)
}

/// Yoshikawa's index of any m × n Jacobian, `sqrt(det(J Jᵀ))` (0 when n < m).
///
/// For a planar two-link arm (2 × 2 Jacobian) this is `l1·l2·|sin q2|`.
pub fn yoshikawa_general(j: &nalgebra::DMatrix<f64>) -> f64 {
    if j.ncols() < j.nrows() {
        return 0.0;
    }
    (j * j.transpose()).determinant().max(0.0).sqrt()
}

/// [`force_capacity`] for any Jacobian whose rows are the task directions (`d` has one entry
/// per row): `min_i τ_max,i / |(Jᵀ d)_i|`, with the same errors.
pub fn force_capacity_general(
    j: &nalgebra::DMatrix<f64>,
    d: &nalgebra::DVector<f64>,
    tau_max: &[f64],
) -> Result<f64, MeasureError> {
    let n = d.norm();
    if !(n.is_finite() && n > 0.0) {
        return Err(MeasureError::InvalidDirection);
    }
    for (expected, got) in [(j.ncols(), tau_max.len()), (j.nrows(), d.len())] {
        if expected != got {
            return Err(MeasureError::LengthMismatch { expected, got });
        }
    }
    let load = j.transpose() * (d / n);
    Ok(tau_max
        .iter()
        .zip(load.iter())
        .filter(|(_, l)| l.abs() > 0.0)
        .map(|(t, l)| t / l.abs())
        .fold(f64::INFINITY, f64::min))
}
