//! The patient's arm as a load: segment masses and centres of mass from body mass, and the
//! force at the hand that holds the arm up.
//!
//! **Segments** (Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., 2009,
//! Table 4.1; `data/anthropometry.md`): the upper arm weighs 0.028 of the body mass M, its centre
//! 0.436 of its length from the shoulder; the forearm 0.016 M, 0.430 from the elbow; the hand
//! 0.006 M, 0.506 of its length from the wrist. Each is a point mass (no rotational inertia:
//! the load is for the robot's gravity torques, where only mass and centre count) on the link of
//! the 7-joint arm it moves with: the upper arm after the shoulder's three joints, the forearm
//! after the elbow's two, the hand after the wrist's two.
//!
//! **Body mass** when not measured: [`body_mass_from_height`], a body-mass index of
//! [`DEFAULT_BMI`] (22 kg/m², inside the WHO's normal range 18.5–25).
//!
//! **The force that holds the arm** ([`support_force`]): with the robot pushing the hand with
//! `F` (world axes), the patient's joints must give `τ = g(q) − J_v(q)ᵀ F` to hold still (g the
//! arm's gravity torques, J_v the linear rows of its hand Jacobian). The support is the `F`
//! that leaves the least of that, `argmin ‖g − J_vᵀ F‖` (least squares, SVD): a passive arm
//! resting on the handle. What it cannot cancel (7 torques, 3 force components) the patient's
//! shoulder carries; for the hand alone (a point mass at the grip) it is exactly the hand's
//! weight.

use crate::human::HumanArm;
use crate::inertial::Inertial;
use crate::{dynamics::GRAVITY, Chain, Error, Result, Vector3};

/// Mass fractions of the body mass: upper arm, forearm, hand (Winter 2009, Table 4.1).
pub const SEGMENT_MASS_FRACTIONS: [f64; 3] = [0.028, 0.016, 0.006];

/// Centres of mass as fractions of each segment's length from its proximal end: shoulder,
/// elbow, wrist (Winter 2009, Table 4.1).
pub const SEGMENT_COM_FRACTIONS: [f64; 3] = [0.436, 0.430, 0.506];

/// The body masses accepted (kg).
pub const BODY_MASS_RANGE: (f64, f64) = (20.0, 300.0);

/// The body-mass index assumed when only the height is known (kg/m²).
pub const DEFAULT_BMI: f64 = 22.0;

/// The 7-joint arm's link frames (of [`Chain::link_frames`]) the segments move with: after
/// joint 3 (shoulder rotation), joint 5 (elbow pronation) and joint 7 (wrist deviation).
const SEGMENT_FRAMES: [usize; 3] = [3, 5, 7];

/// Body mass from height at [`DEFAULT_BMI`]: `22 h²` kg.
///
/// # Examples
/// ```
/// let m = kinematics::limb_load::body_mass_from_height(1.70);
/// assert!((m - 63.58).abs() < 1e-9);
/// ```
pub fn body_mass_from_height(height_m: f64) -> f64 {
    DEFAULT_BMI * height_m * height_m
}

/// Checks a body mass against [`BODY_MASS_RANGE`].
///
/// # Errors
/// [`Error::InvalidValue`] for `mass_kg` (non-finite or outside the range).
pub fn check_body_mass(mass_kg: f64) -> Result<()> {
    let (lo, hi) = BODY_MASS_RANGE;
    if mass_kg.is_finite() && (lo..=hi).contains(&mass_kg) {
        Ok(())
    } else {
        Err(Error::InvalidValue {
            field: "mass_kg".into(),
            reason: format!("{mass_kg} kg is outside {lo}–{hi} kg"),
        })
    }
}

impl HumanArm {
    /// The arm's chain carrying its segments for a patient of `body_mass_kg` (module docs).
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for a body mass outside [`BODY_MASS_RANGE`].
    ///
    /// # Examples
    /// ```
    /// use kinematics::{dynamics::GRAVITY, human::{HumanArm, Side}};
    /// let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
    /// let chain = arm.loaded_chain(70.0).unwrap();
    /// let total: f64 = chain.inertials().unwrap().iter().map(|b| b.mass).sum();
    /// assert!((total - 0.05 * 70.0).abs() < 1e-12); // 2.8 + 1.6 + 0.6 % of the body
    /// // Hanging straight down, gravity turns no joint.
    /// let g = chain.gravity_torques(&[0.0; 7], &GRAVITY).unwrap();
    /// assert!(g.iter().all(|t| t.abs() < 1e-12));
    /// ```
    pub fn loaded_chain(&self, body_mass_kg: f64) -> Result<Chain> {
        check_body_mass(body_mass_kg)?;
        let mut chain = self.chain()?;
        // The segment ends at any posture (the zero one), each centre then expressed in the
        // frame that carries it, where it stays.
        let frames = chain.link_frames(&[0.0; 7])?;
        let point = |i: usize| frames[i].translation.vector;
        let (shoulder, elbow, wrist, grip) = (point(3), point(4), point(6), point(8));
        let along_hand = (grip - wrist).normalize() * self.lengths.hand();
        let ends = [
            (shoulder, elbow - shoulder),
            (elbow, wrist - elbow),
            (wrist, along_hand),
        ];
        let mut bodies = vec![Inertial::ZERO; 7];
        for (k, (from, along)) in ends.iter().enumerate() {
            let centre = from + along * SEGMENT_COM_FRACTIONS[k];
            let frame = &frames[SEGMENT_FRAMES[k]];
            let local = frame.inverse_transform_point(&centre.into()).coords;
            bodies[SEGMENT_FRAMES[k] - 1] =
                Inertial::point(SEGMENT_MASS_FRACTIONS[k] * body_mass_kg, local);
        }
        chain.set_inertials(bodies)?;
        Ok(chain)
    }
}

