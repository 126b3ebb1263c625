//! `rehab-layout scene`: the station in 3-D for Foxglove (docs/scenes.md) — an MCAP file with
//! the frame tree (`/tf`) and the solids (`/scene`) at each pose of the cloud, one per second.

use crate::error::{CliError, CliResult};
use clap::Args;
use kinematics::geometry::Solid;
use kinematics::{Pose, Rotation3, Vector3};
use std::path::PathBuf;

/// Options of `scene`.
#[derive(Debug, Args)]
pub(crate) struct SceneArgs {
    /// Scenario file (default: the embedded thesis scenario): patient, robot, handle, furniture.
    scenario: Option<PathBuf>,
    /// Robot base position X,Y,Z in metres (patient frame).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    base: String,
    /// Override the robot preset.
    #[arg(long)]
    robot: Option<String>,
    /// Override the patient's height (m).
    #[arg(long, allow_hyphen_values = true)]
    height: Option<f64>,
    /// Override the robot branch policy.
    #[arg(long, value_parser = crate::values::named::<optimiser::station::IkPolicy>)]
    ik_policy: Option<optimiser::station::IkPolicy>,
    /// Log time of the first pose, seconds since the Unix epoch (default: now).
    #[arg(long, value_name = "SECONDS")]
    start_time: Option<u64>,
    /// The MCAP file to write (atomically).
    #[arg(long, value_name = "FILE.mcap")]
    out: Option<PathBuf>,
    /// Also (or only) draw the station at one pose in top and side view, as SVG.
    #[arg(long, value_name = "FILE.svg")]
    svg: Option<PathBuf>,
    /// Which ellipsoids the scene shows at the hand.
    #[arg(long, value_parser = crate::values::named::<manipulability::EllipsoidKind>, default_value = "velocity")]
    ellipsoid: manipulability::EllipsoidKind,
    /// The cloud point the drawing shows (A … I').
    #[arg(long, default_value = "A")]
    pose: String,
}

/// Runs `scene`.
pub(crate) fn run(args: &SceneArgs) -> CliResult<()> {
    let [x, y, z] = crate::values::exactly::<3>("--base", &args.base)?;
    if args.out.is_none() && args.svg.is_none() {
        return Err(CliError::input(
            "give --out FILE.mcap, --svg FILE.svg or both",
        ));
    }
    for path in args.out.iter().chain(&args.svg) {
        crate::files::check_output_file(path)?;
    }
    let scenario = crate::scenario::load_scenario(
        args.scenario.as_deref(),
        &crate::scenario::Overrides {
            height: args.height,
            robot: args.robot.as_deref(),
            human_ik: None,
            ik_policy: args.ik_policy,
        },
    )?;
    let spec = scenario.collision_spec()?;
    let station = scenario.station()?;
    let base = Vector3::new(x, y, z);
    let start_ns = match args.start_time {
        Some(s) => s.saturating_mul(1_000_000_000),
        None => crate::clock::now_ns()?,
    };
    let (body, furniture) = station_props(&spec, &base)?;
    if let Some(svg) = &args.svg {
        draw(&station, &base, &body, &furniture, &args.pose, svg)?;
    }
    let Some(out) = &args.out else {
        return Ok(());
    };
    let (bytes, count) = scene_mcap(&station, &base, &body, &furniture, args.ellipsoid, start_ns)?;
    crate::files::write_atomic(out, &bytes)?;
    println!(
        "wrote {}: {} poses, {count} messages on /tf and /scene (open in Foxglove's 3-D panel)",
        out.display(),
        count / 2
    );
    Ok(())
}

/// The seated patient and the furniture of a station whose robot stands at `base`.
pub(crate) fn station_props(
    spec: &optimiser::collision::CollisionSpec,
    base: &Vector3,
) -> CliResult<(optimiser::collision::PatientBody, Vec<Solid>)> {
    let body = spec
        .body
        .clone()
        .ok_or_else(|| CliError::failure("the scenario's collision setting has no patient body"))?;
    Ok((body, spec.furniture_at(base)))
}

