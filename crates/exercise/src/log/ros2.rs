//! The state channels in ROS 2's own encoding: CDR messages (OMG Common Data Representation,
//! little-endian, each after its 4-byte encapsulation header, as ROS 2 and rosbag2 write them)
//! described by `ros2msg` schemas (the message definition with every type it uses after it,
//! rosbag2's concatenated form). Foxglove, rosbag2 and the MCAP libraries read them without
//! the project's help.
//!
//! The handle pose and the two forces are ROS 2's standard `geometry_msgs/msg/PoseStamped`
//! and `geometry_msgs/msg/Vector3Stamped` (definitions from ROS 2's `common_interfaces`,
//! Apache-2.0, comments left out); the exercise state is the project's
//! `rehab_msgs/msg/ExerciseState`. The encoding itself is the `cdr-encoding` crate's (serde).
//!
//! Why not JSON, as the other channels: the four state channels are written at every control
//! step (500 Hz), and their JSON (≈ 700 bytes a step) was what the log's compression spent its
//! time on; in CDR they are 273 bytes, and a float is written bit for bit, not as text.

use crate::{Error, Phase, Result};
use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize};
use viewer::Schema;

/// The MCAP message encoding of the state channels.
pub const MESSAGE_ENCODING: &str = "cdr";

/// Encapsulation header of little-endian plain CDR (`CDR_LE`), what the writer uses.
const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// Encapsulation header of big-endian plain CDR (`CDR_BE`), which the reader also accepts.
const CDR_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

macro_rules! separator {
    () => {
        "================================================================================\n"
    };
}

macro_rules! header_and_time {
    () => {
        concat!(
            separator!(),
            "MSG: std_msgs/Header\n",
            "builtin_interfaces/Time stamp\n",
            "string frame_id\n",
            separator!(),
            "MSG: builtin_interfaces/Time\n",
            "int32 sec\n",
            "uint32 nanosec\n",
        )
    };
}

/// `geometry_msgs/msg/PoseStamped` (`/handle/pose`).
pub const POSE_STAMPED: Schema = Schema::ros2(
    "geometry_msgs/msg/PoseStamped",
    concat!(
        "std_msgs/Header header\n",
        "geometry_msgs/Pose pose\n",
        header_and_time!(),
        separator!(),
        "MSG: geometry_msgs/Pose\n",
        "geometry_msgs/Point position\n",
        "geometry_msgs/Quaternion orientation\n",
        separator!(),
        "MSG: geometry_msgs/Point\n",
        "float64 x\n",
        "float64 y\n",
        "float64 z\n",
        separator!(),
        "MSG: geometry_msgs/Quaternion\n",
        "float64 x 0\n",
        "float64 y 0\n",
        "float64 z 0\n",
        "float64 w 1\n",
    ),
);

/// `geometry_msgs/msg/Vector3Stamped` (`/patient/force`, `/robot/force`).
pub const VECTOR3_STAMPED: Schema = Schema::ros2(
    "geometry_msgs/msg/Vector3Stamped",
    concat!(
        "std_msgs/Header header\n",
        "geometry_msgs/Vector3 vector\n",
        header_and_time!(),
        separator!(),
        "MSG: geometry_msgs/Vector3\n",
        "float64 x\n",
        "float64 y\n",
        "float64 z\n",
    ),
);

/// `rehab_msgs/msg/ExerciseState` (`/exercise/state`): the exercise's state at one control step.
pub const EXERCISE_STATE: Schema = Schema::ros2(
    "rehab_msgs/msg/ExerciseState",
    concat!(
        "# The exercise's state at one control step.\n",
        "builtin_interfaces/Time stamp\n",
        "# setup, hold, guided, return or done\n",
        "string phase\n",
        "# 1-based\n",
        "uint32 repetition\n",
        "# easy (the robot helps along r), medium (free along r) or hard (it resists)\n",
        "string mode\n",
        "# distance of the handle from the line r (m), in every phase\n",
        "float64 dist_m\n",
        "# distance from P_f to the handle's projection on r (m), in every phase\n",
        "float64 d_m\n",
        "# the cone's stiffness (N/m); 0 outside the guided phase\n",
        "float64 k_n_per_m\n",
        "# robot force along r after saturation (N, + towards P_f); 0 outside the guided phase\n",
        "float64 f_parallel_n\n",
        "# magnitude of the robot force towards r (N); 0 outside the guided phase\n",
        "float64 f_perp_n\n",
        "# whether the robot's total force was capped at the saturation\n",
        "bool saturated\n",
        separator!(),
        "MSG: builtin_interfaces/Time\n",
        "int32 sec\n",
        "uint32 nanosec\n",
    ),
);

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub(super) struct Time {
    pub(super) sec: i32,
    pub(super) nanosec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after the Unix epoch; an error past ROS 2's last second
    /// (`int32` seconds: 2038-01-19T03:14:07Z).
    pub(super) fn from_ns(ns: u64) -> Result<Self> {
        let sec = i32::try_from(ns / 1_000_000_000).map_err(|_| Error::InvalidConfig {
            field: "start time".into(),
            reason: format!(
                "a message at {ns} ns after the Unix epoch is past 2038-01-19T03:14:07Z, the \
                 last second a ROS 2 time stamp (int32 seconds) holds"
            ),
        })?;
        Ok(Self {
            sec,
            nanosec: (ns % 1_000_000_000) as u32,
        })
    }
}

