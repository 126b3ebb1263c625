//! A solid ready for distance queries: its parry3d shape, its pose in its parent frame and a
//! bounding ball for the broad phase.
//!
//! Capsules and balls (every robot preset's and the patient's solids) are measured by the
//! exact segment–segment closest points of parry (`closest_points_segment_segment_with_locations_nD`)
//! minus the radii, on points already placed in the world: no isometry conversion, a few
//! tens of nanoseconds. Boxes, cylinders and hulls go through parry's general
//! [`distance`](parry3d_f64::query::distance) dispatcher.

use kinematics::geometry::{Point3, Shape, Solid};
use kinematics::{Pose, Rotation3, Vector3};
use parry3d_f64::math::Isometry;
use parry3d_f64::query::details::closest_points_segment_segment_with_locations_nD;
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, Segment, SharedShape};

/// A solid prepared for distance queries.
#[derive(Clone)]
pub struct Collider {
    /// The solid's name.
    pub name: String,
    geom: Geom,
    /// Bounding ball in the parent frame: centre, radius.
    ball: (Point3, f64),
}

impl std::fmt::Debug for Collider {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Collider")
            .field("name", &self.name)
            .field("ball", &self.ball)
            .finish_non_exhaustive()
    }
}

#[derive(Clone)]
enum Geom {
    /// The segment `a`–`b` in the parent frame, swollen by `radius` (a ball when `a == b`).
    Swept { a: Point3, b: Point3, radius: f64 },
    /// Any other parry shape, `local` its pose in the parent frame.
    General { shape: SharedShape, local: Pose },
}

impl Collider {
    /// Prepares `solid` (pose in its parent frame).
    ///
    /// # Returns
    /// An error message when a mesh's points have no 3-D convex hull (all in one plane).
    pub fn new(solid: &Solid) -> Result<Self, String> {
        let p = &solid.pose;
        let geom = match &solid.shape {
            Shape::Sphere { radius } => {
                let c = p * Point3::origin();
                Geom::Swept {
                    a: c,
                    b: c,
                    radius: *radius,
                }
            }
            Shape::Capsule { a, b, radius } => Geom::Swept {
                a: p * a,
                b: p * b,
                radius: *radius,
            },
            Shape::Cylinder { radius, length } => Geom::General {
                shape: SharedShape::new(Cylinder::new(length / 2.0, *radius)),
                // parry's cylinders run along y; the solid's along z: Rx(90°) maps y onto z.
                local: p * Rotation3::from_axis_angle(
                    &Vector3::x_axis(),
                    std::f64::consts::FRAC_PI_2,
                ),
            },
            Shape::Cuboid { size } => Geom::General {
                shape: SharedShape::new(Cuboid::new(size / 2.0)),
                local: *p,
            },
            Shape::ConvexHull { points } => Geom::General {
                shape: SharedShape::new(ConvexPolyhedron::from_convex_hull(points).ok_or_else(
                    || {
                        format!(
                            "'{}': the mesh's points have no 3-D convex hull",
                            solid.name
                        )
                    },
                )?),
                local: *p,
            },
        };
        Ok(Self {
            name: solid.name.clone(),
            geom,
            ball: solid.bounding_ball(),
        })
    }

    /// The collider seen from a frame at `frame` (the parent frame's pose in the world).
    pub fn placed(&self, frame: &Pose) -> Placed {
        let ball = (frame * self.ball.0, self.ball.1);
        match &self.geom {
            Geom::Swept { a, b, radius } => {
                let (a, b) = (frame * a, frame * b);
                let r = Vector3::repeat(*radius);
                Placed {
                    ball,
                    aabb: (a.inf(&b) - r, a.sup(&b) + r),
                    kind: PlacedKind::Swept {
                        a,
                        b,
                        radius: *radius,
                    },
                }
            }
            Geom::General { shape, local } => {
                let iso = isometry(&(frame * local));
                let aabb = shape.compute_aabb(&iso);
                Placed {
                    ball,
                    aabb: (aabb.mins, aabb.maxs),
                    kind: PlacedKind::General {
                        shape: shape.clone(),
                        iso,
                    },
                }
            }
        }
    }
}

impl std::fmt::Debug for Placed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Placed")
            .field("ball", &self.ball)
            .field("aabb", &self.aabb)
            .finish_non_exhaustive()
    }
}

/// A collider at a world pose.
#[derive(Clone)]
pub struct Placed {
    /// Bounding ball: centre, radius (world frame).
    pub ball: (Point3, f64),
    /// Axis-aligned bounding box: lower and upper corners (world frame).
    pub aabb: (Point3, Point3),
    kind: PlacedKind,
}

#[derive(Clone)]
enum PlacedKind {
    Swept {
        a: Point3,
        b: Point3,
        radius: f64,
    },
    General {
        shape: SharedShape,
        iso: Isometry<f64>,
    },
}

impl Placed {
    /// A lower bound of [`Placed::distance`] (m; may be negative): the larger of the
    /// bounding balls' gap and the bounding boxes' gap.
    #[inline]
    pub fn lower_bound(&self, other: &Placed) -> f64 {
        let balls = (self.ball.0 - other.ball.0).norm() - self.ball.1 - other.ball.1;
        let gap = (other.aabb.0 - self.aabb.1)
            .sup(&(self.aabb.0 - other.aabb.1))
            .sup(&Vector3::zeros());
        balls.max(gap.norm())
    }

