//! The sections of a scenario file, as they parse: the patient, the robot, the station's
//! settings, the grid, planes, exclusions, objectives, the refinement, a population and a
//! check, each with the thesis's values as defaults.

use crate::station::{HumanIkMethod, IkPolicy};
use kinematics::human::Side;
use manipulability::Convention;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The most patients a population may have.
pub const MAX_POPULATION: usize = 1000;

/// `[population]`: the patients one base serves and how their indices combine
/// ([`crate::layout::population`]). The patients are `heights` × `sides`, then the `patient`
/// entries, then the `distribution`'s draws; the first is the reference whose frame the base is
/// given in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationSpec {
    /// Heights (m), each on every side of `sides`.
    #[serde(default)]
    pub heights: Vec<f64>,
    /// Sides for `heights` and the distribution (default: the scenario's side).
    #[serde(default)]
    pub sides: Vec<Side>,
    /// Measured patients.
    #[serde(default, rename = "patient")]
    pub patients: Vec<PatientSpec>,
    /// Heights drawn from a normal distribution.
    pub distribution: Option<HeightDistribution>,
    /// `mean`, `min` or `percentile`.
    pub aggregate: String,
    /// The percentile for `aggregate = "percentile"` (0–100].
    pub percentile: Option<f64>,
}

/// Normally distributed heights, drawn with a seeded generator (ChaCha8): the same seed gives
/// the same patients; draws outside 1.0–2.3 m are drawn again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeightDistribution {
    /// Mean height (m).
    pub mean: f64,
    /// Standard deviation (m).
    pub sd: f64,
    /// How many patients.
    pub count: usize,
    /// The generator's seed.
    pub seed: u64,
}

/// A fixed station's quality bar (`[check]`): the base, the patients, the thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckSpec {
    /// The robot base position (m, patient frame).
    #[serde(deserialize_with = "kinematics::input::exact_array")]
    pub base: [f64; 3],
    /// Lowest acceptable I_av, velocity and force alike.
    pub min_index: Option<f64>,
    /// Lowest acceptable share of the 18 poses the robot closes (0–1).
    pub min_closed_fraction: Option<f64>,
    /// Lowest acceptable clearance at every closed pose (m); checks collisions with this
    /// margin even if `station.collision` is off.
    pub min_clearance_m: Option<f64>,
    /// Lowest acceptable torque margin `min 1 − |τᵢ|/τ_limit,i` at every closed pose (−1 to
    /// 1); checks torques even if `station.torque` is off.
    pub min_torque_margin: Option<f64>,
    /// The patients (default: the scenario's `[patient]`).
    #[serde(default, rename = "patient")]
    pub patients: Vec<PatientSpec>,
}

/// The patient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PatientSpec {
    /// Height (m), 1.0–2.3; segment lengths scale with it.
    pub height: f64,
    /// Measured lengths `[arm, forearm, hand]` (m), overriding `height`.
    #[serde(default, deserialize_with = "kinematics::input::exact_array_opt")]
    pub arm_lengths: Option<[f64; 3]>,
    /// `right` or `left`.
    pub side: Side,
    /// Body mass (kg, 20–300), for the arm's weight in the torque check; default 22 h² (a
    /// body-mass index of 22).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
}

/// The robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSpec {
    /// Preset name (see `rehab-layout robots`).
    pub preset: String,
    /// Length of the straight handle on the flange the patient holds (m; 0, the thesis: the
    /// grip at the flange). See [`crate::collision::with_handle`].
    pub handle_length_m: f64,
    /// A URDF file instead of the preset (relative to the scenario file), read with its
    /// `<collision>` geometry; `root_link` and `tip_link` name the chain's ends.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
    /// The URDF chain's first link.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub root_link: Option<String>,
    /// The URDF chain's last link.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_link: Option<String>,
}

