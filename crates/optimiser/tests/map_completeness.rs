//! Workspace maps that miss no reachable point (docs/models.md §8): seed 001's Panda map
//! against its mirror symmetry, against the box it is computed in, and against a 256-start
//! reference search.

use kinematics::{preset, Chain, Pose, Translation3};
use optimiser::workspace::{build_map, MapSpec, WorkspaceMap};

fn panda() -> Chain {
    preset::load("panda").unwrap()
}

/// Seed 001's case: the Panda, flange rows (0 0 1, 0 1 0, −1 0 0), 5 cm, Yoshikawa.
fn seed_001_map() -> WorkspaceMap {
    build_map(&panda(), &MapSpec::panda_5cm()).unwrap()
}

/// Pairs `(x, y, z)`, `(x, −y, z)` with at least one side reachable, and those with only one.
fn mirror_pairs(map: &WorkspaceMap) -> (usize, usize) {
    let ny = map.ys.len();
    let (mut pairs, mut one_sided) = (0, 0);
    for ix in 0..map.xs.len() {
        for iy in 0..ny {
            let jy = ny - 1 - iy;
            if map.ys[iy] <= 0.0 {
                continue;
            }
            assert!(
                (map.ys[iy] + map.ys[jy]).abs() < 1e-12,
                "a symmetric lattice"
            );
            for iz in 0..map.zs.len() {
                let (a, b) = (map.at(ix, iy, iz), map.at(ix, jy, iz));
                match (a.index.is_some(), b.index.is_some()) {
                    (true, true) => pairs += 1,
                    (true, false) | (false, true) => {
                        pairs += 1;
                        one_sided += 1;
                    }
                    _ => {}
                }
            }
        }
    }
    (pairs, one_sided)
}

/// With that orientation the Panda's reachable set is mirror-symmetric in y (its joints 1, 3,
/// 5 and 7 have symmetric limits and mirror the arm when negated). Target: at most 0.5 % of
/// the mirror pairs reachable on one side only.
#[test]
fn seed_001_map_is_mirror_symmetric() {
    let map = seed_001_map();
    let (pairs, one_sided) = mirror_pairs(&map);
    eprintln!(
        "{} reachable; {pairs} mirror pairs, {one_sided} one-sided",
        map.reachable()
    );
    assert!(pairs > 5000, "{pairs}");
    assert!(
        one_sided as f64 <= 0.005 * pairs as f64,
        "{one_sided} of {pairs} pairs one-sided"
    );
}

/// A point's value does not depend on the box it is mapped in: the point alone, and a
/// sub-box, against the full map at the same lattice points — equal to the last bit.
#[test]
fn a_points_value_does_not_depend_on_the_box() {
    let panda = panda();
    let full = seed_001_map();
    let find = |m: &WorkspaceMap, p: [f64; 3]| {
        m.points
            .iter()
            .find(|q| q.position == p)
            .cloned()
            .unwrap_or_else(|| panic!("{p:?} not on the lattice"))
    };
    let alone = build_map(
        &panda,
        &MapSpec {
            x: (0.1, 0.1),
            y: (-0.55, -0.55),
            z: (-0.05, -0.05),
            ..MapSpec::panda_5cm()
        },
    )
    .unwrap();
    assert_eq!(alone.points.len(), 1);
    let p = alone.points[0].clone();
    assert!(p.index.is_some(), "(0.1, -0.55, -0.05) is reachable");
    assert_eq!(p, find(&full, p.position));
    let sub = build_map(
        &panda,
        &MapSpec {
            x: (0.0, 0.3),
            y: (-0.7, -0.4),
            z: (-0.2, 0.1),
            ..MapSpec::panda_5cm()
        },
    )
    .unwrap();
    assert!(sub.reachable() > 50, "{}", sub.reachable());
    for p in &sub.points {
        assert_eq!(p, &find(&full, p.position));
    }
}

/// Against a reference search of 256 starts (the kinematics crate's pseudo-random restarts,
/// not the map's Halton starts, 100 iterations each, no early stop) on every 8th point the map
/// marks unreachable inside the reach spheres: the points the reference reaches, scaled to all
/// such points, are at most 1 % of the reachable ones. Slow (about a minute on two cores):
/// `cargo test --release -p optimiser --test map_completeness -- --ignored`.
#[test]
#[ignore]
fn few_false_unreachable_against_a_256_start_search() {
    let panda = panda();
    let map = seed_001_map();
    let spheres = panda.reach_spheres();
    let options = kinematics::ik::IkOptions::default()
        .with_tolerances(1e-6, 1e-6)
        .with_max_iterations(100)
        .with_restarts(255);
    let rotation = MapSpec::panda_5cm().rotation;
    let candidates: Vec<[f64; 3]> = map
        .points
        .iter()
        .filter(|p| p.index.is_none())
        .map(|p| p.position)
        .filter(|p| {
            let v = kinematics::Vector3::from(*p);
            spheres.iter().all(|(c, r)| (v - c).norm() <= *r)
        })
        .collect();
    let sample: Vec<[f64; 3]> = candidates.iter().step_by(8).copied().collect();
    use rayon::prelude::*;
    let seed = vec![0.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.0];
    let reached = sample
        .par_iter()
        .filter(|p| {
            let target = Pose::from_parts(Translation3::new(p[0], p[1], p[2]), rotation);
            kinematics::ik::solve(&panda, &target, &seed, &options)
                .unwrap()
                .converged
        })
        .count();
    let missed = reached as f64 * candidates.len() as f64 / sample.len() as f64;
    let reachable = map.reachable() as f64 + missed;
    eprintln!(
        "{} unreachable inside the spheres, {} sampled, {reached} reached by the reference: \
         about {missed:.0} of {reachable:.0} reachable points missed",
        candidates.len(),
        sample.len()
    );
    assert!(
        missed <= 0.01 * reachable,
        "about {missed:.0} false unreachable of {reachable:.0}"
    );
}