/// The force (N, world axes) a support at the tool exerts on a chain with inertials to hold it
/// at `q` under [`GRAVITY`]: `argmin_F ‖g(q) − J_v(q)ᵀ F‖` (module docs).
///
/// # Errors
/// [`Error::MissingInertials`]; [`Error::JointCount`].
///
/// # Examples
/// ```
/// use kinematics::{human::{HumanArm, Side}, limb_load::support_force};
/// let arm = HumanArm::from_height(1.70, Side::Right).unwrap().loaded_chain(70.0).unwrap();
/// // The arm held out forward (shoulder flexed 90°): the support pushes up.
/// let f = support_force(&arm, &[90f64.to_radians(), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
/// assert!(f.z > 10.0);
/// ```
pub fn support_force(chain: &Chain, q: &[f64]) -> Result<Vector3> {
    let g = nalgebra::DVector::from_vec(chain.gravity_torques(q, &GRAVITY)?);
    let j = chain.jacobian(q)?;
    let jvt = j.fixed_rows::<3>(0).transpose();
    let svd = jvt.svd(true, true);
    let tolerance = 1e-9 * svd.singular_values.max().max(f64::MIN_POSITIVE);
    let f = svd.solve(&g, tolerance).map_err(|e| Error::InvalidValue {
        field: "support_force".into(),
        reason: e.to_string(),
    })?;
    Ok(Vector3::new(f[0], f[1], f[2]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::Side;

    fn arm(side: Side) -> HumanArm {
        HumanArm::from_height(1.75, side).unwrap()
    }

    /// With only the hand's mass (a point at the grip) the support cancels every torque: it
    /// is the hand's weight, straight up, at any posture the Jacobian has full rank.
    #[test]
    fn the_hand_alone_is_held_by_its_weight() {
        let mut chain = arm(Side::Right).loaded_chain(80.0).unwrap();
        let mut bodies = chain.inertials().unwrap().to_vec();
        bodies[2] = Inertial::ZERO;
        bodies[4] = Inertial::ZERO;
        chain.set_inertials(bodies.clone()).unwrap();
        let weight = bodies[6].mass * 9.81;
        for q in [
            [0.3, 0.2, -0.4, 0.9, 0.5, 0.2, -0.3],
            [1.2, -0.3, 0.5, 1.4, 0.9, -0.2, 0.1],
        ] {
            let f = support_force(&chain, &q).unwrap();
            assert!(
                (f - Vector3::new(0.0, 0.0, weight)).norm() < 1e-9 * weight,
                "{f}"
            );
        }
    }

    /// The arm held straight out forward, horizontally: one force at the grip cannot cancel
    /// the shoulder's, the elbow's and the wrist's torques at once, so the least-squares
    /// support lies between the hand's weight and the whole arm's, straight up.
    #[test]
    fn a_horizontal_arm_is_held_by_part_of_its_weight() {
        let chain = arm(Side::Right).loaded_chain(80.0).unwrap();
        let q = [90f64.to_radians(), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let f = support_force(&chain, &q).unwrap();
        let masses: Vec<f64> = chain.inertials().unwrap().iter().map(|b| b.mass).collect();
        let (hand, whole) = (masses[6] * 9.81, masses.iter().sum::<f64>() * 9.81);
        assert!(f.z > hand && f.z < whole, "{f}");
        assert!(f.x.abs() < 1e-9, "{f}");
    }

    /// The left arm is the right arm's mirror image in x: the same support, x negated.
    #[test]
    fn the_left_arm_mirrors_the_right() {
        let q = [0.7, 0.4, -0.3, 1.0, 0.2, 0.1, 0.2];
        let right = support_force(&arm(Side::Right).loaded_chain(70.0).unwrap(), &q).unwrap();
        let left = support_force(&arm(Side::Left).loaded_chain(70.0).unwrap(), &q).unwrap();
        assert!(
            (right - Vector3::new(-left.x, left.y, left.z)).norm() < 1e-9,
            "{right} {left}"
        );
    }

    #[test]
    fn body_mass_outside_the_range_is_refused() {
        for m in [19.9, 300.1, f64::NAN, -70.0] {
            let e = arm(Side::Right).loaded_chain(m).unwrap_err().to_string();
            assert!(e.contains("mass_kg"), "{e}");
        }
    }
}
