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
pub mod human_ik;
pub mod postures;
pub mod redundant;
pub mod robot_ik;

use crate::{Error, Result};
use kinematics::human::HumanArm;
use kinematics::ik::ur::{Branch, UrSolution, UrSolver};
use kinematics::{Chain, Matrix6xX, Pose, Rotation3, Translation3, Vector3};
use manipulability::{alignment_index, translational_gram, Convention, Ellipsoid, EllipsoidPair};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

pub use robot_ik::IkPolicy;

/// The chain is closed when the robot's tool is within this distance of the hand (m).
pub const CLOSURE_TOLERANCE: f64 = 0.01;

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
    /// the robot's default ([`redundant::default_seed`]).
    pub robot_seed: Option<Vec<f64>>,
    /// How the patient's IK is solved.
    pub human_ik: HumanIkMethod,
}

/// How the patient's IK for the cloud is solved (docs/models.md §5.1, docs/reproduction.md
/// "Patient IK methods").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HumanIkMethod {
    /// The thesis's solver: `fmincon`'s active-set SQP on the `ikcon` cost from q0, each pose
    /// on its own ([`human_ik::solve_thesis`]); the thesis's postures at 16 of the 18 poses
    /// within 1° (C′ and the misprinted E′ apart), and every Table 13 maximum in its cell.
    #[default]
    Thesis,
    /// Bounded quasi-Newton then Levenberg–Marquardt, retried from the other poses' postures
    /// when a pose stalls short of its target ([`human_ik::solve`]): closes more poses, for
    /// layouts that are not reproductions.
    Reach,
}

impl HumanIkMethod {
    /// Lower-case name for output.
    pub fn as_str(self) -> &'static str {
        match self {
            HumanIkMethod::Thesis => "thesis",
            HumanIkMethod::Reach => "reach",
        }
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

    /// Checks the settings ([`Station::new`] and [`Station::with_postures`] do first): a closure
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

/// The patient at one hand pose (independent of the robot).
#[derive(Debug, Clone, PartialEq)]
pub struct HumanPose {
    /// Cloud label.
    pub label: &'static str,
    /// The target the posture was solved for.
    pub target: Pose,
    /// Arm joint values (rad).
    pub q: Vec<f64>,
    /// Hand pose `FK_human(q)`.
    pub hand: Pose,
    /// The robot's target pose (world frame).
    pub robot_target: Pose,
    /// Normalised velocity ellipsoid of the hand.
    pub velocity: Ellipsoid,
    /// Normalised force ellipsoid of the hand.
    pub force: Ellipsoid,
    /// Residuals of the human IK, when it was solved here.
    pub ik: Option<human_ik::HumanIkSolution>,
    /// The arm's link frames at `q` (for the collision check).
    pub frames: Vec<Pose>,
}

/// The robot's result at one hand pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseScore {
    /// Cloud label.
    pub label: &'static str,
    /// Whether the robot reached the hand within the closure tolerance.
    pub closed: bool,
    /// Distance robot tool – hand (m); for a hand beyond the robot's reach (not solved), the
    /// lower bound `distance − reach`.
    pub gap_m: f64,
    /// Velocity index (0 when not closed).
    pub velocity: f64,
    /// Force index (0 when not closed).
    pub force: f64,
    /// Robot joint values (rad); the seed for a hand beyond the robot's reach (not solved).
    pub robot_q: Vec<f64>,
    /// The closed-form branch the configuration lies on, when labelled and matched.
    pub branch: Option<Branch>,
    /// The redundancy of a 7-joint robot's configuration: its arm angle
    /// ([`kinematics::redundancy::arm_angle`], rad), from [`Station::evaluate`] when the pose
    /// closes; `None` otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_angle: Option<f64>,
    /// Whether the pose keeps the clearance margin (always true without a collision check;
    /// false also scores the pose 0).
    pub feasible: bool,
    /// The nearest robot–patient or robot–furniture pair, when collisions are checked and the
    /// chain closes. From [`Station::scores`] (the grid search) it may be the first pair found
    /// inside the margin rather than the nearest; [`Station::evaluate`] gives the nearest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance: Option<crate::collision::Clearance>,
}

/// `I_av` of both kinds at one base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Scores {
    /// Mean velocity index over the 18 poses (zeros included).
    pub velocity: f64,
    /// Mean force index over the 18 poses (zeros included).
    pub force: f64,
}

