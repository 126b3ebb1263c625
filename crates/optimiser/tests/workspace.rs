//! Workspace maps and trajectory placement (CAD&A 2023, docs/models.md §8).

use kinematics::{preset, urdf, Matrix3, Pose, Rotation3, Translation3, Vector3};
use optimiser::workspace::placement::{search, PlacementSearch, SlicePlane, Trajectory};
use optimiser::workspace::{build_map, maximise, Axis, MapIndex, MapSpec, PointSolver, Redundancy};

fn paper_rotation() -> Rotation3 {
    optimiser::workspace::paper_flange_rotation()
}

/// `data/robots/panda.urdf`, written from Franka's published DH table, equals the preset.
#[test]
fn panda_urdf_written_from_franka_kinematics_equals_the_preset() {
    let (xml, root, tip) = preset::urdf("panda").unwrap();
    let u = urdf::parse(xml, "panda.urdf", root, tip).unwrap();
    let p = preset::load("panda").unwrap();
    for k in 0..200 {
        let q: Vec<f64> = (0..7)
            .map(|i| ((k * 7 + i) as f64 * 0.77).sin() * 1.5)
            .collect();
        let (a, b) = (u.fk(&q).unwrap(), p.fk(&q).unwrap());
        assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
        assert!((a.rotation.matrix() - b.rotation.matrix()).amax() < 1e-12);
    }
    for (a, b) in u.joints().iter().zip(p.joints()) {
        let (la, lb) = (a.limits.unwrap(), b.limits.unwrap());
        assert!((la.lower - lb.lower).abs() < 1e-9 && (la.upper - lb.upper).abs() < 1e-9);
        assert_eq!(a.max_effort, b.max_effort);
    }
}

/// Placement search recovers the known optimum of a synthetic map: a Gaussian bump at c; a
/// full circle of radius r scores its worst point, best when centred on c (every sample at r).
#[test]
fn placement_search_recovers_a_synthetic_optimum() {
    let c = Vector3::new(0.23, -0.11, 0.4);
    let traj = Trajectory::arc(0.2, 0.0, 330f64.to_radians(), 12).unwrap();
    let plane = SlicePlane::of_axis(Axis::Z, 0.4);
    let spec = PlacementSearch {
        a: (-0.5, 0.5),
        b: (-0.5, 0.5),
        step: 0.05,
        beta_step: 30f64.to_radians(),
        refine: true,
    };
    let bump = |pts: &[Vector3], _: &[Vector3]| {
        pts.iter()
            .map(|p| (-(p - c).norm_squared() / 0.1).exp())
            .reduce(f64::min)
    };
    let r = search(&traj, &plane, &spec, bump).unwrap().unwrap();
    let b = r.best.placement;
    assert!(
        (b.a - c.x).abs() < 0.01 && (b.b - c.y).abs() < 0.01,
        "{b:?}"
    );
    assert!(
        (r.best.m_min - (-0.04f64 / 0.1).exp()).abs() < 1e-3,
        "{}",
        r.best.m_min
    );
    assert!(r.worst.m_min < r.best.m_min);
}

