//! Paths through a map: the index along a continuous joint path, its climb over the
//! self-motion, and the force capacity along it.

use super::solver::{START_ITERATIONS, WARM_ITERATIONS};
use super::*;
use crate::station::robot_ik::joint_distance2;
use crate::Result;
use kinematics::{wrap_angle, Chain, Matrix6xX, Pose, Rotation3, Translation3, Vector3};
use serde::Serialize;

/// One sample of a path: its index and configuration.
pub type PathSample = (f64, Vec<f64>);

/// The largest change of any joint between consecutive samples of a continuous path (rad): a
/// larger one is a jump to another branch or another part of the self-motion.
pub const MAX_JOINT_STEP: f64 = std::f64::consts::FRAC_PI_4;

/// How many distinct configurations at a path's first sample [`path_indices`] continues.
pub const PATH_STARTS: usize = 4;

impl PointSolver<'_> {
    /// The next sample's configuration continued from `previous`: the closed-form branch
    /// nearest it, or the numerical IK warm-started from it; `None` when none reaches the
    /// target or the continuation would jump more than [`MAX_JOINT_STEP`] on a joint.
    fn continue_from(&self, target: &Pose, previous: &[f64]) -> Option<Vec<f64>> {
        let q = match &self.closed_form {
            Some(cf) => self
                .branches(cf, target)
                .into_iter()
                .map(|q| (joint_distance2(&q, previous), q))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, q)| q)?,
            None => self.solve_from(target, previous, WARM_ITERATIONS)?,
        };
        let jump = q
            .iter()
            .zip(previous)
            .map(|(a, b)| wrap_angle(a - b).abs())
            .fold(0.0, f64::max);
        (jump <= MAX_JOINT_STEP).then_some(q)
    }

    /// Distinct configurations at `target`, in the point search's order (closed form: the
    /// branches by distance from the default seed; numerical: the default seed, then the spread
    /// starts), at most `limit`, found one at a time as `visit` asks for more: `visit`
    /// returns `true` to stop.
    fn each_first_configuration<F>(&self, target: &Pose, limit: usize, mut visit: F) -> Result<()>
    where
        F: FnMut(Vec<f64>) -> Result<bool>,
    {
        if self.out_of_reach(target) {
            return Ok(());
        }
        if let Some(cf) = &self.closed_form {
            let mut branches = self.branches(cf, target);
            branches.sort_by(|a, b| {
                joint_distance2(a, &self.default_seed)
                    .total_cmp(&joint_distance2(b, &self.default_seed))
            });
            for q in branches.into_iter().take(limit) {
                if visit(q)? {
                    break;
                }
            }
            return Ok(());
        }
        if self.ruled_out(target) {
            return Ok(());
        }
        let mut found: Vec<Vec<f64>> = Vec::new();
        for start in std::iter::once(&self.default_seed).chain(&self.starts) {
            if found.len() == limit {
                break;
            }
            let Some(q) = self.solve_from(target, start, START_ITERATIONS) else {
                continue;
            };
            if found.iter().any(|f| joint_distance2(f, &q) <= 1e-6) {
                continue;
            }
            found.push(q.clone());
            if visit(q)? {
                break;
            }
        }
        Ok(())
    }
}

/// The index and configuration at every sample of a path with a fixed orientation, along a
/// continuous joint path; `None` when no continuous path reaches every sample.
///
/// # Behavior
/// Up to [`PATH_STARTS`] distinct configurations at the first sample (the point search's
/// order) are each continued sample by sample (`PointSolver`'s closed-form branch nearest the
/// previous configuration, or its numerical IK warm-started from it), a continuation failing
/// where a sample is not reached or a joint would move more than [`MAX_JOINT_STEP`] between
/// samples. `Seed`: the first start whose continuation reaches the end. `Maximise`: every
/// start; the continuous path of the largest `m_min` (the smallest index along it), first of
/// equals. A path whose samples lie outside the reach spheres fails before any solve.
pub fn path_indices(
    solver: &PointSolver<'_>,
    rotation: &Rotation3,
    index: &MapIndex,
    points: &[Vector3],
    redundancy: Redundancy,
) -> Result<Option<Vec<PathSample>>> {
    let chain = solver.chain;
    let targets: Vec<Pose> = points
        .iter()
        .map(|p| Pose::from_parts(Translation3::from(*p), *rotation))
        .collect();
    let Some(first) = targets.first() else {
        return Ok(Some(Vec::new()));
    };
    if targets.iter().any(|t| solver.out_of_reach(t)) {
        return Ok(None);
    }
    let mut jac = Matrix6xX::zeros(chain.dof());
    let mut best: Option<(f64, Vec<PathSample>)> = None;
    solver.each_first_configuration(first, PATH_STARTS, |start| {
        let mut path: Vec<PathSample> = Vec::with_capacity(targets.len());
        let mut q = start;
        for (k, t) in targets.iter().enumerate() {
            if k > 0 {
                let Some(next) = solver.continue_from(t, &q) else {
                    return Ok(false);
                };
                q = next;
            }
            path.push((index.value(chain, &q, &mut jac)?, q.clone()));
        }
        let m_min = path.iter().map(|(m, _)| *m).fold(f64::INFINITY, f64::min);
        if best.as_ref().is_none_or(|(b, _)| m_min > *b) {
            best = Some((m_min, path));
        }
        Ok(redundancy == Redundancy::Seed)
    })?;
    Ok(best.map(|(_, path)| path))
}

