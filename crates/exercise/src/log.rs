//! Session logs as MCAP: zstd-compressed chunks, messages whose schemas travel with them, so
//! that the file opens in Foxglove; and the reader that turns a log's bytes back into samples.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/handle/pose` | `geometry_msgs/msg/PoseStamped` (CDR) | tip position and orientation (identity in simulations, the recorded TCP's in RTDE replays), frame `robot` |
//! | `/patient/force` | `geometry_msgs/msg/Vector3Stamped` (CDR) | patient force on the handle (N), frame `robot` |
//! | `/robot/force` | `geometry_msgs/msg/Vector3Stamped` (CDR) | robot force on the handle (N), frame `robot` |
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
//! ([`LogOptions::start_time_ns`], nanoseconds since the Unix epoch; 0 = 1970 unless a start
//! is given) — log and publish time, and the message's own stamp (`header.stamp` or `stamp`
//! in CDR, `timestamp` in JSON; ROS 2's `int32` seconds end on 2038-01-19, a later message is
//! an error). The writer never reads the
//! wall clock, so the same session and start give the same bytes; [`read_session`] gives
//! times from the start (the configuration message's time).
//!
//! Other channels (the 3-D scene of [`crate::scene`]) are added with
//! [`McapSink::add_channel`] and written with [`McapSink::write`].
//!
//! The `rehab.*` JSON schemas list their required fields and allowed values, the `ros2msg`
//! schemas their fields' types and meaning ([`SESSION_CHANNELS`]).

mod output;
pub mod ros2;

use crate::json_write as jw;
use crate::session::{Sample, SampleSink};
use crate::subject::SubjectParams;
use crate::{Error, ExerciseConfig, Phase, Result, Vector3};
use mcap::records::MessageHeader;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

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

const EVENT_SCHEMA: &str = concat!(
    r#"{"title":"rehab.ExerciseEvent","description":"A phase transition","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
    r#","from":{"type":"string","enum":["setup","hold","guided","return","done"],"description":"the phase left"},"to":{"type":"string","enum":["setup","hold","guided","return","done"],"description":"the phase entered"},"repetition":{"type":"integer","minimum":1,"description":"the repetition the new phase belongs to"}},"required":["timestamp","from","to","repetition"]}"#
);
const CONFIG_SCHEMA: &str = concat!(
    r#"{"title":"rehab.ExerciseConfig","description":"The exercise configuration, the subject and the seed, once at the start","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
    r#","config":{"type":"object","description":"the exercise configuration (data/exercise/README.md: every field, SI units)"},"subject":{"type":"object","description":"the simulated subject's parameters, or the recording's threshold"},"seed":{"type":"integer","minimum":0,"description":"the simulation's random seed (0 for a recording)"}},"required":["timestamp","config","subject","seed"]}"#
);

/// A session channel: its topic and the schema its messages follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SessionChannel {
    /// The topic.
    pub topic: &'static str,
    /// The schema's name (`geometry_msgs/msg/PoseStamped`, `rehab.ExerciseEvent`, …).
    pub schema_name: &'static str,
    /// `ros2msg` (the messages are CDR) or `jsonschema` (the messages are JSON).
    pub schema_encoding: &'static str,
    /// The schema's text, embedded in the log.
    pub schema: &'static str,
}

impl SessionChannel {
    /// The MCAP message encoding that goes with the schema encoding: `cdr` or `json`.
    pub fn message_encoding(&self) -> &'static str {
        message_encoding(self.schema_encoding)
    }
}

/// `cdr` for a `ros2msg` schema, `json` for any other.
fn message_encoding(schema_encoding: &str) -> &'static str {
    if schema_encoding == ros2::SCHEMA_ENCODING {
        ros2::MESSAGE_ENCODING
    } else {
        "json"
    }
}

/// The MCAP schema encoding of a JSON schema.
const JSON_SCHEMA_ENCODING: &str = "jsonschema";

const fn channel(
    topic: &'static str,
    schema_name: &'static str,
    schema_encoding: &'static str,
    schema: &'static str,
) -> SessionChannel {
    SessionChannel {
        topic,
        schema_name,
        schema_encoding,
        schema,
    }
}

