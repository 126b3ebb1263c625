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
//!
//! `dist_m` (the tip's distance from `r`) and `d_m` (from `P_f` to its projection on `r`) hold
//! the geometry in every phase; `k_n_per_m`, `f_parallel_n` and `f_perp_n` are the force law's
//! and are 0 outside the guided phase; `phase` is one of `hold`, `guided`, `return`, `done`.
//! Events are phase transitions only: the first is `hold → guided`.
//!
//! Every message is stamped with simulation time (log and publish time, and the `timestamp`
//! field). Nothing depends on the wall clock, so the same session gives the same bytes.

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

const POSE_SCHEMA: &str = r#"{"title":"foxglove.PoseInFrame","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0}}},"frame_id":{"type":"string"},"pose":{"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}}}"#;
const VECTOR_SCHEMA: &str = r#"{"title":"rehab.Vector3Stamped","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"},"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}"#;
const STATE_SCHEMA: &str = r#"{"title":"rehab.ExerciseState","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"phase":{"type":"string","enum":["hold","guided","return","done"]},"repetition":{"type":"integer"},"mode":{"type":"string","enum":["easy","medium","hard"]},"dist_m":{"type":"number"},"d_m":{"type":"number"},"k_n_per_m":{"type":"number"},"f_parallel_n":{"type":"number"},"f_perp_n":{"type":"number"},"saturated":{"type":"boolean"}}}"#;
const EVENT_SCHEMA: &str = r#"{"title":"rehab.ExerciseEvent","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"from":{"type":"string"},"to":{"type":"string"},"repetition":{"type":"integer"}}}"#;
const CONFIG_SCHEMA: &str = r#"{"title":"rehab.ExerciseConfig","type":"object","properties":{"timestamp":{"type":"object"},"config":{"type":"object"},"subject":{"type":"object"},"seed":{"type":"integer"}}}"#;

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
}

/// The largest zstd level the writer accepts.
pub const MAX_ZSTD_LEVEL: u32 = 19;

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            every: 1,
            zstd_level: 3,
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

    /// zstd compression level, 1–[`MAX_ZSTD_LEVEL`] (default 3).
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

    /// Every how many control steps a sample is logged.
    pub fn decimation(&self) -> u32 {
        self.every
    }
}

/// A [`SampleSink`] writing MCAP to any `Write + Seek`.
pub struct McapSink<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: [u16; 6],
    sequence: u32,
    step: u64,
    options: LogOptions,
    mode: &'static str,
    buf: Vec<u8>,
}

impl<W: Write + Seek> McapSink<W> {
    /// Starts a log on `w`.
    pub fn new(w: W, options: LogOptions) -> Result<Self> {
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(options.zstd_level)
            // Single-threaded zstd: the same bytes on any machine, and no per-write hand-off cost.
            .compression_threads(0)
            .profile("")
            .library(concat!("rehab-layout exercise ", env!("CARGO_PKG_VERSION")))
            .create(w)?;
        let mut channels = [0u16; 6];
        let specs = [
            (TOPIC_POSE, "foxglove.PoseInFrame", POSE_SCHEMA),
            (TOPIC_PATIENT_FORCE, "rehab.Vector3Stamped", VECTOR_SCHEMA),
            (TOPIC_ROBOT_FORCE, "rehab.Vector3Stamped", VECTOR_SCHEMA),
            (TOPIC_STATE, "rehab.ExerciseState", STATE_SCHEMA),
            (TOPIC_EVENTS, "rehab.ExerciseEvent", EVENT_SCHEMA),
            (TOPIC_CONFIG, "rehab.ExerciseConfig", CONFIG_SCHEMA),
        ];
        let mut schema_ids = BTreeMap::new();
        for (i, (topic, name, schema)) in specs.iter().enumerate() {
            let sid = match schema_ids.get(name) {
                Some(id) => *id,
                None => {
                    let id = writer.add_schema(name, "jsonschema", schema.as_bytes())?;
                    schema_ids.insert(*name, id);
                    id
                }
            };
            channels[i] = writer.add_channel(sid, topic, "json", &BTreeMap::new())?;
        }
        Ok(Self {
            writer,
            channels,
            sequence: 0,
            step: 0,
            options,
            mode: "easy",
            buf: Vec::with_capacity(512),
        })
    }

