//! Collision checks of stations: geometry placed where the kinematics put it, the pruned
//! search against brute force, distances worked out by hand, and the verdicts the docs quote
//! (docs/collisions.md).

use kinematics::geometry::{Point3, Shape, Solid};
use kinematics::human::{HumanArm, Side};
use kinematics::{Pose, Rotation3, Translation3, Vector3};
use optimiser::collision::{
    with_handle, Collider, CollisionSpec, Collisions, PatientBody, DEFAULT_CLEARANCE_M,
};
use optimiser::layout::{self, Scenario};
use optimiser::station::{IkPolicy, Station, StationOptions};

fn spec(h: f64) -> CollisionSpec {
    let arm = HumanArm::from_height(h, Side::Right).unwrap();
    CollisionSpec {
        body: Some(PatientBody::seated(h, &arm.lengths, arm.side)),
        obstacles: Vec::new(),
        clearance_m: DEFAULT_CLEARANCE_M,
    }
}

fn station(preset: &str, handle: f64, policy: IkPolicy) -> Station {
    let arm = HumanArm::from_height(1.70, Side::Right).unwrap();
    let robot = with_handle(kinematics::preset::load(preset).unwrap(), handle).unwrap();
    Station::new(&arm, robot, StationOptions::default().with_policy(policy))
        .unwrap()
        .with_collisions(&spec(1.70))
        .unwrap()
}

fn ball_at(p: [f64; 3], r: f64) -> Collider {
    Collider::new(
        &Solid::new(
            "ball",
            Pose::from_parts(Translation3::new(p[0], p[1], p[2]), Rotation3::identity()),
            Shape::Sphere { radius: r },
        )
        .unwrap(),
    )
    .unwrap()
}

#[test]
fn a_base_inside_the_torso_is_infeasible_at_every_closed_pose() {
    let s = station("ur5e-thesis", 0.12, IkPolicy::Best);
    // The torso's centre: midline x = −0.259·1.70/2, chest height.
    let e = s.evaluate(&Vector3::new(-0.22, 0.0, -0.25)).unwrap();
    let closed = e.poses.iter().filter(|p| p.closed).count();
    assert!(closed > 0, "some poses close from inside the torso");
    assert_eq!(e.feasible_poses(), 0);
    assert_eq!(e.scores.velocity, 0.0);
    assert_eq!(e.scores.force, 0.0);
}

#[test]
fn the_pruned_search_finds_the_brute_force_minimum_at_every_closed_pose() {
    for (policy, base) in [
        (IkPolicy::Best, [-0.2, 1.1, 0.0]),
        (IkPolicy::Best, [0.4, 0.0, 0.0]),
        (IkPolicy::Nearest, [0.3, 0.6, -0.27]),
        (IkPolicy::Seeded, [-0.2, 1.1, 0.0]),
    ] {
        let s = station("ur5e-thesis", 0.12, policy);
        let b = Vector3::from(base);
        let e = s.evaluate(&b).unwrap();
        for (k, p) in e.poses.iter().enumerate().filter(|(_, p)| p.closed) {
            let pairs = s.pair_distances(&b, k, &p.robot_q).unwrap().unwrap();
            let brute = pairs
                .iter()
                .filter(|d| d.check == "margin")
                .map(|d| d.distance_m)
                .fold(f64::INFINITY, f64::min);
            let c = p.clearance.as_ref().unwrap();
            assert!(
                (c.clearance_m - brute).abs() < 1e-12,
                "{policy:?} {base:?} pose {}: {} vs {brute}",
                p.label,
                c.clearance_m
            );
            let self_hit = pairs
                .iter()
                .any(|d| d.check == "self" && d.distance_m <= 0.0);
            assert_eq!(c.self_collision.is_some(), self_hit);
            assert_eq!(
                p.feasible,
                Some(brute >= DEFAULT_CLEARANCE_M && !self_hit),
                "pose {}",
                p.label
            );
        }
    }
}

