//! How each joint's origin and motion are applied in a walk down the chain, decided once per
//! chain: the shapes of rotations and translations that need fewer products than a full pose
//! product.

use crate::{Joint, JointKind, Pose, Rotation3, Vector3};

/// How a joint moves, decided once per chain rather than once per FK.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Motion {
    /// Revolute about its local z axis (every DH joint): two columns turn by one sine/cosine.
    AboutZ,
    /// Revolute about another axis.
    Revolute,
    /// Prismatic along its axis.
    Prismatic,
}

impl Motion {
    pub(super) fn of(j: &Joint) -> Self {
        let a = j.axis;
        match j.kind {
            JointKind::Revolute if a.x == 0.0 && a.y == 0.0 && a.z == 1.0 => Motion::AboutZ,
            JointKind::Revolute => Motion::Revolute,
            JointKind::Prismatic => Motion::Prismatic,
        }
    }
}

/// The sines and cosines of a walk along the chain are computed this many joints at a time,
/// ahead of the matrix products: no pose is spilled around a call in the products' loop.
pub(super) const SINCOS_BATCH: usize = 8;

pub(super) fn steps_of(joints: &[Joint]) -> Vec<(OriginStep, Motion)> {
    joints
        .iter()
        .map(|j| (OriginStep::of(&j.origin), Motion::of(j)))
        .collect()
}

/// How a joint's fixed origin transform is applied in the FK loop: a rotation about x (every
/// DH origin: `Rx(α)` with its translation) costs 12 flops for the rotation instead of a full
/// 3 × 3 product, a quarter turn about x (α = ±90°, the most common DH twist) or no rotation
/// (α = 0) none; any other origin takes the general product. Derived from the joints, never
/// set on its own. Its translation goes through a [`Shift`].
///
/// Plain data with a fixed layout and both numbers always set, on purpose: the compiler may
/// load `c` and `s` as one pair of lanes in any branch. As an enum with the numbers inside its
/// variants, a quarter turn's pair took in the tag of its `Shift` and padding, which reads as a
/// denormal number; multiplied in the unused lane, each such product cost a microcode assist
/// (docs/performance.md, "What the gate cannot see", has what it cost and how it was found).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub(super) struct OriginStep {
    turn: Turn,
    shift: Shift,
    /// `cos α` of the turn about x (1 without one, 0 for a quarter turn).
    c: f64,
    /// `sin α` of the turn about x (0 without one, ±1 for a quarter turn).
    s: f64,
}

/// The rotation of an origin, as an [`OriginStep`] applies it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Turn {
    /// The identity: only the origin's translation moves the frame.
    None,
    /// `Rx(±90°)`: `s` = ±1 and `c` = 0 (`cos α` below 10⁻¹⁵: the rounding of cos(π/2) in
    /// floating point, 6·10⁻¹⁷, is taken as the exact zero it stands for).
    QuarterX,
    /// `Rx` with `cos α = c`, `sin α = s` (its first row and column are exactly `e_x`).
    AboutX,
    /// Any other origin: the full product.
    General,
}

/// Which components of an origin's translation `o` are non-zero: a DH origin's is `(a, 0, d)`,
/// and on most joints `a` or `d` is 0 too. `p += R·o` then takes the columns of `R` that a
/// non-zero component multiplies (3 products for one, 6 for two, instead of 9; the sum skips
/// only exact zeros, so it is the same number).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Shift {
    /// `o = 0`.
    None,
    /// Only `o.x`.
    X,
    /// Only `o.z`.
    Z,
    /// `o.x` and `o.z`.
    Xz,
    /// Any other.
    Any,
}

impl Shift {
    pub(super) fn of(o: &Vector3) -> Self {
        match (o.x != 0.0, o.y != 0.0, o.z != 0.0) {
            (false, false, false) => Shift::None,
            (true, false, false) => Shift::X,
            (false, false, true) => Shift::Z,
            (true, false, true) => Shift::Xz,
            _ => Shift::Any,
        }
    }
}

