//! The torque check (docs/loads.md) against an independent computation and on the clinic
//! scenarios.

use kinematics::dynamics::{Wrench, GRAVITY};
use kinematics::inertial::Inertial;
use kinematics::{Matrix6xX, Vector3};
use optimiser::layout::Scenario;

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "test.toml").unwrap()
}

const CLINIC: &str = include_str!("../data/scenarios/clinic-h170.toml");
const STRICT: &str = include_str!("../data/scenarios/clinic-h170-100kg-strict.toml");

/// Every closed pose's verdict equals the full Newton–Euler torques (RNEA at rest, the
/// wrench applied at the tool) over the six directions, min over joints of 1 − |τ|/τ_max;
/// the check itself takes g(q) + J_vᵀ F. The support force comes from the arm model alone.
#[test]
fn each_verdict_is_the_newton_euler_torques_against_the_limits() {
    let mut s = scenario(CLINIC);
    s.station.payload_kg = 1.2;
    s.station.payload_com_m = [0.0, 0.01, 0.05];
    let station = s.station().unwrap();
    let check = station.torques().unwrap();
    let mut robot = station.robot().clone();
    robot.set_payload(Inertial::point(1.2, Vector3::new(0.0, 0.01, 0.05)));
    let limits = robot.torque_limits().unwrap();
    let base = Vector3::new(-0.1418, 1.1403, 0.0032);
    let e = station.evaluate(&base).unwrap();
    let mut checked = 0;
    for (k, p) in e.poses.iter().enumerate() {
        let Some(v) = &p.torque else {
            assert!(!p.closed);
            continue;
        };
        let zero = vec![0.0; robot.dof()];
        let mut worst = f64::INFINITY;
        for d in [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            -Vector3::y(),
            Vector3::z(),
            -Vector3::z(),
        ] {
            let w = Wrench::force(check.support_forces()[k] + d * 50.0);
            let tau = robot
                .inverse_dynamics(&p.robot_q, &zero, &zero, &GRAVITY, &w)
                .unwrap();
            for (t, l) in tau.iter().zip(&limits) {
                worst = worst.min(1.0 - t.abs() / l);
            }
        }
        assert!(
            (v.margin - worst).abs() < 1e-12,
            "pose {}: {} {worst}",
            p.label,
            v.margin
        );
        checked += 1;
    }
    assert!(checked >= 12, "{checked}");
    let mut jac = Matrix6xX::zeros(robot.dof());
    assert!(check.verdict(99, &e.poses[0].robot_q, &mut jac).is_err());
}

/// The 100 kg patient with 60 % limits loses poses the default patient keeps: those poses are
/// infeasible and score 0, and the quality falls.
#[test]
fn a_heavier_patient_and_stricter_limits_lose_poses() {
    let base = Vector3::new(-0.1418, 1.1403, 0.0032);
    let default = scenario(CLINIC).station().unwrap().evaluate(&base).unwrap();
    let strict = scenario(STRICT).station().unwrap().evaluate(&base).unwrap();
    assert_eq!(default.torque_limited_poses(), 0);
    assert!(
        strict.torque_limited_poses() >= 2,
        "{}",
        strict.torque_limited_poses()
    );
    for (a, b) in default.poses.iter().zip(&strict.poses) {
        let (Some(ta), Some(tb)) = (&a.torque, &b.torque) else {
            continue;
        };
        // The same configuration carries more load; where the check moved the robot to
        // another branch, that branch is within the limits.
        if a.robot_q == b.robot_q {
            assert!(tb.margin < ta.margin);
        } else {
            assert!(tb.within_limits || b.feasible == Some(false));
        }
        if !tb.within_limits {
            assert_eq!((b.velocity, b.force, b.feasible), (0.0, 0.0, Some(false)));
        }
    }
    assert!(strict.scores.force < default.scores.force);
}

/// Half the arm carried by the robot lies between none and all of it, margin-wise; without an
/// exercise force or the arm, only the robot's own weight is left.
#[test]
fn the_limb_support_share_scales_the_arms_load() {
    let base = Vector3::new(-0.1418, 1.1403, 0.0032);
    let margin = |support: f64, force: f64| {
        let mut s = scenario(CLINIC);
        s.station.limb_support = support;
        s.station.exercise_force_n = force;
        let station = s.station().unwrap();
        let e = station.evaluate(&base).unwrap();
        let f = station.torques().unwrap().support_forces()[0];
        (e.least_torque_margin().unwrap().1.margin, f)
    };
    let (none, f0) = margin(0.0, 50.0);
    let (half, f_half) = margin(0.5, 50.0);
    let (all, f1) = margin(1.0, 50.0);
    assert!(all < none, "{all} {half} {none}");
    assert_eq!(f0, Vector3::zeros());
    assert!((f_half * 2.0 - f1).norm() < 1e-12);
    let (bare, _) = margin(0.0, 0.0);
    assert!(bare > none && bare < 1.0);
}

