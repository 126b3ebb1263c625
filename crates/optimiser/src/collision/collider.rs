//! A solid ready for distance queries: its parry3d shape, its pose in its parent frame and a
//! bounding ball for the broad phase.
//!
//! Capsules and balls (every robot preset's and the patient's solids) are measured by the
//! exact segment–segment closest points of parry (`closest_points_segment_segment_with_locations_nD`)
//! minus the radii, on points already placed in the world: no isometry conversion, a few
//! tens of nanoseconds. A capsule or ball against a box (the patient's torso, the furniture) is
//! measured exactly in the box's frame ([`segment_box_distance_squared`]). Other pairs — with a
//! cylinder or a hull, or two boxes — go through parry's general
//! [`distance`](parry3d_f64::query::distance) dispatcher (GJK).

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
    /// Any other parry shape, `local` its pose in the parent frame; `enclosing` a capsule
    /// (segment and radius in the parent frame) that contains it, for the broad phase.
    General {
        shape: SharedShape,
        local: Pose,
        enclosing: Option<(Point3, Point3, f64)>,
    },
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
                // Every point of the cylinder lies within its radius of its axis.
                enclosing: Some((
                    p * Point3::new(0.0, 0.0, -length / 2.0),
                    p * Point3::new(0.0, 0.0, length / 2.0),
                    *radius,
                )),
            },
            Shape::Cuboid { size } => Geom::General {
                shape: SharedShape::new(Cuboid::new(size / 2.0)),
                local: *p,
                enclosing: None,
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
                enclosing: None,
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
            Geom::General {
                shape,
                local,
                enclosing,
            } => {
                let iso = isometry(&(frame * local));
                let aabb = shape.compute_aabb(&iso);
                Placed {
                    ball,
                    aabb: (aabb.mins, aabb.maxs),
                    kind: PlacedKind::General {
                        shape: shape.clone(),
                        iso,
                        enclosing: enclosing.map(|(a, b, r)| (frame * a, frame * b, r)),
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
        /// A capsule containing the shape (world frame), when there is a tight one.
        enclosing: Option<(Point3, Point3, f64)>,
    },
}

/// A ball and a box around several placed solids: an other solid whose bounds keep a distance
/// from these keeps it from each of the solids inside, so a check can skip it for all of them
/// with one test.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    ball: (Point3, f64),
    aabb: (Point3, Point3),
}

impl Bounds {
    /// Around all of `solids`; `None` for none. The ball is centred on the box and reaches
    /// every solid's ball, with 1 nm to spare for its rounding.
    pub(crate) fn around(solids: &[Placed]) -> Option<Self> {
        let (first, rest) = solids.split_first()?;
        let aabb = rest.iter().fold(first.aabb, |(lo, hi), p| {
            (lo.inf(&p.aabb.0), hi.sup(&p.aabb.1))
        });
        let centre = Point3::from((aabb.0.coords + aabb.1.coords) * 0.5);
        let radius = solids
            .iter()
            .map(|p| (p.ball.0 - centre).norm() + p.ball.1)
            .fold(0.0, f64::max);
        Some(Self {
            ball: (centre, radius + 1e-9),
            aabb,
        })
    }

    /// Whether `other` is at least `t` away from every solid inside, by the two tests of
    /// [`Placed::bound_at_least`] that need no shape (`false`: undecided).
    pub(crate) fn at_least(&self, other: &Placed, t: f64) -> bool {
        balls_or_boxes_at_least(&self.ball, &self.aabb, other, t)
    }
}

/// Whether a ball and a box (around one solid or several) are at least `t` from `other`'s, by
/// the cheapest test that decides it: the balls' gap against the threshold without a square
/// root, then the boxes' (`false`: undecided).
#[inline]
fn balls_or_boxes_at_least(
    ball: &(Point3, f64),
    aabb: &(Point3, Point3),
    other: &Placed,
    t: f64,
) -> bool {
    // |Δc| − r1 − r2 ≥ t  ⇔  |Δc|² ≥ (t + r1 + r2)² (or the right side is ≤ 0).
    let reach = t + ball.1 + other.ball.1;
    if reach <= 0.0 || (ball.0 - other.ball.0).norm_squared() >= reach * reach {
        return true;
    }
    let gap = (other.aabb.0 - aabb.1)
        .sup(&(aabb.0 - other.aabb.1))
        .sup(&Vector3::zeros());
    t <= 0.0 || gap.norm_squared() >= t * t
}

/// The distance between two capsules (segments and radii; 0 when they meet).
fn capsule_distance(s1: (&Point3, &Point3, f64), s2: (&Point3, &Point3, f64)) -> f64 {
    let (l1, l2) = closest_points_segment_segment_with_locations_nD((s1.0, s1.1), (s2.0, s2.1));
    let p1 = Segment::new(*s1.0, *s1.1).point_at(&l1);
    let p2 = Segment::new(*s2.0, *s2.1).point_at(&l2);
    ((p1 - p2).norm() - s1.2 - s2.2).max(0.0)
}

impl Placed {
    /// A lower bound of [`Placed::distance`] (m; may be negative): the larger of the
    /// bounding balls' gap and the bounding boxes' gap; between a capsule and a cylinder, the
    /// distance from the capsule to the capsule that contains the cylinder.
    #[inline]
    pub fn lower_bound(&self, other: &Placed) -> f64 {
        let balls = (self.ball.0 - other.ball.0).norm() - self.ball.1 - other.ball.1;
        let gap = (other.aabb.0 - self.aabb.1)
            .sup(&(self.aabb.0 - other.aabb.1))
            .sup(&Vector3::zeros());
        let coarse = balls.max(gap.norm());
        match self.enclosing_distance(other) {
            Some(d) => coarse.max(d),
            None => coarse,
        }
    }

    /// Whether [`Placed::lower_bound`] is at least `t` (m), found with the cheapest test that
    /// decides it: the bounding balls' gap against `t` without a square root, then the boxes',
    /// then (a capsule and a cylinder) the enclosing capsule's distance. The broad phase asks
    /// this of every pair, and most pairs are decided by their balls.
    ///
    /// # Examples
    /// ```
    /// use kinematics::geometry::{Shape, Solid};
    /// use kinematics::Pose;
    /// use optimiser::collision::Collider;
    /// let ball = |x: f64| {
    ///     let at = Pose::translation(x, 0.0, 0.0);
    ///     let solid = Solid::new("b", at, Shape::Sphere { radius: 0.1 }).unwrap();
    ///     Collider::new(&solid).unwrap().placed(&Pose::identity())
    /// };
    /// let (a, b) = (ball(0.0), ball(1.0)); // 0.8 m apart
    /// assert!(a.bound_at_least(&b, 0.5) && !a.bound_at_least(&b, 0.9));
    /// ```
    #[inline]
    pub fn bound_at_least(&self, other: &Placed, t: f64) -> bool {
        balls_or_boxes_at_least(&self.ball, &self.aabb, other, t)
            || self.enclosing_distance(other).is_some_and(|d| d >= t)
    }

    /// Whether [`Placed::lower_bound`] is above 0 (the pair is apart by its bounds), with the
    /// cheapest test that decides it, as [`Placed::bound_at_least`] does.
    #[inline]
    pub fn apart(&self, other: &Placed) -> bool {
        let reach = self.ball.1 + other.ball.1;
        if (self.ball.0 - other.ball.0).norm_squared() > reach * reach {
            return true;
        }
        let gap = (other.aabb.0 - self.aabb.1).sup(&(self.aabb.0 - other.aabb.1));
        if gap.x > 0.0 || gap.y > 0.0 || gap.z > 0.0 {
            return true;
        }
        self.enclosing_distance(other).is_some_and(|d| d > 0.0)
    }

    /// Between a capsule and a shape with an enclosing capsule (a cylinder): the distance
    /// between the capsule and that enclosing capsule.
    #[inline]
    fn enclosing_distance(&self, other: &Placed) -> Option<f64> {
        match (&self.kind, &other.kind) {
            (
                PlacedKind::Swept { a, b, radius },
                PlacedKind::General {
                    enclosing: Some((c, d, r)),
                    ..
                },
            )
            | (
                PlacedKind::General {
                    enclosing: Some((c, d, r)),
                    ..
                },
                PlacedKind::Swept { a, b, radius },
            ) => Some(capsule_distance((a, b, *radius), (c, d, *r))),
            _ => None,
        }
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
            ) => capsule_distance((a, b, *radius), (a2, b2, *r2)),
            (PlacedKind::Swept { a, b, radius }, PlacedKind::General { shape, iso, .. })
            | (PlacedKind::General { shape, iso, .. }, PlacedKind::Swept { a, b, radius }) => {
                match shape.as_cuboid() {
                    Some(cuboid) => {
                        let d2 = segment_box_distance_squared(
                            &iso.inverse_transform_point(a),
                            &iso.inverse_transform_point(b),
                            &cuboid.half_extents,
                        );
                        (d2.sqrt() - radius).max(0.0)
                    }
                    None => self.gjk_distance(other),
                }
            }
            _ => self.gjk_distance(other),
        }
    }

    /// The distance by parry's general dispatcher (GJK for the pairs built here).
    fn gjk_distance(&self, other: &Placed) -> f64 {
        let (s1, i1) = self.as_parry();
        let (s2, i2) = other.as_parry();
        // Every pair of the shapes built here is convex: parry answers each.
        parry3d_f64::query::distance(&i1, s1.as_ref(), &i2, s2.as_ref())
            .unwrap_or(0.0)
            .max(0.0)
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
            PlacedKind::General { shape, iso, .. } => (shape.clone(), *iso),
        }
    }
}

