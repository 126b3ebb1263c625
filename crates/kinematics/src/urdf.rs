//! URDF import: the serial chain between two named links.
//!
//! Parsing is done by `urdf-rs`; XML syntax errors are located first with `roxmltree`
//! so that the message names the line and column.
//!
//! # Behavior
//! * The path from `root_link` to `tip_link` is followed through the joints' parent/child links.
//! * Fixed joints are folded into the next movable joint's origin (or into the flange when
//!   they come after the last movable joint).
//! * Revolute and continuous joints become [`JointKind::Revolute`], prismatic joints
//!   [`JointKind::Prismatic`]; the axis may be any non-zero vector (it is normalised).
//! * Limits: revolute and prismatic joints keep `lower`/`upper` (a limit element with
//!   `lower == upper`, which is what a missing element reads as, means no position limit);
//!   continuous joints have none. `effort` becomes [`crate::Joint::max_effort`] when positive.
//! * Floating, planar and spherical joints on the path are errors.
//! * With [`load_file_with_geometry`], the `<collision>` elements of the links on the path become
//!   the chain's [`geometry`](crate::Chain::geometry), each on the link frame its URDF link is
//!   rigidly attached to: `box`, `cylinder` (axis z, as in URDF), `sphere`, `capsule` (the
//!   `urdf-rs` extension, axis z) and STL `mesh` (its vertices, scaled, as a convex hull). Mesh
//!   paths: relative to the URDF's folder, `file://` absolute, or `package://NAME/…` found as a
//!   folder `NAME` in the URDF's folder or one of its parents. A missing, unreadable or non-STL
//!   mesh is an error naming the file. The solids of the last link (the tip's) are the ones the
//!   patient's hand may touch ([`LinkSolid::hand_contact`](crate::geometry::LinkSolid)).
//! * The `<inertial>` elements of the links on the path become the chain's
//!   [`inertials`](crate::Chain::inertials): each moving link's body is its URDF link's body
//!   merged with those of the links fixed to it ([`Inertial::merged`]), in its link frame. The
//!   root link and what is fixed to it do not move and carry no load; links beyond the tip are
//!   not part of the chain (give a longer chain to count a tool's mass, or set a
//!   [payload](crate::Chain::set_payload)). Every link's body on the path must satisfy
//!   [the rule](crate::inertial) (a link without `<inertial>` is massless); a chain whose moving
//!   links are all massless has no inertials.

use crate::geometry::{Point3, Shape};
use crate::inertial::Inertial;
use crate::{
    rotation_from_rpy, Chain, Error, Joint, JointKind, JointLimits, Pose, Result, Translation3,
    UnitVector3, Vector3,
};
use std::collections::HashMap;
use std::path::Path;

/// Reads a URDF file and extracts the chain from `root_link` to `tip_link`.
///
/// # Returns
/// The chain (named after the robot), with identity base and tool; an [`Error::Io`] or
/// [`Error::Urdf`] naming the file and the problem otherwise.
pub fn load_file(path: impl AsRef<Path>, root_link: &str, tip_link: &str) -> Result<Chain> {
    let path = path.as_ref();
    let text = crate::input::read_text(path, crate::input::MAX_TEXT_BYTES)?;
    parse(&text, &path.display().to_string(), root_link, tip_link)
}

/// [`load_file`] with the links' `<collision>` geometry (see the module docs for the shapes
/// and mesh paths).
///
/// # Returns
/// The chain with [`Chain::geometry`] set; an [`Error::Urdf`] naming the file, the link and the
/// problem for bad geometry (a non-positive size, a missing or unreadable mesh).
pub fn load_file_with_geometry(
    path: impl AsRef<Path>,
    root_link: &str,
    tip_link: &str,
) -> Result<Chain> {
    let path = path.as_ref();
    let text = crate::input::read_text(path, crate::input::MAX_TEXT_BYTES)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    parse_inner(
        &text,
        &path.display().to_string(),
        root_link,
        tip_link,
        Some(dir),
    )
}

/// The largest mesh file read for a collision shape (bytes).
pub const MAX_MESH_BYTES: u64 = 64 << 20;

/// The deepest element nesting a URDF may have (real files have 4–6 levels).
pub const MAX_XML_DEPTH: usize = 64;

