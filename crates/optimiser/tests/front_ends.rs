//! The pieces the command line calls for `map`, `place`, `batch` and `merge`, each against an
//! independent computation: the orientation scan against mapping every candidate by hand, the
//! automatic slice against the map's own best slice, the CSV table against its header, the
//! shard resolution against the partition it must give, the merge against the rows it joins.

use optimiser::study::merge::{merge, ShardContents};
use optimiser::study::record::{parse_rows, StudyRecord};
use optimiser::study::shard::{requested, Shard};
use optimiser::study::table::Columns;
use optimiser::study::{CaseOptimum, CaseResult, Study};
use optimiser::workspace::placement::{path_csv, PlacementSearch, SliceChoice, SlicePlane};
use optimiser::workspace::scan::{orientation_candidates, reach_box, scan_orientations};
use optimiser::workspace::{build_map, map_obstacles, Axis, MapSpec};
use std::path::Path;

fn small_ur_spec() -> MapSpec {
    MapSpec {
        x: (0.2, 0.6),
        y: (-0.3, 0.3),
        z: (-0.2, 0.4),
        step: 0.2,
        ..MapSpec::panda_5cm()
    }
}

#[test]
fn the_scan_keeps_the_candidate_of_the_largest_mean_index() {
    let ur = kinematics::preset::load("ur5e").unwrap();
    let spec = small_ur_spec();
    let scan = scan_orientations(&ur, &spec, Some(30.0), None).unwrap();
    assert_eq!(scan.candidates.len(), 7);
    // Every candidate mapped on its own: the kept one has the largest mean, the first of equals.
    let mut best = (f64::NEG_INFINITY, 0);
    for (k, (label, rotation)) in orientation_candidates(&spec.rotation, Some(30.0))
        .unwrap()
        .into_iter()
        .enumerate()
    {
        let map = build_map(&ur, &MapSpec { rotation, ..spec }).unwrap();
        let mean = map.points.iter().filter_map(|p| p.index).sum::<f64>() / map.points.len() as f64;
        assert_eq!(scan.candidates[k].tilt, label);
        assert_eq!(scan.candidates[k].mean_index, mean);
        if mean > best.0 {
            best = (mean, k);
        }
    }
    let kept = orientation_candidates(&spec.rotation, Some(30.0)).unwrap()[best.1].1;
    assert_eq!(scan.rotation, kept);
    assert!(orientation_candidates(&spec.rotation, Some(0.0)).is_err());
    assert!(orientation_candidates(&spec.rotation, Some(f64::NAN)).is_err());
}

#[test]
fn an_automatic_slice_is_the_best_z_slice_of_the_reach_map() {
    let ur = kinematics::preset::load("ur5e").unwrap();
    let spec = small_ur_spec();
    let plane = SliceChoice::Auto.resolve(&ur, &spec, None, 0.0).unwrap();
    let b = reach_box(&ur);
    let map = build_map(
        &ur,
        &MapSpec {
            x: (b[0], b[1]),
            y: (b[2], b[3]),
            z: (b[4], b[5]),
            step: 0.05,
            ..spec
        },
    )
    .unwrap();
    let (_, z, _) = map.best_slice_above(Axis::Z, 0.5, 0.0).unwrap();
    assert_eq!(plane, SlicePlane::of_axis(Axis::Z, z));
    assert!(z >= 0.0);
    let through = "plane=0.4,0,0.3,1,0,0".parse::<SliceChoice>().unwrap();
    assert_eq!(
        through.resolve(&ur, &spec, None, 0.0).unwrap(),
        SlicePlane::through([0.4, 0.0, 0.3], [1.0, 0.0, 0.0]).unwrap()
    );
    for bad in ["plane=1,2,3", "z=abc", "q=1", "z=inf", "plane=0,0,0,0,0,0"] {
        let r = bad
            .parse::<SliceChoice>()
            .and_then(|c| c.resolve(&ur, &spec, None, 0.0));
        assert!(r.is_err(), "{bad}");
    }
}

#[test]
fn the_default_search_spans_three_quarters_of_the_reach_and_bad_steps_are_refused() {
    let panda = kinematics::preset::load("panda").unwrap();
    let s = PlacementSearch::around(&panda);
    let r = (panda.reach_bound() * 0.75).min(1.5);
    assert_eq!((s.a, s.b, s.step), ((-r, r), (-r, r), 0.05));
    assert!((s.beta_step - 15f64.to_radians()).abs() < 1e-15);
    assert!(PlacementSearch::from_values([0.0, 1.0, 0.0, 1.0, 0.0, 15.0]).is_err());
    assert!(PlacementSearch::from_values([0.0, 1.0, 0.0, 1.0, 0.1, -1.0]).is_err());
}

#[test]
fn a_path_csv_has_one_row_per_sample_with_joints_in_degrees() {
    let ur = kinematics::preset::load("ur5e").unwrap();
    let q = vec![0.5, -1.0, 1.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0];
    let csv = path_csv(&ur, &[([0.1, 0.2, 0.3], (0.07, q.clone()))]).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "sample,x,y,z,index,q1,q2,q3,q4,q5,q6");
    let cells: Vec<f64> = lines[1].split(',').map(|c| c.parse().unwrap()).collect();
    assert_eq!(&cells[..5], &[0.0, 0.1, 0.2, 0.3, 0.07]);
    assert!((cells[10] - 0.0).abs() < 1e-12 && (cells[9] - 90.0).abs() < 1e-12);
    assert!(path_csv(&ur, &[([f64::NAN, 0.0, 0.0], (0.1, q))]).is_err());
}

