//! The project's things as Foxglove's messages: solids as primitives, a robot's solids on its
//! link frames, a chain's frame tree, ellipsoids, force arrows and index colours.

use crate::frames::FrameId;
use crate::message::{
    ArrowPrimitive, Color, CylinderPrimitive, FrameTransform, PoseValue, SceneEntity,
    SizedPrimitive, Time, Vector3,
};
use kinematics::geometry::{Point3, Shape, Solid};
use kinematics::{Chain, Pose, Rotation3};

/// The colours the scenes use.
pub mod palette {
    use crate::message::Color;

    /// The robot's solids.
    pub const ROBOT: Color = Color::rgba(0.75, 0.75, 0.78, 0.9);
    /// The patient's solids.
    pub const PATIENT: Color = Color::rgba(0.95, 0.75, 0.6, 0.8);
    /// The patient's arm as a line in a session.
    pub const SKIN: Color = Color::rgba(0.95, 0.75, 0.6, 0.9);
    /// The patient's ellipsoid.
    pub const PATIENT_ELLIPSOID: Color = Color::rgba(0.95, 0.75, 0.6, 0.35);
    /// Furniture.
    pub const FURNITURE: Color = Color::rgba(0.55, 0.4, 0.25, 0.6);
    /// A marked point (the current target, an optimum).
    pub const MARK: Color = Color::rgba(0.1, 0.4, 1.0, 1.0);
    /// The other targets.
    pub const TARGET: Color = Color::rgba(0.3, 0.3, 0.9, 0.4);
    /// The patient's force.
    pub const PATIENT_FORCE: Color = Color::rgba(0.9, 0.2, 0.2, 1.0);
    /// The robot's force.
    pub const ROBOT_FORCE: Color = Color::rgba(0.2, 0.4, 1.0, 1.0);
    /// An exercise's start.
    pub const START: Color = Color::rgba(0.2, 0.8, 0.3, 1.0);
    /// An exercise's end and line.
    pub const END: Color = Color::rgba(1.0, 0.8, 0.2, 1.0);
    /// The stiffness cone.
    pub const CONE: Color = Color::rgba(1.0, 0.8, 0.2, 0.15);
    /// White (labels).
    pub const WHITE: Color = Color::rgba(1.0, 1.0, 1.0, 1.0);
}

/// A colour from red (0) through yellow to green (1) for an index in 0–1.
pub fn index_colour(v: f64) -> Color {
    let v = v.clamp(0.0, 1.0);
    Color::rgba((2.0 * (1.0 - v)).min(1.0), (2.0 * v).min(1.0), 0.1, 0.6)
}

/// The rotation that takes `from` onto `to` (a half turn about `about` when they are opposite,
/// none for a zero `to`).
fn turning(
    from: &kinematics::Vector3,
    to: &kinematics::Vector3,
    about: kinematics::UnitVector3,
) -> Rotation3 {
    if to.norm() <= 1e-12 {
        return Rotation3::identity();
    }
    Rotation3::rotation_between(from, to)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&about, std::f64::consts::PI))
}

/// A ball of radius `r` at `centre` in the frame of `at`.
fn ball(at: &Pose, centre: &Point3, r: f64, color: Color) -> SizedPrimitive {
    let c = Pose::from_parts(centre.coords.into(), Rotation3::identity());
    SizedPrimitive {
        pose: PoseValue::from(&(at * c)),
        size: Vector3::repeat(2.0 * r),
        color,
    }
}

/// Adds `solid`'s primitives (its pose relative to the entity's frame) to `e`, coloured
/// `color`: a capsule as a cylinder and two balls, a hull as its bounding ball.
pub fn add_solid(e: &mut SceneEntity, solid: &Solid, color: Color) {
    let p = &solid.pose;
    match &solid.shape {
        Shape::Sphere { radius } => e.spheres.push(ball(p, &Point3::origin(), *radius, color)),
        Shape::Capsule { a, b, radius } => {
            let axis = b - a;
            let rot = turning(
                &kinematics::Vector3::z(),
                &axis,
                kinematics::Vector3::x_axis(),
            );
            let mid = Pose::from_parts(((a.coords + b.coords) / 2.0).into(), rot);
            e.cylinders.push(CylinderPrimitive {
                pose: PoseValue::from(&(p * mid)),
                size: Vector3 {
                    x: 2.0 * radius,
                    y: 2.0 * radius,
                    z: axis.norm(),
                },
                bottom_scale: 1.0,
                top_scale: 1.0,
                color,
            });
            e.spheres.push(ball(p, a, *radius, color));
            e.spheres.push(ball(p, b, *radius, color));
        }
        Shape::Cylinder { radius, length } => e.cylinders.push(CylinderPrimitive {
            pose: PoseValue::from(p),
            size: Vector3 {
                x: 2.0 * radius,
                y: 2.0 * radius,
                z: *length,
            },
            bottom_scale: 1.0,
            top_scale: 1.0,
            color,
        }),
        Shape::Cuboid { size } => e.cubes.push(SizedPrimitive {
            pose: PoseValue::from(p),
            size: Vector3::from(size),
            color,
        }),
        Shape::ConvexHull { .. } => {
            let (centre, r) = solid.shape.bounding_ball();
            e.spheres.push(ball(p, &centre, r, color));
        }
    }
}

/// A frame-locked entity `id` of `solids` in `frame`, every primitive coloured `color`.
pub fn solids_entity(
    timestamp: Time,
    frame: FrameId,
    id: impl Into<String>,
    solids: &[Solid],
    color: Color,
) -> SceneEntity {
    let mut e = SceneEntity::new(timestamp, frame, id).frame_locked();
    for s in solids {
        add_solid(&mut e, s, color);
    }
    e
}

