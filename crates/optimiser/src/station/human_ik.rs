//! The patient's IK for the cloud (thesis: the toolbox's `ikcon`, docs/models.md §5.1).

use kinematics::nalgebra::{DMatrix, DVector};
use kinematics::{Chain, Matrix3, Matrix6xX, Pose, Vector3};

/// The thesis's seed, `q0 = [0, 0, 0, 90°, 90°, 0, 0]` (the arm resting on the table, thumb up).
pub const Q0_DEG: [f64; 7] = [0.0, 0.0, 0.0, 90.0, 90.0, 0.0, 0.0];

/// A first solve that ends farther than this from its target (m) is retried by
/// [`crate::station::Station::new`] from the other poses' postures.
pub const RETRY_GAP: f64 = 1e-3;

/// One solved arm posture.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanIkSolution {
    /// Joint values (rad), within the limits.
    pub q: Vec<f64>,
    /// Distance from the target position (m).
    pub position_error: f64,
    /// Angle from the target orientation (rad).
    pub orientation_error: f64,
    /// Final `ikcon` cost.
    pub cost: f64,
    /// Iterations used.
    pub iterations: usize,
}

/// Minimises the `ikcon` cost `Σ(((T⁻¹·FK(q)) − I)·diag(1,1,1,3/reach))²` within the joint
/// limits, from `seed`: first the bounded BFGS of [`solve_quasi_newton`],
/// kept when it reaches the target to [`REACHED`]; otherwise the Levenberg–Marquardt descent
/// of [`solve_with`] below.
///
/// # Behavior
/// Bounded Levenberg–Marquardt on the 12 non-trivial entries of the residual matrix, with
/// Marquardt scaling and an active set: a joint at a bound whose descent points outwards is
/// held there. Stops when the cost is below 1e-24, the step is below 1e-14 rad, or after
/// 500 iterations (the thesis's `MaxIter`). An unreachable target returns the best bounded
/// posture with its residual (docs/models.md §5.1: B, E, H, B′, H′ miss by about 3 cm because q1 stops
/// at +90°).
///
/// On the redundant arm's solution manifold this settles on other postures than the thesis's
/// `fmincon` ([`solve_thesis`]); `docs/reproduction.md` compares the two.
pub fn solve(chain: &Chain, target: &Pose, seed: &[f64]) -> kinematics::Result<HumanIkSolution> {
    let qn = solve_quasi_newton(chain, target, seed)?;
    if qn.position_error <= REACHED && qn.orientation_error <= REACHED {
        return Ok(qn);
    }
    solve_with(chain, target, seed, &HumanIkOptions::default())
}

/// The solution for the end point `q` of a descent (clamped into the limits), with its
/// residuals and `ikcon` cost.
fn finish(
    chain: &Chain,
    target: &Pose,
    mut q: Vec<f64>,
    iterations: usize,
) -> kinematics::Result<HumanIkSolution> {
    chain.clamp_to_limits(&mut q);
    let pose = chain.fk(&q)?;
    let (position_error, orientation_error) = kinematics::ik::pose_error(target, &pose);
    Ok(HumanIkSolution {
        cost: crate::numerics::toolbox_cost::PoseCost::new(*target, chain.toolbox_reach())
            .at_pose(&pose),
        q,
        position_error,
        orientation_error,
        iterations,
    })
}

/// The thesis's patient IK as the toolbox's `ikcon` runs it: Matlab's `fmincon` with
/// `Algorithm = 'active-set'` ([`crate::numerics::active_set`]: BFGS from the identity, an
/// exact box QP, step halving on the cost, forward-difference gradients) on the `ikcon` cost
/// summed entry by entry, from `seed`, within the joint limits. A target out of reach returns
/// the bounded posture where the method stops, with its residual — as the thesis's runs did
/// (its Table 12's I′ stops with q5 at its 90° bound, about 4 mm short).
///
/// # Examples
/// ```
/// use kinematics::human::{HumanArm, Side};
/// use optimiser::station::{cloud, human_ik};
/// let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
/// let chain = arm.chain().unwrap();
/// let target = &cloud::hand_targets(&arm.lengths, arm.side)[0];
/// let q0 = human_ik::Q0_DEG.map(f64::to_radians);
/// let s = human_ik::solve_thesis(&chain, &target.pose, &q0).unwrap();
/// assert!(s.position_error < 1e-3); // point A is within reach
/// ```
///
/// # Errors
/// A seed with the wrong number of values.
pub fn solve_thesis(
    chain: &Chain,
    target: &Pose,
    seed: &[f64],
) -> kinematics::Result<HumanIkSolution> {
    let cost = ikcon_cost(chain, target, seed)?;
    let (lower, upper): (Vec<f64>, Vec<f64>) = chain
        .joints()
        .iter()
        .map(|j| j.limits.map_or((-1e3, 1e3), |l| (l.lower, l.upper)))
        .unzip();
    let r = crate::numerics::active_set::minimise(
        |q: &[f64]| chain.fk(q).map_or(f64::INFINITY, |p| cost.entrywise(&p)),
        seed,
        &lower,
        &upper,
        &crate::numerics::active_set::ActiveSetOptions::default(),
    );
    finish(chain, target, r.x, r.iterations)
}