/// The session channels, in the order the sink adds them: the four written at every control
/// step in ROS 2's CDR ([`ros2`]), the events and the configuration in JSON.
pub const SESSION_CHANNELS: [SessionChannel; 6] = [
    channel(
        TOPIC_POSE,
        "geometry_msgs/msg/PoseStamped",
        ros2::SCHEMA_ENCODING,
        ros2::POSE_STAMPED,
    ),
    channel(
        TOPIC_PATIENT_FORCE,
        "geometry_msgs/msg/Vector3Stamped",
        ros2::SCHEMA_ENCODING,
        ros2::VECTOR3_STAMPED,
    ),
    channel(
        TOPIC_ROBOT_FORCE,
        "geometry_msgs/msg/Vector3Stamped",
        ros2::SCHEMA_ENCODING,
        ros2::VECTOR3_STAMPED,
    ),
    channel(
        TOPIC_STATE,
        "rehab_msgs/msg/ExerciseState",
        ros2::SCHEMA_ENCODING,
        ros2::EXERCISE_STATE,
    ),
    channel(
        TOPIC_EVENTS,
        "rehab.ExerciseEvent",
        JSON_SCHEMA_ENCODING,
        EVENT_SCHEMA,
    ),
    channel(
        TOPIC_CONFIG,
        "rehab.ExerciseConfig",
        JSON_SCHEMA_ENCODING,
        CONFIG_SCHEMA,
    ),
];

/// Topic of a replayed recording's robot state ([`crate::rtde::RecordedRobot`]).
pub const TOPIC_RECORDED_ROBOT: &str = "/robot/state";

/// The schema of [`TOPIC_RECORDED_ROBOT`].
pub const RECORDED_ROBOT_SCHEMA: &str = concat!(
    r#"{"title":"rehab.RecordedRobot","description":"What an RTDE recording says about the robot beyond the handle: the tool wrench (tared) and the joints where recorded","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
    r#","force":{"type":"object","description":"force on the tool (N), actual_TCP_force_0..2","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}},"required":["x","y","z"]},"#,
    r#""torque":{"type":"object","description":"torque on the tool (N·m), actual_TCP_force_3..5","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}},"required":["x","y","z"]},"#,
    r#""joint_positions":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6,"description":"rad, actual_q_0..5 (absent when not recorded)"},"#,
    r#""joint_velocities":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6,"description":"rad/s, actual_qd_0..5 (absent when not recorded)"},"#,
    r#""joint_currents":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6,"description":"A, actual_current_0..5 (absent when not recorded)"},"#,
    r#""joint_torques":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6,"description":"N·m, target_moment_0..5 (absent when not recorded)"}},"#,
    r#""required":["timestamp","force","torque"]}"#
);

/// Options of the writer (builder style, validated).
///
/// # Examples
/// ```
/// use exercise::log::LogOptions;
/// let every_fifth = LogOptions::default().every(5).unwrap();
/// assert_eq!(every_fifth.decimation(), 5);
/// assert!(LogOptions::default().every(0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogOptions {
    every: u32,
    zstd_level: u32,
    start_ns: u64,
    compression: LogCompression,
}

/// How the log's chunks are compressed (either opens in Foxglove and every MCAP reader).
///
/// Measured (`cargo bench -p exercise`, one core, state channels at 500 Hz): zstd level 1
/// 589 k simulation steps/s, uncompressed 1.22 M; a 3-repetition session's file is 2.7×
/// larger uncompressed (4.89 against 1.80 MB). LZ4 (mcap's other codec) wrote 375 k steps/s
/// against zstd's 358 k when the state channels were JSON, too little gain for a third codec.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogCompression {
    /// zstd at [`LogOptions::zstd_level`] (the default: the smaller files).
    #[default]
    Zstd,
    /// Uncompressed chunks: the fastest to write.
    None,
}

impl LogCompression {
    /// Parses `zstd` or `none`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "zstd" => Some(Self::Zstd),
            "none" => Some(Self::None),
            _ => None,
        }
    }
}

/// The largest zstd level the writer accepts.
pub const MAX_ZSTD_LEVEL: u32 = 19;

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            every: 1,
            zstd_level: 1,
            start_ns: 0,
            compression: LogCompression::Zstd,
        }
    }
}

