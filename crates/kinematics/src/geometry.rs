//! Collision geometry as plain data: shapes, shapes placed in a frame ([`Solid`]) and shapes
//! attached to a chain's links ([`LinkSolid`]).
//!
//! The distances themselves are computed elsewhere (the `optimiser` crate's `collision`
//! module, with parry3d); this module only describes and checks the geometry, so that a
//! [`Chain`](crate::Chain) stays plain data.
//!
//! Conventions (SI units):
//! * a [`Shape::Cylinder`] is centred on its frame's origin with its axis along the frame's
//!   **z** axis (as in URDF; parry's cylinders run along y, the conversion is the collision
//!   module's business);
//! * a [`Shape::Cuboid`] is centred on its frame's origin, `size` its full edge lengths (URDF's
//!   `<box size>`);
//! * a [`Shape::Capsule`] is the set of points within `radius` of the segment `a`–`b`;
//! * a [`Shape::ConvexHull`] is the convex hull of its points (a mesh's vertices).

#[cfg(feature = "serde")]
use crate::{rotation_from_rpy, Translation3};
use crate::{Pose, Vector3};

/// A point in a shape's frame (m).
pub type Point3 = nalgebra::Point3<f64>;

/// A collision shape in its own frame (m).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A ball centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// The points within `radius` of the segment `a`–`b`.
    Capsule {
        /// One end of the axis segment.
        a: Point3,
        /// The other end.
        b: Point3,
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along z, centred on the origin.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m).
        length: f64,
    },
    /// A box centred on the origin.
    Cuboid {
        /// Full edge lengths along x, y and z (m).
        size: Vector3,
    },
    /// The convex hull of a point set (a mesh's vertices).
    ConvexHull {
        /// The points (at least 4, not all in one plane).
        points: Vec<Point3>,
    },
}

impl Shape {
    /// Checks the dimensions: finite, positive sizes; a hull of at least 4 finite points.
    ///
    /// # Returns
    /// `Err((field, reason))` naming the offending field (`radius`, `length`, `size`, `a`, `b`,
    /// `points`).
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let positive = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((field, format!("{v} is not a positive finite size (m)")))
            }
        };
        let finite_point = |field: &'static str, p: &Point3| {
            if p.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err((field, "must be three finite coordinates".to_string()))
            }
        };
        match self {
            Shape::Sphere { radius } => positive("radius", *radius),
            Shape::Capsule { a, b, radius } => {
                finite_point("a", a)?;
                finite_point("b", b)?;
                positive("radius", *radius)
            }
            Shape::Cylinder { radius, length } => {
                positive("radius", *radius)?;
                positive("length", *length)
            }
            Shape::Cuboid { size } => size.iter().try_for_each(|&v| positive("size", v)),
            Shape::ConvexHull { points } => {
                if points.len() < 4 {
                    return Err(("points", format!("{} points; a hull needs 4", points.len())));
                }
                points.iter().try_for_each(|p| finite_point("points", p))
            }
        }
    }

    /// A ball that holds the whole shape: `(centre in the shape's frame, radius)` (m).
    pub fn bounding_ball(&self) -> (Point3, f64) {
        match self {
            Shape::Sphere { radius } => (Point3::origin(), *radius),
            Shape::Capsule { a, b, radius } => {
                (nalgebra::center(a, b), (b - a).norm() / 2.0 + radius)
            }
            Shape::Cylinder { radius, length } => (Point3::origin(), radius.hypot(length / 2.0)),
            Shape::Cuboid { size } => (Point3::origin(), size.norm() / 2.0),
            Shape::ConvexHull { points } => {
                let (mut lo, mut hi) = (points[0], points[0]);
                for p in points {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
                let c = nalgebra::center(&lo, &hi);
                let r = points.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
                (c, r)
            }
        }
    }

    /// The shape's kind as written in files (`sphere`, `capsule`, `cylinder`, `box`, `mesh`).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Capsule { .. } => "capsule",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Cuboid { .. } => "box",
            Shape::ConvexHull { .. } => "mesh",
        }
    }
}

