//! The station pipeline against the thesis (thesis Tables 11–13, docs/models.md §4–§7).

use kinematics::human::{HumanArm, Side};
use kinematics::{preset, Vector3};
use optimiser::numerics::toolbox_cost::PoseCost;
use optimiser::station::{cloud, postures, IkPolicy, Station, StationOptions};

const TABLE12: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/thesis/table12.csv");

fn arm() -> HumanArm {
    HumanArm::from_height(1.70, Side::Right).unwrap()
}

fn table12() -> Vec<(String, Vec<f64>)> {
    postures::read_csv(TABLE12, &arm().chain().unwrap()).unwrap()
}

/// Thesis Table 11 (printed to 1e-4 m).
#[test]
fn cloud_equals_thesis_table_11() {
    #[rustfmt::skip]
    let table: [(&str, [f64; 3]); 18] = [
        ("A", [0.0, 0.5851, 0.0]), ("B", [0.0, 0.5497, 0.2001]), ("C", [0.0, 0.5497, -0.2001]),
        ("D", [0.2925, 0.5066, 0.0]), ("E", [0.2748, 0.4761, 0.2001]), ("F", [0.2748, 0.4761, -0.2001]),
        ("G", [-0.2925, 0.5066, 0.0]), ("H", [-0.2748, 0.4761, 0.2001]), ("I", [-0.2748, 0.4761, -0.2001]),
        ("A'", [0.0, 0.3510, 0.0]), ("B'", [0.0, 0.3298, 0.1200]), ("C'", [0.0, 0.3298, -0.1200]),
        ("D'", [0.1755, 0.3040, 0.0]), ("E'", [0.1649, 0.2856, 0.1200]), ("F'", [0.1649, 0.2856, -0.1200]),
        ("G'", [-0.1755, 0.3040, 0.0]), ("H'", [-0.1649, 0.2856, 0.1200]), ("I'", [-0.1649, 0.2856, -0.1200]),
    ];
    let targets = cloud::hand_targets(&arm().lengths, Side::Right);
    for (t, (label, p)) in targets.iter().zip(table) {
        assert_eq!(t.label, label);
        for (got, want) in t.pose.translation.vector.iter().zip(p) {
            // The table prints 4 decimals, some rounded and some cut (0.54979 is printed 0.5497).
            assert!(
                (got - want).abs() <= 1e-4,
                "{label}: {}",
                t.pose.translation.vector
            );
        }
    }
    // Orientation of A: columns n = (0,1,0), o = (−1,0,0), a = (0,0,1).
    let r = targets[0].pose.rotation.matrix();
    assert!(
        (r.column(0) - Vector3::y()).norm() < 1e-15 && (r.column(1) + Vector3::x()).norm() < 1e-15
    );
}

/// The `reach` patient-IK method against Table 12. Prints the differences; asserts that every
/// pose the thesis reaches (its posture lands within 1 cm of the target — Table 12 is rounded
/// to 1°) is reached here to 1 mm, and that at the thesis's five poses out of reach (B, E, H,
/// B', H') the `ikcon` cost here is no higher than that of the thesis's (rounded) posture.
/// (The `thesis` method is tested against the postures themselves in `human_ik_thesis.rs`.)
#[test]
fn human_ik_reaches_what_the_thesis_reaches() {
    let arm = arm();
    let chain = arm.chain().unwrap();
    let table = table12();
    let st = Station::new(
        &arm,
        preset::load("ur5e-thesis").unwrap(),
        StationOptions::default().with_human_ik(optimiser::station::HumanIkMethod::Reach),
    )
    .unwrap();
    println!("pose  own posture (deg)                  Table 12 (deg)                    own gap   thesis gap");
    for hp in st.human_poses() {
        let (_, tq) = table.iter().find(|(l, _)| l == hp.label).unwrap();
        let thesis_gap =
            (chain.fk(tq).unwrap().translation.vector - hp.target.translation.vector).norm();
        let own_gap = hp.ik.as_ref().unwrap().position_error;
        let fmt = |q: &[f64]| {
            q.iter()
                .map(|v| format!("{:4.0}", v.to_degrees()))
                .collect::<Vec<_>>()
                .join("")
        };
        println!(
            "{:4}  {}   {}   {:.4} m  {:.4} m",
            hp.label,
            fmt(&hp.q),
            fmt(tq),
            own_gap,
            thesis_gap
        );
        if ["B", "E", "H", "B'", "H'"].contains(&hp.label) {
            assert!(own_gap > 0.01, "{} is out of reach in the thesis", hp.label);
            let cost = PoseCost::new(hp.target, chain.toolbox_reach());
            let (own_cost, thesis_cost) =
                (cost.at_pose(&hp.hand), cost.at_pose(&chain.fk(tq).unwrap()));
            assert!(
                own_cost <= thesis_cost + 1e-9,
                "{}: cost {own_cost} vs {thesis_cost}",
                hp.label
            );
        } else if hp.label != "E'" {
            assert!(thesis_gap < 0.01, "{}: thesis gap {thesis_gap}", hp.label);
            assert!(own_gap < 1e-3, "{}: own gap {own_gap}", hp.label);
        } else {
            // E': Table 12 prints q3 = −3°, 14 cm off; about −32° reaches (docs/models.md §5.1).
            assert!(thesis_gap > 0.1 && own_gap < 1e-3);
            assert!((hp.q[2].to_degrees() + 32.0).abs() < 3.0);
        }
    }
}