impl LogOptions {
    /// Log every `n`-th control step (1 = every step, 500 Hz at the default rate); `n ≥ 1`.
    pub fn every(mut self, n: u32) -> Result<Self> {
        if n == 0 {
            return Err(Error::InvalidConfig {
                field: "log every".into(),
                reason: "must be at least 1 (every control step)".into(),
            });
        }
        self.every = n;
        Ok(self)
    }

    /// zstd compression level, 1–[`MAX_ZSTD_LEVEL`] (default 1: on session logs level 1 writes
    /// 1.15× faster than level 3 and its files are no larger — 1.80 against 1.82 MB for three
    /// repetitions without the 3-D scene).
    pub fn zstd_level(mut self, level: u32) -> Result<Self> {
        if !(1..=MAX_ZSTD_LEVEL).contains(&level) {
            return Err(Error::InvalidConfig {
                field: "zstd level".into(),
                reason: format!("{level} is outside 1–{MAX_ZSTD_LEVEL}"),
            });
        }
        self.zstd_level = level;
        Ok(self)
    }

    /// How the chunks are compressed (default zstd; [`LogCompression::None`] writes about
    /// 2× faster and 2.7× larger).
    pub fn compression(mut self, compression: LogCompression) -> Self {
        self.compression = compression;
        self
    }

    /// The log's start on the clock, nanoseconds since the Unix epoch (default 0): the time
    /// stamp of the session's `t = 0`. A session started now: the current time; a recording:
    /// when it was made. The writer never reads the clock itself (the same start gives the
    /// same bytes).
    pub fn start_time_ns(mut self, ns: u64) -> Self {
        self.start_ns = ns;
        self
    }

    /// Every how many control steps a sample is logged.
    pub fn decimation(&self) -> u32 {
        self.every
    }

    /// The log's start (ns since the Unix epoch).
    pub fn start_ns(&self) -> u64 {
        self.start_ns
    }
}

/// A [`SampleSink`] writing MCAP to any `Write + Seek`.
pub struct McapSink<W: Write + Seek> {
    writer: output::Output<W>,
    channels: [u16; 6],
    schema_ids: BTreeMap<String, u16>,
    sequence: u32,
    step: u64,
    options: LogOptions,
    mode: &'static str,
    buf: Vec<u8>,
    /// The `/robot/state` channel, added at a replay's first recorded row.
    recorded: Option<u16>,
}

impl<W: Write + Seek> McapSink<W> {
    /// Starts a log on `w`.
    pub fn new(w: W, options: LogOptions) -> Result<Self> {
        Self::start(
            output::Output::Direct(Box::new(Self::writer(w, &options)?)),
            options,
        )
    }

    /// Starts a log on `w` whose compression and writing run on a thread of their own, while
    /// the caller simulates and formats the next messages, on a second core; the same bytes.
    /// Measured (`cargo bench -p exercise`, zstd, state channels at 500 Hz, 2 vCPUs):
    /// 539–631 k simulation steps/s against 587–589 k with [`McapSink::new`] in the same runs.
    /// With the state channels in CDR the compression is no longer most of a logged step, and
    /// the hand-off between the threads costs about what the second core saves (when they were
    /// JSON: 404–436 k against 359–370 k). Errors of the writer thread come back at the sink's
    /// next call or at [`McapSink::finish`].
    ///
    /// # Examples
    /// ```
    /// use exercise::log::{LogOptions, McapSink};
    /// let sink = McapSink::on_writer_thread(std::io::Cursor::new(Vec::new()), LogOptions::default())
    ///     .unwrap();
    /// let bytes = sink.finish().unwrap().into_inner();
    /// assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
    /// ```
    pub fn on_writer_thread(w: W, options: LogOptions) -> Result<Self>
    where
        W: Send + 'static,
    {
        let writer = output::Output::on_thread(Self::writer(w, &options)?)?;
        Self::start(writer, options)
    }

    fn writer(w: W, options: &LogOptions) -> Result<mcap::Writer<W>> {
        Ok(mcap::WriteOptions::new()
            .compression(match options.compression {
                LogCompression::Zstd => Some(mcap::Compression::Zstd),
                LogCompression::None => None,
            })
            .compression_level(options.zstd_level)
            // Single-threaded zstd: the same bytes on any machine, and no per-write hand-off cost.
            .compression_threads(0)
            .profile("")
            .library(concat!("rehab-layout exercise ", env!("CARGO_PKG_VERSION")))
            .create(w)?)
    }