    /// The distance between the two solids (m): 0 when they touch or overlap.
    pub fn distance(&self, other: &Placed) -> f64 {
        match (&self.kind, &other.kind) {
            (
                PlacedKind::Swept { a, b, radius },
                PlacedKind::Swept {
                    a: a2,
                    b: b2,
                    radius: r2,
                },
            ) => {
                let (l1, l2) = closest_points_segment_segment_with_locations_nD((a, b), (a2, b2));
                let p1 = Segment::new(*a, *b).point_at(&l1);
                let p2 = Segment::new(*a2, *b2).point_at(&l2);
                ((p1 - p2).norm() - radius - r2).max(0.0)
            }
            _ => {
                let (s1, i1) = self.as_parry();
                let (s2, i2) = other.as_parry();
                // Every pair of the shapes built here is convex: parry answers each.
                parry3d_f64::query::distance(&i1, s1.as_ref(), &i2, s2.as_ref())
                    .unwrap_or(0.0)
                    .max(0.0)
            }
        }
    }

    /// The shape and its isometry for parry's general dispatcher.
    fn as_parry(&self) -> (SharedShape, Isometry<f64>) {
        match &self.kind {
            PlacedKind::Swept { a, b, radius } if a == b => (
                SharedShape::new(Ball::new(*radius)),
                Isometry::translation(a.x, a.y, a.z),
            ),
            PlacedKind::Swept { a, b, radius } => (
                SharedShape::new(Capsule::new(*a, *b, *radius)),
                Isometry::identity(),
            ),
            PlacedKind::General { shape, iso } => (shape.clone(), *iso),
        }
    }
}

/// `pose` as parry's (quaternion) isometry.
fn isometry(pose: &Pose) -> Isometry<f64> {
    Isometry::from_parts(
        pose.translation,
        kinematics::nalgebra::UnitQuaternion::from_rotation_matrix(&pose.rotation),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::Translation3;

    fn capsule(a: [f64; 3], b: [f64; 3], r: f64) -> Collider {
        let s = Solid::new(
            "c",
            Pose::identity(),
            Shape::Capsule {
                a: Point3::from(a),
                b: Point3::from(b),
                radius: r,
            },
        )
        .unwrap();
        Collider::new(&s).unwrap()
    }

    #[test]
    fn crossed_capsules_are_their_axes_gap_minus_the_radii_apart() {
        // Axes along x at z = 0 and along y at z = 0.5: closest points (0,0,0) and (0,0,0.5).
        let c1 = capsule([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.1);
        let c2 = capsule([0.0, -1.0, 0.5], [0.0, 1.0, 0.5], 0.15);
        let id = Pose::identity();
        let d = c1.placed(&id).distance(&c2.placed(&id));
        assert!((d - 0.25).abs() < 1e-12, "{d}");
    }

    #[test]
    fn parallel_capsules_offset_past_their_ends_meet_end_to_end() {
        // Collinear along x: [0, 1] and [1.5, 2.5]: gap 0.5 between the ends.
        let c1 = capsule([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.1);
        let c2 = capsule([1.5, 0.0, 0.0], [2.5, 0.0, 0.0], 0.1);
        let id = Pose::identity();
        assert!((c1.placed(&id).distance(&c2.placed(&id)) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn capsule_to_box_is_the_gap_to_the_nearest_face() {
        // A 1 m cube at the origin; a vertical capsule at x = 1.2 (face at x = 0.5): 0.7 − 0.1.
        let cube = Collider::new(
            &Solid::new(
                "cube",
                Pose::identity(),
                Shape::Cuboid {
                    size: Vector3::new(1.0, 1.0, 1.0),
                },
            )
            .unwrap(),
        )
        .unwrap();
        let c = capsule([1.2, 0.0, -0.2], [1.2, 0.0, 0.2], 0.1);
        let id = Pose::identity();
        let d = c.placed(&id).distance(&cube.placed(&id));
        assert!((d - 0.6).abs() < 1e-6, "{d}");
        // Beside an edge: the capsule at (1.0, 1.0) is (0.5, 0.5) from the edge: √0.5 − 0.1.
        let e = capsule([1.0, 1.0, -0.2], [1.0, 1.0, 0.2], 0.1);
        let d = e.placed(&id).distance(&cube.placed(&id));
        // parry's GJK stops within about 1e-8 m of the exact distance.
        assert!((d - (0.5f64.sqrt() - 0.1)).abs() < 1e-6, "{d}");
    }

    #[test]
    fn a_cylinders_axis_is_its_frames_z_axis() {
        // A cylinder of length 1 along z, radius 0.1: a ball at z = 0.8 on the axis is 0.3 − r
        // from the end cap; a ball at x = 0.8 is 0.7 − r from the side.
        let cyl = Collider::new(
            &Solid::new(
                "cyl",
                Pose::identity(),
                Shape::Cylinder {
                    radius: 0.1,
                    length: 1.0,
                },
            )
            .unwrap(),
        )
        .unwrap();
        let ball = |x: f64, z: f64| {
            Collider::new(
                &Solid::new(
                    "b",
                    Pose::from_parts(Translation3::new(x, 0.0, z), Rotation3::identity()),
                    Shape::Sphere { radius: 0.05 },
                )
                .unwrap(),
            )
            .unwrap()
        };
        let id = Pose::identity();
        let d_end = ball(0.0, 0.8).placed(&id).distance(&cyl.placed(&id));
        let d_side = ball(0.8, 0.0).placed(&id).distance(&cyl.placed(&id));
        assert!((d_end - 0.25).abs() < 1e-6, "{d_end}");
        assert!((d_side - 0.65).abs() < 1e-6, "{d_side}");
    }

    #[test]
    fn lower_bound_never_exceeds_the_distance() {
        let c1 = capsule([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.1);
        let c2 = capsule([0.3, 0.4, 0.0], [0.3, 0.4, 1.0], 0.05);
        let id = Pose::identity();
        let (p1, p2) = (c1.placed(&id), c2.placed(&id));
        assert!(p1.lower_bound(&p2) <= p1.distance(&p2));
    }
}