impl OriginStep {
    pub(super) fn of(origin: &Pose) -> Self {
        let m = origin.rotation.matrix();
        let about_x = m[(0, 0)] == 1.0
            && m[(1, 0)] == 0.0
            && m[(2, 0)] == 0.0
            && m[(0, 1)] == 0.0
            && m[(0, 2)] == 0.0
            && m[(1, 1)] == m[(2, 2)]
            && m[(2, 1)] == -m[(1, 2)];
        let step = |turn, c, s| OriginStep {
            turn,
            shift: Shift::of(&origin.translation.vector),
            c,
            s,
        };
        if !about_x {
            return step(Turn::General, 1.0, 0.0);
        }
        let (c, s) = (m[(1, 1)], m[(2, 1)]);
        if c == 1.0 && s == 0.0 {
            step(Turn::None, 1.0, 0.0)
        } else if c.abs() < 1e-15 && (s.abs() - 1.0).abs() < 1e-15 {
            step(Turn::QuarterX, 0.0, s.signum())
        } else {
            step(Turn::AboutX, c, s)
        }
    }
}

/// `t ← t · origin`, through `step` (see [`OriginStep`]).
#[inline(always)]
pub(super) fn apply_origin(t: &mut Pose, origin: &Pose, step: OriginStep) {
    let OriginStep { turn, shift, c, s } = step;
    if turn == Turn::General {
        *t *= *origin;
        return;
    }
    let o = origin.translation.vector;
    let m = t.rotation.matrix_mut_unchecked();
    let p = &mut t.translation.vector;
    match shift {
        Shift::None => {}
        Shift::X => {
            for r in 0..3 {
                p[r] += m[(r, 0)] * o.x;
            }
        }
        Shift::Z => {
            for r in 0..3 {
                p[r] += m[(r, 2)] * o.z;
            }
        }
        Shift::Xz => {
            for r in 0..3 {
                p[r] += m[(r, 0)] * o.x + m[(r, 2)] * o.z;
            }
        }
        Shift::Any => {
            for r in 0..3 {
                p[r] += m[(r, 0)] * o.x + m[(r, 1)] * o.y + m[(r, 2)] * o.z;
            }
        }
    }
    match turn {
        Turn::QuarterX => {
            for r in 0..3 {
                let (y, z) = (m[(r, 1)], m[(r, 2)]);
                m[(r, 1)] = z * s;
                m[(r, 2)] = -y * s;
            }
        }
        Turn::AboutX => {
            for r in 0..3 {
                let (y, z) = (m[(r, 1)], m[(r, 2)]);
                m[(r, 1)] = y * c + z * s;
                m[(r, 2)] = z * c - y * s;
            }
        }
        Turn::None | Turn::General => {}
    }
}

/// Applies joint `j`'s motion for value `v` to `t` in place: `t ← t · motion(v + offset)`,
/// `sc` the sine and cosine of `v + offset` for an [`Motion::AboutZ`] joint.
///
/// A revolute joint about its local z axis (every DH joint) turns two columns of the rotation
/// matrix (12 flops) instead of a full matrix product.
#[inline(always)]
pub(super) fn apply_motion(t: &mut Pose, j: &Joint, motion: Motion, (s, c): (f64, f64), v: f64) {
    match motion {
        Motion::AboutZ => {
            let m = t.rotation.matrix_mut_unchecked();
            for r in 0..3 {
                let (x, y) = (m[(r, 0)], m[(r, 1)]);
                m[(r, 0)] = c * x + s * y;
                m[(r, 1)] = c * y - s * x;
            }
        }
        Motion::Revolute => t.rotation *= Rotation3::from_axis_angle(&j.axis, v + j.offset),
        Motion::Prismatic => {
            t.translation.vector += t.rotation * (j.axis.into_inner() * (v + j.offset));
        }
    }
}
