//! The self-motion of a redundant arm: climbing a score while the tool holds its pose.

use crate::Result;
use kinematics::ik::panda::{BranchSolution, PandaBranch, PandaSolution, PandaSolver};
use kinematics::ik::{self, IkOptions};
use kinematics::nalgebra::{DMatrix, DVector};
use kinematics::{Chain, Matrix6xX, Pose};

/// Most ascent steps of one [`climb`].
pub const CLIMB_STEPS: usize = 40;

/// Climbs `score` over the self-motion of `chain` from `q`, holding the tool at `target` and
/// the joints within their limits; never returns a configuration that scores lower than `q`.
///
/// # Behavior
/// Projected gradient ascent (Liégeois 1977): the score's gradient by central differences
/// (step 1e-6 rad), projected by `I − J⁺J` onto the null space of the 6 × n Jacobian, a step
/// of at most 0.1 rad, then the pose restored by the numerical IK from the moved
/// configuration; a step is kept only when the pose holds (1e-7 m and rad) and the score
/// rises, else it is halved (six times at most). Stops after [`CLIMB_STEPS`] steps or when no
/// step helps. A chain with six joints or fewer has no self-motion: `q` comes back unchanged.
///
/// # Errors
/// Those of `score` and of the IK (a configuration of the wrong length).
///
/// # Examples
/// ```
/// use optimiser::numerics::self_motion::climb;
/// let panda = kinematics::preset::load("panda").unwrap();
/// let q = vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// let target = panda.fk(&q).unwrap();
/// // Swing the elbow towards q3 = 0.5 while the flange stays.
/// let up = climb(&panda, &target, &q, |q| Ok(-(q[2] - 0.5).powi(2))).unwrap();
/// assert!(up[2] > 0.1);
/// let reached = panda.fk(&up).unwrap();
/// assert!((reached.translation.vector - target.translation.vector).norm() < 1e-6);
/// ```
pub fn climb<F>(chain: &Chain, target: &Pose, q: &[f64], mut score: F) -> Result<Vec<f64>>
where
    F: FnMut(&[f64]) -> Result<f64>,
{
    let n = chain.dof();
    if n <= 6 {
        chain.check_q(q)?;
        return Ok(q.to_vec());
    }
    let mut jac = Matrix6xX::zeros(n);
    let mut best = q.to_vec();
    let mut s_best = score(&best)?;
    let opts = IkOptions::default()
        .with_tolerances(1e-7, 1e-7)
        .with_max_iterations(30)
        .with_restarts(0);
    let mut probe = best.clone();
    for _ in 0..CLIMB_STEPS {
        let mut grad = vec![0.0; n];
        let h = 1e-6;
        for i in 0..n {
            probe.copy_from_slice(&best);
            probe[i] += h;
            let up = score(&probe)?;
            probe[i] -= 2.0 * h;
            grad[i] = (up - score(&probe)?) / (2.0 * h);
        }
        chain.jacobian_into(&best, &mut jac)?;
        let j = DMatrix::from_column_slice(6, n, jac.as_slice());
        let jjt = &j * j.transpose() + DMatrix::identity(6, 6) * 1e-9;
        let Some(inv) = jjt.try_inverse() else { break };
        let g = DVector::from_vec(grad);
        let step = &g - j.transpose() * (inv * (&j * &g));
        let norm = step.norm();
        if norm < 1e-12 {
            break;
        }
        let mut alpha = 0.1 / norm.max(1.0);
        let mut improved = false;
        for _ in 0..6 {
            let mut trial: Vec<f64> = best
                .iter()
                .zip(step.iter())
                .map(|(v, s)| v + alpha * s)
                .collect();
            chain.clamp_to_limits(&mut trial);
            let s = ik::solve(chain, target, &trial, &opts)?;
            if s.converged {
                let m = score(&s.q)?;
                if m > s_best + 1e-12 {
                    best = s.q;
                    s_best = m;
                    improved = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !improved {
            break;
        }
    }
    Ok(best)
}

/// Joint-space length of one step along the self-motion in [`trace`] (rad).
pub const TRACE_STEP: f64 = 0.05;
/// Most steps of one [`trace`] in each direction.
pub const TRACE_MAX_STEPS: usize = 600;

/// One self-motion curve traced by [`trace`].
#[derive(Debug, Clone, PartialEq)]
pub struct Traced {
    /// The configurations visited, in the order traced (the start first).
    pub points: Vec<Vec<f64>>,
    /// The best score met and where (an entry of `points`).
    pub best: (f64, Vec<f64>),
    /// Whether the curve closed on itself (else it ended at joint limits or a singularity).
    pub closed: bool,
}

/// Traces the self-motion of a 7-joint arm through `q` (which must hold `target`): the curve
/// of configurations with the same tool pose, within the joint limits, scored by `score` at
/// every step.
///
/// # Behavior
/// A 6 × 7 Jacobian of full rank has a one-dimensional null space, spanned by its generalised
/// cross product `n_i = (−1)^i det(J without column i)`, which turns continuously along the
/// curve (so the walk never reverses). From `q` the walk steps [`TRACE_STEP`] along `n`, puts
/// the tool back on `target` with the numerical IK (1e-9 m and rad), and goes on until the
/// curve closes (back within 1.5 steps of `q`), a step would leave the joint limits, the IK
/// cannot restore the pose, or the Jacobian loses rank; then the same from `q` along `−n`
/// (unless closed). At most [`TRACE_MAX_STEPS`] steps each way. The whole curve is visited, so
/// its best score is found to within the step; [`climb`] from it polishes the last digits.
///
/// # Errors
/// Those of `score` and of the IK; [`crate::Error::InvalidInput`] for a chain without exactly
/// seven joints.
pub fn trace<F>(chain: &Chain, target: &Pose, q: &[f64], mut score: F) -> Result<Traced>
where
    F: FnMut(&[f64]) -> Result<f64>,
{
    if chain.dof() != 7 {
        return Err(crate::Error::InvalidInput {
            field: "chain".into(),
            reason: format!(
                "a self-motion curve needs 7 joints, '{}' has {}",
                chain.name(),
                chain.dof()
            ),
        });
    }
    let opts = IkOptions::default()
        .with_tolerances(1e-9, 1e-9)
        .with_max_iterations(20)
        .with_restarts(0);
    let mut jac = Matrix6xX::zeros(7);
    let s0 = score(q)?;
    let mut out = Traced {
        points: vec![q.to_vec()],
        best: (s0, q.to_vec()),
        closed: false,
    };
    for direction in [1.0, -1.0] {
        let mut at = q.to_vec();
        let mut previous: Option<DVector<f64>> = None;
        for step in 0..TRACE_MAX_STEPS {
            chain.jacobian_into(&at, &mut jac)?;
            let Some(mut n) = null_direction(&jac) else {
                break;
            };
            // Keep the orientation of the walk: the null vector's sign is only defined up to
            // the sign of the minors, which can flip only through a singularity.
            match &previous {
                Some(p) if p.dot(&n) < 0.0 => n = -n,
                None => n *= direction,
                _ => {}
            }
            let trial: Vec<f64> = at
                .iter()
                .zip(n.iter())
                .map(|(v, d)| v + TRACE_STEP * d)
                .collect();
            if !chain.within_limits(&trial, 0.0) {
                break;
            }
            let s = ik::solve(chain, target, &trial, &opts)?;
            if !s.converged {
                break;
            }
            let moved = distance(&s.q, &at);
            if moved < 0.2 * TRACE_STEP {
                break;
            }
            previous = Some(n);
            at = s.q;
            let m = score(&at)?;
            if m > out.best.0 {
                out.best = (m, at.clone());
            }
            out.points.push(at.clone());
            if step >= 3 && distance(&at, q) < 1.5 * TRACE_STEP {
                out.closed = true;
                break;
            }
        }
        if out.closed {
            break;
        }
    }
    Ok(out)
}

/// Sampling step of the last joint in [`sweep`] (rad).
pub const SWEEP_STEP: f64 = 0.2;

/// Every closed-form solution of a Panda-like arm at `target` over the last joint's whole
/// range, each scored by `score`: the self-motion searched globally (every branch, every
/// curve), to within the sampling.
///
/// # Behavior
/// 1. The range of the last joint is cut into equal steps of at most [`SWEEP_STEP`]; at each
///    sample [`PandaSolver::branches`] gives every branch's solution (up to 8).
/// 2. Where a branch ends between two samples, the self-motion curve folds back in q7 (it goes
///    on as another branch): the fold's last q7 is found by bisection to [`FOLD_TOLERANCE`]
///    and sampled.
/// 3. Every step in which a branch moves more than [`SWEEP_GAP`] in joint space (against the
///    nearer of its own and its shoulder partner's next solution: the two swap labels at
///    θ2 = 0) is halved, at most [`SWEEP_MAX_DEPTH`] times.
/// 4. Each solution inside the joint limits is scored; where a branch crosses a joint limit
///    between samples, its last configuration inside (regula falsi on the distance to the
///    limit) is scored too.
///
/// With `prune = Some(fraction)` ([`SWEEP_PRUNE`]), steps 3 and 4 skip a stretch of a branch
/// whose samples all score more than `fraction × |best|` below the best score met so far
/// (the regular samples and folds are scored first): use it when only the best matters;
/// `None` when every candidate does (a station with collision or torque checks picks the
/// best that passes them).
///
/// The solutions are not checked by forward kinematics here: `score` must reject (score
/// −∞) one whose tool misses `target` — a score that evaluates the Jacobian from the
/// solution's sines and cosines ([`kinematics::Chain::jacobian_from_sincos_into`]) gets the
/// tool pose with it; [`PandaSolver::reaches`] otherwise. The list comes back in sweep order.
///
/// [`refine_swept`] then polishes the best between its neighbouring samples.
///
/// # Errors
/// Those of `score`.
///
/// # Examples
/// ```
/// use kinematics::ik::panda::PandaSolver;
/// use optimiser::numerics::self_motion::sweep;
/// let panda = kinematics::preset::load("panda").unwrap();
/// let solver = PandaSolver::new(&panda).unwrap();
/// let target = panda.fk(&[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]).unwrap();
/// // The largest elbow angle q4 the arm can hold this flange pose with.
/// let all = sweep(&solver, &target, None, |s| {
///     Ok(if solver.reaches(&s.q, &target) { s.q[3] } else { f64::NEG_INFINITY })
/// })
/// .unwrap();
/// let (best, _) = all.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
/// assert!(best.q[3] > -2.356);
/// ```
pub fn sweep<F>(
    solver: &PandaSolver,
    target: &Pose,
    prune: Option<f64>,
    score: F,
) -> Result<Vec<(PandaSolution, f64)>>
where
    F: FnMut(&PandaSolution) -> Result<f64>,
{
    let (lo, hi) = solver.last_joint_range();
    let steps = ((hi - lo) / SWEEP_STEP).ceil().max(1.0) as usize;
    let mut sweep = Sweep {
        solver,
        target,
        score,
        out: Vec::new(),
        best: f64::NEG_INFINITY,
        prune,
    };
    let mut regular: Vec<Sample> = (0..=steps)
        .map(|k| {
            sweep.at(if k == steps {
                hi
            } else {
                lo + (hi - lo) * k as f64 / steps as f64
            })
        })
        .collect();
    // Where a branch ends between two samples the self-motion curve folds back in q7 (and
    // goes on as another branch): the fold's last q7, by bisection, is one more sample.
    let mut folds: Vec<(Sample, Sample)> = Vec::new();
    for pair in regular.windows(2) {
        let [a, b] = pair else { continue };
        let first_fold = folds.len();
        for k in 0..8 {
            if a.branches[k].is_some() == b.branches[k].is_some() {
                continue;
            }
            // Branches end in pairs (the two roots of one step meet): one search each.
            let flips_at =
                |(x, y): &(Sample, Sample)| x.branches[k].is_some() != y.branches[k].is_some();
            if folds[first_fold..].iter().any(flips_at) {
                continue;
            }
            let (mut has, mut hasnt) = if a.branches[k].is_some() {
                (a.q7, b.q7)
            } else {
                (b.q7, a.q7)
            };
            while (has - hasnt).abs() > FOLD_TOLERANCE {
                let mid = 0.5 * (has + hasnt);
                if solver.branch(target, mid, k as PandaBranch).is_some() {
                    has = mid;
                } else {
                    hasnt = mid;
                }
            }
            folds.push((sweep.at(has), sweep.at(hasnt)));
        }
    }
    regular.extend(folds.into_iter().map(|(has, _)| has));
    regular.sort_by(|a, b| a.q7.total_cmp(&b.q7));
    regular.dedup_by(|a, b| a.q7 == b.q7);
    for sample in &mut regular {
        sweep.score_sample(sample)?;
    }
    // Then every gap a branch jumps by more than SWEEP_GAP in joint space is halved (near a
    // fold or a singularity the other joints move much faster than q7), at most
    // SWEEP_MAX_DEPTH times.
    let mut samples = Vec::with_capacity(regular.len() * 2);
    for pair in regular.windows(2) {
        let [a, b] = pair else { continue };
        samples.push(*a);
        sweep.fill_gaps(a, b, SWEEP_MAX_DEPTH, &mut samples)?;
    }
    samples.extend(regular.last().copied());
    // A joint limit crossed between two samples: the branch's last feasible configuration
    // there.
    for pair in samples.windows(2) {
        let [a, b] = pair else { continue };
        for k in 0..8 {
            let (Some(x), Some(y)) = (&a.branches[k], &b.branches[k]) else {
                continue;
            };
            if (x.margin >= 0.0) == (y.margin >= 0.0) || !sweep.worth(a.scores[k].max(b.scores[k]))
            {
                continue;
            }
            if let Some(edge) = limit_edge(solver, target, k, x, y) {
                let m = (sweep.score)(&edge)?;
                sweep.best = sweep.best.max(m);
                sweep.out.push((edge, m));
            }
        }
    }
    Ok(sweep.out)
}

/// The pruning fraction of [`sweep`] where only the best counts: a stretch of a branch whose
/// samples score more than this fraction of the best below it is not refined.
pub const SWEEP_PRUNE: f64 = 0.3;

/// How closely [`sweep`] locates a fold of the self-motion along the last joint (rad).
pub const FOLD_TOLERANCE: f64 = 1e-3;

/// The largest joint-space step (rad, Euclidean) between consecutive samples of one
/// branch in [`sweep`] (where [`SWEEP_MAX_DEPTH`] halvings reach it).
pub const SWEEP_GAP: f64 = 0.2;
/// Most halvings of one [`SWEEP_STEP`] in [`sweep`].
pub const SWEEP_MAX_DEPTH: usize = 6;

/// Every branch's solution at one value of the last joint, and its score once scored
/// (−∞ where there is none inside the limits).
#[derive(Debug, Clone, Copy)]
struct Sample {
    q7: f64,
    branches: [Option<BranchSolution>; 8],
    scores: [f64; 8],
}

/// One [`sweep`] under way: the solutions scored so far and the best score among them.
struct Sweep<'a, F> {
    solver: &'a PandaSolver,
    target: &'a Pose,
    score: F,
    out: Vec<(PandaSolution, f64)>,
    best: f64,
    prune: Option<f64>,
}

impl<F: FnMut(&PandaSolution) -> Result<f64>> Sweep<'_, F> {
    /// Every branch at `q7`, not scored yet.
    fn at(&self, q7: f64) -> Sample {
        let mut branches = [None; 8];
        self.solver.branches(self.target, q7, &mut branches);
        Sample {
            q7,
            branches,
            scores: [f64::NEG_INFINITY; 8],
        }
    }

    /// Scores every branch of `sample` inside the limits.
    fn score_sample(&mut self, sample: &mut Sample) -> Result<()> {
        for (b, s) in sample.branches.iter().enumerate() {
            let Some(s) = s.filter(|s| s.margin >= 0.0) else {
                continue;
            };
            let m = (self.score)(&s.solution)?;
            sample.scores[b] = m;
            self.best = self.best.max(m);
            self.out.push((s.solution, m));
        }
        Ok(())
    }

    /// Whether a stretch whose samples score up to `m` may still beat the best: always without
    /// pruning, else when `m` is within the pruning fraction of the best so far.
    fn worth(&self, m: f64) -> bool {
        self.prune
            .is_none_or(|fraction| m >= self.best - fraction * self.best.abs())
    }

    /// Pushes the samples (scored) strictly between `a` and `b` that halve every gap of a
    /// branch wider than [`SWEEP_GAP`] (and worth it: [`Sweep::worth`]), in order of q7.
    fn fill_gaps(
        &mut self,
        a: &Sample,
        b: &Sample,
        depth: usize,
        out: &mut Vec<Sample>,
    ) -> Result<()> {
        if depth == 0 {
            return Ok(());
        }
        // Each solution at `a` against the nearest at `b` (the labels of two branches swap
        // where they meet, at θ2 = 0), a branch that ends between them aside.
        let gap2 = SWEEP_GAP * SWEEP_GAP;
        let wide = (0..8).any(|k| {
            let Some(x) = &a.branches[k] else {
                return false;
            };
            b.branches[k].is_some()
                && self.worth(a.scores[k].max(b.scores[k]).max(b.scores[k ^ 4]))
                && [k, k ^ 4].iter().all(|&j| {
                    b.branches[j]
                        .as_ref()
                        .is_none_or(|y| distance2(&x.solution.q, &y.solution.q) > gap2)
                })
        });
        if !wide {
            return Ok(());
        }
        let mut mid = self.at(0.5 * (a.q7 + b.q7));
        self.score_sample(&mut mid)?;
        self.fill_gaps(a, &mid, depth - 1, out)?;
        out.push(mid);
        self.fill_gaps(&mid, b, depth - 1, out)
    }
}

/// Squared Euclidean joint-space distance.
fn distance2(a: &[f64; 7], b: &[f64; 7]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum()
}

/// Where branch `b` crosses a joint limit between two samples (one inside, one outside): the
/// inside end of a regula falsi search on `q7` (to [`EDGE_TOLERANCE`] or a margin of
/// [`EDGE_MARGIN`]), if the branch exists all along.
fn limit_edge(
    solver: &PandaSolver,
    target: &Pose,
    b: usize,
    first: &BranchSolution,
    second: &BranchSolution,
) -> Option<PandaSolution> {
    // Regula falsi with the Illinois modification on the (continuous) margin along q7.
    let (mut inside, mut outside) = if first.margin >= 0.0 {
        (*first, *second)
    } else {
        (*second, *first)
    };
    let (mut m_in, mut m_out) = (inside.margin, outside.margin);
    let mut side = 0i8;
    for _ in 0..EDGE_ITERATIONS {
        let (x_in, x_out) = (inside.solution.q[6], outside.solution.q[6]);
        if (x_in - x_out).abs() <= EDGE_TOLERANCE || m_in <= EDGE_MARGIN {
            break;
        }
        let x = x_in + (x_out - x_in) * m_in / (m_in - m_out);
        let here = solver.branch(target, x, b as PandaBranch)?;
        if here.margin >= 0.0 {
            inside = here;
            m_in = here.margin;
            if side == 1 {
                m_out *= 0.5;
            }
            side = 1;
        } else {
            outside = here;
            m_out = here.margin;
            if side == -1 {
                m_in *= 0.5;
            }
            side = -1;
        }
    }
    Some(inside.solution)
}

/// Most steps of the search for a joint limit along the last joint in [`sweep`].
const EDGE_ITERATIONS: usize = 40;
/// How closely [`sweep`] locates a joint limit along the last joint (rad).
const EDGE_TOLERANCE: f64 = 1e-6;
/// A configuration this close to a joint limit (rad) is on it, for [`sweep`].
const EDGE_MARGIN: f64 = 1e-9;

/// Polishes a swept solution: the last joint searched by golden section within one
/// [`SWEEP_STEP`] either side of `from` on its branch (inside the joint limits), to 1e-5 rad;
/// never returns a lower score than `from`'s. `score` checks the tool as in [`sweep`].
///
/// # Errors
/// Those of `score`.
pub fn refine_swept<F>(
    solver: &PandaSolver,
    target: &Pose,
    from: (PandaSolution, f64),
    mut score: F,
) -> Result<(PandaSolution, f64)>
where
    F: FnMut(&PandaSolution) -> Result<f64>,
{
    let (lo, hi) = solver.last_joint_range();
    let branch = from.0.branch;
    let mut best = from;
    let mut eval = |q7: f64, best: &mut (PandaSolution, f64)| -> Result<f64> {
        let Some(s) = solver
            .branch(target, q7, branch)
            .filter(|s| s.margin >= 0.0)
        else {
            return Ok(f64::NEG_INFINITY);
        };
        let s = &s.solution;
        let m = score(s)?;
        if m > best.1 {
            *best = (*s, m);
        }
        Ok(m)
    };
    let q7 = from.0.q[6];
    let (mut a, mut b) = ((q7 - SWEEP_STEP).max(lo), (q7 + SWEEP_STEP).min(hi));
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (eval(c, &mut best)?, eval(d, &mut best)?);
    while b - a > 1e-5 {
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - INV_PHI * (b - a);
            fc = eval(c, &mut best)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + INV_PHI * (b - a);
            fd = eval(d, &mut best)?;
        }
    }
    Ok(best)
}

