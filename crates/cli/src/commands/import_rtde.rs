//! `rehab-layout import-rtde`: a recorded session from the cobot's RTDE CSV log, replayed into
//! the same MCAP log a simulation writes (`exercise::rtde`).

use crate::commands::session_log::{print_unreached, write_log};
use crate::commands::session_scene::{self, SessionSceneArgs};
use crate::error::{CliError, CliResult};
use crate::files::check_output_file;
use crate::values;
use clap::Args;
use exercise::log::LogOptions;
use exercise::scene::ToolOrientation;
use exercise::{rtde, ExerciseConfig, Mode};
use std::path::PathBuf;

/// Options of `import-rtde`.
#[derive(Debug, Args)]
pub(crate) struct ImportArgs {
    /// The RTDE CSV log (columns timestamp, actual_TCP_pose_0..5, actual_TCP_force_0..5).
    file: PathBuf,
    /// Start point P_i X,Y,Z (m).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    start: String,
    /// Target point P_f X,Y,Z (m).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    target: String,
    /// Mode the session was run in.
    #[arg(long, value_parser = values::named::<Mode>, default_value = "easy")]
    mode: Mode,
    /// How the force sensor's offset is removed: auto (the mean reading over the first 0.05 s,
    /// which must be still), START,END (the mean over that stretch, s from the first row), or
    /// none.
    #[arg(long, value_name = "auto|START,END|none", default_value = "auto")]
    tare: String,
    /// Start threshold F_t (N).
    #[arg(long, default_value_t = 5.0)]
    threshold: f64,
    /// The MCAP file to write.
    #[arg(long, value_name = "FILE.mcap")]
    out: PathBuf,
    #[command(flatten)]
    scene: SessionSceneArgs,
}

/// Runs `import-rtde`.
pub(crate) fn run(args: &ImportArgs) -> CliResult<()> {
    let cfg = ExerciseConfig {
        start: values::exactly::<3>("--start", &args.start)?,
        target: values::exactly::<3>("--target", &args.target)?,
        mode: args.mode,
        ..ExerciseConfig::default()
    };
    cfg.validate()
        .map_err(|e| CliError::input(format!("--start/--target: {e}")))?;
    if !(args.threshold.is_finite() && args.threshold > 0.0) {
        return Err(CliError::input("--threshold: must be a positive number"));
    }
    check_output_file(&args.out)?;
    let tare = match args.tare.as_str() {
        "auto" => rtde::Tare::Auto,
        "none" => rtde::Tare::None,
        window => {
            let [a, b] = values::exactly::<2>("--tare", window)?;
            rtde::Tare::Window(a, b)
        }
    };
    // Checked before the file is read.
    tare.window()?;
    let text = crate::files::read_text(&args.file)?;
    let rows = rtde::parse_csv(&text, &args.file.display().to_string())?;
    let (rows, offset) = rtde::remove_offset(&rows, tare)
        .map_err(|e| CliError::input(format!("{}: {e}", args.file.display())))?;
    let duration = rows[rows.len() - 1].t;
    let start_ns = args
        .scene
        .start_ns(|| session_scene::recording_start_ns(&args.file, duration))?;
    let scene = args.scene.scene(ToolOrientation::Recorded, start_ns)?;
    let (completed, unreached) = write_log(
        &args.out,
        LogOptions::default().with_start_ns(start_ns),
        scene,
        |sink| rtde::replay(&rows, &cfg, args.threshold, sink),
    )?;
    print_unreached(unreached, rows.iter().any(|r| r.robot.joints.is_some()));
    let kept: Vec<&str> = [
        ("joint positions", rows[0].robot.joints.is_some()),
        ("joint velocities", rows[0].robot.joint_velocities.is_some()),
        ("joint currents", rows[0].robot.joint_currents.is_some()),
        ("joint torques", rows[0].robot.joint_torques.is_some()),
    ]
    .iter()
    .filter(|(_, has)| *has)
    .map(|(name, _)| *name)
    .collect();
    let (f, m) = (offset.force, offset.torque);
    println!(
        "imported {} rows ({:.1} s) from {} (sensor offset removed: force {:.2}, {:.2}, {:.2} N, torque {:.3}, {:.3}, {:.3} N·m): {completed} completed repetition(s); /robot/state keeps the tool wrench{}{}; wrote {}",
        rows.len(),
        rows[rows.len() - 1].t,
        args.file.display(),
        f.x,
        f.y,
        f.z,
        m.x,
        m.y,
        m.z,
        if kept.is_empty() { "" } else { " and " },
        kept.join(", "),
        args.out.display()
    );
    Ok(())
}
