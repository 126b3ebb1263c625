//! The session log reader: a log's bytes back into samples, with no I/O of its own.

use super::{ros2, TOPIC_CONFIG, TOPIC_PATIENT_FORCE, TOPIC_POSE, TOPIC_ROBOT_FORCE, TOPIC_STATE};
use crate::{Error, ExerciseConfig, Phase, Result, Vector3};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use serde::Deserialize;
use std::collections::BTreeMap;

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
    /// The robot's largest joint torque share `max_i |τᵢ| / τ_max,i` at this instant, where the
    /// log's 3-D scene has it (`/robot/joints`, a robot with link inertials).
    pub effort_share: Option<f64>,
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

/// The part of a `/robot/joints` message the report reads.
#[derive(Deserialize)]
struct JointsMsg {
    effort_share: Option<f64>,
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
    effort_share: Option<f64>,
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
                    let phase = m
                        .phase
                        .parse::<Phase>()
                        .ok()
                        .ok_or_else(|| bad(format!("unknown phase '{}'", m.phase)))?;
                    (phase, m.repetition, m.saturated)
                };
                by_time.entry(log_time).or_default().state = Some(state);
                seen[3] = true;
            }
            super::TOPIC_JOINTS if !*cdr => {
                let m: JointsMsg = json(data).map_err(at)?;
                if let Some(share) = m.effort_share {
                    if !(share.is_finite() && share >= 0.0) {
                        return Err(at(format!("effort_share {share} is not a share")));
                    }
                    by_time.entry(log_time).or_default().effort_share = Some(share);
                }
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
                effort_share: p.effort_share,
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