/// The collision figures of one base (see [`Station::cell`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CellClearance {
    /// Closed poses that keep the margin.
    pub feasible_poses: usize,
    /// Closed poses that do not (scored 0).
    pub infeasible_poses: usize,
    /// The smallest clearance over the closed poses (m); `None` when no pose closes or it was
    /// not measured ([`Station::cell`]).
    pub min_clearance_m: Option<f64>,
}

/// The full evaluation at one base.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Both `I_av`.
    pub scores: Scores,
    /// Per-pose results, in cloud order.
    pub poses: Vec<PoseScore>,
}

impl Evaluation {
    /// Closed poses that keep the clearance margin.
    pub fn feasible_poses(&self) -> usize {
        self.poses.iter().filter(|p| p.closed && p.feasible).count()
    }

    /// Closed poses that do not keep the margin (scored 0).
    pub fn infeasible_poses(&self) -> usize {
        self.poses
            .iter()
            .filter(|p| p.closed && !p.feasible)
            .count()
    }

    /// The closed pose with the smallest clearance and its nearest pair (the first of equals),
    /// when collisions are checked.
    pub fn nearest(&self) -> Option<(&PoseScore, &crate::collision::Clearance)> {
        self.poses
            .iter()
            .filter_map(|p| p.clearance.as_ref().map(|c| (p, c)))
            .min_by(|a, b| a.1.clearance_m.total_cmp(&b.1.clearance_m))
    }

