//! The refinement against an independent dense search: every point of a 1 cm lattice in x, y
//! and z around each plane's best grid cell (one grid step either side in x and y, ±10 cm in
//! z), scored with the same objective. Bar: the refined optimum within 0.002 of the lattice's
//! best (a 1 cm lattice itself misses a smooth peak by well under 0.001: I_av changes by
//! about 0.01 per centimetre near an optimum, quadratically less at the peak).
//!
//! With `refine.polish` on (Nelder–Mead, then a pattern search over the 26 neighbour moves from
//! one grid step down to 2 mm), every case is within the bar. Without it the single Nelder–Mead
//! stops short (2026-12-22): in the thesis scenario with `best` plane I force 0.8907 against the
//! lattice's 0.9115 (a local optimum on another piece of the piecewise objective: one piece per
//! branch choice), velocity 0.8772 against 0.8956 (against the exclusion edge x = 0.4 m), and at
//! the clinic's collision and torque cliffs (plane I velocity 0.7466 against 0.7577).
//! `cargo test --release -p optimiser --test refine_brute_force -- --nocapture` prints every
//! figure.

use kinematics::Vector3;
use optimiser::layout::{self, grid, Scenario};
use optimiser::station::Objective;
use rayon::prelude::*;

/// Lattice step (m) and the half-width of the z range (m).
const STEP: f64 = 0.01;
const HALF_Z: f64 = 0.10;
/// How far below the lattice's best the refined optimum may be.
const BAR: f64 = 0.002;

fn brute_force(
    problem: &layout::LayoutProblem<'_>,
    objective: Objective,
    centre: [f64; 3],
    half_xy: f64,
) -> (f64, [f64; 3]) {
    let n_xy = (half_xy / STEP).round() as i64;
    let n_z = (HALF_Z / STEP).round() as i64;
    let mut points = Vec::new();
    for i in -n_xy..=n_xy {
        for j in -n_xy..=n_xy {
            for k in -n_z..=n_z {
                points.push([
                    centre[0] + i as f64 * STEP,
                    centre[1] + j as f64 * STEP,
                    centre[2] + k as f64 * STEP,
                ]);
            }
        }
    }
    points
        .par_iter()
        .map(|p| {
            let (s, _) =
                grid::scores_at(problem.target(), &Vector3::from(*p), &problem.exclusions).unwrap();
            (objective.of(s.velocity, s.force), *p)
        })
        .reduce(
            || (f64::NEG_INFINITY, [0.0; 3]),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

/// Runs the scenario's layout with `refine.polish` and checks every refined optimum against
/// the lattice.
fn check(scenario: &Scenario, label: &str) {
    let mut scenario = scenario.clone();
    scenario.refine.polish = true;
    let setup = scenario.layout_setup().unwrap();
    let problem = scenario.layout_problem(&setup);
    let results = layout::optimise(&problem).unwrap();
    let step = scenario.grid.step;
    let mut misses = Vec::new();
    for plane in &results {
        for o in &plane.objectives {
            let refined = o.refined.as_ref().expect("the refinement is on");
            let (best, at) = brute_force(&problem, o.objective, o.grid.base, step);
            eprintln!(
                "{label} plane {} {}: grid {:.4}, refined {:.4} at {:?}, lattice {:.4} at {:?}",
                plane.map.plane.name, o.name, o.grid.value, refined.value, refined.base, best, at
            );
            if refined.value < best - BAR {
                misses.push(format!(
                    "{label} plane {} {}: refined {:.4} < lattice {:.4} at {at:?}",
                    plane.map.plane.name, o.name, refined.value, best
                ));
            }
        }
    }
    assert!(misses.is_empty(), "{misses:#?}");
}

fn thesis_with(policy: &str) -> Scenario {
    let mut s = Scenario::thesis();
    s.station.ik_policy = policy.parse().unwrap();
    s
}

#[test]
fn the_default_scenario_with_best_refines_to_the_lattice_best() {
    check(&thesis_with("best"), "thesis best");
}

#[test]
fn the_default_scenario_with_nearest_refines_to_the_lattice_best() {
    check(&thesis_with("nearest"), "thesis nearest");
}

#[test]
fn the_clinic_scenario_refines_to_the_lattice_best() {
    let text = include_str!("../data/scenarios/clinic-h170.toml");
    check(
        &Scenario::from_toml_str(text, "clinic-h170.toml").unwrap(),
        "clinic",
    );
}

#[test]
fn a_population_refines_to_the_lattice_best() {
    let mut s = thesis_with("best");
    let pop = Scenario::from_toml_str(
        "name = \"p\"\n[population]\nheights = [1.55, 1.70, 1.85]\naggregate = \"mean\"\n",
        "p.toml",
    )
    .unwrap();
    s.population = pop.population;
    check(&s, "population");
}
