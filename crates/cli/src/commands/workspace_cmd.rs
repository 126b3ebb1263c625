//! `rehab-layout map` and `place`: manipulability maps of a robot's workspace and the best
//! placement of an exercise trajectory in them (CAD&A 2023, docs/models.md §8).

use crate::error::{as_flag, CliError, CliResult};
use crate::files::{check_output_dir, OutputDir};
use crate::plot::{grid_heat_map_svg, GridPicture};
use crate::robot::ChainArgs;
use crate::values;
use clap::Args;
use kinematics::{pose_from_rows, Chain, Rotation3};
use optimiser::workspace::placement::{self, PlacementSearch, SlicePlane, Trajectory};
use optimiser::workspace::{build_map_with, Axis, MapIndex, MapSpec, Redundancy};
use serde::Serialize;
use std::path::PathBuf;

/// Robot selection and the fixed orientation, shared by `map` and `place`.
#[derive(Debug, Args)]
pub(crate) struct ArmArgs {
    /// The robot (default preset: panda).
    #[command(flatten)]
    source: ChainArgs,
    /// Fixed end-effector rotation, row by row (default: CAD&A 2023's rows (0,0,1), (0,1,0), (-1,0,0)).
    #[arg(long, value_name = "R11,...,R33", allow_hyphen_values = true)]
    rotation: Option<String>,
    /// Index to map.
    /// (yoshikawa: sqrt(det(J Jᵀ)) of the full Jacobian; translational: of its 3 × n
    /// translational block; inverse-condition: σ_min/σ_max; force-capacity: the largest force
    /// along --direction before a joint's torque limit, N.)
    #[arg(long, default_value = "yoshikawa")]
    index: String,
    /// Direction of the force for --index force-capacity.
    #[arg(
        long,
        value_name = "X,Y,Z",
        allow_hyphen_values = true,
        default_value = "0,0,-1"
    )]
    direction: String,
    /// Redundancy resolution.
    /// (seed: the first solution of the point's fixed list of starts — the closed-form branch
    /// nearest the middle of the joint ranges for UR arms; maximise: the best over every start
    /// or branch, climbed over the self-motion for redundant arms.) In a map and in `place`.
    #[arg(long, value_parser = values::named::<Redundancy>, default_value = "seed")]
    redundancy: Redundancy,
    /// Obstacles in the robot's base frame (a TOML file of `[[obstacle]]` entries, the scenario
    /// format, and an optional clearance_m): no configuration closer to them than the margin
    /// is used.
    #[arg(long, value_name = "FILE.toml")]
    obstacles: Option<PathBuf>,
    /// Do not treat the robot's mounting surface (the half-space below its base plane) as an
    /// obstacle (it is by default, for robots with collision solids).
    #[arg(long)]
    no_mount: bool,
    /// Worker threads (results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
}

/// What the geometry check of a map or placement covered, for the output.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct GeometryOut {
    /// Whether the mounting surface was an obstacle.
    mount: bool,
    /// Obstacles from --obstacles.
    obstacles: usize,
    /// The margin (m).
    clearance_m: f64,
    /// Why nothing was checked, when so.
    #[serde(skip_serializing_if = "Option::is_none")]
    note: Option<String>,
}

impl ArmArgs {
    fn chain(&self) -> CliResult<Chain> {
        self.source.chain("panda")
    }

