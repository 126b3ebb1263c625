//! The alignment index of two ellipsoids (thesis `index` and `semiassi_ur`; Machines 2022 eq. 5).

use crate::Ellipsoid;

/// `I = Σ_i |a_i · b_i| / Σ_i ‖a_i‖‖b_i‖`, with `a_i = σ_i u_i` the scaled axes of `a` and
/// `b_i` those of `b`, axis `i` paired with axis `i` (largest with largest).
///
/// # Behavior
/// Both ellipsoids must be expressed in the same frame; only their orientation matters
/// (the thesis's `semiassi_ur` also carried the sub-centimetre offset between the two
/// end-effector positions into the axes: this function does not, docs/models.md §6). Pass
/// normalised ellipsoids ([`Ellipsoid::normalised`]) to reproduce the thesis.
///
/// # Returns
/// A value in [0, 1]: 1 when the ellipsoids' axes coincide (up to sign), 0 when every
/// pair is orthogonal or either ellipsoid is null.
pub fn alignment_index(a: &Ellipsoid, b: &Ellipsoid) -> f64 {
    let mut num = 0.0;
    let mut den = 0.0;
    for i in 0..3 {
        let w = a.semi_axes[i] * b.semi_axes[i];
        num += w * a.axes[i].dot(&b.axes[i]).abs();
        den += w;
    }
    if den > 0.0 && num.is_finite() && den.is_finite() {
        (num / den).clamp(0.0, 1.0)
    } else {
        0.0
    }
}
