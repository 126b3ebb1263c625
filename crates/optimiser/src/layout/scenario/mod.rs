//! Scenario files (TOML): everything a layout optimisation needs, with the thesis's values as
//! defaults. The format is documented in `data/scenarios/README.md`; the thesis scenario
//! (`data/scenarios/thesis-h170.toml`) is embedded as [`DEFAULT_SCENARIO`].
//!
//! Unknown fields are errors (`deny_unknown_fields`); messages name the file, line and field.

mod overrides;
mod population;
mod schema;
mod setup;
mod validate;

pub use overrides::{OverrideTarget, OVERRIDE_KEYS};
use schema::unbounded;
pub use schema::*;
pub use setup::LayoutSetup;

use crate::layout::grid::{ExclusionBox, GridSpec, Plane};
use crate::layout::search::{Bounds, LayoutProblem, NamedObjective, RefineOptions};
use crate::numerics::nelder_mead::NelderMeadOptions;
use crate::station::{postures, HumanIkMethod, IkPolicy, Objective, Station, StationOptions};
use crate::{Error, Result};
use kinematics::human::{HumanArm, SegmentLengths, Side};
use manipulability::Convention;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The thesis scenario (h = 1.70 m, UR5e as modelled in the thesis, planes I and II).
pub const DEFAULT_SCENARIO: &str = include_str!("../../../data/scenarios/thesis-h170.toml");

/// The largest closure tolerance a scenario may set (m): a hand pose missed by more is not a
/// pose of the exercise.
pub const MAX_CLOSURE_TOLERANCE_M: f64 = 0.1;

/// A parsed scenario. Every field has a default (the thesis's setting).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Name for reports.
    pub name: String,
    /// The patient.
    pub patient: PatientSpec,
    /// The robot.
    pub robot: RobotSpec,
    /// IK policy, convention, closure tolerance, postures.
    pub station: StationSpec,
    /// The grid of every plane.
    pub grid: GridSection,
    /// Candidate planes.
    #[serde(rename = "plane")]
    pub planes: Vec<PlaneSpec>,
    /// Zones where the base may not stand.
    #[serde(rename = "exclusion")]
    pub exclusions: Vec<BoxSpec>,
    /// Furniture, checked when `station.collision = "check"`.
    #[serde(rename = "obstacle")]
    pub obstacles: Vec<kinematics::geometry::ShapeSpec>,
    /// What is maximised.
    pub objectives: Vec<ObjectiveSpec>,
    /// Nelder–Mead refinement.
    pub refine: RefineSpec,
    /// A fixed station's quality bar, for `rehab-layout check` (not used by `optimise`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<CheckSpec>,
    /// The patients one layout serves (instead of `[patient]` alone).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationSpec>,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "custom".into(),
            patient: PatientSpec::default(),
            robot: RobotSpec::default(),
            station: StationSpec::default(),
            grid: GridSection::default(),
            planes: vec![
                PlaneSpec {
                    name: "I".into(),
                    z: Some(0.0),
                    z_arm_lengths: None,
                },
                PlaneSpec {
                    name: "II".into(),
                    z: None,
                    z_arm_lengths: Some(-1.0),
                },
            ],
            exclusions: vec![BoxSpec {
                x: [-0.7, 0.4],
                y: [f64::NEG_INFINITY, 0.4],
                z: unbounded(),
            }],
            obstacles: Vec::new(),
            objectives: vec![
                ObjectiveSpec {
                    kind: "velocity".into(),
                    weight: None,
                },
                ObjectiveSpec {
                    kind: "force".into(),
                    weight: None,
                },
            ],
            refine: RefineSpec::default(),
            check: None,
            population: None,
        }
    }
}

impl Default for PatientSpec {
    fn default() -> Self {
        Self {
            height: 1.70,
            arm_lengths: None,
            side: Side::Right,
            mass_kg: None,
        }
    }
}

impl Default for RobotSpec {
    fn default() -> Self {
        Self {
            preset: "ur5e-thesis".into(),
            handle_length_m: 0.0,
            urdf: None,
            root_link: None,
            tip_link: None,
        }
    }
}

impl Default for StationSpec {
    fn default() -> Self {
        Self {
            ik_policy: IkPolicy::Seeded,
            convention: Convention::Thesis,
            closure_tolerance_m: crate::station::CLOSURE_TOLERANCE,
            human_q: None,
            human_ik: HumanIkMethod::default(),
            collision: CheckMode::Off,
            clearance_m: crate::collision::DEFAULT_CLEARANCE_M,
            robot_seed_deg: None,
            torque: CheckMode::Off,
            limb_support: 1.0,
            exercise_force_n: crate::loads::DEFAULT_EXERCISE_FORCE_N,
            payload_kg: 0.0,
            payload_com_m: [0.0; 3],
            torque_limit_nm: None,
        }
    }
}

