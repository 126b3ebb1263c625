//! The recursive Newton–Euler algorithm in world-frame vectors, its gravity-only form and the
//! kinetic energy.

use super::bodies::Bodies;
use super::Wrench;
use crate::Vector3;

/// `τ = M q̈ + C q̇ + g + Jᵀ w` (see [`crate::Chain::inverse_dynamics`]).
///
/// Forward pass, link by link: `ωᵢ = ωᵢ₋₁ + zᵢ q̇ᵢ`, `ω̇ᵢ = ω̇ᵢ₋₁ + zᵢ q̈ᵢ + ωᵢ₋₁ × zᵢ q̇ᵢ`
/// (revolute; a prismatic joint adds `zᵢ q̈ᵢ + 2 ωᵢ₋₁ × zᵢ q̇ᵢ` to the linear acceleration
/// instead), the acceleration `a` of a point carried from axis to axis by
/// `a' = a + ω̇ × d + ω × (ω × d)`, starting from `−gravity` at the base; each link's force
/// `Fᵢ = mᵢ a(cᵢ)` and moment `Nᵢ = Iᵢ ω̇ᵢ + ωᵢ × Iᵢ ωᵢ` at its centre of mass. Backward pass
/// from the tool's wrench: `fᵢ = Fᵢ + fᵢ₊₁`, `nᵢ = Nᵢ + (cᵢ − pᵢ) × Fᵢ + nᵢ₊₁ + (pᵢ₊₁ − pᵢ) × fᵢ₊₁`
/// about joint `i`'s axis point `pᵢ`; `τᵢ = zᵢ · nᵢ` (revolute) or `zᵢ · fᵢ` (prismatic).
pub(super) fn rnea<const N: usize>(
    b: &Bodies<N>,
    qd: &[f64],
    qdd: &[f64],
    gravity: &Vector3,
    wrench: &Wrench,
    out: &mut [f64],
) {
    let n = b.n;
    let mut force = [Vector3::zeros(); N];
    let mut moment = [Vector3::zeros(); N];
    let (mut w, mut wd, mut a) = (Vector3::zeros(), Vector3::zeros(), -gravity);
    // The point whose acceleration `a` is (a point of the current link).
    let mut from = Vector3::zeros();
    for i in 0..n {
        let (z, p) = (b.axis[i], b.at[i]);
        let d = p - from;
        a += wd.cross(&d) + w.cross(&w.cross(&d));
        from = p;
        let zqd = z * qd[i];
        if b.prismatic[i] {
            a += z * qdd[i] + 2.0 * w.cross(&zqd);
        } else {
            wd += z * qdd[i] + w.cross(&zqd);
            w += zqd;
        }
        let r = b.com[i] - p;
        let ac = a + wd.cross(&r) + w.cross(&w.cross(&r));
        let inertia = &b.inertia[i];
        force[i] = ac * b.mass[i];
        moment[i] = inertia * wd + w.cross(&(inertia * w));
    }
    let (mut f, mut m, mut at) = (wrench.force, wrench.moment, b.tip);
    for i in (0..n).rev() {
        let p = b.at[i];
        m += (at - p).cross(&f);
        m += moment[i] + (b.com[i] - p).cross(&force[i]);
        f += force[i];
        at = p;
        out[i] = if b.prismatic[i] {
            b.axis[i].dot(&f)
        } else {
            b.axis[i].dot(&m)
        };
    }
}

/// `g(q)` from the masses alone: `gᵢ = −zᵢ · ((Hᵢ − Mᵢ pᵢ) × gravity)` (revolute) or
/// `−zᵢ · Mᵢ gravity` (prismatic), with `Mᵢ = Σ_{k ≥ i} mₖ` and `Hᵢ = Σ_{k ≥ i} mₖ cₖ`.
pub(super) fn gravity<const N: usize>(b: &Bodies<N>, gravity: &Vector3, out: &mut [f64]) {
    let (mut mass, mut first) = (0.0, Vector3::zeros());
    for i in (0..b.n).rev() {
        mass += b.mass[i];
        first += b.com[i] * b.mass[i];
        out[i] = if b.prismatic[i] {
            -b.axis[i].dot(gravity) * mass
        } else {
            -b.axis[i].dot(&(first - b.at[i] * mass).cross(gravity))
        };
    }
}

/// `Σₖ ½ mₖ ‖v(cₖ)‖² + ½ ωₖᵀ Iₖ ωₖ`, the velocities carried down the chain as in [`rnea`].
pub(super) fn kinetic_energy<const N: usize>(b: &Bodies<N>, qd: &[f64]) -> f64 {
    let (mut w, mut v, mut from) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    let mut energy = 0.0;
    for (i, &rate) in qd.iter().enumerate().take(b.n) {
        let (z, p) = (b.axis[i], b.at[i]);
        v += w.cross(&(p - from));
        from = p;
        if b.prismatic[i] {
            v += z * rate;
        } else {
            w += z * rate;
        }
        let vc = v + w.cross(&(b.com[i] - p));
        energy += 0.5 * b.mass[i] * vc.norm_squared() + 0.5 * w.dot(&(b.inertia[i] * w));
    }
    energy
}
