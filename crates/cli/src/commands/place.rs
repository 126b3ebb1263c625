//! `rehab-layout place`: the best placement of an exercise trajectory in a slice of the
//! workspace (CAD&A 2023, docs/models.md §8): parse, `optimiser::workspace::placement`, print.

use crate::commands::arm::ArmArgs;
use crate::error::{as_flag, CliError, CliResult};
use crate::files::{check_output_dir, OutputDir};
use crate::plot::{grid_heat_map_svg, GridPicture};
use crate::values;
use clap::Args;
use optimiser::workspace::placement::{self, PlacementSearch, SliceChoice, SlicePlane, Trajectory};
use optimiser::workspace::scan::reach_box;
use optimiser::workspace::MapGeometry;
use serde::Serialize;
use std::path::PathBuf;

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
    /// The exercise force along the trajectory (N, either sense): a placement at which the
    /// joint torques — the robot's weight and this force — exceed a limit at any sample is
    /// infeasible; with --out, torques.csv and torques.svg give the torques along the best and
    /// the worst placement (docs/loads.md). Needs a robot with link inertials.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    force: Option<f64>,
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
    #[serde(skip_serializing_if = "Option::is_none")]
    min_torque_margin: Option<f64>,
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
    geometry: MapGeometry,
    elapsed_s: f64,
}

/// Runs `place`.
pub(crate) fn run(args: &PlaceArgs) -> CliResult<()> {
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
    let choice: SliceChoice = args.slice.parse().map_err(as_flag)?;
    let min_z = args.arm.min_z(&geometry, None)?;
    let spec = args.arm.map_spec(reach_box(&chain), 0.05)?;
    let plane = pool
        .install(|| choice.resolve(&chain, &spec, obstacles.as_ref(), min_z))
        .map_err(as_flag)?;
    let s = match &args.search {
        Some(t) => {
            PlacementSearch::from_values(values::exactly::<6>("--search", t)?).map_err(as_flag)?
        }
        None => PlacementSearch::around(&chain),
    };
    let scoring = placement::PathScoring {
        rotation,
        index,
        redundancy: args.arm.redundancy,
        obstacles: obstacles.as_ref(),
        force_n: args.force,
    };
    let study = pool
        .install(|| placement::study(&chain, &scoring, &traj, &plane, &s))
        .map_err(as_flag)?
        .ok_or_else(|| {
            CliError::failure(
                if args.force.is_some() {
                    "no feasible placement: no placement has a continuous joint path through every sample within the joints' torque limits under --force"
                } else {
                    "no feasible placement: no placement has a continuous joint path through every sample"
                },
            )
        })?;
    let result = &study.search;
    let describe = |e: &placement::EvaluatedPlacement| PlacementOut {
        a: e.scored.placement.a,
        b: e.scored.placement.b,
        beta_deg: e.scored.placement.beta.to_degrees(),
        m_min: e.scored.m_min,
        force_capacity_n: e.force_capacity_n,
        min_torque_margin: e.min_torque_margin,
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
            placement::path_csv(&chain, &study.best_path)
                .map_err(|e| CliError::failure(format!("{e}; nothing written")))?
                .as_bytes(),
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
        if let Some([best, worst]) = &study.torques {
            files.write("torques.csv", torques_csv(&chain, best, worst)?.as_bytes())?;
            let svg = crate::plot::torques_svg(&crate::plot::TorquePicture {
                title: format!(
                    "{}: joint torques along the trajectory under {} N (solid: best placement, dashed: worst feasible)",
                    out.robot,
                    args.force.unwrap_or(0.0)
                ),
                joints: chain.joints().iter().map(|j| j.name.clone()).collect(),
                best: best.iter().map(|t| t.tau_nm.clone()).collect(),
                worst: worst.iter().map(|t| t.tau_nm.clone()).collect(),
            })
            .map_err(|e| CliError::input(format!("drawing: {e}")))?;
            files.write("torques.svg", svg.as_bytes())?;
        }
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
    if let (Some(f), Some(b), Some(w)) = (
        args.force,
        out.best.min_torque_margin,
        out.worst.min_torque_margin,
    ) {
        println!(
            "torques under {f} N along the trajectory: smallest margin 1 - |tau|/tau_max {b:.3} (best), {w:.3} (worst feasible)"
        );
    }
    Ok(())
}

/// `placement,sample,tau1..taun,margin,sense` for the best and the worst placement (N m).
fn torques_csv(
    chain: &kinematics::Chain,
    best: &[optimiser::workspace::SampleTorques],
    worst: &[optimiser::workspace::SampleTorques],
) -> CliResult<String> {
    let mut csv = String::from("placement,sample");
    for i in 1..=chain.dof() {
        csv.push_str(&format!(",tau{i}_nm"));
    }
    csv.push_str(",margin,sense\n");
    for (name, rows) in [("best", best), ("worst", worst)] {
        for (k, t) in rows.iter().enumerate() {
            let mut cells = vec![name.to_string(), k.to_string()];
            for v in t.tau_nm.iter().chain([&t.margin, &t.sense]) {
                if !v.is_finite() {
                    return Err(CliError::failure(format!(
                        "torques.csv: {name} sample {k} has a non-finite value; nothing written"
                    )));
                }
                cells.push(format!("{v}"));
            }
            csv.push_str(&cells.join(","));
            csv.push('\n');
        }
    }
    Ok(csv)
}