/// The thesis's grid maxima (Table 13) evaluated with the `seeded` policy, with this crate's
/// human IK and with Table 12's postures.
///
/// Tolerance 0.01 on I_av: with its own (`thesis`) IK the station lands within 0.0021 of the
/// thesis at these bases (C′, D, F, G, I carry other postures of the redundant arm:
/// docs/reproduction.md); with Table 12's postures the gap is 0.001–0.008, the 1° rounding of
/// the table (docs/models.md §7).
#[test]
fn thesis_grid_maxima_are_reproduced_within_0_01() {
    let arm = arm();
    let robot = preset::load("ur5e-thesis").unwrap();
    let own = Station::new(&arm, robot.clone(), StationOptions::default()).unwrap();
    let t12 = Station::with_postures(&arm, &table12(), robot, StationOptions::default()).unwrap();
    let cases = [
        (Vector3::new(-0.2, 1.1, 0.0), 0.7367, 0.8342),
        (Vector3::new(0.0, 1.1, -0.161 * 1.70), 0.7038, 0.7857),
    ];
    for (base, v, f) in cases {
        for (name, st) in [("own IK", &own), ("Table 12", &t12)] {
            let s = st.scores(&base).unwrap();
            println!("{name:9} base {:?}: velocity {:.4} (thesis {v}, {:+.4}), force {:.4} (thesis {f}, {:+.4})",
                base.as_slice(), s.velocity, s.velocity - v, s.force, s.force - f);
            assert!(
                (s.velocity - v).abs() < 0.01,
                "{name} velocity {}",
                s.velocity
            );
            assert!((s.force - f).abs() < 0.01, "{name} force {}", s.force);
        }
    }
}

/// docs/models.md §5.3: at the plane-I optimum the thesis-like solutions are 15 × (elbow up, wrist θ5 ≈ −90°)
/// and 3 × elbow down.
#[test]
fn seeded_branches_at_the_plane_i_optimum() {
    let st = Station::with_postures(
        &arm(),
        &table12(),
        preset::load("ur5e-thesis").unwrap(),
        StationOptions::default(),
    )
    .unwrap();
    let e = st.evaluate(&Vector3::new(-0.2, 1.1, 0.0)).unwrap();
    let up = e
        .poses
        .iter()
        .filter(|p| {
            p.branch
                .is_some_and(|b| b.elbow == kinematics::ik::ur::Elbow::Up)
        })
        .count();
    let down = e
        .poses
        .iter()
        .filter(|p| {
            p.branch
                .is_some_and(|b| b.elbow == kinematics::ik::ur::Elbow::Down)
        })
        .count();
    assert_eq!(
        (up, down),
        (15, 3),
        "{:?}",
        e.poses.iter().map(|p| p.branch).collect::<Vec<_>>()
    );
    let wrist_near_minus_90 = e
        .poses
        .iter()
        .filter(|p| (p.robot_q[4].to_degrees() + 90.0).abs() < 45.0)
        .count();
    assert!(wrist_near_minus_90 >= 15, "{wrist_near_minus_90}");
}