    fn rotation(&self) -> CliResult<Rotation3> {
        let r = match &self.rotation {
            Some(t) => values::exactly::<9>("--rotation", t)?,
            None => [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0],
        };
        pose_from_rows(
            [0.0; 3],
            [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
        )
        .map(|p| p.rotation)
        .map_err(|e| CliError::input(format!("--{e}")))
    }

    fn index(&self) -> CliResult<MapIndex> {
        let d = if self.index == "force-capacity" {
            values::exactly::<3>("--direction", &self.direction)?
        } else {
            [0.0, 0.0, -1.0]
        };
        MapIndex::from_name(&self.index, d).map_err(as_flag)
    }

    /// The map of box `b` (XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX) at `step` with these options.
    fn map_spec(&self, b: [f64; 6], step: f64) -> CliResult<MapSpec> {
        Ok(MapSpec {
            x: (b[0], b[1]),
            y: (b[2], b[3]),
            z: (b[4], b[5]),
            step,
            rotation: self.rotation()?,
            index: self.index()?,
            redundancy: self.redundancy,
        })
    }

    /// The obstacles configurations must clear (the mounting surface unless --no-mount, and
    /// --obstacles), or `None` with a note when there is nothing to check.
    fn obstacles(
        &self,
        chain: &Chain,
    ) -> CliResult<(Option<optimiser::collision::Collisions>, GeometryOut)> {
        use optimiser::collision::{CollisionSpec, Collisions, Obstacle, ObstacleFrame};
        let mut spec = CollisionSpec {
            body: None,
            obstacles: Vec::new(),
            clearance_m: 0.0,
        };
        if let Some(path) = &self.obstacles {
            let name = path.display().to_string();
            let file = crate::obstacles::read(path)?;
            spec.clearance_m = file.clearance_m.unwrap_or(0.0);
            for (i, o) in file.obstacle.iter().enumerate() {
                if o.frame.is_some() {
                    return Err(CliError::input(format!(
                        "{name}: obstacle[{i}] ('{}').frame: map obstacles are in the robot's base frame; give no frame",
                        o.name
                    )));
                }
                let mut obstacle = Obstacle::from_spec(o, i)
                    .map_err(|e| CliError::input(format!("{name}: {e}")))?;
                obstacle.frame = ObstacleFrame::Base;
                spec.obstacles.push(obstacle);
            }
        }
        if !self.no_mount {
            spec.obstacles.push(Collisions::mounting_surface());
        }
        let out = GeometryOut {
            mount: !self.no_mount,
            obstacles: spec.obstacles.len() - usize::from(!self.no_mount),
            clearance_m: spec.clearance_m,
            note: None,
        };
        if spec.obstacles.is_empty() {
            return Ok((None, out));
        }
        if chain.geometry().is_empty() {
            if self.obstacles.is_some() {
                return Err(CliError::input(format!(
                    "--obstacles: robot '{}' has no collision solids to check",
                    chain.name()
                )));
            }
            return Ok((
                None,
                GeometryOut {
                    mount: false,
                    note: Some("not checked: the robot has no collision solids".into()),
                    ..out
                },
            ));
        }
        let c = Collisions::new(chain, &spec)
            .map_err(|e| CliError::input(format!("--obstacles: {e}")))?;
        Ok((Some(c), out))
    }

    fn pool(&self) -> CliResult<rayon::ThreadPool> {
        crate::threads::pool(self.threads)
    }
}

fn default_box(chain: &Chain) -> [f64; 6] {
    let r = (chain.reach_bound() * 0.75).min(1.5);
    let b = chain.base().translation.vector;
    [b.x - r, b.x + r, b.y - r, b.y + r, b.z - 0.5 * r, b.z + r]
}

/// Options of `map`.
#[derive(Debug, Args)]
pub(crate) struct MapArgs {
    #[command(flatten)]
    arm: ArmArgs,
    /// Box of positions XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX (m; default: around the robot's reach).
    #[arg(
        long = "box",
        value_name = "XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX",
        allow_hyphen_values = true
    )]
    bounds: Option<String>,
    /// Grid step (m).
    #[arg(long, default_value_t = 0.05)]
    step: f64,
    /// Scan flange orientations: besides --rotation, it tilted by ±DEG about the base's x, y
    /// and z axes (6 more candidates); every candidate is mapped and the map of the largest
    /// mean index (unreachable points counting 0) kept, as CAD&A 2023 keeps the orientation
    /// with the highest manipulability.
    #[arg(long, value_name = "DEG")]
    scan_tilt: Option<f64>,
    /// The axis the best slice is taken along: x, y or z.
    #[arg(long, value_parser = values::named::<Axis>, default_value = "z")]
    slice_axis: Axis,
    /// Count only points at or above this height for the best slice (m, base frame; default 0,
    /// the mounting surface, when it is an obstacle, else no bound).
    #[arg(long, allow_hyphen_values = true)]
    min_z: Option<f64>,
    /// Write map.csv and a picture of the best slice into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct MapOut {
    robot: String,
    index: &'static str,
    /// The flange rotation mapped (rows), the best of the scan with --scan-tilt.
    rotation: [[f64; 3]; 3],
    /// Every scanned orientation's figures, with --scan-tilt.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    scan: Vec<ScanOut>,
    points: usize,
    reachable: usize,
    best: Option<BestOut>,
    best_slice: Option<SliceOut>,
    geometry: GeometryOut,
    elapsed_s: f64,
}

