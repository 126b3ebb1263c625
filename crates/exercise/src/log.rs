//! Session logs as MCAP: zstd-compressed chunks, JSON messages with JSON schemas, so that the
//! file opens in Foxglove; and the reader that turns a log's bytes back into samples.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/handle/pose` | `foxglove.PoseInFrame` | tip position and orientation (identity in simulations, the recorded TCP's in RTDE replays), frame `robot` |
//! | `/patient/force` | `rehab.Vector3Stamped` | patient force on the handle (N) |
//! | `/robot/force` | `rehab.Vector3Stamped` | robot force on the handle (N) |
//! | `/exercise/state` | `rehab.ExerciseState` | `phase`, `repetition`, `mode`, `dist_m`, `d_m`, `k_n_per_m`, `f_parallel_n`, `f_perp_n`, `saturated` |
//! | `/exercise/events` | `rehab.ExerciseEvent` | phase transitions |
//! | `/exercise/config` | `rehab.ExerciseConfig` | the configuration, subject and seed, once at the start |
//! | `/robot/state` | `rehab.RecordedRobot` | RTDE replays only: the tool wrench (`force`, `torque`) and, where recorded, `joint_positions`, `joint_velocities`, `joint_currents`, `joint_torques` |
//!
//! `dist_m` (the tip's distance from `r`) and `d_m` (from `P_f` to its projection on `r`) hold
//! the geometry in every phase; `k_n_per_m`, `f_parallel_n` and `f_perp_n` are the force law's
//! and are 0 outside the guided phase; `phase` is one of `setup`, `hold`, `guided`, `return`,
//! `done`. Events are phase transitions only: the first is `setup → hold` when the session
//! has a setup phase, `hold → guided` otherwise.
//!
//! Every message is stamped with the session's clock: simulation time from the log's start
//! ([`LogOptions::start_time_ns`], nanoseconds since the Unix epoch; 0 = 1970 unless a start
//! is given) — log and publish time, and the `timestamp` field. The writer never reads the
//! wall clock, so the same session and start give the same bytes; [`read_session`] gives
//! times from the start (the configuration message's time).
//!
//! Other channels (the 3-D scene of [`crate::scene`]) are added with
//! [`McapSink::add_channel`] and written with [`McapSink::write`].
//!
//! The `rehab.*` schemas list their required fields and allowed values ([`SCHEMAS`]).

mod output;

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

const POSE_SCHEMA: &str = crate::foxglove::POSE_IN_FRAME;
const VECTOR_SCHEMA: &str = concat!(
    r#"{"title":"rehab.Vector3Stamped","description":"A force on the handle (N) in the robot frame","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
    r#","frame_id":{"type":"string","description":"always robot: the robot base frame"},"x":{"type":"number","description":"N"},"y":{"type":"number","description":"N"},"z":{"type":"number","description":"N"}},"required":["timestamp","frame_id","x","y","z"]}"#
);
const STATE_SCHEMA: &str = concat!(
    r#"{"title":"rehab.ExerciseState","description":"The exercise's state at one control step","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
    r#","phase":{"type":"string","enum":["setup","hold","guided","return","done"],"description":"setup: before the first repetition, the robot holds the handle at P_i while the subject rests, then pushes as hard as possible; hold: the robot holds the handle at P_i until the patient pushes harder than the threshold; guided: the patient moves it under the force law; return: the robot brings it back to P_i; done: the last sample"},"#,
    r#""repetition":{"type":"integer","minimum":1,"description":"1-based repetition"},"mode":{"type":"string","enum":["easy","medium","hard"],"description":"easy: the robot helps along r; medium: free along r; hard: it resists"},"#,
    r#""dist_m":{"type":"number","minimum":0,"description":"distance of the handle from the line r (m), in every phase"},"d_m":{"type":"number","minimum":0,"description":"distance from P_f to the handle's projection on r (m), in every phase"},"#,
    r#""k_n_per_m":{"type":"number","minimum":0,"description":"the cone's stiffness (N/m); 0 outside the guided phase"},"f_parallel_n":{"type":"number","description":"robot force along r after saturation (N, + towards P_f); 0 outside the guided phase"},"#,
    r#""f_perp_n":{"type":"number","minimum":0,"description":"magnitude of the robot force towards r (N); 0 outside the guided phase"},"saturated":{"type":"boolean","description":"whether the robot's total force was capped at the saturation"}},"#,
    r#""required":["timestamp","phase","repetition","mode","dist_m","d_m","k_n_per_m","f_parallel_n","f_perp_n","saturated"]}"#
);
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

