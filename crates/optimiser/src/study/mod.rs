//! Batch studies (docs/batch.md): a base scenario swept over axes — patient heights or measured
//! patients, sides, robots, IK policies, patient-IK methods, clearance margins, whole scenario
//! files — as a cartesian product or an explicit list of cases, each case a layout
//! optimisation with a stable id.
//!
//! The study does no I/O beyond reading its scenario files: [`Study::from_toml_str`] parses,
//! [`Study::case_scenario`] builds a case's scenario, [`run_case`] runs it. A batch folder's
//! contents are data here — its record and rows ([`record`]), its CSV table ([`table`]), a
//! shard of the cases ([`shard`]) and the merge of shards ([`merge`]) — and the front end
//! (`rehab-layout batch`) reads and writes the files.
//!
//! # Examples
//! ```
//! let study = optimiser::study::Study::from_toml_str(
//!     "name = \"sides\"\n[axes]\nside = [\"right\", \"left\"]\nik_policy = [\"best\"]\n",
//!     "study.toml",
//!     std::path::Path::new("."),
//! )
//! .unwrap();
//! assert_eq!(study.cases.len(), 2);
//! assert_ne!(study.cases[0].id, study.cases[1].id);
//! ```

use crate::layout::{self, Scenario};
use crate::station::{HumanIkMethod, IkPolicy};
use crate::{Error, Result};
use kinematics::human::Side;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

pub mod merge;
pub mod record;
mod run;
pub mod shard;
pub mod table;

pub use run::{run_case, CaseEvaluation, CaseOptimum, CaseResult};
pub use shard::Shard;

/// The most cases a study may have.
pub const MAX_CASES: usize = 100_000;

/// The axes of a study, each a list of values (every given axis non-empty). The cartesian
/// product runs through them in this order, the first outermost: `scenario`, `robot`, `side`,
/// `height` or `arm_lengths`, `ik_policy`, `human_ik`, `clearance_m`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axes {
    /// Whole scenario files (relative to the study file), replacing the base scenario.
    pub scenario: Option<Vec<PathBuf>>,
    /// Robot presets.
    pub robot: Option<Vec<String>>,
    /// Exercising sides.
    pub side: Option<Vec<Side>>,
    /// Patient heights (m).
    pub height: Option<Vec<f64>>,
    /// Measured patients: arm, forearm, hand (m).
    pub arm_lengths: Option<Vec<[f64; 3]>>,
    /// Robot IK policies.
    pub ik_policy: Option<Vec<IkPolicy>>,
    /// Patient-IK methods.
    pub human_ik: Option<Vec<HumanIkMethod>>,
    /// Clearance margins (m; used where the scenario checks collisions).
    pub clearance_m: Option<Vec<f64>>,
}

/// One case's parameters: what it changes in the base scenario (unset fields keep it).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseParams {
    /// A scenario file replacing the base scenario (as written in the study).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<PathBuf>,
    /// Robot preset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// Side.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<Side>,
    /// Height (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// Measured arm, forearm, hand (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm_lengths: Option<[f64; 3]>,
    /// Robot IK policy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ik_policy: Option<IkPolicy>,
    /// Patient-IK method.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub human_ik: Option<HumanIkMethod>,
    /// Clearance margin (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance_m: Option<f64>,
}

/// The study file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    name: String,
    scenario: Option<PathBuf>,
    /// Evaluate these bases instead of optimising.
    #[serde(default, deserialize_with = "bases")]
    bases: Option<Vec<[f64; 3]>>,
    #[serde(default)]
    axes: Axes,
    #[serde(default, rename = "case")]
    cases: Vec<CaseParams>,
}

/// `bases = [[x, y, z], …]`, each a list of exactly three numbers.
fn bases<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<Vec<[f64; 3]>>, D::Error> {
    let raw: Vec<Vec<f64>> = Deserialize::deserialize(d)?;
    raw.into_iter()
        .map(|b| {
            <[f64; 3]>::try_from(b.as_slice()).map_err(|_| {
                serde::de::Error::custom(format!("a base is a list of 3 numbers, got {}", b.len()))
            })
        })
        .collect::<std::result::Result<Vec<_>, _>>()
        .map(Some)
}

/// A case of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the study (0-based; shards and merged outputs follow it).
    pub index: usize,
    /// Stable id: 16 hex digits of the SHA-256 of the parameters (and of the text of the
    /// case's scenario file, when it names one).
    pub id: String,
    /// The parameters.
    pub params: CaseParams,
}