#[test]
fn the_base_to_shoulders_distance_beside_the_shoulder_is_the_hand_computed_one() {
    // Base at (0.4, 0, 0): UR5e base cylinder (radius 0.076 m, z from 0 to 0.1 m about the
    // base's axis) against the capsule joining the shoulders (axis from the origin to
    // x = −0.259·1.70, radius 0.03·1.70 = 0.051 m): the cylinder's bottom edge at (0.324, 0, 0)
    // faces the capsule's end at the origin, so the distance is 0.4 − 0.076 − 0.051 = 0.273 m.
    let s = station("ur5e-thesis", 0.12, IkPolicy::Best);
    let b = Vector3::new(0.4, 0.0, 0.0);
    let e = s.evaluate(&b).unwrap();
    let pairs = s
        .pair_distances(&b, 0, &e.poses[0].robot_q)
        .unwrap()
        .unwrap();
    let d = pairs
        .iter()
        .find(|d| d.robot == "base" && d.other == "shoulders")
        .unwrap();
    assert!(
        (d.distance_m - (0.4 - 0.076 - 0.03 * 1.70)).abs() < 1e-6,
        "{}",
        d.distance_m
    );
}

#[test]
fn the_thesis_station_without_a_handle_puts_the_wrist_into_the_hand() {
    // The thesis's robot target is the grip point itself (no handle): its wrist housings
    // overlap the patient's hand and forearm at the thesis's optimum; the check says so.
    let s = station("ur5e-thesis", 0.0, IkPolicy::Seeded);
    let e = s.evaluate(&Vector3::new(-0.2, 1.1, 0.0)).unwrap();
    assert_eq!(e.poses.iter().filter(|p| p.closed).count(), 18);
    assert_eq!(e.feasible_poses(), 0);
    assert_eq!(e.min_clearance(), Some(0.0));
    for p in &e.poses {
        let c = p.clearance.as_ref().unwrap();
        assert!(
            ["hand", "forearm"].contains(&c.other.as_str()),
            "{}: {}",
            p.label,
            c.other
        );
    }
}

#[test]
fn the_clinic_optimum_keeps_the_margin_at_every_pose() {
    let text = include_str!("../data/scenarios/clinic-h170.toml");
    let scenario = Scenario::from_toml_str(text, "clinic-h170.toml").unwrap();
    let s = scenario.station().unwrap();
    let planes = layout::optimise(&scenario.problem(&s)).unwrap();
    for p in &planes {
        for o in &p.objectives {
            let best = o.refined.as_ref().unwrap_or(&o.grid);
            let e = s.evaluate(&Vector3::from(best.base)).unwrap();
            let closed = e.poses.iter().filter(|p| p.closed).count();
            assert!(
                closed >= 16,
                "plane {} {}: {closed} closed",
                p.map.plane.name,
                o.name
            );
            assert_eq!(
                e.feasible_poses(),
                closed,
                "plane {} {}",
                p.map.plane.name,
                o.name
            );
            assert!(e.min_clearance().unwrap() >= scenario.station.clearance_m);
        }
    }
}

#[test]
fn robots_do_not_overlap_themselves_at_home_and_do_when_folded() {
    let c = Collisions::new(&kinematics::preset::load("ur5e").unwrap(), &spec(1.70)).unwrap();
    let ur = kinematics::preset::load("ur5e").unwrap();
    let far = Translation3::new(3.0, 3.0, 0.0);
    let arm = HumanArm::from_height(1.70, Side::Right)
        .unwrap()
        .chain()
        .unwrap();
    let arm_frames = arm.link_frames(&[0.0; 7]).unwrap();
    let d = |q: [f64; 6]| c.check(&ur.link_frames(&q).unwrap(), &far, &arm_frames, true);
    // UR's home pose (upright) and the stretched zero pose: no overlap.
    let h = std::f64::consts::FRAC_PI_2;
    assert!(d([0.0, -h, 0.0, -h, 0.0, 0.0]).self_collision.is_none());
    assert!(d([0.0; 6]).self_collision.is_none());
    // The elbow folded to 170°: the forearm lies on the upper arm.
    assert!(d([0.0, -h, 170f64.to_radians(), 0.0, 0.0, 0.0])
        .self_collision
        .is_some());
    // Franka's "ready" pose, which its own self-collision model accepts.
    let panda = kinematics::preset::load("panda").unwrap();
    let cp = Collisions::new(&panda, &spec(1.70)).unwrap();
    let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let r = cp.check(&panda.link_frames(&ready).unwrap(), &far, &arm_frames, true);
    assert!(r.self_collision.is_none(), "{:?}", r.self_collision);
}