impl Default for GridSection {
    fn default() -> Self {
        Self {
            x: [-1.5, 1.5],
            y: [0.0, 1.5],
            step: 0.1,
        }
    }
}

impl Default for RefineSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            x_tolerance: 1e-4,
            f_tolerance: 1e-4,
            max_iterations: 600,
            max_evaluations: 600,
            starts: 1,
            bounds: None,
            polish: false,
        }
    }
}

impl Scenario {
    /// Parses a scenario; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let s: Scenario = toml::from_str(text).map_err(|e| Error::InvalidInput {
            field: origin.to_string(),
            reason: kinematics::input::toml_error(&e, text),
        })?;
        s.validate(origin)?;
        Ok(s)
    }

    /// Reads a scenario file; relative paths inside it are resolved against its folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = kinematics::input::read_text(path, kinematics::input::MAX_TEXT_BYTES)?;
        let mut s = Self::from_toml_str(&text, &path.display().to_string())?;
        if let (Some(q), Some(dir)) = (&s.station.human_q, path.parent()) {
            if q.is_relative() {
                s.station.human_q = Some(dir.join(q));
            }
        }
        if let (Some(u), Some(dir)) = (&s.robot.urdf, path.parent()) {
            if u.is_relative() {
                s.robot.urdf = Some(dir.join(u));
            }
        }
        Ok(s)
    }

    /// The embedded thesis scenario.
    pub fn thesis() -> Self {
        Self::from_toml_str(DEFAULT_SCENARIO, "thesis-h170.toml")
            .expect("the embedded scenario is valid")
    }

    /// The refinement settings whether enabled or not (for validation).
    fn refine_options(&self) -> RefineOptions {
        let r = &self.refine;
        RefineOptions {
            nelder_mead: NelderMeadOptions {
                x_tolerance: r.x_tolerance,
                f_tolerance: r.f_tolerance,
                max_iterations: Some(r.max_iterations),
                max_evaluations: Some(r.max_evaluations),
                ..NelderMeadOptions::default()
            },
            starts: r.starts,
            polish: r.polish,
            bounds: r.bounds.as_ref().map(|b| Bounds {
                x: (b.x[0], b.x[1]),
                y: (b.y[0], b.y[1]),
                z: (b.z[0], b.z[1]),
            }),
        }
    }

    /// The patient's arm.
    pub fn arm(&self) -> kinematics::Result<HumanArm> {
        let lengths = match self.patient.arm_lengths {
            Some([a, f, h]) => SegmentLengths::new(a, f, h)?,
            None => SegmentLengths::from_height(self.patient.height)?,
        };
        Ok(HumanArm {
            lengths,
            side: self.patient.side,
        })
    }

    /// The station the scenario describes: the robot preset, and the patient's postures solved
    /// here or read from `station.human_q`.
    pub fn station(&self) -> Result<Station> {
        let arm = self.arm()?;
        let robot = crate::collision::with_handle(self.robot_chain()?, self.robot.handle_length_m)?;
        let station = match &self.station.human_q {
            Some(path) => {
                let q = postures::read_csv(path, &arm.chain()?)?;
                Station::with_postures(&arm, &q, robot, self.station_options())?
            }
            None => Station::new(&arm, robot, self.station_options())?,
        };
        let station = match self.station.collision {
            CheckMode::Off => station,
            CheckMode::Check => station.with_collisions(&self.collision_spec()?)?,
        };
        match self.station.torque {
            CheckMode::Off => Ok(station),
            CheckMode::Check => self.with_torques(station),
        }
    }

    /// `station` with this scenario's torque check (docs/loads.md), whatever `station.torque`
    /// says (the quality bar's `min_torque_margin` asks for it too).
    pub fn with_torques(&self, station: Station) -> Result<Station> {
        station.with_torques(&self.arm()?, self.rated_payload_kg(), &self.load_spec())
    }

    /// The loads of the torque check: the patient's body mass (given, or 22 h²), the limb
    /// support, the exercise force, the payload and the limits of `[station]`.
    pub fn load_spec(&self) -> crate::loads::LoadSpec {
        let s = &self.station;
        crate::loads::LoadSpec {
            patient_mass_kg: self.patient.mass_kg.unwrap_or_else(|| {
                kinematics::limb_load::body_mass_from_height(self.patient.height)
            }),
            limb_support: s.limb_support,
            exercise_force_n: s.exercise_force_n,
            payload_kg: s.payload_kg,
            payload_com_m: s.payload_com_m,
            torque_limit_nm: s.torque_limit_nm.clone(),
        }
    }

    /// The preset robot's rated payload (none for a URDF robot).
    pub fn rated_payload_kg(&self) -> Option<f64> {
        if self.robot.urdf.is_some() {
            return None;
        }
        kinematics::preset::get(&self.robot.preset)
            .ok()
            .and_then(|p| p.rated_payload_kg)
    }

    /// The collision setting: the seated patient, the obstacles and the margin (checked also
    /// when the scenario does not check collisions, so that a bad entry is never silent).
    pub fn collision_spec(&self) -> Result<crate::collision::CollisionSpec> {
        use crate::collision::{CollisionSpec, Obstacle, PatientBody};
        let arm = self.arm()?;
        let m = self.station.clearance_m;
        if !(m.is_finite() && (0.0..=1.0).contains(&m)) {
            return Err(Error::InvalidInput {
                field: "station.clearance_m".into(),
                reason: format!("{m} must be a margin in [0, 1] m"),
            });
        }
        let obstacles = self
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| Obstacle::from_spec(o, i))
            .collect::<Result<Vec<_>>>()?;
        Ok(CollisionSpec {
            body: Some(PatientBody::seated(
                self.patient.height,
                &arm.lengths,
                arm.side,
            )),
            obstacles,
            clearance_m: m,
        })
    }

    /// The robot: the URDF file's chain (with its collision geometry) when `robot.urdf` is
    /// set, else the preset.
    pub fn robot_chain(&self) -> Result<kinematics::Chain> {
        let r = &self.robot;
        match &r.urdf {
            None => Ok(kinematics::preset::load(&r.preset)?),
            Some(path) => {
                let (Some(root), Some(tip)) = (&r.root_link, &r.tip_link) else {
                    return Err(Error::InvalidInput {
                        field: "robot.root_link".into(),
                        reason: "a URDF robot needs root_link and tip_link".into(),
                    });
                };
                Ok(kinematics::urdf::load_file_with_geometry(path, root, tip)?)
            }
        }
    }

    /// The layout problem of the scenario for a station built from it.
    pub fn problem<'a>(&self, station: &'a Station) -> LayoutProblem<'a> {
        LayoutProblem {
            station,
            planes: self.planes(),
            grid: self.grid(),
            exclusions: self.exclusions(),
            objectives: self.objectives(),
            refine: self.refine(),
            clearance_figures: false,
            population: None,
        }
    }

    /// Station options.
    pub fn station_options(&self) -> StationOptions {
        StationOptions {
            convention: self.station.convention,
            ik_policy: self.station.ik_policy,
            closure_tolerance: self.station.closure_tolerance_m,
            human_ik: self.station.human_ik,
            robot_seed: self
                .station
                .robot_seed_deg
                .as_ref()
                .map(|d| d.iter().map(|v| v.to_radians()).collect()),
            ..StationOptions::default()
        }
    }

    /// The planes with their heights resolved.
    pub fn planes(&self) -> Vec<Plane> {
        let arm = self.arm().map(|a| a.lengths.arm()).unwrap_or(0.0);
        self.planes
            .iter()
            .map(|p| Plane {
                name: p.name.clone(),
                z: p.z.unwrap_or_else(|| p.z_arm_lengths.unwrap_or(0.0) * arm),
            })
            .collect()
    }

    /// The grid.
    pub fn grid(&self) -> GridSpec {
        GridSpec {
            x: (self.grid.x[0], self.grid.x[1]),
            y: (self.grid.y[0], self.grid.y[1]),
            step: self.grid.step,
        }
    }

    /// The exclusion zones.
    pub fn exclusions(&self) -> Vec<ExclusionBox> {
        self.exclusions
            .iter()
            .map(|b| ExclusionBox {
                x: (b.x[0], b.x[1]),
                y: (b.y[0], b.y[1]),
                z: (b.z[0], b.z[1]),
            })
            .collect()
    }

    /// The objectives.
    pub fn objectives(&self) -> Vec<NamedObjective> {
        self.objectives
            .iter()
            .map(|o| NamedObjective {
                name: o.kind.clone(),
                objective: match o.kind.as_str() {
                    "velocity" => Objective::Velocity,
                    "force" => Objective::Force,
                    _ => Objective::Weighted(o.weight.unwrap_or(0.5)),
                },
            })
            .collect()
    }

    /// Refinement settings, `None` when disabled.
    pub fn refine(&self) -> Option<RefineOptions> {
        self.refine.enabled.then(|| self.refine_options())
    }
}
