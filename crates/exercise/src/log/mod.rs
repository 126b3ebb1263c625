//! Session logs as MCAP: zstd-compressed chunks, messages whose schemas travel with them, so
//! that the file opens in Foxglove; and the reader that turns a log's bytes back into samples.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` (JSON) | `world → exercise` at the start and every second (a scene adds the robot and the patient's arm) |
//! | `/handle/pose` | `geometry_msgs/msg/PoseStamped` (CDR) | tip position and orientation (identity in simulations, the recorded TCP's in RTDE replays), frame `exercise` |
//! | `/patient/force` | `geometry_msgs/msg/Vector3Stamped` (CDR) | patient force on the handle (N), frame `exercise` |
//! | `/robot/force` | `geometry_msgs/msg/Vector3Stamped` (CDR) | robot force on the handle (N), frame `exercise` |
//! | `/exercise/state` | `rehab_msgs/msg/ExerciseState` (CDR) | `phase`, `repetition`, `mode`, `dist_m`, `d_m`, `k_n_per_m`, `f_parallel_n`, `f_perp_n`, `saturated` |
//! | `/exercise/events` | `rehab.ExerciseEvent` (JSON) | phase transitions |
//! | `/exercise/config` | `rehab.ExerciseConfig` (JSON) | the configuration, subject and seed, once at the start |
//! | `/robot/state` | `rehab.RecordedRobot` (JSON) | RTDE replays only: the tool wrench (`force`, `torque`) and, where recorded, `joint_positions`, `joint_velocities`, `joint_currents`, `joint_torques` |
//!
//! The four channels written at every control step are in ROS 2's encoding — CDR messages
//! with `ros2msg` schemas ([`ros2`]) — the others JSON with JSON schemas; Foxglove reads both.
//! [`read_session`] also reads the logs of earlier versions, whose state channels were JSON
//! (`foxglove.PoseInFrame`, `rehab.Vector3Stamped`, `rehab.ExerciseState`).
//!
//! `dist_m` (the tip's distance from `r`) and `d_m` (from `P_f` to its projection on `r`) hold
//! the geometry in every phase; `k_n_per_m`, `f_parallel_n` and `f_perp_n` are the force law's
//! and are 0 outside the guided phase; `phase` is one of `setup`, `hold`, `guided`, `return`,
//! `done`. Events are phase transitions only: the first is `setup → hold` when the session
//! has a setup phase, `hold → guided` otherwise.
//!
//! Every message is stamped with the session's clock: simulation time from the log's start
//! ([`LogOptions::start_ns`], nanoseconds since the Unix epoch; 0 = 1970 unless a start
//! is given) — log and publish time, and the message's own stamp (`header.stamp` or `stamp`
//! in CDR, `timestamp` in JSON; ROS 2's `int32` seconds end on 2038-01-19, a later message is
//! an error). The writer never reads the
//! wall clock, so the same session and start give the same bytes; [`read_session`] gives
//! times from the start (the configuration message's time).
//!
//! Other channels (the 3-D scene of [`crate::scene`]) are added with
//! [`McapSink::add_channel`] and written with [`McapSink::write_json`]; the MCAP writing itself
//! is [`viewer::McapWriter`]'s.
//!
//! The `rehab.*` JSON schemas list their required fields and allowed values, the `ros2msg`
//! schemas their fields' types and meaning ([`SESSION_CHANNELS`]).

mod options;
mod reader;
pub mod ros2;
mod sink;

pub use options::LogOptions;
pub use reader::{read_session, LoggedSample, SessionLog, MAX_RECORD_BYTES};
pub use sink::McapSink;
pub use viewer::mcap::MAX_ZSTD_LEVEL;
pub use viewer::Compression as LogCompression;
use viewer::Schema;

/// Topic of the frame tree: `world → exercise` (the frame the state channels name), and a
/// scene's robot and arm.
pub const TOPIC_TF: &str = "/tf";
/// Topic of the handle pose.
pub const TOPIC_POSE: &str = "/handle/pose";
/// Topic of the patient force.
pub const TOPIC_PATIENT_FORCE: &str = "/patient/force";
/// Topic of the robot force.
pub const TOPIC_ROBOT_FORCE: &str = "/robot/force";
/// Topic of the exercise state.
pub const TOPIC_STATE: &str = "/exercise/state";
/// Topic of the phase transitions.
pub const TOPIC_EVENTS: &str = "/exercise/events";
/// Topic of the configuration.
pub const TOPIC_CONFIG: &str = "/exercise/config";