/// A named shape placed in a frame: `pose` maps the shape's frame into that frame.
///
/// # Examples
/// ```
/// use kinematics::geometry::{Point3, Shape, Solid};
/// let arm = Solid::new(
///     "upper_arm",
///     kinematics::Pose::identity(),
///     Shape::Capsule { a: Point3::origin(), b: Point3::new(0.0, 0.0, -0.27), radius: 0.05 },
/// );
/// assert!(arm.is_ok());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    /// Name used in reports (`upper_arm`, `desk`, …).
    pub name: String,
    /// Pose of the shape's frame.
    pub pose: Pose,
    /// The shape.
    pub shape: Shape,
}

impl Solid {
    /// A checked solid ([`Shape::validate`], a finite pose).
    pub fn new(
        name: impl Into<String>,
        pose: Pose,
        shape: Shape,
    ) -> Result<Self, (&'static str, String)> {
        shape.validate()?;
        if !(pose.translation.vector.iter().all(|v| v.is_finite())
            && pose.rotation.matrix().iter().all(|v| v.is_finite()))
        {
            return Err(("xyz", "the pose must be finite".into()));
        }
        Ok(Self {
            name: name.into(),
            pose,
            shape,
        })
    }

    /// A ball that holds the solid: `(centre in the parent frame, radius)` (m).
    pub fn bounding_ball(&self) -> (Point3, f64) {
        let (c, r) = self.shape.bounding_ball();
        (self.pose * c, r)
    }
}

/// A solid attached to a chain's link: `link` indexes [`Chain::link_frames`](crate::Chain::link_frames)
/// (0 the base, `i` the moving frame of joint `i`, `dof + 1` the tool frame) and the solid's
/// pose is relative to that frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSolid {
    /// Index into the chain's link frames.
    pub link: usize,
    /// Whether the patient's hand may touch it: a solid of the wrist that carries the handle
    /// the patient holds (a station exempts the hand–solid pair from its clearance check).
    pub hand_contact: bool,
    /// The shape and its pose in the link frame.
    pub solid: Solid,
}

/// A shape as written in preset, scenario and study files (TOML), checked by
/// [`ShapeSpec::to_solid`].
///
/// ```toml
/// name = "desk"
/// kind = "box"            # sphere | capsule | cylinder | box
/// size = [1.2, 0.7, 0.04] # box: full edge lengths (m)
/// xyz = [0.0, 0.55, -0.3] # position of the shape's centre (m)
/// rpy_deg = [0, 0, 0]     # fixed-axis roll, pitch, yaw (degrees)
/// ```
/// `radius` for a sphere, capsule or cylinder; `length` for a cylinder (along its z axis);
/// `a` and `b`, the axis ends, for a capsule (in the shape's frame, which `xyz`/`rpy_deg`
/// place).
#[cfg(feature = "serde")]
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeSpec {
    /// Name in reports.
    pub name: String,
    /// Robot presets: the link the shape is attached to (0 the base, `i` DH frame `i`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<usize>,
    /// Scenario obstacles: the frame the pose is given in (`patient` or `base`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// `sphere`, `capsule`, `cylinder` or `box`.
    pub kind: String,
    /// Centre (m).
    #[serde(default, deserialize_with = "crate::input::exact_array")]
    pub xyz: [f64; 3],
    /// Orientation (degrees, fixed-axis roll–pitch–yaw).
    #[serde(default, deserialize_with = "crate::input::exact_array")]
    pub rpy_deg: [f64; 3],
    /// Radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Cylinder length (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Box edge lengths (m).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::input::exact_array_opt"
    )]
    pub size: Option<[f64; 3]>,
    /// Capsule axis start (m).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::input::exact_array_opt"
    )]
    pub a: Option<[f64; 3]>,
    /// Capsule axis end (m).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::input::exact_array_opt"
    )]
    pub b: Option<[f64; 3]>,
}

