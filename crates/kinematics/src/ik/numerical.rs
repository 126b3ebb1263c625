//! Bounded damped-least-squares IK.

use crate::{Chain, Error, JointKind, Matrix6xX, Pose, Result, Vector3};
use nalgebra::{DVector, Matrix3, Matrix6, Vector6};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// What the numerical solver matches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum IkMode {
    /// Position and orientation.
    #[default]
    Pose,
    /// Position only (orientation free).
    Position,
}

/// Settings of [`solve`] (builder-style: start from `IkOptions::default()`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct IkOptions {
    /// Pose or position only.
    pub mode: IkMode,
    /// Weight of the position error (1/m).
    pub position_weight: f64,
    /// Weight of the orientation error (m/rad): 0.5 makes a radian count like 5 dm of position error.
    pub orientation_weight: f64,
    /// Converged when the position error is below this (m).
    pub position_tolerance: f64,
    /// Converged when the orientation error is below this (rad).
    pub orientation_tolerance: f64,
    /// Cap on iterations (each costs one FK + Jacobian and a 6 × 6 solve).
    pub max_iterations: usize,
    /// Smallest damping added to the normal equations (keeps steps bounded near singularities).
    pub min_damping: f64,
    /// Keep every iterate within the joint limits (projected steps).
    pub respect_limits: bool,
    /// When the solve from the seed does not converge, try again from up to this many
    /// deterministic pseudo-random configurations inside the limits and keep the best answer
    /// (the seed's own basin always comes first). 0 = only the seed.
    pub restarts: usize,
    /// Give a descent up when its squared error has fallen by less than 1 % over this many
    /// iterations (0 = never): a start headed for a local minimum short of the target stops
    /// early, which multi-start searches over unreachable targets rely on. At most
    /// [`MAX_STALL_WINDOW`].
    #[cfg_attr(feature = "serde", serde(default))]
    pub stall_window: usize,
}

/// The longest [`IkOptions::stall_window`].
pub const MAX_STALL_WINDOW: usize = 1000;

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            mode: IkMode::Pose,
            position_weight: 1.0,
            orientation_weight: 0.5,
            position_tolerance: 1e-9,
            orientation_tolerance: 1e-9,
            max_iterations: 100,
            min_damping: 1e-9,
            respect_limits: true,
            restarts: 20,
            stall_window: 0,
        }
    }
}

impl IkOptions {
    /// Position-only options.
    pub fn position_only() -> Self {
        Self {
            mode: IkMode::Position,
            ..Self::default()
        }
    }

    /// The same options with other tolerances.
    pub fn with_tolerances(mut self, position: f64, orientation: f64) -> Self {
        self.position_tolerance = position;
        self.orientation_tolerance = orientation;
        self
    }

    /// The same options with another number of restarts.
    pub fn with_restarts(mut self, n: usize) -> Self {
        self.restarts = n;
        self
    }

    /// The same options with another iteration cap.
    pub fn with_max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self
    }

    /// The same options with other error weights (1/m and m/rad).
    pub fn with_weights(mut self, position: f64, orientation: f64) -> Self {
        self.position_weight = position;
        self.orientation_weight = orientation;
        self
    }

    /// The same options with another smallest damping.
    pub fn with_min_damping(mut self, damping: f64) -> Self {
        self.min_damping = damping;
        self
    }

    /// The same options with another stall window ([`IkOptions::stall_window`]).
    pub fn with_stall_window(mut self, iterations: usize) -> Self {
        self.stall_window = iterations;
        self
    }

    /// The same options, respecting the joint limits or not.
    pub fn with_limits_respected(mut self, respect: bool) -> Self {
        self.respect_limits = respect;
        self
    }

    /// Checks every setting ([`solve`] does first); the error names the field.
    ///
    /// Weights and tolerances must be finite and non-negative (tolerances positive), the
    /// iteration cap 1–[`MAX_IK_ITERATIONS`], restarts at most [`MAX_IK_RESTARTS`].
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| {
            Err(Error::InvalidValue {
                field: format!("ik options: {field}"),
                reason,
            })
        };
        for (name, v, positive) in [
            ("position_weight", self.position_weight, false),
            ("orientation_weight", self.orientation_weight, false),
            ("position_tolerance", self.position_tolerance, true),
            ("orientation_tolerance", self.orientation_tolerance, true),
            ("min_damping", self.min_damping, false),
        ] {
            if !(v.is_finite() && v >= 0.0 && (!positive || v > 0.0)) {
                return bad(
                    name,
                    format!("{v} must be a finite number ≥ 0 (> 0 for tolerances)"),
                );
            }
        }
        if self.position_weight == 0.0 && self.orientation_weight == 0.0 {
            return bad("weights", "at least one weight must be positive".into());
        }
        if !(1..=MAX_IK_ITERATIONS).contains(&self.max_iterations) {
            return bad(
                "max_iterations",
                format!("{} is outside 1–{MAX_IK_ITERATIONS}", self.max_iterations),
            );
        }
        if self.stall_window > MAX_STALL_WINDOW {
            return bad(
                "stall_window",
                format!("{} is more than {MAX_STALL_WINDOW}", self.stall_window),
            );
        }
        if self.restarts > MAX_IK_RESTARTS {
            return bad(
                "restarts",
                format!("{} is more than {MAX_IK_RESTARTS}", self.restarts),
            );
        }
        Ok(())
    }
}

