//! A cobot station and its layout quality `I_av` (thesis §3.3–3.6; docs/models.md §4–§6).
//!
//! The pipeline of the thesis's grid script, for one robot base position:
//! 1. the cloud of 18 hand poses ([`cloud`]) and the patient's posture at each
//!    ([`human_ik`], `ikcon`; or postures read from a file, [`postures`]) — solved once per
//!    patient and cached in the [`Station`];
//! 2. the robot target: the hand position, rotation `(−o, −n, −a)` of the hand's `(n, o, a)`
//!    (the handle is gripped from the opposite side);
//! 3. robot IK under an [`IkPolicy`] ([`robot_ik`]);
//! 4. the chain is closed when the robot reaches within 1 cm of the hand (else the pose scores 0);
//! 5. at each closed pose the alignment index of the normalised velocity ellipsoids and of the
//!    normalised force ellipsoids (`manipulability`), and `I_av`, their mean over all 18 poses.

pub mod cloud;
mod evaluate;
pub mod human_ik;
mod indices;
mod options;
pub mod postures;
pub mod redundant;
pub mod report;
mod results;
pub mod robot_ik;

use crate::{Error, Result};
use kinematics::human::HumanArm;
use kinematics::ik::ur::UrSolver;
use kinematics::{Chain, Matrix6xX, Pose, Rotation3, Translation3, Vector3};
use manipulability::EllipsoidPair;

pub use options::{HumanIkMethod, IkPolicy, Objective, StationOptions, Q0_UR_DEG};
pub use results::{CellClearance, Evaluation, HumanPose, PoseScore, Scores};

/// The chain is closed when the robot's tool is within this distance of the hand (m).
pub const CLOSURE_TOLERANCE: f64 = 0.01;

/// A station: the patient's arm with its solved postures and a robot preset.
///
/// The robot chain's own base pose is its *mounting*: the transform from the base position to
/// the robot's base frame (a preset's mounting rotation, a pedestal offset). A base *position*
/// is applied per evaluation, in front of the mounting, so one `Station` evaluates any number
/// of bases, in parallel if wished (`&self` only); the robot's base frame then sits at
/// `T(position) · mounting`.
#[derive(Debug, Clone)]
pub struct Station {
    robot: Chain,
    solver: Option<UrSolver>,
    /// The closed form of a Panda-like arm (the `best` policy's global self-motion search).
    panda: Option<kinematics::ik::panda::PandaSolver>,
    /// The seed of the `seeded` and `nearest` policies, one value per robot joint.
    robot_seed: Vec<f64>,
    /// The `best` policy's spread starts, for a robot without a closed form.
    starts: Vec<Vec<f64>>,
    robot_reach: f64,
    reach_bound: f64,
    poses: Vec<HumanPose>,
    options: StationOptions,
    collisions: Option<crate::collision::Collisions>,
    /// The patient's arm placed for the collision check, per pose (with `collisions`).
    arm_placed: Vec<Vec<crate::collision::Placed>>,
    /// The torque check, when in force.
    torques: Option<crate::loads::TorqueCheck>,
}

impl Station {
    /// Builds a station, solving the patient's IK for the cloud from the thesis's seed.
    pub fn new(arm: &HumanArm, robot: Chain, options: StationOptions) -> Result<Self> {
        options.validate()?;
        let chain = arm.chain()?;
        let seed = human_ik::Q0_DEG.map(f64::to_radians);
        let targets = cloud::hand_targets(&arm.lengths, arm.side);
        if options.human_ik == HumanIkMethod::Thesis {
            use rayon::prelude::*;
            let answers: Vec<human_ik::HumanIkSolution> = targets
                .par_iter()
                .map(|t| human_ik::solve_thesis(&chain, &t.pose, &seed))
                .collect::<kinematics::Result<_>>()?;
            let solved = targets
                .iter()
                .zip(answers)
                .map(|(t, a)| (t.label, t.pose, a.q.clone(), Some(a)))
                .collect();
            return Self::assemble(&chain, solved, robot, options);
        }
        // The 18 solves are independent: in parallel, collected in order.
        let first: Vec<human_ik::HumanIkSolution> = {
            use rayon::prelude::*;
            targets
                .par_iter()
                .map(|t| human_ik::solve(&chain, &t.pose, &seed))
                .collect::<kinematics::Result<_>>()?
        };
        let mut solved = Vec::with_capacity(targets.len());
        for (k, t) in targets.iter().enumerate() {
            let mut best = first[k].clone();
            // A descent from q0 that stalls short of the target (more than 1 mm away) is
            // retried from the other poses' first answers; a retry is kept only when it
            // reaches the target, so the best bounded answer for a target out of reach stays
            // the descent from q0 (the thesis's B, E, H, B', H').
            if best.position_error > human_ik::RETRY_GAP {
                for (j, other) in first.iter().enumerate() {
                    if j == k || other.position_error > human_ik::RETRY_GAP {
                        continue;
                    }
                    let s = human_ik::solve(&chain, &t.pose, &other.q)?;
                    if s.position_error <= human_ik::RETRY_GAP && s.cost < best.cost - 1e-12 {
                        best = s;
                    }
                }
            }
            solved.push((t.label, t.pose, best.q.clone(), Some(best)));
        }
        Self::assemble(&chain, solved, robot, options)
    }