#[derive(Serialize)]
struct ScanOut {
    /// The tilt from --rotation: `nominal`, or an axis and a signed angle (`x+15`).
    tilt: String,
    /// Mean index over the lattice, unreachable points counting 0.
    mean_index: f64,
    reachable: usize,
    best_index: Option<f64>,
}

#[derive(Serialize)]
struct BestOut {
    position: [f64; 3],
    index: f64,
}

#[derive(Serialize)]
struct SliceOut {
    axis: &'static str,
    value: f64,
    high_points: usize,
}

/// Runs `map`.
pub(crate) fn map(args: &MapArgs) -> CliResult<()> {
    if let Some(dir) = &args.out {
        check_output_dir(dir)?;
    }
    let chain = args.arm.chain()?;
    let b = match &args.bounds {
        Some(t) => values::exactly::<6>("--box", t)?,
        None => default_box(&chain),
    };
    if !(args.step.is_finite() && args.step > 0.0) {
        return Err(CliError::input("--step: must be a positive number"));
    }
    let mut spec = args.arm.map_spec(b, args.step)?;
    let start = std::time::Instant::now();
    let pool = args.arm.pool()?;
    let (obstacles, geometry) = args.arm.obstacles(&chain)?;
    let candidates = orientation_candidates(&spec.rotation, args.scan_tilt)?;
    let mut scan = Vec::new();
    let mut kept: Option<(f64, Rotation3, optimiser::workspace::WorkspaceMap)> = None;
    for (tilt, rotation) in candidates {
        let candidate = MapSpec { rotation, ..spec };
        let map = pool
            .install(|| build_map_with(&chain, &candidate, obstacles.as_ref()))
            .map_err(as_flag)?;
        let mean = map.points.iter().filter_map(|p| p.index).sum::<f64>() / map.points.len() as f64;
        scan.push(ScanOut {
            tilt,
            mean_index: mean,
            reachable: map.reachable(),
            best_index: map.best().and_then(|p| p.index),
        });
        if kept.as_ref().is_none_or(|(m, _, _)| mean > *m) {
            kept = Some((mean, rotation, map));
        }
    }
    let (_, rotation, map) = kept.expect("at least the nominal orientation");
    spec.rotation = rotation;
    if args.scan_tilt.is_none() {
        scan.clear();
    }
    let elapsed = start.elapsed().as_secs_f64();
    let min_z = match args.min_z {
        Some(z) if !z.is_finite() => return Err(CliError::input("--min-z: not a finite number")),
        Some(z) => z,
        None if geometry.mount => 0.0,
        None => f64::NEG_INFINITY,
    };
    let axis = args.slice_axis;
    let best_slice = map.best_slice_above(axis, 0.5, min_z);
    let r = spec.rotation.matrix();
    let out = MapOut {
        robot: chain.name().to_string(),
        index: spec.index.name(),
        rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
        scan,
        points: map.points.len(),
        reachable: map.reachable(),
        best: map.best().map(|p| BestOut {
            position: p.position,
            index: p.index.unwrap_or(0.0),
        }),
        best_slice: best_slice.map(|(_, v, n)| SliceOut {
            axis: axis_name(axis),
            value: v,
            high_points: n,
        }),
        geometry,
        elapsed_s: elapsed,
    };
    if let Some(dir) = &args.out {
        let mut files = OutputDir::create(dir)?;
        let csv = map
            .to_csv(&chain)
            .map_err(|e| CliError::failure(format!("map.csv: {e}; nothing written")))?;
        let csv = format!("{}{csv}", map_metadata(&chain, &spec, &map, &out.geometry));
        files.write("map.csv", csv.as_bytes())?;
        if let Some((k, value, _)) = best_slice {
            let (us, vs, labels) = match axis {
                Axis::X => (&map.ys, &map.zs, ["y (m)", "z (m)"]),
                Axis::Y => (&map.xs, &map.zs, ["x (m)", "z (m)"]),
                Axis::Z => (&map.xs, &map.ys, ["x (m)", "y (m)"]),
            };
            let values: Vec<Option<f64>> = (0..us.len())
                .flat_map(|iu| (0..vs.len()).map(move |iv| (iu, iv)))
                .map(|(iu, iv)| {
                    let p = match axis {
                        Axis::X => map.at(k, iu, iv),
                        Axis::Y => map.at(iu, k, iv),
                        Axis::Z => map.at(iu, iv, k),
                    };
                    p.index.filter(|_| p.position[2] >= min_z)
                })
                .collect();
            let svg = grid_heat_map_svg(&GridPicture {
                title: format!(
                    "{}: {} index on the best slice {} = {value:.3} m (grey: unreachable)",
                    out.robot,
                    out.index,
                    axis_name(axis)
                ),
                xs: us,
                ys: vs,
                values: &values,
                x_label: labels[0],
                y_label: labels[1],
                value_label: out.index,
                lines: Vec::new(),
                markers: Vec::new(),
            })
            .map_err(|e| CliError::input(format!("drawing the slice: {e}")))?;
            files.write("best-slice.svg", svg.as_bytes())?;
        }
        files.publish()?;
    }
    if args.json {
        return crate::output::print_json(&out);
    }
    println!(
        "{} map of {}: {} points at {} m steps, {} reachable ({:.2} s on {} threads)",
        out.index,
        out.robot,
        out.points,
        args.step,
        out.reachable,
        elapsed,
        pool.current_num_threads()
    );
    if !out.scan.is_empty() {
        println!("orientation scan (mean index over the lattice, unreachable = 0):");
        for c in &out.scan {
            println!(
                "  {:<8} mean {:.5}  reachable {:>6}  best {}",
                c.tilt,
                c.mean_index,
                c.reachable,
                c.best_index.map_or("-".into(), |m| format!("{m:.5}"))
            );
        }
        let rows: Vec<String> = out
            .rotation
            .iter()
            .map(|r| format!("{:.4},{:.4},{:.4}", r[0], r[1], r[2]))
            .collect();
        println!("kept: flange rotation rows {}", rows.join("; "));
    }
    if let Some(b) = &out.best {
        println!(
            "best: {:.5} at ({:.3}, {:.3}, {:.3}) m",
            b.index, b.position[0], b.position[1], b.position[2]
        );
    }
    if let Some(s) = &out.best_slice {
        println!(
            "best slice: {} = {:.3} m, {} points at ≥ 50 % of the best",
            s.axis, s.value, s.high_points
        );
    }
    if let Some(dir) = &args.out {
        println!("wrote {}", dir.display());
    }
    Ok(())
}

