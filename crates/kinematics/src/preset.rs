//! Robot presets: DH tables with limits and sources, stored as TOML in `data/robots/`
//! and embedded in the crate so every front end works from any folder.
//!
//! The file format is documented in `data/robots/README.md`. A preset file is parsed
//! with `deny_unknown_fields`: a misspelt field is an error naming the file, line and field.

use crate::inertial::Inertial;
use crate::{
    rotation_from_rpy, Chain, DhConvention, DhRow, DhTable, Error, JointLimits, Matrix3, Pose,
    Result, Translation3, Vector3,
};
use serde::Deserialize;
use std::path::Path;

/// The presets shipped with the crate: `(name, TOML text)`.
pub const EMBEDDED: &[(&str, &str)] = &[
    (
        "ur5e-thesis",
        include_str!("../data/robots/ur5e-thesis.toml"),
    ),
    ("ur3e", include_str!("../data/robots/ur3e.toml")),
    ("ur5e", include_str!("../data/robots/ur5e.toml")),
    ("ur10e", include_str!("../data/robots/ur10e.toml")),
    ("ur5", include_str!("../data/robots/ur5.toml")),
    ("panda", include_str!("../data/robots/panda.toml")),
];

/// URDF files written from the same published tables as the presets `ur5e` and `panda`
/// (`data/robots/NAME.urdf`): `(name, URDF text, root link, tip link)`.
pub const EMBEDDED_URDF: &[(&str, &str, &str, &str)] = &[
    (
        "ur5e",
        include_str!("../data/robots/ur5e.urdf"),
        "base_link",
        "tool0",
    ),
    (
        "panda",
        include_str!("../data/robots/panda.urdf"),
        "panda_link0",
        "panda_link8",
    ),
];

/// The URDF description of preset `name` shipped with the crate, if there is one (see
/// [`EMBEDDED_URDF`]): `(URDF text, root link, tip link)`.
///
/// # Examples
/// ```
/// let (xml, root, tip) = kinematics::preset::urdf("panda").unwrap();
/// let chain = kinematics::urdf::parse(xml, "panda.urdf", root, tip).unwrap();
/// assert_eq!(chain.dof(), 7);
/// ```
pub fn urdf(name: &str) -> Option<(&'static str, &'static str, &'static str)> {
    EMBEDDED_URDF
        .iter()
        .find(|(n, ..)| *n == name)
        .map(|(_, xml, root, tip)| (*xml, *root, *tip))
}

/// A parsed preset: its description and the chain it defines.
#[derive(Debug, Clone)]
pub struct Preset {
    /// Short name (`ur5e`, `panda`, …).
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Where the numbers come from.
    pub source: String,
    /// DH convention of the table.
    pub convention: DhConvention,
    /// The payload the maker rates the arm for (kg), when the preset gives it.
    pub rated_payload_kg: Option<f64>,
    /// The chain, with the preset's mounting base rotation and its tool.
    pub chain: Chain,
}

/// Names of the embedded presets, in listing order.
pub fn names() -> Vec<&'static str> {
    EMBEDDED.iter().map(|(n, _)| *n).collect()
}

/// Parses every embedded preset.
pub fn all() -> Result<Vec<Preset>> {
    EMBEDDED
        .iter()
        .map(|(n, t)| Preset::from_toml_str(t, n))
        .collect()
}

/// The embedded preset called `name`.
///
/// # Returns
/// [`Error::UnknownPreset`] listing the known names when there is none.
pub fn get(name: &str) -> Result<Preset> {
    match EMBEDDED.iter().find(|(n, _)| *n == name) {
        Some((n, text)) => Preset::from_toml_str(text, n),
        None => Err(Error::UnknownPreset {
            name: name.to_string(),
            known: names().join(", "),
        }),
    }
}

/// The chain of the embedded preset called `name` (shorthand for `get(name)?.chain`).
pub fn load(name: &str) -> Result<Chain> {
    Ok(get(name)?.chain)
}

impl Preset {
    /// Parses a preset from TOML text; `origin` names it in error messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let file: PresetFile = toml::from_str(text).map_err(|e| Error::Preset {
            origin: origin.to_string(),
            reason: crate::input::toml_error(&e, text),
        })?;
        file.into_preset(origin)
    }

    /// Reads a preset file from disk.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = crate::input::read_text(path, crate::input::MAX_TEXT_BYTES)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }
}

/// A fixed transform in a preset file: translation (m) then fixed-axis roll-pitch-yaw (degrees).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FixedTransform {
    #[serde(default, deserialize_with = "crate::input::exact_array")]
    xyz: [f64; 3],
    #[serde(default, deserialize_with = "crate::input::exact_array")]
    rpy_deg: [f64; 3],
}