    /// Builds a station from known arm postures, one per cloud label (for example the
    /// thesis's Table 12, [`postures::read_csv`]).
    pub fn with_postures(
        arm: &HumanArm,
        postures: &[(String, Vec<f64>)],
        robot: Chain,
        options: StationOptions,
    ) -> Result<Self> {
        options.validate()?;
        let chain = arm.chain()?;
        let targets = cloud::hand_targets(&arm.lengths, arm.side);
        let mut solved = Vec::with_capacity(targets.len());
        for t in &targets {
            let (_, q) =
                postures
                    .iter()
                    .find(|(l, _)| l == t.label)
                    .ok_or_else(|| Error::InvalidInput {
                        field: "postures".into(),
                        reason: format!("no posture for cloud point {}", t.label),
                    })?;
            chain.check_q(q)?;
            solved.push((t.label, t.pose, q.clone(), None));
        }
        Self::assemble(&chain, solved, robot, options)
    }

    fn assemble(
        human: &Chain,
        solved: Vec<(
            &'static str,
            Pose,
            Vec<f64>,
            Option<human_ik::HumanIkSolution>,
        )>,
        robot: Chain,
        options: StationOptions,
    ) -> Result<Self> {
        let solver = UrSolver::new(&robot).ok();
        let panda = kinematics::ik::panda::PandaSolver::new(&robot).ok();
        if options.ik_policy.needs_closed_form() && solver.is_none() {
            return Err(Error::InvalidInput {
                field: "ik_policy".into(),
                reason: format!(
                    "policy '{}' needs a UR-family robot (closed-form IK); '{}' is not one \
                     (seeded, best and limits work with any arm)",
                    options.ik_policy.as_str(),
                    robot.name()
                ),
            });
        }
        if robot.dof() < 6 {
            return Err(Error::InvalidInput {
                field: "robot".into(),
                reason: format!(
                    "the station needs an arm of 6 joints or more to reach a hand pose, '{}' has {}",
                    robot.name(),
                    robot.dof()
                ),
            });
        }
        let robot_seed = match &options.robot_seed {
            Some(seed) if seed.len() != robot.dof() => {
                return Err(Error::InvalidInput {
                    field: "robot_seed".into(),
                    reason: format!(
                        "{} values for '{}', which has {} joints",
                        seed.len(),
                        robot.name(),
                        robot.dof()
                    ),
                })
            }
            Some(seed) => seed.clone(),
            None => redundant::default_seed(&robot),
        };
        let starts = if solver.is_none() {
            kinematics::ik::spread_starts(&robot, redundant::BEST_STARTS)
        } else {
            Vec::new()
        };
        let mut jac = Matrix6xX::zeros(human.dof());
        let mut poses = Vec::with_capacity(solved.len());
        for (label, target, q, ik) in solved {
            let hand = human.jacobian_into(&q, &mut jac)?;
            let pair = EllipsoidPair::from_jacobian(&jac, options.convention);
            poses.push(HumanPose {
                frames: human.link_frames(&q)?,
                label,
                target,
                robot_target: robot_target(&hand),
                hand,
                q,
                velocity: pair.velocity.normalised(),
                force: pair.force.normalised(),
                ik,
            });
        }
        Ok(Self {
            robot_reach: robot.toolbox_reach(),
            // Distances are measured from the base position, the chain's own base (its
            // mounting) is one more fixed offset.
            reach_bound: robot.reach_bound() + robot.base().translation.vector.norm(),
            robot,
            solver,
            panda,
            robot_seed,
            starts,
            poses,
            options,
            collisions: None,
            arm_placed: Vec::new(),
            torques: None,
        })
    }