/// The unit null vector of a 6 × 7 Jacobian (its generalised cross product), `None` where the
/// Jacobian is (near) rank-deficient.
fn null_direction(jac: &Matrix6xX) -> Option<DVector<f64>> {
    let mut n = DVector::zeros(7);
    for i in 0..7 {
        let mut minor = kinematics::nalgebra::Matrix6::zeros();
        for (c, col) in (0..7).filter(|&c| c != i).enumerate() {
            minor.set_column(c, &jac.column(col));
        }
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        n[i] = sign * minor.determinant();
    }
    let norm = n.norm();
    (norm > 1e-12).then(|| n / norm)
}

/// Euclidean joint-space distance.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Along the traced curve the tool stays on the target and the null vector is one: J·n = 0.
    #[test]
    fn traced_curve_holds_the_pose() {
        let panda = kinematics::preset::load("panda").unwrap();
        let q = [0.2, -0.4, 0.1, -2.0, 0.1, 1.7, 0.5];
        let target = panda.fk(&q).unwrap();
        let t = trace(&panda, &target, &q, |q| Ok(q[2])).unwrap();
        assert!(t.points.len() > 20, "{} points", t.points.len());
        for p in &t.points {
            let (dp, dr) = kinematics::ik::pose_error(&target, &panda.fk(p).unwrap());
            assert!(dp < 1e-8 && dr < 1e-8, "{dp} {dr}");
            assert!(panda.within_limits(p, 0.0));
        }
        let jac = panda.jacobian(&q).unwrap();
        let n = null_direction(&jac).unwrap();
        assert!((jac * n).norm() < 1e-12);
        // The score is q3: the best point has the largest q3 met.
        let top = t.points.iter().map(|p| p[2]).fold(f64::MIN, f64::max);
        assert_eq!(t.best.0, top);
    }
}
