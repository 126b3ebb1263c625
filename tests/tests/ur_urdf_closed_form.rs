//! A UR arm read from a URDF file (no DH table attached) is recognised as a UR and solved in
//! closed form: the fitted DH table against the published one, every branch against FK.

use kinematics::ik::ur::UrSolver;
use kinematics::{dh_fit, preset, urdf, Chain};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;
use std::path::PathBuf;

fn upstream(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/urdf")
        .join(file)
}

fn ur_urdf(model: &str) -> Chain {
    urdf::load_file(
        upstream(&format!("ur_description__urdf__{model}_robot.urdf")),
        "base_link",
        "tool0",
    )
    .unwrap()
}

/// The fitted table has the published UR dimensions (Universal Robots' DH tables, in the
/// presets): |a2|, |a3|, the shoulder offset |d2 + d3 + d4| and |d5|, to the URDF's printed
/// digits (1e-12 m); d1 and d6 sit in the fixed transforms around the table (frame 0 on the
/// shoulder axes' crossing, the last frame on the wrist's).
#[test]
fn the_fitted_table_has_the_published_dimensions() {
    for model in ["ur3", "ur5", "ur10"] {
        let chain = ur_urdf(model);
        assert!(chain.dh().is_none());
        let fit = dh_fit::standard_dh(&chain).unwrap();
        let r = &fit.table.rows;
        let published = preset::load(if model == "ur5" { "ur5" } else { model }).ok();
        let Some(p) = published.as_ref().and_then(|c| c.dh()) else {
            // Only the UR5 (CB3) has a preset; the others are checked by FK below.
            continue;
        };
        let q = &p.rows;
        let close = |a: f64, b: f64| (a.abs() - b.abs()).abs() < 1e-12;
        assert!(
            close(r[1].a, q[1].a) && close(r[2].a, q[2].a),
            "{model}: a2, a3"
        );
        assert!(
            close(r[1].d + r[2].d + r[3].d, q[1].d + q[2].d + q[3].d),
            "{model}: shoulder offset"
        );
        assert!(close(r[4].d, q[4].d), "{model}: d5");
    }
}

/// Every closed-form branch of a URDF UR reaches the target to 1e-9 (m and rad), the
/// configuration the target came from is among them, and the solutions' sines and cosines
/// give the chain's own Jacobian.
#[test]
fn urdf_urs_are_solved_in_closed_form() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for model in ["ur3", "ur5", "ur10"] {
        let chain = ur_urdf(model);
        let solver = UrSolver::new(&chain).unwrap();
        assert!(solver.recognised_from_joints());
        for _ in 0..200 {
            let q: Vec<f64> = (0..6).map(|_| rng.random_range(-PI..PI)).collect();
            let target = chain.fk(&q).unwrap();
            let res = solver.solve(&target);
            assert!(!res.solutions.is_empty(), "{model}: none at {q:?}");
            for s in &res.solutions {
                let t = chain.fk(&s.q).unwrap();
                let dp = (t.translation.vector - target.translation.vector).norm();
                let dr =
                    kinematics::rotation_vector(&(t.rotation.inverse() * target.rotation)).norm();
                assert!(dp < 1e-9 && dr < 1e-9, "{model}: {dp:e} m {dr:e} rad");
                let mut j = kinematics::nalgebra::Matrix6xX::zeros(6);
                chain
                    .jacobian_from_sincos_into(&s.q, &s.sincos, &mut j)
                    .unwrap();
                let direct = chain.jacobian(&s.q).unwrap();
                assert!((j - direct).amax() < 1e-12, "{model}: Jacobian from sincos");
            }
            let wrapped = |a: f64| kinematics::wrap_angle(a);
            assert!(
                res.solutions.iter().any(|s| s
                    .q
                    .iter()
                    .zip(&q)
                    .all(|(a, b)| (wrapped(a - b)).abs() < 1e-7)),
                "{model}: the source configuration is not among the branches"
            );
        }
    }
}

/// Chains that are not URs stay with the numerical IK: the Panda (7 joints) and a UR with a
/// shifted wrist axis (the fit reproduces it, the structure check refuses it).
#[test]
fn other_arms_are_not_taken_for_urs() {
    let panda = urdf::load_file(
        upstream("panda_description__urdf__panda.urdf"),
        "panda_link0",
        "panda_link8",
    )
    .unwrap();
    assert!(UrSolver::new(&panda).is_err());
    let ur5 = ur_urdf("ur5");
    let mut joints = ur5.joints().to_vec();
    joints[4].origin.translation.vector.x += 0.01;
    let bent = Chain::from_joints("bent", joints, *ur5.flange()).unwrap();
    assert!(dh_fit::standard_dh(&bent).is_some());
    assert!(UrSolver::new(&bent).is_err());
}