    /// With the collision check of `spec` (docs/models.md §10): a closed pose whose robot comes
    /// closer than the margin to the patient or the furniture, or overlaps itself, is
    /// infeasible and scores 0.
    ///
    /// # Returns
    /// [`Error::InvalidInput`] when the robot has no collision solids or the margin is bad.
    pub fn with_collisions(mut self, spec: &crate::collision::CollisionSpec) -> Result<Self> {
        let c = crate::collision::Collisions::new(&self.robot, spec)?;
        self.arm_placed = self
            .poses
            .iter()
            .map(|hp| c.placed_arm(&hp.frames))
            .collect();
        self.collisions = Some(c);
        Ok(self)
    }

    /// With the torque check of `spec` ([`crate::loads`], docs/loads.md): a closed pose at
    /// which the robot's joint torques — its own weight and payload, the patient's arm and the
    /// exercise force in its worst direction — exceed a limit is infeasible and scores 0.
    /// `arm` must be the arm the station was built for; `rated_payload_kg` the robot's rated
    /// payload, where known.
    ///
    /// # Returns
    /// [`Error::InvalidInput`] naming the field when the loads are bad or the robot has no
    /// link inertials or torque limits.
    ///
    /// # Examples
    /// ```
    /// use optimiser::{layout::Scenario, loads::LoadSpec};
    /// let mut scenario = Scenario::thesis();
    /// scenario.robot.preset = "ur5e".into();
    /// let arm = scenario.arm().unwrap();
    /// let station = scenario
    ///     .station()
    ///     .unwrap()
    ///     .with_torques(&arm, Some(5.0), &LoadSpec::for_height(1.70))
    ///     .unwrap();
    /// let e = station.evaluate(&kinematics::Vector3::new(0.0, 0.8, 0.0)).unwrap();
    /// let (_, worst) = e.least_torque_margin().unwrap();
    /// assert!(worst.margin < 1.0);
    /// ```
    pub fn with_torques(
        mut self,
        arm: &HumanArm,
        rated_payload_kg: Option<f64>,
        spec: &crate::loads::LoadSpec,
    ) -> Result<Self> {
        let postures: Vec<&[f64]> = self.poses.iter().map(|p| p.q.as_slice()).collect();
        let check =
            crate::loads::TorqueCheck::new(&self.robot, rated_payload_kg, arm, &postures, spec)?;
        self.torques = Some(check);
        Ok(self)
    }

    /// The torque check in force, if any.
    pub fn torques(&self) -> Option<&crate::loads::TorqueCheck> {
        self.torques.as_ref()
    }

    /// Every collision pair's distance for the robot at `q` and the base at `base`, at the
    /// patient's posture of hand pose `pose` (cloud order) — by brute force, for reports
    /// and checks; `None` without a collision check.
    pub fn pair_distances(
        &self,
        base: &Vector3,
        pose: usize,
        q: &[f64],
    ) -> Result<Option<Vec<crate::collision::PairDistance>>> {
        let Some(c) = &self.collisions else {
            return Ok(None);
        };
        let hp = self.poses.get(pose).ok_or_else(|| Error::InvalidInput {
            field: "pose".into(),
            reason: format!("{pose} is not one of the {} poses", self.poses.len()),
        })?;
        let frames = self.robot.link_frames(q)?;
        Ok(Some(c.pair_distances(
            &frames,
            &Translation3::from(*base),
            &hp.frames,
        )))
    }

    /// The collision check in force, if any.
    pub fn collisions(&self) -> Option<&crate::collision::Collisions> {
        self.collisions.as_ref()
    }

    /// The patient's postures and hand ellipsoids.
    pub fn human_poses(&self) -> &[HumanPose] {
        &self.poses
    }

    /// The options in force.
    pub fn options(&self) -> &StationOptions {
        &self.options
    }

    /// The robot chain (base at the origin with the preset's mounting rotation).
    pub fn robot(&self) -> &Chain {
        &self.robot
    }
}

/// The robot's target for a hand pose: the hand's position, rotation columns `(−o, −n, −a)`.
pub fn robot_target(hand: &Pose) -> Pose {
    let r = hand.rotation.matrix();
    let (n, o, a) = (r.column(0), r.column(1), r.column(2));
    let m = kinematics::Matrix3::from_columns(&[-o, -n, -a]);
    Pose::from_parts(hand.translation, Rotation3::from_matrix_unchecked(m))
}
