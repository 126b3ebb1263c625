//! Deterministic starting configurations spread over a chain's joint ranges, for multi-start
//! searches (complete workspace maps, the self-motion of redundant arms).

use crate::{Chain, JointKind};

/// The first primes: one Halton base per joint (enough for [`crate::MAX_DOF`] joints).
const HALTON_BASES: [u32; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];

/// `count` configurations spread evenly over the joint ranges: the Halton sequence (one prime
/// base per joint, points 1…count) scaled into each joint's limits — a revolute range clipped
/// to [−π, π], an unlimited revolute joint over [−π, π], an unlimited prismatic one over
/// [−1, 1] m.
///
/// # Behavior
/// The same chain and count always give the same configurations, and a longer list starts
/// with the shorter one, so a search with more starts only adds to one with fewer. A Halton
/// set covers the box more evenly than pseudo-random draws of the same size (no clusters, no
/// holes): 16 starts already put one in every half-range of every joint.
///
/// # Examples
/// ```
/// let panda = kinematics::preset::load("panda").unwrap();
/// let starts = kinematics::ik::spread_starts(&panda, 16);
/// assert_eq!(starts.len(), 16);
/// assert!(starts.iter().all(|q| panda.within_limits(q, 0.0)));
/// assert_eq!(kinematics::ik::spread_starts(&panda, 4), starts[..4].to_vec());
/// ```
pub fn spread_starts(chain: &Chain, count: usize) -> Vec<Vec<f64>> {
    (1..=count as u64)
        .map(|k| {
            chain
                .joints()
                .iter()
                .zip(HALTON_BASES.iter().cycle())
                .map(|(j, &base)| {
                    let (lo, hi) = search_range(j);
                    lo + radical_inverse(k, base) * (hi - lo)
                })
                .collect()
        })
        .collect()
}

/// The middle of each joint's search range ([`spread_starts`]' ranges: a revolute range
/// clipped to [−π, π], an unlimited revolute joint 0, an unlimited prismatic one 0): a neutral
/// default start for searches that have no seed of their own.
///
/// # Examples
/// ```
/// let panda = kinematics::preset::load("panda").unwrap();
/// let mid = kinematics::ik::mid_range(&panda);
/// assert!(panda.within_limits(&mid, 0.0));
/// assert!(mid[0].abs() < 1e-12); // joint 1's limits are symmetric
/// ```
pub fn mid_range(chain: &Chain) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .map(|j| {
            let (lo, hi) = search_range(j);
            0.5 * (lo + hi)
        })
        .collect()
}

/// The range a joint is searched over: its limits, a revolute one's clipped to [−π, π];
/// without limits [−π, π] (revolute) or [−1, 1] m (prismatic).
fn search_range(j: &crate::Joint) -> (f64, f64) {
    use std::f64::consts::PI;
    match (j.limits, j.kind) {
        (Some(l), JointKind::Revolute) => {
            let lo = l.lower.max(-PI);
            (lo, l.upper.min(PI).max(lo))
        }
        (Some(l), JointKind::Prismatic) => (l.lower, l.upper),
        (None, JointKind::Revolute) => (-PI, PI),
        (None, JointKind::Prismatic) => (-1.0, 1.0),
    }
}

/// The van der Corput radical inverse of `k` in `base`: its digits mirrored behind the point.
fn radical_inverse(mut k: u64, base: u32) -> f64 {
    let b = f64::from(base);
    let (mut value, mut scale) = (0.0, 1.0 / b);
    while k > 0 {
        value += (k % u64::from(base)) as f64 * scale;
        k /= u64::from(base);
        scale /= b;
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The radical inverse against its digits written out by hand.
    #[test]
    fn radical_inverse_mirrors_the_digits() {
        assert_eq!(radical_inverse(1, 2), 0.5);
        assert_eq!(radical_inverse(6, 2), 0.375); // 110₂ → 0.011₂
        assert!((radical_inverse(7, 3) - 5.0 / 9.0).abs() < 1e-15); // 21₃ → 0.12₃
    }

    /// Every half of every joint's range holds at least one of 16 starts.
    #[test]
    fn sixteen_starts_cover_every_half_range() {
        let panda = crate::preset::load("panda").unwrap();
        let starts = spread_starts(&panda, 16);
        for (i, j) in panda.joints().iter().enumerate() {
            let l = j.limits.unwrap();
            let mid = 0.5 * (l.lower.max(-3.2) + l.upper.min(3.2));
            assert!(starts.iter().any(|q| q[i] < mid), "joint {i} low half");
            assert!(starts.iter().any(|q| q[i] > mid), "joint {i} high half");
        }
    }
}