/// `path` climbed sample by sample over the self-motion by `index` (a redundant arm's
/// `Maximise` along a path): each sample climbed from its own configuration, kept only where it
/// stays within [`MAX_JOINT_STEP`] of the previous sample's (climbed or not) configuration and
/// of the next one's — so the path stays continuous and no sample's index falls.
///
/// # Errors
/// Those of the index and the IK.
pub fn climb_path(
    solver: &PointSolver<'_>,
    rotation: &Rotation3,
    index: &MapIndex,
    points: &[Vector3],
    path: &[PathSample],
) -> Result<Vec<PathSample>> {
    let mut out: Vec<PathSample> = path.to_vec();
    if solver.closed_form.is_some() {
        return Ok(out);
    }
    let mut jac = Matrix6xX::zeros(solver.chain.dof());
    let near = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| wrap_angle(x - y).abs() <= MAX_JOINT_STEP)
    };
    for k in 0..out.len() {
        let target = Pose::from_parts(Translation3::from(points[k]), *rotation);
        let (m, q) = solver.climbed(&target, &out[k].1, index, &mut jac)?;
        let keeps_previous = k == 0 || near(&q, &out[k - 1].1);
        let keeps_next = k + 1 == out.len() || near(&q, &out[k + 1].1);
        if m > out[k].0 && keeps_previous && keeps_next {
            out[k] = (m, q);
        }
    }
    Ok(out)
}

/// The smallest force capacity along the path's tangents (N), for configurations `qs`.
pub fn path_force_capacity(chain: &Chain, qs: &[Vec<f64>], tangents: &[Vector3]) -> Result<f64> {
    if qs.is_empty() || qs.len() != tangents.len() {
        return Err(crate::Error::InvalidInput {
            field: "path".into(),
            reason: format!(
                "{} configurations for {} tangents; one per sample, at least one",
                qs.len(),
                tangents.len()
            ),
        });
    }
    let mut jac = Matrix6xX::zeros(chain.dof());
    let mut worst = f64::INFINITY;
    for (q, t) in qs.iter().zip(tangents) {
        let f = MapIndex::ForceCapacity([t.x, t.y, t.z]).value(chain, q, &mut jac)?;
        worst = worst.min(f);
    }
    Ok(worst)
}

/// The joint torques at one sample of a placed trajectory while the tool pushes the exercise
/// force along the trajectory's tangent, in whichever sense loads the joints more.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampleTorques {
    /// Joint torques (N·m): gravity (robot and payload) plus `J_vᵀ (±F t)`.
    pub tau_nm: Vec<f64>,
    /// `min_i 1 − |τᵢ| / τ_limit,i` ([`kinematics::dynamics::TorqueMargin`]).
    pub margin: f64,
    /// The sense of the force along the tangent there: +1 (with the motion) or −1.
    pub sense: f64,
}

/// [`SampleTorques`] at each sample: configurations `qs`, unit tangents `tangents`, a force of
/// `force_n` newtons along them (both senses; the worse kept), against the chain's datasheet
/// limits (docs/loads.md).
///
/// # Errors
/// [`crate::Error::InvalidInput`] for a chain without inertials or torque limits, a force that
/// is negative or not finite, or mismatched lengths.
pub fn path_torques(
    chain: &Chain,
    qs: &[Vec<f64>],
    tangents: &[Vector3],
    force_n: f64,
) -> Result<Vec<SampleTorques>> {
    let bad = |field: &str, reason: String| crate::Error::InvalidInput {
        field: field.into(),
        reason,
    };
    if !(force_n.is_finite() && (0.0..=crate::loads::MAX_EXERCISE_FORCE_N).contains(&force_n)) {
        return Err(bad(
            "force",
            format!(
                "{force_n} N is not in [0, {}] N",
                crate::loads::MAX_EXERCISE_FORCE_N
            ),
        ));
    }
    if qs.len() != tangents.len() {
        return Err(bad(
            "path",
            format!(
                "{} configurations for {} tangents",
                qs.len(),
                tangents.len()
            ),
        ));
    }
    if chain.inertials().is_none() {
        return Err(bad(
            "force",
            kinematics::Error::MissingInertials {
                robot: chain.name().into(),
            }
            .to_string(),
        ));
    }
    let limits = chain
        .torque_limits()
        .map_err(|e| bad("force", e.to_string()))?;
    let n = chain.dof();
    let mut jac = Matrix6xX::zeros(n);
    let mut held = vec![0.0; n];
    qs.iter()
        .zip(tangents)
        .map(|(q, t)| {
            chain.gravity_torques_into(q, &kinematics::dynamics::GRAVITY, &mut held)?;
            chain.jacobian_into(q, &mut jac)?;
            let mut worst: Option<SampleTorques> = None;
            for sense in [1.0, -1.0] {
                let f = t.normalize() * (sense * force_n);
                let tau: Vec<f64> = (0..n)
                    .map(|i| held[i] + jac.fixed_view::<3, 1>(0, i).dot(&f))
                    .collect();
                let margin = kinematics::dynamics::TorqueMargin::of(&tau, &limits)
                    .map_or(f64::NEG_INFINITY, |m| m.margin);
                if worst.as_ref().is_none_or(|w| margin < w.margin) {
                    worst = Some(SampleTorques {
                        tau_nm: tau,
                        margin,
                        sense,
                    });
                }
            }
            Ok(worst.expect("two senses"))
        })
        .collect()
}