/// The largest iteration cap of one [`solve`].
pub const MAX_IK_ITERATIONS: usize = 100_000;
/// The most restarts of one [`solve`].
pub const MAX_IK_RESTARTS: usize = 10_000;

/// The answer of [`solve`]: always the best configuration found, converged or not.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct IkSolution {
    /// Joint values (rad / m), within limits when `respect_limits` was set.
    pub q: Vec<f64>,
    /// Distance between the reached and the target position (m).
    pub position_error: f64,
    /// Angle between the reached and the target orientation (rad); 0 in position-only mode
    /// is not implied: it is measured all the same.
    pub orientation_error: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether both tolerances (the position tolerance alone in position mode) were met.
    pub converged: bool,
}

/// Bounded numerical inverse kinematics from a seed.
///
/// # Behavior
/// Minimises the weighted error `e = [w_p (p* − p); w_o ω]`, `ω` the rotation vector of
/// `R* Rᵀ` (world frame), by damped least squares
/// `Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e` with the Levenberg–Marquardt damping of Sugihara (2011),
/// `λ = ½ eᵀe + λ_min`: large far from the target, vanishing at it. A step that does not
/// lower the error is retried with ten times the damping. With `respect_limits`, each step
/// is projected onto the joint limits, and joints held at a limit by the step are frozen
/// for a re-solve so the remaining joints keep making progress.
///
/// # Arguments
/// * `target` — desired tool pose in the world frame.
/// * `seed` — initial configuration (clamped into the limits first).
///
/// # Returns
/// The best configuration reached, its residuals, iterations and whether it converged.
/// An unreachable target is not an error: the best bounded answer comes back with
/// `converged == false`. Errors only for a seed of the wrong length or non-finite values.
///
/// When the local solve fails and `restarts > 0`, the solve is repeated from deterministic
/// pseudo-random configurations (a fixed SplitMix64 sequence: the same inputs always give
/// the same answer), and the answer with the smallest weighted error is returned;
/// `iterations` then counts all attempts.
///
/// # Performance
/// Allocates its work vectors once per attempt, nothing per iteration.
pub fn solve(
    chain: &Chain,
    target: &Pose,
    seed: &[f64],
    options: &IkOptions,
) -> Result<IkSolution> {
    options.validate()?;
    chain.check_q(seed)?;
    if !target.translation.vector.iter().all(|v| v.is_finite())
        || !target.rotation.matrix().iter().all(|v| v.is_finite())
    {
        return Err(Error::InvalidValue {
            field: "target".into(),
            reason: "pose has non-finite entries".into(),
        });
    }
    let (mut best, mut best_cost) = solve_local(chain, target, seed, options)?;
    let mut total_iterations = best.iterations;
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut restart_seed = seed.to_vec();
    for _ in 0..options.restarts {
        if best.converged {
            break;
        }
        for (j, v) in chain.joints().iter().zip(restart_seed.iter_mut()) {
            let u = (splitmix64(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
            *v = match (j.limits, j.kind) {
                (Some(l), _) => {
                    let lo = l.lower.max(-std::f64::consts::PI);
                    let hi = l.upper.min(std::f64::consts::PI);
                    lo + u * (hi - lo).max(0.0)
                }
                (None, JointKind::Revolute) => (2.0 * u - 1.0) * std::f64::consts::PI,
                (None, JointKind::Prismatic) => 2.0 * u - 1.0,
            };
        }
        let (candidate, cost) = solve_local(chain, target, &restart_seed, options)?;
        total_iterations += candidate.iterations;
        if candidate.converged || cost < best_cost {
            best = candidate;
            best_cost = cost;
        }
    }
    best.iterations = total_iterations;
    Ok(best)
}

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One damped-least-squares descent from `seed`; returns the answer and its weighted cost.
fn solve_local(
    chain: &Chain,
    target: &Pose,
    seed: &[f64],
    options: &IkOptions,
) -> Result<(IkSolution, f64)> {
    let n = chain.dof();
    let mut q = DVector::from_column_slice(seed);
    if options.respect_limits {
        chain.clamp_to_limits(q.as_mut_slice());
    }
    let mut jac = Matrix6xX::zeros(n);
    let mut jw = Matrix6xX::zeros(n);
    let mut step = DVector::zeros(n);
    let mut trial = q.clone();

    let mut pose = chain.jacobian_into(q.as_slice(), &mut jac)?;
    let mut err = weighted_error(target, &pose, options);
    let mut cost = err.norm_squared();
    let mut damping_scale = 1.0;
    let mut iterations = 0;
    let mut frozen = [false; crate::MAX_DOF];
    // The cost at the start of each of the last `stall_window` iterations (a ring).
    let mut history = vec![0.0; options.stall_window];

    while iterations < options.max_iterations {
        if within_tolerance(target, &pose, options) {
            break;
        }
        if let Some(slot) = history.get_mut(iterations % options.stall_window.max(1)) {
            if iterations >= options.stall_window && cost > 0.99 * *slot {
                break;
            }
            *slot = cost;
        }
        iterations += 1;
        let lambda = damping_scale * (0.5 * cost + options.min_damping);
        frozen[..n].fill(false);
        let mut accepted = false;
        // One solve, and re-solves with the joints the projection stopped frozen.
        for _pass in 0..3 {
            dls_step(
                &jac,
                &mut jw,
                &mut step,
                &err,
                lambda,
                &frozen[..n],
                options,
            );
            trial.copy_from(&q);
            trial += &step;
            let mut newly_frozen = false;
            if options.respect_limits {
                for (i, joint) in chain.joints().iter().enumerate() {
                    if let Some(l) = joint.limits {
                        let v = trial[i];
                        if v < l.lower || v > l.upper {
                            trial[i] = l.clamp(v);
                            if !frozen[i] {
                                frozen[i] = true;
                                newly_frozen = true;
                            }
                        }
                    }
                }
            }
            let trial_pose = chain.fk(trial.as_slice())?;
            let trial_cost = weighted_error(target, &trial_pose, options).norm_squared();
            if trial_cost < cost {
                q.copy_from(&trial);
                accepted = true;
                break;
            }
            if !newly_frozen {
                break;
            }
        }
        if accepted {
            pose = chain.jacobian_into(q.as_slice(), &mut jac)?;
            err = weighted_error(target, &pose, options);
            cost = err.norm_squared();
            damping_scale = (damping_scale * 0.1).max(1e-3);
        } else {
            damping_scale *= 10.0;
            if damping_scale > 1e12 {
                break;
            }
        }
    }
    let (position_error, orientation_error) = super::pose_error(target, &pose);
    let solution = IkSolution {
        q: q.as_slice().to_vec(),
        position_error,
        orientation_error,
        iterations,
        converged: within_tolerance(target, &pose, options),
    };
    Ok((solution, cost))
}

fn within_tolerance(target: &Pose, pose: &Pose, options: &IkOptions) -> bool {
    let (pe, oe) = super::pose_error(target, pose);
    pe <= options.position_tolerance
        && (options.mode == IkMode::Position || oe <= options.orientation_tolerance)
}

fn weighted_error(target: &Pose, pose: &Pose, options: &IkOptions) -> Vector6<f64> {
    let dp: Vector3 =
        (target.translation.vector - pose.translation.vector) * options.position_weight;
    let dr: Vector3 = match options.mode {
        IkMode::Pose => {
            crate::rotation_vector(&(target.rotation * pose.rotation.inverse()))
                * options.orientation_weight
        }
        IkMode::Position => Vector3::zeros(),
    };
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// `Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e`, with the row weights applied to `J` (they are in `e` already)
/// and the frozen joints' columns zeroed. Writes into `jw` (work matrix) and `step`.
#[allow(clippy::too_many_arguments)]
fn dls_step(
    jac: &Matrix6xX,
    jw: &mut Matrix6xX,
    step: &mut DVector<f64>,
    err: &Vector6<f64>,
    lambda: f64,
    frozen: &[bool],
    options: &IkOptions,
) {
    jw.copy_from(jac);
    for (i, f) in frozen.iter().enumerate() {
        let mut col = jw.column_mut(i);
        if *f {
            col.fill(0.0);
        } else {
            for r in 0..3 {
                col[r] *= options.position_weight;
                col[r + 3] *= options.orientation_weight;
            }
        }
    }
    if options.mode == IkMode::Position {
        let jp = jw.fixed_rows::<3>(0);
        let mut m = Matrix3::identity() * lambda;
        for c in jp.column_iter() {
            let c: Vector3 = c.into_owned();
            m += c * c.transpose();
        }
        let e3 = err.fixed_rows::<3>(0).into_owned();
        let y = m
            .cholesky()
            .map(|c| c.solve(&e3))
            .unwrap_or_else(Vector3::zeros);
        step.gemv_tr(1.0, &jp, &y, 0.0);
    } else {
        // Σ_i j_i j_iᵀ column by column: for 6 × n with small n this beats a general matrix
        // product (which packs its operands for large ones).
        let mut m = Matrix6::identity() * lambda;
        for c in jw.column_iter() {
            let c: Vector6<f64> = c.fixed_rows::<6>(0).into_owned();
            m += c * c.transpose();
        }
        let y = m
            .cholesky()
            .map(|c| c.solve(err))
            .unwrap_or_else(Vector6::zeros);
        step.gemv_tr(1.0, &*jw, &y, 0.0);
    }
}