impl FixedTransform {
    fn pose(&self) -> Pose {
        let [r, p, y] = self.rpy_deg.map(f64::to_radians);
        Pose::from_parts(
            Translation3::new(self.xyz[0], self.xyz[1], self.xyz[2]),
            rotation_from_rpy(r, p, y),
        )
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    name: String,
    description: String,
    source: String,
    convention: DhConvention,
    #[serde(default)]
    base: FixedTransform,
    #[serde(default)]
    flange: FixedTransform,
    #[serde(default)]
    tool: FixedTransform,
    joint: Vec<PresetJoint>,
    /// Collision solids, each on a DH frame (`link`: 0 the base, `i` DH frame `i`).
    #[serde(default)]
    collision: Vec<crate::geometry::ShapeSpec>,
    /// The DH frames whose solids the patient's hand may touch (the wrist carrying the
    /// handle); default: the last frame.
    hand_contact_links: Option<Vec<usize>>,
    /// Mass properties, one per moving link (`link`: DH frame `i`), or none.
    #[serde(default)]
    inertial: Vec<PresetInertial>,
    /// The payload rated by the maker (kg), if given.
    rated_payload_kg: Option<f64>,
}

/// One `[[inertial]]` entry: a link's body in its DH frame.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetInertial {
    link: usize,
    mass: f64,
    #[serde(deserialize_with = "crate::input::exact_array")]
    com: [f64; 3],
    /// `[ixx, iyy, izz, ixy, ixz, iyz]` about the centre of mass, in the DH frame's axes.
    #[serde(deserialize_with = "crate::input::exact_array")]
    inertia: [f64; 6],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetJoint {
    name: String,
    d: f64,
    a: f64,
    alpha_deg: f64,
    #[serde(default)]
    offset_deg: f64,
    lower_deg: Option<f64>,
    upper_deg: Option<f64>,
    max_torque_nm: Option<f64>,
}

/// The fixed transform after each joint's motion, from the joint's moving frame (the chain's
/// link frame `i`) to the table's own frame `i`: `Tz(d) Tx(a) Rx(α)` for standard DH, `Tz(d)`
/// for modified DH.
fn table_rows(chain: &Chain) -> Vec<Pose> {
    use crate::dh::{rot_x, trans};
    let table = chain
        .dh()
        .expect("a preset chain is built from its DH table");
    table
        .rows
        .iter()
        .map(|r| match table.convention {
            DhConvention::Standard => trans(0.0, 0.0, r.d) * trans(r.a, 0.0, 0.0) * rot_x(r.alpha),
            DhConvention::Modified => trans(0.0, 0.0, r.d),
        })
        .collect()
}

impl PresetFile {
    /// The `[[inertial]]` entries as the chain's inertials (link frame `i`: `post_i · body`),
    /// none when there are none; every moving link once otherwise.
    fn inertials(&self, post: &[Pose], origin: &str) -> Result<Vec<Inertial>> {
        if self.inertial.is_empty() {
            return Ok(Vec::new());
        }
        let mut bodies: Vec<Option<Inertial>> = vec![None; post.len()];
        for (k, b) in self.inertial.iter().enumerate() {
            let bad = |field: &str, reason: String| Error::Preset {
                origin: origin.to_string(),
                reason: format!("inertial[{k}] (link {}).{field}: {reason}", b.link),
            };
            if b.link == 0 || b.link > post.len() {
                return Err(bad(
                    "link",
                    format!("must be a moving link, 1..={}", post.len()),
                ));
            }
            let [xx, yy, zz, xy, xz, yz] = b.inertia;
            let tensor = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
            let body =
                Inertial::new(b.mass, Vector3::from(b.com), tensor).map_err(|e| match e {
                    Error::InvalidValue { field, reason } => bad(&field, reason),
                    other => bad("inertia", other.to_string()),
                })?;
            let slot = &mut bodies[b.link - 1];
            if slot.is_some() {
                return Err(bad("link", "given twice".into()));
            }
            *slot = Some(body.transformed(&post[b.link - 1]));
        }
        bodies
            .into_iter()
            .enumerate()
            .map(|(i, b)| {
                b.ok_or_else(|| Error::Preset {
                    origin: origin.to_string(),
                    reason: format!(
                        "inertial: link {} has none; give every moving link its [[inertial]]",
                        i + 1
                    ),
                })
            })
            .collect()
    }

