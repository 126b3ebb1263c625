//! The torque check of a station (docs/loads.md): at each closed pose, whether the robot's
//! joints can hold itself, its payload and the patient's arm and deliver the exercise force.
//!
//! At the robot's configuration `q` for a hand pose, the joint torques are
//! `τ(d) = g(q) + J_v(q)ᵀ (s·F_arm + F_ex·d)`:
//! * `g(q)` — the robot's gravity torques with the payload at its tool (the handle);
//! * `F_arm` — the force that holds the patient's arm at that pose
//!   ([`kinematics::limb_load::support_force`]: Winter's segment masses for the patient's body
//!   mass), times the share `s` the robot carries ([`LoadSpec::limb_support`], default 1: all
//!   of it);
//! * `F_ex·d` — the exercise force the robot exerts on the hand, `F_ex` (default 50 N: the
//!   assist/resist law's saturation) along each of `±x, ±y, ±z`; the worst direction counts.
//!
//! The verdict's figure is the margin `min_i 1 − |τᵢ(d)| / τ_limit,i` over joints and
//! directions ([`kinematics::dynamics::TorqueMargin`]); the pose passes when it is ≥ 0. The
//! limits are the robot's datasheet torques, or a stricter [`LoadSpec::torque_limit_nm`] (a
//! safety configuration). Only the static load counts: the exercise is slow, and its
//! accelerations' torques (a few per cent of gravity's at 0.1 m/s²) are not included.

use crate::{Error, Result};
use kinematics::dynamics::{TorqueMargin, GRAVITY};
use kinematics::human::HumanArm;
use kinematics::inertial::Inertial;
use kinematics::{Chain, Matrix6xX, Vector3};
use serde::{Deserialize, Serialize};

/// The exercise force when none is given (N): the assist/resist law's published saturation.
pub const DEFAULT_EXERCISE_FORCE_N: f64 = 50.0;

/// The largest exercise force accepted (N).
pub const MAX_EXERCISE_FORCE_N: f64 = 1000.0;

/// What loads the robot at a station, as a scenario's `[station]` gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadSpec {
    /// The patient's body mass (kg, 20–300).
    pub patient_mass_kg: f64,
    /// The share of the arm's weight the robot carries (0–1).
    pub limb_support: f64,
    /// The exercise force the robot exerts on the hand (N), in the worst axis direction.
    pub exercise_force_n: f64,
    /// The payload at the tool: the handle and any sensor (kg).
    pub payload_kg: f64,
    /// The payload's centre in the tool frame (m).
    pub payload_com_m: [f64; 3],
    /// Each joint's torque limit (N·m), stricter than the datasheet's; `None`: the datasheet's.
    pub torque_limit_nm: Option<Vec<f64>>,
}

/// A closed pose's torque verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TorqueVerdict {
    /// `min 1 − |τᵢ| / τ_limit,i` over the joints and the exercise force's directions.
    pub margin: f64,
    /// The joint with that margin.
    pub limiting_joint: String,
    /// The exercise force's direction there (world axes, unit).
    pub direction: [f64; 3],
    /// Whether every joint stays within its limit in every direction (`margin ≥ 0`).
    pub within_limits: bool,
}

/// The torque check prepared for a station: the robot with its payload, its limits, and the
/// arm's support force at each hand pose.
#[derive(Debug, Clone)]
pub struct TorqueCheck {
    robot: Chain,
    limits: Vec<f64>,
    support: Vec<Vector3>,
    exercise_force_n: f64,
    spec: LoadSpec,
}

