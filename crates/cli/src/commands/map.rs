//! `rehab-layout map`: the manipulability map of a robot's workspace for a fixed flange
//! orientation (CAD&A 2023, docs/models.md §8): parse, `optimiser::workspace`, print.

use crate::commands::arm::ArmArgs;
use crate::error::{as_flag, CliError, CliResult};
use crate::files::{check_output_dir, OutputDir};
use crate::plot::{grid_heat_map_svg, GridPicture};
use crate::values;
use clap::Args;
use optimiser::workspace::scan::{
    reach_box, scan_orientations, OrientationScan, ScannedOrientation,
};
use optimiser::workspace::{Axis, MapGeometry};
use serde::Serialize;
use std::path::PathBuf;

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
    scan: Vec<ScannedOrientation>,
    points: usize,
    reachable: usize,
    best: Option<BestOut>,
    best_slice: Option<SliceOut>,
    geometry: MapGeometry,
    elapsed_s: f64,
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
pub(crate) fn run(args: &MapArgs) -> CliResult<()> {
    if let Some(dir) = &args.out {
        check_output_dir(dir)?;
    }
    let chain = args.arm.chain()?;
    let b = match &args.bounds {
        Some(t) => values::exactly::<6>("--box", t)?,
        None => reach_box(&chain),
    };
    if !(args.step.is_finite() && args.step > 0.0) {
        return Err(CliError::input("--step: must be a positive number"));
    }
    let mut spec = args.arm.map_spec(b, args.step)?;
    let start = std::time::Instant::now();
    let pool = args.arm.pool()?;
    let (obstacles, geometry) = args.arm.obstacles(&chain)?;
    let OrientationScan {
        map,
        rotation,
        mut candidates,
    } = pool
        .install(|| scan_orientations(&chain, &spec, args.scan_tilt, obstacles.as_ref()))
        .map_err(as_flag)?;
    spec.rotation = rotation;
    if args.scan_tilt.is_none() {
        candidates.clear();
    }
    let elapsed = start.elapsed().as_secs_f64();
    let min_z = args.arm.min_z(&geometry, args.min_z)?;
    let axis = args.slice_axis;
    let best_slice = map.best_slice_above(axis, 0.5, min_z);
    let r = spec.rotation.matrix();
    let out = MapOut {
        robot: chain.name().to_string(),
        index: spec.index.name(),
        rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
        scan: candidates,
        points: map.points.len(),
        reachable: map.reachable(),
        best: map.best().map(|p| BestOut {
            position: p.position,
            index: p.index.unwrap_or(0.0),
        }),
        best_slice: best_slice.map(|(_, v, n)| SliceOut {
            axis: axis.as_str(),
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
        let csv = format!("{}{csv}", map.csv_metadata(&chain, &spec, &out.geometry));
        files.write("map.csv", csv.as_bytes())?;
        if let Some((k, value, _)) = best_slice {
            let grid = map.slice_grid(axis, k, min_z);
            let svg = grid_heat_map_svg(&GridPicture {
                title: format!(
                    "{}: {} index on the best slice {} = {value:.3} m (grey: unreachable)",
                    out.robot,
                    out.index,
                    axis.as_str()
                ),
                xs: grid.us,
                ys: grid.vs,
                values: &grid.values,
                x_label: grid.labels[0],
                y_label: grid.labels[1],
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
    print_summary(&out, args, pool.current_num_threads());
    Ok(())
}

fn print_summary(out: &MapOut, args: &MapArgs, threads: usize) {
    println!(
        "{} map of {}: {} points at {} m steps, {} reachable ({:.2} s on {} threads)",
        out.index, out.robot, out.points, args.step, out.reachable, out.elapsed_s, threads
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
}
