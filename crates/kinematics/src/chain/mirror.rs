//! The mirror image of a chain in its world frame's sagittal plane.

use super::steps::{steps_of, OriginStep};
use super::Chain;
use crate::geometry::{LinkSolid, Solid};
use crate::geometry::{Point3, Shape};
use crate::inertial::Inertial;
use crate::{Joint, JointKind, Matrix3, Pose, Rotation3, Translation3, Vector3};

impl Chain {
    /// The mirror image of the chain in the sagittal plane `x = 0` of its world frame.
    ///
    /// # Behavior
    /// Every transform `T` becomes `S·T·S` with `S = diag(−1, 1, 1)`; revolute axes become
    /// `−S·axis` so that the same joint values give the mirrored pose
    /// (`fk_mirrored(q) = S·fk(q)·S`), and joint limits keep their anatomical meaning.
    /// Used for the patient's left arm. The DH table is dropped (a mirrored chain is no
    /// longer a right-handed DH chain).
    pub fn mirrored(&self) -> Chain {
        let s = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
        let mirror = |p: &Pose| -> Pose {
            let r = s * p.rotation.into_inner() * s;
            let rot = Rotation3::from_matrix_unchecked(r);
            Pose::from_parts(Translation3::from(s * p.translation.vector), rot)
        };
        let joints = self
            .joints
            .iter()
            .map(|j| {
                let a = s * j.axis.into_inner();
                let axis = match j.kind {
                    JointKind::Revolute => -a,
                    JointKind::Prismatic => a,
                };
                Joint {
                    origin: mirror(&j.origin),
                    axis: crate::UnitVector3::new_normalize(axis),
                    ..j.clone()
                }
            })
            .collect();
        let flange = mirror(&self.flange);
        let tool = mirror(&self.tool);
        let base = mirror(&self.base);
        let tip = flange * tool;
        let joints: Vec<Joint> = joints;
        Chain {
            name: self.name.clone(),
            root: base * joints[0].origin,
            steps: steps_of(&joints),
            joints,
            flange,
            base,
            tool,
            tip,
            tip_step: OriginStep::of(&tip),
            dh: None,
            inertials: self
                .inertials
                .iter()
                .map(|b| Inertial {
                    mass: b.mass,
                    com: s * b.com,
                    inertia: s * b.inertia * s,
                })
                .collect(),
            payload: Inertial {
                mass: self.payload.mass,
                com: s * self.payload.com,
                inertia: s * self.payload.inertia * s,
            },
            geometry: self
                .geometry
                .iter()
                .map(|g| LinkSolid {
                    link: g.link,
                    hand_contact: g.hand_contact,
                    solid: Solid {
                        name: g.solid.name.clone(),
                        pose: mirror(&g.solid.pose),
                        shape: mirror_shape(&g.solid.shape, &s),
                    },
                })
                .collect(),
        }
    }
}

/// A shape seen in a mirror `s` (`diag(−1, 1, 1)`): the points of capsules and hulls flip; balls,
/// z-axis cylinders and centred boxes are their own mirror images.
fn mirror_shape(shape: &Shape, s: &Matrix3) -> Shape {
    let flip = |p: &Point3| Point3::from(s * p.coords);
    match shape {
        Shape::Capsule { a, b, radius } => Shape::Capsule {
            a: flip(a),
            b: flip(b),
            radius: *radius,
        },
        Shape::ConvexHull { points } => Shape::ConvexHull {
            points: points.iter().map(flip).collect(),
        },
        other => other.clone(),
    }
}