#[cfg(feature = "serde")]
impl ShapeSpec {
    /// The solid the entry describes.
    ///
    /// # Returns
    /// `Err((field, reason))`: an unknown `kind`, a field the kind needs that is missing, a field
    /// it does not take, or a size that is not positive and finite.
    pub fn to_solid(&self) -> Result<Solid, (&'static str, String)> {
        let need = |field: &'static str, v: Option<f64>| {
            v.ok_or((field, format!("a {} needs '{field}'", self.kind)))
        };
        let point = |p: [f64; 3]| Point3::new(p[0], p[1], p[2]);
        let extra: &[(&'static str, bool)] = &[
            ("radius", self.radius.is_some()),
            ("length", self.length.is_some()),
            ("size", self.size.is_some()),
            ("a", self.a.is_some()),
            ("b", self.b.is_some()),
        ];
        let (shape, takes): (Shape, &[&str]) = match self.kind.as_str() {
            "sphere" => (
                Shape::Sphere {
                    radius: need("radius", self.radius)?,
                },
                &["radius"],
            ),
            "cylinder" => (
                Shape::Cylinder {
                    radius: need("radius", self.radius)?,
                    length: need("length", self.length)?,
                },
                &["radius", "length"],
            ),
            "box" => (
                Shape::Cuboid {
                    size: Vector3::from(self.size.ok_or(("size", "a box needs 'size'".into()))?),
                },
                &["size"],
            ),
            "capsule" => (
                Shape::Capsule {
                    a: point(self.a.ok_or(("a", "a capsule needs 'a' and 'b'".into()))?),
                    b: point(self.b.ok_or(("b", "a capsule needs 'a' and 'b'".into()))?),
                    radius: need("radius", self.radius)?,
                },
                &["a", "b", "radius"],
            ),
            other => {
                return Err((
                    "kind",
                    format!("'{other}' is not sphere, capsule, cylinder or box"),
                ))
            }
        };
        if let Some((field, _)) = extra.iter().find(|(f, set)| *set && !takes.contains(f)) {
            return Err((field, format!("a {} takes no '{field}'", self.kind)));
        }
        if !self.xyz.iter().chain(&self.rpy_deg).all(|v| v.is_finite()) {
            return Err(("xyz", "xyz and rpy_deg must be finite".into()));
        }
        let [r, p, y] = self.rpy_deg.map(f64::to_radians);
        let pose = Pose::from_parts(
            Translation3::new(self.xyz[0], self.xyz[1], self.xyz[2]),
            rotation_from_rpy(r, p, y),
        );
        Solid::new(self.name.clone(), pose, shape)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounding_balls_hold_every_corner_and_end() {
        let s = Shape::Cuboid {
            size: Vector3::new(0.2, 0.4, 0.4),
        };
        assert!((s.bounding_ball().1 - 0.3).abs() < 1e-12);
        let c = Shape::Capsule {
            a: Point3::new(1.0, 0.0, 0.0),
            b: Point3::new(1.0, 0.0, 0.4),
            radius: 0.1,
        };
        let (centre, r) = c.bounding_ball();
        assert!((centre - Point3::new(1.0, 0.0, 0.2)).norm() < 1e-12);
        assert!((r - 0.3).abs() < 1e-12);
    }

    #[test]
    fn validate_refuses_zero_negative_and_nan_sizes() {
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(Shape::Sphere { radius: bad }.validate().is_err());
            let e = Shape::Cuboid {
                size: Vector3::new(0.1, bad, 0.1),
            }
            .validate()
            .unwrap_err();
            assert_eq!(e.0, "size");
        }
        assert!(Shape::ConvexHull {
            points: vec![Point3::origin(); 3]
        }
        .validate()
        .is_err());
    }

    #[cfg(feature = "serde")]
    #[test]
    fn spec_names_the_missing_or_foreign_field() {
        let base = ShapeSpec {
            name: "x".into(),
            link: None,
            frame: None,
            kind: "cylinder".into(),
            xyz: [0.0; 3],
            rpy_deg: [0.0; 3],
            radius: Some(0.1),
            length: None,
            size: None,
            a: None,
            b: None,
        };
        assert_eq!(base.to_solid().unwrap_err().0, "length");
        let foreign = ShapeSpec {
            length: Some(0.2),
            size: Some([1.0; 3]),
            ..base.clone()
        };
        assert_eq!(foreign.to_solid().unwrap_err().0, "size");
        let unknown = ShapeSpec {
            kind: "cone".into(),
            ..base
        };
        assert_eq!(unknown.to_solid().unwrap_err().0, "kind");
    }
}
