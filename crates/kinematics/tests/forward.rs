//! Forward kinematics and Jacobians of every preset.
mod common;

use common::{pose_gap, random_q, rng};
use kinematics::{human::HumanArm, human::Side, preset, Chain, DhConvention, Pose};

fn all_chains() -> Vec<Chain> {
    let mut chains: Vec<Chain> = preset::all()
        .unwrap()
        .into_iter()
        .map(|p| p.chain)
        .collect();
    chains.push(
        HumanArm::from_height(1.70, Side::Right)
            .unwrap()
            .chain()
            .unwrap(),
    );
    chains.push(
        HumanArm::from_height(1.70, Side::Left)
            .unwrap()
            .chain()
            .unwrap(),
    );
    chains
}

/// The folded joint form must equal the textbook product of DH matrices: the presets' twists
/// (0 and ±90°, which FK applies as exact quarter turns) with their own tools, a translation and
/// a general rotated tool (the tip's general product).
#[test]
fn folded_chain_equals_product_of_dh_matrices() {
    let mut r = rng(11);
    let rotated = Pose::from_parts(
        kinematics::Translation3::new(0.01, -0.02, 0.15),
        kinematics::Rotation3::from_euler_angles(0.3, -0.2, 0.7),
    );
    for p in preset::all().unwrap() {
        let dh = p.chain.dh().unwrap().clone();
        let tools = [*p.chain.tool(), Pose::translation(0.0, 0.0, 0.12), rotated];
        for tool in tools {
            let mut chain = p.chain.clone();
            chain.set_tool(tool);
            for _ in 0..100 {
                let q = random_q(&chain, &mut r);
                let mut t = *chain.base();
                for (row, &v) in dh.rows.iter().zip(&q) {
                    t *= row.transform(dh.convention, v);
                }
                t = t * dh.flange * tool;
                let (dp, dr) = pose_gap(&t, &chain.fk(&q).unwrap());
                assert!(dp < 1e-12 && dr < 1e-12, "{}: {dp} {dr}", p.name);
            }
        }
    }
}

#[test]
fn jacobian_matches_central_finite_differences() {
    let mut r = rng(12);
    let h = 1e-6;
    for chain in all_chains() {
        for _ in 0..50 {
            let q = random_q(&chain, &mut r);
            let j = chain.jacobian(&q).unwrap();
            for i in 0..chain.dof() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[i] += h;
                qm[i] -= h;
                let (tp, tm) = (chain.fk(&qp).unwrap(), chain.fk(&qm).unwrap());
                let dp = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                // Angular velocity: the rotation vector of R(q+h) R(q−h)ᵀ over 2h.
                let w =
                    kinematics::rotation_vector(&(tp.rotation * tm.rotation.inverse())) / (2.0 * h);
                for k in 0..3 {
                    assert!(
                        (j[(k, i)] - dp[k]).abs() < 1e-6,
                        "{} linear col {i}",
                        chain.name()
                    );
                    assert!(
                        (j[(k + 3, i)] - w[k]).abs() < 1e-6,
                        "{} angular col {i}",
                        chain.name()
                    );
                }
            }
        }
    }
}

#[test]
fn link_frames_end_with_the_tool_pose_and_start_at_the_base() {
    let mut r = rng(13);
    for chain in all_chains() {
        let q = random_q(&chain, &mut r);
        let frames = chain.link_frames(&q).unwrap();
        assert_eq!(frames.len(), chain.dof() + 2);
        assert!(pose_gap(&frames[0], chain.base()).0 < 1e-15);
        let (dp, dr) = pose_gap(frames.last().unwrap(), &chain.fk(&q).unwrap());
        assert!(dp < 1e-15 && dr < 1e-15);
    }
}

#[test]
fn wrong_joint_count_is_an_error_not_a_panic() {
    let chain = preset::load("ur5e").unwrap();
    assert!(chain.fk(&[0.0; 5]).is_err());
    assert!(chain.jacobian(&[0.0; 7]).is_err());
    assert!(chain.check_q(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0]).is_err());
}

