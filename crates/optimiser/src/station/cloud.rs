//! The cloud of 18 hand poses around the patient (thesis §3.1, Tables 10–11, `workspace`,
//! `orientation_arm_ik`; docs/models.md §4).

use kinematics::human::{SegmentLengths, Side};
use kinematics::{Matrix3, Pose, Rotation3, Translation3, Vector3};

/// Labels of the 18 poses: A…I on the outer shell (r1), A′…I′ on the inner one (r2).
pub const LABELS: [&str; 18] = [
    "A", "B", "C", "D", "E", "F", "G", "H", "I", "A'", "B'", "C'", "D'", "E'", "F'", "G'", "H'",
    "I'",
];

/// (polar θ, azimuth φ) in degrees of A…I (thesis Table 10).
pub const ANGLES_DEG: [(f64, f64); 9] = [
    (90.0, 90.0),
    (70.0, 90.0),
    (110.0, 90.0),
    (90.0, 60.0),
    (70.0, 60.0),
    (110.0, 60.0),
    (90.0, 120.0),
    (70.0, 120.0),
    (110.0, 120.0),
];

/// Outer radius as a fraction of the full limb length (thesis: 5/6, "83 %").
pub const OUTER_RADIUS: f64 = 5.0 / 6.0;
/// Inner radius as a fraction of the full limb length.
pub const INNER_RADIUS: f64 = 0.5;

/// One target pose of the hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandTarget {
    /// `A` … `I'`.
    pub label: &'static str,
    /// Desired hand pose in the patient frame.
    pub pose: Pose,
}

/// The hand orientation for azimuth φ: `R0` (columns n = (0,1,0), o = (−1,0,0), a = (0,0,1))
/// for φ = 90°, `R0·Rz(φ − 90°)` otherwise (−30° at φ = 60°, +30° at φ = 120°).
pub fn hand_rotation(azimuth_deg: f64) -> Rotation3 {
    let r0 = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), (azimuth_deg - 90.0).to_radians());
    Rotation3::from_matrix_unchecked(r0) * rz
}

/// The 18 targets for an arm of the given lengths, in [`LABELS`] order.
///
/// # Behavior
/// `limb = arm + forearm + hand` (the full hand, as the thesis's code does), radii
/// `r1 = 5/6·limb` and `r2 = limb/2`, `x = r sinθ cosφ`, `y = r sinθ sinφ`, `z = r cosθ`.
/// For the left arm the cloud is mirrored in the plane x = 0 (`S·T·S`, `S = diag(−1, 1, 1)`),
/// matching [`kinematics::Chain::mirrored`].
pub fn hand_targets(lengths: &SegmentLengths, side: Side) -> Vec<HandTarget> {
    let limb = lengths.limb();
    let s = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
    let mut out = Vec::with_capacity(18);
    for (shell, radius) in [OUTER_RADIUS * limb, INNER_RADIUS * limb]
        .into_iter()
        .enumerate()
    {
        for (k, &(theta, phi)) in ANGLES_DEG.iter().enumerate() {
            let (t, p) = (theta.to_radians(), phi.to_radians());
            let mut pos = Vector3::new(
                radius * t.sin() * p.cos(),
                radius * t.sin() * p.sin(),
                radius * t.cos(),
            );
            let mut rot = hand_rotation(phi);
            if side == Side::Left {
                pos = s * pos;
                rot = Rotation3::from_matrix_unchecked(s * rot.matrix() * s);
            }
            out.push(HandTarget {
                label: LABELS[shell * 9 + k],
                pose: Pose::from_parts(Translation3::from(pos), rot),
            });
        }
    }
    out
}
