//! The `thesis` patient-IK method (bounded SQP on the `ikcon` cost from q0) against the
//! thesis's Table 12 postures and Table 13 grid maxima (docs/models.md §5.1, §7;
//! docs/reproduction.md, "Patient IK methods").

use kinematics::human::{HumanArm, Side};
use optimiser::layout::{optimise, Scenario};
use optimiser::station::{cloud, human_ik, postures, HumanIkMethod, Objective};

/// Where the thesis's posture reaches its target and SLSQP from q0 does not stop in the arm's
/// symmetric posture plane, the posture agrees with Table 12 within 1° (the table's rounding)
/// — except D, F, G and I, where the redundant arm settles 1.4–4.2° away on q3 and q5. I′
/// stops as the
/// thesis's run did: q5 at its 90° bound, about 4 mm short of the target.
#[test]
fn sqp_postures_match_table_12() {
    let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
    let chain = arm.chain().unwrap();
    let table = postures::parse_csv(postures::THESIS_TABLE_12, "table12.csv", &chain).unwrap();
    let seed = human_ik::Q0_DEG.map(f64::to_radians);
    let within_1_deg = [
        "A", "B", "C", "E", "H", "A'", "B'", "D'", "F'", "G'", "H'", "I'",
    ];
    let within_5_deg = ["D", "F", "G", "I"];
    for t in cloud::hand_targets(&arm.lengths, arm.side) {
        let s = human_ik::solve_thesis(&chain, &t.pose, &seed).unwrap();
        let (_, want) = table.iter().find(|(l, _)| l == t.label).unwrap();
        let worst =
            s.q.iter()
                .zip(want)
                .map(|(a, b)| (a - b).to_degrees().abs())
                .fold(0.0f64, f64::max);
        if within_1_deg.contains(&t.label) {
            assert!(worst < 1.0, "{}: {worst:.2}°", t.label);
        }
        if within_5_deg.contains(&t.label) {
            assert!(worst < 5.0, "{}: {worst:.2}°", t.label);
        }
        if t.label == "I'" {
            // Table 12 prints q5 = 90 (its bound), a few mm short: here q5 ends within the
            // printed degree of the bound and the hand short by the same few millimetres.
            assert!(s.q[4].to_degrees() > 89.5, "I′ q5 {}", s.q[4].to_degrees());
            assert!(
                s.position_error > 0.002 && s.position_error < 0.006,
                "I′ gap {}",
                s.position_error
            );
        }
    }
}

/// With the `thesis` method every grid maximum of Table 13 lands in the thesis's cell, within
/// 0.0025 of the printed I_av (0.0009–0.0021 measured; C′, D, F, G and I carry other postures:
/// docs/reproduction.md).
#[test]
fn sqp_puts_every_table_13_maximum_in_the_thesis_cell() {
    let mut scenario = Scenario::thesis();
    assert_eq!(
        scenario.station.human_ik,
        HumanIkMethod::Thesis,
        "the default"
    );
    scenario.refine.enabled = false;
    let station = scenario.station().unwrap();
    let planes = optimise(&scenario.problem(&station)).unwrap();
    let published = [
        ("I", Objective::Velocity, [-0.2, 1.1], 0.7367),
        ("I", Objective::Force, [-0.2, 1.1], 0.8342),
        ("II", Objective::Velocity, [0.0, 1.1], 0.7038),
        ("II", Objective::Force, [0.0, 1.1], 0.7857),
    ];
    for (plane, objective, cell, value) in published {
        let p = planes.iter().find(|p| p.map.plane.name == plane).unwrap();
        let o = p.objective(objective).unwrap();
        let [x, y, _] = o.grid.base;
        assert!(
            (x - cell[0]).abs() < 1e-9 && (y - cell[1]).abs() < 1e-9,
            "plane {plane} {objective:?}: ({x}, {y}) instead of {cell:?}"
        );
        assert!(
            (o.grid.value - value).abs() < 0.0025,
            "plane {plane} {objective:?}: {} vs {value}",
            o.grid.value
        );
    }
}

/// An independent implementation of the same method: SciPy's SLSQP (Kraft's original Fortran,
/// `scripts/slsqp-reference.py`, written from docs/models.md alone, forward-difference
/// gradients) from q0 on the same cost, against [`human_ik::solve_sqp`] (the `slsqp` crate,
/// NLopt's translation, exact gradient). Both stop on a cost change below 1e-6, which on the
/// redundant arm's nearly flat self-motion leaves each a little way along it: the postures
/// agree within 0.3° at every one of the 18 poses (0.12° measured), and the gaps to the
/// target within 0.1 mm — so Table 12's differences at D, F, G, I and C′ are the method's, not
/// this implementation's.
#[test]
fn sqp_equals_scipy_slsqp_at_every_pose() {
    let reference = include_str!("data/slsqp-reference-h170.csv");
    let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
    let chain = arm.chain().unwrap();
    let seed = human_ik::Q0_DEG.map(f64::to_radians);
    let targets = cloud::hand_targets(&arm.lengths, arm.side);
    let mut worst_all = 0.0f64;
    let mut rows = 0;
    for line in reference
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("label"))
    {
        let cells: Vec<&str> = line.split(',').collect();
        let values: Vec<f64> = cells[1..].iter().map(|c| c.parse().unwrap()).collect();
        let t = targets.iter().find(|t| t.label == cells[0]).unwrap();
        let s = human_ik::solve_sqp(&chain, &t.pose, &seed).unwrap();
        let worst =
            s.q.iter()
                .zip(&values[..7])
                .map(|(a, b)| (a.to_degrees() - b).abs())
                .fold(0.0f64, f64::max);
        let gap_mm = s.position_error * 1e3;
        println!(
            "{}: {worst:.3}° apart, gap {gap_mm:.2} mm (SciPy {:.2} mm)",
            t.label, values[7]
        );
        assert!(worst < 0.3, "{}: {worst:.3}°", t.label);
        assert!(
            (gap_mm - values[7]).abs() < 0.1,
            "{}: {gap_mm} mm vs {}",
            t.label,
            values[7]
        );
        worst_all = worst_all.max(worst);
        rows += 1;
    }
    assert_eq!(rows, 18);
    println!("largest difference {worst_all:.3}°");
}