/// The flange orientations a map scans: `nominal`, and with a tilt the nominal turned by ±tilt
/// about the base's x, y and z axes (`R = R_axis(±tilt) · R_nominal`).
fn orientation_candidates(
    nominal: &Rotation3,
    tilt_deg: Option<f64>,
) -> CliResult<Vec<(String, Rotation3)>> {
    let mut out = vec![("nominal".to_string(), *nominal)];
    let Some(t) = tilt_deg else {
        return Ok(out);
    };
    if !(t.is_finite() && t > 0.0 && t <= 180.0) {
        return Err(CliError::input(format!(
            "--scan-tilt: {t} must be in (0, 180] degrees"
        )));
    }
    for (name, axis) in [
        ("x", kinematics::Vector3::x_axis()),
        ("y", kinematics::Vector3::y_axis()),
        ("z", kinematics::Vector3::z_axis()),
    ] {
        for sign in [1.0, -1.0] {
            let turn = Rotation3::from_axis_angle(&axis, sign * t.to_radians());
            let label = format!("{name}{}{t}", if sign > 0.0 { "+" } else { "-" });
            out.push((label, turn * nominal));
        }
    }
    Ok(out)
}

/// The name of an axis in output.
fn axis_name(axis: Axis) -> &'static str {
    match axis {
        Axis::X => "x",
        Axis::Y => "y",
        Axis::Z => "z",
    }
}

