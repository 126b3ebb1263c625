//! One walk down the chain: each joint's world axis and each link's body in world axes.

/// The capacity of the compact [`Bodies`]: chains of up to this many joints.
pub(super) const SMALL: usize = 8;

use crate::inertial::Inertial;
use crate::{Chain, JointKind, Matrix3, Vector3};

/// The chain at one configuration, as the dynamics passes read it. Points are relative to
/// `origin` (the base's position), which keeps the sums of moments free of a large lever
/// when the robot stands far from the world origin; no result depends on it.
///
/// `N` is the capacity (at least the joint count): [`SMALL`] for the arms users meet, so that
/// a call touches a few hundred bytes of stack rather than [`crate::MAX_DOF`]'s kilobytes.
pub(super) struct Bodies<const N: usize> {
    /// Number of joints.
    pub n: usize,
    /// The base's position in the world (every point below is relative to it).
    pub origin: Vector3,
    /// Whether joint `i` is prismatic.
    pub prismatic: [bool; N],
    /// Joint `i`'s unit axis (world axes).
    pub axis: [Vector3; N],
    /// A point on joint `i`'s axis: its frame before its motion.
    pub at: [Vector3; N],
    /// Link `i`'s mass (kg), the payload included in the last link's.
    pub mass: [f64; N],
    /// Link `i`'s centre of mass.
    pub com: [Vector3; N],
    /// Link `i`'s inertia tensor about its centre of mass, world axes (only from
    /// [`Bodies::full`]; zero otherwise).
    pub inertia: [Matrix3; N],
    /// The tool-frame origin.
    pub tip: Vector3,
}

impl<const N: usize> Bodies<N> {
    /// Axes, masses and centres of mass (enough for gravity and potential energy).
    pub(super) fn masses(chain: &Chain, q: &[f64]) -> Self {
        Self::walk(chain, q, false)
    }

    /// Axes and complete bodies, tensors included.
    pub(super) fn full(chain: &Chain, q: &[f64]) -> Self {
        Self::walk(chain, q, true)
    }

    /// For a chain whose inertials and vector lengths have been checked.
    #[inline(always)]
    fn walk(chain: &Chain, q: &[f64], tensors: bool) -> Self {
        let n = q.len();
        let origin = chain.base().translation.vector;
        let inertials = chain.inertials().unwrap_or(&[]);
        let joints = chain.joints();
        // The last link carries the payload (given in the tool frame).
        let payload = chain.payload();
        let last_body = (payload.mass > 0.0).then(|| {
            let tip = chain.flange() * chain.tool();
            inertials[n - 1].merged(&payload.transformed(&tip))
        });
        let (mut prismatic, mut axis, mut at) =
            ([false; N], [Vector3::zeros(); N], [Vector3::zeros(); N]);
        let (mut mass, mut com, mut inertia) =
            ([0.0; N], [Vector3::zeros(); N], [Matrix3::zeros(); N]);
        let last = chain.walk(
            q,
            None,
            |i, t| {
                axis[i] = t.rotation * joints[i].axis.into_inner();
                at[i] = t.translation.vector - origin;
                prismatic[i] = joints[i].kind == JointKind::Prismatic;
            },
            |i, t| {
                let body: &Inertial = match (&last_body, i + 1 == n) {
                    (Some(merged), true) => merged,
                    _ => &inertials[i],
                };
                let r = t.rotation.matrix();
                mass[i] = body.mass;
                com[i] = t.translation.vector - origin + r * body.com;
                if tensors {
                    inertia[i] = r * body.inertia * r.transpose();
                }
            },
        );
        let mut b = Bodies {
            n,
            origin,
            prismatic,
            axis,
            at,
            mass,
            com,
            inertia,
            tip: Vector3::zeros(),
        };
        b.tip = chain.with_tip(last).translation.vector - origin;
        b
    }
}
