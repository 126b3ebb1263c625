//! `rehab-layout scene`: the station in 3-D for Foxglove (docs/scenes.md) — an MCAP file with
//! the frame tree (`/tf`) and the solids (`/scene`) at each pose of the cloud, one per second.

use crate::error::{CliError, CliResult};
use clap::Args;
use kinematics::geometry::Solid;
use kinematics::{Pose, Rotation3, Vector3};
use optimiser::collision::ObstacleFrame;
use optimiser::layout::scenario::Scenario;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;

/// The Foxglove schemas the messages follow (vendored, MIT: schemas/foxglove/README.md).
const FRAME_TRANSFORMS: &str = include_str!("../../schemas/foxglove/FrameTransforms.json");
const SCENE_UPDATE: &str = include_str!("../../schemas/foxglove/SceneUpdate.json");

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
    out: PathBuf,
}

/// Runs `scene`.
pub(crate) fn run(args: &SceneArgs) -> CliResult<()> {
    let [x, y, z] = crate::values::exactly::<3>("--base", &args.base)?;
    crate::files::check_output_file(&args.out)?;
    let mut scenario = match &args.scenario {
        Some(p) => Scenario::from_file(p),
        None => Ok(Scenario::thesis()),
    }
    .map_err(|e| CliError::input(e.to_string()))?;
    if let Some(h) = args.height {
        scenario.patient.height = h;
        scenario.patient.arm_lengths = None;
    }
    if let Some(r) = &args.robot {
        crate::robot::load_preset(r)?;
        scenario.robot.preset = r.clone();
        scenario.robot.urdf = None;
    }
    if let Some(p) = args.ik_policy {
        scenario.station.ik_policy = p;
    }
    scenario
        .arm()
        .map_err(|e| CliError::input(format!("--height / patient: {e}")))?;
    let spec = scenario
        .collision_spec()
        .map_err(|e| CliError::input(e.to_string()))?;
    let station = scenario
        .station()
        .map_err(|e| CliError::input(e.to_string()))?;
    let base = Vector3::new(x, y, z);
    let at_base = Pose::from_parts(base.into(), Rotation3::identity());
    let furniture: Vec<Solid> = spec
        .obstacles
        .iter()
        .map(|o| match o.frame {
            ObstacleFrame::Patient => o.solid.clone(),
            ObstacleFrame::Base => Solid {
                pose: at_base * o.solid.pose,
                ..o.solid.clone()
            },
        })
        .collect();
    let body = spec
        .body
        .expect("a scenario's collision setting has a body");
    let start_s = match args.start_time {
        Some(s) => s,
        None => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_err(|e| CliError::failure(format!("clock: {e}")))?
            .as_secs(),
    };
    let messages = optimiser::scene::station_scene(
        &station,
        &base,
        &body,
        &furniture,
        start_s * 1_000_000_000,
    )
    .map_err(|e| CliError::input(e.to_string()))?;
    let count = messages.len();
    crate::files::write_atomic_with(&args.out, |file| {
        let fail = |e: mcap::McapError| {
            CliError::failure(format!("{}: cannot write MCAP: {e}", args.out.display()))
        };
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .profile("")
            .library(concat!("rehab-layout scene ", env!("CARGO_PKG_VERSION")))
            .create(std::io::BufWriter::new(&mut *file))
            .map_err(fail)?;
        let mut channels = BTreeMap::new();
        for (topic, name, schema) in [
            (
                optimiser::scene::TOPIC_TF,
                "foxglove.FrameTransforms",
                FRAME_TRANSFORMS,
            ),
            (
                optimiser::scene::TOPIC_SCENE,
                "foxglove.SceneUpdate",
                SCENE_UPDATE,
            ),
        ] {
            let sid = w
                .add_schema(name, "jsonschema", schema.as_bytes())
                .map_err(fail)?;
            let cid = w
                .add_channel(sid, topic, "json", &BTreeMap::new())
                .map_err(fail)?;
            channels.insert(topic, cid);
        }
        for (seq, m) in messages.iter().enumerate() {
            crate::finite::check(&m.body).map_err(|p| {
                CliError::failure(format!("{}: a non-finite number at {p}", m.topic))
            })?;
            let data = serde_json::to_vec(&m.body).map_err(|e| CliError::failure(e.to_string()))?;
            let header = mcap::records::MessageHeader {
                channel_id: channels[m.topic],
                sequence: u32::try_from(seq).unwrap_or(u32::MAX),
                log_time: m.log_time_ns,
                publish_time: m.log_time_ns,
            };
            w.write_to_known_channel(&header, &data).map_err(fail)?;
        }
        w.finish().map_err(fail)?;
        w.into_inner()
            .flush()
            .map_err(|e| CliError::failure(format!("{}: {e}", args.out.display())))
    })?;
    println!(
        "wrote {}: {} poses, {count} messages on /tf and /scene (open in Foxglove's 3-D panel)",
        args.out.display(),
        count / 2
    );
    Ok(())
}
