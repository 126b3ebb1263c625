//! Robot IK at each hand pose, under an explicit branch policy (docs/models.md §5.3).

use super::indices::Scored;
use super::{redundant, HumanPose, IkPolicy, Objective, Station};
use crate::numerics::fminunc::{self, FminuncOptions};
use crate::numerics::toolbox_cost::PoseCost;
use crate::Result;
use kinematics::ik::panda::PandaSolution;
use kinematics::ik::ur::UrSolution;
use kinematics::ik::ur::{Branch, UrSolver};
use kinematics::{wrap_angle, Chain, Matrix6xX, Pose};
use std::borrow::Cow;

/// The seeded solve: `fminunc`-like BFGS on the toolbox cost from `seed`.
pub fn seeded(chain: &Chain, reach: f64, target: &Pose, seed: &[f64]) -> Vec<f64> {
    let cost = PoseCost::new(*target, reach);
    let mut jac = Matrix6xX::zeros(chain.dof());
    let f = |q: &[f64], g: &mut [f64]| {
        cost.value_and_gradient(chain, q, &mut jac, g)
            .unwrap_or(f64::INFINITY)
    };
    fminunc::minimise(f, seed, &FminuncOptions::default()).x
}

/// The closed-form branch whose solution is nearest `q` (wrapped joint distance), if within
/// `tol` radians on every joint.
pub fn label(solver: &UrSolver, target: &Pose, q: &[f64], tol: f64) -> Option<Branch> {
    solver
        .solve(target)
        .solutions
        .iter()
        .map(|s| {
            (
                s,
                s.q.iter()
                    .zip(q)
                    .fold(0.0f64, |m, (a, b)| m.max(wrap_angle(a - b).abs())),
            )
        })
        .filter(|(_, d)| *d <= tol)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(s, _)| s.branch)
}

/// Squared wrapped joint distance.
pub fn joint_distance2(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| wrap_angle(x - y).powi(2))
        .sum()
}