/// The six directions of the exercise force.
const DIRECTIONS: [[f64; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

impl LoadSpec {
    /// The defaults for a patient of `height_m` (body mass at BMI 22), no payload.
    pub fn for_height(height_m: f64) -> Self {
        Self {
            patient_mass_kg: kinematics::limb_load::body_mass_from_height(height_m),
            limb_support: 1.0,
            exercise_force_n: DEFAULT_EXERCISE_FORCE_N,
            payload_kg: 0.0,
            payload_com_m: [0.0; 3],
            torque_limit_nm: None,
        }
    }

    /// Checks the values that do not depend on the robot.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the field as a scenario file has it (`patient.mass_kg`,
    /// `station.…`).
    pub fn validate_values(&self) -> Result<()> {
        let bad = |field: &str, reason: String| {
            Err(Error::InvalidInput {
                field: field.into(),
                reason,
            })
        };
        if kinematics::limb_load::check_body_mass(self.patient_mass_kg).is_err() {
            let (lo, hi) = kinematics::limb_load::BODY_MASS_RANGE;
            return bad(
                "patient.mass_kg",
                format!("{} kg is outside {lo}–{hi} kg", self.patient_mass_kg),
            );
        }
        if !(self.limb_support.is_finite() && (0.0..=1.0).contains(&self.limb_support)) {
            return bad(
                "station.limb_support",
                format!("{} must be a share in [0, 1]", self.limb_support),
            );
        }
        let f = self.exercise_force_n;
        if !(f.is_finite() && (0.0..=MAX_EXERCISE_FORCE_N).contains(&f)) {
            return bad(
                "station.exercise_force_n",
                format!("{f} N is not in [0, {MAX_EXERCISE_FORCE_N}] N"),
            );
        }
        let m = self.payload_kg;
        if !(m.is_finite() && m >= 0.0) {
            return bad("station.payload_kg", format!("{m} kg must be a mass ≥ 0"));
        }
        if !self
            .payload_com_m
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 2.0)
        {
            return bad(
                "station.payload_com_m",
                "must be finite, within 2 m of the tool".into(),
            );
        }
        Ok(())
    }

    /// Checks every field, against `robot` too (its inertials, joint count and datasheet
    /// limits, its rated payload where known).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the field (`station.…` as in a scenario file).
    pub fn validate(&self, robot: &Chain, rated_payload_kg: Option<f64>) -> Result<()> {
        self.validate_values()?;
        let bad = |field: &str, reason: String| {
            Err(Error::InvalidInput {
                field: format!("station.{field}"),
                reason,
            })
        };
        let m = self.payload_kg;
        if let Some(rated) = rated_payload_kg.filter(|r| m > *r) {
            return bad(
                "payload_kg",
                format!("{m} kg is beyond the robot's rated payload of {rated} kg"),
            );
        }
        if robot.inertials().is_none() {
            return bad(
                "torque",
                kinematics::Error::MissingInertials {
                    robot: robot.name().into(),
                }
                .to_string(),
            );
        }
        let datasheet = robot.torque_limits().ok();
        match (&self.torque_limit_nm, &datasheet) {
            (Some(l), _) if l.len() != robot.dof() => bad(
                "torque_limit_nm",
                format!(
                    "{} values for '{}', which has {} joints",
                    l.len(),
                    robot.name(),
                    robot.dof()
                ),
            ),
            (Some(l), _) if !l.iter().all(|v| v.is_finite() && *v > 0.0) => {
                bad("torque_limit_nm", "every limit must be positive".into())
            }
            (Some(l), Some(d)) => match l.iter().zip(d).position(|(a, b)| a > b) {
                Some(i) => bad(
                    "torque_limit_nm",
                    format!(
                        "joint {} ({}): {} N m is above the datasheet's {} N m",
                        i + 1,
                        robot.joints()[i].name,
                        l[i],
                        d[i]
                    ),
                ),
                None => Ok(()),
            },
            (None, None) => bad(
                "torque_limit_nm",
                format!(
                    "robot '{}' gives no torque limit for every joint; give one per joint",
                    robot.name()
                ),
            ),
            _ => Ok(()),
        }
    }
}

impl TorqueCheck {
    /// Prepares the check for `robot` (the station's chain, tool and handle included) and
    /// the patient's postures `postures` (the station's hand poses, in order).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] as [`LoadSpec::validate`].
    pub fn new(
        robot: &Chain,
        rated_payload_kg: Option<f64>,
        arm: &HumanArm,
        postures: &[&[f64]],
        spec: &LoadSpec,
    ) -> Result<Self> {
        spec.validate(robot, rated_payload_kg)?;
        let mut robot = robot.clone();
        robot.set_payload(Inertial::point(
            spec.payload_kg,
            Vector3::from(spec.payload_com_m),
        ));
        let limits = match &spec.torque_limit_nm {
            Some(l) => l.clone(),
            None => robot.torque_limits()?,
        };
        let loaded = arm.loaded_chain(spec.patient_mass_kg)?;
        let support = postures
            .iter()
            .map(|q| Ok(kinematics::limb_load::support_force(&loaded, q)? * spec.limb_support))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            robot,
            limits,
            support,
            exercise_force_n: spec.exercise_force_n,
            spec: spec.clone(),
        })
    }

    /// The verdict at hand pose `pose` with the robot at `q` (`jac`: a 6 × dof buffer).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a pose index beyond the postures; a joint-count error.
    pub fn verdict(&self, pose: usize, q: &[f64], jac: &mut Matrix6xX) -> Result<TorqueVerdict> {
        let support = self.support.get(pose).ok_or_else(|| Error::InvalidInput {
            field: "pose".into(),
            reason: format!("{pose} is not one of the {} poses", self.support.len()),
        })?;
        let n = self.robot.dof();
        let mut g = [0.0; kinematics::MAX_DOF];
        self.robot.gravity_torques_into(q, &GRAVITY, &mut g[..n])?;
        self.robot.jacobian_into(q, jac)?;
        let linear = jac.fixed_rows::<3>(0);
        let mut held = [0.0; kinematics::MAX_DOF];
        let mut tau = [0.0; kinematics::MAX_DOF];
        for i in 0..n {
            held[i] = g[i] + linear.column(i).dot(support);
        }
        let mut worst: Option<(TorqueMargin, usize)> = None;
        for (k, d) in DIRECTIONS.iter().enumerate() {
            let push = Vector3::from(*d) * self.exercise_force_n;
            for i in 0..n {
                tau[i] = held[i] + linear.column(i).dot(&push);
            }
            let m =
                TorqueMargin::of(&tau[..n], &self.limits).ok_or_else(|| Error::InvalidInput {
                    field: "station.torque_limit_nm".into(),
                    reason: "one limit per joint".into(),
                })?;
            if worst.is_none_or(|(w, _)| m.margin < w.margin) {
                worst = Some((m, k));
            }
        }
        let (m, k) = worst.expect("six directions");
        Ok(TorqueVerdict {
            margin: m.margin,
            limiting_joint: self.robot.joints()[m.joint].name.clone(),
            direction: DIRECTIONS[k],
            within_limits: m.within_limits(),
        })
    }

    /// The torque limits in force (N·m per joint).
    pub fn limits(&self) -> &[f64] {
        &self.limits
    }

    /// The support force at each hand pose (N, world axes), the limb-support share applied.
    pub fn support_forces(&self) -> &[Vector3] {
        &self.support
    }

    /// The loads as given.
    pub fn spec(&self) -> &LoadSpec {
        &self.spec
    }
}
