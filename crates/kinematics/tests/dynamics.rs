//! Dynamics against Pinocchio's, and against identities of its own.
//!
//! The goldens (`tests/fixtures/dynamics/*.csv`) were computed by Pinocchio 4.1 (C++, an
//! independent implementation) from the embedded URDFs by `scripts/dynamics-goldens.py`, which
//! says how each state was drawn. Tolerance: every entry within 1e-9 of the largest entry of
//! its Pinocchio vector (or matrix), i.e. 1e-9 relative — double-precision rounding over a few
//! hundred operations is ~1e-13, so the bound leaves room for the summation order only.
mod common;

use common::{random_q, rng};
use kinematics::dynamics::{Wrench, GRAVITY};
use kinematics::inertial::Inertial;
use kinematics::{preset, urdf, Chain, Error, Matrix3, Pose, Rotation3, Vector3};
use rand::Rng;

struct Golden {
    n: usize,
    rows: Vec<Vec<f64>>,
    columns: Vec<String>,
}

impl Golden {
    fn read(name: &str) -> Self {
        let path = format!(
            "{}/tests/fixtures/dynamics/{name}",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let columns: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let n = columns.iter().filter(|c| c.starts_with("tau")).count();
        assert!(rows.iter().all(|r| r.len() == columns.len()));
        Golden { n, rows, columns }
    }

    fn at<'a>(&self, row: &'a [f64], name: &str, len: usize) -> &'a [f64] {
        let i = self.columns.iter().position(|c| c == name).unwrap();
        &row[i..i + len]
    }
}

/// Every entry of `got` within 1e-9 of the largest entry of `want`.
fn assert_close(got: &[f64], want: &[f64], what: &str) {
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let worst = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        worst <= 1e-9 * scale,
        "{what}: {worst:e} of {scale:e}\n{got:?}\n{want:?}"
    );
}

fn embedded_urdf(name: &str) -> Chain {
    let (xml, root, tip) = preset::urdf(name).unwrap();
    urdf::parse(xml, &format!("{name}.urdf"), root, tip).unwrap()
}

fn payload() -> Inertial {
    Inertial::new(
        3.0,
        Vector3::new(0.01, -0.02, 0.05),
        Matrix3::from_diagonal(&Vector3::new(0.004, 0.005, 0.003)),
    )
    .unwrap()
}

fn check_against(golden: &Golden, chain: &Chain, loaded: bool) -> usize {
    let n = golden.n;
    assert_eq!(chain.dof(), n);
    for row in &golden.rows {
        let (q, qd, qdd) = (
            golden.at(row, "q1", n),
            golden.at(row, "qd1", n),
            golden.at(row, "qdd1", n),
        );
        let wrench = if loaded {
            let f = golden.at(row, "fx", 3);
            let m = golden.at(row, "mx", 3);
            Wrench {
                force: Vector3::from_column_slice(f),
                moment: Vector3::from_column_slice(m),
            }
        } else {
            Wrench::ZERO
        };
        let tau = chain
            .inverse_dynamics(q, qd, qdd, &GRAVITY, &wrench)
            .unwrap();
        assert_close(
            &tau,
            golden.at(row, "tau1", n),
            &format!("{} tau at {q:?}", chain.name()),
        );
        let g = chain.gravity_torques(q, &GRAVITY).unwrap();
        assert_close(
            &g,
            golden.at(row, "g1", n),
            &format!("{} g at {q:?}", chain.name()),
        );
        let m = chain.mass_matrix(q).unwrap();
        // Row-major in the file; nalgebra's transpose is row-major in memory.
        assert_close(
            m.transpose().as_slice(),
            golden.at(row, "m1_1", n * n),
            &format!("{} M at {q:?}", chain.name()),
        );
    }
    golden.rows.len()
}

#[test]
fn torques_gravity_and_mass_matrix_equal_pinocchios() {
    for name in ["ur5e", "panda"] {
        let golden = Golden::read(&format!("{name}.csv"));
        assert!(golden.rows.len() >= 1000);
        // The preset and the URDF that carries the same bodies.
        check_against(&golden, &preset::load(name).unwrap(), false);
        check_against(&golden, &embedded_urdf(name), false);
    }
}

