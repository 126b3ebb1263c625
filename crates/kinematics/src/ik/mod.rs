//! Inverse kinematics.
//!
//! * [`solve`] — bounded numerical IK for any chain: damped least squares with an adaptive
//!   (Levenberg–Marquardt) damping, joint limits enforced at every step.
//! * [`ur`] — all closed-form solutions of the Universal Robots family.
//! * [`panda`] — the closed-form solutions of Panda-like 7-joint arms at a given last joint.
//! * [`spread_starts`] — deterministic starts over the joint ranges for multi-start searches.

mod numerical;
pub mod panda;
mod starts;
pub mod ur;

pub use numerical::{
    solve, IkMode, IkOptions, IkSolution, MAX_IK_ITERATIONS, MAX_IK_RESTARTS, MAX_STALL_WINDOW,
};
pub use starts::{mid_range, spread_starts};

use crate::{Pose, Vector3};

/// Position error (m) and orientation error (rad) of `actual` relative to `target`.
///
/// The orientation error is the angle of `R_target · R_actualᵀ` (full precision near 0, see
/// [`crate::rotation_vector`]).
pub fn pose_error(target: &Pose, actual: &Pose) -> (f64, f64) {
    let dp: Vector3 = target.translation.vector - actual.translation.vector;
    let dr = target.rotation * actual.rotation.inverse();
    (dp.norm(), crate::rotation_vector(&dr).norm())
}