#[test]
fn bad_loads_name_the_field() {
    for (edit, field) in [
        ("[patient]\nheight = 1.70\nmass_kg = 350\n", "patient.mass_kg"),
        ("[station]\ntorque = \"check\"\nlimb_support = 1.5\n", "station.limb_support"),
        ("[station]\nexercise_force_n = -5\n", "station.exercise_force_n"),
        ("[station]\npayload_kg = -1\n", "station.payload_kg"),
        (
            "[robot]\npreset = \"ur5e\"\n[station]\ntorque = \"check\"\npayload_kg = 6\n",
            "rated payload of 5 kg",
        ),
        (
            "[robot]\npreset = \"ur5e\"\n[station]\ntorque = \"check\"\ntorque_limit_nm = [1, 2]\n",
            "station.torque_limit_nm",
        ),
        (
            "[robot]\npreset = \"ur5e\"\n[station]\ntorque = \"check\"\ntorque_limit_nm = [150, 150, 200, 28, 28, 28]\n",
            "above the datasheet's 150 N m",
        ),
        ("[station]\ntorque = \"check\"\n", "robot 'ur5e-thesis' has no link inertials"),
    ] {
        let e = Scenario::from_toml_str(edit, "bad.toml").unwrap_err().to_string();
        assert!(e.starts_with("bad.toml") && e.contains(field), "{edit}: {e}");
    }
}

/// Under the `best` policy a pose is lost to the torques only when no closed-form branch
/// holds the load: brute force over every branch at every pose (collisions off, so that the
/// torques alone decide).
#[test]
fn a_pose_is_lost_only_when_no_branch_holds_the_load() {
    let mut s = scenario(STRICT);
    s.station.collision = optimiser::layout::scenario::CheckMode::Off;
    let station = s.station().unwrap();
    let check = station.torques().unwrap();
    let solver = kinematics::ik::ur::UrSolver::new(station.robot()).unwrap();
    let base = Vector3::new(-0.1418, 1.1403, 0.0032);
    let e = station.evaluate(&base).unwrap();
    let mut jac = Matrix6xX::zeros(6);
    let (mut lost, mut kept) = (0, 0);
    for (k, (p, hp)) in e.poses.iter().zip(station.human_poses()).enumerate() {
        let Some(v) = &p.torque else { continue };
        let target = kinematics::Translation3::from(-base) * hp.robot_target;
        let any_within = solver
            .solve(&target)
            .solutions
            .iter()
            .any(|b| check.verdict(k, &b.q, &mut jac).unwrap().within_limits);
        assert_eq!(v.within_limits, any_within, "pose {}", p.label);
        if v.within_limits {
            kept += 1;
        } else {
            lost += 1;
        }
    }
    assert!(lost > 0 && kept > 0, "{lost} lost, {kept} kept");
}

/// `map --index torque-capacity` against the Newton–Euler torques: at the capacity along a
/// direction some joint is exactly at its limit and none beyond; 0.1 % more puts one beyond.
/// Over every direction: no sampled direction gives less, and the joints' own columns (each
/// joint's worst direction) reach it.
#[test]
fn torque_capacity_is_the_largest_force_the_joints_allow() {
    use optimiser::workspace::MapIndex;
    use rand::{Rng, SeedableRng};
    let panda = kinematics::preset::load("panda").unwrap();
    let limits = panda.torque_limits().unwrap();
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(29);
    let mut jac = Matrix6xX::zeros(7);
    let worst_share = |q: &[f64], f: Vector3| {
        let zero = [0.0; 7];
        let tau = panda
            .inverse_dynamics(q, &zero, &zero, &GRAVITY, &Wrench::force(f))
            .unwrap();
        tau.iter()
            .zip(&limits)
            .map(|(t, l)| t.abs() / l)
            .fold(0.0f64, f64::max)
    };
    let unit = |r: &mut rand_chacha::ChaCha8Rng| loop {
        let v = Vector3::new(
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
        );
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            break v.normalize();
        }
    };
    let mut states = 0;
    for _ in 0..50 {
        let q: Vec<f64> = panda
            .joints()
            .iter()
            .map(|j| {
                let l = j.limits.unwrap();
                r.random_range(l.lower..l.upper)
            })
            .collect();
        if worst_share(&q, Vector3::zeros()) >= 1.0 {
            continue;
        }
        let any = MapIndex::TorqueCapacity(None)
            .value(&panda, &q, &mut jac)
            .unwrap();
        for _ in 0..20 {
            let d = unit(&mut r);
            let cap = MapIndex::TorqueCapacity(Some(d.into()))
                .value(&panda, &q, &mut jac)
                .unwrap();
            assert!(cap >= any - 1e-9 * any.max(1.0), "{cap} < {any}");
            if cap.is_finite() {
                assert!((worst_share(&q, d * cap) - 1.0).abs() < 1e-9);
                assert!(worst_share(&q, d * cap * 1.001) > 1.0);
            }
        }
        panda.jacobian_into(&q, &mut jac).unwrap();
        let columns: Vec<Vector3> = (0..7)
            .map(|i| jac.fixed_view::<3, 1>(0, i).into_owned())
            .filter(|c| c.norm() > 1e-9)
            .collect();
        let reached = columns
            .iter()
            .flat_map(|c| [c.normalize(), -c.normalize()])
            .map(|d| {
                MapIndex::TorqueCapacity(Some(d.into()))
                    .value(&panda, &q, &mut jac)
                    .unwrap()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            (reached - any).abs() < 1e-9 * any.max(1.0),
            "{reached} {any}"
        );
        states += 1;
    }
    assert!(states >= 40, "{states}");
}