    /// The smallest clearance over the closed poses (m), when collisions are checked.
    pub fn min_clearance(&self) -> Option<f64> {
        self.nearest().map(|(_, c)| c.clearance_m)
    }
}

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
            robot_seed,
            starts,
            poses,
            options,
            collisions: None,
            arm_placed: Vec::new(),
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

    /// `I_av` of both kinds for a base position.
    ///
    /// # Performance
    /// Measured with `cargo bench -p optimiser` (see the README): 18 robot IK solves, 18
    /// Jacobians and 18 eigen-decompositions.
    pub fn scores(&self, base: &Vector3) -> Result<Scores> {
        Ok(self.evaluate_inner(base, false, false)?.scores)
    }

    /// The full evaluation for a base position, with every pose's branch labelled and, when
    /// collisions are checked, every closed pose's nearest pair.
    pub fn evaluate(&self, base: &Vector3) -> Result<Evaluation> {
        self.evaluate_inner(base, true, true)
    }

    /// `I_av` and, when collisions are checked, the feasibility figures: what a grid cell
    /// records. The feasible and infeasible pose counts are exact either way; the smallest
    /// clearance is measured (every pair's distance, not only whether each pose keeps the
    /// margin) only when `exact_clearance`, else it is `None`.
    pub fn cell(
        &self,
        base: &Vector3,
        exact_clearance: bool,
    ) -> Result<(Scores, Option<CellClearance>)> {
        let e = self.evaluate_inner(base, false, exact_clearance)?;
        let clearance = self.collisions.as_ref().map(|_| CellClearance {
            feasible_poses: e.feasible_poses(),
            infeasible_poses: e.infeasible_poses(),
            min_clearance_m: if exact_clearance {
                e.min_clearance()
            } else {
                None
            },
        });
        Ok((e.scores, clearance))
    }

    /// The collision context of pose `k` at the base prepared in `at`.
    fn pose_geometry<'s>(
        &'s self,
        at: &'s Option<crate::collision::AtBase>,
        k: usize,
    ) -> Option<(&'s crate::collision::AtBase, &'s [crate::collision::Placed])> {
        at.as_ref().map(|a| (a, self.arm_placed[k].as_slice()))
    }

    fn evaluate_inner(&self, base: &Vector3, label: bool, exact: bool) -> Result<Evaluation> {
        if !base.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidInput {
                field: "base".into(),
                reason: "not a finite position".into(),
            });
        }
        let shift = Translation3::from(-base);
        // The share of the collision check that every pose of this base has in common.
        let at = self
            .collisions
            .as_ref()
            .map(|c| c.at_base(&Translation3::from(*base), self.robot.base()));
        // The 18 poses are independent. The seeded solves (about 8 µs each) run in parallel,
        // which keeps both cores busy when a single Nelder–Mead run is left; the closed-form
        // policies are too quick for that to pay. Collected in cloud order and summed in that
        // order either way, so the result is the same for any number of threads.
        use rayon::prelude::*;
        let poses: Vec<PoseScore> = if self.options.ik_policy == IkPolicy::Seeded {
            self.poses
                .par_iter()
                .enumerate()
                .map_init(
                    || Matrix6xX::zeros(self.robot.dof()),
                    |jac, (k, hp)| {
                        let geometry = self.pose_geometry(&at, k);
                        self.pose_score(hp, &shift, geometry, label, exact, jac)
                    },
                )
                .collect::<Result<_>>()?
        } else {
            // One Jacobian buffer for the 18 poses, and the scores' room made at once (a
            // collect through `Result` would grow it by copying).
            let mut jac = Matrix6xX::zeros(self.robot.dof());
            let mut poses = Vec::with_capacity(self.poses.len());
            for (k, hp) in self.poses.iter().enumerate() {
                let geometry = self.pose_geometry(&at, k);
                poses.push(self.pose_score(hp, &shift, geometry, label, exact, &mut jac)?);
            }
            poses
        };
        let sum_v: f64 = poses.iter().map(|p| p.velocity).sum();
        let sum_f: f64 = poses.iter().map(|p| p.force).sum();
        let n = self.poses.len() as f64;
        Ok(Evaluation {
            scores: Scores {
                velocity: sum_v / n,
                force: sum_f / n,
            },
            poses,
        })
    }

    /// The robot's result at one hand pose, for the base at `-shift` (`jac`: a 6 × dof buffer).
    fn pose_score(
        &self,
        hp: &HumanPose,
        shift: &Translation3,
        geometry: PoseGeometry<'_>,
        label: bool,
        exact: bool,
        jac: &mut Matrix6xX,
    ) -> Result<PoseScore> {
        // The target in a frame at the base position (the robot chain sits at the origin).
        let target = shift * hp.robot_target;
        // Beyond the chain's total link length (plus the closure tolerance) no configuration
        // can close the chain: skip the solve, the pose scores 0 either way.
        if target.translation.vector.norm() > self.reach_bound + self.options.closure_tolerance {
            return Ok(PoseScore {
                label: hp.label,
                closed: false,
                gap_m: target.translation.vector.norm() - self.reach_bound,
                velocity: 0.0,
                force: 0.0,
                robot_q: self.robot_seed.clone(),
                branch: None,
                arm_angle: None,
                feasible: true,
                clearance: None,
            });
        }
        let RobotAnswer {
            q,
            branch,
            indices,
            clearance: checked,
        } = self.robot_ik(&target, hp, geometry, exact, jac)?;
        // The branch policies have scored their pick already; the seeded solve has not.
        let (tool_position, (v, f)) = match indices {
            Some(scored) => scored,
            None => self.indices_at(hp, &q, jac)?,
        };
        let gap = (tool_position - target.translation.vector).norm();
        let closed = gap < self.options.closure_tolerance;
        let clearance = match (&self.collisions, geometry, checked) {
            (Some(_), _, Some(done)) if closed => Some(done),
            (Some(c), Some((at, arm)), None) if closed => {
                let frames = self.robot.link_frames(&q)?;
                Some(c.check_at(at, &frames, arm, exact))
            }
            _ => None,
        };
        let feasible = match (&clearance, &self.collisions) {
            (Some(cl), Some(c)) => cl.feasible(c.clearance_m()),
            _ => true,
        };
        let (velocity, force) = if closed && feasible {
            (v, f)
        } else {
            (0.0, 0.0)
        };
        let branch = match (branch, label, &self.solver) {
            (Some(b), _, _) => Some(b),
            (None, true, Some(s)) if closed => robot_ik::label(s, &target, &q, 1e-3),
            _ => None,
        };
        let arm_angle = if label && closed {
            kinematics::redundancy::arm_angle(&self.robot, &q)?
        } else {
            None
        };
        Ok(PoseScore {
            label: hp.label,
            closed,
            gap_m: gap,
            velocity,
            force,
            robot_q: q,
            branch,
            arm_angle,
            feasible,
            clearance,
        })
    }

    /// The robot's ellipsoids at `q` under the station's convention (not normalised; the
    /// chain's Jacobian is in world axes, the base position only translating it).
    pub fn robot_ellipsoids(&self, q: &[f64]) -> Result<EllipsoidPair> {
        let mut jac = Matrix6xX::zeros(self.robot.dof());
        self.robot.jacobian_into(q, &mut jac)?;
        Ok(EllipsoidPair::from_jacobian(&jac, self.options.convention))
    }

    /// The robot's tool position at `q` and the pose's two alignment indices there.
    fn indices_at(&self, hp: &HumanPose, q: &[f64], jac: &mut Matrix6xX) -> Result<Scored> {
        let tool = self.robot.jacobian_into(q, jac)?;
        Ok((tool.translation.vector, self.indices_of(hp, jac)))
    }

    /// The tool position and `J_p J_pᵀ` of a closed-form solution, with the sines and cosines
    /// the solver derived (the Jacobian evaluates none of its own).
    fn gram_at_branch(
        &self,
        s: &UrSolution,
        jac: &mut Matrix6xX,
    ) -> Result<(Vector3, kinematics::Matrix3)> {
        let tool = self.robot.jacobian_from_sincos_into(&s.q, &s.sincos, jac)?;
        Ok((tool.translation.vector, translational_gram(jac)))
    }

    /// [`Station::indices_at`] for two closed-form solutions at once: their ellipsoids come
    /// from one [`EllipsoidPair::from_gram_pair`] (the same numbers as one at a time, in about
    /// two thirds of the time).
    fn indices_at_branches(
        &self,
        hp: &HumanPose,
        s: [&UrSolution; 2],
        jac: &mut Matrix6xX,
    ) -> Result<[Scored; 2]> {
        let (tool0, m0) = self.gram_at_branch(s[0], jac)?;
        let (tool1, m1) = self.gram_at_branch(s[1], jac)?;
        let [p0, p1] = EllipsoidPair::from_gram_pair([&m0, &m1], self.options.convention);
        Ok([
            (tool0, self.indices_of_pair(hp, &p0)),
            (tool1, self.indices_of_pair(hp, &p1)),
        ])
    }

    /// [`Station::indices_at`] for one closed-form solution.
    fn indices_at_branch(
        &self,
        hp: &HumanPose,
        s: &UrSolution,
        jac: &mut Matrix6xX,
    ) -> Result<Scored> {
        let (tool, m) = self.gram_at_branch(s, jac)?;
        let pair = EllipsoidPair::from_gram(&m, self.options.convention);
        Ok((tool, self.indices_of_pair(hp, &pair)))
    }

    /// The pose's two alignment indices for the robot Jacobian in `jac`.
    fn indices_of(&self, hp: &HumanPose, jac: &Matrix6xX) -> (f64, f64) {
        let pair = EllipsoidPair::from_jacobian(jac, self.options.convention);
        self.indices_of_pair(hp, &pair)
    }

    /// The pose's two alignment indices for the robot's ellipsoids. The thesis normalises both
    /// ellipsoids first; the index is a ratio of sums of `σᵢ·σ′ᵢ`, unchanged when either
    /// ellipsoid is scaled, so the robot's is used as it is.
    fn indices_of_pair(&self, hp: &HumanPose, pair: &EllipsoidPair) -> (f64, f64) {
        (
            alignment_index(&hp.velocity, &pair.velocity),
            alignment_index(&hp.force, &pair.force),
        )
    }

    /// Robot configuration at one (base-relative) target, its branch when the policy knows it,
    /// and its indices when the policy computed them.
    fn robot_ik(
        &self,
        target: &Pose,
        hp: &HumanPose,
        geometry: PoseGeometry<'_>,
        exact: bool,
        jac: &mut Matrix6xX,
    ) -> Result<RobotAnswer> {
        let seed = &self.robot_seed;
        let policy = self.options.ik_policy;
        if policy == IkPolicy::Seeded {
            let q = if self.robot.dof() == 6 {
                robot_ik::seeded(&self.robot, self.robot_reach, target, seed)
            } else {
                redundant::seeded(&self.robot, target, seed)?
            };
            return Ok(RobotAnswer {
                q,
                branch: None,
                indices: None,
                clearance: None,
            });
        }
        let Some(solver) = self.solver.as_ref() else {
            // `best` and `limits` on an arm without a closed form (`nearest` was refused).
            return self.best_numerical(target, hp, geometry, exact, jac);
        };
        let sols = solver.solve(target).solutions;
        if policy == IkPolicy::Nearest {
            return Ok(sols
                .iter()
                .map(|s| (robot_ik::joint_distance2(&s.q, seed), s))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map_or_else(
                    // No branch: keep the seed; the closure check scores the pose 0.
                    || RobotAnswer::seed(seed),
                    |(_, s)| RobotAnswer::on_branch(s, None, None),
                ));
        }
        let kept = || {
            sols.iter()
                .filter(|s| policy != IkPolicy::Limits || self.robot.within_limits(&s.q, 1e-9))
        };
        // The closed form's (at most eight) solutions scored two at a time, the ellipsoids'
        // pair form; any beyond eight one at a time below.
        let mut scored: [Option<Scored>; 8] = [None; 8];
        let mut waiting: Option<(usize, &UrSolution)> = None;
        for (k, s) in kept().enumerate().take(scored.len()) {
            match waiting.take() {
                None => waiting = Some((k, s)),
                Some((i, first)) => {
                    [scored[i], scored[k]] =
                        self.indices_at_branches(hp, [first, s], jac)?.map(Some);
                }
            }
        }
        if let Some((i, last)) = waiting {
            scored[i] = Some(self.indices_at_branch(hp, last, jac)?);
        }
        let objective = self.options.objective;
        let candidates = kept().enumerate().map(|(k, s)| {
            let at = match scored.get(k).copied().flatten() {
                Some(at) => at,
                None => self.indices_at_branch(hp, s, jac)?,
            };
            Ok(Candidate::of_branch(s, at, objective))
        });
        self.pick(candidates, geometry, exact)
    }

    /// The `best` policy on an arm without a closed form: the self-motion of the arm searched
    /// whole. For a 7-joint arm every distinct solution from the seed and the spread starts
    /// ([`redundant::solutions`]) that lies on no curve traced yet has its self-motion curve
    /// traced ([`crate::numerics::self_motion::trace`]), every configuration on it scored; the
    /// best is climbed ([`crate::numerics::self_motion::climb`]) to polish it, then
    /// [`Station::pick`] chooses (the best that keeps the clearance margin, when checked).
    /// Arms of 6 joints score their solutions; arms of 8 or more climb from them.
    fn best_numerical(
        &self,
        target: &Pose,
        hp: &HumanPose,
        geometry: PoseGeometry<'_>,
        exact: bool,
        jac: &mut Matrix6xX,
    ) -> Result<RobotAnswer> {
        use crate::numerics::self_motion;
        let objective = self.options.objective;
        let mut scored: Vec<Candidate<'_>> = Vec::new();
        let mut tjac = Matrix6xX::zeros(self.robot.dof());
        let mut score_into = |q: &[f64], scored: &mut Vec<Candidate<'_>>| -> Result<f64> {
            let at = self.indices_at(hp, q, &mut tjac)?;
            let candidate = Candidate::new(Cow::Owned(q.to_vec()), None, at, objective);
            let m = candidate.score;
            scored.push(candidate);
            Ok(m)
        };
        for q in redundant::solutions(&self.robot, target, &self.robot_seed, &self.starts)? {
            if self.robot.dof() != 7 {
                score_into(&q, &mut scored)?;
                continue;
            }
            let on_a_curve = scored
                .iter()
                .any(|c| self_motion::distance(&c.q, &q) < 2.0 * self_motion::TRACE_STEP);
            if !on_a_curve {
                self_motion::trace(&self.robot, target, &q, |q| score_into(q, &mut scored))?;
            }
        }
        scored.sort_by(|a, b| b.score.total_cmp(&a.score));
        if let Some(top) = scored.first_mut() {
            let q = self_motion::climb(&self.robot, target, &top.q, |q| {
                let (_, (v, f)) = self.indices_at(hp, q, jac)?;
                Ok(objective.of(v, f))
            })?;
            let at = self.indices_at(hp, &q, jac)?;
            *top = Candidate::new(Cow::Owned(q), None, at, objective);
        }
        self.pick(scored.into_iter().map(Ok), geometry, exact)
    }

    /// The best candidate (the first of equals, in the given order); with collisions checked,
    /// the best that keeps the margin, else the best of all (which the check then scores 0);
    /// the seed when there is none. Without a collision check one scan finds it; with one, the
    /// candidates are checked from the best down.
    fn pick<'c>(
        &self,
        candidates: impl IntoIterator<Item = Result<Candidate<'c>>>,
        geometry: PoseGeometry<'_>,
        exact: bool,
    ) -> Result<RobotAnswer> {
        let (Some(c), Some((at, arm))) = (&self.collisions, geometry) else {
            let mut top: Option<Candidate<'c>> = None;
            for candidate in candidates {
                let candidate = candidate?;
                if top
                    .as_ref()
                    .is_none_or(|t| candidate.score.total_cmp(&t.score).is_gt())
                {
                    top = Some(candidate);
                }
            }
            return Ok(top.map_or_else(|| RobotAnswer::seed(&self.robot_seed), |t| t.answer(None)));
        };
        let mut scored = candidates
            .into_iter()
            .map(|c| c.map(Some))
            .collect::<Result<Vec<_>>>()?;
        // Best first (a stable sort: the first of equals first), ordering indices rather than
        // moving the candidates.
        let score = |i: usize| scored[i].as_ref().map_or(f64::NEG_INFINITY, |c| c.score);
        let mut order: Vec<usize> = (0..scored.len()).collect();
        order.sort_by(|&a, &b| score(b).total_cmp(&score(a)));
        let mut first = None;
        for candidate in order.into_iter().filter_map(|i| scored[i].take()) {
            let frames = self.robot.link_frames(&candidate.q)?;
            let cl = c.check_at(at, &frames, arm, exact);
            let keeps = cl.feasible(c.clearance_m());
            let answer = candidate.answer(Some(cl));
            if keeps {
                return Ok(answer);
            }
            first.get_or_insert(answer);
        }
        Ok(first.unwrap_or_else(|| RobotAnswer::seed(&self.robot_seed)))
    }
}