/// UR5e at the published zero configuration: the arm lies stretched along −x of the base,
/// tool at (a2 + a3, −(d4 + d6), d1 − d5) with z6 pointing along −y.
#[test]
fn ur5e_zero_configuration_by_hand() {
    let chain = preset::load("ur5e").unwrap();
    let t = chain.fk(&[0.0; 6]).unwrap();
    let p = t.translation.vector;
    let expected = [-0.425 - 0.3922, -(0.1333 + 0.0996), 0.1625 - 0.0997];
    for k in 0..3 {
        assert!((p[k] - expected[k]).abs() < 1e-12, "{p}");
    }
    let z = t.rotation * kinematics::Vector3::z();
    assert!((z - kinematics::Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
}

/// Panda at q = 0 with the flange: x = a4 + a5 + a7 = 0.088, z = 0.333 + 0.316 + 0.384 − 0.107.
#[test]
fn panda_zero_configuration_by_hand() {
    let chain = preset::load("panda").unwrap();
    assert_eq!(chain.dh().unwrap().convention, DhConvention::Modified);
    let p = chain.fk(&[0.0; 7]).unwrap().translation.vector;
    assert!(
        (p.x - 0.088).abs() < 1e-12 && p.y.abs() < 1e-12 && (p.z - 0.926).abs() < 1e-12,
        "{p}"
    );
}

#[test]
fn identity_base_and_tool_are_the_defaults_of_from_dh() {
    let chain = preset::load("ur5").unwrap();
    assert_eq!(*chain.base(), Pose::identity());
    assert_eq!(*chain.tool(), Pose::identity());
}

/// `fk` runs on cached `base·origin₁` and `flange·tool` products, `link_frames` from the base:
/// both must agree for every kind of joint — z-axis revolute (DH), arbitrary-axis revolute
/// (URDF) and prismatic — and with a base and flange set.
#[test]
fn fk_fast_path_agrees_with_link_frames_for_every_joint_kind() {
    use kinematics::{DhRow, DhTable, Joint, JointKind, UnitVector3};
    let table = DhTable {
        convention: DhConvention::Standard,
        rows: vec![
            DhRow::revolute(0.2, 0.1, 0.5, 0.3),
            DhRow::prismatic(0.4, 0.1, 0.05, -0.7, 0.02),
            DhRow::revolute(0.0, 0.3, 1.2, 0.0),
        ],
        flange: Pose::translation(0.0, 0.0, 0.1),
    };
    let dh = Chain::from_dh("mixed", table)
        .unwrap()
        .with_base(Pose::translation(0.1, -0.2, 0.3));
    let joint = |axis: [f64; 3], kind: JointKind, x: f64| Joint {
        name: "j".into(),
        kind,
        origin: Pose::translation(x, 0.05, 0.1),
        axis: UnitVector3::new_normalize(kinematics::Vector3::from(axis)),
        offset: 0.1,
        limits: None,
        max_effort: None,
    };
    let urdf_like = Chain::from_joints(
        "axes",
        vec![
            joint([0.0, 1.0, 0.0], JointKind::Revolute, 0.1),
            joint([1.0, 1.0, 0.0], JointKind::Revolute, 0.2),
            joint([0.0, 0.3, 0.9], JointKind::Prismatic, 0.0),
            joint([0.0, 0.0, -1.0], JointKind::Revolute, 0.3),
        ],
        Pose::translation(0.0, 0.0, 0.05),
    )
    .unwrap();
    let mut r = rng(14);
    for chain in [dh, urdf_like] {
        for _ in 0..200 {
            let q = random_q(&chain, &mut r);
            let (dp, dr) = pose_gap(
                &chain.fk(&q).unwrap(),
                chain.link_frames(&q).unwrap().last().unwrap(),
            );
            assert!(dp < 1e-14 && dr < 1e-14, "{}: {dp} {dr}", chain.name());
        }
    }
}
