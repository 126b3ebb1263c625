//! A station with a 7-joint robot (the Panda): the numerical policies of
//! `optimiser::station::redundant` (docs/models.md §5.3), checked against the hand poses they
//! must reach and against a brute-force search over the self-motion.

mod common;

use kinematics::human::{HumanArm, Side};
use kinematics::{preset, Chain, Vector3};
use manipulability::{alignment_index, Convention, EllipsoidPair};
use optimiser::station::{IkPolicy, Objective, Station, StationOptions};

fn arm() -> HumanArm {
    HumanArm::from_height(1.70, Side::Right).unwrap()
}

fn panda_station(policy: IkPolicy) -> Station {
    Station::new(
        &arm(),
        preset::load("panda").unwrap(),
        StationOptions::default().with_policy(policy),
    )
    .unwrap()
}

/// A base in front of the patient where most poses are within the Panda's reach.
const BASE: [f64; 3] = [-0.2, 0.7, 0.0];

/// Every closed pose: the robot's tool within the closure tolerance of the hand (by FK, not the
/// station's own gap), the joints within the Panda's limits, the arm angle reported and equal
/// to the one recomputed from the joints.
#[test]
fn panda_station_reaches_the_hand_within_the_limits() {
    for policy in [IkPolicy::Seeded, IkPolicy::Best] {
        let st = panda_station(policy);
        let base = Vector3::from(BASE);
        let e = st.evaluate(&base).unwrap();
        let closed = e.poses.iter().filter(|p| p.closed).count();
        assert!(closed >= 15, "{policy:?}: {closed} of 18 closed");
        for (p, hp) in e.poses.iter().zip(st.human_poses()) {
            if !p.closed {
                continue;
            }
            let tool = st.robot().fk(&p.robot_q).unwrap();
            let gap = (tool.translation.vector + base - hp.robot_target.translation.vector).norm();
            assert!(gap < 0.01, "{policy:?} {}: {gap} m", p.label);
            assert!((gap - p.gap_m).abs() < 1e-9);
            assert!(st.robot().within_limits(&p.robot_q, 1e-9), "{}", p.label);
            let psi = kinematics::redundancy::arm_angle(st.robot(), &p.robot_q).unwrap();
            assert_eq!(p.arm_angle, psi, "{}", p.label);
            assert!(psi.is_some());
        }
    }
}

/// The pose's objective (mean of both indices) at a configuration, computed here from the
/// Jacobian and the patient's ellipsoids.
fn objective(robot: &Chain, q: &[f64], st: &Station, k: usize) -> f64 {
    let pair = EllipsoidPair::from_jacobian(&robot.jacobian(q).unwrap(), Convention::Thesis);
    let hp = &st.human_poses()[k];
    let v = alignment_index(&hp.velocity, &pair.velocity.normalised());
    let f = alignment_index(&hp.force, &pair.force.normalised());
    Objective::default().of(v, f)
}