/// `best` maximises the pose's objective over every closed-form branch, so its I_av is never
/// below that of `nearest`, `limits` (on an unlimited robot: equal) or the seeded solve.
#[test]
fn best_policy_bounds_the_others() {
    let arm = arm();
    let robot = preset::load("ur5e-thesis").unwrap();
    let mk = |p| {
        Station::new(
            &arm,
            robot.clone(),
            StationOptions::default().with_policy(p),
        )
        .unwrap()
    };
    let (best, nearest, limits, seeded) = (
        mk(IkPolicy::Best),
        mk(IkPolicy::Nearest),
        mk(IkPolicy::Limits),
        mk(IkPolicy::Seeded),
    );
    for base in [
        Vector3::new(-0.2, 1.1, 0.0),
        Vector3::new(0.5, 0.9, -0.27),
        Vector3::new(-1.0, 0.6, 0.0),
    ] {
        let b = best.scores(&base).unwrap();
        let mean = |s: optimiser::station::Scores| 0.5 * (s.velocity + s.force);
        assert!(mean(b) + 1e-12 >= mean(nearest.scores(&base).unwrap()));
        assert!(mean(b) + 1e-12 >= mean(seeded.scores(&base).unwrap()) - 1e-6);
        assert!((mean(b) - mean(limits.scores(&base).unwrap())).abs() < 1e-12);
    }
}

#[test]
fn far_base_closes_no_pose_and_scores_zero() {
    let st = Station::new(
        &arm(),
        preset::load("ur5e-thesis").unwrap(),
        StationOptions::default().with_policy(IkPolicy::Nearest),
    )
    .unwrap();
    let e = st.evaluate(&Vector3::new(5.0, 5.0, 0.0)).unwrap();
    assert!(e.poses.iter().all(|p| !p.closed));
    assert_eq!((e.scores.velocity, e.scores.force), (0.0, 0.0));
    assert!(st.scores(&Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
}

#[test]
fn nearest_needs_a_ur_robot() {
    let e = Station::new(
        &arm(),
        preset::load("panda").unwrap(),
        StationOptions::default().with_policy(IkPolicy::Nearest),
    );
    assert!(e.unwrap_err().to_string().contains("UR-family"));
}

#[test]
fn postures_csv_errors_name_line_and_reason() {
    let chain = arm().chain().unwrap();
    let good = std::fs::read_to_string(TABLE12).unwrap();
    let e = postures::parse_csv(
        &good.replace("A,72,0,0,38,90,0,20", "A,72,0,0,38,90,0"),
        "t.csv",
        &chain,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("t.csv:") && e.contains("expected 8 columns"),
        "{e}"
    );
    let e = postures::parse_csv(
        &good.replace("A,72,0,0,38,90,0,20", "A,72,0,0,170,90,0,20"),
        "t.csv",
        &chain,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("q4") && e.contains("elbow_flexion") && e.contains("outside"),
        "{e}"
    );
    let e = postures::parse_csv(&good.replace("A,72,0,0,38,90,0,20\n", ""), "t.csv", &chain)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no row for cloud point A"), "{e}");
    let e = postures::parse_csv(&good.replace("A,72,", "A,x7,"), "t.csv", &chain)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a number"), "{e}");
}

/// A left-arm station is the mirror image of the right one: a mirrored base gives the same I_av.
#[test]
fn left_arm_station_mirrors_the_right_one() {
    let robot = preset::load("ur5e-thesis").unwrap();
    let opts = StationOptions::default().with_policy(IkPolicy::Best);
    let right = Station::new(&arm(), robot.clone(), opts.clone()).unwrap();
    let left = Station::new(
        &HumanArm::from_height(1.70, Side::Left).unwrap(),
        robot,
        opts,
    )
    .unwrap();
    let r = right.scores(&Vector3::new(-0.3, 1.0, 0.0)).unwrap();
    let l = left.scores(&Vector3::new(0.3, 1.0, 0.0)).unwrap();
    // The robot itself is not mirrored (a UR arm has no mirror twin), so only closeness is expected.
    assert!(
        (r.velocity - l.velocity).abs() < 0.15 && (r.force - l.force).abs() < 0.15,
        "{r:?} {l:?}"
    );
}
