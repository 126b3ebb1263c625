//! The composite-rigid-body algorithm for the joint-space mass matrix.

use super::bodies::Bodies;
use crate::{Matrix3, Vector3};

/// `Mᵢⱼ = Sᵢᵀ I꜀ⱼ Sⱼ` (`i ≤ j`, then mirrored), with world-frame spatial vectors about the
/// base point: joint `j`'s motion `Sⱼ = (zⱼ, pⱼ × zⱼ)` (revolute) or `(0, zⱼ)` (prismatic), and
/// the composite inertia of links `k ≥ j` kept as its mass `m`, first moment `h = Σ mₖ cₖ` and
/// rotational inertia about the base point `I = Σ Iₖ + mₖ (‖cₖ‖² E − cₖ cₖᵀ)`; the force it
/// takes to move it along `S = (ω, v)` is `(I ω + h × v, m v − h × ω)` (Featherstone 2008,
/// §2.13), and `Mᵢⱼ` its power along `Sᵢ`.
pub(super) fn mass_matrix<const N: usize>(b: &Bodies<N>, out: &mut nalgebra::DMatrix<f64>) {
    let n = b.n;
    let (mut m, mut h, mut inertia) = (0.0, Vector3::zeros(), Matrix3::zeros());
    // Each joint's motion axis, once.
    let mut motion = [(Vector3::zeros(), Vector3::zeros()); N];
    for (i, s) in motion.iter_mut().enumerate().take(n) {
        let z = b.axis[i];
        *s = if b.prismatic[i] {
            (Vector3::zeros(), z)
        } else {
            (z, b.at[i].cross(&z))
        };
    }
    for j in (0..n).rev() {
        let (mk, c) = (b.mass[j], b.com[j]);
        m += mk;
        h += c * mk;
        inertia += b.inertia[j] + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mk;
        let (w, v) = motion[j];
        let torque = inertia * w + h.cross(&v);
        let force = v * m - h.cross(&w);
        for (i, (wi, vi)) in motion.iter().enumerate().take(j + 1) {
            let mij = wi.dot(&torque) + vi.dot(&force);
            out[(i, j)] = mij;
            out[(j, i)] = mij;
        }
    }
}