/// The squared distance between the segment `a`–`b` and the box `[−half, half]` (both in the
/// box's frame; 0 when they meet).
///
/// Along the segment `p(t) = a + t·(b − a)`, the squared distance to the box is
/// `Σₖ max(0, |pₖ(t)| − halfₖ)²`: a convex quadratic between the (at most six) values of `t`
/// where the segment crosses a face's plane, with the same axes outside their slab throughout.
/// Each piece's minimum is its quadratic's vertex clamped to the piece; the smallest is the
/// answer — exact, where parry's GJK answers up to 10⁻⁵ m above.
///
/// # Examples
/// ```
/// use kinematics::geometry::Point3;
/// use kinematics::Vector3;
/// use optimiser::collision::segment_box_distance_squared;
/// // A unit cube; a segment parallel to its x face, 0.7 beyond it.
/// let d2 = segment_box_distance_squared(
///     &Point3::new(1.2, 0.0, -0.2),
///     &Point3::new(1.2, 0.0, 0.2),
///     &Vector3::new(0.5, 0.5, 0.5),
/// );
/// assert!((d2 - 0.49).abs() < 1e-15);
/// ```
pub fn segment_box_distance_squared(a: &Point3, b: &Point3, half: &Vector3) -> f64 {
    let d = b - a;
    let mut cuts = [0.0f64; 8];
    cuts[1] = 1.0;
    let mut n = 2;
    for k in 0..3 {
        if d[k] != 0.0 {
            for face in [-half[k], half[k]] {
                let t = (face - a[k]) / d[k];
                if t > 0.0 && t < 1.0 {
                    cuts[n] = t;
                    n += 1;
                }
            }
        }
    }
    let cuts = &mut cuts[..n];
    cuts.sort_unstable_by(f64::total_cmp);
    let mut best = f64::INFINITY;
    for w in cuts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        if t1 < t0 {
            continue;
        }
        // The axes outside their slab on this piece, each as its offset `e + t·dₖ`.
        let mid = 0.5 * (t0 + t1);
        let mut outside = [(0.0f64, 0.0f64); 3];
        let mut m = 0;
        for k in 0..3 {
            let p = a[k] + mid * d[k];
            let e = if p > half[k] {
                a[k] - half[k]
            } else if p < -half[k] {
                a[k] + half[k]
            } else {
                continue;
            };
            outside[m] = (e, d[k]);
            m += 1;
        }
        let outside = &outside[..m];
        let curvature: f64 = outside.iter().map(|(_, dk)| dk * dk).sum();
        let slope: f64 = outside.iter().map(|(e, dk)| e * dk).sum();
        let t = if curvature > 0.0 {
            (-slope / curvature).clamp(t0, t1)
        } else {
            t0
        };
        let value: f64 = outside.iter().map(|(e, dk)| (e + t * dk).powi(2)).sum();
        best = best.min(value);
    }
    best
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

    /// A deterministic uniform draw in [−1, 1) (a linear congruential generator).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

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
        assert!((d - 0.6).abs() < 1e-12, "{d}");
        // Beside an edge: the capsule at (1.0, 1.0) is (0.5, 0.5) from the edge: √0.5 − 0.1.
        let e = capsule([1.0, 1.0, -0.2], [1.0, 1.0, 0.2], 0.1);
        let d = e.placed(&id).distance(&cube.placed(&id));
        assert!((d - (0.5f64.sqrt() - 0.1)).abs() < 1e-12, "{d}");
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

    /// The closed form on random capsules and balls around rotated boxes, overlapping ones
    /// included (0), against two independent computations: a ternary search of the convex
    /// point-to-box distance along the segment (equal within 10⁻¹² m), and parry's GJK, which
    /// is never below it and at most 10⁻⁵ m above (1.0·10⁻⁵ measured: GJK's stopping rule).
    #[test]
    fn capsule_to_box_closed_form_equals_parrys_gjk() {
        let mut state = 11u64;
        let mut next = || uniform(&mut state);
        let mut overlapping = 0;
        let mut worst_gjk = 0.0f64;
        for i in 0..3000 {
            let size = Vector3::new(0.2 + next().abs(), 0.1 + next().abs(), 0.05 + next().abs());
            let pose = Pose::from_parts(
                Translation3::new(next(), next(), next()),
                Rotation3::from_euler_angles(next() * 3.0, next() * 3.0, next() * 3.0),
            );
            let cube = Collider::new(&Solid::new("box", pose, Shape::Cuboid { size }).unwrap())
                .unwrap()
                .placed(&Pose::identity());
            let a = [next() * 1.5, next() * 1.5, next() * 1.5];
            // Every tenth a ball, every tenth an axis-parallel segment.
            let b = match i % 10 {
                0 => a,
                1 => [a[0] + next(), a[1], a[2]],
                _ => [next() * 1.5, next() * 1.5, next() * 1.5],
            };
            let c = capsule(a, b, 0.02 + 0.1 * next().abs()).placed(&Pose::identity());
            let ours = c.distance(&cube);
            let (s1, i1) = c.as_parry();
            let (s2, i2) = cube.as_parry();
            let gjk = parry3d_f64::query::distance(&i1, s1.as_ref(), &i2, s2.as_ref())
                .unwrap()
                .max(0.0);
            // Brute force: the point-to-box distance (closed form) is convex along the
            // segment, so a ternary search finds its minimum.
            let (
                PlacedKind::Swept {
                    a: pa,
                    b: pb,
                    radius,
                },
                PlacedKind::General { iso, .. },
            ) = (&c.kind, &cube.kind)
            else {
                unreachable!()
            };
            let at = |t: f64| {
                let p = iso.inverse_transform_point(&(pa + (pb - pa) * t));
                (0..3)
                    .map(|k| (p[k].abs() - size[k] / 2.0).max(0.0).powi(2))
                    .sum::<f64>()
                    .sqrt()
            };
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..200 {
                let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if at(m1) <= at(m2) {
                    hi = m2;
                } else {
                    lo = m1;
                }
            }
            let brute = (at(0.5 * (lo + hi)).min(at(0.0)).min(at(1.0)) - radius).max(0.0);
            assert!(
                (ours - brute).abs() < 1e-12,
                "{i}: {ours} vs brute force {brute}"
            );
            worst_gjk = worst_gjk.max(gjk - ours);
            assert!(gjk >= ours - 1e-9, "{i}: GJK {gjk} below the exact {ours}");
            assert_eq!(ours, cube.distance(&c), "symmetric");
            overlapping += usize::from(gjk == 0.0);
        }
        assert!(
            overlapping > 100,
            "the overlapping case is exercised: {overlapping}"
        );
        println!("GJK above the exact distance by up to {worst_gjk:e} m");
        assert!(worst_gjk < 1e-4, "GJK {worst_gjk} m above");
    }

    /// A capsule near a cylinder: the enclosing capsule's bound is never above parry's
    /// distance (GJK's 10⁻⁵ m allowed) and is tighter than the balls and boxes alone.
    #[test]
    fn a_cylinders_enclosing_capsule_bounds_its_distance() {
        let mut state = 5u64;
        let mut next = || uniform(&mut state);
        let mut tighter = 0;
        for _ in 0..2000 {
            let pose = Pose::from_parts(
                Translation3::new(next(), next(), next()),
                Rotation3::from_euler_angles(next() * 3.0, next() * 3.0, next() * 3.0),
            );
            let shape = Shape::Cylinder {
                radius: 0.05 + 0.1 * next().abs(),
                length: 0.1 + next().abs(),
            };
            let cyl = Collider::new(&Solid::new("cyl", pose, shape).unwrap())
                .unwrap()
                .placed(&Pose::identity());
            let c = capsule(
                [next() * 1.5, next() * 1.5, next() * 1.5],
                [next() * 1.5, next() * 1.5, next() * 1.5],
                0.05,
            )
            .placed(&Pose::identity());
            let d = c.distance(&cyl);
            assert!(
                c.lower_bound(&cyl) <= d + 1e-5,
                "{} > {d}",
                c.lower_bound(&cyl)
            );
            assert!((c.lower_bound(&cyl) - cyl.lower_bound(&c)).abs() < 1e-12);
            let (b1, b2) = (c.ball, cyl.ball);
            let balls = (b1.0 - b2.0).norm() - b1.1 - b2.1;
            tighter += usize::from(c.lower_bound(&cyl) > balls + 0.01);
            // The broad phase's test says what the bound says, away from the rounding of the
            // squares it compares (1e-12 m either side of t).
            let lb = c.lower_bound(&cyl);
            for t in [-0.1, 0.0, 0.02, 0.1, 0.5, lb - 1e-9, lb + 1e-9] {
                if (lb - t).abs() > 1e-12 {
                    assert_eq!(c.bound_at_least(&cyl, t), lb >= t, "t = {t}, bound {lb}");
                    assert_eq!(cyl.bound_at_least(&c, t), lb >= t, "t = {t}, bound {lb}");
                }
            }
            if lb.abs() > 1e-12 {
                assert_eq!(c.apart(&cyl), lb > 0.0, "bound {lb}");
            }
        }
        assert!(
            tighter > 500,
            "tighter than the balls {tighter} times of 2000"
        );
    }

    #[test]
    fn lower_bound_never_exceeds_the_distance() {
        let c1 = capsule([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.1);
        let c2 = capsule([0.3, 0.4, 0.0], [0.3, 0.4, 1.0], 0.05);
        let id = Pose::identity();
        let (p1, p2) = (c1.placed(&id), c2.placed(&id));
        assert!(p1.lower_bound(&p2) <= p1.distance(&p2));
    }

    /// A bound around several solids decides only what every solid inside would: whenever it
    /// says an other is at least `t` away, each solid's exact distance to it is at least `t`
    /// (random capsules, at random thresholds); and it does decide far others.
    #[test]
    fn bounds_around_solids_skip_an_other_only_when_each_solid_is_that_far() {
        let mut state = 11u64;
        let mut point = |scale: f64| [0; 3].map(|_| uniform(&mut state) * scale);
        let (mut decided, mut far_decided) = (0, 0);
        for _ in 0..300 {
            let solids: Vec<Placed> = (0..5)
                .map(|_| {
                    let a = point(0.6);
                    let b = point(0.6);
                    capsule(a, b, 0.05).placed(&Pose::identity())
                })
                .collect();
            let around = Bounds::around(&solids).unwrap();
            for _ in 0..20 {
                let centre = point(2.0);
                let end = [centre[0] + 0.1, centre[1], centre[2] + 0.2];
                let other = capsule(centre, end, 0.04).placed(&Pose::identity());
                let nearest = solids
                    .iter()
                    .map(|p| p.distance(&other))
                    .fold(f64::INFINITY, f64::min);
                for t in [0.01, 0.1, 0.3, 0.8] {
                    if around.at_least(&other, t) {
                        decided += 1;
                        assert!(nearest >= t, "{nearest} < {t}");
                    }
                }
                let far = capsule([5.0, 5.0, 5.0], [5.0, 5.0, 6.0], 0.1).placed(&Pose::identity());
                far_decided += usize::from(around.at_least(&far, 1.0));
            }
        }
        assert!(decided > 1000, "{decided}");
        assert_eq!(far_decided, 6000);
        assert!(Bounds::around(&[]).is_none());
    }
}