/// The robot IK policies at a pose, run for a station: the seeded solve, the closed form's
/// branches scored, or a redundant arm's self-motion searched; then the pick among the
/// candidates (the best that keeps the clearance margin, when collisions are checked).
impl Station {
    /// Robot configuration at one (base-relative) target, its branch when the policy knows it,
    /// and its indices when the policy computed them.
    pub(super) fn robot_ik(&self, at: &PoseQuery<'_>, jac: &mut Matrix6xX) -> Result<RobotAnswer> {
        let (target, hp) = (at.target, at.hp);
        let seed = &self.robot_seed;
        let policy = self.options.ik_policy;
        if policy == IkPolicy::Seeded {
            let q = if self.robot.dof() == 6 {
                seeded(&self.robot, self.robot_reach, target, seed)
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
            return self.best_numerical(at, jac);
        };
        let sols = solver.solve(target).solutions;
        if policy == IkPolicy::Nearest {
            return Ok(sols
                .iter()
                .map(|s| (joint_distance2(&s.q, seed), s))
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
        self.pick(candidates, at)
    }

    /// The `best` policy on an arm without a UR closed form: the self-motion of the arm
    /// searched whole. A Panda-like arm ([`kinematics::ik::panda`]) has every branch of its
    /// closed form swept over the last joint ([`crate::numerics::self_motion::sweep`]) and the
    /// best polished ([`crate::numerics::self_motion::refine_swept`]). For another 7-joint arm
    /// every distinct solution from the seed and the spread starts
    /// ([`redundant::solutions`]) that lies on no curve traced yet has its self-motion curve
    /// traced ([`crate::numerics::self_motion::trace`]), every configuration on it scored; the
    /// best is climbed ([`crate::numerics::self_motion::climb`]) to polish it, then
    /// [`Station::pick`] chooses (the best that keeps the clearance margin, when checked).
    /// Arms of 6 joints score their solutions; arms of 8 or more climb from them.
    fn best_numerical(&self, at: &PoseQuery<'_>, jac: &mut Matrix6xX) -> Result<RobotAnswer> {
        let (target, hp) = (at.target, at.hp);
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
        if let Some(panda) = &self.panda {
            // Every branch over the last joint's range, then the best polished between its
            // neighbouring samples. A solution whose tool misses the target (the closed
            // form's check, from the Jacobian's own walk) scores −∞ and is no candidate.
            let mut swept_score = |s: &PandaSolution, keep: bool, scored: &mut Vec<_>| {
                let Some(at) = self.indices_at_solution(hp, target, s, &mut tjac)? else {
                    return Ok(f64::NEG_INFINITY);
                };
                let candidate = Candidate::new(Cow::Owned(s.q.to_vec()), None, at, objective);
                let m = candidate.score;
                if keep {
                    scored.push(candidate);
                }
                Ok(m)
            };
            // Only the best counts unless a check may reject it.
            let prune = (self.collisions.is_none() && self.torques.is_none())
                .then_some(self_motion::SWEEP_PRUNE);
            let swept =
                self_motion::sweep(panda, target, prune, |s| swept_score(s, true, &mut scored))?;
            let top = swept
                .iter()
                .copied()
                .filter(|(_, m)| *m > f64::NEG_INFINITY)
                .reduce(|a, b| if b.1 > a.1 { b } else { a });
            if let Some(top) = top {
                let mut none = Vec::new();
                let (s, m) = self_motion::refine_swept(panda, target, top, |s| {
                    swept_score(s, false, &mut none)
                })?;
                if m > top.1 {
                    swept_score(&s, true, &mut scored)?;
                }
            }
            return self.pick(scored.into_iter().map(Ok), at);
        }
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
        self.pick(scored.into_iter().map(Ok), at)
    }

    /// The best candidate (the first of equals, in the given order); with a check in force
    /// (collisions, torques), the best that passes every check, else the best of all (which
    /// the checks then score 0); the seed when there is none. Without a check one scan finds
    /// it; with one, the candidates are checked from the best down.
    fn pick<'c>(
        &self,
        candidates: impl IntoIterator<Item = Result<Candidate<'c>>>,
        pose: &PoseQuery<'_>,
    ) -> Result<RobotAnswer> {
        let exact = pose.exact;
        let collisions = match (&self.collisions, pose.geometry) {
            (Some(c), Some(g)) => Some((c, g)),
            _ => None,
        };
        if collisions.is_none() && self.torques.is_none() {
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
        }
        let mut scored = candidates
            .into_iter()
            .map(|c| c.map(Some))
            .collect::<Result<Vec<_>>>()?;
        // Best first (a stable sort: the first of equals first), ordering indices rather than
        // moving the candidates.
        let score = |i: usize| scored[i].as_ref().map_or(f64::NEG_INFINITY, |c| c.score);
        let mut order: Vec<usize> = (0..scored.len()).collect();
        order.sort_by(|&a, &b| score(b).total_cmp(&score(a)));
        let mut jac = Matrix6xX::zeros(if self.torques.is_some() {
            self.robot.dof()
        } else {
            0
        });
        let mut first = None;
        for candidate in order.into_iter().filter_map(|i| scored[i].take()) {
            let (clearance, keeps) = match collisions {
                Some((c, (at, arm))) => {
                    let frames = self.robot.link_frames(&candidate.q)?;
                    let cl = c.check_at(at, &frames, arm, exact);
                    let keeps = cl.feasible(c.clearance_m());
                    (Some(cl), keeps)
                }
                None => (None, true),
            };
            let within = match &self.torques {
                Some(t) if keeps => t.verdict(pose.index, &candidate.q, &mut jac)?.within_limits,
                _ => true,
            };
            let answer = candidate.answer(clearance);
            if keeps && within {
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

/// What the IK policies are asked at one hand pose: its index, the robot's (base-relative)
/// target, the patient there, the pose's collision context, and whether clearances are
/// measured exactly.
pub(super) struct PoseQuery<'a> {
    /// The hand pose's index (cloud order).
    pub(super) index: usize,
    pub(super) target: &'a Pose,
    pub(super) hp: &'a HumanPose,
    pub(super) geometry: PoseGeometry<'a>,
    pub(super) exact: bool,
}

/// A pose's collision context: the base's share and the patient's arm placed.
pub(super) type PoseGeometry<'a> =
    Option<(&'a crate::collision::AtBase, &'a [crate::collision::Placed])>;

/// What the robot's IK policy answered at one pose.
pub(super) struct RobotAnswer {
    pub(super) q: Vec<f64>,
    pub(super) branch: Option<Branch>,
    /// The collision check of `q`, when the policy made it (with the requested exactness).
    pub(super) clearance: Option<crate::collision::Clearance>,
    /// The tool position and the velocity and force indices, when the policy already computed
    /// them.
    pub(super) indices: Option<Scored>,
}
