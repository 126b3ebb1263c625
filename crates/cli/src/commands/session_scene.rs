//! The 3-D scene of a session log (`simulate`, `import-rtde`; docs/scenes.md): which robot, where
//! it stands, the station's patient and furniture, the rate and the log's clock.

use crate::error::{CliError, CliResult};
use crate::values;
use clap::Args;
use exercise::scene::{PatientArm, SessionScene, ToolOrientation, DEFAULT_SCENE_EVERY};
use kinematics::Vector3;
use std::path::PathBuf;
use viewer::message::Time;

/// Options of a session's 3-D scene.
#[derive(Debug, Args)]
pub(crate) struct SessionSceneArgs {
    /// Robot the 3-D scene moves along the handle (preset name; default: the scenario's robot
    /// with --base, ur5e otherwise).
    #[arg(long)]
    robot: Option<String>,
    /// Put the exercise in a station: the robot base at X,Y,Z (m, patient frame) beside the
    /// scenario's seated patient, whose arm then follows the handle, and its furniture.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    base: Option<String>,
    /// The station's scenario (with --base; default: the embedded thesis scenario).
    #[arg(long, value_name = "FILE.toml", requires = "base")]
    scenario: Option<PathBuf>,
    /// Write the 3-D channels every K-th control step (default 10: 50 Hz at 500 Hz).
    #[arg(long, value_name = "K")]
    scene_every: Option<u32>,
    /// Leave the 3-D channels (/tf, /scene, /log, /robot/joints) out.
    #[arg(long, conflicts_with_all = ["robot", "base", "scenario", "scene_every"])]
    no_scene: bool,
    /// Log time of the session's start, seconds since the Unix epoch, at most 2147483647
    /// (2038-01-19, the last second of ROS 2's time stamps) (default: now; for an import, the
    /// file's modification time minus the recording's length).
    #[arg(long, value_name = "SECONDS")]
    start_time: Option<u64>,
}

impl SessionSceneArgs {
    /// The log's start (ns since the Unix epoch): `--start-time`, else `default_ns`.
    pub(crate) fn start_ns(&self, default_ns: impl FnOnce() -> CliResult<u64>) -> CliResult<u64> {
        match self.start_time {
            Some(s) if s > i32::MAX as u64 => Err(CliError::input(format!(
                "--start-time: {s} is past 2147483647 (2038-01-19T03:14:07Z), the last second \
                 a ROS 2 time stamp holds"
            ))),
            Some(s) => Ok(s * 1_000_000_000),
            None => default_ns(),
        }
    }

    /// Whether an option of the scene itself was given (robot, station, rate).
    pub(crate) fn draws_a_scene(&self) -> bool {
        self.robot.is_some()
            || self.base.is_some()
            || self.scenario.is_some()
            || self.scene_every.is_some()
    }

    /// The scene to draw (none with `--no-scene`), its entities stamped `start_ns`.
    pub(crate) fn scene(
        &self,
        tool: ToolOrientation,
        start_ns: u64,
    ) -> CliResult<Option<SessionScene>> {
        if self.no_scene {
            return Ok(None);
        }
        let every = self.scene_every.unwrap_or(DEFAULT_SCENE_EVERY);
        let scene = match &self.base {
            None => {
                let chain = crate::robot::load_preset(self.robot.as_deref().unwrap_or("ur5e"))?;
                let entities = viewer::draw::robot_entities(&chain, Time::from_ns(start_ns));
                SessionScene::new(chain).entities(entities)
            }
            Some(base) => self.station_scene(&values::exactly::<3>("--base", base)?, start_ns)?,
        };
        let scene = scene.tool(tool).every(every);
        scene
            .validate()
            .map_err(|e| CliError::input(format!("--scene-every: {e}")))?;
        Ok(Some(scene))
    }

    /// The robot at `base` in the scenario's station, with the patient's arm.
    fn station_scene(&self, base: &[f64; 3], start_ns: u64) -> CliResult<SessionScene> {
        let scenario = crate::scenario::load_scenario(
            self.scenario.as_deref(),
            &crate::scenario::Overrides {
                height: None,
                robot: self.robot.as_deref(),
                human_ik: None,
                ik_policy: None,
            },
        )?;
        let s = scenario
            .session_station(&Vector3::from(*base), start_ns)
            .map_err(|e| CliError::input(e.to_string()))?;
        Ok(session_scene(s))
    }
}

/// The session scene of a station: the robot placed, the solids, the patient's arm and the
/// robot's first joints.
fn session_scene(s: optimiser::session_station::SessionStation) -> SessionScene {
    let mut scene = SessionScene::new(s.robot)
        .placed(s.placement)
        .entities(s.entities)
        .patient_arm(PatientArm {
            chain: s.arm,
            seed: s.arm_seed,
            drawn_frames: s.arm_drawn_frames,
        });
    if let Some(q) = s.robot_start {
        scene = scene.initial_joints(q);
    }
    scene
}

/// When a recording in `path` lasting `duration_s` started: its modification time minus its
/// length (the recorder writes to the end), whole seconds.
pub(crate) fn recording_start_ns(path: &std::path::Path, duration_s: f64) -> CliResult<u64> {
    let modified = std::fs::metadata(path)
        .and_then(|m| m.modified())
        .map_err(|e| CliError::input(format!("{}: modification time: {e}", path.display())))?;
    let end = modified
        .duration_since(std::time::UNIX_EPOCH)
        .map_err(|e| CliError::input(format!("{}: modification time: {e}", path.display())))?
        .as_secs_f64();
    Ok(((end - duration_s).max(0.0)).floor() as u64 * 1_000_000_000)
}
