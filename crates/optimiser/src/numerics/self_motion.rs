//! The self-motion of a redundant arm: climbing a score while the tool holds its pose.

use crate::Result;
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
