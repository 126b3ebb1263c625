//! Helpers shared by the integration tests.
#![allow(dead_code)]

use kinematics::{Chain, Pose};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A deterministic generator for a test.
pub(crate) fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random configuration within the chain's limits (or ±π for unlimited joints).
pub(crate) fn random_q(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .map(|j| match j.limits {
            Some(l) => {
                let (lo, hi) = (
                    l.lower.max(-std::f64::consts::PI),
                    l.upper.min(std::f64::consts::PI),
                );
                rng.random_range(lo..=hi)
            }
            None => rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI),
        })
        .collect()
}

/// Largest difference between two poses: (position m, rotation-matrix entry).
pub(crate) fn pose_gap(a: &Pose, b: &Pose) -> (f64, f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = (a.rotation.into_inner() - b.rotation.into_inner()).amax();
    (dp, dr)
}