const EVENT_SCHEMA: Schema = Schema::json(
    "rehab.ExerciseEvent",
    concat!(
        r#"{"title":"rehab.ExerciseEvent","description":"A phase transition","type":"object","properties":{"timestamp":"#,
        r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
        r#","from":{"type":"string","enum":["setup","hold","guided","return","done"],"description":"the phase left"},"to":{"type":"string","enum":["setup","hold","guided","return","done"],"description":"the phase entered"},"repetition":{"type":"integer","minimum":1,"description":"the repetition the new phase belongs to"}},"required":["timestamp","from","to","repetition"]}"#
    ),
);
const CONFIG_SCHEMA: Schema = Schema::json(
    "rehab.ExerciseConfig",
    concat!(
        r#"{"title":"rehab.ExerciseConfig","description":"The exercise configuration, the subject and the seed, once at the start","type":"object","properties":{"timestamp":"#,
        r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
        r#","config":{"type":"object","description":"the exercise configuration (data/exercise/README.md: every field, SI units)"},"subject":{"type":"object","description":"the simulated subject's parameters, or the recording's threshold"},"seed":{"type":"integer","minimum":0,"description":"the simulation's random seed (0 for a recording)"}},"required":["timestamp","config","subject","seed"]}"#
    ),
);

/// A session channel: its topic and the schema its messages follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SessionChannel {
    /// The topic.
    pub topic: &'static str,
    /// The schema (`ros2msg`: the messages are CDR; `jsonschema`: JSON).
    pub schema: Schema,
}

/// The session channels, in the order the sink adds them: the four written at every control
/// step in ROS 2's CDR ([`ros2`]), the events and the configuration in JSON.
pub const SESSION_CHANNELS: [SessionChannel; 6] = [
    SessionChannel {
        topic: TOPIC_POSE,
        schema: ros2::POSE_STAMPED,
    },
    SessionChannel {
        topic: TOPIC_PATIENT_FORCE,
        schema: ros2::VECTOR3_STAMPED,
    },
    SessionChannel {
        topic: TOPIC_ROBOT_FORCE,
        schema: ros2::VECTOR3_STAMPED,
    },
    SessionChannel {
        topic: TOPIC_STATE,
        schema: ros2::EXERCISE_STATE,
    },
    SessionChannel {
        topic: TOPIC_EVENTS,
        schema: EVENT_SCHEMA,
    },
    SessionChannel {
        topic: TOPIC_CONFIG,
        schema: CONFIG_SCHEMA,
    },
];

/// Topic of the robot's joint positions (and torques), written by [`crate::scene::SceneSink`]
/// and read back here for the joint torque shares.
pub const TOPIC_JOINTS: &str = "/robot/joints";

/// Topic of a replayed recording's robot state ([`crate::session::RecordedRobot`]).
pub const TOPIC_RECORDED_ROBOT: &str = "/robot/state";

/// The schema of [`TOPIC_RECORDED_ROBOT`].
pub const RECORDED_ROBOT_SCHEMA: Schema = Schema::json(
    "rehab.RecordedRobot",
    concat!(
        r#"{"title":"rehab.RecordedRobot","description":"What an RTDE recording says about the robot beyond the handle: the tool wrench (tared) and the joints where recorded","type":"object","properties":{"timestamp":"#,
        r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
        r#","force":{"type":"object","description":"force on the tool (N), actual_TCP_force_0..2","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}},"required":["x","y","z"]},"#,
        r#""torque":{"type":"object","description":"torque on the tool (N·m), actual_TCP_force_3..5","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}},"required":["x","y","z"]},"#,
        r#""joint_positions":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6,"description":"rad, actual_q_0..5 (absent when not recorded)"},"#,
        r#""joint_velocities":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6,"description":"rad/s, actual_qd_0..5 (absent when not recorded)"},"#,
        r#""joint_currents":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6,"description":"A, actual_current_0..5 (absent when not recorded)"},"#,
        r#""joint_torques":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6,"description":"N·m, target_moment_0..5 (absent when not recorded)"}},"#,
        r#""required":["timestamp","force","torque"]}"#
    ),
);