/// The `ikcon` cost of `target` for `chain`, after checking the seed's length.
fn ikcon_cost(
    chain: &Chain,
    target: &Pose,
    seed: &[f64],
) -> kinematics::Result<crate::numerics::toolbox_cost::PoseCost> {
    chain.check_q(seed)?;
    Ok(crate::numerics::toolbox_cost::PoseCost::new(
        *target,
        chain.toolbox_reach(),
    ))
}

/// A posture counts as reaching its target within this (m and rad).
pub const REACHED: f64 = 1e-6;

/// A bounded quasi-Newton descent of the `ikcon` cost (the family `fmincon` belongs to): the
/// `fminunc`-like BFGS of [`crate::numerics::fminunc`] on `C(clamp(q))`, the gradient of a coordinate
/// held at a bound zeroed when it points outwards.
pub fn solve_quasi_newton(
    chain: &Chain,
    target: &Pose,
    seed: &[f64],
) -> kinematics::Result<HumanIkSolution> {
    let cost = ikcon_cost(chain, target, seed)?;
    let n = chain.dof();
    let mut jac = Matrix6xX::zeros(n);
    let mut failed = None;
    let mut q = vec![0.0; n];
    let f = |x: &[f64], g: &mut [f64]| {
        q.copy_from_slice(x);
        chain.clamp_to_limits(&mut q);
        match cost.value_and_gradient(chain, &q, &mut jac, g) {
            Ok(c) => {
                for i in 0..n {
                    let limits = chain.joints()[i].limits;
                    let at_low = limits.is_some_and(|l| x[i] <= l.lower);
                    let at_high = limits.is_some_and(|l| x[i] >= l.upper);
                    if (at_low && g[i] > 0.0) || (at_high && g[i] < 0.0) {
                        g[i] = 0.0;
                    }
                }
                c
            }
            Err(e) => {
                failed.get_or_insert(e);
                f64::INFINITY
            }
        }
    };
    let options = crate::numerics::fminunc::FminuncOptions {
        max_iterations: 500,
        max_evaluations_per_variable: 500,
        optimality_tolerance: 1e-10,
        step_tolerance: 1e-12,
    };
    let r = crate::numerics::fminunc::minimise(f, seed, &options);
    if let Some(e) = failed {
        return Err(e);
    }
    finish(chain, target, r.x, r.iterations)
}

/// Settings of the bounded Levenberg–Marquardt descent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanIkOptions {
    /// Initial damping λ.
    pub initial_damping: f64,
    /// Scale the damping by `diag(JᵀJ)` (Marquardt) rather than the identity (Levenberg).
    pub marquardt: bool,
}

impl Default for HumanIkOptions {
    fn default() -> Self {
        Self {
            initial_damping: 1e-3,
            marquardt: true,
        }
    }
}

/// The `ikcon` residual of a pose: the 12 entries of `(R*ᵀR − I, w·R*ᵀ(p − p*))`, whose
/// squared norm is the toolbox's cost (docs/models.md §5), with its Jacobian in `q`.
struct IkconResidual {
    rt: Matrix3,
    pt: Vector3,
    w: f64,
}

impl IkconResidual {
    fn new(target: &Pose, w: f64) -> Self {
        Self {
            rt: *target.rotation.matrix(),
            pt: target.translation.vector,
            w,
        }
    }

    /// The residual at the end pose `pose`.
    fn value(&self, pose: &Pose) -> DVector<f64> {
        let rr = self.rt.transpose() * pose.rotation.matrix() - Matrix3::identity();
        let rp = self.rt.transpose() * (pose.translation.vector - self.pt) * self.w;
        DVector::from_iterator(12, rr.iter().copied().chain(rp.iter().copied()))
    }

    /// Its Jacobian from the chain's geometric Jacobian `jac` at that pose:
    /// `d(R*ᵀR)/dq_i = R*ᵀ[ω_i]×R` and `d(w R*ᵀp)/dq_i = w R*ᵀ v_i`.
    fn jacobian(&self, pose: &Pose, jac: &Matrix6xX) -> DMatrix<f64> {
        let n = jac.ncols();
        let mut jr = DMatrix::zeros(12, n);
        for i in 0..n {
            let v = Vector3::new(jac[(0, i)], jac[(1, i)], jac[(2, i)]);
            let om = Vector3::new(jac[(3, i)], jac[(4, i)], jac[(5, i)]);
            let d_rot = self.rt.transpose() * om.cross_matrix() * pose.rotation.matrix();
            let d_pos = self.rt.transpose() * v * self.w;
            for (k, val) in d_rot.iter().chain(d_pos.iter()).enumerate() {
                jr[(k, i)] = *val;
            }
        }
        jr
    }
}

