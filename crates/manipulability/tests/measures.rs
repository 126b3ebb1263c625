//! Scalar measures against hand computations on a planar two-link arm.

use manipulability::{force_capacity_general, yoshikawa_general};
use nalgebra::{DMatrix, DVector};

/// Planar two-link arm, tip `(l1 c1 + l2 c12, l1 s1 + l2 s12)`:
/// `J = [[−l1 s1 − l2 s12, −l2 s12], [l1 c1 + l2 c12, l2 c12]]`.
fn two_link(l1: f64, l2: f64, q1: f64, q2: f64) -> DMatrix<f64> {
    let (s1, c1) = q1.sin_cos();
    let (s12, c12) = (q1 + q2).sin_cos();
    DMatrix::from_row_slice(
        2,
        2,
        &[-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12],
    )
}

#[test]
fn yoshikawa_of_a_two_link_arm_is_l1_l2_sin_q2() {
    for &(q1, q2) in &[(0.3, 0.7), (-1.0, 2.0), (2.0, -0.4), (0.0, 0.0)] {
        let m = yoshikawa_general(&two_link(0.4, 0.3, q1, q2));
        assert!(
            (m - 0.4 * 0.3 * f64::sin(q2).abs()).abs() < 1e-12,
            "{q1} {q2}: {m}"
        );
    }
}

/// At q = (0, 90°) the arm is an L: J = [[−l2, −l2], [l1, 0]]. A force along +x loads the
/// joints with Jᵀ·x = (−l2, −l2): with τ_max = (10, 4) N·m the capacity is min(10/l2, 4/l2).
/// Along +y: Jᵀ·y = (l1, 0): only joint 1 feels it, capacity 10/l1.
#[test]
fn force_capacity_of_a_two_link_arm_by_hand() {
    let (l1, l2) = (0.4, 0.3);
    let j = two_link(l1, l2, 0.0, std::f64::consts::FRAC_PI_2);
    let tau = [10.0, 4.0];
    let fx = force_capacity_general(&j, &DVector::from_vec(vec![1.0, 0.0]), &tau).unwrap();
    assert!((fx - 4.0 / l2).abs() < 1e-9, "{fx}");
    let fy = force_capacity_general(&j, &DVector::from_vec(vec![0.0, 2.0]), &tau).unwrap();
    // A zero direction or a missing torque limit is an error, not a number.
    assert!(force_capacity_general(&j, &DVector::from_vec(vec![0.0, 0.0]), &tau).is_err());
    assert!(force_capacity_general(&j, &DVector::from_vec(vec![1.0, 0.0]), &tau[..1]).is_err());
    assert!((fy - 10.0 / l1).abs() < 1e-9, "{fy}");
}