    fn start(writer: output::Output<W>, options: LogOptions) -> Result<Self> {
        let mut sink = Self {
            writer,
            channels: [0u16; 6],
            schema_ids: BTreeMap::new(),
            sequence: 0,
            step: 0,
            options,
            mode: "easy",
            buf: Vec::with_capacity(512),
            recorded: None,
        };
        for (i, c) in SESSION_CHANNELS.iter().enumerate() {
            sink.channels[i] = sink
                .add_typed_channel(c.topic, c.schema_name, c.schema_encoding, c.schema)?
                .0;
        }
        Ok(sink)
    }

    /// Adds a channel of JSON messages on `topic` with the JSON schema `schema` named
    /// `schema_name` (a schema added once serves every channel that names it).
    pub fn add_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &str,
    ) -> Result<ChannelId> {
        self.add_typed_channel(topic, schema_name, JSON_SCHEMA_ENCODING, schema)
    }

    /// Adds a channel whose schema is in `schema_encoding` (`jsonschema`: JSON messages,
    /// `ros2msg`: CDR messages).
    fn add_typed_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &'static str,
        schema: &str,
    ) -> Result<ChannelId> {
        let sid = match self.schema_ids.get(schema_name) {
            Some(id) => *id,
            None => {
                let id = self
                    .writer
                    .add_schema(schema_name, schema_encoding, schema.as_bytes())?;
                self.schema_ids.insert(schema_name.to_string(), id);
                id
            }
        };
        Ok(ChannelId(self.writer.add_channel(
            sid,
            topic,
            message_encoding(schema_encoding),
        )?))
    }

    /// Writes one JSON message on a channel of [`add_channel`](Self::add_channel) at session
    /// time `t` (s; stamped [`LogOptions::start_time_ns`] + `t`, as the message's own
    /// `timestamp` field should be: [`McapSink::stamp_ns`]).
    pub fn write(&mut self, channel: ChannelId, t: f64, json: &[u8]) -> Result<()> {
        self.put_raw(channel.0, t, json)
    }

    /// The log time (ns since the Unix epoch) of session time `t` (s).
    pub fn stamp_ns(&self, t: f64) -> u64 {
        self.options.start_ns + (t * 1e9).round() as u64
    }

    /// Finishes the file (summary, indexes) and returns the inner writer.
    pub fn finish(self) -> Result<W> {
        self.writer.finish()
    }

    /// Writes the message in `self.buf` on session channel `channel` (an index of
    /// [`SESSION_CHANNELS`]).
    fn put(&mut self, channel: usize, t: f64) -> Result<()> {
        self.put_buf(self.channels[channel], t)
    }

    /// Writes the message in `self.buf` on the channel with id `channel_id`.
    fn put_buf(&mut self, channel_id: u16, t: f64) -> Result<()> {
        let buf = std::mem::take(&mut self.buf);
        let r = self.put_raw(channel_id, t, &buf);
        self.buf = buf;
        r
    }

    fn put_raw(&mut self, channel_id: u16, t: f64, data: &[u8]) -> Result<()> {
        let ns = self.stamp_ns(t);
        self.sequence += 1;
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer.write(&header, data)
    }
}

/// A channel added to a [`McapSink`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelId(u16);