#[test]
fn a_payload_and_a_wrench_at_the_tool_equal_pinocchios() {
    let golden = Golden::read("ur5e-loaded.csv");
    for mut chain in [preset::load("ur5e").unwrap(), embedded_urdf("ur5e")] {
        chain.set_payload(payload());
        assert_eq!(check_against(&golden, &chain, true), 300);
    }
}

/// Random `(q, q̇, q̈)` for an identity check.
fn state(chain: &Chain, r: &mut rand_chacha::ChaCha8Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = random_q(chain, r);
    let qd = (0..chain.dof())
        .map(|_| r.random_range(-2.0..2.0))
        .collect();
    let qdd = (0..chain.dof())
        .map(|_| r.random_range(-5.0..5.0))
        .collect();
    (q, qd, qdd)
}

fn loaded_chains() -> Vec<Chain> {
    let mut out = Vec::new();
    for name in ["ur3e", "ur5e", "ur10e", "ur5", "panda"] {
        let mut c = preset::load(name).unwrap();
        out.push(c.clone());
        c.set_payload(payload());
        c.set_base(Pose::from_parts(
            Vector3::new(0.4, -0.3, 0.7).into(),
            Rotation3::from_euler_angles(0.3, -1.1, 0.6),
        ));
        out.push(c);
    }
    out.push(two_arms_in_series());
    out
}

/// Two UR5e arms, the second on the first's flange: 12 joints, beyond the compact capacity
/// the dynamics keeps for arms of up to 8, so that its general path is checked too.
fn two_arms_in_series() -> Chain {
    let arm = preset::load("ur5e").unwrap();
    let mut joints = arm.joints().to_vec();
    let mut second = arm.joints().to_vec();
    second[0].origin = arm.flange() * second[0].origin;
    for j in &mut second {
        j.name = format!("second_{}", j.name);
    }
    joints.extend(second);
    let mut chain = Chain::from_joints("two ur5e", joints, *arm.flange()).unwrap();
    let mut bodies = arm.inertials().unwrap().to_vec();
    bodies.extend_from_slice(arm.inertials().unwrap());
    chain.set_inertials(bodies).unwrap();
    chain.set_payload(payload());
    chain
}

#[test]
fn the_mass_matrix_is_symmetric_positive_definite_and_gives_the_kinetic_energy() {
    let mut r = rng(5);
    for chain in loaded_chains() {
        for _ in 0..200 {
            let (q, qd, qdd) = state(&chain, &mut r);
            let m = chain.mass_matrix(&q).unwrap();
            assert!((m.clone() - m.transpose()).amax() <= 1e-15 * m.amax());
            assert!(m.clone().cholesky().is_some(), "{} at {q:?}", chain.name());
            // ½ q̇ᵀ M q̇ against the link-by-link sum of ½ m v² + ½ ωᵀ I ω.
            let qd_v = nalgebra::DVector::from_column_slice(&qd);
            let from_m = 0.5 * qd_v.dot(&(&m * &qd_v));
            let energy = chain.kinetic_energy(&q, &qd).unwrap();
            assert!(
                (from_m - energy).abs() <= 1e-12 * energy.max(1.0),
                "{from_m} {energy}"
            );
            // τ is affine in q̈ with slope M: τ(q, q̇, q̈) − τ(q, q̇, 0) = M q̈.
            let zero = vec![0.0; chain.dof()];
            let with = chain
                .inverse_dynamics(&q, &qd, &qdd, &GRAVITY, &Wrench::ZERO)
                .unwrap();
            let without = chain
                .inverse_dynamics(&q, &qd, &zero, &GRAVITY, &Wrench::ZERO)
                .unwrap();
            let mq = &m * nalgebra::DVector::from_column_slice(&qdd);
            for i in 0..chain.dof() {
                assert!((with[i] - without[i] - mq[i]).abs() <= 1e-10 * (1.0 + mq.amax()));
            }
        }
    }
}