/// `std_msgs/Header`; `S` is `&str` when writing, [`SkippedString`] when reading.
#[derive(Clone, Copy, Serialize, Deserialize)]
pub(super) struct Header<S> {
    pub(super) stamp: Time,
    pub(super) frame_id: S,
}

/// `geometry_msgs/Point` and `geometry_msgs/Vector3`.
#[derive(Serialize, Deserialize)]
pub(super) struct Xyz {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
}

impl From<&crate::Vector3> for Xyz {
    fn from(v: &crate::Vector3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

/// `geometry_msgs/Quaternion`.
#[derive(Serialize, Deserialize)]
pub(super) struct Quaternion {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
    pub(super) w: f64,
}

/// `geometry_msgs/Pose`.
#[derive(Serialize, Deserialize)]
pub(super) struct Pose {
    pub(super) position: Xyz,
    pub(super) orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Serialize, Deserialize)]
pub(super) struct PoseStamped<S> {
    pub(super) header: Header<S>,
    pub(super) pose: Pose,
}

/// `geometry_msgs/msg/Vector3Stamped`.
#[derive(Serialize, Deserialize)]
pub(super) struct Vector3Stamped<S> {
    pub(super) header: Header<S>,
    pub(super) vector: Xyz,
}

/// `rehab_msgs/msg/ExerciseState`; `S` and `P` (the phase) are `&str` when writing,
/// [`SkippedString`] and [`PhaseName`] when reading.
#[derive(Serialize, Deserialize)]
pub(super) struct ExerciseState<S, P> {
    pub(super) stamp: Time,
    pub(super) phase: P,
    pub(super) repetition: u32,
    pub(super) mode: S,
    pub(super) dist_m: f64,
    pub(super) d_m: f64,
    pub(super) k_n_per_m: f64,
    pub(super) f_parallel_n: f64,
    pub(super) f_perp_n: f64,
    pub(super) saturated: bool,
}

/// Reads a CDR string through `read` (the decoder lends strings only for the length of a
/// call, so a type that keeps nothing of them, or only what it parses, reads them this way).
struct StrVisitor<F> {
    read: F,
    expecting: &'static str,
}

impl<T, F: FnOnce(&str) -> std::result::Result<T, String>> Visitor<'_> for StrVisitor<F> {
    type Value = T;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.expecting)
    }
    fn visit_str<E: de::Error>(self, s: &str) -> std::result::Result<T, E> {
        (self.read)(s).map_err(E::custom)
    }
}

/// A CDR string read and let go.
pub(super) struct SkippedString;

impl<'de> Deserialize<'de> for SkippedString {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_str(StrVisitor {
            read: |_: &str| Ok(SkippedString),
            expecting: "a string",
        })
    }
}

/// A phase read from its name (the derived `Deserialize` of [`Phase`] would read CDR's
/// numbered enum, not ExerciseState's string).
pub(super) struct PhaseName(pub(super) Phase);

impl<'de> Deserialize<'de> for PhaseName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_str(StrVisitor {
            read: |s: &str| {
                s.parse::<Phase>()
                    .ok()
                    .map(PhaseName)
                    .ok_or_else(|| format!("unknown phase '{s}'"))
            },
            expecting: "setup, hold, guided, return or done",
        })
    }
}

/// Replaces `buf` with `message` in little-endian CDR, after its encapsulation header.
pub(super) fn encode<T: Serialize>(buf: &mut Vec<u8>, message: &T) -> Result<()> {
    buf.clear();
    buf.extend_from_slice(&CDR_LE);
    cdr_encoding::to_writer::<T, byteorder::LittleEndian, _>(&mut *buf, message).map_err(|e| {
        Error::InvalidConfig {
            field: "log message".into(),
            reason: format!("cannot be encoded as CDR: {e}"),
        }
    })
}