/// A configuration a scoring policy considers, with its indices and objective (borrowed from
/// the closed form's solutions: only the one picked is copied).
struct Candidate<'a> {
    q: Cow<'a, [f64]>,
    branch: Option<Branch>,
    indices: Scored,
    score: f64,
}

/// The tool position at a configuration and the velocity and force indices there (what
/// [`Station::indices_at`] computes, kept so that the pose picked is not walked again).
type Scored = (Vector3, (f64, f64));

impl<'a> Candidate<'a> {
    /// A closed-form solution scored under `objective` (borrowing its joint values).
    fn of_branch(s: &'a UrSolution, indices: Scored, objective: Objective) -> Self {
        Self::new(Cow::Borrowed(&s.q[..]), Some(s.branch), indices, objective)
    }

    /// A configuration scored under `objective`.
    fn new(
        q: Cow<'a, [f64]>,
        branch: Option<Branch>,
        indices: Scored,
        objective: Objective,
    ) -> Self {
        let (_, (velocity, force)) = indices;
        Self {
            q,
            branch,
            score: objective.of(velocity, force),
            indices,
        }
    }

    fn answer(self, clearance: Option<crate::collision::Clearance>) -> RobotAnswer {
        RobotAnswer {
            q: self.q.into_owned(),
            branch: self.branch,
            indices: Some(self.indices),
            clearance,
        }
    }
}

