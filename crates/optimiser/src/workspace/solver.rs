//! IK for fixed-orientation targets: the search at one point, whatever the box around it,
//! and the climb over a redundant arm's self-motion.

use super::*;
use crate::station::robot_ik::joint_distance2;
use crate::Result;
use kinematics::ik::{self, ur::UrSolver, IkOptions};
use kinematics::{Chain, Matrix6xX, Pose, Vector3};

/// An IK solver for fixed-orientation targets: closed form where the robot has one, otherwise
/// the bounded numerical solver — by a search that depends on the point alone
/// ([`PointSolver::solve_point`], for maps), or continued from sample to sample along a path
/// ([`path_indices`]).
pub struct PointSolver<'a> {
    pub(super) chain: &'a Chain,
    pub(super) closed_form: Option<UrSolver>,
    /// The closed form of a Panda-like arm, for `Maximise` (every branch swept).
    pub(super) panda: Option<kinematics::ik::panda::PandaSolver>,
    /// Spheres `(centre, radius)` outside which the tool cannot be (see [`Chain::reach_spheres`]).
    pub(super) spheres: Vec<(Vector3, f64)>,
    /// Spheres outside which the last joint's origin cannot be ([`Chain::last_joint_spheres`]).
    pub(super) wrist_spheres: Vec<(Vector3, f64)>,
    pub(super) options: IkOptions,
    pub(super) default_seed: Vec<f64>,
    /// The point search's starts after the default seed ([`MAP_STARTS`] of them).
    pub(super) starts: Vec<Vec<f64>>,
    /// Obstacles a configuration must clear, when given, with their share that does not
    /// depend on the configuration (the base stays at the origin), measured once.
    pub(super) obstacles: Option<(&'a crate::collision::Collisions, crate::collision::AtBase)>,
}

/// Starts of a point's search besides the default seed ([`PointSolver::solve_point`]):
/// Halton configurations spread over the joint ranges ([`kinematics::ik::spread_starts`]).
pub const MAP_STARTS: usize = 24;

/// Iterations of one start of the point search, and of a warm start.
pub(super) const START_ITERATIONS: usize = 60;
pub(super) const WARM_ITERATIONS: usize = 25;
/// A start whose error falls by less than 1 % over this many iterations is given up.
const STALL_WINDOW: usize = 3;

impl<'a> PointSolver<'a> {
    /// Prepares a solver for `chain`.
    pub fn new(chain: &'a Chain) -> Self {
        let closed_form = UrSolver::new(chain).ok();
        Self {
            chain,
            starts: if closed_form.is_some() {
                Vec::new()
            } else {
                kinematics::ik::spread_starts(chain, MAP_STARTS)
            },
            closed_form,
            panda: kinematics::ik::panda::PandaSolver::new(chain).ok(),
            spheres: chain.reach_spheres(),
            wrist_spheres: chain.last_joint_spheres(),
            options: IkOptions::default().with_tolerances(1e-6, 1e-6),
            default_seed: kinematics::ik::mid_range(chain),
            obstacles: None,
        }
    }

    /// With obstacles: a configuration that comes closer to them than their margin (or
    /// overlaps the robot itself) does not count as reaching the point; the closed form
    /// then takes the nearest branch that clears them.
    pub fn with_obstacles(mut self, obstacles: &'a crate::collision::Collisions) -> Self {
        let at = obstacles.at_base(&kinematics::Translation3::identity(), self.chain.base());
        self.obstacles = Some((obstacles, at));
        self
    }

    /// Whether `q` clears the obstacles (always, without any): the robot alone, so no
    /// patient arm.
    pub(super) fn clear(&self, q: &[f64]) -> bool {
        match (&self.obstacles, self.chain.link_frames(q)) {
            (None, _) => true,
            (Some((o, at)), Ok(frames)) => o
                .check_at(at, &frames, &[], false)
                .feasible(o.clearance_m()),
            (Some(_), Err(_)) => false,
        }
    }

    /// The seed used when there is no warm start.
    pub fn default_seed(&self) -> &[f64] {
        &self.default_seed
    }

    /// Whether the closed form of a Panda-like arm finds no configuration at all at `target`
    /// ([`kinematics::ik::panda::PandaSolver::reachable`]): the numerical starts are then not
    /// tried. Always `false` for other arms.
    pub(super) fn ruled_out(&self, target: &Pose) -> bool {
        self.panda.as_ref().is_some_and(|p| !p.reachable(target))
    }

    /// Whether no configuration can reach the pose: its position outside the reach spheres,
    /// or its last joint's origin outside theirs.
    pub(super) fn out_of_reach(&self, target: &Pose) -> bool {
        let p = target.translation.vector;
        let w = self.chain.last_joint_origin(target);
        self.spheres.iter().any(|(c, r)| (p - c).norm() > *r)
            || self.wrist_spheres.iter().any(|(c, r)| (w - c).norm() > *r)
    }

    /// The closed-form branches within the limits that clear the obstacles.
    pub(super) fn branches(&self, cf: &UrSolver, target: &Pose) -> Vec<Vec<f64>> {
        cf.solve(target)
            .solutions
            .iter()
            .filter(|s| self.chain.within_limits(&s.q, 1e-9))
            .filter(|s| self.clear(&s.q))
            .map(|s| s.q.to_vec())
            .collect()
    }

    /// A converged, clear solution of the numerical IK from `start` with `iterations`.
    pub(super) fn solve_from(
        &self,
        target: &Pose,
        start: &[f64],
        iterations: usize,
    ) -> Option<Vec<f64>> {
        let quick = self
            .options
            .with_max_iterations(iterations)
            .with_restarts(0)
            .with_stall_window(STALL_WINDOW);
        let s = ik::solve(self.chain, target, start, &quick).ok()?;
        (s.converged && self.clear(&s.q)).then_some(s.q)
    }