/// UR5e map with the flange pointing down. For a UR arm the 6 × 6 Jacobian's determinant
/// factors as `det J = s3·s5·a2·a3·(a2·c2 + a3·c23 + d5·s234)`: zero exactly on the elbow
/// (sin q3 = 0), wrist (sin q5 = 0) and shoulder (wrist centre on the axis of joint 1)
/// singular surfaces. The map's Yoshikawa index (= |det J| for a square J) must equal that
/// product at every reachable point (1e-9), so its zeros sit on those surfaces and nowhere else;
/// and the plane must cross at least one of them.
#[test]
fn ur_map_zeros_sit_on_the_singular_surfaces() {
    let ur = preset::load("ur5e").unwrap();
    let (a2, a3, d5) = (-0.425, -0.3922, 0.0997);
    let down = Rotation3::from_matrix_unchecked(Matrix3::new(
        1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0,
    ));
    let spec = MapSpec {
        x: (-0.9, 0.9),
        y: (-0.9, 0.9),
        z: (0.1, 0.1),
        step: 0.05,
        rotation: down,
        index: MapIndex::Yoshikawa,
        redundancy: Redundancy::Seed,
    };
    let map = build_map(&ur, &spec).unwrap();
    let top = map.best().unwrap().index.unwrap();
    let mut near_zero = 0;
    for p in map.points.iter().filter(|p| p.index.is_some()) {
        let q = p.q.as_ref().unwrap();
        let (s3, s5) = (q[2].sin(), q[4].sin());
        let shoulder = a2 * q[1].cos() + a3 * (q[1] + q[2]).cos() + d5 * (q[1] + q[2] + q[3]).sin();
        let factored = (s3 * s5 * a2 * a3 * shoulder).abs();
        let m = p.index.unwrap();
        assert!(
            (m - factored).abs() < 1e-9,
            "m = {m}, factored {factored} at {:?}",
            p.position
        );
        if m < 0.02 * top {
            near_zero += 1;
        }
    }
    assert!(near_zero > 0);
}

#[test]
fn maximise_never_returns_less_than_seed() {
    let panda = preset::load("panda").unwrap();
    let solver = PointSolver::new(&panda);
    let mut jac = kinematics::Matrix6xX::zeros(7);
    let mut gained = 0;
    for (x, y, z) in [
        (0.4, 0.0, 0.4),
        (0.3, 0.3, 0.5),
        (0.5, -0.2, 0.3),
        (0.2, 0.4, 0.6),
    ] {
        let target = Pose::from_parts(Translation3::new(x, y, z), paper_rotation());
        let Some((_, q)) = solver
            .solve_point(&target, Redundancy::Seed, &MapIndex::Yoshikawa, &mut jac)
            .unwrap()
        else {
            continue;
        };
        let m0 = MapIndex::Yoshikawa.value(&panda, &q, &mut jac).unwrap();
        let q1 = maximise(&panda, &target, &q, &MapIndex::Yoshikawa).unwrap();
        let m1 = MapIndex::Yoshikawa.value(&panda, &q1, &mut jac).unwrap();
        assert!(m1 >= m0, "{m1} < {m0}");
        assert!(panda.within_limits(&q1, 1e-9));
        let (pe, oe) = kinematics::ik::pose_error(&target, &panda.fk(&q1).unwrap());
        assert!(pe < 1e-6 && oe < 1e-6);
        if m1 > m0 * 1.01 {
            gained += 1;
        }
    }
    assert!(
        gained > 0,
        "the null space should offer a better posture somewhere"
    );
}

#[test]
fn map_does_not_depend_on_the_thread_count() {
    let panda = preset::load("panda").unwrap();
    let spec = MapSpec {
        x: (0.2, 0.6),
        y: (-0.3, 0.3),
        z: (0.3, 0.5),
        step: 0.1,
        rotation: paper_rotation(),
        index: MapIndex::Translational,
        redundancy: Redundancy::Seed,
    };
    let run = |t| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
            .install(|| build_map(&panda, &spec).unwrap())
    };
    assert_eq!(run(1), run(2));
}