impl RobotAnswer {
    /// A closed-form branch's configuration.
    fn on_branch(
        s: &UrSolution,
        indices: Option<Scored>,
        clearance: Option<crate::collision::Clearance>,
    ) -> Self {
        Self {
            q: s.q.to_vec(),
            branch: Some(s.branch),
            indices,
            clearance,
        }
    }

    /// No branch: the seed, which the closure check scores 0.
    fn seed(seed: &[f64]) -> Self {
        Self {
            q: seed.to_vec(),
            branch: None,
            indices: None,
            clearance: None,
        }
    }
}

/// A pose's collision context: the base's share and the patient's arm placed.
type PoseGeometry<'a> = Option<(&'a crate::collision::AtBase, &'a [crate::collision::Placed])>;

/// What the robot's IK policy answered at one pose.
struct RobotAnswer {
    q: Vec<f64>,
    branch: Option<Branch>,
    /// The collision check of `q`, when the policy made it (with the requested exactness).
    clearance: Option<crate::collision::Clearance>,
    /// The tool position and the velocity and force indices, when the policy already computed
    /// them.
    indices: Option<Scored>,
}

/// The robot's target for a hand pose: the hand's position, rotation columns `(−o, −n, −a)`.
pub fn robot_target(hand: &Pose) -> Pose {
    let r = hand.rotation.matrix();
    let (n, o, a) = (r.column(0), r.column(1), r.column(2));
    let m = kinematics::Matrix3::from_columns(&[-o, -n, -a]);
    Pose::from_parts(hand.translation, Rotation3::from_matrix_unchecked(m))
}