/// The schemas of the session channels, `(topic, schema name, JSON schema)`: Foxglove's own
/// `PoseInFrame` (vendored, MIT, [`crate::foxglove`]) and the project's `rehab.*`, which list
/// their required fields and allowed values.
pub const SCHEMAS: [(&str, &str, &str); 6] = [
    (TOPIC_POSE, "foxglove.PoseInFrame", POSE_SCHEMA),
    (TOPIC_PATIENT_FORCE, "rehab.Vector3Stamped", VECTOR_SCHEMA),
    (TOPIC_ROBOT_FORCE, "rehab.Vector3Stamped", VECTOR_SCHEMA),
    (TOPIC_STATE, "rehab.ExerciseState", STATE_SCHEMA),
    (TOPIC_EVENTS, "rehab.ExerciseEvent", EVENT_SCHEMA),
    (TOPIC_CONFIG, "rehab.ExerciseConfig", CONFIG_SCHEMA),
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
/// 358 k simulation steps/s, uncompressed 610 k; a 3-repetition session's file is about 4.4×
/// larger uncompressed. LZ4 (mcap's other codec) wrote 375 k steps/s, too little gain for a
/// third codec.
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

    /// zstd compression level, 1–[`MAX_ZSTD_LEVEL`] (default 1: on session logs, whose
    /// chunks are small, level 1 writes 1.8× faster than level 3 and its files are 6 % smaller
    /// — 1.54 vs 1.64 MB for three repetitions with the 3-D scene).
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
    /// 1.7× faster and 4.4× larger).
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
    /// 404–436 k simulation steps/s against 359–370 k with [`McapSink::new`] in the same runs —
    /// the compression is three quarters of the work, so the thread can take at most that much
    /// off the caller. Errors of the writer thread come back at the sink's next call or at
    /// [`McapSink::finish`].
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
        for (i, (topic, name, schema)) in SCHEMAS.iter().enumerate() {
            sink.channels[i] = sink.add_channel(topic, name, schema)?.0;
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
        let sid = match self.schema_ids.get(schema_name) {
            Some(id) => *id,
            None => {
                let id = self
                    .writer
                    .add_schema(schema_name, "jsonschema", schema.as_bytes())?;
                self.schema_ids.insert(schema_name.to_string(), id);
                id
            }
        };
        Ok(ChannelId(self.writer.add_json_channel(sid, topic)?))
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

    /// Writes the message in `self.buf` on session channel `channel` (an index of [`SCHEMAS`]).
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

fn vector(buf: &mut Vec<u8>, ns: u64, v: &Vector3) {
    buf.clear();
    buf.push(b'{');
    write_timestamp(buf, ns);
    buf.extend_from_slice(br#","frame_id":"robot","x":"#);
    jw::num(buf, v.x);
    buf.extend_from_slice(br#","y":"#);
    jw::num(buf, v.y);
    buf.extend_from_slice(br#","z":"#);
    jw::num(buf, v.z);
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
        let ns = self.stamp_ns(s.t);
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        write_timestamp(b, ns);
        let p = s.position;
        let o = s.orientation.quaternion();
        b.extend_from_slice(br#","frame_id":"robot","pose":{"position":"#);
        jw::xyz(b, p.x, p.y, p.z);
        b.extend_from_slice(br#","orientation":"#);
        jw::xyzw(b, o.i, o.j, o.k, o.w);
        b.extend_from_slice(b"}}");
        self.put(0, s.t)?;
        vector(&mut self.buf, ns, &s.f_patient);
        self.put(1, s.t)?;
        vector(&mut self.buf, ns, &s.f_robot);
        self.put(2, s.t)?;
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        write_timestamp(b, ns);
        let l = &s.law;
        b.extend_from_slice(br#","phase":""#);
        b.extend_from_slice(s.phase.as_str().as_bytes());
        b.extend_from_slice(br#"","repetition":"#);
        jw::uint(b, u64::from(s.repetition));
        b.extend_from_slice(br#","mode":""#);
        b.extend_from_slice(self.mode.as_bytes());
        for (key, v) in [
            (&br#"","dist_m":"#[..], l.dist),
            (br#","d_m":"#, l.d),
            (br#","k_n_per_m":"#, l.k),
            (br#","f_parallel_n":"#, l.f_parallel),
            (br#","f_perp_n":"#, l.f_perp),
        ] {
            b.extend_from_slice(key);
            jw::num(b, v);
        }
        b.extend_from_slice(if l.saturated {
            br#","saturated":true}"#
        } else {
            br#","saturated":false}"#
        });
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

#[derive(Deserialize)]
struct PosePosition {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Deserialize)]
struct PoseBody {
    position: PosePosition,
}

#[derive(Deserialize)]
struct PoseMsg {
    pose: PoseBody,
}

#[derive(Deserialize)]
struct VectorMsg {
    x: f64,
    y: f64,
    z: f64,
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
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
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
                topics.insert(c.id, c.topic);
                continue;
            }
            mcap::records::Record::Message { header, data } => (header, data),
            _ => continue,
        };
        messages += 1;
        let topic = topics.get(&header.channel_id).ok_or_else(|| {
            bad(format!(
                "message on unknown channel {} at {} ns",
                header.channel_id, header.log_time
            ))
        })?;
        let data: &[u8] = &data;
        let log_time = header.log_time;
        let parse_err =
            |e: serde_json::Error| bad(format!("message on {topic} at {log_time} ns: {e}"));
        match topic.as_str() {
            TOPIC_CONFIG => {
                origin_ns = log_time;
                config = Some(
                    serde_json::from_slice::<ConfigMsg>(data)
                        .map_err(parse_err)?
                        .config,
                );
            }
            TOPIC_POSE => {
                let p: PoseMsg = serde_json::from_slice(data).map_err(parse_err)?;
                by_time.entry(log_time).or_default().position = Some(Vector3::new(
                    p.pose.position.x,
                    p.pose.position.y,
                    p.pose.position.z,
                ));
                seen[0] = true;
            }
            TOPIC_PATIENT_FORCE | TOPIC_ROBOT_FORCE => {
                let v: VectorMsg = serde_json::from_slice(data).map_err(parse_err)?;
                let e = by_time.entry(log_time).or_default();
                if topic == TOPIC_PATIENT_FORCE {
                    e.f_patient = Some(Vector3::new(v.x, v.y, v.z));
                    seen[1] = true;
                } else {
                    e.f_robot = Some(Vector3::new(v.x, v.y, v.z));
                    seen[2] = true;
                }
            }
            TOPIC_STATE => {
                let s: StateMsg<'_> = serde_json::from_slice(data).map_err(parse_err)?;
                let phase = Phase::parse(s.phase)
                    .ok_or_else(|| bad(format!("unknown phase '{}'", s.phase)))?;
                by_time.entry(log_time).or_default().state =
                    Some((phase, s.repetition, s.saturated));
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