/// map.csv's metadata: `#` lines before the header row (robot, flange orientation, tool,
/// lattice, index, redundancy, what was checked).
fn map_metadata(
    chain: &Chain,
    spec: &MapSpec,
    map: &optimiser::workspace::WorkspaceMap,
    geometry: &GeometryOut,
) -> String {
    // 12 decimals: the orthonormalised rotation's 0.9999999999999999 reads 1.
    let num = |v: f64| {
        let r = (v * 1e12).round() / 1e12;
        format!("{}", if r == 0.0 { 0.0 } else { r })
    };
    let r = spec.rotation.matrix();
    let rows: Vec<String> = (0..3)
        .map(|i| (0..3).map(|j| num(r[(i, j)])).collect::<Vec<_>>().join(","))
        .collect();
    let t = chain.tool();
    let (roll, pitch, yaw) = t.rotation.euler_angles();
    let tv = t.translation.vector;
    let span = |v: &[f64]| match (v.first(), v.last()) {
        (Some(a), Some(b)) => format!("{}..{} ({})", num(*a), num(*b), v.len()),
        _ => "-".into(),
    };
    format!(
        "# rehab-layout map of {} ({} joints): index {}, redundancy {}\n\
         # flange rotation rows: {}\n\
         # tool from the flange: {},{},{} m, roll-pitch-yaw {},{},{} deg\n\
         # lattice: multiples of {} m, x {}, y {}, z {} m (robot base frame)\n\
         # obstacles: mounting surface {}, {} from --obstacles, margin {} m\n",
        chain.name(),
        chain.dof(),
        spec.index.name(),
        match spec.redundancy {
            Redundancy::Seed => "seed",
            Redundancy::Maximise => "maximise",
        },
        rows.join("; "),
        num(tv.x),
        num(tv.y),
        num(tv.z),
        num(roll.to_degrees()),
        num(pitch.to_degrees()),
        num(yaw.to_degrees()),
        num(spec.step),
        span(&map.xs),
        span(&map.ys),
        span(&map.zs),
        if geometry.mount {
            "checked"
        } else {
            "not checked"
        },
        geometry.obstacles,
        num(geometry.clearance_m),
    )
}

/// Options of `place`.
#[derive(Debug, Args)]
pub(crate) struct PlaceArgs {
    #[command(flatten)]
    arm: ArmArgs,
    /// The abduction arc RADIUS,START_DEG,END_DEG (radius = the patient's arm length, m).
    #[arg(
        long,
        value_name = "R,START,END",
        allow_hyphen_values = true,
        conflicts_with = "waypoints"
    )]
    arc: Option<String>,
    /// Waypoints in the slice's plane from a CSV file (two columns u,v in metres).
    #[arg(long, value_name = "FILE.csv")]
    waypoints: Option<PathBuf>,
    /// Samples along the arc.
    #[arg(long, default_value_t = 19)]
    samples: usize,
    /// The slice: z=VALUE, x=VALUE, y=VALUE, auto (the best z slice of a 5 cm map, above the
    /// mounting surface when it is checked), or plane=X,Y,Z,NX,NY,NZ (the plane through a point
    /// with a normal; its a axis is the base's x projected into it, b = normal × a).
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    slice: String,
    /// Placement search: AMIN,AMAX,BMIN,BMAX,STEP,BETA_STEP_DEG (default: around the reach, 0.05 m, 15°).
    #[arg(long, value_name = "...", allow_hyphen_values = true)]
    search: Option<String>,
    /// Write into this folder: placement.svg (the m_min map of the best β with the best
    /// trajectory), slice.svg (the index over the slice with the best trajectory drawn on it)
    /// and best-path.csv (the best placement's samples: position, index, joints).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct PlacementOut {
    a: f64,
    b: f64,
    beta_deg: f64,
    m_min: f64,
    force_capacity_n: f64,
}

#[derive(Serialize)]
struct PlaceOut {
    robot: String,
    index: &'static str,
    slice: SlicePlane,
    m_opt: f64,
    best: PlacementOut,
    worst: PlacementOut,
    feasible: usize,
    tried: usize,
    geometry: GeometryOut,
    elapsed_s: f64,
}

/// The best placement's joint path as CSV: `sample,x,y,z,index,q1..qn` (m; joints in the data
/// files' units, degrees for revolute joints).
fn path_csv(
    chain: &Chain,
    path: &[([f64; 3], optimiser::workspace::PathSample)],
) -> CliResult<String> {
    let mut csv = String::from("sample,x,y,z,index");
    for i in 1..=chain.dof() {
        csv.push_str(&format!(",q{i}"));
    }
    csv.push('\n');
    for (k, (p, (m, q))) in path.iter().enumerate() {
        let what = format!("best-path.csv sample {k}");
        let num = |v: f64| {
            optimiser::numerics::csv::number(v, &what)
                .map_err(|e| CliError::failure(format!("{e}; nothing written")))
        };
        let mut cells = vec![k.to_string()];
        for v in p.iter().chain([m]) {
            cells.push(num(*v)?);
        }
        for (j, v) in chain.joints().iter().zip(q) {
            cells.push(num(match j.kind {
                kinematics::JointKind::Revolute => v.to_degrees(),
                kinematics::JointKind::Prismatic => *v,
            })?);
        }
        csv.push_str(&cells.join(","));
        csv.push('\n');
    }
    Ok(csv)
}