/// An upper bound of the element nesting depth of `xml`, found without parsing it (so that a
/// hostile file cannot exhaust the parsers' stacks): `<name` opens, `</` and `/>` close;
/// comments, CDATA, declarations and processing instructions are skipped.
fn nesting_depth(xml: &str) -> usize {
    let b = xml.as_bytes();
    let (mut depth, mut deepest, mut i) = (0usize, 0usize, 0usize);
    let skip_to = |from: usize, end: &[u8]| -> usize {
        b[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(b.len(), |p| from + p + end.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_to(i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_to(i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_to(i + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            i = skip_to(i + 2, b">");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_to(i + 2, b">");
        } else {
            let end = skip_to(i + 1, b">");
            let self_closing = end >= 2 && b[end - 2] == b'/';
            if !self_closing {
                depth += 1;
                deepest = deepest.max(depth);
            }
            i = end;
        }
    }
    deepest
}

/// Parses a URDF document held in memory; `origin` names it in error messages.
pub fn parse(xml: &str, origin: &str, root_link: &str, tip_link: &str) -> Result<Chain> {
    parse_inner(xml, origin, root_link, tip_link, None)
}

/// Parses the chain; with `mesh_dir`, also the `<collision>` geometry (meshes resolved there).
fn parse_inner(
    xml: &str,
    origin: &str,
    root_link: &str,
    tip_link: &str,
    mesh_dir: Option<&Path>,
) -> Result<Chain> {
    let err = |reason: String| Error::Urdf {
        origin: origin.to_string(),
        reason,
    };
    let depth = nesting_depth(xml);
    if depth > MAX_XML_DEPTH {
        return Err(err(format!(
            "elements nested {depth} deep; a URDF needs a few levels, at most {MAX_XML_DEPTH} are read"
        )));
    }
    if let Err(e) = roxmltree::Document::parse(xml) {
        return Err(err(format!("malformed XML: {e}")));
    }
    let robot = urdf_rs::read_from_string(xml)
        .map_err(|e| err(format!("not a valid URDF: {}", one_line(&e.to_string()))))?;
    let by_child: HashMap<&str, &urdf_rs::Joint> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    let has_link = |name: &str| robot.links.iter().any(|l| l.name == name);
    for link in [root_link, tip_link] {
        if !has_link(link) {
            return Err(err(format!(
                "no link named '{link}' in robot '{}'",
                robot.name
            )));
        }
    }
    // Walk from the tip up to the root.
    let mut path = Vec::new();
    let mut link = tip_link;
    while link != root_link {
        let Some(joint) = by_child.get(link) else {
            return Err(err(format!(
                "link '{tip_link}' does not descend from link '{root_link}'"
            )));
        };
        path.push(*joint);
        link = joint.parent.link.as_str();
        if path.len() > robot.joints.len() {
            return Err(err("the joint tree has a cycle".into()));
        }
    }
    path.reverse();

    let mut joints = Vec::new();
    let mut carry = Pose::identity();
    // Each link on the path and where it sits: (name, link-frame index, pose in that frame).
    let mut placed: Vec<(&str, usize, Pose)> = vec![(root_link, 0, Pose::identity())];
    for j in path {
        let origin = urdf_pose(&j.origin);
        let field = |what: &str| format!("joint '{}': {what}", j.name);
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                carry *= origin;
                placed.push((j.child.link.as_str(), joints.len(), carry));
                continue;
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(err(field(&format!(
                    "type {other:?} is not supported in a serial chain"
                ))))
            }
        };
        let axis = Vector3::from(*j.axis.xyz);
        if !axis.iter().all(|v| v.is_finite()) || axis.norm() < 1e-12 {
            return Err(err(field("axis must be a finite non-zero vector")));
        }
        let lim = &j.limit;
        let limits = match j.joint_type {
            urdf_rs::JointType::Continuous => None,
            _ if lim.lower == lim.upper => None,
            _ => Some(
                JointLimits::new(lim.lower, lim.upper)
                    .ok_or_else(|| err(field("limit lower must not exceed upper")))?,
            ),
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            origin: carry * origin,
            axis: UnitVector3::new_normalize(axis),
            offset: 0.0,
            limits,
            max_effort: (lim.effort > 0.0).then_some(lim.effort),
        });
        carry = Pose::identity();
        placed.push((j.child.link.as_str(), joints.len(), Pose::identity()));
    }
    let mut chain =
        Chain::from_joints(robot.name.clone(), joints, carry).map_err(|e| err(e.to_string()))?;
    let link_of = |name: &str| robot.links.iter().find(|l| l.name == name);
    let mut bodies = vec![Inertial::ZERO; chain.dof()];
    for &(name, index, at) in &placed {
        let Some(link) = link_of(name) else { continue };
        let body = link_inertial(&link.inertial)
            .map_err(|(f, r)| err(format!("link '{name}' inertial: {f}: {r}")))?;
        if index > 0 {
            bodies[index - 1] = bodies[index - 1].merged(&body.transformed(&at));
        }
    }
    if bodies.iter().any(|b| b.mass > 0.0) {
        chain
            .set_inertials(bodies)
            .map_err(|e| err(e.to_string()))?;
    }
    if let Some(dir) = mesh_dir {
        let n_joints = chain.dof();
        let mut solids = Vec::new();
        for (name, index, at) in placed {
            let Some(link) = link_of(name) else {
                continue;
            };
            for (k, c) in link.collision.iter().enumerate() {
                let label = c.name.clone().unwrap_or_else(|| format!("{name}#{k}"));
                let shape = collision_shape(&c.geometry, dir)
                    .map_err(|r| err(format!("link '{name}' collision {k}: {r}")))?;
                let solid = crate::geometry::Solid::new(label, at * urdf_pose(&c.origin), shape)
                    .map_err(|(f, r)| err(format!("link '{name}' collision {k}: {f}: {r}")))?;
                solids.push(crate::geometry::LinkSolid {
                    link: index,
                    // The handle is held at the tip: the last link's solids may touch the hand.
                    hand_contact: index == n_joints,
                    solid,
                });
            }
        }
        chain.set_geometry(solids).map_err(|e| err(e.to_string()))?;
    }
    Ok(chain)
}

/// The shape of one `<collision>` geometry; meshes are read from `dir`.
fn collision_shape(g: &urdf_rs::Geometry, dir: &Path) -> std::result::Result<Shape, String> {
    Ok(match g {
        urdf_rs::Geometry::Box { size } => Shape::Cuboid {
            size: Vector3::from(**size),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            a: Point3::new(0.0, 0.0, -length / 2.0),
            b: Point3::new(0.0, 0.0, length / 2.0),
            radius: *radius,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let path = mesh_path(filename, dir)?;
            let s = scale.map_or(Vector3::new(1.0, 1.0, 1.0), |v| Vector3::from(*v));
            if !s.iter().all(|v| v.is_finite() && *v != 0.0) {
                return Err(format!(
                    "mesh '{filename}': scale must be finite and non-zero"
                ));
            }
            let bytes = crate::input::read_bytes(&path, MAX_MESH_BYTES)
                .map_err(|e| format!("mesh '{filename}': {e}"))?;
            let mesh = stl_io::read_stl(&mut std::io::Cursor::new(bytes)).map_err(|e| {
                format!(
                    "mesh '{}': not a readable STL file ({e}); only STL meshes are supported",
                    path.display()
                )
            })?;
            let points = mesh
                .vertices
                .iter()
                .map(|v| {
                    Point3::new(
                        f64::from(v[0]) * s.x,
                        f64::from(v[1]) * s.y,
                        f64::from(v[2]) * s.z,
                    )
                })
                .collect();
            Shape::ConvexHull { points }
        }
    })
}

/// Where a mesh `filename` of a URDF in `dir` lives (see the module docs).
fn mesh_path(filename: &str, dir: &Path) -> std::result::Result<std::path::PathBuf, String> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        return dir
            .ancestors()
            .map(|a| a.join(package))
            .find(|p| p.is_dir())
            .map(|p| p.join(inner))
            .ok_or_else(|| {
                format!(
                    "mesh '{filename}': no folder '{package}' in {} or its parents",
                    dir.display()
                )
            });
    }
    let plain = filename.strip_prefix("file://").unwrap_or(filename);
    Ok(dir.join(plain))
}

/// A URDF link's `<inertial>`, checked by [`Inertial::new`], in the link's frame.
fn link_inertial(i: &urdf_rs::Inertial) -> std::result::Result<Inertial, (String, String)> {
    let t = &i.inertia;
    let tensor = crate::Matrix3::new(
        t.ixx, t.ixy, t.ixz, //
        t.ixy, t.iyy, t.iyz, //
        t.ixz, t.iyz, t.izz,
    );
    let body = Inertial::new(i.mass.value, Vector3::zeros(), tensor).map_err(|e| match e {
        Error::InvalidValue { field, reason } => (field, reason),
        other => ("inertial".into(), other.to_string()),
    })?;
    Ok(body.transformed(&urdf_pose(&i.origin)))
}

fn urdf_pose(p: &urdf_rs::Pose) -> Pose {
    let [x, y, z] = *p.xyz;
    let [r, pi, ya] = *p.rpy;
    Pose::from_parts(Translation3::new(x, y, z), rotation_from_rpy(r, pi, ya))
}

pub(crate) fn one_line(s: &str) -> String {
    s.split('\n')
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}
