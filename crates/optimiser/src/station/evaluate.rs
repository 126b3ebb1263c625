//! A station's evaluation at a base: every hand pose's robot IK under the policy, the
//! closure, the collision check, both alignment indices, `I_av`.

use super::robot_ik::{self, PoseGeometry, PoseQuery, RobotAnswer};
use super::{CellClearance, Evaluation, HumanPose, IkPolicy, PoseScore, Scores, Station};
use crate::{Error, Result};
use kinematics::{Matrix6xX, Translation3, Vector3};

impl Station {
    /// `I_av` of both kinds for a base position.
    ///
    /// # Performance
    /// 18 robot IK solves, 18 Jacobians and 18 eigen-decompositions (`cargo bench -p
    /// optimiser --bench station`; docs/performance.md).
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
        let checked = self.collisions.is_some() || self.torques.is_some();
        let clearance = checked.then(|| CellClearance {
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
    pub(super) fn pose_geometry<'s>(
        &'s self,
        at: &'s Option<crate::collision::AtBase>,
        k: usize,
    ) -> Option<(&'s crate::collision::AtBase, &'s [crate::collision::Placed])> {
        at.as_ref().map(|a| (a, self.arm_placed[k].as_slice()))
    }

    pub(super) fn evaluate_inner(
        &self,
        base: &Vector3,
        label: bool,
        exact: bool,
    ) -> Result<Evaluation> {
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
        // The 18 poses are independent. The seeded solves (microseconds each) run in parallel,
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
                        self.pose_score(k, hp, &shift, geometry, label, exact, jac)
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
                poses.push(self.pose_score(k, hp, &shift, geometry, label, exact, &mut jac)?);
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

    /// The robot's result at hand pose `k` (`hp`), for the base at `-shift` (`jac`: a 6 × dof
    /// buffer).
    #[allow(clippy::too_many_arguments)] // the evaluation's context, passed down as it is
    pub(super) fn pose_score(
        &self,
        k: usize,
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
                feasible: None,
                clearance: None,
                torque: None,
            });
        }
        let RobotAnswer {
            q,
            branch,
            indices,
            clearance: checked,
        } = self.robot_ik(
            &PoseQuery {
                index: k,
                target: &target,
                hp,
                geometry,
                exact,
            },
            jac,
        )?;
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
        let torque = match &self.torques {
            Some(t) if closed => Some(t.verdict(k, &q, jac)?),
            _ => None,
        };
        // Only what was checked has a verdict: a pose that does not close, or a station
        // without any check, has none; with both checks, the pose must pass both.
        let keeps_clearance = match (&clearance, &self.collisions) {
            (Some(cl), Some(c)) => Some(cl.feasible(c.clearance_m())),
            _ => None,
        };
        let within_torques = torque.as_ref().map(|t| t.within_limits);
        let feasible = match (keeps_clearance, within_torques) {
            (None, None) => None,
            (a, b) => Some(a.unwrap_or(true) && b.unwrap_or(true)),
        };
        let (velocity, force) = if closed && feasible != Some(false) {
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
            torque,
        })
    }
}