/// A parsed study: its base scenario and its cases.
#[derive(Debug, Clone)]
pub struct Study {
    /// Name.
    pub name: String,
    /// 16 hex digits of the SHA-256 of the base scenario's text and every case id: the same
    /// study gives the same hash; shards of different studies do not merge.
    pub hash: String,
    /// The cases, in study order.
    pub cases: Vec<Case>,
    /// Bases every case is evaluated at, instead of optimising (m, patient frame).
    pub bases: Option<Vec<[f64; 3]>>,
    base: Scenario,
    /// Scenario files of the `scenario` axis or cases: path as written, parsed scenario.
    files: Vec<(PathBuf, Scenario)>,
}

fn hex16(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .take(8)
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Study {
    /// Parses a study; `origin` names it in errors, relative paths are resolved against `dir`.
    ///
    /// # Returns
    /// [`Error::InvalidInput`] naming the file and field: an unknown axis, an empty axis, both
    /// `height` and `arm_lengths` as axes, cases and axes together, a duplicated case, more
    /// than [`MAX_CASES`] cases, a scenario file that does not parse.
    pub fn from_toml_str(text: &str, origin: &str, dir: &Path) -> Result<Self> {
        let bad = |field: &str, reason: String| Error::InvalidInput {
            field: format!("{origin}: {field}"),
            reason,
        };
        let file: StudyFile = toml::from_str(text).map_err(|e| Error::InvalidInput {
            field: origin.to_string(),
            reason: kinematics::input::toml_error(&e, text),
        })?;
        let load = |p: &Path, field: &str| -> Result<(String, Scenario)> {
            let path = dir.join(p);
            let text = kinematics::input::read_text(&path, kinematics::input::MAX_TEXT_BYTES)
                .map_err(|e| bad(field, e.to_string()))?;
            Ok((text, Scenario::from_file(&path)?))
        };
        let (base_text, base) = match &file.scenario {
            Some(p) => load(p, "scenario")?,
            None => (
                layout::scenario::DEFAULT_SCENARIO.to_string(),
                Scenario::thesis(),
            ),
        };
        let a = &file.axes;
        let explicit = !file.cases.is_empty();
        let any_axis = a != &Axes::default();
        if explicit && any_axis {
            return Err(bad(
                "case",
                "give either [axes] (a cartesian product) or [[case]] entries (a list), not both"
                    .into(),
            ));
        }
        if a.height.is_some() && a.arm_lengths.is_some() {
            return Err(bad(
                "axes.arm_lengths",
                "measured lengths replace the height: give height or arm_lengths".into(),
            ));
        }
        let params = if explicit {
            file.cases.clone()
        } else {
            product(a).map_err(|(f, r)| bad(&format!("axes.{f}"), r))?
        };
        if params.len() > MAX_CASES {
            return Err(bad(
                "axes",
                format!("{} cases; at most {MAX_CASES}", params.len()),
            ));
        }
        let mut files: Vec<(PathBuf, Scenario)> = Vec::new();
        let mut file_texts: Vec<(PathBuf, String)> = Vec::new();
        let mut cases = Vec::with_capacity(params.len());
        for (index, p) in params.into_iter().enumerate() {
            let mut identity = serde_json::to_vec(&p).expect("parameters serialise");
            if let Some(s) = &p.scenario {
                if !files.iter().any(|(q, _)| q == s) {
                    let (text, sc) = load(s, &format!("case[{index}].scenario"))?;
                    files.push((s.clone(), sc));
                    file_texts.push((s.clone(), text));
                }
                let text = &file_texts.iter().find(|(q, _)| q == s).expect("loaded").1;
                identity.extend_from_slice(text.as_bytes());
            }
            let id = hex16(&identity);
            if let Some(other) = cases.iter().find(|c: &&Case| c.id == id) {
                return Err(bad(
                    &format!("case[{index}]"),
                    format!("the same case as case[{}]", other.index),
                ));
            }
            cases.push(Case {
                index,
                id,
                params: p,
            });
        }
        if let Some(b) = &file.bases {
            if b.is_empty() {
                return Err(bad(
                    "bases",
                    "give at least one base, or none to optimise".into(),
                ));
            }
            if let Some(k) = b.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
                return Err(bad(
                    &format!("bases[{k}]"),
                    "must be three finite numbers".into(),
                ));
            }
        }
        let mut h = base_text.into_bytes();
        for c in &cases {
            h.extend_from_slice(c.id.as_bytes());
        }
        if let Some(b) = &file.bases {
            h.extend_from_slice(&serde_json::to_vec(b).expect("numbers serialise"));
        }
        let study = Self {
            name: file.name,
            hash: hex16(&h),
            cases,
            bases: file.bases,
            base,
            files,
        };
        // Every case's scenario is checked before anything runs.
        for c in &study.cases {
            study
                .case_scenario(c)
                .map_err(|e| bad(&format!("case[{}] ({})", c.index, c.id), e.to_string()))?;
        }
        Ok(study)
    }

    /// Reads a study file (relative paths against its folder).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = kinematics::input::read_text(path, kinematics::input::MAX_TEXT_BYTES)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str(&text, &path.display().to_string(), dir)
    }

    /// The scenario of case `case`: the base (or the case's scenario file) with the case's
    /// changes, validated.
    pub fn case_scenario(&self, case: &Case) -> Result<Scenario> {
        let p = &case.params;
        let mut s = match &p.scenario {
            Some(f) => self
                .files
                .iter()
                .find(|(q, _)| q == f)
                .expect("loaded when parsed")
                .1
                .clone(),
            None => self.base.clone(),
        };
        if let Some(r) = &p.robot {
            kinematics::preset::get(r)?;
            s.robot.preset = r.clone();
            s.robot.urdf = None;
        }
        if let Some(side) = p.side {
            s.patient.side = side;
        }
        if let Some(h) = p.height {
            s.patient.height = h;
            s.patient.arm_lengths = None;
        }
        if let Some(l) = p.arm_lengths {
            s.patient.arm_lengths = Some(l);
        }
        if let Some(k) = p.ik_policy {
            s.station.ik_policy = k;
        }
        if let Some(m) = p.human_ik {
            s.station.human_ik = m;
        }
        if let Some(c) = p.clearance_m {
            s.station.clearance_m = c;
        }
        s.arm()?;
        s.collision_spec()?;
        Ok(s)
    }
}

