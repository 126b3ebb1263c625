//! Robot IK at a hand pose for arms without a closed form (7-joint arms such as the Panda, or
//! any chain from a URDF): the numerical policies of the station (docs/models.md §5.3).

use crate::Result;
use kinematics::ik::{self, IkOptions};
use kinematics::{Chain, Pose};

/// Starts spread over the joint ranges that the `best` policy tries besides the seed
/// ([`kinematics::ik::spread_starts`]).
pub const BEST_STARTS: usize = 24;

/// Two solutions closer than this on every joint are the same (rad).
const SAME_SOLUTION: f64 = 1e-3;

/// The numerical IK of the station: position to 1e-6 m, orientation to 1e-6 rad, within the
/// joint limits, at most 100 iterations, no restarts (the answer depends on the seed alone).
pub fn options() -> IkOptions {
    IkOptions::default()
        .with_tolerances(1e-6, 1e-6)
        .with_max_iterations(100)
        .with_restarts(0)
}

/// The `seeded` policy for these arms: the bounded numerical IK from `seed`; the best
/// configuration it reaches, converged or not (the closure check decides).
///
/// # Errors
/// A seed of the wrong length.
pub fn seeded(chain: &Chain, target: &Pose, seed: &[f64]) -> Result<Vec<f64>> {
    Ok(ik::solve(chain, target, seed, &options())?.q)
}

/// The distinct converged solutions (IK [`options`], a start given up when its error stalls)
/// from `seed` and from each of `starts` (for the `best`
/// policy: [`kinematics::ik::spread_starts`] with [`BEST_STARTS`]), in that order, the first of
/// two equal solutions kept.
///
/// # Errors
/// A seed or start of the wrong length.
pub fn solutions(
    chain: &Chain,
    target: &Pose,
    seed: &[f64],
    starts: &[Vec<f64>],
) -> Result<Vec<Vec<f64>>> {
    let mut found: Vec<Vec<f64>> = Vec::new();
    // A start headed for a local minimum short of the target is given up once its error
    // stalls (3 iterations under 1 % progress), as in the workspace maps.
    let quick = options().with_stall_window(3);
    for start in std::iter::once(seed).chain(starts.iter().map(Vec::as_slice)) {
        let s = ik::solve(chain, target, start, &quick)?;
        if !s.converged {
            continue;
        }
        let seen = found.iter().any(|f| {
            f.iter()
                .zip(&s.q)
                .all(|(a, b)| (a - b).abs() < SAME_SOLUTION)
        });
        if !seen {
            found.push(s.q);
        }
    }
    Ok(found)
}

/// The default robot seed of a station: the thesis's `q0_ur = [0, −90°, 0, 0, −90°, 0]` for a
/// 6-joint arm (docs/models.md §5.3), else the middle of each joint's range
/// ([`kinematics::ik::mid_range`]).
pub fn default_seed(chain: &Chain) -> Vec<f64> {
    if chain.dof() == 6 {
        return super::Q0_UR_DEG.map(f64::to_radians).to_vec();
    }
    kinematics::ik::mid_range(chain)
}
