//! What a workspace map holds: the index, the redundancy resolution, the box, step and fixed
//! flange orientation (CAD&A 2023 §2, docs/models.md §8).

use crate::Result;
use kinematics::{Chain, Matrix6xX, Rotation3, Vector3};
use manipulability::{
    force_capacity, inverse_condition_number, torque_capacity, torque_capacity_any_direction,
    yoshikawa, yoshikawa_translational,
};
use serde::{Deserialize, Serialize};

/// Which index a map holds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapIndex {
    /// `sqrt(det(J Jᵀ))` of the full 6 × n Jacobian (CAD&A 2023 eq. 1).
    Yoshikawa,
    /// `sqrt(det(Jp Jpᵀ))` of the translational block.
    Translational,
    /// `σ_min/σ_max` of J.
    InverseCondition,
    /// The largest force along the given direction before a joint reaches its torque limit (N).
    ForceCapacity([f64; 3]),
    /// The largest force the tool can exert along the given direction — or, for `None`,
    /// whatever its direction — with the robot's own weight and payload held, before a joint
    /// reaches its torque limit (N; [`manipulability::torque_capacity`], docs/loads.md). Needs
    /// a chain with link inertials.
    TorqueCapacity(Option<[f64; 3]>),
}

/// The names of the map indices, as [`MapIndex::name`] gives them.
pub const MAP_INDEX_NAMES: [&str; 5] = [
    "yoshikawa",
    "translational",
    "inverse-condition",
    "force-capacity",
    "torque-capacity",
];

impl MapIndex {
    /// The index called `name` (one of [`MAP_INDEX_NAMES`]); `direction` is the force's
    /// direction for `force-capacity` (ignored otherwise). `torque-capacity` is taken over
    /// every direction here; [`MapIndex::TorqueCapacity`] with `Some` holds one.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] naming `index` for an unknown name, or `direction` for a
    /// zero or non-finite direction of `force-capacity`.
    ///
    /// # Examples
    /// ```
    /// use optimiser::workspace::MapIndex;
    /// assert_eq!(MapIndex::from_name("yoshikawa", [0.0; 3]).unwrap(), MapIndex::Yoshikawa);
    /// assert!(MapIndex::from_name("force-capacity", [0.0; 3]).is_err());
    /// ```
    pub fn from_name(name: &str, direction: [f64; 3]) -> Result<Self> {
        Ok(match name {
            "yoshikawa" => MapIndex::Yoshikawa,
            "translational" => MapIndex::Translational,
            "inverse-condition" => MapIndex::InverseCondition,
            "force-capacity" => {
                let d = Vector3::from(direction);
                if !(d.iter().all(|v| v.is_finite()) && d.norm() > 0.0) {
                    return Err(crate::Error::InvalidInput {
                        field: "direction".into(),
                        reason: "must be a non-zero finite vector".into(),
                    });
                }
                MapIndex::ForceCapacity(direction)
            }
            "torque-capacity" => MapIndex::TorqueCapacity(None),
            other => {
                return Err(crate::Error::InvalidInput {
                    field: "index".into(),
                    reason: format!(
                        "unknown index '{other}'; known: {}",
                        MAP_INDEX_NAMES.join(", ")
                    ),
                })
            }
        })
    }