/// [`solve`] with explicit settings.
pub fn solve_with(
    chain: &Chain,
    target: &Pose,
    seed: &[f64],
    options: &HumanIkOptions,
) -> kinematics::Result<HumanIkSolution> {
    chain.check_q(seed)?;
    let n = chain.dof();
    let w = 3.0 / chain.toolbox_reach();
    let mut q = seed.to_vec();
    chain.clamp_to_limits(&mut q);
    let mut jac = Matrix6xX::zeros(n);
    let ikcon = IkconResidual::new(target, w);
    let residual = |pose: &Pose| ikcon.value(pose);
    let mut pose = chain.jacobian_into(&q, &mut jac)?;
    let mut r = residual(&pose);
    let mut cost = r.norm_squared();
    let mut lambda = options.initial_damping;
    let mut iterations = 0;
    let mut trial = q.clone();
    let mut stalled = false;
    while iterations < 500 && cost > 1e-24 && !stalled {
        iterations += 1;
        let jr = ikcon.jacobian(&pose, &jac);
        let g = jr.transpose() * &r;
        let jtj = jr.transpose() * &jr;
        // Active set: at a bound with the descent direction (−g) pointing out.
        let free: Vec<bool> = (0..n)
            .map(|i| match chain.joints()[i].limits {
                Some(l) => !((q[i] <= l.lower && g[i] > 0.0) || (q[i] >= l.upper && g[i] < 0.0)),
                None => true,
            })
            .collect();
        let mut accepted = false;
        while lambda < 1e16 {
            let mut a = jtj.clone();
            let mut b = -g.clone();
            for i in 0..n {
                if free[i] {
                    a[(i, i)] += lambda
                        * if options.marquardt {
                            jtj[(i, i)].max(1e-9)
                        } else {
                            1.0
                        };
                } else {
                    a.row_mut(i).fill(0.0);
                    a.column_mut(i).fill(0.0);
                    a[(i, i)] = 1.0;
                    b[i] = 0.0;
                }
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&b)) else {
                lambda *= 4.0;
                continue;
            };
            for i in 0..n {
                trial[i] = q[i] + step[i];
            }
            chain.clamp_to_limits(&mut trial);
            let tp = chain.fk(&trial)?;
            let tr = residual(&tp);
            let tc = tr.norm_squared();
            if tc < cost {
                let moved = trial
                    .iter()
                    .zip(&q)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                q.copy_from_slice(&trial);
                lambda = (lambda / 3.0).max(1e-12);
                accepted = true;
                stalled = moved < 1e-14;
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            break;
        }
        pose = chain.jacobian_into(&q, &mut jac)?;
        r = residual(&pose);
        cost = r.norm_squared();
    }
    let (position_error, orientation_error) = kinematics::ik::pose_error(target, &pose);
    Ok(HumanIkSolution {
        q,
        position_error,
        orientation_error,
        cost,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::human::{HumanArm, Side};

    /// The analytic residual Jacobian against central differences of the residual through FK,
    /// at postures spread over the arm's range (h = 1.70 m).
    #[test]
    fn residual_jacobian_matches_central_differences() {
        let chain = HumanArm::from_height(1.7, Side::Right)
            .unwrap()
            .chain()
            .unwrap();
        let target = chain.fk(&[0.3, -0.2, 0.1, 1.2, 0.8, 0.1, -0.1]).unwrap();
        let ikcon = IkconResidual::new(&target, 3.0 / chain.toolbox_reach());
        let mut jac = Matrix6xX::zeros(7);
        for q in [
            [0.0, 0.0, 0.0, 1.57, 1.57, 0.0, 0.0],
            [0.5, -0.8, 0.4, 0.6, 0.9, -0.5, 0.3],
            [-1.2, 0.7, -0.9, 2.2, 0.2, 1.0, -0.4],
        ] {
            let pose = chain.jacobian_into(&q, &mut jac).unwrap();
            let analytic = ikcon.jacobian(&pose, &jac);
            let h = 1e-6;
            for i in 0..7 {
                let (mut qp, mut qm) = (q, q);
                qp[i] += h;
                qm[i] -= h;
                let d = (ikcon.value(&chain.fk(&qp).unwrap())
                    - ikcon.value(&chain.fk(&qm).unwrap()))
                    / (2.0 * h);
                let err = (d - analytic.column(i)).norm();
                assert!(err < 1e-8, "q {q:?}, joint {i}: {err:e}");
            }
        }
    }
}
