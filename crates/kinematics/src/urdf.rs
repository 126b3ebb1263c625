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
    for j in path {
        let origin = urdf_pose(&j.origin);
        let field = |what: &str| format!("joint '{}': {what}", j.name);
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                carry *= origin;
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
    }
    Chain::from_joints(robot.name.clone(), joints, carry).map_err(|e| err(e.to_string()))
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