/// A two-link arm whose links carry a box and a cylinder, written for the test.
const TWO_LINK_URDF: &str = r#"<robot name="two">
  <link name="base"/>
  <link name="l1">
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="l2">
    <collision>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.1 0.1"/></geometry>
    </collision>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="fix" type="fixed">
    <parent link="l2"/><child link="tip"/><origin xyz="0.2 0 0"/>
  </joint>
</robot>"#;

#[test]
fn urdf_box_and_cylinder_sit_where_the_kinematics_put_their_links() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.urdf");
    std::fs::write(&path, TWO_LINK_URDF).unwrap();
    let chain = kinematics::urdf::load_file_with_geometry(&path, "base", "tip").unwrap();
    assert_eq!(chain.geometry().len(), 2);
    // q1 = 90°: link 1 (and the cylinder's axis, its URDF z turned onto the link's x) runs
    // along world y from the origin to (0, 0.5, 0); q2 = −90°: the box runs along +x from
    // (0, 0.5, 0) to (0.2, 0.5, 0).
    let q = [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2];
    let frames = chain.link_frames(&q).unwrap();
    let placed: Vec<_> = chain
        .geometry()
        .iter()
        .map(|g| Collider::new(&g.solid).unwrap().placed(&frames[g.link]))
        .collect();
    let id = Pose::identity();
    let gap = |k: usize, p: [f64; 3]| ball_at(p, 0.01).placed(&id).distance(&placed[k]);
    // Above the cylinder's middle: 0.3 − 0.05 − 0.01; beyond its end cap (at y = 0.5, flat).
    assert!((gap(0, [0.0, 0.25, 0.3]) - 0.24).abs() < 1e-6);
    assert!((gap(0, [0.0, -0.2, 0.0]) - 0.19).abs() < 1e-6);
    // Just under the axis' middle: 0.1 − 0.05 − 0.01 (inside the cylinder if its axis were
    // still the link's z).
    assert!((gap(0, [0.0, 0.25, -0.1]) - 0.04).abs() < 1e-6);
    // The box: centre (0.1, 0.5, 0), half sizes (0.1, 0.05, 0.05) along (x, y, z) of the
    // world; a ball 0.3 above its top face and one past its far end.
    assert!((gap(1, [0.1, 0.5, 0.35]) - 0.29).abs() < 1e-6);
    assert!((gap(1, [0.5, 0.5, 0.0]) - 0.29).abs() < 1e-6);
}