    /// The index's name (one of [`MAP_INDEX_NAMES`]).
    pub fn name(&self) -> &'static str {
        match self {
            MapIndex::Yoshikawa => MAP_INDEX_NAMES[0],
            MapIndex::Translational => MAP_INDEX_NAMES[1],
            MapIndex::InverseCondition => MAP_INDEX_NAMES[2],
            MapIndex::ForceCapacity(_) => MAP_INDEX_NAMES[3],
            MapIndex::TorqueCapacity(_) => MAP_INDEX_NAMES[4],
        }
    }

    /// Checks that `chain` can give this index: `torque-capacity` needs link inertials and a
    /// torque limit on every joint, a direction (when given) finite and non-zero.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] naming `index` or `direction`.
    pub fn check_for(&self, chain: &Chain) -> Result<()> {
        let MapIndex::TorqueCapacity(direction) = self else {
            return Ok(());
        };
        let bad = |field: &str, reason: String| {
            Err(crate::Error::InvalidInput {
                field: field.into(),
                reason,
            })
        };
        if let Some(d) = direction {
            let d = Vector3::from(*d);
            if !(d.iter().all(|v| v.is_finite()) && d.norm() > 0.0) {
                return bad("direction", "must be a non-zero finite vector".into());
            }
        }
        if chain.inertials().is_none() {
            return bad(
                "index",
                format!(
                    "torque-capacity: {}",
                    kinematics::Error::MissingInertials {
                        robot: chain.name().into()
                    }
                ),
            );
        }
        chain
            .torque_limits()
            .map(|_| ())
            .map_err(|e| crate::Error::InvalidInput {
                field: "index".into(),
                reason: format!("torque-capacity: {e}"),
            })
    }

    /// The index at configuration `q` (its Jacobian `jac` is computed here).
    pub fn value(&self, chain: &Chain, q: &[f64], jac: &mut Matrix6xX) -> Result<f64> {
        chain.jacobian_into(q, jac)?;
        Ok(match self {
            MapIndex::Yoshikawa => yoshikawa(jac),
            MapIndex::Translational => yoshikawa_translational(&jac.fixed_rows::<3>(0)),
            MapIndex::InverseCondition => inverse_condition_number(jac),
            MapIndex::ForceCapacity(d) => {
                let tau: Vec<f64> = chain
                    .joints()
                    .iter()
                    .map(|j| j.max_effort.unwrap_or(f64::INFINITY))
                    .collect();
                // +∞ where no joint carries the load (the structure holds it): an honest
                // value, refused by the finite-only writers rather than written as a number.
                force_capacity(jac, &Vector3::from(*d), &tau).map_err(|e| {
                    crate::Error::InvalidInput {
                        field: "direction".into(),
                        reason: e.to_string(),
                    }
                })?
            }
            MapIndex::TorqueCapacity(direction) => {
                self.check_for(chain)?;
                let n = chain.dof();
                let limits = chain.torque_limits()?;
                let mut held = [0.0; kinematics::MAX_DOF];
                chain.gravity_torques_into(q, &kinematics::dynamics::GRAVITY, &mut held[..n])?;
                let capacity = match direction {
                    Some(d) => torque_capacity(jac, &Vector3::from(*d), &held[..n], &limits),
                    None => torque_capacity_any_direction(jac, &held[..n], &limits),
                };
                capacity.map_err(|e| crate::Error::InvalidInput {
                    field: "direction".into(),
                    reason: e.to_string(),
                })?
            }
        })
    }
}

/// How a redundant arm's configuration is chosen at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum Redundancy {
    /// The first solution the search meets — what CAD&A 2023 mapped: in a map, the first start
    /// of the point's fixed list that converges ([`PointSolver::solve_point`](crate::workspace::PointSolver::solve_point)); along a path,
    /// the solution continued from the previous sample.
    #[default]
    Seed,
    /// The best over the solutions found, then climbed over the self-motion, holding the pose,
    /// within the limits: the best the arm can do at that point.
    Maximise,
}

impl Redundancy {
    /// The name in files and on the command line.
    pub fn as_str(self) -> &'static str {
        self.into()
    }
}

/// What to map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSpec {
    /// x range (m, robot base frame).
    pub x: (f64, f64),
    /// y range (m).
    pub y: (f64, f64),
    /// z range (m).
    pub z: (f64, f64),
    /// Grid step (m).
    pub step: f64,
    /// The fixed end-effector orientation.
    pub rotation: Rotation3,
    /// The index.
    pub index: MapIndex,
    /// Redundancy resolution.
    pub redundancy: Redundancy,
}

/// Seed 001's flange orientation, `R = [[0,0,1],[0,1,0],[−1,0,0]]` (flange axis along +x).
pub fn paper_flange_rotation() -> Rotation3 {
    Rotation3::from_matrix_unchecked(kinematics::Matrix3::new(
        0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0,
    ))
}

impl MapSpec {
    /// The Panda's reachable box at 5 cm with CAD&A 2023's orientation, Yoshikawa, `seed`
    /// (the benchmark case).
    pub fn panda_5cm() -> Self {
        Self {
            x: (-0.9, 0.9),
            y: (-0.9, 0.9),
            z: (-0.4, 1.2),
            step: 0.05,
            rotation: paper_flange_rotation(),
            index: MapIndex::Yoshikawa,
            redundancy: Redundancy::Seed,
        }
    }
}
