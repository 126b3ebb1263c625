//! A station's settings: the ellipsoid convention, the robot's IK policy and its seed, the
//! objective of the scoring policies, the closure tolerance, the patient-IK method.

use super::CLOSURE_TOLERANCE;
use crate::{Error, Result};
use manipulability::Convention;
use serde::{Deserialize, Serialize};

/// The thesis's robot seed `q0_ur = [0, −90°, 0, 0, −90°, 0]` (elbow straight).
pub const Q0_UR_DEG: [f64; 6] = [0.0, -90.0, 0.0, 0.0, -90.0, 0.0];

/// How the robot's configuration at a hand pose is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum IkPolicy {
    /// The thesis's behaviour: a local quasi-Newton solve of the toolbox pose cost from
    /// `q0_ur` at every pose ([`crate::numerics::fminunc`], imitating `ikunc`/`fminunc`), for a
    /// 6-joint arm; for other arms the bounded numerical IK from the seed
    /// ([`super::redundant::seeded`]).
    #[default]
    Seeded,
    /// The closed-form branch nearest `q0_ur` in joint space (fast, approximate; UR-family
    /// arms only).
    Nearest,
    /// The closed-form branch that maximises the pose's objective index: what the station can
    /// achieve when the robot controller chooses its configuration. For a robot without a
    /// closed form (a 7-joint arm): the best posture over the arm's whole self-motion — for a
    /// Panda-like arm every branch of its closed form swept over the last joint
    /// ([`crate::numerics::self_motion::sweep`]), for other arms every curve found from the
    /// seed and [`super::redundant::BEST_STARTS`] spread starts traced
    /// ([`crate::numerics::self_motion::trace`]).
    Best,
    /// Like `Best`, among the branches inside the robot's joint limits only (the numerical
    /// solutions of `Best` always are: there the two are the same).
    Limits,
}

impl IkPolicy {
    /// Lower-case name for output.
    pub fn as_str(self) -> &'static str {
        self.into()
    }

    /// Whether the policy needs the closed-form solver (`nearest` only: a branch is a closed-form
    /// notion).
    pub fn needs_closed_form(self) -> bool {
        matches!(self, IkPolicy::Nearest)
    }
}

/// What a layout is scored by.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// The velocity-ellipsoid index.
    Velocity,
    /// The force-ellipsoid index.
    Force,
    /// `w·velocity + (1 − w)·force`.
    Weighted(f64),
}

impl Objective {
    /// The objective's value for a pair of indices.
    pub fn of(self, velocity: f64, force: f64) -> f64 {
        match self {
            Objective::Velocity => velocity,
            Objective::Force => force,
            Objective::Weighted(w) => w * velocity + (1.0 - w) * force,
        }
    }
}

impl Default for Objective {
    /// The mean of both indices.
    fn default() -> Self {
        Objective::Weighted(0.5)
    }
}

/// Settings of a station (builder style: start from `StationOptions::default()`).
#[derive(Debug, Clone, PartialEq)]
pub struct StationOptions {
    /// Names of the ellipsoids (thesis by default).
    pub convention: Convention,
    /// Robot branch policy.
    pub ik_policy: IkPolicy,
    /// What `Best`/`Limits` maximise per pose.
    pub objective: Objective,
    /// Closure tolerance (m).
    pub closure_tolerance: f64,
    /// Seed of the `Seeded` and `Nearest` policies (rad), one value per robot joint; `None`:
    /// the robot's default ([`redundant::default_seed`](crate::station::redundant::default_seed)).
    pub robot_seed: Option<Vec<f64>>,
    /// How the patient's IK is solved.
    pub human_ik: HumanIkMethod,
}

/// How the patient's IK for the cloud is solved (docs/models.md §5.1, docs/reproduction.md
/// "Patient IK methods").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum HumanIkMethod {
    /// The thesis's solver: `fmincon`'s active-set SQP on the `ikcon` cost from q0, each pose
    /// on its own ([`human_ik::solve_thesis`](crate::station::human_ik::solve_thesis)); the thesis's postures at 16 of the 18 poses
    /// within 1° (C′ and the misprinted E′ apart), and every Table 13 maximum in its cell.
    #[default]
    Thesis,
    /// Bounded quasi-Newton then Levenberg–Marquardt, retried from the other poses' postures
    /// when a pose stalls short of its target ([`human_ik::solve`](crate::station::human_ik::solve)): closes more poses, for
    /// layouts that are not reproductions.
    Reach,
}

impl HumanIkMethod {
    /// Lower-case name for output.
    pub fn as_str(self) -> &'static str {
        self.into()
    }
}

impl Default for StationOptions {
    fn default() -> Self {
        Self {
            convention: Convention::Thesis,
            ik_policy: IkPolicy::Seeded,
            objective: Objective::default(),
            closure_tolerance: CLOSURE_TOLERANCE,
            robot_seed: None,
            human_ik: HumanIkMethod::default(),
        }
    }
}

impl StationOptions {
    /// With another policy.
    pub fn with_policy(mut self, policy: IkPolicy) -> Self {
        self.ik_policy = policy;
        self
    }

    /// With another convention.
    pub fn with_convention(mut self, convention: Convention) -> Self {
        self.convention = convention;
        self
    }

    /// With another objective for the `best` and `limits` policies.
    pub fn with_objective(mut self, objective: Objective) -> Self {
        self.objective = objective;
        self
    }

    /// With another closure tolerance (m).
    pub fn with_closure_tolerance(mut self, metres: f64) -> Self {
        self.closure_tolerance = metres;
        self
    }

    /// With another seed for the `seeded` and `nearest` policies (rad), one value per robot
    /// joint.
    pub fn with_robot_seed(mut self, seed: Vec<f64>) -> Self {
        self.robot_seed = Some(seed);
        self
    }

    /// With another patient-IK method.
    pub fn with_human_ik(mut self, method: HumanIkMethod) -> Self {
        self.human_ik = method;
        self
    }

    /// Checks the settings ([`Station::new`](crate::station::Station::new) and [`Station::with_postures`](crate::station::Station::with_postures) do first): a closure
    /// tolerance in (0, 0.1] m, a finite robot seed, a weight in [0, 1].
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| {
            Err(Error::InvalidInput {
                field: field.into(),
                reason,
            })
        };
        let c = self.closure_tolerance;
        if !(c.is_finite() && c > 0.0 && c <= 0.1) {
            return bad("closure_tolerance", format!("{c} m is not in (0, 0.1] m"));
        }
        if let Some(seed) = &self.robot_seed {
            if !seed.iter().all(|v| v.is_finite()) {
                return bad("robot_seed", "must be finite angles".into());
            }
        }
        if let Objective::Weighted(w) = self.objective {
            if !(0.0..=1.0).contains(&w) {
                return bad("objective", format!("weight {w} is outside [0, 1]"));
            }
        }
        Ok(())
    }
}
