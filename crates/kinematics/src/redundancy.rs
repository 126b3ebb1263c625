//! How a redundant arm's self-motion is reported: the arm angle of a 7-joint arm.

use crate::{Chain, Result, Vector3};

/// The arm angle ψ of a 7-joint arm at `q` (rad, in (−π, π]); `None` for other chains or where
/// the angle is undefined (the elbow on the shoulder–wrist line).
///
/// # Definition
/// With the shoulder `S`, the elbow `E` and the wrist `W` at the origins of the moving frames of
/// joints 2, 4 and 6 ([`Chain::link_frames`]; for the Panda and the KUKA iiwa these lie on the
/// shoulder, elbow and wrist axes), `u = (W − S)/|W − S|`: ψ is the angle, about `u`, from the
/// reference plane through `S`, `W` and the base's z axis to the arm plane through `S`, `E`,
/// `W` (Shimizu et al. 2008, *IEEE T-RO* 24(5), the usual parameter of a 7-joint arm's
/// self-motion). ψ = 0 with the elbow on the side of the base's +z, ±π below. Where `u` is
/// along the base's z axis the reference plane uses the base's x axis instead.
///
/// # Examples
/// ```
/// let panda = kinematics::preset::load("panda").unwrap();
/// let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// let psi = kinematics::redundancy::arm_angle(&panda, &ready).unwrap().unwrap();
/// assert!(psi.abs() < 1e-9, "the ready pose's elbow is straight above: {psi}");
/// ```
pub fn arm_angle(chain: &Chain, q: &[f64]) -> Result<Option<f64>> {
    if chain.dof() != 7 {
        chain.check_q(q)?;
        return Ok(None);
    }
    let frames = chain.link_frames(q)?;
    let at = |i: usize| frames[i].translation.vector;
    let (s, e, w) = (at(2), at(4), at(6));
    let sw = w - s;
    let Some(u) = sw.try_normalize(1e-12) else {
        return Ok(None);
    };
    let base = chain.base().rotation;
    let perpendicular = |v: Vector3| v - u * u.dot(&v);
    let mut reference = perpendicular(base * Vector3::z());
    if reference.norm() < 1e-9 {
        reference = perpendicular(base * Vector3::x());
    }
    let elbow = perpendicular(e - s);
    if elbow.norm() < 1e-12 {
        return Ok(None);
    }
    Ok(Some(
        u.dot(&reference.cross(&elbow)).atan2(reference.dot(&elbow)),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Panda's q3 swings the elbow about the upper arm: the arm angle changes with q3 and
    /// not with q7 (the flange turns, the elbow stays).
    #[test]
    fn arm_angle_follows_the_elbow_not_the_flange() {
        let panda = crate::preset::load("panda").unwrap();
        let q = [0.3, -0.5, 0.2, -2.0, 0.1, 1.6, 0.4];
        let a = arm_angle(&panda, &q).unwrap().unwrap();
        let mut q7 = q;
        q7[6] += 1.0;
        assert!((arm_angle(&panda, &q7).unwrap().unwrap() - a).abs() < 1e-12);
        let mut q3 = q;
        q3[2] += 0.3;
        assert!((arm_angle(&panda, &q3).unwrap().unwrap() - a).abs() > 0.05);
    }

    /// Mirroring the arm in the base's xz plane (q1, q3, q5, q7 negated) negates the angle.
    #[test]
    fn mirrored_arm_has_the_opposite_angle() {
        let panda = crate::preset::load("panda").unwrap();
        let q = [0.3, -0.5, 0.2, -2.0, 0.1, 1.6, 0.4];
        let m = [-0.3, -0.5, -0.2, -2.0, -0.1, 1.6, -0.4];
        let a = arm_angle(&panda, &q).unwrap().unwrap();
        let b = arm_angle(&panda, &m).unwrap().unwrap();
        assert!(a.abs() > 0.01);
        assert!((a + b).abs() < 1e-12, "{a} vs {b}");
    }

    /// A 6-joint arm has no arm angle.
    #[test]
    fn six_joint_arm_has_none() {
        let ur = crate::preset::load("ur5e").unwrap();
        assert_eq!(arm_angle(&ur, &[0.0; 6]).unwrap(), None);
    }
}