/// Station settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StationSpec {
    /// `seeded` (thesis), `nearest`, `best` or `limits`.
    pub ik_policy: IkPolicy,
    /// `thesis` or `textbook` ellipsoid names.
    pub convention: Convention,
    /// Closure tolerance (m).
    pub closure_tolerance_m: f64,
    /// Arm postures from a CSV file (relative to the scenario file), instead of solving the IK.
    pub human_q: Option<PathBuf>,
    /// How the patient's IK is solved: `thesis` (default: `fmincon`'s active-set SQP from q0,
    /// as the thesis ran it) or `reach` (closes more poses).
    pub human_ik: HumanIkMethod,
    /// `off` (default, the thesis) or `check`: robot against patient, furniture and itself.
    pub collision: CheckMode,
    /// The clearance margin when collisions are checked (m).
    pub clearance_m: f64,
    /// The robot's seed for the `seeded` policy (degrees, one per robot joint); default: the
    /// thesis's `q0_ur` for a 6-joint arm, the middle of the joint ranges for others
    /// ([`crate::station::redundant::default_seed`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_seed_deg: Option<Vec<f64>>,
    /// `off` (default, the thesis) or `check`: the robot's joint torques against their limits
    /// at every closed pose (docs/loads.md).
    pub torque: CheckMode,
    /// The share of the patient's arm weight the robot carries (0–1; default 1).
    pub limb_support: f64,
    /// The exercise force the robot exerts on the hand, in its worst axis direction (N;
    /// default 50, the assist/resist law's saturation).
    pub exercise_force_n: f64,
    /// The payload at the tool: handle and sensor (kg; default 0), at most the rated payload.
    pub payload_kg: f64,
    /// The payload's centre in the tool frame (m).
    #[serde(deserialize_with = "kinematics::input::exact_array")]
    pub payload_com_m: [f64; 3],
    /// Each joint's torque limit (N·m), at most the datasheet's: a stricter safety
    /// configuration (default: the datasheet's `max_torque_nm`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_limit_nm: Option<Vec<f64>>,
}

/// Whether a scenario runs a per-pose check (`station.collision`, `station.torque`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum CheckMode {
    /// Not checked (the thesis: only the exclusion rectangle, no loads).
    #[default]
    Off,
    /// Every closed pose is checked (docs/models.md §10 for collisions, docs/loads.md for
    /// torques).
    Check,
}

/// The grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridSection {
    /// x range (m).
    #[serde(deserialize_with = "kinematics::input::exact_array")]
    pub x: [f64; 2],
    /// y range (m).
    #[serde(deserialize_with = "kinematics::input::exact_array")]
    pub y: [f64; 2],
    /// Spacing (m).
    pub step: f64,
}

/// One plane: a fixed `z` (m), or `z_arm_lengths` times the upper-arm length (−1 = elbow level).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneSpec {
    /// Name for reports.
    pub name: String,
    /// Height (m).
    pub z: Option<f64>,
    /// Height in upper-arm lengths.
    pub z_arm_lengths: Option<f64>,
}

/// A box (open intervals for exclusions), each axis unbounded by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// x interval (m); `-inf`/`inf` in TOML (written as `null` in JSON) for no bound.
    #[serde(
        default = "unbounded",
        serialize_with = "interval_json",
        deserialize_with = "kinematics::input::exact_array"
    )]
    pub x: [f64; 2],
    /// y interval (m); `-inf`/`inf` in TOML (written as `null` in JSON) for no bound.
    #[serde(
        default = "unbounded",
        serialize_with = "interval_json",
        deserialize_with = "kinematics::input::exact_array"
    )]
    pub y: [f64; 2],
    /// z interval (m); `-inf`/`inf` in TOML (written as `null` in JSON) for no bound.
    #[serde(
        default = "unbounded",
        serialize_with = "interval_json",
        deserialize_with = "kinematics::input::exact_array"
    )]
    pub z: [f64; 2],
}

/// An interval with infinite ends written as `null` (JSON has no infinity).
fn interval_json<S: serde::Serializer>(r: &[f64; 2], s: S) -> std::result::Result<S::Ok, S::Error> {
    let end = |v: f64| v.is_finite().then_some(v);
    [end(r[0]), end(r[1])].serialize(s)
}

pub(super) fn unbounded() -> [f64; 2] {
    [f64::NEG_INFINITY, f64::INFINITY]
}

/// An objective: `velocity`, `force`, or `weighted` with `weight` on the velocity index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// `velocity`, `force` or `weighted`.
    pub kind: String,
    /// Weight of the velocity index for `weighted` (0–1).
    pub weight: Option<f64>,
}

/// Refinement settings (`fminsearch` defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefineSpec {
    /// Run the refinement.
    pub enabled: bool,
    /// `TolX`.
    pub x_tolerance: f64,
    /// `TolFun`.
    pub f_tolerance: f64,
    /// `MaxIter` (default 200·3).
    pub max_iterations: usize,
    /// `MaxFunEvals` (default 200·3).
    pub max_evaluations: usize,
    /// Start from the best `starts` grid cells.
    pub starts: usize,
    /// Box the base must stay in.
    pub bounds: Option<BoxSpec>,
    /// After Nelder–Mead, a pattern search over the 26 neighbour moves from a grid step down
    /// to 2 mm ([`crate::layout::RefineOptions::polish`]); off by default (the thesis's method).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub polish: bool,
}