    /// The `[[collision]]` entries as solids on the chain's link frames: a pose given in DH
    /// frame `i` becomes `post_i · pose` in link frame `i` (see [`table_rows`]).
    fn collision_solids(
        &self,
        post: &[Pose],
        origin: &str,
    ) -> Result<Vec<crate::geometry::LinkSolid>> {
        if let Some(&l) = self
            .hand_contact_links
            .iter()
            .flatten()
            .find(|&&l| l > post.len())
        {
            return Err(Error::Preset {
                origin: origin.to_string(),
                reason: format!("hand_contact_links: {l} is past the last DH frame"),
            });
        }
        let mut solids = Vec::with_capacity(self.collision.len());
        for (k, c) in self.collision.iter().enumerate() {
            let bad = |field: &str, reason: String| Error::Preset {
                origin: origin.to_string(),
                reason: format!("collision[{k}] ('{}').{field}: {reason}", c.name),
            };
            let link = c
                .link
                .ok_or_else(|| bad("link", "every collision solid names its link".into()))?;
            if link > post.len() {
                return Err(bad(
                    "link",
                    format!("{link} is past the last DH frame ({})", post.len()),
                ));
            }
            if c.frame.is_some() {
                return Err(bad("frame", "robot solids are placed by 'link'".into()));
            }
            let mut solid = c.to_solid().map_err(|(f, r)| bad(f, r))?;
            if link > 0 {
                solid.pose = post[link - 1] * solid.pose;
            }
            let hand = self
                .hand_contact_links
                .as_ref()
                .map_or(link == post.len(), |l| l.contains(&link));
            solids.push(crate::geometry::LinkSolid {
                link,
                hand_contact: hand,
                solid,
            });
        }
        Ok(solids)
    }

    fn into_preset(self, origin: &str) -> Result<Preset> {
        let bad = |field: String, reason: &str| Error::Preset {
            origin: origin.to_string(),
            reason: format!("{field}: {reason}"),
        };
        if self.joint.is_empty() {
            return Err(bad("joint".into(), "at least one [[joint]] is required"));
        }
        let mut rows = Vec::with_capacity(self.joint.len());
        for (i, j) in self.joint.iter().enumerate() {
            let field = |f: &str| format!("joint[{i}] ('{}').{f}", j.name);
            for (name, v) in [
                ("d", j.d),
                ("a", j.a),
                ("alpha_deg", j.alpha_deg),
                ("offset_deg", j.offset_deg),
            ] {
                if !v.is_finite() {
                    return Err(bad(field(name), "must be a finite number"));
                }
            }
            if j.lower_deg.is_some() != j.upper_deg.is_some() {
                return Err(bad(
                    field("lower_deg"),
                    "lower_deg and upper_deg go together",
                ));
            }
            if let (Some(lo), Some(hi)) = (j.lower_deg, j.upper_deg) {
                if JointLimits::new(lo, hi).is_none() {
                    return Err(bad(
                        field("lower_deg"),
                        "must be finite and not exceed upper_deg",
                    ));
                }
            }
            if j.max_torque_nm.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
                return Err(bad(field("max_torque_nm"), "must be a positive number"));
            }
            rows.push(DhRow::revolute(
                j.d,
                j.a,
                j.alpha_deg.to_radians(),
                j.offset_deg.to_radians(),
            ));
        }
        let table = DhTable {
            convention: self.convention,
            rows,
            flange: self.flange.pose(),
        };
        let mut chain = Chain::from_dh(self.name.clone(), table)
            .map_err(|e| bad("joint".into(), &e.to_string()))?;
        for (i, j) in self.joint.iter().enumerate() {
            chain.set_joint_name(i, j.name.clone());
            if let (Some(lo), Some(hi)) = (j.lower_deg, j.upper_deg) {
                chain.set_limits(i, JointLimits::new(lo.to_radians(), hi.to_radians()));
            }
            chain.set_max_effort(i, j.max_torque_nm);
        }
        chain.set_base(self.base.pose());
        chain.set_tool(self.tool.pose());
        let post = table_rows(&chain);
        let solids = self.collision_solids(&post, origin)?;
        chain
            .set_geometry(solids)
            .map_err(|e| bad("collision".into(), &e.to_string()))?;
        let bodies = self.inertials(&post, origin)?;
        chain
            .set_inertials(bodies)
            .map_err(|e| bad("inertial".into(), &e.to_string()))?;
        if let Some(kg) = self.rated_payload_kg {
            if !(kg.is_finite() && kg > 0.0) {
                return Err(bad("rated_payload_kg".into(), "must be a positive number"));
            }
        }
        Ok(Preset {
            name: self.name,
            description: self.description,
            source: self.source,
            convention: self.convention,
            rated_payload_kg: self.rated_payload_kg,
            chain,
        })
    }
}