/// `g = ∂V/∂q`: central differences of the potential energy, step 1e-6 rad (truncation error
/// ~1e-12 · V‴, rounding ~1e-16 · V / 1e-6 = 1e-10 relative); bound 1e-7 of the largest torque.
#[test]
fn gravity_torques_are_the_gradient_of_the_potential_energy() {
    let mut r = rng(6);
    let h = 1e-6;
    for chain in loaded_chains() {
        for _ in 0..100 {
            let q = random_q(&chain, &mut r);
            let g = chain.gravity_torques(&q, &GRAVITY).unwrap();
            let scale = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for i in 0..chain.dof() {
                let (mut up, mut down) = (q.clone(), q.clone());
                up[i] += h;
                down[i] -= h;
                let dv = (chain.potential_energy(&up, &GRAVITY).unwrap()
                    - chain.potential_energy(&down, &GRAVITY).unwrap())
                    / (2.0 * h);
                assert!(
                    (dv - g[i]).abs() <= 1e-7 * scale,
                    "{}: joint {i}: {dv} {}",
                    chain.name(),
                    g[i]
                );
            }
            // The same numbers from the full recursion at rest.
            let zero = vec![0.0; chain.dof()];
            let at_rest = chain
                .inverse_dynamics(&q, &zero, &zero, &GRAVITY, &Wrench::ZERO)
                .unwrap();
            assert_close(&at_rest, &g, "rnea at rest");
        }
    }
}

/// The skew symmetry of `Ṁ − 2C` along `q̇`: `q̇ᵀ C(q, q̇) q̇ = ½ q̇ᵀ Ṁ q̇` (the Coriolis and
/// centrifugal terms do no work beyond the change of kinetic energy), with `C q̇` the torques in
/// zero gravity at `q̈ = 0` and `Ṁ = dM/dt` by central differences along `q̇` (step 1e-6 s).
#[test]
fn the_coriolis_terms_do_no_work_beyond_the_change_of_kinetic_energy() {
    let mut r = rng(7);
    let h = 1e-6;
    for chain in loaded_chains() {
        for _ in 0..100 {
            let (q, qd, _) = state(&chain, &mut r);
            let n = chain.dof();
            let zero = vec![0.0; n];
            let cqd = chain
                .inverse_dynamics(&q, &qd, &zero, &Vector3::zeros(), &Wrench::ZERO)
                .unwrap();
            let step = |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + s * b).collect() };
            let md = (chain.mass_matrix(&step(h)).unwrap() - chain.mass_matrix(&step(-h)).unwrap())
                / (2.0 * h);
            let qd_v = nalgebra::DVector::from_column_slice(&qd);
            let lhs: f64 = qd.iter().zip(&cqd).map(|(a, b)| a * b).sum();
            let rhs = 0.5 * qd_v.dot(&(&md * &qd_v));
            assert!(
                (lhs - rhs).abs() <= 1e-6 * (1.0 + lhs.abs()),
                "{}: {lhs} {rhs}",
                chain.name()
            );
        }
    }
}

/// A base turned by `R` under gravity `g` is the upright base under `Rᵀ g`; a base moved
/// sideways changes nothing.
#[test]
fn gravity_follows_the_mounting() {
    let mut r = rng(8);
    let upright = preset::load("ur5e").unwrap();
    let turn = Rotation3::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.2, -0.4);
    let mut wall = upright.clone();
    wall.set_base(Pose::from_parts(Vector3::new(2.0, -1.0, 0.5).into(), turn));
    for _ in 0..100 {
        let (q, qd, qdd) = state(&upright, &mut r);
        let a = wall
            .inverse_dynamics(&q, &qd, &qdd, &GRAVITY, &Wrench::ZERO)
            .unwrap();
        let b = upright
            .inverse_dynamics(&q, &qd, &qdd, &(turn.inverse() * GRAVITY), &Wrench::ZERO)
            .unwrap();
        assert_close(&a, &b, "turned base");
    }
}

#[test]
fn torques_of_a_robot_without_inertials_are_refused_by_name() {
    let thesis = preset::load("ur5e-thesis").unwrap();
    let e = thesis.gravity_torques(&[0.0; 6], &GRAVITY).unwrap_err();
    assert!(matches!(e, Error::MissingInertials { .. }));
    assert!(
        e.to_string().contains("ur5e-thesis") && e.to_string().contains("inertials"),
        "{e}"
    );
    let ur5e = preset::load("ur5e").unwrap();
    assert!(matches!(
        ur5e.gravity_torques(&[0.0; 5], &GRAVITY),
        Err(Error::JointCount {
            expected: 6,
            got: 5
        })
    ));
    let mut short = [0.0; 5];
    assert!(ur5e
        .gravity_torques_into(&[0.0; 6], &GRAVITY, &mut short)
        .is_err());
}