/// Reads a CDR message of type `T` (either byte order, as its encapsulation header says).
///
/// # Returns
/// The reason as text when the header is not plain CDR, the bytes end early, a field is out of
/// its range (a `bool` other than 0 or 1, a string that is not UTF-8, a phase not known), or
/// more than the alignment padding (3 bytes) follows the message.
pub(super) fn decode<'a, T: Deserialize<'a>>(data: &'a [u8]) -> std::result::Result<T, String> {
    if data.len() < 4 {
        return Err(format!("{} bytes, shorter than a CDR header", data.len()));
    }
    let (head, body) = data.split_at(4);
    let read = if head[..2] == CDR_LE[..2] {
        cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body)
    } else if head[..2] == CDR_BE[..2] {
        cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body)
    } else {
        return Err(format!(
            "encapsulation {:#04x}{:02x} is not plain CDR (0x0000 or 0x0001)",
            head[0], head[1]
        ));
    };
    let (message, used) = read.map_err(|e| format!("CDR: {e}"))?;
    let left = body.len() - used;
    if left > 3 {
        return Err(format!("{left} bytes after the message"));
    }
    Ok(message)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layout ROS 2 gives a `Vector3Stamped` (header, 4-byte string length with its NUL,
    /// padding to the next float64), written out by hand.
    #[test]
    fn a_vector3_stamped_has_ros2s_byte_layout() {
        let mut buf = Vec::new();
        let message = Vector3Stamped {
            header: Header {
                stamp: Time { sec: 7, nanosec: 9 },
                frame_id: "robot",
            },
            vector: Xyz {
                x: 1.5,
                y: -2.0,
                z: 0.25,
            },
        };
        encode(&mut buf, &message).unwrap();
        let mut expected = vec![0u8, 1, 0, 0];
        expected.extend_from_slice(&7i32.to_le_bytes());
        expected.extend_from_slice(&9u32.to_le_bytes());
        expected.extend_from_slice(&6u32.to_le_bytes());
        expected.extend_from_slice(b"robot\0");
        expected.extend_from_slice(&[0; 6]); // from offset 18 of the body to 24
        for v in [1.5f64, -2.0, 0.25] {
            expected.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(buf, expected);
        let back: Vector3Stamped<SkippedString> = decode(&buf).unwrap();
        assert_eq!(
            (back.vector.x, back.vector.y, back.vector.z),
            (1.5, -2.0, 0.25)
        );
        assert_eq!(back.header.stamp, message.header.stamp);
    }

    /// Truncated, over-long, wrongly encapsulated or out-of-range messages are errors.
    #[test]
    fn damaged_messages_are_errors_not_values() {
        let mut buf = Vec::new();
        let state = ExerciseState {
            stamp: Time { sec: 1, nanosec: 2 },
            phase: "guided",
            repetition: 3,
            mode: "easy",
            dist_m: 0.1,
            d_m: 0.2,
            k_n_per_m: 3.0,
            f_parallel_n: 4.0,
            f_perp_n: 5.0,
            saturated: true,
        };
        encode(&mut buf, &state).unwrap();
        type Read = ExerciseState<SkippedString, PhaseName>;
        let back: Read = decode(&buf).unwrap();
        assert_eq!((back.phase.0, back.repetition), (Phase::Guided, 3));
        assert!(back.saturated);
        let reason = |data: &[u8]| decode::<Read>(data).err().expect("an error");
        for cut in 0..buf.len() {
            assert!(decode::<Read>(&buf[..cut]).is_err(), "cut at {cut}");
        }
        let mut long = buf.clone();
        long.extend_from_slice(&[0; 4]);
        assert!(reason(&long).contains("after the message"));
        let mut bad_bool = buf.clone();
        *bad_bool.last_mut().unwrap() = 2;
        assert!(decode::<Read>(&bad_bool).is_err());
        let mut bad_header = buf.clone();
        bad_header[1] = 0x07;
        assert!(reason(&bad_header).contains("not plain CDR"));
        let mut bad_phase = buf;
        bad_phase[4 + 8 + 4] = b'x'; // "guided" → "xuided"
        assert!(reason(&bad_phase).contains("unknown phase"));
    }

    /// ROS 2 time stamps end in 2038: a later message is an error naming the start time.
    #[test]
    fn a_stamp_past_2038_is_an_error() {
        let last = i32::MAX as u64 * 1_000_000_000 + 999_999_999;
        assert_eq!(
            Time::from_ns(last).unwrap(),
            Time {
                sec: i32::MAX,
                nanosec: 999_999_999
            }
        );
        let e = Time::from_ns(last + 1).unwrap_err().to_string();
        assert!(e.contains("start time") && e.contains("2038"), "{e}");
    }
}
