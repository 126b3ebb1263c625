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

/// Static force capacity along a unit direction `d`: the largest force along `d` the arm can
/// resist before a joint reaches its torque limit, `min_i τ_max,i / |(Jpᵀ d)_i|` (no gravity).
///
/// # Arguments
/// * `j` — 6 × n geometric Jacobian; its translational rows are used.
/// * `d` — direction (normalised here; a zero vector gives 0).
/// * `tau_max` — one positive torque limit per joint (N·m).
///
/// # Returns
/// Newtons; `f64::INFINITY` when no joint feels a force along `d` (a singular direction in
/// which the structure alone holds the load), 0 for a zero direction or a length mismatch.
pub fn force_capacity(j: &Matrix6xX, d: &Vector3, tau_max: &[f64]) -> f64 {
    let n = d.norm();
    if n.is_nan() || n <= 0.0 || tau_max.len() != j.ncols() {
        return 0.0;
    }
    let d = d / n;
    let mut best = f64::INFINITY;
    for (i, &t) in tau_max.iter().enumerate() {
        let load = (j[(0, i)] * d.x + j[(1, i)] * d.y + j[(2, i)] * d.z).abs();
        if load > 0.0 {
            best = best.min(t / load);
        }
    }
    best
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
/// per row): `min_i τ_max,i / |(Jᵀ d)_i|`.
pub fn force_capacity_general(
    j: &nalgebra::DMatrix<f64>,
    d: &nalgebra::DVector<f64>,
    tau_max: &[f64],
) -> f64 {
    let n = d.norm();
    if n.is_nan() || n <= 0.0 || tau_max.len() != j.ncols() || d.len() != j.nrows() {
        return 0.0;
    }
    let load = j.transpose() * (d / n);
    tau_max
        .iter()
        .zip(load.iter())
        .filter(|(_, l)| l.abs() > 0.0)
        .map(|(t, l)| t / l.abs())
        .fold(f64::INFINITY, f64::min)
}
