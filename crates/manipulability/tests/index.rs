//! The alignment index and the ellipsoids.

use manipulability::{alignment_index, Convention, Ellipsoid, EllipsoidPair, Matrix3xX, Vector3};
use nalgebra::{Rotation3, Unit};
use proptest::prelude::*;

fn ellipsoid(axes: [Vector3; 3], semi: [f64; 3]) -> Ellipsoid {
    Ellipsoid {
        axes,
        semi_axes: semi,
    }
}

fn std_axes() -> [Vector3; 3] {
    [Vector3::x(), Vector3::y(), Vector3::z()]
}

/// Thesis Fig. 41 kind (0.2000): equal semi-axes; the longest axes at acos(0.6) = 53.13°, the
/// other two pairs perpendicular. By hand: I = (0.6·1 + 0 + 0) / (1 + 1 + 1) = 0.2.
#[test]
fn nearly_perpendicular_axes_give_0_2() {
    let (c, s) = (0.6, 0.8);
    let b = [
        Vector3::new(c, s, 0.0),
        Vector3::z(),
        Vector3::new(s, -c, 0.0),
    ];
    let i = alignment_index(&ellipsoid(std_axes(), [1.0; 3]), &ellipsoid(b, [1.0; 3]));
    assert!((i - 0.2).abs() < 1e-12, "{i}");
}

/// Thesis Fig. 42 kind (0.5766): longest axes at 45°, the others perpendicular.
/// Semi-axes (1, 0.5, 0.2) and (1, 0.4, 0.13): I = cos45° / (1 + 0.2 + 0.026) = 0.576759.
#[test]
fn longest_axes_at_45_degrees_give_0_5768() {
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let b = [
        Vector3::new(c, c, 0.0),
        Vector3::z(),
        Vector3::new(c, -c, 0.0),
    ];
    let i = alignment_index(
        &ellipsoid(std_axes(), [1.0, 0.5, 0.2]),
        &ellipsoid(b, [1.0, 0.4, 0.13]),
    );
    assert!((i - c / 1.226).abs() < 1e-12, "{i}");
    assert!((i - 0.5766).abs() < 2e-3);
}

/// Thesis Fig. 43 kind (0.9763): every pair nearly parallel. Two flat ellipsoids (third
/// semi-axis 0) turned by 12.5° about their normal: I = cos 12.5° = 0.976296.
#[test]
fn nearly_parallel_axes_give_0_9763() {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 12.5f64.to_radians());
    let b = std_axes().map(|a| r * a);
    let i = alignment_index(
        &ellipsoid(std_axes(), [1.0, 0.6, 0.0]),
        &ellipsoid(b, [1.0, 0.7, 0.0]),
    );
    assert!((i - 12.5f64.to_radians().cos()).abs() < 1e-12, "{i}");
    assert!((i - 0.9763).abs() < 1e-4);
}

#[test]
fn null_ellipsoid_gives_zero_not_nan() {
    let z = ellipsoid(std_axes(), [0.0; 3]);
    assert_eq!(alignment_index(&z, &z), 0.0);
    let jp = Matrix3xX::zeros(6);
    let pair = EllipsoidPair::from_translational(&jp, Convention::Thesis);
    for e in [pair.velocity, pair.force] {
        assert!(e.semi_axes.iter().all(|v| v.is_finite() && *v == 0.0));
        assert_eq!(e.normalised().semi_axes, [0.0; 3]);
    }
}

/// Jp = diag(2, 1, 0.5): M = diag(4, 1, 0.25). Thesis force semi-axes sqrt(μ) = (2, 1, 0.5)
/// along x, y, z; thesis velocity 1/sqrt(μ) = (2, 1, 0.5) along z, y, x. Textbook swaps names.
#[test]
fn semi_axes_by_hand_in_both_conventions() {
    let jp = Matrix3xX::from_column_slice(&[2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5]);
    let t = EllipsoidPair::from_translational(&jp, Convention::Thesis);
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    assert!(close(t.force.semi_axes, [2.0, 1.0, 0.5]));
    assert!((t.force.axes[0].x.abs() - 1.0).abs() < 1e-12);
    assert!(close(t.velocity.semi_axes, [2.0, 1.0, 0.5]));
    assert!((t.velocity.axes[0].z.abs() - 1.0).abs() < 1e-12);
    let b = EllipsoidPair::from_translational(&jp, Convention::Textbook);
    assert_eq!(b.velocity, t.force);
    assert_eq!(b.force, t.velocity);
    assert!((t.force.normalised().semi_axes[2] - 0.25).abs() < 1e-15);
    assert!((t.force.isotropy() - 0.25).abs() < 1e-15);
}

