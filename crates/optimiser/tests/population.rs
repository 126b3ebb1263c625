//! Population layouts: one base for several patients on the same chair.

use kinematics::human::Side;
use kinematics::Vector3;
use optimiser::collision::PatientBody;
use optimiser::layout::{self, Scenario};

fn scenario(aggregate: &str) -> Scenario {
    let text = format!(
        "name = \"p\"\n[station]\nik_policy = \"best\"\n[grid]\nx = [-0.6, 0.6]\ny = [0.2, 1.4]\nstep = 0.2\n\
         [refine]\nenabled = false\n[population]\nheights = [1.55, 1.85]\nsides = [\"right\"]\n{aggregate}\n\
         [[population.patient]]\nheight = 1.70\nside = \"left\"\n"
    );
    Scenario::from_toml_str(&text, "p.toml").unwrap()
}

#[test]
fn the_shoulders_sit_where_the_body_model_puts_them_on_one_chair() {
    let s = scenario("aggregate = \"mean\"");
    let p = s.population().unwrap().unwrap();
    assert_eq!(p.members.len(), 3);
    assert_eq!(p.members[0].offset, Vector3::zeros());
    // 1.85 m against 1.55 m, both right: 0.3 m of height moves the shoulder out by
    // 0.259/2 · 0.3, forward by 0.14/2 · 0.3 and up by (0.818 − 0.530 + 0.05) · 0.3.
    let d = p.members[1].offset;
    assert!((d.x - 0.1295 * 0.3).abs() < 1e-12);
    assert!((d.y - 0.07 * 0.3).abs() < 1e-12);
    assert!((d.z - 0.338 * 0.3).abs() < 1e-12);
    // The left-handed patient's exercising shoulder is on the other side of the midline.
    let l = PatientBody::shoulder_over_seat(1.70, Side::Left);
    let r = PatientBody::shoulder_over_seat(1.55, Side::Right);
    assert!((p.members[2].offset - (l - r)).norm() < 1e-12);
    assert!(p.members[2].offset.x < -0.4);
}

#[test]
fn the_population_optimum_is_the_best_cell_of_the_aggregate_computed_patient_by_patient() {
    for (aggregate, combine) in [
        (
            "aggregate = \"min\"",
            (|v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min)) as fn(&[f64]) -> f64,
        ),
        ("aggregate = \"mean\"", |v: &[f64]| {
            v.iter().sum::<f64>() / v.len() as f64
        }),
        (
            "aggregate = \"percentile\"\npercentile = 50",
            |v: &[f64]| {
                let mut s = v.to_vec();
                s.sort_by(f64::total_cmp);
                s[1]
            },
        ),
    ] {
        let sc = scenario(aggregate);
        let pop = sc.population().unwrap().unwrap();
        let mut problem = sc.problem(&pop.members[0].station);
        problem.population = Some(&pop);
        let planes = layout::optimise(&problem).unwrap();
        for plane in &planes {
            // Brute force: every cell, every patient's own station at the base it sees.
            let mut best = (f64::NEG_INFINITY, [0.0; 3]);
            for c in &plane.map.cells {
                if c.excluded {
                    // The thesis's exclusion rectangle: 0 for every population.
                    assert_eq!(c.scores.velocity, 0.0);
                    continue;
                }
                let b = Vector3::from(c.base);
                let each: Vec<f64> = pop
                    .members
                    .iter()
                    .map(|m| m.station.scores(&(b - m.offset)).unwrap().velocity)
                    .collect();
                let v = combine(&each);
                assert!((v - c.scores.velocity).abs() < 1e-12, "{aggregate}");
                if v > best.0 {
                    best = (v, c.base);
                }
            }
            let got = plane
                .objectives
                .iter()
                .find(|o| o.name == "velocity")
                .unwrap();
            assert_eq!(got.grid.value, best.0, "{aggregate}");
            assert_eq!(got.grid.base, best.1, "{aggregate}");
        }
    }
}

#[test]
fn bad_populations_name_their_field() {
    for (text, needle) in [
        ("[population]\naggregate = \"mean\"\n", "population.heights"),
        ("[population]\nheights = [1.7]\naggregate = \"median\"\n", "population.aggregate"),
        ("[population]\nheights = [1.7]\naggregate = \"percentile\"\n", "population.percentile"),
        ("[population]\nheights = [1.7]\naggregate = \"percentile\"\npercentile = 0\n", "population.percentile"),
        ("[population]\nheights = [3.1]\naggregate = \"mean\"\n", "population.patient 0"),
        (
            "[population]\naggregate = \"mean\"\ndistribution = { mean = 1.7, sd = 0.1, count = 0, seed = 1 }\n",
            "population.distribution.count",
        ),
    ] {
        let e = Scenario::from_toml_str(text, "p.toml").unwrap_err().to_string();
        assert!(e.contains(needle), "{text}: {e}");
    }
    // A distribution is drawn the same way every time.
    let d = "[population]\naggregate = \"mean\"\ndistribution = { mean = 1.7, sd = 0.1, count = 5, seed = 42 }\n";
    let a = Scenario::from_toml_str(d, "d.toml")
        .unwrap()
        .population_patients()
        .unwrap()
        .unwrap()
        .0;
    let b = Scenario::from_toml_str(d, "d.toml")
        .unwrap()
        .population_patients()
        .unwrap()
        .unwrap()
        .0;
    assert_eq!(a, b);
    assert_eq!(a.len(), 5);
    assert!(a.iter().all(|p| (1.0..=2.3).contains(&p.height)));
}

/// The exclusion zone is a keep-out around each patient, so it holds in each patient's own
/// frame: at the base a reference-frame-only check chose for three heights (beside the
/// shoulder, on the zone's edge x = 0.4 for the 1.55 m patient), the 1.85 m patient's frame
/// puts it 4 cm inside the zone — the population must refuse it, and its optimum must lie
/// outside every patient's zone.
#[test]
fn an_exclusion_zone_that_binds_for_one_patient_only_is_held_for_that_patient() {
    let text = "name = \"z\"\n[station]\nik_policy = \"best\"\n[population]\nheights = [1.55, 1.70, 1.85]\naggregate = \"min\"\n";
    let s = Scenario::from_toml_str(text, "z.toml").unwrap();
    let station = s.station().unwrap();
    let population = s.population().unwrap().unwrap();
    let problem = layout::LayoutProblem {
        population: Some(&population),
        ..s.problem(&station)
    };
    let zones = &problem.exclusions;
    let inside = |b: &Vector3| zones.iter().any(|e| e.contains(b));
    let old = Vector3::new(0.4010, -0.0199, 0.0070);
    assert!(!inside(&old), "outside the first patient's zone");
    let tall = &population.members[2];
    assert!(inside(&(old - tall.offset)), "inside the 1.85 m patient's");
    let target = problem.target();
    assert!(target.excluded(&old, zones));
    assert!(!layout::grid::Target::Station(&station).excluded(&old, zones));
    let (scores, excluded) = layout::grid::scores_at(target, &old, zones).unwrap();
    assert!(excluded && scores.velocity == 0.0 && scores.force == 0.0);
    // The optimum, grid cell and refined, is clear of every patient's zone.
    let planes = layout::optimise(&problem).unwrap();
    for p in &planes {
        for o in &p.objectives {
            for best in [Some(&o.grid), o.refined.as_ref()].into_iter().flatten() {
                let b = Vector3::from(best.base);
                for m in &population.members {
                    assert!(
                        !inside(&(b - m.offset)),
                        "{} {}: {b:?}",
                        p.map.plane.name,
                        o.name
                    );
                }
            }
        }
    }
}