#[test]
fn map_obstacles_refuse_a_frame_and_a_robot_without_solids() {
    let panda = kinematics::preset::load("panda").unwrap();
    let (c, g) = map_obstacles(&panda, &[], 0.0, true, "").unwrap();
    assert!(c.is_some() && g.mount && g.obstacles == 0);
    let shape: kinematics::geometry::ShapeSpec = toml::from_str(
        "name = \"desk\"\nkind = \"box\"\nsize = [1.0, 1.0, 0.1]\nxyz = [0.5, 0, -0.2]\nframe = \"patient\"\n",
    )
    .unwrap();
    let e = map_obstacles(&panda, std::slice::from_ref(&shape), 0.0, true, "o.toml").unwrap_err();
    assert!(
        e.to_string().contains("o.toml: obstacle[0] ('desk').frame"),
        "{e}"
    );
    let mut bare = panda.clone();
    bare.set_geometry(Vec::new()).unwrap();
    let (c, g) = map_obstacles(&bare, &[], 0.0, true, "").unwrap();
    assert!(c.is_none() && !g.mount && g.note.is_some());
    let no_frame = kinematics::geometry::ShapeSpec {
        frame: None,
        ..shape
    };
    assert!(map_obstacles(&bare, &[no_frame], 0.0, true, "o.toml").is_err());
}

fn row(study: &Study, k: usize, value: f64) -> CaseResult {
    CaseResult {
        study: study.hash.clone(),
        case_id: study.cases[k].id.clone(),
        index: k,
        params: study.cases[k].params.clone(),
        optima: vec![CaseOptimum {
            plane: "I".into(),
            objective: "velocity".into(),
            base: [0.1, 0.2, 0.3],
            value,
            grid_value: value - 0.01,
            feasible_poses: None,
            min_clearance_m: None,
        }],
        evaluations: Vec::new(),
        time_s: 1.5,
    }
}

fn study() -> Study {
    Study::from_toml_str(
        "name = \"t\"\n[axes]\nheight = [1.6, 1.7, 1.8, 1.9]\n",
        "t.toml",
        Path::new("."),
    )
    .unwrap()
}

#[test]
fn a_rows_csv_line_has_a_cell_for_every_header_column() {
    let s = study();
    let cols = Columns::of_study(&s).unwrap();
    let header = cols.header();
    let r = row(&s, 1, 0.8);
    let line = cols.row(&r);
    assert_eq!(header.split(',').count(), line.split(',').count());
    let at = |name: &str| {
        let k = header.split(',').position(|h| h == name).unwrap();
        line.split(',').nth(k).unwrap().to_string()
    };
    assert_eq!(at("I_velocity_iav"), "0.8");
    assert_eq!(at("height"), "1.7");
    assert_eq!(at("time_s"), "1.5");
}

#[test]
fn rows_read_back_keep_whole_lines_and_refuse_strangers() {
    let s = study();
    let record = StudyRecord::of(&s, None);
    let line = serde_json::to_string(&row(&s, 0, 0.8)).unwrap();
    let torn = format!("{line}\n{}", &line[..line.len() / 2]);
    let (rows, whole) = parse_rows(&torn, &record, "cases.jsonl").unwrap();
    assert_eq!((rows.len(), whole), (1, line.len() + 1));
    let other = line.replace(&s.hash, "0000000000000000");
    let e = parse_rows(&format!("{other}\n"), &record, "cases.jsonl").unwrap_err();
    assert!(e.to_string().contains("cases.jsonl: line 1"), "{e}");
}

#[test]
fn shards_from_the_environment_partition_the_study() {
    let s = study();
    // A Slurm array 0..=3 gives shards 1..=4 of 4, which hold every case once.
    let mut held = vec![0; s.cases.len()];
    for id in 0..4 {
        let env = |v: &str| match v {
            "SLURM_ARRAY_TASK_ID" => Some(id.to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some("0".into()),
            "SLURM_ARRAY_TASK_MAX" => Some("3".into()),
            _ => None,
        };
        let shard = requested(Some("auto"), None, env).unwrap().unwrap();
        assert_eq!(shard, Shard::new(id + 1, 4).unwrap());
        for c in &s.cases {
            held[c.index] += usize::from(shard.holds(c.index));
        }
    }
    assert!(held.iter().all(|&n| n == 1));
    let k8s = |v: &str| (v == "JOB_COMPLETION_INDEX").then(|| "2".to_string());
    assert_eq!(
        requested(Some("auto"), Some(3), k8s).unwrap(),
        Some(Shard::new(3, 3).unwrap())
    );
    assert!(requested(Some("auto"), None, k8s).is_err());
    assert!(requested(Some("auto"), None, |_| None).is_err());
    assert!(requested(Some("1/2"), Some(2), |_| None).is_err());
    assert!(requested(None, Some(2), |_| None).is_err());
    assert!(requested(Some("3/2"), None, |_| None).is_err());
}

#[test]
fn merged_shards_hold_every_case_once_in_order() {
    let s = study();
    let shard = |k: usize, ids: &[usize]| ShardContents {
        origin: format!("s{k}"),
        record: StudyRecord::of(&s, Some(Shard::new(k, 2).unwrap())),
        rows: ids
            .iter()
            .map(|&i| row(&s, i, 0.5 + i as f64 / 10.0))
            .collect(),
        errors: Vec::new(),
    };
    let m = merge(vec![shard(2, &[1, 3]), shard(1, &[0, 2])]).unwrap();
    assert_eq!(
        m.rows.iter().map(|r| r.index).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );
    assert_eq!(m.record.shard, None);
    let e = merge(vec![shard(1, &[0, 2]), shard(1, &[0, 2])])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("2 case(s) missing") && e.contains("2 case(s) twice"),
        "{e}"
    );
    assert!(merge(Vec::new()).is_err());
}
