//! `--redundancy maximise` on the Panda against an independent multi-start reference: what the
//! map reports at a point is the best of the point's whole self-motion (docs/models.md §8).

mod common;

use kinematics::{preset, Chain, Matrix6xX, Pose, Translation3};
use optimiser::numerics::self_motion;
use optimiser::workspace::{build_map, MapIndex, MapSpec, Redundancy};
use rayon::prelude::*;

/// The reference at one target: uniform random configurations inside the limits (a generator
/// of this test, seeded by the point), each solved by the kinematics crate's numerical IK
/// (1e-6 m and rad, 100 iterations, no restarts); the best converged Yoshikawa index among the
/// first 64, 128 and 256 starts, each climbed over the self-motion; `None` when no start
/// converges.
fn reference(panda: &Chain, target: &Pose, seed: u64) -> [Option<f64>; 3] {
    let options = kinematics::ik::IkOptions::default()
        .with_tolerances(1e-6, 1e-6)
        .with_max_iterations(100)
        .with_restarts(0);
    let mut random = common::RandomStarts::new(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let mut jac = Matrix6xX::zeros(7);
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut bests: [Option<Vec<f64>>; 3] = [None, None, None];
    for n in 1..=256 {
        let start = random.next(panda);
        let s = kinematics::ik::solve(panda, target, &start, &options).unwrap();
        if s.converged {
            let m = MapIndex::Yoshikawa.value(panda, &s.q, &mut jac).unwrap();
            if best.as_ref().is_none_or(|(b, _)| m > *b) {
                best = Some((m, s.q));
            }
        }
        if let Some(k) = [64, 128, 256].iter().position(|&c| c == n) {
            bests[k] = best.as_ref().map(|(_, q)| q.clone());
        }
    }
    bests.map(|q| {
        let q = self_motion::climb(panda, target, &q?, |q| {
            MapIndex::Yoshikawa.value(panda, q, &mut Matrix6xX::zeros(7))
        })
        .unwrap();
        Some(MapIndex::Yoshikawa.value(panda, &q, &mut jac).unwrap())
    })
}

/// A full slice of the paper's Panda map (z = 0, 5 cm, flange rows (0 0 1, 0 1 0, −1 0 0),
/// Yoshikawa) with `maximise`, against the reference with 256 starts at every point inside
/// the reach spheres: every point the reference reaches is reached; the ratio map/reference
/// has its 5th percentile ≥ 0.99 and no point below 0.95. The reference's own stability is
/// printed: how many points its first 64 and 128 starts leave more than 0.1 % below its 256,
/// and where the map beats it.
#[test]
fn maximise_finds_the_best_of_each_points_self_motion() {
    let panda = preset::load("panda").unwrap();
    let spec = MapSpec {
        z: (0.0, 0.0),
        redundancy: Redundancy::Maximise,
        ..MapSpec::panda_5cm()
    };
    let map = build_map(&panda, &spec).unwrap();
    let spheres = panda.reach_spheres();
    let points: Vec<_> = map
        .points
        .iter()
        .filter(|p| {
            let v = kinematics::Vector3::from(p.position);
            spheres.iter().all(|(c, r)| (v - c).norm() <= *r)
        })
        .collect();
    let rows: Vec<(Option<f64>, [Option<f64>; 3])> = points
        .par_iter()
        .enumerate()
        .map(|(k, p)| {
            let target = Pose::from_parts(
                Translation3::new(p.position[0], p.position[1], p.position[2]),
                spec.rotation,
            );
            (p.index, reference(&panda, &target, k as u64))
        })
        .collect();
    let mut ratios = Vec::new();
    let mut unstable = [0usize; 2];
    let mut above = 0;
    for (p, (mine, [r64, r128, r256])) in points.iter().zip(&rows) {
        let Some(r) = r256 else { continue };
        let mine = mine.unwrap_or_else(|| panic!("{:?}: the reference reaches it", p.position));
        ratios.push(mine / r);
        if mine > r * 1.001 {
            above += 1;
        }
        for (count, fewer) in unstable.iter_mut().zip([r64, r128]) {
            if fewer.is_none_or(|f| f < r * 0.999) {
                *count += 1;
            }
        }
    }
    ratios.sort_by(f64::total_cmp);
    let p5 = ratios[ratios.len() / 20];
    eprintln!(
        "{} points reached by the reference, {} by the map; ratio min {:.4}, 5th percentile \
         {p5:.4}, median {:.4}, {above} points more than 0.1 % above it; the reference with \
         64 / 128 starts {} / {} points more than 0.1 % below its 256",
        ratios.len(),
        map.reachable(),
        ratios[0],
        ratios[ratios.len() / 2],
        unstable[0],
        unstable[1]
    );
    assert!(ratios.len() > 300, "{} points", ratios.len());
    assert!(p5 >= 0.99, "5th percentile {p5}");
    assert!(ratios[0] >= 0.95, "worst point {}", ratios[0]);
}