/// The cartesian product of the axes (see [`Axes`] for the order).
fn product(a: &Axes) -> std::result::Result<Vec<CaseParams>, (&'static str, String)> {
    fn axis<T: Clone>(
        name: &'static str,
        values: &Option<Vec<T>>,
    ) -> std::result::Result<Vec<Option<T>>, (&'static str, String)> {
        match values {
            None => Ok(vec![None]),
            Some(v) if v.is_empty() => Err((name, "an axis needs at least one value".into())),
            Some(v) => Ok(v.iter().cloned().map(Some).collect()),
        }
    }
    let scenario = axis("scenario", &a.scenario)?;
    let robot = axis("robot", &a.robot)?;
    let side = axis("side", &a.side)?;
    let height = axis("height", &a.height)?;
    let lengths = axis("arm_lengths", &a.arm_lengths)?;
    let policy = axis("ik_policy", &a.ik_policy)?;
    let human = axis("human_ik", &a.human_ik)?;
    let clearance = axis("clearance_m", &a.clearance_m)?;
    let total = [
        scenario.len(),
        robot.len(),
        side.len(),
        height.len(),
        lengths.len(),
        policy.len(),
        human.len(),
        clearance.len(),
    ]
    .iter()
    .try_fold(1usize, |n, &k| n.checked_mul(k).filter(|&n| n <= MAX_CASES))
    .ok_or(("axes", format!("more than {MAX_CASES} cases")))?;
    let mut out = Vec::with_capacity(total);
    for sc in &scenario {
        for r in &robot {
            for s in &side {
                for h in &height {
                    for l in &lengths {
                        for k in &policy {
                            for m in &human {
                                for c in &clearance {
                                    out.push(CaseParams {
                                        scenario: sc.clone(),
                                        robot: r.clone(),
                                        side: *s,
                                        height: *h,
                                        arm_lengths: *l,
                                        ik_policy: *k,
                                        human_ik: *m,
                                        clearance_m: *c,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_product_runs_through_the_axes_outermost_first_with_distinct_ids() {
        let s = Study::from_toml_str(
            "name = \"t\"\n[axes]\nside = [\"right\", \"left\"]\nheight = [1.6, 1.7, 1.8]\n",
            "t.toml",
            Path::new("."),
        )
        .unwrap();
        assert_eq!(s.cases.len(), 6);
        assert_eq!(s.cases[0].params.side, Some(Side::Right));
        assert_eq!(s.cases[2].params.height, Some(1.8));
        assert_eq!(s.cases[3].params.side, Some(Side::Left));
        let mut ids: Vec<_> = s.cases.iter().map(|c| c.id.clone()).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), 6);
    }

    #[test]
    fn ids_do_not_depend_on_the_study_but_the_hash_does() {
        let a = Study::from_toml_str(
            "name = \"a\"\n[[case]]\nheight = 1.6\n[[case]]\nheight = 1.7\n",
            "a.toml",
            Path::new("."),
        )
        .unwrap();
        let b = Study::from_toml_str(
            "name = \"b\"\n[[case]]\nheight = 1.7\n",
            "b.toml",
            Path::new("."),
        )
        .unwrap();
        assert_eq!(a.cases[1].id, b.cases[0].id);
        assert_ne!(a.hash, b.hash);
    }
}