/// Rank-deficient Jp (one direction missing): the velocity (inverse) semi-axis of the missing
/// direction is 0 (pseudo-inverse), not infinite, and is ordered last.
#[test]
fn singular_jacobian_uses_the_pseudo_inverse() {
    let jp = Matrix3xX::from_column_slice(&[1.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
    let t = EllipsoidPair::from_translational(&jp, Convention::Thesis);
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    assert!(
        close(t.force.semi_axes, [2.0, 1.0, 0.0]),
        "{:?}",
        t.force.semi_axes
    );
    assert!(
        close(t.velocity.semi_axes, [1.0, 0.5, 0.0]),
        "{:?}",
        t.velocity.semi_axes
    );
    assert!((t.velocity.axes[2].z.abs() - 1.0).abs() < 1e-12);
}

/// Rank 1 (two directions missing): one non-zero semi-axis of each kind, first, along the
/// one direction Jp spans.
#[test]
fn rank_one_jacobian_keeps_its_one_axis_first() {
    let jp = Matrix3xX::from_column_slice(&[0.0, 0.0, 0.5, 0.0, 0.0, -1.5]);
    let t = EllipsoidPair::from_translational(&jp, Convention::Thesis);
    let mu: f64 = 0.25 + 2.25;
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    assert!(
        close(t.force.semi_axes, [mu.sqrt(), 0.0, 0.0]),
        "{:?}",
        t.force.semi_axes
    );
    assert!(
        close(t.velocity.semi_axes, [1.0 / mu.sqrt(), 0.0, 0.0]),
        "{:?}",
        t.velocity.semi_axes
    );
    assert!((t.force.axes[0].z.abs() - 1.0).abs() < 1e-12);
    assert!((t.velocity.axes[0].z.abs() - 1.0).abs() < 1e-12);
}

fn arb_jp() -> impl Strategy<Value = Matrix3xX> {
    prop::collection::vec(-1.0f64..1.0, 18).prop_map(|v| Matrix3xX::from_column_slice(&v))
}

fn arb_rotation() -> impl Strategy<Value = Rotation3<f64>> {
    (prop::array::uniform3(-1.0f64..1.0), -3.0f64..3.0).prop_filter_map(
        "non-zero axis",
        |(a, ang)| {
            let v = Vector3::from(a);
            (v.norm() > 1e-3).then(|| Rotation3::from_axis_angle(&Unit::new_normalize(v), ang))
        },
    )
}

fn rotated(e: &Ellipsoid, r: &Rotation3<f64>) -> Ellipsoid {
    Ellipsoid {
        axes: e.axes.map(|a| r * a),
        semi_axes: e.semi_axes,
    }
}

proptest! {
    #[test]
    fn index_is_within_0_and_1(a in arb_jp(), b in arb_jp()) {
        for conv in [Convention::Thesis, Convention::Textbook] {
            let (ea, eb) = (EllipsoidPair::from_translational(&a, conv), EllipsoidPair::from_translational(&b, conv));
            for (x, y) in [(ea.velocity, eb.velocity), (ea.force, eb.force)] {
                let i = alignment_index(&x.normalised(), &y.normalised());
                prop_assert!((0.0..=1.0).contains(&i), "{}", i);
            }
        }
    }

    #[test]
    fn identical_ellipsoids_give_one(a in arb_jp()) {
        let e = EllipsoidPair::from_translational(&a, Convention::Thesis).velocity.normalised();
        prop_assert!((alignment_index(&e, &e) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn invariant_under_a_common_rotation(a in arb_jp(), b in arb_jp(), r in arb_rotation()) {
        let ea = EllipsoidPair::from_translational(&a, Convention::Thesis).force.normalised();
        let eb = EllipsoidPair::from_translational(&b, Convention::Thesis).force.normalised();
        let i0 = alignment_index(&ea, &eb);
        let i1 = alignment_index(&rotated(&ea, &r), &rotated(&eb, &r));
        prop_assert!((i0 - i1).abs() < 1e-12);
    }

    #[test]
    fn symmetric_in_its_arguments(a in arb_jp(), b in arb_jp()) {
        let ea = EllipsoidPair::from_translational(&a, Convention::Thesis).velocity.normalised();
        let eb = EllipsoidPair::from_translational(&b, Convention::Thesis).velocity.normalised();
        prop_assert!((alignment_index(&ea, &eb) - alignment_index(&eb, &ea)).abs() < 1e-15);
    }

    #[test]
    fn flipping_an_axis_changes_nothing(a in arb_jp(), b in arb_jp(), k in 0usize..3) {
        let ea = EllipsoidPair::from_translational(&a, Convention::Thesis).velocity.normalised();
        let eb = EllipsoidPair::from_translational(&b, Convention::Thesis).velocity.normalised();
        let mut flipped = ea;
        flipped.axes[k] = -flipped.axes[k];
        prop_assert!((alignment_index(&ea, &eb) - alignment_index(&flipped, &eb)).abs() < 1e-15);
    }

    /// The ellipsoid of a rotated Jacobian is the rotated ellipsoid (frame covariance).
    #[test]
    fn ellipsoid_follows_the_frame(a in arb_jp(), r in arb_rotation()) {
        let e = EllipsoidPair::from_translational(&a, Convention::Thesis).force;
        let er = EllipsoidPair::from_translational(&(r.matrix() * &a), Convention::Thesis).force;
        for i in 0..3 {
            prop_assert!((e.semi_axes[i] - er.semi_axes[i]).abs() < 1e-9 * (1.0 + e.semi_axes[0]));
        }
    }
}