/// Runs `place`.
pub(crate) fn place(args: &PlaceArgs) -> CliResult<()> {
    if let Some(dir) = &args.out {
        check_output_dir(dir)?;
    }
    let chain = args.arm.chain()?;
    let rotation = args.arm.rotation()?;
    let index = args.arm.index()?;
    let traj = match (&args.arc, &args.waypoints) {
        (Some(t), None) => {
            let [r, s, e] = values::exactly::<3>("--arc", t)?;
            Trajectory::arc(r, s.to_radians(), e.to_radians(), args.samples).map_err(as_flag)?
        }
        (None, Some(path)) => {
            let text = crate::files::read_text(path)?;
            Trajectory::from_csv(&text, &path.display().to_string())?
        }
        _ => {
            return Err(CliError::input(
                "give --arc R,START,END or --waypoints FILE.csv",
            ))
        }
    };
    let pool = args.arm.pool()?;
    let (obstacles, geometry) = args.arm.obstacles(&chain)?;
    let start = std::time::Instant::now();
    let plane = if args.slice == "auto" {
        let b = default_box(&chain);
        let spec = args.arm.map_spec(b, 0.05)?;
        let map = pool
            .install(|| build_map_with(&chain, &spec, obstacles.as_ref()))
            .map_err(|e| CliError::input(e.to_string()))?;
        // Where the patient can work: above the mounting surface when it is an obstacle.
        let min_z = if geometry.mount {
            0.0
        } else {
            f64::NEG_INFINITY
        };
        let (_, z, _) = map
            .best_slice_above(Axis::Z, 0.5, min_z)
            .ok_or_else(|| CliError::input("--slice auto: no reachable point in the map"))?;
        SlicePlane::of_axis(Axis::Z, z)
    } else if let Some(plane) = args.slice.strip_prefix("plane=") {
        let [x, y, z, nx, ny, nz] = values::exactly::<6>("--slice plane", plane)?;
        SlicePlane::through([x, y, z], [nx, ny, nz])
            .map_err(|e| CliError::input(format!("--slice: {e}")))?
    } else {
        let (axis, value) = args.slice.split_once('=').ok_or_else(|| {
            CliError::input(
                "--slice: expected z=VALUE, x=VALUE, y=VALUE, auto or plane=X,Y,Z,NX,NY,NZ",
            )
        })?;
        let axis = match axis.trim() {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            other => return Err(CliError::input(format!("--slice: unknown axis '{other}'"))),
        };
        let v = values::exactly::<1>("--slice", value)?[0];
        SlicePlane::of_axis(axis, v)
    };
    let s = match &args.search {
        Some(t) => {
            let v = values::exactly::<6>("--search", t)?;
            if !(v[4] > 0.0 && v[5] > 0.0) {
                return Err(CliError::input("--search: steps must be positive"));
            }
            PlacementSearch {
                a: (v[0], v[1]),
                b: (v[2], v[3]),
                step: v[4],
                beta_step: v[5].to_radians(),
                refine: true,
            }
        }
        None => {
            let r = (chain.reach_bound() * 0.75).min(1.5);
            PlacementSearch {
                a: (-r, r),
                b: (-r, r),
                step: 0.05,
                beta_step: 15f64.to_radians(),
                refine: true,
            }
        }
    };
    let scoring = placement::PathScoring {
        rotation,
        index,
        redundancy: args.arm.redundancy,
        obstacles: obstacles.as_ref(),
    };
    let study = pool
        .install(|| placement::study(&chain, &scoring, &traj, &plane, &s))
        .map_err(as_flag)?
        .ok_or_else(|| {
            CliError::failure(
                "no feasible placement: no placement has a continuous joint path through every sample",
            )
        })?;
    let result = &study.search;
    let describe = |e: &placement::EvaluatedPlacement| PlacementOut {
        a: e.scored.placement.a,
        b: e.scored.placement.b,
        beta_deg: e.scored.placement.beta.to_degrees(),
        m_min: e.scored.m_min,
        force_capacity_n: e.force_capacity_n,
    };
    let out = PlaceOut {
        robot: chain.name().to_string(),
        index: index.name(),
        slice: plane,
        m_opt: study.best.scored.m_min,
        best: describe(&study.best),
        worst: describe(&study.worst),
        feasible: result.feasible,
        tried: result.tried,
        geometry,
        elapsed_s: start.elapsed().as_secs_f64(),
    };
    if let Some(dir) = &args.out {
        let mut files = OutputDir::create(dir)?;
        let (pts, _) = result.best.placement.apply(&traj, &plane);
        let uv: Vec<(f64, f64)> = pts.iter().map(|p| plane.coordinates(p)).collect();
        let svg = grid_heat_map_svg(&GridPicture {
            title: format!(
                "{}: m_min by placement (a, b) at the grid's best β = {:.0}° (grey: infeasible)",
                out.robot,
                result.best_beta.to_degrees()
            ),
            xs: &result.a_values,
            ys: &result.b_values,
            values: &result.best_beta_map,
            x_label: "a (m)",
            y_label: "b (m)",
            value_label: "m_min",
            lines: vec![(
                uv.clone(),
                format!("best trajectory, m_opt = {:.4}", out.m_opt),
            )],
            markers: vec![(
                (result.best.placement.a, result.best.placement.b),
                format!(
                    "its placement (a, b) = ({:.3}, {:.3}) m",
                    result.best.placement.a, result.best.placement.b
                ),
            )],
        })
        .map_err(|e| CliError::input(format!("drawing: {e}")))?;
        files.write("placement.svg", svg.as_bytes())?;
        files.write(
            "best-path.csv",
            path_csv(&chain, &study.best_path)?.as_bytes(),
        )?;
        // The index over the slice itself, with the placed trajectory drawn on it.
        let solver = match obstacles.as_ref() {
            Some(o) => optimiser::workspace::PointSolver::new(&chain).with_obstacles(o),
            None => optimiser::workspace::PointSolver::new(&chain),
        };
        let slice_values = pool
            .install(|| {
                optimiser::workspace::plane_indices(
                    &solver,
                    &rotation,
                    &index,
                    args.arm.redundancy,
                    (&result.a_values, &result.b_values),
                    |a, b| plane.point(a, b),
                )
            })
            .map_err(as_flag)?;
        let slice_svg = grid_heat_map_svg(&GridPicture {
            title: format!(
                "{}: {} index in the slice (grey: unreachable) and the best placement, m_opt = {:.4}",
                out.robot, out.index, out.m_opt
            ),
            xs: &result.a_values,
            ys: &result.b_values,
            values: &slice_values,
            x_label: "a (m)",
            y_label: "b (m)",
            value_label: out.index,
            lines: vec![(uv.clone(), "best trajectory".into())],
            markers: Vec::new(),
        })
        .map_err(|e| CliError::input(format!("drawing: {e}")))?;
        files.write("slice.svg", slice_svg.as_bytes())?;
        files.publish()?;
    }
    if args.json {
        return crate::output::print_json(&out);
    }
    let v3 = |v: [f64; 3]| format!("({:.3}, {:.3}, {:.3})", v[0], v[1], v[2]);
    println!(
        "{} placement on {} in the plane through {} m with normal {}: {} of {} placements feasible ({:.2} s)",
        out.index,
        out.robot,
        v3(plane.origin),
        v3(plane.normal),
        out.feasible,
        out.tried,
        out.elapsed_s
    );
    println!(
        "m_opt = {:.5}: best placement a = {:.3} m, b = {:.3} m, β = {:.1}°; force capacity along it {:.1} N",
        out.m_opt, out.best.a, out.best.b, out.best.beta_deg, out.best.force_capacity_n
    );
    println!(
        "worst feasible: m_min = {:.5} at a = {:.3}, b = {:.3}, β = {:.1}°; force capacity {:.1} N",
        out.worst.m_min, out.worst.a, out.worst.b, out.worst.beta_deg, out.worst.force_capacity_n
    );
    Ok(())
}