/// The robot's collision solids as one entity per link (id `robot/{frame}`), each in its link's
/// frame ([`FrameId::robot_frame`]), so that the frame tree on `/tf` moves them.
pub fn robot_entities(robot: &Chain, timestamp: Time) -> Vec<SceneEntity> {
    let n = robot.dof();
    (0..=n + 1)
        .filter_map(|link| {
            let solids: Vec<Solid> = robot
                .geometry()
                .iter()
                .filter(|g| g.link == link)
                .map(|g| g.solid.clone())
                .collect();
            let frame = FrameId::robot_frame(link, n);
            (!solids.is_empty()).then(|| {
                solids_entity(
                    timestamp,
                    frame,
                    format!("robot/{frame}"),
                    &solids,
                    palette::ROBOT,
                )
            })
        })
        .collect()
}

/// The patient's solids (entity `patient`) and the furniture (entity `furniture`) in `world`.
pub fn patient_and_furniture(
    timestamp: Time,
    patient: &[Solid],
    furniture: &[Solid],
) -> [SceneEntity; 2] {
    [
        solids_entity(
            timestamp,
            FrameId::World,
            "patient",
            patient,
            palette::PATIENT,
        ),
        solids_entity(
            timestamp,
            FrameId::World,
            "furniture",
            furniture,
            palette::FURNITURE,
        ),
    ]
}

/// Appends to `out` the transforms of a chain's link frames `frames` (`Chain::link_frames`:
/// the root first), each relative to the one before, named by `names` (`frames.len()` of
/// them, as [`FrameId::robot_chain`] gives); the root itself is placed by the caller.
pub fn chain_transforms(
    timestamp: Time,
    names: &[FrameId],
    frames: &[Pose],
    out: &mut Vec<FrameTransform>,
) {
    out.extend(
        frames
            .windows(2)
            .zip(names.windows(2))
            .map(|(f, n)| FrameTransform::new(timestamp, n[0], n[1], &(f[0].inverse() * f[1]))),
    );
}

/// An ellipsoid of unit `axes` and `semi_axes` (in the order of the axes) at `centre`, as a
/// scaled, rotated ball (each semi-axis times `scale`).
pub fn ellipsoid(
    centre: &kinematics::Vector3,
    axes: &[kinematics::Vector3; 3],
    semi_axes: &[f64; 3],
    scale: f64,
    color: Color,
) -> SizedPrimitive {
    // A right-handed frame of the axes.
    let m = kinematics::Matrix3::from_columns(axes);
    let m = if m.determinant() < 0.0 {
        kinematics::Matrix3::from_columns(&[axes[0], axes[1], -axes[2]])
    } else {
        m
    };
    let r = Rotation3::from_matrix(&m);
    SizedPrimitive {
        pose: PoseValue::from(&Pose::from_parts((*centre).into(), r)),
        size: Vector3 {
            x: 2.0 * scale * semi_axes[0],
            y: 2.0 * scale * semi_axes[1],
            z: 2.0 * scale * semi_axes[2],
        },
        color,
    }
}

/// A force `f` (N) as an arrow with its tail at `at`, `metres_per_newton` long per newton (its
/// head 30 % of it, at most 4 cm); none for a force under 0.1 N.
pub fn force_arrow(
    at: &kinematics::Vector3,
    f: &kinematics::Vector3,
    metres_per_newton: f64,
    color: Color,
) -> Option<ArrowPrimitive> {
    let n = f.norm();
    if n < 0.1 {
        return None;
    }
    let r = turning(&kinematics::Vector3::x(), f, kinematics::Vector3::z_axis());
    let length = n * metres_per_newton;
    let head = (0.3 * length).min(0.04);
    Some(ArrowPrimitive {
        pose: PoseValue::from(&Pose::from_parts((*at).into(), r)),
        shaft_length: length - head,
        shaft_diameter: 0.008,
        head_length: head,
        head_diameter: 0.02,
        color,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_capsule_is_a_cylinder_between_two_balls_of_its_radius() {
        let solid = Solid {
            name: "c".into(),
            pose: Pose::translation(1.0, 0.0, 0.0),
            shape: Shape::Capsule {
                a: Point3::new(0.0, 0.0, 0.0),
                b: Point3::new(0.0, 0.0, 0.4),
                radius: 0.05,
            },
        };
        let e = solids_entity(
            Time::from_ns(0),
            FrameId::World,
            "c",
            &[solid],
            palette::ROBOT,
        );
        assert_eq!((e.cylinders.len(), e.spheres.len()), (1, 2));
        let c = &e.cylinders[0];
        assert!((c.size.z - 0.4).abs() < 1e-12 && (c.size.x - 0.1).abs() < 1e-12);
        assert!((c.pose.position.x - 1.0).abs() < 1e-12 && (c.pose.position.z - 0.2).abs() < 1e-12);
        assert!((e.spheres[1].pose.position.z - 0.4).abs() < 1e-12);
    }

    #[test]
    fn an_arrow_points_along_the_force_and_a_small_force_draws_none() {
        let at = kinematics::Vector3::zeros();
        let a = force_arrow(
            &at,
            &kinematics::Vector3::new(0.0, -20.0, 0.0),
            0.01,
            palette::WHITE,
        )
        .unwrap();
        assert!((a.shaft_length + a.head_length - 0.2).abs() < 1e-12);
        let q = a.pose.orientation;
        let r = kinematics::UnitQuaternion::from_quaternion(kinematics::nalgebra::Quaternion::new(
            q.w, q.x, q.y, q.z,
        ));
        let x = r * kinematics::Vector3::x();
        assert!((x - kinematics::Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        assert!(force_arrow(
            &at,
            &kinematics::Vector3::new(0.05, 0.0, 0.0),
            0.01,
            palette::WHITE
        )
        .is_none());
    }
}