/// `best` against two independent searches of the self-motion, at two bases (one in front of
/// the patient, one at the exclusion edge where the best postures lie at joint limits and
/// folds of the self-motion):
/// - a brute force: 96 starts drawn by a generator of this test (not the station's Halton
///   starts), each solved with the kinematics crate's numerical IK, the best converged
///   objective climbed along the self-motion ([`optimiser::numerics::self_motion::climb`]);
/// - curve tracing: every distinct solution from the seed and 24 spread starts, its
///   self-motion curve traced whole in 0.05 rad steps and the best climbed (what the station
///   did before it swept the Panda's closed form).
///
/// The station's answer (every branch of the closed form over the last joint's range) is at
/// least as good at every pose, to 1e-3 (the climbed references are polished to ~1e-7 by a
/// local ascent, the station's to 1e-5 rad in q7; a sharper peak between the sweep's samples
/// would show here), and better on average.
#[test]
fn best_is_not_beaten_by_a_brute_force_over_the_self_motion() {
    use optimiser::numerics::self_motion;
    let st = panda_station(IkPolicy::Best);
    let robot = st.robot().clone();
    let options = optimiser::station::redundant::options();
    let mut random = common::RandomStarts::new(12345);
    let seed = optimiser::station::redundant::default_seed(&robot);
    let starts = kinematics::ik::spread_starts(&robot, 24);
    for base in [BASE, [0.4, 0.1, -0.2737]] {
        let base = Vector3::from(base);
        let e = st.evaluate(&base).unwrap();
        let (mut sum_best, mut sum_brute, mut sum_traced) = (0.0, 0.0, 0.0);
        for (k, (p, hp)) in e.poses.iter().zip(st.human_poses()).enumerate() {
            let mut target = hp.robot_target;
            target.translation.vector -= base;
            let score = |q: &[f64]| Ok(objective(&robot, q, &st, k));
            let climbed = |q: &[f64]| {
                let q = self_motion::climb(&robot, &target, q, score).unwrap();
                objective(&robot, &q, &st, k)
            };
            let mut brute: Option<(f64, Vec<f64>)> = None;
            for _ in 0..96 {
                let start = random.next(&robot);
                let s = kinematics::ik::solve(&robot, &target, &start, &options).unwrap();
                if s.converged {
                    let m = objective(&robot, &s.q, &st, k);
                    if brute.as_ref().is_none_or(|(b, _)| m > *b) {
                        brute = Some((m, s.q));
                    }
                }
            }
            let Some((_, brute_q)) = brute else {
                assert!(!p.closed, "{}: closed but no brute-force solution", p.label);
                continue;
            };
            let brute = climbed(&brute_q);
            let mut traced = f64::NEG_INFINITY;
            let found =
                optimiser::station::redundant::solutions(&robot, &target, &seed, &starts).unwrap();
            for q in &found {
                let curve = self_motion::trace(&robot, &target, q, score).unwrap();
                traced = traced.max(climbed(&curve.best.1));
            }
            assert!(p.closed, "{}: the brute force reaches it", p.label);
            let mine = objective(&robot, &p.robot_q, &st, k);
            assert!((mine - 0.5 * (p.velocity + p.force)).abs() < 1e-9);
            assert!(
                mine >= brute - 1e-3 && mine >= traced - 1e-3,
                "{base:?} {}: {mine} < brute force {brute} or traced {traced}",
                p.label
            );
            sum_best += mine;
            sum_brute += brute;
            sum_traced += traced;
        }
        assert!(
            sum_best >= sum_brute && sum_best >= sum_traced,
            "{sum_best} vs {sum_brute}, {sum_traced}"
        );
    }
}

/// `best` is at least `seeded` wherever the seeded solve converged (its answer is one of
/// `best`'s candidates), and both are deterministic.
#[test]
fn best_bounds_seeded_and_both_repeat() {
    let (best, seeded) = (
        panda_station(IkPolicy::Best),
        panda_station(IkPolicy::Seeded),
    );
    let base = Vector3::from(BASE);
    let (b, s) = (
        best.evaluate(&base).unwrap(),
        seeded.evaluate(&base).unwrap(),
    );
    for (pb, ps) in b.poses.iter().zip(&s.poses) {
        if ps.closed && ps.gap_m < 1e-6 {
            let mean = |p: &optimiser::station::PoseScore| 0.5 * (p.velocity + p.force);
            assert!(mean(pb) >= mean(ps) - 1e-12, "{}", pb.label);
        }
    }
    assert_eq!(best.evaluate(&base).unwrap(), b);
    assert_eq!(seeded.evaluate(&base).unwrap(), s);
}

/// The seeded policy starts where it is told: another stated seed changes the postures, a seed
/// of the wrong length is refused naming the field.
#[test]
fn seeded_starts_from_the_stated_seed() {
    let base = Vector3::from(BASE);
    let default = panda_station(IkPolicy::Seeded).evaluate(&base).unwrap();
    let other = Station::new(
        &arm(),
        preset::load("panda").unwrap(),
        StationOptions::default().with_robot_seed(vec![0.5, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]),
    )
    .unwrap()
    .evaluate(&base)
    .unwrap();
    assert_ne!(
        default.poses.iter().map(|p| &p.robot_q).collect::<Vec<_>>(),
        other.poses.iter().map(|p| &p.robot_q).collect::<Vec<_>>()
    );
    let e = Station::new(
        &arm(),
        preset::load("panda").unwrap(),
        StationOptions::default().with_robot_seed(vec![0.0; 6]),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("robot_seed") && e.contains("7 joints"), "{e}");
}