    /// The point's own search, which depends on the target alone (never on neighbours):
    /// returns the configuration and its index, `None` when nothing reaches it.
    ///
    /// # Behavior
    /// Closed form: every branch within the limits that clears the obstacles; `Seed` takes the
    /// branch nearest the default seed, `Maximise` the branch of the largest index. Numerical:
    /// the IK (1e-6 m and rad, 60 iterations) from the default seed, then from each of the
    /// [`MAP_STARTS`] spread starts in their fixed order; `Seed` takes the first solution,
    /// `Maximise` tries every start and climbs the index over the self-motion
    /// ([`crate::numerics::self_motion::climb`], obstacles cleared) from the best solution —
    /// except on a Panda-like arm ([`kinematics::ik::panda`]), where `Maximise` sweeps every
    /// branch of the closed form over the last joint's range: the global best of the point's
    /// self-motion, to within the sweep's sampling.
    ///
    /// # Errors
    /// Those of the index and of the climb (not expected for a well-formed chain).
    pub fn solve_point(
        &self,
        target: &Pose,
        redundancy: Redundancy,
        index: &MapIndex,
        jac: &mut Matrix6xX,
    ) -> Result<Option<(f64, Vec<f64>)>> {
        if self.out_of_reach(target) {
            return Ok(None);
        }
        if let (Some(panda), Redundancy::Maximise) = (&self.panda, redundancy) {
            return self.swept(panda, target, index, jac);
        }
        let found: Vec<Vec<f64>> = match &self.closed_form {
            Some(cf) => {
                let mut branches = self.branches(cf, target);
                if redundancy == Redundancy::Seed {
                    branches.sort_by(|a, b| {
                        joint_distance2(a, &self.default_seed)
                            .total_cmp(&joint_distance2(b, &self.default_seed))
                    });
                    branches.truncate(1);
                }
                branches
            }
            None if self.ruled_out(target) => Vec::new(),
            None => {
                let mut found = Vec::new();
                for start in std::iter::once(&self.default_seed).chain(&self.starts) {
                    if let Some(q) = self.solve_from(target, start, START_ITERATIONS) {
                        found.push(q);
                        if redundancy == Redundancy::Seed {
                            break;
                        }
                    }
                }
                found
            }
        };
        let mut best: Option<(f64, Vec<f64>)> = None;
        for q in found {
            let m = index.value(self.chain, &q, jac)?;
            if best.as_ref().is_none_or(|(b, _)| m > *b) {
                best = Some((m, q));
            }
        }
        match best {
            Some((_, q)) if redundancy == Redundancy::Maximise && self.closed_form.is_none() => {
                self.climbed(target, &q, index, jac).map(Some)
            }
            other => Ok(other),
        }
    }

    /// `Maximise` on a Panda-like arm: the best of every branch of its closed form over the
    /// last joint's range ([`crate::numerics::self_motion::sweep`]), obstacles cleared,
    /// polished ([`crate::numerics::self_motion::refine_swept`]); with its index.
    fn swept(
        &self,
        panda: &kinematics::ik::panda::PandaSolver,
        target: &Pose,
        index: &MapIndex,
        jac: &mut Matrix6xX,
    ) -> Result<Option<(f64, Vec<f64>)>> {
        use crate::numerics::self_motion;
        let mut probe = Matrix6xX::zeros(self.chain.dof());
        let mut value = |s: &kinematics::ik::panda::PandaSolution| {
            if !panda.reaches(&s.q, target) || (self.obstacles.is_some() && !self.clear(&s.q)) {
                return Ok(f64::NEG_INFINITY);
            }
            index.value(self.chain, &s.q, &mut probe)
        };
        let swept = self_motion::sweep(panda, target, Some(self_motion::SWEEP_PRUNE), &mut value)?;
        let top = swept
            .into_iter()
            .filter(|(_, m)| *m > f64::NEG_INFINITY)
            .reduce(|a, b| if b.1 > a.1 { b } else { a });
        let Some(top) = top else { return Ok(None) };
        let (s, _) = self_motion::refine_swept(panda, target, top, &mut value)?;
        Ok(Some((index.value(self.chain, &s.q, jac)?, s.q.to_vec())))
    }

    /// `q` climbed over the self-motion by `index`, obstacles cleared; with its index.
    pub(super) fn climbed(
        &self,
        target: &Pose,
        q: &[f64],
        index: &MapIndex,
        jac: &mut Matrix6xX,
    ) -> Result<(f64, Vec<f64>)> {
        let mut probe = Matrix6xX::zeros(self.chain.dof());
        let q = crate::numerics::self_motion::climb(self.chain, target, q, |q| {
            if self.obstacles.is_some() && !self.clear(q) {
                return Ok(f64::NEG_INFINITY);
            }
            index.value(self.chain, q, &mut probe)
        })?;
        Ok((index.value(self.chain, &q, jac)?, q))
    }
}

/// Climbs `index` over the self-motion from `q`, holding the pose `target` and the joint
/// limits ([`crate::numerics::self_motion::climb`]); never returns a configuration with a lower
/// index than `q`. For a non-redundant arm `q` comes back unchanged.
pub fn maximise(chain: &Chain, target: &Pose, q: &[f64], index: &MapIndex) -> Result<Vec<f64>> {
    let mut jac = Matrix6xX::zeros(chain.dof());
    crate::numerics::self_motion::climb(chain, target, q, |q| index.value(chain, q, &mut jac))
}