/// The scene's MCAP file in memory, and its message count.
pub(crate) fn scene_mcap(
    station: &optimiser::station::Station,
    base: &Vector3,
    body: &optimiser::collision::PatientBody,
    furniture: &[Solid],
    kind: manipulability::EllipsoidKind,
    start_ns: u64,
) -> CliResult<(Vec<u8>, usize)> {
    let messages = optimiser::scene::station_scene(station, base, body, furniture, kind, start_ns)?;
    Ok((messages_mcap(&messages)?, messages.len()))
}

/// The messages as the bytes of an MCAP file.
pub(crate) fn messages_mcap(messages: &[viewer::Message]) -> CliResult<Vec<u8>> {
    let out = std::io::Cursor::new(Vec::new());
    let out = viewer::write_messages(messages, out, &optimiser::scene::write_options())
        .map_err(|e| CliError::failure(format!("scene: {e}")))?;
    Ok(out.into_inner())
}

fn draw(
    station: &optimiser::station::Station,
    base: &Vector3,
    body: &optimiser::collision::PatientBody,
    furniture: &[Solid],
    label: &str,
    path: &std::path::Path,
) -> CliResult<()> {
    use crate::drawing::{in_world, station_svg, EllipsoidMark, StationDrawing};
    let poses = station.human_poses();
    let k = poses.iter().position(|p| p.label == label).ok_or_else(|| {
        CliError::input(format!(
            "--pose: '{label}' is not a cloud point ({})",
            poses.iter().map(|p| p.label).collect::<Vec<_>>().join(", ")
        ))
    })?;
    let eval = station.evaluate(base)?;
    let p = &eval.poses[k];
    let hp = &poses[k];
    let robot = station.robot();
    let frames = robot
        .link_frames(&p.robot_q)
        .map_err(|e| CliError::failure(e.to_string()))?;
    let at_base = Pose::from_parts((*base).into(), Rotation3::identity());
    let mut solids: Vec<(Solid, (u8, u8, u8), f64)> = Vec::new();
    for s in furniture {
        solids.push((s.clone(), (140, 100, 60), 0.35));
    }
    for s in &body.fixed {
        solids.push((s.clone(), (240, 190, 150), 0.5));
    }
    for s in body.arm_solids(&hp.frames) {
        solids.push((s, (230, 150, 110), 0.7));
    }
    for g in robot.geometry() {
        solids.push((
            in_world(&(at_base * frames[g.link]), &g.solid),
            (120, 120, 135),
            0.6,
        ));
    }
    let mut targets = vec![hp.target.translation.vector];
    targets.extend(
        poses
            .iter()
            .filter(|q| q.label != label)
            .map(|q| q.target.translation.vector),
    );
    let mut ellipsoids = vec![EllipsoidMark {
        centre: hp.hand.translation.vector,
        ellipsoid: hp.velocity,
        scale: 0.15,
        colour: (200, 60, 40),
    }];
    if p.closed {
        let pair = station
            .robot_ellipsoids(&p.robot_q)
            .map_err(|e| CliError::failure(e.to_string()))?;
        ellipsoids.push(EllipsoidMark {
            centre: hp.hand.translation.vector,
            ellipsoid: pair.velocity.normalised(),
            scale: 0.15,
            colour: (30, 130, 60),
        });
    }
    let svg = station_svg(&StationDrawing {
        title: format!(
            "{} at base ({:.3}, {:.3}, {:.3}) m, pose {label}: velocity {:.3}, force {:.3}{} (patient's velocity ellipsoid red, robot's green)",
            robot.name(),
            base.x,
            base.y,
            base.z,
            p.velocity,
            p.force,
            if p.closed { "" } else { ", not closed" }
        ),
        solids,
        targets,
        ellipsoids,
    })
    .map_err(|e| CliError::failure(format!("drawing {}: {e}", path.display())))?;
    crate::files::write_atomic(path, svg.as_bytes())?;
    println!("wrote {}", path.display());
    Ok(())
}