/// The Panda's abduction arc (0.3 m, 0–180°) in the z = −0.05 m slice: the best placement's
/// joint path, checked by FK and joint differences rather than by the solver — every sample
/// reached at the fixed orientation, every joint within its limits, no joint moving more than
/// `MAX_JOINT_STEP` between samples, `m_min` the smallest index along it, the placement inside
/// the search box; `Maximise` at least `Seed`.
#[test]
fn best_placement_is_a_continuous_path_inside_the_box() {
    use optimiser::workspace::placement::{study, PathScoring};
    let panda = preset::load("panda").unwrap();
    let traj = Trajectory::arc(0.3, 0.0, std::f64::consts::PI, 19).unwrap();
    let plane = SlicePlane::of_axis(Axis::Z, -0.05);
    let spec = PlacementSearch {
        a: (-0.2, 0.3),
        b: (0.1, 0.5),
        step: 0.1,
        beta_step: 30f64.to_radians(),
        refine: true,
    };
    let mut m_opt = Vec::new();
    for redundancy in [Redundancy::Seed, Redundancy::Maximise] {
        let scoring = PathScoring {
            rotation: paper_rotation(),
            index: MapIndex::Yoshikawa,
            redundancy,
            obstacles: None,
            force_n: None,
        };
        let s = study(&panda, &scoring, &traj, &plane, &spec)
            .unwrap()
            .unwrap();
        let p = s.best.scored.placement;
        assert!(
            (-0.2..=0.3).contains(&p.a) && (0.1..=0.5).contains(&p.b),
            "{p:?}"
        );
        assert_eq!(s.best_path.len(), 19);
        let (pts, _) = p.apply(&traj, &plane);
        let mut jac = kinematics::Matrix6xX::zeros(7);
        let mut smallest = f64::INFINITY;
        for (k, (position, (m, q))) in s.best_path.iter().enumerate() {
            assert_eq!(*position, [pts[k].x, pts[k].y, pts[k].z]);
            let target = Pose::from_parts(Translation3::from(pts[k]), paper_rotation());
            let (pe, oe) = kinematics::ik::pose_error(&target, &panda.fk(q).unwrap());
            assert!(pe < 1e-6 && oe < 1e-6, "sample {k}: {pe} m, {oe} rad");
            assert!(panda.within_limits(q, 1e-9));
            let recomputed = MapIndex::Yoshikawa.value(&panda, q, &mut jac).unwrap();
            assert!((recomputed - m).abs() < 1e-12);
            smallest = smallest.min(*m);
            if k > 0 {
                let step = q
                    .iter()
                    .zip(&s.best_path[k - 1].1 .1)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(
                    step <= optimiser::workspace::MAX_JOINT_STEP,
                    "jump {step} at {k}"
                );
            }
        }
        assert_eq!(smallest, s.best.scored.m_min);
        assert!(s.best.scored.m_min >= s.search.best.m_min - 1e-12);
        m_opt.push(s.best.scored.m_min);
    }
    assert!(
        m_opt[1] >= m_opt[0],
        "maximise {} < seed {}",
        m_opt[1],
        m_opt[0]
    );
}

/// A trajectory placed in a tilted plane (through (0.45, 0, 0.35), normal (1, 0, 1)): every
/// sample of the best path lies in the plane, on the arc's radius from the placement's centre,
/// and the robot reaches it.
#[test]
fn placement_in_a_tilted_plane_stays_in_it() {
    use optimiser::workspace::placement::{study, PathScoring};
    let panda = preset::load("panda").unwrap();
    let traj = Trajectory::arc(0.2, 0.0, std::f64::consts::FRAC_PI_2, 7).unwrap();
    let plane = SlicePlane::through([0.45, 0.0, 0.35], [1.0, 0.0, 1.0]).unwrap();
    let spec = PlacementSearch {
        a: (-0.3, 0.3),
        b: (-0.3, 0.3),
        step: 0.1,
        beta_step: 45f64.to_radians(),
        refine: false,
    };
    let scoring = PathScoring {
        rotation: paper_rotation(),
        index: MapIndex::Yoshikawa,
        redundancy: Redundancy::Seed,
        obstacles: None,
        force_n: None,
    };
    let s = study(&panda, &scoring, &traj, &plane, &spec)
        .unwrap()
        .unwrap();
    let n = Vector3::new(1.0, 0.0, 1.0).normalize();
    let centre = plane.point(s.best.scored.placement.a, s.best.scored.placement.b);
    for (p, (_, q)) in &s.best_path {
        let p = Vector3::from(*p);
        assert!((p - Vector3::new(0.45, 0.0, 0.35)).dot(&n).abs() < 1e-12);
        assert!(((p - centre).norm() - 0.2).abs() < 1e-12);
        let reached = panda.fk(q).unwrap().translation.vector;
        assert!((reached - p).norm() < 1e-6);
    }
}