/// Writes `"timestamp":{"sec":…,"nsec":…}` for `ns` nanoseconds since the Unix epoch.
pub fn write_timestamp(buf: &mut Vec<u8>, ns: u64) {
    buf.extend_from_slice(br#""timestamp":{"sec":"#);
    jw::uint(buf, ns / 1_000_000_000);
    buf.extend_from_slice(br#","nsec":"#);
    jw::uint(buf, ns % 1_000_000_000);
    buf.push(b'}');
}

fn sample_is_finite(s: &Sample) -> bool {
    let l = &s.law;
    s.t.is_finite()
        && s.position.iter().all(|v| v.is_finite())
        && s.orientation.coords.iter().all(|v| v.is_finite())
        && s.f_patient.iter().all(|v| v.is_finite())
        && s.f_robot.iter().all(|v| v.is_finite())
        && [l.dist, l.d, l.k, l.f_parallel, l.f_perp]
            .iter()
            .all(|v| v.is_finite())
}

impl<W: Write + Seek> SampleSink for McapSink<W> {
    fn begin(&mut self, config: &ExerciseConfig, subject: &SubjectParams, seed: u64) -> Result<()> {
        self.mode = config.mode.as_str();
        let ns = self.stamp_ns(0.0);
        self.buf.clear();
        self.buf.push(b'{');
        write_timestamp(&mut self.buf, ns);
        let body = serde_json::json!({ "config": config, "subject": subject, "seed": seed });
        let text = serde_json::to_string(&body).map_err(|e| Error::InvalidConfig {
            field: "config".into(),
            reason: format!("cannot be logged: {e}"),
        })?;
        self.buf.push(b',');
        self.buf.extend_from_slice(&text.as_bytes()[1..]);
        self.put(5, 0.0)
    }

    fn sample(&mut self, s: &Sample) -> Result<()> {
        if !sample_is_finite(s) {
            return Err(Error::NonFinite {
                t: s.t,
                what: "a sample (position, force or the law's output)".into(),
            });
        }
        let log = self.step % u64::from(self.options.every) == 0 || s.phase == Phase::Done;
        self.step += 1;
        if !log {
            return Ok(());
        }
        let stamp = ros2::Time::from_ns(self.stamp_ns(s.t))?;
        // Every state message is in the robot's base frame.
        let header = ros2::Header {
            stamp,
            frame_id: "robot",
        };
        let (p, o) = (s.position, s.orientation.quaternion());
        let pose = ros2::PoseStamped {
            header,
            pose: ros2::Pose {
                position: ros2::Xyz::from(&p),
                orientation: ros2::Quaternion {
                    x: o.i,
                    y: o.j,
                    z: o.k,
                    w: o.w,
                },
            },
        };
        ros2::encode(&mut self.buf, &pose)?;
        self.put(0, s.t)?;
        for (channel, force) in [(1, &s.f_patient), (2, &s.f_robot)] {
            let message = ros2::Vector3Stamped {
                header,
                vector: ros2::Xyz::from(force),
            };
            ros2::encode(&mut self.buf, &message)?;
            self.put(channel, s.t)?;
        }
        let l = &s.law;
        let state = ros2::ExerciseState {
            stamp,
            phase: s.phase.as_str(),
            repetition: s.repetition,
            mode: self.mode,
            dist_m: l.dist,
            d_m: l.d,
            k_n_per_m: l.k,
            f_parallel_n: l.f_parallel,
            f_perp_n: l.f_perp,
            saturated: l.saturated,
        };
        ros2::encode(&mut self.buf, &state)?;
        self.put(3, s.t)
    }

    fn event(&mut self, t: f64, from: Phase, to: Phase, repetition: u32) -> Result<()> {
        let ns = self.stamp_ns(t);
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        write_timestamp(b, ns);
        let _ = write!(
            b,
            r#","from":"{}","to":"{}","repetition":{}}}"#,
            from.as_str(),
            to.as_str(),
            repetition
        );
        self.put(4, t)
    }

    fn recorded(&mut self, t: f64, robot: &crate::rtde::RecordedRobot) -> Result<()> {
        let channel = match self.recorded {
            Some(c) => c,
            None => {
                let c = self
                    .add_channel(
                        TOPIC_RECORDED_ROBOT,
                        "rehab.RecordedRobot",
                        RECORDED_ROBOT_SCHEMA,
                    )?
                    .0;
                self.recorded = Some(c);
                c
            }
        };
        let finite = robot
            .force
            .iter()
            .chain(robot.torque.iter())
            .all(|v| v.is_finite())
            && [
                robot.joints,
                robot.joint_velocities,
                robot.joint_currents,
                robot.joint_torques,
            ]
            .iter()
            .flatten()
            .all(|q| q.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(Error::NonFinite {
                t,
                what: "a recorded robot state".into(),
            });
        }
        let ns = self.stamp_ns(t);
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        write_timestamp(b, ns);
        let (f, m) = (robot.force, robot.torque);
        b.extend_from_slice(br#","force":"#);
        jw::xyz(b, f.x, f.y, f.z);
        b.extend_from_slice(br#","torque":"#);
        jw::xyz(b, m.x, m.y, m.z);
        for (key, values) in [
            (&br#","joint_positions":["#[..], robot.joints),
            (br#","joint_velocities":["#, robot.joint_velocities),
            (br#","joint_currents":["#, robot.joint_currents),
            (br#","joint_torques":["#, robot.joint_torques),
        ] {
            if let Some(q) = values {
                b.extend_from_slice(key);
                for (j, v) in q.iter().enumerate() {
                    if j > 0 {
                        b.push(b',');
                    }
                    jw::num(b, *v);
                }
                b.push(b']');
            }
        }
        b.push(b'}');
        self.put_buf(channel, t)
    }
}

/// One logged instant, joined from the pose, force and state messages of one timestamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoggedSample {
    /// Time (s).
    pub t: f64,
    /// Tip position (m).
    pub position: Vector3,
    /// Patient force (N).
    pub f_patient: Vector3,
    /// Robot force (N).
    pub f_robot: Vector3,
    /// Phase.
    pub phase: Phase,
    /// Repetition.
    pub repetition: u32,
    /// Saturation active.
    pub saturated: bool,
}

/// A log read back.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionLog {
    /// The configuration logged at the start.
    pub config: ExerciseConfig,
    /// The samples, in time order, `t` counted from the log's start.
    pub samples: Vec<LoggedSample>,
    /// The log's start (ns since the Unix epoch): the configuration message's time.
    pub start_ns: u64,
    /// Messages read.
    pub messages: usize,
}

/// The position of a JSON `foxglove.PoseInFrame` (the pose channel of earlier versions).
#[derive(Deserialize)]
struct PoseMsg {
    pose: ros2::Pose,
}

#[derive(Deserialize)]
struct StateMsg<'a> {
    phase: &'a str,
    repetition: u32,
    saturated: bool,
}

#[derive(Deserialize)]
struct ConfigMsg {
    config: ExerciseConfig,
}

/// A JSON message, with the reason as text when it does not parse.
fn json<'a, T: Deserialize<'a>>(data: &'a [u8]) -> std::result::Result<T, String> {
    serde_json::from_slice(data).map_err(|e| e.to_string())
}

#[derive(Default)]
struct Partial {
    position: Option<Vector3>,
    f_patient: Option<Vector3>,
    f_robot: Option<Vector3>,
    state: Option<(Phase, u32, bool)>,
}

/// The longest single MCAP record the reader accepts (64 MiB; a log's records are under
/// 1 KiB): a corrupt length field cannot make it allocate more.
pub const MAX_RECORD_BYTES: usize = 64 << 20;

/// Parses a session log from its bytes; `origin` names it in errors. Does no I/O.
///
/// Reads with mcap's sans-I/O linear reader, a record-length limit ([`MAX_RECORD_BYTES`]) and
/// every CRC checked, so corrupt or hostile bytes give an error, never an exhausted memory nor
/// a log read in part.
///
/// # Returns
/// An error for bytes that are not MCAP or are truncated, a log without the configuration or
/// one of the pose/force/state channels, or a message that does not parse.
pub fn read_session(bytes: &[u8], origin: &str) -> Result<SessionLog> {
    let bad = |reason: String| Error::BadInput {
        origin: origin.to_string(),
        reason,
    };
    // Every CRC the writer stores is checked (chunks, the data section, the summary), so a
    // damaged byte anywhere in the file is an error, not a log read in part.
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_record_length_limit(MAX_RECORD_BYTES)
            .with_validate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true),
    );
    // Each channel's topic and whether its messages are CDR (else JSON).
    let mut topics: BTreeMap<u16, (String, bool)> = BTreeMap::new();
    let mut config = None;
    let mut origin_ns = 0u64;
    let mut by_time: BTreeMap<u64, Partial> = BTreeMap::new();
    let mut seen = [false; 4];
    let mut messages = 0;
    let mut fed = 0usize;
    while let Some(event) = reader.next_event() {
        let event = event.map_err(|e| bad(format!("corrupt or truncated MCAP: {e}")))?;
        let (opcode, record) = match event {
            LinearReadEvent::ReadRequest(n) => {
                let take = n.min(bytes.len() - fed);
                reader.insert(take).copy_from_slice(&bytes[fed..fed + take]);
                reader.notify_read(take);
                fed += take;
                continue;
            }
            LinearReadEvent::Record { opcode, data } => (opcode, data),
        };
        let record = mcap::parse_record(opcode, record)
            .map_err(|e| bad(format!("corrupt MCAP record: {e}")))?;
        let (header, data) = match record {
            mcap::records::Record::Channel(c) => {
                let cdr = match c.message_encoding.as_str() {
                    ros2::MESSAGE_ENCODING => true,
                    "json" => false,
                    other => {
                        return Err(bad(format!(
                            "channel {} ({}) has message encoding '{other}'; the reader knows cdr and json",
                            c.id, c.topic
                        )))
                    }
                };
                topics.insert(c.id, (c.topic, cdr));
                continue;
            }
            mcap::records::Record::Message { header, data } => (header, data),
            _ => continue,
        };
        messages += 1;
        let (topic, cdr) = topics.get(&header.channel_id).ok_or_else(|| {
            bad(format!(
                "message on unknown channel {} at {} ns",
                header.channel_id, header.log_time
            ))
        })?;
        let data: &[u8] = &data;
        let log_time = header.log_time;
        let at = |reason: String| bad(format!("message on {topic} at {log_time} ns: {reason}"));
        match topic.as_str() {
            TOPIC_CONFIG => {
                origin_ns = log_time;
                if *cdr {
                    return Err(at("the configuration is JSON, its channel says cdr".into()));
                }
                config = Some(json::<ConfigMsg>(data).map_err(at)?.config);
            }
            TOPIC_POSE => {
                let p = if *cdr {
                    let m: ros2::PoseStamped<ros2::SkippedString> =
                        ros2::decode(data).map_err(at)?;
                    m.pose.position
                } else {
                    json::<PoseMsg>(data).map_err(at)?.pose.position
                };
                by_time.entry(log_time).or_default().position = Some(Vector3::new(p.x, p.y, p.z));
                seen[0] = true;
            }
            TOPIC_PATIENT_FORCE | TOPIC_ROBOT_FORCE => {
                let v = if *cdr {
                    let m: ros2::Vector3Stamped<ros2::SkippedString> =
                        ros2::decode(data).map_err(at)?;
                    m.vector
                } else {
                    json::<ros2::Xyz>(data).map_err(at)?
                };
                let v = Vector3::new(v.x, v.y, v.z);
                let e = by_time.entry(log_time).or_default();
                if topic == TOPIC_PATIENT_FORCE {
                    e.f_patient = Some(v);
                    seen[1] = true;
                } else {
                    e.f_robot = Some(v);
                    seen[2] = true;
                }
            }
            TOPIC_STATE => {
                let state = if *cdr {
                    let m: ros2::ExerciseState<ros2::SkippedString, ros2::PhaseName> =
                        ros2::decode(data).map_err(at)?;
                    (m.phase.0, m.repetition, m.saturated)
                } else {
                    let m: StateMsg<'_> = json(data).map_err(at)?;
                    let phase = Phase::parse(m.phase)
                        .ok_or_else(|| bad(format!("unknown phase '{}'", m.phase)))?;
                    (phase, m.repetition, m.saturated)
                };
                by_time.entry(log_time).or_default().state = Some(state);
                seen[3] = true;
            }
            _ => {}
        }
    }
    if fed < bytes.len() {
        return Err(bad("data after the end of the MCAP file".into()));
    }
    let config =
        config.ok_or_else(|| bad(format!("no {TOPIC_CONFIG} message: not an exercise log")))?;
    for (i, topic) in [
        TOPIC_POSE,
        TOPIC_PATIENT_FORCE,
        TOPIC_ROBOT_FORCE,
        TOPIC_STATE,
    ]
    .iter()
    .enumerate()
    {
        if !seen[i] {
            return Err(bad(format!("no messages on {topic}")));
        }
    }
    let samples = by_time
        .into_iter()
        .filter_map(|(ns, p)| {
            let (phase, repetition, saturated) = p.state?;
            Some(LoggedSample {
                t: ns.saturating_sub(origin_ns) as f64 * 1e-9,
                position: p.position?,
                f_patient: p.f_patient?,
                f_robot: p.f_robot.unwrap_or_else(Vector3::zeros),
                phase,
                repetition,
                saturated,
            })
        })
        .collect();
    Ok(SessionLog {
        config,
        samples,
        start_ns: origin_ns,
        messages,
    })
}