    /// Finishes the file (summary, indexes) and returns the inner writer.
    pub fn finish(mut self) -> Result<W> {
        self.writer.finish()?;
        Ok(self.writer.into_inner())
    }

    fn put(&mut self, channel: usize, t: f64) -> Result<()> {
        let ns = (t * 1e9).round() as u64;
        self.sequence += 1;
        let header = MessageHeader {
            channel_id: self.channels[channel],
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer.write_to_known_channel(&header, &self.buf)?;
        Ok(())
    }
}

fn stamp(buf: &mut Vec<u8>, t: f64) {
    let ns = (t * 1e9).round() as u64;
    let _ = write!(
        buf,
        r#""timestamp":{{"sec":{},"nsec":{}}}"#,
        ns / 1_000_000_000,
        ns % 1_000_000_000
    );
}

fn vector(buf: &mut Vec<u8>, t: f64, v: &Vector3) {
    buf.clear();
    buf.push(b'{');
    stamp(buf, t);
    let _ = write!(
        buf,
        r#","frame_id":"robot","x":{},"y":{},"z":{}}}"#,
        v.x, v.y, v.z
    );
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
        self.buf.clear();
        self.buf.push(b'{');
        stamp(&mut self.buf, 0.0);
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
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        stamp(b, s.t);
        let p = s.position;
        let o = s.orientation.quaternion();
        let _ = write!(
            b,
            r#","frame_id":"robot","pose":{{"position":{{"x":{},"y":{},"z":{}}},"orientation":{{"x":{},"y":{},"z":{},"w":{}}}}}}}"#,
            p.x, p.y, p.z, o.i, o.j, o.k, o.w
        );
        self.put(0, s.t)?;
        vector(&mut self.buf, s.t, &s.f_patient);
        self.put(1, s.t)?;
        vector(&mut self.buf, s.t, &s.f_robot);
        self.put(2, s.t)?;
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        stamp(b, s.t);
        let l = &s.law;
        let _ = write!(
            b,
            r#","phase":"{}","repetition":{},"mode":"{}","dist_m":{},"d_m":{},"k_n_per_m":{},"f_parallel_n":{},"f_perp_n":{},"saturated":{}}}"#,
            s.phase.as_str(),
            s.repetition,
            self.mode,
            l.dist,
            l.d,
            l.k,
            l.f_parallel,
            l.f_perp,
            l.saturated
        );
        self.put(3, s.t)
    }

    fn event(&mut self, t: f64, from: Phase, to: Phase, repetition: u32) -> Result<()> {
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        stamp(b, t);
        let _ = write!(
            b,
            r#","from":"{}","to":"{}","repetition":{}}}"#,
            from.as_str(),
            to.as_str(),
            repetition
        );
        self.put(4, t)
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
    /// The samples, in time order.
    pub samples: Vec<LoggedSample>,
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
/// Reads with mcap's sans-I/O linear reader and a record-length limit
/// ([`MAX_RECORD_BYTES`]), so corrupt or hostile bytes give an error, never an exhausted
/// memory.
///
/// # Returns
/// An error for bytes that are not MCAP or are truncated, a log without the configuration or
/// one of the pose/force/state channels, or a message that does not parse.
pub fn read_session(bytes: &[u8], origin: &str) -> Result<SessionLog> {
    let bad = |reason: String| Error::BadInput {
        origin: origin.to_string(),
        reason,
    };
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_record_length_limit(MAX_RECORD_BYTES),
    );
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut config = None;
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
                t: ns as f64 * 1e-9,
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
        messages,
    })
}