#[test]
fn urdf_meshes_become_hulls_and_a_missing_one_is_named() {
    let dir = tempfile::tempdir().unwrap();
    // A unit cube as an ASCII STL (12 triangles), under a package folder.
    let v = |i: u8| {
        [
            f64::from(i & 1),
            f64::from((i >> 1) & 1),
            f64::from((i >> 2) & 1),
        ]
    };
    let faces = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ];
    let mut stl = String::from("solid cube\n");
    for f in faces {
        stl.push_str("facet normal 0 0 0\nouter loop\n");
        for i in f {
            let p = v(i);
            stl.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        stl.push_str("endloop\nendfacet\n");
    }
    stl.push_str("endsolid cube\n");
    std::fs::create_dir_all(dir.path().join("pkg/meshes")).unwrap();
    std::fs::write(dir.path().join("pkg/meshes/cube.stl"), stl).unwrap();
    let urdf = |file: &str| {
        format!(
            r#"<robot name="m"><link name="base"><collision><geometry><mesh filename="{file}" scale="0.1 0.1 0.1"/></geometry></collision></link><link name="l1"/>
<joint name="j" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    let sub = dir.path().join("robots");
    std::fs::create_dir_all(&sub).unwrap();
    let path = sub.join("m.urdf");
    std::fs::write(&path, urdf("package://pkg/meshes/cube.stl")).unwrap();
    let chain = kinematics::urdf::load_file_with_geometry(&path, "base", "l1").unwrap();
    let hull = Collider::new(&chain.geometry()[0].solid).unwrap();
    // The 0.1 m cube spans [0, 0.1]³: a ball at z = 0.5 over its top is 0.4 − r away.
    let d = ball_at([0.05, 0.05, 0.5], 0.01)
        .placed(&Pose::identity())
        .distance(&hull.placed(&Pose::identity()));
    assert!((d - 0.39).abs() < 1e-6, "{d}");
    std::fs::write(&path, urdf("meshes/gone.stl")).unwrap();
    let e = kinematics::urdf::load_file_with_geometry(&path, "base", "l1")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("m.urdf") && e.contains("gone.stl") && e.contains("link 'base'"),
        "{e}"
    );
}

#[test]
fn every_preset_has_collision_solids_and_a_handle_link() {
    for name in kinematics::preset::names() {
        let chain = kinematics::preset::load(name).unwrap();
        assert!(chain.geometry().len() >= 8, "{name}");
        assert!(chain.geometry().iter().any(|g| g.hand_contact), "{name}");
        for g in chain.geometry() {
            assert!(g.solid.shape.validate().is_ok(), "{name} {}", g.solid.name);
        }
    }
    // A capsule of the UR5e upper arm runs parallel to the DH line from shoulder to elbow,
    // 0.138 m (UR's shoulder offset) along the joint-2 axis, whatever the joint values.
    let ur = kinematics::preset::load("ur5e").unwrap();
    let q = [0.3, -1.1, 0.8, -0.4, 1.2, 0.5];
    let frames = ur.link_frames(&q).unwrap();
    let g = ur
        .geometry()
        .iter()
        .find(|g| g.solid.name == "upper_arm")
        .unwrap();
    let Shape::Capsule { a, b, .. } = &g.solid.shape else {
        panic!("capsule expected")
    };
    let world = |p: &Point3| frames[g.link] * (g.solid.pose * p);
    let shoulder = frames[2].translation.vector; // on joint 2's axis
    let elbow = frames[3].translation.vector; // on joint 3's axis
    let axis = frames[2].rotation * Vector3::z();
    let expect_a = shoulder + 0.138 * axis;
    let expect_b = elbow + 0.138 * axis;
    assert!((world(a).coords - expect_a).norm() < 1e-12);
    assert!((world(b).coords - expect_b).norm() < 1e-12);
}

#[test]
fn maps_offer_no_configuration_through_the_mount_or_an_obstacle() {
    use optimiser::collision::{Obstacle, ObstacleFrame};
    use optimiser::workspace::{build_map, build_map_with, MapIndex, MapSpec, Redundancy};
    let ur = kinematics::preset::load("ur5e").unwrap();
    let block = Solid::new(
        "block",
        Pose::from_parts(Translation3::new(0.45, 0.0, 0.3), Rotation3::identity()),
        Shape::Cuboid {
            size: Vector3::new(0.2, 0.6, 0.2),
        },
    )
    .unwrap();
    let spec = CollisionSpec {
        body: None,
        obstacles: vec![
            Collisions::mounting_surface(),
            Obstacle {
                solid: block,
                frame: ObstacleFrame::Base,
            },
        ],
        clearance_m: 0.0,
    };
    let obstacles = Collisions::new(&ur, &spec).unwrap();
    let map_spec = MapSpec {
        x: (-0.8, 0.8),
        y: (-0.8, 0.8),
        z: (-0.4, 0.8),
        step: 0.1,
        rotation: optimiser::workspace::paper_flange_rotation(),
        index: MapIndex::Yoshikawa,
        redundancy: Redundancy::Seed,
    };
    let free = build_map(&ur, &map_spec).unwrap();
    let checked = build_map_with(&ur, &map_spec, Some(&obstacles)).unwrap();
    assert!(checked.reachable() < free.reachable());
    assert!(checked.reachable() > 0);
    for p in checked.points.iter().filter(|p| p.q.is_some()) {
        let [x, y, z] = p.position;
        // Not inside the block (its half sizes 0.1, 0.3, 0.1 about (0.45, 0, 0.3)).
        assert!(
            (x - 0.45).abs() > 0.1 - 1e-9 || y.abs() > 0.3 - 1e-9 || (z - 0.3).abs() > 0.1 - 1e-9,
            "{:?}",
            p.position
        );
        // No capsule of links 2 and up dips below the base plane: the lowest point of each,
        // from the link frames and the capsule's ends and radius, computed here by hand.
        let frames = ur.link_frames(p.q.as_ref().unwrap()).unwrap();
        for g in ur.geometry().iter().filter(|g| g.link >= 2) {
            if let Shape::Capsule { a, b, radius } = &g.solid.shape {
                let lowest = [a, b]
                    .iter()
                    .map(|e| (frames[g.link] * (g.solid.pose * **e)).z)
                    .fold(f64::INFINITY, f64::min)
                    - radius;
                assert!(
                    lowest >= -1e-9,
                    "{} at {:?}: {lowest}",
                    g.solid.name,
                    p.position
                );
            }
        }
    }
}
